"""The seat-MPC NLP (thesis eq. E.8-E.13, E.31-E.43) built once as a CasADi ``nlpsol`` with IPOPT, the default
IPOPT options, and the free-response energy used as terminal cost of the weighted MPC.
"""

import casadi as ca
import numpy as np

from ride_opt.control.mpc.seat_step import seat_zoh_step_function, wk_discrete

__all__ = ["SUCCESS_STATUSES", "IPOPT_OPTIONS", "IPOPT_WARM_OPTIONS", "free_response_energy", "build_seat_nlp"]


#: IPOPT return statuses accepted as a solution
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

#: Default IPOPT options (chosen by the measurements in benchmarks/bench_mpc.py)
IPOPT_OPTIONS = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-6,
    "acceptable_tol": 1e-4,
    "acceptable_iter": 5,
    "max_iter": 50,
    "hessian_approximation": "exact",
    "mu_strategy": "adaptive",
}

#: Options added when warm starting (primal + dual) from the shifted previous solution
IPOPT_WARM_OPTIONS = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-6,
    "warm_start_bound_frac": 1e-6,
    "warm_start_slack_bound_push": 1e-6,
    "warm_start_slack_bound_frac": 1e-6,
    "warm_start_mult_bound_push": 1e-6,
    "mu_init": 1e-4,
}


def free_response_energy(A, C, doublings=40):
    """``P = sum_{k>=1} (A^k)' C' C A^k``: energy of the output's free response from a state.

    Solved by Smith's doubling iteration (``P <- P + M' P M``, ``M <- M^2``), which stays
    accurate for the slow poles of the 0.4 Hz band limit where a Kronecker solve of the
    discrete Lyapunov equation is ill-conditioned; 40 doublings cover 2^40 steps.
    ``scipy.linalg.solve_discrete_lyapunov(A', A' C' C A)`` solves the same equation: its
    ``direct`` method agrees to ~2e-13 (relative to max |P|) for the W_k filter at 0.01 s but
    warns of an ill-conditioned system (rcond ~ 3e-21), ``bilinear`` to ~7e-11
    (``tests/test_mpc.py``); the doubling stays, warning-free, and keeps the MPC results to the
    last digit.
    """
    A = np.asarray(A, dtype=float)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    P = A.T @ C.T @ C @ A
    M = A.copy()
    for _ in range(doublings):
        P = P + M.T @ P @ M
        M = M @ M
        if np.max(np.abs(M)) < 1e-300:
            break
    return 0.5 * (P + P.T)


def build_seat_nlp(horizon, dt, seat, limits, z_lim, weighted=False, soft=False,
                   formulation="condensed", rate_weight=1e-4, slack_weight=1e4, terminal_weight=0.0):
    """Build the MPC NLP of eq. E.8-E.13 (and E.31-E.43 if ``weighted``) symbolically.

    Parameters
    ----------
    horizon : int
        Prediction = preview horizon ``N`` (Table 5.3: 0.1 s = 10 steps at 0.01 s).
    dt : float
        Control step, s.
    seat : SeatParameters
    limits : DamperLimits
    z_lim : float
        Stroke bound of E.12, m.
    weighted : bool
        Cost on the ``W_k``-weighted acceleration (eq. 5.29, E.31).
    soft : bool
        Exact-penalty (L1 slack) version of E.12, used as fallback.
    formulation : {"condensed", "multiple_shooting"}
        Condensed: decisions ``u`` only, states eliminated by the exact ZOH map
        (E.14); multiple shooting: states are decisions with equality constraints.
    rate_weight, slack_weight : float
        Regularisation of damping steps and L1 penalty weight (see module notes).
    terminal_weight : float
        Weighted MPC only: weight of the terminal cost ``x_a' P x_a`` on the W_k filter
        state at the end of the horizon, with ``P`` the energy of the filter's free
        response (``P = sum_k (A^k)' C' C A^k``, a discrete Lyapunov equation): the
        weighted acceleration that the decisions in the horizon cause *after* it.
        0 (default) is the thesis' cost (eq. 5.29).

    Returns
    -------
    dict
        ``nlp`` (x, p, f, g), bounds ``lbx, ubx, lbg, ubg`` (numpy), and the layout
        ``n_x, n_g, n_p, u_index, z_index`` (indices of ``u_i`` in x and of the stroke
        constraints/variables ``z_1..z_N``), ``nw`` (W_k states).
    """
    N = int(horizon)
    m, k = seat.mass_kg, seat.k_N_per_m
    c_min, c_max = limits.c_min, limits.c_max
    span = c_max - c_min
    step = seat_zoh_step_function(seat, dt, c_max)
    if weighted:
        Aw, Bw, Cw, Dw = wk_discrete(dt)
        nw = Aw.shape[0]
        Aw, Bw, Cw, Dw = (ca.DM(M) for M in (Aw, Bw, Cw, Dw))
    else:
        nw = 0

    x0 = ca.SX.sym("x0", 2)
    wprev = ca.SX.sym("w", N)
    u_prev = ca.SX.sym("u_prev")
    xa0 = ca.SX.sym("xa0", nw)
    p = ca.vertcat(x0, wprev, u_prev, xa0)

    u = ca.SX.sym("u", N)
    s = ca.SX.sym("s", N) if soft else ca.SX.sym("s", 0)
    c = c_min + span * u

    J = 0
    g_dyn, z_pred = [], []
    ms_vars = []
    x = x0
    xa = xa0
    for i in range(N):
        a_i = -(k * x[0] + c[i] * x[1]) / m
        if weighted:
            a_w_next_x = Aw @ xa + Bw * a_i
            if float(ca.norm_inf(Dw)) > 0:
                J += ca.sumsqr(Cw @ xa + Dw * a_i) if i > 0 else 0
            xa = a_w_next_x
            J += ca.sumsqr(Cw @ xa)        # a_w(i+1) = C x_a(i+1) (D = 0 for the ZOH W_k)
        else:
            J += a_i**2
        du = u[i] - (u_prev if i == 0 else u[i - 1])
        J += rate_weight * du**2
        x_next = step(x, c[i], wprev[i])
        if formulation == "multiple_shooting":
            xs = ca.SX.sym(f"x{i + 1}", 2)
            ms_vars.append(xs)
            g_dyn.append(xs - x_next)
            x = xs
        else:
            x = x_next
        z_pred.append(x[0] / z_lim)
    z_pred = ca.vertcat(*z_pred)

    if weighted and terminal_weight > 0:
        J += terminal_weight * ca.bilin(ca.DM(free_response_energy(np.array(Aw), np.array(Cw))), xa, xa)
    if soft:
        J += slack_weight * ca.sum1(s)

    if formulation == "multiple_shooting":
        # stage order: u_0, x_1, u_1, x_2, ...
        parts = []
        for i in range(N):
            parts += [u[i], ms_vars[i]]
        xvar = ca.vertcat(*parts, s)
        n_x = xvar.numel()
        u_index = np.arange(N) * 3
        z_index = np.arange(N) * 3 + 1
        lbx = np.full(n_x, -np.inf)
        ubx = np.full(n_x, np.inf)
        lbx[u_index], ubx[u_index] = 0.0, 1.0
        g_parts = [ca.vertcat(*g_dyn)]
        lbg = [np.zeros(2 * N)]
        ubg = [np.zeros(2 * N)]
        if soft:
            lbx[3 * N:], ubx[3 * N:] = 0.0, np.inf
            g_parts += [z_pred + s, z_pred - s]
            lbg += [np.full(N, -1.0), np.full(N, -np.inf)]
            ubg += [np.full(N, np.inf), np.full(N, 1.0)]
        else:
            lbx[z_index], ubx[z_index] = -z_lim, z_lim
        g = ca.vertcat(*g_parts)
        z_g_index = None
    else:
        xvar = ca.vertcat(u, s)
        n_x = xvar.numel()
        u_index = np.arange(N)
        z_index = None
        lbx = np.concatenate([np.zeros(N), np.zeros(N if soft else 0)])
        ubx = np.concatenate([np.ones(N), np.full(N if soft else 0, np.inf)])
        if soft:
            g = ca.vertcat(z_pred + s, z_pred - s)
            lbg = [np.full(N, -1.0), np.full(N, -np.inf)]
            ubg = [np.full(N, np.inf), np.full(N, 1.0)]
        else:
            g = z_pred
            lbg, ubg = [np.full(N, -1.0)], [np.full(N, 1.0)]
        z_g_index = np.arange(N)
    return {
        "nlp": {"x": xvar, "p": p, "f": J, "g": g},
        "lbx": lbx, "ubx": ubx, "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg),
        "n_x": n_x, "n_g": int(g.numel()), "n_p": int(p.numel()), "nw": nw,
        "u_index": u_index, "z_index": z_index, "z_g_index": z_g_index,
        "formulation": formulation, "soft": soft, "N": N,
    }


class _IpoptProblem:
    """A prebuilt nlpsol with pre-allocated arguments (one per hard/soft/cold variant)."""

    def __init__(self, built, options, name):
        self.built = built
        self.solver = ca.nlpsol(name, "ipopt", built["nlp"], options)
        self.args = {
            "x0": ca.DM.zeros(built["n_x"]), "p": ca.DM.zeros(built["n_p"]),
            "lbx": ca.DM(built["lbx"]), "ubx": ca.DM(built["ubx"]),
            "lbg": ca.DM(built["lbg"]), "ubg": ca.DM(built["ubg"]),
            "lam_x0": ca.DM.zeros(built["n_x"]), "lam_g0": ca.DM.zeros(built["n_g"]),
        }

    def solve(self, x0, p, lam_x0=None, lam_g0=None):
        a = self.args
        a["x0"] = x0
        a["p"] = p
        a["lam_x0"] = lam_x0 if lam_x0 is not None else 0.0 * a["lam_x0"]
        a["lam_g0"] = lam_g0 if lam_g0 is not None else 0.0 * a["lam_g0"]
        res = self.solver(**a)
        st = self.solver.stats()
        return res, st["return_status"], int(st["iter_count"])
