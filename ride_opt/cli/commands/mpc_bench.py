"""``ride-opt mpc-bench``: closed-loop MPC benchmark suite (thesis §5.9, Table 5.4), horizon sweep, optimality check."""

import sys

from ride_opt.cli import checks
from ride_opt.cli.commands._common import command_parser, print_json, problem_file


def register(subparsers):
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


def _progress(message):
    print(message, file=sys.stderr, flush=True)


def validate(args):
    """The checks that need no problem file, before anything is imported or read."""
    if args.optimality:
        if args.problem or args.figure:
            raise checks.ParameterError("--optimality", True, "without --problem and --figure")
        checks.number("--problems", args.problems, 1, 5000)
        return
    checks.output_file("--figure", args.figure, suffix=".png")
    if args.truck is not None:
        checks.input_path("--truck", args.truck)


def run(args):
    validate(args)
    if args.optimality:
        from ride_opt.bench.optimality import format_optimality, run_optimality

        res = run_optimality(n_problems=int(args.problems), quick=args.quick,
                             progress=None if args.json else _progress)
        if args.json:
            print_json(res.to_dict())
        else:
            print(format_optimality(res))
        return 0

    from ride_opt.bench.accounting import DEFINITIONS
    from ride_opt.bench.horizon import (format_summary, is_horizon_sweep, load_horizon_sweep, plot_horizon_sweep,
                                        run_horizon_sweep, summarize_horizons)
    from ride_opt.bench.mpc_suite import BenchResult, format_table, load_problem

    paths = [problem_file("mpc", name) for name in args.problem] if args.problem else None
    sweeps = [p for p in paths or [] if is_horizon_sweep(p)]
    plain = [p for p in paths or [] if not is_horizon_sweep(p)]
    for path in plain:
        load_problem(path)  # every problem validated before any run
    sweep_specs = [load_horizon_sweep(sp) for sp in sweeps]
    if args.figure and not sweeps:
        raise checks.ParameterError("--figure", args.figure, "only with a horizon-sweep --problem")
    truck = None
    if args.truck is not None:
        from ride_opt.params import load_truck

        truck = load_truck(args.truck)
    from ride_opt.cli.commands._common import counted_messages, progress_for
    from ride_opt.study.costs import horizon_sweep_units
    from ride_opt.study.stage_control import run_mpc_suite

    # per problem (suite) or per road x seed x horizon (sweep): a line with the ETA weighted by the expected cost
    progress, finish = progress_for(args, "mpc-bench", min_s=3.0)
    rows, notes, summary = [], [], []
    if paths is None or plain:
        progress.start("MPC suite")
        res = run_mpc_suite(plain or None, quick=args.quick, truck=truck, progress=progress, bound=args.bound)
        progress.done("MPC suite")
        rows += res.rows
        notes += res.notes
    for spec in sweep_specs:
        progress.start(f"horizon sweep {spec.name}")
        quiet_bar, progress.min_s = progress.min_s, float("inf")   # the sweep's own lines carry count and ETA
        hs = run_horizon_sweep(spec, quick=args.quick,
                               progress=counted_messages(progress, horizon_sweep_units(spec, args.quick)))
        progress.min_s = quiet_bar
        progress.done(f"horizon sweep {spec.name}")
        rows += hs.rows
        notes += hs.notes
        summary += summarize_horizons(hs.rows)
    finish(f"{len(rows)} rows")
    if args.figure and summary:
        notes.append(f"figure: {plot_horizon_sweep(summary, args.figure)}")
    result = BenchResult(rows=rows, notes=notes)
    if args.json:
        out = result.to_dict()
        for row in out["results"]:
            row.pop("diagnostics", None)
        if summary:
            out["horizon_summary"] = summary
        out["accounting_definitions"] = DEFINITIONS
        print_json(out)
    else:
        print(format_table(result))
        if summary:
            print("\nhorizon sweep, mean over seeds:")
            print(format_summary(summary))
    return 0
