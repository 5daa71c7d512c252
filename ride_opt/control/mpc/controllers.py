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
whenever one exists, and the minimum-violation plan otherwise).  Should that also fail
(any IPOPT status but ``Solve_Succeeded`` / ``Solved_To_Acceptable_Level``), the documented
*safe law* is applied: ``c_max`` when the stroke is within 80 % of ``z_lim`` (stop the
motion), otherwise ``c_passive``.  This is the rule of every MPC variant
(:mod:`ride_opt.control.mpc.fallback`); every case is counted in
:meth:`NMPCController.diagnostics` under its keys: ``soft_steps`` (soft solve applied with a
slack > ``SLACK_TOL``), ``elastic`` (soft solve with zero slacks: a hard solution),
``safe_law``, ``fallbacks`` (all steps that went to the soft problem).

Speed (see ``benchmarks/bench_mpc.py`` and the README for the figures): the NLP is
built once as an ``nlpsol`` Function (``expand=True``), in the multiple-shooting form
by default (the condensed/single-shooting form is selectable), with the state, preview, previous damping (and ``W_k``
state) as parameters; the call arguments are pre-allocated; IPOPT is warm started
from the shifted previous primal *and* dual solution (``warm_start_init_point``).
"""

import time
from dataclasses import dataclass, field

import numpy as np

from ride_opt import validation as val
from ride_opt.control.base import PreviewSeatController, StepTimer, safe_law_damping
from ride_opt.control.mpc.fallback import SLACK_TOL
from ride_opt.control.mpc.nlp import (IPOPT_OPTIONS, IPOPT_WARM_OPTIONS, SUCCESS_STATUSES, _IpoptProblem,
                                     build_seat_nlp)
from ride_opt.control.mpc.seat_step import wk_discrete
from ride_opt.errors import ParameterError
from ride_opt.models.seat import seat_discrete_function

__all__ = ["NMPCController", "WeightedNMPCController", "MPCSolution"]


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
    fallbacks: int = 0            # steps that went to the exact-penalty (soft) problem
    soft_steps: int = 0           # ... whose converged soft solution (slack > SLACK_TOL) was applied
    elastic: int = 0              # ... whose converged soft solution had zero slacks (a hard solution)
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
            "soft_steps": cnt.soft_steps, "elastic": cnt.elastic,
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
                if float(np.max(xo[b["n_x"] - self.horizon:])) > SLACK_TOL:
                    cnt.soft_steps += 1
                else:
                    cnt.elastic += 1
                sol = MPCSolution(self._u_to_c(xo[b["u_index"]]), float(res["f"]), status, iters, soft=True)
            else:
                cnt.safe_law += 1
                c_safe = safe_law_damping(self.limits, x0[0], self.z_lim)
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
