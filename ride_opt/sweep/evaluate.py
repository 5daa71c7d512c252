"""Evaluation of one sweep point: the function every executor runs in its workers.

:func:`evaluate_point` takes the plain-dict form of a :class:`~ride_opt.sweep.spec.PointSpec`
(picklable, small) and returns a plain-dict result row.  It builds the truck, the
CasADi model and the controller inside the worker -- CasADi objects are not picklable
-- so the row is a pure function of the point (the road seed is part of it) whichever
executor runs it.  It never raises: an exception becomes ``status = "failed"`` with the
error text, so one bad point does not stop a sweep.
"""

from __future__ import annotations

import numbers
import os
import socket
import time
import traceback
from collections.abc import Mapping
from typing import Any

from ride_opt.analysis.ride_metrics import frequency_metrics, time_metrics
from ride_opt.control.diagnostics import counters
from ride_opt.sweep.preview import preview_spec
from ride_opt.sweep.spec import PointSpec, is_predictive
from ride_opt.units import MPH


def _metrics_time(truck, point):
    from ride_opt.analysis.simulate import simulate
    from ride_opt.control import available_controllers
    from ride_opt.control.registry import controller_for_truck
    from ride_opt.errors import ParameterError

    if point.controller not in available_controllers():
        raise ParameterError("controller", point.controller, "an installed controller: "
                             + ", ".join(available_controllers()) + " (its implementation is not importable here)")
    overrides = dict(point.controller_options or {})
    if point.horizon is not None and is_predictive(point.controller):
        overrides["horizon"] = point.horizon
    ctrl = controller_for_truck(point.controller, truck, dt=point.dt, **overrides)
    spec = preview_spec(point)
    if spec is not None:  # the preview machinery of ``ride-opt ride --preview`` (ride_opt.analysis.ride.run_ride)
        from ride_opt.control.preview.sources import PreviewMPCController

        ctrl = PreviewMPCController(ctrl, spec)
    stop = None
    if point.bump_stop is not None:
        from ride_opt.models.seat import BumpStop

        stop = BumpStop(**point.bump_stop)
    sim = simulate(truck, point.road, point.speed_mph * MPH, point.duration_s, seed=point.seed, controller=ctrl,
                   dt=point.dt, bump_stop=stop)
    diag = sim.controller.get("diagnostics", {}) or {}
    if point.details:
        timing = {k: v for k, v in diag.items()
                  if (k.startswith("solve_") or k in ("median_ms", "p99_ms", "iterations_mean", "mean_lambda"))
                  and not isinstance(v, dict)}
        details = {"sim_wall_s": sim.wall_s, "diagnostics": {**timing, **counters(diag)}}
        if point.seed == 0:  # the study's controller-comparison figures show the seed-0 spectra
            details["third_octave"] = sim.metrics["third_octave"]
    else:
        details = None
    return details, time_metrics(sim, point.metrics), counters(diag)


def _metrics_frequency(truck, point):
    from ride_opt.analysis.frequency import ride_frequency_domain

    fr = ride_frequency_domain(truck, point.road, point.speed_mph * MPH)
    return None, frequency_metrics(fr, point.duration_s, point.metrics), {}


def evaluate_point(point: Mapping[str, Any]) -> dict[Any, Any]:
    """Evaluate one sweep point and return its result row.

    Parameters
    ----------
    point : dict or PointSpec
        The point (``PointSpec.to_dict()`` when sent to a worker).

    Returns
    -------
    dict
        The point's axes, the requested metrics (None where the point failed),
        ``diagnostics`` (the controller's counters: fallbacks, failures, safe-law steps,
        non-finite commands, solver statuses; :func:`ride_opt.control.diagnostics.counters`),
        ``wall_s``, ``cpu_s`` (CPU time of the worker; ``cpu_s < wall_s`` shows a
        machine shared with other work), ``status`` ("ok" or "failed"), ``error`` (one line, or None),
        ``traceback`` (failed points), ``worker`` (host:pid) and ``version``; with
        ``point.details``, ``details`` = ``{"sim_wall_s", "diagnostics"}`` (controller solve times and
        every counter) of a successful time-domain point, plus ``third_octave`` for seed 0.
    """
    import ride_opt

    p = point if isinstance(point, PointSpec) else PointSpec.from_dict(point)
    row = p.axes()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        from ride_opt.params import TruckParameters

        truck = TruckParameters(**p.truck_parameters)
        if p.overrides:
            truck = truck.replace(**p.overrides)
        details, values, diag = _metrics_time(truck, p) if p.method == "time" else _metrics_frequency(truck, p)
        row.update({m: _plain(values[m]) for m in p.metrics})
        row["diagnostics"] = diag
        row.update(status="ok", error=None, traceback=None)
        if details is not None:
            row["details"] = details
    except Exception as exc:  # noqa: BLE001 -- a failed point is data, not a crash
        row.update({m: None for m in p.metrics})
        row["diagnostics"] = {}
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}".splitlines()[0][:500],
                   traceback=traceback.format_exc(limit=8))
    row["wall_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.process_time() - c0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    row["version"] = ride_opt.__version__
    return row


def _plain(x):
    """Metric value as a JSON-ready Python scalar."""
    if x is None or isinstance(x, (str, bool)):
        return x
    if isinstance(x, numbers.Integral):
        return int(x)
    return float(x)
