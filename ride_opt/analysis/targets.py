"""Reference targets of a truck from a file: measured modes and static loads to match and calibrate to.

A targets file (TOML, ``problems/targets/``; the default ``thesis_baseline.toml`` holds the
thesis' Table 4.1 modes with the Table A.7 shape magnitudes and the Table 3.5 loads)::

    name = "my_truck"
    [[modes]]                      # one table per measured mode
    frequency_hz = 146.95
    damping_ratio = 0.015
    description = "Out of phase heave motion of the frames"
    dominant_dof = "z_t"
    shape = [0.0, 0.04, ...]       # optional: 15 magnitudes in Table 3.1 d.o.f. order
    [static_loads]                 # optional
    locations = ["axle_1", ..., "fifth_wheel"]
    target = "matlab_N"            # the column the calibration fits
    matlab_N = [...]

:func:`ride_opt.analysis.modal.modal_analysis` matches its modes to a targets file
(``match=FILE``), :func:`ride_opt.analysis.calibration.calibrate` fits to one
(``ride-opt calibrate --targets FILE``).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ride_opt import validation as val
from ride_opt.errors import ParameterError, ProblemFileError

DEFAULT_TARGETS = "thesis_baseline"
N_DOF = 15
MODE_KEYS = ("frequency_hz", "damping_ratio", "description", "dominant_dof", "shape")
STATIC_LOCATIONS = ("axle_1", "axle_2", "axle_3", "axle_4", "axle_5", "fifth_wheel")


@dataclass(frozen=True)
class ModeTarget:
    """One reference mode: frequency, damping ratio, label, dominant d.o.f., optional shape magnitudes."""

    frequency_hz: float
    damping_ratio: float
    description: str = ""
    dominant_dof: str = ""
    shape: tuple[float, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"frequency_hz": self.frequency_hz, "damping_ratio": self.damping_ratio,
                "description": self.description, "dominant_dof": self.dominant_dof,
                "shape": None if self.shape is None else list(self.shape)}


@dataclass(frozen=True)
class ReferenceTargets:
    """The targets of one file.

    Attributes
    ----------
    name, description, source : str
    modes : tuple of ModeTarget
    static_loads : dict
        Column name -> six loads, N (axles 1..5, fifth wheel); empty if the file has none.
    static_target : str or None
        The column the calibration fits.
    """

    name: str
    description: str
    source: str
    modes: tuple
    static_loads: dict
    static_target: str | None = None

    @property
    def has_shapes(self) -> bool:
        return all(m.shape is not None for m in self.modes)

    def loads(self, column: str | None = None) -> tuple[float, float, float, float, float, float]:
        """Static loads of ``column`` (default: the calibration target), N."""
        col = column or self.static_target
        if col not in self.static_loads:
            raise ParameterError("static_loads column", col, "one of " + ", ".join(self.static_loads)
                                 if self.static_loads else f"a [static_loads] table in {self.source}")
        return self.static_loads[col]

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description, "source": self.source,
                "modes": [m.to_dict() for m in self.modes], "static_loads": dict(self.static_loads),
                "static_target": self.static_target}


def targets_file(name_or_path: Path | str = DEFAULT_TARGETS) -> Path:
    """Resolve a targets file path, or a name in ``problems/targets``."""
    from ride_opt.params import PROBLEMS_DIR

    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise ProblemFileError(f"targets file {str(p)!r} does not exist")
        return p
    cand = PROBLEMS_DIR / "targets" / f"{name_or_path}.toml"
    if cand.is_file():
        return cand
    known = sorted(x.stem for x in (PROBLEMS_DIR / "targets").glob("*.toml"))
    raise ProblemFileError(f"targets {str(name_or_path)!r} is neither a .toml file nor a known targets file "
                           f"({', '.join(known)})")


def targets_from_mapping(data: Mapping[Any, Any], source: str = "<mapping>") -> ReferenceTargets:
    """Validate a parsed targets mapping (see the module docstring)."""
    val.check_table(source, "", data, ("name", "description", "modes", "static_loads"), required=("modes",))
    if not isinstance(data["modes"], list) or not data["modes"]:
        raise ProblemFileError(f"{source}: modes must be a non-empty list of [[modes]] tables")
    modes = []
    for i, m in enumerate(data["modes"]):
        val.check_table(source, f"modes[{i}]", m, MODE_KEYS, required=("frequency_hz", "damping_ratio"))
        shape = m.get("shape")
        if shape is not None:
            if not isinstance(shape, list) or len(shape) != N_DOF:
                raise ParameterError(f"modes[{i}].shape", shape, f"{N_DOF} magnitudes in Table 3.1 d.o.f. order")
            shape = tuple(val.non_negative(f"modes[{i}].shape[{k}]", x) for k, x in enumerate(shape))
        modes.append(ModeTarget(val.positive(f"modes[{i}].frequency_hz", m["frequency_hz"], "Hz"),
                                val.positive(f"modes[{i}].damping_ratio", m["damping_ratio"]),
                                str(m.get("description", "")), str(m.get("dominant_dof", "")), shape))
    if any(m.shape is not None for m in modes) and not all(m.shape is not None for m in modes):
        raise ProblemFileError(f"{source}: give a shape for every mode or for none (the match uses all or none)")
    static, target = {}, None
    if "static_loads" in data:
        st = data["static_loads"]
        cols = [k for k in (st if isinstance(st, dict) else {}) if k.endswith("_N")]
        val.check_table(source, "static_loads", st, ("locations", "target", *cols))
        locs = st.get("locations", list(STATIC_LOCATIONS))
        if list(locs) != list(STATIC_LOCATIONS):
            raise ParameterError("static_loads.locations", locs, "[" + ", ".join(STATIC_LOCATIONS) + "]")
        for c in cols:
            v = st[c]
            if not isinstance(v, list) or len(v) != len(STATIC_LOCATIONS):
                raise ParameterError(f"static_loads.{c}", v, f"{len(STATIC_LOCATIONS)} loads in N")
            static[c] = tuple(val.positive(f"static_loads.{c}[{k}]", x, "N") for k, x in enumerate(v))
        if not static:
            raise ProblemFileError(f"{source}: [static_loads] needs at least one column NAME_N = [6 loads]")
        target = val.one_of("static_loads.target", st.get("target", cols[0]), tuple(static))
    return ReferenceTargets(name=str(data.get("name", Path(source).stem)), description=str(data.get("description", "")),
                            source=str(source), modes=tuple(modes), static_loads=static, static_target=target)


@functools.lru_cache(maxsize=16)
def _load_cached(path):
    from ride_opt.params import read_toml

    return targets_from_mapping(read_toml(path), source=path)


def load_targets(targets: ReferenceTargets | str | Path = DEFAULT_TARGETS) -> ReferenceTargets:
    """The :class:`ReferenceTargets` of a file or name (a :class:`ReferenceTargets` is returned as is)."""
    if isinstance(targets, ReferenceTargets):
        return targets
    return _load_cached(str(targets_file(targets).resolve()))
