"""Checks of arguments and command-line flags, run before any work starts.

Every check raises :class:`ride_opt.errors.ParameterError` whose field is the name it is given: the
argument of a :mod:`ride_opt.api` function (``duration_s``, ``plots_dir``) or the flag the user typed
(``--duration``, ``--plots``; the command line maps the API's argument names to its flags with
:func:`fields_as_flags`), so an error is one line such as
``ride-opt ride: error: --duration = 1e9 is invalid: expected a number in [3, 3600] s ...``.
The numeric bounds are those of :mod:`ride_opt.limits`.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

from ride_opt import limits
from ride_opt.errors import ParameterError


def _show(value: Any) -> Any:
    return f"{value:g}" if isinstance(value, float) else value


class _Shown(str):
    """A value shown without quotes in the error message (``1e+09`` rather than ``'1e+09'``)."""

    def __repr__(self) -> str:
        return str(self)


def _err(flag: str, value: Any, allowed: str) -> ParameterError:
    return ParameterError(flag, _Shown(_show(value)) if isinstance(value, (int, float)) else value, allowed)


def number(flag: str, value: Any, lo: float, hi: float, unit: str = "", lo_open: bool = False,
           hi_open: bool = False) -> float:
    """Return ``value`` (a float) if it is finite and within ``[lo, hi]`` (open ends as asked)."""
    u = f" {unit}" if unit else ""
    allowed = f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{u}"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(flag, value, allowed)
    if value < lo or value > hi or (lo_open and value == lo) or (hi_open and value == hi):
        raise _err(flag, value, allowed)
    return float(value)


def integer(flag: str, value: Any, lo: int, hi: int) -> int:
    """Return ``value`` if it is an integer in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise _err(flag, value, f"an integer in [{lo}, {hi}]")
    return value


def seeds(flag: str, values: Iterable[Any]) -> list[int]:
    """Return a list of distinct integer seeds >= 0 (at most :data:`ride_opt.limits.SEEDS`)."""
    values = list(values)
    if not values or len(values) > limits.SEEDS:
        raise _err(flag, f"{len(values)} seeds", f"1 to {limits.SEEDS} seeds")
    for s in values:
        seed(flag, s)
    if len(set(values)) != len(values):
        raise _err(flag, values, "distinct seeds")
    return values


def seed(flag: str, value: Any) -> int:
    """A road seed: an integer >= 0 (below 2**63)."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**63:
        raise _err(flag, value, "an integer >= 0 (below 2**63)")
    return value


def speed_mph(flag: str, value: Any) -> float:
    return number(flag, value, *limits.SPEED_MPH, "mph")


def duration(flag: str, value: Any, method: str = "time") -> float:
    """Simulated time (time domain) or the window of the expected maxima (frequency domain)."""
    if method == "frequency":
        return number(flag, value, *limits.FREQUENCY_DURATION_S, "s (frequency domain: the window of the expected "
                      "maximum stroke and bump-stop contacts)")
    return number(flag, value, *limits.TIME_DURATION_S, f"s (the {limits.SETTLE_S:g} s start-up transient and at "
                  f"least the {limits.MTVV_WINDOW_S:g} s window of the MTVV)")


def steps(flag: str, duration_s: float, dt_s: float) -> int:
    """Refuse a run of more than :data:`ride_opt.limits.STEPS` control steps."""
    n = duration_s / dt_s
    if n > limits.STEPS:
        raise _err(flag, duration_s, f"at most {limits.STEPS} control steps (duration / dt = {n:.3g} "
                                     f"with dt = {dt_s:g} s)")
    return int(round(n))


def workers(flag: str, value: Any) -> int | None:
    """``None`` (all cores) or an integer in [1, 256]."""
    return None if value is None else integer(flag, value, 1, 256)


def _short(path: Any) -> str:
    text = str(path)
    return text if len(text) <= 80 else text[:40] + f"... ({len(text)} characters)"


def output_dir(flag: str, path: str | os.PathLike[str] | None) -> Path | None:
    """Check, before any work, that ``path`` is or can become a writable directory.

    The check writes: a probe file is created (and removed) in the directory, and a missing
    directory is created for it (and removed again with the parents it needed), so a location
    that refuses files although its permissions allow them (``/sys``, ``/proc``, a read-only
    mount, root on a read-only folder) is refused here, not after the work.
    """
    if path is None:
        return None
    try:
        return _output_dir(flag, path)
    except OSError as exc:
        raise _err(flag, _short(path), f"a usable directory path ({exc.strerror or exc})") from None


def output_file(flag: str, path: str | os.PathLike[str] | None, suffix: str | None = None) -> Path | None:
    """Check, before any work, that the file ``path`` can be written (its folder as :func:`output_dir`).

    An existing file is opened for appending and closed, nothing written; ``suffix`` (e.g. ``".png"``) is the required file name ending.
    """
    if path is None:
        return None
    text = str(path)
    if text.strip() == "" or text.endswith(("/", os.sep)):
        raise _err(flag, text, "a file name")
    if suffix and not text.lower().endswith(suffix):
        raise _err(flag, _short(text), f"a {suffix} file name")
    p = Path(path)
    try:
        if p.is_dir():
            raise _err(flag, _short(text), "a file name (this path is a directory)")
        if p.exists():
            if not p.is_file():
                raise _err(flag, _short(text), "a regular file (this path is a device, FIFO or socket)")
            with open(p, "ab"):   # opened for writing, nothing written: it is rewritten in place
                pass
            return p
    except OSError as exc:
        raise _err(flag, _short(text), f"a file that can be written ({exc.strerror or exc})") from None
    folder = p.absolute().parent
    try:
        output_dir(flag, folder)
    except ParameterError as exc:
        raise _err(flag, _short(text), f"a file whose folder {_short(folder)!r} is {exc.allowed}") from None
    return p


def _output_dir(flag: str, path: str | os.PathLike[str]) -> Path:
    import tempfile

    p = Path(path)
    if str(path).strip() == "":
        raise _err(flag, path, "a directory path")
    if p.exists():
        if not p.is_dir():
            raise _err(flag, _short(path), "a directory (this path is a file)")
        try:
            fd, probe = tempfile.mkstemp(prefix=".ride-opt-probe-", dir=p)
        except OSError as exc:
            raise _err(flag, _short(path), f"a writable directory ({exc.strerror or exc})") from None
        os.close(fd)
        os.unlink(probe)
        return p
    missing = []
    anc = p.absolute()
    while not anc.exists():
        missing.append(anc)
        anc = anc.parent
    if not anc.is_dir():
        raise _err(flag, _short(path), f"a directory path (its parent {_short(anc)!r} is a file)")
    created = []
    try:
        for d in reversed(missing):
            d.mkdir()
            created.append(d)
        fd, probe = tempfile.mkstemp(prefix=".ride-opt-probe-", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise _err(flag, _short(path), f"a directory that can be created in {_short(anc)!r} "
                                       f"({exc.strerror or exc})") from None
    finally:
        for d in reversed(created):
            with contextlib.suppress(OSError):
                d.rmdir()
    return p


@contextlib.contextmanager
def fields_as_flags(flags: Mapping[str, str]) -> Iterator[None]:
    """Within the block, a :class:`ParameterError` of a library field is re-raised with the user's flag.

    ``flags`` maps field names (``"latency_ms"``) to the flags that set them (``"--sensor-latency-ms"``),
    so the error names what the user typed, never an internal field.
    """
    from ride_opt.errors import RoadFileError

    try:
        yield
    except ParameterError as exc:
        if exc.field in flags:
            raise ParameterError(flags[exc.field], exc.value, exc.allowed) from None
        raise
    except RoadFileError as exc:
        if exc.field is not None and exc.field in flags:
            raise exc.for_field(flags[exc.field]) from None
        raise


def input_path(flag: str, path: Any) -> Any:
    """An input given as a path must not be a directory (names are resolved by the library)."""
    if path is None:
        return path
    try:
        is_dir = Path(path).is_dir()
    except OSError as exc:
        raise _err(flag, _short(path), f"a usable file path or a name ({exc.strerror})") from None
    if is_dir:
        raise _err(flag, str(path), "a problem file (.toml) or a name (this path is a directory)")
    return path
