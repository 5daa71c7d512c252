"""Checks on thesis data the calibration was NOT fitted to.

``ride_opt.analysis.calibration`` fits tyres, fifth wheel and frame EIs to the 15 frequencies and damping
ratios of Table 4.1 and the loads of Table 3.5.  These tests compare the calibrated model with
two tables that play no part in the fit:

* Table 4.2, the baseline ride (weighted RMS seat acceleration) - the main held-out check;
* Table A.7, the mode-shape magnitudes (used only to pair modes with Table 4.1 rows, never as
  a residual).
"""

from dataclasses import dataclass

import numpy as np
import pytest
from _tolerances import print_half_unit, record_rms_relative_se

from ride_opt import comfort
from ride_opt.analysis import reference as thesis_data
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.analysis.modal import modal_analysis
from ride_opt.excitation.profiles import THESIS_GENERATOR
from ride_opt.excitation.psd import road_psd
from ride_opt.params import load_truck
from ride_opt.units import mph

RECORD_S = 120.0      # §3.3: "The time duration of the simulation run was 120 seconds"
N_SE = 2.0            # standard errors of that one record allowed (two-sided ~95 %)
AXES = {"vertical": "Wk", "longitudinal": "Wd"}

# Measured misses of Table 4.2 (bands method, eq. 3.17, our calibrated baseline; tolerance = printed
# half unit + N_SE standard errors of a 120-s record).  Causes computed in the two tests below.
_FORE_AFT_CAUSE = ("Seat fore-aft is exactly ds * theta_c'' (truck.py output row), so ds or any level scales both roads "
                   "alike: ds = 1.37 m reproduces 0.042 g here but puts gravel at 0.121 g vs 0.099 g (+22 %). Ours "
                   "x/z = 0.98 at 60 mph vs 1.34 at 40 mph; the thesis prints 1.35 and 1.34: the miss is the speed "
                   "dependence of our cab pitch response, not the seat height or the road level "
                   "(test_table_4_2_fore_aft_miss_is_not_a_scale).")
_GRAVEL_CAUSE = ("All three gravel rows are low by one factor (thesis/ours 1.13, 1.13, 1.09): the road level. Our gravel "
                 "road is Wong's PSD (Table 3.2); the thesis' generator (eq. 3.13-3.14, Table 3.3) on the 0.125-Hz grid "
                 "that reproduces its smooth highway is 1.59x that PSD at 40 mph; a PSD 1.24x (amplitude 1.11), inside "
                 "[1, 1.59], reproduces all three rows (test_table_4_2_gravel_miss_is_one_road_level).")
TABLE_4_2_MISSES = {
    ("smooth_highway", "longitudinal"): "0.0306 g vs 0.042 g (-27 %), tolerance 7.5 %. " + _FORE_AFT_CAUSE,
    ("smooth_highway", "total"): ("0.0438 g vs 0.052 g (-16 %), tolerance 8.6 %: the fore-aft miss; with the thesis' "
                                  "0.042 g fore-aft our 0.0313 g vertical gives 0.0524 g. " + _FORE_AFT_CAUSE),
    ("gravel", "vertical"): "0.0657 g vs 0.074 g (-11 %), tolerance 10.0 %. " + _GRAVEL_CAUSE,
    ("gravel", "longitudinal"): "0.0880 g vs 0.099 g (-11 %), tolerance 5.9 %. " + _GRAVEL_CAUSE,
}


@dataclass(frozen=True)
class RideWithScatter:
    """Our weighted RMS (g, eq. 3.17 bands) and the relative standard error of one ``RECORD_S`` record."""

    rms_g: dict
    rel_se: dict


def _ride_with_scatter(road, speed_mph, truck=None):
    """Weighted RMS per axis and total, with the 120-s record's relative standard error of each.

    The thesis' number is one 120-s realisation (§3.3); its scatter is computed from our weighted
    PSD (:func:`_tolerances.record_rms_relative_se`).  Vertical and fore-aft come from one road and
    are fully coherent, so the total's mean square has the PSD ``G_x + G_z``.
    """
    fr = ride_frequency_domain(truck or load_truck(), road, mph(speed_mph))
    f = fr.f_hz
    G = {k: comfort.weighting_gain(w, f) ** 2 * S
         for (k, w), S in zip(AXES.items(), (fr.psd_vertical, fr.psd_longitudinal))}
    G["total"] = G["vertical"] + G["longitudinal"]
    return RideWithScatter(dict(fr.weighted_rms_g), {k: record_rms_relative_se(f, g, RECORD_S) for k, g in G.items()})


def _rel_tolerance(road, axis, rel_se):
    """Printed half unit of Table 4.2 (relative) plus ``N_SE`` standard errors of a 120-s record."""
    printed = thesis_data.TABLE_4_2[road][f"{axis}_g"]
    return print_half_unit(str(printed)) / printed + N_SE * rel_se


def _table_4_2_cases():
    for road in ("smooth_highway", "gravel"):
        for axis in ("vertical", "longitudinal", "total"):
            reason = TABLE_4_2_MISSES.get((road, axis))
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            yield pytest.param(road, axis, marks=marks, id=f"{road}-{axis}")


@pytest.fixture(scope="module")
def table_4_2_ride():
    return {road: _ride_with_scatter(road, thesis_data.TABLE_4_2[road]["speed_mph"])
            for road in ("smooth_highway", "gravel")}


@pytest.mark.parametrize("road,axis", list(_table_4_2_cases()))
def test_table_4_2_baseline_ride(table_4_2_ride, road, axis):
    r = table_4_2_ride[road]
    ref = thesis_data.TABLE_4_2[road][f"{axis}_g"]
    tol = _rel_tolerance(road, axis, r.rel_se[axis])
    assert abs(r.rms_g[axis] / ref - 1) <= tol, (r.rms_g[axis], ref, tol)


def test_record_scatter_formula_matches_monte_carlo():
    # the standard error used above, against 400 Gaussian 120-s records (random amplitudes and phases)
    # of a 1.3-Hz resonance; the sample s.d.'s own relative error is 1/sqrt(2 (n-1)) = 3.5 %: 3 of them
    fs, n_rec = 50.0, 400
    n = int(fs * RECORD_S)
    f = np.fft.rfftfreq(n, 1 / fs)
    G = 1.0 / ((1 - (f / 1.3) ** 2) ** 2 + (0.2 * f / 1.3) ** 2)
    rng = np.random.default_rng(0)
    c = (rng.standard_normal((n_rec, f.size)) + 1j * rng.standard_normal((n_rec, f.size))) * np.sqrt(G * fs * n / 4)
    c[:, 0] = 0.0
    rms = np.sqrt(np.mean(np.fft.irfft(c, n, axis=1) ** 2, axis=1))
    assert rms.std(ddof=1) / rms.mean() == pytest.approx(record_rms_relative_se(f, G, RECORD_S),
                                                           rel=3.0 / np.sqrt(2 * (n_rec - 1)))


def test_table_4_2_fore_aft_miss_is_not_a_scale(table_4_2_ride):
    # the seat fore-aft output is ds * theta_c'': exactly linear in ds
    truck = load_truck()
    smooth, gravel = table_4_2_ride["smooth_highway"], table_4_2_ride["gravel"]
    ds = truck.ds * thesis_data.TABLE_4_2["smooth_highway"]["longitudinal_g"] / smooth.rms_g["longitudinal"]
    high = _ride_with_scatter("gravel", 40.0, truck.replace(ds=ds))
    assert high.rms_g["longitudinal"] == pytest.approx(gravel.rms_g["longitudinal"] * ds / truck.ds, rel=1e-9)
    # that seat height, which reproduces the smooth-highway fore-aft, misses the gravel fore-aft
    ref = thesis_data.TABLE_4_2["gravel"]["longitudinal_g"]
    assert high.rms_g["longitudinal"] / ref - 1 > _rel_tolerance("gravel", "longitudinal", high.rel_se["longitudinal"])
    # fore-aft/vertical: the thesis' two ratios agree to their print precision, ours differ by more than
    # the two records' scatter (ratio of two RMS: relative s.e.s of the four added, conservatively)
    x_over_z = {road: thesis_data.TABLE_4_2[road]["longitudinal_g"] / thesis_data.TABLE_4_2[road]["vertical_g"]
                for road in ("smooth_highway", "gravel")}
    assert x_over_z["smooth_highway"] == pytest.approx(x_over_z["gravel"], rel=0.0005 / 0.031 + 0.0005 / 0.042
                                                       + 0.0005 / 0.074 + 0.0005 / 0.099)
    ours = {road: r.rms_g["longitudinal"] / r.rms_g["vertical"] for road, r in table_4_2_ride.items()}
    scatter = N_SE * sum(r.rel_se[k] for r in table_4_2_ride.values() for k in AXES)
    assert ours["gravel"] / ours["smooth_highway"] - 1 > scatter


def test_table_4_2_gravel_miss_is_one_road_level(table_4_2_ride):
    # one amplitude factor k (geometric mean of thesis/ours over the three rows) puts every gravel row
    # inside its tolerance, and k^2 lies between Wong's PSD (1) and the thesis generator's level
    r = table_4_2_ride["gravel"]
    ref = thesis_data.TABLE_4_2["gravel"]
    ratios = {k: ref[f"{k}_g"] / r.rms_g[k] for k in ("vertical", "longitudinal", "total")}
    k = float(np.exp(np.mean(np.log(list(ratios.values())))))
    for axis in ratios:
        assert abs(k * r.rms_g[axis] / ref[f"{axis}_g"] - 1) <= _rel_tolerance("gravel", axis, r.rel_se[axis]), axis
    # eq. 3.13-3.14: the one-sided PSD of the sum of sines is (A f^Q)^2 / ((2 pi f)^2 2 df), on the grid
    # df = 0.125 Hz with which Table 3.3's smooth-highway A reproduces Wong's smooth highway (profiles.py)
    A, Q, v, _ = THESIS_GENERATOR["gravel"]
    f = np.geomspace(1.0, 50.0, 200)
    level = (A * f ** Q) ** 2 / ((2 * np.pi * f) ** 2 * 2 * 0.125) / road_psd("gravel").temporal_psd(f, v)
    assert 1.0 < k ** 2 < float(np.min(level))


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
                   "trailer beaming (0.52). The thesis' tyre, fifth-wheel and EI values are not published; moving "
                   "each by +-3 % within Table 4.1's tolerance shifts no shape by more than 0.04 "
                   "(tests/test_thesis_sensitivity.py::test_table_a_7_sensitivity_to_the_calibrated_parameters), "
                   "so no local change of the calibration closes the 0.10-0.52 misses: the thesis' values must "
                   "differ by more than a local change (a different calibration), or its coupling of these modes does")
def test_table_a_7_all_mode_shapes_to_printed_precision(a7_deviation):
    assert np.max(a7_deviation) <= A7_ROUNDING + 1e-12
