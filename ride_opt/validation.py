"""Shared validators; each raises :class:`ride_opt.errors.ParameterError`."""

import math

from ride_opt.errors import ParameterError


def _as_float(field, value):
    # strict: a number, not a string ("40") or a boolean (true would read as 1.0)
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(field, value, "a real number (not a string or a boolean)")
    try:
        out = float(value)
    except OverflowError:
        raise ParameterError(field, _digits(value), "a finite real number") from None
    except (TypeError, ValueError):
        raise ParameterError(field, value, "a real number") from None
    if not math.isfinite(out):
        raise ParameterError(field, value, "a finite real number")
    return out


def _digits(value):
    """A short stand-in for a huge integer in an error message."""
    text = str(value)
    return f"an integer of {len(text)} digits" if len(text) > 30 else value


def positive(field, value, unit=""):
    """Return ``value`` as float, requiring ``value > 0``."""
    out = _as_float(field, value)
    if out <= 0.0:
        raise ParameterError(field, value, f"a positive number{(' in ' + unit) if unit else ''}")
    return out


def non_negative(field, value, unit=""):
    """Return ``value`` as float, requiring ``value >= 0``."""
    out = _as_float(field, value)
    if out < 0.0:
        raise ParameterError(field, value, f"a number >= 0{(' in ' + unit) if unit else ''}")
    return out


def finite(field, value):
    """Return ``value`` as a finite float."""
    return _as_float(field, value)


def in_range(field, value, lo, hi, unit=""):
    """Return ``value`` as float, requiring ``lo <= value <= hi``."""
    out = _as_float(field, value)
    if not (lo <= out <= hi):
        u = f" {unit}" if unit else ""
        raise ParameterError(field, value, f"a number in [{lo:g}, {hi:g}]{u}")
    return out


def positive_int(field, value, minimum=1):
    """Return ``value`` as int, requiring an integer ``>= minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (
            isinstance(value, float) and (not math.isfinite(value) or int(value) != value)):
        raise ParameterError(field, _digits(value), f"an integer >= {minimum}")
    out = int(value)
    if out < minimum:
        raise ParameterError(field, value, f"an integer >= {minimum}")
    return out


def one_of(field, value, choices):
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ParameterError(field, value, "one of " + ", ".join(repr(c) for c in choices))
    return value
