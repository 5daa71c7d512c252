"""Fast QP variant of the seat MPC on OSQP (thesis §5.9, app. E; a Gauss-Newton SQP).

The NLP of :mod:`ride_opt.control.mpc.controllers` (cost E.9 or E.31, exact ZOH dynamics E.8,
damping ``c_i in [c_min, c_max]`` so that E.11 holds by construction, stroke bound
E.12) is bilinear in the damping and the state, so its exact Hessian is indefinite.
This controller solves, every control step, the convex QP of a Gauss-Newton
linearisation about the shifted previous solution ``u_bar`` (a real-time iteration,
``sqp_iterations`` of them per step):

.. math::

    \\min_{\\Delta u, s} \\tfrac12 \\Delta u^T (J_r^T J_r + \\epsilon I) \\Delta u
        + (J_r^T r)^T \\Delta u + \\rho_s \\textstyle\\sum s

    0 \\le \\bar u + \\Delta u \\le 1, \\qquad
    -1 - s \\le \\tilde z + J_z \\Delta u \\le 1 + s, \\qquad s \\ge 0

where ``r(u)`` stacks the predicted accelerations ``a_s(i)`` (or the weighted
``a_w(i)``) and the damping-step regularisation of the NLP, ``J_r`` its Jacobian,
``z~ = z/z_lim`` the predicted strokes and ``J_z`` their Jacobian (lower triangular),
all evaluated by one prebuilt CasADi Function.  The stroke bound is softened with an
L1 slack (exact penalty, weight ``slack_weight``) so that the QP is always feasible.

Fallbacks follow the rule of :mod:`ride_opt.control.mpc.fallback`, the same as every MPC
variant: a converged QP ("solved", "solved inaccurate") with every slack <= ``SLACK_TOL``
is the hard answer (E.12 met); with a larger slack it is a soft-constraint solve (the
minimum-violation plan, counted in ``soft_steps``).  A QP that OSQP did not converge
("maximum iterations reached", a spurious "primal infeasible" of the always-feasible QP, ...)
is never applied: the step gets the safe law (counted in ``safe_law``).  With an unreachable
bound and a tiny ``z_lim`` (1e-8 m: stroke rows scaled by ``1/z_lim``) OSQP converges on no QP and
the safe law (``c_max`` there) is what stops the stroke; applying the unconverged iterates instead
drove the damper towards ``c_min`` (mean 575 N s/m, 2.6x the NMPC's weighted RMS, 10 s of gravel
at 40 mph).  The price at ``z_lim = 0.07 m``: OSQP stops at its iteration limit on 0.5-2 % of the
gravel steps, and the safe law there instead of the iterate costs +0.6 to +4 % weighted RMS on the
gravel benchmark problems (none on the smooth highway; ``mpc-bench``, measured) and +5 % vertical
(+1.3 % total) in 10 s of the 15-d.o.f. truck on gravel; solving those QPs exactly (DAQP, 20x
OSQP's iteration limit, a cold OSQP restart) or holding the previous plan was measured worse still
(up to +17 %): the full Gauss-Newton step of this real-time iteration is poor exactly where OSQP
struggles.

The OSQP problem is set up **once** (``osqp.OSQP().setup``) with the full sparsity
pattern (dense upper triangle of ``P``; identity, ``J_z`` lower triangle and slack
identities in ``A``); every step only the values are updated with
``update(q=, l=, u=, Px=, Ax=)`` and the solver is warm started from the previous
primal-dual solution.
"""

import time

import casadi as ca
import numpy as np
import osqp
import scipy.sparse as sp

from ride_opt import validation as val
from ride_opt.control.base import PreviewSeatController, StepTimer, safe_law_damping
from ride_opt.control.mpc.fallback import SLACK_TOL, QPCounterViews, QPStatusCounter
from ride_opt.control.mpc.nlp import free_response_energy
from ride_opt.control.mpc.seat_step import seat_zoh_step_function, wk_discrete
from ride_opt.errors import ParameterError

__all__ = ["QPMPCController", "OSQP_SETTINGS", "osqp_settings_with"]

#: OSQP settings (osqp 1.x names)
OSQP_SETTINGS = {
    "verbose": False,
    "eps_abs": 1e-4,
    "eps_rel": 1e-4,
    "max_iter": 1000,
    "polishing": True,
    "warm_starting": True,
    "adaptive_rho": True,
}


def _residual_function(N, dt, seat, limits, z_lim, weighted, rate_weight, terminal_weight=0.0):
    """CasADi Function ``lin(x0, w, u_bar, u_prev, xa0) -> (r, J_r, z~, J_z)`` (condensed, E.14)."""
    m, k = seat.mass_kg, seat.k_N_per_m
    span = limits.c_max - limits.c_min
    step = seat_zoh_step_function(seat, dt, limits.c_max)
    x0 = ca.SX.sym("x0", 2)
    w = ca.SX.sym("w", N)
    u = ca.SX.sym("u", N)
    u_prev = ca.SX.sym("u_prev")
    if weighted:
        Aw, Bw, Cw, _ = (ca.DM(M) for M in wk_discrete(dt))
        nw = Aw.shape[0]
    else:
        nw = 0
    xa0 = ca.SX.sym("xa0", nw)
    c = limits.c_min + span * u
    r, z = [], []
    x, xa = x0, xa0
    sq = np.sqrt(rate_weight)
    for i in range(N):
        a_i = -(k * x[0] + c[i] * x[1]) / m
        if weighted:
            xa = Aw @ xa + Bw * a_i
            r.append(Cw @ xa)
        else:
            r.append(a_i)
        r.append(sq * (u[i] - (u_prev if i == 0 else u[i - 1])))
        x = step(x, c[i], w[i])
        z.append(x[0] / z_lim)
    if weighted and terminal_weight > 0:
        # terminal cost x_a' P x_a of the weighted NMPC as a residual L x_a with L' L = P
        P = free_response_energy(np.array(Aw), np.array(Cw))
        vals, vecs = np.linalg.eigh(P)
        L = np.sqrt(np.clip(vals, 0.0, None))[:, None] * vecs.T
        r.append(np.sqrt(terminal_weight) * (ca.DM(L) @ xa))
    r = ca.vertcat(*r)
    z = ca.vertcat(*z)
    f = ca.Function("mpc_qp_lin", [x0, w, u, u_prev, xa0],
                    [r, ca.densify(ca.jacobian(r, u)), z, ca.densify(ca.jacobian(z, u))],
                    ["x0", "w", "u", "u_prev", "xa0"], ["r", "Jr", "z", "Jz"])
    return f.expand(), nw


def osqp_settings_with(overrides=None):
    """:data:`OSQP_SETTINGS` updated with the user's ``overrides`` (a dict), validated."""
    settings = dict(OSQP_SETTINGS)
    if overrides:
        if not isinstance(overrides, dict):
            raise ParameterError("osqp_settings", overrides, "a dict of OSQP settings")
        settings.update(overrides)
    return settings


class QPMPCController(QPCounterViews, PreviewSeatController):
    """Semi-active seat MPC as a Gauss-Newton QP solved by OSQP (see module notes).

    Parameters
    ----------
    horizon, dt, z_lim, seat, limits :
        As :class:`ride_opt.control.mpc.controllers.NMPCController` (defaults N = 10, dt = 0.01 s,
        z_lim = 0.07 m).
    weighted : bool
        Cost on the ``W_k``-weighted acceleration (eq. 5.29) instead of E.9.
    terminal_weight : float, optional
        Weighted cost only: weight of the W_k-state terminal cost of
        :class:`ride_opt.control.mpc.controllers.WeightedNMPCController` (default 1 when weighted).
    sqp_iterations : int
        Gauss-Newton QPs per control step (1 = real-time iteration).
    rate_weight, slack_weight : float
        Damping-step regularisation (as the NLP) and L1 stroke-slack weight.
    hessian_reg : float
        ``epsilon`` added to the Gauss-Newton Hessian diagonal (strict convexity).
    osqp_settings : dict, optional
        Overrides of :data:`OSQP_SETTINGS`.

    Attributes
    ----------
    setup_calls : int
        Number of ``OSQP.setup`` calls (1 after construction; updates never set up again).
    """

    name = "qp_mpc"

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None, weighted=False,
                 sqp_iterations=1, rate_weight=1e-4, slack_weight=1e3, hessian_reg=1e-8,
                 osqp_settings=None, terminal_weight=None):
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits)
        self.weighted = bool(weighted)
        self.terminal_weight = val.non_negative(
            "terminal_weight", (1.0 if self.weighted else 0.0) if terminal_weight is None else terminal_weight)
        self.sqp_iterations = val.positive_int("sqp_iterations", sqp_iterations)
        self.rate_weight = val.non_negative("rate_weight", rate_weight)
        self.slack_weight = val.positive("slack_weight", slack_weight)
        self.hessian_reg = val.non_negative("hessian_reg", hessian_reg)
        self.osqp_settings = osqp_settings_with(osqp_settings)
        self._span = self.limits.c_max - self.limits.c_min
        self._lin, self._nw = _residual_function(self.horizon, self.dt, self.seat, self.limits, self.z_lim,
                                                 self.weighted, self.rate_weight, self.terminal_weight)
        if self.weighted:
            self._Aw, self._Bw, _, _ = wk_discrete(self.dt)
        self.setup_calls = 0
        self._setup_qp()
        self.reset()

    # -- QP structure (set up once) --------------------------------------------------
    def _setup_qp(self):
        N = self.horizon
        nv = 2 * N
        P_pat = np.zeros((nv, nv))
        P_pat[:N, :N] = np.triu(np.ones((N, N)))
        P_pat[N:, N:] = np.eye(N)          # tiny weight on s keeps P's pattern fixed
        I, Z = np.eye(N), np.zeros((N, N))
        L = np.tril(np.ones((N, N)))
        A_pat = np.block([[I, Z], [L, I], [L, -I], [Z, I]])
        self._P = sp.csc_matrix(P_pat)
        self._A = sp.csc_matrix(A_pat)
        self._P_rc = self._csc_rows_cols(self._P)
        self._A_rc = self._csc_rows_cols(self._A)
        self._Pd = np.zeros((nv, nv))
        self._Ad = A_pat.copy()
        q = np.zeros(nv)
        q[N:] = self.slack_weight
        self._q = q
        self._l = np.concatenate([np.zeros(N), -np.ones(N), np.full(N, -np.inf), np.zeros(N)])
        self._u = np.concatenate([np.ones(N), np.full(N, np.inf), np.ones(N), np.full(N, np.inf)])
        self._osqp = osqp.OSQP()
        self._osqp.setup(P=self._P, q=self._q, A=self._A, l=self._l, u=self._u, **self.osqp_settings)
        self.setup_calls += 1

    @staticmethod
    def _csc_rows_cols(M):
        cols = np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))
        return M.indices.copy(), cols

    # -- state -------------------------------------------------------------------------
    def reset(self):
        """Forget the linearisation point, the warm start, the W_k state and the statistics."""
        N = self.horizon
        self._u_prev = (self.limits.c_passive - self.limits.c_min) / self._span if self._span > 0 else 0.0
        self._ubar = np.full(N, self._u_prev)
        self._xa = np.zeros(self._nw)
        self._last = None
        self._x_warm = None
        self._y_warm = None
        self.timer = StepTimer()
        self.qp_iterations = []
        self.counters = QPStatusCounter()
        self.last_c = None

    def diagnostics(self):
        """Run statistics: solves, OSQP iterations, statuses, the fallback counters of
        :mod:`ride_opt.control.mpc.fallback` (``soft_steps``, ``safe_law``, ...), solve times (ms)."""
        it = np.asarray(self.qp_iterations) if self.qp_iterations else np.zeros(1)
        out = {"controller": self.name, "horizon": self.horizon, "solves": len(self.qp_iterations),
               "setup_calls": self.setup_calls, "osqp_iterations_mean": float(it.mean()),
               "osqp_iterations_max": int(it.max())}
        out.update(self.counters.to_dict())
        out.update({f"solve_{k}": v for k, v in self.timer.summary().items()})
        return out

    # -- solving -------------------------------------------------------------------------
    def _preview(self, preview):
        return self.padded_preview(preview)

    def solve(self, x0, preview, c_prev=None, xa0=None):
        """Run ``sqp_iterations`` Gauss-Newton QPs from state ``x0``; return the damping sequence (N s/m)."""
        N = self.horizon
        if c_prev is not None and self._span > 0:
            self._u_prev = float(np.clip((c_prev - self.limits.c_min) / self._span, 0, 1))
        x0 = np.asarray(x0, dtype=float).ravel()
        w = self._preview(preview)
        xa0 = np.zeros(self._nw) if xa0 is None else np.asarray(xa0, dtype=float).ravel()
        ubar = self._ubar.copy()
        slack_used = False
        converged = 0
        for _ in range(self.sqp_iterations):
            r, Jr, z, Jz = (np.array(v) for v in self._lin(x0, w, ubar, self._u_prev, xa0))
            r = r.ravel()
            z = z.ravel()
            H = Jr.T @ Jr
            H[np.diag_indices(N)] += self.hessian_reg
            self._Pd[:N, :N] = H
            self._Pd[N:, N:] = np.eye(N) * self.hessian_reg
            self._q[:N] = Jr.T @ r
            self._Ad[N:2 * N, :N] = Jz
            self._Ad[2 * N:3 * N, :N] = Jz
            self._l[:N] = -ubar
            self._u[:N] = 1.0 - ubar
            self._l[N:2 * N] = -1.0 - z
            self._u[2 * N:3 * N] = 1.0 - z
            self._osqp.update(q=self._q, l=self._l, u=self._u,
                              Px=self._Pd[self._P_rc], Ax=self._Ad[self._A_rc])
            if self._y_warm is not None:
                self._osqp.warm_start(x=self._x_warm, y=self._y_warm)
            res = self._osqp.solve(raise_error=False)
            self.qp_iterations.append(int(res.info.iter))
            if not self.counters.count_status(res.info.status):
                break       # not converged: never applied (module notes); an earlier converged iterate stands
            xs = np.asarray(res.x)
            self._x_warm = np.concatenate([np.zeros(N), xs[N:]])
            self._y_warm = np.asarray(res.y).copy()
            converged += 1
            du = xs[:N]
            slack_used = bool(np.max(xs[N:]) > SLACK_TOL)
            ubar = np.clip(ubar + du, 0.0, 1.0)
        if converged:
            self._ubar = ubar
            if slack_used:
                self.counters.soft_steps += 1
            return self.limits.c_min + self._span * ubar, True
        self.counters.safe_law += 1
        c_safe = safe_law_damping(self.limits, x0[0], self.z_lim)
        self._ubar = np.full(N, (c_safe - self.limits.c_min) / self._span if self._span > 0 else 0.0)
        return np.full(N, c_safe), False

    def step(self, meas):
        """Return the first damping of the QP solution (N s/m); warm start for the next step."""
        t0 = time.perf_counter()
        x0 = (meas.stroke, meas.stroke_rate)
        if self.weighted and self._last is not None:
            z, v, c = self._last
            a_prev = -(self.seat.k_N_per_m * z + c * v) / self.seat.mass_kg
            self._xa = self._Aw @ self._xa + self._Bw.ravel() * a_prev
        c_seq, _ = self.solve(x0, meas.preview, xa0=self._xa)
        c0 = float(self.limits.clip(c_seq[0]))
        self._u_prev = (c0 - self.limits.c_min) / self._span if self._span > 0 else 0.0
        # shift the linearisation point (the OSQP warm start keeps its own iterate)
        self._ubar = np.concatenate([self._ubar[1:], self._ubar[-1:]])
        if self._y_warm is not None:
            N = self.horizon
            shift = lambda v: np.concatenate([b for j in range(v.size // N)  # noqa: E731
                                              for b in (v[j * N + 1:(j + 1) * N], v[(j + 1) * N - 1:(j + 1) * N])])
            self._x_warm = shift(self._x_warm)
            self._x_warm[:N] = 0.0
            self._y_warm = shift(self._y_warm)
        self._last = (meas.stroke, meas.stroke_rate, c0)
        self.last_c = c_seq
        self.timer.add(time.perf_counter() - t0)
        return c0
