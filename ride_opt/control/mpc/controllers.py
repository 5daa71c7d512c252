"""Model predictive seat control with exact excitation preview (thesis §5.9, app. E).

The optimal control problem solved at every control step (eq. 5.22-5.30, E.8-E.13):

.. math::

    \\min_{c_0..c_{N-1}} \\; J = \\sum_{i=0}^{N-1} a_s(i)^2
        + \\rho_{\\Delta} \\sum_{i=0}^{N-1} (u_i - u_{i-1})^2

    x_{i+1} = \\Phi(c_i) x_i + \\Gamma(c_i) w_i  \\quad (E.8, exact ZOH with c held)

    a_s(i) = -(k z_i + c_i v_i) / m          \\quad (E.5-E.6)

    c_{min} \\le c_i \\le c_{max}              \\quad (E.11, by construction)

    |z_i| \\le z_{lim}, \\; i = 1..N            \\quad (E.12)

with the state ``x = [z_rel, v_rel]``, the previewed base acceleration ``w_i``
(exact preview, §5.9), the normalised damping ``u_i = (c_i - c_min)/(c_max - c_min)``
and ``u_{-1}`` the damping applied at the previous step.

Reformulation (see :mod:`ride_opt` README): the thesis optimised the *force* ``u``
under the non-smooth dissipativity constraints E.11 (absolute values and sign
functions) with ``fmincon``.  Taking the damping coefficient ``c`` itself as the
decision with simple bounds ``[c_min, c_max]`` makes every admissible force
``k z + c v`` satisfy all three lines of E.11 by construction, and the NLP becomes
smooth (bilinear in ``c`` and the state), which IPOPT solves reliably.

The regularisation ``rho_delta`` (default 1e-4, in (m/s^2)^2 per unit of the
normalised damping step) only removes the flat directions that appear when a
predicted stroke rate is ~0 (then ``a_s`` does not depend on ``c_i``); it changes the
optimal cost by far less than 1 %.

Weighted MPC (eq. 5.29-5.30, E.31-E.43): the ISO 2631-1 ``W_k`` filter is
discretised by ZOH at ``dt`` and appended to the prediction model; its state is
carried over from the past (not reset to zero as in E.34), and the cost becomes
``sum_{i=1}^{N} a_w(i)^2``.  At ``dt = 0.01 s`` the Nyquist frequency (50 Hz) lies
below the 100 Hz band limit of ``W_k``; that low-pass factor is dropped (it is ~1
below 30 Hz), which leaves a strictly proper 6th-order filter.

Infeasible states (fallback).  When the hard bound E.12 cannot be met (e.g. the
stroke is already beyond ``z_lim`` and moving outwards) the controller does not
crash.  It first checks the one-step reachability of the bound (``z_1`` is
monotone in ``c_0``, so evaluating ``c_min`` and ``c_max`` decides it); if the bound
is unreachable, or IPOPT reports infeasibility / no convergence on the hard
problem, it solves the *exact-penalty* problem: ``|z_i| / z_lim <= 1 + s_i``,
``s_i >= 0`` and ``slack_weight * sum s_i`` added to the cost (an L1 penalty, exact
for a weight above the largest multiplier, so it returns the hard solution
whenever one exists).  Should that also fail, the documented *safe law* is applied:
``c_max`` when the stroke is within 80 % of ``z_lim`` (stop the motion), otherwise
``c_passive``.  Every case is counted in :meth:`NMPCController.diagnostics`.

Speed (see ``benchmarks/bench_mpc.py`` and the README for the figures): the NLP is
built once as an ``nlpsol`` Function (``expand=True``), in the multiple-shooting form
by default (the condensed/single-shooting form is selectable), with the state, preview, previous damping (and ``W_k``
state) as parameters; the call arguments are pre-allocated; IPOPT is warm started
from the shifted previous primal *and* dual solution (``warm_start_init_point``).
"""

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.linalg  # noqa: F401
import scipy.signal

from ride_opt import validation as val
from ride_opt.control.base import PreviewSeatController, StepTimer
from ride_opt.errors import ParameterError
from ride_opt.models.seat import seat_discrete_function

__all__ = ["NMPCController", "WeightedNMPCController", "MPCSolution", "wk_state_space",
           "wk_discrete", "build_seat_nlp", "IPOPT_OPTIONS", "SUCCESS_STATUSES"]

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

_SAFE_FRACTION = 0.8


# ---------------------------------------------------------------------------
# W_k weighting (ISO 2631-1) -- private until ride_opt.comfort is available
# ---------------------------------------------------------------------------

def _wk_private_tf(band_limit=False):
    """ISO 2631-1 W_k as (num, den) polynomials in s (Hz parameters from DESIGN.md)."""
    w = {k: 2 * np.pi * f for k, f in dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, f5=2.37, f6=3.35).items()}
    q1, q4, q5, q6 = 1 / np.sqrt(2), 0.63, 0.91, 0.91
    num = np.array([1.0, 0.0, 0.0])                       # high-pass H_h = s^2/(s^2 + w1/Q1 s + w1^2)
    den = np.array([1.0, w["f1"] / q1, w["f1"] ** 2])
    if band_limit:                                          # low-pass H_l
        num = np.polymul(num, [w["f2"] ** 2])
        den = np.polymul(den, [1.0, w["f2"] / q1, w["f2"] ** 2])
    # acceleration-velocity transition H_t = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
    num = np.polymul(num, [1.0 / w["f3"], 1.0])
    den = np.polymul(den, [1.0 / w["f4"] ** 2, 1.0 / (q4 * w["f4"]), 1.0])
    # upward step H_s = (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2
    num = np.polymul(num, np.array([1.0 / w["f5"] ** 2, 1.0 / (q5 * w["f5"]), 1.0]) * (w["f5"] / w["f6"]) ** 2)
    den = np.polymul(den, [1.0 / w["f6"] ** 2, 1.0 / (q6 * w["f6"]), 1.0])
    return num / den[0], den / den[0]


def wk_state_space(band_limit=False):
    """Continuous ISO 2631-1 ``W_k`` state space ``(A, B, C, D)`` (eq. 5.30, E.32).

    Uses :func:`ride_opt.comfort.weighting_state_space` when that module provides it
    and ``band_limit`` is True; otherwise builds the filter from the ISO 2631-1
    parameters (f1 0.4, f2 100, f3 = f4 = 12.5, Q4 0.63, f5 2.37, Q5 0.91, f6 3.35,
    Q6 0.91 Hz).  With ``band_limit=False`` the 100 Hz low-pass is dropped (needed at
    ``dt = 0.01 s``, whose Nyquist frequency is 50 Hz).
    """
    if band_limit:
        try:
            from ride_opt.comfort import weighting_state_space
            return tuple(np.asarray(m, dtype=float) for m in weighting_state_space("Wk"))
        except (ImportError, AttributeError):
            pass
    num, den = _wk_private_tf(band_limit)
    A, B, C, D = scipy.signal.tf2ss(num, den)
    return A, B, C, D


def wk_discrete(dt, method="zoh"):
    """Discrete ``W_k`` (no 100 Hz low-pass) at step ``dt``: ``(Ad, Bd, Cd, Dd)`` (eq. E.33)."""
    A, B, C, D = wk_state_space(band_limit=False)
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, C, D), dt, method=method)
    return Ad, Bd, Cd, Dd



# ---------------------------------------------------------------------------
# Exact ZOH step of the seat with c held (closed form, cheap to differentiate)
# ---------------------------------------------------------------------------

def _series_terms(x_max):
    """Terms of the cosh/sinh series in ``q h^2`` needed for 1e-17 at ``|q h^2| <= x_max``."""
    from math import factorial
    n = 1
    while x_max**n / factorial(2 * n) > 1e-17 and n < 40:
        n += 1
    return n + 1


def seat_zoh_step_expr(x, c, w, seat, dt, c_max=None):
    """Exact ZOH step ``x_next = Phi(c) x + Gamma(c) w`` as a CasADi expression (eq. E.8).

    Same map as :func:`ride_opt.models.seat.seat_discrete_function` (tested to 1e-13),
    but in closed form via Cayley-Hamilton, which is ~10x cheaper to evaluate and
    differentiate inside the NLP.  With ``A(c) = [[0, 1], [-k/m, -c/m]]``,
    ``alpha = -c/(2m)``, ``q = alpha^2 - k/m``:

    ``exp(A h) = e^{alpha h} [C(q) I + S(q) (A - alpha I)]``,
    ``C = cosh(sqrt(q) h) = sum q^n h^{2n}/(2n)!``,
    ``S = sinh(sqrt(q) h)/sqrt(q) = sum q^n h^{2n+1}/(2n+1)!``

    (entire in ``q``, so no case split at critical damping), and
    ``Gamma = A^{-1} (exp(A h) - I) [0, -1]'`` with ``exp(A h) - I`` formed with
    ``expm1`` to keep full precision.
    """
    m, k, h = seat.mass_kg, seat.k_N_per_m, float(dt)
    c_hi = max(float(c_max) if c_max is not None else 0.0, seat.c_max, 2 * np.sqrt(k * m))
    x_max = max(abs((c_hi / (2 * m)) ** 2 - k / m), k / m) * h * h
    n_terms = _series_terms(x_max)
    alpha = -c / (2 * m)
    q = alpha * alpha - k / m
    qh2 = q * h * h
    from math import factorial
    Cm1 = 0      # C - 1
    S = 0
    term = 1
    for n in range(n_terms):
        if n > 0:
            term = term * qh2
            Cm1 = Cm1 + term / factorial(2 * n)
        S = S + term * h / factorial(2 * n + 1)
    e = ca.exp(alpha * h)
    em1 = ca.expm1(alpha * h)
    # Phi - I = (e C - 1) I + e S (A - alpha I)
    eCm1 = em1 * (1 + Cm1) + Cm1
    a11, a12, a21, a22 = -alpha, 1.0, -k / m, -c / m - alpha
    P11 = eCm1 + e * S * a11
    P12 = e * S * a12
    P21 = e * S * a21
    P22 = eCm1 + e * S * a22
    # Gamma = A^{-1} (Phi - I) [0, -1]^T,  A^{-1} = (m/k) [[-c/m, -1], [k/m, 0]]
    g1 = -(m / k) * (-(c / m) * P12 - P22)
    g2 = -(m / k) * ((k / m) * P12)
    z_next = x[0] + P11 * x[0] + P12 * x[1] + g1 * w
    v_next = x[1] + P21 * x[0] + P22 * x[1] + g2 * w
    return ca.vertcat(z_next, v_next)


def seat_zoh_step_function(seat, dt, c_max=None):
    """:func:`seat_zoh_step_expr` wrapped as ``F(x[2], c, w) -> x_next`` (SX)."""
    x = ca.SX.sym("x", 2)
    c = ca.SX.sym("c")
    w = ca.SX.sym("w")
    return ca.Function("seat_zoh_step", [x, c, w], [seat_zoh_step_expr(x, c, w, seat, dt, c_max)],
                       ["x", "c", "w"], ["x_next"])

# ---------------------------------------------------------------------------
# NLP construction
# ---------------------------------------------------------------------------

def free_response_energy(A, C, doublings=40):
    """``P = sum_{k>=1} (A^k)' C' C A^k``: energy of the output's free response from a state.

    Solved by Smith's doubling iteration (``P <- P + M' P M``, ``M <- M^2``), which stays
    accurate for the slow poles of the 0.4 Hz band limit where a Kronecker solve of the
    discrete Lyapunov equation is ill-conditioned; 40 doublings cover 2^40 steps.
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


# ---------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------

@dataclass
class MPCSolution:
    """One MPC solve.

    Attributes
    ----------
    c : ndarray
        Optimal damping sequence ``c_0..c_{N-1}``, N s/m.
    cost : float
        Optimal cost ``J`` (eq. E.9 / E.31 plus the regularisation).
    status : str
        IPOPT return status, or ``"safe_law"``.
    iterations : int
        IPOPT iterations (summed over hard and fallback solves).
    soft : bool
        True if the exact-penalty fallback produced the solution.
    solve_s : float
        Wall time of the solve, s.
    """

    c: np.ndarray
    cost: float
    status: str
    iterations: int
    soft: bool = False
    solve_s: float = 0.0

    @property
    def success(self):
        return self.status in SUCCESS_STATUSES

    def to_dict(self):
        return {"c": self.c.tolist(), "cost": self.cost, "status": self.status,
                "iterations": self.iterations, "soft": self.soft, "solve_s": self.solve_s}


@dataclass
class _Counters:
    solves: int = 0
    iterations: list = field(default_factory=list)
    statuses: dict = field(default_factory=dict)
    fallbacks: int = 0            # exact-penalty (soft) solves
    precheck_infeasible: int = 0  # bound unreachable in one step -> straight to soft
    infeasible: int = 0           # IPOPT reported infeasibility on the hard problem
    max_iter: int = 0             # IPOPT stopped on max_iter (hard or soft)
    failures: int = 0             # other IPOPT failures
    safe_law: int = 0             # safe law applied

    def count_status(self, status):
        self.statuses[status] = self.statuses.get(status, 0) + 1
        if status == "Infeasible_Problem_Detected":
            self.infeasible += 1
        elif status == "Maximum_Iterations_Exceeded":
            self.max_iter += 1
        elif status not in SUCCESS_STATUSES:
            self.failures += 1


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


class NMPCController(PreviewSeatController):
    """Nonlinear MPC of the semi-active seat damper with exact preview (§5.9, app. E).

    Parameters
    ----------
    horizon : int
        Prediction/preview steps ``N`` (Table 5.3: 0.1 s preview -> 10 at 0.01 s).
    dt : float
        Control step, s (Table 5.3: 0.01 s).
    z_lim : float
        Stroke bound of E.12, m.  The thesis does not print it; default 0.07 m keeps
        a 5 mm margin to the bump stops at 7.5 cm (Fig. B.2), for the transition of
        the stop curve and the plant/model mismatch.
    seat : SeatParameters, optional
    limits : DamperLimits, optional
        Default: the seat's ``c_min, c_max, c_passive`` (eq. 5.17-5.19).
    formulation : {"multiple_shooting", "condensed"}
        Multiple shooting (default) scales best with ``N`` (sparse Hessian); the
        condensed form is as fast at ``N = 10`` (see the benchmark table).
    warm_start : {True, "primal", False}
        True: shifted previous primal *and* dual solution with
        ``warm_start_init_point``; ``"primal"``: shifted primal only; False: the
        constant-damping initial guess of eq. E.44 every step.
    ipopt_options : dict, optional
        Overrides of :data:`IPOPT_OPTIONS` (keys without the ``ipopt.`` prefix).
    rate_weight, slack_weight : float
        See the module notes.
    weighted : bool
        Weighted cost (eq. 5.29); use :class:`WeightedNMPCController` instead.

    Notes
    -----
    ``step`` builds the parameter vector ``[z, v, w_0..w_{N-1}, u_prev, x_a]`` from the
    measurement (stroke, stroke rate, preview) and applies ``c_0``.
    """

    name = "nmpc"

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None,
                 formulation="multiple_shooting", warm_start=True, ipopt_options=None,
                 rate_weight=1e-4, slack_weight=1e4, weighted=False, terminal_weight=0.0):
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits)
        self.terminal_weight = val.non_negative("terminal_weight", terminal_weight)
        val.one_of("formulation", formulation, ("condensed", "multiple_shooting"))
        self.formulation = formulation
        if warm_start not in (True, False, "primal"):
            raise ParameterError("warm_start", warm_start, "True, False or 'primal'")
        self.warm_start = warm_start
        self.rate_weight = val.non_negative("rate_weight", rate_weight)
        self.slack_weight = val.positive("slack_weight", slack_weight)
        self.weighted = bool(weighted)
        opts = dict(IPOPT_OPTIONS)
        if ipopt_options:
            if not isinstance(ipopt_options, dict):
                raise ParameterError("ipopt_options", ipopt_options, "a dict of IPOPT options")
            opts.update(ipopt_options)
        self.ipopt_options = opts
        kw = dict(horizon=self.horizon, dt=self.dt, seat=self.seat, limits=self.limits, z_lim=self.z_lim,
                  weighted=self.weighted, formulation=formulation, rate_weight=self.rate_weight,
                  slack_weight=self.slack_weight, terminal_weight=self.terminal_weight)
        hard = build_seat_nlp(soft=False, **kw)
        soft = build_seat_nlp(soft=True, **kw)
        base = {"expand": True, "print_time": False, "error_on_fail": False}
        cold_opts = dict(base, ipopt=dict(opts))
        warm_opts = dict(base, ipopt=dict(opts, **IPOPT_WARM_OPTIONS))
        for key in ("warm_start_init_point", "mu_init"):
            if key in opts:           # an explicit user choice wins
                warm_opts["ipopt"][key] = opts[key]
        self._cold = _IpoptProblem(hard, cold_opts, "nmpc_cold")
        self._warm = _IpoptProblem(hard, warm_opts, "nmpc_warm") if warm_start is True else None
        self._soft = _IpoptProblem(soft, cold_opts, "nmpc_soft")
        self._step_fn = seat_discrete_function(self.seat, self.dt)
        # Phi, Gamma at c_min and c_max for the one-step reachability test
        self._edge_maps = []
        for c in (self.limits.c_min, self.limits.c_max):
            E = np.column_stack([np.array(self._step_fn(e, c, 0.0)).ravel() for e in ([1, 0], [0, 1])])
            G = np.array(self._step_fn([0, 0], c, 1.0)).ravel()
            self._edge_maps.append((E[0], G[0]))
        self._span = self.limits.c_max - self.limits.c_min
        if self.weighted:
            self._Aw, self._Bw, self._Cw, _ = wk_discrete(self.dt)
            self._nw = self._Aw.shape[0]
        else:
            self._nw = 0
        self.reset()

    # -- state -------------------------------------------------------------------------
    def reset(self):
        """Forget the warm start, the W_k filter state and the statistics."""
        self._prev = None            # (x_opt, lam_x, lam_g) of the last hard solve
        self._u_prev = (self.limits.c_passive - self.limits.c_min) / self._span if self._span > 0 else 0.0
        self._xa = np.zeros(self._nw)
        self._last_meas = None
        self._last_c = None
        self.counters = _Counters()
        self.timer = StepTimer()
        self.last_solution = None

    def diagnostics(self):
        """Run statistics: solves, IPOPT iterations, statuses, fallbacks, solve times (ms)."""
        cnt = self.counters
        it = np.asarray(cnt.iterations) if cnt.iterations else np.zeros(1)
        out = {
            "controller": self.name, "horizon": self.horizon, "formulation": self.formulation,
            "warm_start": self.warm_start, "solves": cnt.solves,
            "iterations_total": int(it.sum()), "iterations_mean": float(it.mean()),
            "iterations_median": float(np.median(it)), "iterations_max": int(it.max()),
            "statuses": dict(cnt.statuses), "fallbacks": cnt.fallbacks,
            "precheck_infeasible": cnt.precheck_infeasible, "infeasible": cnt.infeasible,
            "max_iter": cnt.max_iter, "failures": cnt.failures, "safe_law": cnt.safe_law,
        }
        out.update({f"solve_{k}": v for k, v in self.timer.summary().items()})
        return out

    # -- solving ---------------------------------------------------------------------
    def _u_to_c(self, u):
        return self.limits.c_min + self._span * np.clip(np.asarray(u, dtype=float), 0.0, 1.0)

    def _params(self, x0, preview, u_prev, xa0):
        w = self.padded_preview(preview)
        return np.concatenate([np.asarray(x0, dtype=float).ravel(), w, [u_prev], xa0])

    def _one_step_reachable(self, x0, w0):
        """E.12 at i = 1 is reachable iff it holds for c_min or c_max (z_1 is monotone in c_0)."""
        zl = self.z_lim
        zs = [float(row @ x0 + g * w0) for row, g in self._edge_maps]
        lo, hi = min(zs), max(zs)
        return hi >= -zl and lo <= zl

    def _initial_guess(self, problem, x0, p):
        """Shifted previous solution (primal and dual), or the E.44-like constant-c guess."""
        b = problem.built
        if self.warm_start and self._prev is not None:
            xo, lx, lg = self._prev
            N = self.horizon
            if b["formulation"] == "multiple_shooting":
                blk = 3
                xg = np.concatenate([xo[blk:], xo[-blk:]])
                lxg = np.concatenate([lx[blk:], lx[-blk:]])
                lgg = np.concatenate([lg[2:], lg[-2:]])
            else:
                xg = np.concatenate([xo[1:N], xo[N - 1:N]])
                lxg = np.concatenate([lx[1:N], lx[N - 1:N]])
                lgg = np.concatenate([lg[1:N], lg[N - 1:N]])
            if problem is not self._warm:
                return xg, None, None
            return xg, lxg, lgg
        xg = np.zeros(b["n_x"])
        xg[b["u_index"]] = self._u_prev
        if b["formulation"] == "multiple_shooting":
            # propagate the states with the constant guess so that the dynamics hold
            x = np.asarray(x0, dtype=float)
            c = float(self._u_to_c(self._u_prev))
            for i in range(self.horizon):
                x = np.array(self._step_fn(x, c, p[2 + i])).ravel()
                xg[b["z_index"][i]:b["z_index"][i] + 2] = x
        return xg, None, None

    def solve(self, x0, preview, c_prev=None, xa0=None):
        """Solve the MPC NLP once from state ``x0 = (stroke, stroke_rate)``.

        Parameters
        ----------
        x0 : (float, float)
            Current stroke (m) and stroke rate (m/s).
        preview : array_like
            Base acceleration at the current and next ``N-1`` steps, m/s^2.
        c_prev : float, optional
            Damping applied at the previous step (regularisation, initial guess).
        xa0 : array_like, optional
            ``W_k`` filter state (weighted MPC only); zeros if omitted.

        Returns
        -------
        MPCSolution
        """
        t0 = time.perf_counter()
        if c_prev is not None:
            self._u_prev = float(np.clip((c_prev - self.limits.c_min) / self._span, 0, 1)) if self._span > 0 else 0.0
        xa0 = np.zeros(self._nw) if xa0 is None else np.asarray(xa0, dtype=float).ravel()
        x0 = np.asarray(x0, dtype=float).ravel()
        p = self._params(x0, preview, self._u_prev, xa0)
        cnt = self.counters
        cnt.solves += 1
        iters = 0
        sol = None
        if self._one_step_reachable(x0, p[2]):
            problem = self._warm if (self._warm is not None and self._prev is not None) else self._cold
            xg, lxg, lgg = self._initial_guess(problem, x0, p)
            res, status, it = problem.solve(xg, p, lxg, lgg)
            iters += it
            cnt.count_status(status)
            if status in SUCCESS_STATUSES:
                xo = np.array(res["x"]).ravel()
                self._prev = (xo, np.array(res["lam_x"]).ravel(), np.array(res["lam_g"]).ravel())
                sol = MPCSolution(self._u_to_c(xo[problem.built["u_index"]]), float(res["f"]), status, iters)
        else:
            cnt.precheck_infeasible += 1
        if sol is None:
            # exact-penalty fallback (module notes)
            cnt.fallbacks += 1
            self._prev = None
            b = self._soft.built
            xg = np.zeros(b["n_x"])
            xg[b["u_index"]] = self._u_prev
            if b["formulation"] == "multiple_shooting":
                xg = self._initial_guess(self._cold, x0, p)[0]
                xg = np.concatenate([xg, np.zeros(self.horizon)])
            res, status, it = self._soft.solve(xg, p)
            iters += it
            cnt.count_status(status)
            if status in SUCCESS_STATUSES:
                xo = np.array(res["x"]).ravel()
                sol = MPCSolution(self._u_to_c(xo[b["u_index"]]), float(res["f"]), status, iters, soft=True)
            else:
                cnt.safe_law += 1
                c_safe = self.limits.c_max if abs(x0[0]) >= _SAFE_FRACTION * self.z_lim else self.limits.c_passive
                sol = MPCSolution(np.full(self.horizon, c_safe), float("nan"), "safe_law:" + status, iters)
        cnt.iterations.append(iters)
        sol.solve_s = time.perf_counter() - t0
        self.last_solution = sol
        return sol

    def step(self, meas):
        """Return ``c_0`` of the MPC solution for this measurement (N s/m)."""
        t0 = time.perf_counter()
        x0 = (meas.stroke, meas.stroke_rate)
        if self.weighted and self._last_meas is not None:
            # advance the W_k state with the acceleration the model applied over the last step
            z, v = self._last_meas
            a_prev = -(self.seat.k_N_per_m * z + self._last_c * v) / self.seat.mass_kg
            self._xa = self._Aw @ self._xa + self._Bw.ravel() * a_prev
        sol = self.solve(x0, meas.preview, xa0=self._xa)
        c0 = float(self.limits.clip(sol.c[0]))
        self._u_prev = (c0 - self.limits.c_min) / self._span if self._span > 0 else 0.0
        self._last_meas = x0
        self._last_c = c0
        self.timer.add(time.perf_counter() - t0)
        return c0


class WeightedNMPCController(NMPCController):
    """MPC on the ``W_k``-weighted seat acceleration (eq. 5.29-5.30, E.31-E.43).

    Same arguments as :class:`NMPCController`; the ZOH-discretised ``W_k`` filter
    (without its 100 Hz band limit, see module notes) is appended to the prediction
    model and the cost is ``sum_{i=1}^{N} a_w(i)^2`` plus, by default, the terminal cost
    ``x_a(N)' P x_a(N)`` (``terminal_weight = 1``): the weighted acceleration that the
    filter state left at the end of the 0.1 s horizon still produces afterwards
    (:func:`free_response_energy`).  W_k's memory (0.4 Hz band limit) is much longer than
    the horizon, and without this term the weighted MPC does worse than the plain one.
    Measured on the full truck, 30 s, seed 0, N = 10 (weighted vertical RMS, g; plain
    NMPC 0.0190 smooth / 0.0501 gravel): ``terminal_weight`` 0 (the thesis' cost
    eq. 5.29): 0.0227 / 0.0630; 1: 0.0188 / 0.0586; 3: 0.0177 / 0.0472; 10: 0.0177 / 0.0419.
    """

    name = "weighted_nmpc"

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None, **kwargs):
        kwargs["weighted"] = True
        kwargs.setdefault("terminal_weight", 1.0)
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits, **kwargs)
