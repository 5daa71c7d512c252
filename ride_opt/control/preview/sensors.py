"""A look-ahead road sensor mounted on the truck, with the errors a real one has.

The ideal ``road_sensor`` of :mod:`~ride_opt.control.preview.sources` knows where each
reading lies on the road.  This module puts the sensor on the tractor frame and runs the
pipeline a real one needs:

Mount and line of sight
    The sensor sits on the tractor frame (the front bumper) ``mount_ahead_m`` ahead of the
    front axle and ``mount_height_m`` above the road, its beam pointed down at the road
    ``L`` (:attr:`RoadSensorSpec.lookahead_m`) ahead of the front axle: depression angle
    ``alpha = atan(h / D)``, ``D = L - mount_ahead_m``.  It moves with the simulated frame:
    heave of that frame point ``z_m = z_t - x_m theta_t + X(xi) q_t`` (thesis eq. B.9,
    :func:`ride_opt.models.truck.tractor_point`, including the beaming mode) and the frame
    pitch ``theta_t`` (nose down positive, Table A.7) tilts the beam to ``alpha + theta_t``
    (the beaming mode's slope is neglected).  The range ``r`` to the road is solved where the
    tilted beam meets the true profile (Newton on ``H - r sin(beta) = z(x_s + r cos(beta))``).
Raw reading
    ``z_raw = h - r sin(alpha)`` at ``x_s + r cos(alpha)``: the pipeline's nominal geometry.
    Its error is ``~ -z_m + D theta_t`` in height and ``~ -(D^2 + h^2) theta_t / h`` in
    position: the body motion enters the reading directly (``compensation = "none"``).
Compensation (``"imu"``)
    An IMU in the sensor housing (a gyro about the pitch axis, a vertical accelerometer) at
    the control rate.  Pitch: the gyro high-passed and leak-integrated (two first-order
    stages of time constant ``imu_filter_tau_s``: ``theta_hat = theta (tau s)^2 / (1 + tau s)^2``);
    heave: the accelerometer high-passed and leak-integrated twice (third order).  Any
    constant bias is removed by the first high-pass; what is left -- integrated noise, the
    start-up transient of the bias, and the phase lead of the high-pass at the body's 1-3 Hz
    modes -- is the residual.  ``"exact"`` uses the simulated motion (no residual, the ideal case).
    Compensated reading: ``z = h + z_hat - r sin(alpha + theta_hat)`` at
    ``x_odo + r cos(alpha + theta_hat)``.
Odometry
    Positions are the truck's own: the wheel-speed odometer reads ``V (1 + odometry_error_pct / 100)``,
    so a reading's position error grows with the distance travelled since it; the axles'
    positions in the road buffer use the same odometer, and what is wrong is the distance
    between a reading and the axle passing it (``L + d`` times the scale error).
Dropouts, latency, noise
    Readings are missed at random (``dropout_pct``) and in bursts (Poisson starts at
    ``burst_rate_hz``, exponential lengths of mean ``burst_ms``: spray, specular or dark
    patches); the pipeline interpolates linearly across a gap onto the road grid (and holds
    the newest value beyond it).  Readings arrive ``latency_ms`` late; the range carries white
    noise ``noise_mm / sin(alpha)`` (``noise_mm`` in height).  Readings where the beam meets no
    road within a few Newton steps (occluded) are dropped and counted (``unsolved``).

Defaults and their sources (also in the README, "A road sensor on the truck"):

================================  ==========  ==========================================================
error                             default     source
================================  ==========  ==========================================================
height noise ``noise_mm``         1 mm        laser height sensors of inertial road profilers resolve
                                              0.1-1 mm; a look-ahead lidar's ~2 cm range noise at a 4-5 deg
                                              depression is ~1-2 mm in height (upper end taken)
latency ``latency_ms``            10 ms       one frame of a 100 Hz sensor pipeline
gyro noise density                0.014       Bosch BMI088 datasheet (automotive-grade MEMS IMU class of
                                  deg/s/rtHz  the SMI/BMI families), gyroscope noise density
gyro bias                         1 deg/s     BMI088 zero-rate offset (uncalibrated)
accelerometer noise density       175 ug/rtHz BMI088 accelerometer noise density
accelerometer bias                20 mg       BMI088 zero-g offset
compensation high-pass tau        3 s         chosen: body modes 1-3 Hz pass with < 2 deg phase per stage
                                              (10 s keeps more of the gain on gravel: README)
odometry scale error              1 %         wheel-speed odometry: rolling radius varies 0.5-2 % with
                                              tread wear, load and pressure
random dropouts                   1 %         assumed (no datasheet gives it)
bursts                            0.2/s x     assumed, after the signal losses of automotive lidar in
                                  50 ms       rain and spray (Rasshofer, Spies & Spies 2011, Adv. Radio
                                              Sci. 9, 49-60)
mount                             1.2 m ahead front bumper of a conventional tractor, 0.8 m high (assumed)
                                  0.8 m high
================================  ==========  ==========================================================

Every random error takes the run's seed (separate streams per error).  The ranges of
every parameter are :data:`ride_opt.limits.SENSOR_ERRORS` (:func:`check_error_value`).
"""

import math
from dataclasses import asdict, dataclass, replace
from typing import Any, Protocol

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt import limits
from ride_opt import validation as val
from ride_opt.control.preview.road import RoadKnowledge, check_bounded, check_sensor_value
from ride_opt.errors import ParameterError

__all__ = ["SensorErrors", "SensorErrorCase", "COMPENSATIONS", "ERROR_GROUPS", "SENSOR_ERROR_CASES",
           "check_error_value", "check_error_settings", "sensor_error_case", "MountedSensor", "ReadingResampler", "mount_row"]

G = 9.80665
DEG = math.pi / 180.0
COMPENSATIONS = ("imu", "none", "exact")
#: sensor reading noise and latency defaults (those of RoadSensorSpec)
DEFAULT_NOISE_MM = 1.0
DEFAULT_LATENCY_MS = 10.0


def check_error_value(field: str, value: object, name: str | None = None) -> float:
    """Return the sensor-error setting ``value`` of ``field`` (a :data:`ride_opt.limits.SENSOR_ERRORS` key).

    Parameters
    ----------
    field : str
        A :class:`SensorErrors` numeric field.
    value : object
        The value given.
    name : str, optional
        The name the user gave it (flag or ``file: key``), for the error.

    Returns
    -------
    float
        The checked value.

    Raises
    ------
    ParameterError
        Unknown field, not a finite number, or outside the range of :data:`ride_opt.limits.SENSOR_ERRORS`.
    """
    if field not in limits.SENSOR_ERRORS:
        raise ParameterError(name or field, field, "one of " + ", ".join(limits.SENSOR_ERRORS))
    unit, bounds = limits.SENSOR_ERRORS[field]
    return check_bounded(field, value, unit, bounds, False, name)


@dataclass(frozen=True)
class SensorErrors:
    """The errors of a look-ahead road sensor on the tractor frame (module notes; ranges
    :data:`ride_opt.limits.SENSOR_ERRORS`).

    Attributes
    ----------
    mount_ahead_m, mount_height_m : float
        Sensor position: ahead of the front axle and above the road, m.
    compensation : {"imu", "none", "exact"}
        Body-motion compensation from the IMU, none (raw readings), or the simulated motion.
    gyro_noise_dps_rthz, gyro_bias_dps : float
        Pitch gyro white-noise density (deg/s/sqrt(Hz)) and constant bias (deg/s).
    accel_noise_ug_rthz, accel_bias_mg : float
        Vertical accelerometer noise density (micro-g/sqrt(Hz)) and constant bias (mg).
    imu_filter_tau_s : float
        Time constant of the compensation's high-pass / leaky-integrator stages, s.
    odometry_error_pct : float
        Scale error of the wheel-speed odometer, % of speed (signed: + reads fast).
    dropout_pct : float
        Share of readings missed at random, %.
    burst_rate_hz, burst_ms : float
        Dropout bursts per second and their mean length, ms.
    """

    mount_ahead_m: float = 1.2
    mount_height_m: float = 0.8
    compensation: str = "imu"
    gyro_noise_dps_rthz: float = 0.014
    gyro_bias_dps: float = 1.0
    accel_noise_ug_rthz: float = 175.0
    accel_bias_mg: float = 20.0
    imu_filter_tau_s: float = 3.0
    odometry_error_pct: float = 1.0
    dropout_pct: float = 1.0
    burst_rate_hz: float = 0.2
    burst_ms: float = 50.0

    def __post_init__(self) -> None:
        for name in limits.SENSOR_ERRORS:
            object.__setattr__(self, name, check_error_value(name, getattr(self, name)))
        val.one_of("compensation", self.compensation, COMPENSATIONS)

    def to_dict(self) -> dict:
        """The settings (JSON-ready)."""
        return asdict(self)


#: no error at all: exact compensation and odometry, no dropouts (noise and latency 0 in the case)
IDEAL_ERRORS = SensorErrors(compensation="exact", gyro_noise_dps_rthz=0.0, gyro_bias_dps=0.0,
                            accel_noise_ug_rthz=0.0, accel_bias_mg=0.0, odometry_error_pct=0.0, dropout_pct=0.0,
                            burst_rate_hz=0.0, burst_ms=0.0)
#: one error at a time: group -> the fields it scales (``noise`` and ``latency`` scale the RoadSensorSpec values)
ERROR_GROUPS = {
    "noise": ("noise_mm",),
    "latency": ("latency_ms",),
    "imu": ("gyro_noise_dps_rthz", "gyro_bias_dps", "accel_noise_ug_rthz", "accel_bias_mg"),
    "odometry": ("odometry_error_pct",),
    "dropouts": ("dropout_pct", "burst_rate_hz"),
}
SENSOR_ERROR_CASES = ("ideal", "realistic", "uncompensated") + tuple(
    f"{g}_{k}x" for g in ERROR_GROUPS for k in (1, 3))


@dataclass(frozen=True)
class SensorErrorCase:
    """A named set of sensor errors (a ``sensor_errors`` row of the benchmark).

    Attributes
    ----------
    name : str
        One of :data:`SENSOR_ERROR_CASES`.
    noise_mm, latency_ms : float
        Reading noise (height) and latency of the :class:`~ride_opt.control.preview.road.RoadSensorSpec`.
    errors : SensorErrors
    """

    name: str
    noise_mm: float
    latency_ms: float
    errors: SensorErrors

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return {"name": self.name, "noise_mm": self.noise_mm, "latency_ms": self.latency_ms,
                "errors": self.errors.to_dict()}


def sensor_error_case(name: str, defaults: SensorErrors | None = None, noise_mm: float = DEFAULT_NOISE_MM,
                      latency_ms: float = DEFAULT_LATENCY_MS) -> SensorErrorCase:
    """The sensor errors of case ``name``.

    ``ideal``: no error (exact compensation, odometry and readings, no latency);
    ``realistic``: ``defaults`` (the stated defaults of :class:`SensorErrors`) with the IMU
    compensation, ``noise_mm`` and ``latency_ms``; ``uncompensated``: the same without
    compensation (raw readings of the moving sensor); ``<group>_<k>x``: the ideal sensor with
    only that group (:data:`ERROR_GROUPS`) at ``k`` times its default (``imu_kx`` compensates
    with that IMU).

    Parameters
    ----------
    name : str
        A :data:`SENSOR_ERROR_CASES` name.
    defaults : SensorErrors, optional
        The realistic errors (default :class:`SensorErrors()`); its mount and filter are kept in every case.
    noise_mm, latency_ms : float
        Realistic reading noise and latency.

    Returns
    -------
    SensorErrorCase
    """
    val.one_of("sensor_errors", name, SENSOR_ERROR_CASES)
    d = SensorErrors() if defaults is None else defaults
    noise_mm = check_sensor_value("noise_mm", noise_mm)
    latency_ms = check_sensor_value("latency_ms", latency_ms)
    keep = {"mount_ahead_m": d.mount_ahead_m, "mount_height_m": d.mount_height_m,
            "imu_filter_tau_s": d.imu_filter_tau_s, "burst_ms": d.burst_ms}
    if name == "realistic":
        return SensorErrorCase(name, noise_mm, latency_ms, replace(d, compensation="imu"))
    if name == "uncompensated":
        return SensorErrorCase(name, noise_mm, latency_ms, replace(d, compensation="none"))
    ideal = replace(IDEAL_ERRORS, mount_ahead_m=keep["mount_ahead_m"], mount_height_m=keep["mount_height_m"],
                    imu_filter_tau_s=keep["imu_filter_tau_s"])
    if name == "ideal":
        return SensorErrorCase(name, 0.0, 0.0, ideal)
    group, times = name.rsplit("_", 1)
    k = float(times[:-1])
    if group == "noise":
        return SensorErrorCase(name, check_sensor_value("noise_mm", k * noise_mm, name), 0.0, ideal)
    if group == "latency":
        return SensorErrorCase(name, 0.0, check_sensor_value("latency_ms", k * latency_ms, name), ideal)
    changes: dict[str, object] = {f: check_error_value(f, k * getattr(d, f), name) for f in ERROR_GROUPS[group]}
    if group == "imu":
        changes["compensation"] = "imu"
    if group == "dropouts":
        changes["burst_ms"] = d.burst_ms
    return SensorErrorCase(name, 0.0, 0.0, replace(ideal, **changes))  # type: ignore[arg-type]


def check_error_settings(cases: Any, overrides: Any) -> tuple[tuple[str, ...], SensorErrors]:
    """Check a problem's ``sensor_errors`` (case names) and ``sensor_error`` (settings replacing the defaults).

    Parameters
    ----------
    cases : list of str or tuple
        :data:`SENSOR_ERROR_CASES` names, without repetitions (may be empty).
    overrides : dict
        :class:`SensorErrors` field -> value; numbers checked against :data:`ride_opt.limits.SENSOR_ERRORS`.

    Returns
    -------
    tuple
        The case names as a tuple, and the realistic :class:`SensorErrors` (defaults with the overrides).

    Raises
    ------
    ParameterError
        A name not in the list, a repetition, an unknown setting, a value outside its range
        (named ``sensor_error.<key>``).
    """
    if isinstance(cases, str) or not isinstance(cases, (list, tuple)):
        raise ParameterError("sensor_errors", cases, "a list of " + ", ".join(SENSOR_ERROR_CASES))
    for c in cases:
        val.one_of("sensor_errors", c, SENSOR_ERROR_CASES)
    if len(set(cases)) != len(cases):
        raise ParameterError("sensor_errors", list(cases), "a list without repetitions")
    if not isinstance(overrides, dict):
        raise ParameterError("sensor_error", overrides, "a table of SensorErrors settings")
    if overrides and not cases:
        raise ParameterError("sensor_error", overrides, "settings only with a sensor_errors list")
    kw = {}
    for key, value in overrides.items():
        if key == "compensation":
            kw[key] = val.one_of("sensor_error.compensation", value, COMPENSATIONS)
        else:
            if key not in limits.SENSOR_ERRORS:
                raise ParameterError(f"sensor_error.{key}", value, "a setting among compensation, "
                                     + ", ".join(limits.SENSOR_ERRORS))
            kw[key] = check_error_value(key, value, f"sensor_error.{key}")
    return tuple(cases), SensorErrors(**kw)  # type: ignore[arg-type]  # compensation is a str, the rest float


def mount_row(model: Any, ahead_of_front_axle_m: float) -> npt.NDArray[np.float64]:
    """Gradient row (15) of the vertical displacement of the tractor-frame point ``ahead_of_front_axle_m``
    ahead of the front axle (:func:`ride_opt.models.truck.tractor_point`, thesis eq. B.9).

    Parameters
    ----------
    model : TruckModel
        The simulated truck.
    ahead_of_front_axle_m : float
        Mount position ahead of axle 1, m.

    Returns
    -------
    ndarray
        ``g`` with ``z_mount = g . q``.
    """
    from ride_opt.models.truck import N_P, _symbols, tractor_point

    p = ca.SX.sym("p", N_P)
    P = _symbols(p)
    f = ca.Function("mount_row", [p], [tractor_point(P, P.a + float(ahead_of_front_axle_m))])
    return np.asarray(f(model.p), dtype=np.float64).ravel()  # type: ignore[attr-defined]


class RoadLike(Protocol):
    """A road profile: elevation and slope at positions (:class:`ride_opt.excitation.profiles.RoadProfile`)."""

    def elevation(self, x_m: npt.ArrayLike) -> npt.NDArray[np.float64]: ...

    def slope_at(self, x_m: npt.ArrayLike) -> npt.NDArray[np.float64]: ...


class _HighPass:
    """First-order high-pass ``tau s / (1 + tau s)`` (backward Euler)."""

    def __init__(self, tau: float, dt: float) -> None:
        self.a = tau / (tau + dt)
        self.y = 0.0
        self.u: float | None = None

    def __call__(self, u: float) -> float:
        self.y = 0.0 if self.u is None else self.a * (self.y + u - self.u)
        self.u = u
        return self.y


class _LeakyIntegrator:
    """``tau / (1 + tau s)``: an integrator with leak ``1 / tau`` (trapezoidal input)."""

    def __init__(self, tau: float, dt: float) -> None:
        self.a, self.dt = tau / (tau + dt), dt
        self.y = 0.0
        self.u: float | None = None

    def __call__(self, u: float) -> float:
        mean = u if self.u is None else 0.5 * (u + self.u)
        self.y = self.a * (self.y + self.dt * mean)
        self.u = u
        return self.y


class MountedSensor:
    """Plant side of the mounted sensor: readings from the simulated body motion and road (module notes).

    Parameters
    ----------
    errors : SensorErrors
    lookahead_m, noise_mm, latency_ms, rate_hz : float
        The :class:`~ride_opt.control.preview.road.RoadSensorSpec` settings.
    mount_g : ndarray
        :func:`mount_row` of the truck.
    pitch_index : int
        Index of the tractor pitch among the 15 coordinates.
    road : RoadProfile
        The true road.
    x_front0_m, speed_m_s, dt : float
        Front-axle start position, speed, control step.
    t_readings : ndarray
        Reading instants (from before ``t = 0``: the sensor ran before the run).
    seed : int
        Run seed (separate streams for noise, dropouts, bursts, IMU).
    """

    def __init__(self, errors: SensorErrors, lookahead_m: float, noise_mm: float, latency_ms: float,
                 rate_hz: float, mount_g: npt.NDArray[np.float64], pitch_index: int, road: RoadLike,
                 x_front0_m: float, speed_m_s: float, dt: float, t_readings: npt.NDArray[np.float64],
                 seed: int) -> None:
        e = errors
        self.e, self.road, self.g, self.ith = e, road, np.asarray(mount_g, dtype=float), int(pitch_index)
        self.D = float(lookahead_m) - e.mount_ahead_m
        if self.D <= 0.5:
            raise ParameterError("lookahead_m", lookahead_m, f"more than mount_ahead_m + 0.5 = "
                                 f"{e.mount_ahead_m + 0.5:g} m (the sensor looks ahead of its mount)")
        self.h = e.mount_height_m
        self.alpha = math.atan2(self.h, self.D)
        self.x0, self.v, self.dt = float(x_front0_m), float(speed_m_s), float(dt)
        self.odo = 1.0 + e.odometry_error_pct / 100.0
        self.t = np.asarray(t_readings, dtype=float)
        n = self.t.size
        self.latency = 1e-3 * float(latency_ms)
        rng = lambda stream: np.random.default_rng([int(seed), 370017, stream])
        self.range_noise = 1e-3 * float(noise_mm) / math.sin(self.alpha) * rng(1).standard_normal(n)
        drop = rng(2).random(n) < e.dropout_pct / 100.0
        if e.burst_rate_hz > 0 and e.burst_ms > 0 and n:
            r3 = rng(3)
            span = self.t[-1] - self.t[0]
            starts = self.t[0] + np.sort(r3.random(r3.poisson(e.burst_rate_hz * span)) * span)
            ends = starts + r3.exponential(1e-3 * e.burst_ms, starts.size)
            i0, i1 = np.searchsorted(self.t, starts), np.searchsorted(self.t, ends)
            for a, b in zip(i0, i1):
                drop[a:b] = True
        self.dropped = drop
        self._imu_rng = rng(4)
        fs = 1.0 / self.dt
        self.sig_gyro = e.gyro_noise_dps_rthz * DEG * math.sqrt(fs / 2)
        self.sig_acc = e.accel_noise_ug_rthz * 1e-6 * G * math.sqrt(fs / 2)
        tau = e.imu_filter_tau_s
        self._hp_g, self._li_g = _HighPass(tau, dt), _LeakyIntegrator(tau, dt)
        self._hp_a, self._li_a1, self._hp_v, self._li_a2 = (_HighPass(tau, dt), _LeakyIntegrator(tau, dt),
                                                            _HighPass(tau, dt), _LeakyIntegrator(tau, dt))
        self.z_hat = np.zeros(n)        # (x_reported, z_reported) per reading, NaN when missed
        self.x_hat = np.zeros(n)
        self.valid = np.zeros(n, dtype=bool)
        self.true_hit = np.zeros(n)     # where the beam met the road (for tests and diagnostics)
        self.body = np.zeros((n, 2))    # sensor heave and pitch at each reading
        self.made = 0
        self.delivered = 0
        self.unsolved = 0
        self._prev: tuple[float, float, float, float, float] | None = None

    def _imu(self, k: int, z: float, zd: float, th: float, thd: float) -> tuple[float, float]:
        """One IMU sample and the compensation filter; returns ``(z_hat, theta_hat)`` at step ``k``."""
        e = self.e
        if e.compensation == "exact":
            return z, th
        if e.compensation == "none":
            return 0.0, 0.0
        acc = 0.0 if self._prev is None else (zd - self._prev[1]) / self.dt    # mean acceleration over the step
        n = self._imu_rng.standard_normal(2)
        gyro = thd + e.gyro_bias_dps * DEG + self.sig_gyro * n[0]
        accel = acc + e.accel_bias_mg * 1e-3 * G + self.sig_acc * n[1]
        th_hat = self._li_g(self._hp_g(gyro))
        z_hat = self._li_a2(self._hp_v(self._li_a1(self._hp_a(accel))))
        return z_hat, th_hat

    def _solve_range(self, xs: npt.NDArray[np.float64], H: npt.NDArray[np.float64],
                     beta: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """Range along the beam to the true road (Newton, at most 10 steps); and whether it converged (1 um)."""
        sb, cb = np.sin(beta), np.cos(beta)
        r = (H - self.road.elevation(xs + self.D)) / sb
        for _ in range(10):
            x = xs + r * cb
            f = H - r * sb - self.road.elevation(x)
            if np.all(np.abs(f) < 1e-7):
                break
            df = -sb - self.road.slope_at(x) * cb
            r = r - f / np.where(np.abs(df) > 1e-3, df, -1e-3)
        f = H - r * sb - self.road.elevation(xs + r * cb)
        return r, np.abs(f) < 1e-6

    def step(self, k: int, x: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Make the readings up to control step ``k`` from the true state ``x`` (30); return the ones
        that arrive by then (after the latency) and were not missed: ``(positions, heights)`` in the
        truck's (odometer) coordinates.

        Parameters
        ----------
        k : int
            Control step.
        x : ndarray
            True state at ``t = k dt``.

        Returns
        -------
        tuple of ndarray
            Reported positions (m, odometer) and road heights (m) of the readings delivered now.
        """
        q, qd = x[:15], x[15:]
        z, zd, th, thd = float(self.g @ q), float(self.g @ qd), float(q[self.ith]), float(qd[self.ith])
        zh, thh = self._imu(k, z, zd, th, thd)
        tk = k * self.dt
        m = int(np.searchsorted(self.t, tk + 1e-12, side="right"))
        if m > self.made:
            idx = np.arange(self.made, m)
            t = self.t[idx]
            if self._prev is None:
                w = np.ones(idx.size)
                prev = (z, zd, th, zh, thh)
            else:
                w = np.clip((t - (tk - self.dt)) / self.dt, 0.0, 1.0)
                prev = self._prev[0], self._prev[1], self._prev[2], self._prev[3], self._prev[4]
            zi = prev[0] + w * (z - prev[0])
            thi = prev[2] + w * (th - prev[2])
            zhi = prev[3] + w * (zh - prev[3])
            thhi = prev[4] + w * (thh - prev[4])
            xs = self.x0 + self.v * t + self.e.mount_ahead_m
            H = self.h + zi
            r, ok = self._solve_range(xs, H, self.alpha + thi)
            self.unsolved += int(np.count_nonzero(~ok))
            rm = r + self.range_noise[idx]
            bh = self.alpha + thhi
            self.z_hat[idx] = self.h + zhi - rm * np.sin(bh)
            self.x_hat[idx] = self.x0 + self.odo * self.v * t + self.e.mount_ahead_m + rm * np.cos(bh)
            self.valid[idx] = ok & ~self.dropped[idx]
            self.true_hit[idx] = xs + r * np.cos(self.alpha + thi)
            self.body[idx, 0], self.body[idx, 1] = zi, thi
            self.made = m
        self._prev = (z, zd, th, zh, thh)
        n = int(np.searchsorted(self.t + self.latency, tk + 1e-12, side="right"))
        n = min(n, self.made)
        sel = slice(self.delivered, n)
        ok = self.valid[sel]
        out = self.x_hat[sel][ok], self.z_hat[sel][ok]
        self.delivered = max(n, self.delivered)
        return out

    def diagnostics(self) -> dict:
        """Counts of the readings: made, missed (dropouts), unsolved (beam met no road)."""
        made = self.made
        return {"readings": int(made), "dropped": int(np.count_nonzero(self.dropped[:made])),
                "unsolved": int(self.unsolved), "errors": self.e.to_dict()}


class ReadingResampler:
    """Controller side of the pipeline: irregular readings resampled onto the road grid of a
    :class:`~ride_opt.control.preview.road.RoadKnowledge` (linear interpolation across gaps; grid
    points are filled up to the newest reading, the buffer holds beyond it).

    Parameters
    ----------
    road : RoadKnowledge
        The buffer to fill (its ``start`` and spacing in odometer coordinates).
    window : int
        Number of recent readings kept for the interpolation.
    """

    def __init__(self, road: RoadKnowledge, window: int = 400) -> None:
        self.road = road
        self.window = int(window)
        self.xs = np.zeros(0)
        self.zs = np.zeros(0)
        self.filled = 0

    def add(self, positions: npt.NDArray[np.float64], heights: npt.NDArray[np.float64]) -> int:
        """Add readings; append the grid points up to the newest reading; return how many were appended.

        Parameters
        ----------
        positions, heights : ndarray
            Reported positions and road heights, m.

        Returns
        -------
        int
            Grid points appended to the buffer.
        """
        if positions.size == 0:
            return 0
        self.xs = np.concatenate([self.xs, positions])[-self.window:]
        self.zs = np.concatenate([self.zs, heights])[-self.window:]
        rk = self.road
        newest = float(np.max(self.xs))
        n_target = min(int(np.floor((newest - rk.start) / rk.dx + 1e-9)) + 1, rk.values.size)
        if n_target <= self.filled:
            return 0
        order = np.argsort(self.xs, kind="stable")
        grid = rk.start + rk.dx * np.arange(self.filled, n_target)
        rk.append(np.interp(grid, self.xs[order], self.zs[order]))
        added = n_target - self.filled
        self.filled = n_target
        return added
