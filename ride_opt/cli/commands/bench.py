"""``ride-opt bench``: benchmarks of the seat controllers (thesis Table 5.4 run times)."""

import argparse

from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_command_group, print_result


def register(subparsers: argparse._SubParsersAction) -> None:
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


#: argument of ride_opt.api.bench_controllers -> the flag that sets it
FLAGS = {"controllers": "--controller", "passes": "--passes", "loop_duration_s": "--loop-duration"}


def run_controllers(args: argparse.Namespace) -> int:
    """``ride-opt bench controllers``: :func:`ride_opt.api.bench_controllers`, printed."""
    from ride_opt import api
    from ride_opt.cli.commands._common import progress_for

    progress, finish = progress_for(args, "bench controllers", min_s=3.0)
    with checks.fields_as_flags(FLAGS):
        result = api.bench_controllers(args.controller, quick=args.quick, passes=args.passes,
                                       loop_duration_s=args.loop_duration, progress=progress)
    finish(f"{len(result.rows)} controller rows")
    return print_result(result, args.json)
