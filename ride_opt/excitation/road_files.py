"""Measured road profiles: CSV and ASAM OpenCRG files, and the one resolver of ``--road`` names.

:func:`resolve_road` is the one place a road given by the user -- ``--road`` of every command,
``road`` of design problems, sweep axes, mpc-bench problems and duty-cycle cases -- becomes a road:
a name of the PSD registry (:func:`ride_opt.excitation.psd.road_names`, thesis Table 3.2 and the
ISO 8608 classes), a name of a file in ``problems/roads`` (``sample_gravel``), or a path to a
``.csv`` or ``.crg`` profile, read by :func:`read_road_file` into a :class:`MeasuredRoad`.

File formats
------------
CSV
    Two columns, distance and elevation, and a header row that names them with their units:
    ``distance_m,elevation_mm`` (distance ``m`` or ``km``; elevation ``m``, ``cm``, ``mm`` or ``um``;
    ``distance [m]`` and ``elevation (mm)`` are read too).  Lines starting with ``#`` are comments.
    Distances must increase; a spacing above 1.5 times the median spacing is a gap
    (:mod:`ride_opt.excitation.road_csv`).
ASAM OpenCRG (``.crg``)
    The text formats LRFI/LDFI (10/20-character fields, 8/4 per 80-character record) and the binary
    formats KRBI/KDBI (big-endian float32/float64); a ``$CT`` comment block, the ``$ROAD_CRG`` block
    (``REFERENCE_LINE_INCREMENT`` required; ``REFERENCE_LINE_START_U``/``END_U``, ``START_Z``,
    ``LONG_SECTION_V_RIGHT``/``LEFT``/``INCREMENT`` read), the ``$KD_Definition`` block (``#:`` format,
    ``D:`` channels: ``long section N`` or ``long section at v = X``, ``reference line slope``) and the
    data after the ``$$$$`` separator.  The profile is the long section on the reference line
    (``v = 0``; interpolated between the two nearest sections otherwise) plus the reference-line
    elevation (``REFERENCE_LINE_START_Z`` and the integrated ``reference line slope`` channel).

Use in the models
-----------------
The vertical model is linear about a level road and starts at rest, so the profile's mean and
linear trend (grade) are removed (a least-squares line) before it drives the truck: a constant
grade gives no vertical acceleration, and an offset would be a step input at t = 0.  The time
domain evaluates the detrended profile by a cubic spline at the axle positions ``x0 + V t``
(the rear axle starts on the first sample); its slope is the spline's derivative.  The frequency
domain uses the profile's Welch PSD (:mod:`ride_opt.excitation.iso8608`), interpolated on log axes
over the band the record resolves and continued outside it by the ISO 8608 class fit
(``G_d(n0) (n/n0)^-2``).

Validity rules (:func:`check_road_for_run`): the spacing must resolve the highest frequency the ride
metrics weight, ``dx <= V / (2 F_MAX_HZ)`` (the Nyquist limit of :data:`F_MAX_HZ` = 80 Hz, the top
ISO 2631 one-third-octave band and the upper edge of the generated roads); in the time domain the
profile must cover the run, ``length >= V T + wheelbase``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ride_opt.errors import ParameterError, RoadFileError
from ride_opt.excitation.crg import read_road_crg, write_road_crg
from ride_opt.excitation.iso8608 import (
    ISOClassEstimate,
    WelchPSD,
    estimate_iso_class,
    octave_smoothed,
    welch_psd,
)
from ride_opt.excitation.psd import RoadPSD, road_names
from ride_opt.excitation.road_csv import read_road_csv, write_road_csv

#: File suffixes of measured road profiles.
ROAD_FILE_SUFFIXES = (".csv", ".crg")
#: Highest frequency the ride metrics weight, Hz (ISO 2631 one-third-octave bands to 80 Hz).
F_MAX_HZ = 80.0
#: Fewest samples of a profile.
MIN_SAMPLES = 64


def roads_dir() -> Path:
    """The folder of the shipped road files, ``problems/roads``.

    Returns
    -------
    pathlib.Path
    """
    from ride_opt.params import PROBLEMS_DIR

    return PROBLEMS_DIR / "roads"


def shipped_road_files() -> dict[str, Path]:
    """Road files shipped in ``problems/roads``: name (file stem) -> path.

    Returns
    -------
    dict
    """
    d = roads_dir()
    if not d.is_dir():
        return {}
    return {p.stem: p for p in sorted(d.iterdir()) if p.suffix.lower() in ROAD_FILE_SUFFIXES and p.is_file()}


# ---------------------------------------------------------------------------------------------- the road


@dataclass(frozen=True, eq=False)
class MeasuredRoadPSD(RoadPSD):
    """The PSD of a measured road: the Welch estimate, continued by its ISO 8608 fit.

    ``parameters`` holds the ISO fit (``Gd_n0_m3``, ``n0_cycles_per_m``, ``w = 2``), so
    :attr:`coefficient` and :attr:`exponent` are those of the fitted power law;
    :meth:`spatial_psd` is the measured spectrum inside ``band_cycles_per_m`` (interpolated on
    log axes) and the fit outside it.

    Attributes
    ----------
    n_table, s_table : ndarray
        The Welch PSD (m³) averaged in 1/6-octave bands and the bands' mean frequencies (cycles/m).
    band_cycles_per_m : tuple of float
        Band the record resolves: the second Welch bin to 80 % of the Nyquist frequency.
    max_spacing_m : float
        Largest sample spacing of the file, m (the spacing rule of :func:`check_road_for_run`).
    """

    n_table: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    s_table: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    band_cycles_per_m: tuple = (0.0, 0.0)
    max_spacing_m: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.model != "measured":
            raise ParameterError("road_psd.model", self.model, "'measured' for a MeasuredRoadPSD")

    def spatial_psd(self, n_cycles_per_m: npt.ArrayLike) -> np.ndarray:
        """One-sided spatial PSD ``S(n)``, m³ (vectorised, n > 0).

        Parameters
        ----------
        n_cycles_per_m : array_like
            Spatial frequencies, cycles/m.

        Returns
        -------
        ndarray
        """
        n = np.asarray(n_cycles_per_m, dtype=float)
        if np.any(~np.isfinite(n)) or np.any(n <= 0):
            raise ParameterError("n_cycles_per_m", n_cycles_per_m, "positive spatial frequencies in cycles/m")
        fit = self.coefficient * n ** (-self.exponent)
        lo, hi = self.band_cycles_per_m
        inside = (n >= lo) & (n <= hi)
        out = fit.copy()
        if np.any(inside):
            floor = float(np.max(self.s_table)) * 1e-20
            log_s = np.interp(np.log(n[inside]), np.log(self.n_table), np.log(np.maximum(self.s_table, floor)))
            out[inside] = np.exp(log_s)
        return out

    def temporal_psd_rad_s(self, omega_rad_s: npt.ArrayLike, speed_m_s: float) -> np.ndarray:
        """Temporal PSD in m²/(rad/s): ``temporal_psd(ω/2π, V) / 2π``.

        Parameters
        ----------
        omega_rad_s : array_like
            Angular frequencies, rad/s.
        speed_m_s : float
            Speed, m/s.

        Returns
        -------
        ndarray
        """
        w = np.asarray(omega_rad_s, dtype=float)
        return self.temporal_psd(w / (2 * math.pi), speed_m_s) / (2 * math.pi)

    def to_dict(self) -> dict:
        """Plain-dict form (JSON): the fit and the band of the measured spectrum.

        Returns
        -------
        dict
        """
        return {"name": self.name, "model": "measured", "parameters": dict(self.parameters),
                "band_cycles_per_m": list(self.band_cycles_per_m), "n_table_points": int(self.n_table.size),
                "outside_band": "ISO 8608 class fit Gd(n0) (n/n0)^-2"}


@dataclass(frozen=True, eq=False)
class MeasuredRoad:
    """A measured road profile read from a file (:func:`read_road_file`).

    Attributes
    ----------
    name : str
        The name or path the user gave.
    path : str
        The file.
    file_format : str
        ``"csv"`` or ``"crg:LRFI"`` (etc.).
    distance_m, elevation_m : ndarray
        The profile as read (SI units, trend not removed).
    columns : dict
        CSV: column -> unit as the header names them; CRG: the channel used.
    trend : tuple of float
        Least-squares line ``(offset m, slope m/m)`` removed for the models (``z - offset - slope x``).
    iso : ISOClassEstimate
        ISO 8608 class from the PSD.
    psd : MeasuredRoadPSD
        The PSD used in the frequency domain.
    """

    name: str
    path: str
    file_format: str
    distance_m: np.ndarray = field(repr=False)
    elevation_m: np.ndarray = field(repr=False)
    columns: dict
    trend: tuple
    iso: ISOClassEstimate
    psd: MeasuredRoadPSD = field(repr=False)

    @property
    def length_m(self) -> float:
        """Profile length, m."""
        return float(self.distance_m[-1] - self.distance_m[0])

    @property
    def spacing_m(self) -> float:
        """Median sample spacing, m."""
        return float(np.median(np.diff(self.distance_m)))

    @property
    def max_spacing_m(self) -> float:
        """Largest sample spacing, m."""
        return float(np.max(np.diff(self.distance_m)))

    @property
    def start_m(self) -> float:
        """Distance of the first sample, m."""
        return float(self.distance_m[0])

    def _spline(self):
        sp = self.__dict__.get("_spl")
        if sp is None:
            import scipy.interpolate

            off, slope = self.trend
            z = self.elevation_m - off - slope * self.distance_m
            spline = scipy.interpolate.CubicSpline(self.distance_m, z, bc_type="not-a-knot", extrapolate=False)
            sp = (spline, spline.derivative())
            object.__setattr__(self, "_spl", sp)
        return sp

    def _clip(self, x_m: npt.ArrayLike) -> np.ndarray:
        return np.clip(np.asarray(x_m, dtype=float), self.distance_m[0], self.distance_m[-1])

    def elevation(self, x_m: npt.ArrayLike) -> np.ndarray:
        """Detrended elevation at any distance, m (cubic spline; held at the end values beyond the ends).

        The axles of a checked run (:func:`check_road_for_run`) stay on the profile; only a preview
        sensor looking past the end sees the held value.

        Parameters
        ----------
        x_m : array_like
            Distances, m.

        Returns
        -------
        ndarray
        """
        return self._spline()[0](self._clip(x_m))

    def slope_at(self, x_m: npt.ArrayLike) -> np.ndarray:
        """Slope ``dz/dx`` of the detrended profile (the spline's derivative; 0 beyond the ends).

        Parameters
        ----------
        x_m : array_like
            Distances, m.

        Returns
        -------
        ndarray
        """
        x = np.asarray(x_m, dtype=float)
        s = self._spline()[1](self._clip(x))
        return np.where((x < self.distance_m[0]) | (x > self.distance_m[-1]), 0.0, s)

    def to_dict(self) -> dict:
        """Summary for JSON (no sample arrays).

        Returns
        -------
        dict
        """
        return {"name": self.name, "file": self.path, "format": self.file_format, "columns": dict(self.columns),
                "samples": int(self.distance_m.size), "length_m": self.length_m, "spacing_m": self.spacing_m,
                "max_spacing_m": self.max_spacing_m, "trend_removed": {"offset_m": self.trend[0],
                                                                        "grade": self.trend[1]},
                "rms_detrended_m": float(np.std(self.elevation_m - self.trend[0] - self.trend[1] * self.distance_m)),
                "iso8608": self.iso.to_dict()}

    def describe(self) -> str:
        """One line for the command line: file, length, spacing and ISO 8608 class.

        Returns
        -------
        str
        """
        i = self.iso
        return (f"{self.path}: {self.length_m:.0f} m at {self.spacing_m:.3g} m spacing, ISO 8608 class {i.iso_class} "
                f"(Gd(0.1 cycles/m) = {i.gd_n0_m3:.3g} m^3 +- {100 * i.rel_std_error:.0f} %, w = 2 fit over "
                f"{i.band_cycles_per_m[0]:.3g}-{i.band_cycles_per_m[1]:.3g} cycles/m)")


# ---------------------------------------------------------------------------------------------- the road object

_CACHE: dict = {}


def read_road_file(path: str | os.PathLike, name: str | None = None) -> MeasuredRoad:
    """Read a ``.csv`` or ``.crg`` road profile, estimate its PSD and ISO 8608 class.

    Results are cached per file (path, size and modification time).

    Parameters
    ----------
    path : str or path-like
        The file.
    name : str, optional
        The name the user gave (default: the path).

    Returns
    -------
    MeasuredRoad
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in ROAD_FILE_SUFFIXES:
        raise RoadFileError(f"{path}: a road file must be .csv or .crg")
    try:
        st = p.stat()
    except OSError:
        raise RoadFileError(f"{path}: road file does not exist") from None
    key = (str(p.resolve()), st.st_size, st.st_mtime_ns)
    hit = _CACHE.get(key)
    if hit is not None and (name is None or hit.name == name):
        return hit
    if suffix == ".csv":
        x, z, cols = read_road_csv(p)
        file_format = "csv"
    else:
        x, z, cols = read_road_crg(p)
        file_format = f"crg:{cols['format']}"
    if x.size < MIN_SAMPLES:
        raise RoadFileError(f"{path}: {x.size} samples: at least {MIN_SAMPLES} are needed for a PSD")
    dx = float(np.median(np.diff(x)))
    if np.max(np.diff(x)) - np.min(np.diff(x)) <= 1e-6 * dx:
        zu = z
    else:   # the PSD needs a uniform grid: resample the (gap-free) profile at its median spacing
        import scipy.interpolate

        xu = np.arange(x[0], x[-1], dx)
        zu = scipy.interpolate.CubicSpline(x, z)(xu)
    slope, offset = np.polyfit(x - x[0], z, 1)
    offset = float(offset - slope * x[0])
    welch: WelchPSD = welch_psd(zu, dx)
    try:
        iso = estimate_iso_class(welch, dx)
    except ParameterError as exc:
        raise RoadFileError(f"{path}: {exc.allowed} (the file has {exc.value})") from None
    lo = 2.0 / welch.segment_m
    hi = 0.4 / dx
    n_tab, s_tab = octave_smoothed(welch, lo, hi)
    label = name or str(path)
    psd = MeasuredRoadPSD(name=label, model="measured",
                          parameters={"Gd_n0_m3": iso.gd_n0_m3, "n0_cycles_per_m": 0.1, "w": 2.0},
                          n_table=n_tab, s_table=s_tab,
                          band_cycles_per_m=(float(lo), float(hi)), max_spacing_m=float(np.max(np.diff(x))))
    road = MeasuredRoad(name=label, path=str(path), file_format=file_format, distance_m=x, elevation_m=z,
                        columns=cols, trend=(offset, float(slope)), iso=iso, psd=psd)
    _CACHE[key] = road
    return road


def is_road_file(value: object) -> bool:
    """Whether ``value`` names a road file (a ``.csv``/``.crg`` path or a name in ``problems/roads``),
    not a registered road PSD.

    Parameters
    ----------
    value : object

    Returns
    -------
    bool
    """
    if isinstance(value, MeasuredRoad):
        return True
    if not isinstance(value, (str, os.PathLike)):
        return False
    s = os.fspath(value)
    if s in road_names():
        return False
    return Path(s).suffix.lower() in ROAD_FILE_SUFFIXES or s in shipped_road_files()


def _road_path(value: str, base_dir: str | os.PathLike | None) -> Path | None:
    p = Path(value)
    if p.suffix.lower() in ROAD_FILE_SUFFIXES:
        if p.exists() or p.is_absolute() or base_dir is None:
            return p
        q = Path(base_dir) / p
        return q if q.exists() else p
    shipped = shipped_road_files()
    return shipped.get(value)


def resolve_road(road: str | os.PathLike | RoadPSD | MeasuredRoad, field: str = "road",
                 base_dir: str | os.PathLike | None = None) -> RoadPSD | MeasuredRoad:
    """Resolve a road given by the user: the one resolver behind ``--road`` and every ``road`` key.

    Parameters
    ----------
    road : str, path-like, RoadPSD or MeasuredRoad
        A name of the PSD registry (``"gravel"``, ``"iso_C"``: :func:`ride_opt.excitation.psd.road_names`),
        a name of a road file in ``problems/roads`` (``"sample_gravel"``), or a path to a ``.csv`` /
        ``.crg`` profile.  Objects are returned as they are.
    field : str
        The flag or key that gave it (``"--road"``, ``"cases[2].road"``), named in every error.
    base_dir : str or path-like, optional
        Folder of the file that names the road (a problem file): a relative path that does not
        exist from the working directory is looked up there.

    Returns
    -------
    RoadPSD or MeasuredRoad
        The registered PSD, or the measured road (read, checked and classified once per file).

    Raises
    ------
    ParameterError
        An unknown name.
    RoadFileError
        A road file that cannot be used (the message names the field, the file and the line or key).
    """
    if isinstance(road, (RoadPSD, MeasuredRoad)):
        return road
    if not isinstance(road, (str, os.PathLike)):
        raise ParameterError(field, road, "a road name or a road file path")
    s = os.fspath(road)
    if s in road_names():
        from ride_opt.excitation.psd import road_psd

        return road_psd(s)
    path = _road_path(s, base_dir)
    if path is None:
        raise ParameterError(field, s, "a registered road (" + ", ".join(road_names()) + "), a road file in "
                             "problems/roads (" + (", ".join(shipped_road_files()) or "none") + ") or a path to a "
                             ".csv or .crg road profile")
    if not path.exists():
        raise RoadFileError(f"{field} {s}: road file does not exist", field)
    try:
        return read_road_file(path, name=s)
    except RoadFileError as exc:
        raise RoadFileError(f"{field} {exc}", field) from None


def road_reference(road: str | os.PathLike, field: str = "road", base_dir: str | os.PathLike | None = None) -> str:
    """Check a road written in a problem file and return the string that names it from any process.

    Parameters
    ----------
    road : str or path-like
        As for :func:`resolve_road`.
    field : str
        The key that gave it, named in the errors.
    base_dir : str or path-like, optional
        Folder of the problem file (relative road paths are looked up there too).

    Returns
    -------
    str
        A registry or ``problems/roads`` name as given; for a file path, the path that was found
        (joined to ``base_dir`` when the file is there and not in the working directory).
    """
    r = resolve_road(road, field=field, base_dir=base_dir)
    s = os.fspath(road)
    if isinstance(r, MeasuredRoad) and s not in shipped_road_files():
        return r.path
    return s


def road_label(road: str | os.PathLike | RoadPSD | MeasuredRoad) -> str:
    """Short label of a road for titles and file names: the registry name or the file stem.

    Parameters
    ----------
    road : str, path-like, RoadPSD or MeasuredRoad

    Returns
    -------
    str
    """
    if isinstance(road, MeasuredRoad):
        return Path(road.path).stem
    if isinstance(road, RoadPSD):
        return Path(road.name).stem if road.model == "measured" else road.name
    s = os.fspath(road)
    return Path(s).stem if is_road_file(s) else s


def check_road_for_run(road: str | os.PathLike | RoadPSD | MeasuredRoad, speed_m_s: float,
                       duration_s: float | None = None, wheelbase_m: float = 0.0,
                       field: str = "road") -> RoadPSD | MeasuredRoad:
    """Resolve ``road`` and check a measured road against a run, before any work.

    Rules: the largest spacing ``dx <= V / (2 F_MAX_HZ)`` (the Nyquist limit of the 80 Hz the ride
    metrics weight, :data:`F_MAX_HZ`); with ``duration_s`` (time domain) the profile must cover the
    run, ``length >= V T + wheelbase`` (the rear axle starts on the first sample, the front axle
    ends on or before the last).  Registered PSD roads pass unchanged.

    Parameters
    ----------
    road : str, path-like, RoadPSD or MeasuredRoad
        As for :func:`resolve_road`.
    speed_m_s : float
        Speed, m/s.
    duration_s : float, optional
        Simulated time, s (time domain only).
    wheelbase_m : float
        Front-to-rear axle distance, m.
    field : str
        Flag or key named in the errors.

    Returns
    -------
    RoadPSD or MeasuredRoad
    """
    r = resolve_road(road, field=field)
    spacing = r.max_spacing_m if isinstance(r, MeasuredRoad) else (
        r.max_spacing_m if isinstance(r, MeasuredRoadPSD) else None)
    if spacing is None:
        return r
    v = float(speed_m_s)
    limit = v / (2.0 * F_MAX_HZ)
    where = r.name
    if spacing > limit * (1 + 1e-9):
        raise RoadFileError(f"{field} {where}: spacing {spacing:.4g} m is too coarse for {v:.4g} m/s "
                            f"({v / 0.44704:.4g} mph): at most V/(2 x {F_MAX_HZ:g} Hz) = {limit:.4g} m, the Nyquist "
                            f"limit of the {F_MAX_HZ:g} Hz the ride metrics weight (a faster speed or a finer file)", field)
    if duration_s is not None and isinstance(r, MeasuredRoad):
        need = v * float(duration_s) + float(wheelbase_m)
        if r.length_m < need * (1 - 1e-12):
            raise RoadFileError(f"{field} {where}: the profile is {r.length_m:.4g} m long, shorter than the run: "
                                f"{float(duration_s):g} s at {v:.4g} m/s plus the {float(wheelbase_m):.4g} m wheelbase "
                                f"= {need:.4g} m (at most {max(r.length_m - wheelbase_m, 0) / v:.4g} s at this speed)", field)
    return r


__all__ = [
    "F_MAX_HZ",
    "ROAD_FILE_SUFFIXES",
    "MeasuredRoad",
    "MeasuredRoadPSD",
    "check_road_for_run",
    "is_road_file",
    "read_road_crg",
    "read_road_csv",
    "read_road_file",
    "resolve_road",
    "road_label",
    "road_reference",
    "shipped_road_files",
    "write_road_crg",
    "write_road_csv",
]
