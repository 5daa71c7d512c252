"""``ride-opt mpc-bench``: closed-loop MPC benchmark suite (thesis §5.9, Table 5.4)."""

import argparse
import json
import sys
from pathlib import Path

from ride_opt.cli import _json_default


def register(subparsers):
    p = subparsers.add_parser(
        "mpc-bench",
        help="run the MPC benchmark problems (IPOPT NMPC, weighted NMPC, OSQP QP-MPC vs passive/skyhook), "
        "the horizon sweep, or the global-optimality check",
        description="Solve each MPC benchmark problem (problems/mpc/*.toml) with each listed controller "
        "variant in closed loop with the nonlinear 1-d.o.f. seat and print weighted RMS, max stroke, "
        "bump-stop contacts, improvement over passive/skyhook, solve times, iterations and the solver "
        "accounting (status counts, soft-constraint and safe-law steps).  A horizon-sweep file "
        "(kind = \"horizon_sweep\", e.g. --problem horizon_sweep) runs every MPC variant over its horizons. "
        "--optimality compares IPOPT's solutions with an independent global search.",
        epilog="examples:\n  ride-opt mpc-bench --problem problems/mpc/gravel_40mph_n10.toml --quick --json\n"
        "  ride-opt mpc-bench --problem horizon_sweep --quick --figure horizon.png\n"
        "  ride-opt mpc-bench --optimality --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--problem", action="append", metavar="FILE|NAME",
                   help="MPC problem file (.toml) or the name of one in problems/mpc (e.g. horizon_sweep); "
                   "repeat for several (default: all of problems/mpc except horizon sweeps)")
    p.add_argument("--quick", action="store_true", help="short runs (each problem's quick_duration_s, 5 s)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--figure", metavar="PNG", help="horizon sweep: write comfort and time against N here")
    p.add_argument("--optimality", action="store_true",
                   help="global-optimality check of the IPOPT solutions (>= 200 sampled MPC problems)")
    p.add_argument("--problems", type=int, default=264, metavar="N",
                   help="--optimality: number of sampled problems (default 264; soft-constraint steps are excluded)")
    p.set_defaults(func=run)


def resolve_problem(arg):
    """A problem path, or the name of a file in ``problems/mpc`` (with or without ``.toml``)."""
    from ride_opt.errors import ProblemFileError
    from ride_opt.params import PROBLEMS_DIR

    path = Path(arg)
    if path.is_file():
        return path
    name = arg if arg.endswith(".toml") else arg + ".toml"
    cand = PROBLEMS_DIR / "mpc" / name
    if cand.is_file():
        return cand
    known = ", ".join(sorted(p.stem for p in (PROBLEMS_DIR / "mpc").glob("*.toml")))
    raise ProblemFileError(f"MPC problem {arg!r}: no such file, and not a name in {PROBLEMS_DIR / 'mpc'} "
                           f"(known: {known})")


def _dump(obj):
    print(json.dumps(obj, indent=2, allow_nan=False, default=_json_default))


def run(args):
    from ride_opt.bench.accounting import DEFINITIONS
    from ride_opt.mpc_bench import BenchResult, format_table, run_suite

    if args.optimality:
        from ride_opt.bench.optimality import format_optimality, run_optimality

        res = run_optimality(n_problems=args.problems, quick=args.quick,
                             progress=lambda m: print(m, file=sys.stderr, flush=True))
        if args.json:
            _dump(res.to_dict())
        else:
            print(format_optimality(res))
        return 0

    from ride_opt.bench.horizon import (format_summary, is_horizon_sweep, load_horizon_sweep, plot_horizon_sweep,
                                        run_horizon_sweep, summarize_horizons)

    paths = [resolve_problem(a) for a in args.problem] if args.problem else None
    sweeps = [p for p in paths or [] if is_horizon_sweep(p)]
    plain = [p for p in paths or [] if not is_horizon_sweep(p)]
    rows, notes, summary = [], [], []
    if paths is None or plain:
        res = run_suite(plain or None, quick=args.quick)
        rows += res.rows
        notes += res.notes
    for sp in sweeps:
        hs = run_horizon_sweep(load_horizon_sweep(sp), quick=args.quick,
                               progress=lambda m: print(m, file=sys.stderr, flush=True))
        rows += hs.rows
        notes += hs.notes
        summary += summarize_horizons(hs.rows)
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
        _dump(out)
    else:
        print(format_table(result))
        if summary:
            print("\nhorizon sweep, mean over seeds:")
            print(format_summary(summary))
    return 0
