"""MPC benchmark suite: problem files, preview sources, closed-loop runs and result rows.

A benchmark problem (``problems/mpc/*.toml``) names a road, a speed, a duration, a
seed, the MPC horizon and step, the stroke bound, the damper range, the preview
source and the controller variants to run.  Every variant is run in closed loop with
the nonlinear 1-d.o.f. seat (:func:`ride_opt.analysis.seat_loop.simulate_seat`, bump stops at
7.5 cm) on the same base (seat-mount) acceleration, exactly previewed (thesis §5.9).

Preview sources (``preview_source``)
------------------------------------
``"truck"``
    The thesis' setting: the seat-mount acceleration recorded from a 15-d.o.f. truck
    run, ``ride_opt.analysis.simulate.record_seat_mount_acceleration(road, speed_mph,
    duration_s, seed, dt)``, on any registered road (:func:`ride_opt.excitation.psd.road_names`).
    A recording that fails stops the problem with its reason (no switch to another source).
``"synthetic"``
    (``smooth_highway`` and ``gravel``, :data:`ROADS`): seeded Gaussian noise shaped in the
    frequency domain to a seat-mount-like
    spectrum: the road acceleration PSD of Wong's power law ``S(n) = C_sp n^-N``
    (Table 3.2, ``N = 2.1``) at the vehicle speed, ``(2 pi f)^4 f^-N``, filtered by
    a lightly damped 1.5 Hz cab resonance (``zeta = 0.1``, transmissibility
    ``(2 zeta wn s + wn^2)/(s^2 + 2 zeta wn s + wn^2)``) and by a 20 Hz first-order
    low-pass (tyre/frame roll-off), then scaled to an RMS of ``rms_ref (V/V_ref)^((N-1)/2)``:
    smooth highway 0.5 m/s^2 at 60 mph, gravel 2.0 m/s^2 at 40 mph.  The gravel
    level is set so that the passive seat reaches ~7.5-8 cm of stroke (it hits the
    stops) as in Table 5.4 (7.9 cm); 1.5 m/s^2 would not reach them with this shape.

Metrics
-------
``vertical_g``: RMS of the ``W_k``-weighted seat acceleration (ISO 2631-1), in g, with
the digital filter of :func:`ride_opt.comfort.digital_weighting` (``weighting_source``).
``total_g`` equals ``vertical_g``: the 1-d.o.f.
seat setting has only the vertical axis (the fore-aft share needs the truck model).

The bound
---------
The ``clairvoyant`` row (``bound``, :func:`bound_rows`) is the offline optimum of the whole
record's damping sequence, one IPOPT NLP with the true base motion and the controllers' damping
bounds and control step (:mod:`ride_opt.bench.clairvoyant`); ``gain_share_pct`` (``share%``) of
every row is ``100 (passive - row) / (passive - clairvoyant)``.
"""

import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt import limits
from ride_opt import validation as val
from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.accounting import definition_text, solver_accounting
from ride_opt.control.base import DamperLimits
from ride_opt.control.preview.road import check_sensor_value
from ride_opt.control.registry import build_controller, controller_entry, controller_names
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.excitation.road_files import check_road_for_run, is_road_file, road_reference
from ride_opt.models.seat import SeatParameters
from ride_opt.units import MPH

__all__ = ["MPCProblem", "BenchRow", "BenchResult", "load_problem", "default_problem_paths",
           "base_acceleration", "synthetic_seat_mount_acceleration", "weighted_rms", "run_problem",
           "run_suite", "format_table", "ROADS", "PREVIEW_SOURCES", "BOUND_MODES", "BOUND_AUTO_STEPS",
           "bound_rows", "add_gain_shares"]

G = 9.81


#: preview sources: excitation of the 1-d.o.f. loop ("truck" recording, "synthetic"), or previews a truck can
#: have, run with the full truck in the loop (ride_opt.control.preview; a list runs several)
PREVIEW_SOURCES = ("truck", "synthetic", "oracle", "road_sensor", "wheelbase", "none")
TRUCK_LOOP_SOURCES = ("oracle", "road_sensor", "wheelbase", "none")
#: control steps must be below this for the W_k metric filter to exist (12.5 Hz corner below 0.45 fs)
DT_MAX_WEIGHTING = 0.45 / 12.5
#: synthetic source: road -> (Wong N, reference RMS m/s^2, reference speed mph)
ROADS = {
    "smooth_highway": (2.1, 0.5, 60.0),
    "gravel": (2.1, 2.0, 40.0),
}

#: problem-file key -> RoadSensorSpec field (bounds: ride_opt.control.preview.road.SENSOR_BOUNDS, ride_opt.limits)
SENSOR_KEYS = {"lookahead_m": "lookahead_m", "sensor_noise_mm": "noise_mm", "sensor_latency_ms": "latency_ms",
               "sensor_rate_hz": "rate_hz"}

_FIELDS = {
    "name": "problem name (default: file stem)",
    "description": "free text",
    "road": "a registered road (ride_opt.excitation.psd.road_names()) or a road file (a problems/roads name, a .csv "
            "or .crg path); with preview_source = 'synthetic' one of "
            + ", ".join(ROADS),
    "speed_mph": "vehicle speed, mph (> 0)",
    "duration_s": "simulated time, s (> 0)",
    "quick_duration_s": "simulated time with --quick, s (> 0; default 5)",
    "seed": "integer >= 0",
    "horizon": "MPC prediction/preview steps N (integer, 1 to 200)",
    "dt": "control step, s (0.001-0.02 for preview_source 'truck'; < 0.036 for the W_k metric)",
    "weighting": "true: the qp_mpc variant uses the W_k-weighted cost (eq. 5.29)",
    "z_lim_m": "stroke bound of E.12, m (0 < z_lim <= 0.075)",
    "c_min": "minimum damping, N s/m (>= 0)",
    "c_max": "maximum damping, N s/m (> 0, >= c_min)",
    "c_passive": "passive damping, N s/m (default 730)",
    "preview_source": "'truck' or 'synthetic' (1-d.o.f. loop), or one or a list of 'oracle', 'road_sensor', "
                      "'wheelbase', 'none' (full truck in the loop, ride_opt.control.preview)",
    "variants": "list of registered controllers (ride_opt.control.registry)",
    "lookahead_m": "road_sensor: distance ahead of the front axle, m, in (0, 200] (default 10)",
    "sensor_noise_mm": "road_sensor: noise per reading, mm, in [0, 50] (default 1)",
    "sensor_latency_ms": "road_sensor: latency, ms, in [0, 1000] (default 10)",
    "sensor_rate_hz": "road_sensor: readings per second, in [10, 20000] (default 1000)",
    "sensor_errors": "road_sensor: list of sensor-error cases, one row each (ride_opt.control.preview.sensors."
                     "SENSOR_ERROR_CASES: ideal, realistic, uncompensated, <error>_1x / _3x); default: the ideal "
                     "sensor of the other keys",
    "sensor_error": "road_sensor: table of SensorErrors settings replacing the stated defaults (ranges "
                    "ride_opt.limits.SENSOR_ERRORS), with sensor_errors",
    "truck": "truck file for the truck loop (default baseline_rear_cab)",
}


@dataclass(frozen=True)
class MPCProblem:
    """One MPC benchmark problem (validated; see ``problems/mpc/*.toml``)."""

    name: str
    road: str
    speed_mph: float
    duration_s: float
    seed: int = 0
    horizon: int = 10
    dt: float = 0.01
    weighting: bool = False
    z_lim_m: float = 0.07
    c_min: float = 73.0
    c_max: float = 1460.0
    c_passive: float = 730.0
    preview_source: str = "truck"
    variants: tuple = ("passive", "skyhook", "nmpc", "qp_mpc")
    quick_duration_s: float = 5.0
    description: str = ""
    path: str = ""
    lookahead_m: float = 10.0
    sensor_noise_mm: float = 1.0
    sensor_latency_ms: float = 10.0
    sensor_rate_hz: float = 1000.0
    truck: str = "baseline_rear_cab"
    sensor_errors: tuple = ()
    sensor_error: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("name", "description"):
            if not isinstance(getattr(self, key), str):
                raise ParameterError(key, getattr(self, key), "a string")
        object.__setattr__(self, "speed_mph", val.in_range("speed_mph", self.speed_mph, *limits.SPEED_MPH, "mph"))
        for key in ("duration_s", "quick_duration_s"):
            d = val.positive(key, getattr(self, key), "s")
            if d > limits.TIME_DURATION_S[1]:
                raise ParameterError(key, d, f"a duration in (0, {limits.TIME_DURATION_S[1]:g}] s (ride_opt.limits)")
            object.__setattr__(self, key, d)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed < 2**63:
            raise ParameterError("seed", self.seed if isinstance(self.seed, (str, float, bool)) or
                                 len(str(self.seed)) < 30 else "a huge integer", "an integer >= 0 (below 2**63)")
        if isinstance(self.horizon, int) and not isinstance(self.horizon, bool) and self.horizon > limits.MPC_HORIZON:
            raise ParameterError("horizon", "an integer of %d digits" % len(str(self.horizon))
                                 if len(str(self.horizon)) > 30 else self.horizon,
                                 f"an integer in [1, {limits.MPC_HORIZON}] (ride_opt.limits)")
        object.__setattr__(self, "horizon", val.positive_int("horizon", self.horizon))
        dt = val.in_range("dt", self.dt, *limits.MPC_DT_S, "s")
        if self.preview_source == "truck" and not 1e-3 <= dt <= 0.02:
            raise ParameterError("dt", self.dt, "a step in [0.001, 0.02] s for preview_source 'truck' "
                                                "(the 15-d.o.f. simulator's range)")
        if dt >= DT_MAX_WEIGHTING:
            raise ParameterError("dt", self.dt, f"a step in (0, {DT_MAX_WEIGHTING:.4g}) s (the W_k weighting "
                                                "of the metric needs its 12.5 Hz corner below 0.45/dt)")
        object.__setattr__(self, "dt", dt)
        if max(self.duration_s, self.quick_duration_s) / dt > limits.STEPS:
            raise ParameterError("duration_s", self.duration_s, f"at most {limits.STEPS} steps of dt = {dt:g} s "
                                 "(ride_opt.limits)")
        if not isinstance(self.weighting, bool):
            raise ParameterError("weighting", self.weighting, "true or false")
        z = val.positive("z_lim_m", self.z_lim_m, "m")
        if z > 0.075:
            raise ParameterError("z_lim_m", self.z_lim_m, "a bound in (0, 0.075] m (bump stops at 7.5 cm)")
        object.__setattr__(self, "z_lim_m", z)
        object.__setattr__(self, "c_min", val.non_negative("c_min", self.c_min, "N s/m"))
        object.__setattr__(self, "c_max", val.positive("c_max", self.c_max, "N s/m"))
        object.__setattr__(self, "c_passive", val.positive("c_passive", self.c_passive, "N s/m"))
        if self.c_min > self.c_max:
            raise ParameterError("c_min", self.c_min, f"<= c_max = {self.c_max}")
        sources = [self.preview_source] if isinstance(self.preview_source, str) else self.preview_source
        if not isinstance(sources, (list, tuple)) or not sources:
            raise ParameterError("preview_source", self.preview_source, "a source or a non-empty list of sources")
        for src in sources:
            val.one_of("preview_source", src, PREVIEW_SOURCES)
        if len(set(sources)) != len(sources):
            raise ParameterError("preview_source", list(sources), "a list without repetitions (each source "
                                 "gives its own rows)")
        if len(sources) > 1 and not all(src in TRUCK_LOOP_SOURCES for src in sources):
            raise ParameterError("preview_source", list(sources), "a list of " + ", ".join(TRUCK_LOOP_SOURCES))
        object.__setattr__(self, "preview_source", sources[0] if len(sources) == 1 else tuple(sources))
        for name, sensor_field in SENSOR_KEYS.items():
            object.__setattr__(self, name, check_sensor_value(sensor_field, getattr(self, name), name))
        if self.preview_source == "synthetic":
            val.one_of("road", self.road, tuple(ROADS))
        else:   # a registered road or a measured road file (ride_opt.excitation.road_files), checked for the run
            road_reference(self.road, "road")
            if is_road_file(self.road):
                from ride_opt.params import load_truck

                check_road_for_run(self.road, self.speed_mph * MPH, max(self.duration_s, self.quick_duration_s),
                                   float(load_truck(self.truck).axle_positions[-1]), "road")
        variants = self.variants
        if isinstance(variants, str) or not isinstance(variants, (list, tuple)) or not variants:
            raise ParameterError("variants", variants, "a non-empty list of " + ", ".join(controller_names()))
        for v in variants:
            val.one_of("variants", v, controller_names())
        if len(set(variants)) != len(variants):
            raise ParameterError("variants", list(variants), "a list without repetitions")
        object.__setattr__(self, "variants", tuple(variants))
        from ride_opt.control.preview.sensors import check_error_settings

        cases, _ = check_error_settings(self.sensor_errors, self.sensor_error)
        object.__setattr__(self, "sensor_errors", cases)

    @property
    def limits(self) -> DamperLimits:
        """The damper limits ``c_min``, ``c_max``, ``c_passive`` (eq. 5.17-5.19).

        Returns
        -------
        DamperLimits
        """
        return DamperLimits(c_min=self.c_min, c_max=self.c_max, c_passive=self.c_passive)

    @property
    def preview_sources(self) -> tuple:
        """The preview source(s) as a tuple.

        Returns
        -------
        tuple of str
        """
        return (self.preview_source,) if isinstance(self.preview_source, str) else tuple(self.preview_source)

    @property
    def truck_loop(self) -> bool:
        """True when the problem runs the full truck in the loop (a preview a truck can have).

        Returns
        -------
        bool
        """
        return any(src in TRUCK_LOOP_SOURCES for src in self.preview_sources)

    def to_dict(self) -> dict:
        """The problem's fields as plain values (lists for the variants and a list of sources).

        Returns
        -------
        dict
        """
        d = asdict(self)
        d["variants"] = list(self.variants)
        d["sensor_errors"] = list(self.sensor_errors)
        if not isinstance(self.preview_source, str):
            d["preview_source"] = list(self.preview_source)
        return d


def load_problem(path: str | os.PathLike[str]) -> MPCProblem:
    """Read and validate an MPC benchmark problem file (TOML).

    The file is read through the bounded reader (:func:`ride_opt.params.read_toml`, a regular UTF-8
    file of at most :data:`ride_opt.limits.INPUT_FILE_BYTES`).  The road-sensor keys are checked
    against the bounds of :mod:`ride_opt.limits` (as the ``ride`` flags and the sweep axes) and are
    accepted only with ``"road_sensor"`` among the preview sources (elsewhere they would be ignored).

    Parameters
    ----------
    path : str or Path
        A ``.toml`` file, or a problem name in ``problems/mpc``.

    Returns
    -------
    MPCProblem

    Raises
    ------
    ProblemFileError
        Missing file, not a regular UTF-8 file within the size bound, invalid TOML, unknown keys.
    ParameterError
        A field with a value outside its allowed range (names file, key, value, allowed).
    """
    from ride_opt.params import PROBLEMS_DIR, read_toml

    path = Path(os.fspath(path))
    if path.suffix == "" and len(path.parts) == 1 and not path.exists():
        candidate = PROBLEMS_DIR / "mpc" / f"{path.name}.toml"     # a problem name: problems/mpc/<name>.toml
        if candidate.is_file():
            path = candidate
    assert isinstance(path, Path)
    if not path.exists():
        raise ProblemFileError(f"MPC problem file {str(path)!r} does not exist")
    data = read_toml(path, "MPC problem file")
    val.check_table(str(path), "", data, tuple(_FIELDS), required=("road", "speed_mph", "duration_s"))
    data.setdefault("name", path.stem)
    try:
        if isinstance(data.get("road"), str) and is_road_file(data["road"]):   # relative to the problem's folder
            data["road"] = road_reference(data["road"], "road", path.parent)
        problem = MPCProblem(path=str(path), **data)
    except ParameterError as exc:
        raise ParameterError(f"{path.name}: {exc.field}", exc.value, exc.allowed) from None
    given = [k for k in (*SENSOR_KEYS, "sensor_errors", "sensor_error") if k in data]
    if given and "road_sensor" not in problem.preview_sources:
        raise ParameterError(f"{path.name}: {given[0]}", data[given[0]], "a road-sensor setting only with "
                             f"'road_sensor' in preview_source (given: {', '.join(problem.preview_sources)})")
    return problem


def default_problem_paths() -> list:
    """The problem files shipped in ``problems/mpc/`` of the source tree (without horizon sweeps).

    Returns
    -------
    list of Path
    """
    from ride_opt.params import PROBLEMS_DIR

    root = PROBLEMS_DIR / "mpc"
    from ride_opt.bench.horizon import is_horizon_sweep

    paths = [p for p in sorted(root.glob("*.toml")) if not is_horizon_sweep(p)]
    if not paths:
        raise ProblemFileError(f"no MPC problem files found in {root}; pass --problem FILE")
    return paths


# ---------------------------------------------------------------------------
# Excitation
# ---------------------------------------------------------------------------

def synthetic_seat_mount_acceleration(road: str, speed_mph: float, duration_s: float, seed: int,
                                      dt: float) -> np.ndarray:
    """Synthetic seat-mount acceleration, m/s^2 (see module notes for the spectrum).

    Parameters
    ----------
    road : {"smooth_highway", "gravel"}
        A road of :data:`ROADS`.
    speed_mph : float
        Speed, mph.
    duration_s : float
        Length, s.
    seed : int
        Seed of the Gaussian noise.
    dt : float
        Sample step, s.

    Returns
    -------
    ndarray
        ``round(duration_s / dt)`` samples, m/s^2.
    """
    val.one_of("road", road, tuple(ROADS))
    speed = val.positive("speed_mph", speed_mph, "mph")
    n = int(round(val.positive("duration_s", duration_s, "s") / dt))
    if n < 2:
        raise ParameterError("duration_s", duration_s, f"at least two steps of dt = {dt} s")
    N_exp, rms_ref, v_ref = ROADS[road]
    rng = np.random.default_rng(seed)
    white = rng.standard_normal(n)
    f = np.fft.rfftfreq(n, dt)
    f[0] = 1.0
    s = 2j * np.pi * f
    wn, zeta = 2 * np.pi * 1.5, 0.1
    H = (2 * zeta * wn * s + wn**2) / (s**2 + 2 * zeta * wn * s + wn**2) / (1 + s / (2 * np.pi * 20.0))
    shape = np.abs(H) * np.sqrt((2 * np.pi * f) ** 4 * f ** (-N_exp))
    shape[0] = 0.0
    y = np.fft.irfft(np.fft.rfft(white) * shape, n)
    rms = rms_ref * (speed / v_ref) ** ((N_exp - 1) / 2)
    return y * rms / np.std(y)


def base_acceleration(problem: MPCProblem, duration_s: float | None = None, truck: Any = None) -> tuple:
    """Seat-mount acceleration for ``problem`` and the name of the source actually used.

    Parameters
    ----------
    problem : MPCProblem
    duration_s : float, optional
        Length, s (default the problem's ``duration_s``).
    truck : TruckParameters or str, optional
        The truck the ``"truck"`` preview source records the seat-mount acceleration of (default the baseline).

    Returns
    -------
    (ndarray, str)
        The acceleration at the control steps, m/s^2, and ``"truck"`` or ``"synthetic"``.
    """
    duration = problem.duration_s if duration_s is None else duration_s
    if problem.preview_source == "truck":
        from ride_opt.analysis.simulate import record_seat_mount_acceleration

        # a truck recording that fails is an error with its reason, never a silent switch of excitation
        kw = {} if truck is None else {"truck": truck}
        w = np.asarray(record_seat_mount_acceleration(problem.road, problem.speed_mph, duration, problem.seed,
                                                      problem.dt, **kw), dtype=float).ravel()
        return w, "truck"
    return synthetic_seat_mount_acceleration(problem.road, problem.speed_mph, duration, problem.seed,
                                             problem.dt), "synthetic"


# ---------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------

def _wk_digital(fs):
    """The digital ISO 2631-1 ``W_k`` filter at ``fs`` (:func:`ride_opt.comfort.digital_weighting`)."""
    from ride_opt.comfort import digital_weighting

    b, a = digital_weighting("Wk", fs)
    return np.asarray(b, float), np.asarray(a, float), "ride_opt.comfort"


def weighted_rms(accel: npt.ArrayLike, dt: float) -> tuple:
    """RMS of the ``W_k``-weighted acceleration (ISO 2631-1 §6.1) and the weighting source name.

    Parameters
    ----------
    accel : array_like
        Acceleration at the steps ``dt``, m/s^2 (filtered from rest).
    dt : float
        Sample step, s.

    Returns
    -------
    (float, str)
        The weighted RMS, m/s^2, and the filter's source.
    """
    b, a, source = _wk_digital(1.0 / dt)
    y = scipy.signal.lfilter(b, a, np.asarray(accel, dtype=float))
    return float(np.sqrt(np.mean(y**2))), source


# ---------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------

@dataclass
class BenchRow:
    """Closed-loop result of one variant on one problem (see :func:`run_problem`)."""

    problem: str
    variant: str
    horizon: int
    vertical_g: float
    total_g: float
    max_stroke_m: float
    bump_stop_contacts: int
    median_solve_ms: float | None
    p99_solve_ms: float | None
    wall_s: float
    fallbacks: int
    iterations_mean: float | None = None
    failures: int = 0
    #: unweighted RMS seat acceleration of the whole run, m/s^2; None where not computed (truck-loop rows)
    unweighted_rms_m_s2: float | None = None
    change_vs_passive_pct: float | None = None
    change_vs_skyhook_pct: float | None = None
    weighted_cost: bool = False
    duration_s: float = 0.0
    preview_source_used: str = ""
    weighting_source: str = ""
    preview_source: str = ""
    preview: dict = field(default_factory=dict)
    prediction_rms_m_s2: float | None = None
    #: sensor-error case of a road_sensor row (ride_opt.control.preview.sensors), "" elsewhere
    sensor_errors: str = ""
    #: (passive - row) / (passive - oracle) of vertical_g, same variant with the oracle preview (truck-loop rows)
    oracle_gain_share: float | None = None
    diagnostics: dict = field(default_factory=dict)
    accounting: dict | None = None
    #: share of the achievable gain over passive, % = 100 (passive - row) / (passive - clairvoyant)
    #: (:func:`ride_opt.bench.clairvoyant.gain_share`); None without a solved bound row
    gain_share_pct: float | None = None
    #: the clairvoyant row's solve (ClairvoyantBound / TruckBound ``to_dict``: NLP value, replay, status, times)
    bound: dict | None = None

    def to_dict(self) -> dict:
        """The row as plain values.

        Returns
        -------
        dict
        """
        return asdict(self)


@dataclass
class BenchResult:
    """All rows of a benchmark run plus notes."""

    rows: list
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """Rows and notes as plain values.

        Returns
        -------
        dict
        """
        return {"results": [r.to_dict() for r in self.rows], "notes": list(self.notes)}


def _build_controller(variant, problem):
    """Registry controller ``variant`` for the problem's seat; preview (MPC) controllers get its horizon and z_lim."""
    seat = SeatParameters(c_min=problem.c_min, c_max=problem.c_max, c_passive=problem.c_passive)
    kw = dict(horizon=problem.horizon, z_lim=problem.z_lim_m) if controller_entry(variant).predictive else {}
    if controller_entry(variant).cost_follows_problem:
        kw["cost"] = "wk" if problem.weighting else "accel"
    return build_controller(variant, seat, dt=problem.dt, **kw)


def _pct(ref, x):
    """Change % = 100 (x - ref) / ref: negative = less weighted acceleration than ``ref`` (better)."""
    if ref is None or not ref:
        return None
    return 100.0 * (x - ref) / ref


#: ``bound``: the clairvoyant row always, never, or where the record has at most BOUND_AUTO_STEPS steps
BOUND_MODES = ("auto", "on", "off")
#: ``bound = "auto"`` solves the clairvoyant optimum for records of at most this many control steps
#: (60 s at dt = 0.01 s: every shipped problem, full and --quick)
BOUND_AUTO_STEPS = 6000


def _bound_wanted(bound: str, n_steps: int) -> bool:
    """True if the clairvoyant row is run for a record of ``n_steps`` under ``bound`` (:data:`BOUND_MODES`)."""
    val.one_of("bound", bound, BOUND_MODES)
    return bound == "on" or (bound == "auto" and n_steps <= BOUND_AUTO_STEPS)


def run_problem(problem: MPCProblem, quick: bool = False, variants: tuple | None = None, truck: Any = None,
                base: tuple | None = None, cache: dict | None = None, bound: str = "off") -> list:
    """Run every variant of ``problem`` in closed loop; return a list of :class:`BenchRow`.

    Parameters
    ----------
    problem : MPCProblem
    quick : bool
        Use ``quick_duration_s`` instead of ``duration_s``.
    variants : tuple of str, optional
        Variants to run (default the problem's).
    truck : TruckParameters or str, optional
        The truck whose seat-mount acceleration the ``"truck"`` preview source records (default the baseline).
    base : (ndarray, str), optional
        An already recorded ``(acceleration, source)`` of :func:`base_acceleration` to reuse.
    cache : dict, optional
        Keeps the built controllers and reuses them (reset before each run) for problems with the same
        controller settings, so ``wall_s`` of a reused one excludes its build.
    bound : {"off", "on", "auto"}
        Add the clairvoyant offline optimum's row (:func:`bound_rows`) and every row's
        ``gain_share_pct``: never, always, or for records of at most :data:`BOUND_AUTO_STEPS` steps.

    Returns
    -------
    list of BenchRow
    """
    duration = problem.quick_duration_s if quick else problem.duration_s
    want_bound = _bound_wanted(bound, int(round(duration / problem.dt)))
    if problem.truck_loop:
        from ride_opt.bench.preview_suite import run_truck_problem
        rows = run_truck_problem(problem, quick=quick, row_class=BenchRow)
        if want_bound:
            rows += bound_rows(problem, duration, rows, truck=truck)
        _add_relative(rows)
        add_gain_shares(rows)
        return rows
    w, source = base if base is not None else base_acceleration(problem, duration, truck=truck)
    rows, dampings = [], {}
    for variant in variants or problem.variants:
        t0 = time.perf_counter()
        key = (variant, problem.horizon, problem.dt, problem.z_lim_m, problem.c_min, problem.c_max,
               problem.c_passive, problem.weighting)
        ctl = cache.get(key) if cache is not None else None
        if ctl is None:
            ctl = _build_controller(variant, problem)
            if cache is not None:
                cache[key] = ctl
        res = simulate_seat(ctl, w, problem.dt, seat=SeatParameters(c_min=problem.c_min, c_max=problem.c_max,
                                                                    c_passive=problem.c_passive))
        wall = time.perf_counter() - t0
        dampings[variant] = res.damping
        wrms, wsrc = weighted_rms(res.seat_accel, problem.dt)
        d = res.diagnostics or {}
        rows.append(BenchRow(
            problem=problem.name, variant=variant,
            horizon=problem.horizon if controller_entry(variant).predictive else 0,
            vertical_g=wrms / G, total_g=wrms / G, max_stroke_m=res.max_stroke,
            bump_stop_contacts=res.bump_stop_contacts,
            median_solve_ms=d.get("solve_median_ms"), p99_solve_ms=d.get("solve_p99_ms"),
            wall_s=wall, fallbacks=int(d.get("fallbacks", 0)),
            iterations_mean=d.get("iterations_mean", d.get("osqp_iterations_mean")),
            failures=int(d.get("failures", 0)) + int(d.get("safe_law", 0)),
            unweighted_rms_m_s2=res.rms_accel,
            weighted_cost=bool(getattr(ctl, "weighted", False)),
            duration_s=duration, preview_source_used=source, weighting_source=wsrc, diagnostics=d,
            accounting=solver_accounting(d),
        ))
    if want_bound:
        rows += bound_rows(problem, duration, rows, base=(w, source), dampings=dampings)
    _add_relative(rows)
    add_gain_shares(rows)
    return rows


def bound_rows(problem: MPCProblem, duration: float, rows: list, base: tuple | None = None,
               dampings: dict | None = None, truck: Any = None) -> list:
    """The clairvoyant offline optimum's row of a problem (:mod:`ride_opt.bench.clairvoyant`).

    1-d.o.f. problems: the NLP on the problem's own base acceleration ``base``, exact for this setting
    (its metric is checked against the benchmark's replay of its damping, ``bound["replay_g"]``).
    If a controller row is below the bound by more than the solve's tolerance (IPOPT's optimum is
    local), the NLP is solved again from that controller's damping (``dampings``) and the better
    optimum kept; the restarts are in ``bound["starts"]``.  Truck-loop problems: the NLP on the
    passive truck's seat-mount acceleration (at the sub-steps, the truck metric's sampling), replayed in
    the 15-d.o.f. truck; the row's ``vertical_g`` is the truck replay's, the NLP's value and the
    difference (``bound["nlp"]``, ``bound["discrepancy_pct"]``) are in ``bound``.

    Parameters
    ----------
    problem : MPCProblem
    duration : float
        Record length, s.
    rows : list of BenchRow
        The controller rows (to check the bound against).
    base : (ndarray, str), optional
        1-d.o.f. problems: the base acceleration and its source.
    dampings : dict of str -> ndarray, optional
        1-d.o.f. problems: each variant's applied damping (restarts).
    truck : TruckParameters or str, optional
        Truck-loop problems: the truck (default the problem's).

    Returns
    -------
    list of BenchRow
        One row, variant ``"clairvoyant"``; ``failures`` = 1 if IPOPT did not solve it.
    """
    from ride_opt.bench import clairvoyant as cv

    if problem.truck_loop:
        from ride_opt.params import load_truck

        # the truck-loop controllers use the truck's seat and damper limits (controller_for_truck): so does the bound
        P = truck if truck is not None and not isinstance(truck, str) else load_truck(truck or problem.truck)
        tb = cv.cached_truck_bound(P, problem.road, problem.speed_mph, duration, problem.seed, problem.dt)
        b = tb.nlp
        diag = {**tb.to_dict(), "setting": "NLP on the passive truck's seat-mount acceleration, replayed in the "
                                           "15-d.o.f. truck (row = replay)"}
        vg, tg, stroke, contacts = tb.truck_g, tb.truck_total_g, tb.truck_max_stroke_m, tb.truck_bump_stop_contacts
        used, wsrc = "15-dof truck replay of the 1-dof NLP", "ride_opt.comfort (time filtering)"
    else:
        assert base is not None  # the 1-d.o.f. problems always record their seat-mount motion
        w, used = base
        seat = SeatParameters(c_min=problem.c_min, c_max=problem.c_max, c_passive=problem.c_passive)
        b = cv.cached_bound(w, problem.dt, seat)
        ref = [r for r in rows if not r.preview_source and r.vertical_g < b.vertical_g * (1 - cv.BOUND_RTOL)]
        if ref and dampings:
            best = min(ref, key=lambda r: r.vertical_g)
            b = cv.cached_bound(w, problem.dt, seat, starts={best.variant: dampings[best.variant]})
        diag = b.to_dict()
        vg = tg = b.vertical_g
        stroke, contacts = b.max_stroke_m, b.bump_stop_contacts
        wsrc = _wk_digital(1.0 / problem.dt)[2]
    return [BenchRow(
        problem=problem.name, variant="clairvoyant", horizon=0, vertical_g=vg, total_g=tg, max_stroke_m=stroke,
        bump_stop_contacts=int(contacts),
        median_solve_ms=None, p99_solve_ms=None, wall_s=b.build_s + b.solve_wall_s, fallbacks=0,
        iterations_mean=float(b.iterations), failures=0 if b.solved else 1, duration_s=duration,
        unweighted_rms_m_s2=None if problem.truck_loop else b.rms_accel_m_s2,
        preview_source_used=used, weighting_source=wsrc, bound=diag)]


def add_gain_shares(rows: list) -> None:
    """Set every row's ``gain_share_pct`` from the passive and ``"clairvoyant"`` rows (in place).

    Parameters
    ----------
    rows : list of BenchRow
        One problem's rows; without a passive row or a solved clairvoyant row nothing is set.

    Returns
    -------
    None
    """
    from ride_opt.bench.clairvoyant import gain_share

    passive = next((r.vertical_g for r in rows if r.variant == "passive" and not r.preview_source), None)
    bound = next((r.vertical_g for r in rows if r.variant == "clairvoyant" and not r.failures), None)
    for r in rows:
        r.gain_share_pct = gain_share(passive, r.vertical_g, bound)


def _add_relative(rows):
    ref = {r.variant: r.vertical_g for r in rows if not r.preview_source}
    for r in rows:
        r.change_vs_passive_pct = _pct(ref.get("passive"), r.vertical_g)
        r.change_vs_skyhook_pct = _pct(ref.get("skyhook"), r.vertical_g)


def run_suite(paths: list | None = None, quick: bool = False, truck: Any = None, bound: str = "auto") -> BenchResult:
    """Load and run problem files.

    Parameters
    ----------
    paths : list of path, optional
        Problem files (default: :func:`default_problem_paths` without the full-truck preview-source
        problems ``preview_*``, which take minutes: name them with ``--problem``).
    quick : bool
        Each problem's ``quick_duration_s``.
    truck : TruckParameters or str, optional
        As in :func:`run_problem`.
    bound : {"auto", "on", "off"}
        The clairvoyant row (:func:`run_problem`); "auto" (default): for records of at most
        :data:`BOUND_AUTO_STEPS` control steps, i.e. every shipped problem.

    Returns
    -------
    BenchResult
    """
    problems = [load_problem(p) for p in (paths or default_problem_paths())]
    if not paths:
        problems = [p for p in problems if not p.truck_loop]
    rows = []
    for prob in problems:
        rows += run_problem(prob, quick=quick, truck=truck, bound=bound)
    notes = ["chg%pa / chg%sk: change % of vertical_g vs passive / skyhook = 100 (variant - ref) / ref, "
             "negative = better"]
    if any(not p.truck_loop for p in problems):
        notes.append("total_g equals vertical_g in the 1-d.o.f. seat problems, because that setting has only "
                     "the vertical axis.")
    if any(p.truck_loop for p in problems):
        notes.append("Preview-source problems run the 15-d.o.f. truck in the loop (ride_opt.control.preview); "
                     "prediction_rms_m_s2 is the RMS error of the previewed seat-mount acceleration over the horizon; "
                     "their unweighted_rms_m_s2 is not computed (null, '-' in the table).")
    if any(r.sensor_errors for r in rows):
        notes.append("sensor_errors rows: the road sensor mounted on the tractor frame with that error case "
                     "(ride_opt.control.preview.sensors; the preview column shows the case); oracle_gain_share = "
                     "(passive - row) / (passive - oracle) of vertical_g (JSON).")
    if any(r.variant == "clairvoyant" for r in rows):
        notes.append("clairvoyant: the offline optimum of the whole record's damping sequence (one IPOPT NLP, "
                     "true base motion, the controllers' damping bounds and dt; ride_opt.bench.clairvoyant), the "
                     "bound no causal controller can beat; share% = 100 (passive - row) / (passive - clairvoyant), "
                     "the share of the achievable gain over passive.")
        unsolved = [r.problem for r in rows if r.variant == "clairvoyant" and r.failures]
        if unsolved:
            notes.append("clairvoyant NOT solved (no share computed): " + ", ".join(unsolved))
        beaten = [f"{r.problem}/{r.variant}" for r in rows if r.variant != "clairvoyant" and
                  r.gain_share_pct is not None and r.gain_share_pct > 100.0 + _share_tol(r, rows)]
        if beaten:
            notes.append("rows below the clairvoyant bound beyond its tolerance: " + ", ".join(beaten))
    if rows:
        notes.append(f"The W_k weighting comes from {rows[0].weighting_source}.")
        by_source: dict[str, list[str]] = {}
        for r in rows:
            if r.preview_source_used:
                by_source.setdefault(r.preview_source_used, []).append(r.problem)
        notes.append("Seat-mount acceleration (the excitation and the MPC preview): " + "; ".join(
            f"{src} in {', '.join(dict.fromkeys(probs))}" for src, probs in sorted(by_source.items())) + ".")
    return BenchResult(rows=rows, notes=notes)


def _share_tol(row: BenchRow, rows: list) -> float:
    """Tolerance of a share above 100 %: the bound's solve (1-d.o.f.) or its truck-replay discrepancy, %."""
    from ride_opt.bench.clairvoyant import BOUND_RTOL

    b = next((r for r in rows if r.problem == row.problem and r.variant == "clairvoyant"), None)
    if b is None:
        return 0.0
    pas = next((r.vertical_g for r in rows if r.problem == row.problem and r.variant == "passive"), None)
    if not pas or pas <= b.vertical_g:
        return 0.0
    rel = abs((b.bound or {}).get("discrepancy_pct", 0.0)) / 100.0 + BOUND_RTOL
    return 100.0 * rel * b.vertical_g / (pas - b.vertical_g)


def format_table(result: BenchResult) -> str:
    """Plain-text table of a :class:`BenchResult` with the solver accounting of every MPC row.

    ``share%`` is each row's share of the achievable gain over passive (``gain_share_pct``, the
    clairvoyant row's 100 %), blank without a solved clairvoyant row.

    ``rms m/s2`` is the unweighted RMS seat acceleration, ``-`` where it is not computed (the
    truck-loop rows).  The accounting columns (:mod:`ride_opt.bench.accounting`, same definitions for every
    variant, printed below the table): solver calls, solved, acceptable, max-iter, infeasible,
    inaccurate, other statuses, soft-constraint steps and safe-law steps.

    Parameters
    ----------
    result : BenchResult

    Returns
    -------
    str
    """
    def f(x: Any, fmt: str) -> str:
        return "" if x is None else format(x, fmt)
    wp = max([len("problem")] + [len(r.problem) for r in result.rows])
    wv = max([len("variant")] + [len(r.variant) for r in result.rows])
    keys = (("solves", 6), ("solved", 6), ("acceptable", 4), ("max_iter", 5), ("infeasible", 4),
            ("inaccurate", 5), ("other", 5), ("soft", 4), ("safe_law", 4))
    labels = ("solves", "ok", "acc", "maxit", "infs", "inacc", "other", "soft", "safe")
    head = (f"{'problem':{wp}s} {'variant':{wv}s} {'preview':12s} {'N':>3s} {'vert g':>7s} {'total g':>7s} "
            f"{'rms m/s2':>8s} {'max z cm':>8s} "
            f"{'stops':>5s} {'chg%pa':>6s} {'chg%sk':>6s} {'share%':>6s} {'med ms':>7s} {'p99 ms':>7s} {'iter':>6s} "
            + " ".join(f"{lab:>{w}s}" for lab, (_, w) in zip(labels, keys)) + f" {'wall s':>7s}")
    lines = [head, "-" * len(head)]
    for r in result.rows:
        a = r.accounting
        acc = " ".join(f"{a[k]:>{w}d}" if a else " " * w for k, w in keys)
        lines.append(
            f"{r.problem:{wp}s} {r.variant:{wv}s} {r.sensor_errors or r.preview_source or '-':12s} {r.horizon:3d} {r.vertical_g:7.4f} {r.total_g:7.4f} "
            f"{f(r.unweighted_rms_m_s2, '8.4f') or '-':>8s} {100 * r.max_stroke_m:8.2f} {r.bump_stop_contacts:5d} {f(r.change_vs_passive_pct, '+6.1f'):>6s} "
            f"{f(r.change_vs_skyhook_pct, '+6.1f'):>6s} {f(r.gain_share_pct, '6.1f'):>6s} {f(r.median_solve_ms, '7.3f'):>7s} {f(r.p99_solve_ms, '7.3f'):>7s} "
            f"{f(r.iterations_mean, '6.1f'):>6s} {acc} {r.wall_s:7.2f}")
    lines += ["note: " + n for n in result.notes]
    lines += definition_text()
    return "\n".join(lines)
