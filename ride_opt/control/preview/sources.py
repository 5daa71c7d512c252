"""Preview sources for the seat MPC: what a truck can measure instead of the recorded (oracle) preview.

:class:`PreviewMPCController` wraps an MPC controller (``nmpc``, ``weighted_nmpc``,
``qp_mpc`` of :mod:`ride_opt.control`) and builds the previewed seat-mount acceleration
it needs at every control step from a *source* (``preview_source``):

``oracle``
    The seat-mount acceleration of a passive run of the same road (thesis §5.9, the
    simulator's default preview): the upper bound, no truck has it.
``road_sensor``
    A look-ahead road sensor (:class:`~ride_opt.control.preview.road.RoadSensorSpec`:
    distance L ahead of the front axle, noise, latency, rate).  The truck state comes
    from the steady-state Kalman filter (:mod:`~ride_opt.control.preview.kalman`) on the
    sensors of :data:`~ride_opt.control.preview.model.SENSORS` with the sensed road as the
    known input at every axle (wheelbase delays), and the seat-mount acceleration over
    the horizon is predicted through the linear 15-d.o.f. model
    (:class:`~ride_opt.control.preview.model.PreviewModel`).  Road beyond the newest
    reading (``L / V - latency`` shorter than the horizon) is held.  With ``PreviewSpec.errors``
    the sensor rides on the tractor frame (:mod:`~ride_opt.control.preview.sensors`: body
    motion, IMU compensation, odometry, dropouts); its readings are resampled onto the road
    grid and the axles' positions come from the same odometer.
``wheelbase``
    No forward sensor: the filter carries the road under the front axle as a state
    (a random walk, :func:`~ride_opt.control.preview.road.random_walk_intensity`),
    estimated from the front-axle accelerometer and ride-height sensor with the rest; the
    estimates are the road the axles behind meet ``d / V`` later.  The front axle's
    future road is held at its estimate.
``none``
    No preview: the measured seat-mount acceleration (cab-floor accelerometer) held over
    the horizon, the simplest disturbance model.

Plant side and controller side.  The simulator (:func:`ride_opt.analysis.simulate.simulate`) calls
:meth:`PreviewMPCController.start_truck_run` and, every control step,
:meth:`~PreviewMPCController.observe_truck` with the true state: that is the *sensor
model* only (sensor outputs plus seeded noise, road-sensor readings with their
latency), kept in :class:`_Plant`.  The estimator and predictor see only those
readings.  The true state and road are also used, after the fact, to split the
prediction error into its causes (``error_budget``): the seat assumption (exact state
and road), the road preview (exact state) and the state estimate (exact road).
"""

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ride_opt import validation as val
from ride_opt.control.base import SeatController, SeatMeasurement, StepTimer
from ride_opt.control.preview.kalman import SteadyKalmanFilter, are_gain
from ride_opt.control.preview.model import PreviewModel, preview_model
from ride_opt.control.preview.road import RoadKnowledge, RoadSensorSpec, random_walk_intensity
from ride_opt.control.preview.sensors import MountedSensor, ReadingResampler, SensorErrors, mount_row
from ride_opt.errors import ParameterError
from ride_opt.excitation.profiles import axle_inputs

__all__ = ["PREVIEW_SOURCES", "PreviewSpec", "PreviewMPCController", "prediction_errors", "filter_model"]

PREVIEW_SOURCES = ("oracle", "road_sensor", "wheelbase", "none")
#: a road error the filter always allows for (interpolation and smoothing bias), m
ROAD_ERROR_FLOOR_M = 2e-4
#: wheelbase source: error of the buffered front-road estimate used for the axles behind, m
WHEELBASE_ROAD_ERROR_M = 5e-4
#: model-error floor of the filter's process noise (per state and control step)
Q_FLOOR = 1e-12


@dataclass(frozen=True)
class PreviewSpec:
    """A preview source and its parameters.

    Attributes
    ----------
    source : str
        One of :data:`PREVIEW_SOURCES`.
    sensor : RoadSensorSpec
        The look-ahead sensor (``road_sensor`` only).
    sensor_noise_scale : float
        Factor on the truck sensors' default noise (:data:`~ride_opt.control.preview.model.SENSOR_NOISE`).
    error_budget : bool
        Also compute the exact-state / exact-road predictions that split the error.
    road_state_tau_s : float
        ``wheelbase``: correlation time of the filter's front-road state (a first-order
        Gauss-Markov process with the road's random-walk increments).  A pure random walk
        leaves the common level of road and truck unobservable (accelerometers and
        ride heights do not see it), and the estimate wanders; ``tau`` anchors it.
    none_model : {"hold", "zero"}
        ``none``: the measured seat-mount acceleration held over the horizon, or only the
        current value (zero afterwards: the disturbance's mean).
    errors : SensorErrors or None
        ``road_sensor``: the sensor on the moving tractor frame with these errors
        (:mod:`~ride_opt.control.preview.sensors`: mount, IMU compensation, odometry,
        dropouts); None: the ideal sensor that knows where each reading lies.
    """

    source: str = "road_sensor"
    sensor: RoadSensorSpec = field(default_factory=RoadSensorSpec)
    sensor_noise_scale: float = 1.0
    error_budget: bool = True
    road_state_tau_s: float = 1.0
    none_model: str = "hold"
    errors: SensorErrors | None = None

    def __post_init__(self) -> None:
        val.one_of("preview_source", self.source, PREVIEW_SOURCES)
        if not isinstance(self.sensor, RoadSensorSpec):
            raise ParameterError("sensor", self.sensor, "a RoadSensorSpec")
        val.non_negative("sensor_noise_scale", self.sensor_noise_scale)
        val.positive("road_state_tau_s", self.road_state_tau_s, "s")
        val.one_of("none_model", self.none_model, ("hold", "zero"))
        if self.errors is not None and not isinstance(self.errors, SensorErrors):
            raise ParameterError("errors", self.errors, "a SensorErrors or None")

    def to_dict(self) -> dict:
        """The source and its settings (JSON-ready)."""
        d = {"source": self.source, "sensor_noise_scale": self.sensor_noise_scale}
        if self.source == "wheelbase":
            d["road_state_tau_s"] = self.road_state_tau_s
        if self.source == "none":
            d["none_model"] = self.none_model
        if self.source == "road_sensor":
            d["sensor"] = self.sensor.to_dict()
            if self.errors is not None:
                d["sensor_errors"] = self.errors.to_dict()
        return d

    def label(self) -> str:
        """A short human-readable name of the source and its settings."""
        if self.source == "none":
            return f"none({self.none_model})"
        if self.source == "road_sensor":
            s = self.sensor
            extra = "" if self.errors is None else f", mounted, compensation {self.errors.compensation}"
            return (f"road_sensor(L={s.lookahead_m:g} m, {s.noise_mm:g} mm, {s.latency_ms:g} ms, {s.rate_hz:g} Hz"
                    f"{extra})")
        return self.source


class _Plant:
    """Sensor models of one run (they read the true state and road; the estimator does not)."""

    def __init__(self, pm, spec, road, x_front0, v, dt, n_ctrl, horizon, seed, mount_g=None, pitch_index=5):
        self.pm, self.v, self.dt = pm, v, dt
        ns = pm.substeps
        offs = pm.axle_offsets_m
        t_ctrl = np.arange(n_ctrl) * dt
        ai = axle_inputs(road, offs, v, t_ctrl, x_front0_m=x_front0)
        self.u_ctrl = np.vstack([ai.z, ai.zdot])                     # road at the control instants
        n_half = 2 * (n_ctrl + horizon) * ns + 1
        aih = axle_inputs(road, offs, v, np.arange(n_half) * (pm.h / 2), x_front0_m=x_front0)
        self.U_half = np.vstack([aih.z, aih.zdot])                   # exact road (error budget only)
        self.rng = np.random.default_rng([int(seed), 170017])
        self.noise = pm.sensor_noise * spec.sensor_noise_scale
        self.readings = None
        self.mounted = None
        if spec.source == "road_sensor":
            s = spec.sensor
            wheelbase = float(offs[-1])
            t0 = -(wheelbase + s.lookahead_m) / v - 1.0                # the sensor ran before t = 0
            t_s = t0 + np.arange(int(np.ceil((n_ctrl * dt - t0) * s.rate_hz)) + 1) / s.rate_hz
            pos = x_front0 + v * t_s + s.lookahead_m
            self.mounted = None
            if spec.errors is not None:
                self.mounted = MountedSensor(spec.errors, s.lookahead_m, s.noise_mm, s.latency_ms, s.rate_hz,
                                             mount_g, pitch_index, road, x_front0, v, dt, t_s, seed)
                odo = self.mounted.odo
                self.readings = (t_s + 1e-3 * s.latency_ms, x_front0 + odo * v * t_s + s.lookahead_m, None)
            else:
                rng = np.random.default_rng([int(seed), 270017])
                z = road.elevation(pos) + 1e-3 * s.noise_mm * rng.standard_normal(pos.size)
                self.readings = (t_s + 1e-3 * s.latency_ms, pos, z)
            self.delivered = 0
        self.y = None

    def observe(self, k: int, x: NDArray, c_prev: float) -> tuple[NDArray, tuple | None]:
        pm = self.pm
        dF = pm.seat_force_deviation(pm.gz @ x, pm.gv @ x, c_prev)
        self.y = pm.sensors(x, self.u_ctrl[:, k], dF) + self.noise * self.rng.standard_normal(self.noise.size)
        new = None
        if self.readings is not None and self.mounted is not None:
            new = self.mounted.step(k, x)
        elif self.readings is not None:
            t_avail, pos, z = self.readings
            n = int(np.searchsorted(t_avail, k * self.dt + 1e-12, side="right"))
            new = (pos[self.delivered:n], z[self.delivered:n])
            self.delivered = n
        return self.y, new


def prediction_errors(pred: NDArray, actual: NDArray, k0: int, horizon: int) -> dict | None:
    """RMS error of predictions ``pred[k, i]`` (of ``actual[k + i]``) for ``k >= k0``; per horizon step too."""
    n = min(pred.shape[0], actual.size - horizon + 1)
    if n <= k0:
        return None
    idx = np.arange(k0, n)[:, None] + np.arange(horizon)[None, :]
    e = pred[k0:n] - actual[idx]
    ok = np.all(np.isfinite(e), axis=1)
    e = e[ok]
    per_step = np.sqrt(np.mean(e**2, axis=0))
    ref = float(np.sqrt(np.mean(actual[k0:] ** 2)))
    return {"rms_m_s2": float(np.sqrt(np.mean(e**2))), "rms_relative": float(np.sqrt(np.mean(e**2)) / ref),
            "first_step_rms_m_s2": float(per_step[0]), "last_step_rms_m_s2": float(per_step[-1]),
            "per_step_rms_m_s2": per_step.tolist(), "signal_rms_m_s2": ref, "samples": int(e.shape[0])}


class PreviewMPCController(SeatController):
    """An MPC seat controller fed by a preview source (see module notes).

    Parameters
    ----------
    mpc : PreviewSeatController
        The MPC (``horizon`` steps of preview, ``dt``, ``limits`` are taken from it).
    spec : PreviewSpec
    road_psd : RoadPSD, optional
        The road's PSD (``wheelbase``: the random-walk model of the front road); default
        from the simulated road profile.
    """

    def __init__(self, mpc: SeatController, spec: PreviewSpec | None = None) -> None:
        if not hasattr(mpc, "horizon"):
            raise ParameterError("mpc", type(mpc).__name__, "an MPC controller with a preview horizon")
        super().__init__(limits=mpc.limits, dt=mpc.dt)
        self.mpc = mpc
        self.spec = spec if spec is not None else PreviewSpec()
        self.horizon = mpc.horizon
        self.name = f"{getattr(mpc, 'name', 'mpc')}+{self.spec.source}"
        self.preview_steps = self.horizon if self.spec.source == "oracle" else 0
        self._run = None

    # ---------------------------------------------------------------- simulator hooks
    def start_truck_run(self, model: Any, road: Any, x_front0_m: float, speed_m_s: float, dt: float,
                        substeps: int, n_ctrl: int, bump_stop: Any, c_ref: float, seed: int) -> None:
        if abs(dt - self.dt) > 1e-12:
            raise ParameterError("dt", dt, f"the MPC's control step {self.dt}")
        pm = preview_model(model, dt=dt, substeps=substeps, c_ref=c_ref, bump_stop=bump_stop)
        N = self.horizon
        src = self.spec.source
        self.pm, self.v, self.x0f, self.n_ctrl = pm, float(speed_m_s), float(x_front0_m), int(n_ctrl)
        mg = None
        if src == "road_sensor" and self.spec.errors is not None:
            mg = mount_row(model, self.spec.errors.mount_ahead_m)
        self.plant = _Plant(pm, self.spec, road, x_front0_m, speed_m_s, dt, n_ctrl, N, seed, mount_g=mg)
        #: the truck's own speed (odometer) for the positions of readings and axles in the road buffer
        self.v_odo = self.v * (self.plant.mounted.odo if getattr(self.plant, "mounted", None) else 1.0)
        self.pred = np.full((n_ctrl, N), np.nan)
        self.budget = {k: np.full((n_ctrl, N), np.nan) for k in ("seat_assumption", "exact_state", "exact_road")}
        m = np.arange(2 * N * pm.substeps + 1)
        self._half_offsets = m * (pm.h / 2)
        if src in ("road_sensor", "wheelbase"):
            self._setup_estimator(road)
        self.timer = StepTimer()
        self._c_prev = c_ref
        self._x_true: NDArray | None = None

    def _setup_estimator(self, road):
        pm, v, dt = self.pm, self.v, self.dt
        if self.spec.source == "road_sensor":
            s = self.spec.sensor
            pos = self.plant.readings[1]
            if self.plant.mounted is not None:
                self.road = RoadKnowledge(pos[0], self.v_odo / s.rate_hz, int(1.2 * pos.size) + 100, s.window_m)
                self.resampler = ReadingResampler(self.road)
            else:
                self.road = RoadKnowledge(pos[0], v / s.rate_hz, pos.size + 1, s.window_m)
        else:
            self.road = RoadKnowledge(self.x0f, v * dt, self.n_ctrl + 1, 0.0)
        psd = getattr(road, "psd", None)
        Phi, H, Q, R = filter_model(pm, self.spec, v, self.plant.noise, psd)
        self.n_aug = Phi.shape[0] - 30
        key = (id(pm), repr(self.spec.to_dict()), self.v, getattr(psd, "name", None))
        if key not in _GAINS:
            _GAINS[key] = are_gain(Phi, H, Q, R)
        self.kf = SteadyKalmanFilter(Phi, H, _GAINS[key])

    def observe_truck(self, k: int, x: NDArray, c_prev: float) -> None:
        self._y, self._new_readings = self.plant.observe(k, x, c_prev)
        self._x_true = np.array(x, dtype=float)
        self._k = k

    def end_truck_run(self, a_mount: NDArray, settle_s: float) -> None:
        k0 = int(np.ceil(settle_s / self.dt))
        self.accuracy = prediction_errors(self.pred, np.asarray(a_mount, dtype=float), k0, self.horizon)
        self.error_budget = {}
        if self.spec.error_budget and self.spec.source == "road_sensor":
            for name, arr in self.budget.items():
                self.error_budget[name] = prediction_errors(arr, a_mount, k0, self.horizon)

    # ---------------------------------------------------------------- controller
    def reset(self) -> None:
        self.mpc.reset()
        if hasattr(self, "kf"):
            self.kf.reset()
        self.accuracy = None
        self.error_budget = {}

    def _axle_positions(self, k):
        t = k * self.dt + self._half_offsets
        return self.x0f + self.v_odo * t[None, :] - self.pm.axle_offsets_m[:, None]

    def _road_inputs(self, k):
        z, s = self.road.query(self._axle_positions(k))
        U = np.vstack([z, self.v * s])
        return U[:, 0:-1:2], U[:, 1::2]

    def step(self, meas: SeatMeasurement) -> float:
        t0 = time.perf_counter()
        src, N, k = self.spec.source, self.horizon, self._k
        if src == "oracle":
            preview = np.asarray(meas.preview, dtype=float)[:N]
        elif src == "none":
            preview = np.full(N, self._y[0])                         # cab-floor accelerometer, held
            if self.spec.none_model == "zero":
                preview[1:] = 0.0
        else:
            preview = self._estimate_and_predict(k)
        self.pred[k, :preview.size] = preview
        self.timer.add(time.perf_counter() - t0)
        c = self.limits.clip(self.mpc.step(SeatMeasurement(t=meas.t, seat_accel=meas.seat_accel, stroke=meas.stroke,
                                                           stroke_rate=meas.stroke_rate, preview=preview)))
        if src in ("road_sensor", "wheelbase"):
            self._time_update(c)
        self._c_prev = c
        return c

    def _estimate_and_predict(self, k):
        pm, N = self.pm, self.horizon
        y = self._y
        names = pm.sensor_names
        stroke, rate = y[names.index("seat_stroke")], y[names.index("seat_stroke_rate")]
        dF = pm.seat_force_deviation(stroke, rate, self._c_prev)
        if self.spec.source == "road_sensor":
            pos, z = self._new_readings
            if self.plant.mounted is not None:
                self.resampler.add(pos, z)
            elif pos.size:
                self.road.append(z)
            Us, Um = self._road_inputs(k)
            x = self.kf.update(y, pm.Du @ Us[:, 0] + pm.Hf * dF)
            xs = x
        else:
            Us, Um = self._road_inputs(k)
            u_known = Us[:, 0].copy()
            u_known[0] = u_known[5] = 0.0                             # axle 1: the filter's road state
            x = self.kf.update(y, pm.Du @ u_known + pm.Hf * dF)
            xs = x[:30]
            self.road.append(x[30])                                   # road under the front axle now
            Us, Um = self._road_inputs(k)
        self._Um0 = Um[:, :pm.substeps]
        self._dF_rates = (stroke, rate)
        a = pm.predict(xs, Us, Um, self._c_prev, N)
        if self.spec.error_budget and self.spec.source == "road_sensor" and self._x_true is not None:
            ns = pm.substeps
            Uh = self.plant.U_half[:, 2 * k * ns:2 * (k + N) * ns + 1]
            Ue_s, Ue_m = Uh[:, 0:-1:2], Uh[:, 1::2]
            xt = self._x_true
            self.budget["seat_assumption"][k] = pm.predict(xt, Ue_s, Ue_m, self._c_prev, N)
            self.budget["exact_state"][k] = pm.predict(xt, Us, Um, self._c_prev, N)
            self.budget["exact_road"][k] = pm.predict(xs, Ue_s, Ue_m, self._c_prev, N)
        return a

    def _time_update(self, c):
        pm = self.pm
        dF = pm.seat_force_deviation(self._dF_rates[0], self._dF_rates[1], c)
        Um0 = self._Um0.copy()
        if self.n_aug:
            Um0[0] = 0.0
            Um0[5] = 0.0
        known = pm.Gam_u @ Um0.ravel(order="F") + pm.Gam_f * dF
        if self.n_aug:
            known = np.concatenate([known, [0.0]])
        self.kf.predict(known)

    def diagnostics(self) -> dict:
        d = dict(self.mpc.diagnostics())
        d["preview"] = self.spec.to_dict()
        d["preview_label"] = self.spec.label()
        d["prediction_accuracy"] = getattr(self, "accuracy", None)
        d["prediction_error_budget"] = getattr(self, "error_budget", {})
        d["preview_step_timing"] = self.timer.summary() if hasattr(self, "timer") else None
        if hasattr(self, "kf"):
            d["kalman"] = self.kf.gain.to_dict()
        mounted = getattr(getattr(self, "plant", None), "mounted", None)
        if mounted is not None:
            d["sensor_readings"] = mounted.diagnostics()
        return d


_GAINS: dict[Any, Any] = {}


def filter_model(pm: PreviewModel, spec: PreviewSpec, speed_m_s: float, sensor_noise: NDArray,
                 road_psd: Any = None) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """``(Phi, H, Q, R)`` of the Kalman filter of a preview source (see :mod:`~ride_opt.control.preview.kalman`).

    ``road_sensor``: the 30 truck states, the sensed road a known input whose error
    (smoothed reading noise, :meth:`RoadKnowledge.noise_gains`, plus
    :data:`ROAD_ERROR_FLOOR_M`) is the process noise.  ``wheelbase``: 31 states, the last
    the road under the front axle (Gauss-Markov, ``PreviewSpec.road_state_tau_s``, with the
    random-walk increments of :func:`random_walk_intensity`), the axles behind driven by
    its buffered estimates (error :data:`WHEELBASE_ROAD_ERROR_M`).
    """
    v, dt = float(speed_m_s), pm.dt
    if spec.source == "road_sensor":
        s = spec.sensor
        rk = RoadKnowledge(0.0, v / s.rate_hz, 1, s.window_m)
        g0, g1 = rk.noise_gains()
        sig = 1e-3 * s.noise_mm
        var_z = sig**2 * g0 + ROAD_ERROR_FLOOR_M**2
        var_zd = v**2 * (sig**2 * g1 + (ROAD_ERROR_FLOOR_M / 0.25) ** 2)
        S = np.diag([var_z] * 5 + [var_zd] * 5)
        Q = pm.Gam_u_held @ S @ pm.Gam_u_held.T + Q_FLOOR * np.eye(30)
        R = np.diag(sensor_noise**2 + 1e-12) + pm.Du @ S @ pm.Du.T
        return pm.Phi, pm.H, Q, R
    if spec.source != "wheelbase":
        raise ParameterError("preview_source", spec.source, "'road_sensor' or 'wheelbase' (sources with a filter)")
    q_step = random_walk_intensity(road_psd, v) * dt if road_psd is not None else (2e-3) ** 2
    var_z = WHEELBASE_ROAD_ERROR_M**2
    var_zd = v**2 * var_z / (2 * (v * dt) ** 2)
    S = np.diag([0.0] + [var_z] * 4 + [0.0] + [var_zd] * 4)
    Phi = np.zeros((31, 31))
    Phi[:30, :30] = pm.Phi
    Phi[:30, 30] = pm.Gam_u_held[:, 0]
    Phi[30, 30] = np.exp(-dt / spec.road_state_tau_s)
    Gam = np.zeros((31, 10))
    Gam[:30] = pm.Gam_u_held
    Q = Gam @ S @ Gam.T + Q_FLOOR * np.eye(31)
    Q[30, 30] += q_step
    H = np.hstack([pm.H, pm.Du[:, :1]])
    R = np.diag(sensor_noise**2 + 1e-12) + pm.Du @ S @ pm.Du.T
    return Phi, H, Q, R
