"""``ride-opt bench``: benchmarks of the seat controllers (thesis Table 5.4 run times)."""

import argparse

from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_command_group, print_json


def register(subparsers):
    p = subparsers.add_parser(
        "bench", help="controller benchmarks (bench controllers: per-step time and 120 s full-truck wall time)",
        description="Benchmarks of the semi-active seat controllers.",
        epilog="example:\n  ride-opt bench controllers --quick --json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = add_command_group(p, "bench_command", "BENCH")
    c = sub.add_parser(
        "controllers",
        help="per-step controller time (1-d.o.f. loop) and 120 s full-truck closed-loop wall time",
        description="Time every controller of the registry (passive, skyhook, quadrant, fuzzy, LQG and every "
        "MPC variant at its default horizon and at N = 50): median / p99 / max of the per-step controller "
        "time in the nonlinear 1-d.o.f. seat loop, and the wall time of a 120 s closed loop of the "
        "15-d.o.f. truck on gravel at 40 mph, beside the thesis' Table 5.4 run times.  The machine and its "
        "load are printed with the table.",
        epilog="example:\n  ride-opt bench controllers --quick --json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    c.add_argument("--quick", action="store_true",
                   help="short runs: 5 s of per-step timing, a 12 s truck loop scaled to 120 s (labelled)")
    c.add_argument("--json", action="store_true", help="print the result as JSON")
    c.add_argument("--controller", action="append", metavar="NAME",
                   help="time only these registry names (repeatable; default all installed)")
    c.add_argument("--passes", type=int, default=None, help="1-d.o.f. timing passes (default 3, quick 1)")
    c.add_argument("--loop-duration", type=float, default=None, metavar="S",
                   help="full-truck loop length, s (default 120, quick 12; scaled to 120 s if shorter)")
    c.set_defaults(func=run_controllers)


def run_controllers(args):
    from ride_opt.control.registry import controller_names

    for name in args.controller or ():
        if name not in controller_names():
            raise checks.ParameterError("--controller", name, "a registry name: " + ", ".join(controller_names()))
    if args.passes is not None:
        checks.number("--passes", args.passes, 1, 100)
    if args.loop_duration is not None:
        checks.number("--loop-duration", args.loop_duration, 3, 3600, "s")
    from ride_opt.bench.controller_timing import controller_rows, format_timing, time_controllers
    from ride_opt.cli.commands._common import counted_messages, progress_for
    from ride_opt.study.costs import bench_controller_units

    progress, finish = progress_for(args, "bench controllers", min_s=3.0)
    progress.min_s = float("inf")   # the per-controller messages carry the count and the ETA
    progress.start("bench controllers")
    units = bench_controller_units(controller_rows(args.controller), quick=args.quick, passes=args.passes,
                                   loop_duration_s=args.loop_duration)
    res = time_controllers(names=args.controller, quick=args.quick, passes=args.passes,
                           loop_duration_s=args.loop_duration, progress=counted_messages(progress, units))
    finish(f"{len(res.rows)} controller rows")
    if args.json:
        print_json(res.to_dict())
    else:
        print(format_timing(res))
    return 0
