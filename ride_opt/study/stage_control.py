"""Study stages on seat control: RLS (Table 5.2), controllers (Tables 5.4, 5.5, §5.6), MPC benchmarks, timing."""


from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_opt.analysis import reference
from ride_opt.analysis.simulate import simulate
from ride_opt.control import diagnostics
from ride_opt.control.base import DamperLimits, FixedDampingController
from ride_opt.control.registry import controller_entry, controller_for_truck, controller_names
from ride_opt.control.rls import estimate_seat
from ride_opt.plotting import figures
from ride_opt.study import costs
from ride_opt.study.common import (
    CHANGE_CONVENTION,
    STUDY_METRICS,
    StageWork,
    change_pct,
    mean_ci,
    paired_change,
    print_rounding_pp,
    ref,
    ref_pp,
    rounding_tolerance_pct,
    run_points,
    seed_accounting,
    time_points,
)
from ride_opt.units import mph

if TYPE_CHECKING:
    from ride_opt.bench.mpc_suite import BenchResult
    from ride_opt.params import TruckParameters
    from ride_opt.study.runs import RunCache
    from ride_opt.sweep.runner import ControllerComparison

ROADS = (("smooth_highway", 60.0), ("gravel", 40.0))


def rls_stage(truck: TruckParameters, duration_s: float = 30.0, seed: int = 0, progress: Any = None) -> dict[str, Any]:
    """RLS estimate of m_s and k_s on the full truck, smooth highway 60 mph, damper at c_min, 200 Hz (§5.5).

    ``progress``: a :class:`~ride_opt.runtime.progress.Progress` (units of :func:`ride_opt.study.costs.rls_units`).
    """
    work = StageWork(progress, costs.rls_units(duration_s))
    seat = truck.seat
    ctrl = FixedDampingController(seat.c_min, limits=DamperLimits(seat.c_min, seat.c_max, seat.c_passive), dt=0.005)
    sim = simulate(truck, "smooth_highway", mph(60), duration_s, seed=seed, controller=ctrl, dt=0.005, substeps=1,
                   settle_s=0.0)
    work.done("identification run")
    o = sim.outputs
    res = estimate_seat(o["seat_accel"], o["seat_stroke"], o["seat_stroke_rate"], sim.damping, dt=0.005,
                        forgetting=0.98, p0=1e4, snr=50.0, snr_kind="db", seed=seed + 1,
                        true_mass_kg=truck.m_s, true_k_N_per_m=truck.k_s)
    work.done("RLS estimate")
    t52 = reference.TABLE_5_2
    d = res.to_dict()
    mass_err = 100 * (res.mass_kg / truck.m_s - 1)
    k_err = 100 * (res.k_N_per_m / truck.k_s - 1)
    th_m = 100 * (t52["mass_kg"][1] / t52["mass_kg"][0] - 1)
    th_k = 100 * (t52["stiffness_N_per_m"][1] / t52["stiffness_N_per_m"][0] - 1)
    return {"mass_kg": dict(ref(res.mass_kg, t52["mass_kg"][1], "kg"), true_value=truck.m_s,
                            thesis_true_value=t52["mass_kg"][0]),
            "stiffness_N_per_m": dict(ref(res.k_N_per_m, t52["stiffness_N_per_m"][1], "N/m"), true_value=truck.k_s,
                                      thesis_true_value=t52["stiffness_N_per_m"][0]),
            "mass_error_pct": dict(ref_pp(mass_err, th_m), target="|error| < 1 %", met=abs(mass_err) < 1.0),
            "stiffness_error_pct": dict(ref_pp(k_err, th_k), target="|error| < 2 %", met=abs(k_err) < 2.0),
            "c_optimal_from_estimate": res.c_optimal,
            "estimated_gains_ride": _estimated_gains_ride(truck, res, seat, work=work),
            "settings": {"duration_s": duration_s, "fs_hz": 200, "forgetting": 0.98, "P0": "1e4 I", "snr": "50 dB",
                         "damper": f"c_min = {seat.c_min:g} N s/m", "road": "smooth_highway 60 mph", "seed": seed},
            "estimate": {k: d[k] for k in d if k in ("mass_kg", "k_N_per_m", "mass_error_pct", "k_error_pct")}}


def _estimated_gains_ride(truck, estimate, seat, duration_s=120.0, work=None):
    """The scheme of Fig. 5.18: skyhook and fuzzy gains from the RLS estimate vs the nominal ones (smooth highway)."""
    from ride_opt.control.fuzzy import FuzzySwitchController
    from ride_opt.control.skyhook import SkyhookController

    limits = DamperLimits(seat.c_min, seat.c_max, seat.c_passive)
    out = {}
    for name, cls in (("skyhook", SkyhookController), ("fuzzy", FuzzySwitchController)):
        vals = {}
        for label, ctrl in (("estimated", cls.from_estimate(estimate, limits=limits, dt=0.01)),
                            ("nominal", controller_for_truck(name, truck))):
            sim = simulate(truck, "smooth_highway", mph(60), duration_s, seed=0, controller=ctrl)
            vals[label] = sim.metrics["weighted_rms_g"]["vertical"]
            if work is not None:
                work.done(f"ride {2 * len(out) + len(vals)}/4")
        vals["difference_pct"] = 100.0 * (vals["estimated"] / vals["nominal"] - 1.0)
        out[name] = vals
    return out


def _summary(runs, name, road):
    """Seed statistics of one controller on one road, with the seed accounting and every seed's diagnostics."""
    group = [r for r in runs if _name(r) == name and r["road"] == road]
    acct = seed_accounting(group)
    rs = [r for r in group if r["status"] == "ok"]
    solver = group[0].get("solver", "own") if group else "own"
    if not rs:
        return {"status": "failed", "errors": [f["error"] for f in acct["failed"]][:3], "solver": solver, **acct}
    pick = lambda k: [r[k] for r in rs]  # noqa: E731
    out = {"seeds": [r["seed"] for r in rs], "solver": solver,
           "vertical_g": mean_ci(pick("weighted_rms_vertical_g")),
           "longitudinal_g": mean_ci(pick("weighted_rms_longitudinal_g")),
           "total_g": mean_ci(pick("weighted_rms_total_g")),
           "max_stroke_m": mean_ci(pick("max_seat_stroke_m")),
           "bump_stop_contacts": {"per_seed": pick("bump_stop_contacts"), "mean": float(np.mean(pick("bump_stop_contacts")))},
           "wall_s_per_run": float(np.median([r["details"]["sim_wall_s"] for r in rs])),
           "duration_s": rs[0]["duration_s"], **acct,
           "per_seed": {"vertical_g": {r["seed"]: r["weighted_rms_vertical_g"] for r in rs},
                        "total_g": {r["seed"]: r["weighted_rms_total_g"] for r in rs}}}
    if all(r.get("weighted_rms_bands_vertical_g") is not None and r.get("weighted_rms_bands_total_g") is not None
           for r in rs):   # the thesis' band method (§3.3, eq. 3.17), beside the filtered values
        out["vertical_bands_g"] = mean_ci(pick("weighted_rms_bands_vertical_g"))
        out["total_bands_g"] = mean_ci(pick("weighted_rms_bands_total_g"))
        out["per_seed"]["vertical_bands_g"] = {r["seed"]: r["weighted_rms_bands_vertical_g"] for r in rs}
        out["per_seed"]["total_bands_g"] = {r["seed"]: r["weighted_rms_bands_total_g"] for r in rs}
    out["diagnostics"] = diagnostics.combine(r.get("diagnostics") or {} for r in rs)
    out["diagnostics_per_seed"] = [dict(r.get("diagnostics") or {}, seed=r["seed"]) for r in rs]
    return out


def _name(row):
    """The name a run is summarised under: a labelled configuration's label (FSO1, ...), else its controller."""
    return row["controller"] if row["design"] == "baseline" else row["design"]


def shared_metrics() -> tuple[str, ...]:
    """The metrics of every run the controller stage and the gravel ensemble share (both stages' metrics)."""
    from ride_opt.sweep.runner import gravel_comparison_spec

    return tuple(dict.fromkeys(STUDY_METRICS + tuple(gravel_comparison_spec(1, 120.0).metrics)))


#: road and seeds on which the IPOPT presets run themselves against their SQP twins (the gravel road:
#: the stroke bound is active there, so it is where the solvers' paths can part)
CROSSCHECK_ROAD = "gravel"


def controllers_stage(fig_dir: str | None, seeds_smooth: int = 3, seeds_gravel: int = 5, seeds_mpc: int | None = None,
                      duration_s: float = 120.0, mpc_duration_s: float | None = None,
                      extra_configs: dict[str, dict[str, Any]] | None = None, workers: int | None = None,
                      progress: Any = None, truck_file: str = "baseline_rear_cab",
                      controllers: Sequence[str] | None = None, cache: RunCache | None = None,
                      crosscheck_seeds: Sequence[int] = (0,)) -> dict[str, Any]:
    """Full-truck controller comparison (Tables 5.4, 5.5; §5.6) and FSO1/FSO2 configurations.

    ``controllers``: registry names to compare (default: every registered controller).
    Every controller runs the same road seeds and duration (``seeds_mpc`` /
    ``mpc_duration_s`` may reduce them for the preview controllers; their change % is
    then still paired with passive on the seeds they ran, and the row says which).
    Each row's ``vertical_change_pct`` / ``total_change_pct`` follows
    :data:`ride_opt.study.common.CHANGE_CONVENTION`, paired by seed against passive.

    ``extra_configs``: ``{label: {"truck": ..., "truck_overrides": {...}, "controller": ...}}``
    (e.g. FSO1/FSO2 from the design stage).

    An IPOPT preset is simulated with its converged SQP twin (:mod:`ride_opt.study.runs`; every
    row has ``solver``), and runs itself on ``crosscheck_seeds`` of the gravel road against it
    (``solver_crosscheck``, :func:`ride_opt.study.crosscheck.solver_crosscheck`: ``status =
    "failed"`` beyond the solver tolerance).  ``cache``: a :class:`~ride_opt.study.runs.RunCache`
    shared with the gravel ensemble (the same simulations are run once).
    """
    from ride_opt.study.crosscheck import solver_crosscheck, twinned_controllers
    from ride_opt.study.runs import RunCache, missing_points, run_shared

    cache = cache if cache is not None else RunCache()
    metrics = shared_metrics()
    names_all = list(controller_names() if controllers is None else controllers)
    basic = [c for c in names_all if not controller_entry(c).predictive]
    mpc = [c for c in names_all if controller_entry(c).predictive]
    if "weighted_nmpc" in mpc and EQ_5_29_NAME not in mpc:  # the thesis' weighted cost (eq. 5.29) beside ours
        mpc.append(EQ_5_29_NAME)
    specs = []
    for road, speed in ROADS:
        n_seeds = seeds_smooth if road == "smooth_highway" else seeds_gravel
        for name in basic:
            specs += [{"truck": str(truck_file), "road": road, "speed_mph": speed, "duration_s": duration_s,
                       "seed": s, "controller": name, "dt": 0.01, "metrics": metrics} for s in range(n_seeds)]
        for name in mpc:
            specs += [{"truck": str(truck_file), "road": road, "speed_mph": speed,
                       "duration_s": duration_s if mpc_duration_s is None else mpc_duration_s,
                       "seed": s, "controller": name, "dt": 0.01, "metrics": metrics}
                      for s in range(n_seeds if seeds_mpc is None else seeds_mpc)]
        for label, cfg in (extra_configs or {}).items():
            specs += [dict(cfg, road=road, speed_mph=speed, duration_s=duration_s, seed=s, dt=0.01, label=label,
                           metrics=metrics) for s in range(n_seeds)]
    points = time_points(specs)
    check = [p for p in points if p.road == CROSSCHECK_ROAD and p.seed in tuple(crosscheck_seeds)
             and p.design == "baseline" and p.controller in twinned_controllers(mpc)]
    from ride_opt.runtime.executors import default_workers

    w = workers or default_workers()
    work = StageWork(progress, costs.controllers_units([costs.point_cost(p) for p in missing_points(points, cache)],
                                                       w, duration_s, costs.crosscheck_costs(check)))
    runs = run_shared(points, cache, workers, work.part("controller runs"), "controller runs")
    work.done("controller runs")
    out: dict[str, Any] = {"by_road": {}, "figures": []}
    for road, _ in ROADS:
        names = basic + mpc + list((extra_configs or {}).keys())
        table = {n: _summary(runs, n, road) for n in names}
        base = table["passive"]
        for n, row in table.items():
            if row.get("status") == "failed" or n == "passive" or base.get("status") == "failed":
                continue
            same_duration = row["duration_s"] == base["duration_s"]
            for key in ("vertical", "total", "vertical_bands", "total_bands"):
                if f"{key}_g" not in base["per_seed"] or f"{key}_g" not in row["per_seed"]:
                    continue
                pc = paired_change(base["per_seed"][f"{key}_g"], row["per_seed"][f"{key}_g"]) if same_duration \
                    else {"change_pct": None, "se_pp": None, "seeds": []}
                row[f"{key}_change_pct"] = pc["change_pct"]
                row[f"{key}_change_se_pp"] = pc["se_pp"]
            row["paired_seeds"] = pc["seeds"]
        out["by_road"][road] = table
    out["change_convention"] = CHANGE_CONVENTION + ", paired by seed against passive"
    out["tolerance_rule"] = TOLERANCE_RULE
    out["thesis_comparison"] = thesis_comparison(out["by_road"])
    from ride_opt.params import load_truck

    out["solver_crosscheck"] = solver_crosscheck(check, load_truck(truck_file).seat, cache, workers,
                                                 work.part("solver cross-check"))
    work.done("solver cross-check")
    if fig_dir:
        notes = {n: f"{mpc_duration_s:g} s runs" for n in mpc if mpc_duration_s not in (None, duration_s)}
        notes.update({label: f"{cfg.get('controller')}, {os.path.splitext(os.path.basename(str(cfg.get('truck'))))[0]}"
                             " with optimal mounts" for label, cfg in (extra_configs or {}).items()})
        out["figures"] = controller_figures(fig_dir, min(duration_s, 120.0), truck_file, runs=runs,
                                            by_road=out["by_road"], notes=notes)
    work.done("figures")
    for r in runs:  # the spectra were for the figures only
        (r.get("details") or {}).pop("third_octave", None)
    return out


#: our rows compared with each thesis row: the thesis' weighted MPC (eq. 5.29 cost) and our variant of it
#: (eq. 5.29 plus the W_k terminal cost, preset weighted_nmpc of ride_opt.control.mpc.presets) both
OURS_FOR_THESIS = {"weighted_nmpc": (("weighted_nmpc_thesis", "eq. 5.29 cost (the thesis')"),
                                     ("weighted_nmpc", "ours: eq. 5.29 + W_k terminal cost"))}
#: registry name of the thesis' weighted-MPC cost (eq. 5.29, no terminal cost), run beside ours
EQ_5_29_NAME = "weighted_nmpc_thesis"


def _g_tolerance(thesis_value, stats):
    """Tolerance (%) of a weighted RMS or stroke vs the thesis: its print rounding plus two standard errors of our mean."""
    return rounding_tolerance_pct(thesis_value, stats)


def _pp_tolerance(thesis_pct, row, key):
    """Tolerance (pp) of a change % vs the thesis: its print rounding plus two standard errors of our paired change."""
    se = row.get(f"{key}_change_se_pp") or 0.0
    return print_rounding_pp(thesis_pct) + 2.0 * se


def _pp_ref(ours: dict[str, Any], thesis_pct: float | None, key: str) -> dict[str, Any]:
    """:func:`~ride_opt.study.common.ref_pp` of a controller's paired change, with its per-seed scatter.

    The scatter (standard deviation of the per-seed change, ``se sqrt(n)``) gives the seeds a
    row whose tolerance covers the thesis effect would need.
    """
    n = len(ours.get("paired_seeds") or [])
    se = ours.get(f"{key}_change_se_pp")
    scatter = None if se is None or n < 2 else float(se) * math.sqrt(n)
    return ref_pp(ours.get(f"{key}_change_pct"), thesis_pct,
                  None if thesis_pct is None else _pp_tolerance(-thesis_pct, ours, key), scatter_pp=scatter, seeds=n)


def _ours(by_road, road, thesis_name):
    for name, label in OURS_FOR_THESIS.get(thesis_name, ((thesis_name, ""),)):
        row = by_road[road].get(name, {})
        if row and row.get("status") != "failed":
            yield name, label, row


#: what each compared quantity is computed by: the thesis' method (§3.3: "The Matlab function pwelch was used to
#: obtain the frequency domain response from the time history results", eq. 3.15-3.16 1/3-octave band RMS,
#: eq. 3.17 weighted at the band centres, eq. 3.18 total) -- our ``weighted_rms_bands_g``; the ISO 2631-1 §6.1
#: filter method (``weighted_rms_g``) only where a run has no band values
THESIS_METRIC = ("weighted_rms_bands_g: Welch PSD, 1/3-octave bands (eq. 3.15-3.16), weights at the band centres "
                 "(eq. 3.17), total by eq. 3.18 -- the method of thesis §3.3 ('pwelch ... 1/3 octave band')")
FILTER_METRIC = "weighted_rms_g: ISO 2631-1 §6.1 Wk/Wd filters in time (not the thesis' method; no band values in the run)"


def _metric_key(ours, key):
    """``key + "_bands"`` (the thesis' band method) if the row has it, else ``key`` (the filter method)."""
    return f"{key}_bands" if f"{key}_bands_g" in ours else key


TOLERANCE_RULE = ("tolerance = half a unit of the thesis' last printed digit + two standard errors of our seed "
                  "mean (for % rows: of the per-seed paired change vs passive); one seed: print rounding only")


def thesis_comparison(by_road: dict[str, dict[str, dict[str, Any]]]) -> list[dict[str, Any]]:
    """Each thesis number next to ours: Table 5.4 (vertical), Table 5.5 (total), §5.6 text.

    The thesis prints improvements (+ = better); they are compared here as changes
    (``-improvement``, :data:`ride_opt.study.common.CHANGE_CONVENTION`).  Each row carries
    its tolerance (:data:`TOLERANCE_RULE`); wall times are not checked (other machine,
    other solver).
    """
    rows = []
    for road, table in reference.TABLE_5_4.items():
        for name, (vert, imp, stroke, t120) in table.items():
            for ours_name, label, ours in _ours(by_road, road, name):
                v = _metric_key(ours, "vertical")
                rows.append({"table": "5.4", "road": road, "controller": ours_name, "variant": label,
                             "metric": THESIS_METRIC if v.endswith("_bands") else FILTER_METRIC,
                             "vertical_g": ref(ours[f"{v}_g"]["mean"], vert, "g", _g_tolerance(vert, ours[f"{v}_g"])),
                             "vertical_change": _pp_ref(ours, None if imp is None else -imp, v),
                             "max_stroke_m": ref(ours["max_stroke_m"]["mean"], stroke, "m",
                                                 _g_tolerance(stroke, ours["max_stroke_m"])),
                             "wall_s_120s": ref(ours["wall_s_per_run"] * 120.0 / ours["duration_s"], t120, "s")})
    from ride_opt.comfort import comfort_class
    from ride_opt.units import G

    for road, table55 in reference.TABLE_5_5.items():
        for name, (tot, imp, cls) in table55.items():
            for ours_name, label, ours in _ours(by_road, road, name):
                t = _metric_key(ours, "total")
                c = comfort_class(ours[f"{t}_g"]["mean"] * G).label
                rows.append({"table": "5.5", "road": road, "controller": ours_name, "variant": label,
                             "metric": THESIS_METRIC if t.endswith("_bands") else FILTER_METRIC,
                             "total_g": ref(ours[f"{t}_g"]["mean"], tot, "g", _g_tolerance(tot, ours[f"{t}_g"])),
                             "total_change": _pp_ref(ours, None if imp is None else -imp, t),
                             "comfort_class": {"value": c, "thesis": cls, "within_tolerance": c == cls,
                                               "tolerance": "same ISO 2631-1 class"}})
    for road, table56 in reference.SECTION_5_6_VERTICAL.items():
        for name, imp56 in table56.items():
            for ours_name, label, ours in _ours(by_road, road, name):
                v = _metric_key(ours, "vertical")
                rows.append({"table": "§5.6", "road": road, "controller": ours_name, "variant": label,
                             "metric": THESIS_METRIC if v.endswith("_bands") else FILTER_METRIC,
                             "vertical_change": _pp_ref(ours, -imp56, v)})
    return rows


def _ensemble_id(point):
    """What tells the ensemble's points apart (their ``key`` also hashes the sweep's metrics and name)."""
    return (point.road, point.speed_mph, point.controller, point.horizon, point.seed, point.truck)


def gravel_ensemble_stage(seeds: int = 20, duration_s: float = 120.0, workers: int | None = None,
                          progress: Any = None, cache: RunCache | None = None,
                          fig_dir: str | None = None) -> ControllerComparison:
    """The gravel seed ensemble (:func:`ride_opt.sweep.runner.gravel_controller_comparison`'s sweep and
    statistics) with the study's shared runs.

    Every point of ``problems/sweeps/gravel_controllers.toml`` (``seeds`` x ``duration_s``) is
    evaluated through ``cache`` (:func:`ride_opt.study.runs.run_shared`): the seeds the controller
    stage already ran are not run again, and an IPOPT preset is simulated by its converged SQP
    twin (each controller's ``solver`` says which).  ``progress``: a
    :class:`~ride_opt.runtime.progress.Progress` in its stage, advanced per point by its
    expected cost (:func:`ride_opt.study.costs.point_cost`).  ``fig_dir``: where the ensemble's
    figure goes (:data:`ENSEMBLE_FIGURE`, :func:`ride_opt.sweep.plots.plot_ensemble_distribution` of the
    weighted vertical RMS); None: no figure.  Returns the
    :class:`~ride_opt.sweep.runner.ControllerComparison` (its ``figures``: the PNG written).
    """
    import time
    from dataclasses import replace

    from ride_opt.runtime.executors import default_workers
    from ride_opt.study.runs import RunCache, missing_points, run_shared
    from ride_opt.sweep.results import summarize
    from ride_opt.sweep.runner import comparison_from_summary, gravel_comparison_spec

    cache = cache if cache is not None else RunCache()
    t0 = time.perf_counter()
    spec = gravel_comparison_spec(seeds, duration_s)
    metrics = shared_metrics()
    pts = [replace(p, metrics=metrics, details=True) for p in spec.points]
    todo = missing_points(pts, cache)
    work = StageWork(progress, [("ensemble points", costs.batch_cost([costs.point_cost(p) for p in todo],
                                                                     workers or default_workers()))])
    rows = run_shared(pts, cache, workers, work.part("ensemble points"), "ensemble points")
    work.done("ensemble points")
    summary = summarize(rows, spec.metrics, spec.group_by, baseline="passive", expected=pts)
    comp = comparison_from_summary(spec, summary, wall_s=time.perf_counter() - t0, executor="local")
    solver = {r["controller"] + (f"_N{r['horizon']}" if r.get("horizon") is not None else ""): r["solver"] for r in rows}
    for name, entry in comp.controllers.items():
        entry["solver"] = solver.get(name, "own")
    comp.parameters["simulations"] = len(todo)
    comp.parameters["rows_shared_with_the_controller_stage"] = len(pts) - len(todo)
    if fig_dir is not None:
        from ride_opt.sweep.plots import plot_ensemble_distribution

        p = comp.parameters
        comp.figures = [plot_ensemble_distribution(
            rows, summary, os.path.join(fig_dir, ENSEMBLE_FIGURE),
            title=f"gravel {p['speed_mph']:g} mph, {p['seeds']} seeds x {p['duration_s']:g} s")]
    return comp


#: file of the gravel ensemble's figure in the study's figures folder
ENSEMBLE_FIGURE = "gravel_seed_ensemble.png"


BUMP_STOPS = {"soft (5e4 N/m, 5 mm)": {"k_stop_N_per_m": 5e4, "transition_m": 0.005},
              "default (1e5 N/m, 2 mm)": {"k_stop_N_per_m": 1e5, "transition_m": 0.002},
              "stiff (5e5 N/m, 2 mm)": {"k_stop_N_per_m": 5e5, "transition_m": 0.002}}


def bump_stop_sensitivity(seeds: int = 3, duration_s: float = 120.0, workers: int | None = None, progress: Any = None,
                          truck_file: str = "baseline_rear_cab") -> dict[str, Any]:
    """How the gravel controller results move with the (unpublished) bump-stop curve (not published in the thesis)."""
    names = ("passive", "skyhook", "fuzzy", "quadrant")
    specs = [{"truck": str(truck_file), "road": "gravel", "speed_mph": 40.0, "duration_s": duration_s,
              "seed": s, "controller": n, "dt": 0.01, "bump_stop": stop, "label": label}
             for label, stop in BUMP_STOPS.items() for n in names for s in range(seeds)]
    points = time_points(specs)
    from ride_opt.runtime.executors import default_workers

    work = StageWork(progress, [("bump-stop runs", costs.batch_cost([costs.point_cost(p) for p in points],
                                                                    workers or default_workers()))])
    runs = run_points(points, workers, work.part("bump-stop runs"), "bump-stop runs")
    work.done("bump-stop runs")
    out = {}
    for label in BUMP_STOPS:
        rows = {}
        for n in names:
            group = [r for r in runs if r["design"] == label and r["controller"] == n]
            rs = [r for r in group if r["status"] == "ok"]
            if not rs:
                rows[n] = {"status": "failed", **seed_accounting(group)}
                continue
            rows[n] = {**seed_accounting(group),
                       "diagnostics": diagnostics.combine(r.get("diagnostics") or {} for r in rs),
                       "vertical_g": float(np.mean([r["weighted_rms_vertical_g"] for r in rs])),
                       "total_g": float(np.mean([r["weighted_rms_total_g"] for r in rs])),
                       "contacts_per_run": float(np.mean([r["bump_stop_contacts"] for r in rs]))}
        p = rows["passive"].get("vertical_g")
        for n in names[1:]:
            if p is not None and "vertical_g" in rows[n]:
                rows[n]["vertical_change_pct"] = change_pct(p, rows[n]["vertical_g"])
        out[label] = {"bump_stop": BUMP_STOPS[label], "controllers": rows}
    return {"road": "gravel 40 mph", "seeds": seeds, "duration_s": duration_s, "curves": out,
            "change_convention": CHANGE_CONVENTION}


def controller_figures(fig_dir: str, duration_s: float, truck_file: str = "baseline_rear_cab", runs: list[dict[str, Any]] | None = None,
                       by_road: dict[str, dict[str, dict[str, Any]]] | None = None,
                       notes: dict[str, str] | None = None) -> list[str]:
    """Fig. 5.19 / 5.21 (controller comparison per road) and Fig. 5.9 / 5.40 (gravel strokes).

    ``runs`` (the controller stage's runs; seed 0 rows carry their 1/3-octave spectra in ``details``) give one spectrum per
    configuration the study ran (every controller, MPC variants, FSO1/FSO2); ``by_road`` the
    seed means for the summary panel.  Without ``runs`` the four basic controllers are
    simulated here.
    """
    from ride_opt.params import load_truck

    truck = load_truck(truck_file)
    paths = []
    for road, speed, fig in (("smooth_highway", 60.0, "fig5_19"), ("gravel", 40.0, "fig5_21")):
        spectra = {}
        for r in runs or []:
            if r["road"] == road and r["seed"] == 0 and r["status"] == "ok" and "third_octave" in (r.get("details") or {}):
                spectra[_name(r)] = r["details"]["third_octave"]
        if not runs:
            for name in ("passive", "skyhook", "fuzzy", "quadrant"):
                sim = simulate(truck, road, mph(speed), duration_s, seed=0, controller=controller_for_truck(name, truck))
                spectra[name] = sim.metrics["third_octave"]
        summary = None
        if by_road:
            summary = {n: {"vertical_g": row["vertical_g"]["mean"], "max_stroke_m": row["max_stroke_m"]["mean"]}
                       for n, row in by_road[road].items() if row.get("status") != "failed"}
        label = f"{road.replace('_', ' ')} {speed:g} mph"
        paths.append(figures.controller_comparison_figure(os.path.join(fig_dir, f"{fig}_controllers_{road}.png"),
                                                          label + " (seed 0 spectra)", spectra, summary=summary,
                                                          notes=notes))
    for name, num in (("skyhook", "fig5_9"), ("quadrant", "fig5_40")):
        sim = simulate(truck, "gravel", mph(40.0), duration_s, seed=0, controller=controller_for_truck(name, truck))
        paths.append(figures.stroke_figure(os.path.join(fig_dir, f"{num}_strokes_{name}_gravel.png"), sim,
                                           f"{name}, gravel 40 mph, seed 0"))
    return paths


def mpc_stage(quick: bool = False, progress: Any = None) -> dict[str, Any]:
    """The MPC benchmark suite (problems/mpc) with every variant: :func:`run_mpc_suite` as a dict."""
    return run_mpc_suite(quick=quick, progress=progress).to_dict()


def run_mpc_suite(paths: Sequence[str | os.PathLike[str]] | None = None, quick: bool = False,
                  truck: TruckParameters | str | os.PathLike[str] | None = None, progress: Any = None,
                  bound: str = "auto") -> BenchResult:
    """:func:`ride_opt.bench.mpc_suite.run_suite`, problem by problem, so that ``progress`` (a
    :class:`~ride_opt.runtime.progress.Progress`) advances per problem, weighted by
    :func:`ride_opt.study.costs.mpc_units`.  Same problems (default: the suite without the
    full-truck preview problems), rows and notes as ``run_suite(paths, quick, truck, bound)``.
    """
    from ride_opt.bench.mpc_suite import BenchResult, run_suite

    units = costs.mpc_units(quick, paths)
    work = StageWork(progress, [(u[0].name, u[1]) for u in units])
    rows, notes = [], []
    for prob, _ in units:
        part = run_suite(paths=[prob.path], quick=quick, truck=truck, bound=bound)
        rows += part.rows
        notes += [n for n in part.notes if n not in notes]
        work.done(prob.name)
    return BenchResult(rows=rows, notes=_merge_notes(notes))


def _merge_notes(notes):
    """The suite's notes of several problems, once each ("The preview ... source is" notes joined)."""
    head = "The preview (seat-mount acceleration) source is "
    sources = []
    for n in notes:
        if n.startswith(head):
            for src in n[len(head):].rstrip(".").split(" and "):
                if src not in sources:
                    sources.append(src)
    wk = [n for n in notes if n.startswith("The W_k weighting comes from")]
    out = [n for n in notes if not n.startswith(head) and (n not in wk or n == wk[0])]
    if sources:
        out.append(head + " and ".join(sorted(sources)) + ".")
    return out
