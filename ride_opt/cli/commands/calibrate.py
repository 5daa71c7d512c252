"""``ride-opt calibrate``: fit tyre, fifth-wheel and frame parameters to Table 4.1 and Table 3.5."""

import argparse

from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_result


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "calibrate",
                       "fit the parameters the thesis does not give to Table 4.1 and Table 3.5",
                       ["cp problems/trucks/baseline_rear_cab.toml my_truck.toml", "ride-opt calibrate --truck my_truck.toml --write"])
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--write", action="store_true",
                   help="write the fitted values into the truck file (comments kept); only a file of yours given "
                        "by its path (--truck my_truck.toml): a shipped truck (a name, or a file of problems/trucks) "
                        "is refused, copy it first")
    p.add_argument("--targets", default=None, metavar="FILE",
                   help="targets file (.toml or a name in problems/targets) with the modes and static loads to fit "
                        "(default: thesis_baseline = Table 4.1 and Table 3.5)")
    p.set_defaults(func=run)


#: argument of ride_opt.api.calibrate -> the flag that sets it
FLAGS = {"truck": "--truck", "targets": "--targets", "write": "--write"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt calibrate``: :func:`ride_opt.api.calibrate`, printed."""
    from ride_opt import api
    from ride_opt.cli.checks import fields_as_flags
    from ride_opt.cli.commands._common import progress_for

    progress, finish = progress_for(args, "calibrate", min_s=3.0)
    with fields_as_flags(FLAGS):
        result = api.calibrate(args.truck, targets=args.targets, write=args.write, progress=progress)
    finish(f"{result.status}, cost {result.cost:.3g} %²")
    return print_result(result, args.json)
