"""``ride-opt ride``: seat ride on a road (Table 4.2), frequency or time domain, with a seat controller."""

from ride_opt.commands._common import add_json_argument, add_truck_argument, command_parser, print_json, truck_from_args
from ride_opt.ride import run_ride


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
    p.add_argument("--controller", default="passive", help="seat controller: passive, skyhook, quadrant, fuzzy, lqg, nmpc, ...")
    p.add_argument("--dt", type=float, default=0.01, help="control step, s (default %(default)s)")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures (1/3-octave vs ISO 1974, strokes) into DIR")
    p.add_argument("--preview", choices=["oracle", "road_sensor", "wheelbase", "none"],
                   help="MPC preview source (ride_opt.control.preview): oracle = recorded passive run (default for "
                        "MPC), road_sensor = look-ahead sensor + Kalman filter + truck-model prediction, wheelbase = "
                        "front-axle road estimate for the axles behind, none = measured seat-mount acceleration held")
    p.add_argument("--horizon", type=int, help="MPC horizon, steps (default: the controller's)")
    p.add_argument("--lookahead-m", type=float, default=10.0, help="road_sensor: distance ahead of the front axle, m")
    p.add_argument("--sensor-noise-mm", type=float, default=1.0, help="road_sensor: noise per reading, mm")
    p.add_argument("--sensor-latency-ms", type=float, default=10.0, help="road_sensor: latency, ms")
    p.add_argument("--sensor-rate-hz", type=float, default=1000.0, help="road_sensor: readings per second")
    p.set_defaults(func=run)


def run(args):
    preview = None
    if args.preview:
        from ride_opt.control.preview.road import RoadSensorSpec
        from ride_opt.control.preview.sources import PreviewSpec
        preview = PreviewSpec(args.preview, RoadSensorSpec(lookahead_m=args.lookahead_m, noise_mm=args.sensor_noise_mm,
                                                           latency_ms=args.sensor_latency_ms,
                                                           rate_hz=args.sensor_rate_hz))
    out = run_ride(truck_from_args(args), road=args.road, speed_mph=args.speed_mph, method=args.method,
                   duration_s=args.duration, seed=args.seed, controller=args.controller, dt=args.dt,
                   plots_dir=args.plots, preview=preview, horizon=args.horizon)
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
    acc = (out.get("controller") or {}).get("diagnostics", {}).get("prediction_accuracy")
    if acc:
        print(f"  preview {out['controller']['diagnostics']['preview_label']}: RMS prediction error "
              f"{acc['rms_m_s2']:.3f} m/s^2 over the horizon ({100 * acc['rms_relative']:.1f} % of the signal)")
    if out.get("thesis"):
        t = out["thesis"]
        print(f"  thesis Table 4.2 (passive): vertical {t['vertical_g']}, longitudinal {t['longitudinal_g']}, "
              f"total {t['total_g']} g, max stroke {100 * t['max_seat_stroke_m']:.1f} cm")
    for path in out.get("figures", []):
        print(f"  figure: {path}")
    return 0
