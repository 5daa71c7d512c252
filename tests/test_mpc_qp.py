"""Tests of the OSQP Gauss-Newton QP variant of the seat MPC."""

import numpy as np
import pytest
from _mpc_presets import preset

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration
from ride_opt.control import build_controller


def test_qp_converged_matches_nlp_on_mild_case():
    # Gauss-Newton fixed points are stationary points of the same least-squares NLP. Both solve in
    # the scaled damping u = (c - c_min)/(c_max - c_min); tolerance = the two solvers' stopping
    # tolerances in u (IPOPT tol 1e-6, ride_opt.control.mpc.ipopt.IPOPT_OPTIONS; OSQP eps_abs 1e-7 here) times the span
    # 1387 N s/m. (Measured: both at c_min = 73 N s/m in every step, difference 0.)
    from ride_opt.control.mpc.ipopt import IPOPT_OPTIONS

    x0, w = (0.01, 0.1), np.linspace(0.5, -0.3, 10)
    nlp = preset("nmpc", warm_start=False).solve(x0, w, c_prev=730.0)
    qp = preset("qp_mpc", sqp_iterations=8, osqp_settings={"eps_abs": 1e-7, "eps_rel": 1e-7})
    _sol = qp.solve(x0, w, c_prev=730.0)
    c_qp, ok = _sol.c, _sol.success
    assert ok and nlp.status == "Solve_Succeeded"
    span = qp.limits.c_max - qp.limits.c_min
    np.testing.assert_allclose(c_qp, nlp.c, rtol=0, atol=(IPOPT_OPTIONS["tol"] + 1e-7) * span)


def test_qp_closed_loop_close_to_nlp_on_smooth_road():
    w = synthetic_seat_mount_acceleration("smooth_highway", 60.0, 3.0, 1, 0.01)
    a = simulate_seat(preset("nmpc"), w, 0.01)
    b = simulate_seat(preset("qp_mpc"), w, 0.01)
    # one real-time GN iteration per step: the README promises the closed-loop cost of IPOPT "within ~1 %"
    # for qp_mpc (README, MPC with preview); this checks that promise, not a measured margin
    assert b.rms_accel == pytest.approx(a.rms_accel, rel=0.01)


def test_qp_update_path_never_sets_up_again(monkeypatch):
    ctl = build_controller("qp_mpc")
    assert ctl.solver.setup_calls == 1
    calls = []
    original = ctl.solver._osqp.setup
    monkeypatch.setattr(ctl.solver._osqp, "setup", lambda *a, **k: calls.append(1) or original(*a, **k))
    updates = []
    original_update = ctl.solver._osqp.update
    monkeypatch.setattr(ctl.solver._osqp, "update", lambda **k: updates.append(sorted(k)) or original_update(**k))
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 1.0, 2, 0.01)
    simulate_seat(ctl, w, 0.01)
    assert calls == [] and ctl.solver.setup_calls == 1
    assert len(updates) == w.size and updates[0] == ["Ax", "Px", "l", "q", "u"]


def test_qp_stroke_bound_on_aggressive_input():
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 6.0, 3, 0.01) * 1.3
    res = simulate_seat(preset("qp_mpc"), w, 0.01)
    assert res.bump_stop_contacts == 0
    # the safe law only where OSQP did not converge (one QP per step; such iterates are never applied),
    # a small fraction of the steps (31 of 600 measured, at OSQP's 1000-iteration limit)
    d = res.diagnostics
    unconverged = sum(n for s, n in d["statuses"].items() if s not in ("solved", "solved inaccurate"))
    assert d["safe_law"] == unconverged <= 0.1 * w.size


def test_qp_infeasible_state_does_not_crash():
    ctl = preset("qp_mpc")
    _sol = ctl.solve((0.09, 0.5), np.zeros(10))
    c, ok = _sol.c, _sol.success
    assert ok and c[0] == pytest.approx(1460.0, abs=5.0)
    assert ctl.fallbacks == 1


def test_weighted_qp_runs():
    ctl = preset("qp_mpc", weighted=True)
    w = synthetic_seat_mount_acceleration("smooth_highway", 60.0, 1.0, 1, 0.01)
    res = simulate_seat(ctl, w, 0.01)
    assert res.diagnostics["solves"] == w.size
