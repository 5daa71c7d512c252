"""Controller timing comparison: per-step cost in the 1-d.o.f. loop, 120 s full-truck wall time.

For every controller of the registry (:mod:`ride_opt.control.registry`) -- passive,
skyhook, quadrant, fuzzy, LQG and every MPC variant, the MPC ones at their default horizon
and at ``N = 50`` -- :func:`time_controllers` measures

* the **per-step controller time**: the wall time of ``controller.step(meas)`` at every step
  of a closed-loop run of the nonlinear 1-d.o.f. seat (:func:`ride_opt.seat_sim.simulate_seat`)
  driven by the seat-mount acceleration of a passive 15-d.o.f. run on gravel at 40 mph
  (:func:`ride_opt.simulate.record_seat_mount_acceleration`; the thesis' MPC setting, §5.9).
  Median, 99th percentile and maximum over the steps of one pass, then the median of these
  three figures over ``passes`` passes (a pass is a fresh controller; its first step, which
  includes no build time, is kept);
* the **closed-loop wall time** of a 120 s run of the 15-d.o.f. truck with the nonlinear seat
  and the controller in the loop (:func:`ride_opt.simulate.simulate`, gravel, 40 mph, seed 0,
  dt 0.01 s; its CPU time beside it), controller construction *excluded* (timed apart:
  ``build_wall_s`` / ``build_cpu_s``, compilation included), the MPC preview (one passive truck
  run, shared by all MPC rows and reported once as ``preview_recording_wall_s``) excluded.
  ``quick`` runs a shorter loop and reports the 120 s figure *scaled* linearly from it
  (``closed_loop_measured_s`` and ``closed_loop_scaled`` say so);

beside the thesis' Table 5.4 "time to simulate 120 seconds" (Simulink, fmincon; gravel row;
the thesis' MPC used N = 10, so only the default-horizon rows of the thesis formulations get
a thesis figure).
"""

from __future__ import annotations

import inspect
import os
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_opt import validation as val
from ride_opt.analysis import reference as thesis_data
from ride_opt.bench.accounting import solver_accounting
from ride_opt.control.base import PassiveController
from ride_opt.control.registry import available_controllers, controller_entry, controller_for_truck, controller_names
from ride_opt.machine import machine_info

if TYPE_CHECKING:
    from ride_opt.control.base import SeatMeasurement

__all__ = ["ControllerTiming", "TimingResult", "controller_rows", "time_controllers", "format_timing",
           "THESIS_ROWS", "load_average"]

MPH = 0.44704
#: registry name -> Table 5.4 row whose run time is comparable (thesis formulation, N = 10)
THESIS_ROWS = {"passive": "passive", "skyhook": "skyhook", "nmpc": "nmpc",
               "weighted_nmpc_thesis": "weighted_nmpc"}
THESIS_HORIZON = 10


def load_average() -> list[float] | None:
    """1, 5 and 15 min load averages (None where the OS has none)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):  # pragma: no cover - not Unix
        return None


def is_mpc(name: str) -> bool:
    """True if the registry controller ``name`` is a preview (MPC) controller."""
    return controller_entry(name).predictive


def default_horizon(name: str) -> int | None:
    """The default ``horizon`` of an MPC class (from its signature), or None."""
    cls = controller_entry(name).load()
    p = inspect.signature(cls.__init__).parameters.get("horizon")
    return None if p is None or p.default is inspect.Parameter.empty else int(p.default)


def controller_rows(names: Sequence[str] | None = None, long_horizon: int = 50) -> list[Any]:
    """``[(name, horizon)]`` to time: non-MPC with None, MPC at the default and at ``long_horizon``."""
    names = list(names) if names is not None else [n for n in controller_names() if n in available_controllers()]
    rows = []
    for n in names:
        val.one_of("controller", n, tuple(available_controllers()))
        if is_mpc(n):
            d = default_horizon(n)
            for h in dict.fromkeys([d, long_horizon]):
                rows.append((n, h))
        else:
            rows.append((n, None))
    return rows


@dataclass
class ControllerTiming:
    """Timing of one controller (one row of ``ride-opt bench controllers``)."""

    name: str
    horizon: int | None
    per_step_us_median: float
    per_step_us_p99: float
    per_step_us_max: float
    closed_loop_120s_wall_s: float
    thesis_wall_s: float | None
    closed_loop_measured_s: float = 120.0
    closed_loop_scaled: bool = False
    closed_loop_wall_measured_s: float = 0.0
    closed_loop_cpu_measured_s: float | None = None
    build_wall_s: float | None = None
    build_cpu_s: float | None = None
    realtime_factor: float = 0.0
    solve_p99_ms_truck: float | None = None
    per_step_cpu_us_median: float | None = None
    per_step_cpu_us_p99: float | None = None
    thesis_row: str | None = None
    accounting: dict | None = None
    steps_timed: int = 0
    passes: int = 0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class TimingResult:
    """All rows plus the machine, its load and the settings."""

    rows: list
    machine: dict
    settings: dict
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"controllers": [r.to_dict() for r in self.rows], "machine": self.machine,
                "settings": self.settings, "notes": list(self.notes)}


#: ``--quick``: CPU s of controller time a row's 1-d.o.f. pass and its truck loop may take each (at least
#: :data:`QUICK_MIN_STEPS` steps are timed); a row past it is timed on fewer steps, and says so
QUICK_CPU_BUDGET_S = 2.0
QUICK_MIN_STEPS = 20


class _BudgetSpent(Exception):
    """Raised by :class:`_TimedController` once its CPU budget is spent (the pass ends there)."""


class _TimedController:
    """Wraps a controller and records the wall time of each ``step`` call (ns); with ``budget_s`` the pass
    stops (:class:`_BudgetSpent`) once the steps have taken that much CPU time and at least
    :data:`QUICK_MIN_STEPS` were timed."""

    def __init__(self, inner, budget_s=None):
        self.budget_ns = None if budget_s is None else budget_s * 1e9
        self.inner = inner
        self.limits = inner.limits
        self.dt = inner.dt
        self.name = getattr(inner, "name", type(inner).__name__)
        self.preview_steps = int(getattr(inner, "preview_steps", 0))
        self.times_ns = []
        self.cpu_ns = []

    def reset(self) -> None:
        self.inner.reset()
        self.times_ns = []
        self.cpu_ns = []

    def step(self, meas: SeatMeasurement) -> float:
        c0 = time.process_time_ns()
        t0 = time.perf_counter_ns()
        c = self.inner.step(meas)
        self.times_ns.append(time.perf_counter_ns() - t0)
        self.cpu_ns.append(time.process_time_ns() - c0)
        if self.budget_ns is not None and len(self.cpu_ns) >= QUICK_MIN_STEPS and sum(self.cpu_ns) > self.budget_ns:
            raise _BudgetSpent
        return c

    def diagnostics(self) -> dict[str, Any]:
        return self.inner.diagnostics()


def _make(name, horizon, truck, dt):
    from ride_opt.control.base import DamperLimits

    if name == "passive":
        s = truck.seat
        return PassiveController(limits=DamperLimits(c_min=s.c_min, c_max=s.c_max, c_passive=s.c_passive), dt=dt)
    kw = {"horizon": horizon} if horizon is not None else {}
    return controller_for_truck(name, truck, dt=dt, **kw)


def _thesis_wall(name, horizon):
    row = THESIS_ROWS.get(name)
    if row is None or (horizon is not None and horizon != THESIS_HORIZON):
        return None, None
    return float(thesis_data.TABLE_5_4["gravel"][row][3]), f"Table 5.4 gravel, {row}"


def time_controllers(names: Sequence[str] | None = None, quick: bool = False, passes: Any | None = None,
                     step_duration_s: float | None = None, loop_duration_s: float | None = None,
                     long_horizon: int = 50, dt: float = 0.01,
                     progress: Callable[..., Any] | None = None) -> TimingResult:
    """Time every controller; see the module notes for what is measured.

    Parameters
    ----------
    names : sequence of str, optional
        Registry names (default: every installed controller).
    quick : bool
        Short runs: 1-d.o.f. timing over 5 s (1 pass), full-truck loop of 12 s scaled to 120 s;
        a controller whose steps take more than :data:`QUICK_CPU_BUDGET_S` of CPU in either is
        timed on the steps that fit (at least :data:`QUICK_MIN_STEPS`; ``steps_timed`` and
        ``closed_loop_measured_s`` say how many).  Default: 20 s, 3 passes, the full 120 s loop.
    passes, step_duration_s, loop_duration_s : optional
        Override the settings above.
    long_horizon : int
        The second MPC horizon (default 50).
    dt : float
        Control step, s.
    progress : callable, optional
        Called with a one-line message per row.

    Returns
    -------
    TimingResult
    """
    from ride_opt.analysis.seat_loop import simulate_seat
    from ride_opt.analysis.simulate import record_seat_mount_acceleration, simulate
    from ride_opt.params import load_truck

    passes = val.positive_int("passes", passes if passes is not None else (1 if quick else 3))
    step_T = val.positive("step_duration_s", step_duration_s or (5.0 if quick else 20.0), "s")
    loop_T = val.positive("loop_duration_s", loop_duration_s or (12.0 if quick else 120.0), "s")
    load_before = load_average()
    t_start = time.perf_counter()
    truck = load_truck()
    seat = truck.seat
    w_seat = record_seat_mount_acceleration("gravel", 40.0, step_T, seed=1, dt=dt)
    t0 = time.perf_counter()
    preview = record_seat_mount_acceleration("gravel", 40.0, loop_T, seed=0, dt=dt)
    preview_wall = time.perf_counter() - t0
    rows = []
    for name, horizon in controller_rows(names, long_horizon):
        per = []
        budget = QUICK_CPU_BUDGET_S if quick else None
        for _ in range(passes):
            ctl = _TimedController(_make(name, horizon, truck, dt), budget)
            try:
                simulate_seat(ctl, w_seat, dt, seat=seat)  # type: ignore[arg-type]  # a duck-typed timing wrapper
            except _BudgetSpent:   # quick: the steps timed so far are the pass
                pass
            us = np.asarray(ctl.times_ns, dtype=float) / 1e3
            cpu = np.asarray(ctl.cpu_ns, dtype=float) / 1e3
            per.append((float(np.median(us)), float(np.percentile(us, 99)), float(us.max()), us.size,
                        float(np.median(cpu)), float(np.percentile(cpu, 99))))
        t0, c0 = time.perf_counter(), time.process_time()
        ctl = _make(name, horizon, truck, dt)
        t1, c1 = time.perf_counter(), time.process_time()   # construction (and any compilation) is not timed
        # quick: the truck loop ends once its steps took the budget (the steps run so far are the measurement)
        loop_ctl = _TimedController(ctl, QUICK_CPU_BUDGET_S) if quick else ctl
        try:
            sim = simulate(truck, "gravel", 40.0 * MPH, loop_T, seed=0, controller=loop_ctl, dt=dt,
                           preview_accel=preview if getattr(ctl, "preview_steps", 0) else None)
            diag = (sim.controller or {}).get("diagnostics") or {}
            row_T = loop_T
        except _BudgetSpent:
            diag = ctl.diagnostics() or {}
            row_T = len(loop_ctl.cpu_ns) * dt
        wall, cpu_loop = time.perf_counter() - t1, time.process_time() - c1
        wall120 = wall * 120.0 / row_T
        tw, trow = _thesis_wall(name, horizon)
        row = ControllerTiming(
            name=name, horizon=horizon,
            per_step_us_median=statistics.median(p[0] for p in per),
            per_step_us_p99=statistics.median(p[1] for p in per),
            per_step_us_max=statistics.median(p[2] for p in per),
            closed_loop_120s_wall_s=wall120, thesis_wall_s=tw, closed_loop_measured_s=row_T,
            closed_loop_scaled=row_T != 120.0, closed_loop_wall_measured_s=wall,
            closed_loop_cpu_measured_s=cpu_loop, build_wall_s=t1 - t0, build_cpu_s=c1 - c0,
            realtime_factor=120.0 / wall120, solve_p99_ms_truck=diag.get("solve_p99_ms"),
            per_step_cpu_us_median=statistics.median(p[4] for p in per),
            per_step_cpu_us_p99=statistics.median(p[5] for p in per),
            thesis_row=trow, accounting=solver_accounting(diag), steps_timed=per[0][3], passes=passes)
        rows.append(row)
        if progress:
            progress(f"{name} N={horizon}: {row.per_step_us_median:.1f} us/step, {wall:.2f} s for {row_T:g} s")
    machine = dict(machine_info(), load_average_before=load_before, load_average_after=load_average())
    settings = {"quick": bool(quick), "passes": passes, "step_loop": f"1-d.o.f. seat, {step_T:g} s gravel 40 mph "
                "seat-mount record (15-d.o.f. passive run, seed 1)",
                "closed_loop": f"15-d.o.f. truck, gravel 40 mph, seed 0, {loop_T:g} s"
                + (" scaled x" + f"{120.0 / loop_T:g} to 120 s" if loop_T != 120.0 else ""),
                "dt_s": dt, "long_horizon": long_horizon, "preview_recording_wall_s": preview_wall,
                "total_wall_s": time.perf_counter() - t_start}
    notes = ["per-step: median over passes of each pass's median / p99 / max of controller.step() wall time; "
             "per_step_cpu_us_*: the same for the process CPU time (less sensitive to a loaded machine, "
             "blind to preemption)",
             "closed loop: the simulation only; controller construction (and compilation) excluded, timed apart as "
             "build_wall_s / build_cpu_s; MPC preview recording (one passive run) excluded",
             "thesis_wall_s: Table 5.4 (Simulink + fmincon, gravel row, N = 10) where the row is the thesis' "
             "formulation; null otherwise"]
    if any(r.closed_loop_scaled for r in rows):
        notes.append(f"closed_loop_120s_wall_s is SCALED: measured over closed_loop_measured_s ({loop_T:g} s, or less "
                     "for a row past the quick budget), multiplied to 120 s (closed_loop_scaled = true); run without "
                     "--quick for a measured 120 s")
    if quick:
        short = [f"{r.name} N={r.horizon}" for r in rows if r.closed_loop_measured_s < loop_T
                 or r.steps_timed < int(round(step_T / dt))]
        if short:
            notes.append(f"quick budget ({QUICK_CPU_BUDGET_S:g} CPU s per pass and per truck loop, at least "
                         f"{QUICK_MIN_STEPS} steps): timed on fewer steps: " + ", ".join(short))
    return TimingResult(rows=rows, machine=machine, settings=settings, notes=notes)


def format_timing(result: Any) -> str:
    """Plain-text table of a :class:`TimingResult` with the machine and load."""
    m = result.machine
    lines = [f"machine: {m['cpu']}, {m['cores']} cores, {m['os']}, Python {m['python']}, "
             f"load average {m['load_average_before']} before, {m['load_average_after']} after"]
    scaled = any(r.closed_loop_scaled for r in result.rows)
    head = (f"{'controller':22s} {'N':>4s} {'med us':>9s} {'p99 us':>9s} {'max us':>9s} "
            f"{'cpu p99':>8s} {'120 s wall s':>13s} {'build s':>7s} {'x real':>7s} {'thesis s':>8s} {'solves':>7s} {'ok':>6s} {'acc':>5s} "
            f"{'maxit':>5s} {'infs':>4s} {'inacc':>5s} {'other':>5s} {'soft':>4s} {'safe':>4s}")
    lines += [head, "-" * len(head)]
    for r in result.rows:
        a = r.accounting
        acc = "".join(f" {a[k]:>{w}d}" for k, w in (("solves", 7), ("solved", 6), ("acceptable", 5),
                                                      ("max_iter", 5), ("infeasible", 4), ("inaccurate", 5),
                                                      ("other", 5), ("soft", 4), ("safe_law", 4))) if a else ""
        wall = f"{r.closed_loop_120s_wall_s:.2f}" + ("*" if r.closed_loop_scaled else "")
        lines.append(f"{r.name:22s} {'' if r.horizon is None else r.horizon:>4} {r.per_step_us_median:9.1f} "
                     f"{r.per_step_us_p99:9.1f} {r.per_step_us_max:9.1f} {r.per_step_cpu_us_p99:8.1f} {wall:>13s} "
                     f"{'' if r.build_wall_s is None else format(r.build_wall_s, '.2f'):>7s} {r.realtime_factor:7.1f} "
                     f"{'' if r.thesis_wall_s is None else format(r.thesis_wall_s, 'g'):>8s}" + acc)
    if scaled:
        lens = sorted({r.closed_loop_measured_s for r in result.rows if r.closed_loop_scaled}, reverse=True)
        lines.append("* scaled from the row's measured run of " + " / ".join(f"{x:g}" for x in lens)
                     + " s (--quick: shorter for a row past the quick budget; closed_loop_measured_s per row); "
                     "run without --quick for a measured 120 s loop")
    lines += ["note: " + n for n in result.notes]
    return "\n".join(lines)
