"""The metric registry: every scalar ride metric a sweep, the study or the CLI reports, defined once.

A :class:`Metric` names a metric, says what it means and in which unit, and how to get it
from a time-domain run (:class:`ride_opt.analysis.simulate.SimulationResult`) and/or from a
frequency-domain ride (:class:`ride_opt.analysis.frequency.FrequencyRideResult`).  Sweep files
(``metrics = [...]``), the sweep evaluator, the study's tables and ``ride-opt sweep`` all look
metrics up here, so a new metric is one :func:`register_metric` call::

    import numpy as np
    from ride_opt.analysis.ride_metrics import Metric, register_metric

    register_metric(Metric(
        "peak_seat_accel_m_s2", "largest |seat vertical acceleration| after the settling time", "m/s^2",
        time=lambda sim: float(np.max(np.abs(sim.outputs["seat_accel"][int(sim.parameters["settle_s"] * sim.fs_hz):])))))

(a metric with only ``time`` is refused in a ``method = "frequency"`` sweep).  The signal
processing itself (ISO 2631 weighting, VDV, MTVV, the band method) is in :mod:`ride_opt.comfort`
and :func:`ride_opt.analysis.simulate.ride_metrics_time`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ride_opt.errors import ParameterError

if TYPE_CHECKING:
    from ride_opt.analysis.frequency import FrequencyRide
    from ride_opt.analysis.simulate import SimulationResult

METHODS = ("time", "frequency")


@dataclass(frozen=True)
class Metric:
    """One scalar ride metric.

    Attributes
    ----------
    name : str
        Key in sweep files, result rows and tables.
    description : str
    unit : str
    time : callable, optional
        ``time(sim) -> value`` from a :class:`~ride_opt.analysis.simulate.SimulationResult`.
    frequency : callable, optional
        ``frequency(fr, duration_s) -> value`` from a
        :class:`~ride_opt.analysis.frequency.FrequencyRideResult` (``duration_s``: the record
        length expected maxima and counts refer to).
    numeric : bool
        False for a category (the comfort class): no mean, no interval, no box plot.
    count : bool
        An event count (bump-stop contacts): changes are shown as differences, not in %.
    """

    name: str
    description: str
    unit: str = ""
    time: Callable[[SimulationResult], float | str] | None = None
    frequency: Callable[[FrequencyRide, float], float | str] | None = None
    numeric: bool = True
    count: bool = False

    @property
    def methods(self) -> tuple[str, ...]:
        """The evaluation methods that provide the metric."""
        return tuple(m for m in METHODS if getattr(self, m) is not None)

    def from_time(self, sim: SimulationResult) -> float | str:
        if self.time is None:
            raise ParameterError("metric", self.name, "a metric of a time-domain run: "
                                 + ", ".join(metric_names("time")))
        return self.time(sim)

    def from_frequency(self, fr: FrequencyRide, duration_s: float) -> float | str:
        if self.frequency is None:
            raise ParameterError("metric", self.name, "a metric of the frequency-domain ride: "
                                 + ", ".join(metric_names("frequency")))
        return self.frequency(fr, duration_s)


_REGISTRY: dict[Any, Any] = {}


def register_metric(metric: Metric, replace: bool = False) -> Metric:
    """Add ``metric`` to the registry (``replace=True`` to redefine an existing name); returns it."""
    if not isinstance(metric, Metric):
        raise ParameterError("metric", type(metric).__name__, "a ride_opt.analysis.ride_metrics.Metric")
    if not metric.methods:
        raise ParameterError(f"metric {metric.name!r}", None, "a time and/or a frequency function")
    if metric.name in _REGISTRY and not replace:
        raise ParameterError("metric", metric.name, "a name not registered yet (or replace=True)")
    _REGISTRY[metric.name] = metric
    return metric


def unregister_metric(name: str) -> None:
    """Remove a metric (tests, plug-ins)."""
    _REGISTRY.pop(name, None)


def metric_names(method: str | None = None) -> tuple[str, ...]:
    """Registered metric names (those ``method`` provides, if given), in registration order."""
    return tuple(n for n, m in _REGISTRY.items() if method is None or method in m.methods)


def metric_entry(name: str) -> Metric:
    """The :class:`Metric` called ``name``."""
    if name not in _REGISTRY:
        raise ParameterError("metric", name, "one of " + ", ".join(repr(n) for n in _REGISTRY))
    return _REGISTRY[name]


def time_metrics(sim: SimulationResult, names: tuple[Any, ...]) -> dict[Any, Any]:
    """``{name: value}`` of a time-domain run."""
    return {n: metric_entry(n).from_time(sim) for n in names}


def frequency_metrics(fr: FrequencyRide, duration_s: float, names: Sequence[str]) -> dict[str, float]:
    """``{name: value}`` of a frequency-domain ride over a record of ``duration_s``."""
    return {n: metric_entry(n).from_frequency(fr, duration_s) for n in names}  # type: ignore[misc]


# ---------------------------------------------------------------------------- the built-in metrics

def _w(axis):
    return lambda sim: sim.metrics["weighted_rms_g"][axis]


def _wb(axis):
    return lambda sim: sim.metrics["weighted_rms_bands_g"][axis]


def _wf(axis):
    return lambda fr, duration_s: fr.weighted_rms_g[axis]


for _m in (
    Metric("weighted_rms_vertical_g", "ISO 2631-1 Wk-weighted RMS seat vertical acceleration (eq. 3.17)", "g",
           time=_w("vertical"), frequency=_wf("vertical")),
    Metric("weighted_rms_longitudinal_g", "Wd-weighted RMS seat fore-aft acceleration", "g",
           time=_w("longitudinal"), frequency=_wf("longitudinal")),
    Metric("weighted_rms_total_g", "total weighted RMS (eq. 3.18)", "g",
           time=_w("total"), frequency=_wf("total")),
    # the thesis' own method (§3.3: Welch PSD, eq. 3.15-3.16 1/3-octave bands, eq. 3.17 weights at the
    # band centres); time domain only (ride_frequency_domain's default weighting_method="bands" is the same)
    Metric("weighted_rms_bands_vertical_g", "Wk-weighted RMS seat vertical by 1/3-octave bands (thesis eq. 3.17)",
           "g", time=_wb("vertical")),
    Metric("weighted_rms_bands_longitudinal_g", "Wd-weighted RMS seat fore-aft by 1/3-octave bands (eq. 3.17)", "g",
           time=_wb("longitudinal")),
    Metric("weighted_rms_bands_total_g", "total weighted RMS by 1/3-octave bands (eq. 3.17-3.18)", "g",
           time=_wb("total")),
    Metric("max_seat_stroke_m", "maximum |seat stroke| (frequency: expected maximum over duration_s)", "m",
           time=lambda sim: sim.metrics["max_seat_stroke_m"],
           frequency=lambda fr, duration_s: fr.expected_max_seat_stroke_m(duration_s)),
    Metric("rms_seat_stroke_m", "RMS seat stroke", "m",
           time=lambda sim: sim.metrics["rms_seat_stroke_m"], frequency=lambda fr, duration_s: fr.rms_seat_stroke_m),
    Metric("bump_stop_contacts", "entries into the bump-stop region (frequency: expected number)", "per run",
           time=lambda sim: sim.metrics["bump_stop_contacts"],
           frequency=lambda fr, duration_s: fr.expected_bump_stop_contacts(duration_s), count=True),
    Metric("vdv_vertical_m_s1_75", "vibration dose value, vertical (ISO 2631-1 §6.3.2)", "m/s^1.75",
           time=lambda sim: sim.metrics["vdv_vertical_m_s1_75"]),
    Metric("mtvv_vertical_m_s2", "maximum transient vibration value, vertical (ISO 2631-1 §6.3.1)", "m/s^2",
           time=lambda sim: sim.metrics["mtvv_vertical_m_s2"]),
    Metric("comfort_class", "ISO 2631-1 Annex C comfort class of the total", "",
           time=lambda sim: sim.metrics["comfort_class"], frequency=lambda fr, duration_s: fr.comfort_class,
           numeric=False),
):
    register_metric(_m)
del _m

__all__ = ["Metric", "register_metric", "unregister_metric", "metric_names", "metric_entry", "time_metrics",
           "frequency_metrics", "METHODS"]
