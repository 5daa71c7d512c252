"""``ride-opt export-controller``: write a fast MPC as self-contained C with a replay harness."""

import argparse
import sys

from ride_opt import limits
from ride_opt.api import EXPORT_MANIFEST as MANIFEST
from ride_opt.api import export_variants
from ride_opt.bench.c_export import EXPORT_HORIZON_MAX, NOTE_ABOVE_S, build_note, check_export_horizon
from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, print_result, problem_file

#: the presets that export: every MPC preset not solved by IPOPT (ride_opt.control.mpc.export.exportable)
VARIANTS = export_variants()


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-controller",
        help="export a fast (SQP) seat MPC as self-contained C with a step() API and a replay benchmark",
        description="Generate C (CasADi code generation, C99 + libm) of one control step of a fast MPC variant, "
        "a header with the ride_mpc_step() API, a replay harness (bench.c) with a closed-loop input sequence "
        "recorded from the Python controller, and a Makefile/build.sh; build it when a C compiler is found. "
        "Then 'DIR/bench --json' prints steps, median_us, p99_us, max_us, max_abs_diff_vs_python.\n\n"
        f"DIR must be new, empty, or a folder of an earlier export (listed in DIR/{MANIFEST}): a folder "
        "holding other files is refused, so no file of yours is overwritten.",
        epilog="example:\n  ride-opt export-controller --variant nmpc_sqp --horizon 10 --out /tmp/mpc_c\n"
        "  /tmp/mpc_c/bench --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--variant", required=True, choices=VARIANTS, metavar="NAME", help=", ".join(VARIANTS))
    p.add_argument("--horizon", type=int, required=True,
                   help=f"MPC horizon N (steps, 1 to {EXPORT_HORIZON_MAX}: the build time grows about as N^3.4, "
                        f"N = {EXPORT_HORIZON_MAX} takes minutes; a build of more than {NOTE_ABOVE_S:g} s is "
                        "announced on stderr)")
    p.add_argument("--problem", metavar="NAME|FILE",
                   help="MPC problem, a name in problems/mpc or a .toml file (default gravel_40mph_n10)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help=f"output directory: new, empty, or an earlier export's (its {MANIFEST} lists the files)")
    p.add_argument("--duration", type=float, help="recorded closed-loop run, s (default: the problem's quick duration)")
    p.add_argument("--no-build", action="store_true", help="write the sources only")
    add_json_argument(p)
    p.set_defaults(func=run)


#: argument of ride_opt.api.export_controller -> the flag that sets it
FLAGS = {"variant": "--variant", "horizon": "--horizon", "out_dir": "--out", "problem": "--problem",
         "duration_s": "--duration"}


def run(args: argparse.Namespace) -> int:
    """``ride-opt export-controller``: :func:`ride_opt.api.export_controller`, printed; exit 1 if the build failed."""
    from ride_opt import api

    with checks.fields_as_flags(FLAGS):
        check_export_horizon(args.horizon, "--horizon")
        api.check_export_dir(args.out, "--out")
        if args.duration is not None:
            checks.number("--duration", args.duration, 0.0, limits.TIME_DURATION_S[1], "s", lo_open=True)
        problem = None if args.problem is None else str(problem_file("mpc", args.problem))
        note = build_note(args.variant, args.horizon, build=not args.no_build)
        if note:
            print(f"export-controller: {note}", file=sys.stderr, flush=True)
        result = api.export_controller(args.variant, args.horizon, args.out, problem=problem,
                                       duration_s=args.duration, build=not args.no_build)
    print_result(result, args.json)
    if not args.no_build and not result.built and "no C compiler" not in result.build_note:
        return 1          # the build itself failed
    return 0
