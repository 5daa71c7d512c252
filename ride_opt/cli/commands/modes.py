"""``ride-opt modes``: natural frequencies and damping ratios beside Table 4.1."""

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
    p = command_parser(subparsers, "modes", "modal analysis of the 15-d.o.f. model against Table 4.1",
                       ["ride-opt modes --truck baseline_rear_cab", "ride-opt modes --truck full_cab --json"])
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--targets", default=None, metavar="FILE",
                   help="targets file (.toml or a name in problems/targets) to match and compare the modes with "
                        "(default: thesis_baseline = Table 4.1)")
    p.add_argument("--shapes", action="store_true", help="include mode shapes (Table A.7 style) in --json")
    p.add_argument("--seat-reading", choices=["table_4_1", "table_a_6"], default="table_4_1",
                   help="thesis value of the seat mode to compare with: Table 4.1 (0.77 Hz) or A.6 (0.98 Hz)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``ride-opt modes``: :func:`ride_opt.api.modes`, printed."""
    from ride_opt import api

    with fields_as_flags({**TRUCK_FLAG, "targets": "--targets"}):
        result = api.modes(args.truck, targets=args.targets, seat_reading=args.seat_reading, shapes=args.shapes)
    return print_result(result, args.json)
