"""One registry per extension point: a toy controller added with one class and one registry line
appears in ``ride``, ``sweep``, ``mpc-bench`` and the study (examples/custom_controller.py)."""

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from ride_opt.cli import main
from ride_opt.control.registry import controller_names

ROOT = Path(__file__).resolve().parent.parent


def _example():
    spec = importlib.util.spec_from_file_location("custom_controller", ROOT / "examples" / "custom_controller.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.register()
    return mod


@pytest.fixture
def toy_registered():
    """Register the toy controller for one test and remove it afterwards (worker processes of later
    tests, e.g. the reproduce run, do not import the example, so a leftover entry would fail there)."""
    from ride_opt.control import registry

    _example()
    yield
    registry._REGISTRY.pop("mid_range", None)


def test_toy_controller_in_ride_sweep_mpc_bench_and_study(tmp_path, capsys, toy_registered):
    assert "mid_range" in controller_names()
    # ride: built for the truck's seat (limits 0.1 and 2 x c_s): c = sqrt(0.2) c_s at every step
    from ride_opt.analysis.simulate import simulate
    from ride_opt.control.registry import controller_for_truck
    from ride_opt.params import load_truck
    from ride_opt.units import mph

    truck = load_truck()
    sim = simulate(truck, "gravel", mph(40), 4.0, seed=1, controller=controller_for_truck("mid_range", truck))
    np.testing.assert_allclose(sim.damping, math.sqrt(0.2) * truck.c_s, rtol=1e-12)
    assert main(["ride", "--controller", "mid_range", "--road", "gravel", "--speed-mph", "40", "--duration", "4",
                 "--seed", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"]["name"] == "mid_range"
    # the CLI runs the same simulation (same seed, road, seat) as the library call above
    assert out["weighted_rms_g"]["vertical"] == pytest.approx(sim.metrics["weighted_rms_g"]["vertical"], rel=1e-12)

    # sweep: an axis value like any built-in controller
    from ride_opt.sweep import SerialExecutor, run_sweep, sweep_from_mapping

    data = {"name": "toy", "method": "time", "duration_s": 4.0, "dt": 0.01, "metrics": ["weighted_rms_vertical_g"],
            "axes": {"road": ["gravel"], "speed_mph": [40.0], "seeds": [1], "controller": ["passive", "mid_range"]}}
    run = run_sweep(sweep_from_mapping(data), tmp_path / "sweep", executor=SerialExecutor(), progress=False,
                    plots=False)
    g = run.summary.find(controller="mid_range")
    assert g.n_ok == 1 and g.n_failed == 0
    assert g.metrics["weighted_rms_vertical_g"].mean == pytest.approx(out["weighted_rms_g"]["vertical"], rel=1e-12)

    # mpc-bench: a variant of an MPC benchmark problem
    from ride_opt.bench.mpc_suite import default_problem_paths, load_problem, run_problem

    prob = dataclasses.replace(load_problem(default_problem_paths()[0]), variants=("passive", "mid_range"))
    rows = {r.variant: r for r in run_problem(prob, quick=True)}
    assert set(rows) == {"passive", "mid_range"} and rows["mid_range"].horizon == 0
    assert np.isfinite(rows["mid_range"].vertical_g) and rows["mid_range"].vertical_g != rows["passive"].vertical_g

    # the study's controller comparison
    from ride_opt.study.stage_control import controllers_stage

    res = controllers_stage(None, seeds_smooth=1, seeds_gravel=1, seeds_mpc=0, duration_s=4.0,
                            controllers=["passive", "mid_range"], workers=1)
    # (the study's truck is baseline_rear_cab and its seeds start at 0, so its numbers are its own)
    table = res["by_road"]["gravel"]
    assert table["mid_range"].get("status") != "failed" and np.isfinite(table["mid_range"]["vertical_g"]["mean"])
    assert table["mid_range"]["vertical_g"]["mean"] != table["passive"]["vertical_g"]["mean"]
