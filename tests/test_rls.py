"""RLS estimation of seat mass and stiffness (thesis §5.5, app. F, Table 5.2)."""

import numpy as np
import pytest

from ride_opt.analysis.seat_estimation import run_seat_estimation
from ride_opt.control.rls import RLSEstimator, estimate_seat
from ride_opt.excitation.noise import band_limited_noise
from ride_opt.control.skyhook import SkyhookController
from ride_opt.errors import ParameterError


def test_table_5_2_tolerances():
    # Table 5.2: mass 106.9 -> 106.3 kg (0.56 %), k 2500 -> 2456 N/m (1.76 %); claims: mass within 1 %,
    # stiffness within 2 %.  30 s at 200 Hz, damper at c_min, lambda = 0.98, P(0) = 1e4 I, SNR 50 dB.
    res = run_seat_estimation(seed=0)
    assert res.true_mass_kg == 106.9 and res.true_k_N_per_m == 2500.0
    assert abs(res.mass_error_pct) < 1.0
    assert abs(res.k_error_pct) < 2.0
    assert res.settings["bump_stop_contacts"] == 0
    assert res.theta.shape == (6000, 2)
    d = res.to_dict()
    assert d["settings"]["forgetting"] == 0.98 and d["settings"]["snr_kind"] == "db"
    # the estimate feeds the controllers (Fig. 5.18)
    sky = SkyhookController.from_estimate(res)
    assert sky.c_sky == pytest.approx(np.sqrt(2 * 106.9 * 2500), rel=0.015)


@pytest.mark.slow
def test_table_5_2_tolerances_over_seeds():
    # measured worst over seeds 0-9: 0.61 % (mass), 0.61 % (stiffness)
    for seed in range(10):
        res = run_seat_estimation(seed=seed)
        assert abs(res.mass_error_pct) < 1.0 and abs(res.k_error_pct) < 2.0


def test_noise_free_estimate_is_exact():
    # without noise and inside the linear range, eq. F.1 holds exactly -> errors at rounding level
    res = run_seat_estimation(snr=None, seed=4)
    assert abs(res.mass_error_pct) < 1e-6 and abs(res.k_error_pct) < 1e-6


def test_rls_estimator_recovers_linear_model():
    rng = np.random.default_rng(0)
    est = RLSEstimator(n_params=2, forgetting=1.0, p0=1e6)
    theta = np.array([3.0, -2.0])
    for _ in range(200):
        phi = rng.standard_normal(2)
        est.update(phi, phi @ theta)
    np.testing.assert_allclose(est.theta, theta, rtol=1e-6)


def test_band_limited_noise_rms_and_seed():
    x = band_limited_noise(10.0, 0.005, 0.5, 20.0, rms=0.7, seed=5)
    assert np.sqrt(np.mean(x * x)) == pytest.approx(0.7, rel=1e-12)
    np.testing.assert_array_equal(x, band_limited_noise(10.0, 0.005, 0.5, 20.0, rms=0.7, seed=5))


@pytest.mark.parametrize("kwargs, field", [
    ({"forgetting": 0.0}, "forgetting"),
    ({"forgetting": 1.01}, "forgetting"),
    ({"p0": -1.0}, "p0"),
])
def test_estimator_validation(kwargs, field):
    with pytest.raises(ParameterError) as e:
        RLSEstimator(**kwargs)
    assert e.value.field == field and "expected" in str(e.value)


def test_estimate_seat_validation():
    a = np.zeros(10)
    with pytest.raises(ParameterError) as e:
        estimate_seat(a, a, a, 73.0, dt=0.0)
    assert e.value.field == "dt"
    with pytest.raises(ParameterError) as e:
        estimate_seat(a, a, a, -73.0)
    assert e.value.field == "c_damper"
    with pytest.raises(ParameterError) as e:
        estimate_seat(a, a, a, 73.0, snr_kind="ratio")
    assert e.value.field == "snr_kind"
    with pytest.raises(ParameterError) as e:
        estimate_seat(a, a[:5], a, 73.0)
    assert e.value.field == "seat_accel/stroke/stroke_rate"
