"""AISC standard channels as tractor frame rails (thesis Table C.1, Fig. 4.12): section data and the
beaming frequency of a frame built from each.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

from ride_opt.errors import ParameterError
from ride_opt.models.beam import beaming_omega_rad_per_s
from ride_opt.models.frame_section import (
    _IN_M,
    _LB_PER_FT_TO_KG_PER_M,
    COMPONENTS_MASS_KG_TABLE_C1,
    STEEL_DENSITY_KG_PER_M3,
    STEEL_YOUNGS_MODULUS_PA,
    TRACTOR_FRAME_LENGTH_M,
    _common,
)
from ride_opt.validation import one_of, positive

if TYPE_CHECKING:
    from ride_opt.models.frame_section import ChannelSection

__all__ = ["StandardChannel", "STANDARD_CHANNELS", "ChannelStudyRow", "standard_channel_study"]


@dataclass(frozen=True)
class StandardChannel:
    """An AISC American Standard channel as printed in Table C.1.

    Attributes
    ----------
    designation : str
        e.g. ``"C12x20.7"`` (nominal depth in inches x weight in lb/ft).
    depth_in, flange_width_in, web_thickness_in : float
        d, b_f, t_w (in).
    area_in2 : float
        Cross-section area (in^2).
    weight_lb_per_ft : float
        Nominal weight (lb/ft).
    I_x_in4 : float
        Strong-axis second moment of area of one channel (in^4).
    """

    designation: str
    depth_in: float
    flange_width_in: float
    web_thickness_in: float
    area_in2: float
    weight_lb_per_ft: float
    I_x_in4: float

    @property
    def mass_per_length_kg_per_m(self) -> float:
        """Mass per unit length of one channel from its weight, kg/m."""
        return self.weight_lb_per_ft * _LB_PER_FT_TO_KG_PER_M

    @property
    def I_x_m4(self) -> float:
        """Strong-axis second moment of one channel, m^4."""
        return self.I_x_in4 * _IN_M ** 4

    @property
    def area_m2(self) -> float:
        """Cross-section area of one channel, m^2."""
        return self.area_in2 * _IN_M ** 2

    def to_dict(self) -> dict[str, Any]:
        """Table data as a plain dict."""
        return asdict(self)


#: Table C.1 (AISC section data as printed by the thesis).
STANDARD_CHANNELS = (
    StandardChannel("C15x50", 15.0, 3.716, 0.716, 14.7, 50.0, 404.0),
    StandardChannel("C15x40", 15.0, 3.520, 0.520, 11.8, 40.0, 349.0),
    StandardChannel("C15x33.9", 15.0, 3.400, 0.400, 9.96, 33.9, 315.0),
    StandardChannel("C12x30", 12.0, 3.170, 0.510, 8.82, 30.0, 162.0),
    StandardChannel("C12x25", 12.0, 3.047, 0.387, 7.35, 25.0, 144.0),
    StandardChannel("C12x20.7", 12.0, 2.942, 0.282, 6.09, 20.7, 129.0),
    StandardChannel("C10x30", 10.0, 3.033, 0.673, 8.82, 30.0, 103.0),
    StandardChannel("C10x25", 10.0, 2.886, 0.526, 7.35, 25.0, 91.2),
    StandardChannel("C10x20", 10.0, 2.739, 0.379, 5.88, 20.0, 78.9),
    StandardChannel("C10x15.3", 10.0, 2.600, 0.240, 4.49, 15.3, 67.4),
)


@dataclass(frozen=True)
class ChannelStudyRow:
    """One row of the standard-channel study (Table C.1, Fig. 4.12).

    Attributes
    ----------
    designation : str
    mass_per_length_kg_per_m : float
        Mass per length of the two channels ("Weight 2 channels (kg/m)").
    I_x_m4 : float
        I_x of one channel (Table C.1's I_x (m^4) column).
    frequency_hz : float
        Beaming frequency ("Beaming (Hz)").
    channel_mass_kg : float
        Mass of the two channels over the frame length ("Mass (kg)").
    total_mass_kg : float
        Channels + components ("Mass Total (kg)").
    """

    designation: str
    mass_per_length_kg_per_m: float
    I_x_m4: float
    frequency_hz: float
    channel_mass_kg: float
    total_mass_kg: float

    def to_dict(self) -> dict[str, Any]:
        """All fields as a plain dict."""
        return asdict(self)


def standard_channel_study(channels: Sequence[ChannelSection | StandardChannel] = STANDARD_CHANNELS, *,
                           n_channels: int = 2,
                           length_m: float = TRACTOR_FRAME_LENGTH_M,
                           components_mass_kg: float = COMPONENTS_MASS_KG_TABLE_C1,
                           youngs_modulus_pa: float = STEEL_YOUNGS_MODULUS_PA, beta_l: float | None = None,
                           mass_basis: str = "weight",
                           density_kg_per_m3: float = STEEL_DENSITY_KG_PER_M3) -> list[ChannelStudyRow]:
    """Beaming frequency of the frame built from standard channels (Table C.1, Fig. 4.12).

    Parameters
    ----------
    channels : sequence of StandardChannel
        Default: the ten channels of Table C.1.
    n_channels : int
        Channels per frame (2).
    length_m : float
        Frame length (7.87 m).
    components_mass_kg : float
        Components mass; default 3300 kg (Table C.1 footer, 419.3 kg/m), which
        reproduces the table to 0.1 %. With C.9's 3408 kg the frequencies are 1.2-1.5 %
        lower.
    youngs_modulus_pa : float
        E (200 GPa).
    beta_l : float, optional
        Default 3.926602 (free-pinned).
    mass_basis : {"weight", "area"}
        Channel mass from the AISC weight in lb/ft (Table C.1) or from rho * area.
    density_kg_per_m3 : float
        rho, used with ``mass_basis="area"``.

    Returns
    -------
    list of ChannelStudyRow
    """
    if isinstance(n_channels, bool) or not isinstance(n_channels, int) or n_channels < 1:
        raise ParameterError("n_channels", n_channels, "an integer >= 1")
    one_of("mass_basis", mass_basis, ("weight", "area"))
    rho = positive("density_kg_per_m3", density_kg_per_m3, "kg/m^3")
    length, comp, E, bl = _common(length_m, components_mass_kg, youngs_modulus_pa,
                                  beta_l, "free-pinned")
    rows = []
    for ch in channels:
        if not isinstance(ch, StandardChannel):
            raise ParameterError("channels", ch, "StandardChannel entries")
        per_ch = (ch.mass_per_length_kg_per_m if mass_basis == "weight"
                  else rho * ch.area_m2)
        mu_ch = n_channels * per_ch
        omega = beaming_omega_rad_per_s(
            EI_N_m2=E * n_channels * ch.I_x_m4,
            mass_per_length_kg_per_m=mu_ch + comp / length, length_m=length, beta_l=bl)
        rows.append(ChannelStudyRow(
            designation=ch.designation, mass_per_length_kg_per_m=mu_ch, I_x_m4=ch.I_x_m4,
            frequency_hz=omega / (2.0 * math.pi), channel_mass_kg=mu_ch * length,
            total_mass_kg=mu_ch * length + comp))
    return rows
