"""Export an MPC preset to C on an MPC benchmark problem: record the closed-loop replay, write the C.

The C itself (templates, code generation, the build) is :mod:`ride_opt.control.mpc.export`; this module
adds what needs the benchmark problems and the seat loop: the problem's seat, damper range, stroke bound,
``dt`` and road, and the replay recorded from the Python controller.

Build time and the horizon bound
--------------------------------
The generated step grows with ``N`` and the C compiler's time (``-O2``) grows faster still.  Measured
for ``nmpc_sqp`` on this project's 2-core Xeon (shared, load about 2), code generation plus one ``gcc``
build of the export: N = 10: 4.6 s, N = 25: 21 s, N = 50: 231 s wall (158 s CPU), about
``4 s + 226 s (N / 50)^3.4``; the Python controller's own compiled step (cached per user after its first
build, :mod:`ride_opt.runtime.casadi_compile`) costs about as much again the first time.  N = 200 would
take hours, so the export stops at :data:`EXPORT_HORIZON_MAX` = 50 (minutes; the README's ``preview_mpc``
export at N = 50 built in about 3 min), below the simulation bound :data:`ride_opt.limits.MPC_HORIZON`,
and the command line prints :func:`build_note` before a build of more than :data:`NOTE_ABOVE_S`.

This module imports nothing numerical at load (the command line checks ``--horizon`` with it).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from ride_opt.models.seat import SeatParameters

__all__ = ["export_controller", "record_replay", "EXPORT_HORIZON_MAX", "check_export_horizon",
           "build_time_estimate_s", "build_note"]

#: largest horizon exported to C (see the module notes: N = 50 builds in minutes, N = 200 in hours)
EXPORT_HORIZON_MAX = 50
#: the measured build time model of the module notes: fixed seconds, seconds at N = 50, exponent
_BUILD_MODEL = (4.0, 226.0, 3.4)
#: a build expected to take longer than this (s) is announced on stderr first
NOTE_ABOVE_S = 20.0


def check_export_horizon(horizon: int, field: str = "horizon") -> int:
    """Return ``horizon`` if it is an integer in ``[1, EXPORT_HORIZON_MAX]``, else raise ``ParameterError``
    naming ``field`` (the user's flag) and why the bound is there."""
    from ride_opt.errors import ParameterError

    if isinstance(horizon, bool) or not isinstance(horizon, int) or not 1 <= horizon <= EXPORT_HORIZON_MAX:
        shown = horizon if len(str(horizon)) <= 30 else f"an integer of {len(str(horizon))} digits"
        raise ParameterError(field, shown, f"an integer in [1, {EXPORT_HORIZON_MAX}] (the C export's code "
                             f"generation and compilation grow about as N^3.4: N = {EXPORT_HORIZON_MAX} builds in "
                             "minutes, N = 200 would take hours; ride_opt.bench.c_export)")
    return horizon


def build_time_estimate_s(horizon: int, build: bool = True) -> float:
    """Expected wall time (s) of an export at ``horizon`` when nothing is cached (module notes' model)."""
    fixed, at50, power = _BUILD_MODEL
    one = fixed + at50 * (horizon / 50.0) ** power
    return one * (2.0 if build else 1.0)     # the Python controller's compiled step, then the export's build


def build_note(variant: str, horizon: int, build: bool = True) -> str | None:
    """The one-line note printed before a long export, or None when it is expected within :data:`NOTE_ABOVE_S`."""
    t = build_time_estimate_s(horizon, build)
    if t <= NOTE_ABOVE_S:
        return None
    shown = f"{t / 60:.0f} min" if t >= 90 else f"{t:.0f} s"
    what = "code generation and C compilation" if build else "code generation"
    return (f"building the N = {horizon} step function of {variant} ({what}, about {shown} on a 2-core machine, "
            "less when the compiled step is cached) ...")


def record_replay(ctl: Any, base_accel: Any, dt: float, seat: SeatParameters) -> npt.NDArray[np.float64]:
    """Run ``ctl`` in closed loop on the seat and record its inputs and outputs per step.

    Returns an array ``(steps, 2 + N + 2)``: stroke, stroke rate, ``w_0..w_{N-1}``,
    previous damping, and the damping the Python controller returned.
    """
    import numpy as np

    from ride_opt.analysis.seat_loop import simulate_seat

    rows = []
    solve = ctl.solver.solve

    def recording(x0: Any, w: Any, c_prev: Any, xa0: Any | None = None) -> Any:
        out = solve(x0, w, c_prev, xa0)
        rows.append(np.concatenate([x0, w, [c_prev, float(ctl.limits.clip(out.c[0]))]]))
        return out

    ctl.solver.solve = recording
    try:
        simulate_seat(ctl, base_accel, dt, seat=seat)
    finally:
        del ctl.solver.solve
    return np.array(rows)


def export_controller(variant: str, horizon: int, out_dir: Path | str, problem: Path | str | None = None,
                      build: bool = True, duration_s: float | None = None) -> Any:
    """Write (and build) the C export of preset ``variant`` at ``horizon`` into ``out_dir``.

    Parameters
    ----------
    variant : str
        One of :func:`ride_opt.control.mpc.export.exportable` (a QP-iteration preset exports as the same problem on the compiled SQP).
    horizon : int
        1 to :data:`EXPORT_HORIZON_MAX`.
    out_dir : path
    problem : path, optional
        MPC benchmark problem (``problems/mpc/*.toml``) for the seat, damper range,
        stroke bound, dt and the replayed road; default ``gravel_40mph_n10.toml``.
    build : bool
        Compile the harness when a C compiler is found.
    duration_s : float, optional
        Length of the recorded closed-loop run (default: the problem's ``quick_duration_s``).

    Returns
    -------
    ExportResult
    """
    from ride_opt.bench.mpc_suite import base_acceleration, default_problem_paths, load_problem
    from ride_opt.control.mpc.controller import SeatMPC
    from ride_opt.control.mpc.export import export_options, write_export
    from ride_opt.control.registry import build_controller
    from ride_opt.models.seat import SeatParameters

    overrides = export_options(variant)
    check_export_horizon(horizon)
    if problem is None:
        paths = [p for p in default_problem_paths() if p.name == "gravel_40mph_n10.toml"]
        problem = paths[0] if paths else default_problem_paths()[0]
    prob = load_problem(problem)
    seat = SeatParameters(c_min=prob.c_min, c_max=prob.c_max, c_passive=prob.c_passive)
    ctl = build_controller(variant, horizon=horizon, dt=prob.dt, z_lim=prob.z_lim_m, seat=seat, limits=prob.limits,
                           **overrides)
    assert isinstance(ctl, SeatMPC)  # export_options admits the MPC presets only
    w, source = base_acceleration(prob, duration_s or prob.quick_duration_s)
    replay = record_replay(ctl, w, prob.dt, seat)
    return write_export(ctl, replay, out_dir, variant, build=build, problem=str(problem), preview_source=source)
