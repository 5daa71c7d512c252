"""ISO 2631-1 ride metrics: Wk/Wd weighting, 1/3-octave RMS, weighted/total RMS, VDV,
MTVV, comfort class, and the ISO 2631:1974 fatigue-decreased-proficiency boundaries.

Thesis §3.3 (eq. 3.15-3.18, Table 3.4, Fig. 3.3), eq. 2.1 (VDV) and §5.4 (ISO 8041
weighting filter); ISO 2631-1:1997 Annex A and §6; ISO 8041-1:2017 Annex B.

Frequency weightings
--------------------
The weightings are the analog filters of ISO 2631-1:1997 Annex A (= ISO 8041), with
``ω_i = 2π f_i``, ``Q1 = Q2 = 1/√2`` and the parameters of DESIGN.md:

* band limiting, high pass  ``Hh = s² / (s² + ω1 s/Q1 + ω1²)``           (f1 = 0.4 Hz)
* band limiting, low pass   ``Hl = ω2² / (s² + ω2 s/Q2 + ω2²)``          (f2 = 100 Hz)
* a-v transition            ``Ht = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²)``
* upward step (Wk only)     ``Hs = (s² + ω5 s/Q5 + ω5²) / (s² + ω6 s/Q6 + ω6²)``

Wk: f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91.
Wd: f3 = f4 = 2.0 Hz, Q4 = 0.63.  ``W = Hh Hl Ht Hs``.  These reproduce the design-goal
factors of ISO 8041-1:2017 Annex B (Tables B.3, B.8) to their 4 printed digits.

Digital filters (:func:`digital_weighting_sos`) are the sections above, each mapped by
the bilinear transform pre-warped near its own corner frequency (ω1, ω2, ω4 and
``sqrt(ω5 ω6)``), the pre-warp fine-tuned per section to minimise the gain error up to
fs/10 (under 0.9 % there for fs = 50-5000 Hz).  When the 100 Hz low pass cannot be represented (``f2 >= 0.45 fs``,
e.g. fs = 100 Hz) its section is omitted: the sampled signal holds nothing above
``fs/2`` anyway, and below ``fs/10`` the omitted section's gain differs from 1 by less
than ``1e-4`` (it is a Butterworth pole pair at 100 Hz).

One-third-octave bands
----------------------
Band ``n`` has the exact base-10 centre ``10^(n/10)`` Hz (IEC 61260 / ISO 8041) and the
nominal label of the R10 series (0.1, 0.125, 0.16, ..., 80 Hz).  Default edges are the
exact ``centre · 10^(±1/20)`` (0.8913 / 1.1220), which tile the axis; ``edges="thesis"``
gives eq. 3.15's rounded 0.89 / 1.12.

Eq. 3.16 as printed, ``∫ S(ω) dω`` over a band, is the band *mean square*; the band RMS
used in eq. 3.17 is its square root.  :func:`band_rms_from_psd` returns both.

ISO 2631:1974 boundaries (Fig. 3.3)
-----------------------------------
The withdrawn ISO 2631:1974 gives "fatigue-decreased proficiency" (FDP) limits of RMS
acceleration per 1/3-octave centre frequency, 1-80 Hz, for exposure times 1 min-24 h.
Shapes: vertical (az) ``∝ f^-1/2`` below 4 Hz, flat 4-8 Hz, ``∝ f`` above 8 Hz;
horizontal (ax, ay) flat 1-2 Hz, ``∝ f`` above 2 Hz.  The "reduced comfort" boundary is
FDP / 3.15 (10 dB lower) and the "exposure limit" FDP x 2 (6 dB higher).

Flat-part FDP levels used (m/s² RMS):

==========  ==========================  ==========================
exposure    vertical az (4-8 Hz)        fore-aft ax (1-2 Hz)
==========  ==========================  ==========================
8 h         0.315                       0.224
2.5 h       0.71                        0.50
==========  ==========================  ==========================

**Assumption.**  The standard itself could not be consulted.  The 8 h vertical value
0.315 m/s² is the one most widely quoted; the 2.5 h values and the horizontal ones are
from our reading of ISO 2631:1974 Tables 1-2 (horizontal = vertical / √2).  Partial
corroboration: a 1976 RAE study (Wilkinson et al., RAE TR 76011) describes 1.2 m/s² at
5 Hz vertical as the 1 h FDP level, consistent with this table's 1 h value 1.18.  The
levels are parameters (``flat_level_m_s2``), so a user holding the standard can set
them.  Note on names: the 1974 standard calls az "longitudinal" (foot-to-head) and ax
"transverse"; the thesis calls fore-aft "longitudinal".  Here ``"fore_aft"`` (alias
``"longitudinal"``, the thesis' term) means ax, and ``"vertical"`` means az.

Comfort classes (Table 3.4, ISO 2631-1 Annex C)
-----------------------------------------------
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

import functools
from dataclasses import dataclass

import numpy as np
import scipy.optimize
import scipy.signal

from ride_opt import validation as val
from ride_opt.errors import ParameterError

G = 9.80665
"""Standard gravity, m/s² (thesis results are given in g)."""

#: ISO 2631-1:1997 Table 3 / ISO 8041 weighting parameters (Hz), DESIGN.md.
WEIGHTING_PARAMETERS = {
    "Wk": {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
           "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91},
    "Wd": {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63},
}
WEIGHTING_NAMES = tuple(WEIGHTING_PARAMETERS)
_Q12 = 1.0 / np.sqrt(2.0)


def _check_weighting(name):
    return val.one_of("weighting", name, WEIGHTING_NAMES)


def _sections(name, include_lowpass=True):
    """Analog 2nd-order sections ``[(num, den, w_prewarp, label)]``, s in rad/s."""
    p = WEIGHTING_PARAMETERS[_check_weighting(name)]
    w1, w2, w3, w4 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4"))
    secs = [(np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / _Q12, w1**2]), w1, "high_pass")]
    if include_lowpass:
        secs.append((np.array([0.0, 0.0, w2**2]), np.array([1.0, w2 / _Q12, w2**2]), w2, "low_pass"))
    secs.append((np.array([0.0, w4**2 / w3, w4**2]), np.array([1.0, w4 / p["Q4"], w4**2]), w4,
                 "transition"))
    if "f5" in p:
        w5, w6 = 2 * np.pi * p["f5"], 2 * np.pi * p["f6"]
        secs.append((np.array([1.0, w5 / p["Q5"], w5**2]), np.array([1.0, w6 / p["Q6"], w6**2]),
                     np.sqrt(w5 * w6), "upward_step"))
    return secs


def weighting_tf(name, include_lowpass=True):
    """Analog weighting ``W(s) = num(s)/den(s)`` (ISO 2631-1 Annex A), s in rad/s.

    Parameters
    ----------
    name : {"Wk", "Wd"}
        Wk: vertical (z) seat acceleration; Wd: horizontal (x, y).
    include_lowpass : bool
        Include the 100 Hz band-limiting low pass (default True).  Dropping it changes
        the gain by < 0.1 % below 10 Hz and removes a 628 rad/s pole pair, which is
        useful when the filter is appended to a model discretised at 100 Hz.

    Returns
    -------
    num, den : ndarray
        Polynomial coefficients, highest power first.
    """
    num, den = np.array([1.0]), np.array([1.0])
    for b, a, _, _ in _sections(name, include_lowpass):
        num, den = np.polymul(num, b), np.polymul(den, a)
    return np.trim_zeros(num, "f"), den


def weighting_gain(name, f_hz, include_lowpass=True):
    """``|W(j 2π f)|`` of the analog weighting (vectorised over ``f_hz``)."""
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise ParameterError("f_hz", f_hz, "frequencies >= 0 Hz")
    s = 2j * np.pi * f
    h = np.ones(f.shape, dtype=complex)
    for b, a, _, _ in _sections(name, include_lowpass):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return np.abs(h)


def weighting_state_space(name, include_lowpass=True):
    """Continuous state space ``(A, B, C, D)`` of the weighting (input a, output a_w).

    Built as the series connection of the second-order sections (each in controllable
    canonical form), which is better conditioned than one high-order ``tf2ss``.  Wk has
    8 states (6 without the low pass), Wd 6 (4).  Discretise with e.g.
    ``ride_opt.models.seat.discretize_zoh`` or ``scipy.signal.cont2discrete``.
    """
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.array([[1.0]])
    for b, a, _, _ in _sections(name, include_lowpass):
        Ai, Bi, Ci, Di = scipy.signal.tf2ss(np.trim_zeros(b, "f"), a)
        # series: u -> (A,B,C,D) -> (Ai,Bi,Ci,Di)
        n, m = A.shape[0], Ai.shape[0]
        A = np.block([[A, np.zeros((n, m))], [Bi @ C, Ai]])
        B = np.vstack([B, Bi @ D])
        C = np.hstack([Di @ C, Ci])
        D = Di @ D
    return A, B, C, D


def _lowpass_representable(fs):
    return WEIGHTING_PARAMETERS["Wk"]["f2"] < 0.45 * fs


def _bilinear_section(b, a, fs_eff, move_zero):
    bz, az = scipy.signal.bilinear(b, a, fs=fs_eff)
    bz = np.concatenate([np.zeros(3 - bz.size), bz]) if bz.size < 3 else bz
    az = np.concatenate([np.zeros(3 - az.size), az]) if az.size < 3 else az
    if move_zero:
        # the bilinear puts an excess zero at z = -1 (a cos(ωT/2) droop); move it to z = 0
        q, _ = np.polydiv(bz, np.array([1.0, 1.0]))
        bz = np.concatenate([2.0 * q, [0.0]])
    return np.concatenate([bz / az[0], az / az[0]])


@functools.lru_cache(maxsize=64)
def _design_sos(name, fs):
    f = np.logspace(-1.0, np.log10(fs / 10.0), 200)
    s = 2j * np.pi * f
    zi = np.exp(-2j * np.pi * f / fs)
    rows = []
    for b, a, wp, _ in _sections(name, include_lowpass=_lowpass_representable(fs)):
        fs_warp = wp / (2.0 * np.tan(wp / (2.0 * fs)))  # bilinear exact at wp
        ha = np.abs(np.polyval(b, s) / np.polyval(a, s))

        def err(log_k, move):
            r = _bilinear_section(b, a, fs_warp * np.exp(log_k), move)
            hd = (r[0] + r[1] * zi + r[2] * zi**2) / (r[3] + r[4] * zi + r[5] * zi**2)
            return float(np.max(np.abs(np.abs(hd) / ha - 1.0)))

        best = (err(0.0, False), 0.0, False)
        for move in ((False, True) if np.trim_zeros(b, "f").size < a.size else (False,)):
            res = scipy.optimize.minimize_scalar(lambda lk: err(lk, move), bounds=(-0.2, 0.2),
                                                 method="bounded", options={"xatol": 1e-6})
            if res.fun < best[0]:
                best = (res.fun, float(res.x), move)
        rows.append(_bilinear_section(b, a, fs_warp * np.exp(best[1]), best[2]))
    return np.array(rows)


def digital_weighting_sos(name, fs):
    """Digital weighting filter as second-order sections (for ``scipy.signal.sosfilt``).

    Each analog section is mapped by the bilinear transform pre-warped at its own
    corner frequency; the pre-warp scale (within ±20 %) and, for sections whose
    numerator degree is lower than the denominator's (the 1/f tail of the a-v
    transition), the position of the excess zero (z = -1 as in the plain bilinear
    transform, or z = 0) are chosen per section to minimise the largest gain error
    between 0.1 Hz and fs/10.  Measured: under 0.9 % from 0.1 Hz to fs/10 for both
    weightings and fs = 50 ... 5000 Hz; above fs/10 the error grows (about 10-25 % at
    fs/4), so sample at >= 10x the highest frequency of interest (>= 800 Hz for the full
    0.1-80 Hz range).  If ``f2 = 100 Hz >= 0.45 fs`` the low-pass section is omitted (see
    module notes).

    Parameters
    ----------
    name : {"Wk", "Wd"}
    fs : float
        Sampling rate, Hz (the transition/step corners must lie below 0.45 fs).

    Returns
    -------
    sos : ndarray, shape (n_sections, 6)
    """
    _check_weighting(name)
    fs = val.positive("fs", fs, "Hz")
    p = WEIGHTING_PARAMETERS[name]
    fmax = max(p["f4"], p.get("f6", 0.0))
    if fmax >= 0.45 * fs:
        raise ParameterError("fs", fs, f"a sampling rate above {fmax / 0.45:.4g} Hz for {name} "
                                       f"(its {fmax:g} Hz corner must lie below 0.45 fs)")
    return _design_sos(name, fs).copy()


def digital_weighting(name, fs):
    """Digital weighting filter as transfer function ``(b, a)`` in z^-1 (see the SOS form).

    The expanded polynomial loses accuracy to round-off when the poles crowd z = 1
    (about 0.15 % gain error at fs = 1000 Hz, worse above); prefer
    :func:`digital_weighting_sos` with ``scipy.signal.sosfilt``.
    """
    return scipy.signal.sos2tf(digital_weighting_sos(name, fs))


def _signal(field, a, min_len=2):
    x = np.asarray(a, dtype=float)
    if x.ndim != 1 or x.size < min_len or np.any(~np.isfinite(x)):
        raise ParameterError(field, f"array of shape {x.shape}",
                             f"a 1-d array of at least {min_len} finite samples")
    return x


def weight_signal(a, fs, weighting="Wk"):
    """Frequency-weighted acceleration ``a_w(t)``: the digital weighting applied in time."""
    fs = val.positive("fs", fs, "Hz")
    x = _signal("a", a)
    return scipy.signal.sosfilt(digital_weighting_sos(weighting, fs), x)


# --------------------------------------------------------------------------- bands

_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def nominal_frequency(n):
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

    def to_dict(self):
        return {"index": self.index.tolist(), "nominal_hz": self.nominal_hz.tolist(),
                "centre_hz": self.centre_hz.tolist(), "lower_hz": self.lower_hz.tolist(),
                "upper_hz": self.upper_hz.tolist(), "edges": self.edges}


def third_octave_bands(f_min_hz=0.1, f_max_hz=80.0, edges="exact"):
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
    nom = np.array([nominal_frequency(k) for k in n])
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
    def centre_hz(self):
        return self.bands.centre_hz

    @property
    def nominal_hz(self):
        return self.bands.nominal_hz

    @property
    def total_rms(self):
        """RMS over all bands, ``sqrt(Σ mean_square)``."""
        return float(np.sqrt(np.sum(self.mean_square)))

    def to_dict(self):
        return {"bands": self.bands.to_dict(), "mean_square": self.mean_square.tolist(),
                "rms": self.rms.tolist(), "method": self.method}


def band_rms_from_psd(f_hz, psd, bands=None):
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

    def cumint(x):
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


def band_rms_from_signal(a, fs, bands=None, method="welch", nperseg=None, filter_order=3):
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


def weighted_rms_from_bands(spectrum, weighting="Wk", at="centre"):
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


def weighted_rms(a, fs, weighting="Wk", settle_s=0.0):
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


def total_weighted_rms(a_w_x, a_w_z, k_x=1.0, k_z=1.0):
    """Total weighted RMS (thesis eq. 3.18; ISO 2631-1 eq. 9 with k = 1 as in the thesis).

    ``a_t = sqrt((k_x a_wx)² + (k_z a_wz)²)``; ISO 2631-1 §8.2 uses k_x = 1.4 for health
    but k = 1 for comfort, which is what the thesis uses.
    """
    ax = val.non_negative("a_w_x", a_w_x, "m/s^2")
    az = val.non_negative("a_w_z", a_w_z, "m/s^2")
    kx = val.positive("k_x", k_x)
    kz = val.positive("k_z", k_z)
    return float(np.hypot(kx * ax, kz * az))


def vdv(a_w, fs):
    """Vibration dose value ``(∫ a_w⁴ dt)^(1/4)`` in m/s^1.75 (thesis eq. 2.1, ISO 2631-1 §6.3.3)."""
    x = _signal("a_w", a_w)
    fs = val.positive("fs", fs, "Hz")
    return float((np.sum(x**4) / fs) ** 0.25)


def running_rms(a_w, fs, tau_s=1.0, method="linear"):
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


def mtvv(a_w, fs, tau_s=1.0, method="linear"):
    """Maximum transient vibration value: the maximum of :func:`running_rms` (τ = 1 s)."""
    return float(np.max(running_rms(a_w, fs, tau_s, method)))


def crest_factor(a_w):
    """Crest factor ``max|a_w| / rms(a_w)`` (ISO 2631-1 §6.2.1)."""
    x = _signal("a_w", a_w)
    r = np.sqrt(np.mean(x**2))
    if r == 0:
        raise ParameterError("a_w", "all zeros", "a signal with non-zero RMS")
    return float(np.max(np.abs(x)) / r)


# --------------------------------------------------------------------------- comfort class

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
    def a_w_g(self):
        return self.a_w_m_s2 / G

    def to_dict(self):
        return {"label": self.label, "a_w_m_s2": self.a_w_m_s2, "a_w_g": self.a_w_g,
                "rule": self.rule, "overlapping": list(self.overlapping)}


def comfort_class(a_w_m_s2, rule="thesis"):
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


# --------------------------------------------------------------------------- ISO 2631:1974

#: Flat-part FDP levels, m/s² RMS: (direction, exposure_h) -> level (see module notes).
ISO1974_FDP_LEVELS = {
    ("vertical", 8.0): 0.315,
    ("vertical", 2.5): 0.71,
    ("fore_aft", 8.0): 0.224,
    ("fore_aft", 2.5): 0.50,
}
ISO1974_CRITERIA = {"fdp": 1.0, "reduced_comfort": 1.0 / 3.15, "exposure_limit": 2.0}
_DIRECTIONS = {"vertical": "vertical", "fore_aft": "fore_aft", "longitudinal": "fore_aft"}


def iso2631_1974_shape(direction, f_hz):
    """Relative shape of the ISO 2631:1974 boundaries (1 on the flat part), 1-80 Hz.

    vertical: ``sqrt(4/f)`` below 4 Hz, 1 for 4-8 Hz, ``f/8`` above;
    fore_aft: 1 for 1-2 Hz, ``f/2`` above.
    """
    d = _DIRECTIONS[val.one_of("direction", direction, tuple(_DIRECTIONS))]
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 1.0 - 1e-9) or np.any(f > 80.0 * 1.001):
        raise ParameterError("f_hz", f_hz, "frequencies in [1, 80] Hz (the range of ISO 2631:1974)")
    if d == "vertical":
        return np.where(f < 4.0, np.sqrt(4.0 / f), np.where(f <= 8.0, 1.0, f / 8.0))
    return np.where(f <= 2.0, 1.0, f / 2.0)


def iso2631_1974_boundary(direction="vertical", exposure_h=8.0, criterion="fdp", f_hz=None,
                          flat_level_m_s2=None):
    """ISO 2631:1974 boundary (thesis Fig. 3.3) as RMS acceleration per 1/3-octave centre.

    Parameters
    ----------
    direction : {"vertical", "fore_aft", "longitudinal"}
        az, or ax ("longitudinal" is the thesis' name for fore-aft).
    exposure_h : {8.0, 2.5}
        Exposure time, h (levels tabulated here; others via ``flat_level_m_s2``).
    criterion : {"fdp", "reduced_comfort", "exposure_limit"}
        Fatigue-decreased proficiency; reduced comfort = FDP/3.15; exposure limit = 2 FDP.
    f_hz : array_like, optional
        Frequencies in [1, 80] Hz; default the nominal 1/3-octave centres 1-80 Hz.
    flat_level_m_s2 : float, optional
        FDP level on the flat part, overriding the table (module notes: assumption).

    Returns
    -------
    f_hz, a_rms_m_s2 : ndarray
    """
    d = _DIRECTIONS[val.one_of("direction", direction, tuple(_DIRECTIONS))]
    val.one_of("criterion", criterion, tuple(ISO1974_CRITERIA))
    if flat_level_m_s2 is None:
        e = val.positive("exposure_h", exposure_h, "h")
        if (d, e) not in ISO1974_FDP_LEVELS:
            raise ParameterError("exposure_h", exposure_h, "8 or 2.5 h (or give flat_level_m_s2)")
        level = ISO1974_FDP_LEVELS[(d, e)]
    else:
        level = val.positive("flat_level_m_s2", flat_level_m_s2, "m/s^2")
    f = third_octave_bands(1.0, 80.0).nominal_hz if f_hz is None else np.asarray(f_hz, dtype=float)
    return f, level * ISO1974_CRITERIA[criterion] * iso2631_1974_shape(d, f)


# --------------------------------------------------------------------------- all together


@dataclass(frozen=True)
class RideMetrics:
    """ISO 2631-1 ride metrics of a seat acceleration record (thesis §3.3).

    All accelerations in m/s².  ``*_x`` fields are None when no fore-aft record is given.
    """

    a_wz: float
    a_wx: object
    a_total: float
    vdv_z: float
    mtvv_z: float
    crest_factor_z: float
    comfort: ComfortClass
    bands_z: BandSpectrum
    bands_x: object
    fs_hz: float
    method: str

    def to_dict(self):
        return {"a_wz": self.a_wz, "a_wx": self.a_wx, "a_total": self.a_total,
                "a_total_g": self.a_total / G, "vdv_z": self.vdv_z, "mtvv_z": self.mtvv_z,
                "crest_factor_z": self.crest_factor_z, "comfort": self.comfort.to_dict(),
                "bands_z": self.bands_z.to_dict(),
                "bands_x": None if self.bands_x is None else self.bands_x.to_dict(),
                "fs_hz": self.fs_hz, "method": self.method}


def ride_metrics(a_z, fs, a_x=None, method="bands", rule="thesis", settle_s=0.0):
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
