"""Preview axes of a sweep: where the MPC's preview comes from (``ride_opt.control.preview``).

A sweep file may add, beside ``controller`` and ``horizon``::

    [axes]
    controller = ["passive", "skyhook", "lqg", "preview_mpc"]
    preview_source = ["oracle", "road_sensor", "wheelbase", "none"]
    lookahead_m = [2.0, 5.0, 10.0, 20.0]      # road_sensor only
    sensor_noise_mm = [0.0, 1.0, 3.0]          # road_sensor only
    sensor_latency_ms = [10.0]                 # road_sensor only

``preview_source`` multiplies only the predictive (MPC) controllers, as ``horizon`` does;
``lookahead_m``, ``sensor_noise_mm`` and ``sensor_latency_ms`` multiply only the
``road_sensor`` points (defaults: those of
:class:`~ride_opt.control.preview.road.RoadSensorSpec`, 10 m, 1 mm, 10 ms, read at 1 kHz).
A point with a preview source wraps its MPC in
:class:`~ride_opt.control.preview.sources.PreviewMPCController`, exactly as
``ride-opt ride --controller ... --preview ...`` does (:func:`ride_opt.analysis.ride.run_ride`);
without the axis the MPC gets the simulator's recorded (oracle) preview unwrapped, as before.

The module also registers the prediction-accuracy metrics of a preview point (``None`` for
the other points; the error-budget metrics :data:`BUDGET_METRICS` switch on the budget of
``PreviewSpec.error_budget``, which triples a road-sensor point's cost) and computes the *retained share of the oracle's gain* over the baseline:
``(mean b - mean x) / (mean b - mean oracle)`` of a metric over the seeds that the
configuration, the baseline (passive) and the oracle point of the same MPC all have.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_opt import limits
from ride_opt import validation as val
from ride_opt.analysis.ride_metrics import Metric, metric_names, register_metric
from ride_opt.control.preview.sources import PREVIEW_SOURCES
from ride_opt.errors import ParameterError

if TYPE_CHECKING:
    from ride_opt.analysis.simulate import SimulationResult
    from ride_opt.control.preview.sources import PreviewSpec
    from ride_opt.sweep.spec import PointSpec

__all__ = ["PREVIEW_AXES", "PREVIEW_METRICS", "BUDGET_METRICS", "preview_metric_applies", "PREVIEW_SOURCES", "SENSOR_AXES", "PreviewAxes", "preview_axes", "preview_variants",
           "preview_spec", "preview_label", "RetainedShare", "retained_shares"]

#: sweep axes of the road sensor (they multiply only ``road_sensor`` points) -> (unit, low, high, low open)
SENSOR_AXES = {"lookahead_m": ("m", *limits.SENSOR_LOOKAHEAD_M, True),
               "sensor_noise_mm": ("mm", *limits.SENSOR_NOISE_MM, False),
               "sensor_latency_ms": ("ms", *limits.SENSOR_LATENCY_MS, False)}
PREVIEW_AXES = ("preview_source",) + tuple(SENSOR_AXES)
#: the sensor defaults (RoadSensorSpec) recorded in a road_sensor point when its axis is not given
SENSOR_DEFAULTS = {"lookahead_m": 10.0, "sensor_noise_mm": 1.0, "sensor_latency_ms": 10.0}
SENSOR_RATE_HZ = 1000.0
#: metrics that need the prediction-error budget (true state / true road predictions every step)
BUDGET_METRICS = ("prediction_error_exact_state_m_s2", "prediction_error_exact_road_m_s2",
                  "prediction_error_seat_assumption_m_s2")


def _accuracy(key):
    def get(sim: SimulationResult) -> Any:
        acc = ((sim.controller or {}).get("diagnostics") or {}).get("prediction_accuracy")
        return None if not acc else acc.get(key)
    return get


def _budget(name):
    def get(sim: SimulationResult) -> Any:
        b = ((sim.controller or {}).get("diagnostics") or {}).get("prediction_error_budget") or {}
        return None if not b.get(name) else b[name].get("rms_m_s2")
    return get


for _m in (
    Metric("prediction_rms_m_s2", "preview points: RMS error of the previewed seat-mount acceleration over the "
           "horizon against what then happened (None without a preview source)", "m/s^2",
           time=_accuracy("rms_m_s2")),
    Metric("prediction_rms_relative", "preview points: prediction_rms_m_s2 over the RMS seat-mount acceleration",
           "", time=_accuracy("rms_relative")),
    Metric("prediction_error_exact_state_m_s2", "road_sensor points: prediction RMS error with the true state "
           "and the sensed road (the road preview's share of the error)", "m/s^2", time=_budget("exact_state")),
    Metric("prediction_error_exact_road_m_s2", "road_sensor points: prediction RMS error with the estimated state "
           "and the true road (the state estimate's share)", "m/s^2", time=_budget("exact_road")),
    Metric("prediction_error_seat_assumption_m_s2", "road_sensor points: prediction RMS error with true state and "
           "road (the linear model and the assumed seat force)", "m/s^2", time=_budget("seat_assumption")),
):
    if _m.name not in metric_names():
        register_metric(_m)
del _m


#: metrics that only a point with a preview source has
PREVIEW_METRICS = ("prediction_rms_m_s2", "prediction_rms_relative") + BUDGET_METRICS


def preview_metric_applies(metric: str, point: PointSpec) -> bool:
    """False if ``metric`` is a preview metric that ``point`` cannot have (its value is then None)."""
    if metric in BUDGET_METRICS:
        return point.preview_source == "road_sensor"
    if metric in PREVIEW_METRICS:
        return point.preview_source is not None
    return True


@dataclass(frozen=True)
class PreviewAxes:
    """Validated preview axes of a sweep (``sources`` None: no preview axis)."""

    sources: list[str] | None = None
    lookahead_m: list[float] | None = None
    sensor_noise_mm: list[float] | None = None
    sensor_latency_ms: list[float] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"preview_source": self.sources, "lookahead_m": self.lookahead_m,
                "sensor_noise_mm": self.sensor_noise_mm, "sensor_latency_ms": self.sensor_latency_ms}


def preview_axes(source: str, axes_raw: Mapping[Any, Any], controllers: Sequence[str], method: str,
                 is_predictive: Callable[..., Any], axis_list: Callable[..., Any]) -> PreviewAxes:
    """Validate the preview axes of a sweep's ``[axes]`` table.

    Raises :class:`~ride_opt.errors.ParameterError` naming the field for an unknown source, a
    repeated value, a sensor value out of range, a sensor axis without ``road_sensor`` among
    the sources, or a preview axis without an MPC controller or with ``method = "frequency"``.
    """
    if not any(k in axes_raw for k in PREVIEW_AXES):
        return PreviewAxes()
    mpcs = [c for c in controllers if is_predictive(c)]
    if "preview_source" not in axes_raw:
        given = next(k for k in SENSOR_AXES if k in axes_raw)
        raise ParameterError(f"axes.{given}", axes_raw[given], "a road-sensor setting only with axes.preview_source "
                             "including 'road_sensor'")
    if method != "time":
        raise ParameterError("axes.preview_source", axes_raw["preview_source"], "no preview source with method "
                             "'frequency' (a preview needs an MPC in the time-domain loop: method 'time')")
    if not mpcs:
        raise ParameterError("axes.preview_source", axes_raw["preview_source"], "no preview source unless "
                             "axes.controller has an MPC controller")
    sources = []
    for i, s in enumerate(axis_list(source, "preview_source", axes_raw["preview_source"])):
        val.one_of(f"axes.preview_source[{i}]", s, PREVIEW_SOURCES)
        if s in sources:
            raise ParameterError(f"axes.preview_source[{i}]", s, "a source not listed twice")
        sources.append(s)
    out = {}
    for name, (unit, lo, hi, open_low) in SENSOR_AXES.items():
        if name not in axes_raw:
            continue
        if "road_sensor" not in sources:
            raise ParameterError(f"axes.{name}", axes_raw[name], "a road-sensor setting only with 'road_sensor' in "
                                 f"axes.preview_source (given: {', '.join(sources)})")
        values = []
        for i, x in enumerate(axis_list(source, name, axes_raw[name])):
            f = f"axes.{name}[{i}]"
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not np.isfinite(x):
                raise ParameterError(f, x, f"a number in {'(' if open_low else '['}{lo:g}, {hi:g}] {unit}")
            if (x <= lo if open_low else x < lo) or x > hi:
                raise ParameterError(f, x, f"a value in {'(' if open_low else '['}{lo:g}, {hi:g}] {unit}")
            if float(x) in values:
                raise ParameterError(f, x, "a value not listed twice")
            values.append(float(x))
        out[name] = values
    return PreviewAxes(sources=sources, **out)


def preview_variants(pax: PreviewAxes,
                     predictive: bool) -> list[tuple[str | None, float | None, float | None, float | None]]:
    """The ``(preview_source, lookahead_m, sensor_noise_mm, sensor_latency_ms)`` of one controller's points."""
    if pax.sources is None or not predictive:
        return [(None, None, None, None)]
    out: list[tuple[str | None, float | None, float | None, float | None]] = []
    for s in pax.sources:
        if s != "road_sensor":
            out.append((s, None, None, None))
            continue
        Ls = pax.lookahead_m or [SENSOR_DEFAULTS["lookahead_m"]]
        ns = pax.sensor_noise_mm or [SENSOR_DEFAULTS["sensor_noise_mm"]]
        lat = pax.sensor_latency_ms or [SENSOR_DEFAULTS["sensor_latency_ms"]]
        out.extend((s, L, n, t) for L in Ls for n in ns for t in lat)
    return out


def preview_spec(point: PointSpec) -> PreviewSpec | None:
    """The :class:`~ride_opt.control.preview.sources.PreviewSpec` of a sweep point (None: no preview axis)."""
    if point.preview_source is None:
        return None
    from ride_opt.control.preview.road import RoadSensorSpec
    from ride_opt.control.preview.sources import PreviewSpec

    if point.preview_source == "road_sensor":
        sensor = RoadSensorSpec(lookahead_m=point.lookahead_m, noise_mm=point.sensor_noise_mm,  # type: ignore[arg-type]
                                latency_ms=point.sensor_latency_ms, rate_hz=SENSOR_RATE_HZ)  # type: ignore[arg-type]
        # the error budget costs three more predictions a step: only when a budget metric is asked for
        return PreviewSpec("road_sensor", sensor, error_budget=any(m in BUDGET_METRICS for m in point.metrics))
    return PreviewSpec(point.preview_source, error_budget=False)


def preview_label(group: Any) -> str:
    """Short text of a point's or group's preview setting (empty without one)."""
    s = group.get("preview_source")
    if s is None:
        return ""
    if s != "road_sensor":
        return f"preview={s}"
    return (f"preview=road_sensor(L={group.get('lookahead_m'):g} m, {group.get('sensor_noise_mm'):g} mm, "
            f"{group.get('sensor_latency_ms'):g} ms)")


@dataclass(frozen=True)
class RetainedShare:
    """Share of the oracle preview's gain over the baseline that one preview configuration keeps.

    Attributes
    ----------
    group : dict
        The configuration's group keys.
    metric : str
    n_seeds : int
        Seeds the configuration, its baseline and its oracle all have (the means are over these).
    share : float or None
        ``(mean b - mean x) / (mean b - mean o)`` (None: no common seed, or no oracle gain).
    share_seed_mean, share_seed_std : float or None
        Mean and sample standard deviation of the per-seed shares (the spread; the paired
        ratio of means above is the quoted value).
    mean, baseline_mean, oracle_mean : float or None
    """

    group: dict
    metric: str
    n_seeds: int
    share: float | None
    share_seed_mean: float | None
    share_seed_std: float | None
    mean: float | None
    baseline_mean: float | None
    oracle_mean: float | None

    def to_dict(self) -> dict[str, Any]:
        return {"group": self.group, "metric": self.metric, "n_seeds": self.n_seeds, "share": self.share,
                "share_seed_mean": self.share_seed_mean, "share_seed_std": self.share_seed_std, "mean": self.mean,
                "baseline_mean": self.baseline_mean, "oracle_mean": self.oracle_mean}


def retained_shares(rows: Sequence[Any], group_by: tuple[Any, ...], baseline: str = "passive",
                    metric: str = "weighted_rms_vertical_g") -> list[Any]:
    """The :class:`RetainedShare` of every preview group of a sweep's rows (successful rows only).

    The baseline of a group is the same group with ``controller = baseline`` and no horizon or
    preview; its oracle the same group with ``preview_source = "oracle"``.  Groups are matched
    on ``group_by`` (which must hold ``controller`` and ``preview_source``), the seeds paired.
    """
    group_by = tuple(group_by)
    if "controller" not in group_by or "preview_source" not in group_by:
        return []
    blank = ("horizon",) + PREVIEW_AXES
    ok = [r for r in rows if r.get("status") == "ok" and r.get(metric) is not None]
    by_group: dict[Any, Any] = {}
    for r in ok:
        by_group.setdefault(tuple(r.get(k) for k in group_by), {})[r.get("seed")] = float(r[metric])
    out = []
    for gkey, vals in by_group.items():
        g = dict(zip(group_by, gkey))
        if g.get("preview_source") is None:
            continue
        b = dict(g, controller=baseline, **{k: None for k in blank if k in g})
        o = dict(g, preview_source="oracle", **{k: None for k in SENSOR_AXES if k in g})
        bv = by_group.get(tuple(b.get(k) for k in group_by), {})
        ov = by_group.get(tuple(o.get(k) for k in group_by), {})
        seeds = sorted(set(vals) & set(bv) & set(ov), key=lambda s: (s is None, s))
        if not seeds:
            out.append(RetainedShare(g, metric, 0, None, None, None, None, None, None))
            continue
        x = np.array([vals[s] for s in seeds])
        bb = np.array([bv[s] for s in seeds])
        oo = np.array([ov[s] for s in seeds])
        gain = float(np.mean(bb) - np.mean(oo))
        share = float((np.mean(bb) - np.mean(x)) / gain) if gain != 0.0 else None
        per = [(bi - xi) / (bi - oi) for xi, bi, oi in zip(x, bb, oo) if bi != oi]
        out.append(RetainedShare(g, metric, len(seeds), share, float(np.mean(per)) if per else None,
                                 float(np.std(per, ddof=1)) if len(per) > 1 else None, float(np.mean(x)),
                                 float(np.mean(bb)), float(np.mean(oo))))
    return out
