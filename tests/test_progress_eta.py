"""The progress ETA (ride_opt.runtime.progress): its arithmetic on fake clocks and fake workloads, and its modes.

The workloads run on a fake clock at a speed the reporter does not know (``SPEED`` x the
expected cost of each unit).  Where the cost model is right (expected costs proportional to
the true ones), the ETA must be within a factor 1.5 of the true remaining time from 10 % of
the work onward -- the target of the progress reporter.  A count-based ETA on the skewed
workload misses that target, so the workload does test the cost weighting.
"""

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ride_opt.runtime.progress import BatchEstimate, Progress, StageWork, hms

ROOT = Path(__file__).resolve().parent.parent
SPEED = 2.7       # this "machine" is 2.7 x slower than the cost model's reference
TARGET = 1.5      # the ETA target: within a factor 1.5 of the truth


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class TTYStream(io.StringIO):
    def isatty(self):
        return True


def uniform_costs(n=40):
    return [1.0] * n


def skewed_costs():
    # like the controller stage: 60 cheap runs, then 12 runs 60 x as expensive, then 20 cheap ones
    rng = np.random.default_rng(3)
    return list(rng.uniform(0.5, 1.5, 60)) + list(rng.uniform(50, 70, 12)) + list(rng.uniform(0.5, 1.5, 20))


def run_serial(costs, progress, clock, model=None):
    """Units one after the other on the fake clock; returns [(fraction, eta, true remaining)]."""
    model = costs if model is None else model
    total_true = SPEED * sum(costs)
    t_start = clock.t
    progress.work(sum(model))
    seen = []
    for c, m in zip(costs, model):
        clock.t += SPEED * c
        progress.advance(m)
        seen.append((progress.fraction(), progress.stage_eta(), total_true - (clock.t - t_start)))
    return seen


def ratios_after(seen, start=0.10, stop=0.98):
    """ETA / true remaining for every report between ``start`` and ``stop`` of the work."""
    return [eta / left for frac, eta, left in seen if start <= frac <= stop and left > 0]


@pytest.mark.parametrize("costs", [uniform_costs(), skewed_costs()], ids=["uniform", "skewed"])
def test_stage_eta_within_1_5x_from_10_percent_when_the_cost_model_is_right(costs):
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock)
    prog.start("stage")
    r = ratios_after(run_serial(costs, prog, clock))
    assert r, "no report past 10 %"
    assert 1 / TARGET <= min(r) and max(r) <= TARGET, (min(r), max(r))


def test_a_count_based_eta_misses_the_target_on_the_skewed_workload():
    # the same workload with every unit weighted 1 (what a plain k/n bar does): outside 1.5 x somewhere past 10 %
    costs = skewed_costs()
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock)
    prog.start("stage")
    r = ratios_after(run_serial(costs, prog, clock, model=[1.0] * len(costs)))
    assert max(r) > TARGET or min(r) < 1 / TARGET


def test_stage_eta_with_a_model_off_by_a_constant_factor_is_still_right():
    # the expected costs are 3 x the truth for every unit: the ratios are right, so is the ETA
    costs = skewed_costs()
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock)
    prog.start("stage")
    r = ratios_after(run_serial(costs, prog, clock, model=[3 * c for c in costs]))
    assert 1 / TARGET <= min(r) and max(r) <= TARGET


def test_two_worker_batch_eta_within_1_5x_between_10_and_90_percent():
    # a pool of 2 workers taking the units in order; the reporter gets each completion (cost / 2 each)
    costs = skewed_costs()
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock)
    prog.start("batch")
    prog.work(sum(costs) / 2)
    free = [clock.t, clock.t]
    batch = BatchEstimate(costs, 2, clock=clock)
    ends = []
    for k, c in enumerate(costs):
        w = int(np.argmin(free))
        free[w] += SPEED * c
        ends.append((free[w], k))
    t_end = max(free)
    seen, naive = [], []
    done = 0.0
    for t, k in sorted(ends):
        clock.t = t
        share = batch.complete(k)
        prog.advance(share * sum(costs) / 2 - prog.done_cost)
        seen.append((prog.fraction(), prog.stage_eta(), t_end - t))
        done += costs[k]
        frac = done / sum(costs)
        naive.append((frac, (t - 100.0) / frac * (1 - frac), t_end - t))
    r = ratios_after(seen, 0.10, 0.90)
    assert 1 / TARGET <= min(r) and max(r) <= TARGET, (min(r), max(r))
    # counting completed units only (in-flight ones as not started) misses the target on this workload
    rn = ratios_after(naive, 0.10, 0.90)
    assert max(rn) > TARGET or min(rn) < 1 / TARGET


def test_overall_eta_calibrated_on_the_first_stages():
    # four stages planned in reference seconds; the machine is SPEED x slower.  Once 10 % of the run is done,
    # the run ETA (this stage's ETA + the planned rest x the measured speed) is within 1.5 x of the truth.
    plan = {"a": 5.0, "b": 30.0, "c": 60.0, "d": 20.0}
    units = {"a": [1.0] * 5, "b": [3.0] * 10, "c": skewed_costs(), "d": [2.0] * 10}
    units["c"] = [c * 60.0 / sum(units["c"]) for c in units["c"]]
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock).plan(plan)
    total_true = SPEED * sum(plan.values())
    t0 = clock.t
    ratios = []
    for name, costs in units.items():
        prog.start(name)
        prog.work(sum(costs))
        for c in costs:
            clock.t += SPEED * c
            prog.advance(c)
            done = (clock.t - t0) / total_true
            left = total_true - (clock.t - t0)
            if 0.10 <= done <= 0.98:
                ratios.append(prog.overall_eta() / left)
        prog.done(name)
    assert ratios and 1 / TARGET <= min(ratios) and max(ratios) <= TARGET, (min(ratios), max(ratios))
    assert prog.overall_eta() == pytest.approx(0.0, abs=1e-9)


def test_stage_work_nested_parts_sum_to_the_stage():
    # a stage of units, one of which reports its own sub-units (as table_4_3 inside the design stage)
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock)
    prog.start("design")
    outer = StageWork(prog, [("maps", 4.0), ("table", 6.0), ("figures", 2.0)])
    outer.done("maps")
    assert prog.fraction() == pytest.approx(4 / 12)
    inner = StageWork(outer.part("table"), [("x", 1.0), ("y", 2.0)])
    inner.done("x")
    assert prog.fraction() == pytest.approx((4 + 6 / 3) / 12)
    inner.done("y")
    outer.done("table")
    assert prog.fraction() == pytest.approx(10 / 12)
    outer.part("figures").bar("plots", 1, 2)
    assert prog.fraction() == pytest.approx(11 / 12)
    outer.done("figures")
    assert prog.fraction() == pytest.approx(1.0)


def _long_stage(prog, clock, n=100, step=1.0):
    prog.start("ride")
    prog.work(float(n))
    for _ in range(n):
        clock.t += step
        prog.advance(1.0)
    prog.done("ride")


def test_log_mode_prints_a_line_per_quarter_or_per_30_s():
    clock = FakeClock()
    out = io.StringIO()
    prog = Progress(stream=out, clock=clock)          # a StringIO is not a terminal: the log mode
    assert prog.mode == "log"
    _long_stage(prog, clock, n=100, step=0.1)          # 10 s: the quarters only
    lines = out.getvalue().splitlines()
    status = [ln for ln in lines if "ETA" in ln and "%" in ln]
    assert len(status) == 4 and "100 %" in status[-1]
    assert lines[0].startswith("[") and "ride ..." in lines[0] and "done in 10.0 s" in lines[-1]
    out2 = io.StringIO()
    prog2 = Progress(stream=out2, clock=clock)
    _long_stage(prog2, clock, n=100, step=6.0)         # 600 s: every 30 s (20 lines), quarters on top
    status2 = [ln for ln in out2.getvalue().splitlines() if "ETA" in ln and "%" in ln]
    assert 20 <= len(status2) <= 24
    assert "\r" not in out2.getvalue()


def test_tty_mode_rewrites_one_live_line():
    clock = FakeClock()
    out = TTYStream()
    prog = Progress(stream=out, clock=clock)
    assert prog.mode == "tty"
    _long_stage(prog, clock, n=40, step=0.5)
    text = out.getvalue()
    assert text.count("\r") >= 30                      # one rewrite per unit past the first 3 s
    assert "\n" not in text.split("ride ...")[1].split("\r")[1]   # the live line is not a new line each time
    assert text.rstrip().endswith("done in 20.0 s")


def test_quiet_mode_prints_only_the_final_line():
    clock = FakeClock()
    out = io.StringIO()
    prog = Progress(stream=out, enabled=False, clock=clock)
    _long_stage(prog, clock, n=50, step=1.0)
    prog.finish("reproduce: done in 50.0 s (1 stages)")
    assert out.getvalue() == "reproduce: done in 50.0 s (1 stages)\n"


def test_short_work_prints_no_progress_line():
    # a stage under 3 s gets its start and done lines but no progress line
    clock = FakeClock()
    out = io.StringIO()
    prog = Progress(stream=out, clock=clock)
    _long_stage(prog, clock, n=10, step=0.2)
    assert [ln for ln in out.getvalue().splitlines() if "%" in ln] == []


def test_hms():
    assert hms(59.6) == "1:00" and hms(3725) == "1:02:05" and hms(-3) == "0:00"


def _cli(args, tmp_path):
    env_path = str(ROOT)
    code = "import sys; from ride_opt.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=tmp_path,
                          env={"PYTHONPATH": env_path, "MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"}, timeout=300)


@pytest.mark.slow
def test_reproduce_json_and_log_modes_on_stderr(tmp_path):
    # --json: stdout is the JSON, stderr one final line; without --json on a non-terminal: a line per stage
    quick = ["reproduce", "--quick", "--stages", "static_loads,beaming"]
    r = _cli(quick + ["--out", str(tmp_path / "a"), "--json"], tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines() == [r.stderr.strip()] and r.stderr.startswith("reproduce: done in ")
    assert json.loads(r.stdout)["meta"]["quick"] is True
    r = _cli(quick + ["--out", str(tmp_path / "b")], tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    assert any(ln.endswith("static_loads ...") or "static_loads ... (expected" in ln for ln in lines)
    assert any("beaming done in" in ln for ln in lines) and lines[-1].startswith("reproduce: done in ")


def test_reproduce_progress_false_prints_one_final_line(tmp_path, capsys):
    from ride_opt.study.pipeline import reproduce

    reproduce(str(tmp_path / "out"), quick=True, stages=["static_loads", "beaming"], progress=False)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("reproduce: done in ") and "(2 stages)" in err


def test_ticker_prints_elapsed_and_eta_from_a_thread_then_done():
    import time

    out = io.StringIO()
    prog = Progress(stream=out, min_s=0.05, log_interval_s=0.1)
    with prog.ticker("optimize-mounts: rear cab", 10.0):
        time.sleep(0.45)
    lines = out.getvalue().splitlines()
    ticks = [ln for ln in lines if "elapsed" in ln]
    assert 2 <= len(ticks) <= 6 and all("ETA ~0:" in ln and "(expected 0:10)" in ln for ln in ticks)
    assert lines[-1].startswith("    optimize-mounts: rear cab: done in 0.")
    quiet = io.StringIO()
    with Progress(stream=quiet, enabled=False, min_s=0.0).ticker("x", 1.0):
        time.sleep(0.1)
    assert quiet.getvalue() == ""


def test_counted_messages_weigh_the_eta_by_the_units():
    from ride_opt.cli.commands._common import counted_messages

    clock = FakeClock()
    out = io.StringIO()
    prog = Progress(stream=out, clock=clock, min_s=float("inf"))
    prog.start("bench controllers")
    cb = counted_messages(prog, [("passive", 1.0), ("nmpc N=10", 8.0), ("lqg", 1.0)])
    clock.t += 2.0
    cb("passive N=None: 3 us/step")
    clock.t += 16.0
    cb("nmpc N=10: 1200 us/step")
    lines = out.getvalue().splitlines()
    # after 9 of 10 expected seconds in 18 s: 1 s left at 2 s per expected second
    assert lines[-2].endswith("[1/3, elapsed 0:02, ETA 0:18]") or "[1/3," in lines[-2]
    assert lines[-1] == "nmpc N=10: 1200 us/step  [2/3, elapsed 0:18, ETA 0:02]"


def test_the_plan_names_every_stage_reproduce_runs():
    # the overall ETA adds the planned stages: their names must be the stage names the pipeline starts
    from ride_opt.study import costs
    from ride_opt.study.pipeline import REPRODUCE_KEYS, SETTINGS

    stages = [k for k in REPRODUCE_KEYS if k not in ("timing", "meta")]
    quick = costs.reproduce_plan(SETTINGS["quick"], True, set(stages), 2)
    assert list(quick) == stages[:7] + ["controllers: bump-stop sensitivity", "mpc"]
    full = costs.reproduce_plan(SETTINGS["full"], False, set(stages), 2)
    assert "controllers: gravel seed ensemble" in full and all(v > 0 for v in full.values())
    # the stage costs follow the run sizes: the full run is expected to take longer in every simulation stage
    for k in ("ride", "design", "controllers", "mpc"):
        assert full[k] > quick[k]


def test_longest_first_batch_on_two_workers_within_1_5x():
    # a batch hands out the most expensive points first (as run_sweep and the study's run_points do): they
    # finish in pairs, so counting completed points only would make the first ETA about twice the truth.
    # The reporter is the one the study uses: a StageWork unit moved by a BatchEstimate (ride_opt.study.common)
    costs = sorted(skewed_costs(), reverse=True)
    clock = FakeClock()
    prog = Progress(stream=io.StringIO(), mode="quiet", clock=clock)
    prog.start("ensemble")
    first, span = 3.0, sum(costs) / 2
    part = StageWork(prog, [("ensemble points", first + span)]).part("ensemble points")
    batch = BatchEstimate(costs, 2, clock=clock)
    free = [clock.t + SPEED * first] * 2
    ends = []
    for k, c in enumerate(costs):
        w = int(np.argmin(free))
        free[w] += SPEED * c
        ends.append((free[w], k))
    t_end = max(free)
    seen = []
    for t, k in sorted(ends):
        clock.t = t
        part.to((first + batch.complete(k) * span) / (first + span))
        seen.append((prog.fraction(), prog.stage_eta(), t_end - t))
    r = ratios_after(seen, 0.10, 0.90)
    assert 1 / TARGET <= min(r) and max(r) <= TARGET, (min(r), max(r))
    assert prog.fraction() == pytest.approx(1.0)


def test_heartbeat_refreshes_the_log_line_during_a_long_unit():
    # one unit that runs 0.8 s without reporting: the heartbeat prints the line every log interval
    import time

    out = io.StringIO()
    prog = Progress(stream=out, min_s=0.0, log_interval_s=0.2)
    prog.start("figures")
    prog.work(10.0)
    prog.advance(1.0)
    time.sleep(0.8)
    prog.done("figures")
    status = [ln for ln in out.getvalue().splitlines() if "ETA" in ln and "%" in ln]
    assert len(status) >= 3
    assert all("  10 %" in ln for ln in status)        # no unit finished: the share stays, the ETA counts down


def test_the_ensemble_reporter_knows_the_points_the_sweep_runs(monkeypatch):
    # the gravel ensemble's ETA follows the points gravel_controller_comparison hands to run_sweep:
    # captured from the real call (run_sweep stopped there), same identities, none twice
    from ride_opt.study import costs
    from ride_opt.study.stage_control import _ensemble_id
    from ride_opt.sweep import runner

    class Captured(Exception):
        pass

    seen = {}

    def capture(spec, out_dir, **kw):
        seen["points"] = spec.points
        raise Captured

    monkeypatch.setattr(runner, "run_sweep", capture)
    with pytest.raises(Captured):
        runner.gravel_controller_comparison(seeds=2, duration_s=30.0)
    mine = costs.gravel_ensemble_points(2, 30.0)
    assert sorted(map(_ensemble_id, mine)) == sorted(map(_ensemble_id, seen["points"]))
    assert len(set(map(_ensemble_id, mine))) == len(mine)
