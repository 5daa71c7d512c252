"""Expected cost of the study's units of work, for the progress ETA of ``ride-opt reproduce`` and ``table_4_3()``.

Every cost is in *reference seconds*: the wall time of the unit in one process on the
reference machine (2-core Intel Xeon, Python 3.11.7) under the shared load the constants
were measured at (load average about 5 on 2 cores).  Only the ratios inside a stage
matter for that stage's ETA (:class:`ride_opt.runtime.progress.Progress` scales them by
the speed measured on the finished units); the overall ETA of ``reproduce`` also uses the
ratios between stages, scaled by the speed measured on the stages already done.

A time-domain run costs ``build + SIM_S_PER_S * factor * duration * (0.01 / dt)``, with the
controller's ``(factor, build)`` of :data:`CONTROLLER_COST` (measured per controller on the
gravel road at 10 s and 30 s; a controller not listed takes the registry's
``relative_cost``).  A batch on ``w`` workers costs :data:`POOL_START_S` plus its runs / ``w``.
"""

from __future__ import annotations

import os
from collections.abc import Collection, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ride_opt.control.registry import controller_entry
from ride_opt.design.table43 import (  # noqa: F401
    FREQ_EVAL_S,
    GRID_CELL_S,
    IPOPT_START_S,
    MOUNT_SETUP_S,
    RIDE_FD_S,
    TD_SEED_S,
    TD_SIM_S_PER_S,
    mount_cost,
    table43_units,
    td_ride_cost,
)

if TYPE_CHECKING:
    from ride_opt.bench.horizon import HorizonSweep
    from ride_opt.bench.mpc_suite import MPCProblem
    from ride_opt.sweep.spec import PointSpec

    #: a stage's units of work: ``[(label, expected wall s)]``
    Units = list[tuple[str, float]]

#: wall s per simulated s of a passive run, dt = 0.01, details on (metrics, 1/3-octave spectra)
SIM_S_PER_S = 0.0125
#: fixed cost of one sweep-point evaluation (model build, metrics), s
RUN_OVERHEAD_S = 0.1
#: controller -> (rate factor vs passive, build s) of the full-truck closed loop
CONTROLLER_COST = {
    "passive": (1.0, 0.0), "skyhook": (1.0, 0.0), "quadrant": (1.0, 0.0), "fuzzy": (1.2, 0.1), "lqg": (1.3, 0.15),
    "nmpc": (58.0, 0.25), "weighted_nmpc": (70.0, 0.8), "qp_mpc": (14.0, 0.1), "nmpc_sqp": (4.5, 0.6),
    "weighted_nmpc_sqp": (4.2, 0.9), "nmpc_rti": (2.3, 0.45), "weighted_nmpc_rti": (2.5, 0.7),
    "weighted_nmpc_thesis": (65.0, 0.7), "preview_mpc": (12.0, 0.8),
}
#: starting a local process pool (spawn: every worker imports numpy, scipy, CasADi) and its first run's warm-up, s
POOL_START_S = 3.0
#: one saved figure, s
FIGURE_S = 0.8
#: the frequency-domain cab-damping map: fixed (objective set-up, IPOPT refinement) and per cell, s
DAMPING_MAP_S = 3.2
DAMPING_CELL_S = 0.0102
#: :func:`ride_opt.analysis.simulate.simulate` (no sweep-point details): per simulated s of a passive run, s
PLAIN_SIM_S_PER_S = 0.005
#: the bump traverse (:func:`ride_opt.analysis.validation_bump.bump_run`) and its stiffened-model
#: reference (``bump_reference``, a fine-step run: most of the ride stage's figures), s
BUMP_RUN_S = 0.3
BUMP_REFERENCE_S = 12.0
BUMP_RUNS_S = BUMP_RUN_S + BUMP_REFERENCE_S



def controller_cost(name: str) -> tuple[float, float]:
    """``(factor, build_s)`` of a controller (:data:`CONTROLLER_COST`, else its registry ``relative_cost``)."""
    if name in CONTROLLER_COST:
        return CONTROLLER_COST[name]
    try:
        return float(controller_entry(name).relative_cost), 0.5
    except Exception:  # an unknown name fails in the run itself, with its own error; here it only weighs the ETA
        return 5.0, 0.5


def run_cost(controller: str = "passive", duration_s: float = 120.0, dt: float = 0.01) -> float:
    """Expected wall s of one full-truck time-domain run."""
    factor, build = controller_cost(controller)
    return RUN_OVERHEAD_S + build + SIM_S_PER_S * factor * float(duration_s) * 0.01 / float(dt)


def point_cost(point: PointSpec) -> float:
    """Expected wall s of a sweep point (:class:`ride_opt.sweep.spec.PointSpec`)."""
    if point.method == "frequency":
        return FREQ_EVAL_S
    c = run_cost(point.controller, point.duration_s, point.dt)
    if point.horizon is not None:
        c *= max(1.0, point.horizon / 10.0)
    return c


def batch_cost(costs: Iterable[float], workers: int) -> float:
    """Expected wall s of a batch of runs of ``costs`` on ``workers`` processes."""
    costs = list(costs)
    if not costs:
        return 0.0
    w = max(1, min(int(workers), len(costs)))
    if w == 1:
        return sum(costs)
    return POOL_START_S + sum(costs) / w


def ride_units(seeds: int, duration_s: float, workers: int, n_roads: int = 2) -> Units:
    """The ride stage: frequency domain, the baseline runs (one batch), figures."""
    runs = [run_cost("passive", duration_s)] * (n_roads * seeds)
    fig_dur = min(duration_s, 120.0)
    return [("frequency domain", 6 * RIDE_FD_S), ("baseline runs", batch_cost(runs, workers)),
            ("figures", 2 * (0.1 + PLAIN_SIM_S_PER_S * fig_dur) + BUMP_RUNS_S + 6 * FIGURE_S)]  # = ride_figures' units


def design_units(quick: bool = False) -> Units:
    """The design stage: mount maps, Table 4.3, cab damping, frame study, figures."""
    grid = 21 if quick else 41
    units = [("rear-cab mounts (map)", mount_cost("rear", 5, grid)),
             ("full-cab mounts (map)", mount_cost("full", 5, grid)),
             ("Table 4.3", sum(c for _, c in table43_units(quick))),
             ("cab damping, smooth highway", DAMPING_MAP_S + (9 if quick else 15) ** 2 * DAMPING_CELL_S)]
    if not quick:
        from ride_opt.runtime.executors import default_workers

        cells = [td_ride_cost(3, 60.0)] * 81
        units.append(("cab damping, gravel", batch_cost(cells, default_workers()) + td_ride_cost(3, 60.0)))
    # thesis sensitivity: ride_opt.study.sensitivity.design_report, 35 CPU s measured (20 x 2 mount optimisations)
    units += [("full cab vs baseline", 0.05), ("thesis sensitivity", 35.0), ("frame study", 4.5),
              ("figures", 9 * FIGURE_S + 2.0)]
    return units


def rls_units(duration_s: float = 30.0) -> Units:
    """The RLS stage: the identification run, the estimate, and four 120 s rides with the gains."""
    return [("identification run", 0.1 + PLAIN_SIM_S_PER_S * duration_s * 2), ("RLS estimate", 0.3)] + \
        [(f"ride {k + 1}/4", 0.1 + PLAIN_SIM_S_PER_S * 1.2 * 120.0) for k in range(4)]


def seat_variant_cost(variant: str, duration_s: float, dt: float = 0.01, horizon: int | None = None) -> float:
    """Expected wall s of one variant in the 1-d.o.f. seat loop of the MPC suite."""
    h = max(1.0, (horizon or 10) / 10.0) ** 0.5
    return MPC_SEAT_BUILD_S + MPC_SEAT_S_PER_S * controller_cost(variant)[0] * duration_s * 0.01 / dt * h


def mpc_units(quick: bool = False,
              paths: Sequence[str | os.PathLike[str]] | None = None) -> list[tuple[MPCProblem, float]]:
    """The MPC benchmark: one unit per problem of the suite (``paths``, default the suite's problems
    without the full-truck ones) with its variants' expected cost: ``[(problem, cost)]``."""
    from ride_opt.bench.mpc_suite import default_problem_paths, load_problem

    units = []
    for path in paths or default_problem_paths():
        prob = load_problem(path)
        if prob.truck_loop and not paths:
            continue
        duration = prob.quick_duration_s if quick else prob.duration_s
        if prob.truck_loop:   # the 15-d.o.f. truck in the loop
            cost = sum(run_cost(v, duration, prob.dt) for v in prob.variants)
        else:
            cost = MPC_BASE_S + sum(seat_variant_cost(v, duration, prob.dt, prob.horizon) for v in prob.variants)
        units.append((prob, cost))
    return units


def horizon_sweep_units(sweep: HorizonSweep, quick: bool = False) -> Units:
    """The units of :func:`ride_opt.bench.horizon.run_horizon_sweep`, one per road x seed x horizon
    (the baselines with the first horizon), in the order it reports them."""
    first = sweep.problem(sweep.roads[0][0], sweep.roads[0][1], sweep.seeds[0], sweep.horizons[0], sweep.mpc_variants)
    duration = first.quick_duration_s if quick else first.duration_s
    units = []
    for road, _ in sweep.roads:
        for seed in sweep.seeds:
            for k, n in enumerate(sweep.horizons):
                c = sum(seat_variant_cost(v, duration, first.dt, n) for v in sweep.mpc_variants)
                if k == 0:
                    c += MPC_BASE_S + sum(seat_variant_cost(v, duration, first.dt) for v in sweep.baselines)
                units.append((f"{road} seed {seed} N = {n}", c))
    return units


def bench_controller_units(rows: Iterable[tuple[str, int | None]], quick: bool = False, passes: int | None = None,
                           loop_duration_s: float | None = None, step_duration_s: float | None = None) -> Units:
    """The units of :func:`ride_opt.bench.controller_timing.time_controllers`, one per ``(name, horizon)`` row:
    ``passes`` timed 1-d.o.f. seat loops and one full-truck closed loop."""
    passes = passes if passes is not None else (1 if quick else 3)
    step_T = step_duration_s or (5.0 if quick else 20.0)
    loop_T = loop_duration_s or (12.0 if quick else 120.0)
    units = []
    for name, horizon in rows:
        f, build = controller_cost(name)
        h = max(1.0, (horizon or 10) / 10.0) ** 0.5
        units.append((f"{name} N={horizon}", passes * seat_variant_cost(name, step_T, 0.01, horizon)
                      + build + PLAIN_SIM_S_PER_S * f * h * loop_T))
    return units


#: the 1-d.o.f. seat loop of the MPC suite: s per simulated s (passive, dt 0.01; x sqrt(N / 10) for a
#: horizon N), per variant build, and per problem (the recorded seat-mount acceleration)
MPC_SEAT_S_PER_S = 0.005
MPC_SEAT_BUILD_S = 0.07
MPC_BASE_S = 0.4


def model_units() -> dict[str, Units]:
    """The three model stages (each one unit): modes (two modal analyses), static loads, beaming."""
    return {"modes": [("modal analyses", 0.05)], "static_loads": [("static loads", 0.02)],
            "beaming": [("beaming", 0.05)]}


def controller_spec_costs(seeds_smooth: int, seeds_gravel: int, seeds_mpc: int | None, duration_s: float,
                          mpc_duration_s: float | None, n_extra: int = 2,
                          controllers: Sequence[str] | None = None) -> list[float]:
    """Expected wall s of each simulation of the controller stage (the specs of
    :func:`ride_opt.study.stage_control.controllers_stage`; ``n_extra`` fuzzy configurations, FSO1/FSO2).

    An IPOPT preset is simulated by its solver twin (:func:`ride_opt.study.runs.run_as`), and a
    twin the stage already runs as a row of its own is not run twice.
    """
    from ride_opt.control.registry import controller_names
    from ride_opt.study.runs import run_as

    names = list(controller_names() if controllers is None else controllers)
    basic = [c for c in names if not controller_entry(c).predictive]
    mpc = [c for c in names if controller_entry(c).predictive]
    if "weighted_nmpc" in mpc and "weighted_nmpc_thesis" not in mpc:
        mpc.append("weighted_nmpc_thesis")
    runs: dict[tuple[str, tuple[tuple[str, Any], ...]], str] = {}
    for c in mpc:
        how = run_as(c)
        runs.setdefault((how.run_controller, tuple(sorted(how.options.items()))), how.run_controller)
    costs = []
    for n in (seeds_smooth, seeds_gravel):
        costs += [run_cost(c, duration_s) for c in basic for _ in range(n)]
        costs += [run_cost(c, duration_s if mpc_duration_s is None else mpc_duration_s)
                  for c in runs.values() for _ in range(n if seeds_mpc is None else seeds_mpc)]
        costs += [run_cost("fuzzy", duration_s)] * (n_extra * n)
    return costs


def crosscheck_plan_costs(duration_s: float, n_seeds: int = 1, controllers: Sequence[str] | None = None) -> list[float]:
    """Expected wall s of the cross-check's IPOPT runs (each twinned preset on ``n_seeds`` seeds)."""
    from ride_opt.study.crosscheck import twinned_controllers

    return [run_cost(c, duration_s) for c in twinned_controllers(controllers) for _ in range(n_seeds)]


def controllers_units(run_costs: Iterable[float], workers: int, duration_s: float,
                      crosscheck: Iterable[float] = ()) -> Units:
    """The controller stage: the runs (one batch), the IPOPT cross-check runs (``crosscheck``: their
    costs, one batch), the figures (two gravel stroke runs and the plots)."""
    fig = min(duration_s, 120.0)
    return [("controller runs", batch_cost(run_costs, workers)),
            ("solver cross-check", batch_cost(crosscheck, workers)),
            ("figures", 2 * (0.1 + PLAIN_SIM_S_PER_S * fig) + 4 * FIGURE_S)]


def crosscheck_costs(points: Iterable[PointSpec]) -> list[float]:
    """Expected wall s of the IPOPT runs of the solver cross-check (the twins' rows are already run)."""
    return [point_cost(p) for p in points]


def bump_stop_costs(seeds: int, duration_s: float, n_curves: int = 3) -> list[float]:
    """Expected wall s of each run of the bump-stop sensitivity (passive, skyhook, fuzzy, quadrant per curve)."""
    return [run_cost(c, duration_s) for _ in range(n_curves) for c in ("passive", "skyhook", "fuzzy", "quadrant")
            for _ in range(seeds)]


def gravel_ensemble_points(seeds: int, duration_s: float) -> tuple[PointSpec, ...]:
    """The points of the gravel seed ensemble (``problems/sweeps/gravel_controllers.toml`` with ``seeds`` x
    ``duration_s``: :func:`ride_opt.sweep.runner.gravel_comparison_spec`)."""
    from ride_opt.sweep.runner import gravel_comparison_spec

    return gravel_comparison_spec(int(seeds), float(duration_s)).points


def reproduce_plan(cfg: Mapping[str, Any], quick: bool, wanted: Collection[str], workers: int) -> dict[str, float]:
    """Expected wall s of every stage ``ride-opt reproduce`` will run, in order: ``{stage: cost}``.

    ``cfg`` is the run size (``ride_opt.study.pipeline.SETTINGS``), ``wanted`` the stages asked for.
    """
    plan = {}
    for name, units in model_units().items():
        plan[name] = sum(c for _, c in units)
    plan["ride"] = sum(c for _, c in ride_units(cfg["ride_seeds"], cfg["ride_duration_s"], workers))
    plan["design"] = sum(c for _, c in design_units(quick))
    plan["rls"] = sum(c for _, c in rls_units())
    costs = controller_spec_costs(cfg["seeds_smooth"], cfg["seeds_gravel"], cfg["seeds_mpc"],
                                  cfg["controller_duration_s"], cfg["mpc_duration_s"])
    check = crosscheck_plan_costs(cfg["controller_duration_s"] if cfg["mpc_duration_s"] is None else cfg["mpc_duration_s"],
                                  len(cfg.get("crosscheck_seeds", (0,))))
    plan["controllers"] = sum(c for _, c in controllers_units(costs, workers, cfg["controller_duration_s"], check))
    if "controllers" in wanted and cfg["gravel_sweep_seeds"]:
        from ride_opt.study.runs import run_as

        pts = gravel_ensemble_points(cfg["gravel_sweep_seeds"], 120.0)
        shared = cfg["seeds_gravel"] if cfg["controller_duration_s"] == 120.0 else 0   # run by the controller stage
        seen, pc = set(), []
        for p in pts:
            how = run_as(p.controller)
            assert p.seed is not None  # every point of the seed ensemble has its seed
            key = (how.run_controller, tuple(sorted(how.options.items())), p.seed)
            if key not in seen and p.seed >= shared:
                seen.add(key)
                pc.append(run_cost(how.run_controller, p.duration_s, p.dt))
        plan["controllers: gravel seed ensemble"] = batch_cost(pc, workers)
    if "controllers" in wanted:
        plan["controllers: bump-stop sensitivity"] = batch_cost(
            bump_stop_costs(1 if quick else 3, 30.0 if quick else 120.0), workers)
    plan["mpc"] = sum(c for _, c in mpc_units(quick))
    return {k: v for k, v in plan.items() if k in wanted or k.startswith("controllers: ")}


#: ``ride-opt calibrate``: the least-squares fit of the modes and static loads, s
CALIBRATE_S = 3.0


def frame_study_cost(n_frequencies: int = 17) -> float:
    """Expected wall s of :func:`ride_opt.design.frame.frame_study` (about 4.5 s for the default 17 frequencies)."""
    return 0.5 + 4.0 * n_frequencies / 17.0


def ride_command_cost(method: str, controller: str, duration_s: float, dt: float = 0.01, plots: bool = False) -> float:
    """Expected wall s of ``ride-opt ride`` (one run; figures if ``plots``)."""
    c = RIDE_FD_S if method == "frequency" else run_cost(controller, duration_s, dt)
    return c + (4 * FIGURE_S if plots else 0.0)
