"""MPC benchmark: closed-loop suite (problems/mpc) and the solver-speed exploration table.

Usage::

    python benchmarks/bench_mpc.py                 # full suite (30 s runs), table
    python benchmarks/bench_mpc.py --quick --json  # short runs, JSON
    python benchmarks/bench_mpc.py --explore       # IPOPT/OSQP variants tried, N = 10 and 50

Timing is measured here, never asserted in tests (shared 2-core machine: expect noise,
mostly in the p99 column).
"""

import argparse
import json
import sys
import time


from ride_opt.control.mpc.controllers import NMPCController
from ride_opt.control.mpc.qp import QPMPCController
from ride_opt.bench.mpc_suite import format_table, run_suite, synthetic_seat_mount_acceleration
from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.machine import machine_line

#: what was tried: name -> (class, kwargs)
EXPLORE = {
    "condensed, exact Hessian, monotone mu, cold (E.44 guess)": (
        NMPCController, dict(formulation="condensed", warm_start=False, ipopt_options={"mu_strategy": "monotone"})),
    "condensed, exact, monotone, primal warm start": (
        NMPCController, dict(formulation="condensed", warm_start="primal", ipopt_options={"mu_strategy": "monotone"})),
    "condensed, exact, monotone, primal-dual warm start": (
        NMPCController, dict(formulation="condensed", ipopt_options={"mu_strategy": "monotone"})),
    "condensed, L-BFGS, monotone, primal-dual warm": (
        NMPCController, dict(formulation="condensed", ipopt_options={"mu_strategy": "monotone",
                                                                     "hessian_approximation": "limited-memory"})),
    "condensed, exact, adaptive mu, primal-dual warm": (
        NMPCController, dict(formulation="condensed")),
    "multiple shooting, exact, monotone, primal-dual warm": (
        NMPCController, dict(ipopt_options={"mu_strategy": "monotone"})),
    "multiple shooting, exact, adaptive, cold": (NMPCController, dict(warm_start=False)),
    "multiple shooting, exact, adaptive, primal-dual warm [default]": (NMPCController, dict()),
    "multiple shooting, exact, adaptive, warm, spral": (
        NMPCController, dict(ipopt_options={"linear_solver": "spral"})),
    "multiple shooting, exact, adaptive, warm, tol 1e-8": (NMPCController, dict(ipopt_options={"tol": 1e-8})),
    "QP-MPC (OSQP), 1 Gauss-Newton iteration [default]": (QPMPCController, dict()),
    "QP-MPC (OSQP), 2 Gauss-Newton iterations": (QPMPCController, dict(sqp_iterations=2)),
}


def explore(horizons=(10, 50), seconds=10.0, names=None):
    w = synthetic_seat_mount_acceleration("gravel", 40.0, seconds, 1, 0.01)
    rows = []
    for N in horizons:
        for name, (cls, kw) in EXPLORE.items():
            if names and not any(n in name for n in names):
                continue
            t0 = time.perf_counter()
            ctl = cls(horizon=N, **kw)
            build = time.perf_counter() - t0
            res = simulate_seat(ctl, w, 0.01)
            d = res.diagnostics
            rows.append({"variant": name, "N": N, "build_s": build, "median_ms": d["solve_median_ms"],
                         "p99_ms": d["solve_p99_ms"],
                         "iterations_mean": d.get("iterations_mean", d.get("osqp_iterations_mean")),
                         "fallbacks": d["fallbacks"], "rms_m_s2": res.rms_accel, "max_stroke_m": res.max_stroke,
                         "contacts": res.bump_stop_contacts})
            r = rows[-1]
            print(f"{name:62s} N={N:2d} med {r['median_ms']:6.2f} ms  p99 {r['p99_ms']:6.2f} ms  "
                  f"it {r['iterations_mean']:6.1f}  fb {r['fallbacks']:3d}  rms {r['rms_m_s2']:.4f}  "
                  f"maxz {100 * r['max_stroke_m']:.2f} cm  build {build:.2f} s", flush=True)
    return rows


#: solver table: label -> (registry name, kwargs)
SOLVERS = {
    "IPOPT (nmpc, multiple shooting)": ("nmpc", {}),
    "SQP+qrqp converged (nmpc_sqp)": ("nmpc_sqp", {}),
    "RTI, 1 QP/step (nmpc_rti, approx.)": ("nmpc_rti", {}),
    "OSQP QP-MPC (qp_mpc)": ("qp_mpc", {}),
}


def solver_table(horizons=(10, 50), seconds=10.0, repeat=3):
    """method x N: median/p99 us per step (median of ``repeat`` runs), iterations, closed-loop cost vs IPOPT."""
    import os
    import statistics

    import numpy as np

    from ride_opt.control.registry import build_controller

    print(machine_line(), "| load average", os.getloadavg())
    w = synthetic_seat_mount_acceleration("gravel", 40.0, seconds, 1, 0.01)
    rows = []
    for N in horizons:
        ref = None
        for label, (name, kw) in SOLVERS.items():
            meds, p99s = [], []
            for _ in range(repeat):
                ctl = build_controller(name, horizon=N, **kw)
                res = simulate_seat(ctl, w, 0.01)
                d = res.diagnostics
                meds.append(1e3 * d["solve_median_ms"])
                p99s.append(1e3 * d["solve_p99_ms"])
            cost = float(np.mean(res.seat_accel ** 2))
            if ref is None:
                ref = cost
            row = {"method": label, "N": N, "median_us": statistics.median(meds), "p99_us": statistics.median(p99s),
                   "iterations_mean": d.get("iterations_mean", d.get("osqp_iterations_mean")),
                   "cost_rel_diff_vs_ipopt": (cost - ref) / ref, "statuses": d.get("statuses"),
                   "fallbacks": d.get("fallbacks"), "safe_law": d.get("safe_law")}
            rows.append(row)
            print(f"{label:38s} N={N:2d} med {row['median_us']:8.1f} us  p99 {row['p99_us']:8.1f} us  "
                  f"it {row['iterations_mean']:5.2f}  dJ/J {row['cost_rel_diff_vs_ipopt']:+.2e}  "
                  f"fb {row['fallbacks']} safe {row['safe_law']}  {row['statuses']}", flush=True)
    return rows


def truck_run(seconds=120.0, repeat=3, variant="nmpc_sqp", horizon=10):
    """Wall time of a full-truck run (ride_opt.analysis.simulate) with the fast MPC; median of ``repeat``."""
    import os
    import statistics

    from ride_opt.control.registry import build_controller
    from ride_opt.params import load_truck
    from ride_opt.analysis.simulate import simulate

    print(machine_line(), "| load average", os.getloadavg())
    P = load_truck("baseline_rear_cab")
    walls = []
    for _ in range(repeat):
        ctl = build_controller(variant, horizon=horizon)
        t0 = time.perf_counter()
        simulate(P, "smooth_highway", 26.8224, seconds, seed=0, controller=ctl)
        walls.append(time.perf_counter() - t0)
    print(f"full truck {seconds:.0f} s smooth highway, {variant} N={horizon}: median {statistics.median(walls):.2f} s "
          f"(runs {', '.join(f'{x:.2f}' for x in walls)})")
    return {"seconds": seconds, "variant": variant, "horizon": horizon, "wall_s": walls}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problem", action="append", metavar="FILE")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--explore", action="store_true", help="solver-variant speed table (10 s gravel, N = 10, 50)")
    ap.add_argument("--horizon", type=int, action="append", help="horizons for --explore / --solvers")
    ap.add_argument("--solvers", action="store_true", help="solver table: method x N (10, 50), 10 s gravel")
    ap.add_argument("--truck", action="store_true", help="120 s full-truck run with the fast N = 10 MPC")
    args = ap.parse_args(argv)
    if args.solvers or args.truck:
        out = {}
        if args.solvers:
            out["solvers"] = solver_table(tuple(args.horizon or (10, 50)))
        if args.truck:
            out["truck"] = truck_run()
        if args.json:
            print(json.dumps(out, indent=2, default=float))
        return 0
    if args.explore:
        rows = explore(tuple(args.horizon or (10, 50)))
        if args.json:
            print(json.dumps({"explore": rows}, indent=2))
        return 0
    res = run_suite(args.problem, quick=args.quick)
    if args.json:
        out = res.to_dict()
        for r in out["results"]:
            r.pop("diagnostics", None)
        print(json.dumps(out, indent=2, default=float))
    else:
        print(format_table(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
