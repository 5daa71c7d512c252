"""Helpers that turn a reference's precision or a numerical method's error into a test tolerance."""

from decimal import Decimal

import numpy as np


def print_half_unit(printed):
    """Half a unit of the last printed digit of a number given as a string.

    A value printed as ``"2.0"`` is known to +-0.05, ``"0.0312"`` to +-0.00005.
    """
    exponent = Decimal(str(printed)).as_tuple().exponent
    return 0.5 * 10.0 ** exponent


def richardson_derivative(fun, h):
    """Fourth-order central difference of ``fun(delta)`` at ``delta = 0`` and its error estimate.

    ``D4(h) = (8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / (12 h)`` has error ``c h^4 + noise/h``;
    ``D4(h) - D4(h/2) = (15/16) c h^4`` (plus noise), so ``|D4(h) - D4(h/2)|`` estimates the
    error of ``D4(h)`` (Richardson).  Returns ``(D4(h), |D4(h) - D4(h/2)|)`` (arrays if
    ``fun`` returns arrays).
    """
    def d4(s):
        return (8.0 * (np.asarray(fun(s)) - np.asarray(fun(-s)))
                - (np.asarray(fun(2 * s)) - np.asarray(fun(-2 * s)))) / (12.0 * s)

    a = d4(h)
    return a, np.abs(a - d4(h / 2))


def evaluation_noise(fun, step, n=7):
    """Round-off noise of ``fun(delta)`` near ``delta = 0``: the RMS residual of a straight-line fit.

    ``fun`` is evaluated at ``n`` points ``delta = k step`` (``k = -(n-1)/2 .. (n-1)/2``) with
    ``step`` so small that the function is linear to far below round-off; what the line does not
    explain is the evaluation's round-off.  Returns one value per output of ``fun``.
    """
    d = (np.arange(n) - (n - 1) / 2) * step
    y = np.array([np.atleast_1d(np.asarray(fun(x), dtype=float)) for x in d])
    coef = np.polyfit(d, y, 1)
    resid = y - (np.outer(d, coef[0]) + coef[1])
    return np.sqrt(np.sum(resid**2, axis=0) / (n - 2))


def periodic_spline_error(theta, m=400, sub=16):
    """Worst interpolation error of a periodic cubic spline through a unit sinusoid, by grid phase step.

    For ``exp(i theta j)`` sampled at the integer nodes ``j`` of a periodic grid, the interpolation
    error depends only on ``theta = omega h``; it is computed here with
    :class:`scipy.interpolate.CubicSpline` (``bc_type="periodic"``) on ``m`` nodes for
    ``theta = 2 pi p / m`` (``sub`` points per interval) and interpolated linearly at ``theta``
    (``theta <= pi``).  By linearity of the spline, ``sum_k |A_k| error(theta_k)`` bounds the
    error of a sum of sinusoids with amplitudes ``A_k`` (triangle inequality).
    """
    import scipy.interpolate

    p = np.arange(0, m // 2 + 1)
    th = 2 * np.pi * p / m
    j = np.arange(m + 1)
    xx = (np.arange(m * sub) + 0.5) / sub
    err = np.zeros(th.size)
    for i, t in enumerate(th[1:], start=1):
        ph = t * (j % m)
        ec = scipy.interpolate.CubicSpline(j, np.cos(ph), bc_type="periodic")(xx) - np.cos(t * xx)
        es = scipy.interpolate.CubicSpline(j, np.sin(ph), bc_type="periodic")(xx) - np.sin(t * xx)
        err[i] = np.max(np.hypot(ec, es))
    # the table is convex in theta (~theta^4): linear interpolation over-estimates, i.e. stays a bound
    return np.interp(np.asarray(theta, dtype=float), th, err)


def band_method_bound(spectrum, f_hz, psd, weighting):
    """Bound on |band-method mean square - int |W|^2 S df| (thesis eq. 3.17 vs the exact integral).

    The band method weights each band's mean square ``MS_b`` with ``W(f_c)^2`` instead of ``W(f)^2``
    across the band, so the difference is at most ``sum_b MS_b max_band |W(f)^2 - W(f_c)^2|`` plus
    the weighted mean square outside the bands.  ``spectrum`` is the BandSpectrum of ``psd`` on the
    grid ``f_hz``.
    """
    from ride_opt import comfort

    b = spectrum.bands
    bound = 0.0
    for lo, hi, fc, ms in zip(b.lower_hz, b.upper_hz, b.centre_hz, spectrum.mean_square):
        ff = np.geomspace(lo, hi, 200)
        bound += ms * np.max(np.abs(comfort.weighting_gain(weighting, ff) ** 2
                                    - comfort.weighting_gain(weighting, fc) ** 2))
    w2s = comfort.weighting_gain(weighting, f_hz) ** 2 * psd
    m = (f_hz >= b.lower_hz[0]) & (f_hz <= b.upper_hz[-1])
    return bound + np.trapezoid(w2s, f_hz) - np.trapezoid(w2s[m], f_hz[m])


def record_rms_relative_se(f_hz, psd, duration_s):
    """Relative standard error of the RMS of one ``duration_s`` record of a Gaussian response.

    For a stationary Gaussian process with one-sided PSD ``G(f)`` the mean square measured over
    ``T`` has variance ``(1/T) int G^2 df`` (Bendat & Piersol, Random Data, eq. 8.108 with the
    bandwidth-time product ``B_e T``, ``B_e = (int G)^2 / int G^2``); the RMS's relative error is
    half the mean square's.  For a sum of fixed-amplitude sinusoids (thesis eq. 3.14) it is an
    upper bound: with frequencies on a ``1/T`` grid the cross terms average out and the error is 0.
    """
    ms = np.trapezoid(psd, f_hz)
    return float(0.5 * np.sqrt(np.trapezoid(psd ** 2, f_hz) / duration_s) / ms)
