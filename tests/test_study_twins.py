"""The study's shared runs, the IPOPT presets' solver twins and their cross-check (ride_opt.study.runs/crosscheck)."""

import numpy as np
import pytest

from ride_opt.control.registry import controller_names, solver_twin
from ride_opt.params import load_truck
from ride_opt.study import crosscheck, runs
from ride_opt.study.common import time_points
from ride_opt.study.pipeline import collect_failures
from ride_opt.study.report_control import crosscheck_section


def _points(controllers, seeds=(0,), duration_s=3.0, road="gravel"):
    return time_points([{"road": road, "speed_mph": 40.0, "duration_s": duration_s, "seed": s, "controller": c}
                        for c in controllers for s in seeds])


def test_run_as_follows_the_registry_twins():
    # every registry controller: simulated by solver_twin's controller and overrides where it has one, else itself
    for name in controller_names():
        how, twin = runs.run_as(name), solver_twin(name)
        if twin is None:
            assert (how.run_controller, how.options, how.solver) == (name, {}, "own")
        else:
            assert (how.run_controller, how.options) == twin and how.solver.startswith(f"sqp twin ({twin[0]}")
        assert runs.run_as(name, twins=False).run_controller == name


def test_one_simulation_per_distinct_point_and_rows_keep_their_own_names(monkeypatch):
    calls = []

    def fake_run_points(points, workers=None, progress=None, label="runs"):
        calls.extend(points)
        return [dict(p.axes(), status="ok", weighted_rms_vertical_g=float(p.seed + 1), details={}) for p in points]

    monkeypatch.setattr("ride_opt.study.common.run_points", fake_run_points)
    twinned = crosscheck.twinned_controllers()
    assert twinned, "the registry has IPOPT presets with twins"
    twin_names = {solver_twin(n)[0] for n in twinned}
    pts = _points(["passive"] + twinned + sorted(twin_names), seeds=(0, 1))
    cache = runs.RunCache()
    rows = runs.run_shared(pts, cache)
    # the presets whose twin needs no overrides share the twin's own simulation
    distinct = {(p.controller, tuple(sorted((p.controller_options or {}).items())), p.seed) for p in calls}
    assert len(calls) == len(distinct)
    no_override = [n for n in twinned if not solver_twin(n)[1]]
    assert len(calls) == len(pts) - 2 * len(no_override)
    assert [r["controller"] for r in rows] == [p.controller for p in pts]
    assert [r["key"] for r in rows] == [p.key for p in pts]
    for r in rows:
        assert r["solver"] == runs.run_as(r["controller"]).solver
    # a second stage asking for the same simulations runs nothing
    n = len(calls)
    again = runs.run_shared(_points(twinned, seeds=(1,)), cache)
    assert len(calls) == n and cache.n_reused >= len(again)


def test_crosscheck_tolerance_from_the_solver_tolerances():
    from ride_opt.control.mpc.ipopt import IPOPT_OPTIONS
    from ride_opt.control.mpc.sqp_step import SQPSettings

    seat = load_truck("baseline_rear_cab").seat
    tol, rule = crosscheck.crosscheck_tolerance(seat)
    du = IPOPT_OPTIONS["acceptable_tol"] + SQPSettings().acceptable_tol
    assert tol == pytest.approx(du * (seat.c_max - seat.c_min) / seat.c_min, rel=1e-12)
    assert "acceptable_tol" in rule


def _fake_rows(monkeypatch, ipopt_g, twin_g, ipopt_failures=0):
    def fake_run_shared(points, cache=None, workers=None, progress=None, label="runs", twins=True):
        out = []
        for p in points:
            g = twin_g if twins else ipopt_g
            out.append(dict(p.axes(), status="ok", weighted_rms_vertical_g=g, cpu_s=1.0, wall_s=1.0,
                            solver=runs.run_as(p.controller, twins).solver,
                            diagnostics={"solves": 300, "failures": 0 if twins else ipopt_failures}))
        return out

    monkeypatch.setattr(runs, "run_shared", fake_run_shared)


@pytest.mark.parametrize("rel, failures, ok", [(1e-4, 0, True), (5e-3, 0, False), (0.0, 2, False)])
def test_crosscheck_fails_beyond_the_tolerance_or_on_failed_steps(monkeypatch, rel, failures, ok):
    seat = load_truck("baseline_rear_cab").seat
    _fake_rows(monkeypatch, 0.05, 0.05 * (1 + rel), failures)
    res = crosscheck.solver_crosscheck(_points(crosscheck.twinned_controllers()), seat)
    assert res["status"] == ("ok" if ok else "failed")
    assert len(res["rows"]) == len(crosscheck.twinned_controllers())
    assert all(r["within_tolerance"] is ok for r in res["rows"])
    text = "\n".join(crosscheck_section(res))
    assert ("FAILED" in text) is (not ok)
    failures_found = collect_failures({"controllers": {"solver_crosscheck": res}})
    assert bool(failures_found) is (not ok)
    if not ok:
        assert failures_found[0]["where"] == "controllers.solver_crosscheck"


def test_compiled_truck_stepper_gives_the_virtual_machine_numbers(monkeypatch):
    # the compiled step (ride_opt.analysis.simulate.compiled_step) is the same arithmetic: identical histories
    from ride_opt.analysis import simulate as sim_mod
    from ride_opt.control.registry import controller_for_truck
    from ride_opt.models.seat import BumpStop

    if sim_mod.compiled_step(4) is None:
        pytest.skip("no C compiler: the virtual machine is the only stepper")
    truck = load_truck("baseline_rear_cab")
    out = {}
    for mode in ("1", "0"):
        monkeypatch.setenv("RIDE_OPT_COMPILED_STEPPER", mode)
        s = sim_mod.simulate(truck, "gravel", 17.88, 4.0, seed=3, controller=controller_for_truck("skyhook", truck),
                             bump_stop=BumpStop(k_stop_N_per_m=5e5, z_linear_m=0.01))
        out[mode] = s
    assert np.array_equal(out["1"].damping, out["0"].damping)
    for k in ("seat_accel", "seat_stroke", "tyre_force_3"):
        assert np.array_equal(out["1"].outputs[k], out["0"].outputs[k])
    assert out["1"].metrics["bump_stop_contacts"] > 0     # the bump-stop branch was exercised
