"""LQG policies of thesis §5.1 / app. D: Riccati solution vs closed form, and the LQG seat controller."""

import math

import numpy as np
import pytest

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.control import PassiveController
from ride_opt.control.lqg import LQGController, lqg_policy, matched_weight
from ride_opt.errors import ParameterError
from ride_opt.models.seat import SeatParameters

# Why rtol 1e-8: scipy's CARE solver is a backward-stable Schur method; for these 2x2
# problems the Hamiltonian's eigenvalues are well separated from the imaginary axis
# (zeta = 0.707), so the forward error is a few hundred ulps.  Observed worst: 4e-11 at r = 1e-6.
RTOL = 1e-8


@pytest.mark.parametrize("policy", [1, 2])
@pytest.mark.parametrize("r", [1e-6, 1e-3, matched_weight(), 0.1, 1.0, 10.0])
def test_riccati_matches_closed_form(policy, r):
    res = lqg_policy(policy=policy, mass_kg=106.7, r=r)
    m = 106.7
    assert res.stiffness_numeric == pytest.approx(m * r ** -0.5, rel=RTOL)
    assert res.damping_numeric == pytest.approx(math.sqrt(2) * m * r ** -0.25, rel=RTOL)
    assert res.damping_ratio == pytest.approx(1 / math.sqrt(2), rel=RTOL)  # eq. D.22: 0.707
    assert res.natural_frequency_rad_s == pytest.approx(r ** -0.25, rel=RTOL)  # eq. "D.33"
    assert res.c_optimal == pytest.approx(res.damping_numeric, rel=RTOL)  # eq. 5.12 c = sqrt(2 m k)
    assert res.max_rel_diff < RTOL
    # Riccati matrix (eq. D.16 with D.13 corrected): B R^-1 B' = e2 e2' / r, so
    # p2 = sqrt(r), p3 = sqrt(2) r^(3/4), p1 = p2 p3 / r = sqrt(2) r^(1/4)
    P = res.P
    np.testing.assert_allclose(P, [[math.sqrt(2) * r ** 0.25, math.sqrt(r)],
                                   [math.sqrt(r), math.sqrt(2) * r ** 0.75]], rtol=RTOL)


def test_thesis_seat_default_policy_gives_installed_spring_and_730():
    for policy in (1, 2):
        res = lqg_policy(policy=policy)
        assert res.stiffness_numeric == pytest.approx(2500.0, rel=RTOL)
        assert res.damping_numeric == pytest.approx(math.sqrt(2 * 106.7 * 2500.0), rel=RTOL)
        assert res.damping_numeric == pytest.approx(730.41, abs=0.01)
        assert res.natural_frequency_hz == pytest.approx(0.7704, abs=1e-4)
        d = res.to_dict()
        assert d["state"] == (["z_rel", "v_abs"] if policy == 1 else ["z_rel", "v_rel"])


@pytest.mark.parametrize("k0", [500.0, 2500.0, 4000.0])
def test_cross_term_with_spring_in_plant_gives_same_total_law(k0):
    # a_s = -(k0 z + f)/m  ->  S = r C_a' D_a != 0; the total force law must not change
    base = lqg_policy(policy=2, r=0.01)
    res = lqg_policy(policy=2, r=0.01, plant_spring_N_per_m=k0)
    assert np.any(res.S != 0.0)
    assert res.stiffness_numeric == pytest.approx(base.stiffness_closed, rel=RTOL)
    assert res.damping_numeric == pytest.approx(base.damping_closed, rel=RTOL)


def test_policy_validation():
    with pytest.raises(ParameterError) as e:
        lqg_policy(policy=3)
    assert e.value.field == "policy"
    with pytest.raises(ParameterError) as e:
        lqg_policy(r=0.0)
    assert e.value.field == "r"
    with pytest.raises(ParameterError) as e:
        lqg_policy(plant_spring_N_per_m=-1.0)
    assert e.value.field == "plant_spring_N_per_m"


def test_lqg_controller_gains_blend_skyhook_and_passive():
    # spring gain = installed spring (matched r); damping on v_abs = sqrt(2mk); the gain on the
    # base velocity lies between 0 (skyhook, f_b -> inf) and -sqrt(2mk) (passive, f_b -> 0)
    c_opt = math.sqrt(2 * 106.7 * 2500.0)
    g = LQGController().force_gain
    assert g[0] == pytest.approx(2500.0, rel=1e-9) and g[1] == pytest.approx(c_opt, rel=1e-9)
    assert -c_opt < g[2] < 0.0


@pytest.mark.parametrize("f_b", [0.005, 0.1, 1.0, 2.5, 10.0, 200.0])
def test_lqg_base_velocity_gain_closed_form(f_b):
    # Riccati entries coupling the exogenous v_base' = -w_b v_base with (z_rel, v_abs), cost
    # z^2 + r a^2: the (1,3) and (2,3) equations give, with w_n = r^-1/4 and the 2x2 block of
    # eq. D.16 (p11 = sqrt2/w_n, p12 = 1/w_n^2, p22 = sqrt2 r^3/4),
    #   p23 = -(p11 + w_b p12) / (w_b^2 + w_b p22/r + p12/r),  gain = (m/r) p23
    #       = -m w_n^2 (w_b + sqrt2 w_n) / (w_b^2 + sqrt2 w_n w_b + w_n^2)
    # -> -sqrt(2 m k) (passive) as w_b -> 0 and 0 (skyhook) as w_b -> inf.  Tolerance RTOL (CARE
    # forward error, see top); measured worst 3e-11 at f_b = 200 Hz.
    m, k = 106.7, 2500.0
    wn, wb = math.sqrt(k / m), 2 * math.pi * f_b
    closed = -m * wn**2 * (wb + math.sqrt(2) * wn) / (wb**2 + math.sqrt(2) * wn * wb + wn**2)
    assert LQGController(f_b=f_b).force_gain[2] == pytest.approx(closed, rel=RTOL)


def test_lqg_controller_isolates_above_resonance():
    # 0.04 sin(5 w_n t) base: the LQG damper must cut the acceleration like skyhook does: closer to
    # the closed-form response of the softest constant damper (c_min) than to the passive one
    # (steady state |a_seat|/|a_base| = sqrt(1 + (2 zeta r)^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2))
    dt = 0.005
    wn = math.sqrt(2500 / 106.7)
    w = 5 * wn
    t = np.arange(0, 20, dt)
    acc = -0.04 * w * w * np.sin(w * t)
    out = {}
    for ctl in (PassiveController(dt=dt), LQGController(dt=dt)):
        run = simulate_seat(ctl, acc, dt, x0=(0.0, -0.04 * w))
        out[ctl.name] = float(np.sqrt(np.mean(run.seat_accel[t >= 10] ** 2)))
    seat = SeatParameters()

    def trans(c, r=5.0):
        zeta = c / (2 * math.sqrt(seat.k_N_per_m * seat.mass_kg))
        return math.hypot(1, 2 * zeta * r) / math.hypot(1 - r * r, 2 * zeta * r)

    base_rms = float(np.sqrt(np.mean(acc[t >= 10] ** 2)))
    # the simulator itself against the closed form: the base acceleration is held over each step
    # (zero-order hold: gain sinc(w dt / 2), 1 - (w dt)^2/24) and the RMS is over 10 s, not whole
    # periods (at most 1/(2 w T) on an RMS)
    tol = (w * dt) ** 2 / 24 + 1 / (2 * w * 10.0)
    assert out["passive"] == pytest.approx(trans(seat.c_passive) * base_rms, rel=tol)
    assert out["lqg"] < 0.5 * (trans(seat.c_min) + trans(seat.c_passive)) * base_rms
