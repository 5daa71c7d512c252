"""No silent failure: each failure is counted, flagged or raised (never hidden behind a fallback)."""

import numpy as np
import pytest

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.control.base import SAFE_FRACTION, DamperLimits, SeatController
from ride_opt.errors import ParameterError


class _Bad(SeatController):
    """Returns a non-finite command every other step."""

    name = "bad"

    def __init__(self, value, **kw):
        super().__init__(**kw)
        self.value = value
        self.k = 0

    def reset(self):
        self.k = 0

    def step(self, meas):
        self.k += 1
        return self.value if self.k % 2 == 0 else 500.0


@pytest.mark.parametrize("value", [np.nan, -np.inf, np.inf])
def test_nonfinite_command_gets_the_safe_law_and_is_counted(value):
    lim = DamperLimits(73.0, 1460.0, 730.0)
    w = 3.0 * np.sin(2 * np.pi * 1.5 * np.arange(400) * 0.01)     # drives the stroke through 0 and past 6 cm
    res = simulate_seat(_Bad(value, limits=lim), w, 0.01)
    bad = ~np.isfinite(res.commanded_damping)
    assert bad.sum() == 200 == res.diagnostics["nonfinite_commands"]
    # safe law (base.safe_law_damping): c_max within 80 % of the bump stops' free travel, else c_passive
    near = np.abs(res.stroke[bad]) >= SAFE_FRACTION * 0.075
    expected = np.where(near, lim.c_max, lim.c_passive)
    np.testing.assert_array_equal(res.damping[bad], expected)
    assert np.all(res.damping[~bad] == 500.0)


def test_clip_never_maps_nan_to_a_bound():
    lim = DamperLimits()
    assert np.isnan(lim.clip(np.nan)) and np.isnan(lim.clip(-np.inf))
    assert lim.clip(1e9) == lim.c_max and lim.clip(-5.0) == lim.c_min


def test_truck_simulator_counts_nonfinite_commands():
    from ride_opt.analysis.simulate import simulate
    from ride_opt.params import load_truck

    truck = load_truck("baseline_rear_cab")
    seat = truck.seat
    ctrl = _Bad(np.nan, limits=DamperLimits(seat.c_min, seat.c_max, seat.c_passive))
    sim = simulate(truck, "smooth_highway", 26.8, 1.0, seed=0, controller=ctrl, settle_s=0.0)
    assert sim.controller["diagnostics"]["nonfinite_commands"] == 50
    assert np.all(np.isfinite(sim.damping))


def _bench_problem(tmp_path, extra):
    p = tmp_path / "p.toml"
    p.write_text('road = "gravel"\nspeed_mph = 40.0\nduration_s = 2.0\nvariants = ["passive"]\n' + extra)
    return p


def test_truck_preview_problem_outside_the_simulator_step_range_is_rejected(tmp_path):
    from ride_opt.bench.mpc_suite import load_problem

    # before: any 0.02 < dt <= 0.1 silently switched to the synthetic excitation
    with pytest.raises(ParameterError, match="dt.*preview_source 'truck'"):
        load_problem(_bench_problem(tmp_path, "dt = 0.05\n"))
    with pytest.raises(ParameterError, match="W_k"):
        load_problem(_bench_problem(tmp_path, 'dt = 0.05\npreview_source = "synthetic"\n'))


def test_bench_uses_the_truck_recording_and_the_comfort_weighting(tmp_path):
    from ride_opt.analysis.simulate import record_seat_mount_acceleration
    from ride_opt.bench.mpc_suite import base_acceleration, load_problem, weighted_rms
    from ride_opt.comfort import weighted_rms as comfort_rms

    prob = load_problem(_bench_problem(tmp_path, "dt = 0.01\n"))
    w, src = base_acceleration(prob, 2.0)
    assert src == "truck"
    np.testing.assert_array_equal(w, record_seat_mount_acceleration("gravel", 40.0, 2.0, 0, 0.01))
    r, _ = weighted_rms(w, 0.01)
    # independent path: the comfort package's own weighted RMS of the same signal at 100 Hz
    assert r == pytest.approx(comfort_rms(w, 100.0, "Wk"), rel=1e-9)


def test_no_converged_start_is_flagged_not_reported_as_optimum():
    from ride_opt.design.damping import cab_damping_space
    from ride_opt.design.objective import SpectralObjective
    from ride_opt.design.space import minimise
    from ride_opt.params import load_truck

    truck = load_truck("full_cab")
    space = cab_damping_space(truck)
    obj = SpectralObjective("smooth_highway", 26.8224)
    res = minimise(space, obj, [[5000.0, 5000.0]], options={"ipopt.max_iter": 1})
    assert res.status == "no_start_converged" and res.n_converged == 0 and not res.converged
    d = res.to_dict()
    assert d["status"] == "no_start_converged" and d["n_starts"] == 1
    assert "NO START CONVERGED" in res.status_text()


def test_cli_bug_is_not_reported_as_bad_input(monkeypatch):
    """Only ride_opt's own errors are bad input (exit 2); any other exception is a bug and propagates."""
    import ride_opt.analysis.ride as ride_api  # the ride command imports run_ride when it runs
    from ride_opt.cli import main

    def boom(*a, **k):
        raise ValueError("internal bug")

    monkeypatch.setattr(ride_api, "run_ride", boom)
    with pytest.raises(ValueError, match="internal bug"):
        main(["ride", "--method", "frequency", "--json"])


def test_cli_nan_duration_is_a_one_line_error(capsys):
    from ride_opt.cli import main

    assert main(["ride", "--method", "frequency", "--duration", "nan", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "duration" in err[0]


def test_reproduce_exits_nonzero_naming_the_failed_stage(monkeypatch, tmp_path, capsys):
    from ride_opt.cli import main
    from ride_opt.study import stage_model

    def broken(truck):
        raise RuntimeError("modal solver exploded")

    monkeypatch.setattr(stage_model, "modes_stage", broken)
    rc = main(["reproduce", "--out", str(tmp_path), "--stages", "modes,static_loads"])
    err = capsys.readouterr().err
    assert rc == 1
    assert "modes: RuntimeError: modal solver exploded" in err
    import json

    res = json.loads((tmp_path / "results.json").read_text())
    assert [f["where"] for f in res["meta"]["failures"]] == ["modes"]
    report = (tmp_path / "report.md").read_text()
    assert "- `modes`: RuntimeError: modal solver exploded" in report


def test_failed_seeds_are_counted():
    from ride_opt.study.pipeline import collect_failures
    from ride_opt.study.stage_control import _summary

    # rows as ride_opt.study.common.run_points returns them (sweep rows with details)
    ok = {"controller": "skyhook", "design": "baseline", "road": "gravel", "seed": 0, "duration_s": 1.0,
          "status": "ok", "weighted_rms_vertical_g": 1.0, "weighted_rms_longitudinal_g": 1.0,
          "weighted_rms_total_g": 1.0, "max_seat_stroke_m": 0.01, "bump_stop_contacts": 0, "wall_s": 1.0,
          "details": {"sim_wall_s": 1.0}, "diagnostics": {"fallbacks": 2, "safe_law": 1}}
    ok2 = dict(ok, seed=1, diagnostics={"fallbacks": 3})
    bad = dict(ok, seed=2, status="failed", error="SolverError: x", diagnostics={}, details={})
    row = _summary([ok, ok2, bad], "skyhook", "gravel")
    assert (row["seeds_requested"], row["seeds_ok"], row["seeds_failed"]) == (3, 2, 1)
    assert row["failed"] == [{"seed": 2, "error": "SolverError: x"}]
    # diagnostics of every seed, summed (before: the first seed's only)
    assert row["diagnostics"]["fallbacks"] == 5 and row["diagnostics"]["safe_law"] == 1
    assert len(row["diagnostics_per_seed"]) == 2
    fails = collect_failures({"controllers": {"by_road": {"gravel": {"skyhook": row}}}})
    assert fails[0]["where"] == "controllers.by_road.gravel.skyhook" and "1 of 3 seeds" in fails[0]["what"]


def test_sweep_rows_keep_controller_diagnostics():
    from ride_opt.sweep.results import summarize

    rows = [{"controller": "qp_mpc", "seed": s, "status": "ok", "wall_s": 1.0, "weighted_rms_total_g": 0.1,
             "diagnostics": {"failures": s, "statuses": {"solved": 10 - s, "maximum iterations reached": s}}}
            for s in range(3)]
    g = summarize(rows, ["weighted_rms_total_g"], ["controller"]).groups[0]
    assert g.diagnostics["failures"] == 3 and g.diagnostics["statuses"]["maximum iterations reached"] == 3
    assert "failures 3" in summarize(rows, ["weighted_rms_total_g"], ["controller"]).text()
