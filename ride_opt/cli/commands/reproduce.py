"""``ride-opt reproduce``: the whole thesis study into a folder (results.json, report.md, figures)."""

import argparse
import sys

from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_truck_argument, add_workers_argument, command_parser, print_result

#: the stages of ride_opt.api.reproduce (ride_opt.api.REPRODUCE_STAGES)
STAGES = ("modes", "static_loads", "beaming", "ride", "design", "rls", "controllers", "mpc")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "reproduce",
                       "run the thesis study on the default problems: results.json, report.md, figures/*.png",
                       ["ride-opt reproduce --out results --quick --stages modes,static_loads,beaming",
                        "ride-opt reproduce --out results --quick"])
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    add_truck_argument(p, default="baseline_rear_cab",
                       help_extra="; the rear-suspended baseline for the modes, static loads, ride, RLS, controller "
                                  "and rear-cab mount stages; Table 4.3, the fully suspended cab studies, the gravel "
                                  "ensemble and the MPC problems use the default problem files")
    p.add_argument("--quick", action="store_true",
                   help="short version: fewer seeds, shorter runs (92 CPU s, 96 s wall on a 2-core VM at load "
                        "average 2-3)")
    add_workers_argument(p, what="simulation batches")
    p.add_argument("--stages", default=None, metavar="LIST",
                   help="comma-separated subset of the stages: " + ",".join(STAGES) + " (default: all)")
    p.add_argument("--resume", action="store_true",
                   help="finish the interrupted run in DIR (its results.json is marked partial): its finished stages "
                        "are not run again; the other flags must be those of that run")
    p.add_argument("--json", action="store_true", help="print results.json to stdout at the end")
    p.set_defaults(func=run)


#: argument of ride_opt.api.reproduce -> the flag that sets it
FLAGS = {"stages": "--stages", "workers": "--workers", "truck": "--truck", "out_dir": "--out"}


def _notify(message: str) -> None:
    print(message, file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """``ride-opt reproduce``: :func:`ride_opt.api.reproduce`, printed; exit 1 when a stage failed."""
    from ride_opt import api
    from ride_opt.runtime.progress import Progress

    # a live line on a terminal, a line per quarter of a stage (or 30 s) on a log file, with --json only
    # the final summary line (printed by reproduce itself, in every mode)
    progress = Progress(stream=sys.stderr, enabled=not args.json)
    try:
        with checks.fields_as_flags(FLAGS):
            result = api.reproduce(args.out, quick=args.quick, truck=args.truck, workers=args.workers,
                                   stages=args.stages, resume=args.resume, progress=progress, notify=_notify)
    except KeyboardInterrupt as exc:
        from ride_opt.study.pipeline import ReproduceInterrupted, ReproduceTerminated

        if isinstance(exc, ReproduceInterrupted):   # Ctrl-C (130) or SIGTERM (143): the finished stages are saved
            print(f"ride-opt reproduce: {exc}; the {len(exc.stages_done)} finished stage(s) are in "
                  f"{exc.results_path} (partial): rerun with --resume to finish (exit {exc.exit_status})",
                  file=sys.stderr)
            return exc.exit_status
        if isinstance(exc, ReproduceTerminated):    # before the run began: nothing written
            print(f"ride-opt reproduce: {exc} before the run began (exit {exc.exit_status})", file=sys.stderr)
            return exc.exit_status
        raise
    if result.note:
        print(result.note)
        return 0
    print_result(result, args.json)
    if result.failures:
        print(f"ride-opt reproduce: {len(result.failures)} failure(s): "
              + "; ".join(f"{f['where']}: {f['what'].splitlines()[0][:200]}" for f in result.failures),
              file=sys.stderr)
        return 1
    return 0
