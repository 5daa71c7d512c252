"""Ride against tractor frame beaming frequency (thesis §4.2, Fig. 4.11-4.14, Table C.1).

Abscissa
--------
The study's frequency is the **frame's own first beaming frequency** (eq. 4.1-4.3),
``f = f0 sqrt((EI/EI0) (m0/m))`` with ``f0`` the model's nominal tractor-beaming mode
(6.89 Hz, Table 4.1: 6.9 Hz), ``EI0 = EI_t`` and ``m0 = m_t``.  In the coupled
15-d.o.f. model the mode with the largest frame-bending content veers through the
trailer beaming (8.1 Hz), drive-axle hop (8.6-9.7 Hz) and engine (14 Hz) modes as
``EI_t`` rises (measured: EI x2 gives a ``q_t``-dominated mode only at 7.8 and 9.6 Hz),
so the frame frequency is the unambiguous design variable; the coupled-model mode
with the largest ``q_t`` share is reported next to it.

Variants
--------
``stiffness``  ``EI_t`` scaled by ``(f/f0)^2``, no mass change (the pure frequency effect).
``plates``     steel plates on the flanges (eq. C.14-C.17, :func:`ride_opt.models.frame_section.plates_for_frequency`,
               eq. C.15 plate inertia as printed): ``EI_t`` scaled by the section's
               ``I/I_nom``, the plates' mass added to ``m_t`` and, uniformly along the
               frame, to ``I_t`` (parallel axis).  §4.2: ~625 kg for 10.5 Hz (ours: 605 kg for the nominal section, 596 kg on the calibrated baseline truck, whose EI_t sets the starting frequency).
``channels``   the AISC channels of Table C.1 replacing the nominal 300x75x7 mm
               channels: ``EI_t`` scaled by ``2 I_x / I_nom``, ``m_t`` changed by the
               channels' mass difference.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from ride_opt.models import channels
from ride_opt.models import frame_section as fs
from ride_opt.design.objective import SpectralObjective
from ride_opt.errors import ParameterError
from ride_opt.analysis.modal import modal_analysis
from ride_opt.models.truck import DOF_NAMES
from ride_opt.params import load_truck

VARIANTS = ("stiffness", "plates", "channels")


def model_beaming_hz(truck):
    """Tractor-beaming frequency of the coupled model: the mode with the largest ``q_t`` share."""
    iq = DOF_NAMES.index("q_t")
    modes = modal_analysis(truck, match=False).modes
    best = max(modes, key=lambda m: m.shape_magnitude[iq] / max(max(m.shape_magnitude), 1e-300))
    return float(best.frequency_hz)


def nominal_beaming_hz(truck):
    """``f0``: the model's nominal tractor-beaming mode (Table 4.1 row 10)."""
    return float(modal_analysis(truck).matched()[9].frequency_hz)


def _add_frame_mass(truck, dm):
    """Spread ``dm`` kg uniformly along the tractor frame: mass and pitch inertia about the CG."""
    L = truck.L_t
    d = 0.5 * L - truck.x_cg_tractor
    return {"m_t": truck.m_t + dm, "I_t": truck.I_t + dm * (L**2 / 12.0 + d**2)}


def frame_variant(truck, variant, frequency_hz=None, channel=None, f0_hz=None):
    """The truck with a stiffer frame and the mass it costs.

    Parameters
    ----------
    truck : TruckParameters
    variant : {"stiffness", "plates", "channels"}
    frequency_hz : float
        Frame beaming frequency wanted (``stiffness``, ``plates``).
    channel : ride_opt.models.channels.StandardChannel
        For ``channels``.
    f0_hz : float, optional
        Nominal frame frequency (default :func:`nominal_beaming_hz`).

    Returns
    -------
    (TruckParameters, dict)
        The modified truck and ``{"frame_frequency_hz", "added_mass_kg", "EI_ratio", ...}``.
    """
    if variant not in VARIANTS:
        raise ParameterError("variant", variant, "one of " + ", ".join(VARIANTS))
    f0 = nominal_beaming_hz(truck) if f0_hz is None else float(f0_hz)
    info = {"variant": variant}
    if variant == "stiffness":
        ratio = (float(frequency_hz) / f0) ** 2
        new = truck.replace(EI_t=truck.EI_t * ratio)
        info.update(EI_ratio=ratio, added_mass_kg=0.0)
    elif variant == "plates":
        iso_nom = fs.frame_beaming().frequency_hz
        if float(frequency_hz) <= f0 * (1 + 1e-9):
            new, ratio, dm, t_mm = truck, 1.0, 0.0, 0.0
        else:
            pr = fs.plates_for_frequency(float(frequency_hz) / f0 * iso_nom)
            sec = fs.FrameSection(plate_thickness_mm=pr.plate_thickness_mm)
            ratio = sec.second_moment_m4 / fs.FrameSection().second_moment_m4
            dm, t_mm = pr.added_mass_kg, pr.plate_thickness_mm
            new = truck.replace(EI_t=truck.EI_t * ratio, **_add_frame_mass(truck, dm))
        info.update(EI_ratio=ratio, added_mass_kg=dm, plate_thickness_mm=t_mm)
    else:
        if channel is None:
            raise ParameterError("channel", None, "a StandardChannel of ride_opt.models.channels.STANDARD_CHANNELS")
        i_nom = fs.FrameSection().second_moment_m4
        mu_nom = fs.FrameSection().mass_per_length_kg_per_m
        ratio = 2 * channel.I_x_m4 / i_nom
        dm = (2 * channel.mass_per_length_kg_per_m - mu_nom) * truck.L_t
        new = truck.replace(EI_t=truck.EI_t * ratio, **_add_frame_mass(truck, dm))
        info.update(EI_ratio=ratio, added_mass_kg=dm, channel=channel.designation)
    info["frame_frequency_hz"] = f0 * np.sqrt(info["EI_ratio"] * truck.m_t / new.m_t)
    return new, info


@dataclass
class FrameStudy:
    """Ride against frame beaming frequency (Fig. 4.13/4.14) for the variants studied.

    Attributes
    ----------
    rows : list of dict
        One per (variant, frequency or channel): frame and model beaming frequency,
        added mass, ride per road (total/vertical/longitudinal, g; change % vs the nominal frame, negative = better;
        5-10 Hz band share) .
    baseline : dict
        The nominal frame's ride per road.
    """

    rows: list
    baseline: dict
    f0_hz: float
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self):
        return {"rows": self.rows, "baseline": self.baseline, "f0_hz": self.f0_hz, "parameters": self.parameters,
                "wall_s": self.wall_s}

    def curve(self, variant, road="smooth_highway", key="total_g"):
        r = [x for x in self.rows if x["variant"] == variant]
        return np.array([x["frame_frequency_hz"] for x in r]), np.array([x["ride"][road][key] for x in r])


def _ride(objectives, truck):
    out = {}
    for road, obj in objectives.items():
        v = obj.evaluate(truck)
        bands = obj.band_breakdown(truck)
        out[road] = {**v.to_dict(), "beaming_band_share_pct": {
            "vertical": bands["seat_accel"]["beaming_5_10Hz"]["share_pct"],
            "longitudinal": bands["seat_fore_aft_accel"]["beaming_5_10Hz"]["share_pct"]}}
    return out


def frame_study(truck=None, frequencies_hz=None, variants=("stiffness", "plates", "channels"),
                roads=("smooth_highway", "gravel")):
    """Ride (frequency domain, continuous weighting) against frame beaming frequency (Fig. 4.13/4.14).

    Parameters
    ----------
    truck : TruckParameters, optional
        Default the baseline rear-suspended cab.
    frequencies_hz : array_like, optional
        Frame frequencies for the ``stiffness`` and ``plates`` variants (default 6-14 Hz, 17 points).
    variants : sequence of str
    roads : sequence of str
        Each at its thesis speed.

    Returns
    -------
    FrameStudy
    """
    t0 = time.perf_counter()
    truck = truck or load_truck("baseline_rear_cab")
    freqs = np.linspace(6.0, 14.0, 17) if frequencies_hz is None else np.asarray(frequencies_hz, dtype=float)
    objectives = {r: SpectralObjective(r) for r in roads}
    f0 = nominal_beaming_hz(truck)
    base = _ride(objectives, truck)
    rows = []
    for variant in variants:
        items = channels.STANDARD_CHANNELS if variant == "channels" else freqs
        for item in items:
            kw = {"channel": item} if variant == "channels" else {"frequency_hz": float(item)}
            if variant == "plates" and kw["frequency_hz"] < f0:
                continue   # plates cannot lower the frequency
            tr, info = frame_variant(truck, variant, f0_hz=f0, **kw)
            ride = _ride(objectives, tr)
            for road in roads:
                ride[road]["change_pct"] = 100.0 * (ride[road]["total_g"] / base[road]["total_g"] - 1.0)
            rows.append({**info, "model_beaming_hz": model_beaming_hz(tr), "ride": ride,
                         "EI_t": tr.EI_t, "m_t": tr.m_t, "I_t": tr.I_t})
    params = {"truck": truck.to_dict(), "roads": {r: o.to_dict() for r, o in objectives.items()},
              "frequencies_hz": freqs.tolist(), "variants": list(variants),
              "plate_model": "thesis (eq. C.15)", "f0_hz": f0}
    return FrameStudy(rows, base, f0, params, time.perf_counter() - t0)
