"""Fault tests of the sweep machinery: torn and corrupt stores, lost workers, killed parents, concurrent runs.

The sweeps here use the frequency method (a point costs milliseconds once the model is
built) or a test evaluator that sleeps, so every test takes seconds.  Where signals are
involved the sweep runs in a subprocess (``python -c`` with this worktree on the path)
and the test waits on marker files the evaluator writes, not on timings.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ride_opt.cli import main
from ride_opt.sweep import SerialExecutor, run_sweep, sweep_from_mapping

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_fault_workers as workers_mod  # noqa: E402  (the pool's workers import it by this name)

TESTS_DIR = Path(__file__).resolve().parent
REPO = TESTS_DIR.parent


def freq12(**changes):
    """A 12-point frequency-domain sweep: 4 roads x 3 speeds, passive (seed-free, milliseconds a point)."""
    data = {"name": "f12", "method": "frequency", "duration_s": 10.0,
            "metrics": ["weighted_rms_total_g", "max_seat_stroke_m"],
            "axes": {"road": ["smooth_highway", "gravel", "iso_B", "iso_C"], "speed_mph": [30.0, 40.0, 50.0]}}
    data.update(changes)
    return data


def write_toml(path, data):
    """Write the flat sweep mappings used here as TOML (no TOML writer in the dependencies)."""
    def v(x):
        return json.dumps(x)
    lines = [f"{k} = {v(x)}" for k, x in data.items() if k != "axes"] + ["[axes]"]
    lines += [f"{k} = {v(x)}" for k, x in data["axes"].items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def csv_rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


class DroppingExecutor(SerialExecutor):
    """Evaluates in process but loses the result of every ``drop``-th item (a broken executor)."""

    def __init__(self, drop):
        super().__init__()
        self.drop = drop

    def results(self, fn, items):
        for i, item in enumerate(items):
            if i != self.drop:
                yield item, fn(item), None


# ------------------------------------------------------------------------------ 1. torn last line

def test_torn_last_line_is_repaired_and_its_point_evaluated_again(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    spec = sweep_from_mapping(freq12())
    first = run_sweep(spec, out, executor=SerialExecutor(), progress=False, plots=False)
    assert first.ok and len(csv_rows(out / "results.csv")) == 12
    store = out / "results.jsonl"
    size = store.stat().st_size
    os.truncate(store, size - 150)  # a row is ~480 bytes: the last row loses its end and its newline
    torn_at = store.read_bytes().rindex(b"\n") + 1
    # the rerun is the CLI (in process, to keep the test fast): it repairs the tail, evaluates the lost point, exits 0
    import ride_opt.sweep.runner as runner

    monkeypatch.setattr(runner, "make_executor", lambda **kw: SerialExecutor())
    f = write_toml(tmp_path / "f12.toml", freq12())
    assert main(["sweep", str(f), "--out", str(out), "--no-plots"]) == 0
    cap = capsys.readouterr()
    warning = [ln for ln in cap.err.splitlines() if ln.startswith("warning:")]
    assert len(warning) == 1 and str(store) in warning[0] and "line 12" in warning[0]
    assert f"byte offset {torn_at}" in warning[0] and "torn" in warning[0]
    assert "12 rows (1 evaluated, 11 skipped), 0 failed, 0 missing" in cap.out
    rows = csv_rows(out / "results.csv")
    assert len(rows) == 12 and sorted(int(r["index"]) for r in rows) == list(range(12))
    assert all(r["status"] == "ok" and float(r["weighted_rms_total_g"]) > 0 for r in rows)
    # the store is whole again: every line is a row, the torn bytes are kept aside with their offset
    lines = store.read_text().splitlines()
    assert len(lines) == 12 and all(json.loads(ln)["key"] for ln in lines)
    rejected = [json.loads(ln) for ln in (out / "results.jsonl.rejected").read_text().splitlines()]
    assert [r["byte_offset"] for r in rejected] == [torn_at]


def test_store_ending_in_a_complete_row_without_newline_keeps_the_row(tmp_path):
    out = tmp_path / "run"
    spec = sweep_from_mapping(freq12())
    run_sweep(spec, out, executor=SerialExecutor(), progress=False, plots=False)
    store = out / "results.jsonl"
    os.truncate(store, store.stat().st_size - 1)  # only the final newline lost
    ex = DroppingExecutor(drop=None)
    run = run_sweep(spec, out, executor=ex, progress=False, plots=False, warn=None)
    assert run.n_evaluated == 0 and run.ok and store.read_bytes().endswith(b"}\n")
    assert len(store.read_text().splitlines()) == 12


def test_a_lost_row_is_never_reported_complete(tmp_path, monkeypatch, capsys):
    # an executor that loses one result: the run counts the point as missing and the CLI exits 1
    spec = sweep_from_mapping(freq12())
    run = run_sweep(spec, tmp_path / "a", executor=DroppingExecutor(drop=3), progress=False, plots=False)
    assert run.n_missing == 1 and not run.complete and not run.ok and len(run.rows) == 11
    assert sum(g.n_missing for g in run.summary.groups) == 1
    missing = [g for g in run.summary.groups if g.n_missing]
    assert missing[0].n_ok == 0 and "1 missing" in run.summary.text()
    import ride_opt.sweep.runner as runner

    monkeypatch.setattr(runner, "make_executor", lambda **kw: DroppingExecutor(drop=0))
    f = write_toml(tmp_path / "f12.toml", freq12())
    assert main(["sweep", str(f), "--out", str(tmp_path / "b"), "--no-plots"]) == 1
    cap = capsys.readouterr()
    assert "11 rows" in cap.out and "1 missing" in cap.out and "0 failed and 1 missing of 12 points" in cap.err
    # --json says so too
    assert main(["sweep", str(f), "--out", str(tmp_path / "c"), "--no-plots", "--json"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["complete"] is False and d["n_missing"] == 1 and d["n_rows"] == 11


# ------------------------------------------------------------------------------ 2. a dead worker

@pytest.fixture
def fault_dir(tmp_path, monkeypatch):
    d = tmp_path / "faults"
    d.mkdir()
    monkeypatch.setenv(workers_mod.FAULT_DIR_ENV, str(d))  # the spawned workers inherit it
    return d


@pytest.mark.slow  # two pool start-ups: 6-10 s on the loaded 2-core machine (load 7-10)
def test_a_killed_worker_costs_only_a_retry(tmp_path, fault_dir, monkeypatch):
    import ride_opt.sweep.runner as runner

    monkeypatch.setattr(runner, "evaluate_point", workers_mod.kill_own_worker_once)
    spec = sweep_from_mapping(freq12())
    seen = []
    run = run_sweep(spec, tmp_path / "run", workers=2, progress=False, plots=False, warn=seen.append)
    victim_pid = int((fault_dir / "killed_4").read_text())  # gravel 40 mph is point 4 (roads outer, speeds inner)
    assert run.ok and run.n_failed == 0 and len(run.rows) == 12
    assert all(r["status"] == "ok" for r in run.rows)
    # one pool break; the points in flight with it (the victim and at most one other) were retried
    assert run.worker_losses == 1 and 1 <= run.points_retried <= 2
    assert len(seen) == 1 and f"pid {victim_pid} killed by SIGKILL" in seen[0] and "pool restarted" in seen[0]
    params = json.loads((tmp_path / "run" / "sweep_parameters.json").read_text())
    assert params["runs"][-1]["worker_losses"] == 1


@pytest.mark.slow  # four pool start-ups: 14-20 s on the loaded 2-core machine (load 7-10)
def test_a_point_that_always_kills_its_worker_fails_alone_after_its_retries(tmp_path, fault_dir, monkeypatch):
    import ride_opt.sweep.runner as runner

    monkeypatch.setattr(runner, "evaluate_point", workers_mod.kill_own_worker_always)
    run = run_sweep(sweep_from_mapping(freq12()), tmp_path / "run", workers=2, progress=False, plots=False,
                    warn=None)
    attempts = (fault_dir / "attempts").read_text().split()
    # a death is charged to a point only when it ran alone: 3 charged attempts (the first and max_retries = 2
    # retries), plus one uncharged attempt if the first death came with the other worker's point in flight
    assert len(attempts) in (3, 4) and run.worker_losses == len(attempts)
    bad = [r for r in run.rows if r["status"] != "ok"]
    assert [(r["road"], r["speed_mph"]) for r in bad] == [("gravel", 40.0)]
    assert bad[0]["error"].startswith("WorkerLost: the worker process evaluating this point died 3 times")
    assert run.n_failed == 1 and run.complete and not run.ok
    alone = [w for w in run.warnings if "with 1 point in flight" in w]
    assert [w.split("pool restarted, ")[1] for w in alone] == [
        "retrying the point (retry 1 of 2)", "retrying the point (retry 2 of 2)", "giving the point up after 2 retries"]
    # re-evaluations: its 2 retries, plus both points of a first death with two in flight
    assert run.points_retried == (2 if len(attempts) == 3 else 4)


# ------------------------------------------------------------------------------ 3. signals, orphans

#: the CLI in a subprocess, with the slow test evaluator in place of the real one
SWEEP_SCRIPT = """
import os
import sys
sys.path.insert(0, {tests!r})
import sweep_fault_workers
import ride_opt.sweep.runner as runner
runner.evaluate_point = sweep_fault_workers.slow_point
from ride_opt.cli import main
with open(os.path.join(os.environ[sweep_fault_workers.FAULT_DIR_ENV], "main"), "w") as fh:
    fh.write(str(os.getpid()))  # imports done: the command starts
sys.exit(main(sys.argv[1:]))
"""


def start_sweep(tmp_path, out, fault_dir, *extra, fast_below=4, sleep_s=60):
    """Start ``ride-opt sweep`` on the 12-point sweep in a subprocess (2 workers, slow evaluator)."""
    toml = write_toml(tmp_path / "f12.toml", freq12())
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]),
               RIDE_OPT_TEST_FAST_BELOW=str(fast_below), RIDE_OPT_TEST_SLEEP_S=str(sleep_s))
    env[workers_mod.FAULT_DIR_ENV] = str(fault_dir)
    cmd = [sys.executable, "-c", SWEEP_SCRIPT.format(tests=str(TESTS_DIR)), "sweep", str(toml), "--out", str(out),
           "--workers", "2", "--no-plots", *extra]
    # its own session: a signal to its process group reaches it and its workers, like Ctrl-C in a terminal
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_for(cond, timeout=60.0, what="condition"):
    t_end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > t_end:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


def children(pid):
    """PIDs whose parent is ``pid`` (a /proc scan; no psutil)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def running(pid):
    """True if ``pid`` exists and is not a zombie (a dead child waiting to be reaped counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def started_workers(fault_dir, n=2):
    """Wait until ``n`` slow points are running; their worker PIDs."""
    wait_for(lambda: len(list(fault_dir.glob("started_*"))) >= n, what=f"{n} slow points to start")
    time.sleep(0.1)  # let the writers finish the PID text
    return {int(f.read_text()) for f in fault_dir.glob("started_*")}


linux_only = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")


@linux_only
@pytest.mark.slow  # a subprocess with a 2-worker pool: 3-6 s on the loaded 2-core machine (load 7-10)
@pytest.mark.parametrize("sig, status, group", [(signal.SIGTERM, 143, False), (signal.SIGINT, 130, True)],
                         ids=["SIGTERM-parent", "SIGINT-group"])
def test_sigterm_and_sigint_write_the_tables_and_leave_no_worker(tmp_path, fault_dir, sig, status, group):
    out = tmp_path / "run"
    proc = start_sweep(tmp_path, out, fault_dir)
    try:
        worker_pids = started_workers(fault_dir)
        kids = set(children(proc.pid))
        assert worker_pids <= kids
        if group:  # Ctrl-C: the whole process group gets SIGINT; the workers ignore it, the parent stops them
            os.killpg(proc.pid, sig)
        else:  # kill PID / a batch system's time limit: only the parent gets SIGTERM
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == status, err
    assert f"exit {status}" in err and "rerun the same command to resume" in err and "Traceback" not in err
    # the four finished points are in the tables; the two in flight are not (they were cut short)
    rows = csv_rows(out / "results.csv")
    assert sorted(int(r["index"]) for r in rows) == [0, 1, 2, 3]
    assert json.loads((out / "summary.json").read_text())["groups"]
    runs = json.loads((out / "sweep_parameters.json").read_text())["runs"]
    assert runs[-1]["interrupted"] is True and runs[-1]["n_evaluated"] == 4
    wait_for(lambda: not any(running(p) for p in kids), timeout=5.0, what="the workers to exit")


#: seconds between the start of the command (its imports done) and Ctrl-C, one run each: the interrupt lands
#: in the argument checks, the build of the sweep's truck model (CasADi, which swallowed the KeyboardInterrupt
#: before ride_opt.runtime.interrupts latched it), the pool's start-up, the fast points or the slow ones
CTRL_C_DELAYS_S = (0.0, 0.15, 0.3, 0.5, 0.8, 1.2)


@linux_only
@pytest.mark.slow  # six subprocesses with a 2-worker pool: 15-25 s on the loaded 2-core machine
def test_ctrl_c_at_any_moment_ends_the_run_within_seconds(tmp_path):
    for k, delay in enumerate(CTRL_C_DELAYS_S):
        faults = tmp_path / f"faults{k}"
        faults.mkdir()
        proc = start_sweep(tmp_path, tmp_path / f"run{k}", faults)
        try:
            wait_for(lambda: (faults / "main").exists(), what="the command to start")
            time.sleep(delay)
            kids = set(children(proc.pid))
            os.killpg(proc.pid, signal.SIGINT)
            t0 = time.monotonic()
            try:
                _, err = proc.communicate(timeout=15)  # the slow points take 60 s: an ignored Ctrl-C shows
            except subprocess.TimeoutExpired:
                pytest.fail(f"run {k} (Ctrl-C {delay} s after start) still running 15 s after the interrupt")
            kids |= set(children(proc.pid))
        finally:
            proc.kill()
        what = f"run {k} (Ctrl-C {delay} s after start, ended {time.monotonic() - t0:.1f} s later)"
        assert proc.returncode == 130, (what, err)
        assert "interrupted" in err and "Traceback" not in err, (what, err)
        wait_for(lambda: not any(running(p) for p in kids), timeout=5.0, what=f"the workers of {what} to exit")


@linux_only
@pytest.mark.slow  # a subprocess with a 2-worker pool: 3-6 s on the loaded 2-core machine (load 7-10)
def test_sigkill_of_the_parent_takes_the_workers_with_it(tmp_path, fault_dir):
    out = tmp_path / "run"
    proc = start_sweep(tmp_path, out, fault_dir)
    try:
        worker_pids = started_workers(fault_dir)
        kids = set(children(proc.pid))
        assert worker_pids <= kids and all(running(p) for p in worker_pids)
        proc.kill()  # SIGKILL: no handler runs in the parent
        proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == -signal.SIGKILL
    # PR_SET_PDEATHSIG: the kernel kills the workers with the parent (they would sleep 60 s otherwise)
    wait_for(lambda: not any(running(p) for p in worker_pids), timeout=3.0, what="the workers to die")
    # the resource tracker exits once no process holds its pipe
    wait_for(lambda: not any(running(p) for p in kids), timeout=5.0, what="every child to exit")
    # the rows finished before the kill are in the store: a rerun resumes from them
    assert len((out / "results.jsonl").read_text().splitlines()) == 4


# ------------------------------------------------------------------------------ 4. two runs, one directory

def plain_sweep(tmp_path, out, *extra):
    """The real CLI in a subprocess (no test evaluator), for the run that finds the directory locked."""
    toml = write_toml(tmp_path / "f12.toml", freq12())
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
    cmd = [sys.executable, "-c", "import sys; from ride_opt.cli import main; sys.exit(main(sys.argv[1:]))", "sweep",
           str(toml), "--out", str(out), "--workers", "1", "--no-plots", *extra]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@linux_only
@pytest.mark.slow  # two subprocesses: ~9 s on the loaded 2-core machine
def test_a_second_run_into_a_busy_directory_refuses_naming_the_first(tmp_path, fault_dir):
    out = tmp_path / "run"
    first = start_sweep(tmp_path, out, fault_dir)  # holds the directory: points 4 and 5 sleep
    try:
        started_workers(fault_dir)
        second = plain_sweep(tmp_path, out)
        sout, serr = second.communicate(timeout=60)
        assert second.returncode == 2
        lines = serr.strip().splitlines()
        assert len(lines) == 1 and f"PID {first.pid}" in lines[0] and "started 20" in lines[0]
        assert "--wait" in lines[0] and str(out) in lines[0] and sout == ""
        # the refused run wrote nothing
        assert len((out / "results.jsonl").read_text().splitlines()) == 4
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=30)
        assert first.returncode == 143
    finally:
        first.kill()


@linux_only
@pytest.mark.slow  # two subprocesses: ~10 s on the loaded 2-core machine
def test_wait_runs_after_the_first_and_evaluates_only_what_is_left(tmp_path, fault_dir):
    out = tmp_path / "run"
    first = start_sweep(tmp_path, out, fault_dir, fast_below=10)  # points 10 and 11 sleep 60 s
    second = None
    try:
        started_workers(fault_dir)
        second = start_sweep(tmp_path, out, fault_dir, "--wait", fast_below=12)  # its points are instant
        line = second.stderr.readline()  # blocks until the second run reports that it waits
        assert f"in use by another sweep run (PID {first.pid}" in line and "waiting" in line
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=30)
        assert first.returncode == 143
        sout, serr = second.communicate(timeout=60)
    finally:
        first.kill()
        if second is not None:
            second.kill()
    assert second.returncode == 0, serr
    assert "12 rows (2 evaluated, 10 skipped), 0 failed, 0 missing" in sout
    assert len((out / "results.jsonl").read_text().splitlines()) == 12  # no point evaluated twice
    runs = json.loads((out / "sweep_parameters.json").read_text())["runs"]
    assert [r["n_evaluated"] for r in runs] == [10, 2]  # both run records kept


@linux_only
@pytest.mark.slow  # one subprocess: ~5 s on the loaded 2-core machine
def test_the_lock_of_a_killed_run_is_taken_over(tmp_path, fault_dir, capsys, monkeypatch):
    out = tmp_path / "run"
    first = start_sweep(tmp_path, out, fault_dir)
    try:
        started_workers(fault_dir)
        first.kill()
        first.communicate(timeout=30)
    finally:
        first.kill()
    assert json.loads((out / ".lock").read_text())["pid"] == first.pid  # its record is left behind
    import ride_opt.sweep.runner as runner

    monkeypatch.setattr(runner, "make_executor", lambda **kw: SerialExecutor())
    assert main(["sweep", str(tmp_path / "f12.toml"), "--out", str(out), "--no-plots"]) == 0
    cap = capsys.readouterr()
    assert f"previous run (PID {first.pid}" in cap.err and "ended without releasing" in cap.err
    assert "12 rows (8 evaluated, 4 skipped)" in cap.out
    assert (out / ".lock").read_text() == ""  # released cleanly


# ------------------------------------------------------------------------------ 5. corrupt store rows

class CountingSerial(SerialExecutor):
    """In-process executor that records which points it evaluated."""

    def __init__(self, fn=None):
        super().__init__()
        self.seen = []
        self.fn = fn

    def results(self, fn, items):
        for item in items:
            self.seen.append(item["index"])
            yield item, (self.fn or fn)(item), None


def _edit_row(field, value):
    def edit(row):
        row[field] = value
        return json.dumps(row)
    return edit


def _drop(field):
    def edit(row):
        del row[field]
        return json.dumps(row)
    return edit


#: line 3 of the store (point 2) replaced by: (edit of the parsed row -> new text, words of the warning)
CORRUPTIONS = {
    "missing_wall_s": (_drop("wall_s"), "missing field(s) wall_s"),
    "missing_status": (_drop("status"), "missing field(s) status"),
    "missing_road": (_drop("road"), "missing field(s) road"),
    "unhashable_key": (_edit_row("key", ["a", "list"]), "key is list, not a string"),
    "no_key": (_drop("key"), "key is missing"),
    "bad_status": (_edit_row("status", "done"), "status 'done' is not one of ok, failed"),
    "infinity_metric": (lambda row: json.dumps(row).replace('"weighted_rms_total_g": ', '"weighted_rms_total_g": '
                                                            'Infinity, "was": ', 1), "non-finite number Infinity"),
    "nan_wall_s": (lambda row: json.dumps(row).replace('"wall_s": ', '"wall_s": NaN, "was": ', 1),
                   "non-finite number NaN"),
    "huge_metric": (lambda row: json.dumps(row).replace('"weighted_rms_total_g": ', '"weighted_rms_total_g": '
                                                        '1e999, "was": ', 1), "weighted_rms_total_g = inf"),
    "null_metric_ok": (_edit_row("weighted_rms_total_g", None), "an ok row with weighted_rms_total_g = None"),
    "string_metric": (_edit_row("max_seat_stroke_m", "0.1"), "max_seat_stroke_m = '0.1', not a finite number"),
    "wrong_axes": (_edit_row("road", "iso_H"), "road = 'iso_H' does not match its point ('smooth_highway')"),
    "not_json": (lambda row: '{"index": 2, "key": "abc", "road": ', "not a JSON row"),
    "json_array": (lambda row: "[1, 2, 3]", "a JSON list, not an object"),
    "latin1": (lambda row: json.dumps(row).replace("smooth_highway", "sm\u00f6oth").encode("latin-1"),
               "not UTF-8 text"),
}


@pytest.fixture(scope="module")
def finished_store(tmp_path_factory):
    """The store of the finished 12-point sweep (evaluated once for all the corruption cases)."""
    out = tmp_path_factory.mktemp("finished")
    run = run_sweep(sweep_from_mapping(freq12()), out, executor=SerialExecutor(), progress=False, plots=False)
    assert run.ok
    return (out / "results.jsonl").read_bytes()


@pytest.mark.parametrize("case", sorted(CORRUPTIONS))
def test_a_corrupt_row_is_skipped_with_file_and_line_and_its_point_evaluated_again(tmp_path, finished_store, case):
    edit, words = CORRUPTIONS[case]
    out = tmp_path / "run"
    out.mkdir()
    lines = finished_store.splitlines()
    row = json.loads(lines[2])
    assert row["index"] == 2 and row["road"] == "smooth_highway"
    new = edit(row)
    lines[2] = new if isinstance(new, bytes) else new.encode()
    (out / "results.jsonl").write_bytes(b"\n".join(lines) + b"\n")
    seen, ex = [], CountingSerial()
    run = run_sweep(sweep_from_mapping(freq12()), out, executor=ex, progress=False, plots=False, warn=seen.append)
    assert ex.seen == [2]  # only the point of the bad row
    assert len(seen) == 1 and f"{out / 'results.jsonl'} line 3: " in seen[0] and words in seen[0], seen
    assert run.ok and len(run.rows) == 12 and run.warnings == seen
    assert all(is_number(r["weighted_rms_total_g"]) for r in run.rows)
    # a second run finds a clean store: nothing to warn about, nothing to evaluate
    seen2, ex2 = [], CountingSerial()
    assert run_sweep(sweep_from_mapping(freq12()), out, executor=ex2, progress=False, plots=False,
                     warn=seen2.append).ok
    assert ex2.seen == [] and seen2 == []


def is_number(v):
    return isinstance(v, float) and v == v and abs(v) < float("inf")


def test_a_binary_store_is_set_aside_with_a_bounded_number_of_warnings(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    out.mkdir()
    (out / "results.jsonl").write_bytes(bytes(range(256)) * 40)  # 40 "lines" of binary data
    import ride_opt.sweep.runner as runner

    monkeypatch.setattr(runner, "make_executor", lambda **kw: SerialExecutor())
    f = write_toml(tmp_path / "f12.toml", freq12())
    assert main(["sweep", str(f), "--out", str(out), "--no-plots"]) == 0
    cap = capsys.readouterr()
    warnings = [ln for ln in cap.err.splitlines() if ln.startswith("warning:")]
    assert len(warnings) == 6 and all(str(out / "results.jsonl") in w for w in warnings)
    assert "line 1: not a JSON row" in warnings[0] and "not UTF-8 text" in warnings[1]
    assert "more unusable lines" in warnings[5] and "Traceback" not in cap.err
    assert "12 rows (12 evaluated, 0 skipped)" in cap.out
    assert len((out / "results.jsonl.rejected").read_text().splitlines()) == 41


def inf_metric(point):
    """An evaluator whose result is infinite (a diverged simulation) for point 5."""
    row = workers_mod.synthetic_row(point)
    if point["index"] == 5:
        row["max_seat_stroke_m"] = float("inf")
        row["wall_s"] = float("nan")
    return row


def test_a_non_finite_result_is_a_counted_failure_in_strict_json(tmp_path):
    out = tmp_path / "run"
    run = run_sweep(sweep_from_mapping(freq12()), out, executor=CountingSerial(inf_metric), progress=False,
                    plots=False)
    bad = [r for r in run.rows if r["status"] != "ok"]
    assert [r["index"] for r in bad] == [5] and run.n_failed == 1 and not run.ok
    assert bad[0]["error"] == "non-finite result max_seat_stroke_m = inf, wall_s = nan"
    assert bad[0]["max_seat_stroke_m"] is None and bad[0]["undefined"] == {"max_seat_stroke_m": "inf", "wall_s": "nan"}

    def strict(text):
        return json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in strict JSON output"))

    for ln in (out / "results.jsonl").read_text().splitlines():
        strict(ln)
    for name in ("results.json", "summary.json", "sweep_parameters.json"):
        strict((out / name).read_text())
    # the group of point 5 (gravel 50 mph) counts the failure; its statistics are over no point, not a silent gap
    g = run.summary.find(road="gravel", speed_mph=50.0)
    assert (g.n_ok, g.n_failed, g.n_expected) == (0, 1, 1) and g.metrics["max_seat_stroke_m"].n == 0
    text = run.summary.text()
    assert "0/1" in text and "1 failed: non-finite result max_seat_stroke_m = inf, wall_s = nan" in text


# ------------------------------------------------------------------------------ failed seeds in the summary

def test_the_summary_counts_failed_and_missing_seeds_per_group(tmp_path):
    # 3 seeds of passive and skyhook; skyhook seed 1 fails, skyhook seed 2 has no row (lost)
    data = {"name": "s", "method": "time", "duration_s": 4.0, "metrics": ["weighted_rms_total_g"],
            "axes": {"road": ["gravel"], "speed_mph": [40.0], "seeds": [0, 1, 2], "controller": ["passive", "skyhook"]}}
    spec = sweep_from_mapping(data)
    rows = []
    for p in spec.points:
        r = workers_mod.synthetic_row(p.to_dict())
        if p.controller == "skyhook" and p.seed == 1:
            r.update(status="failed", error="SolverError: diverged", weighted_rms_total_g=None)
        if not (p.controller == "skyhook" and p.seed == 2):
            rows.append(r)
    from ride_opt.sweep import summarize

    s = summarize(rows, spec.metrics, spec.group_by, expected=spec.points)
    sky = s.find(controller="skyhook")
    assert (sky.n_ok, sky.n_failed, sky.n_missing, sky.n_expected) == (1, 1, 1, 3)
    assert sky.metrics["weighted_rms_total_g"].n == 1  # the mean is over the one seed that succeeded ...
    line = [ln for ln in s.text().splitlines() if "skyhook" in ln][0]
    assert "1/3" in line and "[1 failed: SolverError: diverged; 1 missing]" in line  # ... and says so
    assert "3/3" in [ln for ln in s.text().splitlines() if "passive" in ln][0]
    flat = [r for r in s.table_rows() if r["controller"] == "skyhook"][0]
    assert (flat["n_ok"], flat["n_failed"], flat["n_missing"], flat["weighted_rms_total_g_n"]) == (1, 1, 1, 1)
    # only seed 0 pairs with passive
    assert sky.vs_baseline["weighted_rms_total_g"].n_pairs == 1
