"""``ride-opt optimize-mounts``: cab mount location by IPOPT with exact gradients (thesis §4.4)."""

import argparse

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import (
    add_json_argument,
    add_road_argument,
    command_parser,
    print_result,
    problem_file,
)
from ride_opt.cli.commands._duty import add_duty_cycle_arguments, check_duty_conflicts, run_duty

#: flags that describe the problem; a --problem file sets them all
PROBLEM_FLAGS = {"cab": "rear", "road": "smooth_highway", "speed_mph": None, "truck": None, "grid": 0, "starts": None}


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(
        subparsers, "optimize-mounts",
        "optimise the cab mount positions (thesis §4.4, Fig. 4.19-4.26)",
        ["ride-opt optimize-mounts --cab rear --grid 21 --plots out/ --json",
         "ride-opt optimize-mounts --problem rear_cab_mounts",
         "ride-opt optimize-mounts --duty-cycle fleet --plots out/"],
        description="Optimise the front and rear cab mount positions along the tractor frame with IPOPT "
                    "(exact adjoint gradients of the frequency-domain total weighted RMS, eq. 3.18), from "
                    "several starts; rear cab: rear rates by eq. 4.4-4.5; fully suspended cab: eq. 4.6-4.7. "
                    "Positions are m from the tractor frame CG, positive ahead of it.")
    p.add_argument("--cab", choices=["rear", "full"], default="rear", help="rear-suspended or fully suspended cab")
    add_road_argument(p, help_extra="; objective road")
    p.add_argument("--speed-mph", type=float, default=None,
                   help="speed, mph (default: the road's thesis speed, 40 on gravel, otherwise 60)")
    p.add_argument("--truck", default=None, metavar="NAME|FILE",
                   help="truck: a name in problems/trucks or a .toml file (default: baseline_rear_cab for --cab "
                        "rear, full_cab for --cab full)")
    p.add_argument("--problem", default=None, metavar="NAME|FILE",
                   help="design problem, a name in problems/design ('ride-opt list problems') or a .toml file; it "
                        "sets the cab, road, truck, grid and starts, so it cannot be combined with those flags")
    p.add_argument("--grid", type=int, default=0, metavar="N",
                   help=f"also map the objective on an N x N grid, 2 to {limits.GRID} (default 0: no map)")
    p.add_argument("--starts", type=int, default=None, metavar="K",
                   help=f"IPOPT starts per feasible branch, 1 to {limits.STARTS} (default 5; 2 with --duty-cycle, "
                        "which solves over every case)")
    add_duty_cycle_arguments(p)
    p.add_argument("--codesign", action="store_true",
                   help="with --duty-cycle: also the rear cab damper and the seat damper (rear cab; every case's RMS "
                        "seat stroke kept at or below its baseline's, as the co-design of ride_opt.design.codesign)")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="with --duty-cycle: processes evaluating the cases (default 1: this process)")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the map and 1/3-octave PNGs to DIR")
    add_json_argument(p)
    p.set_defaults(func=run)


#: argument of ride_opt.api.optimize_mounts -> the flag that sets it
FLAGS = {"cab": "--cab", "road": "--road", "speed_mph": "--speed-mph", "truck": "--truck", "grid": "--grid",
         "starts": "--starts", "problem": "--problem", "plots_dir": "--plots"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt optimize-mounts``: :func:`ride_opt.api.optimize_mounts`, printed."""
    from ride_opt import api
    from ride_opt.cli.commands._common import progress_for

    checks.workers("--workers", args.workers)
    if args.codesign and not args.duty_cycle:
        raise checks.ParameterError("--codesign", True, "--codesign with --duty-cycle")
    if args.codesign and args.cab != "rear":
        raise checks.ParameterError("--cab", args.cab, "'rear' with --codesign (the co-design is of the rear cab)")
    if args.duty_cycle:
        check_duty_conflicts(args, {"problem": None, "road": "smooth_highway", "speed_mph": None, "grid": 0})
        checks.input_path("--truck", args.truck)
        if args.starts is not None:
            checks.integer("--starts", args.starts, 1, limits.STARTS)
        return run_duty(args, "codesign" if args.codesign else "mounts", args.cab,
                        "baseline_rear_cab" if args.cab == "rear" else "full_cab", 2 if args.starts is None else args.starts)
    progress, finish = progress_for(args, "optimize-mounts", min_s=3.0)
    with checks.fields_as_flags(FLAGS):
        problem = None
        if args.problem and all(getattr(args, k) == v for k, v in PROBLEM_FLAGS.items()):
            checks.output_dir("--plots", args.plots)
            checks.input_path("--problem", args.problem)
            problem = str(problem_file("design", args.problem))
        result = api.optimize_mounts(args.cab, truck=args.truck, road=args.road, speed_mph=args.speed_mph,
                                     grid=args.grid, starts=5 if args.starts is None else args.starts, problem=problem or args.problem,
                                     plots_dir=args.plots, progress=progress)
    finish(f"{result.cab} cab, IPOPT {result.study.optimisation.status}")
    return print_result(result, args.json)
