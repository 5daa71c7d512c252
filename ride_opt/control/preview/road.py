"""What a preview controller knows of the road profile: a uniformly spaced buffer of estimates.

Filled by a look-ahead road sensor (readings ``L`` metres ahead of the front axle, see
:class:`RoadSensorSpec`) or by the filter's estimate of the road under the front axle
(the wheelbase preview).  The road at an axle ``d`` metres behind the front axle at
time ``t`` is the buffer at ``x_front(t) - d`` (the wheelbase delay ``d / V``, as
:func:`ride_opt.excitation.profiles.axle_inputs`), positions are known from odometry at constant speed.
Beyond the newest estimate the road is held at it (slope 0): the best guess of a random
walk, which the Wong roads (``S = C n^-2.1``, Table 3.2) nearly are.
"""

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import scipy.signal
from numpy.typing import NDArray

from ride_opt import limits
from ride_opt import validation as val
from ride_opt.errors import ParameterError

__all__ = ["RoadSensorSpec", "RoadKnowledge", "random_walk_intensity", "SENSOR_BOUNDS", "DEFAULT_SMOOTHING_M",
           "check_bounded", "check_sensor_value"]

#: RoadSensorSpec field -> (unit, (lo, hi) of :mod:`ride_opt.limits`, lower end open); the one description of the
#: sensor's bounds, shared by the ride flags, the sweep axes and the MPC problem files
SENSOR_BOUNDS = {
    "lookahead_m": ("m", limits.SENSOR_LOOKAHEAD_M, True),
    "noise_mm": ("mm", limits.SENSOR_NOISE_MM, False),
    "latency_ms": ("ms", limits.SENSOR_LATENCY_MS, False),
    "rate_hz": ("Hz", limits.SENSOR_RATE_HZ, False),
}


#: Savitzky-Golay smoothing window of the sensed road, m (whatever the noise; see :class:`RoadSensorSpec`)
DEFAULT_SMOOTHING_M = 0.25


class _Shown(str):
    """A number shown as typed-like text in the error (``1e+12`` rather than ``1000000000000.0``)."""

    def __repr__(self):
        return str(self)


def check_bounded(field: str, value: object, unit: str, bounds: tuple[float, float], lo_open: bool = False,
                  name: str | None = None) -> float:
    """Return ``value`` as a float if it is a finite number within ``bounds`` (the one bounds check of the sensor).

    Parameters
    ----------
    field : str
        The setting's name (used when ``name`` is not given).
    value : object
        The value given.
    unit : str
        Unit shown in the error.
    bounds : tuple of float
        ``(lo, hi)`` of :mod:`ride_opt.limits`, closed unless ``lo_open``.
    lo_open : bool
        The lower end is excluded.
    name : str, optional
        The name the user gave it (a flag, or a problem-file key), for the error.

    Returns
    -------
    float
        The checked value.

    Raises
    ------
    ParameterError
        Not a finite number, or outside the bounds.
    """
    lo, hi = bounds
    allowed = f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}] {unit} (ride_opt.limits)"
    name = field if name is None else name
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, value, allowed)
    if value > hi or value < lo or (lo_open and value == lo):
        raise ParameterError(name, _Shown(f"{value:g}"), allowed)
    return float(value)


def check_sensor_value(field: str, value: object, name: str | None = None) -> float:
    """Return the road-sensor setting ``value`` of ``field`` (a :data:`SENSOR_BOUNDS` key) as a float.

    Parameters
    ----------
    field : str
        ``"lookahead_m"``, ``"noise_mm"``, ``"latency_ms"`` or ``"rate_hz"``.
    value : float
        The value given.
    name : str, optional
        The name the user gave it (a problem-file key such as ``"sensor_rate_hz"``), for the error;
        default ``field``.

    Returns
    -------
    float
        The checked value.

    Raises
    ------
    ParameterError
        Not a finite number, or outside the bounds of :mod:`ride_opt.limits` (lower end open for the look-ahead).
    """
    unit, bounds, lo_open = SENSOR_BOUNDS[field]
    return check_bounded(field, value, unit, bounds, lo_open, name)


@dataclass(frozen=True)
class RoadSensorSpec:
    """A look-ahead road-profile sensor (e.g. a laser or radar on the bumper, motion-compensated).

    Attributes
    ----------
    lookahead_m : float
        Distance of the measured spot ahead of the front axle, m, in (0, 200].
    noise_mm : float
        White measurement noise, standard deviation per reading, mm, in [0, 50].  Residual
        errors of the sensor's own motion compensation are lumped into it.
    latency_ms : float
        Delay from the reading to its availability in the controller, ms, in [0, 1000].
    rate_hz : float
        Readings per second, in [10, 20000].

    The bounds are those of :mod:`ride_opt.limits` (:data:`SENSOR_BOUNDS`).
    smoothing_m : float or None
        Length of the Savitzky-Golay (quadratic) smoothing window along the road, m;
        None: :data:`DEFAULT_SMOOTHING_M` (wavelengths below ~0.5 m hardly reach the cab:
        0.5 m at 60 mph is 54 Hz).  The smoothing does not depend on ``noise_mm``: a
        noise-free sensor is processed as a noisy one, so a noise sweep changes only the noise.
    """

    lookahead_m: float = 10.0
    noise_mm: float = 1.0
    latency_ms: float = 10.0
    rate_hz: float = 1000.0
    smoothing_m: float | None = None

    def __post_init__(self):
        for name in SENSOR_BOUNDS:
            object.__setattr__(self, name, check_sensor_value(name, getattr(self, name)))
        if self.smoothing_m is not None:
            object.__setattr__(self, "smoothing_m", val.non_negative("smoothing_m", self.smoothing_m, "m"))

    @property
    def window_m(self) -> float:
        """The smoothing window used, m (``smoothing_m``, default :data:`DEFAULT_SMOOTHING_M`; independent of noise)."""
        return DEFAULT_SMOOTHING_M if self.smoothing_m is None else self.smoothing_m

    def to_dict(self) -> dict:
        """The settings and the smoothing window used (JSON-ready)."""
        d = asdict(self)
        d["window_m"] = self.window_m
        return d


def random_walk_intensity(road_psd: Any, speed_m_s: float) -> float:
    """Variance growth (m^2/s) of a road taken as a random walk in space at speed ``V``.

    A random walk with increment variance ``q dx`` has the one-sided PSD
    ``G(n) = q / (2 pi^2 n^2)``; matching Wong's ``C n^-N`` (N = 2.1 ~ 2, Table 3.2) at
    ``n = 1`` cycle/m gives ``q = 2 pi^2 C``, in time ``q V``.
    """
    return 2 * np.pi**2 * road_psd.coefficient * val.positive("speed_m_s", speed_m_s, "m/s")


class RoadKnowledge:
    """Uniformly spaced road estimates ``z(start + i dx)``, appended in order; smoothed queries.

    Parameters
    ----------
    start_m, spacing_m : float
        Position of the first estimate and the spacing, m.
    capacity : int
        Maximum number of estimates.
    window_m : float
        Savitzky-Golay window length (0: linear interpolation, slope by central differences).
    """

    def __init__(self, start_m: float, spacing_m: float, capacity: int, window_m: float = 0.0) -> None:
        self.start = float(start_m)
        self.dx = val.positive("spacing_m", spacing_m, "m")
        self.values = np.zeros(val.positive_int("capacity", capacity))
        self.count = 0
        w = int(round(val.non_negative("window_m", window_m, "m") / self.dx))
        w = w + 1 if w % 2 == 0 else w
        self.window = w if w >= 5 else 1
        if self.window > 1:
            w = self.window
            # row p: the quadratic least-squares fit over a window evaluated at its p-th sample (value, slope);
            # the centre row is the Savitzky-Golay filter, the others its fitted ends (scipy's mode="interp")
            self._C0 = np.array([scipy.signal.savgol_coeffs(w, 2, pos=p, use="dot") for p in range(w)])
            self._C1 = np.array([scipy.signal.savgol_coeffs(w, 2, deriv=1, delta=self.dx, pos=p, use="dot")
                                 for p in range(w)])
            self._c0, self._c1 = self._C0[w // 2], self._C1[w // 2]

    def noise_gains(self) -> tuple[float, float]:
        """``(sum c0^2, sum c1^2)``: variance gains of white reading noise into the value and the slope."""
        if self.window == 1:
            return 1.0, 1.0 / (2 * self.dx**2)      # interpolation <= 1; central difference 2 sigma^2 / (2 dx)^2
        return float(np.sum(self._c0**2)), float(np.sum(self._c1**2))

    @property
    def newest_m(self) -> float:
        return self.start + (self.count - 1) * self.dx if self.count else -np.inf

    def append(self, values: float | NDArray) -> None:
        """Append the next estimates (positions continue the grid)."""
        v = np.atleast_1d(np.asarray(values, dtype=float))
        n = v.size
        if self.count + n > self.values.size:
            raise ParameterError("RoadKnowledge.capacity", self.values.size, f">= {self.count + n} estimates")
        self.values[self.count:self.count + n] = v
        self.count += n
        self._smooth_tail()

    def set_last(self, value: float) -> None:
        """Replace the newest estimate (the filter's refined value)."""
        self.values[self.count - 1] = float(value)
        self._smooth_tail()

    def _smooth_tail(self):
        """Re-smooth the samples whose window reaches the newest ones (earlier ones are final)."""
        n, w = self.count, self.window
        if not hasattr(self, "zs"):
            self.zs = np.zeros(self.values.size)
            self.sl = np.zeros(self.values.size)
            self._final = 0
        if n == 0:
            return
        f = self._final
        if w == 1 or n < w:
            lo = max(f - 1, 0)
            seg = self.values[lo:n]
            self.zs[f:n] = seg[f - lo:]
            self.sl[f:n] = (np.gradient(seg, self.dx) if seg.size > 1 else np.zeros(1))[f - lo:]
            self._final = max(n - 1, 0) if w == 1 else 0
            return
        half = w // 2
        idx = np.arange(f, n)
        start = np.clip(idx - half, 0, n - w)
        win = self.values[start[:, None] + np.arange(w)[None, :]]
        pos = idx - start
        self.zs[f:n] = np.einsum("ij,ij->i", win, self._C0[pos])
        self.sl[f:n] = np.einsum("ij,ij->i", win, self._C1[pos])
        self._final = n - half                  # samples below have their full window: final

    def query(self, positions: float | NDArray) -> tuple[NDArray, NDArray]:
        """Road elevation (m) and slope (-) at ``positions`` (any shape); held beyond the ends."""
        pos = np.asarray(positions, dtype=float)
        n = self.count
        if n == 0:
            return np.zeros_like(pos), np.zeros_like(pos)
        if n == 1:
            return np.full_like(pos, self.zs[0]), np.zeros_like(pos)
        fi = np.clip((pos - self.start) / self.dx, 0.0, n - 1.0)
        i = np.minimum(fi.astype(int), n - 2)
        w = fi - i
        z = self.zs[i] * (1 - w) + self.zs[i + 1] * w
        s = self.sl[i] * (1 - w) + self.sl[i + 1] * w
        outside = (pos > self.newest_m) | (pos < self.start)
        return z, np.where(outside, 0.0, s)
