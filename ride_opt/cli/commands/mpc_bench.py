"""``ride-opt mpc-bench``: closed-loop MPC benchmark suite (thesis §5.9, Table 5.4), horizon sweep, optimality check."""

import argparse
import sys

from ride_opt.cli import checks
from ride_opt.cli.commands._common import command_parser, print_result, problem_file


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(
        subparsers, "mpc-bench",
        "run the MPC benchmark problems, the horizon sweep, or the global-optimality check",
        ["ride-opt mpc-bench --problem gravel_40mph_n10 --quick --json",
         "ride-opt mpc-bench --problem horizon_sweep --quick --figure horizon.png",
         "ride-opt mpc-bench --optimality --json"],
        description="Solve each MPC benchmark problem (problems/mpc/*.toml) with each listed controller "
                    "variant in closed loop with the nonlinear 1-d.o.f. seat (or, for the preview-source "
                    "problems, the 15-d.o.f. truck) and print weighted RMS, max stroke, bump-stop contacts, "
                    "change % vs passive/skyhook (100 (ours - baseline)/baseline, negative = better), solve times, iterations and the solver accounting (status "
                    "counts, soft-constraint and safe-law steps, defined below the table). A horizon-sweep file "
                    "(kind = \"horizon_sweep\", e.g. --problem horizon_sweep) runs every MPC variant over its "
                    "horizons. --optimality compares IPOPT's solutions with an independent global search.")
    p.add_argument("--problem", action="append", metavar="NAME|FILE",
                   help="MPC problem: a name in problems/mpc ('ride-opt list problems') or a .toml file; repeat "
                        "for several (default: all of problems/mpc except horizon sweeps and preview_* problems)")
    p.add_argument("--truck", default=None, metavar="NAME|FILE",
                   help="truck whose seat-mount acceleration the 'truck' preview source records (a name in "
                        "problems/trucks or a .toml file; default baseline_rear_cab)")
    p.add_argument("--quick", action="store_true", help="short runs (each problem's quick_duration_s, 5 s)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--wide", action="store_true",
                   help="the table with every column (about 200 characters wide; default: at most 120)")
    p.add_argument("--bound", choices=("auto", "on", "off"), default="auto",
                   help="the clairvoyant row (offline optimum of the whole record, the bound no controller can "
                        "beat) and every row's share%% of its gain over passive: auto (default) = for records of "
                        "at most 6000 control steps (every shipped problem, full and --quick), on, off")
    p.add_argument("--figure", metavar="PNG", help="horizon sweep: write comfort and time against N here")
    p.add_argument("--optimality", action="store_true",
                   help="global-optimality check of the IPOPT solutions (>= 200 sampled MPC problems)")
    p.add_argument("--problems", type=int, default=264, metavar="N",
                   help="--optimality: number of sampled problems, 1 to 5000 (default 264; soft-constraint "
                        "steps are excluded)")
    p.set_defaults(func=run)


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


#: argument of ride_opt.api.mpc_bench / mpc_optimality -> the flag that sets it
FLAGS = {"problems": "--problem", "truck": "--truck", "figure": "--figure"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt mpc-bench``: :func:`ride_opt.api.mpc_bench` or :func:`ride_opt.api.mpc_optimality`, printed."""
    from ride_opt import api

    if args.optimality:
        if args.problem or args.figure:
            raise checks.ParameterError("--optimality", True, "without --problem and --figure")
        with checks.fields_as_flags({"problems": "--problems"}):
            check = api.mpc_optimality(args.problems, quick=args.quick, progress=None if args.json else _progress)
        return print_result(check, args.json)
    from ride_opt.cli.commands._common import progress_for

    # flag checks that need no problem file come first, then the names are resolved naming --problem
    checks.output_file("--figure", args.figure, suffix=".png")
    if args.truck is not None:
        checks.input_path("--truck", args.truck)
    paths = [str(problem_file("mpc", name)) for name in args.problem] if args.problem else None
    # per problem (suite) or per road x seed x horizon (sweep): a line with the ETA weighted by the expected cost
    progress, finish = progress_for(args, "mpc-bench", min_s=3.0)
    with checks.fields_as_flags(FLAGS):
        result = api.mpc_bench(paths, truck=args.truck, quick=args.quick, figure=args.figure,
                                progress=progress, bound=args.bound)
    finish(f"{len(result.rows)} rows")
    if args.json:
        return print_result(result, True)
    print(result.text(wide=args.wide))
    return 0
