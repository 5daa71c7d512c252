"""``ride-opt list``: the names the other commands accept (trucks, roads, controllers, problems, sweeps)."""

import argparse
from typing import Any

from ride_opt.cli.commands._common import add_json_argument, command_parser, print_result

KINDS = ("trucks", "roads", "controllers", "problems", "sweeps")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "list", "list the trucks, roads, controllers, problem files and sweeps by name",
                       ["ride-opt list controllers", "ride-opt list problems --json"],
                       description="List the names that --truck, --road, --controller, --problem and the "
                                   "sweep FILE accept (a path to a .toml file is accepted as well).")
    p.add_argument("kind", choices=KINDS, metavar="KIND", help="one of: " + ", ".join(KINDS))
    add_json_argument(p)
    p.set_defaults(func=run)


def entries(kind: str) -> list[dict[str, Any]]:
    """``[{"name", "description", ...}]`` for one kind of name (:func:`ride_opt.api.names`)."""
    from ride_opt import api

    return api.names(kind).entries


def run(args: argparse.Namespace) -> int:
    """``ride-opt list KIND``: :func:`ride_opt.api.names`, printed."""
    from ride_opt import api

    return print_result(api.names(args.kind), args.json)
