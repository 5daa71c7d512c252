"""Sweeps (issue 8): spec validation, executors (local pool and Dask agree), resume, failures, statistics, CLI."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import ride_opt
from ride_opt.cli import main
from ride_opt.errors import ParameterError, ProblemFileError, RideOptError
from ride_opt.params import PROBLEMS_DIR
from ride_opt.sweep import (
    LocalPoolExecutor,
    SerialExecutor,
    evaluate_point,
    gravel_controller_comparison,
    load_sweep,
    run_sweep,
    summarize,
    sweep_from_mapping,
    t_interval,
)

VOLATILE = ("wall_s", "cpu_s", "worker")


def small(**changes):
    """A small time-domain sweep mapping (4 s runs: 2 s settle + 2 s of metrics)."""
    data = {"name": "small", "method": "time", "duration_s": 4.0, "dt": 0.01,
            "metrics": ["weighted_rms_vertical_g", "weighted_rms_total_g", "max_seat_stroke_m", "bump_stop_contacts"],
            "axes": {"road": ["gravel"], "speed_mph": [40.0], "seeds": {"start": 0, "count": 2},
                     "controller": ["passive", "skyhook"]}}
    for k, v in changes.items():
        if k.startswith("axes_"):
            data["axes"][k[5:]] = v
        else:
            data[k] = v
    return data


def table(rows):
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


class CountingExecutor(SerialExecutor):
    """In-process executor that counts evaluations and can stop (KeyboardInterrupt) after ``stop_after``."""

    def __init__(self, stop_after=None):
        super().__init__()
        self.calls = 0
        self.stop_after = stop_after

    def results(self, fn, items):
        for item in items:
            if self.stop_after is not None and self.calls >= self.stop_after:
                raise KeyboardInterrupt
            self.calls += 1
            yield item, fn(item), None


# ------------------------------------------------------------------------------ spec

def test_shipped_sweep_files_validate():
    files = sorted((PROBLEMS_DIR / "sweeps").glob("*.toml"))
    names = {f.stem for f in files}
    assert {"gravel_controllers", "smooth_controllers", "quick_demo", "scaling_40"} <= names
    for f in files:
        spec = load_sweep(f)
        assert len(spec.points) > 0
        assert len({p.key for p in spec.points}) == len(spec.points), f"duplicate point keys in {f.name}"
    gravel = load_sweep("gravel_controllers")
    assert len(gravel.axes["seeds"]) >= 20 and gravel.axes["speed_mph"] == [40.0] and gravel.duration_s == 120.0
    assert {"passive", "skyhook", "quadrant", "fuzzy", "lqg"} <= set(gravel.axes["controller"])
    assert len(load_sweep("scaling_40").points) == 40
    quick = load_sweep("quick_demo")
    assert quick.duration_s == 10.0 and len(quick.points) <= 16


def test_controller_ensembles_include_every_registered_controller():
    """The two 20-seed ensembles compare every controller of the registry (each MPC variant included),
    so a variant added to the registry but not to the ensembles fails here."""
    from ride_opt.control.registry import controller_names

    for name in ("gravel_controllers", "smooth_controllers"):
        spec = load_sweep(name)
        missing = set(controller_names()) - set(spec.axes["controller"])
        assert not missing, f"{name}.toml lacks {sorted(missing)}"
        assert len(spec.axes["seeds"]) >= 20 and spec.duration_s == 120.0


def test_points_are_the_product_of_the_axes_and_horizon_multiplies_only_mpc():
    spec = sweep_from_mapping(small(axes_controller=["passive", "qp_mpc"], axes_horizon=[5, 10],
                                    axes_design=[{"label": "baseline"}, {"label": "soft", "c_s": 300.0}]))
    # 2 designs x (passive + qp_mpc x 2 horizons) x 2 seeds
    assert len(spec.points) == 2 * 3 * 2
    assert {p.horizon for p in spec.points if p.controller == "passive"} == {None}
    assert {p.horizon for p in spec.points if p.controller == "qp_mpc"} == {5, 10}
    assert {p.design: p.overrides for p in spec.points} == {"baseline": {}, "soft": {"c_s": 300.0}}


def test_key_depends_on_spec_and_version(monkeypatch):
    a = sweep_from_mapping(small()).points[0]
    b = sweep_from_mapping(small(duration_s=5.0)).points[0]
    c = sweep_from_mapping(small(axes_design=[{"label": "baseline", "c_s": 500.0}])).points[0]
    assert a.key == sweep_from_mapping(small()).points[0].key          # deterministic
    assert len({a.key, b.key, c.key}) == 3
    key_now = a.key
    monkeypatch.setattr(ride_opt, "__version__", "999.0")
    assert sweep_from_mapping(small()).points[0].key != key_now


@pytest.mark.parametrize("changes, exc, words", [
    ({"colour": "red"}, ProblemFileError, ["colour", "allowed", "axes"]),
    ({"axes_wind": [1]}, ProblemFileError, ["wind", "allowed", "speed_mph"]),
    ({"axes_road": []}, ProblemFileError, ["axes.road", "empty"]),
    ({"axes_speed_mph": [40.0, 0]}, ParameterError, ["axes.speed_mph[1]", "0", "[1, 100] mph"]),
    ({"axes_controller": ["passive", "magic"]}, ParameterError, ["axes.controller[1]", "'magic'", "skyhook"]),
    ({"axes_road": ["moon"]}, ParameterError, ["axes.road[0]", "'moon'", "gravel"]),
    ({"metrics": ["weighted_rms_total_g", "happiness"]}, ParameterError, ["metrics[1]", "'happiness'",
                                                                        "bump_stop_contacts"]),
    ({"axes_design": [{"label": "x", "k_flux": 1.0}]}, ParameterError, ["axes.design[0].k_flux", "c_cr"]),
    ({"axes_design": [{"label": "x", "c_cr": "soft"}]}, ParameterError, ["axes.design[0].c_cr", "'soft'", "number"]),
    ({"axes_seeds": {"first": 0, "count": 3}}, ProblemFileError, ["first", "start, count"]),
    ({"axes_seeds": {"count": 0}}, ParameterError, ["axes.seeds.count", "0", ">= 1"]),
    ({"axes_horizon": [10]}, ParameterError, ["axes.horizon", "qp_mpc"]),
    ({"method": "monte_carlo"}, ParameterError, ["method", "'monte_carlo'", "'frequency'"]),
    ({"dt": 0.5}, ParameterError, ["dt", "0.5", "[0.001, 0.02]"]),
    ({"method": "frequency", "axes_seeds": [0], "axes_controller": ["passive"]}, ProblemFileError, ["seeds", "frequency"]),
    ({"method": "frequency", "axes_seeds": None}, ParameterError, ["axes.controller", "'skyhook'", "passive"]),
    ({"method": "frequency", "axes_seeds": None, "axes_controller": ["passive"], "metrics": ["vdv_vertical_m_s1_75"]},
     ParameterError, ["metrics[0]", "vdv", "'frequency'"]),
    ({"group_by": ["seed"]}, ParameterError, ["group_by[0]", "'seed'", "controller"]),
    ({"axes_truck": ["no_such_truck"]}, ProblemFileError, ["no_such_truck", "baseline_rear_cab"]),
])
def test_spec_validation_names_field_value_and_allowed(changes, exc, words):
    data = small(**{k: v for k, v in changes.items() if v is not None})
    for k, v in changes.items():
        if v is None:
            data["axes"].pop(k[5:])
    with pytest.raises(exc) as err:
        sweep_from_mapping(data, source="bad.toml")
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_sweep_file_errors(tmp_path):
    with pytest.raises(ProblemFileError, match="does not exist.*quick_demo"):
        load_sweep(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(ProblemFileError, match="invalid TOML"):
        load_sweep(bad)


# ------------------------------------------------------------------------------ executors

@pytest.mark.slow   # 12-21 s: starts a local Dask cluster
def test_dask_local_cluster_gives_the_same_table_as_the_local_pool(tmp_path):
    distributed = pytest.importorskip("distributed")
    from ride_opt.sweep import DaskExecutor

    spec = sweep_from_mapping(small())
    with LocalPoolExecutor(workers=2) as pool:
        local = run_sweep(spec, tmp_path / "local", executor=pool, progress=False, plots=False)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        ex = DaskExecutor(client=client)
        assert ex.workers == 2
        dask_run = run_sweep(spec, tmp_path / "dask", executor=ex, progress=False, plots=False)
    assert local.n_failed == 0 and dask_run.n_failed == 0 and local.n_evaluated == 4
    # each point is a pure function of its spec: identical numbers, not just close
    assert table(local.rows) == table(dask_run.rows)
    assert len({r["worker"] for r in dask_run.rows}) >= 1
    # and the in-process evaluation agrees too
    assert table([evaluate_point(p.to_dict()) for p in spec.points]) == \
        [{k: v for k, v in r.items() if k not in VOLATILE} for r in local.rows]


def test_dask_missing_gives_install_hint(monkeypatch):
    from ride_opt.sweep import DaskExecutor

    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(RideOptError, match=r"pip install -e '\.\[dask\]'"):
        DaskExecutor("tcp://127.0.0.1:1")


# ------------------------------------------------------------------------------ resume, failures

def test_resume_skips_finished_points_and_survives_interrupt(tmp_path):
    out = tmp_path / "run"
    spec2 = sweep_from_mapping(small(axes_controller=["passive"]))                 # seeds 0, 1
    ex = CountingExecutor()
    first = run_sweep(spec2, out, executor=ex, progress=False, plots=False)
    assert ex.calls == 2 and first.n_evaluated == 2
    # more seeds: only the new points are evaluated
    spec4 = sweep_from_mapping(small(axes_controller=["passive"], axes_seeds={"start": 0, "count": 4}))
    ex = CountingExecutor()
    second = run_sweep(spec4, out, executor=ex, progress=False, plots=False)
    assert ex.calls == 2 and second.n_skipped == 2 and len(second.rows) == 4
    assert table(second.rows[:2]) == table(first.rows)
    # nothing left to do
    ex = CountingExecutor()
    assert run_sweep(spec4, out, executor=ex, progress=False, plots=False).n_evaluated == 0 and ex.calls == 0
    # an interrupted sweep keeps every finished row, in the store and in the rebuilt CSV
    spec6 = sweep_from_mapping(small(axes_controller=["passive"], axes_seeds={"start": 0, "count": 6}))
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec6, out, executor=CountingExecutor(stop_after=1), progress=False, plots=False)
    lines = (out / "results.jsonl").read_text().splitlines()
    assert len(lines) == 5
    assert len((out / "results.csv").read_text().splitlines()) == 1 + 5
    ex = CountingExecutor()
    final = run_sweep(spec6, out, executor=ex, progress=False, plots=False)
    assert ex.calls == 1 and final.complete
    params = json.loads((out / "sweep_parameters.json").read_text())
    assert params["ride_opt_version"] == ride_opt.__version__ and len(params["runs"]) == 5
    assert params["runs"][3]["interrupted"] is True and params["sweep"]["source"]["data"]["axes"]["seeds"]["count"] == 6


@pytest.mark.slow   # ~6 s under load (process pool)
def test_failing_point_is_recorded_and_the_rest_completes(tmp_path):
    # c_s = -1 passes the spec check (a number for a known parameter) and fails inside the worker,
    # where TruckParameters validates it
    data = small(axes_controller=["passive"], axes_design=[{"label": "baseline"}, {"label": "broken", "c_s": -1.0}])
    spec = sweep_from_mapping(data)
    with LocalPoolExecutor(workers=2) as pool:
        run = run_sweep(spec, tmp_path, executor=pool, progress=False, plots=False)
    assert run.complete and run.n_failed == 2
    bad = [r for r in run.rows if r["design"] == "broken"]
    good = [r for r in run.rows if r["design"] == "baseline"]
    assert all(r["status"] == "failed" and "c_s" in r["error"] and r["weighted_rms_total_g"] is None for r in bad)
    assert all(r["status"] == "ok" and r["weighted_rms_total_g"] > 0 for r in good)
    g = run.summary.find(design="broken")
    assert g.n_failed == 2 and g.n_ok == 0 and "ParameterError" in g.errors[0]
    csv_text = (tmp_path / "results.csv").read_text()
    assert "failed" in csv_text and "ParameterError" in csv_text
    # a rerun retries the failed points (they fail again) and skips the good ones
    ex = CountingExecutor()
    assert run_sweep(spec, tmp_path, executor=ex, progress=False, plots=False).n_evaluated == 2 and ex.calls == 2
    ex = CountingExecutor()
    run_sweep(spec, tmp_path, executor=ex, progress=False, plots=False, retry_failed=False)
    assert ex.calls == 0


def test_unavailable_controller_is_a_failed_point(monkeypatch, tmp_path):
    from ride_opt.control.registry import ControllerEntry

    real = ControllerEntry.available
    monkeypatch.setattr(ControllerEntry, "available", lambda self: self.name != "skyhook" and real(self))
    run = run_sweep(sweep_from_mapping(small()), tmp_path, executor=SerialExecutor(), progress=False, plots=False)
    sky = run.summary.find(controller="skyhook")
    assert sky.n_ok == 0 and sky.n_failed == 2 and "installed controller" in sky.errors[0]
    assert run.summary.find(controller="passive").n_ok == 2


# ------------------------------------------------------------------------------ statistics

def test_t_interval_matches_scipy():
    x = [0.11, 0.12, 0.105, 0.13, 0.118]
    s = t_interval(x)
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=np.mean(x), scale=stats.sem(x))
    assert s.n == 5 and s.mean == pytest.approx(np.mean(x), rel=1e-14)
    assert s.std == pytest.approx(np.std(x, ddof=1), rel=1e-14)
    assert (s.ci95_low, s.ci95_high) == pytest.approx((lo, hi), rel=1e-12)
    one = t_interval([0.2])
    assert one.n == 1 and one.mean == 0.2 and one.std is None and one.ci95_low is None


def test_paired_change_vs_passive():
    # synthetic rows: the controller is 10 % better on every seed, with scatter between seeds
    base = [1.0, 2.0, 3.0, 4.0]
    rows = []
    for seed, b in enumerate(base):
        for ctrl, f in (("passive", 1.0), ("lqg", 0.9 + 0.01 * (-1) ** seed)):
            rows.append({"road": "gravel", "speed_mph": 40.0, "controller": ctrl, "horizon": None, "seed": seed,
                         "truck": "t", "design": "baseline", "method": "time", "status": "ok", "wall_s": 0.1,
                         "weighted_rms_total_g": b * f})
    s = summarize(rows, ["weighted_rms_total_g"], ["road", "speed_mph", "controller", "horizon"])
    c = s.find(controller="lqg").vs_baseline["weighted_rms_total_g"]
    d = np.array([b * (0.9 + 0.01 * (-1) ** i) - b for i, b in enumerate(base)])
    lo, hi = stats.t.interval(0.95, 3, loc=d.mean(), scale=stats.sem(d))
    assert c.n_pairs == 4
    assert c.pct_mean == pytest.approx(100 * d.mean() / np.mean(base), rel=1e-12)
    assert (c.pct_ci95_low, c.pct_ci95_high) == pytest.approx((100 * lo / 2.5, 100 * hi / 2.5), rel=1e-12)
    # pairing removes the seed-to-seed scatter: the paired CI is much narrower than the unpaired one
    unpaired = s.find(controller="lqg").metrics["weighted_rms_total_g"]
    assert (c.pct_ci95_high - c.pct_ci95_low) / 100 * 2.5 < 0.2 * (unpaired.ci95_high - unpaired.ci95_low)
    assert s.find(controller="passive").vs_baseline == {}


# ------------------------------------------------------------------------------ outputs, CLI, comparison

def test_outputs_and_plots(tmp_path):
    run = run_sweep(sweep_from_mapping(small()), tmp_path, executor=SerialExecutor(), progress=False, plots=True)
    for name in ("results.csv", "results.json", "results.jsonl", "summary.csv", "summary.json",
                 "sweep_parameters.json", "box_weighted_rms_total_g.png", "vs_passive.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    rows = json.loads((tmp_path / "results.json").read_text())["rows"]
    assert [r["index"] for r in rows] == [0, 1, 2, 3]
    params = json.loads((tmp_path / "sweep_parameters.json").read_text())
    assert params["runs"][0]["machine"]["cores"] >= 1 and params["sweep"]["n_points"] == 4
    summary = json.loads((tmp_path / "summary.json").read_text())
    sky = [g for g in summary["groups"] if g["group"]["controller"] == "skyhook"][0]
    assert sky["metrics"]["weighted_rms_total_g"]["n"] == 2
    assert sky["vs_baseline"]["weighted_rms_total_g"]["n_pairs"] == 2
    assert "skyhook" in run.summary.text()


def test_cli_json_is_quiet_and_parsable(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text('name = "cli"\nduration_s = 4.0\nmetrics = ["weighted_rms_total_g"]\n'
                 '[axes]\nroad = ["smooth_highway"]\nspeed_mph = [60]\nseeds = [3]\n')
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1", "--json", "--no-plots"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert cap.err == ""
    assert out["n_points"] == 1 and out["n_evaluated"] == 1 and out["complete"] is True
    g = out["summary"]["groups"][0]
    assert g["group"]["road"] == "smooth_highway" and g["metrics"]["weighted_rms_total_g"]["mean"] > 0
    # the rerun skips it; the human-readable form prints the table
    assert main(["sweep", str(f), "--out", str(tmp_path / "o")]) == 0
    assert "0 evaluated, 1 skipped" in capsys.readouterr().out
    # bad input: one line, exit 2
    f.write_text('[axes]\nroad = ["gravel"]\nspeed_mph = [0]\n')
    assert main(["sweep", str(f), "--out", str(tmp_path / "o2")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "axes.speed_mph[0]" in err


def test_gravel_controller_comparison_small():
    cmp = gravel_controller_comparison(seeds=2, duration_s=4.0, workers=1, controllers=["passive", "lqg"])
    d = cmp.to_dict()
    assert set(d["controllers"]) == {"passive", "lqg"} and d["unavailable"] == []
    lqg = d["controllers"]["lqg"]
    assert lqg["n"] == 2 and lqg["weighted_rms_vertical_g"]["ci95"][0] is not None
    assert lqg["change_pct_vs_passive"]["weighted_rms_vertical_g"]["n_pairs"] == 2
    assert d["parameters"]["seeds"] == 2 and d["parameters"]["duration_s"] == 4.0
    assert "lqg" in cmp.text()
    assert Path(d["parameters"]["sweep_file"]).name == "gravel_controllers.toml"
