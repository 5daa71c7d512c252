"""Tests of the controller timing comparison and the shared MPC solver accounting."""

import json

import numpy as np
import pytest
from _mpc_presets import preset

from ride_opt.analysis import reference as thesis_data
from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.accounting import solver_accounting
from ride_opt.bench.controller_timing import controller_rows, is_mpc, time_controllers
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration
from ride_opt.control.registry import available_controllers, controller_names


def test_rows_cover_every_registry_controller_and_mpc_at_two_horizons():
    rows = controller_rows()
    names = {n for n, _ in rows}
    assert names == set(available_controllers())
    assert {"passive", "skyhook", "quadrant", "fuzzy", "lqg", "nmpc", "weighted_nmpc", "qp_mpc"} <= names
    for n in controller_names():
        hs = [h for m, h in rows if m == n]
        if n in ("nmpc", "weighted_nmpc", "qp_mpc", "weighted_nmpc_thesis"):
            assert hs == [10, 50]          # default horizon (Table 5.3: 0.1 s) and N = 50
        elif is_mpc(n):
            assert 50 in hs and len(hs) == len(set(hs))
        else:
            assert hs == [None]


def test_time_controllers_counts_steps_and_scales_short_loops():
    res = time_controllers(names=["passive", "qp_mpc"], quick=True, step_duration_s=1.0, loop_duration_s=3.0)
    by = {(r.name, r.horizon): r for r in res.rows}
    assert set(by) == {("passive", None), ("qp_mpc", 10), ("qp_mpc", 50)}
    for r in res.rows:
        assert r.steps_timed == 100                       # 1 s at dt = 0.01 s, every step timed
        assert 0 < r.per_step_us_median <= r.per_step_us_p99 <= r.per_step_us_max
        assert r.closed_loop_scaled and r.closed_loop_measured_s == 3.0
        assert r.closed_loop_120s_wall_s == pytest.approx(40.0 * r.closed_loop_wall_measured_s)
    # one OSQP solve per control step (sqp_iterations = 1): 300 steps of the 3 s truck loop
    assert by[("qp_mpc", 10)].accounting["solves"] == 300
    assert by[("passive", None)].accounting is None
    assert by[("passive", None)].thesis_wall_s == thesis_data.TABLE_5_4["gravel"]["passive"][3] == 13.0
    assert by[("qp_mpc", 50)].thesis_wall_s is None
    assert "SCALED" in " ".join(res.notes)
    json.dumps(res.to_dict(), allow_nan=False)
    assert res.machine["cores"] >= 1 and "load_average_before" in res.machine


def test_accounting_maps_osqp_and_ipopt_statuses():
    qp = solver_accounting({"statuses": {"solved": 90, "solved inaccurate": 6, "maximum iterations reached": 3,
                                         "primal infeasible": 1}, "fallbacks": 4, "safe_law": 1})
    assert qp == {"solves": 100, "solved": 90, "acceptable": 0, "max_iter": 3, "infeasible": 1, "inaccurate": 6,
                  "other": 0, "soft": 4, "safe_law": 1}
    # IPOPT NMPC: 'fallbacks' are steps sent to the soft problem; those that ended on the safe law are not soft
    nl = solver_accounting({"statuses": {"Solve_Succeeded": 50, "Solved_To_Acceptable_Level": 2,
                                         "Maximum_Iterations_Exceeded": 3, "Restoration_Failed": 1},
                            "fallbacks": 3, "safe_law": 1, "precheck_infeasible": 0})
    assert (nl["solved"], nl["acceptable"], nl["max_iter"], nl["other"], nl["soft"], nl["safe_law"]) == (50, 2, 3, 1, 2, 1)
    assert solver_accounting({}) is None


def test_qp_mpc_inexact_solves_are_counted_not_hidden():
    # an OSQP iteration cap of 3 leaves most QPs at "maximum iterations reached": the QP-MPC applies
    # the safe law there, never the iterate (ride_opt.control.mpc.fallback), and the accounting must
    # show every one of them
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 1.0, seed=3, dt=0.01)
    ctl = preset("qp_mpc", horizon=10, osqp_settings={"max_iter": 3, "polishing": False})
    simulate_seat(ctl, w, 0.01)
    acc = solver_accounting(ctl.diagnostics())
    assert acc["solves"] == w.size
    assert acc["max_iter"] > 0
    assert acc["max_iter"] + acc["solved"] + acc["inaccurate"] + acc["infeasible"] + acc["other"] == w.size
    assert acc["max_iter"] == ctl.statuses.get("maximum iterations reached", 0)
    assert acc["safe_law"] == w.size - acc["solved"] - acc["inaccurate"]
    assert np.isfinite(acc["solves"])
