"""``ride-opt static-loads``: static axle loads beside Table 3.5."""

import argparse

from ride_opt.cli.checks import fields_as_flags
from ride_opt.cli.commands._common import (
    TRUCK_FLAG,
    add_json_argument,
    add_truck_argument,
    command_parser,
    print_result,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "static-loads", "static axle and fifth-wheel loads (app. G) against Table 3.5",
                       "ride-opt static-loads --json")
    add_truck_argument(p)
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``ride-opt static-loads``: :func:`ride_opt.api.static_loads`, printed."""
    from ride_opt import api

    with fields_as_flags(TRUCK_FLAG):
        result = api.static_loads(args.truck)
    return print_result(result, args.json)
