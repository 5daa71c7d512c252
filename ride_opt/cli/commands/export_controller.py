"""``ride-opt export-controller``: write a fast MPC as self-contained C with a replay harness."""

import argparse

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import print_json, problem_file

VARIANTS = ("nmpc_sqp", "weighted_nmpc_sqp", "nmpc_rti", "weighted_nmpc_rti")


def register(subparsers):
    p = subparsers.add_parser(
        "export-controller",
        help="export a fast (SQP) seat MPC as self-contained C with a step() API and a replay benchmark",
        description="Generate C (CasADi code generation, C99 + libm) of one control step of a fast MPC variant, "
        "a header with the ride_mpc_step() API, a replay harness (bench.c) with a closed-loop input sequence "
        "recorded from the Python controller, and a Makefile/build.sh; build it when a C compiler is found. "
        "Then 'DIR/bench --json' prints steps, median_us, p99_us, max_us, max_abs_diff_vs_python.",
        epilog="example:\n  ride-opt export-controller --variant nmpc_sqp --horizon 10 --out /tmp/mpc_c\n"
        "  /tmp/mpc_c/bench --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--variant", required=True, choices=VARIANTS, metavar="NAME", help=", ".join(VARIANTS))
    p.add_argument("--horizon", type=int, required=True, help=f"MPC horizon N (steps, 1 to {limits.MPC_HORIZON})")
    p.add_argument("--problem", metavar="NAME|FILE",
                   help="MPC problem, a name in problems/mpc or a .toml file (default gravel_40mph_n10)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--duration", type=float, help="recorded closed-loop run, s (default: the problem's quick duration)")
    p.add_argument("--no-build", action="store_true", help="write the sources only")
    p.set_defaults(func=run)


def run(args):
    checks.integer("--horizon", args.horizon, 1, limits.MPC_HORIZON)
    checks.output_dir("--out", args.out)
    if args.duration is not None:
        checks.number("--duration", args.duration, 0.0, limits.TIME_DURATION_S[1], "s", lo_open=True)
    problem = None
    if args.problem is not None:
        from ride_opt.bench.mpc_suite import load_problem

        problem = str(problem_file("mpc", args.problem))
        load_problem(problem)
    from ride_opt.bench.c_export import export_controller

    res = export_controller(args.variant, args.horizon, args.out, problem=problem, build=not args.no_build,
                            duration_s=args.duration)
    print_json(res.to_dict())
    if not args.no_build and not res.built and "no C compiler" not in res.build_note:
        return 1          # the build itself failed
    return 0
