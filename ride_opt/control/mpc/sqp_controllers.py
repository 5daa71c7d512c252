"""Fast exact NMPC of the seat damper: Gauss-Newton SQP + active-set QP, one Function call per step.

Same optimal control problem, fallbacks and status counting as
:class:`ride_opt.control.mpc.NMPCController` (thesis §5.9, app. E: eq. E.8-E.13;
weighted: eq. 5.29-5.30, E.31-E.43 with the terminal cost), solved by the SQP of
:mod:`ride_opt.control.mpc.sqp_ocp` to convergence (QP model decrease ``<= 1e-10 (1 + J)``, weighted ``1e-12``
or ``||d||_inf <= 1e-10``, see :mod:`ride_opt.control.mpc.sqp_step`): a fixed point of
Gauss-Newton SQP is a KKT point of the NLP, so it reaches IPOPT's optimum, not an
approximation of it.  (IPOPT relaxes its bounds by ``bound_relax_factor = 1e-8``, so
on an active bound its cost is lower than the exact optimum by about
``multiplier * 1e-8``; compare with ``bound_relax_factor = 0``.)  The NLP is not convex
(bilinear ``c v``): on a few steps of a closed loop the SQP and IPOPT, each warm started
from its own last solution, end in different local minima (either lower), after which
the closed-loop trajectories differ; ``benchmarks/bench_mpc.py --solvers`` counts them.

Everything a control step needs -- one-step reachability precheck, warm-started hard
SQP, exact-penalty retry, safe law, ``W_k`` state update, the shift of the warm start --
is ONE CasADi Function (:func:`ride_opt.control.mpc.sqp_step.build_step_function`), compiled
with the system C compiler when there is one (:mod:`ride_opt.control.mpc.sqp_compile`),
and called through CasADi's buffer interface (bound numpy arrays, no per-call
conversion), so a step costs the solve plus a few microseconds of Python.

Forms: ``form="auto"`` takes the condensed QP up to :data:`CONDENSED_MAX_N` steps and
the stage-wise (multiple-shooting) QP above, from the measurements of
benchmark runs (compiled, gravel problem, 10 s, median per step from Python,
load ~2 on this 2-core machine): N = 10 condensed 37 us vs stage-wise 41 us, N = 12
54 vs 62 us, N = 15 94 vs 76 us, N = 20 275 vs 116 us.  The soft (L1 slack) problem uses
the same form.

``rti=True`` is the real-time iteration: ONE QP per step from the shifted solution,
reported as solved; it is an approximation of the optimum (labelled ``*_rti``).
"""

import time

import numpy as np

from ride_opt import validation as val
from ride_opt.control.base import PreviewSeatController, StepTimer
from ride_opt.control.mpc.controllers import MPCSolution, _Counters
from ride_opt.control.mpc.sqp_compile import compile_function
from ride_opt.control.mpc.sqp_step import STATUS_NAMES, SQPSettings, build_step_function
from ride_opt.errors import ParameterError

__all__ = ["SQPNMPCController", "WeightedSQPNMPCController", "RTINMPCController", "WeightedRTINMPCController",
           "CONDENSED_MAX_N", "choose_form"]

#: largest horizon solved in the condensed form by ``form="auto"``
CONDENSED_MAX_N = 12


def choose_form(horizon, form="auto"):
    """``"condensed"`` or ``"stagewise"`` for ``horizon`` (``"auto"``: by :data:`CONDENSED_MAX_N`)."""
    val.one_of("form", form, ("auto", "condensed", "stagewise"))
    if form == "auto":
        return "condensed" if horizon <= CONDENSED_MAX_N else "stagewise"
    return form


class SQPNMPCController(PreviewSeatController):
    """Nonlinear seat MPC solved by Gauss-Newton SQP with the ``qrqp`` active-set QP.

    Parameters
    ----------
    horizon, dt, z_lim, seat, limits, rate_weight, slack_weight, weighted, terminal_weight
        As :class:`ride_opt.control.mpc.NMPCController`.
    form : {"auto", "condensed", "stagewise"}
        QP form (module notes).
    compiled : {"auto", True, False}
        Compile the step Function with the system C compiler (cached); ``"auto"``
        falls back to CasADi's virtual machine when that fails (reason printed once);
        True raises instead.
    settings : SQPSettings, optional
        SQP tolerances and iteration limit.
    """

    name = "nmpc_sqp"
    rti = False

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None, form="auto", compiled="auto",
                 rate_weight=1e-4, slack_weight=1e4, weighted=False, terminal_weight=0.0, settings=None):
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits)
        self.form = choose_form(self.horizon, form)
        if compiled not in ("auto", True, False):
            raise ParameterError("compiled", compiled, "'auto', True or False")
        self.weighted = bool(weighted)
        self.rate_weight = val.non_negative("rate_weight", rate_weight)
        self.slack_weight = val.positive("slack_weight", slack_weight)
        self.terminal_weight = val.non_negative("terminal_weight", terminal_weight)
        if settings is None:
            settings = SQPSettings(max_iter=1, rti=True) if self.rti else SQPSettings()
        if not isinstance(settings, SQPSettings):
            raise ParameterError("settings", settings, "an SQPSettings")
        self.settings = settings
        fn, self.layout = build_step_function(
            self.horizon, self.dt, self.seat, self.limits, self.z_lim, weighted=self.weighted, form=self.form,
            rate_weight=self.rate_weight, slack_weight=self.slack_weight, terminal_weight=self.terminal_weight,
            settings=settings, name=f"ride_{self.name}_n{self.horizon}")
        self.step_function_uncompiled = fn
        res = compile_function(fn, enabled=compiled is not False)
        if compiled is True and not res.compiled:
            raise ParameterError("compiled", True, f"a working C compiler ({res.note})")
        self.compile_info = res
        self.step_function = res.function
        self._bind()
        self.reset()

    # -- the bound Function call -----------------------------------------------------
    def _bind(self):
        N, lay = self.horizon, self.layout
        self._x0 = np.zeros(2)
        self._w = np.zeros(N)
        self._cp = np.zeros(1)
        self._mem = np.zeros(lay.n_mem)
        self._c0 = np.zeros(1)
        self._info = np.zeros(8)
        self._traj = np.zeros(3 * N)
        self._mem_out = np.zeros(lay.n_mem)
        buf, self._eval = self.step_function.buffer()
        for i, a in enumerate((self._x0, self._w, self._cp, self._mem)):
            buf.set_arg(i, memoryview(a))
        for i, a in enumerate((self._c0, self._info, self._traj, self._mem_out)):
            buf.set_res(i, memoryview(a))
        self._buf = buf        # keep alive

    def reset(self):
        """Forget the warm start, the ``W_k`` state and the statistics."""
        self._mem[:] = 0.0
        self._c_last = self.limits.c_passive
        self.counters = _Counters()
        self.timer = StepTimer()
        self.last_solution = None
        self.last_info = None

    # -- one step ----------------------------------------------------------------------
    def _call(self, stroke, stroke_rate, preview, c_prev):
        self._x0[0] = stroke
        self._x0[1] = stroke_rate
        if preview is not None and len(preview) >= self.horizon:
            self._w[:] = preview[:self.horizon]
            if not np.isfinite(self._w).all():   # the documented hold-and-count of padded_preview
                self._w[:] = self.padded_preview(preview)
        else:
            self._w[:] = self.padded_preview(preview)
        self._cp[0] = c_prev
        self._eval()
        np.copyto(self._mem, self._mem_out)
        info = self._info
        cnt = self.counters
        cnt.solves += 1
        st_h, st_s = int(info[0]), int(info[1])
        if st_h >= 0:
            cnt.count_status(STATUS_NAMES[st_h])
        if info[2]:
            cnt.precheck_infeasible += 1
        if info[3]:
            cnt.fallbacks += 1
            cnt.count_status(STATUS_NAMES[st_s])
            if not info[4]:
                cnt.soft_steps += 1    # the converged soft (minimum-violation) plan is applied
        elif st_s >= 0:
            cnt.fallbacks += 1
            cnt.elastic += 1       # hard problem solved through the L1-slack problem (slacks zero)
        if info[4]:
            cnt.safe_law += 1
        cnt.iterations.append(int(info[5] + info[6]))
        return float(self._c0[0])

    def step(self, meas):
        """Return ``c_0`` of the MPC solution for this measurement (N s/m)."""
        t0 = time.perf_counter()
        c0 = self._call(meas.stroke, meas.stroke_rate, meas.preview, self._c_last)
        self._c_last = c0
        self.timer.add(time.perf_counter() - t0)
        return c0

    def solve(self, x0, preview, c_prev=None, xa0=None):
        """Solve once from ``x0 = (stroke, stroke_rate)`` (warm start kept, as ``NMPCController.solve``).

        Returns
        -------
        MPCSolution
            With the plan ``c``, the cost, the hard (or soft) status name and iterations.
        """
        t0 = time.perf_counter()
        if xa0 is not None:
            xa0 = np.asarray(xa0, dtype=float).ravel()
            if xa0.size != self.layout.nw:
                raise ParameterError("xa0", f"{xa0.size} values", f"{self.layout.nw} W_k filter states")
            self._mem[self.layout.n_mem - self.layout.nw:] = xa0
        c_prev = self._c_last if c_prev is None else float(c_prev)
        self._call(float(x0[0]), float(x0[1]), None if preview is None else np.asarray(preview, float).ravel(),
                   c_prev)
        info = self._info.copy()
        N = self.horizon
        if info[4]:
            status = "safe_law:" + STATUS_NAMES[int(info[1])]
        else:
            status = STATUS_NAMES[int(info[1] if info[3] else info[0])]
        sol = MPCSolution(self._traj[:N].copy(), float(info[7]), status, int(info[5] + info[6]),
                          soft=bool(info[3]) and not info[4], solve_s=time.perf_counter() - t0)
        sol.z_pred = self._traj[N:2 * N].copy()
        sol.v_pred = self._traj[2 * N:].copy()
        self.last_solution = sol
        self.last_info = info
        return sol

    def diagnostics(self):
        """Same keys as :meth:`NMPCController.diagnostics` plus the form and compilation."""
        cnt = self.counters
        it = np.asarray(cnt.iterations) if cnt.iterations else np.zeros(1)
        out = {
            "controller": self.name, "horizon": self.horizon, "formulation": self.form, "solver": "sqp+qrqp",
            "rti": self.rti, "compiled": self.compile_info.compiled, "compile_note": self.compile_info.note,
            "warm_start": True, "solves": cnt.solves,
            "iterations_total": int(it.sum()), "iterations_mean": float(it.mean()),
            "iterations_median": float(np.median(it)), "iterations_max": int(it.max()),
            "statuses": dict(cnt.statuses), "fallbacks": cnt.fallbacks,
            "precheck_infeasible": cnt.precheck_infeasible, "infeasible": cnt.infeasible,
            "max_iter": cnt.max_iter, "failures": cnt.failures, "safe_law": cnt.safe_law,
            "soft_steps": cnt.soft_steps, "elastic": cnt.elastic,
        }
        out.update({f"solve_{k}": v for k, v in self.timer.summary().items()})
        return out


class WeightedSQPNMPCController(SQPNMPCController):
    """SQP version of :class:`ride_opt.control.mpc.WeightedNMPCController` (``W_k`` cost, terminal weight 1)."""

    name = "weighted_nmpc_sqp"

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None, **kwargs):
        kwargs["weighted"] = True
        kwargs.setdefault("terminal_weight", 1.0)
        kwargs.setdefault("form", "condensed")
        if kwargs.get("settings") is None and not self.rti:
            kwargs["settings"] = SQPSettings(pred_tol=1e-12)    # see SQPSettings
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits, **kwargs)


class RTINMPCController(SQPNMPCController):
    """Real-time iteration (ONE Gauss-Newton QP per step): an approximation, not the converged NMPC."""

    name = "nmpc_rti"
    rti = True


class WeightedRTINMPCController(WeightedSQPNMPCController):
    """Real-time iteration of the weighted NMPC (ONE QP per step; approximation)."""

    name = "weighted_nmpc_rti"
    rti = True
