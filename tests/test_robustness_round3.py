"""The third robustness round of the command line: light parsing, and one mechanism per class of bad input.

Each class has its mechanism in one place and a test here:

* parsing (``--help``, a refused flag) imports none of the numerical stack (the speed of it is
  measured by ``benchmarks/bench_cli_help.py``, not asserted here);
* no abbreviated flags, and a command group without its sub-command is a usage error (exit 2);
* outputs that cannot be written are refused before any work (:func:`ride_opt.cli.checks.output_dir`,
  :func:`ride_opt.cli.checks.output_file`);
* input files are read through one bounded reader (:func:`ride_opt.files.read_input_text`);
* errors name the user's flag, or the file and its key;
* sizes have a bound before anything is allocated;
* relative paths inside a file are resolved against the file's folder;
* ``export-controller`` takes ``--json`` and never writes into a folder it did not write.
"""

import contextlib
import io
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from _cli import run_cli

from ride_opt.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("numpy", "scipy", "casadi", "matplotlib", "osqp", "tomlkit")


def assert_one_line_error(code, err, *words):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], lines[0]


def _subcommands(parser):
    import argparse

    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


# ------------------------------------------------------------------------------------- light parsing
def test_parsing_help_and_refusals_import_no_numerical_library():
    """Building every parser, formatting every help text and refusing bad flags leave numpy, scipy, CasADi,
    matplotlib, OSQP and tomlkit unimported (they are imported when a command runs)."""
    code = textwrap.dedent(f"""
        import contextlib, io, sys
        from ride_opt.cli import build_parser, main
        import argparse
        parser = build_parser()
        parser.format_help()
        def subs(p):
            for a in p._actions:
                if isinstance(a, argparse._SubParsersAction):
                    for q in a.choices.values():
                        q.format_help()
                        subs(q)
        subs(parser)
        bad = [["ride", "--duration", "1e9"], ["ride", "--controller", "nope"],
               ["sweep", "quick_demo", "--out", "/tmp/x", "--workers", "0"], ["frame-study", "--n", "1"],
               ["optimize-mounts", "--starts", "0"], ["optimize-damping", "--grid", "1"],
               ["mpc-bench", "--optimality", "--problems", "0"], ["reproduce", "--out", "/tmp/x", "--stages", "x"],
               ["export-controller", "--variant", "nmpc_sqp", "--horizon", "0", "--out", "/tmp/x"],
               ["validate-bump", "--speed-mph", "0"], ["bench", "controllers", "--passes", "0"], ["list", "x"],
               ["ride", "--bogus"], ["ride", "--sensor-latency-ms", "-5", "--controller", "qp_mpc", "--preview", "road_sensor"],
               ["ride", "--lookahead-m", "1e9", "--controller", "qp_mpc", "--preview", "road_sensor"],
               ["sweep", "quick_demo", "--out", "/sys/x"], [], ["bench"]]
        for argv in bad:
            with contextlib.redirect_stderr(io.StringIO()):
                try:
                    code = main(argv)
                except SystemExit as exc:
                    code = exc.code
            assert code == 2, (argv, code)
        print(sorted({{m.split(".")[0] for m in sys.modules}} & set({HEAVY!r})))
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout


# ------------------------------------------------------------------------ abbreviations and command groups
def test_every_parser_refuses_abbreviated_flags():
    parser = build_parser()
    stack = [parser]
    while stack:
        p = stack.pop()
        assert p.allow_abbrev is False, p.prog
        for a in p._actions:
            if hasattr(a, "choices") and isinstance(a.choices, dict):
                stack += list(a.choices.values())


@pytest.mark.parametrize("argv, flag", [
    (["ride", "--speed", "30"], "--speed 30"),
    (["ride", "--speed-mph", "40", "--speed", "30"], "--speed 30"),
    (["ride", "--dur", "30"], "--dur"),
    (["sweep", "quick_demo", "--o", "x"], "--o"),
])
def test_abbreviated_flags_are_errors(argv, flag):
    code, out, err = run_cli(argv)
    assert_one_line_error(code, err, flag)


@pytest.mark.parametrize("argv, metavar", [([], "COMMAND"), (["bench"], "BENCH")])
def test_a_command_group_without_its_command_prints_usage_and_exits_2(argv, metavar):
    code, out, err = run_cli(argv)
    lines = err.strip().splitlines()
    assert code == 2 and out == ""
    assert lines[0].startswith("usage: ride-opt") and len(lines) == 2, err
    assert f"a {metavar} is required" in lines[1] and "Traceback" not in err


# ---------------------------------------------------------------------------- outputs that cannot be written
def _unwritable(tmp_path):
    """Locations no output can go to, whatever the user's privileges: a path under a regular file, and
    (where the kernel mounts them) under /sys and /proc, which refuse new files even to root."""
    (tmp_path / "file").write_text("x")
    out = [str(tmp_path / "file" / "sub")]
    out += [d + "/ride_opt_out" for d in ("/sys", "/proc") if os.path.isdir(d + "/self" if d == "/proc" else d)]
    return out


WRITERS = [  # (argv before the output flag, output flag, argv after it)
    (["ride", "--duration", "3"], "--plots", []),
    (["frame-study", "--n", "2"], "--plots", []),
    (["validate-bump"], "--plots", []),
    (["optimize-mounts", "--starts", "1"], "--plots", []),
    (["optimize-damping", "--grid", "2"], "--plots", []),
    (["sweep", "quick_demo", "--workers", "1"], "--out", []),
    (["reproduce", "--quick", "--stages", "modes"], "--out", []),
    (["export-controller", "--variant", "nmpc_sqp", "--horizon", "2", "--no-build"], "--out", []),
]


#: the ride_opt.api argument each output flag sets
API_ARGUMENT = {"--plots": "plots_dir", "--out": "out_dir"}


@pytest.mark.parametrize("before, flag, after", WRITERS, ids=[w[0][0] for w in WRITERS])
def test_outputs_that_cannot_be_written_are_refused_before_work(before, flag, after, tmp_path, monkeypatch):
    import ride_opt.checks as checks  # the one output check (the API's and, re-exported, the CLI's)

    # the refusal must come from the one output check, before anything is computed
    calls = []
    real = checks.output_dir
    monkeypatch.setattr(checks, "output_dir", lambda f, p: (calls.append(f), real(f, p))[1])
    for target in _unwritable(tmp_path):
        calls.clear()
        code, out, err = run_cli(before + [flag, target] + after)
        assert_one_line_error(code, err, flag)
        # the check runs in the API (ride_opt.api) on its argument, the CLI names the flag in the error
        assert flag in calls or API_ARGUMENT[flag] in calls
    assert not any(p.name.startswith(".ride-opt-probe") for p in tmp_path.rglob("*"))


def test_figure_file_checked_before_the_sweep(tmp_path):
    (tmp_path / "file").write_text("x")
    for figure, words in [(tmp_path / "file" / "h.png", ["--figure", "folder"]), (tmp_path, ["--figure", ".png"]),
                          (tmp_path / "h.svg", ["--figure", ".png"])]:
        code, out, err = run_cli(["mpc-bench", "--problem", "horizon_sweep", "--quick", "--figure", figure])
        assert_one_line_error(code, err, *words)
    if os.path.isdir("/sys"):
        code, out, err = run_cli(["mpc-bench", "--problem", "horizon_sweep", "--quick", "--figure", "/sys/h.png"])
        assert_one_line_error(code, err, "--figure", "/sys/h.png")


def test_output_check_leaves_no_trace(tmp_path):
    """A new output folder is created for the probe and removed again with the parents it needed."""
    from ride_opt.cli import checks

    target = tmp_path / "a" / "b" / "c"
    assert checks.output_dir("--out", target) == target
    assert list(tmp_path.iterdir()) == []
    assert checks.output_dir("--out", tmp_path) == tmp_path and list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------- input files: one bounded reader
def _bad_inputs(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    zero = tmp_path / "zero.toml"
    zero.symlink_to("/dev/zero")
    latin = tmp_path / "latin1.toml"
    latin.write_bytes('name = "Gr\xfcn"\n'.encode("latin-1"))
    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(10 * 2**20 + 1)    # sparse: 10 MiB + 1 byte
    return {fifo: "FIFO", zero: "character device", latin: "not UTF-8", big: "10 MiB"}


@pytest.mark.parametrize("argv", [
    ["modes", "--truck", "{}"],
    ["ride", "--truck", "{}", "--duration", "3"],
    ["sweep", "{}", "--out", "{out}"],
    ["optimize-mounts", "--problem", "{}"],
    ["optimize-damping", "--problem", "{}"],
    ["mpc-bench", "--problem", "{}", "--quick"],
    ["export-controller", "--variant", "nmpc_sqp", "--horizon", "2", "--no-build", "--out", "{out}", "--problem", "{}"],
], ids=lambda a: a[0])
def test_input_files_that_are_not_what_they_claim(argv, tmp_path):
    import threading

    for path, words in _bad_inputs(tmp_path).items():
        args = [a.replace("{}", str(path)).replace("{out}", str(tmp_path / "out")) for a in argv]
        result = {}
        t = threading.Thread(target=lambda: result.update(r=run_cli(args)), daemon=True)
        t.start()
        t.join(60)   # a FIFO read would block for ever, /dev/zero would fill the memory
        assert "r" in result, f"{args} did not return"
        code, out, err = result["r"]
        assert_one_line_error(code, err, path.name, words)


def test_bounded_reader_directly(tmp_path):
    from ride_opt.errors import ProblemFileError
    from ride_opt.files import read_input_text

    ok = tmp_path / "ok.toml"
    ok.write_text("a = 'Grün'\n", encoding="utf-8")
    assert read_input_text(ok) == "a = 'Grün'\n"
    with pytest.raises(ProblemFileError, match="at most 4 bytes"):
        read_input_text(ok, max_bytes=4)
    with pytest.raises(ProblemFileError, match="a directory"):
        read_input_text(tmp_path)
    with pytest.raises(ProblemFileError, match="does not exist"):
        read_input_text(tmp_path / "nope.toml")
    for path, words in _bad_inputs(tmp_path).items():
        with pytest.raises(ProblemFileError, match=words.replace(" ", ".")):
            read_input_text(path, "truck file")


def test_every_toml_input_goes_through_the_bounded_reader():
    """No module outside the reader opens a TOML input by itself (structural: the source is searched)."""
    import re

    allowed = {"ride_opt/files.py", "ride_opt/params.py",
               # owned elsewhere (the MPC problem loader); the command line checks its files first
               "ride_opt/bench/mpc_suite.py"}
    offenders = []
    for path in (ROOT / "ride_opt").rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        if rel in allowed:
            continue
        text = path.read_text()
        if re.search(r"tomllib\.loads?\(|tomlkit\.parse\((?!read_input_text)", text):
            offenders.append(rel)
    assert offenders == []


# -------------------------------------------------------------------------- errors name the user's flag
@pytest.mark.parametrize("argv, words", [
    (["ride", "--duration", "2.05"], ["--duration", "[3, 3600]"]),
    (["ride", "--duration", "1e-9"], ["--duration"]),
    (["ride", "--controller", "qp_mpc", "--preview", "road_sensor", "--sensor-latency-ms", "-5"],
     ["--sensor-latency-ms", "[0, 1000] ms"]),
    (["ride", "--controller", "qp_mpc", "--preview", "road_sensor", "--sensor-rate-hz", "1e12"],
     ["--sensor-rate-hz", "[10, 20000] Hz"]),
    (["ride", "--controller", "qp_mpc", "--preview", "road_sensor", "--sensor-noise-mm", "nan"], ["--sensor-noise-mm"]),
    # a size without a bound: 278 GiB were allocated for this before
    (["ride", "--controller", "qp_mpc", "--preview", "road_sensor", "--lookahead-m", "1e9"],
     ["--lookahead-m", "(0, 200] m"]),
    # silently ignored before
    (["ride", "--controller", "qp_mpc", "--preview", "oracle", "--lookahead-m", "5"], ["--lookahead-m", "road_sensor"]),
    (["ride", "--sensor-latency-ms", "5"], ["--sensor-latency-ms", "road_sensor"]),
])
def test_ride_errors_name_the_flag_before_work(argv, words, monkeypatch):
    import ride_opt.analysis.ride as ride_mod

    monkeypatch.setattr(ride_mod, "run_ride", lambda *a, **k: pytest.fail("the ride started"))
    code, out, err = run_cli(argv)
    assert_one_line_error(code, err, *words)
    for internal in ("tau_s", "latency_ms =", "rate_hz =", "array of shape"):
        assert internal not in err


def test_ride_sensor_flags_use_the_sweep_bounds_and_the_sensor_defaults():
    """One description: the ride flags' bounds are the sweep axes' (ride_opt.limits), their defaults the sensor's."""
    import dataclasses

    from ride_opt.cli.commands.ride import SENSOR_FLAGS
    from ride_opt.control.preview.road import RoadSensorSpec
    from ride_opt.sweep.preview import SENSOR_AXES

    defaults = {f.name: f.default for f in dataclasses.fields(RoadSensorSpec)}
    for flag, (field, _, unit, bounds, default) in SENSOR_FLAGS.items():
        assert defaults[field] == default, flag
        axis = SENSOR_AXES.get(flag[2:].replace("-", "_"))
        if axis is not None:
            assert axis[:3] == (unit, *bounds), flag


def test_sensor_spec_error_is_renamed_to_the_flag():
    from ride_opt.cli import checks
    from ride_opt.errors import ParameterError

    with pytest.raises(ParameterError, match=r"^--sensor-latency-ms = -1"):
        with checks.fields_as_flags({"latency_ms": "--sensor-latency-ms"}):
            raise ParameterError("latency_ms", -1, "a number >= 0")
    with pytest.raises(ParameterError, match=r"^other = 1"):  # a field without a flag is left alone
        with checks.fields_as_flags({"latency_ms": "--sensor-latency-ms"}):
            raise ParameterError("other", 1, "x")


# ------------------------------------------------------------------------------------ design files
def _design(tmp_path, text, name="d.toml", folder="designs"):
    d = tmp_path / folder
    d.mkdir(parents=True, exist_ok=True)
    src = (ROOT / "problems" / "design" / "rear_cab_mounts.toml").read_text()
    path = d / name
    path.write_text(text(src))
    return path


def test_design_truck_path_is_relative_to_the_design_file(tmp_path, monkeypatch):
    import re

    from ride_opt.design.problem import load_design_problem

    (tmp_path / "trucks").mkdir()
    truck = (ROOT / "problems" / "trucks" / "baseline_rear_cab.toml").read_text()
    (tmp_path / "trucks" / "x.toml").write_text(re.sub(r'(?m)^name = .*$', 'name = "next_to_the_design"', truck))
    path = _design(tmp_path, lambda s: re.sub(r'(?m)^truck = .*$', 'truck = "../trucks/x.toml"', s))
    # a decoy where the working directory would resolve the same relative path
    elsewhere = tmp_path / "cwd" / "sub"
    elsewhere.mkdir(parents=True)
    (tmp_path / "cwd" / "trucks").mkdir()
    (tmp_path / "cwd" / "trucks" / "x.toml").write_text(re.sub(r'(?m)^name = .*$', 'name = "decoy"', truck))
    monkeypatch.chdir(elsewhere)
    assert load_design_problem(path).truck.name == "next_to_the_design"
    (tmp_path / "trucks" / "x.toml").unlink()
    code, out, err = run_cli(["optimize-mounts", "--problem", path])
    assert_one_line_error(code, err, "trucks/x.toml", "does not exist")


@pytest.mark.parametrize("cab, lever, words", [
    ("rear", 5.0, ["mounts.min_cab_lever_m = 5", "at most 2.692 m"]),
    ("full", 2.0, ["mounts = ", "feasible design"]),
])
def test_design_without_a_feasible_point_is_refused_before_work(cab, lever, words, tmp_path, monkeypatch):
    import re

    import ride_opt.design.space as space

    monkeypatch.setattr(space, "minimise", lambda *a, **k: pytest.fail("the optimisation started"))
    src = "rear_cab_mounts" if cab == "rear" else "full_cab_mounts"
    path = tmp_path / f"{src}_lever.toml"
    path.write_text(re.sub(r"(?m)^min_cab_lever_m = .*$", f"min_cab_lever_m = {lever}",
                           (ROOT / "problems" / "design" / f"{src}.toml").read_text()))
    code, out, err = run_cli(["optimize-mounts", "--problem", path])
    assert_one_line_error(code, err, path.name, *words)
    assert "empty sequence" not in err


# ------------------------------------------------------------------------------ export-controller's folder
def test_export_controller_refuses_a_folder_of_the_users_and_takes_json(tmp_path, monkeypatch):
    import ride_opt.bench.c_export as c_export
    from ride_opt.control.mpc.export import ExportResult

    def fake_export(variant, horizon, out_dir, **kw):  # writes what the real export writes (names only)
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        for name in ("Makefile", "bench.c", "ride_mpc.c"):
            (out / name).write_text(f"generated {variant}\n")
        return ExportResult(str(out), variant, horizon, sorted(p.name for p in out.iterdir()), 10, False,
                            "build not requested")

    monkeypatch.setattr(c_export, "export_controller", fake_export)
    user = tmp_path / "user"
    user.mkdir()
    (user / "Makefile").write_text("my own\n")
    base = ["export-controller", "--variant", "nmpc_sqp", "--horizon", "5", "--no-build"]
    code, out, err = run_cli(base + ["--out", user])
    assert_one_line_error(code, err, "--out", "did not write (Makefile)")
    assert (user / "Makefile").read_text() == "my own\n"

    mine = tmp_path / "export"
    code, out, err = run_cli(base + ["--out", mine, "--json"])
    assert code == 0, err
    data = json.loads(out)
    assert data["variant"] == "nmpc_sqp" and data["out_dir"] == str(mine)
    manifest = json.loads((mine / ".ride_opt_export.json").read_text())
    assert manifest["files"] == ["Makefile", "bench.c", "ride_mpc.c"]
    (mine / "Makefile").write_text("edited\n")
    code, out, err = run_cli(base + ["--out", mine])          # its own earlier output may be replaced
    assert code == 0 and (mine / "Makefile").read_text() == "generated nmpc_sqp\n", err
    (mine / "notes.txt").write_text("mine\n")
    code, out, err = run_cli(base + ["--out", mine])
    assert_one_line_error(code, err, "--out", "notes.txt")


# ----------------------------------------------------------------------------- examples write nowhere else
def test_sweep_demo_writes_into_a_temporary_folder_not_the_working_directory(tmp_path, monkeypatch):
    import importlib.util

    spec = importlib.util.spec_from_file_location("sweep_demo", ROOT / "examples" / "sweep_demo.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    seen = {}

    class Stop(Exception):
        pass

    def fake_run(spec_, out, **kw):
        seen["out"] = Path(out)
        raise Stop

    import ride_opt.api

    monkeypatch.setattr(ride_opt.api, "sweep", fake_run)   # the example runs ro.sweep (ride_opt.api.sweep)
    monkeypatch.chdir(tmp_path)
    with contextlib.redirect_stdout(io.StringIO()), pytest.raises(Stop):
        mod.main(["--quick"])
    assert tmp_path not in seen["out"].absolute().parents and seen["out"].absolute() != tmp_path
    assert list(tmp_path.iterdir()) == []
    seen["out"].rmdir()
