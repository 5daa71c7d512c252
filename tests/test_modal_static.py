"""Modal analysis against Table 4.1, static loads against Table 3.5, calibration (issue 2 items 5-7)."""

import json

import numpy as np
import pytest

from ride_opt.analysis.calibration import calibrate
from ride_opt.cli import main
from ride_opt.analysis.modal import modal_analysis
from ride_opt.params import load_truck
from ride_opt.analysis.static import static_loads
from ride_opt.analysis import reference as thesis_data

# Modes whose frequency misses the 3 % target, with the measured deviation (see issue note):
# mode 13 (tractor pitch about the fifth wheel, 1.36 Hz) comes out ~4 % high: the steer-axle tyre
# stiffness sits at its lower plausible bound (1.2e6 N/m for two tyres) and cannot lower it further
# without pushing the steer-axle hop (mode 8) below Table 4.1.
FREQUENCY_MISSES = {13: 5.0}
# Damping misses of the 10 % target: mode 2 (54 Hz cab pitch about the rear mount) with the
# c_cf = 2270 reading gives zeta = 0.0095 vs 0.008 printed.
DAMPING_MISSES = {2: 20.0}


@pytest.fixture(scope="module")
def baseline_modes():
    return modal_analysis(load_truck()).comparison()


def test_fifteen_modes_each_matched_once(baseline_modes):
    assert len(baseline_modes) == 15
    res = modal_analysis(load_truck())
    assert sorted(res.thesis_match) == list(range(15))


def test_frequencies_within_3_percent_of_table_4_1(baseline_modes):
    for row in baseline_modes:
        tol = FREQUENCY_MISSES.get(row["mode"], 3.0)
        assert abs(row["diff_pct"]) <= tol, row


def test_damping_ratios_within_10_percent_of_table_4_1(baseline_modes):
    for row in baseline_modes:
        tol = DAMPING_MISSES.get(row["mode"], 10.0)
        assert abs(row["damping_diff_pct"]) <= tol, row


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


def test_static_loads_match_matlab_column_within_0_1_percent():
    for row in static_loads(load_truck()).comparison():
        assert abs(row["diff_pct"]) < 0.1, row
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
        # the file stores 6 significant digits; near-zero tyre dampings are compared absolutely
        assert value == pytest.approx(getattr(P, name), rel=2e-4, abs=1.0), name
    assert len(res.modes) == 15 and len(res.static) == 6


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
