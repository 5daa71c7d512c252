"""Band-limited random base excitation (a stand-in seat-mount acceleration for the seat-only studies)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt import validation as val
from ride_opt.errors import ParameterError


def band_limited_noise(duration_s: float = 30.0, dt: float = 0.005, f_lo: float = 0.5, f_hi: float = 20.0,
                       rms: float = 1.0, seed: int = 0) -> npt.NDArray[np.float64]:
    """Seeded Gaussian noise band-limited to ``[f_lo, f_hi]`` Hz and scaled to ``rms``.

    White noise through a 4th-order Butterworth band-pass applied forwards and
    backwards (zero phase), then scaled to the requested RMS.  Used as a stand-in
    seat-mount acceleration, m/s^2.
    """
    duration_s = val.positive("duration_s", duration_s, "s")
    dt = val.positive("dt", dt, "s")
    f_lo = val.positive("f_lo", f_lo, "Hz")
    f_hi = val.positive("f_hi", f_hi, "Hz")
    if not f_lo < f_hi < 0.5 / dt:
        raise ParameterError("f_hi", f_hi, f"f_lo = {f_lo:g} < f_hi < Nyquist = {0.5 / dt:g} Hz")
    rms = val.positive("rms", rms, "m/s^2")
    n = int(round(duration_s / dt))
    rng = np.random.default_rng(seed)
    sos = scipy.signal.butter(4, [f_lo, f_hi], btype="bandpass", fs=1.0 / dt, output="sos")
    x = scipy.signal.sosfiltfilt(sos, rng.standard_normal(n))
    return x * (rms / np.sqrt(np.mean(x * x)))
