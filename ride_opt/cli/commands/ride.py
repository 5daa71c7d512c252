"""``ride-opt ride``: seat ride on a road (Table 4.2), frequency or time domain, with a seat controller."""

import argparse
import contextlib
from collections.abc import Iterator

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import (
    add_json_argument,
    add_road_argument,
    add_truck_argument,
    command_parser,
    print_result,
)
from ride_opt.control.registry import controller_names


def register(subparsers: argparse._SubParsersAction) -> None:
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


def _dest(flag: str) -> str:
    return flag[2:].replace("-", "_")


#: argument of ride_opt.api.ride/simulate -> the flag that sets it
FLAGS = {"truck": "--truck", "road": "--road", "speed_mph": "--speed-mph", "duration_s": "--duration",
         "seed": "--seed", "controller": "--controller", "dt": "--dt", "plots_dir": "--plots", "preview": "--preview",
         "horizon": "--horizon", **{field: flag for flag, (field, *_) in SENSOR_FLAGS.items()}}


def run(args: argparse.Namespace) -> int:
    """``ride-opt ride``: :func:`ride_opt.api.ride` (frequency domain) or :func:`ride_opt.api.simulate` (time)."""
    from ride_opt import api
    from ride_opt.cli.commands._common import progress_for

    sensor = {field: getattr(args, _dest(flag)) for flag, (field, *_) in SENSOR_FLAGS.items()
              if getattr(args, _dest(flag)) is not None}
    if args.sensor_error and args.sensor_errors is None:
        raise checks.ParameterError("--sensor-error", args.sensor_error[0], "only with --sensor-errors CASE")
    overrides = _sensor_error_overrides(args.sensor_error)
    with checks.fields_as_flags(FLAGS), _sensor_error_flags():
        if args.method == "frequency":
            checks.input_path("--truck", args.truck)
            checks.speed_mph("--speed-mph", args.speed_mph)
            checks.duration("--duration", args.duration, args.method)
            checks.seed("--seed", args.seed)
            if args.controller != "passive":
                raise checks.ParameterError("--controller", args.controller, "'passive' with --method frequency (a "
                                            "semi-active damper is nonlinear: use --method time)")
            if args.preview or args.horizon is not None:
                flag = "--preview" if args.preview else "--horizon"
                raise checks.ParameterError(flag, args.preview or args.horizon,
                                            "only with --method time and a predictive (MPC) --controller")
            if args.sensor_errors is not None:
                raise checks.ParameterError("--sensor-errors", args.sensor_errors, "only with --preview road_sensor")
            for flag, value in ((SENSOR_FLAGS_BY_FIELD[k], v) for k, v in sensor.items()):
                raise checks.ParameterError(flag, value, "only with --preview road_sensor (it sets the road sensor)")
        progress, finish = progress_for(args, "ride", min_s=3.0)
        if args.method == "frequency":
            result = api.ride(args.truck, road=args.road, speed_mph=args.speed_mph, duration_s=args.duration,
                              plots_dir=args.plots, progress=progress)
        else:
            result = api.simulate(args.truck, road=args.road, speed_mph=args.speed_mph, duration_s=args.duration,
                                  seed=args.seed, controller=args.controller, dt=args.dt, preview=args.preview,
                                  horizon=args.horizon, sensor=sensor, sensor_errors=args.sensor_errors,
                                  sensor_error=overrides, plots_dir=args.plots, progress=progress)
    finish(f"{args.duration:g} s of {args.road} at {args.speed_mph:g} mph, {args.method} domain")
    return print_result(result, args.json)


SENSOR_FLAGS_BY_FIELD = {field: flag for flag, (field, *_) in SENSOR_FLAGS.items()}


def _sensor_error_overrides(items: list[str]) -> dict[str, float | str]:
    """``--sensor-error KEY=VALUE`` (repeatable) as the ``sensor_error`` mapping of :func:`ride_opt.api.simulate`."""
    over: dict[str, float | str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise checks.ParameterError("--sensor-error", item, "KEY=VALUE")
        try:
            over[key] = value if key == "compensation" else float(value)
        except ValueError:
            raise checks.ParameterError(f"--sensor-error {key}", value, "a number") from None
    return over


@contextlib.contextmanager
def _sensor_error_flags() -> Iterator[None]:
    """An error of the API's ``sensor_errors`` / ``sensor_error.KEY`` names the flag that set it."""
    try:
        yield
    except checks.ParameterError as exc:
        if exc.field == "sensor_errors":
            raise checks.ParameterError("--sensor-errors", exc.value, exc.allowed) from None
        if exc.field == "sensor_error" or exc.field.startswith("sensor_error."):
            raise checks.ParameterError(exc.field.replace("sensor_error.", "--sensor-error ").replace(
                "sensor_error", "--sensor-error"), exc.value, exc.allowed) from None
        raise
