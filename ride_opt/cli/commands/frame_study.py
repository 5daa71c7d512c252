"""``ride-opt frame-study``: ride against tractor frame beaming frequency (thesis §4.2, Fig. 4.13/4.14)."""

import argparse

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_result

F_MAX_HZ = 100.0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(
        subparsers, "frame-study",
        "ride against tractor frame beaming frequency: stiffness, flange plates, Table C.1 channels (§4.2)",
        "ride-opt frame-study --fmin 6 --fmax 14 --n 17 --plots out/ --json",
        description="Vary the tractor frame bending stiffness so its beaming frequency spans fmin..fmax "
                    "(EI only; flange plates with their mass; standard C-channels of Table C.1) and report "
                    "the frequency-domain weighted RMS on the smooth highway (60 mph) and gravel (40 mph).")
    add_truck_argument(p)
    p.add_argument("--fmin", type=float, default=6.0, help="lowest frame frequency, Hz (default %(default)s)")
    p.add_argument("--fmax", type=float, default=14.0,
                   help=f"highest frame frequency, Hz, at most {F_MAX_HZ:g} (default %(default)s)")
    p.add_argument("--n", type=int, default=17,
                   help=f"frequencies between fmin and fmax, 2 to {limits.FRAME_FREQUENCIES} (default %(default)s)")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the Fig. 4.14-style PNG to DIR")
    add_json_argument(p)
    p.set_defaults(func=run)


#: argument of ride_opt.api.frame_study -> the flag that sets it
FLAGS = {"truck": "--truck", "fmin_hz": "--fmin", "fmax_hz": "--fmax", "n": "--n", "plots_dir": "--plots"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt frame-study``: :func:`ride_opt.api.frame_study`, printed."""
    from ride_opt import api
    from ride_opt.cli.commands._common import progress_for

    progress, finish = progress_for(args, "frame-study", min_s=3.0)
    with checks.fields_as_flags(FLAGS):
        result = api.frame_study(args.truck, fmin_hz=args.fmin, fmax_hz=args.fmax, n=args.n, plots_dir=args.plots,
                                 progress=progress)
    finish(f"{len(result.rows)} frame variants")
    return print_result(result, args.json)
