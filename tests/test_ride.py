"""Frequency- and time-domain ride of the full truck (issue 3 items 3-6)."""

import json

import numpy as np
import pytest
from _tolerances import band_method_bound

from ride_opt.analysis import reference as thesis_data
from ride_opt.analysis.frequency import ride_frequency_domain, road_transfer
from ride_opt.analysis.simulate import simulate
from ride_opt.analysis.validation_bump import bump_run, stiffened_model
from ride_opt.cli import main
from ride_opt.errors import ParameterError
from ride_opt.models.truck import OUT, TruckModel
from ride_opt.units import mph


def test_transfer_function_matches_direct_solve(truck):
    # independent computation: (jwI - A)^-1 B by a dense complex solve at a few frequencies;
    # agreement to round-off of the eigen-decomposition (1e-8 relative)
    model = TruckModel(truck)
    A, B, Cy, Dy = model.state_space()
    f = np.array([0.5, 1.36, 6.9, 12.0, 40.0])
    H = road_transfer(model, f, ("seat_accel",), 26.8)
    tau = truck.axle_positions / 26.8
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        u = np.concatenate([np.exp(-1j * w * tau), 1j * w * np.exp(-1j * w * tau)])
        x = np.linalg.solve(1j * w * np.eye(30) - A, B @ u)
        direct = Cy[OUT["seat_accel"]] @ x + Dy[OUT["seat_accel"]] @ u
        assert H[0, k] == pytest.approx(direct, rel=1e-8)


def test_static_gain_of_seat_acceleration_is_zero(truck):
    # a constant road lift gives no acceleration: |H| -> 0 as f -> 0 (like w^2)
    H = road_transfer(truck, np.array([1e-3, 2e-3]), ("seat_accel",), 26.8)
    assert abs(H[0, 1] / H[0, 0]) == pytest.approx(4.0, rel=1e-2)


# Table 4.2's weighted RMS (all six rows, tolerance = print precision + the scatter of one 120-s record,
# misses as strict xfails with their computed cause) is checked in tests/test_held_out.py.


def test_gravel_comfort_class_matches_thesis(truck):
    r = ride_frequency_domain(truck, "gravel", mph(40))
    assert r.comfort_class == thesis_data.TABLE_4_2["gravel"]["comfort_class"]


def test_smooth_highway_comfort_class_is_a_known_miss(truck):
    # Measured miss (issue 3 note): our total is 0.044 g -> "a little uncomfortable"; the
    # thesis' 0.052 g is "fairly uncomfortable".  The fore-aft share is low at the printed seat
    # height ds = 1.0 m (DESIGN.md); at ds = 1.4 m the class would match.  Guard the numbers so a
    # change that moves them is seen.
    r = ride_frequency_domain(truck, "smooth_highway", mph(60))
    assert r.comfort_class == "a little uncomfortable"
    high = ride_frequency_domain(truck.replace(ds=1.4), "smooth_highway", mph(60))
    assert high.comfort_class == "fairly uncomfortable"


def test_band_and_continuous_weighting_agree(truck):
    # eq. 3.17 (W at band centres) vs the exact integral of |W|^2 S: the difference of the mean
    # squares is bounded by the variation of W^2 across each 1/3-octave band times the band's
    # mean square, plus the weighted mean square outside the bands (bound computed here)
    ra = ride_frequency_domain(truck, "gravel", mph(40), weighting_method="bands")
    rb = ride_frequency_domain(truck, "gravel", mph(40), weighting_method="continuous")
    a, b = ra.weighted_rms_m_s2, rb.weighted_rms_m_s2
    total = 0.0
    for k, spec, S, w in (("vertical", ra.bands_vertical, rb.psd_vertical, "Wk"),
                          ("longitudinal", ra.bands_longitudinal, rb.psd_longitudinal, "Wd")):
        bound = band_method_bound(spec, rb.f_hz, S, w)
        assert abs(a[k] ** 2 - b[k] ** 2) <= bound, k
        total += bound
    assert abs(a["total"] ** 2 - b["total"] ** 2) <= total      # eq. 3.18: the mean squares add


@pytest.mark.slow
def test_time_domain_agrees_with_frequency_domain(truck):
    # linear case (smooth highway, passive, no bump-stop contact): the time-domain weighted RMS
    # of 120 s runs against the exact frequency-domain value of the same estimator, i.e. the seat
    # PSD weighted with the digital filter the simulation applies (|H_d|^2 instead of |W|^2); the
    # mean over 8 seeds within 3.5 standard errors of it (Student t, 7 d.o.f., 1 % two-sided)
    import scipy.signal
    import scipy.stats

    from ride_opt import comfort

    fr = ride_frequency_domain(truck, "smooth_highway", mph(60), weighting_method="continuous")
    sims = [simulate(truck, "smooth_highway", mph(60), 120.0, seed=s) for s in range(8)]
    fs = sims[0].fs_hz
    f = fr.f_hz[fr.f_hz < fs / 2]
    expected = {}
    for k, S, w in (("vertical", fr.psd_vertical, "Wk"), ("longitudinal", fr.psd_longitudinal, "Wd")):
        hd = np.abs(scipy.signal.sosfreqz(comfort.digital_weighting_sos(w, fs), worN=f, fs=fs)[1])
        expected[k] = np.sqrt(np.trapezoid(hd**2 * S[:f.size], f))
    expected["total"] = np.hypot(expected["vertical"], expected["longitudinal"])
    t_crit = scipy.stats.t.ppf(0.995, len(sims) - 1)
    for k in ("vertical", "longitudinal", "total"):
        assert all(s.metrics["bump_stop_contacts"] == 0 for s in sims)
        d = np.array([s.metrics["weighted_rms_m_s2"][k] / expected[k] - 1 for s in sims])
        assert abs(d.mean()) <= t_crit * d.std(ddof=1) / np.sqrt(d.size), (k, d)


def test_simulation_is_reproducible_and_seeded(truck):
    a = simulate(truck, "gravel", mph(40), 10.0, seed=5)
    b = simulate(truck, "gravel", mph(40), 10.0, seed=5)
    c = simulate(truck, "gravel", mph(40), 10.0, seed=6)
    np.testing.assert_array_equal(a.outputs["seat_accel"], b.outputs["seat_accel"])
    assert not np.allclose(a.outputs["seat_accel"], c.outputs["seat_accel"])


def test_exact_discretisation_independent_of_substeps(truck):
    # without bump-stop contact and with the passive damper the scheme is exact for the
    # sampled road: 2 vs 8 sub-steps agree to the road-sampling error (< 1 % on the RMS)
    a = simulate(truck, "smooth_highway", mph(60), 20.0, seed=1, substeps=2)
    b = simulate(truck, "smooth_highway", mph(60), 20.0, seed=1, substeps=8)
    assert a.metrics["weighted_rms_m_s2"]["vertical"] == pytest.approx(
        b.metrics["weighted_rms_m_s2"]["vertical"], rel=0.01)


def test_bump_stops_engage_on_a_rough_road(truck):
    # ISO class E road at 40 mph drives the passive seat into its stops: contacts counted
    sim = simulate(truck, "iso_E", mph(40), 20.0, seed=0)
    assert sim.metrics["bump_stop_contacts"] > 0
    assert sim.metrics["max_seat_stroke_m"] > 0.075


def test_bad_simulation_input_names_the_field(truck):
    with pytest.raises(ParameterError, match="speed_m_s"):
        simulate(truck, "gravel", 0.0, 10.0)
    with pytest.raises(ParameterError, match="duration_s"):
        simulate(truck, "gravel", 10.0, 0.0)
    with pytest.raises(ParameterError, match="dt"):
        simulate(truck, "gravel", 10.0, 10.0, dt=0.5)


def test_stiffened_model_has_table_g1_frequencies(truck):
    # Table G.1: the listed mount values, and both frames' beaming natural frequency at 150 Hz, in the
    # sense of eq. C.1 (the frame as an Euler-Bernoulli beam). Checked independently of the model code:
    # the trailer by the closed form of C.1 for its exact pinned-free mode, (beta l)^2 / L^2 sqrt(EI/mu)
    # with the frequency equation's root found here by scipy; the tractor (mode continued over the
    # overhang behind the fifth wheel) by scipy quadrature of its Rayleigh quotient.
    import scipy.integrate
    import scipy.optimize

    from ride_opt.analysis.validation_bump import TABLE_G_1

    stiff = stiffened_model(truck)
    for key, value in TABLE_G_1.items():
        assert getattr(stiff, key) == value, key
    bl = scipy.optimize.brentq(lambda x: np.tan(x) - np.tanh(x), 3.5, 4.5, xtol=1e-14)
    mu_tr = (stiff.m_tr + stiff.m_load) / stiff.L_tr          # payload spread along the trailer
    f_tr = bl**2 / stiff.L_tr**2 * np.sqrt(stiff.EI_tr / mu_tr) / (2 * np.pi)
    assert f_tr == pytest.approx(150.0, rel=1e-6)              # Table G.1 prints 150 Hz
    l_pin = stiff.b_a1 + stiff.a + stiff.j
    s = (np.cos(bl) + np.cosh(bl)) / (np.sin(bl) + np.sinh(bl))
    beta = bl / l_pin
    X = lambda x: np.cos(beta * x) + np.cosh(beta * x) - s * (np.sin(beta * x) + np.sinh(beta * x))
    d2X = lambda x: beta**2 * (-np.cos(beta * x) + np.cosh(beta * x) - s * (-np.sin(beta * x) + np.sinh(beta * x)))
    num = stiff.EI_t * scipy.integrate.quad(lambda x: d2X(x) ** 2, 0.0, stiff.L_t)[0]
    den = stiff.m_t / stiff.L_t * scipy.integrate.quad(lambda x: X(x) ** 2, 0.0, stiff.L_t)[0]
    assert np.sqrt(num / den) / (2 * np.pi) == pytest.approx(150.0, rel=1e-6)
    # the unstiffened model fails this check: its beaming sits at ~7-8 Hz (Table 4.1 modes 9-10)
    assert truck.EI_tr < 0.01 * stiff.EI_tr and truck.EI_t < 0.01 * stiff.EI_t


def test_bump_response_is_causal_and_decays(truck):
    sim = bump_run(truck, duration_s=2.0)
    a = sim.outputs["seat_accel"]
    t = sim.t
    hit = 1.0 / 26.8224            # the front axle reaches the bump after 1 m
    assert np.max(np.abs(a[t < hit - 0.005])) < 1e-9
    assert np.max(np.abs(a)) > 0.05
    assert np.max(np.abs(a[t > 1.8])) < 0.2 * np.max(np.abs(a))


def test_cli_ride_json_keys(capsys):
    assert main(["ride", "--road", "smooth_highway", "--speed-mph", "60", "--duration", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["weighted_rms_g"]) == {"vertical", "longitudinal", "total"}
    for key in ("max_seat_stroke_m", "bump_stop_contacts", "comfort_class"):
        assert key in out


def test_cli_ride_bad_speed(capsys):
    assert main(["ride", "--speed-mph", "0"]) == 2
    assert "--speed-mph" in capsys.readouterr().err


def test_thesis_road_generator_is_rougher_on_gravel(truck):
    # Table 3.3's gravel A is 1.6x Wong's gravel PSD at 40 mph (road.py notes): the thesis'
    # own road gives a larger seat acceleration than the PSD-exact road (same seed)
    a = simulate(truck, "gravel", mph(40), 30.0, seed=2)
    b = simulate(truck, "gravel", mph(40), 30.0, seed=2, road_method="thesis")
    assert b.metrics["weighted_rms_g"]["vertical"] > 1.1 * a.metrics["weighted_rms_g"]["vertical"]
    assert b.parameters["road_method"] == "thesis"


def test_nmpc_in_the_full_truck_loop_with_recorded_preview(truck):
    # preview source (b): the seat MPC in closed loop in the 15-d.o.f. simulation; the preview is
    # the seat-mount acceleration of a passive run of the same road
    from ride_opt.control.registry import controller_for_truck

    sim = simulate(truck, "gravel", mph(40), 8.0, seed=1, controller=controller_for_truck("nmpc", truck))
    d = sim.controller["diagnostics"]
    assert d["solves"] == 800 and d["failures"] == 0
    assert sim.metrics["max_seat_stroke_m"] <= 0.0705          # the hard bound z_lim = 7 cm (+ sub-step overshoot)
    assert np.all((sim.damping >= 73.0) & (sim.damping <= 1460.0))
