"""The road sensor on the truck (ride_opt.control.preview.sensors): geometry, errors, pipeline, bad input."""

import math
import subprocess
import sys

import numpy as np
import pytest

from ride_opt import limits
from ride_opt.bench.mpc_suite import load_problem
from ride_opt.bench.preview_suite import oracle_gain_share, run_preview_ride
from ride_opt.control.preview.road import DEFAULT_SMOOTHING_M, RoadKnowledge, RoadSensorSpec
from ride_opt.control.preview.sensors import (
    IDEAL_ERRORS,
    SENSOR_ERROR_CASES,
    MountedSensor,
    ReadingResampler,
    SensorErrors,
    check_error_settings,
    sensor_error_case,
)
from ride_opt.control.preview.sources import PreviewSpec
from ride_opt.errors import ParameterError


class SineRoad:
    """A road of two sines (elevation and slope in closed form)."""

    def __init__(self, a=(0.01, 0.003), lam=(7.0, 1.3)):
        self.a, self.k = np.asarray(a), 2 * np.pi / np.asarray(lam)

    def elevation(self, x):
        x = np.asarray(x, dtype=float)
        return sum(a * np.sin(k * x) for a, k in zip(self.a, self.k))

    def slope_at(self, x):
        x = np.asarray(x, dtype=float)
        return sum(a * k * np.cos(k * x) for a, k in zip(self.a, self.k))

    def max_curvature(self):
        return float(np.sum(self.a * self.k**2))


def _states(n, dt, heave_m, pitch_rad, f_hz=1.7):
    """30-state vectors with the tractor frame (z_t = 4, theta_t = 5) in harmonic heave and pitch."""
    t = np.arange(n) * dt
    w = 2 * np.pi * f_hz
    X = np.zeros((n, 30))
    X[:, 4], X[:, 19] = heave_m * np.sin(w * t), heave_m * w * np.cos(w * t)
    X[:, 5], X[:, 20] = pitch_rad * np.sin(1.3 * w * t + 0.4), pitch_rad * 1.3 * w * np.cos(1.3 * w * t + 0.4)
    return X


def _sensor(errors, road, n_ctrl=300, dt=0.01, v=20.0, noise_mm=0.0, latency_ms=0.0, seed=0, rate=1000.0):
    g = np.zeros(15)
    g[4] = 1.0                                     # the mount moves with the frame heave (rigid, at the CG)
    t = -1.0 + np.arange(int((n_ctrl * dt + 1.0) * rate) + 1) / rate
    return MountedSensor(errors, 10.0, noise_mm, latency_ms, rate, g, 5, road, 0.0, v, dt, t, seed)


def _run(sensor, X):
    out = [sensor.step(k, X[k]) for k in range(X.shape[0])]
    return np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out])


def test_smoothing_does_not_depend_on_noise():
    assert RoadSensorSpec(noise_mm=0.0).window_m == RoadSensorSpec(noise_mm=3.0).window_m == DEFAULT_SMOOTHING_M
    assert RoadSensorSpec(noise_mm=0.0, smoothing_m=0.0).window_m == 0.0


def test_ideal_sensor_on_a_moving_body_reads_the_true_road():
    """No error: every reading is the road where the tilted beam meets it (Newton to 1 um), and the
    resampled grid is the road within linear interpolation error (max spacing^2 / 8 x max |z''|)."""
    road = SineRoad()
    s = _sensor(IDEAL_ERRORS, road)
    X = _states(300, 0.01, 0.02, 0.004)
    x, z = _run(s, X)
    n = s.made
    np.testing.assert_allclose(s.x_hat[:n], s.true_hit[:n], atol=1e-9)
    np.testing.assert_allclose(s.z_hat[:n], road.elevation(s.true_hit[:n]), atol=1e-6)
    assert s.unsolved == 0 and np.all(s.valid[:n])
    rk = RoadKnowledge(x.min(), 0.02, 5000, 0.0)
    ReadingResampler(rk, window=10**6).add(x, z)
    grid = rk.start + rk.dx * np.arange(rk.count)
    gap = np.max(np.diff(np.sort(x)))
    bound = gap**2 / 8 * road.max_curvature() + 1e-6
    assert np.max(np.abs(rk.values[:rk.count] - road.elevation(grid))) <= bound


def test_raw_readings_carry_the_body_motion():
    """Uncompensated, the height error is -z_mount + D theta (first order in the small angle; with 1 mm and
    0.2 mrad the second-order terms are below 1 % of it), and the hit point moves by z/tan(alpha) -
    theta (D^2 + h^2) / h on a flat road."""
    flat = SineRoad(a=(0.0, 0.0))
    e = SensorErrors(compensation="none", **{k: 0.0 for k in ("gyro_noise_dps_rthz", "gyro_bias_dps",
                     "accel_noise_ug_rthz", "accel_bias_mg", "odometry_error_pct", "dropout_pct", "burst_rate_hz")})
    s = _sensor(e, flat)
    X = _states(300, 0.01, 0.001, 2e-4)
    _run(s, X)
    n = s.made
    D, h = 10.0 - e.mount_ahead_m, e.mount_height_m
    zm, th = s.body[:n, 0], s.body[:n, 1]
    err = s.z_hat[:n] - flat.elevation(s.true_hit[:n])
    expected = -zm + D * th
    assert np.sqrt(np.mean(expected**2)) > 1e-3                 # the body motion is there
    assert np.sqrt(np.mean((err - expected) ** 2)) < 0.01 * np.sqrt(np.mean(expected**2))
    xs = 0.0 + 20.0 * s.t[:n] + e.mount_ahead_m
    shift = s.true_hit[:n] - (xs + D)
    pred = zm * D / h - th * (D**2 + h**2) / h
    assert np.sqrt(np.mean((shift - pred) ** 2)) < 0.02 * np.sqrt(np.mean(pred**2))


def test_imu_compensation_removes_most_of_the_body_motion():
    """A 1.7 Hz frame motion: with noise-free IMU signals (the biases kept: the first high-pass removes
    them) the compensated residual is well below the raw error (high-pass phase at tau = 3 s: ~2 deg per
    stage, trapezoid lag ~1 deg, so < 10 % is left) after the filter has settled."""
    road = SineRoad()
    X = _states(3000, 0.01, 0.01, 0.002)
    res = {}
    for comp in ("none", "imu"):
        s = _sensor(SensorErrors(compensation=comp, odometry_error_pct=0.0, dropout_pct=0.0, burst_rate_hz=0.0,
                                     gyro_noise_dps_rthz=0.0, accel_noise_ug_rthz=0.0),
                    road, n_ctrl=3000)
        _run(s, X)
        sel = s.t[:s.made] > 20.0
        e = s.z_hat[:s.made][sel] - road.elevation(s.true_hit[:s.made][sel])
        res[comp] = np.sqrt(np.mean(e**2))
    assert res["imu"] < 0.10 * res["none"]


def test_each_error_changes_the_readings():
    """Every error group moves the delivered readings away from the ideal ones (same seed, same motion)."""
    road = SineRoad()
    X = _states(200, 0.01, 0.01, 0.002)

    def delivered(case):
        c = sensor_error_case(case)
        s = _sensor(c.errors, road, n_ctrl=200, noise_mm=c.noise_mm, latency_ms=c.latency_ms)
        return _run(s, X), s

    (x0, z0), _ = delivered("ideal")
    rk0 = RoadKnowledge(x0.min(), 0.02, 5000, 0.0)
    ReadingResampler(rk0).add(x0, z0)
    for case in ("noise_1x", "imu_1x", "odometry_1x", "dropouts_1x", "latency_1x", "uncompensated"):
        (x, z), s = delivered(case)
        if case == "latency_1x":                        # the same readings, 10 ms later: fewer by then
            assert x.size == x0.size - 10
            continue
        if case == "dropouts_1x":
            assert x.size < x0.size and np.count_nonzero(s.dropped) > 0
            continue
        grid = rk0.start + rk0.dx * np.arange(rk0.count)
        diff = np.interp(grid, np.sort(x), z[np.argsort(x)]) - rk0.values[:rk0.count]
        assert np.sqrt(np.mean(diff**2)) > 2e-4, case   # 0.2 mm: above the interpolation error (< 1 um)


def _ride(case, duration=4.0):
    c = sensor_error_case(case)
    spec = PreviewSpec("road_sensor", sensor=RoadSensorSpec(noise_mm=c.noise_mm, latency_ms=c.latency_ms),
                       errors=c.errors, error_budget=False)
    from ride_opt.params import load_truck

    return run_preview_ride(load_truck("baseline_rear_cab"), "qp_mpc", spec, "gravel", 40.0, duration, 1, horizon=10)


@pytest.mark.slow
def test_each_error_changes_the_closed_loop_prediction():
    """In the truck loop every error group changes the prediction error of the seat-mount acceleration
    by more than 1 % of the ideal sensor's (runs are deterministic: same seed, same streams)."""
    ideal = _ride("ideal")["prediction_rms_m_s2"]
    assert _ride("ideal")["prediction_rms_m_s2"] == ideal
    for case in ("noise_3x", "latency_1x", "imu_1x", "odometry_1x", "dropouts_3x", "uncompensated"):
        p = _ride(case)["prediction_rms_m_s2"]
        assert abs(p - ideal) > 0.01 * ideal, case


def test_cases_and_presets():
    assert len(SENSOR_ERROR_CASES) == 13
    r = sensor_error_case("realistic")
    assert r.errors == SensorErrors() and r.noise_mm == 1.0 and r.latency_ms == 10.0
    assert sensor_error_case("uncompensated").errors.compensation == "none"
    o3 = sensor_error_case("odometry_3x")
    assert o3.errors.odometry_error_pct == 3.0 and o3.errors.dropout_pct == 0.0 and o3.noise_mm == 0.0
    assert sensor_error_case("noise_3x").noise_mm == 3.0
    assert oracle_gain_share(0.06, 0.03, 0.045) == pytest.approx(0.5)
    assert oracle_gain_share(None, 0.03, 0.04) is None


@pytest.mark.parametrize("field", sorted(limits.SENSOR_ERRORS))
def test_every_error_parameter_has_a_checked_range(field):
    _, (lo, hi) = limits.SENSOR_ERRORS[field]
    SensorErrors(**{field: lo})
    SensorErrors(**{field: hi})
    for bad in (hi + 1.0, lo - 1.0, float("nan"), 1e12, "3"):
        with pytest.raises(ParameterError) as ei:
            SensorErrors(**{field: bad})
        assert ei.value.field == field and "ride_opt.limits" in str(ei.value.allowed)


def test_problem_files_take_and_check_sensor_errors(tmp_path):
    p = load_problem("preview_sensor_errors_gravel")
    assert p.sensor_errors[:3] == ("ideal", "realistic", "uncompensated") and len(p.sensor_errors) == 13
    assert load_problem("preview_sensor_errors_smooth").road == "smooth_highway"
    head = 'road = "gravel"\nspeed_mph = 40.0\nduration_s = 5.0\npreview_source = ["oracle", "road_sensor"]\n'
    f = tmp_path / "bad.toml"
    for body, key in (("sensor_latency_ms = 1e9\n", "sensor_latency_ms"), ("sensor_noise_mm = 1e12\n", "sensor_noise_mm"),
                      ('sensor_errors = ["realistic"]\nsensor_error = { dropout_pct = 1e12 }\n',
                       "sensor_error.dropout_pct"),
                      ('sensor_errors = ["realistic"]\nsensor_error = { wheel_slip = 1.0 }\n', "sensor_error.wheel_slip"),
                      ('sensor_errors = ["perfect"]\n', "sensor_errors")):
        f.write_text(head + body)
        with pytest.raises(ParameterError) as ei:
            load_problem(f)
        assert ei.value.field == f"bad.toml: {key}"
    f.write_text(head.replace('"oracle", "road_sensor"', '"oracle"') + 'sensor_errors = ["realistic"]\n')
    with pytest.raises(ParameterError):
        load_problem(f)
    with pytest.raises(ParameterError):
        check_error_settings([], {"dropout_pct": 1.0})


def test_ride_flag_and_sweep_axis_use_the_same_bounds(tmp_path):
    """The ride flag, the problem file and the sweep axis refuse the same latency (ride_opt.limits)."""
    hi = limits.SENSOR_LATENCY_MS[1]
    r = subprocess.run([sys.executable, "-m", "ride_opt.cli", "ride", "--road", "gravel", "--controller", "preview_mpc",
                        "--preview", "road_sensor", "--sensor-latency-ms", "1e9", "--duration", "5"],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "--sensor-latency-ms" in r.stderr and "Traceback" not in r.stderr
    assert f"{hi:g}" in r.stderr
    from ride_opt.sweep.preview import SENSOR_AXES

    assert SENSOR_AXES["sensor_latency_ms"][1:3] == limits.SENSOR_LATENCY_MS
    assert math.isfinite(hi)


@pytest.mark.parametrize("extra, flag", [
    (["--sensor-errors", "perfect"], "--sensor-errors"),
    (["--sensor-errors", "realistic", "--sensor-error", "dropout_pct=1e12"], "--sensor-error dropout_pct"),
    (["--sensor-errors", "realistic", "--sensor-error", "odometry_error_pct=-11"], "--sensor-error odometry_error_pct"),
    (["--sensor-errors", "realistic", "--sensor-error", "wheel_slip=1"], "--sensor-error wheel_slip"),
    (["--sensor-error", "dropout_pct=1"], "--sensor-error"),
])
def test_ride_sensor_error_flags_are_checked_before_work(extra, flag):
    r = subprocess.run([sys.executable, "-m", "ride_opt.cli", "ride", "--road", "gravel", "--controller", "preview_mpc",
                        "--preview", "road_sensor", "--duration", "5", *extra],
                       capture_output=True, text=True, check=False, timeout=120)
    assert r.returncode == 2 and flag in r.stderr and "Traceback" not in r.stderr, r.stderr
