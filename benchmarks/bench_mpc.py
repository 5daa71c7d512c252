"""MPC benchmark: closed-loop suite (problems/mpc) and the solver-speed exploration table.

Usage::

    python benchmarks/bench_mpc.py                 # full suite (30 s runs), table
    python benchmarks/bench_mpc.py --quick --json  # short runs, JSON
    python benchmarks/bench_mpc.py --explore       # IPOPT/OSQP variants tried, N = 10 and 50
    python benchmarks/bench_mpc.py --solvers --truck [--seconds 10 --repeat 3 --json]
        # solver table (method x N in {10, 50} on the gravel and smooth-highway problems: median/p99 us,
        # iterations, closed-loop and per-step cost vs tight IPOPT, statuses), the 120 s full-truck run
        # machine and `uptime` printed (peers: benchmarks/bench_peers.py)

Timing is measured here, never asserted in tests (shared 2-core machine: expect noise,
mostly in the p99 column).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.mpc_suite import format_table, run_suite, synthetic_seat_mount_acceleration
from ride_opt.control.registry import build_controller
from ride_opt.machine import machine_line

#: what was tried: name -> (class, kwargs)
EXPLORE = {
    "condensed, exact Hessian, monotone mu, cold (E.44 guess)": (
        "nmpc", dict(form="condensed", warm_start=False, ipopt_options={"mu_strategy": "monotone"})),
    "condensed, exact, monotone, primal warm start": (
        "nmpc", dict(form="condensed", warm_start="primal", ipopt_options={"mu_strategy": "monotone"})),
    "condensed, exact, monotone, primal-dual warm start": (
        "nmpc", dict(form="condensed", ipopt_options={"mu_strategy": "monotone"})),
    "condensed, L-BFGS, monotone, primal-dual warm": (
        "nmpc", dict(form="condensed", ipopt_options={"mu_strategy": "monotone",
                                                                     "hessian_approximation": "limited-memory"})),
    "condensed, exact, adaptive mu, primal-dual warm": (
        "nmpc", dict(form="condensed")),
    "multiple shooting, exact, monotone, primal-dual warm": (
        "nmpc", dict(ipopt_options={"mu_strategy": "monotone"})),
    "multiple shooting, exact, adaptive, cold": ("nmpc", dict(warm_start=False)),
    "multiple shooting, exact, adaptive, primal-dual warm [default]": ("nmpc", dict()),
    "multiple shooting, exact, adaptive, warm, spral": (
        "nmpc", dict(ipopt_options={"linear_solver": "spral"})),
    "multiple shooting, exact, adaptive, warm, tol 1e-8": ("nmpc", dict(ipopt_options={"tol": 1e-8})),
    "QP-MPC (OSQP), 1 Gauss-Newton iteration [default]": ("qp_mpc", dict()),
    "QP-MPC (OSQP), 2 Gauss-Newton iterations": ("qp_mpc", dict(max_iter=2)),
}


def explore(horizons=(10, 50), seconds=10.0, names=None):
    w = synthetic_seat_mount_acceleration("gravel", 40.0, seconds, 1, 0.01)
    rows = []
    for N in horizons:
        for name, (preset, kw) in EXPLORE.items():
            if names and not any(n in name for n in names):
                continue
            t0 = time.perf_counter()
            ctl = build_controller(preset, horizon=N, **kw)
            build = time.perf_counter() - t0
            res = simulate_seat(ctl, w, 0.01)
            d = res.diagnostics
            rows.append({"variant": name, "N": N, "build_s": build, "median_ms": d["solve_median_ms"],
                         "p99_ms": d["solve_p99_ms"],
                         "iterations_mean": d["iterations_mean"],
                         "fallbacks": d["fallbacks"], "rms_m_s2": res.rms_accel, "max_stroke_m": res.max_stroke,
                         "contacts": res.bump_stop_contacts})
            r = rows[-1]
            print(f"{name:62s} N={N:2d} med {r['median_ms']:6.2f} ms  p99 {r['p99_ms']:6.2f} ms  "
                  f"it {r['iterations_mean']:6.1f}  fb {r['fallbacks']:3d}  rms {r['rms_m_s2']:.4f}  "
                  f"maxz {100 * r['max_stroke_m']:.2f} cm  build {build:.2f} s", flush=True)
    return rows


#: IPOPT reference of the solver table: tight tolerance and no bound relaxation (IPOPT's default
#: bound_relax_factor 1e-8 moves active bounds by ~1e-8, which lowers its cost by ~multiplier * 1e-8)
IPOPT_TIGHT = {"tol": 1e-12, "bound_relax_factor": 0.0, "acceptable_tol": 1e-12, "acceptable_iter": 0,
               "max_iter": 200}

#: solver table: label -> (registry name, kwargs); the first row is the reference
SOLVERS = {
    "IPOPT tight (nmpc, reference)": ("nmpc", {"ipopt_options": IPOPT_TIGHT}),
    "IPOPT default (nmpc)": ("nmpc", {}),
    "SQP+qrqp converged (nmpc_sqp)": ("nmpc_sqp", {}),
    "RTI, 1 QP/step (nmpc_rti, approx.)": ("nmpc_rti", {}),
    "OSQP QP-MPC (qp_mpc)": ("qp_mpc", {}),
}

#: benchmark problems of the solver table (road, speed, seed, stroke bound, dt from the file; N overridden)
SOLVER_PROBLEMS = ("gravel_40mph_n10.toml", "smooth_highway_60mph_n10.toml")


def _load():
    return os.getloadavg()


def _uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError) as exc:
        return f"uptime unavailable ({exc})"


def _recording(ctl):
    """Wrap ``ctl.solve`` to record (x0, preview, c_prev, solution) per step."""
    rec = []
    solve = ctl.solve
    span = ctl.limits.c_max - ctl.limits.c_min

    def recording(x0, preview, c_prev=None, xa0=None):
        u_prev = ctl._u_prev
        sol = solve(x0, preview, c_prev, xa0)
        rec.append((np.array(x0, float), ctl.padded_preview(preview), ctl.limits.c_min + u_prev * span, sol))
        return sol

    ctl.solve = recording
    return rec


def per_step_agreement(name, rec, N, kw):
    """``name`` re-solving the reference's steps (same state, preview, previous damping; its own warm start).

    Returns worst ``|J - J_ref| / J_ref`` overall and among the steps within 1e-6, the number of steps
    within 1e-6, lower / higher by more (different local minima of the non-convex NLP), and unsolved."""
    from ride_opt.control.registry import build_controller

    ctl = build_controller(name, horizon=N, **kw)
    rels, bad = [], 0
    for x0, pv, c_prev, ref in rec:
        sol = ctl.solve(x0, pv, c_prev=c_prev)
        if not (ref.success and sol.success):
            bad += 1
            continue
        rels.append((sol.cost - ref.cost) / abs(ref.cost))
    rels = np.asarray(rels)
    ok = np.abs(rels) <= 1e-6
    return {"worst_abs": float(np.abs(rels).max()), "worst_excess": float(rels.max()),
            "worst_within_1e-6": float(np.abs(rels[ok]).max()) if ok.any() else float("nan"),
            "steps_within_1e-6": int(ok.sum()), "steps_lower": int(np.sum(rels < -1e-6)),
            "steps_higher": int(np.sum(rels > 1e-6)), "unsolved": bad}


def solver_table(horizons=(10, 50), seconds=10.0, repeat=3, problems=SOLVER_PROBLEMS):
    """method x N x problem: median/p99 us per step (median of ``repeat`` runs), iterations, closed-loop cost
    difference vs tight IPOPT, per-step cost agreement on IPOPT's states, statuses, fallbacks."""
    from ride_opt.bench.mpc_suite import base_acceleration, default_problem_paths, load_problem
    from ride_opt.control.registry import build_controller
    from ride_opt.models.seat import SeatParameters

    print(machine_line())
    print("uptime:", _uptime())
    paths = {p.name: p for p in default_problem_paths()}
    rows = []
    for pname in problems:
        prob = load_problem(paths[pname])
        seat = SeatParameters(c_min=prob.c_min, c_max=prob.c_max, c_passive=prob.c_passive)
        w, source = base_acceleration(prob, seconds)
        ckw = dict(dt=prob.dt, z_lim=prob.z_lim_m, seat=seat, limits=prob.limits)
        print(f"\n{pname}: {prob.road} {prob.speed_mph:.0f} mph, seed {prob.seed}, {seconds:.0f} s, "
              f"seat-mount input {source}")
        for N in horizons:
            ref_cost, ref_rec, ref_c = None, None, None
            for label, (name, kw) in SOLVERS.items():
                meds, p99s = [], []
                for r in range(repeat):
                    ctl = build_controller(name, horizon=N, **kw, **ckw)
                    rec = _recording(ctl) if (ref_cost is None and r == 0) else None
                    res = simulate_seat(ctl, w, prob.dt, seat=seat)
                    d = ctl.diagnostics()
                    meds.append(1e3 * d["solve_median_ms"])
                    p99s.append(1e3 * d["solve_p99_ms"])
                    if rec is not None:
                        ref_rec = rec
                cost = float(np.mean(res.seat_accel ** 2))
                if ref_cost is None:
                    ref_cost, ref_c = cost, np.asarray(res.damping)
                dc = np.abs(np.asarray(res.damping) - ref_c)
                diverge = int(np.argmax(dc > 1e-3)) if np.any(dc > 1e-3) else None
                row = {"problem": pname, "method": label, "N": N, "median_us": statistics.median(meds),
                       "p99_us": statistics.median(p99s), "runs_median_us": meds,
                       "iterations_mean": d.get("iterations_mean", d.get("osqp_iterations_mean")),
                       "cost": cost, "cost_rel_diff_vs_ipopt": (cost - ref_cost) / ref_cost,
                       "max_abs_dc_vs_ipopt": float(dc.max()), "first_step_dc_above_1e-3": diverge,
                       "statuses": d.get("statuses"), "fallbacks": d.get("fallbacks"),
                       "safe_law": d.get("safe_law"), "elastic": d.get("elastic"), "load": _load()}
                if name in ("nmpc_sqp",):
                    row["per_step"] = per_step_agreement(name, ref_rec, N, ckw)
                rows.append(row)
                q = row.get("per_step")
                ps = (f"\n{'':36s}   per step on IPOPT's states: {q['steps_within_1e-6']}/{len(ref_rec)} within 1e-6 "
                      f"(worst {q['worst_within_1e-6']:.1e}), other local minimum lower {q['steps_lower']} / "
                      f"higher {q['steps_higher']} (worst {q['worst_abs']:.1e}), unsolved {q['unsolved']}"
                      if q else "")
                it = row["iterations_mean"]
                print(f"{label:36s} N={N:2d} med {row['median_us']:8.1f} us  p99 {row['p99_us']:8.1f} us  "
                      f"it {it if it is not None else float('nan'):5.2f}  closed-loop dJ/J "
                      f"{row['cost_rel_diff_vs_ipopt']:+.2e}  max|dc| {row['max_abs_dc_vs_ipopt']:.1e} "
                      f"(first >1e-3 at step {row['first_step_dc_above_1e-3']})  fb {row['fallbacks']} "
                      f"safe {row['safe_law']} el {row['elastic']}  {row['statuses']}{ps}", flush=True)
    print("peers (do-mpc, rockit) on the same NLP, measured in one process: benchmarks/bench_peers.py")
    print("uptime:", _uptime())
    return rows


def truck_run(seconds=120.0, repeat=3, variant="nmpc_sqp", horizon=10):
    """Wall time of a full-truck run (ride_opt.analysis.simulate) with the fast MPC; median of ``repeat``."""
    import statistics

    from ride_opt.analysis.simulate import simulate
    from ride_opt.control.registry import build_controller
    from ride_opt.params import load_truck

    print(machine_line())
    print("uptime:", _uptime())
    P = load_truck("baseline_rear_cab")
    walls = []
    for _ in range(repeat):
        ctl = build_controller(variant, horizon=horizon)
        t0 = time.perf_counter()
        simulate(P, "smooth_highway", 26.8224, seconds, seed=0, controller=ctl)
        walls.append(time.perf_counter() - t0)
    print(f"full truck {seconds:.0f} s smooth highway, {variant} N={horizon}: median {statistics.median(walls):.2f} s "
          f"(runs {', '.join(f'{x:.2f}' for x in walls)}); uptime: {_uptime()}")
    return {"seconds": seconds, "variant": variant, "horizon": horizon, "wall_s": walls, "load": _load()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problem", action="append", metavar="FILE")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--explore", action="store_true", help="solver-variant speed table (10 s gravel, N = 10, 50)")
    ap.add_argument("--horizon", type=int, action="append", help="horizons for --explore / --solvers")
    ap.add_argument("--solvers", action="store_true",
                    help="solver table: method x N (10, 50) on the gravel and smooth-highway problems")
    ap.add_argument("--seconds", type=float, default=10.0, help="closed-loop length of --solvers runs, s")
    ap.add_argument("--repeat", type=int, default=3, help="repeated runs per --solvers / --truck entry")
    ap.add_argument("--truck", action="store_true", help="120 s full-truck run with the fast N = 10 MPC")
    args = ap.parse_args(argv)
    if args.solvers or args.truck:
        out = {}
        if args.solvers:
            out["solvers"] = solver_table(tuple(args.horizon or (10, 50)), seconds=args.seconds, repeat=args.repeat)
        if args.truck:
            out["truck"] = truck_run(repeat=args.repeat)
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
