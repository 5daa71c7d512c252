"""RLS estimation of seat mass and stiffness (thesis §5.5, app. F, Table 5.2)."""

import numpy as np
import pytest

from ride_opt.analysis.seat_estimation import run_seat_estimation
from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.control.base import DamperLimits, FixedDampingController
from ride_opt.control.rls import RLSEstimator, estimate_seat
from ride_opt.control.skyhook import SkyhookController
from ride_opt.errors import ParameterError
from ride_opt.excitation.noise import band_limited_noise
from ride_opt.models.seat import SeatParameters, bump_stop_force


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
    # the estimate feeds the controllers (Fig. 5.18): eq. 5.12 c_sky = sqrt(2 m k) of the estimates
    # (round-off), hence within (1 % + 2 %) / 2 = 1.5 % of the true seat's (first-order propagation
    # of the Table 5.2 claims through the square root)
    sky = SkyhookController.from_estimate(res)
    assert sky.c_sky == pytest.approx(np.sqrt(2 * res.mass_kg * res.k_N_per_m), rel=1e-12)
    assert sky.c_sky == pytest.approx(np.sqrt(2 * 106.9 * 2500), rel=(0.01 + 0.02) / 2)


@pytest.mark.slow
def test_table_5_2_tolerances_over_seeds():
    # §5.5's claims (mass within 1 %, stiffness within 2 %) must hold for every realisation, not
    # only seed 0 (worst over seeds 0-9 measured 0.61 % and 0.61 %)
    for seed in range(10):
        res = run_seat_estimation(seed=seed)
        assert abs(res.mass_error_pct) < 1.0 and abs(res.k_error_pct) < 2.0


def _seat_run(seed):
    """The Table 5.2 run of run_seat_estimation, rebuilt from the public pieces."""
    seat = SeatParameters(mass_kg=106.9)
    dt = 0.005
    base = band_limited_noise(30.0, dt, 0.5, 20.0, 0.3, seed)
    ctl = FixedDampingController(seat.c_min, limits=DamperLimits(c_min=seat.c_min, c_max=seat.c_max,
                                                                c_passive=seat.c_passive), dt=dt)
    return seat, dt, simulate_seat(ctl, base, dt, seat=seat)


def test_noise_free_estimate_is_the_weighted_least_squares_solution():
    seat, dt, run = _seat_run(4)
    n = run.stroke.size
    c = np.broadcast_to(np.asarray(run.damping, dtype=float), (n,))
    res = estimate_seat(run.seat_accel, run.stroke, run.stroke_rate, c, dt=dt, forgetting=0.98, p0=1e4, snr=None)
    # independent closed form of RLS with forgetting lambda and P(0) = p0 I (app. F): the minimiser of
    # sum_i lambda^(N-1-i) (y_i - phi_i theta)^2 + lambda^N |theta|^2 / p0, by a direct solve
    lam = 0.98
    phi = np.column_stack([run.seat_accel, run.stroke])
    y = -c * run.stroke_rate
    w = lam ** np.arange(n - 1, -1, -1, dtype=float)
    A = (phi * w[:, None]).T @ phi + lam**n / 1e4 * np.eye(2)
    theta = np.linalg.solve(A, (phi * w[:, None]).T @ y)
    est = np.array([res.mass_kg, res.k_N_per_m])
    # round-off of N recursive updates: N eps cond(phi) (cond computed here, ~160)
    cond = np.linalg.cond(phi * np.sqrt(w)[:, None])
    tol = n * np.finfo(float).eps * cond
    np.testing.assert_allclose(est, theta, rtol=tol)
    # against the truth: eq. 5.21 is linear, the simulated spring is not quite (the smooth bump stop
    # of Fig. B.2 leaves a force of ~1e-8 N inside +-7.5 cm): the residual of eq. 5.21 with the true
    # values is that force (round-off), and it moves the weighted least-squares solution by
    # phi_w^+ r_w (computed here); the estimate is the truth to that shift plus round-off
    truth = np.array([seat.mass_kg, seat.k_N_per_m])
    r = y - phi @ truth
    np.testing.assert_allclose(r, bump_stop_force(run.stroke, seat.bump_stop),
                               atol=64 * np.finfo(float).eps * np.abs(y).max())
    shift = np.linalg.lstsq(phi * np.sqrt(w)[:, None], r * np.sqrt(w), rcond=None)[0]
    assert np.all(np.abs(est - truth) <= np.abs(shift) + tol * np.abs(truth)), (est - truth, shift)


def test_rls_estimator_recovers_linear_model():
    rng = np.random.default_rng(0)
    est = RLSEstimator(n_params=2, forgetting=1.0, p0=1e6)
    theta = np.array([3.0, -2.0])
    phis = rng.standard_normal((200, 2))
    for phi in phis:
        est.update(phi, phi @ theta)
    # RLS with P(0) = p0 I and no forgetting is the ridge solution (Phi'Phi + I/p0)^-1 Phi'y
    # (app. F), computed directly; round-off of 200 updates: 200 eps cond(Phi)
    ridge = np.linalg.solve(phis.T @ phis + np.eye(2) / 1e6, phis.T @ (phis @ theta))
    np.testing.assert_allclose(est.theta, ridge, rtol=200 * np.finfo(float).eps * np.linalg.cond(phis))
    # the prior's bias (ridge - theta) is ~ |theta| / (p0 lambda_min(Phi'Phi)) ~ 1e-8: exact to that
    bias = np.abs(ridge - theta)
    np.testing.assert_allclose(est.theta, theta, atol=2 * bias.max())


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
