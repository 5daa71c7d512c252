"""Duty-cycle design timing (issue 26): the 12 cases of problems/design/fleet.toml optimised by one IPOPT NLP.

Target (not asserted in tests): 12 cases optimised in <= 60 CPU-s.  "Optimised" is
:func:`ride_opt.design.robust.optimize_duty_cycle`: the case models, the single-point optimum
(one case), the robust optimum (all 12 cases, exact adjoint gradients) and the evaluation of
baseline, single-point and robust designs on every case (in this process, ``workers=1``).
CPU seconds are of this process (``time.process_time``; BLAS is single-threaded inside the
objective) and of child processes (none with ``workers=1``).  Printed: the median over the
repeats of wall and CPU seconds, with the machine and its load average.

Run: ``python benchmarks/bench_duty_cycle.py [--repeat N] [--design mounts|damping|codesign] [--cab rear|full]``.
"""

import argparse
import os
import resource
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

from _machine import machine_line

from ride_opt.design.duty_cycle import load_duty_cycle
from ride_opt.design.robust import design_kind, optimize_duty_cycle
from ride_opt.params import load_truck


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(argv: "list[str] | None" = None) -> int:
    """Time the fleet duty cycle; print medians of wall and CPU seconds; return 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--design", choices=["mounts", "damping", "codesign"], default="mounts")
    ap.add_argument("--cab", choices=["rear", "full"], default="rear")
    ap.add_argument("--starts", type=int, default=2)
    args = ap.parse_args(argv)
    print(machine_line())
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    truck = load_truck("full_cab" if args.design == "damping" or args.cab == "full" else "baseline_rear_cab")
    cycle = load_duty_cycle("fleet", truck)
    kind = design_kind(args.design, args.cab)
    walls, cpus = [], []
    for k in range(args.repeat):
        w0, c0, ch0 = time.perf_counter(), time.process_time(), _children_cpu()
        study = optimize_duty_cycle(cycle, truck, kind, n_starts=args.starts, workers=1)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0 + _children_cpu() - ch0)
        print(f"  run {k + 1}: {walls[-1]:6.1f} s wall, {cpus[-1]:6.1f} CPU-s; robust expected "
              f"{study.robust_optimum.expected_change_pct:+.3f} %, worst {study.robust_optimum.worst_case_change_pct:+.3f} %; "
              f"single-point expected {study.single_point_optimum.expected_change_pct:+.3f} %, worst "
              f"{study.single_point_optimum.worst_case_change_pct:+.3f} %; IPOPT {study.robust_optimum.status}")
    what = f"{args.design}" + (f" ({args.cab} cab)" if args.design == "mounts" else "")
    print(f"fleet, {len(cycle.cases)} cases, {what}, {args.starts} starts per branch: median {statistics.median(walls):.1f} s "
          f"wall, {statistics.median(cpus):.1f} CPU-s over {args.repeat} runs (target <= 60 CPU-s)")
    print(f"load average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
