"""The argument checks of the command line: those of :mod:`ride_opt.checks` (shared with :mod:`ride_opt.api`)."""

from ride_opt.checks import (
    ParameterError,
    duration,
    fields_as_flags,
    input_path,
    integer,
    number,
    output_dir,
    output_file,
    seed,
    seeds,
    speed_mph,
    steps,
    workers,
)

__all__ = ["ParameterError", "duration", "fields_as_flags", "input_path", "integer", "number", "output_dir",
           "output_file", "seed", "seeds", "speed_mph", "steps", "workers",
           "road_for_speed"]


def road_for_speed(flag: str, road: str, speed_mph: float | None = None, duration_s: float | None = None,
                   truck: str | None = None) -> None:
    """A measured ``--road`` file (:func:`ride_opt.excitation.road_files.check_road_for_run`): its spacing
    resolves 80 Hz at the speed (default: the road's thesis speed) and, with ``duration_s``, it covers the
    run on ``truck``'s wheelbase.  Registered roads pass."""
    from ride_opt.excitation.psd import road_names

    if road in road_names():
        return
    from ride_opt.excitation.road_files import check_road_for_run, is_road_file

    if not is_road_file(road):
        return
    from ride_opt.design.objective import default_speed
    from ride_opt.units import mph

    wheelbase = 0.0
    if duration_s is not None and truck is not None:
        from ride_opt.params import load_truck

        wheelbase = float(load_truck(truck).axle_positions[-1])
    check_road_for_run(road, default_speed(road) if speed_mph is None else mph(speed_mph), duration_s, wheelbase,
                       field=flag)
