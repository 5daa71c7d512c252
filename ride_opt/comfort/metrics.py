"""Scalar ride metrics: weighted and total RMS, VDV, running RMS / MTVV, crest factor (thesis eq. 3.17-3.18,
eq. 2.1; ISO 2631-1 §6), and :func:`ride_metrics`, all of them for one seat record.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt import validation as val
from ride_opt.comfort.bands import BandSpectrum, band_rms_from_signal, third_octave_bands, weighted_rms_from_bands
from ride_opt.comfort.classes import ComfortClass, comfort_class
from ride_opt.comfort.weighting import _signal, weight_signal
from ride_opt.errors import ParameterError
from ride_opt.units import G


def weighted_rms(a: npt.NDArray[np.float64], fs: float, weighting: str = "Wk", settle_s: float = 0.0) -> float:
    """Weighted RMS by filtering in time (ISO 2631-1 §6.1, eq. 1).

    The digital weighting (:func:`digital_weighting_sos`) is applied to ``a`` and the
    RMS of the output is taken, skipping the first ``settle_s`` seconds (filter start-up).
    """
    fs = val.positive("fs", fs, "Hz")
    settle = val.non_negative("settle_s", settle_s, "s")
    aw = weight_signal(a, fs, weighting)
    k = int(round(settle * fs))
    if k >= aw.size - 1:
        raise ParameterError("settle_s", settle_s, f"less than the record length {aw.size / fs:g} s")
    return float(np.sqrt(np.mean(aw[k:] ** 2)))


def total_weighted_rms(a_w_x: float, a_w_z: float, k_x: float = 1.0, k_z: float = 1.0) -> float:
    """Total weighted RMS (thesis eq. 3.18; ISO 2631-1 eq. 9 with k = 1 as in the thesis).

    ``a_t = sqrt((k_x a_wx)² + (k_z a_wz)²)``; ISO 2631-1 §8.2 uses k_x = 1.4 for health
    but k = 1 for comfort, which is what the thesis uses.
    """
    ax = val.non_negative("a_w_x", a_w_x, "m/s^2")
    az = val.non_negative("a_w_z", a_w_z, "m/s^2")
    kx = val.positive("k_x", k_x)
    kz = val.positive("k_z", k_z)
    return float(np.hypot(kx * ax, kz * az))


def vdv(a_w: Sequence[float] | npt.NDArray[np.float64], fs: float) -> float:
    """Vibration dose value ``(∫ a_w⁴ dt)^(1/4)`` in m/s^1.75 (thesis eq. 2.1, ISO 2631-1 §6.3.3)."""
    x = _signal("a_w", a_w)
    fs = val.positive("fs", fs, "Hz")
    return float((np.sum(x**4) / fs) ** 0.25)


def running_rms(a_w: npt.NDArray[np.float64], fs: float, tau_s: float = 1.0,
                method: str = "linear") -> npt.NDArray[np.float64]:
    """Running RMS (ISO 2631-1 §6.3.2, eq. 2-3).

    ``"linear"``: ``sqrt(1/τ ∫_{t-τ}^{t} a_w² dt)`` for every full window (length
    ``n - round(τ fs) + 1``).  ``"exponential"``: ``sqrt(1/τ ∫ a_w²(ξ) e^{(ξ-t)/τ} dξ)``.
    """
    x = _signal("a_w", a_w)
    fs = val.positive("fs", fs, "Hz")
    tau = val.positive("tau_s", tau_s, "s")
    val.one_of("method", method, ("linear", "exponential"))
    if method == "linear":
        m = int(round(tau * fs))
        if m < 1 or m > x.size:
            raise ParameterError("tau_s", tau_s, f"a window between 1/fs and the record length "
                                                 f"{x.size / fs:g} s")
        c = np.concatenate([[0.0], np.cumsum(x**2)])
        return np.sqrt(np.maximum(c[m:] - c[:-m], 0.0) / m)
    alpha = np.exp(-1.0 / (tau * fs))
    y = scipy.signal.lfilter([1.0 - alpha], [1.0, -alpha], x**2)
    return np.sqrt(y)


def mtvv(a_w: npt.NDArray[np.float64], fs: float, tau_s: float = 1.0, method: str = "linear") -> float:
    """Maximum transient vibration value: the maximum of :func:`running_rms` (τ = 1 s)."""
    return float(np.max(running_rms(a_w, fs, tau_s, method)))


def crest_factor(a_w: npt.NDArray[np.float64]) -> float:
    """Crest factor ``max|a_w| / rms(a_w)`` (ISO 2631-1 §6.2.1)."""
    x = _signal("a_w", a_w)
    r = np.sqrt(np.mean(x**2))
    if r == 0:
        raise ParameterError("a_w", "all zeros", "a signal with non-zero RMS")
    return float(np.max(np.abs(x)) / r)


@dataclass(frozen=True)
class RideMetrics:
    """ISO 2631-1 ride metrics of a seat acceleration record (thesis §3.3).

    All accelerations in m/s².  ``*_x`` fields are None when no fore-aft record is given.
    """

    a_wz: float
    a_wx: float | None
    a_total: float
    vdv_z: float
    mtvv_z: float
    crest_factor_z: float
    comfort: ComfortClass
    bands_z: BandSpectrum
    bands_x: BandSpectrum | None
    fs_hz: float
    method: str

    def to_dict(self) -> dict[str, Any]:
        return {"a_wz": self.a_wz, "a_wx": self.a_wx, "a_total": self.a_total,
                "a_total_g": self.a_total / G, "vdv_z": self.vdv_z, "mtvv_z": self.mtvv_z,
                "crest_factor_z": self.crest_factor_z, "comfort": self.comfort.to_dict(),
                "bands_z": self.bands_z.to_dict(),
                "bands_x": None if self.bands_x is None else self.bands_x.to_dict(),
                "fs_hz": self.fs_hz, "method": self.method}


def ride_metrics(a_z: npt.NDArray[np.float64], fs: float, a_x: npt.NDArray[np.float64] | None = None,
                 method: str = "bands", rule: str = "thesis", settle_s: float = 0.0) -> RideMetrics:
    """Weighted, total, VDV, MTVV, crest factor and comfort class of seat accelerations.

    Parameters
    ----------
    a_z : array_like
        Vertical seat acceleration, m/s² (weighted with Wk).
    fs : float
        Sampling rate, Hz.
    a_x : array_like, optional
        Fore-aft seat acceleration, m/s² (weighted with Wd).
    method : {"bands", "time"}
        Weighted RMS by the thesis' band method (eq. 3.17, Welch PSD) or by filtering.
    rule : str
        Comfort-class rule, see :func:`comfort_class`.
    settle_s : float
        Start-up time skipped by the time-domain metrics, s.
    """
    fs = val.positive("fs", fs, "Hz")
    val.one_of("method", method, ("bands", "time"))
    z = _signal("a_z", a_z, min_len=16)
    fmax = min(80.0, 0.44 * fs)
    bands = third_octave_bands(0.1, fmax)
    bz = band_rms_from_signal(z, fs, bands)
    bx = None if a_x is None else band_rms_from_signal(_signal("a_x", a_x, 16), fs, bands)
    if method == "bands":
        awz = weighted_rms_from_bands(bz, "Wk")
        awx = None if bx is None else weighted_rms_from_bands(bx, "Wd")
    else:
        awz = weighted_rms(z, fs, "Wk", settle_s)
        awx = None if a_x is None else weighted_rms(a_x, fs, "Wd", settle_s)
    at = total_weighted_rms(0.0 if awx is None else awx, awz)
    k = int(round(val.non_negative("settle_s", settle_s, "s") * fs))
    zw = weight_signal(z, fs, "Wk")[k:]
    return RideMetrics(a_wz=awz, a_wx=awx, a_total=at, vdv_z=vdv(zw, fs),
                       mtvv_z=mtvv(zw, fs) if zw.size >= fs else float(np.sqrt(np.mean(zw**2))),
                       crest_factor_z=crest_factor(zw), comfort=comfort_class(at, rule),
                       bands_z=bz, bands_x=bx, fs_hz=fs, method=method)
