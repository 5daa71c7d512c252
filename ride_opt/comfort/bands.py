"""One-third-octave band RMS from a PSD or a signal, and the band-method weighted RMS (thesis eq. 3.15-3.17).

Band ``n`` has the exact base-10 centre ``10^(n/10)`` Hz (IEC 61260 / ISO 8041) and the
nominal label of the R10 series (0.1, 0.125, 0.16, ..., 80 Hz).  Default edges are the
exact ``centre · 10^(±1/20)`` (0.8913 / 1.1220), which tile the axis; ``edges="thesis"``
gives eq. 3.15's rounded 0.89 / 1.12.

Eq. 3.16 as printed, ``∫ S(ω) dω`` over a band, is the band *mean square*; the band RMS
used in eq. 3.17 is its square root.  :func:`band_rms_from_psd` returns both.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt import validation as val
from ride_opt.comfort.weighting import _signal, weighting_gain
from ride_opt.errors import ParameterError

_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def nominal_frequency(n: int) -> float:
    """Nominal (R10) label of 1/3-octave band number ``n`` (centre ``10^(n/10)``)."""
    n = int(n)
    return round(_R10[n % 10] * 10.0 ** (n // 10), 6)


@dataclass(frozen=True)
class ThirdOctaveBands:
    """One-third-octave bands (thesis eq. 3.15; ISO 2631-1 / ISO 8041 band numbers).

    Attributes
    ----------
    index : ndarray of int
        Band numbers ``n`` (0 is 1 Hz, -10 is 0.1 Hz, 19 is 80 Hz).
    nominal_hz, centre_hz, lower_hz, upper_hz : ndarray
        Nominal label, exact centre ``10^(n/10)``, band edges.
    edges : str
        ``"exact"`` (``10^(±1/20)``) or ``"thesis"`` (0.89 / 1.12).
    """

    index: np.ndarray
    nominal_hz: np.ndarray
    centre_hz: np.ndarray
    lower_hz: np.ndarray
    upper_hz: np.ndarray
    edges: str

    def __len__(self):
        return int(self.index.size)

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index.tolist(), "nominal_hz": self.nominal_hz.tolist(),
                "centre_hz": self.centre_hz.tolist(), "lower_hz": self.lower_hz.tolist(),
                "upper_hz": self.upper_hz.tolist(), "edges": self.edges}


def third_octave_bands(f_min_hz: float = 0.1, f_max_hz: float = 80.0, edges: str = "exact") -> ThirdOctaveBands:
    """ISO preferred 1/3-octave bands whose nominal centres lie in ``[f_min, f_max]``.

    Parameters
    ----------
    f_min_hz, f_max_hz : float
        Range of nominal centre frequencies, Hz (default 0.1-80 Hz: 30 bands).
    edges : {"exact", "thesis"}
        ``"exact"``: ``centre · 10^(±1/20)``; ``"thesis"``: eq. 3.15, 0.89 / 1.12 x centre.
    """
    lo = val.positive("f_min_hz", f_min_hz, "Hz")
    hi = val.positive("f_max_hz", f_max_hz, "Hz")
    val.one_of("edges", edges, ("exact", "thesis"))
    if hi < lo:
        raise ParameterError("f_max_hz", f_max_hz, f"a frequency >= f_min_hz = {lo:g} Hz")
    n = np.arange(int(np.floor(10 * np.log10(lo))) - 1, int(np.ceil(10 * np.log10(hi))) + 2)
    nom = np.array([nominal_frequency(k) for k in n])  # type: ignore[arg-type]
    keep = (nom >= lo * (1 - 1e-9)) & (nom <= hi * (1 + 1e-9))
    if not np.any(keep):
        raise ParameterError("f_min_hz", f_min_hz, "a range that holds at least one band centre")
    n, nom = n[keep], nom[keep]
    fc = 10.0 ** (n / 10.0)
    kl, ku = (10 ** -0.05, 10 ** 0.05) if edges == "exact" else (0.89, 1.12)
    return ThirdOctaveBands(index=n, nominal_hz=nom, centre_hz=fc, lower_hz=fc * kl, upper_hz=fc * ku,
                            edges=edges)


@dataclass(frozen=True)
class BandSpectrum:
    """RMS per 1/3-octave band.

    Attributes
    ----------
    bands : ThirdOctaveBands
    mean_square : ndarray
        Band mean square (eq. 3.16 as printed), (unit)².
    rms : ndarray
        Band RMS, ``sqrt(mean_square)``.
    method : str
    """

    bands: ThirdOctaveBands
    mean_square: np.ndarray
    rms: np.ndarray
    method: str

    @property
    def centre_hz(self) -> npt.NDArray[np.float64]:
        return self.bands.centre_hz

    @property
    def nominal_hz(self) -> npt.NDArray[np.float64]:
        return self.bands.nominal_hz

    @property
    def total_rms(self) -> float:
        """RMS over all bands, ``sqrt(Σ mean_square)``."""
        return float(np.sqrt(np.sum(self.mean_square)))

    def to_dict(self) -> dict[str, Any]:
        return {"bands": self.bands.to_dict(), "mean_square": self.mean_square.tolist(),
                "rms": self.rms.tolist(), "method": self.method}


def band_rms_from_psd(f_hz: npt.NDArray[np.float64], psd: npt.NDArray[np.float64],
                      bands: ThirdOctaveBands | None = None) -> BandSpectrum:
    """Band RMS from a one-sided PSD (thesis eq. 3.15-3.16).

    The PSD is integrated over each band (trapezoid rule with linear interpolation at
    the band edges, exact for a piecewise-linear PSD).  The integral is the band mean
    square; the RMS is its square root.

    Parameters
    ----------
    f_hz : array_like
        Increasing frequencies, Hz.
    psd : array_like
        One-sided PSD, unit²/Hz (e.g. (m/s²)²/Hz from ``scipy.signal.welch``).
    bands : ThirdOctaveBands, optional
        Default :func:`third_octave_bands` ``()`` (0.1-80 Hz).

    Returns
    -------
    BandSpectrum
    """
    f = _signal("f_hz", f_hz)
    s = _signal("psd", psd)
    if s.size != f.size:
        raise ParameterError("psd", f"length {s.size}", f"the length of f_hz ({f.size})")
    if np.any(np.diff(f) <= 0):
        raise ParameterError("f_hz", "non-increasing array", "strictly increasing frequencies")
    if np.any(s < 0):
        raise ParameterError("psd", "negative values", "a PSD >= 0")
    bands = third_octave_bands() if bands is None else bands
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(f))])

    def cumint(x: Any) -> npt.NDArray[np.float64]:
        x = np.clip(x, f[0], f[-1])
        i = np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2)
        dx = x - f[i]
        slope = (s[i + 1] - s[i]) / (f[i + 1] - f[i])
        return cum[i] + s[i] * dx + 0.5 * slope * dx**2

    ms = np.maximum(cumint(bands.upper_hz) - cumint(bands.lower_hz), 0.0)
    return BandSpectrum(bands=bands, mean_square=ms, rms=np.sqrt(ms), method="psd")


def _default_nperseg(n, fs, bands):
    width = bands.upper_hz[0] - bands.lower_hz[0]
    want = 4.0 * fs / width  # >= 4 Welch bins across the lowest band
    return int(min(n, 2 ** int(np.ceil(np.log2(want)))))


def band_rms_from_signal(a: npt.NDArray[np.float64], fs: float, bands: ThirdOctaveBands | None = None,
                         method: str = "welch", nperseg: Any | None = None,
                         filter_order: int = 3) -> BandSpectrum:
    """Band RMS of a time signal.

    Parameters
    ----------
    a : array_like
        Signal (e.g. seat acceleration, m/s²).
    fs : float
        Sampling rate, Hz.
    bands : ThirdOctaveBands, optional
        Default 0.1-80 Hz; bands above ``fs/2`` are rejected.
    method : {"welch", "filter"}
        ``"welch"``: Hann-window Welch PSD (the thesis used Matlab's ``pwelch``) then
        :func:`band_rms_from_psd`; ``nperseg`` defaults to the power of two that puts
        at least 4 bins in the lowest band, capped at the signal length.
        ``"filter"``: a Butterworth band-pass of ``filter_order`` per band
        (``2·order`` poles), then the RMS of its output.

    Returns
    -------
    BandSpectrum
    """
    x = _signal("a", a, min_len=16)
    fs = val.positive("fs", fs, "Hz")
    val.one_of("method", method, ("welch", "filter"))
    bands = third_octave_bands() if bands is None else bands
    if bands.upper_hz[-1] >= fs / 2:
        raise ParameterError("fs", fs, f"a sampling rate above 2 x {bands.upper_hz[-1]:.4g} Hz "
                                       "(the top band edge) or fewer bands")
    if method == "welch":
        nps = _default_nperseg(x.size, fs, bands) if nperseg is None else val.positive_int(
            "nperseg", nperseg, 8)
        f, p = scipy.signal.welch(x, fs=fs, nperseg=min(nps, x.size))
        out = band_rms_from_psd(f[1:], p[1:], bands)
        return BandSpectrum(bands=bands, mean_square=out.mean_square, rms=out.rms, method="welch")
    order = val.positive_int("filter_order", filter_order, 1)
    ms = np.empty(len(bands))
    for i, (lo, hi) in enumerate(zip(bands.lower_hz, bands.upper_hz)):
        sos = scipy.signal.butter(order, [lo, hi], btype="bandpass", fs=fs, output="sos")
        ms[i] = np.mean(scipy.signal.sosfilt(sos, x) ** 2)
    return BandSpectrum(bands=bands, mean_square=ms, rms=np.sqrt(ms), method="filter")


def weighted_rms_from_bands(spectrum: BandSpectrum, weighting: str = "Wk", at: str = "centre") -> float:
    """Weighted RMS by the band method (thesis eq. 3.17): ``sqrt(Σ (W(f_c) a_rms)²)``.

    Parameters
    ----------
    spectrum : BandSpectrum
    weighting : {"Wk", "Wd"}
    at : {"centre", "nominal"}
        Evaluate W at the exact centre ``10^(n/10)`` (default; ISO 8041 Annex B) or the
        nominal label (ISO 2631-1 Table 3).
    """
    if not isinstance(spectrum, BandSpectrum):
        raise ParameterError("spectrum", type(spectrum).__name__, "a BandSpectrum")
    val.one_of("at", at, ("centre", "nominal"))
    f = spectrum.bands.centre_hz if at == "centre" else spectrum.bands.nominal_hz
    w = weighting_gain(weighting, f)
    return float(np.sqrt(np.sum((w * spectrum.rms) ** 2)))
