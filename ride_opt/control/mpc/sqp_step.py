"""The whole MPC control step as ONE CasADi Function: precheck, SQP, soft retry, safe law, warm start.

``step(x0[2], w[N], c_prev, mem[n_mem]) -> (c0, info[8], traj[3N], mem_next[n_mem])``

* ``x0`` stroke (m) and stroke rate (m/s), ``w`` the previewed base acceleration
  (m/s^2), ``c_prev`` the damping applied at the previous step (N s/m);
* ``mem`` the controller memory (warm start and ``W_k`` state), returned updated:
  ``[valid, y, lam_y, lam_g, x_a]`` with ``y`` the last hard solution (shifted by one
  stage at the next call) and ``x_a`` the ``W_k`` filter state of this step;
* ``info = [status_hard, status_soft, precheck_infeasible, soft_used, safe_law,
  iterations_hard, iterations_soft, cost]`` with status codes :data:`STATUS_NAMES`
  (``-1``: not run; ``status_hard`` is the elastic solve's status when ``status_soft >= 0``
  and ``soft_used = 0``);
* ``traj = [c_0..c_{N-1}, z_1..z_N, v_1..v_N]`` the applied plan and its prediction.

Logic (as :class:`ride_opt.control.mpc.NMPCController`): if the stroke bound E.12 is
reachable in one step (``z_1`` is monotone in ``c_0``: test ``c_min`` and ``c_max``), solve
the hard problem by Gauss-Newton SQP warm started from the shifted last solution (the
multipliers shifted too, the new last stage's set to zero; cold: constant ``c_prev``,
eq. E.44).  If the bound is unreachable or the hard SQP does not end solved/acceptable
(in an SQP that mostly means a linearisation whose QP ``qrqp`` could not solve), solve
the exact-penalty (L1 slack) problem from the same initial damping sequence, then,
failing that, from ``c_max`` everywhere (stage-wise form: then the same two in the
condensed form, whose QP ``qrqp`` solves on some states where it stops unsolved on the
banded one).  A soft solution with all slacks zero
(``<= elastic_slack_tol``) is a KKT point of the hard problem (elastic-mode SQP): it is
reported as the hard solution (``info[3] = 0``, counted as ``elastic`` by the
controller), not as a fallback.  If every soft attempt fails, apply the safe law
(``c_max`` within 80 % of ``z_lim``, else ``c_passive``).  Only the branches taken are
evaluated (CasADi conditionals).

SQP loop: at most ``max_iter`` iterations of
:func:`ride_opt.control.mpc.sqp_ocp.sqp_iteration_function`, each skipped once
converged: constraint violation ``<= constr_tol`` and either ``||d||_inf <= tol`` or a QP
model decrease ``|pred| <= pred_tol (1 + |J|)``.  The decrease test is what ends most
solves: along the nearly flat directions of the cost (stages whose predicted stroke rate
is ~0, where only the 1e-4 rate penalty acts) Gauss-Newton converges linearly at rate
~0.6 in ``d`` while the cost is already converged to 1e-12 (measured on the N = 50 gravel
run: 37 iterations for ``||d|| <= 1e-10``, 17 for ``pred <= 1e-12 (1 + J)``).  End status:
0 solved, 1 acceptable (the same test with ``acceptable_*`` at ``max_iter``), 2 max-iter,
3 infeasible (violation above the acceptable level), 4 inaccurate (a QP failed at a
feasible iterate, or a non-finite iterate).  ``max_iter = 1`` with ``rti=True`` is the
real-time iteration: one QP per step, reported as solved whatever its step.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ride_opt.control.mpc.problem import SeatMPCProblem, transcribe
from ride_opt.control.mpc.seat_step import seat_acceleration, seat_zoh_step_expr, wk_discrete
from ride_opt.control.mpc.sqp_ocp import sqp_iteration_function

__all__ = ["SQPSettings", "STATUS_NAMES", "build_step_function", "StepLayout"]

#: SQP end status code -> name (IPOPT's names where they mean the same)
STATUS_NAMES = {0: "Solve_Succeeded", 1: "Solved_To_Acceptable_Level", 2: "Maximum_Iterations_Exceeded",
                3: "Infeasible_Problem_Detected", 4: "Inaccurate_Non_Finite"}
_SAFE_FRACTION = 0.8


@dataclass(frozen=True)
class SQPSettings:
    """Termination and QP settings of the SQP (see module notes).

    ``tol`` is on ``||d||_inf`` in the decision units (normalised damping in
    ``[0, 1]``, m, m/s; scaled slacks); ``pred_tol`` on the QP model decrease relative to
    ``1 + |J|`` (module notes): either ends the solve.  ``pred_tol = 1e-10`` leaves the plain
    NMPC's per-step cost within 1e-9 of tight IPOPT's on the benchmark problems (measured) and
    saves 20 % of the N = 50 step time against 1e-12; the weighted NMPC (ill-conditioned
    companion-form ``W_k``, slower Gauss-Newton contraction) needs 1e-12 for 1e-7.  ``elastic_slack_tol`` is the
    largest slack (in units of ``z_lim``) of a soft solution accepted as the hard one.
    ``budget_accept``: at ``max_iter`` (the step's iteration budget) the hard SQP's last iterate,
    which satisfies the constraints (status 2 means violation ``<= acceptable_constr_tol``), is
    applied and counted (``budget_steps``) instead of going on to the soft problem.
    """

    max_iter: int = 30
    tol: float = 1e-10
    pred_tol: float = 1e-10
    constr_tol: float = 1e-8
    acceptable_tol: float = 1e-6
    acceptable_pred_tol: float = 1e-9
    acceptable_constr_tol: float = 1e-6
    elastic_slack_tol: float = 1e-9
    hessian_reg: float = 1e-10
    qp_dual_tol: float = 1e-8
    qp_primal_tol: float = 1e-8
    rti: bool = False
    budget_accept: bool = True

    def qp_options(self) -> dict[str, float]:
        return {"dual_inf_tol": self.qp_dual_tol, "constr_viol_tol": self.qp_primal_tol}


@dataclass(frozen=True)
class StepLayout:
    """Sizes of the step Function's memory vector."""

    N: int
    n_y: int
    n_g: int
    nw: int
    stage_size: int
    dyn_rows: int
    n_mem: int


def _converged(step, viol, pred, cost, tol, constr_tol, pred_tol):
    """Convergence test of the module notes (MX expressions)."""
    small = ca.logic_or(step <= tol, ca.fabs(pred) <= pred_tol * (1 + ca.fabs(cost)))
    return ca.logic_and(small, viol <= constr_tol)


def _sqp_loop(prob, it_fn, settings, name):
    """``(y, lam_y, lam_g, p) -> (y, lam_y, lam_g, status, iterations)`` with early exit."""
    n_y, n_g, n_p = prob.n_y, prob.n_g, prob.n_p
    Y, LY, LG = ca.MX.sym("y", n_y), ca.MX.sym("ly", n_y), ca.MX.sym("lg", n_g)
    P, K, S, V, F = ca.MX.sym("p", n_p), ca.MX.sym("k"), ca.MX.sym("step"), ca.MX.sym("viol"), ca.MX.sym("fail")
    PR, C = ca.MX.sym("pred"), ca.MX.sym("cost")
    ins = [Y, LY, LG, P, K, S, V, F, PR, C]
    y1, ly1, lg1, st, vi, co, fl, pr = it_fn(Y, LY, LG, P)
    body = ca.Function(name + "_body", ins, [y1, ly1, lg1, P, K + 1, st, vi, fl, pr, co])
    skip = ca.Function(name + "_skip", ins, ins)
    cond = ca.Function.if_else(name + "_cond", skip, body)
    state = [Y, LY, LG, P, ca.MX(0), ca.MX(np.inf), ca.MX(np.inf), ca.MX(0), ca.MX(np.inf), ca.MX(0)]
    for _ in range(settings.max_iter):
        done = ca.logic_or(_converged(state[5], state[6], state[8], state[9], settings.tol, settings.constr_tol,
                                      settings.pred_tol), state[7])
        state = list(cond(done, *state))
    y, ly, lg, _, k, step, viol, fail, pred, cost = state
    finite = ca.fabs(ca.sum1(y)) < np.inf     # False for NaN and inf
    solved = _converged(step, viol, pred, cost, settings.tol, settings.constr_tol, settings.pred_tol)
    if settings.rti:
        solved = ca.logic_not(fail)
    accept = _converged(step, viol, pred, cost, settings.acceptable_tol, settings.acceptable_constr_tol,
                        settings.acceptable_pred_tol)
    # QP failure: infeasible linearisation if the iterate violates the constraints, else inaccurate
    status = ca.if_else(ca.logic_not(finite), 4,
                        ca.if_else(fail, ca.if_else(viol > settings.acceptable_constr_tol, 3, 4),
                                   ca.if_else(solved, 0, ca.if_else(accept, 1, ca.if_else(
                                       viol > settings.acceptable_constr_tol, 3, 2)))))
    return ca.Function(name, [Y, LY, LG, P], [y, ly, lg, status, k], ["y0", "lam_y0", "lam_g0", "p"],
                       ["y", "lam_y", "lam_g", "status", "iterations"])


def _sim_function(prob, name):
    """``(y, p) -> y_sim``: the states of the forward simulation of ``y``'s damping, the smallest slacks."""
    return ca.Function(name + "_sim", [prob.y, prob.p], [prob.y_sim])


def _from_u(prob, u_seq):
    """A ``y`` of ``prob`` holding the damping decisions ``u_seq`` (states and slacks zero)."""
    if prob.form == "condensed":
        return ca.vertcat(u_seq, ca.MX.zeros(prob.n_s))
    return ca.vertcat(*[ca.vertcat(u_seq[i], ca.MX.zeros(prob.stage_size - 1)) for i in range(prob.n_u)],
                      ca.MX.zeros(prob.n_s))


def _plan_function(prob, lim, steps, name):
    """``(y, p) -> ([c per step, z_1..z_N, v_1..v_N], cost)``."""
    c_dec = lim.c_min + (lim.c_max - lim.c_min) * ca.fmin(ca.fmax(prob.y[prob.u_index.tolist()], 0), 1)
    return ca.Function(name, [prob.y, prob.p], [ca.vertcat(c_dec[steps], prob.z_pred, prob.v_pred), prob.objective])


def _soft_attempt(sp, loop, lim, steps, name):
    """``(skip, u_start, p) -> (u, slack_max, traj, cost, status, iterations)`` of one soft solve."""
    N, n_u = sp.N, sp.n_u
    sk, us, pp = ca.MX.sym("skip"), ca.MX.sym("us", n_u), ca.MX.sym("ps", sp.n_p)
    y0 = _sim_function(sp, name + "0")(_from_u(sp, us), pp)
    ys = ca.MX.sym("ys", sp.n_y)
    res = loop(ys, ca.MX.zeros(sp.n_y), ca.MX.zeros(sp.n_g), pp)
    yo = res[0]
    zv, cst = _plan_function(sp, lim, steps, name + "_plan")(yo, pp)
    run = ca.Function(name + "_run", [ys, pp], [yo[sp.u_index.tolist()], sp.slack_scale * ca.mmax(yo[sp.n_y - sp.n_s:]),
                                                 zv, cst, res[3], res[4]])
    skip = ca.Function(name + "_skip", [ys, pp],
                       [ca.MX.zeros(n_u), ca.MX(np.inf), ca.MX.nan(3 * N), ca.MX.nan(), ca.MX(-1), ca.MX(0)])
    cond = ca.Function.if_else(name + "_if", skip, run)
    return ca.Function(name + "_try", [sk, us, pp], cond(sk, y0, pp))


def _warm_start(hard, lay, mem, p, u_prev, warm_duals, name):
    """``(y, lam_y, lam_g)`` to start the hard SQP: the last solution shifted by one stage, or the cold guess."""
    valid = mem[0]
    y_old = mem[1:1 + lay.n_y]
    ly_old = mem[1 + lay.n_y:1 + 2 * lay.n_y]
    lg_old = mem[1 + 2 * lay.n_y:1 + 2 * lay.n_y + lay.n_g]
    form = hard.form
    b = lay.stage_size
    y_sh = ca.vertcat(y_old[b:], y_old[lay.n_y - b:])
    # multipliers shifted with the new last stage's set to zero (inactive): duplicating the old last
    # stage's active bounds makes qrqp's initial active set singular (it then stops "converged" with
    # its own bounds violated, measured on the N = 50 gravel run)
    ly_sh = ca.vertcat(ly_old[b:], ca.MX.zeros(b))
    gb = hard.dyn_rows if form != "condensed" else 1
    lg_sh = ca.vertcat(lg_old[gb:], ca.MX.zeros(gb)) if lay.n_g else lg_old
    # cold guess (eq. E.44): constant damping c_prev; stage-wise states simulated with it
    y_cold = _sim_function(hard, name + "_cold")(_from_u(hard, u_prev * ca.MX.ones(hard.n_u)), p)
    if form != "condensed":      # shifted states re-simulated: the dynamics hold at the warm start
        y_sh = _sim_function(hard, name + "_ws")(y_sh, p)
    y_g = ca.if_else(valid, y_sh, y_cold)
    wd = valid if warm_duals else 0
    ly_g = ca.if_else(wd, ly_sh, ca.MX.zeros(lay.n_y))
    lg_g = ca.if_else(wd, lg_sh, ca.MX.zeros(lay.n_g))

    return y_g, ly_g, lg_g


def _soft_chain(softs, loops, hard, lim, steps, done, u_first, p, name):
    """The exact-penalty attempts of the module notes, each only if no earlier one (nor the hard solve) succeeded."""
    N, n_u = hard.N, hard.n_u
    # attempts: from the hard problem's initial damping sequence (the shifted solution, or the cold guess),
    # then from c_max everywhere (stop the stroke motion: from c_prev the active-set QP can start so far
    # from the optimum that qrqp cycles, measured at N = 50 with the stroke heading for 2 z_lim)
    u_s, slack_max, traj_s, cost_s = ca.MX.zeros(n_u), ca.MX(np.inf), ca.MX.nan(3 * N), ca.MX.nan()
    st_s, it_s = ca.MX(-1), ca.MX(0)
    for j, (sp, loop) in enumerate(zip(softs, loops)):
        att = _soft_attempt(sp, loop, lim, steps, f"{name}_s{j}")
        for u_start in (u_first, ca.MX.ones(n_u)):
            u_a, sl_a, tr_a, co_a, st_a, it_a = att(done, u_start, p)
            ok_a = ca.logic_and(ca.logic_not(done), ca.logic_or(st_a == 0, st_a == 1))
            u_s = ca.if_else(ok_a, u_a, u_s)
            slack_max = ca.if_else(ok_a, sl_a, slack_max)
            traj_s = ca.if_else(ok_a, tr_a, traj_s)
            cost_s = ca.if_else(ok_a, co_a, cost_s)
            st_s = ca.if_else(ca.logic_not(done), st_a, st_s)
            it_s = it_s + it_a
            done = ca.logic_or(done, ok_a)
    return u_s, slack_max, traj_s, cost_s, st_s, it_s, done


def build_step_function(problem: SeatMPCProblem, form: str = "condensed", settings: SQPSettings = SQPSettings(),
                        name: str = "mpc_step", warm_duals: bool = True) -> tuple[ca.Function, StepLayout]:
    """Build the control-step Function of the module notes for ``problem`` (a :class:`SeatMPCProblem`).

    Returns
    -------
    (casadi.Function, StepLayout)
    """
    pr = problem
    N = pr.horizon
    hard = transcribe(pr, form, soft=False)
    # exact-penalty problems, tried in this order: the same form as the hard problem, then (stage-wise
    # only) the condensed one, whose QP qrqp solves on states where it stops unsolved on the banded one
    softs = [transcribe(pr, f, soft=True) for f in [form] + (["condensed"] if form == "stagewise" else [])]
    opts = settings.qp_options()
    loop_h = _sqp_loop(hard, sqp_iteration_function(hard, settings.hessian_reg, qp_options=opts,
                                                    name=name + "_hard_it"), settings, name + "_hard")
    loops_s = [_sqp_loop(sp, sqp_iteration_function(sp, settings.hessian_reg, qp_options=opts,
                                                    name=f"{name}_soft{j}_it"), settings, f"{name}_soft{j}")
               for j, sp in enumerate(softs)]
    lim, seat, z_lim = pr.limits, pr.seat, pr.z_lim
    assert lim is not None  # SeatMPCProblem.__post_init__ sets the limits
    c_min, c_max, c_pas = lim.c_min, lim.c_max, lim.c_passive
    span = c_max - c_min
    nw = hard.nw
    lay = StepLayout(N=N, n_y=hard.n_y, n_g=hard.n_g, nw=nw, stage_size=hard.stage_size, dyn_rows=hard.dyn_rows,
                     n_mem=1 + 2 * hard.n_y + hard.n_g + nw)
    steps = hard.owner.tolist()

    x0 = ca.MX.sym("x0", 2)
    w = ca.MX.sym("w", N)
    c_prev = ca.MX.sym("c_prev")
    mem = ca.MX.sym("mem", lay.n_mem)
    xa = mem[1 + 2 * lay.n_y + lay.n_g:]
    u_prev = ca.fmin(ca.fmax((c_prev - c_min) / span, 0), 1) if span > 0 else ca.MX(0)
    xa_start = xa if pr.filter_state == "carried" else ca.MX.zeros(nw)
    p = ca.vertcat(x0, w, u_prev, xa_start)

    y_g, ly_g, lg_g = _warm_start(hard, lay, mem, p, u_prev, warm_duals, name)

    # one-step reachability of E.12 (z_1 monotone in c_0)
    z_lo = seat_zoh_step_expr(x0, c_min, w[0], seat, pr.dt, c_max)[0]
    z_hi = seat_zoh_step_expr(x0, c_max, w[0], seat, pr.dt, c_max)[0]
    reach = ca.logic_and(ca.fmax(z_lo, z_hi) >= -z_lim, ca.fmin(z_lo, z_hi) <= z_lim)

    # hard solve, only when reachable
    yh_in, lyh_in = ca.MX.sym("yh", lay.n_y), ca.MX.sym("lyh", lay.n_y)
    lgh_in, ph = ca.MX.sym("lgh", lay.n_g), ca.MX.sym("ph", hard.n_p)
    hard_run = ca.Function(name + "_hard_run", [yh_in, lyh_in, lgh_in, ph], list(loop_h(yh_in, lyh_in, lgh_in, ph)))
    hard_skip = ca.Function(name + "_hard_skip", [yh_in, lyh_in, lgh_in, ph],
                            [yh_in, lyh_in, lgh_in, ca.MX(-1), ca.MX(0)])
    y_h, ly_h, lg_h, st_h, it_h = ca.Function.if_else(name + "_hard_if", hard_run, hard_skip)(
        reach, y_g, ly_g, lg_g, p)
    # solved, acceptable, or (settings.budget_accept) the feasible iterate at the iteration budget
    ok_h = ca.logic_or(st_h == 0, st_h == 1)
    if settings.budget_accept:
        ok_h = ca.logic_or(ok_h, st_h == 2)

    u_s, slack_max, traj_s, cost_s, st_s, it_s, done = _soft_chain(softs, loops_s, hard, lim, steps, ok_h,
                                                                   y_g[hard.u_index.tolist()], p, name)
    ok_s = ca.logic_and(ca.logic_not(ok_h), done)
    elastic = ca.logic_and(ok_s, slack_max <= settings.elastic_slack_tol)
    # the hard-problem layout of the elastic solution (stage-wise: states simulated from its damping)
    y_el = _sim_function(hard, name + "_el")(_from_u(hard, u_s), p)

    traj_h, cost_h = _plan_function(hard, lim, steps, f"{name}_plan_hard")(y_h, p)
    c_safe = ca.if_else(ca.fabs(x0[0]) >= _SAFE_FRACTION * z_lim, c_max, c_pas)
    traj_safe = ca.vertcat(c_safe * ca.MX.ones(N), ca.MX.nan(2 * N))
    safe = ca.logic_and(ca.logic_not(ok_h), ca.logic_not(ok_s))
    soft_used = ca.logic_and(ca.logic_not(ok_h), ca.logic_not(elastic))
    traj = ca.if_else(ok_h, traj_h, ca.if_else(ok_s, traj_s, traj_safe))
    cost = ca.if_else(ok_h, cost_h, ca.if_else(ok_s, cost_s, ca.MX.nan()))
    c0 = traj[0]
    # W_k state of the next step, advanced with the acceleration this step's c0 gives
    if pr.weighted:
        Aw, Bw, _, _ = wk_discrete(pr.dt)
        a0 = seat_acceleration(seat, x0[0], x0[1], c0)
        xa_next = ca.DM(Aw) @ xa + ca.DM(Bw) * a0
    else:
        xa_next = xa
    # warm start of the next step: the hard solution with its multipliers, or the elastic one (no duals)
    mem_next = ca.vertcat(ca.logic_or(ok_h, elastic),
                          ca.if_else(ok_h, ca.vertcat(y_h, ly_h, lg_h),
                                     ca.if_else(elastic, ca.vertcat(y_el, ca.MX.zeros(lay.n_y + lay.n_g)),
                                                ca.MX.zeros(2 * lay.n_y + lay.n_g))), xa_next)
    st_out = ca.if_else(elastic, st_s, st_h)
    info = ca.vertcat(st_out, st_s, ca.logic_not(reach), soft_used, safe, it_h, it_s, cost)
    f = ca.Function(name, [x0, w, c_prev, mem], [c0, info, traj, mem_next],
                    ["x0", "w", "c_prev", "mem"], ["c0", "info", "traj", "mem_next"])
    return f, lay
