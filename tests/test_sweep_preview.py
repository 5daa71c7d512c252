"""Preview axes of the sweeps (ride_opt.sweep.preview): validation, expansion, keys, retained share, end to end."""

import json

import pytest

from ride_opt.cli import main
from ride_opt.errors import ParameterError
from ride_opt.sweep import evaluate_point, load_sweep, sweep_from_mapping
from ride_opt.sweep.preview import retained_shares


def pv(**changes):
    """A small preview sweep mapping: passive and preview_mpc, two seeds."""
    data = {"name": "pv", "method": "time", "duration_s": 3.0, "dt": 0.01,
            "metrics": ["weighted_rms_vertical_g", "bump_stop_contacts", "prediction_rms_relative"],
            "group_by": ["road", "speed_mph", "controller", "horizon", "preview_source", "lookahead_m",
                         "sensor_noise_mm", "sensor_latency_ms"],
            "axes": {"road": ["gravel"], "speed_mph": [40.0], "seeds": [0, 1], "controller": ["passive", "preview_mpc"],
                     "preview_source": ["oracle", "road_sensor", "wheelbase", "none"],
                     "lookahead_m": [5.0, 10.0], "sensor_noise_mm": [0.0, 1.0, 3.0]}}
    for k, v in changes.items():
        if k.startswith("axes_"):
            if v is None:
                data["axes"].pop(k[5:], None)
            else:
                data["axes"][k[5:]] = v
        else:
            data[k] = v
    return data


@pytest.mark.parametrize("changes, words", [
    ({"axes_preview_source": ["oracle", "laser"]}, ["axes.preview_source[1]", "'laser'", "road_sensor"]),
    ({"axes_preview_source": ["oracle", "oracle"]}, ["axes.preview_source[1]", "twice"]),
    ({"axes_lookahead_m": [0.0]}, ["axes.lookahead_m[0]", "0", "(0, 200] m"]),
    ({"axes_lookahead_m": [10.0, -2.0]}, ["axes.lookahead_m[1]", "-2", "(0, 200] m"]),
    ({"axes_lookahead_m": ["far"]}, ["axes.lookahead_m[0]", "'far'", "number"]),
    ({"axes_lookahead_m": [True]}, ["axes.lookahead_m[0]", "True", "number"]),
    ({"axes_sensor_noise_mm": [-1.0]}, ["axes.sensor_noise_mm[0]", "-1", "[0, 50] mm"]),
    ({"axes_sensor_noise_mm": [1.0, 1.0]}, ["axes.sensor_noise_mm[1]", "twice"]),
    ({"axes_sensor_latency_ms": [5000.0]}, ["axes.sensor_latency_ms[0]", "5000", "[0, 1000] ms"]),
    ({"axes_preview_source": ["oracle", "wheelbase"]}, ["axes.lookahead_m", "'road_sensor'", "oracle, wheelbase"]),
    ({"axes_preview_source": None}, ["axes.lookahead_m", "preview_source"]),
    ({"axes_controller": ["passive", "lqg"]}, ["axes.preview_source", "MPC controller"]),
])
def test_preview_axes_validation_names_the_field(changes, words):
    with pytest.raises(ParameterError) as e:
        sweep_from_mapping(pv(**changes))
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_preview_axes_refused_with_the_frequency_method():
    data = pv(method="frequency", axes_seeds=None, axes_controller=["passive", "preview_mpc"],
              metrics=["weighted_rms_vertical_g"])
    with pytest.raises(ParameterError, match="axes.preview_source.*method 'time'"):
        sweep_from_mapping(data)


def test_preview_axes_multiply_only_mpc_and_sensor_axes_only_road_sensor():
    spec = sweep_from_mapping(pv())
    # per seed: passive 1 + preview_mpc x (oracle + road_sensor 2 L x 3 sigma + wheelbase + none) = 1 + 9
    assert len(spec.points) == 2 * (1 + 3 + 2 * 3)
    passive = [p for p in spec.points if p.controller == "passive"]
    assert len(passive) == 2 and all(p.preview_axes() == dict.fromkeys(p.preview_axes()) for p in passive)
    rs = [p for p in spec.points if p.preview_source == "road_sensor"]
    assert {(p.lookahead_m, p.sensor_noise_mm, p.sensor_latency_ms) for p in rs} == {
        (L, s, 10.0) for L in (5.0, 10.0) for s in (0.0, 1.0, 3.0)}
    for p in spec.points:
        if p.preview_source in ("oracle", "wheelbase", "none"):
            assert (p.lookahead_m, p.sensor_noise_mm, p.sensor_latency_ms) == (None, None, None)
    assert spec.axes["preview_source"] == ["oracle", "road_sensor", "wheelbase", "none"]
    # a road_sensor source without sensor axes takes RoadSensorSpec's defaults, recorded in the point
    one = sweep_from_mapping(pv(axes_preview_source=["road_sensor"], axes_lookahead_m=None, axes_sensor_noise_mm=None))
    assert {(p.lookahead_m, p.sensor_noise_mm, p.sensor_latency_ms) for p in one.points
            if p.controller == "preview_mpc"} == {(10.0, 1.0, 10.0)}


def test_point_keys_differ_per_preview_setting_and_baselines_keep_theirs():
    spec = sweep_from_mapping(pv())
    assert len({p.key for p in spec.points}) == len(spec.points)
    # a point without a preview has no preview in its identity: the same key as in a sweep without the axes
    plain = sweep_from_mapping(pv(axes_preview_source=None, axes_lookahead_m=None, axes_sensor_noise_mm=None))
    assert "preview" not in plain.points[0].identity()
    keys = {(p.controller, p.seed): p.key for p in plain.points}
    for p in spec.points:
        if p.controller == "passive":
            assert p.key == keys[("passive", p.seed)]
    # the preview MPC without a preview source (simulator's recorded preview) is another point than oracle
    mpc_plain = {p.key for p in plain.points if p.controller == "preview_mpc"}
    assert not mpc_plain & {p.key for p in spec.points if p.preview_source == "oracle"}
    # the latency is part of the key too
    lat = sweep_from_mapping(pv(axes_sensor_latency_ms=[20.0]))
    assert not ({p.key for p in lat.points if p.preview_source == "road_sensor"}
                & {p.key for p in spec.points if p.preview_source == "road_sensor"})


def test_preview_point_round_trips_through_its_dict():
    from ride_opt.sweep.spec import PointSpec

    for p in sweep_from_mapping(pv()).points:
        q = PointSpec.from_dict(json.loads(json.dumps(p.to_dict())))
        assert q == p and q.key == p.key


def test_shipped_preview_sweeps():
    for name, road, mph in (("preview_gravel", "gravel", 40.0), ("preview_smooth", "smooth_highway", 60.0)):
        spec = load_sweep(name)
        assert spec.axes["road"] == [road] and spec.axes["speed_mph"] == [mph]
        assert len(spec.axes["seeds"]) >= 10
        assert set(spec.axes["controller"]) == {"passive", "skyhook", "fuzzy", "lqg", "preview_mpc"}
        assert spec.axes["preview_source"] == ["oracle", "road_sensor", "wheelbase", "none"]
        assert spec.axes["lookahead_m"] == [2.0, 5.0, 10.0, 20.0] and spec.axes["sensor_noise_mm"] == [0.0, 1.0, 3.0]
        # 10 seeds x (4 non-preview + oracle + 12 road_sensor + wheelbase + none)
        assert len(spec.points) == len(spec.axes["seeds"]) * 19


def _row(controller, seed, value, source=None, L=None, s=None, lat=None):
    return {"road": "gravel", "speed_mph": 40.0, "controller": controller, "horizon": None, "seed": seed,
            "preview_source": source, "lookahead_m": L, "sensor_noise_mm": s, "sensor_latency_ms": lat,
            "status": "ok", "weighted_rms_vertical_g": value}


GROUP_BY = ("road", "speed_mph", "controller", "horizon", "preview_source", "lookahead_m", "sensor_noise_mm",
            "sensor_latency_ms")


def _synthetic():
    rows = []
    vals = {"passive": (0.06, 0.08), "skyhook": (0.05, 0.05), "fuzzy": (0.05, 0.06), "lqg": (0.045, 0.07)}
    for c, v in vals.items():
        rows += [_row(c, k, v[k]) for k in (0, 1)]
    rows += [_row("preview_mpc", k, (0.04, 0.05)[k], "oracle") for k in (0, 1)]
    rows += [_row("preview_mpc", k, (0.042, 0.052)[k], "road_sensor", 10.0, 1.0, 10.0) for k in (0, 1)]
    rows += [_row("preview_mpc", 0, 0.045, "road_sensor", 10.0, 3.0, 10.0)]        # seed 1 not finished
    rows += [_row("preview_mpc", k, 0.07, "none") for k in (0, 1)]
    return rows


def test_retained_share_is_paired_on_the_configuration_seeds():
    """share = (passive - x) / (passive - oracle) over the seeds x has (synthetic rows, hand-computed)."""
    sh = {(s.group["preview_source"], s.group["sensor_noise_mm"]): s for s in retained_shares(_synthetic(), GROUP_BY)}
    # both seeds: passive 0.07, oracle 0.045, sensor 0.047 -> 0.023 / 0.025
    assert sh[("road_sensor", 1.0)].share == pytest.approx(0.023 / 0.025)
    assert sh[("road_sensor", 1.0)].n_seeds == 2
    # per-seed shares 0.018/0.02 = 0.9 and 0.028/0.03
    assert sh[("road_sensor", 1.0)].share_seed_mean == pytest.approx((0.9 + 0.028 / 0.03) / 2)
    # seed 0 only: passive 0.06, oracle 0.04, sensor 0.045 -> 0.75
    assert sh[("road_sensor", 3.0)].share == pytest.approx(0.75) and sh[("road_sensor", 3.0)].n_seeds == 1
    assert sh[("oracle", None)].share == pytest.approx(1.0)
    # worse than passive: a negative share, shown as it is (0.07 vs 0.07 passive, 0.045 oracle)
    assert sh[("none", None)].share == pytest.approx(0.0)
    # no preview axis in group_by: no shares
    assert retained_shares(_synthetic(), ("road", "controller")) == []


def test_study_verdicts_compare_paired_means_with_every_rival():
    from ride_opt.sweep.preview_study import summarise_road

    out = summarise_road(_synthetic(), GROUP_BY)
    e = {x["label"]: x for x in out["entries"]}
    # seed 0 rivals: skyhook 0.05, fuzzy 0.05, lqg 0.045 -> 0.045 is not < 0.045
    assert e["road_sensor L=10 m sigma=3 mm"]["beats_all_non_preview"] is False
    # both seeds: rivals' means 0.05, 0.055, 0.0575 -> 0.047 beats them
    assert e["road_sensor L=10 m sigma=1 mm"]["beats_all_non_preview"] is True
    assert [t["label"] for t in out["targets"]] == ["road_sensor L=10 m sigma=1 mm"]
    assert out["targets"][0]["share_ok"] is True
    assert out["best_non_preview"]["controller"] == "skyhook"
    # the rivals' own shares (context): skyhook (0.07 - 0.05) / 0.025
    assert e["skyhook"]["share"] == pytest.approx(0.8)


@pytest.mark.slow
def test_sweep_preview_point_is_the_ride_command_preview():
    """The sweep evaluates a road_sensor point through the machinery of ``ride --preview`` (run_ride)."""
    from ride_opt.analysis.ride import run_ride
    from ride_opt.control.preview.road import RoadSensorSpec
    from ride_opt.control.preview.sources import PreviewSpec
    from ride_opt.params import load_truck

    spec = sweep_from_mapping(pv(axes_seeds=[3], axes_lookahead_m=[5.0], axes_sensor_noise_mm=[1.0],
                                 axes_preview_source=["road_sensor"], axes_controller=["preview_mpc"]))
    (p,) = spec.points
    row = evaluate_point(p.to_dict())
    assert row["status"] == "ok", row["error"]
    ride = run_ride(load_truck("baseline_rear_cab"), "gravel", 40.0, duration_s=3.0, seed=3, controller="preview_mpc",
                    preview=PreviewSpec("road_sensor", RoadSensorSpec(5.0, 1.0, 10.0, 1000.0), error_budget=False))
    # same truck, road seed, sensor noise seed and controller: the same run (to round-off of the solver)
    assert row["weighted_rms_vertical_g"] == pytest.approx(ride["weighted_rms_g"]["vertical"], rel=1e-9)
    acc = ride["controller"]["diagnostics"]["prediction_accuracy"]
    assert row["prediction_rms_relative"] == pytest.approx(acc["rms_relative"], rel=1e-9)


@pytest.mark.slow
def test_tiny_preview_sweep_runs_end_to_end_through_the_cli(tmp_path, capsys):
    data = pv(axes_seeds=[0], axes_lookahead_m=[10.0], axes_sensor_noise_mm=[1.0],
              axes_controller=["passive", "lqg", "preview_mpc"])
    lines = ['name = "tiny_preview"', 'duration_s = 3.0',
             'metrics = ["weighted_rms_vertical_g", "bump_stop_contacts", "prediction_rms_relative"]',
             "group_by = " + json.dumps(data["group_by"]), "[axes]"]
    lines += [f"{k} = {json.dumps(v)}" for k, v in data["axes"].items()]
    f = tmp_path / "tiny_preview.toml"
    f.write_text("\n".join(lines) + "\n")
    out = tmp_path / "o"
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-plots", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["n_points"] == 6 and res["n_failed"] == 0
    rows = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 6
    for r in rows:
        if r["preview_source"] is None:
            assert r["prediction_rms_relative"] is None
        else:
            assert 0.0 <= r["prediction_rms_relative"] < 5.0
    summary = json.loads((out / "summary.json").read_text())
    shares = {s["group"]["preview_source"]: s for s in summary["preview_shares"]}
    assert set(shares) == {"oracle", "road_sensor", "wheelbase", "none"}
    assert shares["oracle"]["share"] == pytest.approx(1.0) and shares["road_sensor"]["n_seeds"] == 1
    # resume: nothing is evaluated again
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-plots", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["n_evaluated"] == 0 and again["n_skipped"] == 6


def test_rows_stored_before_the_preview_axes_are_still_used(tmp_path):
    """A store written before the preview columns existed (rows without them) resumes without re-evaluation."""
    from ride_opt.sweep import SerialExecutor, run_sweep

    data = {"name": "freq", "method": "frequency", "duration_s": 60.0, "metrics": ["weighted_rms_vertical_g"],
            "axes": {"road": ["gravel"], "speed_mph": [40.0, 60.0]}}
    spec = sweep_from_mapping(data)
    first = run_sweep(spec, tmp_path, executor=SerialExecutor(), progress=False, plots=False)
    assert first.n_evaluated == 2
    store = tmp_path / "results.jsonl"
    rows = [json.loads(x) for x in store.read_text().splitlines()]
    for r in rows:
        for k in ("preview_source", "lookahead_m", "sensor_noise_mm", "sensor_latency_ms"):
            del r[k]
    store.write_text("".join(json.dumps(r) + "\n" for r in rows))
    again = run_sweep(spec, tmp_path, executor=SerialExecutor(), progress=False, plots=False, warn=None)
    assert again.n_evaluated == 0 and again.n_skipped == 2 and not again.warnings
