"""Exception hierarchy of ride_opt.

Every error raised for bad user input names the field, the value that was given and
what is allowed, so that the command line can print it as one line.
"""

from __future__ import annotations


class RideOptError(Exception):
    """Base class of all ride_opt errors."""


class ParameterError(RideOptError, ValueError):
    """A parameter, problem-file entry or argument is invalid.

    Parameters
    ----------
    field : str
        Dotted name of the offending field, e.g. ``"cab.k_front"``.
    value : object
        The value that was given.
    allowed : str
        Human-readable description of what is allowed.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is invalid: expected {allowed}")


class ProblemFileError(RideOptError, ValueError):
    """A problem file cannot be read (missing file, bad TOML, unknown keys)."""


class SolverError(RideOptError, RuntimeError):
    """A numerical solver failed in a way that cannot be reported as a status."""


class RoadFileError(ProblemFileError):
    """A road profile file (``.csv``, ``.crg``) cannot be used: the message names the file, the line or
    key and what is allowed (:mod:`ride_opt.excitation.road_files`).

    ``field`` is the argument that named the road (``"road"``, ``"cases[2].road"``) when the message starts
    with it, so a caller can name its own flag instead (:meth:`for_field`).
    """

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field

    def for_field(self, name: str) -> "RoadFileError":
        """The same error with its leading field replaced by ``name`` (e.g. the flag ``--road``)."""
        text = str(self)
        if self.field is not None and text.startswith(self.field + " "):
            text = name + text[len(self.field):]
        return RoadFileError(text, name)
