"""Sensitivity runs behind every thesis miss that names a cause (ride_opt.study.sensitivity).

Each test here checks the claim an xfail reason in tests/test_design*.py or
tests/test_full_truck_controllers.py makes about its cause: over the stated range of the
blamed parameter (ranges and their sources: ride_opt.study.sensitivity.DESIGN_RANGES,
CONTROLLER_CANDIDATES) the thesis value is or is not reproduced, and where it is not, the
computation that locates the miss instead.  If the model changes so that a claim no longer
holds, the test fails and the xfail reason must be rewritten.
"""

import math

import numpy as np
import pytest

from ride_opt.study.common import NOT_CHECKED, print_rounding_pp, ref_pp, seeds_needed


# ------------------------------------------------------------------ the "not checked" rule (fast)
def test_ref_pp_row_whose_tolerance_covers_the_effect_is_not_checked() -> None:
    # gravel skyhook of the quick report: +-60 pp around the thesis' +14 % (change -14 would be "better")
    r = ref_pp(-5.0, 14.0, 60.0, scatter_pp=60.0, seeds=5)
    assert r["within_tolerance"] is None and r["check"] == NOT_CHECKED
    # closed form: n > (2 * 60 / (14 - 0.5))^2 = 79.0 -> 80 seeds
    assert r["seeds_needed"] == math.floor((2 * 60.0 / 13.5) ** 2) + 1 == 80
    # a tolerance narrower than the effect is a real check, both ways
    assert ref_pp(-10.0, -14.0, 2.0)["within_tolerance"] is False
    assert ref_pp(-13.0, -14.0, 2.0)["within_tolerance"] is True
    # gravel NMPC: +-23 pp around -0.03 % (rounding 0.005 pp): n > (2 * 20 / 0.025)^2 = 2.56e6 seeds
    assert ref_pp(0.0, -0.03, 23.0, scatter_pp=20.0)["seeds_needed"] == 2_560_001
    # an effect inside the print rounding (a printed 0 %: +-0.5 pp) can never be checked: no seed count
    assert ref_pp(0.3, 0.0, 0.6, scatter_pp=2.0)["seeds_needed"] is None


@pytest.mark.parametrize("scatter,effect", [(3.0, -8.0), (40.0, 14.0), (0.7, 45.0), (12.0, -36.0)])
def test_seeds_needed_is_the_smallest_sufficient_count(scatter: float, effect: float) -> None:
    r = print_rounding_pp(effect)
    n = seeds_needed(scatter, effect, r)
    # the tolerance of n seeds (rounding + two standard errors) is narrower than the effect ...
    assert r + 2 * scatter / math.sqrt(n) < abs(effect)
    # ... and of n - 1 seeds not (unless n is the 2-seed minimum)
    assert n == 2 or r + 2 * scatter / math.sqrt(n - 1) >= abs(effect)


# ------------------------------------------------------------------ design rows (frequency domain, exact)
@pytest.fixture(scope="module")
def design() -> object:
    from ride_opt.study.sensitivity import design_sensitivity

    return design_sensitivity()


@pytest.fixture(scope="module")
def trucks() -> object:
    from ride_opt.design.mounts import mounts_truck, optimize_mounts
    from ride_opt.params import load_truck

    b = load_truck("baseline_rear_cab")
    o = optimize_mounts("rear", truck=b, n_starts=1).optimum
    return b, mounts_truck(b, o["front_mount_m"], o["rear_mount_m"])


BLAMED_REAR = ("ds", "k_cr_scale", "c_cf", "method")


@pytest.mark.slow
def test_rear_cab_change_sensitivity(design: object, trucks: object) -> None:
    """Fig. 4.21: -24 % total / -39 % longitudinal.  No blamed parameter reproduces it; the band decomposition
    says why: our 0.2-3 Hz band, which the mounts barely change, caps the gain."""
    from ride_opt.study.sensitivity import band_decomposition

    for p in BLAMED_REAR:
        for q in ("rear_cab_total", "rear_cab_longitudinal"):
            s = design.sweep(p, q)
            assert not s.covers, s.verdict()          # tolerance: the thesis' integer print, +-0.5 pp
    d = band_decomposition(*trucks)
    # removing everything above 3 Hz and keeping the 0.2-3 Hz band would still miss the thesis:
    # the thesis' -24 % / -39 % need the variant to keep <= 58 % / 37 % of the mean square,
    # ours has 80 % / 67 % of it below 3 Hz
    for ch, th in (("total", -24.0), ("longitudinal", -39.0)):
        assert d.best_without_band(ch) > th + 0.5, (ch, d.best_without_band(ch))
        assert d.share(ch, 0) > d.needed_keep_share(ch, th)


@pytest.mark.slow
def test_full_cab_change_sensitivity(design: object) -> None:
    """§4.4.2: -17 % / -32 % against the nominal full cab: no blamed parameter reproduces both."""
    for p in ("ds", "full_cab_rate_scale", "method"):
        tot, lon = design.sweep(p, "full_opt_vs_nominal_total"), design.sweep(p, "full_opt_vs_nominal_longitudinal")
        both = [v for v, a, b in zip(tot.values, tot.ours, lon.ours)
                if abs(a - tot.thesis) <= 0.5 and abs(b - lon.thesis) <= 0.5]
        assert not both, (p, tot.verdict(), lon.verdict())
    # the full-cab rates alone leave the total gain against the nominal full cab at 8.5-9.2 %
    assert not design.sweep("full_cab_rate_scale", "full_opt_vs_nominal_total").covers


@pytest.mark.slow
def test_fig_4_18_sensitivity(design: object) -> None:
    """Fig. 4.18 (-18 % / -26 %): reproduced jointly only at ds = 1.56 m (range 0.5-1.5 m) with the full-cab
    rates 1.15x Table A.5; the longitudinal change does not depend on ds."""
    from ride_opt.study.sensitivity import fig_4_18_joint_fit

    lon = design.sweep("ds", "full_vs_baseline_longitudinal")
    assert max(lon.ours) - min(lon.ours) < 1e-6          # ds cancels from the ratio (round-off)
    assert not lon.covers
    fit = fig_4_18_joint_fit()
    assert fit.residual_pp < 0.05                         # solved to well within the print rounding
    assert not fit.within_ranges and fit.values[0] > 1.5  # ds beyond the stated plausible range


@pytest.mark.slow
def test_frame_plates_sensitivity(design: object) -> None:
    """Table 4.3 10.5 Hz frame: -13.5 % (0.045 vs 0.052 g).  No blamed parameter reproduces it; removing the
    whole 5-10 Hz seat response of the baseline would not either."""
    from ride_opt.design.frame import frame_variant
    from ride_opt.params import load_truck
    from ride_opt.study.sensitivity import band_decomposition

    for p in ("ds", "k_cr_scale", "c_cf", "method"):
        assert not design.sweep(p, "frame_plates_total").covers, design.sweep(p, "frame_plates_total").verdict()
    b = load_truck("baseline_rear_cab")
    d = band_decomposition(b, frame_variant(b, "plates", 10.5)[0])
    without_5_10 = 100 * (math.sqrt(1 - d.share("total", 2)) - 1)
    assert without_5_10 > 100 * (0.045 / 0.052 - 1) + 0.05, without_5_10


@pytest.mark.slow
def test_cab_mode_sensitivity(design: object) -> None:
    """§4.4.1 '1.8 Hz' at the optimum: only a rear spring that moves the nominal cab mode off Table 4.1's
    1.84 Hz reaches it; ds does not."""
    from dataclasses import replace

    from ride_opt.analysis.modal import modal_analysis
    from ride_opt.params import load_truck

    ds_modes = design.cab_mode_hz["ds"]
    assert min(ds_modes) > 1.8 + 0.05, ds_modes           # printed 1.8: +-0.05 Hz
    k = np.array(design.sweep("k_cr_scale", "rear_cab_total").values)
    f = np.array(design.cab_mode_hz["k_cr_scale"])
    scale = float(np.interp(1.8, f, k))                    # f rises with k_cr (monotone over the range)
    b = load_truck("baseline_rear_cab")
    nominal = modal_analysis(replace(b, k_cr=b.k_cr * scale)).matched()[10].frequency_hz
    assert abs(nominal - 1.84) > 0.005, (scale, nominal)   # Table 4.1 prints 1.84 Hz: +-0.005


# ------------------------------------------------------------------ smooth-highway controller magnitudes (§5.6.1)
def _single_run_band(c: object, controller: str, metric: str = "filtered") -> float:
    """Print rounding + two standard deviations of (thesis' one run - our seed mean): sd sqrt(1 + 1/n)."""
    return 0.5 + 2.0 * c.std(controller, metric) * math.sqrt(1.0 + 1.0 / len(c.seeds))


@pytest.fixture(scope="module")
def controller_diag() -> object:
    from ride_opt.study.sensitivity import controller_diagnosis

    # shrunk from the page's run (reference 10 seeds, every candidate): the same seeds give the same numbers
    return controller_diagnosis(reference_seeds=3, candidate_seeds=3,
                                candidates=("reference", "thesis road generator", "off state c = 0"))


@pytest.mark.slow
def test_smooth_highway_controller_diagnosis(controller_diag: object) -> None:
    """The three 'smooth highway' xfails of test_full_truck_controllers.py: the damper's off state.

    Eq. 5.16 demands c = 0 in the off state and eq. 5.17 clips to c_min only for positive demands; ours
    holds c_min = 73 N s/m there.  With the off state at 0 all three reach the thesis within one run's
    scatter (quadrant at the edge of it); the road generator and the metric do not.
    """
    from ride_opt.study.sensitivity import SMOOTH_THESIS

    ref, gen, off = (controller_diag.candidate(n) for n in ("reference", "thesis road generator", "off state c = 0"))
    for ctrl, (lo, hi) in SMOOTH_THESIS.items():
        m = ref.mean(ctrl)
        # our reference misses the thesis beyond our mean's own scatter (the xfails' condition) ...
        assert m + 0.5 + 2 * ref.std(ctrl) / math.sqrt(len(ref.seeds)) < lo, (ctrl, m)
        # ... by both metrics: the band method (the thesis', §3.3) moves it by < 1 pp
        assert abs(ref.mean(ctrl, "bands") - m) < 1.0
        # the thesis' own road generator lowers the gain (never towards the thesis)
        assert gen.mean(ctrl) < m
    for ctrl, (lo, hi) in SMOOTH_THESIS.items():
        # the thesis prints one run: its number is within one run's scatter of our off-state mean
        band = _single_run_band(off, ctrl)
        assert lo - band <= off.mean(ctrl) <= hi + band, (ctrl, off.mean(ctrl), band)


@pytest.mark.slow
def test_controller_diagnosis_on_the_page_is_the_codes(controller_diag: object) -> None:
    # the page's per-seed numbers (docs/thesis_comparison.json) are this code's: same seeds, same values
    import json
    from pathlib import Path

    page = json.loads((Path(__file__).resolve().parents[1] / "docs" / "thesis_comparison.json").read_text())
    committed = {c["name"]: c for c in page["smooth_road_diagnosis"]["candidates"]}
    for c in controller_diag.candidates:
        for ctrl, vals in c.filtered.items():
            got = committed[c.name]["per_seed"]["filtered"][ctrl][:len(vals)]
            np.testing.assert_allclose(vals, got, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_gravel_fuzzy_sensitivity() -> None:
    """§5.6.2 fuzzy +36 % on gravel: the xfail blamed our smoother Wong gravel.  No candidate's seed mean reaches
    the thesis; on the thesis' own, 1.56x rougher generator our seed mean moves away from it, but a single run
    there scatters so widely (bump-stop impacts) that the thesis' one run lies within that scatter."""
    from ride_opt.study.sensitivity import GRAVEL_FUZZY_THESIS, gravel_fuzzy_sensitivity

    g = gravel_fuzzy_sensitivity(seeds=5)
    for c in g.candidates:
        se = c.std("fuzzy") / math.sqrt(len(c.seeds))
        assert c.mean("fuzzy") + 2 * se < GRAVEL_FUZZY_THESIS - 0.5, (c.name, c.mean("fuzzy"), se)
    wong, gen = g.candidate("Wong gravel (FFT)"), g.candidate("thesis gravel generator")
    assert gen.mean("fuzzy") < wong.mean("fuzzy")
    assert abs(GRAVEL_FUZZY_THESIS - gen.mean("fuzzy")) <= _single_run_band(gen, "fuzzy")     # one run: anything
    assert abs(GRAVEL_FUZZY_THESIS - wong.mean("fuzzy")) > _single_run_band(wong, "fuzzy")    # on ours: a miss


# ------------------------------------------------------------------ Table A.7 mode shapes (test_held_out.py)
def test_table_a_7_sensitivity_to_the_calibrated_parameters() -> None:
    """The A.7 xfail blames the unpublished tyre, fifth-wheel and EI values.  Each of them moved by +-3 % (as far
    as Table 4.1 stays within its calibration tolerance: 1.5 % frequency, 10 % damping) moves no mode shape by
    more than 0.05, while the misses of modes 1, 4-7, 9 and 10 are 0.0999-0.52: a local change of the calibrated
    values does not close them."""
    from dataclasses import replace

    from ride_opt.analysis.calibration import CALIBRATED
    from ride_opt.analysis.modal import modal_analysis
    from ride_opt.analysis.reference import TABLE_A_7_MAGNITUDES
    from ride_opt.params import load_truck

    def deviation(t):
        r = modal_analysis(t)
        rows = [x for x in r.comparison() if x["mode"] != 12]          # the seat mode is matched to Table 4.1
        ok = max(abs(x["diff_pct"]) for x in rows) <= 1.5 and max(abs(x["damping_diff_pct"]) for x in rows) <= 10.0
        shapes = np.array([m.shape_magnitude for m in r.matched()])
        return ok, np.abs(shapes - np.array(TABLE_A_7_MAGNITUDES)).max(axis=1)

    base = load_truck()
    ok0, d0 = deviation(base)
    assert ok0
    large = [0, 3, 4, 5, 6, 8, 9]                                       # modes 1, 4-7, 9, 10
    assert d0[large].min() >= 0.095, d0                               # 0.0999 (mode 6) and up
    tried = 0
    for name in CALIBRATED:
        for s in (0.97, 1.03):
            ok, d = deviation(replace(base, **{name: getattr(base, name) * s}))
            if ok:
                tried += 1
                assert np.abs(d - d0).max() <= 0.05, (name, s, np.round(d - d0, 3))
    assert tried >= len(CALIBRATED)                                     # most changes keep Table 4.1
