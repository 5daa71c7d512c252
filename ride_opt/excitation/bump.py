"""The half-sine validation bump of thesis §3.4.2 (1 cm x 50 cm in the thesis' run).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ride_opt import validation as val
from ride_opt.excitation.profiles import TimeProfile


@dataclass(frozen=True)
class HalfSineBump:
    """Half-sine bump (thesis §3.4.2): ``z = h sin(π (x - x0)/L)`` for ``x0 <= x <= x0 + L``.

    Attributes
    ----------
    height_m : float
        Bump height, m (thesis: 0.01).
    length_m : float
        Bump length, m (thesis: 0.5).
    start_m : float
        Position of the bump's leading edge, m.
    """

    height_m: float = 0.01
    length_m: float = 0.5
    start_m: float = 0.0

    def __post_init__(self):
        val.positive("bump.height_m", self.height_m, "m")
        val.positive("bump.length_m", self.length_m, "m")
        val.finite("bump.start_m", self.start_m)

    def elevation(self, x_m: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Elevation, m (zero off the bump)."""
        s = np.asarray(x_m, dtype=float) - self.start_m
        on = (s >= 0) & (s <= self.length_m)
        return np.where(on, self.height_m * np.sin(np.pi * np.clip(s, 0, self.length_m) / self.length_m), 0.0)

    def slope_at(self, x_m: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """``dz/dx``; at the two edges the right-hand limit is used."""
        s = np.asarray(x_m, dtype=float) - self.start_m
        on = (s >= 0) & (s < self.length_m)
        return np.where(on, self.height_m * np.pi / self.length_m
                        * np.cos(np.pi * np.clip(s, 0, self.length_m) / self.length_m), 0.0)

    def input_frequency_hz(self, speed_m_s: float) -> float:
        """Temporal frequency of the bump's full sine, ``V/(2L)`` (26.8 Hz at 60 mph)."""
        return val.positive("speed_m_s", speed_m_s, "m/s") / (2 * self.length_m)

    def to_time(self, speed_m_s: float, dt_s: float, duration_s: float, x0_m: float = 0.0) -> TimeProfile:
        """The bump met at speed V: :class:`TimeProfile` of ``z(x0 + V t)`` and ``V dz/dx``."""
        v = val.positive("speed_m_s", speed_m_s, "m/s")
        dt = val.positive("dt_s", dt_s, "s")
        dur = val.positive("duration_s", duration_s, "s")
        t = np.arange(int(round(dur / dt))) * dt
        x = val.finite("x0_m", x0_m) + v * t
        return TimeProfile(t=t, z=self.elevation(x), zdot=v * self.slope_at(x), speed_m_s=v)

    def to_dict(self) -> dict[str, Any]:
        return {"height_m": self.height_m, "length_m": self.length_m, "start_m": self.start_m}
