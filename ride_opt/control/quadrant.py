"""Semi-active quadrant (Rakheja-Sankar) seat damper (thesis §5.10, eq. 5.31-5.36).

The spring force on the seated mass is ``-k z_rel`` and the damper force ``-c v_rel``.

* When they act in the same direction (``z_rel v_rel > 0``, eq. 5.31) they add up;
  the damper should exert no force (eq. 5.32): ``c = 0``, i.e. ``c_min`` in practice.
* When they oppose (``z_rel v_rel < 0``, eq. 5.33) the damper should cancel the
  spring force (eq. 5.34): ``c v_rel = -k z_rel``, so ``c = -k z_rel / v_rel`` (eq. 5.35),
  clipped to ``[c_min, c_max]`` (eq. 5.36).

The printed eq. 5.33-5.35 write the condition and numerator with an ``x``-dot
(typesetting slip); the text and eq. 5.31 make clear that the ratio is
``z_relative / v_relative`` and the numerator ``-k z_relative``.
The law uses only the stroke and stroke rate and the spring rate ``k``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.control.base import SeatController

if TYPE_CHECKING:
    from ride_opt.control.base import SeatMeasurement
    from ride_opt.control.rls import RLSResult


def quadrant_demand(z_rel: float, v_rel: float, k: float, c_min: float, c_max: float, v_eps: float = 1e-6) -> float:
    """Quadrant-law damping demand, eq. 5.32-5.36, N s/m.

    Parameters
    ----------
    z_rel, v_rel : float
        Stroke (m) and stroke rate (m/s).
    k : float
        Seat spring rate, N/m.
    c_min, c_max : float
        Damper limits, N s/m.
    v_eps : float
        Guard: ``|v_rel|`` below ``v_eps`` is replaced by ``v_eps`` in the ratio.
    """
    if z_rel * v_rel < 0.0:
        c = k * abs(z_rel) / max(abs(v_rel), v_eps)
        return c_max if c > c_max else (c_min if c < c_min else c)
    return c_min


class QuadrantController(SeatController):
    """Rakheja-Sankar quadrant law (eq. 5.31-5.36).

    Parameters
    ----------
    k_spring : float
        Seat spring rate used in eq. 5.35, N/m (Table A.4: 2500).
    limits : DamperLimits, optional
    dt : float
        Control step, s (the law itself is static).
    v_eps : float
        Stroke-rate guard, m/s.
    """

    name = "quadrant"

    def __init__(self, k_spring=2500.0, limits=None, dt=0.01, v_eps=1e-6):
        super().__init__(limits=limits, dt=dt)
        self.k_spring = val.positive("k_spring", k_spring, "N/m")
        self.v_eps = val.positive("v_eps", v_eps, "m/s")

    @classmethod
    def from_estimate(cls, estimate: RLSResult, **kwargs: Any) -> QuadrantController:
        """Quadrant law with the RLS-estimated spring rate ``k_hat`` (thesis §5.5)."""
        kwargs.setdefault("k_spring", estimate.k_N_per_m)
        return cls(**kwargs)

    def step(self, meas: SeatMeasurement) -> float:
        lim = self.limits
        return quadrant_demand(float(meas.stroke), float(meas.stroke_rate), self.k_spring,
                               lim.c_min, lim.c_max, self.v_eps)

    def diagnostics(self) -> dict[str, float]:
        return {"k_spring": self.k_spring}
