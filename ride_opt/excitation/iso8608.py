"""ISO 8608 road class of a measured profile, estimated from its displacement PSD.

ISO 8608:2016 clause 5 classifies a road by the displacement PSD ``G_d(n0)`` at the
reference spatial frequency ``n0 = 0.1`` cycles/m of the fitted line
``G_d(n) = G_d(n0) (n/n0)^-w`` with waviness ``w = 2``; Table 1 gives the class limits
(class A: below 32e-6 m³, then a factor of 4 per class up to H, each class centred on the
geometric mean ``16e-6 · 4^k`` m³ of :data:`ride_opt.excitation.psd.ISO8608_CLASSES`).

The PSD is a Welch estimate (Hann window, 50 % overlap, a linear trend removed from each
segment); :func:`estimate_iso_class` fits ``G_d(n0)`` with ``w = 2`` as the weighted mean of
``S(n_i) (n_i/n0)^2`` over the bins in the fit band, weight ``1/n_i`` (every octave counts
alike, as in a straight-line fit on log axes). Each term has expectation ``G_d(n0)`` for a
road of waviness 2, so the estimate is unbiased; its standard error is taken from the scatter
of groups of four adjacent bins (neighbouring Hann-window bins are correlated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ride_opt.errors import ParameterError
from ride_opt.excitation.psd import ISO8608_CLASSES

#: ISO 8608 reference spatial frequency, cycles/m, and the waviness of the class fit.
N0_CYCLES_PER_M = 0.1
WAVINESS = 2.0
#: Spatial-frequency range of the ISO 8608 classification, cycles/m (0.011-2.83, the octave bands of the standard).
ISO_BAND_CYCLES_PER_M = (0.011, 2.83)
#: Welch segments: at least this many (half-overlapping) per record.
MIN_SEGMENTS = 7
#: First Welch bin of the class fit (the window's bias on a steep spectrum, see :func:`estimate_iso_class`).
FIRST_FIT_BIN = 10


@dataclass(frozen=True)
class WelchPSD:
    """One-sided spatial displacement PSD of a profile (Welch estimate).

    Attributes
    ----------
    n_cycles_per_m : ndarray
        Spatial frequencies, cycles/m (the zero bin excluded).
    psd_m3 : ndarray
        ``S(n)``, m²/(cycle/m) = m³.
    segment_m : float
        Welch segment length, m (the resolution is ``1/segment_m``).
    n_segments : int
        Number of half-overlapping segments averaged.
    """

    n_cycles_per_m: np.ndarray
    psd_m3: np.ndarray
    segment_m: float
    n_segments: int


@dataclass(frozen=True)
class ISOClassEstimate:
    """ISO 8608 class of a profile (clause 5, Table 1).

    Attributes
    ----------
    iso_class : str
        ``"A"`` ... ``"H"``.
    gd_n0_m3 : float
        Fitted ``G_d(n0)``, m³, at ``n0 = 0.1`` cycles/m with ``w = 2``.
    rel_std_error : float
        Standard error of ``gd_n0_m3`` relative to it (from the scatter of the PSD bins).
    waviness_fit : float
        Waviness of a free straight-line fit on log axes (informative; the class uses ``w = 2``).
    band_cycles_per_m : tuple of float
        Fit band, cycles/m.
    n_bins : int
        PSD bins in the fit band.
    """

    iso_class: str
    gd_n0_m3: float
    rel_std_error: float
    waviness_fit: float
    band_cycles_per_m: tuple[float, float]
    n_bins: int

    def to_dict(self) -> dict:
        """Plain-dict form (JSON).

        Returns
        -------
        dict
        """
        return {"iso_class": self.iso_class, "Gd_n0_m3": self.gd_n0_m3, "n0_cycles_per_m": N0_CYCLES_PER_M,
                "w": WAVINESS, "rel_std_error": self.rel_std_error, "waviness_fit": self.waviness_fit,
                "band_cycles_per_m": list(self.band_cycles_per_m), "n_bins": self.n_bins,
                "standard": "ISO 8608:2016 clause 5, Table 1"}


def iso_class_of(gd_n0_m3: float) -> str:
    """ISO 8608 class whose Table 1 limits hold ``G_d(n0)``.

    Class ``k`` (A = 0) spans ``[8e-6 · 4^k, 32e-6 · 4^k)`` m³ around its geometric mean
    ``16e-6 · 4^k``; A has no lower limit and H no upper limit.

    Parameters
    ----------
    gd_n0_m3 : float
        ``G_d(n0)`` at ``n0 = 0.1`` cycles/m, m³ (> 0).

    Returns
    -------
    str
        ``"A"`` ... ``"H"``.
    """
    if not (isinstance(gd_n0_m3, (int, float)) and math.isfinite(gd_n0_m3) and gd_n0_m3 > 0):
        raise ParameterError("gd_n0_m3", gd_n0_m3, "a positive PSD value in m^3")
    letters = list(ISO8608_CLASSES)
    k = math.floor(math.log(gd_n0_m3 / 8e-6, 4.0))   # class k covers [8e-6 4^k, 32e-6 4^k)
    return letters[min(max(k, 0), len(letters) - 1)]


def welch_psd(elevation_m: npt.ArrayLike, dx_m: float, segment_m: float | None = None) -> WelchPSD:
    """Welch estimate of the one-sided spatial PSD of a uniformly sampled profile.

    Parameters
    ----------
    elevation_m : array_like
        Elevations on a uniform grid, m.
    dx_m : float
        Grid spacing, m.
    segment_m : float, optional
        Segment length, m (default: the record length over 4, so that at least
        :data:`MIN_SEGMENTS` half-overlapping segments are averaged).

    Returns
    -------
    WelchPSD
    """
    import scipy.signal

    z = np.asarray(elevation_m, dtype=float)
    n_pts = z.size
    nseg = int(n_pts // 4) if segment_m is None else round(segment_m / dx_m)
    nseg = max(min(nseg, n_pts), 16)
    n, s = scipy.signal.welch(z, fs=1.0 / dx_m, window="hann", nperseg=nseg, noverlap=nseg // 2,
                              detrend="linear", scaling="density")
    n_segments = 1 + (n_pts - nseg) // (nseg - nseg // 2)
    return WelchPSD(n_cycles_per_m=n[1:], psd_m3=s[1:], segment_m=nseg * dx_m, n_segments=n_segments)


def estimate_iso_class(psd: WelchPSD, dx_m: float) -> ISOClassEstimate:
    """Fit ``G_d(n0)`` (``w = 2``) to a Welch PSD and classify it (ISO 8608:2016 clause 5, Table 1).

    The fit band is the ISO range 0.011-2.83 cycles/m cut to what the record resolves: from the
    tenth Welch bin (``10/segment``: the Hann window's main lobe, two bins wide, averages the steep
    ``n^-2`` spectrum and biases the lowest bins upwards, by +60 % at bin 2 and below +2 % from bin
    10) to 0.4/dx (80 % of the Nyquist frequency, clear of an anti-alias filter's roll-off).

    Parameters
    ----------
    psd : WelchPSD
        From :func:`welch_psd`.
    dx_m : float
        Sample spacing of the profile, m.

    Returns
    -------
    ISOClassEstimate
    """
    lo = max(ISO_BAND_CYCLES_PER_M[0], FIRST_FIT_BIN / psd.segment_m)
    hi = min(ISO_BAND_CYCLES_PER_M[1], 0.4 / dx_m)
    n, s = psd.n_cycles_per_m, psd.psd_m3
    sel = (n >= lo) & (n <= hi)
    if hi <= lo or np.count_nonzero(sel) < 8:
        raise ParameterError("road profile", f"{psd.segment_m * psd.n_segments:.4g} m at {dx_m:.4g} m spacing",
                             f"a profile that resolves the ISO 8608 band: Welch segments longer than {FIRST_FIT_BIN}/{hi:.3g} m "
                             "with at least 8 PSD bins between 0.011 and 2.83 cycles/m")
    n, s = n[sel], s[sel]
    r = s * (n / N0_CYCLES_PER_M) ** WAVINESS
    w = 1.0 / n
    gd = float(np.sum(w * r) / np.sum(w))
    groups = n.size // 4
    if groups >= 2:
        rg = np.add.reduceat((w * r)[:groups * 4], np.arange(0, groups * 4, 4))
        wg = np.add.reduceat(w[:groups * 4], np.arange(0, groups * 4, 4))
        se = float(np.sqrt(np.sum((rg - wg * gd) ** 2)) / np.sum(wg))
    else:
        se = float("nan")
    pos = s > 0
    slope = np.polyfit(np.log(n[pos]), np.log(s[pos]), 1)[0] if np.count_nonzero(pos) >= 2 else float("nan")
    return ISOClassEstimate(iso_class=iso_class_of(gd), gd_n0_m3=gd, rel_std_error=se / gd,
                            waviness_fit=float(-slope), band_cycles_per_m=(float(n[0]), float(n[-1])),
                            n_bins=int(n.size))


def octave_smoothed(psd: WelchPSD, lo: float, hi: float, fraction: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Average a Welch PSD in ``1/fraction``-octave bands between ``lo`` and ``hi`` (cycles/m).

    Parameters
    ----------
    psd : WelchPSD
    lo, hi : float
        Band, cycles/m.
    fraction : int
        Bands per octave.

    Returns
    -------
    n : ndarray
        Mean spatial frequency of the bins in each (non-empty) band, cycles/m.
    s : ndarray
        Mean PSD of those bins, m³.
    """
    n, s = psd.n_cycles_per_m, psd.psd_m3
    sel = (n >= lo) & (n <= hi)
    n, s = n[sel], s[sel]
    edges = lo * 2.0 ** (np.arange(0, math.log2(hi / lo) * fraction + 2) / fraction)
    idx = np.digitize(n, edges)
    keep = np.unique(idx)
    return (np.array([n[idx == k].mean() for k in keep]), np.array([s[idx == k].mean() for k in keep]))
