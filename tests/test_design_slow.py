"""Long design studies (marked slow; CI runs them): Table 4.3, gravel damping by time simulation, co-design."""

import numpy as np
import pytest

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def table43():
    from ride_opt.design.table43 import table_4_3

    return table_4_3(quick=True).to_dict()


def test_table_4_3_quick_and_targets(table43):
    d = table43
    assert len(d["rows"]) == 10
    for r in d["rows"]:
        assert set(r) >= {"configuration", "road", "total_g", "change_pct", "thesis_total_g",
                          "thesis_change_pct", "comfort_class"}
        if r["change_pct"] is None:
            continue
        # the thesis' printed improvement, sign turned (change % = 100 (x - base) / base, - = better)
        assert r["thesis_change_pct"] < 0
        assert r["change_pct"] < 0                                        # same direction as the thesis
    # best configuration as in the thesis on both roads
    for road in ("smooth_highway", "gravel"):
        assert d["ordering"][road]["ours"][0] == "full_cab_optimal_mounts"


@pytest.mark.xfail(strict=True, reason="Table 4.3 ranking: smooth highway, ours has the full cab (-15 %) before the "
                   "rear-cab optimal mounts (-9.7 %, capped by our 0.2-3 Hz share: tests/test_thesis_sensitivity.py::"
                   "test_rear_cab_change_sensitivity); gravel, the 10.5 Hz frame before the full cab (time domain, "
                   "seed means of the quick table)")
def test_table_4_3_ranking_matches_thesis(table43):
    for road in ("smooth_highway", "gravel"):
        assert table43["ordering"][road]["same"], table43["ordering"][road]


@pytest.mark.xfail(strict=True, reason="Table 4.3 magnitudes: ours smaller for the frame and the rear-cab mounts; "
                   "the blamed parameters (ds, cab springs, hinge damping, band method) do not reproduce them and the "
                   "band shares cap them (tests/test_thesis_sensitivity.py::test_frame_plates_sensitivity, "
                   "test_rear_cab_change_sensitivity); the tolerance is the thesis' print rounding (0.5 pp for "
                   "integers, 0.05 pp for 8.3) -- smooth highway exact")
def test_table_4_3_smooth_highway_magnitudes_match_thesis(table43):
    for r in table43["rows"]:
        if r["road"] == "smooth_highway" and r["change_pct"] is not None:
            assert abs(r["change_pct"] - r["thesis_change_pct"]) <= 0.5, r


def test_gravel_damping_time_domain_small_grid():
    from ride_opt.design.damping import damping_study

    s = damping_study(road="gravel", n=3, seeds=(0,), duration_s=30.0)
    assert s.method == "time"
    # the under-damped cab (2000 N s/m both ends, the lowest grid corner) rides worse than the interior
    assert s.grid.total_g[0, 0] > s.grid.total_g[1, 1]
    # the best grid point is the one nearest the thesis' optimum (13500 / 10800 N s/m, §4.3) -- derived
    # from the thesis and the grid, not from a run
    from ride_opt.design.damping import THESIS_OPTIMUM_N_S_PER_M as T

    near = [int(np.argmin(np.abs(s.grid.x - T["c_cf"]))), int(np.argmin(np.abs(s.grid.y - T["c_cr"])))]
    assert s.grid.best["index"] == near
    # and it is flagged as an optimum only if it beats the truck's own dampers
    assert s.optimum["is_optimum"] == (s.optimum["total_g"] <= s.nominal["total_g"])


def test_codesign_not_worse_than_sequential():
    from ride_opt.design.codesign import codesign

    r = codesign(n_starts=2)
    assert r.joint["total_g"] <= r.sequential["total_g"] * (1 + 1e-6)
    assert r.joint["rms_seat_stroke_m"] <= r.stroke_limit_m * (1 + 1e-5)  # IPOPT constraint tolerance
