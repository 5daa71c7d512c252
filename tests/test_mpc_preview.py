"""Tests of the long-preview weighted move-blocked MPC (preview_mpc) and the thesis weighted variant."""

import numpy as np
import pytest
from _mpc_presets import preset

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.accounting import solver_accounting
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration, weighted_rms
from ride_opt.control.mpc.problem import default_blocks
from ride_opt.control.registry import build_controller
from ride_opt.errors import ParameterError

RNG = np.random.default_rng(7)
W10 = RNG.normal(0.0, 1.5, 10)


@pytest.mark.parametrize("N", [1, 5, 10, 37, 50, 100])
def test_default_blocks_cover_the_horizon(N):
    b = default_blocks(N)
    assert sum(b) == N and b[0] == 1 and min(b) >= 1


@pytest.mark.parametrize("bad", [(1, 2), (0, 10), (5, 5.0)])
def test_bad_blocks_name_the_field(bad):
    with pytest.raises(ParameterError, match="blocks"):
        preset("preview_mpc", horizon=10, blocks=bad)


def test_registry_builds_both_variants():
    assert (build_controller("preview_mpc").name == "preview_mpc")
    t = build_controller("weighted_nmpc_thesis")
    assert (t.name == "weighted_nmpc_thesis") and t.problem.terminal_weight == 0.0 and t.horizon == 10


@pytest.mark.parametrize("x0", [(0.01, 0.1), (-0.02, 0.25)])
def test_unblocked_qp_equals_qp_mpc_and_both_solvers_agree(x0):
    # blocks of one step, no stroke penalty, bound inactive: the same Gauss-Newton QP as the
    # weighted QP-MPC (built by other code: per-row L1 slacks, numpy assembly, OSQP); DAQP and
    # OSQP on our QP must agree too.  Tolerance 1e-3 of the damping range: OSQP eps 1e-4 (relative)
    qp = preset("qp_mpc", horizon=10, weighted=True, terminal_weight=1.0,
                         osqp_settings={"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 20000})
    _sol = qp.solve(x0, W10)
    c_ref, ok = _sol.c, _sol.success
    assert ok
    for solver in ("daqp", "osqp"):
        ours = preset("preview_mpc", horizon=10, blocks=(1,) * 10, qp_solver=solver,
                                    osqp_settings={"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 20000})
        _sol = ours.solve(x0, W10)
        c, ok = _sol.c, _sol.success
        assert ok
        np.testing.assert_allclose(c, c_ref, atol=1e-3 * (1460.0 - 73.0))


def test_closed_loop_gravel_keeps_off_the_stops_and_beats_passive():
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 5.0, seed=2, dt=0.01)
    ctl = preset("preview_mpc")
    res = simulate_seat(ctl, w, 0.01)
    pas = simulate_seat(build_controller("passive"), w, 0.01)
    assert res.bump_stop_contacts == 0 and res.max_stroke < 0.075
    assert weighted_rms(res.seat_accel, 0.01)[0] < 0.8 * weighted_rms(pas.seat_accel, 0.01)[0]
    acc = solver_accounting(ctl.diagnostics())
    assert acc["solves"] == w.size and acc["safe_law"] == 0


def test_reset_filter_state_keeps_the_wk_state_at_zero():
    w = synthetic_seat_mount_acceleration("smooth_highway", 60.0, 0.5, seed=1, dt=0.01)
    carried, reset = preset("preview_mpc", horizon=20), preset("preview_mpc", horizon=20, filter_state="reset")
    simulate_seat(carried, w, 0.01)
    simulate_seat(reset, w, 0.01)
    assert np.all(reset._xa == 0.0) and np.any(carried._xa != 0.0)
