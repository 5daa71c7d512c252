"""Tests of the 1-d.o.f. seat model (thesis eq. 5.1, E.1-E.8, Fig. B.2)."""

import math

import numpy as np
import pytest
import scipy.linalg

from ride_opt.errors import ParameterError
from ride_opt.models.seat import (
    BumpStop,
    SeatParameters,
    bump_stop_force,
    discretize_zoh,
    seat_discrete_function,
    seat_discrete_model,
    seat_dynamics_function,
    seat_state_space,
)


def test_seat_natural_frequency_and_optimal_damping():
    seat = SeatParameters()
    # Table 4.1 / A.7: seat mode 0.77 Hz from k_s = 2500 N/m, m_s = 106.7 kg
    assert seat.natural_frequency_hz == pytest.approx(0.770, abs=5e-4)
    # §5.3: (2 k_s m_s)^0.5 = 730 N s/m
    assert seat.c_optimal == pytest.approx(730.0, rel=1e-3)


@pytest.mark.parametrize("c", [73.0, 730.0, 1460.0])
def test_symbolic_zoh_step_matches_scipy_expm(c):
    # independent computation: scipy.linalg.expm of the augmented matrix; tolerance is
    # round-off (the Taylor series is truncated below 1e-14)
    seat = SeatParameters()
    F = seat_discrete_function(seat, dt=0.01)
    m, k = seat.mass_kg, seat.k_N_per_m
    A = np.array([[0, 1, 0], [-k / m, -c / m, -1], [0, 0, 0]])
    E = scipy.linalg.expm(A * 0.01)
    x = np.array([0.012, -0.3])
    w = 0.7
    expected = E[:2, :2] @ x + E[:2, 2] * w
    got = np.array(F(x, c, w)).ravel()
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


def test_force_input_discretisation_matches_integration():
    # x' = A x + B u + Bw w with constant u, w over dt: compare ZOH with a fine RK4
    seat = SeatParameters()
    Ad, Bd, Bwd = seat_discrete_model(seat, dt=0.01)
    A, B, Bw = seat_state_space(seat)
    x = np.array([0.01, 0.1]); u = 30.0; w = -2.0
    h = 1e-4
    y = x.copy()
    f = lambda s: A @ s + (B * u).ravel() + (Bw * w).ravel()
    for _ in range(100):
        k1 = f(y); k2 = f(y + h / 2 * k1); k3 = f(y + h / 2 * k2); k4 = f(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(Ad @ x + (Bd * u).ravel() + (Bwd * w).ravel(), y, rtol=1e-10)


def test_bump_stop_is_zero_inside_and_stiff_outside():
    stop = BumpStop()
    assert abs(bump_stop_force(0.0, stop)) < 1e-12
    k, zl, d = stop.k_stop_N_per_m, stop.z_linear_m, stop.transition_m

    def softplus(x):  # d ln(1 + e^(x/d)), the smooth max(x, 0) of Fig. B.2's stop
        return d * math.log(1.0 + math.exp(x / d))

    def reference(z):
        return k * (softplus(z - zl) - softplus(-z - zl))

    # closed form of the curve (round-off only: a few ulps of the log1p/exp evaluation)
    for z in (0.06, 0.074, 0.075, 0.076, 0.085, -0.085, 0.1):
        assert bump_stop_force(z, stop) == pytest.approx(reference(z), rel=1e-12, abs=1e-12)
    # softplus bounds, 0 <= softplus(x) - max(x, 0) <= d e^(-|x|/d):
    # 1.5 cm inside the stop the force is at most k d e^(-7.5) = 0.11 N (k_s z = 150 N there)
    assert 0.0 < bump_stop_force(0.06, stop) <= k * d * math.exp(-0.015 / d) * (1 + 1e-12)
    # 1 cm beyond the stop it exceeds k * 1 cm = 1000 N by at most k d e^(-5) = 1.35 N
    # (+ k d e^(-80) from the far stop, negligible)
    for z, sign in ((0.085, 1.0), (-0.085, -1.0)):
        excess = sign * bump_stop_force(z, stop) - k * 0.01
        assert 0.0 < excess <= k * d * (math.exp(-0.01 / d) + math.exp(-0.16 / d)) * (1 + 1e-9)


def test_continuous_dynamics_function():
    f = seat_dynamics_function(SeatParameters(), nonlinear=False)
    xdot, a_s = f([0.01, 0.1], 730.0, 1.0)
    assert float(a_s) == pytest.approx(-(2500 * 0.01 + 730 * 0.1) / 106.7)
    assert float(xdot[1]) == pytest.approx(float(a_s) - 1.0)


def test_seat_validation_names_field():
    with pytest.raises(ParameterError, match="seat.mass_kg"):
        SeatParameters(mass_kg=-1.0)
    with pytest.raises(ParameterError, match="seat.c_min"):
        SeatParameters(c_min=2000.0)
    with pytest.raises(ParameterError, match="dt"):
        discretize_zoh(np.eye(2), np.ones((2, 1)), 0.0)
