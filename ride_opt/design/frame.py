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

Where the frame bending veers with another mode (engine heave ``z_e`` near 14 Hz: between the 12.0
and 12.5 Hz plate targets the pick moves from 11.77 Hz to 14.20 Hz, over the 12.12 Hz partner that
holds 0.52 of ``q_t`` against the leader's 0.57) the coupled model has no single beaming mode in
that band; :func:`veering_note` marks the row where the pick jumps (:class:`BeamingModes`).

Variants
--------
``stiffness``
    ``EI_t`` scaled by ``(f/f0)^2``, no mass change (the pure frequency effect).
``plates``
    steel plates on the flanges (eq. C.14-C.17, :func:`ride_opt.models.frame_section.plates_for_frequency`,
    eq. C.15 plate inertia as printed): ``EI_t`` scaled by the section's
    ``I/I_nom``, the plates' mass added to ``m_t`` and, uniformly along the
    frame, to ``I_t`` (parallel axis).  §4.2: ~625 kg for 10.5 Hz (ours: 605 kg for the nominal section, 596 kg on the calibrated baseline truck, whose EI_t sets the starting frequency).
``channels``
    the AISC channels of Table C.1 replacing the nominal 300x75x7 mm
    channels: ``EI_t`` scaled by ``2 I_x / I_nom``, ``m_t`` changed by the
    channels' mass difference.
"""

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ride_opt.analysis.modal import modal_analysis
from ride_opt.design.objective import SpectralObjective
from ride_opt.errors import ParameterError
from ride_opt.models import channels
from ride_opt.models import frame_section as fs
from ride_opt.models.truck import DOF_NAMES
from ride_opt.params import TruckParameters, load_truck

VARIANTS = ("stiffness", "plates", "channels")


@dataclass(frozen=True)
class BeamingModes:
    """The two coupled-model modes with the largest share of the tractor frame bending ``q_t``.

    The share of mode ``r`` is ``Re(v_qr w_rq)`` summed over its conjugate pair, with ``V`` the
    eigenvectors of the state matrix ``A`` and ``W = V^-1``: the modal expansion of the identity,
    so the shares of all modes sum to exactly 1 (unit-free, unlike comparing shape entries of
    ``q_t`` with entries in metres).  The leader is the model's beaming mode.

    Attributes
    ----------
    frequency_hz, share : float
        The leading mode (``|lambda| / 2 pi``) and its ``q_t`` share.
    dominant_dof : str
        Its largest shape entry (Table A.7 style).
    partner_hz, partner_share : float
        The runner-up mode.
    partner_dof : str
    """

    frequency_hz: float
    share: float
    dominant_dof: str
    partner_hz: float
    partner_share: float
    partner_dof: str

    def to_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "share": self.share, "dominant_dof": self.dominant_dof,
                "partner_hz": self.partner_hz, "partner_share": self.partner_share, "partner_dof": self.partner_dof}


def model_beaming(truck: TruckParameters) -> BeamingModes:
    """The coupled model's tractor-beaming mode and the runner-up by share of ``q_t`` (see :class:`BeamingModes`)."""
    from ride_opt.models.truck import N_DOF, TruckModel

    iq = DOF_NAMES.index("q_t")
    lam, V = np.linalg.eig(TruckModel(truck).state_space()[0])
    W = np.linalg.inv(V)
    osc = np.flatnonzero(lam.imag > 1e-9 * np.max(np.abs(lam)))
    share = 2.0 * np.real(V[iq, osc] * W[osc, iq])
    first, second = osc[np.argsort(-share)[:2]]
    s_first, s_second = np.sort(share)[::-1][:2]

    def dof(k: int) -> str:
        return DOF_NAMES[int(np.argmax(np.abs(V[:N_DOF, k])))]

    return BeamingModes(float(abs(lam[first]) / (2 * np.pi)), float(s_first), dof(first),
                        float(abs(lam[second]) / (2 * np.pi)), float(s_second), dof(second))


def model_beaming_hz(truck: TruckParameters) -> float:
    """Tractor-beaming frequency of the coupled model: the mode with the largest ``q_t`` share."""
    return model_beaming(truck).frequency_hz


def veering_note(previous: BeamingModes, current: BeamingModes) -> "str | None":
    """One line when the beaming pick jumped across its partner mode since the previous frame frequency, else None.

    Near the engine-heave (``z_e``, Table 4.1: 14 Hz) and drive-axle modes the frame bending veers:
    two modes share ``q_t`` and the pick moves from one branch to the other, so the model's beaming
    frequency jumps over the partner's frequency band (no mode of the coupled model is "the" beaming
    mode there).
    """
    lo, hi = sorted((previous.frequency_hz, current.frequency_hz))
    if not lo < current.partner_hz < hi:
        return None
    return (f"beaming veers with {current.partner_dof}: frame bending shared by {current.partner_hz:.2f} Hz "
            f"({current.partner_dof}, q_t share {current.partner_share:.2f}) and {current.frequency_hz:.2f} Hz "
            f"({current.dominant_dof}, {current.share:.2f}); the pick jumps from {previous.frequency_hz:.2f} Hz "
            f"across the partner mode")


def nominal_beaming_hz(truck: TruckParameters) -> float:
    """``f0``: the model's nominal tractor-beaming mode (Table 4.1 row 10)."""
    return float(modal_analysis(truck).matched()[9].frequency_hz)


def _add_frame_mass(truck, dm):
    """Spread ``dm`` kg uniformly along the tractor frame: mass and pitch inertia about the CG."""
    L = truck.L_t
    d = 0.5 * L - truck.x_cg_tractor
    return {"m_t": truck.m_t + dm, "I_t": truck.I_t + dm * (L**2 / 12.0 + d**2)}


def frame_variant(truck: TruckParameters, variant: str, frequency_hz: "float | None" = None,
                  channel: "channels.StandardChannel | None" = None,
                  f0_hz: "float | None" = None) -> "tuple[TruckParameters, dict[str, Any]]":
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
    if variant in ("stiffness", "plates") and frequency_hz is None:
        raise ParameterError("frequency_hz", None, f"a frame beaming frequency in Hz for variant {variant!r}")
    f0 = nominal_beaming_hz(truck) if f0_hz is None else float(f0_hz)
    info: dict[str, Any] = {"variant": variant}
    if variant == "stiffness":
        assert frequency_hz is not None   # checked above
        ratio = (float(frequency_hz) / f0) ** 2
        new = truck.replace(EI_t=truck.EI_t * ratio)
        info.update(EI_ratio=ratio, added_mass_kg=0.0)
    elif variant == "plates":
        assert frequency_hz is not None   # checked above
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
        One per (variant, frequency or channel): frame and model beaming frequency
        (``model_beaming``: :class:`BeamingModes` as a dict; ``model_beaming_note``: one line where the
        pick jumps across a veering partner, else None), added mass, ride per road (total/vertical/longitudinal, g; change % vs the nominal frame, negative = better;
        5-10 Hz band share) .
    baseline : dict
        The nominal frame's ride per road.
    """

    rows: list
    baseline: dict
    f0_hz: float
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return {"rows": self.rows, "baseline": self.baseline, "f0_hz": self.f0_hz, "parameters": self.parameters,
                "wall_s": self.wall_s}

    def curve(self, variant: str, road: str = "smooth_highway", key: str = "total_g") -> "tuple[np.ndarray, np.ndarray]":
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


def _annotate_veering(rows):
    """Set ``model_beaming_hz``, ``model_beaming`` (dict) and ``model_beaming_note`` on each row.

    The note (:func:`veering_note`) compares a row with the variant's row at the next lower frame frequency.
    """
    for variant in {r["variant"] for r in rows}:
        previous = None
        for r in sorted((r for r in rows if r["variant"] == variant), key=lambda r: r["frame_frequency_hz"]):
            mb = r["model_beaming"]
            r["model_beaming_note"] = None if previous is None else veering_note(previous, mb)
            r["model_beaming_hz"], r["model_beaming"], previous = mb.frequency_hz, mb.to_dict(), mb


def frame_study(truck: "TruckParameters | None" = None, frequencies_hz: "np.ndarray | None" = None,
                variants: Sequence[str] = ("stiffness", "plates", "channels"),
                roads: Sequence[str] = ("smooth_highway", "gravel")) -> "FrameStudy":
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
    rows: list[dict[str, Any]] = []
    for variant in variants:
        items: Iterable[Any] = channels.STANDARD_CHANNELS if variant == "channels" else freqs   # channels or Hz
        for item in items:
            kw: dict[str, Any] = {"channel": item} if variant == "channels" else {"frequency_hz": float(item)}
            if variant == "plates" and kw["frequency_hz"] < f0:
                continue   # plates cannot lower the frequency
            tr, info = frame_variant(truck, variant, f0_hz=f0, **kw)
            ride = _ride(objectives, tr)
            for road in roads:
                ride[road]["change_pct"] = 100.0 * (ride[road]["total_g"] / base[road]["total_g"] - 1.0)
            rows.append({**info, "model_beaming_hz": 0.0, "model_beaming": model_beaming(tr), "ride": ride,
                         "EI_t": tr.EI_t, "m_t": tr.m_t, "I_t": tr.I_t})
    _annotate_veering(rows)
    params = {"truck": truck.to_dict(), "roads": {r: o.to_dict() for r, o in objectives.items()},
              "frequencies_hz": freqs.tolist(), "variants": list(variants),
              "plate_model": "thesis (eq. C.15)", "f0_hz": f0}
    return FrameStudy(rows, base, f0, params, time.perf_counter() - t0)
