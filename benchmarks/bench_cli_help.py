"""Benchmark: the cost of ``ride-opt --help``, ``ride-opt COMMAND --help`` and of refusing a bad argument.

Every command must answer ``--help`` and reject a bad argument in at most 0.3 CPU-s (user + sys of
the process): the command line imports the numerical stack (numpy, scipy, CasADi, the calibration)
only when a command runs.  Each invocation is a fresh process, run ``--repeat`` times; the table
shows the median CPU-s (user + sys, from ``getrusage(RUSAGE_CHILDREN)``) and the median wall time,
with the machine and its load average before and after (other work on the machine inflates the
wall time much more than the CPU time).

    python benchmarks/bench_cli_help.py [--repeat 5] [--target 0.3]
"""

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_line  # noqa: E402

#: one rejected value per command, refused by the command's checks before any work (exit 2)
BAD_VALUES = {
    "bench": ["bench", "controllers", "--passes", "0"],
    "calibrate": ["calibrate", "--truck", "/nonexistent/x.toml"],
    "export-controller": ["export-controller", "--variant", "nmpc_sqp", "--horizon", "0", "--out", "/tmp/x"],
    "frame-study": ["frame-study", "--n", "1"],
    "list": ["list", "nothing"],
    "modes": ["modes", "--truck", "/nonexistent/x.toml"],
    "mpc-bench": ["mpc-bench", "--optimality", "--problems", "0"],
    "optimize-damping": ["optimize-damping", "--grid", "1"],
    "optimize-mounts": ["optimize-mounts", "--starts", "0"],
    "reproduce": ["reproduce", "--out", "/tmp/x", "--stages", "nope"],
    "ride": ["ride", "--duration", "1e9"],
    "static-loads": ["static-loads", "--truck", "/nonexistent/x.toml"],
    "sweep": ["sweep", "quick_demo", "--out", "/sys/ride_opt_bench"],
    "validate-bump": ["validate-bump", "--speed-mph", "1e9"],
}


def command_prefix():
    """The ``ride-opt`` console script if installed, else ``python -m ride_opt.cli``."""
    exe = shutil.which("ride-opt")
    return [exe] if exe else [sys.executable, "-m", "ride_opt.cli"]


def commands():
    """Sub-command names of ``ride-opt`` (from its parser, which is itself light to build)."""
    from ride_opt.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sorted(sub.choices)


def measure(argv, repeat):
    """``(median CPU-s, median wall s, exit codes)`` of ``repeat`` fresh processes running ``argv``."""
    cpu, wall, codes = [], [], set()
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
        codes.add(proc.returncode)
    return statistics.median(cpu), statistics.median(wall), sorted(codes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    ap.add_argument("--repeat", type=int, default=5, help="fresh processes per invocation (default 5)")
    ap.add_argument("--target", type=float, default=0.3, help="CPU-s target per invocation (default 0.3)")
    args = ap.parse_args()

    prefix = command_prefix()
    print(machine_line())
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"command: {' '.join(prefix)}; median of {args.repeat} fresh processes; CPU-s = user + sys")
    cases = [["--help"], ["--bogus"]]
    for name in commands():
        cases.append([name, "--help"])
        if name == "bench":
            cases.append(["bench", "controllers", "--help"])
        cases.append([name, "--bogus"])
        if name in BAD_VALUES:
            cases.append(BAD_VALUES[name])
    width = max(len(" ".join(c)) for c in cases)
    print(f"\n{'invocation':{width}s}  {'CPU-s':>6s}  {'wall s':>6s}  exit  target")
    worst = 0.0
    for case in cases:
        cpu, wall, codes = measure(prefix + case, args.repeat)
        worst = max(worst, cpu)
        ok = "ok" if cpu <= args.target else "MISS"
        print(f"{' '.join(case):{width}s}  {cpu:6.3f}  {wall:6.3f}  {','.join(map(str, codes)):>4s}  {ok}")
    print(f"\nworst median: {worst:.3f} CPU-s (target <= {args.target:g})")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0 if worst <= args.target else 1


if __name__ == "__main__":
    sys.exit(main())
