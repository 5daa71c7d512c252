"""Per-step time of every MPC preset, worst step included, and the ride of the budgeted solve vs the unbounded one.

Each preset of ``ride-opt list controllers`` runs the 1-d.o.f. seat loop (nonlinear bump stops) driven by the
seat-mount acceleration of a passive 15-d.o.f. run (the thesis' recorded preview, §5.9) on gravel at 40 mph and
the smooth highway at 60 mph, at N = 10 and N = 50.  Printed per run: median, p99 and max wall time per step
from Python (ms), CPU time of the loop (s), the steps that hit the per-step budget (``budget_steps``), soft and
safe-law steps, and the W_k-weighted seat RMS against the same preset with the budget off (``budget_accept =
False``, 200 SQP iterations; IPOPT 500 iterations): the relative ride change must stay within 1 %.

Usage::

    python benchmarks/bench_mpc_step_time.py [--quick] [--json out.json] [--presets a,b] [--horizons 10,50]
"""

import argparse
import json
import os
import time

from _machine import machine_line

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.analysis.simulate import record_seat_mount_acceleration
from ride_opt.bench.mpc_suite import weighted_rms
from ride_opt.control.registry import build_controller, controller_entry, controller_names

ROADS = (("gravel", 40.0), ("smooth_highway", 60.0))


def unbounded(name):
    """Overrides that lift the per-step budget of preset ``name``."""
    solver = controller_entry(name).options.get("solver")
    if solver == "sqp":
        return {"max_iter": 200, "budget_accept": False} if controller_entry(name).options.get("max_iter", 30) > 1 \
            else {}
    if solver == "ipopt":
        return {"ipopt_options": {"max_iter": 500}}
    return {}


def run(name, N, road, speed, seconds, overrides=None):
    w = record_seat_mount_acceleration(road, speed, seconds, seed=0, dt=0.01)
    ctl = build_controller(name, horizon=N, **(overrides or {}))
    cpu0 = time.process_time()
    res = simulate_seat(ctl, w, 0.01)
    cpu = time.process_time() - cpu0
    d = ctl.diagnostics()
    return {"preset": name, "N": N, "road": road, "median_ms": d["solve_median_ms"], "p99_ms": d["solve_p99_ms"],
            "max_ms": d["solve_max_ms"], "cpu_s": cpu, "steps": d["solves"], "budget_steps": d["budget_steps"],
            "soft_steps": d["soft_steps"], "safe_law": d["safe_law"],
            "wrms": float(weighted_rms(res.seat_accel, 0.01)[0])}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 s per run instead of 20 s")
    ap.add_argument("--json", metavar="PATH")
    ap.add_argument("--presets", help="comma-separated preset names (default: every MPC preset)")
    ap.add_argument("--horizons", default="10,50")
    args = ap.parse_args()
    seconds = 3.0 if args.quick else 20.0
    names = args.presets.split(",") if args.presets else [n for n in controller_names()
                                                           if controller_entry(n).predictive]
    print(machine_line(), f"load {os.getloadavg()[0]:.1f}")
    print(f"{'preset':22s} {'N':>3s} {'road':15s} {'median':>7s} {'p99':>7s} {'max':>7s} ms {'cpu s':>6s} "
          f"{'budget':>6s} {'soft':>4s} {'safe':>4s} {'ride vs unbounded':>18s}")
    rows = []
    for N in (int(n) for n in args.horizons.split(",")):
        for name in names:
            for road, speed in ROADS:
                r = run(name, N, road, speed, seconds)
                ref = run(name, N, road, speed, seconds, unbounded(name)) if unbounded(name) else r
                r["ride_change_vs_unbounded"] = r["wrms"] / ref["wrms"] - 1.0
                r["load"] = os.getloadavg()[0]
                rows.append(r)
                print(f"{name:22s} {N:3d} {road:15s} {r['median_ms']:7.3f} {r['p99_ms']:7.3f} {r['max_ms']:7.2f}    "
                      f"{r['cpu_s']:6.2f} {r['budget_steps']:6d} {r['soft_steps']:4d} {r['safe_law']:4d} "
                      f"{100 * r['ride_change_vs_unbounded']:+17.4f}%", flush=True)
    worst = max(rows, key=lambda r: r["max_ms"])
    print(f"worst step {worst['max_ms']:.2f} ms ({worst['preset']}, N = {worst['N']}, {worst['road']}); target 10 ms; "
          f"largest ride change vs unbounded {100 * max(abs(r['ride_change_vs_unbounded']) for r in rows):.4f} % "
          f"(target 1 %); load {os.getloadavg()[0]:.1f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": machine_line(), "seconds": seconds, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
