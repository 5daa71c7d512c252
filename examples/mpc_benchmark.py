"""The MPC benchmark suite on one problem file: skyhook, NMPC (IPOPT) and QP-MPC (OSQP) with road preview.
=======================================================================================================

``python examples/mpc_benchmark.py [--quick] [--problem FILE] [--variants skyhook,nmpc,qp_mpc]``:
closed-loop ride, strokes, bump-stop contacts and solve times of each variant (``ride-opt mpc-bench``
runs every problem in ``problems/mpc``).
"""

import argparse
import dataclasses

from ride_opt.bench.mpc_suite import BenchResult, default_problem_paths, format_table, load_problem, run_problem


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the problem's quick duration (5 s) instead of its own")
    ap.add_argument("--problem", default=str(default_problem_paths()[0]))
    ap.add_argument("--variants", default="skyhook,nmpc,qp_mpc", help="registered controllers, comma-separated")
    args = ap.parse_args(argv)

    problem = dataclasses.replace(load_problem(args.problem), variants=tuple(args.variants.split(",")))
    rows = run_problem(problem, quick=args.quick)
    print(format_table(BenchResult(rows=rows, notes=[])))
    return rows


if __name__ == "__main__":
    main()
