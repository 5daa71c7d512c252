"""The Python API (``import ride_opt as ro``): names, result objects, agreement with the CLI, bad input.

The CLI comparison runs ``ride-opt ... --json`` in a subprocess (its own interpreter, parser and printing)
and the API in this process, so the two paths share only the library; they must print the same numbers
(the runs are deterministic: seeded roads, exact linear algebra), compared to 1e-12 relative (float
round trip through JSON is exact; the margin covers nothing but the last bit of summation order).
"""

import json
import math
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import ride_opt as ro
from ride_opt import results as R
from ride_opt.errors import ParameterError

ROOT = Path(__file__).resolve().parent.parent
ENV = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
FUNCTIONS = ("load_truck", "modes", "static_loads", "ride", "simulate", "controller", "road", "optimize_mounts",
             "optimize_damping", "sweep", "reproduce", "mpc_bench", "bench_controllers")


def cli_json(*argv):
    res = subprocess.run([sys.executable, "-m", "ride_opt.cli", *argv, "--json"], capture_output=True, text=True,
                         env=ENV, cwd=ROOT, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    return json.loads(res.stdout)


def assert_same_numbers(a, b, path="$", skip=("wall_s",)):
    """Equal structure; numbers equal to 1e-12 relative; keys in ``skip`` (timings) ignored."""
    if isinstance(a, dict):
        assert set(a) == set(b), (path, set(a) ^ set(b))
        for k in a:
            if k not in skip:
                assert_same_numbers(a[k], b[k], f"{path}.{k}", skip)
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_numbers(x, y, f"{path}[{i}]", skip)
    elif isinstance(a, float) and isinstance(b, (int, float)):
        assert math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15), (path, a, b)
    else:
        assert a == b, (path, a, b)


def check_result(result, cls):
    """The shared behaviour of a result object."""
    assert isinstance(result, cls)
    data = result.to_dict()
    text = json.dumps(data, allow_nan=False)       # JSON-safe: no numpy, no NaN
    assert json.loads(text) == data
    assert json.loads(result.to_json()) == data
    r = repr(result)
    assert r.startswith(cls.__name__ + "(") and "\n" not in r and len(r) < 600
    html = result._repr_html_()
    assert html.startswith("<table>") and "</table>" in html
    assert str(result) == result.text()
    with pytest.raises(Exception):
        result.some_field = 1                       # frozen dataclass
    return data


# --------------------------------------------------------------------------------------------- names


def test_all_names_import_and_are_listed():
    assert len(ro.__all__) >= 15
    assert set(FUNCTIONS) <= set(ro.__all__)
    listed = dir(ro)
    for name in ro.__all__:
        assert name in listed, name
        assert getattr(ro, name) is not None, name
    for name in FUNCTIONS:
        assert callable(getattr(ro, name)), name
    with pytest.raises(AttributeError):
        ro.no_such_name


def test_import_is_light():
    """``import ride_opt`` (and touching the error classes) imports no numerical library; the names are lazy."""
    code = textwrap.dedent("""
        import sys
        import ride_opt as ro
        ro.ParameterError, ro.__all__, dir(ro)
        print(sorted({m.split(".")[0] for m in sys.modules} & {"numpy", "scipy", "casadi", "matplotlib"}))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_sweep_is_the_function_and_the_package():
    """``ride_opt.sweep`` is a package; called, it is :func:`ride_opt.api.sweep` (same checks)."""
    import ride_opt.sweep.runner as runner

    assert ro.sweep.run_sweep is runner.run_sweep
    with pytest.raises(ParameterError) as exc:
        ro.sweep("quick_demo", "/tmp/x", workers=0)
    assert exc.value.field == "workers"


# ------------------------------------------------------------------------------------ result objects


@pytest.fixture(scope="module")
def truck():
    return ro.load_truck("baseline_rear_cab")


def test_static_loads_and_modes(truck):
    loads = ro.static_loads(truck)
    data = check_result(loads, ro.StaticLoads)
    # Table 3.5 (Matlab column) to its printed precision (0.1 N)
    for row in loads.comparison():
        assert abs(row["value_N"] - row["thesis_N"]) <= 0.15, row
    assert data["fifth_wheel_N"] == loads.fifth_wheel_N
    modes = ro.modes(truck)
    check_result(modes, ro.ModesResult)
    assert len(modes.frequencies_hz) == 15
    assert abs(modes.frequencies_hz[11] - 0.77) < 0.01           # seat mode, Table 4.1 (two decimals)
    fig = modes.plot()
    assert type(fig).__name__ == "Figure" and fig.axes


def test_ride_frequency_and_time(truck):
    fr = ro.ride(truck, "smooth_highway", speed_mph=60)
    check_result(fr, ro.RideResult)
    assert fr.to_dict()["weighted_rms_g"] == fr.weighted_rms_g and fr.to_dict()["comfort_class"] == fr.comfort_class
    assert fr.summary["thesis"]["speed_mph"] == 60           # Table 4.2 rides along on the thesis roads
    assert fr.method == "frequency" and fr.simulation is None
    sim = ro.simulate(truck, "gravel", speed_mph=40, duration_s=5, seed=2, controller="skyhook")
    check_result(sim, ro.RideResult)
    assert sim.simulation is not None and sim.simulation.parameters["seed"] == 2
    assert type(sim.plot()).__name__ == "Figure"


def test_simulate_takes_a_controller_object(truck):
    """A controller by object runs the same closed loop as by name (independent construction paths)."""
    by_name = ro.simulate(truck, "gravel", speed_mph=40, duration_s=5, seed=1, controller="skyhook")
    by_object = ro.simulate(truck, "gravel", speed_mph=40, duration_s=5, seed=1,
                            controller=ro.controller("skyhook", truck))
    assert by_object.controller == "skyhook"
    assert_same_numbers(by_name.weighted_rms_g, by_object.weighted_rms_g)
    assert by_name.max_seat_stroke_m == by_object.max_seat_stroke_m


def test_names_road_controller():
    lst = ro.names("controllers")
    check_result(lst, ro.NamesResult)
    assert "skyhook" in lst.names and "passive" in lst.names
    psd = ro.road("gravel")
    assert psd.name == "gravel"
    assert ro.controller("passive") is None   # the linear passive damper


def test_frame_bump_damping_mounts(truck):
    frame = ro.frame_study(truck, fmin_hz=8, fmax_hz=10, n=2)
    check_result(frame, ro.FrameResult)
    assert type(frame.plot()).__name__ == "Figure"
    bump = ro.validate_bump(truck)
    check_result(bump, ro.BumpResult)
    assert bump.peak["seat_accel"] > 0
    damping = ro.optimize_damping("full_cab", grid=2)
    check_result(damping, ro.DampingResult)
    assert type(damping.plot()).__name__ == "Figure"
    mounts = ro.optimize_mounts("rear", starts=1)
    check_result(mounts, ro.MountsResult)
    assert mounts.converged and mounts.change_pct["total"] < 0      # the optimum is better than the baseline
    assert type(mounts.plot()).__name__ == "Figure"


# -------------------------------------------------------------------------------- the same as the CLI


@pytest.mark.parametrize("argv, call", [
    (["static-loads"], lambda: ro.static_loads("baseline_rear_cab")),
    (["modes", "--truck", "full_cab", "--seat-reading", "table_a_6"],
     lambda: ro.modes("full_cab", seat_reading="table_a_6")),
    (["ride", "--method", "frequency", "--road", "gravel", "--speed-mph", "40"],
     lambda: ro.ride("baseline_rear_cab", "gravel", speed_mph=40)),
    (["ride", "--road", "gravel", "--speed-mph", "40", "--controller", "fuzzy", "--seed", "1", "--duration", "5"],
     lambda: ro.simulate("baseline_rear_cab", "gravel", speed_mph=40, duration_s=5, seed=1, controller="fuzzy")),
    (["list", "roads"], lambda: ro.names("roads")),
], ids=["static-loads", "modes", "ride-frequency", "ride-time", "list"])
def test_api_prints_what_the_cli_prints(argv, call):
    assert_same_numbers(cli_json(*argv), call().to_dict())


# ------------------------------------------------------------------------------------------ bad input


@pytest.mark.parametrize("call, field", [
    (lambda: ro.ride(speed_mph=-5), "speed_mph"),
    (lambda: ro.ride(road="moon"), "road"),
    (lambda: ro.simulate(duration_s=1e9), "duration_s"),
    (lambda: ro.simulate(controller="nope"), "controller"),
    (lambda: ro.simulate(preview="oracle"), "preview"),
    (lambda: ro.simulate(controller="qp_mpc", preview="road_sensor", sensor={"noise_mm": -1}), "noise_mm"),
    (lambda: ro.simulate(seed=-1), "seed"),
    (lambda: ro.load_truck(3), "name_or_path"),
    (lambda: ro.modes(seat_reading="table_9"), "seat_reading"),
    (lambda: ro.optimize_mounts(starts=0), "starts"),
    (lambda: ro.optimize_mounts(cab="middle"), "cab"),
    (lambda: ro.optimize_damping(grid=1), "grid"),
    (lambda: ro.frame_study(n=1), "n"),
    (lambda: ro.names("colours"), "kind"),
    (lambda: ro.road("moon"), "name"),
    (lambda: ro.reproduce("/tmp/x", stages="modes,nope"), "stages"),
    (lambda: ro.mpc_optimality(problems=0), "problems"),
    (lambda: ro.bench_controllers(["nope"]), "controllers"),
    (lambda: ro.export_controller("nmpc", 5, "/tmp/x"), "variant"),
], ids=lambda x: x if isinstance(x, str) else "")
def test_bad_input_names_the_argument(call, field):
    with pytest.raises(ParameterError) as exc:
        call()
    assert exc.value.field == field
    assert "\n" not in str(exc.value) and "expected" in str(exc.value)


# -------------------------------------------------------------------------------------- README example


def _first_python_block():
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)[0]


NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def test_readme_example_is_one_import():
    code = _first_python_block()
    imports = [ln for ln in code.splitlines() if re.match(r"\s*(import|from)\s", ln)]
    assert imports == ["import ride_opt as ro"]


def test_readme_example_prints_what_its_comments_say(tmp_path):
    """Each ``print(...)  # <number>...`` line (a comment that starts with the output): the numbers printed are
    the comment's first numbers, to the precision the comment shows them."""
    code = _first_python_block()
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV, cwd=tmp_path,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    printed = res.stdout.splitlines()
    prints = [ln for ln in code.splitlines() if ln.startswith("print(")]
    # one line per print except the last (the multi-line table of print(sim)), whose comment is words
    checked = 0
    for k, line in enumerate(prints):
        comment = line.split("#", 1)[1] if "#" in line else ""
        if not NUMBER.match(comment.strip()):
            continue
        got = NUMBER.findall(printed[k])
        want = NUMBER.findall(comment)[:len(got)]
        assert got and len(want) == len(got), (line, printed[k])
        for g, w in zip(got, want):
            decimals = len(w.split(".")[1]) if "." in w else 0
            assert round(float(g), decimals) == float(w), (line, printed[k])
        checked += 1
    assert checked >= 3
    assert (tmp_path / "ride.png").stat().st_size > 10_000


# ------------------------------------------------------------------------------------- mpc-bench table


def _bench_row(**kw):
    from ride_opt.bench.mpc_suite import BenchRow

    base = dict(problem="smooth_highway_60mph_weighted", variant="weighted_nmpc_sqp", horizon=50, vertical_g=0.05,
                total_g=0.05, max_stroke_m=0.07, bump_stop_contacts=3, median_solve_ms=1.5, p99_solve_ms=4.0,
                wall_s=12.0, fallbacks=0, iterations_mean=-1.0, preview_source="road_sensor",
                accounting={"solves": 12000, "solved": 11990, "acceptable": 5, "max_iter": 5, "infeasible": 0,
                            "inaccurate": 0, "other": 0, "soft": 1200, "safe_law": 3})
    base.update(kw)
    return BenchRow(**base)


def test_mpc_bench_table_fits_120_columns_without_sentinels():
    rows = [_bench_row(change_vs_passive_pct=-47.6),
            _bench_row(variant="passive", horizon=0, iterations_mean=None, accounting=None,
                       median_solve_ms=None, preview_source="", change_vs_passive_pct=0.0)]
    res = R.MPCBenchResult(rows=rows, notes=["a note " * 40], horizon_summary=[])
    narrow = res.text()
    assert max(len(line) for line in narrow.splitlines()) <= 120
    table = narrow.split("note:")[0]
    assert "-1.0" not in table                              # a solver without an iteration count shows '-'
    assert "11995/12000" in table                           # solved + acceptable of all solver calls
    assert "-47.6" in table                                 # a change % is signed: negative (better) is shown
    wide = res.text(wide=True)
    assert "rms m/s2" in wide and max(len(line) for line in wide.splitlines()) > 120
