"""End-to-end: ``ride-opt reproduce --quick`` into a temporary folder (issue 7 item 6)."""

import json
import os

import pytest

from ride_opt.cli import main
from ride_opt.study.pipeline import REPRODUCE_KEYS


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(out), "--quick"]) == 0
    with open(out / "results.json") as fh:
        return out, json.load(fh)


@pytest.mark.slow
def test_files_written(quick_run):
    out, res = quick_run
    assert (out / "report.md").exists()
    figs = os.listdir(out / "figures")
    assert len([f for f in figs if f.endswith(".png")]) >= 8
    for name in ("fig3_2_road_psd.png", "fig4_5_seat_rms_smooth_highway.png", "fig4_7_strokes_gravel.png"):
        assert name in figs and os.path.getsize(out / "figures" / name) > 10_000
    assert "Table 4.1" in (out / "report.md").read_text()


@pytest.mark.slow
def test_schema_and_stages(quick_run):
    _, res = quick_run
    assert set(res) == set(REPRODUCE_KEYS)
    failed = {k: v.get("error") for k, v in res.items()
              if isinstance(v, dict) and v.get("status") in ("failed", "unavailable")}
    assert not failed, failed
    assert res["meta"]["failures"] == []
    assert {"versions", "settings", "trucks"} <= set(res["meta"])


@pytest.mark.slow
def test_a_few_numbers(quick_run):
    _, res = quick_run
    tenth = res["modes"]["table_4_1"][9]["frequency"]          # tractor beaming, Table 4.1: 6.9 Hz
    assert set(tenth) >= {"value", "thesis", "diff_pct", "unit"}
    assert tenth["thesis"] == 6.9 and abs(tenth["diff_pct"]) < 3.0
    for row in res["static_loads"]["table_3_5"]:
        assert abs(row["load"]["diff_pct"]) < 0.1
    smooth = res["ride"]["frequency_domain"]["smooth_highway"]["total_g"]
    assert smooth["thesis"] == 0.052 and abs(smooth["diff_pct"]) < 20.0
    assert res["rls"]["mass_error_pct"]["met"] and res["rls"]["stiffness_error_pct"]["met"]
    # Fig. 5.18: gains from the estimate give the same ride as the nominal gains (thesis: < 2 % apart)
    for row in res["rls"]["estimated_gains_ride"].values():
        assert abs(row["difference_pct"]) < 2.0
    table = res["controllers"]["by_road"]["smooth_highway"]
    assert table["skyhook"]["vertical_g"]["mean"] < table["passive"]["vertical_g"]["mean"]
    assert any(r["variant"] == "nmpc" for r in res["mpc"]["results"])
    rows = res["design"]["table_4_3"]["rows"]
    assert len(rows) == 10
    for r in rows:
        if r["thesis_change_pct"] is not None:   # same direction as the thesis for every configuration
            assert r["change_pct"] * r["thesis_change_pct"] > 0, r


def test_bad_stage_name_is_one_line_error(capsys, tmp_path):
    assert main(["reproduce", "--out", str(tmp_path), "--stages", "modes,nonsense"]) == 2
    assert "nonsense" in capsys.readouterr().err


def test_reproduce_takes_a_truck_file(tmp_path):
    # a copy of the baseline with a softer steer-axle spring: the modes stage uses it
    from ride_opt.params import truck_file

    text = truck_file("baseline_rear_cab").read_text().replace("k_1 = 540000.0", "k_1 = 450000.0")
    path = tmp_path / "soft_steer.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--truck", str(path), "--stages", "modes,static_loads"]) == 0
    with open(out / "results.json") as fh:
        res = json.load(fh)
    assert res["meta"]["truck_file"] == str(path)
    assert res["meta"]["trucks"]["baseline"]["k_1"] == 450000.0
    mode13 = res["modes"]["table_4_1"][12]["frequency"]["value"]
    # a softer spring cannot raise an undamped frequency (Rayleigh); the tractor pitch mode, carried by
    # the steer spring, drops below the baseline's
    from ride_opt.analysis.modal import modal_analysis
    from ride_opt.params import load_truck

    assert mode13 < modal_analysis(load_truck()).matched()[12].frequency_hz


@pytest.mark.slow
def test_every_controller_has_its_row_and_the_twins_are_cross_checked(quick_run):
    from ride_opt.control.registry import controller_names, solver_twin
    from ride_opt.study.crosscheck import twinned_controllers

    _, res = quick_run
    ctrl = res["controllers"]
    for road, table in ctrl["by_road"].items():
        assert set(controller_names()) <= set(table), road
        for name in controller_names():
            twin = solver_twin(name)
            assert table[name]["solver"] == ("own" if twin is None else table[name]["solver"])
            if twin is not None:
                assert table[name]["solver"].startswith(f"sqp twin ({twin[0]}")
    cc = ctrl["solver_crosscheck"]
    assert cc["status"] == "ok", cc.get("error")
    assert sorted(r["controller"] for r in cc["rows"]) == sorted(twinned_controllers())
    assert all(r["ipopt_cpu_s"] > 0 and r["twin_cpu_s"] > 0 for r in cc["rows"])
    assert set(res["timing"]["stage_cpu_s"]) == set(res["timing"]["stage_wall_s"])


#: keys whose values are times (they differ between any two runs) or paths into the run's folder
_TIMES = ("wall_s", "cpu_s", "_ms")


def _deterministic(obj, key=""):
    """``obj`` without its times; figure paths by file name."""
    if isinstance(obj, dict):
        return {k: _deterministic(v, k) for k, v in obj.items() if not any(t in k for t in _TIMES)}
    if isinstance(obj, list):
        return [os.path.basename(v) if key == "figures" and isinstance(v, str) else _deterministic(v) for v in obj]
    return obj


@pytest.mark.slow
def test_sigint_after_the_first_stage_then_resume_gives_the_uninterrupted_results(quick_run, tmp_path):
    # a real --quick run, Ctrl-C once the first stage is on disk; --resume finishes it: every stage value
    # equals the uninterrupted run's (times aside: they are measured)
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    _, whole = quick_run
    out = tmp_path / "cut"
    root = Path(__file__).resolve().parent.parent
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "ride_opt.cli", "reproduce", "--out", str(out), "--quick"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                if "modes" in json.loads((out / "results.json").read_text()).get("stages_done", []):
                    break
            except (OSError, ValueError):   # not written yet (it is replaced whole, never half-written)
                pass
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "ride-opt reproduce: interrupted by SIGINT" in err and "Traceback" not in err, err
    cut = json.loads((out / "results.json").read_text())
    assert cut["partial"] is True and cut["interrupted_by"] == "SIGINT"
    assert cut["stages_done"][0] == "modes" and cut["stage_interrupted"] not in cut["stages_done"]
    assert (out / "report.md").read_text().splitlines()[2].startswith("**PARTIAL RUN**: interrupted by SIGINT")
    assert main(["reproduce", "--out", str(out), "--quick", "--resume"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert set(res) == set(REPRODUCE_KEYS)
    assert res["meta"]["resumed"]["stages_taken_over"] == cut["stages_done"]
    for stage in REPRODUCE_KEYS[:-2]:
        assert _deterministic(res[stage]) == _deterministic(whole[stage]), stage
    assert set(res["timing"]["stage_wall_s"]) == set(whole["timing"]["stage_wall_s"])
