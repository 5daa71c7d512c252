"""Thin ``ride-opt`` command line over the library.

Each sub-command lives in its own module in :mod:`ride_opt.cli.commands` and exposes
``register(subparsers)``; the module is discovered automatically, so adding a command
means adding one file.  Every command ends bad input with a one-line error and exit
code 2, never a traceback.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import argparse

# Only ``os`` and ``sys`` at module level: the console script imports this module before ``main`` runs, so
# everything else is imported inside ``main``'s guard and a Ctrl-C while it loads ends without a traceback.


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level :class:`argparse.ArgumentParser` with every sub-command."""
    import importlib
    import pkgutil

    import ride_opt
    from ride_opt.cli import commands as _commands_pkg
    from ride_opt.cli.commands._common import HelpFormatter, OneLineErrorParser, add_command_group

    parser = OneLineErrorParser(
        prog="ride-opt", formatter_class=HelpFormatter,
        description="Vertical ride of tractor semi-trailers: models, ride metrics, "
        "cab-mount design optimisation and semi-active seat control.",
        epilog="Run 'ride-opt COMMAND --help' for the options and an example of each command, "
        "'ride-opt list trucks|roads|controllers|problems|sweeps' for the names they accept.",
    )
    parser.add_argument("--version", action="version", version=f"ride-opt {ride_opt.__version__}")
    sub = add_command_group(parser, "command", "COMMAND")
    for info in sorted(pkgutil.iter_modules(_commands_pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{_commands_pkg.__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ride-opt`` console script."""
    try:
        from ride_opt.errors import RideOptError

        parser = build_parser()
        args = parser.parse_args(argv)
    except KeyboardInterrupt:  # Ctrl-C while the commands are imported: no traceback either
        print("ride-opt: interrupted", file=sys.stderr)
        return 130
    if not getattr(args, "func", None):  # pragma: no cover - every parser sets one (add_command_group)
        parser.error("a COMMAND is required")
    try:
        return int(args.func(args) or 0)
    except (RideOptError, FileNotFoundError) as exc:
        # bad input only (ride_opt.errors; input files): any other exception is a bug and shows as one
        print(f"ride-opt {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover
        print("ride-opt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of stdout went away ('ride-opt ... | head'): no traceback
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the interpreter's final flush must not fail again
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
