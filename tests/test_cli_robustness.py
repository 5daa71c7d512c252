"""Bad input never gives a traceback: one line naming the flag or field, exit code 2.

Covers the README's promise ("every command ... ends bad input with a one-line error and
exit code 2") command by command, the path, size, type, consistency and flag checks,
strict JSON, and a bounded property test (hypothesis) over the four problem-file schemas
and the command-line flags.
"""

import io
import json
import math
import re
import time
from pathlib import Path
from unittest import mock

import pytest
from _cli import run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ride_opt.cli import build_parser
from ride_opt.errors import ParameterError, ProblemFileError, RideOptError
from ride_opt.params import PROBLEMS_DIR, load_truck, read_toml


def assert_one_line_error(code, err, flag=None):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and "Warning" not in err
    if flag:
        assert flag in lines[0], lines[0]


def write_toml(path, data):
    """A small TOML writer (scalars, arrays, inline tables, one level of [tables]) for the fuzz test."""
    def key(k):
        return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v)))
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + "}"
        raise TypeError(type(v))

    lines = [f"{key(k)} = {value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines.append(f"[{key(k)}]")
            lines += [f"{key(kk)} = {value(vv)}" for kk, vv in v.items()]
    Path(path).write_text("\n".join(lines) + "\n")


def truck_data(name="baseline_rear_cab"):
    return read_toml(PROBLEMS_DIR / "trucks" / f"{name}.toml")


# ---------------------------------------------------------------------------------- the README promise

BAD_INPUT = {
    # command: (argv, flag or field the message must name); every case fails before any computation
    "bench": (["bench", "controllers", "--controller", "no_such_controller"], "--controller"),
    "calibrate": (["calibrate", "--truck", "{dir}"], "--truck"),
    "export-controller": (["export-controller", "--variant", "nmpc_sqp", "--horizon", "100000", "--out", "{dir}/c"],
                          "--horizon"),
    "frame-study": (["frame-study", "--n", "100000"], "--n"),
    "list": (["list", "nothing"], "KIND"),
    "modes": (["modes", "--truck", "missing.toml"], "missing.toml"),
    "mpc-bench": (["mpc-bench", "--problem", "{dir}"], "--problem"),
    "optimize-damping": (["optimize-damping", "--grid", "100000"], "--grid"),
    "optimize-mounts": (["optimize-mounts", "--problem", "rear_cab_mounts", "--grid", "5"], "--grid"),
    "reproduce": (["reproduce", "--out", "{file}", "--stages", "modes"], "--out"),
    "ride": (["ride", "--duration", "1e9"], "--duration"),
    "static-loads": (["static-loads", "--truck", "{dir}"], "--truck"),
    "sweep": (["sweep", "quick_demo", "--out", "{file}"], "--out"),
    "validate-bump": (["validate-bump", "--speed-mph", "1e-9"], "--speed-mph"),
}


def _commands():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sorted(sub.choices)


def test_every_command_has_a_bad_input_case():
    assert sorted(BAD_INPUT) == _commands()


@pytest.mark.parametrize("command", sorted(BAD_INPUT))
def test_readme_promise_one_line_error_exit_2(command, tmp_path):
    (tmp_path / "a_file").write_text("x")
    argv, flag = BAD_INPUT[command]
    argv = [a.format(dir=tmp_path, file=tmp_path / "a_file") for a in argv]
    t0 = time.perf_counter()
    code, out, err = run_cli(argv)
    assert_one_line_error(code, err, flag)
    assert out == ""
    # "before any work": well under the seconds the work takes (generous for a loaded 2-core machine)
    assert time.perf_counter() - t0 < 20.0


# ---------------------------------------------------------------------------------- item 6: paths

@pytest.mark.parametrize("argv, flag", [
    (["ride", "--plots", "{file}"], "--plots"),
    (["ride", "--plots", "{file}/sub"], "--plots"),
    (["frame-study", "--plots", "{file}"], "--plots"),
    (["optimize-mounts", "--plots", "{file}/x"], "--plots"),
    (["optimize-damping", "--plots", "{file}"], "--plots"),
    (["validate-bump", "--plots", "{file}"], "--plots"),
    (["reproduce", "--out", "{file}/x"], "--out"),
    (["sweep", "quick_demo", "--out", "{file}/x"], "--out"),
    (["ride", "--truck", "{dir}"], "--truck"),
    (["sweep", "{dir}", "--out", "{dir}/o"], "FILE"),
    (["optimize-mounts", "--problem", "{dir}"], "--problem"),
])
def test_output_and_input_paths_are_checked_before_work(argv, flag, tmp_path):
    (tmp_path / "f").write_text("x")
    code, _, err = run_cli([a.format(file=tmp_path / "f", dir=tmp_path) for a in argv])
    assert_one_line_error(code, err, flag)


def test_unwritable_output_directory(tmp_path):
    import os

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as root: every directory is writable")
        code, _, err = run_cli(["ride", "--plots", ro / "figs"])
        assert_one_line_error(code, err, "--plots")
    finally:
        ro.chmod(0o700)


# ---------------------------------------------------------------------------------- item 7: sizes

@pytest.mark.parametrize("argv, flag", [
    (["ride", "--duration", "1e9"], "--duration"),
    (["ride", "--duration", "1e5"], "--duration"),
    (["ride", "--speed-mph", "1e-9"], "--speed-mph"),
    (["ride", "--dt", "1e-7"], "--dt"),
    (["ride", "--method", "frequency", "--duration", "1e9"], "--duration"),
    (["ride", "--method", "frequency", "--duration", "-5"], "--duration"),
    (["optimize-mounts", "--grid", "100000"], "--grid"),
    (["optimize-mounts", "--starts", "100000"], "--starts"),
    (["optimize-damping", "--road", "gravel", "--grid", "41", "--duration", "600"], "--grid"),
    (["frame-study", "--n", "100000"], "--n"),
    (["reproduce", "--out", "{tmp}/r", "--workers", "0"], "--workers"),
])
def test_sizes_are_bounded(argv, flag, tmp_path):
    code, _, err = run_cli([a.format(tmp=tmp_path) for a in argv])
    assert_one_line_error(code, err, flag)


def _mpc(tmp_path, **changes):
    data = read_toml(PROBLEMS_DIR / "mpc" / "gravel_40mph_n10.toml")
    data.update(changes)
    path = tmp_path / "p.toml"
    write_toml(path, data)
    return path


@pytest.mark.parametrize("changes, field", [
    ({"duration_s": 1e9}, "duration_s"), ({"horizon": 100000}, "horizon"), ({"dt": 1e-7}, "dt"),
    ({"name": 5}, "name"), ({"seed": 10 ** 400}, "seed"), ({"speed_mph": "40"}, "speed_mph"),
])
def test_mpc_problem_sizes_and_types_rejected_before_any_run(changes, field, tmp_path):
    from ride_opt.bench import mpc_suite

    with mock.patch.object(mpc_suite, "run_problem", side_effect=AssertionError("work started")):
        code, _, err = run_cli(["mpc-bench", "--problem", _mpc(tmp_path, **changes)])
    assert_one_line_error(code, err, field)


def _sweep(**changes):
    from ride_opt.sweep.spec import sweep_from_mapping

    data = read_toml(PROBLEMS_DIR / "sweeps" / "quick_demo.toml")
    for k, v in changes.items():
        target = data["axes"] if k in ("seeds", "speed_mph", "road", "horizon") else data
        target[k] = v
    return sweep_from_mapping(data, source="quick_demo.toml")


@pytest.mark.parametrize("changes, field", [
    ({"seeds": {"start": 0, "count": 10 ** 8}}, "axes.seeds.count"),
    ({"seeds": {"start": 0, "count": 10 ** 400}}, "axes.seeds.count"),
    ({"speed_mph": ["40"]}, "axes.speed_mph[0]"),
    ({"speed_mph": [1e-9]}, "axes.speed_mph[0]"),
    ({"duration_s": 1e9}, "duration_s"),
    ({"name": 5}, "name"),
])
def test_sweep_sizes_and_types(changes, field):
    t0 = time.perf_counter()
    with pytest.raises(ParameterError) as exc:
        _sweep(**changes)
    assert exc.value.field == field
    assert time.perf_counter() - t0 < 5.0  # refused before expanding 1e8 points


# ---------------------------------------------------------------------------------- item 8: strict JSON

def _strict_loads(text):
    def bad(constant):
        raise ValueError(f"non-standard JSON constant {constant}")
    return json.loads(text, parse_constant=bad)


def test_frequency_ride_json_is_strict_and_contacts_tidy():
    code, out, err = run_cli(["ride", "--road", "gravel", "--speed-mph", "40", "--method", "frequency", "--json"])
    assert code == 0, err
    d = _strict_loads(out)
    c = d["bump_stop_contacts"]
    # Rice's expected count, known to ~1e-3: 0 or at least 0.001, never negative or 2e-11
    assert c == 0 or c >= 1e-3
    code, out, _ = run_cli(["ride", "--road", "smooth_highway", "--method", "frequency", "--json"])
    assert _strict_loads(out)["bump_stop_contacts"] == 0  # ~1e-40 on the smooth highway: reported as 0


def test_print_json_turns_non_finite_into_null_with_a_reason():
    from ride_opt.cli.commands._common import print_json

    buf = io.StringIO()
    print_json({"a": float("nan"), "b": [1.0, float("inf")]}, stream=buf)
    d = _strict_loads(buf.getvalue())
    assert d["a"] is None and d["b"] == [1.0, None]
    assert set(d["undefined"]) == {"a", "b[1]"}


# ---------------------------------------------------------------------------------- item 9: types

def _truck_file(tmp_path, mutate):
    data = truck_data()
    mutate(data)
    path = tmp_path / "t.toml"
    write_toml(path, data)
    return path


@pytest.mark.parametrize("mutate, field", [
    (lambda d: d["calibrated"].__setitem__("k_fw", {"value": True, "lower": 1.0, "upper": 1e9}), "calibrated.k_fw"),
    (lambda d: d.__setitem__("model", 5), "[model]"),
    (lambda d: d["calibrated"].__setitem__("k_fw", {"value": 1e6, "lower": "1", "upper": 1e9}), "k_fw.lower"),
    (lambda d: d["inertia"].__setitem__("m_c", 10 ** 400), "inertia.m_c"),
    (lambda d: d["inertia"].__setitem__("m_c", "900"), "inertia.m_c"),
    (lambda d: d.__setitem__("name", 5), "name"),
])
def test_truck_types_are_strict(mutate, field, tmp_path):
    code, _, err = run_cli(["static-loads", "--truck", _truck_file(tmp_path, mutate)])
    assert_one_line_error(code, err, field)


# ---------------------------------------------------------------------------------- item 10: consistency

@pytest.mark.parametrize("table, key, value, reason", [
    ("seat", "c_s", 0.0, "damper limits"),
    ("inertia", "I_c", 1e-9, "condition number"),
    ("inertia", "m_t", 1e30, "positive-definite"),
])
def test_physical_consistency_at_load(table, key, value, reason, tmp_path):
    path = _truck_file(tmp_path, lambda d: d[table].__setitem__(key, value))
    with pytest.raises(ParameterError, match=reason):
        load_truck(path)
    code, _, err = run_cli(["ride", "--method", "frequency", "--truck", path])
    assert_one_line_error(code, err, reason)


def test_shipped_trucks_are_consistent():
    from ride_opt.analysis.consistency import check_physical_consistency

    for name in ("baseline_rear_cab", "full_cab"):
        check_physical_consistency(load_truck(name))


# ---------------------------------------------------------------------------------- item 11: flags

@pytest.mark.parametrize("extra, flag", [
    (["--cab", "full"], "--cab"), (["--road", "gravel"], "--road"), (["--starts", "3"], "--starts"),
    (["--grid", "1"], "--grid"), (["--truck", "full_cab"], "--truck"),
])
def test_optimize_mounts_problem_conflicts(extra, flag):
    code, out, err = run_cli(["optimize-mounts", "--problem", "rear_cab_mounts", *extra])
    assert_one_line_error(code, err, flag)
    assert out == ""  # nothing printed: refused before the optimisation


@pytest.mark.parametrize("stages", ["", ",", "modes,,nope", "nope"])
def test_reproduce_stages_validated(stages, tmp_path):
    code, _, err = run_cli(["reproduce", "--out", tmp_path / "r", "--stages", stages])
    assert_one_line_error(code, err, "--stages")
    assert not (tmp_path / "r").exists()


def test_errors_name_the_flag_not_internal_fields():
    code, _, err = run_cli(["ride", "--duration", "1"])
    assert_one_line_error(code, err, "--duration")
    assert "settle_s" not in err and "duration_s" not in err


# ---------------------------------------------------------------------------------- vocabulary (issue 14)

def test_list_command_names():
    for kind, expected in (("controllers", ("skyhook", "fuzzy", "lqg", "nmpc")), ("trucks", ("full_cab",)),
                           ("roads", ("gravel", "iso_C")), ("problems", ("gravel_40mph_n10", "rear_cab_mounts")),
                           ("sweeps", ("quick_demo",))):
        code, out, _ = run_cli(["list", kind])
        assert code == 0 and all(n in out for n in expected), out
    code, out, _ = run_cli(["list", "roads", "--json"])
    from ride_opt.excitation.psd import road_names

    assert [r["name"] for r in _strict_loads(out)["names"]] == list(road_names())


def test_road_flag_takes_the_registry_names_everywhere():
    # one resolver (ride_opt.excitation.road_files.resolve_road) behind --road: registry names and road files
    from ride_opt.cli.commands._common import road_argument
    from ride_opt.excitation.psd import road_names

    for cmd in ("ride", "optimize-mounts", "optimize-damping"):
        action = next(a for a in build_parser()._subparsers._group_actions[0].choices[cmd]._actions
                      if "--road" in a.option_strings)
        assert action.type is road_argument, cmd
        assert all(action.type(n) == n for n in road_names()), cmd


def test_modes_prints_zeta():
    code, out, _ = run_cli(["modes"])
    assert code == 0 and "ζ" in out


def test_problem_names_resolve():
    from ride_opt.cli.commands._common import problem_file

    assert problem_file("mpc", "gravel_40mph_n10").name == "gravel_40mph_n10.toml"
    assert problem_file("design", "rear_cab_mounts").name == "rear_cab_mounts.toml"
    with pytest.raises(ProblemFileError, match="gravel_40mph_n10"):
        problem_file("mpc", "gravel")


def test_sweep_summary_fits_120_columns_and_counts_have_no_percent():
    from ride_opt.sweep.results import summarize

    rows = []
    for k, (ctrl, contacts) in enumerate([("passive", 0), ("passive", 0), ("skyhook", 3), ("skyhook", 5)]):
        rows.append({"index": k, "method": "time", "road": "gravel", "speed_mph": 40.0, "seed": k % 2,
                     "controller": ctrl, "horizon": None, "truck": "baseline_rear_cab", "design": "baseline",
                     "weighted_rms_vertical_g": 0.06 + 0.01 * k, "weighted_rms_longitudinal_g": 0.09,
                     "weighted_rms_total_g": 0.1 + 0.001 * k, "max_seat_stroke_m": 0.07, "rms_seat_stroke_m": 0.02,
                     "bump_stop_contacts": contacts, "status": "ok", "wall_s": 1.0, "error": None})
    metrics = ["weighted_rms_vertical_g", "weighted_rms_longitudinal_g", "weighted_rms_total_g",
               "max_seat_stroke_m", "rms_seat_stroke_m", "bump_stop_contacts"]
    text = summarize(rows, metrics, ["truck", "design", "road", "speed_mph", "controller", "horizon"]).text()
    assert max(len(line) for line in text.splitlines()) <= 120, text
    contact_lines = text.split("bump-stop contacts")[1].splitlines()
    assert all("%" not in line for line in contact_lines), text
    assert "(+4)" in text  # paired difference of the counts: (3 - 0 + 5 - 0) / 2


def test_help_of_every_command_exits_0_without_mid_word_wraps():
    for cmd in _commands():
        code, out, _ = run_cli([cmd, "--help"])
        assert code == 0
        assert "example:" in out
        assert not re.search(r"[a-z]-\n\s+[a-z]", out), out  # a word broken at a hyphen over two lines
        if cmd == "reproduce":  # a comma list without spaces is one word: never broken
            assert "modes,static_loads,beaming,ride,design,rls,controllers,mpc" in out, out


# ---------------------------------------------------------------------------------- property test

SCALARS = st.one_of(
    st.integers(min_value=-10, max_value=10), st.integers(min_value=10 ** 18, max_value=10 ** 400),
    st.floats(allow_nan=True, allow_infinity=True), st.booleans(), st.text(max_size=6),
    st.lists(st.integers(-3, 3), max_size=3), st.dictionaries(st.sampled_from(["value", "x"]), st.integers(-2, 2),
                                                               max_size=2))


def _paths(data, prefix=()):
    for k, v in data.items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from _paths(v, prefix + (k,))


def _mutate(data, draw):
    paths = list(_paths(data))
    kind = draw(st.sampled_from(["replace", "delete", "unknown"]))
    path = draw(st.sampled_from(paths))
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    if kind == "replace":
        parent[path[-1]] = draw(SCALARS)
    elif kind == "delete":
        del parent[path[-1]]
    else:
        parent["not_a_key"] = draw(SCALARS)
    return data


SCHEMAS = {
    "trucks": ("baseline_rear_cab", lambda p: load_truck(p)),
    "mpc": ("gravel_40mph_n10", lambda p: __import__("ride_opt.bench.mpc_suite", fromlist=["x"]).load_problem(p)),
    "design": ("cab_damping_gravel", lambda p: __import__("ride_opt.design.problem", fromlist=["x"]).load_design_problem(p)),
    "sweeps": ("gravel_controllers", lambda p: __import__("ride_opt.sweep.spec", fromlist=["x"]).load_sweep(p)),
}


@pytest.mark.parametrize("schema", sorted(SCHEMAS))
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_problem_files_fuzzed(schema, data, tmp_path):
    name, load = SCHEMAS[schema]
    mapping = _mutate(read_toml(PROBLEMS_DIR / schema / f"{name}.toml"), data.draw)
    path = tmp_path / f"{schema}_fuzz.toml"
    write_toml(path, mapping)
    try:
        load(path)
    except RideOptError as exc:
        assert "\n" not in str(exc) and str(exc)


#: the work each command starts once its flags are accepted (patched: the test stops there)
WORK = {
    "ride": "ride_opt.analysis.ride.run_ride",
    "frame-study": "ride_opt.design.frame.frame_study",
    "optimize-mounts": "ride_opt.design.mounts.optimize_mounts",
    "optimize-damping": "ride_opt.design.damping.damping_study",
    "reproduce": "ride_opt.study.pipeline.reproduce",
    "validate-bump": "ride_opt.analysis.validation_bump.bump_run",
}
FLAGS = {
    "ride": ["--duration", "--speed-mph", "--dt", "--seed", "--road", "--controller", "--method", "--plots", "--truck"],
    "frame-study": ["--fmin", "--fmax", "--n", "--plots", "--truck"],
    "optimize-mounts": ["--grid", "--starts", "--road", "--cab", "--speed-mph", "--plots", "--truck", "--problem"],
    "optimize-damping": ["--grid", "--duration", "--seeds", "--road", "--method", "--speed-mph", "--workers"],
    "reproduce": ["--stages", "--workers", "--truck"],
    "validate-bump": ["--speed-mph", "--plots", "--truck"],
}
FLAG_VALUES = st.one_of(
    st.sampled_from(["0", "-1", "1", "2", "5", "40", "1e9", "1e-9", "nan", "inf", "-inf", "", "x", "gravel",
                     "smooth_highway", "time", "frequency", "full", "passive", "modes,", "/", "1e400",
                     "9" * 400, "full_cab", "rear_cab_mounts"]),
    st.floats(allow_nan=True).map(repr), st.integers().map(str))


class WorkStarted(Exception):
    pass


@pytest.mark.parametrize("command", sorted(FLAGS))
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_cli_flags_fuzzed(command, data, tmp_path):
    flags = data.draw(st.lists(st.sampled_from(FLAGS[command]), min_size=1, max_size=3, unique=True))
    argv = [command] + (["--out", str(tmp_path / "out")] if command == "reproduce" else [])
    for f in flags:
        argv += [f, data.draw(FLAG_VALUES)]
    with mock.patch(WORK[command], side_effect=WorkStarted):
        try:
            code, out, err = run_cli(argv)
        except WorkStarted:
            return  # every flag accepted: the work would start
    assert_one_line_error(code, err)


@pytest.mark.parametrize("argv, prog", [
    (["frame-study", "--no-such-flag", "1"], "ride-opt frame-study"),
    (["bench", "controllers", "--no-such-flag"], "ride-opt bench controllers"),
    (["ride", "--speed", "30"], "ride-opt ride"),
])
def test_unknown_flag_is_reported_by_the_subcommand_that_got_it(argv, prog):
    """An unrecognised flag names the sub-command and points at its own --help, which lists its flags."""
    code, _, err = run_cli(argv)
    assert code == 2
    assert err.strip().splitlines() == [
        f"{prog}: error: unrecognized arguments: {' '.join(argv[len(prog.split()) - 1:])} (see '{prog} --help')"]


def test_sensor_error_without_a_case_names_the_flag_that_sets_the_case():
    code, _, err = run_cli(["ride", "--sensor-error", "odometry_error_pct=2", "--duration", "3"])
    assert code == 2
    assert err.strip().splitlines() == ["ride-opt ride: error: --sensor-error = 'odometry_error_pct=2' is invalid: "
                                        "expected only with --sensor-errors CASE"]
