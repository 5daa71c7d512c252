"""Tests of the semi-active seat controllers (thesis §5.2-5.4, §5.10) and their filters."""

import math

import numpy as np
import pytest
import scipy.signal
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.control import DamperLimits, PassiveController, SeatMeasurement, build_controller
from ride_opt.control.filters import IIRFilter, IntegratingFilter, MovingRMS, SOSFilter, compare_to_integrator
from ride_opt.control.fuzzy import FuzzySwitchController, fuzzy_switch_output, shoulder_low
from ride_opt.control.lqg import LQGController
from ride_opt.control.quadrant import QuadrantController, quadrant_demand
from ride_opt.control.skyhook import C_SKY_DEFAULT, SkyhookController, optimal_damping, skyhook_demand
from ride_opt.errors import ParameterError
from ride_opt.models.seat import SeatParameters

NAMES = ("passive", "skyhook", "quadrant", "fuzzy", "lqg")
SEAT = SeatParameters()
WN = math.sqrt(SEAT.k_N_per_m / SEAT.mass_kg)  # 4.84 rad/s (0.77 Hz)


# --------------------------------------------------------------------- filters
def test_integrating_filter_matches_ideal_integrator_above_half_hertz():
    filt = IntegratingFilter(dt=0.01, f_c=0.1)
    f = np.array([0.5, 0.77, 1.0, 2.0, 3.0, 5.0])
    ana = compare_to_integrator(filt, f, digital=False)
    dig = compare_to_integrator(filt, f, digital=True)
    # analog prototype: 2nd-order Butterworth high-pass at 0.1 Hz times 1/s; at r = f/fc >= 5 the
    # gain is r^2/sqrt((r^2-1)^2 + 2 r^2) -> within 0.1 %, the lead atan(sqrt2 r/(r^2-1)) <= 16.42 deg
    np.testing.assert_allclose(ana.gain_ratio, 1.0, atol=1e-3)
    r = f / 0.1
    np.testing.assert_allclose(ana.phase_error_deg, np.degrees(np.arctan2(math.sqrt(2) * r, r * r - 1)), atol=1e-9)
    assert ana.phase_error_deg[0] < 16.5 and ana.phase_error_deg[-1] < 1.7
    assert np.all(np.diff(ana.phase_error_deg) < 0)  # lead decreases with frequency
    # digital (Tustin at 100 Hz): trapezoidal integrator is low by 1 - (wT/2)/tan(wT/2) = 0.8 % at 5 Hz,
    # with no added phase: 1 % and 0.1 deg of the analog prototype are the bounds
    np.testing.assert_allclose(dig.gain_ratio, 1.0, atol=1e-2)
    np.testing.assert_allclose(dig.phase_error_deg, ana.phase_error_deg, atol=0.1)
    assert dig.to_dict()["f_hz"][0] == 0.5


def test_integrating_filter_time_domain_and_no_drift():
    dt = 0.01
    t = np.arange(0, 40, dt)
    w = 2 * np.pi * 2.0
    filt = IntegratingFilter(dt=dt)
    v = filt.filter(np.cos(w * t) + 0.2)  # acceleration with a 0.2 m/s^2 offset
    ss = t > 30
    # velocity of cos(wt) is sin(wt)/w; the offset must not integrate into a ramp (DC gain 0)
    err = v[ss] - np.sin(w * t[ss]) / w
    # 2 Hz: gain 1 - 1e-4 and lead 4.05 deg = 0.0707 rad -> error 0.0707 / w; offset transient decayed
    assert np.max(np.abs(err)) < 0.075 / w
    assert abs(np.mean(v[ss])) < 1e-3


def test_iir_and_sos_stepping_match_scipy():
    rng = np.random.default_rng(1)
    x = rng.standard_normal(400)
    b, a = scipy.signal.butter(4, 0.2)
    np.testing.assert_allclose(IIRFilter(b, a).filter(x), scipy.signal.lfilter(b, a, x), rtol=0, atol=1e-12)
    sos = scipy.signal.butter(6, [0.05, 0.3], btype="bandpass", output="sos")
    np.testing.assert_allclose(SOSFilter(sos).filter(x), scipy.signal.sosfilt(sos, x), rtol=0, atol=1e-12)
    f = IIRFilter([2.0], [1.0])
    assert f.step(3.0) == 6.0


def test_moving_rms_equals_window_rms():
    rng = np.random.default_rng(2)
    x = rng.standard_normal(1000)
    m = MovingRMS(window_s=2.0, dt=0.01)
    out = np.array([m.step(v) for v in x])
    assert out[9] == pytest.approx(np.sqrt(np.mean(x[:10] ** 2)), rel=1e-12)
    for i in (199, 500, 999):
        assert out[i] == pytest.approx(np.sqrt(np.mean(x[i - 199:i + 1] ** 2)), rel=1e-9)


# ------------------------------------------------------------------ the laws
def test_skyhook_demand_cases():
    lim = DamperLimits()
    # same sign: c = c_sky v_abs / v_rel (eq. 5.15), clipped (eq. 5.17)
    assert skyhook_demand(0.1, 0.2, 730.0, lim.c_min, lim.c_max) == pytest.approx(365.0)
    assert skyhook_demand(0.3, 0.1, 730.0, lim.c_min, lim.c_max) == lim.c_max
    assert skyhook_demand(0.01, 0.2, 730.0, lim.c_min, lim.c_max) == lim.c_min
    # opposite sign (eq. 5.16): c_min; v_rel = 0 guarded
    assert skyhook_demand(-0.1, 0.2, 730.0, lim.c_min, lim.c_max) == lim.c_min
    assert skyhook_demand(0.1, 0.0, 730.0, lim.c_min, lim.c_max) == lim.c_min
    assert skyhook_demand(0.1, 1e-12, 730.0, lim.c_min, lim.c_max) == lim.c_max
    assert C_SKY_DEFAULT == pytest.approx(optimal_damping(106.7, 2500.0)) == pytest.approx(730.41, abs=0.01)


def test_quadrant_demand_cases():
    lim = DamperLimits()
    # spring and damper forces in the same direction (z v > 0): c_min (eq. 5.32, 5.36)
    assert quadrant_demand(0.02, 0.1, 2500.0, lim.c_min, lim.c_max) == lim.c_min
    # opposite (z v < 0): c = -k z / v (eq. 5.35) = 2500 * 0.02 / 0.1 = 500
    assert quadrant_demand(0.02, -0.1, 2500.0, lim.c_min, lim.c_max) == pytest.approx(500.0)
    assert quadrant_demand(-0.02, 0.01, 2500.0, lim.c_min, lim.c_max) == lim.c_max
    assert quadrant_demand(0.0, 0.0, 2500.0, lim.c_min, lim.c_max) == lim.c_min


def test_fuzzy_memberships_and_rules():
    assert shoulder_low(0.1, 0.315, 0.63) == 1.0 and shoulder_low(1.0, 0.315, 0.63) == 0.0
    assert shoulder_low(0.4725, 0.315, 0.63) == pytest.approx(0.5)
    # Table 5.1: output follows the stroke
    for acc in (0.1, 0.5, 2.0):
        assert fuzzy_switch_output(acc, 0.005) == 0.0
        assert fuzzy_switch_output(acc, 0.05) == 1.0
    # product AND with complementary memberships: lambda = High_stroke exactly
    assert fuzzy_switch_output(0.5, 0.025, t_norm="product") == pytest.approx(0.5)
    # min AND: with both inputs in transition, the surface is pulled towards 0.5
    # by hand: a = 0.4725 -> Low_acc = High_acc = 0.5; s = 0.022 -> Low_stroke = 0.8, High = 0.2;
    # min weights (0.5, 0.2, 0.5, 0.2) on outputs (0, 1, 0, 1): lambda = 0.4 / 1.4 = 2/7
    # (product AND would give High_stroke = 0.2); round-off of the breakpoint arithmetic only
    lam = fuzzy_switch_output(0.4725, 0.022)
    assert lam == pytest.approx(2.0 / 7.0, rel=1e-12)
    assert fuzzy_switch_output(2.0, 0.022) == pytest.approx(0.2)


def test_every_controller_builds_by_name_with_defaults():
    for name in NAMES:
        ctl = build_controller(name)
        c = ctl.step(SeatMeasurement(t=0.0, seat_accel=0.1, stroke=0.01, stroke_rate=0.05))
        assert ctl.limits.c_min <= c <= ctl.limits.c_max
        assert isinstance(ctl.diagnostics(), dict)


measurement = st.tuples(
    st.floats(-50.0, 50.0, allow_nan=False),      # seat acceleration, m/s^2
    st.floats(-0.1, 0.1, allow_nan=False),        # stroke, m
    st.floats(-2.0, 2.0, allow_nan=False),        # stroke rate, m/s
)


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seq=st.lists(measurement, min_size=1, max_size=60))
def test_property_damping_finite_and_within_limits(name, seq):
    ctl = build_controller(name, dt=0.01)
    ctl.reset()
    lim = ctl.limits
    for i, (a, z, v) in enumerate(seq):
        c = ctl.step(SeatMeasurement(t=0.01 * i, seat_accel=a, stroke=z, stroke_rate=v))
        assert math.isfinite(c)
        assert lim.c_min <= c <= lim.c_max


# The simulator applying the commanded damping and the damper removing energy are checked on the
# simulators' own records in tests/test_simulator_physics.py.


# ----------------------------------------------------- 1-d.o.f. checks (eq. 5.20)
DT = 0.005


def _sine_run(ctl, ratio, amplitude=0.04, duration=20.0, settle=10.0):
    """Base displacement ``amplitude sin(w t)`` (eq. 5.20), seat initially at rest in absolute terms."""
    w = ratio * WN
    t = np.arange(0.0, duration, DT)
    base_acc = -amplitude * w * w * np.sin(w * t)
    # z_s(0) = 0, z_s'(0) = 0 -> stroke rate starts at -z_base'(0) = -amplitude w
    run = simulate_seat(ctl, base_acc, DT, x0=(0.0, -amplitude * w))
    ss = t >= settle
    return {"acc_rms": float(np.sqrt(np.mean(run.seat_accel[ss] ** 2))),
            "base_acc_rms": float(np.sqrt(np.mean(base_acc[ss] ** 2))),
            "stroke_amp": float(np.max(np.abs(run.stroke[ss]))),
            "stroke_amp_rms": float(np.sqrt(2.0 * np.mean(run.stroke[ss] ** 2))), "run": run}


def transmissibility(c, ratio):
    """Closed-form steady state of the linear seat with a constant damper ``c`` under a sine base motion.

    Returns ``(|a_seat| / |a_base|, |stroke| / |z_base|)`` at ``ratio = w / w_n``:
    ``sqrt(1 + (2 zeta r)^2) / D`` and ``r^2 / D`` with ``D = sqrt((1 - r^2)^2 + (2 zeta r)^2)``.
    """
    zeta = c / (2.0 * math.sqrt(SEAT.k_N_per_m * SEAT.mass_kg))
    d = math.hypot(1.0 - ratio**2, 2.0 * zeta * ratio)
    return math.hypot(1.0, 2.0 * zeta * ratio) / d, ratio**2 / d


#: simulator vs closed form: the start-up transient has decayed by exp(-zeta w_n 10 s) < 1e-6 at the nominal
#: damping; what is left is the RK4 step (dt = 5 ms, 40+ steps per period) -- 1 %
SIM_TOL = 0.01


def test_passive_sine_response_matches_the_closed_form(sine_results):
    for ratio in (1.5, 2.0, 5.0):
        p = sine_results[("passive", ratio)]
        ta, tz = transmissibility(SEAT.c_passive, ratio)
        assert p["acc_rms"] == pytest.approx(ta * p["base_acc_rms"], rel=SIM_TOL)
        assert p["stroke_amp_rms"] == pytest.approx(tz * 0.04, rel=SIM_TOL)


@pytest.fixture(scope="module")
def sine_results():
    out = {}
    for ratio in (1.5, 2.0, 5.0):
        out[("passive", ratio)] = _sine_run(PassiveController(dt=DT), ratio)
    for ratio in (1.5, 5.0):
        out[("skyhook", ratio)] = _sine_run(SkyhookController(dt=DT), ratio)
    out[("quadrant", 2.0)] = _sine_run(QuadrantController(dt=DT), 2.0)
    return out


def test_skyhook_at_five_omega_n_much_lower_acceleration_comparable_stroke(sine_results):
    # Fig. 5.7 / §5.2: "much smaller" acceleration, "comparable" stroke.  At 5 w_n the absolute seat
    # velocity is small against the stroke rate, so the skyhook demand c_sky v_abs / v_rel sits near
    # c_min: the law behaves like the softest damper.  Bounds from the closed forms of the constant
    # dampers c_min, c_passive, c_max (not from a measured run):
    s = sine_results[("skyhook", 5.0)]
    a_min, z_min = transmissibility(SEAT.c_min, 5.0)
    a_nom, _ = transmissibility(SEAT.c_passive, 5.0)
    _, z_max = transmissibility(SEAT.c_max, 5.0)
    # "much smaller": closer to the c_min damper's acceleration than to the passive one's
    assert s["acc_rms"] < 0.5 * (a_min + a_nom) * s["base_acc_rms"]
    # "comparable": inside the stroke range of the damper's own constant settings (c_max ... c_min)
    assert z_max * 0.04 * (1 - SIM_TOL) <= s["stroke_amp_rms"] <= z_min * 0.04 * (1 + SIM_TOL)


def test_skyhook_near_resonance_stroke_exceeds_passive_and_base(sine_results):
    # Fig. 5.7 / §5.2: at 1.5 w_n the skyhook stroke exceeds the passive one and the base amplitude
    # (the thesis' statements, asserted as stated; the passive stroke itself is checked against its
    # closed form above)
    p, s = sine_results[("passive", 1.5)], sine_results[("skyhook", 1.5)]
    assert s["stroke_amp"] > p["stroke_amp"]
    assert s["stroke_amp"] > 0.04


def test_quadrant_at_two_omega_n_lower_acceleration_somewhat_larger_stroke(sine_results):
    # Fig. 5.36 / §5.10: lower acceleration, "somewhat greater" stroke; "somewhat": not beyond the
    # stroke of the softest constant damper (c_min, closed form) at this frequency.
    p, q = sine_results[("passive", 2.0)], sine_results[("quadrant", 2.0)]
    _, z_min = transmissibility(SEAT.c_min, 2.0)
    assert q["acc_rms"] < p["acc_rms"]
    assert p["stroke_amp_rms"] < q["stroke_amp_rms"] <= z_min * 0.04 * (1 + SIM_TOL)
    assert q["run"].bump_stop_contacts == 0


def test_quadrant_start_up_transient_reaches_bump_stops_when_seat_moves_with_base():
    # Finding (not in the thesis): started with the seat moving with the base (stroke rate 0 while
    # the base moves at 0.39 m/s), the quadrant law lets the mass coast and the start-up stroke
    # reaches ~3x the base amplitude, i.e. the bump stops at 4 cm excitation.
    w = 2.0 * WN
    t = np.arange(0.0, 5.0, DT)
    run = simulate_seat(QuadrantController(dt=DT), -0.01 * w * w * np.sin(w * t), DT, x0=(0.0, 0.0))
    assert run.max_stroke > 2.5 * 0.01


def test_fuzzy_small_excitation_is_skyhook_large_is_passive():
    # 1 cm at 5 w_n: stroke RMS ~0.7 cm < 1.5 cm -> lambda = 0 -> identical to skyhook
    fz = FuzzySwitchController(dt=DT)
    r_f = _sine_run(fz, 5.0, amplitude=0.01, duration=8.0, settle=4.0)
    assert fz.diagnostics()["mean_lambda"] == 0.0
    r_s = _sine_run(SkyhookController(dt=DT), 5.0, amplitude=0.01, duration=8.0, settle=4.0)
    np.testing.assert_allclose(r_f["run"].damping, r_s["run"].damping, rtol=0, atol=1e-9)
    # 4 cm at 1.5 w_n: stroke RMS 2.6 cm > 2.5 cm -> pseudo-passive (lambda -> 1), stroke as passive
    # (breakpoints 1.5/2.5 cm given explicitly: the defaults 2/3 cm were set on the full truck)
    fz = FuzzySwitchController(dt=DT, stroke_lo=0.015, stroke_hi=0.025)
    r_f = _sine_run(fz, 1.5)
    assert fz.diagnostics()["last_lambda"] > 0.9
    r_p = _sine_run(PassiveController(dt=DT), 1.5)
    assert r_f["stroke_amp"] < 1.05 * r_p["stroke_amp"]


def test_from_estimate_sets_gains():
    class Est:
        mass_kg = 100.0
        k_N_per_m = 2000.0

    c = math.sqrt(2 * 100.0 * 2000.0)
    assert SkyhookController.from_estimate(Est()).c_sky == pytest.approx(c)
    fz = FuzzySwitchController.from_estimate(Est(), weighting="none")
    assert fz.c_sky == pytest.approx(c) and fz.c_passive == pytest.approx(c)
    assert QuadrantController.from_estimate(Est()).k_spring == 2000.0
    lq = LQGController.from_estimate(Est())
    assert lq.force_gain[0] == pytest.approx(2000.0, rel=1e-9)


# ----------------------------------------------------------------- validation
@pytest.mark.parametrize("factory, field", [
    (lambda: SkyhookController(c_sky=-1.0), "c_sky"),
    (lambda: SkyhookController(dt=0.0), "dt"),
    (lambda: SkyhookController(f_c=-0.1), "f_c"),
    (lambda: QuadrantController(k_spring=-5.0), "k_spring"),
    (lambda: QuadrantController(dt=-0.01), "dt"),
    (lambda: FuzzySwitchController(stroke_lo=0.03, stroke_hi=0.02), "stroke_hi"),
    (lambda: FuzzySwitchController(accel_lo=-1.0), "accel_lo"),
    (lambda: FuzzySwitchController(t_norm="max"), "t_norm"),
    (lambda: FuzzySwitchController(c_passive=0.0), "c_passive"),
    (lambda: LQGController(mass_kg=0.0), "mass_kg"),
    (lambda: LQGController(r=-1.0), "r"),
    (lambda: IntegratingFilter(dt=0.01, f_c=30.0), "f_c"),
    (lambda: MovingRMS(window_s=0.0), "window_s"),
    (lambda: IIRFilter([1.0], [0.0, 1.0]), "a[0]"),
])
def test_validation_errors_name_field_value_and_allowed(factory, field):
    with pytest.raises(ParameterError) as exc:
        factory()
    assert exc.value.field == field
    assert field in str(exc.value) and "expected" in str(exc.value)
    assert exc.value.allowed
