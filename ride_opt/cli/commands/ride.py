"""``ride-opt ride``: seat ride on a road (Table 4.2), frequency or time domain, with a seat controller."""

from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_json, truck_from_args
from ride_opt.analysis.ride import run_ride
from ride_opt.control.registry import controller_names


def register(subparsers):
    p = command_parser(subparsers, "ride", "seat ride (ISO 2631 weighted RMS, strokes, bump stops) on a road",
                       "ride-opt ride --road gravel --speed-mph 40 --controller fuzzy --seed 3 --json")
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--road", default="smooth_highway",
                   help="road PSD: smooth_highway, gravel, smooth_runway, rough_runway, iso_A..iso_H (default %(default)s)")
    p.add_argument("--speed-mph", type=float, default=60.0, help="speed, mph (default %(default)s)")
    p.add_argument("--method", choices=["frequency", "time"], default="time",
                   help="frequency: exact for the linear model; time: nonlinear seat with bump stops (default)")
    p.add_argument("--duration", type=float, default=120.0, help="simulated time, s (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random road (default %(default)s)")
    p.add_argument("--controller", default="passive", help="seat controller, a name of the controller registry: " + ", ".join(controller_names()))
    p.add_argument("--dt", type=float, default=0.01, help="control step, s (default %(default)s)")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures (1/3-octave vs ISO 1974, strokes) into DIR")
    p.set_defaults(func=run)


def run(args):
    out = run_ride(truck_from_args(args), road=args.road, speed_mph=args.speed_mph, method=args.method,
                   duration_s=args.duration, seed=args.seed, controller=args.controller, dt=args.dt,
                   plots_dir=args.plots)
    if args.json:
        print_json(out)
        return 0
    w = out["weighted_rms_g"]
    print(f"{out['parameters']['truck']} on {args.road} at {args.speed_mph:g} mph, {args.method} domain, "
          f"controller {args.controller}")
    print(f"  weighted RMS vertical     {w['vertical']:.4f} g")
    print(f"  weighted RMS longitudinal {w['longitudinal']:.4f} g")
    print(f"  weighted RMS total        {w['total']:.4f} g   ({out['comfort_class']})")
    print(f"  max seat stroke           {100 * out['max_seat_stroke_m']:.2f} cm"
          + ("  (expected maximum of the Gaussian response)" if args.method == "frequency" else ""))
    print(f"  bump-stop contacts        {out['bump_stop_contacts']}")
    if out.get("thesis"):
        t = out["thesis"]
        print(f"  thesis Table 4.2 (passive): vertical {t['vertical_g']}, longitudinal {t['longitudinal_g']}, "
              f"total {t['total_g']} g, max stroke {100 * t['max_seat_stroke_m']:.1f} cm")
    for path in out.get("figures", []):
        print(f"  figure: {path}")
    return 0
