"""``ride-opt validate-bump``: the half-sine bump traverse of §3.4.2 with the stiffened model of Table G.1."""

import argparse

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_result


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "validate-bump", "1 cm x 50 cm bump at 60 mph, stiffened model (Table G.1)",
                       "ride-opt validate-bump --plots figs")
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--speed-mph", type=float, default=60.0,
                   help=f"speed, mph, {limits.SPEED_MPH[0]:g} to {limits.SPEED_MPH[1]:g} (default %(default)s)")
    p.add_argument("--no-stiffen", action="store_true", help="use the nominal model instead of Table G.1")
    p.add_argument("--plots", metavar="DIR", help="write the response figure (Fig. 3.4/3.5 style) into DIR")
    p.set_defaults(func=run)


#: argument of ride_opt.api.validate_bump -> the flag that sets it
FLAGS = {"truck": "--truck", "speed_mph": "--speed-mph", "plots_dir": "--plots"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt validate-bump``: :func:`ride_opt.api.validate_bump`, printed."""
    from ride_opt import api
    from ride_opt.cli.commands._common import progress_for

    progress, finish = progress_for(args, "validate-bump", min_s=3.0)
    with checks.fields_as_flags(FLAGS):
        result = api.validate_bump(args.truck, speed_mph=args.speed_mph, stiffen=not args.no_stiffen,
                                   plots_dir=args.plots, progress=progress)
    finish(f"{args.speed_mph:g} mph")
    return print_result(result, args.json)
