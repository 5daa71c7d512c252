"""Road PSD models and the road registry (thesis §3.2, eq. 3.12, Table 3.2; ISO 8608:2016 classes).

Thesis §3.2 (eq. 3.12-3.14, Tables 3.2-3.3) and §3.4.2 (bump); ISO 8608:2016 classes.

Conventions
-----------
Spatial frequency ``n`` is in **cycles/m** and the one-sided spatial PSD ``S(n)`` in
**m²/(cycle/m) = m³**.  This is Wong's convention (*Theory of Ground Vehicles*, the
source of the thesis' Table 3.2): ``S(n) = C_sp n^-N``.  It is also the one the thesis'
eq. 3.12 implies: converting ``S(n)`` to temporal angular frequency ``ω = 2πVn`` with
``S_ω(ω) dω = S(n) dn`` gives ``S_ω(ω) = C_sp (2πV)^(N-1) ω^-N``, which is eq. 3.12
exactly; had ``n`` been in rad/m the factor would be ``V^(N-1)`` without the ``2π``.
ISO 8608 uses the same units (``G_d(n)`` in m³, ``n`` in cycles/m), so both families
share one code path: ``S(n) = S0 (n/n0)^-w``.

Spatial to temporal conversion
------------------------------
A vehicle at constant speed ``V`` (m/s) meets spatial frequency ``n`` at temporal
frequency ``f = V n`` (Hz).  Power is conserved, ``S_t(f) df = S(n) dn``, hence

    S_t(f)   = S(f / V) / V                       [m²/Hz]
    S_ω(ω)   = S_t(ω / 2π) / (2π)                 [m²/(rad/s)]   (eq. 3.12)

For the power law this is ``S_t(f) = C_sp V^(N-1) f^-N``: a faster vehicle sees more
power at a given temporal frequency (for ``N > 1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.errors import ParameterError

if TYPE_CHECKING:  # numpy only when used: the command line reads the road names
    import os

    import numpy as np
    import numpy.typing as npt

    from ride_opt.excitation.road_files import MeasuredRoad


#: Wong's road PSDs (thesis Table 3.2): name -> (C_sp in m³ for n in cycles/m, N).
WONG_ROADS = {
    "smooth_runway": (4.3e-11, 3.8),
    "rough_runway": (8.1e-6, 2.1),
    "smooth_highway": (4.8e-7, 2.1),
    "gravel": (4.4e-6, 2.1),
}

#: ISO 8608 classes A..H: geometric-mean ``G_d(n0)`` in m³ at ``n0 = 0.1`` cycles/m,
#: ``16e-6 * 4**k`` for class index ``k`` (A = 0), waviness ``w = 2``.
ISO8608_CLASSES = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}


@dataclass(frozen=True)
class RoadPSD:
    """A power-law road PSD ``S(n) = S0 (n / n0)^-w`` (m³, n in cycles/m).

    Attributes
    ----------
    name : str
        Road name, e.g. ``"smooth_highway"`` or ``"iso_C"``.
    model : str
        ``"wong"`` (thesis Table 3.2, ``S = C_sp n^-N``), ``"iso8608"`` or ``"measured"`` (the PSD of a
        road profile file, :class:`ride_opt.excitation.road_files.MeasuredRoadPSD`; its power law is the
        ISO 8608 class fit).
    parameters : dict
        ``wong``: ``{"C_sp": m³, "N": -}``; ``iso8608``:
        ``{"Gd_n0_m3": m³, "n0_cycles_per_m": 0.1, "w": 2.0}``.
    """

    name: str
    model: str
    parameters: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        val.one_of("road_psd.model", self.model, ("wong", "iso8608", "measured"))
        p = self.parameters
        if self.model == "wong":
            for key in ("C_sp", "N"):
                if key not in p:
                    raise ParameterError(f"road_psd.parameters.{key}", None, "a positive number")
            val.positive("road_psd.parameters.C_sp", p["C_sp"], "m^3")
            val.positive("road_psd.parameters.N", p["N"])
        else:
            for key in ("Gd_n0_m3", "n0_cycles_per_m", "w"):
                if key not in p:
                    raise ParameterError(f"road_psd.parameters.{key}", None, "a positive number")
            val.positive("road_psd.parameters.Gd_n0_m3", p["Gd_n0_m3"], "m^3")
            val.positive("road_psd.parameters.n0_cycles_per_m", p["n0_cycles_per_m"], "cycles/m")
            val.positive("road_psd.parameters.w", p["w"])

    @property
    def exponent(self) -> float:
        """Power-law exponent (Wong's N, ISO 8608's waviness w).

        Returns
        -------
        float
        """
        return float(self.parameters["N"] if self.model == "wong" else self.parameters["w"])

    @property
    def coefficient(self) -> float:
        """``C`` of ``S(n) = C n^-exponent`` (m³, n in cycles/m).

        Returns
        -------
        float
        """
        p = self.parameters
        if self.model == "wong":
            return float(p["C_sp"])
        return float(p["Gd_n0_m3"]) * float(p["n0_cycles_per_m"]) ** self.exponent

    def spatial_psd(self, n_cycles_per_m: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """One-sided spatial PSD ``S(n)`` in m²/(cycle/m) (vectorised, n > 0).

        Parameters
        ----------
        n_cycles_per_m : array_like
            Spatial frequencies, cycles/m.

        Returns
        -------
        ndarray
        """
        import numpy as np  # numpy only when used: the command line reads the road names

        n = np.asarray(n_cycles_per_m, dtype=float)
        if np.any(~np.isfinite(n)) or np.any(n <= 0):
            raise ParameterError("n_cycles_per_m", n_cycles_per_m, "positive spatial frequencies in cycles/m")
        return self.coefficient * n ** (-self.exponent)

    def temporal_psd(self, f_hz: npt.ArrayLike, speed_m_s: float) -> npt.NDArray[np.float64]:
        """One-sided temporal PSD ``S_t(f) = S(f/V)/V`` in m²/Hz at speed ``V``.

        Parameters
        ----------
        f_hz : array_like
            Frequencies, Hz.
        speed_m_s : float
            Speed, m/s.

        Returns
        -------
        ndarray
        """
        import numpy as np

        v = val.positive("speed_m_s", speed_m_s, "m/s")
        f = np.asarray(f_hz, dtype=float)
        if np.any(~np.isfinite(f)) or np.any(f <= 0):
            raise ParameterError("f_hz", f_hz, "positive frequencies in Hz")
        return self.spatial_psd(f / v) / v

    def temporal_psd_rad_s(self, omega_rad_s: "npt.ArrayLike", speed_m_s: float) -> "np.ndarray":
        """Temporal PSD in m²/(rad/s), thesis eq. 3.12: ``(2πV)^(N-1) C_sp / ω^N``.

        Equal to ``temporal_psd(ω/2π, V) / 2π``.

        Parameters
        ----------
        omega_rad_s : array_like
            Angular frequencies, rad/s.
        speed_m_s : float
            Speed, m/s.

        Returns
        -------
        ndarray
        """
        import numpy as np

        v = val.positive("speed_m_s", speed_m_s, "m/s")
        w = np.asarray(omega_rad_s, dtype=float)
        if np.any(~np.isfinite(w)) or np.any(w <= 0):
            raise ParameterError("omega_rad_s", omega_rad_s, "positive angular frequencies in rad/s")
        N = self.exponent
        return (2 * math.pi * v) ** (N - 1) * self.coefficient / w**N

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form (JSON-serialisable).

        Returns
        -------
        dict
        """
        return {"name": self.name, "model": self.model, "parameters": dict(self.parameters)}


def _wong(name):
    c, n = WONG_ROADS[name]
    return RoadPSD(name, "wong", {"C_sp": c, "N": n})


def _iso(name):
    return RoadPSD(name, "iso8608", {"Gd_n0_m3": ISO8608_CLASSES[name[-1]], "n0_cycles_per_m": 0.1, "w": 2.0})


#: The road registry: name -> RoadPSD.  Wong's roads (Table 3.2) and the ISO 8608
#: classes are registered here; :func:`register_road` adds more at run time.
_ROADS = {**{name: _wong(name) for name in WONG_ROADS},
          **{f"iso_{c}": _iso(f"iso_{c}") for c in ISO8608_CLASSES}}


def register_road(psd: RoadPSD, replace: bool = False) -> RoadPSD:
    """Add a road PSD to the registry under ``psd.name``; every command, sweep and study then accepts it.

    Parameters
    ----------
    psd : RoadPSD
    replace : bool
        Allow replacing a registered road of the same name (default False: a clash is an error).

    Returns
    -------
    RoadPSD
        ``psd`` itself.
    """
    if not isinstance(psd, RoadPSD):
        raise ParameterError("psd", type(psd).__name__, "a RoadPSD")
    if psd.name in _ROADS and not replace:
        raise ParameterError("road", psd.name, "a name not registered yet (or replace=True)")
    _ROADS[psd.name] = psd
    return psd


def road_names() -> tuple[str, ...]:
    """Names of the registered roads, in registration order.

    Returns
    -------
    tuple of str
    """
    return tuple(_ROADS)


def road_psd(name: str | os.PathLike[str] | MeasuredRoad, field: str = "road") -> RoadPSD:
    """Look up a road PSD by name, or the PSD of a measured road file.

    Parameters
    ----------
    name : str
        ``"smooth_highway"``, ``"gravel"`` (highway with gravel), ``"smooth_runway"``,
        ``"rough_runway"`` (Wong, thesis Table 3.2), ``"iso_A"`` ... ``"iso_H"``
        (ISO 8608 geometric-mean class values, ``n0 = 0.1`` cycles/m, ``w = 2``), a
        road added with :func:`register_road`, or a measured road profile (a name in
        ``problems/roads`` or a ``.csv``/``.crg`` path: see
        :func:`ride_opt.excitation.road_files.resolve_road`).
    field : str
        Name of the field or flag that gave ``name``, for the error message.

    Returns
    -------
    RoadPSD
        For a road file, its :class:`~ride_opt.excitation.road_files.MeasuredRoadPSD`.
    """
    if isinstance(name, str) and name in _ROADS:
        return _ROADS[name]
    from ride_opt.excitation.road_files import MeasuredRoad, resolve_road

    road = resolve_road(name, field=field)
    return road.psd if isinstance(road, MeasuredRoad) else road
