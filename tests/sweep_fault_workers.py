"""Worker-side helpers of tests/test_sweep_faults.py: evaluators that misbehave on purpose.

Kept in their own light module (standard library only, ``ride_opt`` imported lazily)
because the pool's worker processes import it to unpickle the function: a worker then
starts in a fraction of a second.  The misbehaviour is driven by marker files in the
directory named by ``RIDE_OPT_TEST_FAULT_DIR`` (inherited by the spawned workers), so
every test is deterministic.
"""

import os
import signal
import time
from pathlib import Path

FAULT_DIR_ENV = "RIDE_OPT_TEST_FAULT_DIR"
AXES = ("index", "key", "method", "road", "speed_mph", "seed", "controller", "horizon", "truck", "design",
        "overrides", "duration_s", "dt")


def _dir():
    return Path(os.environ[FAULT_DIR_ENV])


def synthetic_row(point):
    """A valid ok row for ``point`` without evaluating anything: metric = 0.01 (index + 1)."""
    row = {k: point[k] for k in AXES}
    row.update({m: 0.01 * (point["index"] + 1) for m in point["metrics"]})
    row.update(status="ok", error=None, traceback=None, wall_s=0.0, cpu_s=0.0, worker=f"test:{os.getpid()}",
               version="test")
    return row


def _is_victim(point):
    return point["road"] == "gravel" and point["speed_mph"] == 40.0


def kill_own_worker_once(point):
    """The gravel 40 mph point SIGKILLs its own worker the first time (marker file), then succeeds."""
    marker = _dir() / f"killed_{point['index']}"
    if _is_victim(point) and not marker.exists():
        marker.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return synthetic_row(point)


def kill_own_worker_always(point):
    """The gravel 40 mph point SIGKILLs its worker on every attempt (one line per attempt in a file)."""
    if _is_victim(point):
        with open(_dir() / "attempts", "a") as fh:
            fh.write(f"{os.getpid()}\n")
        os.kill(os.getpid(), signal.SIGKILL)
    return synthetic_row(point)


def slow_point(point):
    """Points below ``$RIDE_OPT_TEST_FAST_BELOW`` return at once; the others write ``started_<index>``
    (holding the worker PID) and take ``$RIDE_OPT_TEST_SLEEP_S`` (default 60) s."""
    if point["index"] < int(os.environ.get("RIDE_OPT_TEST_FAST_BELOW", "0")):
        return synthetic_row(point)
    (_dir() / f"started_{point['index']}").write_text(str(os.getpid()))
    time.sleep(float(os.environ.get("RIDE_OPT_TEST_SLEEP_S", "60")))
    return synthetic_row(point)
