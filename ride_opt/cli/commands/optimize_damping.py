"""``ride-opt optimize-damping``: front/rear cab damping of the fully suspended cab (thesis §4.3)."""

import argparse

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import (
    add_json_argument,
    add_road_argument,
    add_seeds_argument,
    add_truck_argument,
    add_workers_argument,
    command_parser,
    print_result,
    problem_file,
    progress_for,
)
from ride_opt.cli.commands._duty import add_duty_cycle_arguments, check_duty_conflicts, run_duty

GRID_FLAGS = ("road", "speed_mph", "truck", "method", "grid", "seeds", "duration")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(
        subparsers, "optimize-damping",
        "map and optimise the cab dampers of the fully suspended cab (thesis §4.3, Fig. 4.15/4.16)",
        ["ride-opt optimize-damping --road smooth_highway --grid 9 --plots out/",
         "ride-opt optimize-damping --road gravel --grid 3 --seeds 0 1 --duration 20 --workers 2 --json",
         "ride-opt optimize-damping --problem cab_damping_smooth",
         "ride-opt optimize-damping --duty-cycle fleet --json"],
        description="Map the total weighted RMS seat acceleration over the front and rear cab dampers. "
                    "Frequency method (default on every road but gravel): linear model, exact, with the IPOPT "
                    "optimum. Time method (default on gravel): simulation with the nonlinear seat (bump stops) "
                    "on fixed seeds, optimum from the grid refined by a local quadratic fit.")
    add_road_argument(p, help_extra="; ignored with --problem")
    p.add_argument("--speed-mph", type=float, default=None,
                   help="speed, mph (default: the road's thesis speed, 40 on gravel, otherwise 60)")
    add_truck_argument(p, default="full_cab")
    p.add_argument("--problem", default=None, metavar="NAME|FILE",
                   help="design problem, a name in problems/design ('ride-opt list problems') or a .toml file; "
                        "it sets the road, truck and map, so it cannot be combined with those flags")
    p.add_argument("--method", choices=["frequency", "time"], default=None,
                   help="default: time on gravel, frequency on the other roads")
    p.add_argument("--grid", type=int, default=None, metavar="N",
                   help=f"N x N map, 2 to {limits.GRID} (default 21 frequency, 9 time)")
    add_seeds_argument(p, what="road seeds of the time method")
    p.add_argument("--duration", type=float, default=60.0,
                   help=f"run length of the time method, s, above 5 up to {limits.TIME_DURATION_S[1]:g} "
                        "(default %(default)s)")
    add_workers_argument(p, what="time-method grid")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the damping map PNG to DIR")
    add_duty_cycle_arguments(p)
    add_json_argument(p)
    p.set_defaults(func=run)


DEFAULTS = {"road": "smooth_highway", "speed_mph": None, "truck": "full_cab", "method": None, "grid": None,
            "seeds": [0, 1, 2], "duration": 60.0}
#: argument of ride_opt.api.optimize_damping -> the flag that sets it
FLAGS = {"road": "--road", "speed_mph": "--speed-mph", "truck": "--truck", "method": "--method", "grid": "--grid",
         "seeds": "--seeds", "duration_s": "--duration", "workers": "--workers", "problem": "--problem",
         "plots_dir": "--plots"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt optimize-damping``: :func:`ride_opt.api.optimize_damping`, printed."""
    from ride_opt import api

    if args.duty_cycle:
        check_duty_conflicts(args, {"problem": None, **{k: v for k, v in DEFAULTS.items() if k != "truck"}})
        checks.input_path("--truck", args.truck)
        return run_duty(args, "damping", "full", "full_cab", 2)
    progress, finish = progress_for(args, "optimize-damping")
    with checks.fields_as_flags(FLAGS):
        problem = args.problem
        if problem and all(getattr(args, k) == v for k, v in DEFAULTS.items()):
            checks.workers("--workers", args.workers)
            checks.output_dir("--plots", args.plots)
            checks.input_path("--problem", args.problem)
            problem = str(problem_file("design", args.problem))
        result = api.optimize_damping(args.truck, road=args.road, speed_mph=args.speed_mph, method=args.method,
                                      grid=args.grid, seeds=args.seeds, duration_s=args.duration,
                                      workers=args.workers, problem=problem, plots_dir=args.plots, progress=progress)
    study = result.study
    finish(f"{study.grid.x.size}x{study.grid.y.size} map, {study.method} domain, {study.wall_s:.1f} s")
    return print_result(result, args.json)
