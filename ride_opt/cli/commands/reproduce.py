"""``ride-opt reproduce``: the whole thesis study into a folder (results.json, report.md, figures)."""

import os
import sys

from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_truck_argument, add_workers_argument, command_parser, print_json

STAGES = ("modes", "static_loads", "beaming", "ride", "design", "rls", "controllers", "mpc")


def register(subparsers):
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


def parse_stages(text):
    """The ``--stages`` list (None: all stages); an empty or unknown entry is an error."""
    if text is None:
        return None
    stages = [s.strip() for s in text.split(",")]
    if not any(stages):
        raise checks.ParameterError("--stages", text, "a comma-separated list of stages: " + ", ".join(STAGES))
    for s in stages:
        if s not in STAGES:
            raise checks.ParameterError("--stages", text, f"known stages only ({s!r} is not one): " + ", ".join(STAGES))
    return list(dict.fromkeys(stages))


def run(args):
    from ride_opt.params import load_truck, truck_file

    stages = parse_stages(args.stages)
    checks.workers("--workers", args.workers)
    checks.input_path("--truck", args.truck)
    checks.output_dir("--out", args.out)
    truck = load_truck(args.truck)  # validate before any work starts
    from ride_opt.runtime import interrupts
    from ride_opt.runtime.progress import Progress
    from ride_opt.study.pipeline import INTERRUPTS, ReproduceInterrupted, ReproduceTerminated, reproduce
    from ride_opt.study.resume import check_out_dir

    truck_path = str(truck_file(args.truck))
    try:
        with interrupts.latched(INTERRUPTS):   # SIGTERM as Ctrl-C from here, the run's own latch nested inside
            previous = check_out_dir(args.out, args.resume, args.quick, stages, truck_path, truck)
            if args.resume and not previous.partial:
                print(f"ride-opt reproduce: {previous.path} is a finished run; nothing to resume")
                return 0
            if previous is not None and previous.partial and not args.resume:
                print(f"ride-opt reproduce: {args.out} holds an interrupted run ({len(previous.stages_done)} stage(s) "
                      f"finished); starting a new run over it (--resume finishes it instead)", file=sys.stderr)
            # a live line on a terminal, a line per quarter of a stage (or 30 s) on a log file, with --json only
            # the final summary line (printed by reproduce itself, in every mode)
            progress = Progress(stream=sys.stderr, enabled=not args.json)
            interrupts.check()
            results = reproduce(args.out, quick=args.quick, workers=args.workers, stages=stages,
                                truck_file=truck_path, progress=progress,
                                resume=previous if args.resume else None)
    except ReproduceInterrupted as exc:   # Ctrl-C (130) or SIGTERM (143): the finished stages are in results.json
        print(f"ride-opt reproduce: {exc}; the {len(exc.stages_done)} finished stage(s) are in {exc.results_path} "
              f"(partial): rerun with --resume to finish (exit {exc.exit_status})", file=sys.stderr)
        return exc.exit_status
    except ReproduceTerminated as exc:    # before the run began: nothing written
        print(f"ride-opt reproduce: {exc} before the run began (exit {exc.exit_status})", file=sys.stderr)
        return exc.exit_status
    if args.json:
        print_json(results)
    else:
        print(f"wrote {os.path.join(args.out, 'results.json')}, {os.path.join(args.out, 'report.md')} and "
              f"{len(os.listdir(os.path.join(args.out, 'figures')))} figures")
    failures = results["meta"]["failures"]
    if failures:
        print(f"ride-opt reproduce: {len(failures)} failure(s): "
              + "; ".join(f"{f['where']}: {f['what'].splitlines()[0][:200]}" for f in failures), file=sys.stderr)
        return 1
    return 0
