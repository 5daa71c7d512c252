"""Comfort class of a total weighted RMS acceleration (thesis Table 3.4, ISO 2631-1 Annex C).

The standard's ranges overlap.  :func:`comfort_class` uses non-overlapping thresholds;
the default ``rule="thesis"`` reproduces every classification printed in the thesis
(Tables 4.3, 5.5):

* not uncomfortable < 0.315 <= a little < 0.5 <= fairly < 0.975 <= uncomfortable
  < 1.5375 <= very < 2.5 <= extremely uncomfortable.

0.5 is the lower limit of "fairly" (the thesis calls 0.052 g = 0.51 m/s² fairly and
0.045 g = 0.44 m/s² a little).  0.975 and 1.5375 are the midpoints between the centres
of adjacent ranges (0.75, 1.2, 1.875 m/s²): the thesis calls 0.095 g = 0.93 m/s² fairly
and 0.1 g = 0.98 m/s² uncomfortable, so neither 0.8 nor 1.0 can be the boundary there.
``rule="lower"`` (a class starts at its own lower limit: 0.315, 0.5, 0.8, 1.25, 2.5) and
``rule="upper"`` (a class lasts to its upper limit: 0.315, 0.63, 1.0, 1.6, 2.5) are
offered, and :attr:`ComfortClass.overlapping` lists every range that contains ``a``.

"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ride_opt import validation as val
from ride_opt.units import G

COMFORT_LEVELS = (
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.5, np.inf),
)
"""Thesis Table 3.4 / ISO 2631-1 Annex C.3 ranges, m/s² (they overlap)."""

COMFORT_THRESHOLDS = {
    "thesis": (0.315, 0.5, 0.975, 1.5375, 2.5),
    "lower": (0.315, 0.5, 0.8, 1.25, 2.5),
    "upper": (0.315, 0.63, 1.0, 1.6, 2.5),
}
"""Non-overlapping class boundaries per rule, m/s² (see module notes)."""


@dataclass(frozen=True)
class ComfortClass:
    """ISO 2631-1 comfort class of a total weighted RMS acceleration.

    Attributes
    ----------
    label : str
        Class by the chosen rule.
    a_w_m_s2 : float
    rule : str
    overlapping : tuple of str
        Every Table 3.4 range containing ``a_w`` (one or two labels).
    """

    label: str
    a_w_m_s2: float
    rule: str
    overlapping: tuple

    @property
    def a_w_g(self) -> float:
        return self.a_w_m_s2 / G

    def to_dict(self) -> dict[str, Any]:
        return {"label": self.label, "a_w_m_s2": self.a_w_m_s2, "a_w_g": self.a_w_g,
                "rule": self.rule, "overlapping": list(self.overlapping)}


def comfort_class(a_w_m_s2: float, rule: str = "thesis") -> ComfortClass:
    """Comfort class of a (total) weighted RMS acceleration, thesis Table 3.4.

    Parameters
    ----------
    a_w_m_s2 : float
        Weighted RMS acceleration, m/s² (divide by nothing: give m/s², not g).
    rule : {"thesis", "lower", "upper"}
        How the overlapping ranges are split (module notes); ``"thesis"`` reproduces all
        the thesis' classifications.

    Returns
    -------
    ComfortClass
    """
    a = val.non_negative("a_w_m_s2", a_w_m_s2, "m/s^2")
    val.one_of("rule", rule, tuple(COMFORT_THRESHOLDS))
    k = int(np.searchsorted(COMFORT_THRESHOLDS[rule], a, side="right"))
    over = tuple(name for name, lo, hi in COMFORT_LEVELS if lo <= a < hi or (hi == np.inf and a >= lo))
    return ComfortClass(label=COMFORT_LEVELS[k][0], a_w_m_s2=a, rule=rule, overlapping=over)
