"""The QP-iteration control step as ONE CasADi Function with the ``qrqp`` active-set QP (compiled, exportable).

Same step as :class:`ride_opt.control.mpc.solvers.QPIterationSolver` on DAQP or OSQP: ``max_iter``
Gauss-Newton QPs of the condensed problem (:func:`ride_opt.control.mpc.problem.transcribe`) with the
stroke bound E.12 as an exact penalty inside the QP (L1: a slack per step; L-infinity: one), so every QP
is feasible; a QP whose solution fails its own optimality check ends the step (an earlier converged
iterate stands) and, with none, the safe law is applied.  The signature is that of
:func:`ride_opt.control.mpc.sqp_step.build_step_function`, so the same binding and the same C export
serve both:

``step(x0[2], w[N], c_prev, mem) -> (c0, info[8], traj[3N], mem_next)`` with
``mem = [valid, u_bar (shifted plan), x_a]`` and ``info = [status, -1, 0, soft_used, safe_law,
QPs, 0, cost]`` (status 0 solved, 4 a QP failed).
"""

import casadi as ca
import numpy as np

from ride_opt.control.mpc.fallback import SLACK_TOL
from ride_opt.control.mpc.problem import SeatMPCProblem, transcribe
from ride_opt.control.mpc.seat_step import wk_discrete
from ride_opt.control.mpc.sqp_ocp import QP_OPTIONS
from ride_opt.control.mpc.sqp_step import StepLayout

__all__ = ["penalty_qp_data", "build_qp_step_function", "QP_CHECK_TOL"]

#: primal and relative dual tolerance of the check of a qrqp solution (its own constr/dual tolerances 1e-8)
QP_CHECK_TOL = 1e-7


def penalty_qp_data(problem: SeatMPCProblem, hessian_reg: float, name: str) -> ca.Function:
    """``(u_bar, p) -> (H, g, A, lba, uba, lbx, ubx)`` of the Gauss-Newton penalty QP in the step ``(du, s)``."""
    tr = transcribe(problem, "condensed")
    nu, N = tr.n_u, problem.horizon
    ns = N if problem.slack == "l1" else 1
    S = ca.DM(np.eye(N) if ns == N else np.ones((N, 1)))
    zs = tr.z_pred / problem.z_lim
    y, p = tr.y, tr.p
    r, Jr, Jz = tr.R, ca.densify(ca.jacobian(tr.R, y)), ca.densify(ca.jacobian(zs, y))
    H = ca.blockcat([[Jr.T @ Jr + hessian_reg * ca.DM.eye(nu), ca.DM.zeros(nu, ns)],
                     [ca.DM.zeros(ns, nu), hessian_reg * ca.DM.eye(ns)]])
    inf = np.inf * ca.DM.ones(N, 1)
    return ca.Function(name + "_qpdata", [y, p], [
        ca.densify(H), ca.vertcat(Jr.T @ r, problem.slack_weight * ca.DM.ones(ns)),
        ca.densify(ca.vertcat(ca.horzcat(Jz, S), ca.horzcat(Jz, -S))), ca.vertcat(-1 - zs, -inf),
        ca.vertcat(inf, 1 - zs), ca.vertcat(-y, ca.DM.zeros(ns)), ca.vertcat(1 - y, np.inf * ca.DM.ones(ns))
    ]).expand()


def _checked(H, g, A, lba, uba, lbx, ubx, x, lam_x, lam_a):
    """True when ``x`` is feasible and stationary for the QP to :data:`QP_CHECK_TOL` (qrqp can stop unsolved)."""
    big = 1e300
    Ax = ca.mtimes(A, x)
    err = ca.mmax(ca.vertcat(ca.fmax(lbx, -big) - x, x - ca.fmin(ubx, big), ca.fmax(lba, -big) - Ax,
                             Ax - ca.fmin(uba, big)))
    res = ca.norm_inf(ca.mtimes(H, x) + g + lam_x + ca.mtimes(A.T, lam_a))
    return ca.logic_and(err <= QP_CHECK_TOL, res <= QP_CHECK_TOL * (1 + ca.norm_inf(g)))


def build_qp_step_function(problem: SeatMPCProblem, max_iter: int = 1, hessian_reg: float = 1e-8,
                           name: str = "mpc_qp_step"):
    """Build the control-step Function of the module notes for ``problem``.

    Returns
    -------
    (casadi.Function, StepLayout)
    """
    pr = problem
    N, lim = pr.horizon, pr.limits
    tr = transcribe(pr, "condensed")
    nu, nw = tr.n_u, tr.nw
    ns = N if pr.slack == "l1" else 1
    span = lim.c_max - lim.c_min
    qpdata = penalty_qp_data(pr, hessian_reg, name)
    conic = ca.conic(name + "_qrqp", "qrqp", {"h": ca.Sparsity.dense(nu + ns, nu + ns),
                                               "a": ca.Sparsity.dense(2 * N, nu + ns)}, dict(QP_OPTIONS))
    plan = ca.Function(name + "_plan", [tr.y, tr.p], [tr.z_pred, tr.v_pred, tr.objective])
    lay = StepLayout(N=N, n_y=nu, n_g=0, nw=nw, stage_size=1, dyn_rows=0, n_mem=1 + nu + nw)

    x0, w, c_prev, mem = ca.MX.sym("x0", 2), ca.MX.sym("w", N), ca.MX.sym("c_prev"), ca.MX.sym("mem", lay.n_mem)
    u_pas = (lim.c_passive - lim.c_min) / span if span > 0 else 0.0
    ubar = ca.if_else(mem[0], mem[1:1 + nu], u_pas * ca.MX.ones(nu))
    xa = mem[1 + nu:]
    u_prev = ca.fmin(ca.fmax((c_prev - lim.c_min) / span, 0), 1) if span > 0 else ca.MX(0)
    p = ca.vertcat(x0, w, u_prev, xa if pr.filter_state == "carried" else ca.MX.zeros(nw))
    going, n_ok, slack = ca.MX(1), ca.MX(0), ca.MX(0)
    for _ in range(int(max_iter)):
        H, g, A, lba, uba, lbx, ubx = qpdata(ubar, p)
        sol = conic(h=H, g=g, a=A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        ok = ca.logic_and(going, _checked(H, g, A, lba, uba, lbx, ubx, sol["x"], sol["lam_x"], sol["lam_a"]))
        ubar = ca.if_else(ok, ca.fmin(ca.fmax(ubar + sol["x"][:nu], 0), 1), ubar)
        slack = ca.if_else(ok, ca.mmax(sol["x"][nu:]), slack)
        n_ok, going = n_ok + ok, ok
    safe = n_ok == 0
    c_safe = ca.if_else(ca.fabs(x0[0]) >= 0.8 * pr.z_lim, lim.c_max, lim.c_passive)
    u_safe = (c_safe - lim.c_min) / span if span > 0 else ca.MX(0)
    u_plan = ca.if_else(safe, u_safe * ca.MX.ones(nu), ubar)
    z, v, cost = plan(u_plan, p)
    c_steps = (lim.c_min + span * u_plan)[tr.owner.tolist()]
    c0 = c_steps[0]
    if pr.weighted:
        Aw, Bw, _, _ = wk_discrete(pr.dt)
        xa_next = ca.DM(Aw) @ xa + ca.DM(Bw) * (-(pr.seat.k_N_per_m * x0[0] + c0 * x0[1]) / pr.seat.mass_kg)
    else:
        xa_next = xa
    soft = ca.logic_and(ca.logic_not(safe), slack > SLACK_TOL)
    info = ca.vertcat(ca.if_else(safe, 4, 0), -1, 0, soft, safe, n_ok + 1 - going, 0,
                      ca.if_else(safe, ca.MX.nan(), cost))
    traj = ca.vertcat(c_steps, ca.if_else(safe, ca.MX.nan(2 * N), ca.vertcat(z, v)))
    mem_next = ca.vertcat(1, ca.vertcat(u_plan[1:], u_plan[nu - 1]), xa_next)
    f = ca.Function(name, [x0, w, c_prev, mem], [c0, info, traj, mem_next],
                    ["x0", "w", "c_prev", "mem"], ["c0", "info", "traj", "mem_next"])
    return f, lay
