"""Sweep files: the axes of an ensemble or grid study, validated strictly, expanded into points.

A sweep file (TOML, ``problems/sweeps/``) names the axes of a study, the metrics to
collect and how each point is evaluated::

    name = "gravel_controllers"
    method = "time"            # "time" (nonlinear seat, bump stops) or "frequency"
    duration_s = 120.0
    dt = 0.01
    metrics = ["weighted_rms_vertical_g", "weighted_rms_total_g", "max_seat_stroke_m", "bump_stop_contacts"]

    [axes]
    road = ["gravel"]
    speed_mph = [40.0]
    seeds = { start = 0, count = 20 }          # or a list of seeds
    controller = ["passive", "skyhook", "lqg", "qp_mpc"]
    truck = ["baseline_rear_cab"]              # names in problems/trucks or TOML paths
    horizon = [10]                             # MPC horizon (MPC controllers only)
    preview_source = ["oracle", "road_sensor"] # MPC preview source (MPC controllers only; ride_opt.sweep.preview)
    lookahead_m = [5.0, 10.0]                  # road-sensor look-ahead, noise, latency (road_sensor points only)
    sensor_noise_mm = [1.0]
    sensor_latency_ms = [10.0]

    [[axes.design]]                            # design parameter overrides, one table per design
    label = "baseline"
    [[axes.design]]
    label = "soft_rear_mount"
    c_cr = 3000.0

The points are the Cartesian product of the axes (``horizon`` only multiplies the MPC
controllers; ``preview_source`` too, and the road-sensor axes only its ``road_sensor``
points: :mod:`ride_opt.sweep.preview`).  Each point is a :class:`PointSpec`, a pure description from which any
worker -- a local process or a Dask worker on another machine -- rebuilds the model and
evaluates the ride; the truck's parameters travel inside the point, so remote workers
need the package but not the truck files.

Validation is done in one pass when the file is read: unknown keys, empty axes,
non-positive speeds, unknown roads, controllers, metrics or design parameters raise
:class:`~ride_opt.errors.ProblemFileError` or :class:`~ride_opt.errors.ParameterError`
naming the field, the value and what is allowed.  The *values* of design overrides are
checked by :class:`~ride_opt.params.TruckParameters` when a point is evaluated, so a
design grid whose corner is geometrically infeasible records that corner as a failed
point instead of refusing the whole sweep.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import ride_opt
from ride_opt import limits
from ride_opt import validation as val
from ride_opt.analysis.ride_metrics import metric_entry, metric_names
from ride_opt.control.registry import controller_entry, controller_names
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.excitation.road_files import check_road_for_run, road_reference
from ride_opt.files import read_input_text, resolve_relative
from ride_opt.params import PARAMETER_NAMES, load_truck, parse_toml
from ride_opt.sweep.preview import PREVIEW_AXES, preview_axes, preview_label, preview_variants
from ride_opt.units import MPH

METHODS = ("time", "frequency")

class _MetricTable(Mapping):
    """The metric registry (:mod:`ride_opt.analysis.ride_metrics`) seen as
    ``name -> (description, methods that provide it, numeric)``; live, so a metric registered
    later is known too."""

    def __getitem__(self, name):
        if name not in metric_names():
            raise KeyError(name)
        m = metric_entry(name)
        return (m.description, m.methods, m.numeric)

    def __iter__(self):
        return iter(metric_names())

    def __len__(self):
        return len(metric_names())


METRICS = _MetricTable()
DEFAULT_METRICS = ("weighted_rms_vertical_g", "weighted_rms_longitudinal_g", "weighted_rms_total_g",
                   "max_seat_stroke_m", "rms_seat_stroke_m", "bump_stop_contacts", "comfort_class")
TOP_KEYS = ("name", "description", "method", "duration_s", "dt", "metrics", "axes", "group_by", "baseline")
def is_predictive(controller: str) -> bool:
    """True if registry controller ``controller`` is a preview (MPC) controller that takes a ``horizon``."""
    return controller_entry(controller).predictive


AXIS_KEYS = ("road", "speed_mph", "seeds", "controller", "truck", "design", "horizon") + PREVIEW_AXES
#: columns of a point that a summary may group by
GROUP_KEYS = ("method", "road", "speed_mph", "controller", "horizon", "truck", "design") + PREVIEW_AXES
DEFAULT_GROUP_BY = ("truck", "design", "road", "speed_mph", "controller", "horizon") + PREVIEW_AXES


@dataclass(frozen=True)
class PointSpec:
    """One evaluation of a sweep: a pure function of these fields gives the metrics.

    Attributes
    ----------
    index : int
        Position of the point in the sweep (the order of the result tables).
    method : {"time", "frequency"}
    road : str
    speed_mph : float
    seed : int or None
        Road seed (None for the frequency method, which is seed-free).
    controller : str
    horizon : int or None
        MPC horizon, steps (None: not an MPC controller, or the controller's default).
    truck : str
        Label of the truck (its file name or stem).
    design : str
        Label of the design (set of parameter overrides).
    overrides : dict
        Design parameter overrides applied with :meth:`TruckParameters.replace`.
    duration_s, dt : float
    metrics : tuple of str
    truck_parameters : dict
        The truck's parameters before the overrides (``TruckParameters.to_dict()``).
    bump_stop : dict or None
        :class:`ride_opt.models.seat.BumpStop` fields (None: the default curve).
    details : bool
        Also return the simulation's own wall time and the controller's diagnostics
        (``row["details"]``; the study's tables use them).  Not part of the key.
    preview_source : str or None
        MPC preview source (:mod:`ride_opt.sweep.preview`; None: the simulator's recorded
        preview, no wrapper).
    lookahead_m, sensor_noise_mm, sensor_latency_ms : float or None
        The road sensor of a ``road_sensor`` point (None otherwise).
    controller_options : dict or None
        Keyword overrides of the controller's constructor
        (:func:`ride_opt.control.registry.build_controller`; None: the registry preset).
    """

    index: int
    method: str
    road: str
    speed_mph: float
    seed: int | None
    controller: str
    horizon: int | None
    truck: str
    design: str
    overrides: dict
    duration_s: float
    dt: float
    metrics: tuple
    truck_parameters: dict = field(repr=False)
    bump_stop: dict[str, float] | None = None
    details: bool = False
    preview_source: str | None = None
    lookahead_m: float | None = None
    sensor_noise_mm: float | None = None
    sensor_latency_ms: float | None = None
    controller_options: dict[str, Any] | None = None

    def preview_axes(self) -> dict[Any, Any]:
        """The preview columns of the point (all None without a preview source)."""
        return {k: getattr(self, k) for k in PREVIEW_AXES}

    def identity(self) -> dict[str, Any]:
        """The fields that determine the result (everything but ``index`` and ``details``)."""
        out = {"method": self.method, "road": self.road, "speed_mph": self.speed_mph, "seed": self.seed,
               "controller": self.controller, "horizon": self.horizon, "truck": self.truck,
               "design": self.design, "overrides": dict(sorted(self.overrides.items())),
               "duration_s": self.duration_s, "dt": self.dt, "metrics": list(self.metrics),
               "truck_parameters": self.truck_parameters}
        if self.bump_stop is not None:  # only when set: the keys of stored sweeps stay valid
            out["bump_stop"] = dict(sorted(self.bump_stop.items()))
        if self.preview_source is not None:  # likewise: only points with a preview source have it in their key
            out["preview"] = self.preview_axes()
        if self.controller_options:  # likewise: only points with constructor overrides
            out["controller_options"] = dict(sorted(self.controller_options.items()))
        return out

    @property
    def key(self) -> str:
        """Hash of the point's specification and the package version (the resume key)."""
        text = json.dumps({"point": self.identity(), "version": ride_opt.__version__}, sort_keys=True,
                          separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:20]

    def axes(self) -> dict[str, Any]:
        """The axis values of the point (the leading columns of a result row)."""
        return {"index": self.index, "key": self.key, "method": self.method, "road": self.road,
                "speed_mph": self.speed_mph, "seed": self.seed, "controller": self.controller,
                "horizon": self.horizon, "truck": self.truck, "design": self.design,
                "overrides": dict(self.overrides), "duration_s": self.duration_s, "dt": self.dt,
                **self.preview_axes()}

    def label(self) -> str:
        """Short human-readable description for progress lines."""
        parts = [self.road, f"{self.speed_mph:g} mph"]
        if self.seed is not None:
            parts.append(f"seed {self.seed}")
        parts.append(self.controller + (f" N={self.horizon}" if self.horizon is not None else ""))
        if self.preview_source is not None:
            parts.append(preview_label(self.preview_axes()))
        if self.design != "baseline":
            parts.append(self.design)
        return " ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        out = self.identity()
        out["index"] = self.index
        out["key"] = self.key
        out["details"] = self.details
        out.update(self.preview_axes())
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> PointSpec:
        """Rebuild a point from :meth:`to_dict` output (what is sent to a worker)."""
        return cls(index=int(data["index"]), method=data["method"], road=data["road"],
                   speed_mph=float(data["speed_mph"]), seed=data["seed"], controller=data["controller"],
                   horizon=data["horizon"], truck=data["truck"], design=data["design"],
                   overrides=dict(data["overrides"]), duration_s=float(data["duration_s"]), dt=float(data["dt"]),
                   metrics=tuple(data["metrics"]), truck_parameters=dict(data["truck_parameters"]),
                   bump_stop=data.get("bump_stop"), details=bool(data.get("details", False)),
                   controller_options=data.get("controller_options") or None,
                   **{k: data.get(k) for k in PREVIEW_AXES})


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: its settings, axes and the expanded points.

    Attributes
    ----------
    name, description : str
    method : {"time", "frequency"}
    duration_s, dt : float
    metrics : tuple of str
    axes : dict
        Validated axis values (``design`` as ``[(label, overrides), ...]``).
    group_by : tuple of str
        Point columns the summary groups by (the seeds are the replicates).
    baseline : str
        Controller the improvements are measured against (``"passive"``).
    source : dict
        ``{"path", "text", "data"}``: the sweep file as given (written next to the results).
    points : tuple of PointSpec
    """

    name: str
    description: str
    method: str
    duration_s: float
    dt: float
    metrics: tuple
    axes: dict
    group_by: tuple
    baseline: str
    source: dict
    points: tuple = field(repr=False)

    def __len__(self):
        return len(self.points)

    def to_dict(self) -> dict[str, Any]:
        axes = dict(self.axes)
        axes["design"] = [{"label": lab, **ov} for lab, ov in self.axes["design"]]
        return {"name": self.name, "description": self.description, "method": self.method,
                "duration_s": self.duration_s, "dt": self.dt, "metrics": list(self.metrics), "axes": axes,
                "group_by": list(self.group_by), "baseline": self.baseline, "n_points": len(self.points),
                "source": self.source}


# ------------------------------------------------------------------------------ reading

def load_sweep(path: Path | str) -> SweepSpec:
    """Read and validate a sweep file.

    Parameters
    ----------
    path : str or Path
        A TOML file, or the stem of a file in ``problems/sweeps`` (e.g. ``"quick_demo"``).

    Returns
    -------
    SweepSpec
    """
    p = sweep_file(path)
    text = read_input_text(p, "sweep file")
    return sweep_from_mapping(parse_toml(text, p), source=str(p), base_dir=p.parent, text=text)


def sweep_file(name_or_path: Path | str) -> Path:
    """Resolve a sweep file path or a name in ``problems/sweeps``."""
    try:
        return _sweep_file(name_or_path)
    except OSError as exc:  # e.g. a name too long for the file system
        raise ProblemFileError(f"sweep file {str(name_or_path)[:40]!r} cannot be used as a path: {exc.strerror}") from None


def _sweep_file(name_or_path):
    from ride_opt.params import PROBLEMS_DIR

    if not isinstance(name_or_path, (str, Path)):
        raise ParameterError("sweep file", name_or_path, "a sweep name (problems/sweeps) or a .toml path")
    p = Path(name_or_path)
    if p.is_dir():
        raise ProblemFileError(f"sweep file {str(name_or_path)!r} is a directory, expected a .toml file or a name")
    if p.exists():
        return p
    cand = PROBLEMS_DIR / "sweeps" / f"{name_or_path}.toml"
    if p.suffix != ".toml" and cand.exists():
        return cand
    known = sorted(x.stem for x in (PROBLEMS_DIR / "sweeps").glob("*.toml"))
    raise ProblemFileError(f"sweep file {str(name_or_path)!r} does not exist (known sweeps in problems/sweeps: "
                           f"{', '.join(known)})")


def _axis_list(source, name, raw):
    values = raw if isinstance(raw, list) else [raw]
    if not values:
        raise ProblemFileError(f"{source}: axes.{name} is empty; give at least one value")
    return values


def _seeds(source, raw):
    if isinstance(raw, dict):
        val.check_table(source, "axes.seeds", raw, ("start", "count"))
        if "count" not in raw:
            raise ProblemFileError(f"{source}: axes.seeds needs 'count' (and optionally 'start', default 0)")
        start = val.positive_int("axes.seeds.start", raw.get("start", 0), minimum=0)
        count = val.positive_int("axes.seeds.count", raw["count"], minimum=1)
        if count > limits.SEEDS:
            raise ParameterError("axes.seeds.count", count, f"at most {limits.SEEDS} seeds")
        if start + count > 2**63:
            raise ParameterError("axes.seeds.start", start, "seeds below 2**63")
        return list(range(start, start + count))
    values = _axis_list(source, "seeds", raw)
    if len(values) > limits.SEEDS:
        raise ParameterError("axes.seeds", f"{len(values)} seeds", f"at most {limits.SEEDS} seeds")
    seeds = [val.positive_int(f"axes.seeds[{i}]", s, minimum=0) for i, s in enumerate(values)]
    if any(s >= 2**63 for s in seeds):
        raise ParameterError("axes.seeds", "a seed of 2**63 or more", "seeds below 2**63")
    if len(set(seeds)) != len(seeds):
        raise ParameterError("axes.seeds", seeds, "distinct seeds")
    return seeds


def _designs(source, raw):
    if isinstance(raw, dict):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        raise ProblemFileError(f"{source}: axes.design must be a non-empty list of tables ([[axes.design]])")
    out, labels = [], set()
    for i, d in enumerate(raw):
        if not isinstance(d, dict):
            raise ProblemFileError(f"{source}: axes.design[{i}] must be a table, got {type(d).__name__}")
        label = d.get("label", "baseline" if i == 0 and len(d) == 0 else f"design_{i}")
        if not isinstance(label, str) or not label:
            raise ParameterError(f"axes.design[{i}].label", label, "a non-empty string")
        if label in labels:
            raise ParameterError(f"axes.design[{i}].label", label, "a label not used by another design")
        labels.add(label)
        overrides = {}
        for key, value in d.items():
            if key == "label":
                continue
            if key not in PARAMETER_NAMES:
                raise ParameterError(f"axes.design[{i}].{key}", value,
                                     "'label' or a truck parameter: " + ", ".join(PARAMETER_NAMES))
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"axes.design[{i}].{key}", value, "a number (SI units, see ride_opt.params)")
            overrides[key] = float(value)
        out.append((label, overrides))
    return out


def _trucks(source, raw, base_dir):
    out = []
    for i, t in enumerate(_axis_list(source, "truck", raw)):
        if not isinstance(t, str):
            raise ParameterError(f"axes.truck[{i}]", t, "a truck name (problems/trucks) or a .toml path")
        truck = load_truck(resolve_relative(t, base_dir))   # a relative path: to the sweep file's folder
        out.append((Path(t).stem, truck))
    labels = [lab for lab, _ in out]
    if len(set(labels)) != len(labels):
        raise ParameterError("axes.truck", labels, "trucks with distinct file names")
    return out


def sweep_from_mapping(data: Mapping[Any, Any], source: str = "<mapping>", base_dir: Path | None = None,
                       text: str | None = None) -> SweepSpec:
    """Validate a parsed sweep mapping and expand it into points.

    Parameters
    ----------
    data : dict
        Parsed TOML (see the module docstring for the keys).
    source : str
        Name used in error messages and recorded in :attr:`SweepSpec.source`.
    base_dir : Path, optional
        Directory that relative truck paths are resolved against (the sweep file's).
    text : str, optional
        The file's text, recorded with the results.

    Returns
    -------
    SweepSpec
    """
    val.check_table(source, "", data, TOP_KEYS)
    if "axes" not in data:
        raise ProblemFileError(f"{source}: missing table [axes] (keys: {', '.join(AXIS_KEYS)})")
    axes_raw = data["axes"]
    val.check_table(source, "axes", axes_raw, AXIS_KEYS)
    for required in ("road", "speed_mph"):
        if required not in axes_raw:
            raise ProblemFileError(f"{source}: missing axes.{required}")

    name = str(data.get("name", Path(source).stem))
    method = val.one_of("method", data.get("method", "time"), METHODS)
    duration = val.positive("duration_s", data.get("duration_s", 120.0), "s")
    if method == "time" and duration > limits.TIME_DURATION_S[1]:
        raise ParameterError("duration_s", duration, f"at most {limits.TIME_DURATION_S[1]:g} s (ride_opt.limits)")
    if method == "frequency" and not limits.FREQUENCY_DURATION_S[0] <= duration <= limits.FREQUENCY_DURATION_S[1]:
        raise ParameterError("duration_s", duration, "a window of the expected maxima in [{:g}, {:g}] s".format(
            *limits.FREQUENCY_DURATION_S))
    dt = val.in_range("dt", data.get("dt", 0.01), *limits.DT_S, "s")
    if duration / dt > limits.STEPS:
        raise ParameterError("duration_s", duration, f"at most {limits.STEPS} steps of dt = {dt:g} s")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ParameterError(key, data[key], "a string")
    if method == "time" and duration < limits.TIME_DURATION_S[0]:
        raise ParameterError("duration_s", duration, f"at least {limits.TIME_DURATION_S[0]:g} s (the "
                             f"{limits.SETTLE_S:g} s start-up transient excluded from the metrics and the "
                             f"{limits.MTVV_WINDOW_S:g} s window of the MTVV)")

    metrics_raw = data.get("metrics", [m for m in DEFAULT_METRICS if method in metric_entry(m).methods])
    if not isinstance(metrics_raw, list) or not metrics_raw:
        raise ProblemFileError(f"{source}: metrics must be a non-empty list; allowed: {', '.join(metric_names())}")
    metrics = []
    for i, m in enumerate(metrics_raw):
        val.one_of(f"metrics[{i}]", m, metric_names())
        if method not in metric_entry(m).methods:
            raise ParameterError(f"metrics[{i}]", m, f"a metric available with method {method!r}: "
                                 + ", ".join(metric_names(method)))
        if m not in metrics:
            metrics.append(m)

    roads = [road_reference(r, f"axes.road[{i}]", base_dir)   # a registered road or a road file (road_files)
             for i, r in enumerate(_axis_list(source, "road", axes_raw["road"]))]
    speeds = [val.in_range(f"axes.speed_mph[{i}]", s, *limits.SPEED_MPH, "mph")
              for i, s in enumerate(_axis_list(source, "speed_mph", axes_raw["speed_mph"]))]
    controllers = [val.one_of(f"axes.controller[{i}]", c, controller_names())
                   for i, c in enumerate(_axis_list(source, "controller", axes_raw.get("controller", ["passive"])))]
    horizons = None
    if "horizon" in axes_raw:
        horizons = [val.positive_int(f"axes.horizon[{i}]", h, minimum=1)
                    for i, h in enumerate(_axis_list(source, "horizon", axes_raw["horizon"]))]
        if max(horizons) > limits.MPC_HORIZON:
            raise ParameterError("axes.horizon", max(horizons), f"a horizon of at most {limits.MPC_HORIZON} steps")
        if not any(is_predictive(c) for c in controllers):
            raise ParameterError("axes.horizon", horizons, "no horizon unless axes.controller has an MPC controller ("
                                 + ", ".join(c for c in controller_names() if is_predictive(c)) + ")")
    pax = preview_axes(source, axes_raw, controllers, method, is_predictive, _axis_list)
    if method == "frequency":
        bad = [c for c in controllers if c != "passive"]
        if bad:
            raise ParameterError("axes.controller", bad[0], "'passive' only with method 'frequency' (a semi-active "
                                 "damper is nonlinear: use method 'time')")
        if "seeds" in axes_raw:
            raise ProblemFileError(f"{source}: axes.seeds has no meaning with method 'frequency' (the frequency-domain "
                                   "ride is exact and seed-free); remove it or use method 'time'")
        seeds = [None]
    else:
        seeds = _seeds(source, axes_raw.get("seeds", [0]))
    trucks = _trucks(source, axes_raw.get("truck", ["baseline_rear_cab"]), base_dir)
    designs = _designs(source, axes_raw.get("design", [{"label": "baseline"}]))
    wheelbase = max(float(t.axle_positions[-1]) for _, t in trucks)
    for i, r in enumerate(roads):   # a measured road: spacing fine enough for every speed, long enough for the run
        for sp in speeds:
            check_road_for_run(r, sp * MPH, duration if method == "time" else None, wheelbase, f"axes.road[{i}]")

    group_by = data.get("group_by", list(DEFAULT_GROUP_BY))
    if not isinstance(group_by, list) or not group_by:
        raise ProblemFileError(f"{source}: group_by must be a non-empty list; allowed: {', '.join(GROUP_KEYS)}")
    group_by = tuple(val.one_of(f"group_by[{i}]", g, GROUP_KEYS) for i, g in enumerate(group_by))
    baseline = val.one_of("baseline", data.get("baseline", "passive"), controller_names())
    description = str(data.get("description", ""))

    n_points = len(trucks) * len(designs) * len(roads) * len(speeds) * len(seeds) * sum(
        (len(horizons) if (horizons is not None and is_predictive(c)) else 1)
        * len(preview_variants(pax, is_predictive(c))) for c in controllers)
    if n_points > limits.SWEEP_POINTS:
        raise ParameterError("axes", f"{n_points} points", f"at most {limits.SWEEP_POINTS} points (ride_opt.limits)")
    points: list[Any] = []
    for (t_label, truck), (d_label, overrides), road, speed, controller in itertools.product(
            trucks, designs, roads, speeds, controllers):
        hs = horizons if (horizons is not None and is_predictive(controller)) else [None]
        pvs = preview_variants(pax, is_predictive(controller))
        for horizon, pv, seed in itertools.product(hs, pvs, seeds):
            points.append(PointSpec(index=len(points), method=method, road=road, speed_mph=speed, seed=seed,
                                    controller=controller, horizon=horizon, truck=t_label, design=d_label,
                                    overrides=overrides, duration_s=duration, dt=dt, metrics=tuple(metrics),
                                    truck_parameters=truck.to_dict(), **dict(zip(PREVIEW_AXES, pv))))  # type: ignore[arg-type]
    axes = {"road": roads, "speed_mph": speeds, "seeds": seeds, "controller": controllers,
            "horizon": horizons, "truck": [lab for lab, _ in trucks], "design": designs, **pax.to_dict()}
    src = {"path": source, "text": text, "data": data}
    return SweepSpec(name=name, description=description, method=method, duration_s=duration, dt=dt,
                     metrics=tuple(metrics), axes=axes, group_by=group_by, baseline=baseline, source=src,
                     points=tuple(points))
