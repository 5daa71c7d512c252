"""Calibration of the parameters the thesis does not give (README, "Calibration").

Unknown: tyre vertical stiffness and damping of each axle, fifth-wheel stiffness and
damping ("very high", §3.1), the effective tractor frame EI and the trailer frame EI.
They are fitted, by bounded nonlinear least squares (scipy ``least_squares``, trust
region reflective) from the fixed starting point and bounds stored in the truck file's
``[calibrated]`` table (start: :data:`START`), to

* the 15 natural frequencies of Table 4.1 (residual: % difference, weight 1),
* the 15 damping ratios of Table 4.1 (residual: % difference, weight ``damping_weight``),
* the Matlab column of Table 3.5 (residual: % difference, weight ``static_weight``),

all read from a targets file (default ``problems/targets/thesis_baseline.toml``; another truck's
measured modes and loads: ``calibrate(truck, targets=FILE)``, ``ride-opt calibrate --targets FILE``).

The default weights express every residual in units of its tolerance (1.5 % on a frequency,
10 % on a damping ratio, 0.05 % on a load): ``1 : 1.5/10 : 1.5/0.05 = 1 : 0.15 : 30``.

Identical tyres share one damping (:data:`TIES`): 12 free values for 36 targets.

Modes are matched to Table 4.1 by :func:`ride_opt.analysis.modal.match_thesis_modes`.  The fit is
deterministic: the same file gives the same values.  The values in ``problems/trucks/*.toml``
were produced by ``ride-opt calibrate --write``; the shipped files are never written in place
(:func:`user_truck_file`): refit into a copy and review the change before copying it back.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy.optimize

from ride_opt.analysis import reference as thesis_data
from ride_opt.analysis.modal import modal_analysis
from ride_opt.analysis.static import static_loads
from ride_opt.analysis.targets import DEFAULT_TARGETS, ReferenceTargets, load_targets
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.params import calibration_bounds, load_truck, truck_file

#: Fixed starting point of the fit (plausible mid-range values: 0.95e6 N/m per tyre,
#: small tyre damping, a "very high" fifth wheel, EIs of the order of app. C's sections).
START = {"kt_1": 1.9e6, "kt_2": 3.8e6, "kt_3": 3.8e6, "kt_4": 3.8e6, "kt_5": 3.8e6,
         "ct_1": 2000.0, "ct_2": 2000.0, "ct_3": 2000.0, "ct_4": 2000.0, "ct_5": 2000.0,
         "k_fw": 1.0e9, "c_fw": 5.0e4, "EI_t": 1.0e7, "EI_tr": 1.0e8}

CALIBRATED = ("kt_1", "kt_2", "kt_3", "kt_4", "kt_5", "ct_1", "ct_2", "ct_3", "ct_4", "ct_5",
              "k_fw", "c_fw", "EI_t", "EI_tr")

#: Parameters tied to another one (``follower: leader``): one tyre damping per tyre type - steer
#: (axle 1, 2 tyres), drive (axles 2-3, 4 tyres each), trailer (axles 4-5, 4 tyres each).  Fitted
#: separately, one damper of each identical pair went to ~0 N s/m while its twin took all the damping
#: (ct_2 = 0.004, ct_5 = 6e-6 N s/m): the twin axles' hop modes (8.96/9.54 Hz, 11.92/11.51 Hz) are
#: damped mostly by the suspension dampers c_2..c_5, so Table 4.1 does not separate the two tyres.
TIES = {"ct_3": "ct_2", "ct_5": "ct_4"}


@dataclass(frozen=True)
class CalibrationResult:
    """Fitted values and the residual of every target.

    Attributes
    ----------
    values : dict
        Fitted parameter values.
    start : dict
        Starting values.
    bounds : dict
        ``name -> (lower, upper)``.
    modes : list of dict
        Table 4.1 comparison rows after the fit.
    static : list of dict
        Table 3.5 comparison rows after the fit.
    cost : float
        Final least-squares cost.
    status : str
    wall_s : float
    """

    values: dict
    start: dict
    bounds: dict
    modes: list
    static: list
    cost: float
    status: str
    wall_s: float
    ties: dict[str, str] | None = None
    nfev: int = 0

    def at_bounds(self, rel: float = 1e-3) -> Any:
        """``{name: "lower" | "upper"}`` of the fitted values within ``rel`` of the bound range of a bound."""
        out = {}
        for name, v in self.values.items():
            lo, hi = self.bounds[name]
            span = (hi - lo) if np.isfinite(hi) else max(abs(lo), abs(v), 1.0)
            if v - lo <= rel * span:
                out[name] = "lower"
            elif np.isfinite(hi) and hi - v <= rel * span:
                out[name] = "upper"
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"values": self.values, "start": self.start, "bounds": {k: list(v) for k, v in self.bounds.items()},
                "ties": dict(self.ties or {}), "at_bounds": self.at_bounds(),
                "modes": self.modes, "static": self.static, "cost": self.cost, "status": self.status,
                "nfev": self.nfev, "wall_s": self.wall_s}


def _residuals(params, damping_weight, static_weight, targets):
    res = modal_analysis(params, match=targets)
    rows = res.comparison()
    r_f = [100.0 * np.log(r["frequency_hz"] / r["thesis_hz"]) for r in rows]
    r_z = [damping_weight * r["damping_diff_pct"] for r in rows]
    st = static_loads(params).comparison(targets.loads()) if targets.static_loads else []
    r_s = [static_weight * r["diff_pct"] for r in st]
    return np.array(r_f + r_z + r_s), rows, st


def calibrate(truck: str | None = None, names: Sequence[str] = CALIBRATED, damping_weight: float = 0.15,
              static_weight: float = 30.0, max_nfev: int = 400, ties: Any = TIES,
              targets: ReferenceTargets | str | None = None) -> CalibrationResult:
    """Fit the unknown parameters of ``truck`` (a name or TOML path) to Table 4.1 and Table 3.5.

    ``targets``: a targets file or name (:mod:`ride_opt.analysis.targets`; default
    ``problems/targets/thesis_baseline.toml``: Table 4.1 modes, Table 3.5 Matlab loads) -- the
    modes, damping ratios and static loads fitted to (``ride-opt calibrate --targets FILE``).

    The fit starts from :data:`START` (not from the file's current values), within the
    bounds of the file's ``[calibrated]`` table, so it is reproducible.  A parameter in
    ``ties`` (``follower: leader``, both in ``names``) is not fitted: it takes its leader's value.

    Returns
    -------
    CalibrationResult
        ``values`` holds every name in ``names`` (followers with their leader's value).
    """
    truck = truck or "baseline_rear_cab"
    targets = load_targets(DEFAULT_TARGETS if targets is None else targets)
    base = load_truck(truck)
    info = calibration_bounds(truck_file(truck))
    ties = {f: l for f, l in (ties or {}).items() if f in names and l in names}
    free = [n for n in names if n not in ties]
    start = {n: float(START[n]) for n in names}
    lo = np.array([info[n][1] if info[n][1] is not None else 0.0 for n in free], dtype=float)
    hi = np.array([info[n][2] if info[n][2] is not None else np.inf for n in free], dtype=float)
    for f, l in ties.items():
        if info[f][1:3] != info[l][1:3]:
            raise ParameterError(f"calibrated.{f}", info[f][1:3],
                                 f"the same bounds as calibrated.{l} it is tied to ({info[l][1:3]})")
    scale = np.array([max(abs(start[n]), 1e-3 * hi[k] if np.isfinite(hi[k]) else 1.0) for k, n in enumerate(free)])
    x0 = np.clip(np.array([start[n] for n in free]) / scale, lo / scale, hi / scale)

    def expand(x: Any) -> dict[str, Any]:
        vals = {n: float(v * s) for n, v, s in zip(free, x, scale)}
        vals.update({f: vals[l] for f, l in ties.items()})
        return {n: vals[n] for n in names}

    def fun(x: Any) -> Any:
        return _residuals(base.replace(**expand(x)), damping_weight, static_weight, targets)[0]

    t0 = time.perf_counter()
    sol = scipy.optimize.least_squares(fun, x0, bounds=(lo / scale, hi / scale), method="trf",
                                       x_scale="jac", max_nfev=max_nfev, diff_step=1e-4)
    values = expand(sol.x)
    fitted = base.replace(**values)
    _, rows, st = _residuals(fitted, damping_weight, static_weight, targets)
    bounds = {n: (float(a), float(b)) for n, a, b in zip(free, lo, hi)}
    bounds.update({f: bounds[l] for f, l in ties.items()})
    return CalibrationResult(values=values, start=start, bounds={n: bounds[n] for n in names}, modes=rows, static=st,
                             cost=float(sol.cost), status=str(sol.message), wall_s=time.perf_counter() - t0,
                             ties=dict(ties), nfev=int(sol.nfev))


def user_truck_file(name_or_path: str | os.PathLike[str], field: str = "truck") -> Path:
    """The truck file a calibration may be written into: a ``.toml`` path the user named, outside the package's
    own problem files (:data:`ride_opt.params.PROBLEMS_DIR`).

    A registry name (``baseline_rear_cab``) or a path that resolves into ``PROBLEMS_DIR`` (also through a
    symlink) is refused, so ``--write`` never rewrites a shipped truck: copy the file and write into the copy.

    Raises
    ------
    ParameterError
        ``field`` names what the user gave (``"--truck"``); the message says which file to copy.
    """
    from ride_opt.params import PROBLEMS_DIR

    shipped_dir = Path(PROBLEMS_DIR).resolve()
    p = Path(name_or_path)
    if not (p.suffix == ".toml" and p.exists()):
        shipped = truck_file(name_or_path)          # a registry name: the package's own file
        raise ParameterError(field, str(name_or_path), f"a truck file of yours, given by its .toml path, to write "
                             f"the fit into: {str(name_or_path)!r} is the shipped {shipped}; copy it first (cp "
                             f"{shipped} my_truck.toml) and pass --truck my_truck.toml")
    real = p.resolve()
    if real == shipped_dir or shipped_dir in real.parents:
        raise ParameterError(field, str(name_or_path), f"a truck file of yours outside the package's problem files "
                             f"({shipped_dir}) to write the fit into; copy it first (cp {p} my_truck.toml) and "
                             "pass --truck my_truck.toml")
    return p


def write_calibration(result: CalibrationResult, path: Path) -> None:
    """Write the fitted ``[calibrated]`` values into a truck TOML file in place.

    Only a file of the user's own is written (:func:`user_truck_file`): a shipped truck file of
    ``problems/trucks`` is refused before anything is read.

    The file is edited with :mod:`tomlkit`, which keeps every comment, the key order and
    the layout; only ``value`` (6 significant digits) and ``method`` of each fitted
    parameter change, the bounds stay.

    Raises
    ------
    ParameterError
        ``path`` is one of the package's own problem files (:func:`user_truck_file`).
    ProblemFileError
        The file has no ``[calibrated]`` table, or a fitted parameter is not an inline
        table ``{ value = ..., lower = ..., upper = ..., method = ... }`` in it.
    """
    import tomlkit

    path = user_truck_file(path, "path")
    from ride_opt.files import read_input_text

    doc = tomlkit.parse(read_input_text(path, "truck file"))
    table = doc.get("calibrated")
    if table is None:
        raise ProblemFileError(f"{path}: no [calibrated] table to write the fit into")
    ties = result.ties or {}
    for name, value in result.values.items():
        entry = table.get(name)
        if not isinstance(entry, dict) or "value" not in entry:
            raise ProblemFileError(f"{path}: calibrated.{name} must be an inline table "
                                   "{ value = ..., lower = ..., upper = ..., method = ... } to receive the fit")
        method = "ride-opt calibrate (Table 4.1 modes, Table 3.5 loads)"
        if name in ties:
            method += f"; = {ties[name]} (one damping per tyre type)"
        entry["value"] = float(f"{value:.6g}")
        entry["method"] = method
    path.write_text(tomlkit.dumps(doc))


__all__ = ["CALIBRATED", "TIES", "CalibrationResult", "calibrate", "write_calibration", "user_truck_file",
           "thesis_data"]
