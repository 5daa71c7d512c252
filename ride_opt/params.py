"""Truck parameters: one frozen dataclass, loaded and validated from TOML problem files.

Every numeric parameter of the 15-d.o.f. model is a field of :class:`TruckParameters`
and an entry of the CasADi parameter vector ``p`` (in :data:`PARAMETER_NAMES` order),
so every design variable is differentiable.  Symbols follow the thesis (Tables
A.1-A.5); units are SI and listed in :data:`PARAMETER_INFO`.

Problem files (``problems/trucks/*.toml``) have one table per thesis table::

    [geometry]    Table A.1   lengths, m
    [inertia]     Table A.2   masses kg, inertias kg m^2
    [suspension]  Table A.3   axle springs N/m, dampers N s/m, engine mounts
    [seat]        Table A.4
    [cab]         Table A.5   cab springs and dampers (one column of the table)
    [calibrated]  not in the thesis: tyres, fifth wheel, frame EIs (see ride_opt.analysis.calibration)

A calibrated entry may be a plain number or an inline table
``{ value = ..., lower = ..., upper = ..., method = "..." }`` recording its bounds and
how it was obtained.  Unknown or missing keys, non-positive masses, stiffnesses or
lengths and a cab mount off the tractor frame raise
:class:`ride_opt.errors.ParameterError` / :class:`ride_opt.errors.ProblemFileError`
naming the field, the value and what is allowed.
"""

import dataclasses
import math
import os
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.files import read_input_text

if TYPE_CHECKING:   # numpy and the seat model only when used: the command line imports this module for its flags
    import numpy as np

    from ride_opt.models.seat import SeatParameters

# name: (table, unit, sign, description)   sign: "positive", "nonneg" or "any"
PARAMETER_INFO = {
    # Table A.1 - dimensions
    "a": ("geometry", "m", "positive", "1st tractor axle to tractor CG"),
    "b": ("geometry", "m", "positive", "2nd tractor axle to tractor CG"),
    "d": ("geometry", "m", "positive", "3rd tractor axle to tractor CG"),
    "e": ("geometry", "m", "positive", "1st trailer axle behind trailer CG"),
    "f": ("geometry", "m", "positive", "2nd trailer axle behind trailer CG"),
    "j": ("geometry", "m", "positive", "tractor CG to fifth wheel"),
    "l": ("geometry", "m", "positive", "fifth wheel to trailer CG"),
    "u": ("geometry", "m", "any", "front cab mount ahead of tractor CG (on the frame)"),
    "h": ("geometry", "m", "any", "engine mount ahead of tractor CG (DESIGN: eq. B.4's b is h)"),
    "i": ("geometry", "m", "any", "rear cab mount behind tractor CG (on the frame)"),
    "n": ("geometry", "m", "any", "height of tractor CG above the fifth wheel (not used in the vertical model)"),
    "p_height": ("geometry", "m", "any", "height of trailer CG above tractor CG (not used in the vertical model)"),
    "q": ("geometry", "m", "any", "front cab mount ahead of cab CG (on the cab)"),
    "r": ("geometry", "m", "any", "rear cab mount behind cab CG (on the cab)"),
    "s": ("geometry", "m", "any", "seat mount behind cab CG"),
    "w": ("geometry", "m", "any", "cab CG ahead of tractor CG"),
    "y": ("geometry", "m", "any", "tractor CG to seat mount (informational)"),
    "ds": ("geometry", "m", "nonneg", "height of driver seat above cab CG (fore-aft lever arm)"),
    "b_a1": ("geometry", "m", "positive", "front end of tractor frame to axle 1"),
    "L_t": ("geometry", "m", "positive", "length of tractor frame"),
    "L_tr": ("geometry", "m", "positive", "length of trailer frame"),
    "r_tire": ("geometry", "m", "positive", "nominal tyre radius (informational)"),
    # Table A.2 - inertia
    "m_t": ("inertia", "kg", "positive", "tractor frame mass (with bolted components)"),
    "I_t": ("inertia", "kg m^2", "positive", "tractor frame pitch inertia"),
    "m_tr": ("inertia", "kg", "positive", "trailer mass"),
    "I_tr": ("inertia", "kg m^2", "positive", "trailer pitch inertia"),
    "m_load": ("inertia", "kg", "nonneg", "trailer load mass"),
    "m_c": ("inertia", "kg", "positive", "cab mass"),
    "I_c": ("inertia", "kg m^2", "positive", "cab pitch inertia I_yy"),
    "m_s": ("inertia", "kg", "positive", "seat + 200 lb driver"),
    "m_e": ("inertia", "kg", "positive", "engine mass"),
    "m_1": ("inertia", "kg", "positive", "steer axle with tyres"),
    "m_2": ("inertia", "kg", "positive", "1st drive axle with tyres"),
    "m_3": ("inertia", "kg", "positive", "2nd drive axle with tyres"),
    "m_4": ("inertia", "kg", "positive", "1st trailer axle with tyres"),
    "m_5": ("inertia", "kg", "positive", "2nd trailer axle with tyres"),
    # Table A.3 - vehicle suspension
    "k_1": ("suspension", "N/m", "positive", "1st tractor axle spring"),
    "k_2": ("suspension", "N/m", "positive", "2nd tractor axle spring"),
    "k_3": ("suspension", "N/m", "positive", "3rd tractor axle spring"),
    "k_4": ("suspension", "N/m", "positive", "1st trailer axle spring"),
    "k_5": ("suspension", "N/m", "positive", "2nd trailer axle spring"),
    "c_1": ("suspension", "N s/m", "nonneg", "1st tractor axle damper"),
    "c_2": ("suspension", "N s/m", "nonneg", "2nd tractor axle damper"),
    "c_3": ("suspension", "N s/m", "nonneg", "3rd tractor axle damper"),
    "c_4": ("suspension", "N s/m", "nonneg", "1st trailer axle damper"),
    "c_5": ("suspension", "N s/m", "nonneg", "2nd trailer axle damper"),
    "k_e": ("suspension", "N/m", "positive", "engine mounts, combined"),
    "c_e": ("suspension", "N s/m", "nonneg", "engine mounts, combined"),
    # Table A.4 - seat
    "k_s": ("seat", "N/m", "positive", "seat spring"),
    "c_s": ("seat", "N s/m", "nonneg", "seat (passive) damper"),
    # Table A.5 - cab
    "k_cf": ("cab", "N/m", "positive", "front cab spring"),
    "k_cr": ("cab", "N/m", "positive", "rear cab spring"),
    "c_cf": ("cab", "N s/m", "nonneg", "front cab damper"),
    "c_cr": ("cab", "N s/m", "nonneg", "rear cab damper"),
    # not in the thesis - calibrated (ride_opt.analysis.calibration)
    "kt_1": ("calibrated", "N/m", "positive", "tyre vertical stiffness, axle 1"),
    "kt_2": ("calibrated", "N/m", "positive", "tyre vertical stiffness, axle 2"),
    "kt_3": ("calibrated", "N/m", "positive", "tyre vertical stiffness, axle 3"),
    "kt_4": ("calibrated", "N/m", "positive", "tyre vertical stiffness, axle 4"),
    "kt_5": ("calibrated", "N/m", "positive", "tyre vertical stiffness, axle 5"),
    "ct_1": ("calibrated", "N s/m", "nonneg", "tyre damping, axle 1"),
    "ct_2": ("calibrated", "N s/m", "nonneg", "tyre damping, axle 2"),
    "ct_3": ("calibrated", "N s/m", "nonneg", "tyre damping, axle 3"),
    "ct_4": ("calibrated", "N s/m", "nonneg", "tyre damping, axle 4"),
    "ct_5": ("calibrated", "N s/m", "nonneg", "tyre damping, axle 5"),
    "k_fw": ("calibrated", "N/m", "positive", "fifth-wheel vertical stiffness"),
    "c_fw": ("calibrated", "N s/m", "nonneg", "fifth-wheel vertical damping"),
    "EI_t": ("calibrated", "N m^2", "positive", "effective tractor frame bending stiffness"),
    "EI_tr": ("calibrated", "N m^2", "positive", "trailer frame bending stiffness"),
}

PARAMETER_NAMES = tuple(PARAMETER_INFO)
TABLES = ("geometry", "inertia", "suspension", "seat", "cab", "calibrated")
MODEL_OPTIONS = {"payload": ("distributed", "trailer_only"), "tractor_inertia": ("about_cg", "uniform_frame")}


@dataclass(frozen=True)
class TruckParameters:
    """All parameters of the 15-d.o.f. tractor semi-trailer (SI units; see PARAMETER_INFO).

    Construct with :func:`load_truck` from a problem file, or directly with keyword
    arguments.  ``payload`` selects how the trailer load enters the dynamic model:
    ``"distributed"`` (default: the payload is spread along the trailer, so the trailer
    body mass is ``m_tr + m_load``; Table A.1 lists the load separately) or ``"trailer_only"``.

    ``tractor_inertia`` selects the rigid-body heave-pitch coupling of the frames' mass
    matrices (see :func:`ride_opt.models.truck.frame_first_moment`):

    * ``"about_cg"`` (default): ``m_t`` and ``I_t`` (Table A.2) describe the rigid part of the
      tractor frame *about its CG* (B.37-B.38), so its first moment of mass about the CG,
      the ``z_t``-``theta_t`` entry of B.32/B.39, is zero by definition - the CG the static
      model (G.1-G.2) puts at ``b_a1 + a`` is also the dynamic mass centre;
    * ``"uniform_frame"``: the literal uniform-mass integral of B.9/B.12,
      ``M[z_t, theta_t] = mu_t int_0^L_t (x_cg - x) dx = m_t (L_t/2 - (b_a1 + a))``
      (2080.65 kg m for the baseline: the mass centre 0.55 m behind the CG).

    The trailer gets the same treatment (``mu_tr int (l - x) dx = m (L_tr/2 - l)``, zero for
    the thesis geometry ``l = L_tr/2`` under both readings).  The flexible-mode terms
    (``int X``, ``int (x_cg - x) X``, ``int X^2``, ``EI int X''^2``) use the uniform mass per
    length under both readings.
    """

    a: float; b: float; d: float; e: float; f: float; j: float; l: float  # noqa: E702
    u: float; h: float; i: float; n: float; p_height: float  # noqa: E702
    q: float; r: float; s: float; w: float; y: float; ds: float  # noqa: E702
    b_a1: float; L_t: float; L_tr: float; r_tire: float  # noqa: E702
    m_t: float; I_t: float; m_tr: float; I_tr: float; m_load: float  # noqa: E702
    m_c: float; I_c: float; m_s: float; m_e: float  # noqa: E702
    m_1: float; m_2: float; m_3: float; m_4: float; m_5: float  # noqa: E702
    k_1: float; k_2: float; k_3: float; k_4: float; k_5: float  # noqa: E702
    c_1: float; c_2: float; c_3: float; c_4: float; c_5: float  # noqa: E702
    k_e: float; c_e: float; k_s: float; c_s: float  # noqa: E702
    k_cf: float; k_cr: float; c_cf: float; c_cr: float  # noqa: E702
    kt_1: float; kt_2: float; kt_3: float; kt_4: float; kt_5: float  # noqa: E702
    ct_1: float; ct_2: float; ct_3: float; ct_4: float; ct_5: float  # noqa: E702
    k_fw: float; c_fw: float; EI_t: float; EI_tr: float  # noqa: E702
    payload: str = "distributed"
    tractor_inertia: str = "about_cg"
    name: str = "truck"

    def __post_init__(self):
        for key in PARAMETER_NAMES:
            table, unit, sign, _ = PARAMETER_INFO[key]
            field = f"{table}.{key}"
            value = getattr(self, key)
            if sign == "positive":
                v = val.positive(field, value, unit)
            elif sign == "nonneg":
                v = val.non_negative(field, value, unit)
            else:
                v = val.finite(field, value)
            object.__setattr__(self, key, v)
        val.one_of("model.payload", self.payload, MODEL_OPTIONS["payload"])
        val.one_of("model.tractor_inertia", self.tractor_inertia, MODEL_OPTIONS["tractor_inertia"])
        self._check_geometry()

    def _check_geometry(self):
        cg = self.x_cg_tractor
        if not (0.0 < cg < self.L_t):
            raise ParameterError("geometry.b_a1 + geometry.a", cg,
                                 f"a tractor CG position on the frame, in (0, L_t = {self.L_t:g}) m")
        for key, x in (("u", cg - self.u), ("i", cg + self.i), ("h", cg - self.h)):
            if not (0.0 <= x <= self.L_t):
                lo, hi = (cg - self.L_t, cg) if key in ("u", "h") else (-cg, self.L_t - cg)
                raise ParameterError(f"geometry.{key}", getattr(self, key),
                                     f"a position on the tractor frame: {lo:.3f} <= {key} <= {hi:.3f} m "
                                     f"(frame length L_t = {self.L_t:g} m, CG {cg:.3f} m from its front)")
        if self.u + self.i <= 0:
            raise ParameterError("geometry.u", self.u, f"front cab mount ahead of the rear one (u > -i = {-self.i:g} m)")
        if not (0.0 < cg + self.j <= self.L_t):
            raise ParameterError("geometry.j", self.j, f"fifth wheel on the tractor frame (j <= {self.L_t - cg:.3f} m)")
        for key in ("e", "f"):
            if self.l + getattr(self, key) > self.L_tr:
                raise ParameterError(f"geometry.{key}", getattr(self, key),
                                     f"an axle on the trailer frame (l + {key} <= L_tr = {self.L_tr:g} m)")

    # ----- derived geometry (positions along the frames, from their front ends) -----
    @property
    def x_cg_tractor(self) -> float:
        """Tractor CG from the front end of the tractor frame, ``b_a1 + a`` (m)."""
        return self.b_a1 + self.a

    @property
    def x_fifth_wheel(self) -> float:
        """Fifth wheel from the front end of the tractor frame, ``b_a1 + a + j`` (m)."""
        return self.b_a1 + self.a + self.j

    @property
    def axle_positions(self) -> "np.ndarray":
        """Distances of the five axles behind axle 1, m (the road reaches axle k after x_k/V)."""
        import numpy as np  # numpy only when used: the command line imports this module to parse its flags

        return np.array([0.0, self.a + self.b, self.a + self.d,
                         self.a + self.j + self.l + self.e, self.a + self.j + self.l + self.f])

    @property
    def seat(self) -> "SeatParameters":
        """The seat of this truck as :class:`ride_opt.models.seat.SeatParameters` (m_s, k_s, c_s;
        damper limits 0.1 and 2 x c_s, eq. 5.18)."""
        from ride_opt.models.seat import SeatParameters

        return SeatParameters(mass_kg=self.m_s, k_N_per_m=self.k_s, c_passive=self.c_s,
                              c_min=0.1 * self.c_s, c_max=2.0 * self.c_s)

    @property
    def trailer_body_mass(self) -> float:
        """Trailer mass in the dynamic model: ``m_tr + m_load`` if the payload is distributed."""
        return self.m_tr + (self.m_load if self.payload == "distributed" else 0.0)

    # ----- vector form -----
    def to_vector(self) -> "np.ndarray":
        """Parameter vector ``p`` in :data:`PARAMETER_NAMES` order (numpy array)."""
        import numpy as np

        return np.array([getattr(self, k) for k in PARAMETER_NAMES], dtype=float)

    def with_vector(self, p: "np.ndarray") -> "TruckParameters":
        """Copy with the numeric fields taken from the vector ``p``."""
        import numpy as np

        p = np.asarray(p, dtype=float).ravel()
        if p.size != len(PARAMETER_NAMES):
            raise ParameterError("p", f"vector of length {p.size}", f"length {len(PARAMETER_NAMES)}")
        return dataclasses.replace(self, **dict(zip(PARAMETER_NAMES, p.tolist())))

    def replace(self, **changes: Any) -> "TruckParameters":
        """Copy with some fields changed (validated again)."""
        unknown = sorted(set(changes) - set(PARAMETER_NAMES) - {"payload", "tractor_inertia", "name"})
        if unknown:
            raise ParameterError("parameter", unknown[0], "a field of TruckParameters: " + ", ".join(PARAMETER_NAMES))
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        out = {k: getattr(self, k) for k in PARAMETER_NAMES}
        out["payload"] = self.payload
        out["tractor_inertia"] = self.tractor_inertia
        out["name"] = self.name
        return out


def index_of(name: str) -> int:
    """Index of parameter ``name`` in the vector ``p``."""
    try:
        return PARAMETER_NAMES.index(name)
    except ValueError:
        raise ParameterError("parameter", name, "one of " + ", ".join(PARAMETER_NAMES)) from None


# ---------------------------------------------------------------------------- loading
def _find_problems_dir():
    """The ``problems/`` folder: ``$RIDE_OPT_PROBLEMS``, the source checkout (editable install), or
    ``<prefix>/share/ride_opt/problems`` (where a regular ``pip install .`` puts the problem files)."""
    env = os.environ.get("RIDE_OPT_PROBLEMS")
    candidates = [Path(env)] if env else []
    candidates += [Path(__file__).resolve().parent.parent / "problems",
                   Path(sys.prefix) / "share" / "ride_opt" / "problems"]
    for cand in candidates:
        if (cand / "trucks").is_dir():
            return cand
    return candidates[0]


PROBLEMS_DIR = _find_problems_dir()
DEFAULT_TRUCK = "baseline_rear_cab"


def truck_file(name_or_path: "str | os.PathLike") -> Path:
    """Resolve a truck name (``baseline_rear_cab``, ``full_cab``) or a path to a TOML file."""
    try:
        return _truck_file(name_or_path)
    except OSError as exc:  # e.g. a name too long for the file system
        text = str(name_or_path)
        raise ProblemFileError(f"truck {text[:40] + '...' if len(text) > 40 else text!r} cannot be used as a "
                               f"path: {exc.strerror}") from None


def _truck_file(name_or_path):
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ParameterError("truck", name_or_path, "a truck name (problems/trucks) or a .toml path")
    p = Path(name_or_path)
    if p.is_dir():
        raise ProblemFileError(f"truck {str(p)!r} is a directory, expected a truck file (.toml) or a name")
    if p.suffix == ".toml" and p.exists():
        return p
    cand = PROBLEMS_DIR / "trucks" / f"{name_or_path}.toml"
    if cand.exists():
        return cand
    if p.suffix == ".toml":
        raise ProblemFileError(f"truck file {str(p)!r} does not exist")
    known = sorted(x.stem for x in (PROBLEMS_DIR / "trucks").glob("*.toml"))
    raise ProblemFileError(f"truck {name_or_path!r} is neither a .toml file nor a known truck ({', '.join(known)})")


def read_toml(path: "str | os.PathLike", what: str = "problem file") -> dict:
    """Read a TOML input file through the bounded reader (:func:`ride_opt.files.read_input_text`: a regular
    UTF-8 file of at most 10 MiB), turning every failure into one-line :class:`ProblemFileError`."""
    return parse_toml(read_input_text(path, what), path)


def parse_toml(text: str, source: "str | os.PathLike") -> dict:
    """Parse the TOML ``text`` of the file ``source``; a syntax error is a :class:`ProblemFileError`."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemFileError(f"{source}: invalid TOML: {exc}") from None


def parameters_from_mapping(data: dict, source: str = "<mapping>") -> "TruckParameters":
    """Build :class:`TruckParameters` from a parsed problem-file mapping (strict keys)."""
    val.check_table(source, "", data, set(TABLES) | {"name", "description", "model"}, required=TABLES)
    values = {}
    for table in TABLES:
        expected = [k for k in PARAMETER_NAMES if PARAMETER_INFO[k][0] == table]
        section = val.check_table(source, table, data[table], expected)
        missing = [k for k in expected if k not in section]
        if missing:
            raise ProblemFileError(f"{source}: missing key {table}.{missing[0]} ({PARAMETER_INFO[missing[0]][3]}, {PARAMETER_INFO[missing[0]][1]})")
        for key in expected:
            raw = section[key]
            if isinstance(raw, dict):
                bad = sorted(set(raw) - {"value", "lower", "upper", "method"})
                if bad or "value" not in raw:
                    raise ProblemFileError(f"{source}: {table}.{key} must be a number or a table with keys value, lower, upper, method")
                lo = val.finite(f"{table}.{key}.lower", raw["lower"]) if "lower" in raw else -math.inf
                hi = val.finite(f"{table}.{key}.upper", raw["upper"]) if "upper" in raw else math.inf
                if not isinstance(raw.get("method", ""), str):
                    raise ParameterError(f"{table}.{key}.method", raw["method"], "a string (how the value was obtained)")
                v = val.finite(f"{table}.{key}", raw["value"])
                if not (lo <= v <= hi):
                    raise ParameterError(f"{table}.{key}", v, f"a value within its calibration bounds [{lo:g}, {hi:g}]")
                raw = v
            if isinstance(raw, bool) or not isinstance(raw, (int, float)):
                raise ParameterError(f"{table}.{key}", raw, f"a number in {PARAMETER_INFO[key][1]}")
            values[key] = val.finite(f"{table}.{key}", raw)
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ParameterError(key, data[key], "a string")
    model = val.check_table(source, "model", data.get("model", {}), tuple(MODEL_OPTIONS))
    return TruckParameters(**values, payload=model.get("payload", "distributed"),
                           tractor_inertia=model.get("tractor_inertia", "about_cg"), name=str(data.get("name", "truck")))


def load_truck(name_or_path: "str | os.PathLike" = DEFAULT_TRUCK) -> "TruckParameters":
    """Load and validate a truck problem file (a name in ``problems/trucks`` or a path).

    Besides the per-field checks of :class:`TruckParameters`, the truck is checked for
    physical consistency once, here (:func:`ride_opt.analysis.consistency.check_physical_consistency`):
    positive-definite, well-conditioned mass matrix, positive static loads, a seat damper
    with usable semi-active limits, natural frequencies in the model's range.
    """
    path = truck_file(name_or_path)
    truck = parameters_from_mapping(read_toml(path, "truck file"), source=str(path))
    from ride_opt.analysis.consistency import check_physical_consistency

    check_physical_consistency(truck, source=str(path))
    return truck


def calibration_bounds(name_or_path: "str | os.PathLike" = DEFAULT_TRUCK) -> dict:
    """``{name: (value, lower, upper, method)}`` of the [calibrated] table of a truck file."""
    data = read_toml(truck_file(name_or_path), "truck file")
    out = {}
    for key, raw in data.get("calibrated", {}).items():
        if isinstance(raw, dict):
            out[key] = (raw["value"], raw.get("lower"), raw.get("upper"), raw.get("method", ""))
        else:
            out[key] = (raw, None, None, "")
    return out


# ---------------------------------------------------------------------------- payload and occupant
LB = 0.45359237
"""kg per pound (exact, by definition)."""
THESIS_PAYLOAD_KG = 11367.0
"""The thesis' laden state: trailer load ``m_l = 11367 kg`` (Table A.2), in its TruckSim model a point mass
2290 mm behind the hitch with zero inertia (app. G, Fig. G.17).  The shipped trucks carry it as ``m_load``."""
THESIS_PAYLOAD_BEHIND_HITCH_M = 2.29
DRIVER_KG = 200.0 * LB
"""The thesis' driver, 200 lb = 90.7 kg: ``m_s`` = seat + 200 lb driver = 106.7 kg (Table A.2), so the
seat's own sprung mass is 16.0 kg."""
US_GROSS_LIMIT_KG = 80000.0 * LB
"""US federal gross vehicle weight limit on the Interstate, 80,000 lb (23 CFR 658.17(b))."""
PAYLOAD_RANGE_KG = (0.0, 25000.0)
"""Payloads the model is used for: 0 (empty) to 25 t, about 2.2 x the thesis' 11,367 kg at which the
suspension, tyre and fifth-wheel rates of Tables A.3 and the calibration were identified; a heavier
trailer would need re-rated springs (and breaks every legal axle limit long before, see
:func:`ride_opt.analysis.static.check_axle_limits`)."""
OCCUPANT_RANGE_KG = (40.0, 160.0)
"""Seat occupant masses accepted: 40 kg (below a 5th-percentile female adult) to 160 kg."""


@dataclass(frozen=True)
class Payload:
    """A trailer payload: a rigid body on the trailer (like TruckSim's payload, thesis app. G Fig. G.17).

    Parameters
    ----------
    mass_kg : float
        Payload mass, kg, in :data:`PAYLOAD_RANGE_KG`.
    cg_behind_hitch_m : float
        Its CG behind the fifth wheel along the trailer, m, on the trailer (0 .. ``L_tr``).
    pitch_inertia_kg_m2 : float
        Its pitch inertia about its own CG, kg m^2 (a load spread evenly over a deck of length
        ``L`` has ``m L^2 / 12``).
    name : str
        Preset name, or ``""`` for a payload given in kg.
    """

    mass_kg: float
    cg_behind_hitch_m: float
    pitch_inertia_kg_m2: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        lo, hi = PAYLOAD_RANGE_KG
        object.__setattr__(self, "mass_kg", val.in_range("payload.mass_kg", self.mass_kg, lo, hi, "kg"))
        object.__setattr__(self, "cg_behind_hitch_m", val.finite("payload.cg_behind_hitch_m", self.cg_behind_hitch_m))
        object.__setattr__(self, "pitch_inertia_kg_m2",
                           val.non_negative("payload.pitch_inertia_kg_m2", self.pitch_inertia_kg_m2, "kg m^2"))

    @property
    def label(self) -> str:
        """The preset name, or the mass in kg (``"9000 kg"``)."""
        return self.name or f"{self.mass_kg:g} kg"

    def to_dict(self) -> dict:
        """Fields as a plain dict (JSON)."""
        return {"name": self.name, "mass_kg": self.mass_kg, "cg_behind_hitch_m": self.cg_behind_hitch_m,
                "pitch_inertia_kg_m2": self.pitch_inertia_kg_m2}


def unladen_mass_kg(truck: TruckParameters) -> float:
    """Mass of the truck without its trailer load (tare of tractor, cab, seat with driver and trailer), kg."""
    return (truck.m_t + truck.m_1 + truck.m_2 + truck.m_3 + truck.m_s + truck.m_c + truck.m_e
            + truck.m_tr + truck.m_4 + truck.m_5)


def block_payload(mass_kg: float, cg_behind_hitch_m: float = THESIS_PAYLOAD_BEHIND_HITCH_M, name: str = "") -> Payload:
    """A payload of ``mass_kg`` spread evenly from the hitch to ``2 x cg_behind_hitch_m`` behind it.

    Parameters
    ----------
    mass_kg : float
    cg_behind_hitch_m : float
        Its CG (default the thesis' 2.29 m, Fig. G.17).
    name : str

    Returns
    -------
    Payload
        Pitch inertia ``m (2 x_cg)^2 / 12`` (a uniform block).
    """
    length = 2.0 * val.non_negative("payload.cg_behind_hitch_m", cg_behind_hitch_m, "m")
    return Payload(mass_kg, cg_behind_hitch_m, mass_kg * length**2 / 12.0, name)


def trailer_load_of(truck: TruckParameters) -> Payload:
    """The load ``truck`` already carries as ``m_load`` in its dynamic model, as a :class:`Payload`.

    ``model.payload = "distributed"`` adds ``m_load`` to the trailer body at the trailer CG (``l``)
    with no inertia of its own; ``"trailer_only"`` leaves it out of the dynamics (mass 0 here).
    """
    mass = truck.m_load if truck.payload == "distributed" else 0.0
    return Payload(mass, truck.l, 0.0, "truck file")


def with_payload(truck: TruckParameters, payload: Payload) -> TruckParameters:
    """``truck`` carrying ``payload`` instead of its own ``m_load``: the payload is folded into the trailer body.

    The trailer body (``m_tr``, ``I_tr`` about its CG, CG ``l`` behind the hitch, Table A.2) is taken
    as unladen; the laden body has mass ``m = m_tr + m_p``, CG ``l' = (m_tr l + m_p x_p) / m`` and
    pitch inertia ``I' = I_tr + m_tr (l - l')^2 + I_p + m_p (x_p - l')^2`` (parallel axes).  The axles
    stay where they are on the trailer, so their distances behind the CG become ``e + l - l'`` and
    ``f + l - l'``; ``m_load`` becomes 0.  The static loads (:func:`ride_opt.analysis.static.static_loads`,
    G.1-G.10), the mass matrix (B.39), the modes and the ride then all see the same laden trailer.

    Parameters
    ----------
    truck : TruckParameters
        Its ``m_load`` is replaced (not added to).
    payload : Payload
        ``cg_behind_hitch_m`` must lie on the trailer, ``0 <= x <= L_tr``.

    Returns
    -------
    TruckParameters
        Named ``"<truck> + <payload label>"``.
    """
    if not 0.0 <= payload.cg_behind_hitch_m <= truck.L_tr:
        raise ParameterError("payload.cg_behind_hitch_m", payload.cg_behind_hitch_m,
                             f"a position on the trailer, 0 <= x <= L_tr = {truck.L_tr:g} m behind the hitch")
    m0, l0, mp, xp = truck.m_tr, truck.l, payload.mass_kg, payload.cg_behind_hitch_m
    m = m0 + mp
    lc = (m0 * l0 + mp * xp) / m
    inertia = truck.I_tr + m0 * (l0 - lc) ** 2 + payload.pitch_inertia_kg_m2 + mp * (xp - lc) ** 2
    return truck.replace(m_tr=m, I_tr=inertia, l=lc, e=truck.e + l0 - lc, f=truck.f + l0 - lc, m_load=0.0,
                         name=f"{truck.name} + {payload.label}")


def with_occupant(truck: TruckParameters, occupant_kg: float) -> TruckParameters:
    """``truck`` with a seat occupant of ``occupant_kg`` instead of the thesis' 200 lb driver.

    ``m_s`` (Table A.2) is the seat plus a 200 lb (90.7 kg) driver, 106.7 kg; the seat model
    (eq. B.1, ch. 3) moves the occupant with the seat's sprung mass, so
    ``m_s' = m_s - 90.72 + occupant_kg`` (``k_s``, ``c_s`` kept: the seat is not re-tuned).

    Parameters
    ----------
    truck : TruckParameters
    occupant_kg : float
        In :data:`OCCUPANT_RANGE_KG`.

    Returns
    -------
    TruckParameters
    """
    lo, hi = OCCUPANT_RANGE_KG
    occ = val.in_range("occupant_kg", occupant_kg, lo, hi, "kg")
    return truck.replace(m_s=truck.m_s - DRIVER_KG + occ)
