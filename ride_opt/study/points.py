"""One simulation point as a pure, picklable function of its specification (for process pools)."""

import time


def run_point(spec):
    """Run one time-domain ride point.

    Parameters
    ----------
    spec : dict
        ``truck`` (name or path), ``truck_overrides`` (dict, optional), ``road``,
        ``speed_mph``, ``duration_s``, ``seed``, ``controller`` (name), ``dt``,
        ``controller_kwargs`` (dict, optional), ``bump_stop`` (dict of
        :class:`ride_opt.models.seat.BumpStop` fields, optional), ``keep_spectra`` (bool).

    Returns
    -------
    dict
        The spec, ``metrics`` (without histories unless ``keep_spectra``), ``wall_s``,
        controller ``diagnostics`` (every counter -- fallbacks, failures, safe-law steps,
        non-finite commands, solver statuses -- and the solve-time summary), ``status`` and ``error``.
    """
    from ride_opt.params import load_truck
    from ride_opt.control.registry import controller_for_truck
    from ride_opt.analysis.simulate import simulate
    from ride_opt.units import MPH

    t0 = time.perf_counter()
    out = {"spec": dict(spec)}
    try:
        truck = load_truck(spec.get("truck", "baseline_rear_cab"))
        if spec.get("truck_overrides"):
            truck = truck.replace(**spec["truck_overrides"])
        ctrl = controller_for_truck(spec.get("controller", "passive"), truck, dt=spec.get("dt", 0.01),
                              **spec.get("controller_kwargs", {}))
        from ride_opt.models.seat import BumpStop

        stop = BumpStop(**spec["bump_stop"]) if spec.get("bump_stop") else None
        sim = simulate(truck, spec["road"], spec["speed_mph"] * MPH, spec.get("duration_s", 120.0),
                       seed=spec.get("seed", 0), controller=ctrl, dt=spec.get("dt", 0.01), bump_stop=stop)
        metrics = dict(sim.metrics)
        if not spec.get("keep_spectra"):
            metrics.pop("third_octave", None)
        diag = sim.controller.get("diagnostics", {}) or {}
        from ride_opt.control.diagnostics import counters

        timing = {k: v for k, v in diag.items()
                  if (k.startswith("solve_") or k in ("iterations_mean", "mean_lambda")) and not isinstance(v, dict)}
        out.update(metrics=metrics, wall_s=sim.wall_s, status="ok", error=None,
                   diagnostics={**timing, **counters(diag)})
    except Exception as exc:  # a failed point is recorded, never fatal for a study
        out.update(metrics=None, wall_s=time.perf_counter() - t0, status="failed",
                   error=f"{type(exc).__name__}: {exc}", diagnostics={})
    return out
