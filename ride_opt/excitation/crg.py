"""ASAM OpenCRG road files (``.crg``): the centre-line long section as an elevation profile.

Read: the text formats LRFI/LDFI (10/20-character fields, 8/4 per 80-character record, every data row
starting on a new record) and the binary formats KRBI/KDBI (big-endian float32/float64, rows packed,
the last 80-byte record padded with NaN); a ``$CT`` comment block, the ``$ROAD_CRG`` block
(``REFERENCE_LINE_INCREMENT`` required; ``REFERENCE_LINE_START_U``/``END_U``, ``START_Z``, ``START_S``,
``LONG_SECTION_V_RIGHT``/``LEFT``/``INCREMENT`` read), the ``$KD_Definition`` block (``#:`` format,
``U:`` virtual channels skipped, ``D:`` channels ``long section N`` or ``long section at v = X``,
``reference line slope``/``phi``/``banking``) and the data after the ``$$$$`` separator line.  Comments:
``*`` in column 1, ``!`` in-line; ``**unused**`` reads as 0 and ``*missing*`` (any field with a
leading ``*``) as NaN.  ``$ROAD_CRG_FILE`` includes and ``$ROAD_CRG_MODS`` modifiers are refused.

The profile is the long section on the reference line (``v = 0``, or interpolated between the two
nearest sections) plus the reference-line elevation: ``REFERENCE_LINE_START_Z`` and the integral of the
``reference line slope`` channel (the slope of the step arriving at each row).  Write:
:func:`write_road_crg`, one long section on a straight reference line.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ride_opt.errors import ParameterError, RoadFileError


def _fail(path: str | os.PathLike, where: str, what: str) -> RoadFileError:
    return RoadFileError(f"{path}: {where}: {what}" if where else f"{path}: {what}")



_CRG_FIELD = {"LRFI": (10, 8), "LDFI": (20, 4)}
_CRG_BINARY = {"KRBI": ">f4", "KDBI": ">f8"}


def _crg_sections(path, header_lines):
    sections: dict[str, list[tuple[int, str]]] = {}
    current = None
    for lineno, raw in header_lines:
        if raw.startswith("$"):
            kw = raw[1:].split("!", 1)[0].strip().upper()
            current = kw if kw and kw.strip("$") else None
            if current is not None:
                sections.setdefault(current, [])
            continue
        if current is None or current == "CT" or raw.startswith("*"):
            continue
        content = raw.split("!", 1)[0].strip()
        if content:
            sections[current].append((lineno, content))
    return sections


def _crg_keys(path, lines, block):
    keys = {}
    for lineno, content in lines:
        if "=" not in content:
            raise _fail(path, f"line {lineno}", f"{content!r} in ${block}: expected KEY = value")
        k, v = content.split("=", 1)
        try:
            keys[k.strip().upper()] = float(v.strip().replace("D", "e").replace("d", "e"))
        except ValueError:
            raise _fail(path, f"line {lineno}", f"${block} {k.strip()} = {v.strip()!r} is not a number") from None
    return keys


def _crg_value(raw):
    s = raw.strip()
    if raw == "**unused**":
        return 0.0
    if not s or not all(c in "0123456789+-.eEdD" for c in s):
        return float("nan")   # '*missing*' and other placeholders with a leading '*'
    return float(s.replace("D", "e").replace("d", "e"))


def read_road_crg(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, dict]:
    """Read the centre-line elevation profile of an ASAM OpenCRG file.

    Parameters
    ----------
    path : str or path-like
        The ``.crg`` file (LRFI, LDFI, KRBI or KDBI data).

    Returns
    -------
    distance_m : ndarray
        ``u`` of the reference line, m (``REFERENCE_LINE_START_U + i REFERENCE_LINE_INCREMENT``).
    elevation_m : ndarray
        Elevation on the reference line, m (long section at ``v = 0`` plus the reference-line
        elevation from ``REFERENCE_LINE_START_Z`` and the slope channel).
    columns : dict
        ``{"format": ..., "channel": ..., "v_m": ...}``.
    """
    from ride_opt.files import read_input_bytes

    data = read_input_bytes(path, "road file")
    header_lines = []
    pos, lineno, payload = 0, 0, None
    while pos < len(data):
        nl = data.find(b"\n", pos)
        end = len(data) if nl < 0 else nl
        lineno += 1
        line = data[pos:end].rstrip(b"\r").decode("latin-1")
        pos = end + 1
        if line.startswith("$$"):
            payload = data[pos:]
            data_line = lineno + 1
            break
        header_lines.append((lineno, line))
    if payload is None:
        raise _fail(path, "", "no $$$$ line: an OpenCRG file's data follow a line of $ signs")
    sec = _crg_sections(path, header_lines)
    if "ROAD_CRG" not in sec:
        raise _fail(path, "", "no $ROAD_CRG block (it must give REFERENCE_LINE_INCREMENT)")
    if "KD_DEFINITION" not in sec:
        raise _fail(path, "", "no $KD_Definition block (it defines the data channels, e.g. D:long section 1,m)")
    for blk in sec:
        if blk.startswith("ROAD_CRG_FILE") or blk == "ROAD_CRG_MODS" and sec[blk]:
            raise _fail(path, f"${blk}", "not supported here (file references and modifiers): write the road "
                                         "data into the file")
    keys = _crg_keys(path, sec["ROAD_CRG"], "ROAD_CRG")
    if "REFERENCE_LINE_INCREMENT" not in keys:
        raise _fail(path, "$ROAD_CRG", "REFERENCE_LINE_INCREMENT is missing (the spacing of the data rows along "
                                       "the reference line, m)")
    du = keys["REFERENCE_LINE_INCREMENT"]
    if not (math.isfinite(du) and du > 0):
        raise _fail(path, "$ROAD_CRG", f"REFERENCE_LINE_INCREMENT = {du:g}: expected a positive spacing in m")
    fmt = "KRBI"   # the default format of the OpenCRG loader
    channels: list[tuple[str, object]] = []
    v_explicit: list[bool] = []
    for ln, content in sec["KD_DEFINITION"]:
        if content.startswith("#:"):
            fmt = content[2:].strip().upper()
            if fmt not in _CRG_FIELD and fmt not in _CRG_BINARY:
                raise _fail(path, f"line {ln}", f"data format #:{fmt}: expected LRFI, LDFI, KRBI or KDBI")
        elif content.startswith("U:"):
            continue
        elif content.startswith("D:"):
            label = content[2:].split(",", 1)[0].strip()
            low = label.lower()
            if "long section" in low:
                m = re.match(r"long section\s+at\s+v\s*=\s*([-+0-9.eE]+)$", low)
                if m:
                    channels.append(("section", float(m.group(1))))
                    v_explicit.append(True)
                else:
                    m = re.match(r"long section\s+(\d+)$", low)
                    if not m:
                        raise _fail(path, f"line {ln}", f"channel {label!r}: expected 'long section N' or "
                                                        "'long section at v = X'")
                    channels.append(("section_index", int(m.group(1))))
                    v_explicit.append(False)
            elif "reference line slope" in low:
                channels.append(("slope", None))
            elif "reference line" in low:
                channels.append(("other", label))   # phi, banking: the plan view, not the long profile
            else:
                raise _fail(path, f"line {ln}", f"unknown channel {label!r} in $KD_Definition: expected 'long section "
                                                "...' or 'reference line phi/slope/banking'")
        else:
            raise _fail(path, f"line {ln}", f"{content!r} in $KD_Definition: expected #:FORMAT, U: or D: lines")
    sections = [i for i, c in enumerate(channels) if c[0].startswith("section")]
    if not sections:
        raise _fail(path, "$KD_Definition", "no 'D:long section' channel: the file has no elevation data")
    if any(v_explicit) and not all(v_explicit):
        raise _fail(path, "$KD_Definition", "mixes 'long section N' and 'long section at v = X' channels")
    nch = len(channels)
    raw = _crg_payload(path, payload, fmt, nch, data_line)
    nu = raw.shape[0]
    if nu < 2:
        raise _fail(path, "data", f"{nu} data rows after the $$$$ line: a profile needs at least 2")
    # v of each long section
    if all(v_explicit):
        v = np.array([channels[i][1] for i in sections])
    else:
        idx = np.array([channels[i][1] for i in sections], dtype=float)
        n = len(sections)
        right, left, inc = (keys.get(k) for k in ("LONG_SECTION_V_RIGHT", "LONG_SECTION_V_LEFT", "LONG_SECTION_V_INCREMENT"))
        if right is None and left is not None and inc is not None:
            right = left - (n - 1) * inc
        if inc is None and right is not None and left is not None and n > 1:
            inc = (left - right) / (n - 1)
        if right is None:
            if n % 2 == 0:
                raise _fail(path, "$ROAD_CRG", f"LONG_SECTION_V_RIGHT is missing and the {n} long sections have no "
                                               "middle one: give LONG_SECTION_V_RIGHT/LEFT or 'long section at v = X'")
            right, inc = -(n - 1) / 2.0, 1.0   # symmetric grid: the middle section is the reference line
        v = right + (idx - 1) * (inc if inc is not None else 0.0)
    order = np.argsort(v)
    v, cols = v[order], np.array(sections)[order]
    if v[0] > 0 or v[-1] < 0:
        raise _fail(path, "$KD_Definition", f"the long sections span v = {v[0]:g} to {v[-1]:g} m: none at or around "
                                            "the reference line v = 0")
    j = int(np.searchsorted(v, 0.0))
    if v[j] == 0.0:
        z, used = raw[:, cols[j]].copy(), [cols[j]]
    else:
        w1 = (0.0 - v[j - 1]) / (v[j] - v[j - 1])
        z, used = (1 - w1) * raw[:, cols[j - 1]] + w1 * raw[:, cols[j]], [cols[j - 1], cols[j]]
    bad = np.flatnonzero(~np.isfinite(z))
    if bad.size:
        r = int(bad[0])
        raise _fail(path, f"data row {r + 1}", "the centre-line long section is NaN (a *missing* or non-numeric "
                                               "field): fill the hole in the file")
    z_ref = np.full(nu, keys.get("REFERENCE_LINE_START_Z", 0.0))
    slope_ch = [i for i, c in enumerate(channels) if c[0] == "slope"]
    if slope_ch:
        s = raw[:, slope_ch[0]]
        if np.any(~np.isfinite(s[1:])):
            r = int(np.flatnonzero(~np.isfinite(s[1:]))[0]) + 2
            raise _fail(path, f"data row {r}", "reference line slope is NaN")
        z_ref = z_ref + np.concatenate([[0.0], np.cumsum(s[1:] * du)])   # slope of the step arriving at row i
    elif keys.get("REFERENCE_LINE_START_S", 0.0) != 0.0:
        z_ref = z_ref + keys["REFERENCE_LINE_START_S"] * du * np.arange(nu)
    u0 = keys.get("REFERENCE_LINE_START_U", 0.0)
    u = u0 + du * np.arange(nu)
    if "REFERENCE_LINE_END_U" in keys and abs(u[-1] - keys["REFERENCE_LINE_END_U"]) > 0.5 * du:
        raise _fail(path, "$ROAD_CRG", f"REFERENCE_LINE_END_U = {keys['REFERENCE_LINE_END_U']:g} m but {nu} data rows "
                                       f"at {du:g} m end at u = {u[-1]:g} m (a truncated or padded file?)")
    label = "long section at v = 0" if len(used) == 1 else f"long sections at v = {v[j - 1]:g}, {v[j]:g} (interpolated)"
    return u, z + z_ref, {"format": fmt, "channel": label, "increment_m": du}


def _crg_payload(path, payload: bytes, fmt: str, nch: int, data_line: int) -> np.ndarray:
    if fmt in _CRG_BINARY:
        size = np.dtype(_CRG_BINARY[fmt]).itemsize
        row = nch * size
        nu = len(payload) // row
        if nu == 0 or len(payload) - nu * row >= 80:
            raise _fail(path, "data", f"{len(payload)} bytes of {fmt} data are not whole rows of {nch} channels "
                                      f"x {size} bytes (a truncated file?)")
        arr = np.frombuffer(payload[:nu * row], dtype=_CRG_BINARY[fmt]).astype(float).reshape(nu, nch)
        # the last 80-byte record is padded with NaN: drop trailing all-NaN rows
        while arr.shape[0] and np.all(np.isnan(arr[-1])):
            arr = arr[:-1]
        return arr
    width, per = _CRG_FIELD[fmt]
    lines = payload.decode("latin-1").splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    per_row = -(-nch // per)
    if len(lines) % per_row:
        raise _fail(path, f"line {data_line + len(lines) - 1}", f"{len(lines)} data lines are not whole rows of "
                                                                 f"{per_row} line(s) for {nch} channels in {fmt}")
    nu = len(lines) // per_row
    out = np.empty((nu, nch))
    k = 0
    for r in range(nu):
        c = 0
        for _ in range(per_row):
            line = lines[k]
            for f in range(min(per, nch - c)):
                raw = line[f * width:(f + 1) * width]
                try:
                    out[r, c] = _crg_value(raw)
                except ValueError:
                    raise _fail(path, f"line {data_line + k}", f"field {f + 1} {raw!r} is not a number") from None
                c += 1
            k += 1
    return out


def _crg_field(v: float, fmt: str) -> str:
    width = _CRG_FIELD[fmt][0]
    if not math.isfinite(v):
        return "*missing*".ljust(width, "*")[:width]
    if fmt == "LDFI":
        return f"{0.0 if abs(v) < 1e-99 else v:{width}.13e}"
    for d in range(7, -1, -1):
        s = f"{v:{width}.{d}f}"
        if len(s) == width:
            return s
    return f"{v:{width}.3e}"


def write_road_crg(path: str | os.PathLike, distance_m: npt.ArrayLike, elevation_m: npt.ArrayLike,
                   fmt: str = "LRFI", comment: str = "") -> Path:
    """Write a profile as an ASAM OpenCRG text file: one long section on a straight reference line.

    Parameters
    ----------
    path : str or path-like
        Output file.
    distance_m : array_like
        Uniformly spaced distances, m (the ``u`` of the reference line).
    elevation_m : array_like
        Elevations, m.
    fmt : {"LRFI", "LDFI"}
        10-character fields (7 decimals of m) or 20-character fields (14 significant digits).
    comment : str
        Text of the ``$CT`` block.

    Returns
    -------
    pathlib.Path
    """
    if fmt not in _CRG_FIELD:
        raise ParameterError("fmt", fmt, "LRFI or LDFI")
    x = np.asarray(distance_m, dtype=float)
    z = np.asarray(elevation_m, dtype=float)
    d = np.diff(x)
    du = float(np.mean(d))
    if np.max(np.abs(d - du)) > 1e-9 * max(1.0, abs(x[-1])):
        raise ParameterError("distance_m", "non-uniform spacing", "uniformly spaced distances (CRG rows are u0 + i du)")
    lines = ["$CT"] + (comment.splitlines() or [""]) + [
        "$", "$ROAD_CRG",
        f"REFERENCE_LINE_START_U   = {x[0]:.6f}",
        f"REFERENCE_LINE_END_U     = {x[-1]:.6f}",
        f"REFERENCE_LINE_INCREMENT = {du:.9g}",
        "$", "$KD_Definition", f"#:{fmt}", "D:long section at v = 0.000,m", "$",
        "$" * 80]
    lines += [_crg_field(v, fmt) for v in z]
    p = Path(path)
    p.write_text("\n".join(lines) + "\n", encoding="latin-1")
    return p


__all__ = ["read_road_crg", "write_road_crg"]
