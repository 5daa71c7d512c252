"""Tractor frame section properties and first beaming frequency (thesis §4.2, app. C).

The tractor frame is a ladder of two C-channels, modelled as one Euler-Bernoulli beam
pinned at the fifth wheel and free at the front end (app. C). Its first bending
("beaming") frequency is eq. 4.1 / C.1,

.. math:: \\omega = \\frac{(\\beta l)^2}{l^2}\\sqrt{\\frac{E I_{xx}}{\\rho A + \\mu_{comp}}},

with the section of the two channels (eq. C.2-C.8), optionally stiffened by plates on
the top and bottom flanges (eq. C.14-C.17, Fig. 4.10/4.11), or replaced by AISC standard
channels (Table C.1, Fig. 4.12).

Readings of the printed thesis (each checked by computation, see the tests):

* eq. C.2 prints ``b`` for both dimensions; the uniform-thickness channel is
  ``I = (b h^3 - (b - t)(h - 2t)^3) / 12`` and ``A = b h - (b - t)(h - 2t)``.
  With h = 300, b = 75, t = 7 mm, ``h - 2t = 286``: eq. C.6 is right and eq. C.3's
  ``284`` is the typo (284 would give 38.95e6 mm^4; 286 gives the printed 36.19e6).
* eq. C.11 prints beta*l = 3.923; the root of ``tan x = tanh x`` is 3.926602, which
  C.17 and Table C.1 use. C.10's factor 2.81 is 2.802 unrounded; C.13's 6.89 Hz is
  6.876 Hz with the exact root (6.883 Hz with 3.923 and 2.81).
* eq. C.17 prints ``(0.7237 + 198.4)e-6`` m^4; the frame's I is 72.37e-6 m^4, and the
  printed 74.97 rad/s = 11.93 Hz follows from 72.37e-6 (0.7237e-6 would give 10.2 Hz).
* eq. C.15 places the plates' outer face at ``(h + t_add)/2``, i.e. it counts only
  half the plate thickness in I while eq. C.14 counts the full thickness in the
  area and mass. Its arithmetic is right (198.4e6 mm^4 for 50 mm plates); a plate
  really spanning h/2 .. h/2 + t_add gives 462.5e6 mm^4 and 16.76 Hz, not 11.93 Hz.
  Both are available: ``plate_model="thesis"`` (default, reproduces C.15-C.17 and
  Fig. 4.11) and ``plate_model="exact"`` (parallel-axis theorem).
* eq. 4.3 prints ``A_plates`` in the denominator; it must be ``rho * A_plates``.
* Components mass: app. C's sample calculation (C.9) uses 3408 kg / 7.87 m =
  433 kg/m; Table C.1's footer uses 3300 kg / 7.87 m = 419.3 kg/m, and only the
  latter reproduces the table's beaming column (to 0.1 %; 433 kg/m is 1.2-1.5 % low).
  Table C.1 takes the channels' mass from the AISC weight (lb/ft), not rho*A.
  §4.2's nominal frame mass 3783 kg is 3408 kg of components + 374.7 kg of channels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from scipy.optimize import brentq

from ride_opt.errors import ParameterError
from ride_opt.models.beam import beaming_omega_rad_per_s, first_mode_beta_l
from ride_opt.validation import non_negative, one_of, positive

__all__ = [
    "STEEL_YOUNGS_MODULUS_PA", "STEEL_DENSITY_KG_PER_M3", "TRACTOR_FRAME_LENGTH_M",
    "COMPONENTS_MASS_KG_C9", "COMPONENTS_MASS_KG_TABLE_C1", "PLATE_MODELS",
    "ChannelSection", "FrameSection", "BeamingResult", "frame_beaming",
    "nominal_channel", "frequency_ratio_eq_4_3",
    "PlateResult", "plate_result", "plate_curve", "plates_for_frequency",
]

#: Steel modulus of elasticity, app. C.
STEEL_YOUNGS_MODULUS_PA = 200e9
#: Steel density, app. C.
STEEL_DENSITY_KG_PER_M3 = 7800.0
#: Length of the tractor beam, app. C and Table C.1.
TRACTOR_FRAME_LENGTH_M = 7.87
#: Mass of the components bolted onto the tractor frame in the sample calculation (C.9).
COMPONENTS_MASS_KG_C9 = 3408.0
#: Components mass of Table C.1's footer (3300 kg -> 419.3 kg/m).
COMPONENTS_MASS_KG_TABLE_C1 = 3300.0
#: Plate second-moment models: eq. C.15 as printed, or the parallel-axis theorem.
PLATE_MODELS = ("thesis", "exact")

_IN_M = 0.0254
_LB_PER_FT_TO_KG_PER_M = 0.45359237 / 0.3048


@dataclass(frozen=True)
class ChannelSection:
    """Uniform-thickness C-channel (web and flanges of one thickness), Fig. C.1.

    Parameters
    ----------
    web_depth_mm : float
        Outside depth h of the web, mm (> 2 t).
    flange_width_mm : float
        Outside width b of a flange, including the web thickness, mm (>= t).
    thickness_mm : float
        Wall thickness t of web and flanges, mm (> 0).

    Notes
    -----
    ``second_moment_mm4 = (b h^3 - (b - t)(h - 2t)^3) / 12`` (eq. C.2 corrected: the
    thesis prints b for h) and ``area_mm2 = b h - (b - t)(h - 2t)`` (eq. C.6). The
    default is the thesis' nominal channel, h = 300, b = 75, t = 7 mm (eq. C.3).
    """

    web_depth_mm: float = 300.0
    flange_width_mm: float = 75.0
    thickness_mm: float = 7.0

    def __post_init__(self):
        t = positive("thickness_mm", self.thickness_mm, "mm")
        h = positive("web_depth_mm", self.web_depth_mm, "mm")
        b = positive("flange_width_mm", self.flange_width_mm, "mm")
        if not h > 2.0 * t:
            raise ParameterError("web_depth_mm", self.web_depth_mm,
                                 f"a depth > 2 * thickness_mm = {2.0 * t:g} mm")
        if not b >= t:
            raise ParameterError("flange_width_mm", self.flange_width_mm,
                                 f"a width >= thickness_mm = {t:g} mm")
        object.__setattr__(self, "web_depth_mm", h)
        object.__setattr__(self, "flange_width_mm", b)
        object.__setattr__(self, "thickness_mm", t)

    @property
    def area_mm2(self) -> float:
        """Cross-section area of one channel, mm^2 (eq. C.6)."""
        h, b, t = self.web_depth_mm, self.flange_width_mm, self.thickness_mm
        return b * h - (b - t) * (h - 2.0 * t)

    @property
    def second_moment_mm4(self) -> float:
        """Second moment of area about the strong (x-x) axis of one channel, mm^4 (C.2)."""
        h, b, t = self.web_depth_mm, self.flange_width_mm, self.thickness_mm
        return (b * h ** 3 - (b - t) * (h - 2.0 * t) ** 3) / 12.0

    @property
    def area_m2(self) -> float:
        """Cross-section area of one channel, m^2."""
        return self.area_mm2 * 1e-6

    @property
    def second_moment_m4(self) -> float:
        """Second moment of area of one channel, m^4 (eq. C.4)."""
        return self.second_moment_mm4 * 1e-12

    def to_dict(self) -> dict[str, float]:
        """Dimensions and derived properties as a plain dict."""
        out = asdict(self)
        out.update(area_mm2=self.area_mm2, second_moment_mm4=self.second_moment_mm4)
        return out


def nominal_channel() -> ChannelSection:
    """The thesis' nominal channel h = 300, b = 75, t = 7 mm (eq. C.3, §4.2)."""
    return ChannelSection()


@dataclass(frozen=True)
class FrameSection:
    """Frame cross-section: parallel C-channels with optional flange plates (Fig. 4.10).

    Parameters
    ----------
    channel : ChannelSection
        The channel, by default the nominal one.
    n_channels : int
        Number of parallel channels (2 for a ladder frame, eq. C.5/C.8).
    plate_thickness_mm : float
        Thickness t_add of the plates bolted onto the top and the bottom flange of
        every channel, mm (0 = no plates). Plates are as wide as the flange (C.14).
    plate_model : {"thesis", "exact"}
        ``"thesis"``: eq. C.15 as printed, outer face at (h + t_add)/2,
        ``I = 2 n b ((h/2 + t_add/2)^3 - (h/2)^3) / 3``; ``"exact"``: a plate
        spanning h/2 .. h/2 + t_add, ``I = 2 n b ((h/2 + t_add)^3 - (h/2)^3) / 3``.
        The area (C.14) is ``2 n b t_add`` in both.
    density_kg_per_m3 : float
        Material density rho (steel 7800, app. C).
    """

    channel: ChannelSection = ChannelSection()
    n_channels: int = 2
    plate_thickness_mm: float = 0.0
    plate_model: str = "thesis"
    density_kg_per_m3: float = STEEL_DENSITY_KG_PER_M3

    def __post_init__(self):
        if not isinstance(self.channel, ChannelSection):
            raise ParameterError("channel", self.channel, "a ChannelSection")
        if isinstance(self.n_channels, bool) or not isinstance(self.n_channels, int) \
                or self.n_channels < 1:
            raise ParameterError("n_channels", self.n_channels, "an integer >= 1")
        object.__setattr__(self, "plate_thickness_mm",
                           non_negative("plate_thickness_mm", self.plate_thickness_mm, "mm"))
        one_of("plate_model", self.plate_model, PLATE_MODELS)
        object.__setattr__(self, "density_kg_per_m3",
                           positive("density_kg_per_m3", self.density_kg_per_m3, "kg/m^3"))

    @property
    def channels_second_moment_m4(self) -> float:
        """I_xx of the channels alone, m^4 (eq. C.5)."""
        return self.n_channels * self.channel.second_moment_m4

    @property
    def channels_area_m2(self) -> float:
        """Area of the channels alone, m^2 (eq. C.8)."""
        return self.n_channels * self.channel.area_m2

    @property
    def plate_area_m2(self) -> float:
        """Total area of the plates, 2 n b t_add, m^2 (eq. C.14)."""
        return 2 * self.n_channels * self.channel.flange_width_mm * self.plate_thickness_mm * 1e-6

    @property
    def plate_second_moment_m4(self) -> float:
        """Total I_xx of the plates, m^4 (eq. C.15/C.16, or exact, see ``plate_model``)."""
        c = self.n_channels * 2 * self.channel.flange_width_mm  # total plate width, mm
        half = self.channel.web_depth_mm / 2.0
        t = self.plate_thickness_mm
        outer = half + (t / 2.0 if self.plate_model == "thesis" else t)
        return c * (outer ** 3 - half ** 3) / 3.0 * 1e-12

    @property
    def second_moment_m4(self) -> float:
        """I_xx of the whole section (channels + plates), m^4."""
        return self.channels_second_moment_m4 + self.plate_second_moment_m4

    @property
    def area_m2(self) -> float:
        """Cross-section area of the whole section, m^2."""
        return self.channels_area_m2 + self.plate_area_m2

    @property
    def mass_per_length_kg_per_m(self) -> float:
        """Structural mass per unit length rho*A (channels + plates), kg/m."""
        return self.density_kg_per_m3 * self.area_m2

    @property
    def plate_mass_per_length_kg_per_m(self) -> float:
        """Mass per unit length of the plates alone, kg/m."""
        return self.density_kg_per_m3 * self.plate_area_m2

    def to_dict(self) -> dict[str, Any]:
        """Inputs and derived section properties as a plain dict."""
        return dict(
            channel=self.channel.to_dict(), n_channels=self.n_channels,
            plate_thickness_mm=self.plate_thickness_mm, plate_model=self.plate_model,
            density_kg_per_m3=self.density_kg_per_m3,
            second_moment_m4=self.second_moment_m4, area_m2=self.area_m2,
            plate_second_moment_m4=self.plate_second_moment_m4,
            plate_area_m2=self.plate_area_m2,
            mass_per_length_kg_per_m=self.mass_per_length_kg_per_m,
        )


@dataclass(frozen=True)
class BeamingResult:
    """First beaming mode of a frame (eq. 4.1 / C.1) with the masses behind it.

    Attributes
    ----------
    frequency_hz, omega_rad_per_s : float
        First bending frequency.
    beta_l, length_m, EI_N_m2 : float
        Inputs of eq. C.1.
    structure_mass_per_length_kg_per_m : float
        rho*A of channels (and plates).
    components_mass_per_length_kg_per_m : float
        mu_comp = components mass / length.
    structure_mass_kg, total_mass_kg : float
        rho*A*l, and (rho*A + mu_comp)*l (3783 kg for the nominal frame, §4.2).
    """

    frequency_hz: float
    omega_rad_per_s: float
    beta_l: float
    length_m: float
    EI_N_m2: float
    structure_mass_per_length_kg_per_m: float
    components_mass_per_length_kg_per_m: float
    structure_mass_kg: float
    total_mass_kg: float

    def to_dict(self) -> dict[str, float]:
        """All fields as a plain dict."""
        return asdict(self)


def _common(length_m, components_mass_kg, youngs_modulus_pa, beta_l, boundary):
    length = positive("length_m", length_m, "m")
    comp = non_negative("components_mass_kg", components_mass_kg, "kg")
    E = positive("youngs_modulus_pa", youngs_modulus_pa, "Pa")
    bl = first_mode_beta_l(boundary) if beta_l is None else positive("beta_l", beta_l)
    return length, comp, E, bl


def frame_beaming(section: ChannelSection | FrameSection | None = None, *, length_m: float = TRACTOR_FRAME_LENGTH_M,
                  components_mass_kg: float = COMPONENTS_MASS_KG_C9,
                  youngs_modulus_pa: float = STEEL_YOUNGS_MODULUS_PA, beta_l: float | None = None,
                  boundary: str = "free-pinned") -> BeamingResult:
    """Beaming frequency of a frame section, eq. 4.1 / C.1 (C.9-C.13, C.17).

    Parameters
    ----------
    section : FrameSection, optional
        Frame cross-section; default the nominal two-channel frame.
    length_m : float
        Frame length l (7.87 m).
    components_mass_kg : float
        Mass of components and cross members spread along the frame; mu_comp =
        components_mass_kg / length_m. Default 3408 kg (433 kg/m, C.9).
    youngs_modulus_pa : float
        E (200 GPa).
    beta_l : float, optional
        Boundary constant; default the root for ``boundary`` (3.926602 free-pinned).
    boundary : str
        Used when ``beta_l`` is None, see :func:`first_mode_beta_l`.

    Returns
    -------
    BeamingResult
        6.876 Hz for the nominal frame (thesis C.13: 6.89 Hz with beta*l = 3.923 and
        rounded factors) and 11.93 Hz with 50 mm plates (C.17).
    """
    section = FrameSection() if section is None else section
    if not isinstance(section, FrameSection):
        raise ParameterError("section", section, "a FrameSection")
    length, comp, E, bl = _common(length_m, components_mass_kg, youngs_modulus_pa,
                                  beta_l, boundary)
    EI = E * section.second_moment_m4
    rho_a = section.mass_per_length_kg_per_m
    mu_c = comp / length
    omega = beaming_omega_rad_per_s(EI_N_m2=EI, mass_per_length_kg_per_m=rho_a + mu_c,
                                    length_m=length, beta_l=bl)
    return BeamingResult(
        frequency_hz=omega / (2.0 * math.pi), omega_rad_per_s=omega, beta_l=bl,
        length_m=length, EI_N_m2=EI, structure_mass_per_length_kg_per_m=rho_a,
        components_mass_per_length_kg_per_m=mu_c, structure_mass_kg=rho_a * length,
        total_mass_kg=(rho_a + mu_c) * length)


def frequency_ratio_eq_4_3(*, I_nom_m4: float, I_plates_m4: float, mass_per_length_nom_kg_per_m: float,
                           plate_mass_per_length_kg_per_m: float) -> float:
    """Frequency with plates relative to nominal, eq. 4.3 (denominator corrected).

    ``omega/omega_nom = sqrt((I_nom + I_plates)/I_nom * (rho A_nom + mu)/(rho A_nom + mu
    + rho A_plates))``. The thesis prints ``A_plates`` where ``rho A_plates`` is meant.

    Parameters
    ----------
    I_nom_m4, I_plates_m4 : float
        I_xx of the nominal channels and of the plates, m^4.
    mass_per_length_nom_kg_per_m : float
        rho*A_nom + mu_comp, kg/m.
    plate_mass_per_length_kg_per_m : float
        rho*A_plates, kg/m.

    Returns
    -------
    float
        omega_n / omega_nom (1.735 for 50 mm plates, 11.93 / 6.876 Hz).
    """
    i_nom = positive("I_nom_m4", I_nom_m4, "m^4")
    i_pl = non_negative("I_plates_m4", I_plates_m4, "m^4")
    m_nom = positive("mass_per_length_nom_kg_per_m", mass_per_length_nom_kg_per_m, "kg/m")
    m_pl = non_negative("plate_mass_per_length_kg_per_m", plate_mass_per_length_kg_per_m,
                        "kg/m")
    return math.sqrt((i_nom + i_pl) / i_nom * m_nom / (m_nom + m_pl))


@dataclass(frozen=True)
class PlateResult:
    """Frame with flange plates of one thickness (Fig. 4.11).

    Attributes
    ----------
    plate_thickness_mm : float
        t_add.
    added_mass_kg : float
        Mass of all plates over the frame length, rho * A_plates * l.
    frequency_hz : float
        Beaming frequency with plates.
    nominal_frequency_hz : float
        Beaming frequency without plates.
    frequency_ratio : float
        frequency_hz / nominal_frequency_hz (eq. 4.3).
    plate_model : str
        ``"thesis"`` (eq. C.15) or ``"exact"``.
    """

    plate_thickness_mm: float
    added_mass_kg: float
    frequency_hz: float
    nominal_frequency_hz: float
    frequency_ratio: float
    plate_model: str

    def to_dict(self) -> dict[str, Any]:
        """All fields as a plain dict."""
        return asdict(self)


def plate_result(plate_thickness_mm: float, *, channel: ChannelSection | None = None, plate_model: str = "thesis",
                 **beaming_kw) -> PlateResult:
    """Beaming frequency and added mass for one plate thickness (C.14-C.17, Fig. 4.11).

    Parameters
    ----------
    plate_thickness_mm : float
        t_add, mm.
    channel : ChannelSection, optional
        Default the nominal channel.
    plate_model : {"thesis", "exact"}
        See :class:`FrameSection`.
    **beaming_kw
        Passed to :func:`frame_beaming` (length_m, components_mass_kg, ...).

    Returns
    -------
    PlateResult
    """
    channel = nominal_channel() if channel is None else channel
    nominal = frame_beaming(FrameSection(channel=channel), **beaming_kw)
    section = FrameSection(channel=channel, plate_thickness_mm=plate_thickness_mm,
                           plate_model=plate_model)
    res = frame_beaming(section, **beaming_kw)
    return PlateResult(
        plate_thickness_mm=section.plate_thickness_mm,
        added_mass_kg=section.plate_mass_per_length_kg_per_m * res.length_m,
        frequency_hz=res.frequency_hz, nominal_frequency_hz=nominal.frequency_hz,
        frequency_ratio=res.frequency_hz / nominal.frequency_hz, plate_model=plate_model)


def plate_curve(thicknesses_mm: Sequence[float] = tuple(range(0, 51, 5)), **kw) -> list[PlateResult]:
    """Fig. 4.11: frequency and added mass against plate thickness (0-50 mm).

    Parameters
    ----------
    thicknesses_mm : sequence of float
        Plate thicknesses, mm.
    **kw
        Passed to :func:`plate_result`.

    Returns
    -------
    list of PlateResult
    """
    return [plate_result(t, **kw) for t in thicknesses_mm]


def plates_for_frequency(target_hz: float, *, max_thickness_mm: float = 200.0, **kw) -> PlateResult:
    """Plate thickness and added mass that reach a target beaming frequency (Fig. 4.11).

    Root finding (Brent) on the plate thickness in [0, max_thickness_mm].

    Parameters
    ----------
    target_hz : float
        Wanted beaming frequency, Hz; must lie between the nominal frequency and the
        frequency at ``max_thickness_mm``.
    max_thickness_mm : float
        Upper end of the search bracket, mm.
    **kw
        Passed to :func:`plate_result` (channel, plate_model, components_mass_kg, ...).

    Returns
    -------
    PlateResult
        For 10.5 Hz (§4.2: "+50 % ... ~625 kg"): 32.8 mm and 605 kg with eq. C.15's
        plate inertia (625 kg gives 10.60 Hz); 14.6 mm and 269 kg with the exact
        plate inertia.
    """
    target = positive("target_hz", target_hz, "Hz")
    t_max = positive("max_thickness_mm", max_thickness_mm, "mm")
    lo = plate_result(0.0, **kw)
    hi = plate_result(t_max, **kw)
    if not lo.frequency_hz < target <= hi.frequency_hz:
        raise ParameterError(
            "target_hz", target_hz,
            f"a frequency in ({lo.frequency_hz:.4g}, {hi.frequency_hz:.4g}] Hz "
            f"(nominal .. plates of max_thickness_mm = {t_max:g} mm)")
    t = brentq(lambda x: plate_result(x, **kw).frequency_hz - target, 0.0, t_max,
               xtol=1e-10)
    return plate_result(t, **kw)
