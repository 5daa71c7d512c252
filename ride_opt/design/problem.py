"""Design problem files (``problems/design/*.toml``), validated strictly in one pass.

Format::

    name = "rear_cab_mounts"
    description = "..."
    study = "mounts"                 # "mounts" | "damping" | "frame" | "duty_cycle" (ride_opt.design.duty_cycle)
    truck = "baseline_rear_cab"      # a name in problems/trucks or a path

    [objective]
    road = "smooth_highway"          # road_names(), a problems/roads name or a .csv/.crg file (road_files)
    speed_mph = 60.0                 # optional: default the thesis speed of the road

    [mounts]                         # study = "mounts"; positions m from the tractor CG, + ahead
    cab = "rear"                     # "rear" | "full"
    front_mount_m = [-0.5, 3.285]
    rear_mount_m = [-2.9, 1.5]
    min_spacing_m = 1.0
    min_cab_lever_m = 0.3
    n_starts = 5
    grid = 41                        # 0: no grid map

    [damping]                        # study = "damping"
    c_range_N_s_per_m = [2000.0, 30000.0]
    n = 9
    method = "time"                  # "frequency" | "time"
    seeds = [0, 1, 2]
    duration_s = 60.0

    [frame]                          # study = "frame"
    frequencies_hz = [6.0, 14.0]
    n = 17
    variants = ["stiffness", "plates", "channels"]

Unknown keys, wrong types, bounds in the wrong order and mount positions off the frame
raise :class:`ride_opt.errors.ProblemFileError` / :class:`ride_opt.errors.ParameterError`
naming the field, the value and what is allowed.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ride_opt import limits
from ride_opt import validation as val
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.excitation.road_files import check_road_for_run, road_reference
from ride_opt.files import resolve_relative
from ride_opt.params import PROBLEMS_DIR, TruckParameters, load_truck, read_toml
from ride_opt.units import MPH

if TYPE_CHECKING:
    from ride_opt.design.damping import DampingStudy
    from ride_opt.design.frame import FrameStudy
    from ride_opt.design.mounts import MountStudy
    from ride_opt.runtime.progress import Progress

DESIGN_DIR = PROBLEMS_DIR / "design"
STUDIES = ("mounts", "damping", "frame", "duty_cycle")
SECTION_KEYS = {
    "objective": {"road", "speed_mph"},
    "mounts": {"cab", "front_mount_m", "rear_mount_m", "min_spacing_m", "min_cab_lever_m", "n_starts", "grid"},
    "damping": {"c_range_N_s_per_m", "n", "method", "seeds", "duration_s"},
    "frame": {"frequencies_hz", "n", "variants"},
}
TOP_KEYS = {"name", "description", "study", "truck", "objective", "mounts", "damping", "frame"}


@dataclass
class DesignProblem:
    """A validated design problem (see the module docstring for the file format)."""

    name: str
    study: str
    truck: TruckParameters
    road: str
    speed_m_s: float | None = None   # None: the thesis speed of the road
    settings: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = ""

    def to_dict(self) -> dict:
        settings = {k: (v.to_dict() if hasattr(v, "to_dict") else v) for k, v in self.settings.items()}
        return {"name": self.name, "study": self.study, "truck": self.truck.name, "road": self.road,
                "speed_m_s": self.speed_m_s, "settings": settings, "description": self.description,
                "source": self.source}


def _pair(field_name, value, unit):
    if (not isinstance(value, list) or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise ParameterError(field_name, value, f"[lower, upper] in {unit}")
    lo, hi = float(value[0]), float(value[1])
    if not lo < hi:
        raise ParameterError(field_name, value, f"[lower, upper] with lower < upper, {unit}")
    return lo, hi


def _bounded_int(field_name, value, lo, hi):
    """An integer in ``[lo, hi]`` (the upper bounds are those of :mod:`ride_opt.limits`)."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        shown = f"an integer of {len(str(value))} digits" if isinstance(value, int) and len(str(value)) > 30 else value
        raise ParameterError(field_name, shown, f"an integer in [{lo}, {hi}]")
    return value



def parse_design_problem(data: "dict[str, Any]", source: str = "<mapping>", base_dir: "Path | None" = None) -> "DesignProblem":
    """Validate a parsed design-problem mapping and return a :class:`DesignProblem`.

    A relative ``truck = "../trucks/x.toml"`` is a path relative to ``base_dir`` (the folder of the
    design file), never to the working directory.
    """
    if isinstance(data, dict) and data.get("study") == "duty_cycle":   # weighted cases: ride_opt.design.duty_cycle
        from ride_opt.design.duty_cycle import parse_duty_cycle

        dc = parse_duty_cycle(data, source, base_dir=base_dir)
        return DesignProblem(dc.name, "duty_cycle", load_truck(resolve_relative(dc.truck_name, base_dir)),
                             dc.cases[0].road, None, {"duty_cycle": dc}, dc.description, source)
    val.check_table(source, "", data, TOP_KEYS)
    study = val.one_of("study", data.get("study"), STUDIES)
    assert study is not None   # one of STUDIES
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ParameterError(key, data[key], "a string")
    if "truck" in data and not isinstance(data["truck"], str):
        raise ParameterError("truck", data["truck"], "a truck name (problems/trucks) or a .toml path")
    for sec in ("objective", "mounts", "damping", "frame"):
        if sec in data:
            val.check_table(source, sec, data[sec], SECTION_KEYS[sec])
    for sec in ("mounts", "damping", "frame"):
        if sec in data and sec != study:
            raise ProblemFileError(f"{source}: table [{sec}] does not belong to study = {study!r} (use [{study}])")
    truck = load_truck(resolve_relative(data.get("truck", "baseline_rear_cab" if study != "damping" else "full_cab"),
                                        base_dir))
    obj = data.get("objective", {})
    road = road_reference(obj.get("road", "smooth_highway"), "objective.road", base_dir)
    speed = None
    if "speed_mph" in obj:
        speed = val.in_range("objective.speed_mph", obj["speed_mph"], 1.0, 100.0, "mph") * MPH
    from ride_opt.design.objective import default_speed

    check_road_for_run(road, default_speed(road) if speed is None else speed, field="objective.road")
    sec = data.get(study, {})
    settings: dict[str, Any] = {}
    if study == "mounts":
        from ride_opt.design.mounts import MountBounds, check_bounds, default_bounds, mount_spaces

        settings["cab"] = val.one_of("mounts.cab", sec.get("cab", "rear"), ("rear", "full"))
        d = default_bounds(truck)
        front = _pair("mounts.front_mount_m", sec["front_mount_m"], "m") if "front_mount_m" in sec else d.front_m
        rear = _pair("mounts.rear_mount_m", sec["rear_mount_m"], "m") if "rear_mount_m" in sec else d.rear_m
        lo_frame, hi_frame = truck.x_cg_tractor - truck.L_t, truck.x_cg_tractor
        for name, (lo, hi) in (("mounts.front_mount_m", front), ("mounts.rear_mount_m", rear)):
            if lo < lo_frame or hi > hi_frame:
                raise ParameterError(name, [lo, hi], f"positions on the tractor frame: {lo_frame:.3f} <= x <= "
                                                     f"{hi_frame:.3f} m from the tractor CG (positive ahead)")
        spacing = val.positive("mounts.min_spacing_m", sec.get("min_spacing_m", d.min_spacing_m), "m")
        lever = val.non_negative("mounts.min_cab_lever_m", sec.get("min_cab_lever_m", d.min_cab_lever_m), "m")
        try:
            settings["bounds"] = check_bounds(truck, MountBounds(front, rear, spacing, lever))
            mount_spaces(truck, settings["cab"], settings["bounds"])   # a feasible design exists, before any work
        except ParameterError as exc:  # named by the file's key, not the library's
            raise ParameterError(exc.field.replace("bounds", "mounts", 1), exc.value, exc.allowed) from None
        settings["n_starts"] = _bounded_int("mounts.n_starts", sec.get("n_starts", 5), 1, limits.STARTS)
        settings["grid"] = _bounded_int("mounts.grid", sec.get("grid", 0), 0, limits.GRID)
        if settings["grid"] == 1:
            raise ParameterError("mounts.grid", 1, f"0 (no grid map) or an integer in [2, {limits.GRID}]")
    elif study == "damping":
        settings["c_range_N_s_per_m"] = _pair("damping.c_range_N_s_per_m", sec.get("c_range_N_s_per_m", [2000.0, 30000.0]),
                                              "N s/m")
        if settings["c_range_N_s_per_m"][0] < 0:
            raise ParameterError("damping.c_range_N_s_per_m", list(settings["c_range_N_s_per_m"]), "damping >= 0 N s/m")
        settings["n"] = _bounded_int("damping.n", sec.get("n", 9), 2, limits.GRID)
        settings["method"] = val.one_of("damping.method", sec.get("method", "time" if road == "gravel" else "frequency"),
                                        ("frequency", "time"))
        seeds = sec.get("seeds", [0, 1, 2])
        if not isinstance(seeds, list) or not seeds or len(seeds) > limits.SEEDS:
            raise ParameterError("damping.seeds", seeds if isinstance(seeds, list) and len(seeds) < 10 else
                                 type(seeds).__name__, f"a list of 1 to {limits.SEEDS} integers >= 0")
        settings["seeds"] = [_bounded_int("damping.seeds", s, 0, 2**63 - 1) for s in seeds]
        settings["duration_s"] = val.in_range("damping.duration_s", sec.get("duration_s", 60.0), 5.0, 600.0, "s")
        if settings["method"] == "time":
            check_road_for_run(road, default_speed(road) if speed is None else speed, settings["duration_s"],
                               float(truck.axle_positions[-1]), field="objective.road")
            total = settings["n"] ** 2 * len(seeds) * settings["duration_s"]
            if total > limits.DAMPING_SIMULATED_S:
                raise ParameterError("damping.n", settings["n"], f"a map of at most {limits.DAMPING_SIMULATED_S:g} s "
                                     f"of simulated time (n^2 x seeds x duration_s = {total:.3g} s)")
    else:
        settings["frequencies_hz"] = _pair("frame.frequencies_hz", sec.get("frequencies_hz", [6.0, 14.0]), "Hz")
        if settings["frequencies_hz"][0] <= 0:
            raise ParameterError("frame.frequencies_hz", list(settings["frequencies_hz"]), "frequencies > 0 Hz")
        settings["n"] = _bounded_int("frame.n", sec.get("n", 17), 2, limits.FRAME_FREQUENCIES)
        from ride_opt.design.frame import VARIANTS

        variants = sec.get("variants", list(VARIANTS))
        if not isinstance(variants, list) or not variants:
            raise ParameterError("frame.variants", variants, "a non-empty list of " + ", ".join(VARIANTS))
        settings["variants"] = [val.one_of("frame.variants", v, VARIANTS) for v in variants]
    return DesignProblem(str(data.get("name", Path(source).stem)), study, truck, road, speed, settings,
                         str(data.get("description", "")), source)


def design_problem_file(name_or_path: "str | Path") -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml":
        return p
    cand = DESIGN_DIR / f"{name_or_path}.toml"
    if cand.exists():
        return cand
    known = sorted(x.stem for x in DESIGN_DIR.glob("*.toml"))
    raise ProblemFileError(f"design problem {name_or_path!r} is neither a .toml file nor a known problem "
                           f"({', '.join(known)})")


def load_design_problem(name_or_path: "str | Path") -> "DesignProblem":
    """Load and validate a design problem file (a name in ``problems/design`` or a path)."""
    path = design_problem_file(name_or_path)
    try:
        return parse_design_problem(read_toml(path, "design problem file"), str(path), base_dir=path.parent)
    except ParameterError as exc:  # the file and its key
        if exc.field.startswith(f"{path.name}: "):
            raise
        raise ParameterError(f"{path.name}: {exc.field}", exc.value, exc.allowed) from None


def run_design_problem(problem: "DesignProblem", workers: "int | None" = None, progress: "Progress | None" = None
                       ) -> "MountStudy | DampingStudy | FrameStudy":
    """Run the study a :class:`DesignProblem` describes and return its result object.

    ``workers`` and ``progress`` go to the time-method damping map (the other studies run in this process).
    A duty cycle (``study = "duty_cycle"``) is run by the optimize commands' ``--duty-cycle``.
    """
    if problem.study == "duty_cycle":
        raise ParameterError("study", "duty_cycle", "a mounts, damping or frame problem: run a duty cycle with "
                             "'ride-opt optimize-mounts --duty-cycle' (or optimize-damping)")
    if problem.study == "mounts":
        from ride_opt.design.mounts import optimize_mounts

        s = problem.settings
        return optimize_mounts(s["cab"], problem.truck, problem.road, problem.speed_m_s, s["bounds"],
                               s["grid"] or None, n_starts=s["n_starts"])
    if problem.study == "damping":
        from ride_opt.design.damping import damping_study

        s = problem.settings
        return damping_study(problem.truck, problem.road, s["method"], s["n"], s["c_range_N_s_per_m"], s["seeds"],
                             s["duration_s"], problem.speed_m_s, workers=workers, progress=progress)
    import numpy as np

    from ride_opt.design.frame import frame_study

    s = problem.settings
    f_lo, f_hi = s["frequencies_hz"]
    return frame_study(problem.truck, np.linspace(f_lo, f_hi, s["n"]), s["variants"], (problem.road,))
