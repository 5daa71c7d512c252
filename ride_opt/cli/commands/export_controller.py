"""``ride-opt export-controller``: write a fast MPC as self-contained C with a replay harness."""

import argparse
import json
import sys
from pathlib import Path

from ride_opt import limits
from ride_opt.bench.c_export import EXPORT_HORIZON_MAX, NOTE_ABOVE_S, build_note, check_export_horizon
from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, print_json, problem_file
from ride_opt.control.mpc.presets import PRESETS

#: the presets that export: every MPC preset not solved by IPOPT (ride_opt.control.mpc.export.exportable)
VARIANTS = tuple(name for name, opts in PRESETS.items() if opts.get("solver") in ("sqp", "qp"))
#: written into --out with the names of the files the export wrote; a later export may replace only those
MANIFEST = ".ride_opt_export.json"


def register(subparsers):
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


def owned_files(out):
    """The files an earlier export wrote into ``out`` (its manifest), or None if ``out`` has no manifest."""
    from ride_opt.files import read_input_text

    path = Path(out) / MANIFEST
    if not path.exists():
        return None
    try:
        data = json.loads(read_input_text(path, f"--out manifest {MANIFEST}"))
        files = data["files"]
        if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
            raise TypeError
    except (ValueError, KeyError, TypeError):
        raise checks.ParameterError("--out", str(out), f"a folder whose {MANIFEST} lists the files of an earlier "
                                    "export (this one is damaged: remove it or choose another folder)") from None
    return set(files)


def check_out(out):
    """Refuse, before any work, an --out folder holding files this command did not write."""
    checks.output_dir("--out", out)
    p = Path(out)
    if not p.is_dir():
        return
    present = {f.name for f in p.iterdir()} - {MANIFEST}
    owned = owned_files(p) or set()
    foreign = sorted(present - owned)
    if foreign:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise checks.ParameterError("--out", str(out), f"a new or empty folder, or an earlier export's; this one "
                                    f"holds files export-controller did not write ({shown})")


def _write_manifest(out, res):
    files = sorted(set(res.files) | ({"bench"} if res.built else set()) - {MANIFEST})
    (Path(out) / MANIFEST).write_text(json.dumps({"written_by": "ride-opt export-controller", "variant": res.variant,
                                                  "horizon": res.horizon, "files": files}, indent=2) + "\n")


def run(args):
    check_export_horizon(args.horizon, "--horizon")
    check_out(args.out)
    if args.duration is not None:
        checks.number("--duration", args.duration, 0.0, limits.TIME_DURATION_S[1], "s", lo_open=True)
    problem = None
    if args.problem is not None:
        from ride_opt.bench.mpc_suite import load_problem

        problem = str(problem_file("mpc", args.problem))
        load_problem(problem)
    from ride_opt.bench.c_export import export_controller

    note = build_note(args.variant, args.horizon, build=not args.no_build)
    if note:
        print(f"export-controller: {note}", file=sys.stderr, flush=True)
    res = export_controller(args.variant, args.horizon, args.out, problem=problem, build=not args.no_build,
                            duration_s=args.duration)
    _write_manifest(args.out, res)
    if args.json:
        print_json(res.to_dict())
    else:
        print(f"{res.variant} N = {res.horizon}: {len(res.files)} files in {res.out_dir} ({', '.join(res.files)}); "
              f"{res.replay_steps} recorded steps")
        print(f"  {res.build_note}")
        if res.built:
            print(f"  run: {Path(res.out_dir) / 'bench'} --json")
    if not args.no_build and not res.built and "no C compiler" not in res.build_note:
        return 1          # the build itself failed
    return 0
