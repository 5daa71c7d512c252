"""One Gauss-Newton SQP iteration on the transcribed seat-MPC problem, as a CasADi Function.

The problem is :func:`ride_opt.control.mpc.problem.transcribe`'s least-squares form
``min ||R(y, p)||^2 + q' y`` s.t. ``l_g <= g(y, p) <= u_g``, ``l_y <= y <= u_y`` (thesis eq. E.8-E.13;
weighted: eq. 5.29-5.30, E.31-E.43).  The QP of each iteration uses ``H = 2 J_R' J_R`` (positive
semi-definite by construction, where the exact Hessian is indefinite because of the bilinear ``c v``
term) with the exact gradient ``2 J_R' R + q`` and constraint Jacobian, so a fixed point of the
iteration (zero step) is a KKT point of the NLP itself: it converges to IPOPT's optimum, at a linear
rate.  A tiny multiple of the identity is added to ``H`` (``hessian_reg``): it makes the QP strictly
convex in the slack and terminal-state directions and changes the step, never the fixed point.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from ride_opt.control.mpc.problem import Transcription

__all__ = ["sqp_iteration_function", "QP_OPTIONS"]

#: qrqp options: quiet, failures reported through the iterate (see the step Function)
QP_OPTIONS = {"print_iter": False, "print_header": False, "print_info": False,
              "error_on_fail": False, "max_iter": 200}


def _viol(val, lo, hi):
    """Largest bound violation of ``lo <= val <= hi`` (0 if none); infinite bounds ignored."""
    parts = []
    lo_f, hi_f = np.isfinite(lo), np.isfinite(hi)
    if lo_f.any():
        idx = np.flatnonzero(lo_f)
        parts.append(ca.mmax(ca.DM(lo[idx]) - val[idx.tolist()]))
    if hi_f.any():
        idx = np.flatnonzero(hi_f)
        parts.append(ca.mmax(val[idx.tolist()] - ca.DM(hi[idx])))
    out = 0
    for e in parts:
        out = ca.fmax(out, e)
    return out


def lin_merit_fn(prob: Transcription, name: str) -> ca.Function:
    """``(y, p, mu) -> J(y) + mu * viol(y)`` (exact-penalty merit)."""
    mu = ca.SX.sym("mu")
    viol = ca.fmax(_viol(prob.g, prob.lbg, prob.ubg), _viol(prob.y, prob.lby, prob.uby))
    cost = ca.sumsqr(prob.R) + ca.dot(ca.DM(prob.q), prob.y)
    return ca.Function(name + "_merit", [prob.y, prob.p, mu], [cost + mu * viol])


def _line_search(prob, merit, Y, P, d, grad, cost0, viol0, lam_x, lam_a, n_trials, armijo, full_below, name,
                 proj=None):
    """Step length of the backtracking search (see :func:`sqp_iteration_function`)."""
    mu = 1 + 2 * (ca.norm_1(lam_a) + ca.norm_1(lam_x))
    phi0 = cost0 + mu * viol0
    D = ca.dot(grad, d) - mu * viol0
    a, y_, d_, p_, m_, f0, D_, acc = (ca.MX.sym(nm) if nm in ("a", "m", "f0", "D", "acc") else
                                      ca.MX.sym(nm, prob.n_y if nm in ("y", "d") else prob.n_p)
                                      for nm in ("a", "y", "d", "p", "m", "f0", "D", "acc"))
    ins = [a, y_, d_, p_, m_, f0, D_, acc]
    y_try = y_ + a * d_
    if proj is not None:
        y_try = proj(y_try, p_)
    ok = merit(y_try, p_, m_) <= f0 + armijo * a * D_ + 1e-14 * ca.fabs(f0)
    trial = ca.Function(name + "_ls_try", ins, [ca.if_else(ok, a, 0.5 * a), y_, d_, p_, m_, f0, D_, ok])
    keep = ca.Function(name + "_ls_keep", ins, ins)
    cond = ca.Function.if_else(name + "_ls", keep, trial)
    state = [ca.MX(1.0), Y, d, P, mu, phi0, D, ca.norm_inf(d) <= full_below]
    for _ in range(n_trials):
        state = list(cond(state[7], *state))
    # no trial accepted: the last (shortest) one is taken
    return ca.if_else(state[7], state[0], 2 * state[0])


def _qp_with_retries(prob, qp, H_sp, Jg_sp, qp_check_tol, qp_dual_check_tol, name):
    """``solve(H, g, A, g_val, y, lam_y, lam_g) -> (d, lam_x, lam_a, fail)``: the QP of one SQP iteration,
    checked against its own bounds and optimality, with the retries of :func:`sqp_iteration_function`."""
    Hs, gs, As_, gvs = (ca.MX.sym(nm, sp) for nm, sp in
                        (("h", H_sp), ("g", prob.n_y), ("a", Jg_sp), ("gv", prob.n_g)))
    Ys, LX, LA = ca.MX.sym("y", prob.n_y), ca.MX.sym("lx", prob.n_y), ca.MX.sym("la", prob.n_g)
    qp_in = [Hs, gs, As_, gvs, Ys, LX, LA]
    big = 1e300
    lbd = ca.DM(np.where(np.isfinite(prob.lby), prob.lby, -big)) - Ys
    ubd = ca.DM(np.where(np.isfinite(prob.uby), prob.uby, big)) - Ys

    def qp_call(scale_rows: bool, var_scale: npt.NDArray[np.float64] | None = None, tag: str = "") -> ca.Function:
        # scale_rows: constraint rows normalised to unit Euclidean norm (qrqp can mis-solve degenerate
        # QPs whose stroke rows are ~1e-3 while the bounds are ~1); multipliers scaled back.
        # var_scale: the QP solved in d = S e (S = diag(var_scale)), solution and multipliers mapped back
        if scale_rows and prob.n_g:
            Dr = 1.0 / ca.fmax(ca.sqrt(ca.mtimes(As_ * As_, ca.DM.ones(prob.n_y))), 1e-12)
        else:
            Dr = ca.MX.ones(prob.n_g)
        A_ = ca.mtimes(ca.diag(Dr), As_) if scale_rows else As_
        lbx_, ubx_ = ca.DM(prob.lby) - Ys, ca.DM(prob.uby) - Ys
        if var_scale is None:
            sol = qp(h=Hs, g=gs, a=A_, lbx=lbx_, ubx=ubx_, lba=Dr * (ca.DM(prob.lbg) - gvs),
                     uba=Dr * (ca.DM(prob.ubg) - gvs), x0=ca.DM.zeros(prob.n_y), lam_x0=LX, lam_a0=LA / Dr)
            d, lam_x = sol["x"], sol["lam_x"]
        else:
            Sv = ca.DM(var_scale)
            Sd = ca.diag(Sv)
            sol = qp(h=ca.mtimes(ca.mtimes(Sd, Hs), Sd), g=Sv * gs, a=ca.mtimes(A_, Sd), lbx=lbx_ / Sv,
                     ubx=ubx_ / Sv, lba=Dr * (ca.DM(prob.lbg) - gvs), uba=Dr * (ca.DM(prob.ubg) - gvs),
                     x0=ca.DM.zeros(prob.n_y), lam_x0=LX * Sv, lam_a0=LA / Dr)
            d, lam_x = Sv * sol["x"], sol["lam_x"] / Sv
        sol = {"lam_a": sol["lam_a"], "lam_x": lam_x}
        err = ca.fmax(ca.mmax(lbd - d), ca.mmax(d - ubd))
        if prob.n_g:
            Ad = ca.mtimes(As_, d)
            lba = ca.DM(np.where(np.isfinite(prob.lbg), prob.lbg, -big)) - gvs
            uba = ca.DM(np.where(np.isfinite(prob.ubg), prob.ubg, big)) - gvs
            err = ca.fmax(err, ca.fmax(ca.mmax(lba - Ad), ca.mmax(Ad - uba)))
        # optimality of the QP solution (qrqp can stop "converged" / at max_iter with a primal-feasible
        # but non-optimal point, even d = 0): dual residual and complementarity, relative to ||g||
        lam_a = sol["lam_a"] * Dr
        lam_x = sol["lam_x"]
        res = ca.mtimes(Hs, d) + gs + lam_x
        compl = ca.mmax(ca.fmax(lam_x, 0) * (ubd - d) + ca.fmax(-lam_x, 0) * (d - lbd))
        if prob.n_g:
            res = res + ca.mtimes(As_.T, lam_a)
            compl = ca.fmax(compl, ca.mmax(ca.fmax(lam_a, 0) * (uba - Ad) + ca.fmax(-lam_a, 0) * (Ad - lba)))
        scale = 1 + ca.norm_inf(gs)
        ok = ca.logic_and(err <= qp_check_tol,
                          ca.logic_and(ca.norm_inf(res) <= qp_dual_check_tol * scale,
                                       compl <= qp_dual_check_tol * scale))
        fail_q = ca.logic_not(ok)        # also True for NaN
        return ca.Function(name + ("_qps" if scale_rows else "_qpc") + tag, qp_in,
                           [d, sol["lam_x"], sol["lam_a"] * Dr, fail_q])

    qp_fn, qp_scaled = qp_call(False), qp_call(True)
    # 1) active-set warm start from the last multipliers; if that QP fails: 2), 3) the same QP again
    # from the active set where the failed solve stopped (qrqp ends "converged" when the most violated
    # constraint is already in its active set after a blocked step -- restarted, it refactorises and
    # goes on: measured on the N = 50 gravel run, the restart solves those QPs to round-off); 4) from
    # an empty active set; 5) with rows scaled to unit norm; soft problems also 6), 7) (below)
    zy, zg = ca.MX.zeros(prob.n_y), ca.MX.zeros(prob.n_g)
    Dd, Dl, Da = ca.MX.sym("d", prob.n_y), ca.MX.sym("lx1", prob.n_y), ca.MX.sym("la1", prob.n_g)
    ins2 = qp_in + [Dd, Dl, Da]
    pass_fn = ca.Function(name + "_qp_pass", ins2, [Dd, Dl, Da, ca.MX(0)])
    retry_fns = []
    chain = [("restart", qp_fn, Dl, Da), ("restart2", qp_fn, Dl, Da), ("cold", qp_fn, zy, zg),
             ("scaled", qp_scaled, zy, zg)]
    if prob.soft:
        # 6), 7) soft problems: the slacks rescaled by 10 and by 1/10 (qrqp's success on the L1-slack QP
        # depends on their scale, see SeatMPCProblem.slack_scale), cold
        for fac, tg in ((10.0, "s10"), (0.1, "s01")):
            vs = np.ones(prob.n_y)
            vs[prob.n_y - prob.n_s:] = fac
            chain.append((tg, qp_call(False, vs, "_" + tg), zy, zg))
    for tag, fn, lx0, la0 in chain:
        retry_fns.append(ca.Function.if_else(
            name + "_qp_" + tag, ca.Function(name + "_qp_r" + tag, ins2, fn(Hs, gs, As_, gvs, Ys, lx0, la0)),
            pass_fn))


    def solve(Hm: ca.MX, gm: ca.MX, Am: ca.MX, gv: ca.MX, Y: ca.MX, LY: ca.MX, LG: ca.MX
              ) -> tuple[ca.MX, ca.MX, ca.MX, ca.MX]:
        d, lam_x, lam_a, fail = qp_fn(Hm, gm, Am, gv, Y, LY, LG)
        for fn in retry_fns:
            d, lam_x, lam_a, fail = fn(fail, Hm, gm, Am, gv, Y, LY, LG, d, lam_x, lam_a)
        return d, lam_x, lam_a, fail
    return solve


def sqp_iteration_function(prob: Transcription, hessian_reg: float = 1e-10, qpsol: str = "qrqp",
                           qp_options: dict[str, Any] | None = None, name: str = "sqp_iter", slack_reg: float = 1e-6,
                           qp_check_tol: float = 1e-7, line_search: int = 8, armijo: float = 1e-4,
                           full_step_below: float = 1e-8, project: bool = True,
                           qp_dual_check_tol: float = 1e-6) -> ca.Function:
    """One Gauss-Newton SQP iteration with a full step, as a CasADi Function.

    ``(y, lam_y, lam_g, p) -> (y_next, lam_y_next, lam_g_next, step_inf, viol, cost, qp_fail)``:
    the QP in the step ``d`` (module notes) is solved by the active-set ``qpsol``
    (``qrqp``: dense or sparse, code-generatable), warm started from the multipliers
    (the active set) of the last iteration; ``step_inf = ||d||_inf``, ``viol`` is the
    largest constraint violation at ``y`` (stroke rows scaled by ``z_lim``), ``cost``
    the NLP objective at ``y``.  ``qp_fail`` is 1 when the QP step violates the QP's own
    bounds by more than ``qp_check_tol``, or its KKT residual or complementarity exceeds
    ``qp_dual_check_tol (1 + ||grad||_inf)`` (the active-set solver stopped without a
    solution, e.g. linearised stroke bounds that cannot all be met); ``y`` is then kept.
    The L1 slacks get the curvature ``slack_reg`` (the QP's only flat directions).

    Globalisation: backtracking (``alpha = 1, 1/2, ..., 2^-(line_search-1)``, only the
    trials needed are evaluated) on the exact-penalty merit ``J + mu * viol`` with
    ``mu = 1 + 2 (||lam_g||_1 + ||lam_y||_1)`` and the Armijo condition; without it the
    full-step Gauss-Newton iteration can cycle between two bang-bang damping plans.
    Steps below ``full_step_below`` are taken in full (the merit test is then at
    round-off level).  The step reported is the full QP step ``||d||_inf``.

    ``project`` (stage-wise form, and soft problems): every trial point and the new
    iterate get the states of the forward simulation of their damping sequence and the
    smallest slacks those strokes need (``Transcription.y_sim``), so the dynamics and the
    slack rows hold exactly at every iterate.  The stage-wise QP at a dynamically
    feasible point with the Gauss-Newton Hessian is the condensed QP, solved through
    its banded sparse form: the iteration is the condensed one (same iterates), at the
    stage-wise QP's cost, and the merit sees no second-order dynamics violation (which
    otherwise rejects nearly every full step once the multipliers are large: the
    Maratos effect of the L1-slack problem).

    Also returned: ``pred = -(grad' d + d' H d / 2)``, the decrease of the QP model
    (the convergence test of the caller: at a KKT point it is zero, and it measures the
    distance to optimality in the cost's own units, also along the flat directions in
    which ``||d||`` converges slowly and means nothing for the cost).
    """
    y, p = prob.y, prob.p
    JR = ca.jacobian(prob.R, y)
    reg = np.full(prob.n_y, hessian_reg)
    if prob.soft:
        reg[prob.n_y - prob.n_s:] = slack_reg
    H = 2 * ca.mtimes(JR.T, JR) + ca.diag(ca.DM(reg))
    H = ca.triu(H) + ca.triu(H, False).T  # exact symmetry of the sparsity
    grad = 2 * ca.mtimes(JR.T, prob.R) + ca.DM(prob.q)
    Jg = ca.jacobian(prob.g, y)
    viol = ca.fmax(_viol(prob.g, prob.lbg, prob.ubg), _viol(y, prob.lby, prob.uby))
    cost = ca.sumsqr(prob.R) + ca.dot(ca.DM(prob.q), y)
    lin = ca.Function(name + "_lin", [y, p], [H, grad, Jg, prob.g, viol, cost])
    opts = dict(QP_OPTIONS, **(qp_options or {}))
    qp = ca.conic(name + "_qp", qpsol, {"h": H.sparsity(), "a": Jg.sparsity()}, opts)

    qp_solve = _qp_with_retries(prob, qp, H.sparsity(), Jg.sparsity(), qp_check_tol, qp_dual_check_tol, name)
    Y = ca.MX.sym("y", prob.n_y)
    LY = ca.MX.sym("lam_y", prob.n_y)
    LG = ca.MX.sym("lam_g", prob.n_g)
    P = ca.MX.sym("p", prob.n_p)
    Hm, gm, Am, gv, vm, cm = lin(Y, P)
    d, lam_x, lam_a, fail = qp_solve(Hm, gm, Am, gv, Y, LY, LG)
    sol = {"lam_x": lam_x, "lam_a": lam_a}
    proj = None
    if project and (prob.form != "condensed" or prob.soft):
        proj = ca.Function(name + "_proj", [prob.y, prob.p], [prob.y_sim])
    alpha = _line_search(prob, lin_merit_fn(prob, name), Y, P, d, gm, cm, vm, lam_x, lam_a, line_search, armijo,
                         full_step_below, name, proj)
    y_new = Y + alpha * d
    if proj is not None:
        y_new = proj(y_new, P)
    y_next = ca.if_else(fail, Y, y_new)
    step = ca.if_else(fail, np.inf, ca.norm_inf(d))
    pred = ca.if_else(fail, np.inf, -(ca.dot(gm, d) + 0.5 * ca.bilin(Hm, d, d)))
    return ca.Function(name, [Y, LY, LG, P], [y_next, ca.if_else(fail, LY, sol["lam_x"]),
                                              ca.if_else(fail, LG, sol["lam_a"]), step, vm, cm, fail, pred],
                       ["y", "lam_y", "lam_g", "p"], ["y_next", "lam_y_next", "lam_g_next", "step_inf", "viol",
                                                      "cost", "qp_fail", "pred"])
