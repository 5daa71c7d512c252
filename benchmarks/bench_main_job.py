"""CPU seconds and wall time of the main job, ``ride-opt reproduce``, per stage, with the machine's load.

Run: ``python benchmarks/bench_main_job.py [--quick | --full | --both] [--repeats 1] [--out DIR]``

Each repeat runs ``ride-opt reproduce --out DIR [--quick]`` as a child process and reports

* for the whole job: wall time, and user + system CPU s of the child and everything it started
  (its worker pools, compilers), from ``resource.getrusage(RUSAGE_CHILDREN)`` around the call;
* per stage: the wall and CPU s the job records itself (``results.json`` ``timing.stage_wall_s`` /
  ``timing.stage_cpu_s``: ``RUSAGE_SELF`` + ``RUSAGE_CHILDREN`` around each stage), the number of
  simulations and the rows the stages shared (``timing.simulations``);
* the 1-min load average before and after (the machine is shared: CPU s move less with the load
  than wall time, but both do), and the exit status (non-zero: a stage or a cross-check failed).

With ``--repeats`` > 1 the medians are printed.  The issue targets are 600 CPU s (full) and
60 CPU s (``--quick``).
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _machine import machine_line  # noqa: E402

TARGET_CPU_S = {"quick": 60.0, "full": 600.0}


def _children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(kind, out_dir):
    """One ``ride-opt reproduce`` run: ``{"wall_s", "cpu_s", "exit", "load", "stages": {...}, ...}``."""
    cmd = [sys.executable, "-m", "ride_opt.cli", "reproduce", "--out", out_dir] + (["--quick"] if kind == "quick" else [])
    load0 = os.getloadavg()[0]
    c0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=False)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    load1 = os.getloadavg()[0]
    with open(os.path.join(out_dir, "results.json")) as fh:
        timing = json.load(fh)["timing"]
    stages = {k: {"wall_s": w, "cpu_s": (timing.get("stage_cpu_s") or {}).get(k)}
              for k, w in timing["stage_wall_s"].items()}
    return {"wall_s": wall, "cpu_s": cpu, "exit": proc.returncode, "load": (round(load0, 2), round(load1, 2)),
            "stages": stages, "simulations": timing.get("simulations"),
            "stderr_tail": proc.stderr.strip().splitlines()[-1:] if proc.returncode else []}


def report(kind, runs):
    med = lambda xs: statistics.median(xs)  # noqa: E731
    print(f"\nride-opt reproduce{' --quick' if kind == 'quick' else ''}: {len(runs)} run(s), "
          f"load average (1 min) before/after {[r['load'] for r in runs]}, exit {[r['exit'] for r in runs]}")
    print(f"{'stage':40s} {'CPU s':>8s} {'wall s':>8s}")
    for stage in runs[0]["stages"]:
        cpus = [r["stages"][stage]["cpu_s"] for r in runs if r["stages"].get(stage, {}).get("cpu_s") is not None]
        walls = [r["stages"][stage]["wall_s"] for r in runs if stage in r["stages"]]
        print(f"{stage:40s} {med(cpus) if cpus else float('nan'):8.1f} {med(walls):8.1f}")
    cpu, wall = med([r["cpu_s"] for r in runs]), med([r["wall_s"] for r in runs])
    print(f"{'whole job (workers included)':40s} {cpu:8.1f} {wall:8.1f}   target <= {TARGET_CPU_S[kind]:g} CPU s: "
          f"{'met' if cpu <= TARGET_CPU_S[kind] else 'NOT met'}")
    print(f"simulations: {runs[0]['simulations']}")
    for r in runs:
        if r["exit"]:
            print(f"exit {r['exit']}: {r['stderr_tail']}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_const", dest="kinds", const=("quick",))
    g.add_argument("--full", action="store_const", dest="kinds", const=("full",))
    g.add_argument("--both", action="store_const", dest="kinds", const=("quick", "full"))
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--out", default=None, help="keep the outputs here (default: a temporary folder)")
    args = ap.parse_args(argv)
    kinds = args.kinds or ("quick",)
    print("machine:", machine_line())
    for kind in kinds:
        runs = []
        for k in range(args.repeats):
            if args.out:
                d = os.path.join(args.out, f"{kind}_{k}")
                os.makedirs(d, exist_ok=True)
                runs.append(run_once(kind, d))
            else:
                with tempfile.TemporaryDirectory(prefix=f"bench_main_job_{kind}_") as d:
                    runs.append(run_once(kind, d))
        report(kind, runs)


if __name__ == "__main__":
    main()
