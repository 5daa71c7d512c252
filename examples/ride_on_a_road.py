"""The seat ride on a road: exact frequency domain, time domain with the nonlinear seat, and a controller.
=======================================================================================================

``python examples/ride_on_a_road.py [--quick] [--road gravel] [--speed-mph 40] [--controller fuzzy]``:
weighted RMS (ISO 2631-1) of the passive truck by both methods, then with a semi-active seat
controller from the registry on the same seeded road.
"""

import argparse

import ride_opt as ro


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 s runs instead of 120 s")
    ap.add_argument("--road", default="gravel", choices=ro.names("roads").names)
    ap.add_argument("--speed-mph", type=float, default=40.0)
    ap.add_argument("--controller", default="fuzzy", choices=ro.names("controllers").names)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    duration = 10.0 if args.quick else 120.0
    truck = ro.load_truck()
    fr = ro.ride(truck, args.road, speed_mph=args.speed_mph)
    print(f"{args.road} at {args.speed_mph:g} mph, {duration:g} s, seed {args.seed}")
    print(f"  frequency domain (exact, linear seat): vertical {fr.weighted_rms_g['vertical']:.4f} g, "
          f"total {fr.weighted_rms_g['total']:.4f} g ({fr.comfort_class})")
    out = {}
    for name in ("passive", args.controller):
        res = ro.simulate(truck, args.road, speed_mph=args.speed_mph, duration_s=duration, seed=args.seed,
                          controller=name)
        out[name] = res
        w = res.weighted_rms_g
        print(f"  time domain, {name:10s}: vertical {w['vertical']:.4f} g, total {w['total']:.4f} g, max stroke "
              f"{100 * res.max_seat_stroke_m:.2f} cm, {res.bump_stop_contacts} bump-stop contacts "
              f"({res.simulation.wall_s:.2f} s)")
    return out


if __name__ == "__main__":
    main()
