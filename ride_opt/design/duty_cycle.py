"""Duty-cycle files (``problems/design/*.toml`` with ``study = "duty_cycle"``): weighted operating points.

A cab suspension is signed off over the whole duty cycle of the truck, not at the one
operating point of the thesis' design studies (ch. 4: smooth highway, 60 mph, laden).
A duty-cycle file lists weighted cases of (payload, road, speed, occupant)::

    name = "fleet"
    description = "..."
    study = "duty_cycle"
    truck = "baseline_rear_cab"      # optional; the truck the payloads are checked on when the file is loaded
                                     # without one (default baseline_rear_cab); the optimize commands check
                                     # them again on the truck they design (their --truck or default)
    metric = "total"                 # "total" (eq. 3.18) | "vertical" (Wk) | "longitudinal" (Wd)
    objective = "expected"           # "expected": weighted mean change % | "minimax": worst case change %
    max_worsening_pct = 0.0          # optional: no case worse than its baseline by more than this %
    single_point = "full_smooth_60"  # optional: the case of the single-point optimum (default: the first
                                     # case of the heaviest payload)

    [[cases]]
    name = "full_smooth_60"          # optional (default "<payload>/<road>/<speed> mph")
    payload = "full"                 # a preset (ride_opt.analysis.static.PAYLOAD_PRESETS) or a mass in kg
    road = "smooth_highway"          # ride_opt.excitation.psd.road_names()
    speed_mph = 60.0
    occupant_kg = 90.7               # optional (default the thesis' 200 lb driver)
    weight = 0.2                     # > 0; the weights are normalised by their sum

A payload given in kg is a :func:`ride_opt.params.block_payload` (CG 2.29 m behind the hitch,
Fig. G.17).  Every payload must lie in :data:`ride_opt.params.PAYLOAD_RANGE_KG` and keep the
truck within the US federal axle limits (:func:`ride_opt.analysis.static.check_axle_limits`,
23 CFR 658.17).  Every error is one line naming the file, the case and the field, before any work.
"""

import math
from dataclasses import dataclass
from pathlib import Path

from ride_opt import limits
from ride_opt import validation as val
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.params import (
    DRIVER_KG,
    OCCUPANT_RANGE_KG,
    PAYLOAD_RANGE_KG,
    Payload,
    TruckParameters,
    block_payload,
    load_truck,
    with_occupant,
    with_payload,
)

METRICS = ("total", "vertical", "longitudinal")
OBJECTIVES = ("expected", "minimax")
TOP_KEYS = ("name", "description", "study", "truck", "metric", "objective", "max_worsening_pct", "single_point",
            "cases")
CASE_KEYS = ("name", "payload", "road", "speed_mph", "occupant_kg", "weight")
MAX_CASES = 200
"""At most 200 cases: one value + gradient per case and IPOPT iteration (~8 ms each)."""


@dataclass(frozen=True)
class DutyCase:
    """One operating point of a duty cycle.

    Attributes
    ----------
    name : str
    payload : Payload
        ``payload.name`` is the preset, ``""`` for a mass given in kg.
    road : str
        A road of :func:`ride_opt.excitation.psd.road_names`.
    speed_mph : float
    occupant_kg : float
        Seat occupant (:func:`ride_opt.params.with_occupant`).
    weight : float
        Normalised weight (the weights of a duty cycle sum to 1).
    """

    name: str
    payload: Payload
    road: str
    speed_mph: float
    occupant_kg: float
    weight: float

    @property
    def payload_label(self) -> "str | float":
        """The preset name, or the mass in kg (the JSON ``payload`` field)."""
        return self.payload.name or self.payload.mass_kg

    def truck(self, base: TruckParameters) -> TruckParameters:
        """``base`` carrying this case's payload and occupant."""
        return with_occupant(with_payload(base, self.payload), self.occupant_kg)

    def fields(self) -> dict:
        """The case fields of the JSON output (``payload`` is the preset name or kg)."""
        return {"name": self.name, "payload": self.payload_label, "payload_kg": self.payload.mass_kg,
                "road": self.road, "speed_mph": self.speed_mph, "occupant_kg": self.occupant_kg,
                "weight": self.weight}


@dataclass(frozen=True)
class DutyCycle:
    """A validated duty cycle (see the module docstring).

    Attributes
    ----------
    cases : tuple of DutyCase
    metric : {"total", "vertical", "longitudinal"}
    objective : {"expected", "minimax"}
    max_worsening_pct : float or None
    single_point : str
        The name of the case the single-point optimum is computed at.
    """

    name: str
    cases: tuple
    metric: str = "total"
    objective: str = "expected"
    max_worsening_pct: "float | None" = None
    single_point: str = ""
    description: str = ""
    source: str = ""
    truck_name: str = "baseline_rear_cab"

    @property
    def single_point_case(self) -> DutyCase:
        """The case of the single-point optimum."""
        return next(c for c in self.cases if c.name == self.single_point)

    def replace_weights(self, weights: "list[float]") -> "DutyCycle":
        """A copy with other (positive, normalised again) weights, e.g. for studies of the weighting."""
        w = [val.positive(f"weights[{k}]", x) for k, x in enumerate(weights)]
        if len(w) != len(self.cases):
            raise ParameterError("weights", len(w), f"{len(self.cases)} weights, one per case")
        tot = sum(w)
        cases = tuple(DutyCase(c.name, c.payload, c.road, c.speed_mph, c.occupant_kg, x / tot)
                      for c, x in zip(self.cases, w))
        return DutyCycle(self.name, cases, self.metric, self.objective, self.max_worsening_pct, self.single_point,
                         self.description, self.source, self.truck_name)

    def to_dict(self) -> dict:
        """The cycle as plain data (JSON; written next to every result)."""
        return {"name": self.name, "metric": self.metric, "objective": self.objective,
                "max_worsening_pct": self.max_worsening_pct, "single_point": self.single_point,
                "description": self.description, "source": self.source, "truck": self.truck_name,
                "cases": [{**c.fields(), "payload_detail": c.payload.to_dict()} for c in self.cases]}


def _payload(field: str, raw: object, truck: TruckParameters) -> Payload:
    """A case's payload: a preset name or a mass in kg, within the model's range and the axle limits."""
    from ride_opt.analysis.static import (
        PAYLOAD_PRESETS,
        check_axle_limits,
        payload_preset,
    )

    if isinstance(raw, str):
        if raw not in PAYLOAD_PRESETS:
            raise ParameterError(field, raw, "a payload preset (" + ", ".join(PAYLOAD_PRESETS) + ") or a mass in kg")
        payload = payload_preset(raw, truck)
    elif isinstance(raw, bool) or not isinstance(raw, (int, float)) or not math.isfinite(raw):
        raise ParameterError(field, raw, "a payload preset (" + ", ".join(PAYLOAD_PRESETS) + ") or a mass in kg")
    else:
        lo, hi = PAYLOAD_RANGE_KG
        if not lo <= raw <= hi:
            raise ParameterError(field, raw, f"a payload in the model's valid range [{lo:g}, {hi:g}] kg")
        payload = block_payload(float(raw))
    check = check_axle_limits(with_payload(truck, payload))
    if not check.ok:
        raise ParameterError(field, raw, f"a payload within the US federal axle limits (23 CFR 658.17) of truck "
                                         f"{truck.name!r}: {check.message()}")
    return payload


def parse_duty_cycle(data: dict, source: str = "<mapping>", truck: "TruckParameters | None" = None,
                     base_dir: "Path | None" = None) -> DutyCycle:
    """Validate a parsed duty-cycle mapping (strict keys, ranges) and return a :class:`DutyCycle`.

    Parameters
    ----------
    data : dict
        The parsed TOML.
    source : str
        The file name, the first word of every error.
    truck : TruckParameters, optional
        The truck the payloads are checked on; default the file's ``truck`` (or ``baseline_rear_cab``).
    base_dir : Path, optional
        Folder a relative ``truck`` path is relative to.

    Returns
    -------
    DutyCycle

    Raises
    ------
    ProblemFileError, ParameterError
        One line naming the file, the case and the field.
    """
    from ride_opt.excitation.psd import road_names
    from ride_opt.files import resolve_relative

    val.check_table(source, "", data, TOP_KEYS, required=("cases",))
    if data.get("study", "duty_cycle") != "duty_cycle":
        raise ParameterError(f"{source}: study", data.get("study"), "'duty_cycle'")
    for key in ("name", "description", "truck", "single_point"):
        if key in data and not isinstance(data[key], str):
            raise ParameterError(f"{source}: {key}", data[key], "a string")
    truck_name = data.get("truck", "baseline_rear_cab")
    if truck is None:
        truck = load_truck(resolve_relative(truck_name, base_dir))
    metric = val.one_of(f"{source}: metric", data.get("metric", "total"), METRICS)
    objective = val.one_of(f"{source}: objective", data.get("objective", "expected"), OBJECTIVES)
    worse = None
    if "max_worsening_pct" in data:
        worse = val.in_range(f"{source}: max_worsening_pct", data["max_worsening_pct"], 0.0, 100.0, "%")
    raw_cases = data["cases"]
    if not isinstance(raw_cases, list) or not raw_cases:
        raise ParameterError(f"{source}: cases", raw_cases if isinstance(raw_cases, list) else type(raw_cases).__name__,
                             "a non-empty list of [[cases]] tables (payload, road, speed_mph, weight)")
    if len(raw_cases) > MAX_CASES:
        raise ParameterError(f"{source}: cases", f"{len(raw_cases)} cases", f"at most {MAX_CASES} cases")
    cases, weights, names = [], [], set()
    for k, raw in enumerate(raw_cases):
        where = f"cases[{k}]"
        if not isinstance(raw, dict):
            raise ProblemFileError(f"{source}: {where} must be a table, got {type(raw).__name__}")
        label = raw.get("name") if isinstance(raw.get("name"), str) else None
        at = f"{source}: {where}" + (f" ({label})" if label else "")
        try:
            val.check_table(at, "", raw, CASE_KEYS, required=("payload", "road", "speed_mph", "weight"))
        except ProblemFileError as exc:
            raise ProblemFileError(str(exc).replace("the top level", "the case")) from None
        if "name" in raw and not isinstance(raw["name"], str):
            raise ParameterError(f"{at}.name", raw["name"], "a string")
        payload = _payload(f"{at}.payload", raw["payload"], truck)
        road = val.one_of(f"{at}.road", raw["road"], road_names())
        speed = val.in_range(f"{at}.speed_mph", raw["speed_mph"], *limits.SPEED_MPH, "mph")
        occ = val.in_range(f"{at}.occupant_kg", raw.get("occupant_kg", DRIVER_KG), *OCCUPANT_RANGE_KG, "kg")
        w = raw["weight"]
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w <= 0:
            raise ParameterError(f"{at}.weight", w, "a weight > 0 (the weights are normalised by their sum)")
        name = label or f"{payload.label}/{road}/{speed:g} mph"
        if name in names:
            raise ParameterError(f"{at}.name", name, "a name no other case has")
        names.add(name)
        cases.append((name, payload, road, speed, occ))
        weights.append(float(w))
    total = sum(weights)
    if not (math.isfinite(total) and total > 0):
        raise ParameterError(f"{source}: cases.weight", total, "weights summing to a positive, finite number")
    dc = tuple(DutyCase(n, p, r, s, o, w / total) for (n, p, r, s, o), w in zip(cases, weights))
    heaviest = max(c.payload.mass_kg for c in dc)
    single = data.get("single_point", next(c.name for c in dc if c.payload.mass_kg == heaviest))
    if single not in names:
        raise ParameterError(f"{source}: single_point", single, "the name of a case: " + ", ".join(sorted(names)))
    return DutyCycle(str(data.get("name", Path(source).stem)), dc, metric, objective, worse, single,
                     str(data.get("description", "")), source, truck_name)


def duty_cycle_file(name_or_path: "str | Path") -> Path:
    """Resolve a duty-cycle name in ``problems/design`` or a path to a ``.toml`` file."""
    from ride_opt.design.problem import DESIGN_DIR

    p = Path(name_or_path)
    if p.suffix == ".toml":
        if not p.exists():
            raise ProblemFileError(f"duty cycle file {str(p)!r} does not exist")
        return p
    cand = DESIGN_DIR / f"{name_or_path}.toml"
    if cand.exists():
        return cand
    raise ProblemFileError(f"duty cycle {name_or_path!r} is neither a .toml file nor a name in problems/design "
                           f"(shipped: {', '.join(duty_cycle_names())})")


def duty_cycle_names() -> "list[str]":
    """Names of the shipped duty cycles (``problems/design`` files with ``study = "duty_cycle"``)."""
    from ride_opt.design.problem import DESIGN_DIR
    from ride_opt.params import read_toml

    return sorted(p.stem for p in DESIGN_DIR.glob("*.toml") if read_toml(p).get("study") == "duty_cycle")


def load_duty_cycle(name_or_path: "str | Path", truck: "TruckParameters | None" = None) -> DutyCycle:
    """Load and validate a duty-cycle file (a name in ``problems/design`` or a path).

    Parameters
    ----------
    name_or_path : str or Path
    truck : TruckParameters, optional
        The truck the payloads are checked on (default the file's ``truck``).

    Returns
    -------
    DutyCycle
    """
    from ride_opt.params import read_toml

    path = duty_cycle_file(name_or_path)
    try:
        return parse_duty_cycle(read_toml(path, "duty cycle file"), str(path.name), truck, base_dir=path.parent)
    except ParameterError as exc:
        if exc.field.startswith(f"{path.name}"):
            raise
        raise ParameterError(f"{path.name}: {exc.field}", exc.value, exc.allowed) from None
