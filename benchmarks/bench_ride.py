"""Benchmark: frequency-domain ride evaluation and the 120 s time-domain run (issue 3).

Targets: one frequency-domain evaluation on >= 500 frequencies (0.1-80 Hz) < 20 ms;
a 120 s passive run < 1.0 s wall (the thesis' Simulink model: 13 s).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_line, median_time  # noqa: E402

from ride_opt.analysis.frequency import ride_frequency_domain  # noqa: E402
from ride_opt.analysis.simulate import simulate  # noqa: E402
from ride_opt.models.truck import TruckModel  # noqa: E402
from ride_opt.params import load_truck  # noqa: E402
from ride_opt.units import mph  # noqa: E402


def main():
    print(machine_line())
    P = load_truck()
    f500 = np.geomspace(0.1, 80.0, 500)
    t_f500 = median_time(lambda: ride_frequency_domain(P, "smooth_highway", mph(60), f_hz=f500), repeat=30)
    t_f500_m = median_time(lambda: ride_frequency_domain(TruckModel(P), "smooth_highway", mph(60), f_hz=f500), repeat=30)
    t_f3000 = median_time(lambda: ride_frequency_domain(P, "smooth_highway", mph(60)), repeat=30)
    print(f"frequency domain, 500 frequencies (incl. model for p)  {t_f500 * 1e3:7.2f} ms  (target < 20 ms)")
    print(f"frequency domain, 500 frequencies, fresh TruckModel    {t_f500_m * 1e3:7.2f} ms")
    print(f"frequency domain, 3000 frequencies (default grid)      {t_f3000 * 1e3:7.2f} ms")
    for road, v, dt in (("smooth_highway", 60, 0.01), ("gravel", 40, 0.01), ("smooth_highway", 60, 0.005)):
        t = median_time(lambda: simulate(P, road, mph(v), 120.0, seed=1, dt=dt), repeat=5, warmup=1)
        print(f"time domain, 120 s passive, {road:14s} {v} mph, dt {dt}:  {t:6.3f} s  (target < 1.0 s; thesis 13 s)")


if __name__ == "__main__":
    main()
