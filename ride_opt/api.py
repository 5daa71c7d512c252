"""The Python API of ride_opt: one function per thing the toolkit does, each returning a result object.

``import ride_opt as ro`` gives these functions (see :data:`ride_opt.__all__`); the ``ride-opt`` command
line is a thin layer over them (each command calls one of them and prints its result).  Every function
checks its arguments before any work and raises :class:`ride_opt.errors.ParameterError` naming the
argument, the value and what is allowed.  The result objects are in :mod:`ride_opt.results`.

Thesis: J. Roy, *Design of Cab Suspensions and Semi-Active Seat Damping Control Strategies for Tractor
Semi-Trailers*, Clemson University, 2015.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from ride_opt import checks, limits
from ride_opt.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from typing import TypeAlias

    from ride_opt.analysis.static import StaticLoads
    from ride_opt.excitation.psd import RoadPSD
    from ride_opt.excitation.road_files import MeasuredRoad
    from ride_opt.params import TruckParameters
    from ride_opt.results import (
        BumpResult,
        CalibrationReport,
        ControllerBenchResult,
        DampingResult,
        DutyCycleResult,
        ExportReport,
        FrameResult,
        ModesResult,
        MountsResult,
        MPCBenchResult,
        NamesResult,
        OptimalityCheckResult,
        ReproduceResult,
        RideResult,
        SweepResult,
    )
    from ride_opt.runtime.progress import Progress

    #: a truck argument: a name in problems/trucks, a .toml path or the parameters themselves
    Truck: TypeAlias = "str | os.PathLike[str] | TruckParameters"

__all__ = ["load_truck", "modes", "static_loads", "ride", "simulate", "controller", "road", "optimize_mounts",
           "optimize_damping", "optimize_duty_cycle", "frame_study", "sweep", "reproduce", "mpc_bench", "mpc_optimality",
           "bench_controllers", "calibrate", "validate_bump", "export_controller", "names"]

#: road-sensor settings of :func:`simulate` (``sensor={...}``) -> (what, unit, bounds of ride_opt.limits, default)
SENSOR_SETTINGS = {
    "lookahead_m": ("distance ahead of the front axle", "m", limits.SENSOR_LOOKAHEAD_M, 10.0),
    "noise_mm": ("noise per reading", "mm", limits.SENSOR_NOISE_MM, 1.0),
    "latency_ms": ("latency", "ms", limits.SENSOR_LATENCY_MS, 10.0),
    "rate_hz": ("readings per second", "Hz", limits.SENSOR_RATE_HZ, 1000.0),
}
LIST_KINDS = ("trucks", "roads", "controllers", "problems", "sweeps")
REPRODUCE_STAGES = ("modes", "static_loads", "beaming", "ride", "design", "rls", "controllers", "mpc")


# ------------------------------------------------------------------------------------------ helpers


def _ticker(progress: Progress | None, name: str, expected_s: float) -> contextlib.AbstractContextManager[Any]:
    return progress.ticker(name, expected_s) if progress is not None else contextlib.nullcontext()


def _truck(truck: Any, field: str = "truck") -> TruckParameters:
    """A :class:`TruckParameters` from a name, a path or itself."""
    from ride_opt.params import TruckParameters
    from ride_opt.params import load_truck as _load

    if isinstance(truck, TruckParameters):
        return truck
    if isinstance(truck, (str, os.PathLike)):
        checks.input_path(field, truck)
        return _load(os.fspath(truck))
    raise ParameterError(field, truck, "a truck name ('ride-opt list trucks'), a .toml path or a TruckParameters")


def _check_truck(truck: Any, field: str = "truck") -> None:
    """The checks of :func:`_truck` that need no file read (paths that are folders)."""
    from ride_opt.params import TruckParameters

    if truck is None or isinstance(truck, TruckParameters):
        return
    if not isinstance(truck, (str, os.PathLike)):
        raise ParameterError(field, truck, "a truck name ('ride-opt list trucks'), a .toml path or a TruckParameters")
    checks.input_path(field, truck)


def _truck_label(truck: Any) -> str:
    if hasattr(truck, "name"):
        name: str = truck.name
        return name
    path: str = os.fspath(truck)
    return path


def _road_name(road: str, field: str = "road") -> str:
    """A registered road name, or a measured road file (a name in ``problems/roads``, a ``.csv`` or ``.crg``
    path) read and checked by :func:`ride_opt.excitation.road_files.resolve_road`."""
    from ride_opt.excitation.psd import road_names

    if isinstance(road, str) and road in road_names():   # no numerical library for a registry name
        return road
    if not isinstance(road, (str, os.PathLike)):
        raise ParameterError(field, road, "a road name ('ride-opt list roads') or a road file (.csv, .crg): "
                             + ", ".join(road_names()))
    from ride_opt.excitation.road_files import resolve_road

    resolve_road(os.fspath(road), field=field)
    return os.fspath(road)


def _problem(kind: str, name_or_path: str | os.PathLike[str], field: str) -> Path:
    return problem_path(kind, os.fspath(name_or_path), field)


def problem_path(kind: str, name_or_path: str, flag: str = "problem") -> Path:
    """Resolve a problem name in ``problems/<kind>`` or a path to a ``.toml`` file.

    Parameters
    ----------
    kind : str
        ``mpc``, ``design``, ``trucks``...: the folder of ``problems/``.
    name_or_path : str
    flag : str
        The argument (or flag) named in the error.

    Returns
    -------
    Path

    The file is checked by the bounded reader (:func:`ride_opt.files.read_input_text`: a regular
    UTF-8 file of at most 10 MiB) before the library that parses it opens it.
    """
    from ride_opt.errors import ProblemFileError
    from ride_opt.files import read_input_text
    from ride_opt.params import PROBLEMS_DIR

    checks.input_path(flag, name_or_path)
    p = Path(name_or_path)
    if p.is_dir():
        raise ProblemFileError(f"{flag} {name_or_path}: is a directory, expected a problem file (.toml) or a name")
    if p.exists() or p.is_symlink():
        read_input_text(p, f"{flag} file")
        return p
    cand: Path = PROBLEMS_DIR / kind / f"{name_or_path}.toml"
    if p.suffix != ".toml" and cand.is_file():
        return cand
    known = sorted(x.stem for x in (PROBLEMS_DIR / kind).glob("*.toml"))
    if p.suffix == ".toml":
        raise ProblemFileError(f"{flag} {name_or_path}: file does not exist (or give a name: {', '.join(known)})")
    raise ProblemFileError(f"{flag} {name_or_path}: neither a .toml file nor a name in problems/{kind} "
                           f"({', '.join(known)})")


def counted_messages(progress: Progress, units: Sequence[tuple[str, float]], echo: bool = True) -> Callable[[str], None]:
    """A ``progress(message)`` callback for library code that reports one message per unit of work.

    ``units`` are ``[(label, expected cost)]`` in the order the messages come; each message
    advances the next unit of a stage of ``progress`` (begun here) and, unless ``progress``
    is quiet, is printed with the count, the elapsed time and the cost-weighted ETA.
    """
    from ride_opt.runtime.progress import StageWork, hms

    work = StageWork(progress, units)
    labels = [u[0] for u in units]
    seen = [0]

    def callback(message: str) -> None:
        k = seen[0]
        if k < len(labels):
            work.done(labels[k])
        seen[0] += 1
        if echo and progress.enabled:
            eta = progress.stage_eta()
            print(f"{message}  [{min(k + 1, len(labels))}/{len(labels)}, elapsed {hms(progress.clock() - progress.stage_t0)}"
                  + (f", ETA {hms(eta)}]" if eta is not None else "]"), file=progress.stream, flush=True)

    return callback




# --------------------------------------------------------------------------------------------- model


def load_truck(name_or_path: str | os.PathLike[str] = "baseline_rear_cab") -> TruckParameters:
    """Load and check a truck (thesis Appendix A parameters).

    Parameters
    ----------
    name_or_path : str or path
        A name in ``problems/trucks`` (``"baseline_rear_cab"``: Tables A.1-A.4; ``"full_cab"``) or a ``.toml``
        file.

    Returns
    -------
    TruckParameters
    """
    return _truck(name_or_path, "name_or_path")


def modes(truck: Truck = "baseline_rear_cab", targets: str | None = None, seat_reading: str = "table_4_1",
          shapes: bool = False) -> ModesResult:
    """Natural frequencies and damping ratios of the 15-d.o.f. model beside thesis Table 4.1.

    Parameters
    ----------
    truck : str, path or TruckParameters
    targets : str, optional
        Targets file (``.toml`` or a name in ``problems/targets``) to match and compare with
        (default ``thesis_baseline`` = Table 4.1).
    seat_reading : {"table_4_1", "table_a_6"}
        Thesis value of the seat mode: Table 4.1 (0.77 Hz) or Table A.6 (0.98 Hz).
    shapes : bool
        Include the mode shapes (Table A.7 style) in ``to_dict()``.

    Returns
    -------
    ModesResult
    """
    from ride_opt import validation as val
    from ride_opt.results import ModesResult

    _check_truck(truck)
    val.one_of("seat_reading", seat_reading, ("table_4_1", "table_a_6"))
    params = _truck(truck)
    from ride_opt.analysis.modal import modal_analysis

    result = modal_analysis(params, match=targets or True)
    return ModesResult(truck=params.name, seat_reading=seat_reading, comparison=result.comparison(seat_reading),
                       readings=thesis_readings(params), modal=result, shapes=bool(shapes))


def thesis_readings(truck: TruckParameters) -> list[dict[str, str]]:
    """The two self-contradictions of the thesis' modal table (Table 4.1 vs A.6/A.7), both readings evaluated.

    Parameters
    ----------
    truck : TruckParameters

    Returns
    -------
    list of dict
        ``what``, ``default``, ``alternative``, ``alternative_result`` per contradiction.
    """
    from ride_opt.analysis.modal import modal_analysis

    out = []
    if truck.k_cf > 1e6:  # rear-suspended cab: stiff front hinge
        alt = modal_analysis(truck.replace(c_cf=227000.0))
        mode2 = alt.matched()[1]
        out.append({"what": "mode 2 (cab pitch about rear mount), Table 4.1 ζ = 0.008",
                    "default": f"c_cf = {truck.c_cf:g} N s/m gives ζ = {modal_analysis(truck).matched()[1].damping_ratio:.4f}",
                    "alternative": "printed c_cf = 227000 N s/m",
                    "alternative_result": f"mode at {mode2.frequency_hz:.2f} Hz with ζ = {mode2.damping_ratio:.3f}"})
    k_alt = truck.k_s * (0.98 / 0.77) ** 2
    seat = modal_analysis(truck.replace(k_s=k_alt)).matched()[11]
    out.append({"what": "seat mode: Table 4.1/A.7 0.77 Hz vs Table A.6 0.98 Hz",
                "default": f"k_s = {truck.k_s:g} N/m (Table A.4) gives {modal_analysis(truck).matched()[11].frequency_hz:.3f} Hz",
                "alternative": f"k_s = {k_alt:.0f} N/m (what 0.98 Hz would need)",
                "alternative_result": f"{seat.frequency_hz:.3f} Hz, ζ {seat.damping_ratio:.3f}"})
    return out


def static_loads(truck: Truck = "baseline_rear_cab") -> StaticLoads:
    """Static axle and fifth-wheel loads (thesis Appendix G) beside Table 3.5.

    Parameters
    ----------
    truck : str, path or TruckParameters

    Returns
    -------
    StaticLoads
        ``comparison()`` gives the rows against Table 3.5 (Matlab column).
    """
    params = _truck(truck)
    from ride_opt.analysis.static import static_loads as _static_loads

    return _static_loads(params)


def controller(name: str, truck: Truck = "baseline_rear_cab", dt: float = 0.01, **options: Any) -> Any:
    """A semi-active seat controller of the registry (``ride-opt list controllers``) for a truck's seat.

    Parameters
    ----------
    name : str
        ``passive``, ``skyhook``, ``quadrant``, ``fuzzy``, ``lqg``, the MPC presets...
    truck : str, path or TruckParameters
        Whose seat (Table A.4) the controller is made for.
    dt : float
        Control step, s.
    **options
        Constructor options (e.g. ``horizon=20`` for an MPC), see ``ride-opt list controllers``.

    Returns
    -------
    object or None
        The controller (``step``/``reset``); None for ``"passive"`` without options (the linear damper).
    """
    from ride_opt.control.registry import controller_entry, controller_for_truck

    controller_entry(name)
    checks.number("dt", dt, *limits.DT_S, "s")
    return controller_for_truck(name, _truck(truck), dt=dt, **options)


def road(name: str) -> RoadPSD | MeasuredRoad:
    """A road of the registry (Wong, thesis Table 3.2; ISO 8608 classes) or a measured road file.

    Parameters
    ----------
    name : str
        ``smooth_highway``, ``gravel``, ``smooth_runway``, ``rough_runway``, ``iso_A`` ... ``iso_H``; or a
        road file: a name in ``problems/roads`` (``sample_gravel``, ``sample_highway``) or a ``.csv`` /
        ASAM OpenCRG ``.crg`` path (:mod:`ride_opt.excitation.road_files`).

    Returns
    -------
    RoadPSD or MeasuredRoad
        The displacement PSD of a registered road; the profile, its PSD and its ISO 8608 class (clause 5)
        of a road file.
    """
    from ride_opt.excitation.road_files import resolve_road

    return resolve_road(_road_name(name, "name"), field="name")


# ---------------------------------------------------------------------------------------------- ride


def _ride_result(out: dict[str, Any], road: str, speed_mph: float, method: str, controller: str,
                 duration_s: float, spectra: Any, sim: Any) -> RideResult:
    from ride_opt.results import RideResult

    return RideResult(truck=out["parameters"]["truck"], road=road, speed_mph=speed_mph, method=method,
                      controller=controller, duration_s=duration_s, weighted_rms_g=out["weighted_rms_g"],
                      max_seat_stroke_m=out["max_seat_stroke_m"], bump_stop_contacts=out["bump_stop_contacts"],
                      comfort_class=out["comfort_class"], summary=out, simulation=sim, spectra=spectra)


def ride(truck: Truck = "baseline_rear_cab", road: str = "smooth_highway", speed_mph: float = 60.0,
         duration_s: float = 120.0, plots_dir: str | None = None, progress: Progress | None = None) -> RideResult:
    """Seat ride in the frequency domain: exact for the linear model (thesis eq. 3.18, ISO 2631-1 weighting).

    Parameters
    ----------
    truck : str, path or TruckParameters
    road : str
        A road name (``ride-opt list roads``).
    speed_mph : float
        Speed, mph.
    duration_s : float
        The window of the expected maximum stroke and bump-stop contacts (Rice), s.
    plots_dir : str, optional
        Write the 1/3-octave figure (vs ISO 2631:1974) into this folder.
    progress : Progress, optional

    Returns
    -------
    RideResult
    """
    _check_truck(truck)
    checks.speed_mph("speed_mph", speed_mph)
    checks.duration("duration_s", duration_s, "frequency")
    checks.output_dir("plots_dir", plots_dir)
    _road_name(road)
    from ride_opt.analysis.ride import run_ride
    from ride_opt.study.costs import ride_command_cost

    params = _truck(truck)
    with _ticker(progress, "ride: frequency domain, passive",
                 ride_command_cost("frequency", "passive", duration_s, 0.01, bool(plots_dir))):
        out, spectra, _ = run_ride(params, road=road, speed_mph=speed_mph, method="frequency", duration_s=duration_s,
                                   plots_dir=plots_dir, details=True)
    return _ride_result(out, road, speed_mph, "frequency", "passive", duration_s, spectra, None)


def simulate(truck: Truck = "baseline_rear_cab", road: str = "smooth_highway", speed_mph: float = 60.0,
             duration_s: float = 120.0, seed: int = 0, controller: Any = "passive", dt: float = 0.01,
             preview: str | None = None, horizon: int | None = None, sensor: Mapping[str, float] | None = None,
             sensor_errors: str | None = None, sensor_error: Mapping[str, float | str] | None = None,
             plots_dir: str | None = None, progress: Progress | None = None) -> RideResult:
    """Seat ride in the time domain: the 15-d.o.f. truck with the nonlinear seat (bump stops) and a controller.

    Parameters
    ----------
    truck : str, path or TruckParameters
    road : str
        A road name (``ride-opt list roads``); the profile is random with ``seed``.
    speed_mph : float
        Speed, mph.
    duration_s : float
        Simulated time, s.
    seed : int
        Seed of the random road (>= 0).
    controller : str or controller object
        A registry name (``ride-opt list controllers``) or an object from :func:`controller`
        (or any object with ``step``/``reset``).
    dt : float
        Control step, s.
    preview : {"oracle", "road_sensor", "wheelbase", "none"}, optional
        MPC preview source (default for MPC: oracle, the recorded passive run).
    horizon : int, optional
        MPC horizon, steps (default: the controller's).
    sensor : dict, optional
        With ``preview="road_sensor"``: ``lookahead_m``, ``noise_mm``, ``latency_ms``, ``rate_hz``.
    sensor_errors : str, optional
        With ``preview="road_sensor"``: mount the sensor on the tractor frame with this error case of
        :data:`ride_opt.control.preview.sensors.SENSOR_ERROR_CASES` (``ideal``, ``realistic``,
        ``uncompensated``, one error at 1x or 3x its default).
    sensor_error : dict, optional
        With ``sensor_errors``: replace stated defaults of the sensor errors (keys and ranges of
        :data:`ride_opt.limits.SENSOR_ERRORS`).
    plots_dir : str, optional
        Write the 1/3-octave and stroke figures into this folder.
    progress : Progress, optional

    Returns
    -------
    RideResult
        With ``simulation`` (the time histories).
    """
    from ride_opt.control.registry import controller_entry

    _check_truck(truck)
    checks.speed_mph("speed_mph", speed_mph)
    checks.duration("duration_s", duration_s, "time")
    checks.seed("seed", seed)
    checks.number("dt", dt, *limits.DT_S, "s")
    checks.steps("duration_s", duration_s, dt)
    checks.output_dir("plots_dir", plots_dir)
    _road_name(road)
    by_name = isinstance(controller, str)
    if by_name:
        predictive = controller_entry(controller).predictive
        name = controller
    elif controller is None:
        predictive, name = False, "passive"
    else:
        if not callable(getattr(controller, "step", None)):
            raise ParameterError("controller", controller, "a controller name or an object with step() and reset()")
        predictive = hasattr(controller, "horizon")
        name = str(getattr(controller, "name", type(controller).__name__))
    if preview is not None or horizon is not None:
        if not predictive:
            what = "preview" if preview is not None else "horizon"
            raise ParameterError(what, preview if preview is not None else horizon,
                                 "only with --method time and a predictive (MPC) --controller")
    if preview is not None and preview not in ("oracle", "road_sensor", "wheelbase", "none"):
        raise ParameterError("preview", preview, "one of oracle, road_sensor, wheelbase, none")
    if horizon is not None:
        if not by_name:
            raise ParameterError("horizon", horizon, "only with a controller given by name (an object has its own)")
        checks.number("horizon", horizon, 1, limits.MPC_HORIZON, "steps")
    for key, value in (sensor or {}).items():
        if key not in SENSOR_SETTINGS:
            raise ParameterError("sensor", key, "keys " + ", ".join(SENSOR_SETTINGS))
        if value is None:
            continue
        if preview != "road_sensor":
            raise ParameterError(key, value, "only with --preview road_sensor (it sets the road sensor)")
        lo, hi = SENSOR_SETTINGS[key][2]
        checks.number(key, value, lo, hi, SENSOR_SETTINGS[key][1], lo_open=key == "lookahead_m")
    errors = None
    if sensor_errors is None and sensor_error:
        raise ParameterError("sensor_error", next(iter(sensor_error)), "only with sensor_errors CASE")
    if sensor_errors is not None:
        from ride_opt.control.preview.sensors import SENSOR_ERROR_CASES, check_error_settings

        if preview != "road_sensor":
            raise ParameterError("sensor_errors", sensor_errors, "only with --preview road_sensor")
        if sensor_errors not in SENSOR_ERROR_CASES:
            raise ParameterError("sensor_errors", sensor_errors, "one of " + ", ".join(SENSOR_ERROR_CASES))
        _, defaults = check_error_settings([sensor_errors], dict(sensor_error or {}))
        errors = (sensor_errors, defaults)
    spec = None
    if preview is not None:
        from ride_opt.control.preview.road import RoadSensorSpec
        from ride_opt.control.preview.sources import PreviewSpec

        road_sensor = RoadSensorSpec(**{k: v for k, v in (sensor or {}).items() if v is not None})
        if errors is None:
            spec = PreviewSpec(preview, road_sensor)
        else:
            from dataclasses import replace

            from ride_opt.control.preview.sensors import sensor_error_case

            case = sensor_error_case(errors[0], errors[1], noise_mm=road_sensor.noise_mm,
                                     latency_ms=road_sensor.latency_ms)
            spec = PreviewSpec(preview, replace(road_sensor, noise_mm=case.noise_mm, latency_ms=case.latency_ms),
                               errors=case.errors)
    from ride_opt.analysis.ride import run_ride
    from ride_opt.study.costs import ride_command_cost

    params = _truck(truck)
    with _ticker(progress, f"ride: time domain, {name}",
                 ride_command_cost("time", name if by_name else "passive", duration_s, dt, bool(plots_dir))):
        out, spectra, sim = run_ride(params, road=road, speed_mph=speed_mph, method="time", duration_s=duration_s,
                                     seed=seed, controller=controller, dt=dt, plots_dir=plots_dir, preview=spec,
                                     horizon=horizon, details=True)
    return _ride_result(out, road, speed_mph, "time", name, duration_s, spectra, sim)


# -------------------------------------------------------------------------------------------- design


def optimize_mounts(cab: str = "rear", truck: Truck | None = None, road: str = "smooth_highway",
                    speed_mph: float | None = None, grid: int = 0, starts: int = 5, problem: str | None = None,
                    plots_dir: str | None = None, progress: Progress | None = None) -> MountsResult:
    """Optimise the cab mount positions with IPOPT and exact gradients (thesis §4.4, Fig. 4.19-4.26).

    The objective is the frequency-domain total weighted RMS (eq. 3.18); rear cab: rear rates by
    eq. 4.4-4.5; fully suspended cab: eq. 4.6-4.7.

    Parameters
    ----------
    cab : {"rear", "full"}
    truck : str, path or TruckParameters, optional
        Default ``baseline_rear_cab`` (rear) or ``full_cab`` (full).
    road : str
        Objective road.
    speed_mph : float, optional
        Default: the road's thesis speed (40 on gravel, otherwise 60).
    grid : int
        Also map the objective on a ``grid`` x ``grid`` grid (0: no map).
    starts : int
        IPOPT starts per feasible branch.
    problem : str, optional
        A design problem (name in ``problems/design`` or a ``.toml`` file) that sets cab, road, speed,
        truck, grid and starts (the other arguments must then keep their defaults).
    plots_dir : str, optional
        Write the map and the 1/3-octave figures into this folder.
    progress : Progress, optional

    Returns
    -------
    MountsResult
    """
    from ride_opt import validation as val
    from ride_opt.results import MountsResult

    checks.output_dir("plots_dir", plots_dir)
    if problem:
        given = {"cab": (cab, "rear"), "road": (road, "smooth_highway"), "speed_mph": (speed_mph, None),
                 "truck": (truck, None), "grid": (grid, 0), "starts": (starts, 5)}
        for key, (value, default) in given.items():
            if value != default:
                raise ParameterError(key, value, "no value with --problem (the problem file sets the cab, road, "
                                     "speed, truck, grid and starts)")
        checks.input_path("problem", problem)
    else:
        val.one_of("cab", cab, ("rear", "full"))
        _check_truck(truck)
        if grid != 0:
            checks.integer("grid", grid, 2, limits.GRID)
        checks.integer("starts", starts, 1, limits.STARTS)
        if speed_mph is not None:
            checks.speed_mph("speed_mph", speed_mph)
        _road_name(road)
    from ride_opt.study.costs import mount_cost

    t0 = time.perf_counter()
    if problem:
        from ride_opt.design.mounts import MountStudy
        from ride_opt.design.problem import load_design_problem, run_design_problem

        prob = load_design_problem(_problem("design", problem, "problem"))
        if prob.study == "duty_cycle":
            raise ParameterError("problem", problem, "a mounts problem (study = 'mounts'); this one is a duty "
                                 f"cycle: use --duty-cycle {problem} (optimize_duty_cycle)")
        if prob.study != "mounts":
            raise ParameterError("problem", problem, f"a mounts problem (study = 'mounts'); this one has study = "
                                 f"{prob.study!r}: use 'ride-opt optimize-damping' or frame-study")
        with _ticker(progress, f"optimize-mounts: {cab} cab", mount_cost(cab, starts, grid or None)):
            study = run_design_problem(prob)
        assert isinstance(study, MountStudy)  # study = 'mounts' (checked above) runs optimize_mounts
    else:
        from ride_opt.design.mounts import optimize_mounts as _optimize
        from ride_opt.units import mph

        params = _truck(truck) if truck is not None else None
        speed = None if speed_mph is None else mph(speed_mph)
        with _ticker(progress, f"optimize-mounts: {cab} cab", mount_cost(cab, starts, grid or None)):
            study = _optimize(cab, params, road, speed_m_s=speed, grid=grid or None, n_starts=starts)
    plots = []
    if plots_dir:
        from ride_opt.design import plots as dp

        if study.grid is not None:
            plots.append(dp.plot_mount_map(study, os.path.join(plots_dir, f"mount_map_{study.cab}_cab.png")))
        plots.append(dp.plot_mount_before_after(study, os.path.join(plots_dir,
                                                                    f"third_octave_{study.cab}_cab_mounts.png"),
                                                labels=("nominal mounts", "optimal mounts")))
    return MountsResult(cab=study.cab, baseline=study.baseline, optimum=study.optimum, change_pct=study.change_pct,
                        converged=bool(study.optimisation.converged), plots=plots, wall_s=time.perf_counter() - t0,
                        study=study)


def optimize_duty_cycle(duty_cycle: str, design: str = "mounts", cab: str = "rear", truck: Truck | None = None,
                        starts: int = 2, workers: int = 1, plots_dir: str | None = None) -> DutyCycleResult:
    """Design for a duty cycle: the robust optimum over weighted cases against the thesis' single-point one.

    One IPOPT problem with exact gradients over every case of the duty cycle (frequency domain, each
    case its own truck: payload, occupant, road, speed), its objective the weighted mean (or the worst
    case) of the change of the total weighted RMS (eq. 3.18), optionally no case worse than the
    baseline by more than the file's ``max_worsening_pct``; the single-point optimum is the thesis' way
    (§4.4: one operating point, the cycle's heaviest case).  :mod:`ride_opt.design.robust`.

    Parameters
    ----------
    duty_cycle : str
        A name in ``problems/design`` with ``study = "duty_cycle"`` (e.g. ``"fleet"``) or a ``.toml`` file.
    design : {"mounts", "codesign", "damping"}
        Cab mount positions; the co-design of the mounts, rear cab damper and seat damper (rear cab);
        or the front/rear cab dampers of the fully suspended cab.
    cab : {"rear", "full"}
        The cab of ``design="mounts"`` (``codesign`` is of the rear cab, ``damping`` of the full cab).
    truck : str, path or TruckParameters, optional
        Default: ``baseline_rear_cab`` for the rear cab, ``full_cab`` for the full cab.
    starts : int
        IPOPT starts per feasible branch.
    workers : int
        Processes evaluating the cases (1: this process).
    plots_dir : str, optional
        Write the per-case bars and the payload sensitivity (it re-optimises per payload) into this folder.

    Returns
    -------
    DutyCycleResult
    """
    import dataclasses
    import os

    from ride_opt.design.duty_cycle import load_duty_cycle
    from ride_opt.design.robust import design_kind, payload_sensitivity
    from ride_opt.design.robust import optimize_duty_cycle as _optimize
    from ride_opt.results import DutyCycleResult

    if design not in ("mounts", "codesign", "damping"):
        raise ParameterError("design", design, "one of mounts, codesign, damping")
    if cab not in ("rear", "full"):
        raise ParameterError("cab", cab, "rear or full")
    if design == "codesign" and cab != "rear":
        raise ParameterError("cab", cab, "'rear' with design='codesign' (the co-design is of the rear cab)")
    cab = "full" if design == "damping" else cab
    checks.integer("starts", starts, 1, limits.STARTS)
    checks.workers("workers", workers)
    checks.output_dir("plots_dir", plots_dir)
    checks.input_path("duty_cycle", duty_cycle)
    if truck is not None:
        _check_truck(truck)
    params = _truck(truck if truck is not None else ("baseline_rear_cab" if cab == "rear" else "full_cab"))
    cycle = load_duty_cycle(duty_cycle, params)
    kind = design_kind(design, cab)
    kind.spaces(params)  # a feasible design space on this truck, before any work
    study = _optimize(cycle, params, kind, n_starts=starts, workers=workers)
    plots: list[str] = []
    if plots_dir:
        from ride_opt.design.duty_plots import plot_duty_cases, plot_payload_sensitivity

        study = dataclasses.replace(study, sensitivity=payload_sensitivity(study, params, workers=workers))
        tag = f"{cycle.name}_{kind.name}" + (f"_{kind.cab}" if kind.name == "mounts" else "")
        plots.append(plot_duty_cases(study, os.path.join(plots_dir, f"duty_cases_{tag}.png")))
        plots.append(plot_payload_sensitivity(study, os.path.join(plots_dir, f"duty_payload_{tag}.png")))
    return DutyCycleResult(study=study, plots=plots)


def optimize_damping(truck: Truck = "full_cab", road: str = "smooth_highway", speed_mph: float | None = None,
                     method: str | None = None, grid: int | None = None, seeds: Sequence[int] = (0, 1, 2),
                     duration_s: float = 60.0, workers: int | None = None, problem: str | None = None,
                     plots_dir: str | None = None, progress: Progress | None = None) -> DampingResult:
    """Map and optimise the front/rear cab dampers of the fully suspended cab (thesis §4.3, Fig. 4.15/4.16).

    Parameters
    ----------
    truck : str, path or TruckParameters
    road : str
    speed_mph : float, optional
        Default: the road's thesis speed (40 on gravel, otherwise 60).
    method : {"frequency", "time"}, optional
        Frequency: linear model, exact, IPOPT optimum; time: nonlinear seat on fixed seeds, optimum
        from the grid refined by a quadratic fit.  Default: time on gravel, frequency elsewhere.
    grid : int, optional
        ``grid`` x ``grid`` map (default 21 frequency, 9 time).
    seeds : sequence of int
        Road seeds of the time method.
    duration_s : float
        Run length of the time method, s.
    workers : int, optional
        Processes of the time-method map (default: all cores).
    problem : str, optional
        A design problem (name in ``problems/design`` or a ``.toml`` file) that sets the rest.
    plots_dir : str, optional
        Write the damping map PNG into this folder.
    progress : Progress, optional

    Returns
    -------
    DampingResult
    """
    from ride_opt.results import DampingResult

    checks.workers("workers", workers)
    checks.output_dir("plots_dir", plots_dir)
    if problem:
        given = {"road": (road, "smooth_highway"), "speed_mph": (speed_mph, None), "truck": (truck, "full_cab"),
                 "method": (method, None), "grid": (grid, None), "seeds": (list(seeds), [0, 1, 2]),
                 "duration_s": (duration_s, 60.0)}
        for key, (value, default) in given.items():
            if value != default:
                raise ParameterError(key, value, "no value with --problem (the problem file sets the road, speed, "
                                     "truck, method, grid, seeds and duration)")
        checks.input_path("problem", problem)
    else:
        _check_truck(truck)
        if method is not None and method not in ("frequency", "time"):
            raise ParameterError("method", method, "frequency or time")
        method = method or ("time" if road == "gravel" else "frequency")
        grid = grid if grid is not None else (9 if method == "time" else 21)
        checks.integer("grid", grid, 2, limits.GRID)
        if speed_mph is not None:
            checks.speed_mph("speed_mph", speed_mph)
        _road_name(road)
        if method == "time":
            checks.seeds("seeds", seeds)
            checks.number("duration_s", duration_s, 5.0, limits.TIME_DURATION_S[1], "s", lo_open=True)
            total = grid * grid * len(seeds) * duration_s
            if total > limits.DAMPING_SIMULATED_S:
                raise ParameterError("grid", grid, f"a map of at most {limits.DAMPING_SIMULATED_S:g} s of simulated "
                                     f"time: {grid}x{grid} points x {len(seeds)} seeds x {duration_s:g} s = "
                                     f"{total:.3g} s (about {total / 120 * 0.5 / 60:.0f} min of one core)")
    if problem:
        from ride_opt.design.damping import DampingStudy
        from ride_opt.design.problem import load_design_problem, run_design_problem

        prob = load_design_problem(_problem("design", problem, "problem"))
        if prob.study == "duty_cycle":
            raise ParameterError("problem", problem, "a damping problem (study = 'damping'); this one is a duty "
                                 f"cycle: use --duty-cycle {problem} (optimize_duty_cycle)")
        if prob.study != "damping":
            raise ParameterError("problem", problem, f"a damping problem (study = 'damping'); this one has study = "
                                 f"{prob.study!r}: use 'ride-opt optimize-mounts' or frame-study")
        study = run_design_problem(prob, workers=workers, progress=progress)
        assert isinstance(study, DampingStudy)  # study = 'damping' (checked above) runs damping_study
    else:
        from ride_opt.design.damping import damping_study
        from ride_opt.study.costs import DAMPING_CELL_S, DAMPING_MAP_S
        from ride_opt.units import mph

        assert grid is not None and method is not None
        speed = None if speed_mph is None else mph(speed_mph)
        # the time-domain map reports per grid point; the frequency-domain one is one piece of work
        ticker = _ticker(progress, f"optimize-damping: {grid}x{grid} frequency-domain map",
                         DAMPING_MAP_S + grid ** 2 * DAMPING_CELL_S) \
            if method == "frequency" else contextlib.nullcontext()
        with ticker:
            study = damping_study(_truck(truck), road, method, grid, seeds=tuple(seeds), duration_s=duration_s,
                                  speed_m_s=speed, workers=workers, progress=progress)
    plots = []
    if plots_dir:
        from ride_opt.design.plots import plot_damping_map

        plots.append(plot_damping_map(study, os.path.join(plots_dir, f"damping_map_{study.road}.png")))
    return DampingResult(road=study.road, method=study.method, nominal=study.nominal, optimum=study.optimum,
                         plots=plots, wall_s=study.wall_s, study=study)


def frame_study(truck: Truck = "baseline_rear_cab", fmin_hz: float = 6.0, fmax_hz: float = 14.0, n: int = 17,
                plots_dir: str | None = None, progress: Progress | None = None) -> FrameResult:
    """Ride against the tractor frame's beaming frequency (thesis §4.2, Fig. 4.13/4.14).

    The frame bending stiffness is varied so the beaming frequency spans ``fmin_hz`` to ``fmax_hz``
    (EI only; flange plates with their mass; the C-channels of Table C.1), with the frequency-domain
    weighted RMS on the smooth highway (60 mph) and gravel (40 mph).

    Parameters
    ----------
    truck : str, path or TruckParameters
    fmin_hz, fmax_hz : float
        Frequency range, Hz (at most 100).
    n : int
        Number of frequencies.
    plots_dir : str, optional
        Write the Fig. 4.14-style PNGs into this folder.
    progress : Progress, optional

    Returns
    -------
    FrameResult
    """
    from ride_opt.results import FrameResult

    f_max = 100.0
    _check_truck(truck)
    checks.number("fmin_hz", fmin_hz, 0.0, f_max, "Hz", lo_open=True)
    checks.number("fmax_hz", fmax_hz, fmin_hz, f_max, "Hz (above --fmin)", lo_open=True)
    checks.integer("n", n, 2, limits.FRAME_FREQUENCIES)
    checks.output_dir("plots_dir", plots_dir)
    import numpy as np

    from ride_opt.design.frame import frame_study as _frame_study
    from ride_opt.study.costs import frame_study_cost

    params = _truck(truck)
    with _ticker(progress, f"frame-study: {n} frequencies", frame_study_cost(n)):
        study = _frame_study(params, np.linspace(fmin_hz, fmax_hz, n))
    plots = []
    if plots_dir:
        from ride_opt.design.plots import plot_frame_study

        for road_name in ("smooth_highway", "gravel"):
            plots.append(plot_frame_study(study, os.path.join(plots_dir, f"frame_study_{road_name}.png"), road_name))
    return FrameResult(f0_hz=study.f0_hz, rows=study.rows, plots=plots, study=study)


def calibrate(truck: str | os.PathLike[str] = "baseline_rear_cab", targets: str | None = None, write: bool = False,
              progress: Progress | None = None) -> CalibrationReport:
    """Fit the parameters the thesis does not give (tyres, fifth wheel, frames) to Table 4.1 and Table 3.5.

    Parameters
    ----------
    truck : str or path
        A truck name or ``.toml`` file.
    targets : str, optional
        Targets file (``.toml`` or a name in ``problems/targets``; default Table 4.1 and Table 3.5).
    write : bool
        Write the fitted values into the truck file (comments kept): only a file of yours given by its
        path; a shipped truck is refused (copy it first).
    progress : Progress, optional

    Returns
    -------
    CalibrationReport
    """
    from ride_opt.params import load_truck as _load
    from ride_opt.params import truck_file
    from ride_opt.results import CalibrationReport

    if not isinstance(truck, (str, os.PathLike)):
        raise ParameterError("truck", truck, "a truck name or a .toml path")
    truck = os.fspath(truck)
    checks.input_path("truck", truck)
    _load(truck)  # validate before the fit
    from ride_opt.analysis.calibration import calibrate as _calibrate
    from ride_opt.analysis.calibration import user_truck_file, write_calibration
    from ride_opt.study.costs import CALIBRATE_S

    if write:
        checks.output_file("write", user_truck_file(truck, "truck"))
    if targets is not None:
        checks.input_path("targets", targets)
    with _ticker(progress, f"calibrate: least-squares fit of {truck}", CALIBRATE_S):
        result = _calibrate(truck, targets=targets)
    written = ""
    if write:
        write_calibration(result, truck_file(truck))
        written = str(truck_file(truck))
    return CalibrationReport(truck=truck, values=result.values, status=result.status, cost=result.cost,
                             written=written, calibration=result)


#: units of the recorded outputs of the bump traverse (ride_opt.analysis.simulate.RECORDED)
BUMP_UNITS = {"seat_accel": "m/s²", "seat_fore_aft_accel": "m/s²", "seat_mount_accel": "m/s²", "seat_stroke": "m",
              "cab_front_stroke": "m", "cab_rear_stroke": "m", "seat_stroke_rate": "m/s"}
BUMP_HEIGHT_M, BUMP_LENGTH_M = 0.01, 0.5


def bump_reference_values(truck: TruckParameters, speed_mph: float, stiffen: bool) -> dict[str, Any]:
    """What the bump traverse is checked against (thesis §3.4.2, Table G.1, Table 3.5).

    Parameters
    ----------
    truck : TruckParameters
    speed_mph : float
    stiffen : bool
        Table G.1's stiffened model.

    Returns
    -------
    dict
        ``bump`` (height, length, passing frequency), ``model``, ``table_g_1``, ``frame_beaming_hz``,
        ``static_loads_N``.
    """
    from ride_opt.analysis import reference
    from ride_opt.analysis.validation_bump import TABLE_G_1, frame_beaming_hz, stiffened_model
    from ride_opt.units import mph

    model = stiffened_model(truck) if stiffen else truck
    v = mph(speed_mph)
    return {"bump": {"height_m": BUMP_HEIGHT_M, "length_m": BUMP_LENGTH_M,
                     "passing_frequency_hz": v / (2 * BUMP_LENGTH_M),  # half a wavelength 2 L
                     "note": "thesis §3.4.2: 26.8 Hz at 60 mph, above every rigid-body and wheel-hop mode (8-12 Hz)"},
            "model": "stiffened (Table G.1)" if stiffen else "nominal",
            "table_g_1": dict(TABLE_G_1) if stiffen else None,
            "frame_beaming_hz": frame_beaming_hz(model),
            "static_loads_N": {f"tyre_force_{k + 1}": x for k, x in enumerate(reference.TABLE_3_5_MATLAB[:5])},
            "static_loads_source": "Table 3.5 (Matlab column): the tyre forces' dynamic part is relative to these"}


def validate_bump(truck: Truck = "baseline_rear_cab", speed_mph: float = 60.0, stiffen: bool = True,
                  plots_dir: str | None = None, progress: Progress | None = None) -> BumpResult:
    """The 1 cm x 50 cm half-sine bump traverse of thesis §3.4.2 with the stiffened model of Table G.1.

    Parameters
    ----------
    truck : str, path or TruckParameters
    speed_mph : float
    stiffen : bool
        Table G.1's stiffened model (default) or the nominal one.
    plots_dir : str, optional
        Write the response figure (Fig. 3.4/3.5 style) and its reference run into this folder.
    progress : Progress, optional

    Returns
    -------
    BumpResult
    """
    from ride_opt.results import BumpResult

    _check_truck(truck)
    checks.speed_mph("speed_mph", speed_mph)
    checks.output_dir("plots_dir", plots_dir)
    from ride_opt.analysis.validation_bump import bump_reference, bump_run
    from ride_opt.study.costs import BUMP_REFERENCE_S, BUMP_RUN_S
    from ride_opt.units import mph

    params = _truck(truck)
    with _ticker(progress, "validate-bump: bump traverse" + (" and its reference" if plots_dir else ""),
                 BUMP_RUN_S + (BUMP_REFERENCE_S if plots_dir else 0.0)):
        sim = bump_run(params, speed_m_s=mph(speed_mph), stiffen=stiffen)
        peak = {k: float(abs(v).max()) for k, v in sim.outputs.items()}
        ref = bump_reference_values(params, speed_mph, stiffen)
        units = {k: BUMP_UNITS.get(k, "N" if k.startswith("tyre_force") else "") for k in peak}
        out: dict[str, Any] = {"peak": peak, "units": units, "reference": ref, "parameters": sim.parameters,
                               "wall_s": sim.wall_s}
        if plots_dir:
            from ride_opt.plotting.figures import bump_figure

            reference_run = bump_reference(params, speed_m_s=mph(speed_mph), stiffen=stiffen)
            out["reference_peak"] = reference_run.peaks()
            os.makedirs(plots_dir, exist_ok=True)
            model = "stiffened model, Table G.1" if stiffen else "nominal model"
            out["figure"] = bump_figure(os.path.join(plots_dir, "bump_validation.png"), sim, reference=reference_run,
                                        title=f"Half-sine bump, 1 cm x 50 cm at {speed_mph:g} mph ({model})")
    return BumpResult(speed_mph=speed_mph, stiffen=bool(stiffen), peak=peak, units=units, reference=ref, summary=out,
                      simulation=sim)


# ------------------------------------------------------------------------------------ sweeps, studies


def sweep(file: str | os.PathLike[str] | Mapping[str, Any], out_dir: str | os.PathLike[str], truck: str | None = None,
          workers: int | None = None, scheduler: str | None = None, retry_failed: bool = True, plots: bool = True,
          wait: bool = False, progress: bool = True) -> SweepResult:
    """Run a sweep file (ensembles over seeds, grids over designs, controllers, roads) in parallel.

    Every point's row is appended to ``out_dir/results.jsonl`` as it completes; a rerun into the same
    folder skips the finished points.  Writes results and summary tables (mean, std, 95 % t CI, n per
    group; change vs the baseline controller paired by seed), ``sweep_parameters.json`` and figures.

    Parameters
    ----------
    file : str, path or mapping
        A name in ``problems/sweeps``, a ``.toml`` file, or the sweep itself as a mapping (the keys of a
        sweep file: ``name``, ``duration_s``, ``metrics``, ``axes``...).
    out_dir : str or path
    truck : str, optional
        Run on this truck (name or ``.toml``) instead of the file's ``axes.truck``.
    workers : int, optional
        Local processes (default: all cores); ignored with ``scheduler``.
    scheduler : str, optional
        Dask scheduler address.
    retry_failed : bool
        Re-evaluate points whose stored row failed.
    plots : bool
        Write the PNG figures.
    wait : bool
        If another run is writing ``out_dir``, wait for it (default: refuse).
    progress : bool
        Progress lines on stderr.

    Returns
    -------
    SweepResult
        ``ok`` is False when a point failed or has no row.
    """
    from ride_opt.results import SweepResult
    from ride_opt.runtime import interrupts

    if not isinstance(file, Mapping):
        checks.input_path("file", os.fspath(file))
    checks.output_dir("out_dir", out_dir)
    checks.workers("workers", workers)
    if truck is not None:
        checks.input_path("truck", truck)
    # latched from here: an interrupt while the spec's trucks are built (CasADi) is not lost; the spec is
    # read (and bad input refused) before the sweep machinery is imported
    with interrupts.latched():
        spec = _sweep_spec(file if isinstance(file, Mapping) else os.fspath(file), truck)
        from ride_opt.sweep import run_sweep
        from ride_opt.sweep.runner import INTERRUPTS

        with interrupts.latched(cast("dict[int, Callable[[int], BaseException]]", INTERRUPTS)):
            interrupts.check()
            run = run_sweep(spec, os.fspath(out_dir), workers=workers, scheduler=scheduler, progress=progress,
                            retry_failed=retry_failed, plots=plots, wait=wait)
    return SweepResult(name=spec.name, baseline=spec.baseline, n_points=run.n_points, n_failed=run.n_failed,
                       n_missing=run.n_missing, ok=bool(run.ok), files=run.files, run=run)


def _sweep_spec(file: str | Mapping[str, Any], truck: str | None) -> Any:
    """The sweep spec, with ``truck`` replacing the file's truck axis."""
    import copy

    from ride_opt.files import read_input_text
    from ride_opt.params import parse_toml
    from ride_opt.sweep.spec import load_sweep, sweep_file, sweep_from_mapping

    if isinstance(file, Mapping):
        data = copy.deepcopy(dict(file))
        if truck is not None and isinstance(data.get("axes"), dict):
            data["axes"]["truck"] = [str(Path(truck).absolute()) if truck.endswith(".toml") else str(truck)]
        return sweep_from_mapping(data, source="<mapping>")
    if truck is None:
        return load_sweep(file)
    path = sweep_file(file)
    text = read_input_text(path, "sweep file")
    data = parse_toml(text, path)
    if isinstance(data.get("axes"), dict):   # a path typed on the command line is relative to the working directory
        data["axes"]["truck"] = [str(Path(truck).absolute()) if truck.endswith(".toml") else str(truck)]
    return sweep_from_mapping(data, source=str(path), base_dir=path.parent, text=text
                              + f"\n# ride-opt sweep --truck {truck}: axes.truck = [{str(truck)!r}]\n")


def parse_stages(stages: str | Sequence[str] | None, field: str = "stages") -> list[str] | None:
    """The stages of :func:`reproduce` (None: all); a comma-separated string or a sequence of names.

    Parameters
    ----------
    stages : str or sequence of str, optional
    field : str
        Name of the argument in the error message.

    Returns
    -------
    list of str or None
    """
    if stages is None:
        return None
    text = stages if isinstance(stages, str) else ",".join(stages)
    items = [s.strip() for s in text.split(",")]
    if not any(items):
        raise ParameterError(field, text, "a comma-separated list of stages: " + ", ".join(REPRODUCE_STAGES))
    for s in items:
        if s not in REPRODUCE_STAGES:
            raise ParameterError(field, text, f"known stages only ({s!r} is not one): " + ", ".join(REPRODUCE_STAGES))
    return list(dict.fromkeys(items))


def _warn(message: str) -> None:
    warnings.warn(message, stacklevel=3)


def reproduce(out_dir: str | os.PathLike[str], quick: bool = False, truck: str = "baseline_rear_cab",
              workers: int | None = None, stages: str | Sequence[str] | None = None, resume: bool = False,
              progress: Progress | bool = True, notify: Callable[[str], None] = _warn) -> ReproduceResult:
    """Run the thesis study into a folder: ``results.json``, ``report.md`` and ``figures/*.png``.

    Parameters
    ----------
    out_dir : str or path
    quick : bool
        Short version (fewer seeds, shorter runs).
    truck : str
        The rear-suspended baseline (name or ``.toml``) of the modes, static loads, ride, RLS, controller
        and rear-cab mount stages.
    workers : int, optional
        Processes of the simulation batches (default: all cores).
    stages : str or sequence of str, optional
        Subset of ``modes, static_loads, beaming, ride, design, rls, controllers, mpc`` (default all).
    resume : bool
        Finish the interrupted run in ``out_dir`` (its finished stages are not run again; the other
        arguments must be that run's).
    progress : Progress or bool
        The reporter (True: lines on stderr; False: only the final line).
    notify : callable
        Receives the one-line notice when ``out_dir`` holds an interrupted run that a new run overwrites.

    Returns
    -------
    ReproduceResult
        ``failures`` lists the parts that failed.

    Raises
    ------
    ride_opt.study.pipeline.ReproduceInterrupted
        Ctrl-C or SIGTERM ended the run (results.json then holds the finished stages).
    """
    from ride_opt.params import truck_file
    from ride_opt.results import ReproduceResult

    stage_list = parse_stages(stages)
    checks.workers("workers", workers)
    checks.input_path("truck", truck)
    checks.output_dir("out_dir", out_dir)
    out_dir = os.fspath(out_dir)
    params = _truck(truck)  # validate before any work starts
    from ride_opt.runtime import interrupts
    from ride_opt.study.pipeline import INTERRUPTS
    from ride_opt.study.pipeline import reproduce as _reproduce
    from ride_opt.study.resume import check_out_dir

    truck_path = str(truck_file(truck))
    with interrupts.latched(INTERRUPTS):  # SIGTERM as Ctrl-C from here, the run's own latch nested inside
        previous = check_out_dir(out_dir, resume, quick, stage_list, truck_path, params)
        if resume and previous is not None and not previous.partial:
            return ReproduceResult(out_dir=out_dir, results=previous.results, failures=[], figures=0,
                                   note=f"ride-opt reproduce: {previous.path} is a finished run; nothing to resume")
        if previous is not None and previous.partial and not resume:
            notify(f"ride-opt reproduce: {out_dir} holds an interrupted run ({len(previous.stages_done)} stage(s) "
                   f"finished); starting a new run over it (--resume finishes it instead)")
        interrupts.check()
        results = _reproduce(out_dir, quick=quick, workers=workers, stages=stage_list, truck_file=truck_path,
                             progress=progress, resume=previous if resume else None)
    fig_dir = os.path.join(out_dir, "figures")
    return ReproduceResult(out_dir=out_dir, results=results, failures=list(results["meta"]["failures"]),
                           figures=len(os.listdir(fig_dir)) if os.path.isdir(fig_dir) else 0)


# --------------------------------------------------------------------------------------------- bench


def mpc_bench(problems: Sequence[str | os.PathLike[str]] | None = None, truck: Truck | None = None,
              quick: bool = False, figure: str | None = None, progress: Progress | None = None,
              bound: str = "auto") -> MPCBenchResult:
    """Closed-loop MPC benchmark problems and horizon sweeps (thesis §5.9, Table 5.4).

    Parameters
    ----------
    problems : sequence of str, optional
        MPC problems: names in ``problems/mpc`` or ``.toml`` files (default: all but the horizon sweeps
        and the ``preview_*`` problems).  A horizon-sweep file runs every MPC variant over its horizons.
    truck : str, path or TruckParameters, optional
        Truck whose seat-mount acceleration the ``truck`` preview source records.
    quick : bool
        Short runs (each problem's ``quick_duration_s``).
    figure : str, optional
        Horizon sweep: write comfort and time against N into this PNG.
    progress : Progress, optional
    bound : {"auto", "on", "off"}
        The clairvoyant row (:mod:`ride_opt.bench.clairvoyant`: the whole record's damping sequence
        solved offline with the true road, the bound no causal controller can beat) and every row's
        share of the achievable gain over passive; ``auto``: for records of at most 6000 control steps.

    Returns
    -------
    MPCBenchResult
    """
    if bound not in ("auto", "on", "off"):
        raise ParameterError("bound", bound, "one of auto, on, off")
    from ride_opt.bench.horizon import (
        is_horizon_sweep,
        load_horizon_sweep,
        plot_horizon_sweep,
        run_horizon_sweep,
        summarize_horizons,
    )
    from ride_opt.bench.mpc_suite import load_problem
    from ride_opt.results import MPCBenchResult
    from ride_opt.study.costs import horizon_sweep_units
    from ride_opt.study.stage_control import run_mpc_suite

    checks.output_file("figure", figure, suffix=".png")
    _check_truck(truck)
    if isinstance(problems, (str, os.PathLike)):
        problems = [problems]
    paths = [_problem("mpc", name, "problems") for name in problems] if problems else None
    sweeps = [p for p in paths or [] if is_horizon_sweep(p)]
    plain = [p for p in paths or [] if not is_horizon_sweep(p)]
    for path in plain:
        load_problem(path)  # type: ignore[no-untyped-call, unused-ignore]  # every problem validated before any run
    sweep_specs = [load_horizon_sweep(sp) for sp in sweeps]
    if figure and not sweeps:
        raise ParameterError("figure", figure, "only with a horizon-sweep --problem")
    params = _truck(truck) if truck is not None else None
    rows: list[Any] = []
    notes: list[str] = []
    summary: list[Any] = []
    if paths is None or plain:
        if progress is not None:
            progress.start("MPC suite")
        res = run_mpc_suite(plain or None, quick=quick, truck=params, progress=progress, bound=bound)
        if progress is not None:
            progress.done("MPC suite")
        rows += res.rows
        notes += res.notes
    for spec in sweep_specs:
        message: Callable[[str], None] | None = None
        if progress is not None:
            progress.start(f"horizon sweep {spec.name}")
            quiet_bar, progress.min_s = progress.min_s, float("inf")   # the sweep's own lines carry count and ETA
            message = counted_messages(progress, horizon_sweep_units(spec, quick))
        hs = run_horizon_sweep(spec, quick=quick, progress=message)
        if progress is not None:
            progress.min_s = quiet_bar
            progress.done(f"horizon sweep {spec.name}")
        rows += hs.rows
        notes += hs.notes
        summary += summarize_horizons(hs.rows)
    if figure and summary:
        notes.append(f"figure: {plot_horizon_sweep(summary, Path(figure))}")
    return MPCBenchResult(rows=rows, notes=notes, horizon_summary=summary)


def mpc_optimality(problems: int = 264, quick: bool = False,
                   progress: Callable[[str], None] | None = None) -> OptimalityCheckResult:
    """Global-optimality check of IPOPT's MPC solutions against an independent global search.

    Parameters
    ----------
    problems : int
        Number of sampled MPC problems, 1 to 5000 (soft-constraint steps are excluded).
    quick : bool
    progress : callable, optional
        Receives one message per finished run.

    Returns
    -------
    OptimalityCheckResult
    """
    from ride_opt.results import OptimalityCheckResult

    checks.number("problems", problems, 1, 5000)
    from ride_opt.bench.optimality import run_optimality

    res = run_optimality(n_problems=int(problems), quick=quick, progress=progress)
    return OptimalityCheckResult(problems=res.problems, gap_pct=res.gap_pct,
                                 share_within_0_1_pct=res.share_within_0_1_pct, check=res)


def bench_controllers(controllers: Sequence[str] | None = None, quick: bool = False, passes: int | None = None,
                      loop_duration_s: float | None = None, progress: Progress | None = None) -> ControllerBenchResult:
    """Time the seat controllers: per-step time (1-d.o.f. loop) and a 120 s full-truck loop (thesis Table 5.4).

    Parameters
    ----------
    controllers : sequence of str, optional
        Registry names (default: all installed).
    quick : bool
        5 s of per-step timing and a 12 s truck loop scaled to 120 s (labelled).
    passes : int, optional
        1-d.o.f. timing passes (default 3, quick 1).
    loop_duration_s : float, optional
        Full-truck loop length, s (default 120, quick 12).
    progress : Progress, optional

    Returns
    -------
    ControllerBenchResult
    """
    from ride_opt.control.registry import controller_names
    from ride_opt.results import ControllerBenchResult

    if isinstance(controllers, str):
        controllers = [controllers]
    for name in controllers or ():
        if name not in controller_names():
            raise ParameterError("controllers", name, "a registry name: " + ", ".join(controller_names()))
    if passes is not None:
        checks.number("passes", passes, 1, 100)
    if loop_duration_s is not None:
        checks.number("loop_duration_s", loop_duration_s, 3, 3600, "s")
    from ride_opt.bench.controller_timing import controller_rows, time_controllers
    from ride_opt.study.costs import bench_controller_units

    names_ = list(controllers) if controllers else None
    message: Callable[[str], None] | None = None
    if progress is not None:
        progress.min_s = float("inf")   # the per-controller messages carry the count and the ETA
        progress.start("bench controllers")
        units = bench_controller_units(controller_rows(names_), quick=quick, passes=passes,
                                       loop_duration_s=loop_duration_s)
        message = counted_messages(progress, units)
    res = time_controllers(names=names_, quick=quick, passes=passes, loop_duration_s=loop_duration_s,
                           progress=message)
    return ControllerBenchResult(rows=res.rows, machine=res.machine, settings=res.settings, notes=res.notes,
                                 timing=res)


def export_controller(variant: str, horizon: int, out_dir: str | os.PathLike[str], problem: str | None = None,
                      duration_s: float | None = None, build: bool = True) -> ExportReport:
    """Export a fast (SQP/QP) seat MPC as self-contained C with a ``step()`` API and a replay benchmark.

    Parameters
    ----------
    variant : str
        An MPC preset solved by SQP or QP (``ride-opt export-controller --help`` lists them).
    horizon : int
        MPC horizon, steps.
    out_dir : str or path
        New, empty, or a folder of an earlier export (listed in its manifest).
    problem : str, optional
        MPC problem (name in ``problems/mpc`` or ``.toml``; default ``gravel_40mph_n10``).
    duration_s : float, optional
        Recorded closed-loop run, s (default: the problem's quick duration).
    build : bool
        Compile the replay harness when a C compiler is found.

    Returns
    -------
    ExportReport
    """
    from ride_opt.bench.c_export import check_export_horizon
    from ride_opt.bench.c_export import export_controller as _export
    from ride_opt.results import ExportReport

    if variant not in export_variants():
        raise ParameterError("variant", variant, "one of " + ", ".join(export_variants()))
    check_export_horizon(horizon, "horizon")
    check_export_dir(out_dir, "out_dir")
    if duration_s is not None:
        checks.number("duration_s", duration_s, 0.0, limits.TIME_DURATION_S[1], "s", lo_open=True)
    path = None
    if problem is not None:
        from ride_opt.bench.mpc_suite import load_problem

        path = str(_problem("mpc", problem, "problem"))
        load_problem(path)  # type: ignore[no-untyped-call, unused-ignore]
    res = _export(variant, horizon, os.fspath(out_dir), problem=path, build=build, duration_s=duration_s)
    _write_manifest(out_dir, res)
    return ExportReport(out_dir=res.out_dir, variant=res.variant, horizon=res.horizon, files=list(res.files),
                        built=bool(res.built), build_note=res.build_note, export=res)


#: written into an export's folder with the names of the files the export wrote; a later export may replace only those
EXPORT_MANIFEST = ".ride_opt_export.json"


def export_variants() -> tuple[str, ...]:
    """The MPC presets that export to C: every preset not solved by IPOPT (``solver`` sqp or qp).

    Returns
    -------
    tuple of str
    """
    from ride_opt.control.mpc.presets import PRESETS

    return tuple(name for name, opts in PRESETS.items() if opts.get("solver") in ("sqp", "qp"))


def export_owned_files(out: str | os.PathLike[str], field: str = "out_dir") -> set[str] | None:
    """The files an earlier export wrote into ``out`` (its manifest), or None if ``out`` has no manifest.

    Parameters
    ----------
    out : str or path
    field : str
        Name of the argument in the error message.

    Returns
    -------
    set of str or None
    """
    from ride_opt.files import read_input_text

    path = Path(out) / EXPORT_MANIFEST
    if not path.exists():
        return None
    try:
        data = json.loads(read_input_text(path, f"{field} manifest {EXPORT_MANIFEST}"))
        files = data["files"]
        if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
            raise TypeError
    except (ValueError, KeyError, TypeError):
        raise ParameterError(field, str(out), f"a folder whose {EXPORT_MANIFEST} lists the files of an earlier "
                             "export (this one is damaged: remove it or choose another folder)") from None
    return set(files)


def check_export_dir(out: str | os.PathLike[str], field: str = "out_dir") -> None:
    """Refuse, before any work, an export folder holding files the export did not write.

    Parameters
    ----------
    out : str or path
    field : str
        Name of the argument in the error message.
    """
    checks.output_dir(field, out)
    p = Path(out)
    if not p.is_dir():
        return
    present = {f.name for f in p.iterdir()} - {EXPORT_MANIFEST}
    owned = export_owned_files(p, field) or set()
    foreign = sorted(present - owned)
    if foreign:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise ParameterError(field, str(out), f"a new or empty folder, or an earlier export's; this one "
                             f"holds files export-controller did not write ({shown})")


def _write_manifest(out: str | os.PathLike[str], res: Any) -> None:
    files = sorted(set(res.files) | ({"bench"} if res.built else set()) - {EXPORT_MANIFEST})
    (Path(out) / EXPORT_MANIFEST).write_text(json.dumps({"written_by": "ride-opt export-controller",
                                                         "variant": res.variant, "horizon": res.horizon,
                                                         "files": files}, indent=2) + "\n")


def names(kind: str) -> NamesResult:
    """The names an argument accepts: ``trucks``, ``roads``, ``controllers``, ``problems`` or ``sweeps``.

    Parameters
    ----------
    kind : str

    Returns
    -------
    NamesResult
    """
    from ride_opt.results import NamesResult

    if kind not in LIST_KINDS:
        raise ParameterError("kind", kind, "one of " + ", ".join(LIST_KINDS))
    return NamesResult(kind=kind, entries=_entries(kind), files=_road_file_entries() if kind == "roads" else [])


def _road_file_entries() -> list[dict[str, Any]]:
    """The measured road files of ``problems/roads`` (``road`` accepts their stems too)."""
    from ride_opt.excitation.road_files import MeasuredRoad, resolve_road, shipped_road_files

    out = []
    for name in shipped_road_files():
        r = resolve_road(name)
        assert isinstance(r, MeasuredRoad)  # a name of problems/roads resolves to its file
        out.append({"name": name, "description": r.describe(), "path": r.path, "iso_class": r.iso.iso_class})
    return out


def _files(kind: str) -> list[dict[str, Any]]:
    from ride_opt.params import PROBLEMS_DIR, read_toml

    out = []
    for path in sorted((PROBLEMS_DIR / kind).glob("*.toml")):
        data = read_toml(path)
        desc = data.get("description", "")
        out.append({"name": path.stem, "description": desc if isinstance(desc, str) else "", "path": str(path),
                    "study": data.get("study") if isinstance(data.get("study"), str) else None})
    return out


def _entries(kind: str) -> list[dict[str, Any]]:
    if kind == "roads":
        from ride_opt.excitation.psd import road_names, road_psd

        out: list[dict[str, Any]] = []
        for n in road_names():
            psd = road_psd(n)
            pars = ", ".join(f"{k} = {v:g}" for k, v in psd.parameters.items())
            law = "Wong, thesis Table 3.2" if psd.model == "wong" else "ISO 8608"
            out.append({"name": n, "description": f"{law}: {pars}", "model": psd.model,
                        "parameters": dict(psd.parameters)})
        return out
    if kind == "controllers":
        from ride_opt.control.registry import controller_entry, controller_names

        out = []
        for n in controller_names():
            e = controller_entry(n)
            out.append({"name": n, "description": e.description, "predictive": e.predictive,
                        "options": dict(e.options)})
        return out
    if kind == "problems":
        return ([dict(r, kind="mpc", used_by="mpc-bench --problem") for r in _files("mpc")]
                + [dict(r, kind="design", used_by="optimize-mounts/optimize-damping --duty-cycle"
                        if r.get("study") == "duty_cycle" else "optimize-mounts/optimize-damping --problem")
                   for r in _files("design")])
    if kind == "sweeps":
        return [dict(r, used_by="sweep FILE") for r in _files("sweeps")]
    return [dict(r, used_by="--truck") for r in _files("trucks")]

