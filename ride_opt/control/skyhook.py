"""Semi-active skyhook seat damper (thesis §5.2, eq. 5.13-5.17).

The ideal skyhook damper of optimal policy 1 (eq. 5.8) pushes on the seated mass
with ``-c_sky * v_abs``.  A semi-active damper between seat and mount can only
produce ``-c * v_rel`` with ``c >= 0``; it emulates the skyhook force whenever the two
have the same sign (eq. 5.14-5.15) and otherwise does the least it can (eq. 5.16),
which for a real damper is its minimum ``c_min`` (eq. 5.17)::

    c = clip(c_sky * v_abs / v_rel, c_min, c_max)   if v_abs * v_rel > 0
    c = c_min                                        otherwise

The absolute velocity ``v_abs`` is not measured: it is estimated from the seat
accelerometer by the band-limited integrator of
:class:`ride_opt.control.filters.IntegratingFilter` (§5.2, "2nd order integral
filter").  The law is model-agnostic: it uses only the measured seat acceleration
and stroke rate and the gain ``c_sky``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.control.base import SeatController
from ride_opt.control.filters import IntegratingFilter

if TYPE_CHECKING:
    from ride_opt.control.base import SeatMeasurement
    from ride_opt.control.rls import RLSResult

#: ``sqrt(2 m k)`` for the thesis seat (m = 106.7 kg, k = 2500 N/m), eq. 5.12, N s/m
C_SKY_DEFAULT = math.sqrt(2.0 * 106.7 * 2500.0)


def optimal_damping(mass_kg: float, k_N_per_m: float) -> float:
    """Optimal skyhook / passive damping ``sqrt(2 m k)`` (eq. 5.12, app. D), N s/m."""
    m = val.positive("mass_kg", mass_kg, "kg")
    k = val.positive("k_N_per_m", k_N_per_m, "N/m")
    return math.sqrt(2.0 * m * k)


def skyhook_demand(v_abs: float, v_rel: float, c_sky: float, c_min: float, c_max: float, v_eps: float = 1e-6) -> float:
    """Semi-active skyhook damping demand, eq. 5.15-5.17, N s/m.

    Parameters
    ----------
    v_abs, v_rel : float
        Absolute seat velocity and stroke rate, m/s.
    c_sky : float
        Skyhook gain, N s/m.
    c_min, c_max : float
        Damper limits, N s/m.
    v_eps : float
        Stroke-rate magnitude below which ``|v_rel|`` is replaced by ``v_eps`` in the
        ratio (guard against division by ~0; the damper force ``c v_rel`` is then
        negligible whatever ``c``).

    Notes
    -----
    Eq. 5.16 asks ``c = 0`` when ``v_abs v_rel <= 0``; the damper bottoms at ``c_min``.
    """
    if v_abs * v_rel > 0.0:
        c = c_sky * abs(v_abs) / max(abs(v_rel), v_eps)
        return c_max if c > c_max else (c_min if c < c_min else c)
    return c_min


class SkyhookController(SeatController):
    """Semi-active skyhook law, eq. 5.13-5.17, with the absolute velocity estimated by an integrating filter.

    Parameters
    ----------
    c_sky : float
        Skyhook damping, N s/m.  Default ``sqrt(2 m k) = 730.4`` (eq. 5.12, §5.3).
    limits : DamperLimits, optional
        Damper range (default 73-1460 N s/m, eq. 5.19).
    dt : float
        Control step, s.
    f_c : float
        High-pass corner of the velocity-estimating integrator, Hz (0.1).
    v_eps : float
        Stroke-rate guard for the ratio ``v_abs / v_rel``, m/s.
    """

    name = "skyhook"

    def __init__(self, c_sky=C_SKY_DEFAULT, limits=None, dt=0.01, f_c=0.1, v_eps=1e-6):
        super().__init__(limits=limits, dt=dt)
        self.c_sky = val.non_negative("c_sky", c_sky, "N s/m")
        self.v_eps = val.positive("v_eps", v_eps, "m/s")
        self.velocity_filter = IntegratingFilter(dt=self.dt, f_c=f_c)
        self.v_abs = 0.0
        self._n_sky = 0
        self._n = 0

    @classmethod
    def from_estimate(cls, estimate: RLSResult, **kwargs: Any) -> SkyhookController:
        """Skyhook with ``c_sky = sqrt(2 m_hat k_hat)`` from an RLS estimate (thesis §5.6, Fig. 5.18).

        ``estimate`` is an :class:`ride_opt.control.rls.RLSResult` (or anything with
        ``mass_kg`` and ``k_N_per_m`` attributes).
        """
        kwargs.setdefault("c_sky", optimal_damping(estimate.mass_kg, estimate.k_N_per_m))
        return cls(**kwargs)

    def reset(self) -> None:
        self.velocity_filter.reset()
        self.v_abs = 0.0
        self._n_sky = 0
        self._n = 0

    def estimate_velocity(self, seat_accel: float) -> float:
        """Advance the integrating filter by one sample and return ``v_abs``, m/s."""
        self.v_abs = self.velocity_filter.step(seat_accel)
        return self.v_abs

    def step(self, meas: SeatMeasurement) -> float:
        v_abs = self.estimate_velocity(meas.seat_accel)
        v_rel = float(meas.stroke_rate)
        lim = self.limits
        self._n += 1
        if v_abs * v_rel > 0.0:
            self._n_sky += 1
        return skyhook_demand(v_abs, v_rel, self.c_sky, lim.c_min, lim.c_max, self.v_eps)

    def diagnostics(self) -> dict[str, float]:
        return {"c_sky": self.c_sky, "steps": self._n,
                "fraction_skyhook_quadrant": self._n_sky / self._n if self._n else None}
