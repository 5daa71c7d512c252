"""The seat-controller interface shared by every semi-active law and the MPC.

A controller sees only what a real seat controller measures (thesis §5.2, §5.5):
the absolute seat acceleration and the suspension stroke, the stroke rate derived
from it, and, for preview controllers, a preview of the seat-mount (base)
acceleration.  It returns the damping coefficient ``c`` of eq. 5.13, which the
simulator clips to ``[c_min, c_max]`` (eq. 5.17-5.19) in any case.

A command that is not a finite number (NaN, +inf, -inf) is not a damping: the
simulators do not clip it but apply the *safe law* (:func:`safe_law_damping`, the
same rule as the MPC controllers' last resort: ``c_max`` when the stroke is within
80 % of the stroke bound, otherwise ``c_passive``) and count the step
(:class:`CommandGuard`, diagnostics key ``nonfinite_commands``).

Sign conventions are those of :mod:`ride_opt.models.seat`: ``stroke = z_s - z_base``,
damper force on the seated mass ``-c * stroke_rate``; with ``c >= 0`` the damper can
never do positive work (the dissipativity constraints of eq. E.11).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.errors import ParameterError
from ride_opt.models.seat import SeatParameters

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from ride_opt.control.mpc.controller import SeatMPC


@dataclass(frozen=True)
class DamperLimits:
    """Semi-active damper range (eq. 5.17-5.19), N s/m.

    Defaults: ``c_passive = 730``, ``c_min = 0.1 c_passive = 73``,
    ``c_max = 2 c_passive = 1460``.
    """

    c_min: float = 73.0
    c_max: float = 1460.0
    c_passive: float = 730.0

    def __post_init__(self):
        val.non_negative("c_min", self.c_min, "N s/m")
        val.positive("c_max", self.c_max, "N s/m")
        val.positive("c_passive", self.c_passive, "N s/m")
        if self.c_min > self.c_max:
            raise ParameterError("c_min", self.c_min, f"<= c_max = {self.c_max}")

    def clip(self, c: float) -> float:
        """Clip a demanded damping to ``[c_min, c_max]`` (eq. 5.17).

        A non-finite command (NaN, +inf, -inf) is returned as NaN, never mapped to a
        bound: the simulators' :class:`CommandGuard` counts it and applies the safe law.
        """
        c = float(c)
        if not math.isfinite(c):
            return float("nan")
        return min(max(c, self.c_min), self.c_max)


#: safe law: c_max once |stroke| reaches this fraction of the stroke bound
SAFE_FRACTION = 0.8


def safe_law_damping(limits: DamperLimits, stroke: float, z_lim: float) -> float:
    """The documented safe law: ``c_max`` if ``|stroke| >= 0.8 z_lim`` (stop the motion), else ``c_passive``.

    The last resort of every MPC variant when no converged solution of its problem (hard or
    with the stroke bound E.12 softened) exists, and of the simulators for a non-finite command.
    ``c_max`` and ``c_passive`` are those of eq. 5.17-5.19 (Table A.4: 1460 and 730 N s/m).
    """
    return limits.c_max if abs(float(stroke)) >= SAFE_FRACTION * z_lim else limits.c_passive


class CommandGuard:
    """Turn a controller's command into the applied damping, counting non-finite commands.

    A finite command is clipped to the limits (eq. 5.17).  A NaN or infinite one
    (or one the controller's own clipping returned as NaN) gets the safe law
    (:func:`safe_law_damping`) with the controller's stroke bound ``z_lim`` if it has
    one, else ``z_lim_default`` (the bump stops' free travel in the simulators).

    Parameters
    ----------
    controller : SeatController
    z_lim_default : float
        Stroke bound for the safe law of controllers without ``z_lim``, m.
    """

    def __init__(self, controller, z_lim_default):
        self.limits = controller.limits
        self.z_lim = float(getattr(controller, "z_lim", None) or z_lim_default)
        self.nonfinite = 0

    def __call__(self, c_cmd, stroke):
        c = self.limits.clip(c_cmd)
        if math.isfinite(c):
            return c
        self.nonfinite += 1
        return safe_law_damping(self.limits, stroke, self.z_lim)

    def diagnostics(self) -> dict[str, int]:
        """``{"nonfinite_commands": n}``: steps whose command was NaN/inf and got the safe law."""
        return {"nonfinite_commands": self.nonfinite}


@dataclass(frozen=True)
class SeatMeasurement:
    """What the seat controller receives at one control step.

    Attributes
    ----------
    t : float
        Time, s.
    seat_accel : float
        Absolute vertical seat acceleration, m/s^2 (accelerometer on the seat).
    stroke : float
        Suspension stroke ``z_s - z_base``, m (stroke sensor).
    stroke_rate : float
        Stroke rate, m/s (differentiated stroke signal).
    preview : ndarray or None
        For preview controllers: base (seat-mount) acceleration at the current and
        the next ``N-1`` control steps, m/s^2 (thesis §5.9: exact preview).
    """

    t: float
    seat_accel: float
    stroke: float
    stroke_rate: float
    preview: npt.NDArray[np.float64] | None = None


class SeatController(ABC):
    """Base class of semi-active seat-damper controllers.

    Subclasses implement :meth:`step`; they may override :meth:`reset` and
    :meth:`diagnostics`.  ``preview_steps`` is the number of preview samples the
    controller needs (0 for non-preview laws).
    """

    name = "controller"
    preview_steps = 0

    def __init__(self, limits=None, dt=0.01):
        self.limits = limits if limits is not None else DamperLimits()
        self.dt = val.positive("dt", dt, "s")

    def reset(self) -> None:
        """Reset internal state before a new run."""

    @abstractmethod
    def step(self, meas: SeatMeasurement) -> float:
        """Return the damping coefficient for this control step, N s/m."""

    def diagnostics(self) -> dict[str, Any]:
        """Return a dict of run statistics (solve times, fallbacks, ...)."""
        return {}


class PassiveController(SeatController):
    """Passive seat damper: ``c = c_passive`` (Table A.4: 730 N s/m)."""

    name = "passive"

    def step(self, meas: SeatMeasurement) -> float:
        return self.limits.c_passive


@dataclass
class StepTimer:
    """Collects per-step wall times (s) of a controller."""

    times: list = field(default_factory=list)

    def add(self, seconds: float) -> None:
        self.times.append(float(seconds))

    def summary(self) -> dict[str, float | None]:
        if not self.times:
            return {"median_ms": None, "p99_ms": None, "max_ms": None, "steps": 0}
        import numpy as np

        arr = np.asarray(self.times) * 1e3
        return {
            "median_ms": float(np.median(arr)),
            "p99_ms": float(np.percentile(arr, 99)),
            "max_ms": float(arr.max()),
            "steps": int(arr.size),
        }


class FixedDampingController(SeatController):
    """Constant damping ``c`` (e.g. the damper held at ``c_min`` during RLS estimation, §5.5)."""

    name = "fixed"

    def __init__(self, c, limits=None, dt=0.01):
        super().__init__(limits=limits, dt=dt)
        self.c = self.limits.clip(val.non_negative("c", c, "N s/m"))

    def step(self, meas: SeatMeasurement) -> float:
        return self.c


class SafeLawController(SeatController):
    """The safe law (:func:`safe_law_damping`) at every step: the MPC variants' last resort on its own.

    The reference of what the fallback rule of the MPC controllers guarantees when their stroke
    bound ``z_lim`` is unreachable (``tests/test_mpc_unreachable_stroke.py``).
    """

    name = "safe_law"

    def __init__(self, z_lim=0.07, limits=None, dt=0.01):
        super().__init__(limits=limits, dt=dt)
        self.z_lim = val.positive("z_lim", z_lim, "m")

    def step(self, meas: SeatMeasurement) -> float:
        return safe_law_damping(self.limits, meas.stroke, self.z_lim)


class PreviewSeatController(SeatController):
    """Base of the preview (MPC) controllers: a seat model, limits from it, horizon and stroke bound.

    Every subclass answers a step the same documented way (:mod:`ride_opt.control.mpc.fallback`):
    the converged hard problem (stroke bound ``|z_i| <= z_lim``, eq. 5.28 / E.12); if the bound is
    unreachable or that solve fails, the converged exact-penalty problem (E.12 softened with an
    L1/L-infinity slack: the minimum-violation plan), counted in ``soft_steps``; if no converged
    solution exists, the safe law :func:`safe_law_damping`, counted in ``safe_law``.  A solver
    iterate that did not converge is never applied.

    Parameters
    ----------
    horizon : int
        Prediction = preview horizon N, steps (Table 5.3: 10 at 0.01 s).
    dt : float
        Control step, s.
    z_lim : float
        Hard stroke bound of eq. E.12, m.
    seat : SeatParameters, optional
        The controller's seat model (default Table A.2/A.4).
    limits : DamperLimits, optional
        Default: the seat's ``c_min``, ``c_max``, ``c_passive``.
    """

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None):
        self.seat = seat if seat is not None else SeatParameters()
        if limits is None:
            limits = DamperLimits(c_min=self.seat.c_min, c_max=self.seat.c_max, c_passive=self.seat.c_passive)
        super().__init__(limits=limits, dt=dt)
        self.horizon = val.positive_int("horizon", horizon)
        self.preview_steps = self.horizon
        self.z_lim = val.positive("z_lim", z_lim, "m")

    def __init_subclass__(cls, **kwargs):
        """Every MPC's ``reset`` also zeroes, and its ``diagnostics`` also reports, the preview counters."""
        super().__init_subclass__(**kwargs)
        if "reset" in cls.__dict__:
            own_reset = cls.__dict__["reset"]

            def reset(self: SeatMPC, _own: Any = own_reset) -> None:
                _own(self)
                self.bad_preview_steps = 0
                self.bad_preview_samples = 0
            reset.__doc__ = own_reset.__doc__
            cls.reset = reset
        if "diagnostics" in cls.__dict__:
            own_diag = cls.__dict__["diagnostics"]

            def diagnostics(self: SeatMPC, _own: Any = own_diag) -> dict[str, Any]:
                out = _own(self)
                out["bad_preview_steps"] = int(getattr(self, "bad_preview_steps", 0))
                out["bad_preview_samples"] = int(getattr(self, "bad_preview_samples", 0))
                return out
            diagnostics.__doc__ = own_diag.__doc__
            cls.diagnostics = diagnostics

    def padded_preview(self, preview: npt.ArrayLike | None) -> npt.NDArray[np.float64]:
        """The preview as exactly ``horizon`` samples: truncated, or held at its last value (zeros if none).

        A sample that is not finite (a failed sensor, a gap in the recording) is replaced by the
        last finite sample before it in the window (0, no disturbance, if there is none), the same
        way for every MPC variant, and counted: ``bad_preview_steps`` (control steps with at least
        one such sample) and ``bad_preview_samples`` in :meth:`diagnostics`.
        """
        import numpy as np

        N = self.horizon
        w = np.zeros(N)
        if preview is not None:
            pv = np.asarray(preview, dtype=float).ravel()[:N]
            w[:pv.size] = pv
            if 0 < pv.size < N:
                w[pv.size:] = pv[-1]
            bad = ~np.isfinite(w)
            if bad.any():
                self.bad_preview_steps = getattr(self, "bad_preview_steps", 0) + 1
                self.bad_preview_samples = getattr(self, "bad_preview_samples", 0) + int(bad.sum())
                last = 0.0
                for i in range(N):
                    if bad[i]:
                        w[i] = last
                    else:
                        last = w[i]
        return w
