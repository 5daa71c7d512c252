"""The seat ride on a road: exact frequency domain, time domain with the nonlinear seat, and a controller.
=======================================================================================================

``python examples/ride_on_a_road.py [--quick] [--road gravel] [--speed-mph 40] [--controller fuzzy]``:
weighted RMS (ISO 2631-1) of the passive truck by both methods, then with a semi-active seat
controller from the registry on the same seeded road.
"""

import argparse

from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.analysis.simulate import simulate
from ride_opt.control.registry import controller_for_truck, controller_names
from ride_opt.excitation.psd import road_names
from ride_opt.params import load_truck
from ride_opt.units import mph


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 s runs instead of 120 s")
    ap.add_argument("--road", default="gravel", choices=road_names())
    ap.add_argument("--speed-mph", type=float, default=40.0)
    ap.add_argument("--controller", default="fuzzy", choices=controller_names())
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    duration = 10.0 if args.quick else 120.0

    truck = load_truck()
    v = mph(args.speed_mph)
    fr = ride_frequency_domain(truck, args.road, v)
    print(f"{args.road} at {args.speed_mph:g} mph, {duration:g} s, seed {args.seed}")
    print(f"  frequency domain (exact, linear seat): vertical {fr.weighted_rms_g['vertical']:.4f} g, "
          f"total {fr.weighted_rms_g['total']:.4f} g ({fr.comfort_class})")
    out = {}
    for name in ("passive", args.controller):
        sim = simulate(truck, args.road, v, duration, seed=args.seed, controller=controller_for_truck(name, truck))
        m = sim.metrics
        out[name] = m
        print(f"  time domain, {name:10s}: vertical {m['weighted_rms_g']['vertical']:.4f} g, total "
              f"{m['weighted_rms_g']['total']:.4f} g, max stroke {100 * m['max_seat_stroke_m']:.2f} cm, "
              f"{m['bump_stop_contacts']} bump-stop contacts ({sim.wall_s:.2f} s)")
    return out


if __name__ == "__main__":
    main()
