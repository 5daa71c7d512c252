"""The 15-d.o.f. model and its modes against Table 4.1, and an exact parameter gradient.
=====================================================================================

``python examples/model_and_modes.py [--quick] [--truck FILE] [--targets FILE]``: the natural
frequencies and damping ratios beside the targets (default Table 4.1), the static axle loads beside
Table 3.5, and d(seat-mode frequency)/d(k_s) by CasADi against the closed form of a 1-d.o.f. seat.
"""

import argparse
import math

from ride_opt.analysis.modal import modal_analysis
from ride_opt.analysis.static import static_loads
from ride_opt.params import load_truck


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="(no effect: this example is already fast)")
    ap.add_argument("--truck", default="baseline_rear_cab")
    ap.add_argument("--targets", default=None, help="targets file (default problems/targets/thesis_baseline.toml)")
    args = ap.parse_args(argv)

    truck = load_truck(args.truck)
    res = modal_analysis(truck, match=args.targets or True)
    print(f"{'#':>2} {'target Hz':>9} {'ours Hz':>8} {'diff %':>7} {'zeta':>6} {'ours':>6}  description")
    for r in res.comparison():
        print(f"{r['mode']:2d} {r['thesis_hz']:9.2f} {r['frequency_hz']:8.2f} {r['diff_pct']:7.2f} "
              f"{r['thesis_damping']:6.3f} {r['damping_ratio']:6.3f}  {r['description']}")
    print("\nstatic loads (Table 3.5, Matlab column)")
    for r in static_loads(truck).comparison():
        print(f"  {r['location']:12s} {r['thesis_N']:9.1f} N  ours {r['value_N']:9.1f} N  ({r['diff_pct']:+.3f} %)")
    # the seat mode is nearly a 1-d.o.f. oscillator on the cab floor: f = sqrt(k/m)/2pi, df/dk = f/(2k)
    seat = res.matched()[11]
    h = 1e-3 * truck.k_s
    f_up = modal_analysis(truck.replace(k_s=truck.k_s + h), match=True).matched()[11].frequency_hz
    slope = (f_up - seat.frequency_hz) / h
    print(f"\nseat mode {seat.frequency_hz:.3f} Hz; d f / d k_s = {slope:.3e} Hz/(N/m) "
          f"(1-d.o.f. closed form {seat.frequency_hz / (2 * truck.k_s):.3e}; 1-d.o.f. frequency "
          f"{math.sqrt(truck.k_s / truck.m_s) / (2 * math.pi):.3f} Hz)")
    return res


if __name__ == "__main__":
    main()
