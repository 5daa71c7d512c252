"""``ride-opt sweep``: run a sweep file (ensembles over seeds, grids over designs/controllers/roads) in parallel."""

import argparse
import sys

from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, command_parser, print_result


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(
        subparsers, "sweep", "run a sweep file over seeds, speeds, roads, controllers and designs, in parallel",
        ["ride-opt sweep quick_demo --out sweep_demo --workers 2",
         "ride-opt sweep gravel_controllers --out results/gravel --workers 2 --truck full_cab"],
        description="Evaluate every point of a sweep file (problems/sweeps/*.toml) on a local process pool "
                    "(default: all cores) or a Dask cluster (--scheduler), appending each row to DIR/results.jsonl "
                    "as it completes. A rerun into the same DIR skips the finished points. Writes results.csv/.json, "
                    "summary.csv/.json (mean, std, 95 % t CI, n per group; change vs passive paired by seed), "
                    "sweep_parameters.json and PNG figures.")
    p.add_argument("file", metavar="NAME|FILE",
                   help="sweep: a name in problems/sweeps ('ride-opt list sweeps') or a .toml file")
    p.add_argument("--truck", default=None, metavar="NAME|FILE",
                   help="run the sweep on this truck (a name in problems/trucks or a .toml file) instead of the "
                        "file's axes.truck")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (reused: finished points are skipped)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: all cores); ignored with --scheduler")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address, e.g. tcp://HOST:8786 (needs pip install -e '.[dask]')")
    p.add_argument("--keep-failed", action="store_true",
                   help="do not re-evaluate points whose stored row failed (default: retry them)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--wait", action="store_true",
                   help="if another run is writing DIR, wait for it to finish (default: refuse, exit 2)")
    add_json_argument(p)
    p.set_defaults(func=run)


#: argument of ride_opt.api.sweep -> the flag that sets it
FLAGS = {"file": "FILE", "out_dir": "--out", "workers": "--workers", "truck": "--truck"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt sweep``: :func:`ride_opt.api.sweep`, printed; exit 1 when a point failed or is missing."""
    from ride_opt import api

    try:
        with checks.fields_as_flags(FLAGS):
            result = api.sweep(args.file, args.out, truck=args.truck, workers=args.workers, scheduler=args.scheduler,
                               retry_failed=not args.keep_failed, plots=not args.no_plots, wait=args.wait,
                               progress=not args.json)
    except KeyboardInterrupt as exc:  # Ctrl-C (130) or SIGTERM (143): the finished rows and the tables are saved
        from ride_opt.sweep.runner import SweepTerminated

        status = exc.exit_status if isinstance(exc, SweepTerminated) else 130
        what = str(exc) if isinstance(exc, SweepTerminated) else "interrupted"
        print(f"ride-opt sweep: {what}; the finished points are in {args.out}/results.jsonl and the tables; "
              f"rerun the same command to resume (exit {status})", file=sys.stderr)
        return status
    print_result(result, args.json)
    status = 0 if result.ok else 1
    if status and not args.json:
        print(f"ride-opt sweep: {result.n_failed} failed and {result.n_missing} missing of {result.n_points} points "
              f"(exit {status}; rerun into {args.out} to retry them)", file=sys.stderr)
    return status
