"""Timing of road generation and ISO 2631-1 metrics (prints figures; not a test).

Run: python benchmarks/bench_metrics.py
"""

import time

import numpy as np

from ride_opt import comfort
from ride_opt.excitation.profiles import axle_inputs, generate_profile
from ride_opt.excitation.psd import road_psd
from ride_opt.params import load_truck
from ride_opt.units import MPH

#: the five axles of the default truck, m behind the front axle (Table A.1)
AXLES = tuple(load_truck().axle_positions)


def _time(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    v = 60 * MPH
    psd = road_psd("smooth_highway")
    prof = generate_profile(psd, duration_s=120.0, speed_m_s=v, seed=0)
    t = np.arange(0, 120.0, 0.005)
    z = prof.to_time(v, 0.005).z
    cases = {
        "generate_profile fft, 120 s @ 60 mph, 0.1-80 Hz": lambda: generate_profile(
            psd, duration_s=120.0, speed_m_s=v, seed=0),
        "generate_profile thesis (eq. 3.14), 120 s": lambda: generate_profile(
            psd, duration_s=120.0, speed_m_s=v, seed=0, method="thesis"),
        "axle_inputs, 5 axles x 24000 samples": lambda: axle_inputs(
            prof, AXLES, v, t, x_front0_m=20.0),
        "band_rms_from_signal welch, 24000 samples": lambda: comfort.band_rms_from_signal(z, 200.0),
        "band_rms_from_signal filter, 24000 samples": lambda: comfort.band_rms_from_signal(
            z, 200.0, method="filter"),
        "weighted_rms (time filter), 24000 samples": lambda: comfort.weighted_rms(z, 200.0, "Wk"),
        "digital_weighting_sos design (uncached)": lambda: (comfort.weighting._design_sos.cache_clear(),
                                                            comfort.digital_weighting_sos("Wk", 200.0)),
    }
    for name, fn in cases.items():
        print(f"{name:55s} {1e3 * _time(fn):8.1f} ms")


if __name__ == "__main__":
    main()
