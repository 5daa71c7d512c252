"""The metric registry, reference targets from a file, and the RLS estimator on signals only."""

import json
import subprocess
import sys

import numpy as np
import pytest

from ride_opt.analysis import reference
from ride_opt.analysis.modal import modal_analysis
from ride_opt.analysis.ride_metrics import Metric, metric_entry, metric_names, register_metric, unregister_metric
from ride_opt.analysis.targets import load_targets
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.params import load_truck
from ride_opt.study.common import STUDY_METRICS
from ride_opt.sweep import SerialExecutor, run_sweep, sweep_from_mapping
from ride_opt.sweep.spec import METRICS


def _peak(sim):
    n0 = int(round(sim.parameters["settle_s"] * sim.fs_hz))
    return float(np.max(np.abs(sim.outputs["seat_accel"][n0:])))


@pytest.fixture
def peak_metric():
    m = register_metric(Metric("peak_seat_accel_m_s2", "largest |seat acceleration| after settling", "m/s^2",
                               time=_peak))
    yield m
    unregister_metric(m.name)


def test_a_registered_metric_reaches_sweep_files_rows_and_summaries(tmp_path, peak_metric):
    from ride_opt.analysis.simulate import simulate
    from ride_opt.units import mph

    assert "peak_seat_accel_m_s2" in METRICS and METRICS["peak_seat_accel_m_s2"][1] == ("time",)
    spec = sweep_from_mapping({"name": "peak", "duration_s": 6.0, "metrics": ["weighted_rms_vertical_g",
                                                                               "peak_seat_accel_m_s2"],
                               "axes": {"road": ["smooth_highway"], "speed_mph": [60.0], "seeds": [0, 1]}})
    run = run_sweep(spec, tmp_path, executor=SerialExecutor(), progress=False, plots=False)
    assert run.n_failed == 0
    for row in run.rows:  # independent: the same run through simulate() directly
        sim = simulate(load_truck(), "smooth_highway", mph(60), 6.0, seed=row["seed"])
        assert row["peak_seat_accel_m_s2"] == _peak(sim)
        assert row["weighted_rms_vertical_g"] == sim.metrics["weighted_rms_g"]["vertical"]
    g = run.summary.groups[0]
    assert g.metrics["peak_seat_accel_m_s2"].n == 2
    # a time-only metric is refused with method = "frequency", naming the field and the allowed ones
    with pytest.raises(ParameterError, match=r"metrics\[0\].*frequency"):
        sweep_from_mapping({"method": "frequency", "metrics": ["peak_seat_accel_m_s2"],
                            "axes": {"road": ["gravel"], "speed_mph": [40.0]}})


def test_metric_registry_refuses_duplicates_and_unknown_names(peak_metric):
    with pytest.raises(ParameterError, match="not registered yet"):
        register_metric(Metric("peak_seat_accel_m_s2", "again", time=_peak))
    with pytest.raises(ParameterError, match="weighted_rms_total_g"):
        metric_entry("no_such_metric")
    with pytest.raises(ParameterError, match="time and/or a frequency"):
        register_metric(Metric("nothing", "no way to compute it"))


def test_study_and_sweep_metrics_are_registry_names():
    assert set(STUDY_METRICS) <= set(metric_names("time"))
    assert metric_entry("bump_stop_contacts").count and not metric_entry("comfort_class").numeric
    assert "vdv_vertical_m_s1_75" not in metric_names("frequency")


# ------------------------------------------------------------------ reference targets

def test_default_targets_are_tables_4_1_a_7_and_3_5():
    t = load_targets()
    assert len(t.modes) == 15 and t.has_shapes and t.static_target == "matlab_N"
    # spot values typed from the thesis: Table 4.1 row 1 and row 12, Table 3.5 fifth wheel
    assert (t.modes[0].frequency_hz, t.modes[0].damping_ratio) == (146.95, 0.015)
    assert (t.modes[11].frequency_hz, t.modes[11].dominant_dof) == (0.77, "z_s")
    assert t.loads()[5] == 90442.3 and t.loads("trucksim_N")[0] == 57749.0
    assert reference.TABLE_4_1[0][:2] == (146.95, 0.015)


def _write_targets(path, modes, static=True):
    lines = ['name = "three_modes"']
    for f, z, dof in modes:
        lines += ["[[modes]]", f"frequency_hz = {f}", f"damping_ratio = {z}", f'dominant_dof = "{dof}"']
    if static:
        lines += ["[static_loads]", 'target = "scale_N"',
                  "scale_N = [58000.0, 68000.0, 60000.0, 81000.0, 65000.0, 90000.0]"]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_modes_match_a_user_targets_file_by_frequency(tmp_path):
    path = _write_targets(tmp_path / "t.toml", [(0.8, 0.7, "z_s"), (1.9, 0.9, "z_c"), (7.0, 0.05, "q_t")])
    res = modal_analysis(load_truck(), match=path)
    rows = res.comparison()
    assert [r["thesis_hz"] for r in rows] == [0.8, 1.9, 7.0]
    f = np.array([m.frequency_hz for m in res.modes])
    # independent: without shapes each target takes the model mode nearest in log frequency (distinct here)
    for r in rows:
        assert r["frequency_hz"] == f[np.argmin(np.abs(np.log(f / r["thesis_hz"])))]
    assert modal_analysis(load_truck(), match=False).thesis_match == ()


def test_calibration_fits_the_targets_it_is_given(tmp_path):
    from ride_opt.analysis.calibration import calibrate

    path = _write_targets(tmp_path / "t.toml", [(0.8, 0.7, "z_s"), (7.0, 0.05, "q_t")])
    res = calibrate("baseline_rear_cab", targets=path, max_nfev=2)
    assert [r["thesis_hz"] for r in res.modes] == [0.8, 7.0]
    assert [r["thesis_N"] for r in res.static] == [58000.0, 68000.0, 60000.0, 81000.0, 65000.0, 90000.0]


def test_bad_targets_files_name_the_field(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[[modes]]\nfrequency_hz = 1.0\ndamping_ratio = 0.1\ncolour = 1\n")
    with pytest.raises(ProblemFileError, match=r"unknown key 'modes\[0\]\.colour'"):
        load_targets(p)
    p.write_text("[[modes]]\nfrequency_hz = -1.0\ndamping_ratio = 0.1\n")
    with pytest.raises(ParameterError, match=r"modes\[0\]\.frequency_hz"):
        load_targets(p)
    with pytest.raises(ProblemFileError, match="thesis_baseline"):
        load_targets("no_such_targets")


def test_cli_modes_and_calibrate_take_targets(tmp_path, capsys):
    from ride_opt.cli import build_parser, main

    path = _write_targets(tmp_path / "t.toml", [(0.8, 0.7, "z_s"), (7.0, 0.05, "q_t")])
    assert main(["modes", "--targets", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["thesis_hz"] for r in out["thesis_comparison"]] == [0.8, 7.0]
    assert build_parser().parse_args(["calibrate", "--targets", str(path)]).targets == str(path)


# ------------------------------------------------------------------ RLS on signals

def test_rls_estimator_does_not_import_a_simulator():
    code = ("import sys, ride_opt.control.rls; "
            "print([m for m in sys.modules if m.startswith('ride_opt.analysis')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_mpc_problems_take_any_registered_road_with_the_truck_preview():
    from ride_opt.bench.mpc_suite import MPCProblem

    p = MPCProblem(name="iso", road="iso_C", speed_mph=30.0, duration_s=10.0)   # a registered ISO 8608 road
    assert p.road == "iso_C" and p.preview_source == "truck"
    with pytest.raises(ParameterError, match="road = 'iso_C'.*smooth_highway"):
        MPCProblem(name="iso", road="iso_C", speed_mph=30.0, duration_s=10.0, preview_source="synthetic")
