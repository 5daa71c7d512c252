"""Per-step cost of the preview sources (filter update, road buffer, horizon prediction) in the full-truck loop.

Median and p99 of the preview part of each control step (the MPC solve excluded), from
PreviewMPCController's own timer, median of repeated runs; machine and load printed.

    python benchmarks/bench_preview.py [--repeats 3] [--duration 6]
"""

import argparse
import os
import statistics

from ride_opt.bench.preview_suite import run_preview_ride
from ride_opt.control.preview.road import RoadSensorSpec
from ride_opt.control.preview.sources import PreviewSpec
from ride_opt.machine import machine_line
from ride_opt.params import load_truck


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--horizon", type=int, default=25)
    a = ap.parse_args()
    print(machine_line())
    print(f"load average: {os.getloadavg()[0]:.2f} (1 min) on {os.cpu_count()} cores")
    truck = load_truck("baseline_rear_cab")
    specs = [PreviewSpec("oracle"), PreviewSpec("road_sensor", RoadSensorSpec(noise_mm=1.0), error_budget=False),
             PreviewSpec("wheelbase", error_budget=False), PreviewSpec("none")]
    print(f"{'source':14s} {'preview med ms':>14s} {'MPC solve med ms':>16s} {'run wall s':>10s}")
    for spec in specs:
        pv, sv, wall = [], [], []
        for _ in range(a.repeats):
            r = run_preview_ride(truck, "qp_mpc", spec, "gravel", 40.0, a.duration, 0, horizon=a.horizon)
            pv.append(r["preview_median_ms"])
            sv.append(r["median_solve_ms"] or float("nan"))
            wall.append(r["wall_s"])
        print(f"{spec.source:14s} {statistics.median(pv):14.3f} {statistics.median(sv):16.3f} "
              f"{statistics.median(wall):10.2f}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
