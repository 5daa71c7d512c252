"""``ride-opt mpc-bench``: closed-loop MPC benchmark suite (thesis §5.9, Table 5.4)."""

import argparse

from ride_opt.cli import print_json


def register(subparsers):
    p = subparsers.add_parser(
        "mpc-bench",
        help="run the MPC benchmark problems (IPOPT NMPC, weighted NMPC, OSQP QP-MPC vs passive/skyhook)",
        description="Solve each MPC benchmark problem (problems/mpc/*.toml) with each listed controller "
        "variant in closed loop with the nonlinear 1-d.o.f. seat and print weighted RMS, max stroke, "
        "bump-stop contacts, improvement over passive/skyhook, solve times, iterations and fallbacks.",
        epilog="example:\n  ride-opt mpc-bench --problem problems/mpc/gravel_40mph_n10.toml --quick --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--problem", action="append", metavar="FILE",
                   help="MPC problem file (.toml) or name in problems/mpc; repeat for several (default: all of "
                        "problems/mpc except the full-truck preview_* problems)")
    p.add_argument("--quick", action="store_true", help="short runs (each problem's quick_duration_s, 5 s)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def run(args):
    from ride_opt.mpc_bench import format_table, run_suite

    result = run_suite(args.problem, quick=args.quick)
    if args.json:
        out = result.to_dict()
        for row in out["results"]:
            row.pop("diagnostics", None)
        print_json(out)
    else:
        print(format_table(result))
    return 0
