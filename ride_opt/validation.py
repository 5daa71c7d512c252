"""Shared validators; each raises :class:`ride_opt.errors.ParameterError`."""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Sequence
from typing import Any, TypeVar

from ride_opt.errors import ParameterError

_T = TypeVar("_T")


def _as_float(field: str, value: object) -> float:
    # strict: a number, not a string ("40") or a boolean (true would read as 1.0)
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(field, value, "a real number (not a string or a boolean)")
    try:
        out = float(value)  # type: ignore[arg-type]  # any float()-able object; TypeError is caught
    except OverflowError:
        raise ParameterError(field, _digits(value), "a finite real number") from None
    except (TypeError, ValueError):
        raise ParameterError(field, value, "a real number") from None
    if not math.isfinite(out):
        raise ParameterError(field, value, "a finite real number")
    return out


def _digits(value: object) -> object:
    """A short stand-in for a huge integer in an error message."""
    text = str(value)
    return f"an integer of {len(text)} digits" if len(text) > 30 else value


def positive(field: str, value: object, unit: str = "") -> float:
    """Return ``value`` as float, requiring ``value > 0``."""
    out = _as_float(field, value)
    if out <= 0.0:
        raise ParameterError(field, value, f"a positive number{(' in ' + unit) if unit else ''}")
    return out


def non_negative(field: str, value: object, unit: str = "") -> float:
    """Return ``value`` as float, requiring ``value >= 0``."""
    out = _as_float(field, value)
    if out < 0.0:
        raise ParameterError(field, value, f"a number >= 0{(' in ' + unit) if unit else ''}")
    return out


def finite(field: str, value: object) -> float:
    """Return ``value`` as a finite float."""
    return _as_float(field, value)


def in_range(field: str, value: object, lo: float, hi: float, unit: str = "") -> float:
    """Return ``value`` as float, requiring ``lo <= value <= hi``."""
    out = _as_float(field, value)
    if not (lo <= out <= hi):
        u = f" {unit}" if unit else ""
        raise ParameterError(field, value, f"a number in [{lo:g}, {hi:g}]{u}")
    return out


def positive_int(field: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as int, requiring an integer ``>= minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (
            isinstance(value, float) and (not math.isfinite(value) or int(value) != value)):
        raise ParameterError(field, _digits(value), f"an integer >= {minimum}")
    out = int(value)
    if out < minimum:
        raise ParameterError(field, value, f"an integer >= {minimum}")
    return out


def one_of(field: str, value: _T, choices: Collection[_T]) -> _T:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ParameterError(field, value, "one of " + ", ".join(repr(c) for c in choices))
    return value


def check_table(source: str, where: str, data: object, allowed: Iterable[str],
                required: Sequence[str] = ()) -> dict[str, Any]:
    """Check one table of a problem file: a mapping, no unknown keys, every required key present.

    The one schema helper of the problem-file readers (trucks, sweeps, design problems,
    MPC problems): every message names the file, the key and what is allowed.

    Parameters
    ----------
    source : str
        The file (or ``"<mapping>"``), the first word of every message.
    where : str
        The table's name: ``""`` for the top level, else e.g. ``"axes"`` or ``"axes.seeds"``.
    data : object
        The parsed table.
    allowed : sequence or set of str
        Keys it may hold (a set is listed sorted, a sequence in its order).
    required : sequence of str
        Keys it must hold.

    Returns
    -------
    dict
        ``data``.

    Raises
    ------
    ProblemFileError
    """
    from ride_opt.errors import ProblemFileError

    place = f"[{where}]" if where else "the top level"
    if not isinstance(data, dict):
        raise ProblemFileError(f"{source}: {place} must be a table, got {type(data).__name__}")
    names = sorted(allowed) if isinstance(allowed, (set, frozenset)) else list(allowed)
    unknown = sorted(set(data) - set(names))
    if unknown:
        key = f"{where}.{unknown[0]}" if where else unknown[0]
        raise ProblemFileError(f"{source}: unknown key {key!r} in {place}; allowed: {', '.join(names)}")
    missing = [k for k in required if k not in data]
    if missing:
        key = f"{where}.{missing[0]}" if where else missing[0]
        raise ProblemFileError(f"{source}: missing key {key!r} in {place} (required: {', '.join(required)})")
    return data
