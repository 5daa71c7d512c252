"""Robustness of the MPC surfaces: problem files, ``mpc-bench`` rows, ``export-controller`` and its ``bench``,
and ``calibrate --write`` (one mechanism per class, a test per class).

* MPC problem files are read through the bounded reader and their road-sensor keys are checked
  against the bounds of :mod:`ride_opt.limits` that the ``ride`` flags and the sweep axes use
  (:data:`ride_opt.control.preview.road.SENSOR_BOUNDS`); a repeated preview source is refused;
* a value that is not computed is null in JSON and ``-`` in the table, never a made-up 0;
* the long ``export-controller`` build says so first, and the exported ``bench`` refuses what it does not know;
* ``calibrate --write`` writes only into a truck file the user named by path, never into the shipped ones.
"""

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from _cli import run_cli
from test_robustness_round3 import assert_one_line_error

ROOT = Path(__file__).resolve().parent.parent
MPC = ROOT / "problems" / "mpc"


def _problem(tmp_path, src, name, **changes):
    """A copy of ``problems/mpc/<src>.toml`` named ``name`` with top-level ``key = value`` lines replaced/added."""
    text = (MPC / f"{src}.toml").read_text()
    for key, value in changes.items():
        text = re.sub(rf"(?m)^{key} = .*\n", "", text) + f"{key} = {value}\n"
    path = tmp_path / name
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------ 1. MPC problem files
@pytest.mark.parametrize("key, value, allowed", [
    ("lookahead_m", "1e9", "(0, 200] m"),
    ("lookahead_m", "0.0", "(0, 200] m"),
    ("sensor_rate_hz", "1e12", "[10, 20000] Hz"),
    ("sensor_rate_hz", "5.0", "[10, 20000] Hz"),
    ("sensor_latency_ms", "1e9", "[0, 1000] ms"),
    ("sensor_latency_ms", "-5.0", "[0, 1000] ms"),
    ("sensor_noise_mm", "1e12", "[0, 50] mm"),
    ("sensor_noise_mm", "nan", "[0, 50] mm"),
])
def test_problem_sensor_keys_have_the_ride_flag_bounds(key, value, allowed, tmp_path, monkeypatch):
    """Refused before any run, naming the file and the key, with the bounds the ride flags print."""
    import ride_opt.bench.preview_suite as preview_suite
    import ride_opt.study.stage_control as stage_control

    monkeypatch.setattr(preview_suite, "run_preview_ride", lambda *a, **k: pytest.fail("a run started"))
    monkeypatch.setattr(stage_control, "run_mpc_suite", lambda *a, **k: pytest.fail("the suite started"))
    path = _problem(tmp_path, "preview_road_sensor_gravel", "gravel.toml", **{key: value})
    code, out, err = run_cli(["mpc-bench", "--problem", path, "--quick"])
    assert_one_line_error(code, err, f"gravel.toml: {key} = ", f"expected a number in {allowed}")
    flag = {"lookahead_m": "--lookahead-m"}.get(key, "--" + key.replace("_", "-"))
    code, _, ride_err = run_cli(["ride", "--controller", "qp_mpc", "--preview", "road_sensor", flag, value])
    assert code == 2 and allowed in ride_err, ride_err          # the same bounds on the ride flag


def test_one_description_of_the_sensor_bounds():
    """Problem keys, ride flags and sweep axes all take their bounds from SENSOR_BOUNDS (ride_opt.limits)."""
    from ride_opt import limits
    from ride_opt.bench.mpc_suite import SENSOR_KEYS
    from ride_opt.cli.commands.ride import SENSOR_FLAGS
    from ride_opt.control.preview.road import SENSOR_BOUNDS, RoadSensorSpec
    from ride_opt.errors import ParameterError
    from ride_opt.sweep.preview import SENSOR_AXES

    assert SENSOR_BOUNDS["rate_hz"][1] == limits.SENSOR_RATE_HZ
    assert sorted(SENSOR_KEYS.values()) == sorted(SENSOR_BOUNDS)
    for flag, (field, _, unit, bounds, _) in SENSOR_FLAGS.items():
        assert SENSOR_BOUNDS[field][:2] == (unit, bounds), flag
    for key, field in SENSOR_KEYS.items():
        if key in SENSOR_AXES:
            unit, lo, hi, open_low = SENSOR_AXES[key]
            assert SENSOR_BOUNDS[field] == (unit, (lo, hi), open_low), key
    # the Python API refuses what the files refuse (no 278 GiB look-ahead buffer from Python either)
    for field, bad in (("lookahead_m", 1e9), ("noise_mm", 51.0), ("latency_ms", 1001.0), ("rate_hz", 1e12)):
        with pytest.raises(ParameterError) as ei:
            RoadSensorSpec(**{field: bad})
        assert ei.value.field == field
    spec = RoadSensorSpec(lookahead_m=200.0, noise_mm=50.0, latency_ms=1000.0, rate_hz=20000.0)  # the bounds are in
    assert (spec.lookahead_m, spec.rate_hz) == (200.0, 20000.0)


def test_sensor_keys_without_road_sensor_are_refused_not_ignored(tmp_path):
    from ride_opt.bench.mpc_suite import load_problem
    from ride_opt.errors import ParameterError

    path = _problem(tmp_path, "gravel_40mph_n10", "n10.toml", lookahead_m="5.0")
    with pytest.raises(ParameterError, match=r"^n10\.toml: lookahead_m = 5\.0 .*'road_sensor' in preview_source"):
        load_problem(path)


def test_duplicate_preview_sources_are_refused(tmp_path):
    path = _problem(tmp_path, "preview_road_sensor_gravel", "dup.toml",
                    preview_source='["oracle", "road_sensor", "oracle"]')
    code, out, err = run_cli(["mpc-bench", "--problem", path, "--quick"])
    assert_one_line_error(code, err, "dup.toml: preview_source = ", "without repetitions")


def test_shipped_problems_still_load():
    from ride_opt.bench.horizon import is_horizon_sweep
    from ride_opt.bench.mpc_suite import load_problem

    plain = [p for p in sorted(MPC.glob("*.toml")) if not is_horizon_sweep(p)]
    assert len(plain) >= 9
    road_sensor = [load_problem(p) for p in plain if "road_sensor" in load_problem(p).preview_sources]
    assert len(road_sensor) == 4          # preview_road_sensor_* and preview_sensor_errors_* (gravel, smooth)
    assert [(p.lookahead_m, p.sensor_noise_mm, p.sensor_latency_ms, p.sensor_rate_hz) for p in road_sensor] == \
        [(10.0, 1.0, 10.0, 1000.0)] * 4


def test_problem_loader_reads_through_the_bounded_reader(tmp_path, monkeypatch):
    """A FIFO, a symlink to /dev/zero, a file above the bound and non-UTF-8 bytes: one line naming the file."""
    import os
    import threading

    from ride_opt import limits
    from ride_opt.bench.mpc_suite import load_problem
    from ride_opt.errors import ProblemFileError

    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    zero = tmp_path / "zero.toml"
    zero.symlink_to("/dev/zero")
    latin = tmp_path / "latin.toml"
    latin.write_bytes((MPC / "gravel_40mph_n10.toml").read_bytes() + b'description = "gr\xfcn"\n')
    big = tmp_path / "big.toml"
    shutil.copy(MPC / "gravel_40mph_n10.toml", big)
    for path, words in ((fifo, "FIFO"), (zero, "character device"), (latin, "not UTF-8"), (big, "at most 100 bytes")):
        if path == big:
            monkeypatch.setattr(limits, "INPUT_FILE_BYTES", 100)
        result = {}

        def load(p=path):
            try:
                load_problem(p)
            except ProblemFileError as exc:
                result["err"] = str(exc)

        t = threading.Thread(target=load, daemon=True)
        t.start()
        t.join(30)
        assert path.name in result.get("err", "") and words in result["err"], (path, result)
    source = (ROOT / "ride_opt" / "bench" / "mpc_suite.py").read_text()
    assert "tomllib" not in source and "read_text(" not in source


# ------------------------------------------------------------------ 2. values not computed are not 0.0
def test_truck_loop_rows_report_no_made_up_unweighted_rms(tmp_path):
    """A truck-loop row's unweighted RMS is null (JSON) and '-' (table); a 1-d.o.f. row's is computed."""
    import numpy as np

    from ride_opt.analysis.seat_loop import simulate_seat
    from ride_opt.bench.mpc_suite import (
        BenchResult,
        _build_controller,
        base_acceleration,
        format_table,
        load_problem,
        run_problem,
    )
    from ride_opt.models.seat import SeatParameters

    truck_path = _problem(tmp_path, "preview_road_sensor_gravel", "truck_loop.toml", variants='["passive"]',
                          quick_duration_s="3.0")
    truck_rows = run_problem(load_problem(truck_path), quick=True)
    seat_prob = load_problem(_problem(tmp_path, "gravel_40mph_weighted", "seat.toml", variants='["passive"]',
                                      quick_duration_s="3.0"))
    seat_rows = run_problem(seat_prob, quick=True)
    assert [r.unweighted_rms_m_s2 for r in truck_rows] == [None]
    # the 1-d.o.f. value is the RMS of the seat acceleration of the same run, recomputed here
    w, _ = base_acceleration(seat_prob, 3.0)
    res = simulate_seat(_build_controller("passive", seat_prob), w, seat_prob.dt,
                        seat=SeatParameters(c_min=seat_prob.c_min, c_max=seat_prob.c_max,
                                            c_passive=seat_prob.c_passive))
    expected = float(np.sqrt(np.mean(res.seat_accel ** 2)))
    assert expected > 0.1                                       # gravel: order 1 m/s^2, not a zero
    assert seat_rows[0].unweighted_rms_m_s2 == pytest.approx(expected, rel=1e-12)
    result = BenchResult(rows=truck_rows + seat_rows)
    data = json.loads(json.dumps(result.to_dict()))
    assert data["results"][0]["unweighted_rms_m_s2"] is None
    lines = format_table(result).splitlines()
    col = lines[0].index("rms m/s2")
    cell = lambda line: line[col:col + len("rms m/s2")].strip()   # noqa: E731
    assert cell(lines[2]) == "-"
    assert float(cell(lines[3])) == pytest.approx(expected, abs=5e-5)


# ------------------------------------------------------------- 3. export-controller: long builds, bench args
@pytest.fixture(scope="module")
def stub_bench(tmp_path_factory):
    """The exported bench.c compiled against a stub step (N = 3, returns c_prev): its argument handling only."""
    from ride_opt.runtime.casadi_compile import find_c_compiler

    cc = find_c_compiler()
    if cc is None:
        pytest.skip("no C compiler")
    d = tmp_path_factory.mktemp("bench")
    shutil.copy(ROOT / "ride_opt" / "control" / "mpc" / "export" / "templates" / "bench.c", d / "bench.c")
    (d / "ride_mpc.h").write_text(
        "#define RIDE_MPC_N 3\ntypedef struct { double c_prev; } ride_mpc_state;\n"
        "void ride_mpc_init(ride_mpc_state *s);\n"
        "int ride_mpc_step_ex(ride_mpc_state *s, const double *x0, const double *w, double c_prev, double *c, "
        "double *info, double *traj);\n")
    (d / "stub.c").write_text(
        '#include "ride_mpc.h"\nvoid ride_mpc_init(ride_mpc_state *s) { s->c_prev = 0; }\n'
        "int ride_mpc_step_ex(ride_mpc_state *s, const double *x0, const double *w, double c_prev, double *c, "
        "double *info, double *traj) { (void)s; (void)x0; (void)w; (void)info; (void)traj; *c = c_prev; "
        "return 0; }\n")
    # two steps: stroke, rate, 3 preview samples, previous damping, the Python damping (= previous: diff 0)
    (d / "replay.txt").write_text("2 3\n" + "0x0p+0 0x0p+0 0x1p+0 0x1p+0 0x1p+0 0x1.6dp+9 0x1.6dp+9\n" * 2)
    subprocess.run([cc, "-std=c99", "-O0", "-o", str(d / "bench"), str(d / "bench.c"), str(d / "stub.c"), "-lm"],
                   check=True, capture_output=True)
    return d


@pytest.mark.parametrize("args, message", [
    (["--bogus"], "unknown option: --bogus"),
    (["-x"], "unknown option: -x"),
    (["--repeat"], "missing value: --repeat"),
    (["--repeat", "0"], "--repeat expects an integer 1 to 1000000, got: 0"),
    (["--repeat", "3x"], "--repeat expects an integer 1 to 1000000, got: 3x"),
    (["replay.txt", "other.txt"], "more than one replay file: other.txt"),
])
def test_exported_bench_refuses_unknown_arguments(stub_bench, args, message):
    proc = subprocess.run([str(stub_bench / "bench"), *args], capture_output=True, text=True, cwd=stub_bench)
    assert proc.returncode == 2, proc
    assert proc.stdout == ""
    assert proc.stderr.splitlines() == [f"bench: {message}",
                                        "usage: bench [--json] [--repeat R] [replay.txt]  (R: an integer 1 to 1000000)"]


def test_exported_bench_runs_what_it_knows_and_never_replays_another_file(stub_bench, tmp_path):
    run = lambda *a: subprocess.run([str(stub_bench / "bench"), *a], capture_output=True, text=True,  # noqa: E731
                                    cwd=tmp_path)
    proc = run("--json", "--repeat", "2")                       # replay.txt next to the executable
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert (data["steps"], data["repeat"], data["horizon"], data["max_abs_diff_vs_python"]) == (2, 2, 3, 0.0)
    assert run("--help").returncode == 0
    proc = run(str(tmp_path / "missing.txt"))                   # a named file is never swapped for replay.txt
    assert proc.returncode == 2 and "cannot open" in proc.stderr and proc.stdout == ""


# ------------------------------------------------------------------------- 4. calibrate --write
def _no_fit(monkeypatch):
    import ride_opt.analysis.calibration as calibration

    class Fitted(Exception):
        pass

    def fit(*a, **k):
        raise Fitted

    monkeypatch.setattr(calibration, "calibrate", fit)
    return Fitted


def test_calibrate_write_refuses_the_shipped_truck_files(tmp_path, monkeypatch):
    from ride_opt.params import PROBLEMS_DIR

    _no_fit(monkeypatch)
    shipped = PROBLEMS_DIR / "trucks" / "baseline_rear_cab.toml"
    before = shipped.read_bytes()
    link = tmp_path / "link.toml"
    link.symlink_to(shipped)
    for truck, words in (("baseline_rear_cab", ["--truck = 'baseline_rear_cab'", "copy it first"]),
                         (shipped, ["outside the package's problem files", "copy it first"]),
                         (link, ["link.toml", "outside the package's problem files"])):
        code, out, err = run_cli(["calibrate", "--truck", truck, "--write"])
        assert_one_line_error(code, err, *words)
    code, out, err = run_cli(["calibrate", "--write"])          # the default truck is a shipped one too
    assert_one_line_error(code, err, "--truck = 'baseline_rear_cab'")
    assert shipped.read_bytes() == before


def test_calibrate_write_takes_a_copy_the_user_named(tmp_path, monkeypatch):
    from ride_opt.analysis.calibration import CalibrationResult, user_truck_file, write_calibration
    from ride_opt.errors import ParameterError
    from ride_opt.params import PROBLEMS_DIR

    fitted = _no_fit(monkeypatch)
    shipped = PROBLEMS_DIR / "trucks" / "baseline_rear_cab.toml"
    mine = tmp_path / "my_truck.toml"
    shutil.copy(shipped, mine)
    with pytest.raises(fitted):                                 # accepted: the fit starts
        run_cli(["calibrate", "--truck", mine, "--write"])
    assert user_truck_file(mine) == mine
    # the library refuses too (the Python API cannot rewrite a shipped file either)
    res = CalibrationResult(values={"kt_1": 1.0}, start={}, bounds={}, modes=[], static=[], cost=0.0, status="",
                            wall_s=0.0)
    before = shipped.read_bytes()
    with pytest.raises(ParameterError, match="outside the package's problem files"):
        write_calibration(res, shipped)
    assert shipped.read_bytes() == before


def test_export_horizon_is_bounded_with_the_reason_before_work(tmp_path, monkeypatch):
    import ride_opt.bench.c_export as c_export

    monkeypatch.setattr(c_export, "export_controller", lambda *a, **k: pytest.fail("the export started"))
    for n in ("200", "51", "0"):
        code, out, err = run_cli(["export-controller", "--variant", "nmpc_sqp", "--horizon", n, "--out",
                                  tmp_path / "c"])
        assert_one_line_error(code, err, f"--horizon = {n} ", "[1, 50]", "N = 200 would take hours")
    assert not (tmp_path / "c").exists()
    from ride_opt.errors import ParameterError

    with pytest.raises(ParameterError, match=r"^horizon = 51 "):      # the library has the same bound
        c_export.check_export_horizon(51)


def test_a_long_export_is_announced_on_stderr_before_it_starts(tmp_path, monkeypatch):
    import sys

    import ride_opt.bench.c_export as c_export
    from ride_opt.control.mpc.export import ExportResult

    seen = {}

    def fake_export(variant, horizon, out_dir, **kw):
        seen["stderr_at_start"] = sys.stderr.getvalue()       # what the user saw when the long work began
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        built = kw.get("build", True)
        return ExportResult(str(out_dir), variant, horizon, [], 10, built, "built" if built else "build not requested")

    monkeypatch.setattr(c_export, "export_controller", fake_export)
    code, out, err = run_cli(["export-controller", "--variant", "nmpc_sqp", "--horizon", "50", "--out",
                              tmp_path / "c50", "--json"])
    assert code == 0, err
    lines = seen["stderr_at_start"].splitlines()
    assert lines == ["export-controller: building the N = 50 step function of nmpc_sqp (code generation and C "
                     "compilation, about 8 min on a 2-core machine, less when the compiled step is cached) ..."]
    json.loads(out)                                            # stdout stays pure JSON
    # the model behind the note reproduces the measured N = 50 build (module notes: 231 s wall) within 5 %
    assert c_export.build_time_estimate_s(50, build=False) == pytest.approx(231, rel=0.05)
    code, out, err = run_cli(["export-controller", "--variant", "nmpc_sqp", "--horizon", "5", "--out",
                              tmp_path / "c5", "--no-build"])
    assert code == 0 and "building" not in seen["stderr_at_start"] + err, err   # a short export says nothing
