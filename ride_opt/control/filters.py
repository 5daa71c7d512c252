"""Causal signal-processing blocks used inside the seat controllers.

* :class:`IIRFilter` / :class:`SOSFilter` - sample-by-sample stepping of a digital
  ``(b, a)`` filter (direct form II transposed) or of a cascade of second-order
  sections, e.g. the ISO 2631-1 Wk weighting of the fuzzy switch.
* :class:`IntegratingFilter` - estimate of the absolute seat velocity from the seat
  accelerometer, the "2nd order integral filter" suggested in thesis §5.2 (Song).
* :class:`MovingRMS` - RMS over a sliding window (the 2 s windows of the fuzzy
  switch, thesis §5.4).

All blocks are causal, keep O(order) or O(window) state and cost a few
microseconds per sample in pure Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt import validation as val
from ride_opt.errors import ParameterError


class IIRFilter:
    """Causal IIR filter ``y = (b/a) x`` stepped one sample at a time.

    Direct form II transposed, the same recursion as :func:`scipy.signal.lfilter`
    (with zero initial conditions), so ``[f.step(x) for x in xs]`` equals
    ``lfilter(b, a, xs)`` to rounding.

    Parameters
    ----------
    b, a : array_like
        Numerator and denominator coefficients in ``z^-1``; ``a[0]`` must be nonzero.
    """

    def __init__(self, b, a):
        b = np.atleast_1d(np.asarray(b, dtype=float))
        a = np.atleast_1d(np.asarray(a, dtype=float))
        if b.ndim != 1 or a.ndim != 1 or b.size == 0 or a.size == 0:
            raise ParameterError("b, a", (b.shape, a.shape), "non-empty 1-d coefficient arrays")
        if not (np.all(np.isfinite(b)) and np.all(np.isfinite(a))):
            raise ParameterError("b, a", "non-finite coefficients", "finite coefficients")
        if a[0] == 0.0:
            raise ParameterError("a[0]", float(a[0]), "a nonzero leading denominator coefficient")
        n = max(a.size, b.size)
        self._b = [float(v) for v in np.pad(b, (0, n - b.size)) / a[0]]
        self._a = [float(v) for v in np.pad(a, (0, n - a.size)) / a[0]]
        self._n = n
        self._z = [0.0] * (n - 1)

    @property
    def b(self) -> npt.NDArray[np.float64]:
        return np.array(self._b)

    @property
    def a(self) -> npt.NDArray[np.float64]:
        return np.array(self._a)

    def reset(self) -> None:
        """Zero the internal state."""
        self._z = [0.0] * (self._n - 1)

    def step(self, x: float) -> float:
        """Filter one sample and return the output sample."""
        b, a, z = self._b, self._a, self._z
        x = float(x)
        if self._n == 1:
            return b[0] * x
        y = b[0] * x + z[0]
        last = self._n - 2
        for i in range(last):
            z[i] = b[i + 1] * x - a[i + 1] * y + z[i + 1]
        z[last] = b[last + 1] * x - a[last + 1] * y
        return y

    def filter(self, xs: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Filter a whole sequence sample by sample (continuing from the current state)."""
        return np.array([self.step(x) for x in np.asarray(xs, dtype=float).ravel()])


class SOSFilter:
    """Cascade of second-order sections stepped one sample at a time.

    Same result as :func:`scipy.signal.sosfilt` with zero initial state; better
    conditioned than one high-order ``(b, a)`` when poles sit far below Nyquist
    (e.g. the 0.4 Hz corner of Wk at 200 Hz).

    Parameters
    ----------
    sos : array_like, shape (n_sections, 6)
        Rows ``[b0, b1, b2, a0, a1, a2]``.
    """

    def __init__(self, sos):
        sos = np.atleast_2d(np.asarray(sos, dtype=float))
        if sos.ndim != 2 or sos.shape[1] != 6 or sos.shape[0] == 0:
            raise ParameterError("sos", sos.shape, "an array of shape (n_sections, 6)")
        self.sos = sos
        self._sections = [IIRFilter(row[:3], row[3:]) for row in sos]

    def reset(self) -> None:
        for f in self._sections:
            f.reset()

    def step(self, x: float) -> float:
        """Filter one sample and return the output sample."""
        for f in self._sections:
            x = f.step(x)
        return x

    def filter(self, xs: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Filter a whole sequence sample by sample (continuing from the current state)."""
        return np.array([self.step(x) for x in np.asarray(xs, dtype=float).ravel()])


def integrating_filter_coefficients(fs: float, f_c: float = 0.1,
                                    zeta: float = math.sqrt(0.5)) -> tuple[npt.NDArray[np.float64],
                                                                           npt.NDArray[np.float64]]:
    """Digital coefficients of the band-limited integrator of :class:`IntegratingFilter`.

    The analog prototype is the ideal integrator times a 2nd-order high-pass::

        H(s) = (1/s) * s^2 / (s^2 + 2 zeta w_c s + w_c^2) = s / (s^2 + 2 zeta w_c s + w_c^2)

    with ``w_c = 2 pi f_c``.  It is discretised with the bilinear (Tustin)
    transform, which maps the integrator ``1/s`` onto the trapezoidal rule and so
    keeps its phase at exactly -90 deg at every frequency below Nyquist.

    Returns
    -------
    b, a : ndarray
    """
    fs = val.positive("fs", fs, "Hz")
    f_c = val.positive("f_c", f_c, "Hz")
    zeta = val.positive("zeta", zeta)
    if f_c >= 0.25 * fs:
        raise ParameterError("f_c", f_c, f"a corner frequency below fs/4 = {0.25 * fs:g} Hz")
    wc = 2.0 * math.pi * f_c
    b, a = scipy.signal.bilinear([1.0, 0.0], [1.0, 2.0 * zeta * wc, wc * wc], fs=fs)
    return np.atleast_1d(b), np.atleast_1d(a)


class IntegratingFilter(IIRFilter):
    """Absolute seat velocity from the seat accelerometer (thesis §5.2).

    The skyhook law (eq. 5.14-5.15) needs the absolute velocity of the seated mass,
    but only its acceleration is measured.  A plain integral drifts with any
    accelerometer offset, so - following the "2nd order integral filter" the thesis
    cites (Song) - the integrator is combined with a 2nd-order high-pass of corner
    ``f_c`` (Butterworth, ``zeta = 1/sqrt(2)``)::

        v_hat(s) / a(s) = s / (s^2 + 2 zeta w_c s + w_c^2).

    Properties (``f_c = 0.1 Hz``, the default):

    * DC gain 0: a constant accelerometer offset gives no steady velocity offset
      (a plain leaky integrator ``1/(s + w_c)`` would leave ``offset / w_c``).
    * Above 0.5 Hz (5 f_c) the gain is within 1 % of the ideal integrator ``1/(j w)``
      and the phase lead is ``atan(2 zeta r / (r^2 - 1))``, ``r = f / f_c``:
      16.4 deg at 0.5 Hz, 10.6 deg at the 0.77 Hz seat mode, 8.1 deg at 1 Hz,
      1.6 deg at 5 Hz.  Lowering ``f_c`` reduces the lead at the price of slower
      decay of transients (time constant ~ 1 / (zeta w_c) = 2.3 s).
    * Bilinear discretisation at ``fs = 1/dt``; with fs = 100 Hz the gain of the
      trapezoidal integrator is low by ``1 - (w T/2) / tan(w T/2)``, 0.3 % at 3 Hz and
      3.3 % at 10 Hz, with no phase error.

    Parameters
    ----------
    dt : float
        Sample time, s.
    f_c : float
        High-pass corner, Hz (0.1 by default; 0.1-0.2 is the useful range).
    zeta : float
        Damping ratio of the high-pass (1/sqrt(2): Butterworth).
    """

    def __init__(self, dt=0.01, f_c=0.1, zeta=math.sqrt(0.5)):
        dt = val.positive("dt", dt, "s")
        self.dt = dt
        self.f_c = val.positive("f_c", f_c, "Hz")
        self.zeta = val.positive("zeta", zeta)
        b, a = integrating_filter_coefficients(1.0 / dt, f_c=f_c, zeta=zeta)
        super().__init__(b, a)

    def analog_response(self, f_hz: npt.ArrayLike) -> npt.NDArray[np.complex128]:
        """Frequency response of the analog prototype at ``f_hz`` (complex)."""
        s = 2j * np.pi * np.asarray(f_hz, dtype=float)
        wc = 2 * np.pi * self.f_c
        return s / (s * s + 2 * self.zeta * wc * s + wc * wc)

    def response(self, f_hz: npt.ArrayLike) -> npt.NDArray[np.complex128]:
        """Frequency response of the digital filter at ``f_hz`` (complex)."""
        f = np.asarray(f_hz, dtype=float)
        _, h = scipy.signal.freqz(self.b, self.a, worN=np.atleast_1d(f), fs=1.0 / self.dt)
        return h if f.ndim else h[0]


class MovingRMS:
    """RMS over the last ``window_s`` seconds, updated sample by sample.

    Keeps a ring buffer of squares and a running sum; the sum is recomputed from the
    buffer once per window to stop rounding drift.  Until the window has filled, the
    RMS is over the samples seen so far.

    Parameters
    ----------
    window_s : float
        Window length, s (thesis §5.4: 2 s).
    dt : float
        Sample time, s.
    """

    def __init__(self, window_s=2.0, dt=0.01):
        self.window_s = val.positive("window_s", window_s, "s")
        self.dt = val.positive("dt", dt, "s")
        self.n = max(1, int(round(window_s / dt)))
        self.reset()

    def reset(self) -> None:
        self._buf = [0.0] * self.n
        self._i = 0
        self._count = 0
        self._sum = 0.0

    def step(self, x: float) -> float:
        """Add one sample and return the current RMS."""
        x2 = float(x) ** 2
        i = self._i
        self._sum += x2 - self._buf[i]
        self._buf[i] = x2
        i += 1
        if i == self.n:
            i = 0
            self._sum = math.fsum(self._buf)
        self._i = i
        if self._count < self.n:
            self._count += 1
        return math.sqrt(max(self._sum, 0.0) / self._count)


@dataclass(frozen=True)
class FilterCheck:
    """Gain/phase of a filter relative to a reference at some frequencies (see :func:`compare_to_integrator`)."""

    f_hz: np.ndarray
    gain_ratio: np.ndarray
    phase_error_deg: np.ndarray

    def to_dict(self) -> dict[str, list[float]]:
        return {"f_hz": self.f_hz.tolist(), "gain_ratio": self.gain_ratio.tolist(),
                "phase_error_deg": self.phase_error_deg.tolist()}


def compare_to_integrator(filt: IntegratingFilter, f_hz: npt.ArrayLike, digital: bool = True) -> FilterCheck:
    """Compare an :class:`IntegratingFilter` to the ideal integrator ``1/(j w)``.

    Returns the gain ratio ``|H| / |1/(j w)|`` and the phase error (deg, positive =
    lead) at the frequencies ``f_hz``.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    h = filt.response(f) if digital else filt.analog_response(f)
    ideal = 1.0 / (2j * np.pi * f)
    ratio = h / ideal
    return FilterCheck(f_hz=f, gain_ratio=np.abs(ratio), phase_error_deg=np.degrees(np.angle(ratio)))
