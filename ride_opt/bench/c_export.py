"""Export an MPC preset to C on an MPC benchmark problem: record the closed-loop replay, write the C.

The C itself (templates, code generation, the build) is :mod:`ride_opt.control.mpc.export`; this module
adds what needs the benchmark problems and the seat loop: the problem's seat, damper range, stroke bound,
``dt`` and road, and the replay recorded from the Python controller.
"""

import numpy as np

from ride_opt.control.mpc.export import export_options, write_export

__all__ = ["export_controller", "record_replay"]


def record_replay(ctl, base_accel, dt, seat) -> np.ndarray:
    """Run ``ctl`` in closed loop on the seat and record its inputs and outputs per step.

    Returns an array ``(steps, 2 + N + 2)``: stroke, stroke rate, ``w_0..w_{N-1}``,
    previous damping, and the damping the Python controller returned.
    """
    from ride_opt.analysis.seat_loop import simulate_seat

    rows = []
    solve = ctl.solver.solve

    def recording(x0, w, c_prev, xa0=None):
        out = solve(x0, w, c_prev, xa0)
        rows.append(np.concatenate([x0, w, [c_prev, float(ctl.limits.clip(out.c[0]))]]))
        return out

    ctl.solver.solve = recording
    try:
        simulate_seat(ctl, base_accel, dt, seat=seat)
    finally:
        del ctl.solver.solve
    return np.array(rows)


def export_controller(variant, horizon, out_dir, problem=None, build=True, duration_s=None):
    """Write (and build) the C export of preset ``variant`` at ``horizon`` into ``out_dir``.

    Parameters
    ----------
    variant : str
        One of :func:`ride_opt.control.mpc.export.exportable` (a QP-iteration preset exports as the same problem on the compiled SQP).
    horizon : int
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
    from ride_opt.control.registry import build_controller
    from ride_opt.bench.mpc_suite import base_acceleration, default_problem_paths, load_problem
    from ride_opt.models.seat import SeatParameters

    overrides = export_options(variant)
    if problem is None:
        paths = [p for p in default_problem_paths() if p.name == "gravel_40mph_n10.toml"]
        problem = paths[0] if paths else default_problem_paths()[0]
    prob = load_problem(problem)
    seat = SeatParameters(c_min=prob.c_min, c_max=prob.c_max, c_passive=prob.c_passive)
    ctl = build_controller(variant, horizon=horizon, dt=prob.dt, z_lim=prob.z_lim_m, seat=seat, limits=prob.limits,
                           **overrides)
    w, source = base_acceleration(prob, duration_s or prob.quick_duration_s)
    replay = record_replay(ctl, w, prob.dt, seat)
    return write_export(ctl, replay, out_dir, variant, build=build, problem=str(problem), preview_source=source)
