"""``ride-opt export-controller``: write a fast MPC as self-contained C with a replay harness."""

import argparse

from ride_opt.cli.commands._common import print_json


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
    p.add_argument("--variant", required=True, help="nmpc_sqp, weighted_nmpc_sqp, nmpc_rti or weighted_nmpc_rti")
    p.add_argument("--horizon", type=int, required=True, help="MPC horizon N (steps)")
    p.add_argument("--problem", metavar="FILE", help="MPC problem file (default problems/mpc/gravel_40mph_n10.toml)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--duration", type=float, help="recorded closed-loop run, s (default: the problem's quick duration)")
    p.add_argument("--no-build", action="store_true", help="write the sources only")
    p.set_defaults(func=run)


def run(args):
    from ride_opt.bench.c_export import export_controller

    res = export_controller(args.variant, args.horizon, args.out, problem=args.problem, build=not args.no_build,
                            duration_s=args.duration)
    print_json(res.to_dict())
    if not args.no_build and not res.built and "no C compiler" not in res.build_note:
        return 1          # the build itself failed
    return 0
