"""Full-truck runs of an MPC problem with preview sources (``preview_source`` oracle/road_sensor/wheelbase/none).

A preview predicted through the truck model needs the truck in the loop, so these problems
run :func:`ride_opt.analysis.simulate.simulate` (15-d.o.f. truck, nonlinear seat, bump stops) for
every variant instead of the 1-d.o.f. seat loop of :mod:`ride_opt.bench.mpc_suite`.  Rows:
``passive``, the non-preview controllers listed (``skyhook``, ``fuzzy``, ``lqg``), and
every MPC variant with every preview source, each row naming its ``preview_source``.
``vertical_g`` is the ISO 2631-1 ``W_k`` weighted RMS of the seat (time filtering,
:func:`ride_opt.analysis.simulate.ride_metrics_time`), ``total_g`` the combined vertical and
fore-aft value (eq. 3.18).
"""

import time
from typing import Any

from ride_opt.control.preview.road import RoadSensorSpec
from ride_opt.control.preview.sensors import check_error_settings, sensor_error_case
from ride_opt.control.preview.sources import PreviewMPCController, PreviewSpec
from ride_opt.control.registry import controller_entry

__all__ = ["TRUCK_VARIANTS", "MPC_VARIANTS", "run_truck_problem", "preview_controller", "run_preview_ride",
           "oracle_gain_share"]

MPH = 0.44704
#: non-preview controllers a truck-loop problem may list
TRUCK_VARIANTS = ("passive", "skyhook", "fuzzy", "lqg", "quadrant")
#: MPC variants that take a preview
MPC_VARIANTS = ("nmpc", "weighted_nmpc", "qp_mpc", "nmpc_sqp", "preview_mpc")


def preview_controller(variant: str, truck: Any, spec: PreviewSpec, horizon: int = 25, dt: float = 0.01,
                       weighted: bool = True, z_lim: float = 0.07) -> PreviewMPCController:
    """An MPC ``variant`` for ``truck``'s seat fed by the preview source ``spec`` (:class:`PreviewSpec`).

    Parameters
    ----------
    variant : str
        A registry MPC name (:data:`MPC_VARIANTS`).
    truck : TruckParameters
    spec : PreviewSpec
    horizon : int
        MPC steps.
    dt : float
        Control step, s.
    weighted : bool
        ``W_k``-weighted cost where the variant follows the problem's cost.
    z_lim : float
        Seat stroke bound, m.

    Returns
    -------
    PreviewMPCController
    """
    from ride_opt.control.registry import controller_for_truck

    kw: dict[str, Any] = {"horizon": horizon, "z_lim": z_lim}
    if controller_entry(variant).cost_follows_problem:
        kw["cost"] = "wk" if weighted else "accel"
    mpc = controller_for_truck(variant, truck, dt=dt, **kw)
    assert mpc is not None  # an MPC variant (the registry returns None for passive only)
    return PreviewMPCController(mpc, spec)


def _row_metrics(sim: Any) -> dict:
    m = sim.metrics
    return {"vertical_g": m["weighted_rms_g"]["vertical"], "total_g": m["weighted_rms_g"]["total"],
            "max_stroke_m": m["max_seat_stroke_m"], "bump_stop_contacts": m["bump_stop_contacts"]}


def run_preview_ride(truck: Any, variant: str, spec: PreviewSpec | None, road: str, speed_mph: float,
                     duration_s: float, seed: int, horizon: int = 25, dt: float = 0.01, weighted: bool = True,
                     z_lim: float = 0.07) -> dict:
    """One full-truck run; returns a flat dict (metrics, prediction accuracy, solver counts, wall time).

    Parameters
    ----------
    truck : TruckParameters
    variant : str
        Controller name; an MPC when ``spec`` is given.
    spec : PreviewSpec or None
        The preview source (None: a non-preview controller).
    road : str
        Road name.
    speed_mph, duration_s : float
        Speed and simulated time.
    seed : int
        Road (and sensor-noise) seed.
    horizon, dt, weighted, z_lim
        As :func:`preview_controller`.

    Returns
    -------
    dict
        ``vertical_g``, ``total_g``, strokes, ``prediction_rms_m_s2`` (RMS of predicted minus true
        seat-mount acceleration over the horizon), solver counts, ``sensor_readings`` (mounted sensor), ``wall_s``.
    """
    from ride_opt.analysis.simulate import simulate
    from ride_opt.control.registry import controller_for_truck

    t0 = time.perf_counter()
    if spec is None:
        ctl = controller_for_truck(variant, truck, dt=dt)
    else:
        ctl = preview_controller(variant, truck, spec, horizon=horizon, dt=dt, weighted=weighted, z_lim=z_lim)
    sim = simulate(truck, road, speed_mph * MPH, duration_s, seed=seed, controller=ctl, dt=dt)
    d = sim.controller.get("diagnostics", {}) or {}
    out = _row_metrics(sim)
    acc = d.get("prediction_accuracy") or {}
    budget = d.get("prediction_error_budget") or {}
    out.update(
        variant=variant, preview_source=spec.source if spec is not None else None,
        prediction_rms_m_s2=acc.get("rms_m_s2"), prediction_rms_relative=acc.get("rms_relative"),
        prediction_first_step_rms_m_s2=acc.get("first_step_rms_m_s2"),
        prediction_last_step_rms_m_s2=acc.get("last_step_rms_m_s2"),
        error_budget_rms_m_s2={k: (v or {}).get("rms_m_s2") for k, v in budget.items()},
        fallbacks=int(d.get("fallbacks", 0)), failures=int(d.get("failures", 0)) + int(d.get("safe_law", 0)),
        solver_failures=int(d.get("failures", 0)), safe_law=int(d.get("safe_law", 0)),
        max_iter=int(d.get("max_iter", 0)),
        median_solve_ms=d.get("solve_median_ms"), preview_median_ms=(d.get("preview_step_timing") or {}).get("median_ms"),
        kalman_iterations=(d.get("kalman") or {}).get("iterations"), sensor_readings=d.get("sensor_readings"),
        wall_s=time.perf_counter() - t0)
    return out


def _spec_of(problem: Any, source: str, case: str | None = None) -> PreviewSpec:
    """The :class:`PreviewSpec` of ``source`` in ``problem``; ``case``: a sensor-error case (road_sensor only)."""
    if case is None:
        sensor = RoadSensorSpec(lookahead_m=problem.lookahead_m, noise_mm=problem.sensor_noise_mm,
                                latency_ms=problem.sensor_latency_ms, rate_hz=problem.sensor_rate_hz)
        return PreviewSpec(source=source, sensor=sensor)
    _, defaults = check_error_settings(problem.sensor_errors, problem.sensor_error)
    c = sensor_error_case(case, defaults, noise_mm=problem.sensor_noise_mm, latency_ms=problem.sensor_latency_ms)
    sensor = RoadSensorSpec(lookahead_m=problem.lookahead_m, noise_mm=c.noise_mm, latency_ms=c.latency_ms,
                            rate_hz=problem.sensor_rate_hz)
    return PreviewSpec(source=source, sensor=sensor, errors=c.errors, error_budget=False)


def oracle_gain_share(passive_g: float | None, oracle_g: float | None, x_g: float) -> float | None:
    """Share of the oracle's gain over passive that ``x`` keeps: ``(passive - x) / (passive - oracle)``.

    Parameters
    ----------
    passive_g, oracle_g, x_g : float
        ``W_k`` weighted vertical RMS seat accelerations (thesis eq. 3.17), g.

    Returns
    -------
    float or None
        The share (1 = the oracle's gain); None without a passive or oracle value or when they are equal.
    """
    if passive_g is None or oracle_g is None or passive_g == oracle_g:
        return None
    return (passive_g - x_g) / (passive_g - oracle_g)


def run_truck_problem(problem: Any, quick: bool = False, row_class: type | None = None) -> list:
    """Run a truck-loop MPC problem (see module notes); returns ``row_class`` rows (``BenchRow``).

    With ``sensor_errors`` the ``road_sensor`` source gives one row per case
    (:func:`~ride_opt.control.preview.sensors.sensor_error_case`), tagged ``sensor_errors``; every row
    gets ``oracle_gain_share`` (:func:`oracle_gain_share`) from the passive row and the oracle row of
    its variant.

    Parameters
    ----------
    problem : MPCProblem
    quick : bool
        Use ``quick_duration_s``.
    row_class : type
        The row class (:class:`ride_opt.bench.mpc_suite.BenchRow`).

    Returns
    -------
    list
        The rows.
    """
    from ride_opt.params import load_truck

    if row_class is None:
        raise TypeError("run_truck_problem needs row_class (ride_opt.bench.mpc_suite.BenchRow)")
    truck = load_truck(problem.truck)
    duration = problem.quick_duration_s if quick else problem.duration_s
    sources = problem.preview_sources
    cases = tuple(getattr(problem, "sensor_errors", ()) or ())
    rows = []
    for variant in problem.variants:
        if variant in MPC_VARIANTS:
            runs: list[tuple[str, PreviewSpec | None, str]] = []
            for s in sources:
                if s == "road_sensor" and cases:
                    runs += [(variant, _spec_of(problem, s, c), c) for c in cases]
                else:
                    runs.append((variant, _spec_of(problem, s), ""))
        else:
            runs = [(variant, None, "")]
        for var, spec, case in runs:
            r = run_preview_ride(truck, var, spec, problem.road, problem.speed_mph, duration, problem.seed,
                                 horizon=problem.horizon, dt=problem.dt, weighted=problem.weighting,
                                 z_lim=problem.z_lim_m)
            rows.append(row_class(
                problem=problem.name, variant=var, horizon=problem.horizon if spec is not None else 0,
                vertical_g=r["vertical_g"], total_g=r["total_g"], max_stroke_m=r["max_stroke_m"],
                bump_stop_contacts=r["bump_stop_contacts"], median_solve_ms=r["median_solve_ms"], p99_solve_ms=None,
                wall_s=r["wall_s"], fallbacks=r["fallbacks"], failures=r["failures"],
                weighted_cost=bool(spec is not None and problem.weighting
                                   and controller_entry(var).cost_follows_problem),
                duration_s=duration, preview_source_used="15-dof truck in the loop",
                weighting_source="ride_opt.comfort (time filtering)",
                preview_source=spec.source if spec is not None else "",
                preview=spec.to_dict() if spec is not None else {},
                prediction_rms_m_s2=r["prediction_rms_m_s2"], sensor_errors=case,
                diagnostics={"error_budget_rms_m_s2": r["error_budget_rms_m_s2"],
                             "prediction_rms_relative": r["prediction_rms_relative"],
                             "preview_median_ms": r["preview_median_ms"],
                             "sensor_readings": r.get("sensor_readings")}))
    passive = next((r.vertical_g for r in rows if r.variant == "passive"), None)
    oracle = {r.variant: r.vertical_g for r in rows if r.preview_source == "oracle"}
    for r in rows:
        r.oracle_gain_share = oracle_gain_share(passive, oracle.get(r.variant, next(iter(oracle.values()), None)),
                                                r.vertical_g)
    return rows
