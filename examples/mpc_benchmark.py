"""The MPC benchmark suite on one problem file: skyhook, NMPC (IPOPT) and QP-MPC (OSQP) with road preview.
=======================================================================================================

``python examples/mpc_benchmark.py [--quick] [--problem NAME|FILE]``: closed-loop ride, strokes,
bump-stop contacts and solve times of each variant the problem lists (``ride-opt mpc-bench`` runs
every problem in ``problems/mpc``).
"""

import argparse

import ride_opt as ro


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the problem's quick duration (5 s) instead of its own")
    ap.add_argument("--problem", default="gravel_40mph_n10", help="a name in problems/mpc or a .toml file")
    args = ap.parse_args(argv)
    result = ro.mpc_bench([args.problem], quick=args.quick)
    print(result)                      # the table of 'ride-opt mpc-bench'
    return result


if __name__ == "__main__":
    main()
