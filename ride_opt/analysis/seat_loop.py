"""Closed-loop simulation of the 1-d.o.f. seat driven by a base-acceleration record.

This is the thesis' MPC setting (§5.9, app. E): the seat-mount acceleration is
recorded (e.g. from a 15-d.o.f. truck run, or synthesised) and the seat with its
controller is simulated on top of it.  The nonlinear seat spring (bump stops) is
integrated with classical RK4 sub-steps inside each control step, with the damping
``c`` and the base acceleration held over the step (zero-order hold, as the
controller's own discretisation assumes).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ride_opt import validation as val
from ride_opt.control.base import CommandGuard, SeatController, SeatMeasurement
from ride_opt.errors import ParameterError
from ride_opt.models.seat import SeatParameters, count_contacts, seat_spring_force


@dataclass
class SeatRunResult:
    """Time histories and metrics of a closed-loop seat run.

    Attributes
    ----------
    t : ndarray
        Control-step times, s.
    stroke, stroke_rate, seat_accel, base_accel, damping : ndarray
        Histories at the control steps (m, m/s, m/s^2, m/s^2, N s/m), at the start of each
        step; ``damping`` is the value applied over the step (the command clipped to the limits;
        the safe law for a NaN/inf command, counted in ``diagnostics["nonfinite_commands"]``).
    commanded_damping : ndarray
        What the controller returned each step, before clipping, N s/m.
    seat_force : ndarray
        Suspension force (spring with bump stops plus damper) the integrator applies to the
        seat mass at the start of each step, N, positive pulling the mass back
        (``m a_seat = -seat_force``).
    wall_s : float
        Wall time of the run, s.
    diagnostics : dict
        Controller diagnostics (solve times, fallbacks, ...).
    """

    t: np.ndarray
    stroke: np.ndarray
    stroke_rate: np.ndarray
    seat_accel: np.ndarray
    base_accel: np.ndarray
    damping: np.ndarray
    commanded_damping: np.ndarray
    seat_force: np.ndarray
    z_linear_m: float
    wall_s: float
    diagnostics: dict = field(default_factory=dict)

    @property
    def rms_accel(self) -> float:
        """Unweighted RMS seat acceleration, m/s^2."""
        return float(np.sqrt(np.mean(self.seat_accel**2)))

    @property
    def max_stroke(self) -> float:
        """Largest absolute stroke, m."""
        return float(np.max(np.abs(self.stroke)))

    @property
    def bump_stop_contacts(self) -> int:
        """Number of entries into the bump-stop region ``|stroke| > z_linear``."""
        return count_contacts(self.stroke, self.z_linear_m)

    def to_dict(self) -> dict[str, Any]:
        return {
            "rms_accel_m_s2": self.rms_accel,
            "max_stroke_m": self.max_stroke,
            "bump_stop_contacts": self.bump_stop_contacts,
            "wall_s": self.wall_s,
            "diagnostics": self.diagnostics,
        }


def simulate_seat(controller: SeatController, base_accel: npt.ArrayLike, dt: float, seat: SeatParameters | None = None,
                  x0: tuple[float, float] = (0.0, 0.0), substeps: int = 4) -> SeatRunResult:
    """Simulate the nonlinear 1-d.o.f. seat with ``controller`` in the loop.

    Parameters
    ----------
    controller : SeatController
        Returns ``c`` each step; the result is clipped to its limits (eq. 5.17).
    base_accel : array_like
        Base (seat-mount) acceleration at the control steps, m/s^2.
    dt : float
        Control step, s.
    seat : SeatParameters, optional
    x0 : (float, float)
        Initial stroke and stroke rate.
    substeps : int
        RK4 sub-steps per control step.
    """
    seat = seat if seat is not None else SeatParameters()
    dt = val.positive("dt", dt, "s")
    substeps = val.positive_int("substeps", substeps)
    w = np.asarray(base_accel, dtype=float).ravel()
    if w.size < 2 or not np.all(np.isfinite(w)):
        raise ParameterError("base_accel", f"array of {w.size} samples", "at least 2 finite samples")
    n = w.size
    N = int(getattr(controller, "preview_steps", 0))
    w_pad = np.concatenate([w, np.full(max(N, 1), w[-1])])
    m, k, stop = seat.mass_kg, seat.k_N_per_m, seat.bump_stop
    h = dt / substeps

    def force(z: Any, v: Any, c: Any) -> float:
        return seat_spring_force(z, k, stop) + c * v

    def accel(z: Any, v: Any, c: Any, wk: Any) -> tuple[float, float]:
        a_s = -force(z, v, c) / m
        return a_s, a_s - wk

    z, v = float(x0[0]), float(x0[1])
    out = np.zeros((n, 7))
    controller.reset()
    guard = CommandGuard(controller, stop.z_linear_m)
    t0 = time.perf_counter()
    for i in range(n):
        preview = w_pad[i:i + N].copy() if N > 0 else None
        # the accelerometer sees the acceleration produced by the damping of the previous step
        c_prev = out[i - 1, 4] if i > 0 else controller.limits.c_passive
        a_meas = -(seat_spring_force(z, k, stop) + c_prev * v) / m
        meas = SeatMeasurement(t=i * dt, seat_accel=float(a_meas), stroke=z, stroke_rate=v, preview=preview)
        c_cmd = controller.step(meas)
        c = guard(c_cmd, z)
        f_now = force(z, v, c)
        out[i] = (z, v, -f_now / m, w[i], c, c_cmd, f_now)
        wk = w[i]
        for _ in range(substeps):
            _, k1v = accel(z, v, c, wk)
            k1z = v
            _, k2v = accel(z + 0.5 * h * k1z, v + 0.5 * h * k1v, c, wk)
            k2z = v + 0.5 * h * k1v
            _, k3v = accel(z + 0.5 * h * k2z, v + 0.5 * h * k2v, c, wk)
            k3z = v + 0.5 * h * k2v
            _, k4v = accel(z + h * k3z, v + h * k3v, c, wk)
            k4z = v + h * k3v
            z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
            v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    wall = time.perf_counter() - t0
    return SeatRunResult(
        t=np.arange(n) * dt, stroke=out[:, 0], stroke_rate=out[:, 1], seat_accel=out[:, 2],
        base_accel=out[:, 3], damping=out[:, 4], commanded_damping=out[:, 5], seat_force=out[:, 6],
        z_linear_m=stop.z_linear_m, wall_s=wall, diagnostics={**(controller.diagnostics() or {}), **guard.diagnostics()},
    )
