"""``ride-opt mpc-bench``: closed-loop MPC benchmark suite (thesis §5.9, Table 5.4)."""

from ride_opt.cli import checks
from ride_opt.cli.commands._common import command_parser, print_json, problem_file


def register(subparsers):
    p = command_parser(
        subparsers, "mpc-bench",
        "run the MPC benchmark problems (IPOPT NMPC, weighted NMPC, OSQP QP-MPC vs passive/skyhook)",
        ["ride-opt mpc-bench --problem gravel_40mph_n10 --quick --json",
         "ride-opt mpc-bench --quick"],
        description="Solve each MPC benchmark problem (problems/mpc/*.toml) with each listed controller "
                    "variant in closed loop with the nonlinear 1-d.o.f. seat and print weighted RMS, max stroke, "
                    "bump-stop contacts, improvement over passive/skyhook, solve times, iterations and fallbacks.")
    p.add_argument("--problem", action="append", metavar="NAME|FILE",
                   help="MPC problem: a name in problems/mpc ('ride-opt list problems') or a .toml file; repeat "
                        "for several (default: all of problems/mpc)")
    p.add_argument("--truck", default=None, metavar="NAME|FILE",
                   help="truck whose seat-mount acceleration the 'truck' preview source records (a name in "
                        "problems/trucks or a .toml file; default baseline_rear_cab)")
    p.add_argument("--quick", action="store_true", help="short runs (each problem's quick_duration_s, 5 s)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def run(args):
    from ride_opt.bench.mpc_suite import format_table, load_problem, run_suite

    paths = None
    if args.problem:
        paths = [problem_file("mpc", name) for name in args.problem]
        for path in paths:
            load_problem(path)  # every problem validated before any run
    truck = None
    if args.truck is not None:
        from ride_opt.params import load_truck

        checks.input_path("--truck", args.truck)
        truck = load_truck(args.truck)
    result = run_suite(paths, quick=args.quick, truck=truck)
    if args.json:
        out = result.to_dict()
        for row in out["results"]:
            row.pop("diagnostics", None)
        print_json(out)
    else:
        print(format_table(result))
    return 0
