"""``ride-opt reproduce``: every finished stage written as it ends, interrupted runs marked partial, ``--resume``.

The mechanism is tested on stand-in stages (``fake_stages``: each returns a small dict at once,
and can raise, send this process SIGINT/SIGTERM, or swallow the interrupt as CasADi can); the
one slow test interrupts a real ``--quick`` run.
"""

import json
import os
import signal
import time

import pytest
from _cli import run_cli

from ride_opt.study import pipeline, report, stage_control, stage_design, stage_model, stage_ride
from ride_opt.study.common import write_files_atomically
from ride_opt.study.pipeline import REPRODUCE_KEYS, ReproduceInterrupted
from ride_opt.study.resume import STAGE_ORDER

FSO = {"FSO1": {"truck": "baseline_rear_cab", "truck_overrides": {"k_cf": 1.0e5}, "controller": "fuzzy"}}


class FakeStages:
    """Stand-ins for the stage functions: ``calls`` lists the stages run; ``action[stage]`` what a stage does."""

    def __init__(self):
        self.calls = []
        self.action = {}
        self.extra_seen = None
        self.seen_files = {}

    def __call__(self, stage, value=None):
        self.calls.append(stage)
        what = self.action.get(stage)
        if what in (signal.SIGINT, signal.SIGTERM):
            os.kill(os.getpid(), what)
            time.sleep(5.0)   # the handler raises here
            raise AssertionError("the signal was not raised")
        if what == "swallow":   # an extension that clears the KeyboardInterrupt and goes on
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(5.0)
            except KeyboardInterrupt:
                pass
        if what == "swallow-and-fail":   # ... or turns it into an error of its own
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(5.0)
            except KeyboardInterrupt:
                raise RuntimeError("an error the interrupt caused") from None
        if what == "fail":
            raise RuntimeError(f"{stage} broke")
        if what == "peek":   # what results.json says while this stage runs
            with open(os.path.join(self.out, "results.json")) as fh:
                self.seen_files[stage] = json.load(fh)
        return value if value is not None else {"value": f"{stage} result", "number": 1.5}


@pytest.fixture
def fake(monkeypatch):
    f = FakeStages()
    monkeypatch.setattr(stage_model, "modes_stage", lambda truck: f("modes"))
    monkeypatch.setattr(stage_model, "static_stage", lambda truck: f("static_loads"))
    monkeypatch.setattr(stage_model, "beaming_stage", lambda: f("beaming"))
    monkeypatch.setattr(stage_ride, "ride_stage", lambda *a, **k: f("ride"))
    monkeypatch.setattr(stage_design, "design_stage", lambda *a, **k: (f("design"), dict(FSO)))
    monkeypatch.setattr(stage_control, "rls_stage", lambda *a, **k: f("rls"))

    def controllers(*a, extra_configs=None, **k):
        f.extra_seen = dict(extra_configs or {})
        return f("controllers", {"by_road": {}, "configs": sorted(extra_configs or {})})

    monkeypatch.setattr(stage_control, "controllers_stage", controllers)
    monkeypatch.setattr(stage_control, "gravel_ensemble_stage",
                        lambda *a, **k: f("controllers: gravel seed ensemble"))
    monkeypatch.setattr(stage_control, "bump_stop_sensitivity", lambda *a, **k: f("controllers: bump-stop sensitivity"))
    monkeypatch.setattr(stage_control, "mpc_stage", lambda *a, **k: f("mpc"))
    monkeypatch.setattr(report, "_stage_ok", lambda st: False)   # the report's tables need real results
    return f


def _results(out):
    with open(out / "results.json") as fh:
        return json.load(fh)


#: what differs between two runs of the same stages (times, load, the run's date)
VOLATILE = {"timing", "created", "load_average", "machine", "resumed"}


def _stable(obj):
    if isinstance(obj, dict):
        return {k: _stable(v) for k, v in obj.items() if k not in VOLATILE}
    return obj


def _cli(out, *flags):
    return run_cli(["reproduce", "--out", out, "--workers", "1", *flags])


def test_each_stage_is_written_as_it_ends(fake, tmp_path):
    fake.out = tmp_path
    fake.action = {"static_loads": "peek", "mpc": "peek"}
    code, _, err = _cli(tmp_path)
    assert code == 0, err
    seen = fake.seen_files["static_loads"]          # during the second stage: the first one is on disk
    assert seen["partial"] is True and seen["stages_done"] == ["modes"] and seen["stage_interrupted"] is None
    assert seen["modes"] == {"value": "modes result", "number": 1.5} and seen["static_loads"] is None
    assert fake.seen_files["mpc"]["stages_done"] == list(STAGE_ORDER[:-1])
    final = _results(tmp_path)
    assert set(final) == set(REPRODUCE_KEYS)        # the finished file: no partial keys
    assert final["controllers"]["gravel_seed_ensemble"]["value"] == "controllers: gravel seed ensemble result"
    assert "PARTIAL" not in (tmp_path / "report.md").read_text()
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_leaves_the_finished_stages_marked_partial(fake, tmp_path, signum, status):
    fake.action = {"ride": signum}
    code, out, err = _cli(tmp_path, "--quick")
    assert code == status
    name = signal.Signals(signum).name
    lines = [line for line in err.splitlines() if line.startswith("ride-opt reproduce:")]
    assert len(lines) == 1 and f"by {name} during stage ride" in lines[0] and "--resume" in lines[0], err
    assert "Traceback" not in err
    res = _results(tmp_path)
    assert res["partial"] is True and res["interrupted_by"] == name and res["stage_interrupted"] == "ride"
    assert res["stages_done"] == ["modes", "static_loads", "beaming"]
    assert res["beaming"]["value"] == "beaming result" and res["ride"] is None
    report = (tmp_path / "report.md").read_text().splitlines()
    assert report[2].startswith(f"**PARTIAL RUN**: interrupted by {name} during stage `ride`; 3 stage(s) finished")
    assert "--quick --resume" in report[2]


def test_the_python_api_raises_the_interrupt_with_the_stage(fake, tmp_path):
    fake.action = {"design": signal.SIGINT}
    with pytest.raises(ReproduceInterrupted) as info:
        pipeline.reproduce(str(tmp_path), workers=1, progress=False)
    exc = info.value
    assert isinstance(exc, KeyboardInterrupt) and exc.exit_status == 130 and exc.stage == "design"
    assert exc.stages_done == ["modes", "static_loads", "beaming", "ride"]
    assert exc.results_path == os.path.join(str(tmp_path), "results.json")
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL     # the run's handlers are gone again


@pytest.mark.parametrize("how", ["swallow", "swallow-and-fail"])
def test_an_interrupt_an_extension_swallowed_still_ends_the_run(fake, tmp_path, how):
    # latched (ride_opt.runtime.interrupts): the stage is the interrupted one, neither finished nor failed
    fake.action = {"rls": how}
    code, _, err = _cli(tmp_path)
    assert code == 130, err
    res = _results(tmp_path)
    assert res["stage_interrupted"] == "rls" and res["rls"] is None and "rls" not in res["stages_done"]
    assert fake.calls[-1] == "rls"


def test_resume_runs_only_the_stages_not_finished(fake, tmp_path):
    fake.action = {"controllers: bump-stop sensitivity": signal.SIGINT}
    assert _cli(tmp_path)[0] == 130
    before = _results(tmp_path)
    assert before["stages_done"] == list(STAGE_ORDER[:8])
    fake.calls.clear()
    fake.action = {}
    code, out, err = _cli(tmp_path, "--resume")
    assert code == 0, err
    assert fake.calls == ["controllers: bump-stop sensitivity", "mpc"]
    assert "8 taken over from the interrupted run" in err
    res = _results(tmp_path)
    assert set(res) == set(REPRODUCE_KEYS)
    assert res["controllers"]["gravel_seed_ensemble"] == before["controllers"]["gravel_seed_ensemble"]
    assert res["controllers"]["bump_stop_sensitivity"]["value"] == "controllers: bump-stop sensitivity result"
    assert res["meta"]["resumed"]["stages_taken_over"] == list(STAGE_ORDER[:8])
    # the times of the stages taken over are the first run's; the totals add both runs
    for stage in STAGE_ORDER[:8]:
        assert res["timing"]["stage_wall_s"][stage] == before["timing"]["stage_wall_s"][stage]
    assert set(res["timing"]["stage_wall_s"]) == set(STAGE_ORDER)
    assert res["timing"]["total_wall_s"] >= before["timing"]["total_wall_s"]


def test_resumed_files_equal_an_uninterrupted_runs(fake, tmp_path):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    assert _cli(whole)[0] == 0
    fake.action = {"controllers": signal.SIGTERM}      # after design: its FSO configurations must come back
    assert _cli(cut)[0] == 143
    fake.action, fake.extra_seen = {}, None
    assert _cli(cut, "--resume")[0] == 0
    assert fake.extra_seen == FSO
    assert _stable(_results(cut)) == _stable(_results(whole))
    def report(folder):   # the run line has the times
        return [ln for ln in (folder / "report.md").read_text().splitlines() if not ln.startswith("Run: ")]

    assert report(cut) == report(whole)


def test_a_failed_stage_is_run_again_on_resume(fake, tmp_path):
    fake.action = {"beaming": "fail", "rls": signal.SIGINT}
    assert _cli(tmp_path, "--quick")[0] == 130
    assert _results(tmp_path)["beaming"]["status"] == "failed"
    fake.calls.clear()
    fake.action = {}
    assert _cli(tmp_path, "--quick", "--resume")[0] == 0
    assert fake.calls == ["beaming", "rls", "controllers", "controllers: bump-stop sensitivity", "mpc"]
    assert _results(tmp_path)["meta"]["failures"] == []


@pytest.mark.parametrize("flags, differs", [
    (["--stages", "modes,ride"], "--stages: the run in the folder ran modes,static_loads,beaming,ride,design,rls,"
                                 "controllers,mpc, this one asks for modes,ride"),
    (["--quick"], "--quick: the run in the folder is full (no --quick), this one --quick"),
    (["--truck", "full_cab"], "--truck: the run in the folder used"),
])
def test_resume_refuses_other_flags(fake, tmp_path, flags, differs):
    fake.action = {"ride": signal.SIGINT}
    assert _cli(tmp_path)[0] == 130
    before = (tmp_path / "results.json").read_text()
    fake.calls.clear()
    code, _, err = _cli(tmp_path, "--resume", *flags)
    assert code == 2 and fake.calls == []
    assert err.count("\n") == 1 and err.startswith("ride-opt reproduce: error: --resume = ") and differs in err, err
    assert (tmp_path / "results.json").read_text() == before


def test_resume_refuses_a_truck_file_that_changed(fake, tmp_path):
    from ride_opt.params import truck_file

    path = tmp_path / "truck.toml"
    path.write_text(truck_file("baseline_rear_cab").read_text())
    out = tmp_path / "out"
    fake.action = {"ride": signal.SIGINT}
    assert _cli(out, "--truck", path)[0] == 130
    path.write_text(path.read_text().replace("k_1 = 540000.0", "k_1 = 450000.0"))
    code, _, err = _cli(out, "--truck", path, "--resume")
    assert code == 2 and f"--truck: {path} changed since the run in the folder began (k_1: 540000.0 then, " \
                          f"450000.0 now)" in err, err


def test_resume_of_a_finished_run_has_nothing_to_do(fake, tmp_path):
    assert _cli(tmp_path, "--quick")[0] == 0
    fake.calls.clear()
    code, out, err = _cli(tmp_path, "--quick", "--resume")
    assert code == 0 and fake.calls == [] and "is a finished run; nothing to resume" in out, (out, err)


def test_resume_without_results_is_a_one_line_error(fake, tmp_path):
    code, _, err = _cli(tmp_path / "empty", "--resume")
    assert code == 2 and err.count("\n") == 1 and "--resume" in err and "there is no" in err and fake.calls == []


def test_a_new_run_over_a_partial_one_says_so(fake, tmp_path):
    fake.action = {"ride": signal.SIGINT}
    assert _cli(tmp_path)[0] == 130
    fake.action = {}
    code, _, err = _cli(tmp_path)
    assert code == 0 and "holds an interrupted run (3 stage(s) finished); starting a new run" in err
    assert "partial" not in _results(tmp_path)


@pytest.mark.parametrize("name, text", [("results.json", '{"rows": [1, 2]}'), ("results.json", "not json"),
                                        ("report.md", "# my notes\n")])
def test_a_users_own_files_are_not_overwritten(fake, tmp_path, name, text):
    (tmp_path / name).write_text(text)
    for flags in ((), ("--resume",)):
        code, _, err = _cli(tmp_path, *flags)
        assert code == 2 and err.count("\n") == 1 and "it is not overwritten" in err, err
    assert (tmp_path / name).read_text() == text and fake.calls == []


def test_atomic_writes_replace_whole_files(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.md"
    a.write_text("old")
    write_files_atomically({str(a): "new a", str(b): "new b"})
    assert a.read_text() == "new a" and b.read_text() == "new b"
    assert sorted(os.listdir(tmp_path)) == ["a.json", "b.md"]
