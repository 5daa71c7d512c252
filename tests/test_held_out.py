"""Checks on thesis data the calibration was NOT fitted to.

``ride_opt.analysis.calibration`` fits tyres, fifth wheel and frame EIs to the 15 frequencies and damping
ratios of Table 4.1 and the loads of Table 3.5.  These tests compare the calibrated model with
two tables that play no part in the fit:

* Table 4.2, the baseline ride (weighted RMS seat acceleration) - the main held-out check;
* Table A.7, the mode-shape magnitudes (used only to pair modes with Table 4.1 rows, never as
  a residual).
"""

import numpy as np
import pytest

from ride_opt import comfort
from ride_opt.analysis import reference as thesis_data
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.units import mph
from ride_opt.analysis.modal import modal_analysis
from ride_opt.params import load_truck

RECORD_S = 120.0      # the thesis simulates 120 s of road (Table 5.4, "time to simulate 120 s")


def _vertical_with_scatter(road, speed_mph):
    """Our weighted vertical RMS (g) and the standard error (g) of a ``RECORD_S`` record's RMS.

    For a stationary Gaussian response with one-sided weighted PSD ``G(f)`` the mean square
    measured over ``T`` has variance ``(1/T) int G^2 df`` (Bendat & Piersol); the RMS's relative
    error is half the mean square's.  The thesis' number is one such realisation.
    """
    fr = ride_frequency_domain(load_truck(), road, mph(speed_mph))
    f = fr.f_hz
    G = comfort.weighting_gain("Wk", f) ** 2 * fr.psd_vertical
    ms = np.trapezoid(G, f)
    rel_se = 0.5 * np.sqrt(np.trapezoid(G ** 2, f) / RECORD_S) / ms
    az = fr.weighted_rms_g["vertical"]
    return az, rel_se * az


def _tolerance_g(se_g):
    # half a unit of the printed third decimal (0.0005 g) plus two standard errors of a 120-s record
    return 0.0005 + 2.0 * se_g


def test_table_4_2_smooth_highway_vertical_ride():
    ref = thesis_data.TABLE_4_2["smooth_highway"]
    az, se = _vertical_with_scatter("smooth_highway", ref["speed_mph"])
    assert abs(az - ref["vertical_g"]) <= _tolerance_g(se), (az, ref["vertical_g"], se)


@pytest.mark.xfail(strict=True, reason="Our gravel road is Wong's PSD (Table 3.2) exactly; the thesis generated its "
                   "gravel profile with its own generator (eq. 3.13-3.14, Table 3.3), which is 1.6x Wong's PSD at "
                   "40 mph. With Wong's PSD the vertical ride is ~11 % below Table 4.2's 0.074 g, outside the "
                   "scatter of a 120-s record (~4.7 % per standard error).")
def test_table_4_2_gravel_vertical_ride():
    ref = thesis_data.TABLE_4_2["gravel"]
    az, se = _vertical_with_scatter("gravel", ref["speed_mph"])
    assert abs(az - ref["vertical_g"]) <= _tolerance_g(se), (az, ref["vertical_g"], se)


@pytest.fixture(scope="module")
def a7_deviation():
    """``|ours - Table A.7|`` per mode (rows in Table 4.1 order), both normalised to a largest entry of 1."""
    res = modal_analysis(load_truck())
    ours = np.array([m.shape_magnitude for m in res.matched()])
    return np.abs(ours - np.array(thesis_data.TABLE_A_7_MAGNITUDES))


# Table A.7 prints magnitudes to two decimals: a printed entry stands for its value +/- 0.005.
A7_ROUNDING = 0.005


def test_table_a_7_seat_mode_shape_to_printed_precision(a7_deviation):
    # mode 12 (seat heave, 0.77 Hz): every one of the 15 entries within the rounding of the print
    assert np.max(a7_deviation[11]) <= A7_ROUNDING + 1e-12, a7_deviation[11]


@pytest.mark.xfail(strict=True, reason="Only the seat mode reproduces Table A.7 to its printed precision. The cab "
                   "pitch about the hinge (mode 11) and the tractor pitch (mode 13) come within 0.0075; the closely "
                   "spaced axle-hop pairs (modes 4-8) and the two beaming modes (9-10) share their motion differently "
                   "(deviations 0.04-0.27), and mode 1 (146.9 Hz out-of-phase frame heave) puts more of it in the "
                   "trailer beaming (0.52). The thesis' tyre, fifth-wheel and EI values are not published, so the "
                   "shapes of near-degenerate modes are not determined by Table 4.1's frequencies.")
def test_table_a_7_all_mode_shapes_to_printed_precision(a7_deviation):
    assert np.max(a7_deviation) <= A7_ROUNDING + 1e-12
