"""Full-truck closed-loop wall time of each seat controller (issue 4 item 6, issue 5 timing comparison).

A 120 s run of the 15-d.o.f. truck with the nonlinear seat and the controller in the loop
at dt = 0.01 s, gravel at 40 mph; median of repeated runs.  MPC variants also print their
median / 99th-percentile solve time per step.  The thesis' Simulink runs took 13 s
(passive), 15 s (skyhook) and 400-552 s (MPC, fmincon) per 120 s.

Run: ``python benchmarks/bench_truck_controllers.py [--repeats 3] [--mpc-repeats 1]``
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_line  # noqa: E402

from ride_opt.analysis.simulate import simulate  # noqa: E402
from ride_opt.control.registry import controller_for_truck  # noqa: E402
from ride_opt.params import load_truck  # noqa: E402
from ride_opt.units import mph  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--mpc-repeats", type=int, default=1)
    ap.add_argument("--duration", type=float, default=120.0)
    args = ap.parse_args(argv)
    print(machine_line())
    truck = load_truck()
    print(f"{'controller':14s} {'wall s / 120 s':>15s} {'x real time':>12s} {'median ms':>10s} {'p99 ms':>8s}")
    for name in ("passive", "skyhook", "quadrant", "fuzzy", "lqg", "qp_mpc", "nmpc", "weighted_nmpc"):
        reps = args.mpc_repeats if "mpc" in name else args.repeats
        walls, diag = [], {}
        for _ in range(reps):
            t0 = time.perf_counter()
            sim = simulate(truck, "gravel", mph(40), args.duration, seed=0, controller=controller_for_truck(name, truck))
            walls.append((time.perf_counter() - t0) * 120.0 / args.duration)
            diag = sim.controller.get("diagnostics") or {}
        w = statistics.median(walls)
        med, p99 = diag.get("solve_median_ms"), diag.get("solve_p99_ms")
        fmt = lambda x: "–" if x is None else f"{x:.2f}"  # noqa: E731
        print(f"{name:14s} {w:15.2f} {120.0 / w:12.1f} {fmt(med):>10s} {fmt(p99):>8s}")


if __name__ == "__main__":
    main()
