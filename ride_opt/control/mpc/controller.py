"""The one seat-MPC controller class: a problem, a solver, and the loop around them (thesis §5.9, app. E).

:class:`SeatMPC` owns what every variant shares: the measurement -> parameter map (stroke, stroke rate,
the preview of the base acceleration padded to the horizon, the damping applied last), the ``W_k``
filter state of the weighted cost (advanced with the acceleration the model applied over the last
step; inside the compiled Function for the SQP solver), the shift of the warm start, the fallback
rule of :mod:`ride_opt.control.mpc.fallback` and its one set of counters, the step timer and the
diagnostics.  Every registry MPC name is a preset of it (:mod:`ride_opt.control.mpc.presets`).

Reformulation (README): the thesis optimised the damper *force* under the non-smooth dissipativity
constraints E.11 with ``fmincon``; here the damping coefficient ``c in [c_min, c_max]`` is the
decision, so every admissible force ``k z + c v`` satisfies E.11 by construction and the NLP is
smooth (bilinear in ``c`` and the state).
"""

import time
from dataclasses import dataclass, fields

import numpy as np
import numpy.typing as npt

from ride_opt.control.base import PreviewSeatController, SeatMeasurement, StepTimer
from ride_opt.control.mpc.fallback import MPCCounters
from ride_opt.control.mpc.problem import SeatMPCProblem, default_blocks
from ride_opt.control.mpc.seat_step import seat_acceleration, wk_discrete
from ride_opt.control.mpc.solvers import CompiledStepSolver, QPIterationSolver
from ride_opt.control.mpc.sqp_step import SQPSettings
from ride_opt.errors import ParameterError

__all__ = ["SeatMPC", "MPCSolution", "PROBLEM_OPTIONS", "SOLVER_OPTIONS"]

#: options that define the problem (fields of SeatMPCProblem but seat, limits, dt, horizon, z_lim)
PROBLEM_OPTIONS = tuple(f.name for f in fields(SeatMPCProblem) if f.name not in ("seat", "limits", "dt", "horizon",
                                                                               "z_lim"))
#: solver options -> the solvers that take them
SOLVER_OPTIONS = {
    "solver": ("ipopt", "sqp", "qp"), "qp": ("sqp", "qp"), "max_iter": ("sqp", "qp"), "form": ("ipopt", "sqp"),
    "warm_start": ("ipopt",), "ipopt_options": ("ipopt",), "compiled": ("sqp",), "settings": ("sqp",),
    "rti": ("sqp",), "pred_tol": ("sqp",), "budget_accept": ("sqp",), "hessian_reg": ("qp",),
    "osqp_settings": ("qp",),
}
_QP_OF = {"ipopt": (None,), "sqp": ("qrqp",), "qp": ("osqp", "daqp")}


@dataclass
class MPCSolution:
    """One MPC solve: the plan ``c`` (N s/m per step), its cost, status, iterations, soft flag, wall time."""

    c: np.ndarray
    cost: float
    status: str
    iterations: int
    soft: bool = False
    solve_s: float = 0.0
    z_pred: np.ndarray | None = None
    v_pred: np.ndarray | None = None

    @property
    def success(self) -> bool:
        return not self.status.startswith("safe_law")

    def to_dict(self) -> dict:
        return {"c": self.c.tolist(), "cost": self.cost, "status": self.status, "iterations": self.iterations,
                "soft": self.soft, "solve_s": self.solve_s}


class SeatMPC(PreviewSeatController):
    """Semi-active seat MPC with preview: one problem, any solver (module notes).

    Parameters
    ----------
    horizon, dt, z_lim, seat, limits :
        As :class:`ride_opt.control.base.PreviewSeatController` (N = 10, 0.01 s, 0.07 m: a 5 mm margin
        to the bump stops at 7.5 cm, Fig. B.2).
    preset : str, optional
        Registry name reported in the diagnostics.
    **options
        Problem options (:data:`PROBLEM_OPTIONS`: ``cost``, ``terminal_weight``, ``filter_state``,
        ``rate_weight``, ``slack``, ``slack_weight``, ``slack_scale``, ``blocks`` (or ``"default"``),
        ``stroke_weight``, ``stroke_soft``) and solver options (:data:`SOLVER_OPTIONS`): ``solver``
        "ipopt" | "sqp" (compiled Gauss-Newton SQP, qrqp) | "qp" (Gauss-Newton penalty-QP iterations on
        OSQP or DAQP); ``max_iter`` (the per-step iteration budget; 1 = real-time iteration), ``form``, ...
    """

    name = "seat_mpc"

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None, preset=None, **options):
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits)
        if preset is not None:
            self.name = str(preset)
        options = {k: v for k, v in options.items() if v is not None or k == "blocks"}   # None: option unset
        allowed = PROBLEM_OPTIONS + tuple(SOLVER_OPTIONS)
        unknown = sorted(set(options) - set(allowed))
        if unknown:
            raise ParameterError(f"{self.name} option", unknown[0], "one of " + ", ".join(sorted(allowed)))
        solver = options.pop("solver", "sqp")
        if solver not in _QP_OF:
            raise ParameterError(f"{self.name} solver", solver, "ipopt, sqp or qp")
        for key in options:
            if key in SOLVER_OPTIONS and solver not in SOLVER_OPTIONS[key]:
                raise ParameterError(f"{self.name} option", key, f"an option of solver {solver!r}: "
                                     + ", ".join(k for k, v in SOLVER_OPTIONS.items() if solver in v))
        qp = options.pop("qp", _QP_OF[solver][0])
        if qp not in _QP_OF[solver]:
            raise ParameterError(f"{self.name} qp", qp, f"{' or '.join(map(str, _QP_OF[solver]))} with solver "
                                 f"{solver!r}")
        prob_kw = {k: options.pop(k) for k in PROBLEM_OPTIONS if k in options}
        if isinstance(prob_kw.get("blocks"), str):
            if prob_kw["blocks"] != "default":
                raise ParameterError("blocks", prob_kw["blocks"], "'default', None or block lengths")
            prob_kw["blocks"] = default_blocks(self.horizon)
        self.problem = SeatMPCProblem(seat=self.seat, limits=self.limits, dt=self.dt, horizon=self.horizon,
                                      z_lim=self.z_lim, **prob_kw)
        self.solver_name, self.qp = solver, qp
        tag = f"ride_{self.name}_n{self.horizon}"
        if solver == "ipopt":
            from ride_opt.control.mpc.ipopt import IpoptSolver

            self.solver = IpoptSolver(self.problem, name=tag, **options)
        elif solver == "qp":
            self.solver = QPIterationSolver(self.problem, qp=qp, name=tag, **options)
        else:
            settings = options.pop("settings", None)
            extra = {k: options.pop(k) for k in ("max_iter", "rti", "pred_tol", "budget_accept") if k in options}
            if settings is None:
                settings = SQPSettings(**extra)
            elif extra:
                raise ParameterError(f"{self.name} option", sorted(extra)[0], "not together with settings")
            self.solver = CompiledStepSolver(self.problem, settings=settings, name=tag, **options)
        self.weighted = self.problem.weighted
        if self.weighted:
            self._Aw, self._Bw = (np.asarray(M) for M in wk_discrete(self.dt)[:2])
        self._nw = self._Aw.shape[0] if self.weighted else 0
        self._w = np.zeros(self.horizon)
        self.reset()

    @property
    def blocks(self) -> tuple:
        """Steps per damping decision."""
        return self.problem.block_lengths

    def reset(self) -> None:
        """Back to the state of a new object: warm start, ``W_k`` state, counters and timer cleared."""
        self.solver.reset()
        self._xa = np.zeros(self._nw)
        self._last = None
        self._c_last = self.limits.c_passive
        self.counters = MPCCounters()
        self.timer = StepTimer()
        self._last_out = None

    def _preview(self, preview):
        N = self.horizon
        if preview is not None and len(preview) >= N:
            self._w[:] = preview[:N]
            if np.isfinite(self._w).all():
                return self._w
        self._w[:] = self.padded_preview(preview)
        return self._w

    def _solve(self, x0, preview, c_prev):
        if not self.solver.owns_filter_state:
            if self.weighted and self._last is not None and self.problem.filter_state == "carried":
                z, v, c = self._last
                a_prev = seat_acceleration(self.seat, z, v, c)
                self._xa = self._Aw @ self._xa + self._Bw.ravel() * a_prev
        xa0 = self._xa if self.problem.filter_state == "carried" else np.zeros(self._nw)
        out = self.solver.solve(np.asarray(x0, dtype=float), self._preview(preview), c_prev, xa0)
        self.counters.count_step(out)
        self._last_out = out
        return out

    @staticmethod
    def _solution(out, solve_s=0.0):
        status = ("safe_law:" + (out.statuses[-1] if out.statuses else "precheck")) if out.safe_law else \
            (out.statuses[-1] if out.statuses else "")
        return MPCSolution(out.c, out.cost, status, out.iterations, soft=out.soft, solve_s=solve_s,
                           z_pred=out.z_pred, v_pred=out.v_pred)

    @property
    def last_solution(self) -> MPCSolution | None:
        """The plan of the last step or solve (None before the first)."""
        return None if self._last_out is None else self._solution(self._last_out)

    def step(self, meas: SeatMeasurement) -> float:
        """Return the first damping of the plan for this measurement (N s/m)."""
        t0 = time.perf_counter()
        out = self._solve((meas.stroke, meas.stroke_rate), meas.preview, self._c_last)
        c0 = float(self.limits.clip(out.c[0]))
        if hasattr(self.solver, "shift"):
            self.solver.shift()
        self._last = (meas.stroke, meas.stroke_rate, c0)  # type: ignore[assignment]
        self._c_last = c0
        self.timer.add(time.perf_counter() - t0)
        return c0

    def solve(self, x0: npt.ArrayLike, preview: npt.ArrayLike | None, c_prev: float | None = None,
              xa0: npt.ArrayLike | None = None) -> MPCSolution:
        """Solve once from ``x0 = (stroke, stroke_rate)`` (warm start kept) and return the plan.

        ``xa0`` sets the ``W_k`` filter state (weighted cost; zeros by default for a new controller).
        """
        t0 = time.perf_counter()
        if xa0 is not None:
            xa0 = np.asarray(xa0, dtype=float).ravel()
            if xa0.size != self._nw:
                raise ParameterError("xa0", f"{xa0.size} values", f"{self._nw} W_k filter states")
            if self.solver.owns_filter_state:
                self.solver.set_filter_state(xa0)
            self._xa = xa0
            self._last = None
        c_prev = self._c_last if c_prev is None else float(c_prev)
        out = self._solve(x0, None if preview is None else np.asarray(preview, float).ravel(), c_prev)
        return self._solution(out, time.perf_counter() - t0)

    def options(self) -> dict:
        """The problem and solver options this controller was built with."""
        out = self.problem.to_dict()
        out.update(solver=self.solver_name, qp=self.qp, horizon=self.horizon, dt=self.dt, z_lim=self.z_lim)
        for key in ("form", "max_iter", "warm_start", "hessian_reg"):
            if hasattr(self.solver, key):
                out[key] = getattr(self.solver, key)
        if hasattr(self.solver, "settings"):
            out.update(max_iter=self.solver.settings.max_iter, rti=self.solver.settings.rti)
        return out

    def diagnostics(self) -> dict:
        """Run statistics: the counters of :class:`MPCCounters`, solver, form, compilation, solve times (ms)."""
        out = {"controller": self.name, "horizon": self.horizon, "solver": self.solver_name, "qp": self.qp,
               "blocks": list(self.blocks) if self.problem.blocks is not None else None,
               "formulation": getattr(self.solver, "form", "condensed")}
        info = getattr(self.solver, "compile_info", None)
        if info is not None:
            out.update(compiled=info.compiled, compile_note=info.note, rti=self.solver.settings.rti)
        if hasattr(self.solver, "warm_start"):
            out["warm_start"] = self.solver.warm_start
        if hasattr(self.solver, "setup_calls"):
            out["setup_calls"] = self.solver.setup_calls
        out.update(self.counters.to_dict())
        out.update({f"solve_{k}": v for k, v in self.timer.summary().items()})
        return out

    # counters as attributes (benchmarks and tests read them)
    @property
    def statuses(self) -> dict:
        return self.counters.statuses

    @property
    def fallbacks(self) -> int:
        return self.counters.fallbacks

    @property
    def safe_law(self) -> int:
        return self.counters.safe_law
