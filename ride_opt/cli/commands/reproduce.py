"""``ride-opt reproduce``: the whole thesis study into a folder (results.json, report.md, figures)."""

import json
import os
import sys

from ride_opt.cli.commands._common import command_parser
from ride_opt.errors import ParameterError


def register(subparsers):
    p = command_parser(subparsers, "reproduce",
                       "run the thesis study on the default problems: results.json, report.md, figures/*.png",
                       "ride-opt reproduce --out results --quick")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--truck", default="baseline_rear_cab", metavar="FILE",
                   help="rear-suspended baseline truck (.toml or name) for the modes, static loads, ride, RLS, "
                        "controller and rear-cab mount stages (default: %(default)s); Table 4.3, the full-cab "
                        "studies, the gravel ensemble and the MPC problems use the default problem files")
    p.add_argument("--quick", action="store_true", help="short version (< 2 min): fewer seeds, shorter runs")
    p.add_argument("--workers", type=int, default=None, help="processes for simulation batches (default: all cores)")
    p.add_argument("--stages", default=None,
                   help="comma-separated subset: modes,static_loads,beaming,ride,design,rls,controllers,mpc")
    p.add_argument("--json", action="store_true", help="print results.json to stdout at the end")
    p.set_defaults(func=run)


def run(args):
    from ride_opt.study.pipeline import REPRODUCE_KEYS, reproduce
    from ride_opt.validation import positive_int

    stages = None
    if args.stages:
        stages = [s.strip() for s in args.stages.split(",") if s.strip()]
        bad = [s for s in stages if s not in REPRODUCE_KEYS]
        if bad:
            raise ParameterError("--stages", bad[0], "a comma-separated subset of " + ", ".join(REPRODUCE_KEYS[:-2]))
    if args.workers is not None:
        positive_int("workers", args.workers)
    from ride_opt.params import load_truck, truck_file

    load_truck(args.truck)  # validate before any work starts
    results = reproduce(args.out, quick=args.quick, workers=args.workers, stages=stages,
                        truck_file=str(truck_file(args.truck)))
    if args.json:
        print(json.dumps(results, indent=1, allow_nan=False))
    else:
        print(f"wrote {os.path.join(args.out, 'results.json')}, {os.path.join(args.out, 'report.md')} and "
              f"{len(os.listdir(os.path.join(args.out, 'figures')))} figures")
    failures = results["meta"]["failures"]
    if failures:
        print(f"ride-opt reproduce: {len(failures)} failure(s): "
              + "; ".join(f"{f['where']}: {f['what'].splitlines()[0][:200]}" for f in failures), file=sys.stderr)
        return 1
    return 0
