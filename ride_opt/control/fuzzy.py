"""Fuzzy switch between the semi-active skyhook and a pseudo-passive damper (thesis §5.4, Table 5.1).

Scheme (Fig. 5.12)
------------------
1. The seat acceleration is weighted with the ISO 2631-1 Wk filter
   (:func:`ride_opt.comfort.digital_weighting`, bilinear with prewarping), stepped
   causally.
2. Two moving RMS values over 2 s (§5.4: long enough for one cycle at 0.5 Hz): of
   the Wk-weighted acceleration, ``a_w``, and of the stroke, ``s``.
3. A zero-order Sugeno fuzzy system maps ``(a_w, s)`` to ``lambda`` in [0, 1].
4. ``c = (1 - lambda) c_skyhook + lambda c_passive``: 0 is the semi-active skyhook
   (policy 1, eq. 5.8), 1 the pseudo-passive damper ``c_passive = sqrt(2 m k)``
   (policy 2, eq. 5.11-5.12).

Membership functions (assumed; the thesis shows only plots, Fig. 5.15)
----------------------------------------------------------------------
Each input has two shoulder functions, ``Low(x) = 1`` for ``x <= lo``, ``0`` for
``x >= hi``, linear in between, and ``High = 1 - Low``:

* weighted acceleration RMS: ``lo = 0.315``, ``hi = 0.63`` m/s^2 - the ISO 2631-1
  comfort boundaries "not uncomfortable" (< 0.315) and "a little uncomfortable"
  (0.315-0.63), as §5.4 says the acceleration memberships follow the comfort levels;
* stroke RMS: ``lo = 0.02``, ``hi = 0.03`` m - "High" is reached when 2.5 standard
  deviations of a Gaussian stroke reach the 7.5 cm bump stop (``0.075 / 2.5``).  These
  were chosen on the full truck: the skyhook stroke on the smooth
  highway at 60 mph is ~1.5 cm RMS, so the switch stays on skyhook there, as the
  thesis observes ("over the smooth highway the Fuzzy Switch Optimum law behaves
  mostly like the Skyhook law", §5.6.1), while on gravel at 40 mph (2.1-2.4 cm RMS) it
  blends towards passive before the stops are reached.  With ``lo, hi = 0.015, 0.025``
  the smooth-highway gain drops from -42 % to -38 % and gravel from -19 % to -13 %;
  with ``0.01, 0.02`` to -28 % and -8 % (3 seeds each).

Rules (Table 5.1): (High acc, Low stroke) -> 0; (High, High) -> 1; (Low, Low) -> 0;
(Low, High) -> 1.  The output follows the stroke; the acceleration input only shapes
the transition through the AND operator.

Inference and defuzzification: rule strength = ``min`` (or ``product``) of the two
memberships; ``lambda = sum(w_i y_i) / sum(w_i)`` with the rule outputs ``y_i in
{0, 1}`` (zero-order Sugeno, weighted average - equivalent to the centroid of
singleton outputs).  With ``t_norm="product"`` and complementary memberships this
reduces exactly to ``lambda = High_stroke(s)``; with ``"min"`` (default, the usual
fuzzy AND) the output surface bends towards 0.5 where both acceleration
memberships are partial, which is the surface shape of Fig. 5.14.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.control.base import SeatController
from ride_opt.control.filters import IIRFilter, MovingRMS, SOSFilter
from ride_opt.control.skyhook import C_SKY_DEFAULT, SkyhookController, optimal_damping
from ride_opt.errors import ParameterError

if TYPE_CHECKING:
    from ride_opt.control.base import SeatMeasurement
    from ride_opt.control.rls import RLSResult


def shoulder_low(x: float, lo: float, hi: float) -> float:
    """``Low`` membership: 1 below ``lo``, 0 above ``hi``, linear in between."""
    if x <= lo:
        return 1.0
    if x >= hi:
        return 0.0
    return (hi - x) / (hi - lo)


def fuzzy_switch_output(accel_rms: float, stroke_rms: float, accel_lo: float = 0.315, accel_hi: float = 0.63,
                        stroke_lo: float = 0.02, stroke_hi: float = 0.03, t_norm: str = "min") -> float:
    """Fuzzy-switch output ``lambda`` in [0, 1] for the rules of Table 5.1.

    Parameters
    ----------
    accel_rms : float
        Moving RMS of the Wk-weighted seat acceleration, m/s^2.
    stroke_rms : float
        Moving RMS of the stroke, m.
    accel_lo, accel_hi, stroke_lo, stroke_hi : float
        Shoulder breakpoints of the Low/High memberships (see module notes).
    t_norm : {"min", "product"}
        Fuzzy AND.
    """
    a_low = shoulder_low(accel_rms, accel_lo, accel_hi)
    s_low = shoulder_low(stroke_rms, stroke_lo, stroke_hi)
    a_high, s_high = 1.0 - a_low, 1.0 - s_low
    AND = min if t_norm == "min" else (lambda p, q: p * q)
    # (acc, stroke) -> output, Table 5.1
    rules = ((a_high, s_low, 0.0), (a_high, s_high, 1.0), (a_low, s_low, 0.0), (a_low, s_high, 1.0))
    num = den = 0.0
    for ma, ms, y in rules:
        w = AND(ma, ms)
        num += w * y
        den += w
    return num / den if den > 0.0 else 0.0


def make_wk_filter(fs: float) -> SOSFilter | IIRFilter:
    """Causal ISO 2631-1 Wk filter at ``fs`` Hz from :mod:`ride_opt.comfort`, stepped sample by sample.

    Uses the second-order-section form (``digital_weighting_sos``) when available,
    else the transfer function ``digital_weighting("Wk", fs)``; both are the
    bilinear transform with pre-warping of the ISO 2631-1 / ISO 8041 Wk filter.
    """
    # lazy import: ride_opt.comfort is only needed when a fuzzy switch is built
    from ride_opt import comfort

    if hasattr(comfort, "digital_weighting_sos"):
        return SOSFilter(comfort.digital_weighting_sos("Wk", fs))
    b, a = comfort.digital_weighting("Wk", fs)
    return IIRFilter(b, a)


class FuzzySwitchController(SeatController):
    """Fuzzy switch between semi-active skyhook and pseudo-passive damping (thesis §5.4).

    Parameters
    ----------
    c_sky : float
        Skyhook gain, N s/m (default ``sqrt(2 m k) = 730.4``, eq. 5.12).
    c_passive : float or None
        Pseudo-passive damping, N s/m; default ``c_sky`` (both ``sqrt(2 m k)``, eq. 5.12).
    limits : DamperLimits, optional
    dt : float
        Control step, s.
    window_s : float
        Moving-RMS window, s (2, §5.4).
    accel_lo, accel_hi : float
        Acceleration membership breakpoints, m/s^2 (0.315, 0.63).
    stroke_lo, stroke_hi : float
        Stroke membership breakpoints, m (0.02, 0.03).
    t_norm : {"min", "product"}
        Fuzzy AND operator.
    weighting : {"Wk", "none"}
        Frequency weighting of the acceleration input ("none" for tests/ablation).
    f_c : float
        High-pass corner of the skyhook's velocity-estimating integrator, Hz.
    """

    name = "fuzzy"

    def __init__(self, c_sky=C_SKY_DEFAULT, c_passive=None, limits=None, dt=0.01, window_s=2.0,
                 accel_lo=0.315, accel_hi=0.63, stroke_lo=0.02, stroke_hi=0.03,
                 t_norm="min", weighting="Wk", f_c=0.1):
        super().__init__(limits=limits, dt=dt)
        self.skyhook = SkyhookController(c_sky=c_sky, limits=self.limits, dt=self.dt, f_c=f_c)
        self.c_passive = val.positive("c_passive", c_passive if c_passive is not None else c_sky, "N s/m")
        self.accel_lo = val.non_negative("accel_lo", accel_lo, "m/s^2")
        self.accel_hi = val.positive("accel_hi", accel_hi, "m/s^2")
        if self.accel_hi <= self.accel_lo:
            raise ParameterError("accel_hi", accel_hi, f"> accel_lo = {accel_lo}")
        self.stroke_lo = val.non_negative("stroke_lo", stroke_lo, "m")
        self.stroke_hi = val.positive("stroke_hi", stroke_hi, "m")
        if self.stroke_hi <= self.stroke_lo:
            raise ParameterError("stroke_hi", stroke_hi, f"> stroke_lo = {stroke_lo}")
        self.t_norm = val.one_of("t_norm", t_norm, ("min", "product"))
        self.weighting = val.one_of("weighting", weighting, ("Wk", "none"))
        self.window_s = val.positive("window_s", window_s, "s")
        if self.weighting == "Wk":
            self.weight_filter = make_wk_filter(1.0 / self.dt)
        else:
            self.weight_filter = None
        self.accel_rms = MovingRMS(window_s=self.window_s, dt=self.dt)
        self.stroke_rms = MovingRMS(window_s=self.window_s, dt=self.dt)
        self.reset()

    @property
    def c_sky(self) -> float:
        return self.skyhook.c_sky

    @classmethod
    def from_estimate(cls, estimate: RLSResult, **kwargs: Any) -> FuzzySwitchController:
        """Fuzzy switch with ``c_sky = c_passive = sqrt(2 m_hat k_hat)`` (thesis §5.6, Fig. 5.18)."""
        c = optimal_damping(estimate.mass_kg, estimate.k_N_per_m)
        kwargs.setdefault("c_sky", c)
        kwargs.setdefault("c_passive", c)
        return cls(**kwargs)

    def reset(self) -> None:
        self.skyhook.reset()
        if self.weight_filter is not None:
            self.weight_filter.reset()
        self.accel_rms.reset()
        self.stroke_rms.reset()
        self.lam = 0.0
        self._lam_sum = 0.0
        self._n = 0

    def step(self, meas: SeatMeasurement) -> float:
        a = float(meas.seat_accel)
        a_w = self.weight_filter.step(a) if self.weight_filter is not None else a
        ra = self.accel_rms.step(a_w)
        rs = self.stroke_rms.step(meas.stroke)
        lam = fuzzy_switch_output(ra, rs, self.accel_lo, self.accel_hi, self.stroke_lo, self.stroke_hi,
                                  self.t_norm)
        c_sky = self.skyhook.step(meas)
        self.lam = lam
        self._lam_sum += lam
        self._n += 1
        c = (1.0 - lam) * c_sky + lam * self.c_passive
        if not math.isfinite(c):
            return self.limits.c_max
        return self.limits.clip(c)

    def diagnostics(self) -> dict[str, float]:
        return {"c_sky": self.c_sky, "c_passive": self.c_passive,
                "mean_lambda": self._lam_sum / self._n if self._n else None, "last_lambda": self.lam}
