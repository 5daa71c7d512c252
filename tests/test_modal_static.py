"""Modal analysis against Table 4.1, static loads against Table 3.5, calibration (issue 2 items 5-7)."""

import json

import numpy as np
import pytest

from ride_opt.analysis import reference as thesis_data
from ride_opt.analysis.calibration import calibrate
from ride_opt.analysis.modal import modal_analysis
from ride_opt.analysis.static import static_loads
from ride_opt.cli import main
from ride_opt.params import load_truck

# Fit tolerances (ride_opt.analysis.calibration scales its residuals by them): 1.5 % on a frequency, 10 % on a
# damping ratio, 0.05 % on a static load.  The fit has 12 free values for 36 targets, so it cannot
# reach the printed precision (two decimals: up to 0.65 % at 0.77 Hz, 6 % at zeta = 0.008).
FREQUENCY_TOL_PCT = 1.5
DAMPING_TOL_PCT = 10.0
STATIC_TOL_PCT = 0.05


@pytest.fixture(scope="module")
def baseline_modes():
    return modal_analysis(load_truck()).comparison()


def test_fifteen_modes_each_matched_once(baseline_modes):
    assert len(baseline_modes) == 15
    res = modal_analysis(load_truck())
    assert sorted(res.thesis_match) == list(range(15))


def test_frequencies_within_1_5_percent_of_table_4_1(baseline_modes):
    for row in baseline_modes:
        assert abs(row["diff_pct"]) <= FREQUENCY_TOL_PCT, row


def test_frequencies_within_1_5_percent_by_frequency_alone():
    # the same bar with the modes assigned to Table 4.1 by log-frequency only (Hungarian), i.e.
    # without the Table A.7 shapes that match_thesis_modes also uses
    import scipy.optimize

    f = np.array([m.frequency_hz for m in modal_analysis(load_truck()).modes])
    ref = np.array([r[0] for r in thesis_data.TABLE_4_1])
    _, col = scipy.optimize.linear_sum_assignment(np.abs(np.log(f[None, :] / ref[:, None])))
    assert np.max(np.abs(f[col] / ref - 1)) * 100 <= FREQUENCY_TOL_PCT


def test_damping_ratios_within_10_percent_of_table_4_1(baseline_modes):
    for row in baseline_modes:
        assert abs(row["damping_diff_pct"]) <= DAMPING_TOL_PCT, row


def test_mode_13_follows_the_tractor_inertia_reading():
    # Mode 13 (tractor pitch about the fifth wheel, 1.36 Hz) with the literal uniform-frame coupling
    # M[z_t, theta_t] = 2080.65 kg m (B.12) moves by more than the fit tolerance: that coupling, not the
    # steer tyre, is what kept it 4 % high before.  Physical bound: the coupling puts the dynamic mass
    # centre 0.55 m behind the CG, which changes the pitch mode by ~m_t e^2 / I_t ~ 2.5 % of inertia
    # and more through the heave-pitch coupling; we ask only for > 1.5 %.
    P = load_truck()
    f0 = modal_analysis(P).matched()[12].frequency_hz
    f1 = modal_analysis(P.replace(tractor_inertia="uniform_frame")).matched()[12].frequency_hz
    assert abs(f1 / f0 - 1) * 100 > FREQUENCY_TOL_PCT


def test_mode_characters_match_table_a_7(baseline_modes):
    # the dominant d.o.f. of the well-separated modes is the one Table A.7 prints
    for k in (2, 3, 4, 5, 6, 7, 8, 10, 11, 12, 13, 15):
        row = baseline_modes[k - 1]
        assert row["dominant_dof"] == row["thesis_dominant_dof"], row


def test_mode_shape_normalisation():
    res = modal_analysis(load_truck())
    for mode in res.modes:
        k = int(np.argmax(mode.shape_magnitude))
        assert mode.shape_magnitude[k] == pytest.approx(1.0)
        assert mode.shape_phase_deg[k] == pytest.approx(0.0, abs=1e-9)


def test_printed_c_cf_damps_mode_2_heavily():
    # DESIGN.md reading: the printed 227000 N s/m makes the 54 Hz mode heavily damped
    res = modal_analysis(load_truck().replace(c_cf=227000.0))
    assert res.matched()[1].damping_ratio > 0.3


def test_static_loads_match_matlab_column_within_0_05_percent():
    for row in static_loads(load_truck()).comparison():
        assert abs(row["diff_pct"]) <= STATIC_TOL_PCT, row
    # and TruckSim within the thesis' own 1 %
    for row in static_loads(load_truck()).comparison(thesis_data.TABLE_3_5_TRUCKSIM):
        assert abs(row["diff_pct"]) < 1.0, row


def test_static_loads_balance_the_weight():
    P = load_truck()
    s = static_loads(P)
    total = (P.m_t + P.m_1 + P.m_2 + P.m_3 + P.m_s + P.m_c + P.m_e + P.m_tr + P.m_4 + P.m_5 + P.m_load) * 9.81
    assert sum(s.axle_loads_N) == pytest.approx(total, rel=1e-12)


def test_calibration_is_reproducible_and_produced_the_file_values():
    res = calibrate("baseline_rear_cab")
    P = load_truck()
    for name, value in res.values.items():
        # the file stores 6 significant digits (rel 5e-6); the fit stops at xtol ~1e-8 relative
        assert value == pytest.approx(getattr(P, name), rel=1e-4), name
    assert len(res.modes) == 15 and len(res.static) == 6
    # one tyre damping per tyre type
    assert res.values["ct_3"] == res.values["ct_2"] and res.values["ct_5"] == res.values["ct_4"]
    # the full-cab truck carries the baseline's calibration (Table 4.1 is the baseline truck)
    full = load_truck("full_cab")
    for name in res.values:
        assert getattr(full, name) == getattr(P, name), name


def test_cli_modes_json(capsys):
    assert main(["modes", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["modes"]) == 15
    assert set(out["modes"][0]) == {"frequency_hz", "damping_ratio", "dominant_dof"}


def test_cli_static_loads_json(capsys):
    assert main(["static-loads", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["axle_loads_N"]) == 5
    assert out["fifth_wheel_N"] == pytest.approx(90442.3, rel=1e-3)


def test_cli_bad_truck_is_one_line_error(capsys):
    assert main(["modes", "--truck", "nonexistent.toml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not exist" in err[0]
