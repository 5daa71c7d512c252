"""Per-step cost of the semi-active seat controllers and 1-d.o.f. closed-loop wall time.

Run: ``python benchmarks/bench_controllers.py [--repeats 7] [--dt 0.01]``

* per-step cost: each controller's ``step`` on a recorded measurement sequence
  (a 20 s passive 1-d.o.f. run on band-limited random base acceleration), in
  microseconds; median over ``repeats`` passes of the median per-step time of a pass;
* closed loop: wall time of a 120 s 1-d.o.f. run with :func:`ride_opt.analysis.seat_loop.simulate_seat`
  (nonlinear seat, RK4 with 4 sub-steps) at ``dt``, median of ``repeats`` runs.

Figures depend on the machine; it is printed with them.  (The 120 s full-truck
closed-loop time is added by the truck benchmark.)
"""

import argparse
import os
import platform
import statistics
import sys
import time

import numpy as np

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.control import PassiveController, SeatMeasurement, build_controller
from ride_opt.excitation.noise import band_limited_noise

NAMES = ("passive", "skyhook", "quadrant", "fuzzy", "lqg")


def machine():
    return (f"{platform.platform()} | {platform.processor() or platform.machine()} | "
            f"{os.cpu_count()} CPUs | Python {sys.version.split()[0]} | numpy {np.__version__}")


def recorded_measurements(dt, duration_s=20.0, seed=0):
    base = band_limited_noise(duration_s, dt, 0.5, 20.0, rms=1.0, seed=seed)
    run = simulate_seat(PassiveController(dt=dt), base, dt)
    return [SeatMeasurement(t=float(t), seat_accel=float(a), stroke=float(z), stroke_rate=float(v))
            for t, a, z, v in zip(run.t, run.seat_accel, run.stroke, run.stroke_rate)]


def per_step_us(name, meas, dt, repeats):
    ctl = build_controller(name, dt=dt)
    medians = []
    clock = time.perf_counter_ns
    for _ in range(repeats):
        ctl.reset()
        times = np.empty(len(meas))
        for i, m in enumerate(meas):
            t0 = clock()
            ctl.step(m)
            times[i] = clock() - t0
        medians.append(float(np.median(times)) / 1e3)
    return statistics.median(medians)


def closed_loop_s(name, dt, repeats, duration_s=120.0):
    base = band_limited_noise(duration_s, dt, 0.5, 20.0, rms=1.0, seed=1)
    walls = []
    for _ in range(repeats):
        run = simulate_seat(build_controller(name, dt=dt), base, dt)
        walls.append(run.wall_s)
    return statistics.median(walls)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--loop-repeats", type=int, default=3)
    ap.add_argument("--dt", type=float, default=0.01)
    args = ap.parse_args(argv)
    print("machine:", machine())
    meas = recorded_measurements(args.dt)
    print(f"\nper-step cost of step(), {len(meas)} recorded samples at dt = {args.dt} s, "
          f"median of {args.repeats} passes")
    print(f"{'controller':<10} {'us/step':>9}")
    for name in NAMES:
        print(f"{name:<10} {per_step_us(name, meas, args.dt, args.repeats):9.2f}")
    print(f"\n1-d.o.f. closed loop, 120 s at dt = {args.dt} s (RK4, 4 sub-steps), "
          f"median of {args.loop_repeats} runs")
    print(f"{'controller':<10} {'wall s':>8} {'x real time':>12}")
    for name in NAMES:
        w = closed_loop_s(name, args.dt, args.loop_repeats)
        print(f"{name:<10} {w:8.3f} {120.0 / w:12.1f}")


if __name__ == "__main__":
    main()
