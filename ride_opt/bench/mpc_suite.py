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
    If the recording fails the synthetic source is used and the result says so
    (``preview_source_used``).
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
"""

import time
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import scipy.signal

from ride_opt import validation as val
from ride_opt.control.base import DamperLimits
from ride_opt.control.registry import build_controller, controller_entry, controller_names
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.models.seat import SeatParameters
from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.excitation.psd import road_names

__all__ = ["MPCProblem", "BenchRow", "BenchResult", "load_problem", "default_problem_paths",
           "base_acceleration", "synthetic_seat_mount_acceleration", "weighted_rms", "run_problem",
           "run_suite", "format_table", "ROADS", "PREVIEW_SOURCES"]

G = 9.81


#: preview sources
PREVIEW_SOURCES = ("truck", "synthetic")
#: synthetic source: road -> (Wong N, reference RMS m/s^2, reference speed mph)
ROADS = {
    "smooth_highway": (2.1, 0.5, 60.0),
    "gravel": (2.1, 2.0, 40.0),
}

_FIELDS = {
    "name": "problem name (default: file stem)",
    "description": "free text",
    "road": "a registered road (ride_opt.excitation.psd.road_names()); with preview_source = 'synthetic' one of "
            + ", ".join(ROADS),
    "speed_mph": "vehicle speed, mph (> 0)",
    "duration_s": "simulated time, s (> 0)",
    "quick_duration_s": "simulated time with --quick, s (> 0; default 5)",
    "seed": "integer >= 0",
    "horizon": "MPC prediction/preview steps N (integer >= 1)",
    "dt": "control step, s (0 < dt <= 0.1)",
    "weighting": "true: the qp_mpc variant uses the W_k-weighted cost (eq. 5.29)",
    "z_lim_m": "stroke bound of E.12, m (0 < z_lim <= 0.075)",
    "c_min": "minimum damping, N s/m (>= 0)",
    "c_max": "maximum damping, N s/m (> 0, >= c_min)",
    "c_passive": "passive damping, N s/m (default 730)",
    "preview_source": "'truck' or 'synthetic'",
    "variants": "list of registered controllers (ride_opt.control.registry)",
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

    def __post_init__(self):
        val.one_of("preview_source", self.preview_source, PREVIEW_SOURCES)
        val.one_of("road", self.road, tuple(ROADS) if self.preview_source == "synthetic" else road_names())
        object.__setattr__(self, "speed_mph", val.positive("speed_mph", self.speed_mph, "mph"))
        object.__setattr__(self, "duration_s", val.positive("duration_s", self.duration_s, "s"))
        object.__setattr__(self, "quick_duration_s", val.positive("quick_duration_s", self.quick_duration_s, "s"))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError("seed", self.seed, "an integer >= 0")
        object.__setattr__(self, "horizon", val.positive_int("horizon", self.horizon))
        dt = val.positive("dt", self.dt, "s")
        if dt > 0.1:
            raise ParameterError("dt", self.dt, "a step in (0, 0.1] s")
        object.__setattr__(self, "dt", dt)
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
        variants = self.variants
        if isinstance(variants, str) or not isinstance(variants, (list, tuple)) or not variants:
            raise ParameterError("variants", variants, "a non-empty list of " + ", ".join(controller_names()))
        for v in variants:
            val.one_of("variants", v, controller_names())
        if len(set(variants)) != len(variants):
            raise ParameterError("variants", list(variants), "a list without repetitions")
        object.__setattr__(self, "variants", tuple(variants))

    @property
    def limits(self):
        return DamperLimits(c_min=self.c_min, c_max=self.c_max, c_passive=self.c_passive)

    def to_dict(self):
        d = asdict(self)
        d["variants"] = list(self.variants)
        return d


def load_problem(path):
    """Read and validate an MPC benchmark problem file (TOML).

    Raises
    ------
    ProblemFileError
        Missing file, invalid TOML, unknown keys.
    ParameterError
        A field with a value outside its allowed range (names field, value, allowed).
    """
    path = Path(path)
    if not path.is_file():
        raise ProblemFileError(f"MPC problem file {str(path)!r} does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ProblemFileError(f"{path}: invalid TOML: {exc}") from None
    val.check_table(str(path), "", data, tuple(_FIELDS), required=("road", "speed_mph", "duration_s"))
    data.setdefault("name", path.stem)
    try:
        return MPCProblem(path=str(path), **data)
    except ParameterError as exc:
        raise ParameterError(f"{path.name}: {exc.field}", exc.value, exc.allowed) from None


def default_problem_paths():
    """The problem files shipped in ``problems/mpc/`` of the source tree."""
    from ride_opt.params import PROBLEMS_DIR

    root = PROBLEMS_DIR / "mpc"
    paths = sorted(root.glob("*.toml"))
    if not paths:
        raise ProblemFileError(f"no MPC problem files found in {root}; pass --problem FILE")
    return paths


# ---------------------------------------------------------------------------
# Excitation
# ---------------------------------------------------------------------------

def synthetic_seat_mount_acceleration(road, speed_mph, duration_s, seed, dt):
    """Synthetic seat-mount acceleration, m/s^2 (see module notes for the spectrum)."""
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


def base_acceleration(problem, duration_s=None):
    """Seat-mount acceleration for ``problem`` and the name of the source actually used."""
    duration = problem.duration_s if duration_s is None else duration_s
    if problem.preview_source == "truck":
        from ride_opt.analysis.simulate import record_seat_mount_acceleration

        try:
            w = np.asarray(record_seat_mount_acceleration(problem.road, problem.speed_mph, duration, problem.seed,
                                                          problem.dt), dtype=float).ravel()
            return w, "truck"
        except Exception as exc:  # noqa: BLE001 - recorded in preview_source_used and the suite's notes
            source = f"synthetic (truck recording failed: {type(exc).__name__}: {exc})"
    else:
        source = "synthetic"
    return synthetic_seat_mount_acceleration(problem.road, problem.speed_mph, duration, problem.seed,
                                             problem.dt), source


# ---------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------

def _wk_digital(fs):
    """The digital ISO 2631-1 ``W_k`` filter at ``fs`` (:func:`ride_opt.comfort.digital_weighting`)."""
    from ride_opt.comfort import digital_weighting

    b, a = digital_weighting("Wk", fs)
    return np.asarray(b, float), np.asarray(a, float), "ride_opt.comfort"


def weighted_rms(accel, dt):
    """RMS of the ``W_k``-weighted acceleration (m/s^2) and the weighting source name."""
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
    unweighted_rms_m_s2: float = 0.0
    vs_passive_pct: float | None = None
    vs_skyhook_pct: float | None = None
    weighted_cost: bool = False
    duration_s: float = 0.0
    preview_source_used: str = ""
    weighting_source: str = ""
    diagnostics: dict = field(default_factory=dict)

    def to_dict(self):
        return asdict(self)


@dataclass
class BenchResult:
    """All rows of a benchmark run plus notes."""

    rows: list
    notes: list = field(default_factory=list)

    def to_dict(self):
        return {"results": [r.to_dict() for r in self.rows], "notes": list(self.notes)}


def _build_controller(variant, problem):
    """Registry controller ``variant`` for the problem's seat; preview (MPC) controllers get its horizon and z_lim."""
    seat = SeatParameters(c_min=problem.c_min, c_max=problem.c_max, c_passive=problem.c_passive)
    kw = dict(horizon=problem.horizon, z_lim=problem.z_lim_m) if controller_entry(variant).predictive else {}
    if variant == "qp_mpc":
        kw["weighted"] = problem.weighting
    return build_controller(variant, seat, dt=problem.dt, **kw)


def _pct(ref, x):
    if ref is None or not ref:
        return None
    return 100.0 * (ref - x) / ref


def run_problem(problem, quick=False, variants=None):
    """Run every variant of ``problem`` in closed loop; return a list of :class:`BenchRow`.

    ``quick`` uses ``quick_duration_s`` instead of ``duration_s``.
    """
    duration = problem.quick_duration_s if quick else problem.duration_s
    w, source = base_acceleration(problem, duration)
    rows = []
    for variant in variants or problem.variants:
        t0 = time.perf_counter()
        ctl = _build_controller(variant, problem)
        res = simulate_seat(ctl, w, problem.dt, seat=SeatParameters(c_min=problem.c_min, c_max=problem.c_max,
                                                                    c_passive=problem.c_passive))
        wall = time.perf_counter() - t0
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
            weighted_cost=variant.startswith("weighted_") or (variant == "qp_mpc" and problem.weighting),
            duration_s=duration, preview_source_used=source, weighting_source=wsrc, diagnostics=d,
        ))
    ref = {r.variant: r.vertical_g for r in rows}
    for r in rows:
        r.vs_passive_pct = _pct(ref.get("passive"), r.vertical_g)
        r.vs_skyhook_pct = _pct(ref.get("skyhook"), r.vertical_g)
    return rows


def run_suite(paths=None, quick=False):
    """Load and run problem files (default: :func:`default_problem_paths`)."""
    problems = [load_problem(p) for p in (paths or default_problem_paths())]
    rows = []
    for prob in problems:
        rows += run_problem(prob, quick=quick)
    notes = ["total_g = vertical_g: the 1-d.o.f. seat setting has only the vertical axis"]
    if rows:
        notes.append(f"weighting: {rows[0].weighting_source}")
        notes.append(f"preview source: {sorted({r.preview_source_used for r in rows})}")
    return BenchResult(rows=rows, notes=notes)


def format_table(result):
    """Plain-text table of a :class:`BenchResult`."""
    def f(x, fmt):
        return "" if x is None else format(x, fmt)
    head = (f"{'problem':22s} {'variant':14s} {'N':>3s} {'vert g':>7s} {'total g':>7s} {'max z cm':>8s} "
            f"{'stops':>5s} {'%pass':>6s} {'%sky':>6s} {'med ms':>7s} {'p99 ms':>7s} {'iter':>6s} "
            f"{'fail':>4s} {'fallb':>5s} {'wall s':>7s}")
    lines = [head, "-" * len(head)]
    for r in result.rows:
        lines.append(
            f"{r.problem:22s} {r.variant:14s} {r.horizon:3d} {r.vertical_g:7.4f} {r.total_g:7.4f} "
            f"{100 * r.max_stroke_m:8.2f} {r.bump_stop_contacts:5d} {f(r.vs_passive_pct, '6.1f'):>6s} "
            f"{f(r.vs_skyhook_pct, '6.1f'):>6s} {f(r.median_solve_ms, '7.3f'):>7s} {f(r.p99_solve_ms, '7.3f'):>7s} "
            f"{f(r.iterations_mean, '6.1f'):>6s} {r.failures:4d} {r.fallbacks:5d} {r.wall_s:7.2f}")
    lines += ["note: " + n for n in result.notes]
    return "\n".join(lines)
