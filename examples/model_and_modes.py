"""The 15-d.o.f. model and its modes against Table 4.1, and a parameter sensitivity.
=================================================================================

``python examples/model_and_modes.py [--quick] [--truck FILE] [--targets FILE]``: the natural
frequencies and damping ratios beside the targets (default Table 4.1), the static axle loads beside
Table 3.5, and d(seat-mode frequency)/d(k_s) by a finite difference against the closed form of a
1-d.o.f. seat.
"""

import argparse
import math

import ride_opt as ro


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="(no effect: this example is already fast)")
    ap.add_argument("--truck", default="baseline_rear_cab")
    ap.add_argument("--targets", default=None, help="targets file (default problems/targets/thesis_baseline.toml)")
    args = ap.parse_args(argv)
    truck = ro.load_truck(args.truck)
    modes = ro.modes(truck, targets=args.targets)
    print(modes)                       # the table of 'ride-opt modes'
    print("\nstatic loads (Table 3.5, Matlab column)")
    print(ro.static_loads(truck))      # the table of 'ride-opt static-loads'
    # the seat mode is nearly a 1-d.o.f. oscillator on the cab floor: f = sqrt(k/m)/2pi, df/dk = f/(2k)
    f_seat = modes.frequencies_hz[11]
    h = 1e-3 * truck.k_s
    f_up = ro.modes(truck.replace(k_s=truck.k_s + h)).comparison[11]["frequency_hz"]
    f0 = modes.comparison[11]["frequency_hz"]
    slope = (f_up - f0) / h
    print(f"\nseat mode {f_seat:.3f} Hz; d f / d k_s = {slope:.3e} Hz/(N/m) "
          f"(1-d.o.f. closed form {f0 / (2 * truck.k_s):.3e}; 1-d.o.f. frequency "
          f"{math.sqrt(truck.k_s / truck.m_s) / (2 * math.pi):.3f} Hz)")
    return modes


if __name__ == "__main__":
    main()
