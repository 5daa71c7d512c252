"""Seat controllers on the full 15-d.o.f. truck against the thesis (issue 4 item 5, §5.6, Tables 5.4/5.5).

Each run is a real 120 s simulation with the nonlinear seat (bump stops) and the controller
in the loop.  Targets and their tolerances are those of the issue; where a number is a
documented miss, the test asserts the measured band instead and says so.
"""

import numpy as np
import pytest

from ride_opt.study.common import change_pct, run_points, time_points

CONTROLLERS = ("passive", "skyhook", "fuzzy", "quadrant")
#: the two ensembles: the smooth highway never reaches the stops, three seeds give the seed scatter the
#: tolerance needs; bump-stop impacts make single gravel runs a rare-event statistic: 5 seeds
ENSEMBLES = {"smooth": ("smooth_highway", 60.0, range(3)), "gravel": ("gravel", 40.0, range(5))}


def _runs(ensembles, controllers, duration=120.0):
    """Per ensemble and controller: the seed mean and per-seed values; every run on one pool of 2 workers."""
    specs = [{"road": road, "speed_mph": speed, "duration_s": duration, "seed": s, "controller": c}
             for road, speed, seeds in ensembles.values() for c in controllers for s in seeds]
    res = run_points(time_points(specs), workers=2)
    out = {}
    for name, (road, speed, _) in ensembles.items():
        out[name] = {}
        for c in controllers:
            rs = [r for r in res if r["controller"] == c and r["road"] == road and r["speed_mph"] == speed]
            assert all(r["status"] == "ok" for r in rs), [r["error"] for r in rs]
            rs = sorted(rs, key=lambda r: r["seed"])
            per_seed = np.array([r["weighted_rms_vertical_g"] for r in rs])
            out[name][c] = {"vertical": float(np.mean(per_seed)), "vertical_per_seed": per_seed,
                            "total": np.mean([r["weighted_rms_total_g"] for r in rs]),
                            "contacts": [r["bump_stop_contacts"] for r in rs]}
    return out


def _paired_change_band(runs, controller):
    """Mean % change of ``controller`` against passive over the seeds and two standard errors of it.

    The thesis' percentages come from single runs; ours are means over seeds, whose own scatter
    (two standard errors of the per-seed paired change) plus the 0.5 pp print rounding is the
    tolerance a comparison with the thesis can honestly claim.
    """
    p = runs["passive"]["vertical_per_seed"]
    c = runs[controller]["vertical_per_seed"]
    change = 100.0 * (p - c) / p                       # + = better than passive
    se = float(np.std(change, ddof=1) / np.sqrt(len(change))) if len(change) > 1 else 0.0
    return float(np.mean(change)), 2.0 * se + 0.5


@pytest.fixture(scope="module")
def ensembles():
    # both ensembles in one pool: one start-up, and the longest runs of both spread over the two workers
    return _runs(ENSEMBLES, CONTROLLERS)


@pytest.fixture(scope="module")
def smooth(ensembles):
    return ensembles["smooth"]


@pytest.fixture(scope="module")
def gravel(ensembles):
    return ensembles["gravel"]


#: thesis §5.6.1 (Table 5.4/5.5 text): vertical improvement over passive on the smooth highway, % (+ = better);
#: skyhook is printed as 45-48 %
SMOOTH_THESIS = {"skyhook": (45.0, 48.0), "fuzzy": (45.0, 45.0), "quadrant": (42.0, 42.0)}


@pytest.mark.slow
def test_smooth_highway_controllers_better_than_passive_without_contacts(smooth):
    for c in SMOOTH_THESIS:
        imp, band = _paired_change_band(smooth, c)
        assert imp - band > 0.0, (c, imp, band)
    assert all(c == [0, 0, 0] for c in (smooth[k]["contacts"] for k in smooth))


def _smooth_magnitude(smooth, controller):
    # tolerance: two standard errors of the 3-seed paired change plus the print's 0.5 pp rounding
    imp, band = _paired_change_band(smooth, controller)
    lo, hi = SMOOTH_THESIS[controller]
    assert lo - band <= imp <= hi + band, (controller, imp, band)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="smooth highway skyhook: ours about 44.1 % better than passive, thesis 45-48 %, "
                   "0.3 pp beyond the 3-seed scatter + print rounding. Diagnosed (tests/test_thesis_sensitivity.py::"
                   "test_smooth_highway_controller_diagnosis): the damper's off state -- eq. 5.16 demands c = 0 and "
                   "eq. 5.17 clips to c_min only positive demands, ours holds c_min = 73 N s/m; with the off state "
                   "at 0 ours is 47.6 % (5 seeds, single-run sd 0.1 pp). Not the seed (10 seeds: 44.0 %, sd 0.3 pp), "
                   "the thesis' road generator (42.5 %), speed 50/70 mph (44.9 %), dt 0.005 s (44.6 %), the velocity "
                   "filter 0.05-0.3 Hz (44.5-41.2 %) or the band metric (44.1 %)")
def test_smooth_highway_skyhook_gain_matches_thesis(smooth):
    _smooth_magnitude(smooth, "skyhook")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="smooth highway fuzzy: ours about 41.6 % better than passive, thesis 45 %, "
                   "2.2 pp beyond the 3-seed scatter + print rounding. Diagnosed (tests/test_thesis_sensitivity.py::"
                   "test_smooth_highway_controller_diagnosis): the damper's off state (eq. 5.16-5.17: c = 0, ours "
                   "c_min = 73 N s/m); with it at 0 ours is 45.1 % (5 seeds, single-run sd 0.9 pp). Not the seed "
                   "(10 seeds: 42.3 %, sd 0.8 pp), the road generator (39.0 %), speed 50/70 mph (44.3/40.4 %), dt "
                   "0.005 s (41.9 %), the filter (42.2/37.7 %), the assumed stroke memberships at 0.03-0.04 m "
                   "(44.1 %: the switch tops out at our skyhook's 44.0 %) or the band metric (42.5 %)")
def test_smooth_highway_fuzzy_gain_matches_thesis(smooth):
    _smooth_magnitude(smooth, "fuzzy")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="smooth highway quadrant: ours about 38.7 % better than passive, thesis 42 %, "
                   "2.3 pp beyond the 3-seed scatter + print rounding. Diagnosed (tests/test_thesis_sensitivity.py::"
                   "test_smooth_highway_controller_diagnosis): the damper's off state (eq. 5.32 'no force', "
                   "eq. 5.17: c = 0, ours c_min = 73 N s/m); with it at 0 ours is 40.5 % (5 seeds, single-run sd "
                   "0.5 pp), within one run's scatter + print rounding (1.6 pp) of the thesis' single run. The "
                   "other candidates give 37.8-39.7 % (road generator, speed 50/70 mph, dt, bands) and the law's "
                   "spring rate 0.5x/2x lowers it (31.7/29.3 %)")
def test_smooth_highway_quadrant_gain_matches_thesis(smooth):
    _smooth_magnitude(smooth, "quadrant")


@pytest.mark.slow
def test_smooth_highway_ordering(smooth):
    v = {k: smooth[k]["vertical"] for k in smooth}
    assert v["skyhook"] < v["fuzzy"] < v["quadrant"] < v["passive"], v


@pytest.mark.slow
def test_gravel_fuzzy_better_than_passive_with_few_contacts(gravel):
    imp, band = _paired_change_band(gravel, "fuzzy")
    assert imp - band > 0.0, (imp, band)                     # better than passive beyond the seed scatter
    assert max(gravel["fuzzy"]["contacts"]) <= 5             # at most 5 hard contacts per run


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="thesis §5.6.2 fuzzy -36 % on gravel; ours about -15 %. Sensitivity "
                   "(tests/test_thesis_sensitivity.py::test_gravel_fuzzy_sensitivity, 5 seeds each): no candidate's "
                   "seed mean reaches it -- Wong gravel -14.7 %, the thesis' own generator (Table 3.3, 1.56x rougher "
                   "at 40 mph, the blamed cause) +20.9 % (worse), the damper off state at 0 -14.4 %, the unpublished "
                   "bump-stop curve soft/stiff -16.0/-5.4 %, the assumed stroke memberships -11.3/-11.3 %. On the "
                   "thesis' generator one 120 s run scatters by 40 pp (bump-stop impacts), so the thesis' single "
                   "run is within one run's scatter there but not on our road (sd 3.1 pp)")
def test_gravel_fuzzy_gain_matches_thesis(gravel):
    imp, band = _paired_change_band(gravel, "fuzzy")
    assert abs(imp - 36.0) <= band, (imp, band)


@pytest.mark.slow
def test_gravel_quadrant_is_by_far_the_worst(gravel):
    worse = change_pct(gravel["passive"]["vertical"], gravel["quadrant"]["vertical"])
    assert worse > 200.0, worse                              # vertical worse than passive by > 200 %
    assert gravel["quadrant"]["total"] > 0.25                # thesis: 0.53 g, "extremely uncomfortable"
    assert np.mean(gravel["quadrant"]["contacts"]) > 20      # many contacts


@pytest.mark.slow
def test_gravel_skyhook_reaches_the_stops_and_ordering(gravel):
    assert min(gravel["skyhook"]["contacts"]) > 0
    assert gravel["fuzzy"]["vertical"] < gravel["passive"]["vertical"] < gravel["quadrant"]["vertical"]
    imp, band = _paired_change_band(gravel, "skyhook")
    assert imp + band < 0.0, (imp, band)                     # thesis §5.6.2: skyhook worse than passive


@pytest.mark.slow
def test_gravel_skyhook_penalty_matches_thesis(gravel):
    # thesis §5.6.2: 14 % worse.  The bump-stop impacts make the per-seed change scatter widely, so
    # the honest tolerance (two standard errors over 5 seeds) is wide; where it is wider than the
    # 14 % effect itself the comparison is not made (skipped with the seeds it would need).
    imp, band = _paired_change_band(gravel, "skyhook")
    if band >= 14.0:
        # a band as wide as the effect cannot fail (ride_opt.study.common.NOT_CHECKED): say how many seeds it needs
        from ride_opt.study.common import NOT_CHECKED, seeds_needed

        per_seed_sd = (band - 0.5) / 2.0 * np.sqrt(len(ENSEMBLES["gravel"][2]))
        pytest.skip(f"{NOT_CHECKED}: ±{band:.1f} pp covers the thesis' 14 %; needs "
                    f"{seeds_needed(per_seed_sd, 14.0, 0.5)} seeds (per-seed sd {per_seed_sd:.1f} pp)")
    assert abs(imp - (-14.0)) <= band, (imp, band)
