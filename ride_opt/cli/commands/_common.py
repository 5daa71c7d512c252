"""Helpers shared by the CLI commands: one vocabulary of flags, strict JSON, name-or-path files."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TextIO

from ride_opt.params import DEFAULT_TRUCK
from ride_opt.result_base import strict_json

if TYPE_CHECKING:  # pragma: no cover
    from ride_opt.params import TruckParameters
    from ride_opt.runtime.progress import Progress


class OneLineErrorParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (and exit code 2), naming the flag.

    Abbreviated flags are refused (``allow_abbrev=False``): ``--speed 30`` is not ``--speed-mph 30``.
    Sub-command parsers (``add_parser``) are of this class too.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


class SubcommandParser(OneLineErrorParser):
    """The parser of one sub-command: an unknown flag is reported by the sub-command that got it.

    Plain argparse hands a sub-command's unrecognised arguments back to the top-level parser, whose error
    then points at ``ride-opt --help`` instead of the sub-command's own help, which lists its flags.
    """

    def parse_known_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                         namespace: argparse.Namespace | None = None) -> tuple[argparse.Namespace, list[str]]:
        namespace, extras = super().parse_known_args(args, namespace)
        if extras:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return namespace, extras


def add_command_group(parser: argparse.ArgumentParser, dest: str, metavar: str) -> argparse._SubParsersAction:
    """Sub-commands of ``parser`` (``ride-opt COMMAND``, ``ride-opt bench BENCH``); without one, the usage
    and a one-line error naming the choices are printed on stderr and the exit code is 2."""
    sub = parser.add_subparsers(dest=dest, metavar=metavar, parser_class=SubcommandParser)

    def missing(args: argparse.Namespace) -> None:
        parser.print_usage(sys.stderr)
        parser.error(f"a {metavar} is required: one of {', '.join(sub.choices)}")

    parser.set_defaults(func=missing)
    return sub


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions as written (wrapped at words by :func:`command_parser`); option help wrapped at
    spaces only, never inside a word or at a hyphen ("rear-|suspended")."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        import textwrap

        text = self._whitespace_matcher.sub(" ", text).strip()
        return textwrap.wrap(text, width, break_long_words=False, break_on_hyphens=False)


def add_truck_argument(parser: argparse.ArgumentParser, default: str | None = DEFAULT_TRUCK, help_extra: str = "") -> None:
    parser.add_argument("--truck", default=default, metavar="NAME|FILE",
                        help="truck: a name in problems/trucks ('ride-opt list trucks') or a .toml file"
                        + (f" (default: {default})" if default else "") + help_extra)


def add_json_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def road_argument(value: str) -> str:
    """``type=`` of ``--road``: a registered road name or a road file, read and checked by
    :func:`ride_opt.excitation.road_files.resolve_road` (the string is kept; errors are one line)."""
    from ride_opt.errors import RideOptError
    from ride_opt.excitation.psd import road_names

    if value in road_names():   # no numerical library to parse the command line
        return value
    from ride_opt.excitation.road_files import resolve_road

    try:
        resolve_road(value, field="--road")
    except RideOptError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return value


def add_road_argument(parser: argparse.ArgumentParser, default: str = "smooth_highway", help_extra: str = "") -> None:
    from ride_opt.excitation.psd import road_names

    parser.add_argument("--road", type=road_argument, default=default, metavar="NAME|FILE",
                        help="road: a name of the road registry ('ride-opt list roads'): "
                        + ", ".join(road_names()) + ", a road file in problems/roads (sample_gravel, sample_highway) "
                        "or a measured profile, a .csv (distance_m,elevation_mm) or ASAM OpenCRG .crg file"
                        + f" (default: {default}){help_extra}")


def add_seeds_argument(parser: argparse.ArgumentParser, default: Sequence[int] = (0, 1, 2),
                       what: str = "road seeds of the time-domain runs") -> None:
    parser.add_argument("--seeds", type=int, nargs="+", default=list(default), metavar="SEED",
                        help=f"{what} (integers >= 0; default: {' '.join(map(str, default))})")


def add_workers_argument(parser: argparse.ArgumentParser, what: str = "simulations") -> None:
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help=f"processes for the {what} (default: all cores)")


def add_plots_argument(parser: argparse.ArgumentParser, what: str = "PNG figures") -> None:
    parser.add_argument("--plots", default=None, metavar="DIR", help=f"write the {what} into DIR (created)")


def truck_from_args(args: argparse.Namespace) -> TruckParameters:
    from ride_opt.checks import input_path
    from ride_opt.params import load_truck

    input_path("--truck", args.truck)
    return load_truck(args.truck)


def problem_file(kind: str, name_or_path: str, flag: str = "--problem") -> Path:
    """Resolve a problem name in ``problems/<kind>`` or a path to a ``.toml`` file (:func:`ride_opt.api.problem_path`),
    the error naming ``flag``."""
    from ride_opt.api import problem_path

    return problem_path(kind, name_or_path, flag)


def command_parser(subparsers: argparse._SubParsersAction, name: str, help_text: str, example: str | Sequence[str],
                   description: str | None = None) -> argparse.ArgumentParser:
    """Create a sub-command parser whose help ends with an example (``example`` may be a list)."""
    examples = [example] if isinstance(example, str) else list(example)
    return subparsers.add_parser(
        name, help=help_text, description=_wrap(description or help_text),
        epilog="example:\n" + "\n".join(f"  {e}" for e in examples),
        formatter_class=HelpFormatter)


def _wrap(text: str, width: int = 88) -> str:
    """Wrap a description at word boundaries (RawDescriptionHelpFormatter keeps it as given)."""
    import textwrap

    return "\n".join(textwrap.fill(par, width=width, break_long_words=False, break_on_hyphens=False)
                     for par in text.split("\n"))


def print_json(obj: Any, stream: TextIO | None = None) -> None:
    """Print ``obj`` as indented, strict JSON (``allow_nan=False``).

    Values that are not finite numbers become ``null``; their paths and the reason are
    listed under ``"undefined"`` (for a mapping at the top level).
    """
    data, undefined = strict_json(obj)
    if undefined and isinstance(data, dict):
        data["undefined"] = undefined
    print(json.dumps(data, indent=2, allow_nan=False), file=stream or sys.stdout)


def progress_for(args: argparse.Namespace, command: str, min_s: float = 0.0) -> tuple[Progress, Callable[..., None]]:
    """Progress with ETA for long work: a live line on a terminal, a line per quarter or 30 s off a terminal
    (a log, CI), nothing with --json.

    Returns ``(progress, finish)``: ``progress`` is a :class:`ride_opt.runtime.progress.Progress`
    (quiet with --json) and ``finish(text)`` prints the one final line on stderr in every mode, when
    the command ran at least ``min_s`` seconds.
    """
    import time

    from ride_opt.runtime.progress import Progress

    progress = Progress(stream=sys.stderr, enabled=not bool(getattr(args, "json", False)))
    t0 = time.perf_counter()

    def finish(text: str = "") -> None:
        dt = time.perf_counter() - t0
        if dt >= min_s:
            progress.finish(f"{command}: done in {dt:.1f} s" + (f" ({text})" if text else ""))

    return progress, finish


def counted_messages(progress: Progress, units: Sequence[tuple[str, float]], echo: bool = True) -> Callable[[str], None]:
    """A ``progress(message)`` callback with count and ETA (:func:`ride_opt.api.counted_messages`)."""
    from ride_opt.api import counted_messages as _counted

    return _counted(progress, units, echo)


#: the --truck flag of the API's ``truck`` argument (for :func:`ride_opt.cli.checks.fields_as_flags`)
TRUCK_FLAG = {"truck": "--truck"}


def print_result(result: Any, as_json: bool = False, stream: TextIO | None = None) -> int:
    """Print an API result object (:mod:`ride_opt.results`): its ``to_dict()`` as JSON or its ``text()``.

    Returns 0, the exit status of a command whose work succeeded.
    """
    if as_json:
        print_json(result.to_dict(), stream=stream)
    else:
        text = result.text()
        if text:
            print(text, file=stream or sys.stdout)
    return 0
