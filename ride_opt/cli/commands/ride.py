"""``ride-opt ride``: seat ride on a road (Table 4.2), frequency or time domain, with a seat controller."""

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import (add_json_argument, add_road_argument, add_truck_argument, command_parser,
                                           print_json, truck_from_args)
from ride_opt.control.registry import controller_names


def register(subparsers):
    p = command_parser(subparsers, "ride", "seat ride (ISO 2631 weighted RMS, strokes, bump stops) on a road",
                       "ride-opt ride --road gravel --speed-mph 40 --controller fuzzy --seed 3 --json")
    add_truck_argument(p)
    add_json_argument(p)
    add_road_argument(p)
    lo, hi = limits.SPEED_MPH
    p.add_argument("--speed-mph", type=float, default=60.0, help=f"speed, mph, {lo:g} to {hi:g} (default %(default)s)")
    p.add_argument("--method", choices=["frequency", "time"], default="time",
                   help="frequency: exact for the linear model; time: nonlinear seat with bump stops (default)")
    p.add_argument("--duration", type=float, default=120.0,
                   help=f"time domain: simulated time, s, {limits.TIME_DURATION_S[0]:g} to {limits.TIME_DURATION_S[1]:g}; "
                        f"frequency "
                        f"domain: the window of the expected maxima, {limits.FREQUENCY_DURATION_S[0]:g} to "
                        f"{limits.FREQUENCY_DURATION_S[1]:g} s (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random road, an integer >= 0 (default %(default)s)")
    p.add_argument("--controller", default="passive", choices=list(controller_names()), metavar="NAME",
                   help="seat controller, a name of the controller registry ('ride-opt list controllers'): "
                        + ", ".join(controller_names()) + " (default %(default)s)")
    p.add_argument("--dt", type=float, default=0.01,
                   help=f"control step, s, {limits.DT_S[0]:g} to {limits.DT_S[1]:g} (default %(default)s)")
    p.add_argument("--plots", metavar="DIR",
                   help="write PNG figures (1/3-octave vs ISO 1974, strokes) into DIR; file names carry the road, "
                        "controller and seed")
    p.add_argument("--preview", choices=["oracle", "road_sensor", "wheelbase", "none"],
                   help="MPC preview source (ride_opt.control.preview): oracle = recorded passive run (default for "
                        "MPC), road_sensor = look-ahead sensor + Kalman filter + truck-model prediction, wheelbase = "
                        "front-axle road estimate for the axles behind, none = measured seat-mount acceleration held")
    p.add_argument("--horizon", type=int, help="MPC horizon, steps (default: the controller's)")
    for flag, (_, what, unit, (lo, hi), default) in SENSOR_FLAGS.items():
        p.add_argument(flag, type=float, default=None,
                       help=f"with --preview road_sensor only: {what}, {'above ' if flag == '--lookahead-m' else ''}"
                            f"{lo:g} to {hi:g} {unit} (default {default:g})")
    p.add_argument("--sensor-errors", metavar="CASE", default=None,
                   help="with --preview road_sensor only: mount the sensor on the tractor frame with a sensor-error "
                        "case (ride_opt.control.preview.sensors: ideal, realistic, uncompensated, "
                        "noise|latency|imu|odometry|dropouts_1x|_3x)")
    p.add_argument("--sensor-error", metavar="KEY=VALUE", action="append", default=[],
                   help="with --sensor-errors: replace a stated default of the sensor errors (keys and ranges: "
                        "ride_opt.limits.SENSOR_ERRORS, or compensation=imu|none|exact); repeatable")
    p.set_defaults(func=run)


#: road-sensor flags -> (RoadSensorSpec field, what, unit, bounds of ride_opt.limits, default of RoadSensorSpec)
SENSOR_FLAGS = {
    "--lookahead-m": ("lookahead_m", "distance ahead of the front axle", "m", limits.SENSOR_LOOKAHEAD_M, 10.0),
    "--sensor-noise-mm": ("noise_mm", "noise per reading", "mm", limits.SENSOR_NOISE_MM, 1.0),
    "--sensor-latency-ms": ("latency_ms", "latency", "ms", limits.SENSOR_LATENCY_MS, 10.0),
    "--sensor-rate-hz": ("rate_hz", "readings per second", "Hz", limits.SENSOR_RATE_HZ, 1000.0),
}


def _dest(flag):
    return flag[2:].replace("-", "_")


def validate(args):
    """Check every flag before any work (errors name the flag)."""
    checks.input_path("--truck", args.truck)
    checks.speed_mph("--speed-mph", args.speed_mph)
    checks.duration("--duration", args.duration, args.method)
    checks.seed("--seed", args.seed)
    if args.method == "frequency":
        if args.controller != "passive":
            raise checks.ParameterError("--controller", args.controller, "'passive' with --method frequency (a "
                                        "semi-active damper is nonlinear: use --method time)")
    else:
        checks.number("--dt", args.dt, *limits.DT_S, "s")
        checks.steps("--duration", args.duration, args.dt)
    checks.output_dir("--plots", args.plots)
    if args.preview or args.horizon is not None:
        from ride_opt.control.registry import controller_entry

        if args.method != "time" or not controller_entry(args.controller).predictive:
            flag = "--preview" if args.preview else "--horizon"
            raise checks.ParameterError(flag, args.preview or args.horizon,
                                        "only with --method time and a predictive (MPC) --controller")
    if args.horizon is not None:
        checks.number("--horizon", args.horizon, 1, limits.MPC_HORIZON, "steps")
    for flag, (_, _, unit, (lo, hi), _) in SENSOR_FLAGS.items():
        value = getattr(args, _dest(flag))
        if value is None:
            continue
        if args.preview != "road_sensor":
            raise checks.ParameterError(flag, value, "only with --preview road_sensor (it sets the road sensor)")
        checks.number(flag, value, lo, hi, unit, lo_open=flag == "--lookahead-m")
    _sensor_errors(args)


def _sensor_errors(args):
    """The checked ``(case, SensorErrors defaults)`` of --sensor-errors / --sensor-error, or None."""
    from ride_opt.control.preview.sensors import SENSOR_ERROR_CASES, check_error_settings

    if args.sensor_errors is None:
        if args.sensor_error:
            raise checks.ParameterError("--sensor-error", args.sensor_error[0], "only with --sensor-errors CASE")
        return None
    if args.preview != "road_sensor":
        raise checks.ParameterError("--sensor-errors", args.sensor_errors, "only with --preview road_sensor")
    if args.sensor_errors not in SENSOR_ERROR_CASES:
        raise checks.ParameterError("--sensor-errors", args.sensor_errors, "one of " + ", ".join(SENSOR_ERROR_CASES))
    over = {}
    for item in args.sensor_error:
        key, sep, value = item.partition("=")
        if not sep:
            raise checks.ParameterError("--sensor-error", item, "KEY=VALUE")
        try:
            over[key] = value if key == "compensation" else float(value)
        except ValueError:
            raise checks.ParameterError(f"--sensor-error {key}", value, "a number") from None
    try:
        _, defaults = check_error_settings([args.sensor_errors], over)
    except checks.ParameterError as exc:
        raise checks.ParameterError(exc.field.replace("sensor_error.", "--sensor-error "), exc.value,
                                    exc.allowed) from None
    return args.sensor_errors, defaults


def _preview_spec(args):
    if not args.preview:
        return None
    from ride_opt.control.preview.road import RoadSensorSpec
    from ride_opt.control.preview.sources import PreviewSpec

    given = {field: getattr(args, _dest(flag)) for flag, (field, *_) in SENSOR_FLAGS.items()
             if getattr(args, _dest(flag)) is not None}
    with checks.fields_as_flags({field: flag for flag, (field, *_) in SENSOR_FLAGS.items()}):
        sensor = RoadSensorSpec(**given)
    chosen = _sensor_errors(args)
    if chosen is None:
        return PreviewSpec(args.preview, sensor)
    from dataclasses import replace

    from ride_opt.control.preview.sensors import sensor_error_case

    c = sensor_error_case(chosen[0], chosen[1], noise_mm=sensor.noise_mm, latency_ms=sensor.latency_ms)
    return PreviewSpec(args.preview, replace(sensor, noise_mm=c.noise_mm, latency_ms=c.latency_ms), errors=c.errors)


def run(args):
    validate(args)
    from ride_opt.analysis.ride import run_ride
    from ride_opt.cli.commands._common import progress_for
    from ride_opt.study.costs import ride_command_cost

    progress, finish = progress_for(args, "ride", min_s=3.0)
    preview = _preview_spec(args)
    truck = truck_from_args(args)
    with progress.ticker(f"ride: {args.method} domain, {args.controller}",
                         ride_command_cost(args.method, args.controller, args.duration, args.dt, bool(args.plots))):
        out = run_ride(truck, road=args.road, speed_mph=args.speed_mph, method=args.method,
                       duration_s=args.duration, seed=args.seed, controller=args.controller, dt=args.dt,
                       plots_dir=args.plots, preview=preview, horizon=args.horizon)
    finish(f"{args.duration:g} s of {args.road} at {args.speed_mph:g} mph, {args.method} domain")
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
    if args.method == "frequency":
        print(f"  bump-stop contacts        {out['bump_stop_contacts']:.3g} expected in {args.duration:g} s "
              "(Rice level crossings of the Gaussian response)")
    else:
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
