"""Preview sources: road knowledge, validation, problem files and short closed-loop runs on the full truck."""

import numpy as np
import pytest
import scipy.signal

from ride_opt.bench.mpc_suite import load_problem
from ride_opt.control.preview.road import RoadKnowledge, RoadSensorSpec, random_walk_intensity
from ride_opt.control.preview.sources import PreviewSpec, prediction_errors
from ride_opt.errors import ParameterError, ProblemFileError


@pytest.mark.parametrize("window_m", [0.0, 0.25])
@pytest.mark.parametrize("chunk", [1, 7, 23])
def test_incremental_smoothing_equals_batch_filter(window_m, chunk):
    """Smoothing the buffer as readings arrive equals scipy's Savitzky-Golay filter of the whole record."""
    rng = np.random.default_rng(1)
    v = rng.standard_normal(1500)
    rk = RoadKnowledge(2.0, 0.02, 2000, window_m)
    for k in range(0, v.size, chunk):
        rk.append(v[k:k + chunk])
    if rk.window > 1:
        zs = scipy.signal.savgol_filter(v, rk.window, 2, mode="interp")
        sl = scipy.signal.savgol_filter(v, rk.window, 2, deriv=1, delta=0.02, mode="interp")
    else:
        zs, sl = v, np.gradient(v, 0.02)
    pos = 2.0 + 0.02 * np.array([0.0, 3.3, 700.5, 1490.2, 1499.0])
    z, s = rk.query(pos)
    grid = 2.0 + 0.02 * np.arange(v.size)
    assert np.allclose(z, np.interp(pos, grid, zs), atol=1e-12)
    assert np.allclose(s, np.interp(pos, grid, sl), atol=1e-10)
    # beyond the newest reading the road is held, slope 0
    z2, s2 = rk.query(np.array([rk.newest_m + 1.0]))
    assert z2[0] == pytest.approx(zs[-1]) and s2[0] == 0.0


def test_noise_gain_of_the_smoother_matches_monte_carlo():
    rk = RoadKnowledge(0.0, 0.02, 5000, 0.25)
    g0, _ = rk.noise_gains()
    rng = np.random.default_rng(2)
    v = rng.standard_normal(4000)
    rk.append(v)
    z, _ = rk.query(0.02 * np.arange(100, 3900))
    # independent computation: inside the data the smoother is the centred 13-point quadratic
    # Savitzky-Golay filter (scipy), to round-off
    h = scipy.signal.savgol_coeffs(13, 2)
    assert g0 == pytest.approx(np.sum(h**2), rel=1e-12)
    np.testing.assert_allclose(z, np.convolve(v, h[::-1], mode="same")[100:3900], rtol=0, atol=1e-12)
    # variance of the smoothed white noise = sum of squared coefficients, to the standard error of a
    # sample variance of N correlated Gaussian samples, g0 sqrt(2 sum_k rho_k^2 / N) (rho from h): 3 SE
    rho = np.correlate(h, h, mode="full") / np.sum(h**2)
    assert abs(np.var(z) - g0) <= 3 * g0 * np.sqrt(2 * np.sum(rho**2) / z.size)
    assert g0 < 0.3      # a 13-point quadratic window removes most of the noise


def test_random_walk_intensity_matches_the_psd():
    """q = 2 pi^2 C: the random walk's PSD q/(2 pi^2 n^2) equals C n^-2."""
    from ride_opt.excitation.psd import road_psd
    psd = road_psd("gravel")
    q = random_walk_intensity(psd, 1.0)
    n = 0.7
    assert q / (2 * np.pi**2 * n**2) == pytest.approx(psd.coefficient * n**-2.0)


def test_prediction_errors_statistics():
    a = np.sin(np.arange(300) * 0.1)
    pred = np.array([a[k:k + 5] if k + 5 <= 300 else np.full(5, np.nan) for k in range(300)]) + 0.1
    e = prediction_errors(pred, a, 10, 5)
    assert e["rms_m_s2"] == pytest.approx(0.1)
    assert e["samples"] == 300 - 5 + 1 - 10


@pytest.mark.parametrize("kw,field", [({"lookahead_m": 0.0}, "lookahead_m"), ({"noise_mm": -1}, "noise_mm"),
                                      ({"latency_ms": -5}, "latency_ms"), ({"rate_hz": 1.0}, "rate_hz")])
def test_sensor_spec_rejects_bad_values(kw, field):
    with pytest.raises(ParameterError) as ei:
        RoadSensorSpec(**kw)
    assert ei.value.field == field


def test_preview_spec_rejects_unknown_source():
    with pytest.raises(ParameterError) as ei:
        PreviewSpec("lidar")
    assert ei.value.field == "preview_source"


def test_problem_files_by_name_and_fields():
    p = load_problem("preview_road_sensor_gravel")
    assert p.truck_loop and p.road == "gravel" and p.preview_sources[:2] == ("oracle", "road_sensor")
    assert p.lookahead_m == 10.0 and p.sensor_noise_mm == 1.0
    s = load_problem("preview_road_sensor_smooth")
    assert s.road == "smooth_highway" and s.speed_mph == 60.0
    assert not load_problem("gravel_40mph_n10").truck_loop


def test_problem_file_errors(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('road = "gravel"\nspeed_mph = 40.0\nduration_s = 5.0\npreview_source = ["oracle", "lidar"]\n')
    with pytest.raises(ParameterError) as ei:
        load_problem(f)
    assert "preview_source" in ei.value.field
    f.write_text('road = "gravel"\nspeed_mph = 40.0\nduration_s = 5.0\npreview_source = "road_sensor"\n'
                 'lookahead_m = -2.0\n')
    with pytest.raises(ParameterError) as ei:
        load_problem(f)
    assert "lookahead_m" in ei.value.field
    with pytest.raises(ProblemFileError):
        load_problem("no_such_problem_name")


@pytest.mark.slow
def test_sources_in_closed_loop_rank_as_expected():
    """6 s on gravel, qp_mpc N = 10: a noise-free sensor 20 m ahead predicts far better than holding the
    measurement; the error budget's seat-assumption part (exact state and road) is the smallest."""
    from ride_opt.bench.preview_suite import run_preview_ride
    from ride_opt.params import load_truck

    truck = load_truck("baseline_rear_cab")
    kw = dict(road="gravel", speed_mph=40.0, duration_s=6.0, seed=4, horizon=10, weighted=False)
    rs = run_preview_ride(truck, "qp_mpc", PreviewSpec("road_sensor", RoadSensorSpec(lookahead_m=20.0, noise_mm=0.0)),
                          **kw)
    none = run_preview_ride(truck, "qp_mpc", PreviewSpec("none"), **kw)
    passive = run_preview_ride(truck, "passive", None, **kw)
    assert rs["prediction_rms_m_s2"] < 0.1 * none["prediction_rms_m_s2"]
    b = rs["error_budget_rms_m_s2"]
    assert b["seat_assumption"] <= b["exact_state"] + 1e-12 and b["seat_assumption"] <= rs["prediction_rms_m_s2"]
    assert rs["vertical_g"] < passive["vertical_g"]
    # no solver failure; the only safe-law steps are QPs OSQP left unconverged at its iteration limit
    # (ride_opt.control.mpc.fallback: such an iterate is never applied)
    assert rs["solver_failures"] == 0 and rs["safe_law"] <= rs["max_iter"]
    assert rs["failures"] == rs["solver_failures"] + rs["safe_law"]
