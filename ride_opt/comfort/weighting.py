"""ISO 2631-1 frequency weightings Wk and Wd: analog filters and their digital form (thesis §3.3, §5.4;
ISO 2631-1:1997 Annex A, ISO 8041-1:2017 Annex B).

The weightings are the analog filters of ISO 2631-1:1997 Annex A (= ISO 8041), with
``ω_i = 2π f_i``, ``Q1 = Q2 = 1/√2`` and the parameters of ISO 2631-1:1997 Table 3:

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
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.optimize
import scipy.signal

from ride_opt import validation as val
from ride_opt.errors import ParameterError

#: ISO 2631-1:1997 Table 3 / ISO 8041 weighting parameters (Hz).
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


def weighting_tf(name: str, include_lowpass: bool = True) -> tuple[npt.NDArray[np.float64],
                                                                  npt.NDArray[np.float64]]:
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


def weighting_gain(name: str, f_hz: npt.ArrayLike,
                   include_lowpass: bool = True) -> float | npt.NDArray[np.float64]:
    """``|W(j 2π f)|`` of the analog weighting (vectorised over ``f_hz``)."""
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise ParameterError("f_hz", f_hz, "frequencies >= 0 Hz")
    s = 2j * np.pi * f
    h = np.ones(f.shape, dtype=complex)
    for b, a, _, _ in _sections(name, include_lowpass):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return np.abs(h)


def weighting_state_space(name: str, include_lowpass: bool = True) -> tuple[npt.NDArray[np.float64],
                          npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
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

        def err(log_k: Any, move: Any) -> float:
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


def digital_weighting_sos(name: str, fs: float) -> npt.NDArray[np.float64]:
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


def digital_weighting(name: str, fs: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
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


def weight_signal(a: npt.NDArray[np.float64], fs: float, weighting: str = "Wk") -> npt.NDArray[np.float64]:
    """Frequency-weighted acceleration ``a_w(t)``: the digital weighting applied in time."""
    fs = val.positive("fs", fs, "Hz")
    x = _signal("a", a)
    return scipy.signal.sosfilt(digital_weighting_sos(weighting, fs), x)
