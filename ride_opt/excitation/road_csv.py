"""CSV road profiles: a header row naming distance and elevation with their units, then the samples.

Format: two comma-separated columns, distance (``m`` or ``km``) and elevation (``m``, ``cm``, ``mm`` or
``um``), named by a header row such as ``distance_m,elevation_mm`` (``distance [m]`` and ``elevation (mm)``
are read too); lines starting with ``#`` are comments.  Distances must increase, and a spacing above
:data:`GAP_FACTOR` times the median spacing is a gap.  Errors are one line naming the file, the line and
the column (:class:`ride_opt.errors.RoadFileError`).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ride_opt.errors import ParameterError, RoadFileError

#: A spacing above this factor times the median spacing is a gap in a CSV profile.
GAP_FACTOR = 1.5
DISTANCE_UNITS = {"m": 1.0, "km": 1000.0}
ELEVATION_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6}
DISTANCE_NAMES = ("distance", "x", "s", "station")
ELEVATION_NAMES = ("elevation", "z", "height")



def _fail(path: str | os.PathLike, where: str, what: str) -> RoadFileError:
    return RoadFileError(f"{path}: {where}: {what}" if where else f"{path}: {what}")




_HEADER_RE = re.compile(r"^\s*([A-Za-z]+)\s*(?:_([A-Za-z]+)|\[\s*([A-Za-z]+)\s*\]|\(\s*([A-Za-z]+)\s*\))?\s*$")


def _header_column(path, lineno, text, names, units, kind):
    m = _HEADER_RE.match(text)
    allowed = (f"{kind} column named {'/'.join(names)} with a unit ({', '.join(units)}), e.g. "
               f"{names[0]}_{next(iter(units))}")
    if not m or m.group(1).lower() not in names:
        return None
    unit = next((g for g in m.groups()[1:] if g), None)
    if unit is None or unit.lower() not in units:
        raise _fail(path, f"line {lineno}", f"column {text.strip()!r} has {'no unit' if unit is None else 'unit ' + repr(unit)}: "
                                            f"expected a {allowed}")
    return unit.lower()


def read_road_csv(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, dict]:
    """Read a CSV road profile: a header row naming distance and elevation with units, then the samples.

    Parameters
    ----------
    path : str or path-like
        The ``.csv`` file.

    Returns
    -------
    distance_m : ndarray
        Distances, m (strictly increasing, no gaps).
    elevation_m : ndarray
        Elevations, m.
    columns : dict
        Header column -> unit.
    """
    from ride_opt.files import read_input_text

    text = read_input_text(path, "road file")
    header = None
    rows: list[tuple[int, str, str]] = []
    for lineno, raw in enumerate(text.lstrip("\ufeff").splitlines(), start=1):   # a spreadsheet's BOM
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = [p.strip() for p in line.split(",")]
        if header is None:
            if len(parts) != 2:
                raise _fail(path, f"line {lineno}", f"{len(parts)} columns in the header {line!r}: expected two, "
                                                    "distance and elevation with their units, e.g. distance_m,elevation_mm")
            try:
                [float(p) for p in parts]
                numeric = True
            except ValueError:
                numeric = False
            if numeric:
                raise _fail(path, f"line {lineno}", "no header row: the first row must name the columns and their "
                                                    "units, e.g. distance_m,elevation_mm")
            du = _header_column(path, lineno, parts[0], DISTANCE_NAMES, DISTANCE_UNITS, "distance")
            eu = _header_column(path, lineno, parts[1], ELEVATION_NAMES, ELEVATION_UNITS, "elevation")
            for p, u, names, kind in ((parts[0], du, DISTANCE_NAMES, "distance"),
                                      (parts[1], eu, ELEVATION_NAMES, "elevation")):
                if u is None:
                    raise _fail(path, f"line {lineno}", f"unknown column {p!r}: expected the {kind} column first as "
                                                        f"{'/'.join(names)} with a unit, e.g. distance_m,elevation_mm")
            header = (parts, du, eu)
            continue
        if len(parts) != 2:
            raise _fail(path, f"line {lineno}", f"{len(parts)} fields: expected 2 ({header[0][0]}, {header[0][1]})")
        rows.append((lineno, parts[0], parts[1]))
    if header is None:
        raise _fail(path, "", "no header row and no samples: expected e.g. distance_m,elevation_mm and then the rows")
    (cd, ce), du, eu = header
    if len(rows) < 2:
        raise _fail(path, "", f"{len(rows)} samples: a profile needs samples below the header")
    x = np.empty(len(rows))
    z = np.empty(len(rows))
    for i, (lineno, a, b) in enumerate(rows):
        for col, s, arr in ((cd, a, x), (ce, b, z)):
            try:
                v = float(s)
            except ValueError:
                raise _fail(path, f"line {lineno}", f"{col} = {s!r} is not a number") from None
            if not math.isfinite(v):
                raise _fail(path, f"line {lineno}", f"{col} = {s}: not a finite number (NaN or infinity)")
            arr[i] = v
    x *= DISTANCE_UNITS[du]
    z *= ELEVATION_UNITS[eu]
    _check_distances(path, x, [r[0] for r in rows], cd, DISTANCE_UNITS[du])
    return x, z, {cd: du, ce: eu}


def _check_distances(path, x, linenos, column, scale):
    d = np.diff(x)
    bad = np.flatnonzero(d <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise _fail(path, f"line {linenos[i]}", f"{column} = {x[i] / scale:g} is not above the previous "
                                                f"{x[i - 1] / scale:g} (distances must increase)")
    med = float(np.median(d))
    jump = np.flatnonzero(d > GAP_FACTOR * med)
    if jump.size:
        i = int(jump[0]) + 1
        raise _fail(path, f"line {linenos[i]}", f"{column} jumps {d[i - 1] / scale:g} from {x[i - 1] / scale:g} to "
                                                f"{x[i] / scale:g}, a gap: the spacing may be at most {GAP_FACTOR:g}x "
                                                f"the median {med / scale:g}")


def write_road_csv(path: str | os.PathLike, distance_m: npt.ArrayLike, elevation_m: npt.ArrayLike,
                   elevation_unit: str = "mm", decimals: int = 4, comment: str = "") -> Path:
    """Write a CSV road profile with the header ``distance_m,elevation_<unit>``.

    Parameters
    ----------
    path : str or path-like
        Output file.
    distance_m, elevation_m : array_like
        The profile, m.
    elevation_unit : str
        Unit of the elevation column (a key of :data:`ELEVATION_UNITS`).
    decimals : int
        Decimals of the elevation column (distances: 6 decimals of m).
    comment : str
        Lines written first, each prefixed by ``#``.

    Returns
    -------
    pathlib.Path
    """
    if elevation_unit not in ELEVATION_UNITS:
        raise ParameterError("elevation_unit", elevation_unit, "one of " + ", ".join(ELEVATION_UNITS))
    x = np.asarray(distance_m, dtype=float)
    z = np.asarray(elevation_m, dtype=float) / ELEVATION_UNITS[elevation_unit]
    lines = [f"# {c}" for c in comment.splitlines()] + [f"distance_m,elevation_{elevation_unit}"]
    lines += [f"{a:.6f},{b:.{decimals}f}" for a, b in zip(x, z)]
    p = Path(path)
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


__all__ = ["GAP_FACTOR", "read_road_csv", "write_road_csv"]
