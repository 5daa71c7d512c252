"""Euler-Bernoulli assumed modes of the tractor and trailer frames (thesis §3.1, eq. 3.1-3.11, app. B).

Both frames are pinned at the fifth wheel and free at their other end (§3.1): the
tractor frame is a *free-pinned* beam, the trailer frame a *pinned-free* beam.  Only
the first bending mode is kept.  The tractor frame's pinned end (§3.1: "pinned at the
fifth wheel") is the fifth wheel (at ``b_a1 + a + j`` from the front of the frame), not the frame
end; the shape is continued analytically over the overhang behind the fifth wheel.

Mode shapes (eq. 3.10 corrected - the printed equation lacks parentheses - and 3.11),
with ``x`` measured from the free end of the tractor frame and from the pinned end of
the trailer frame::

    X_t(x)  = cos bx + cosh bx - s (sin bx + sinh bx),  s = (cos bl + cosh bl)/(sin bl + sinh bl)
    X_tr(x) = sin bx + (sin bl / sinh bl) sinh bx

with ``b l = 3.926602`` (first root of ``tan(bl) = tanh(bl)``) for both.  All functions
accept floats, numpy arrays and CasADi expressions, so the modal integrals of eq.
B.12-B.14 and B.24-B.26 are differentiable functions of the geometry.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from ride_opt.validation import one_of, positive

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(48)


# Frequency equations f(x) = 0 for x = beta*l and a bracket holding the first
# non-zero root (rigid-body roots at 0 are excluded by the bracket).
_FREQUENCY_EQUATIONS = {
    "free-pinned": (lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5),
    "pinned-free": (lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5),
    "clamped-pinned": (lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5),
    "pinned-clamped": (lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5),
    "pinned-pinned": (lambda x: math.sin(x), 3.0, 3.3),
    "clamped-free": (lambda x: math.cos(x) * math.cosh(x) + 1.0, 1.5, 2.5),
    "free-clamped": (lambda x: math.cos(x) * math.cosh(x) + 1.0, 1.5, 2.5),
    "free-free": (lambda x: math.cos(x) * math.cosh(x) - 1.0, 4.5, 5.0),
    "clamped-clamped": (lambda x: math.cos(x) * math.cosh(x) - 1.0, 4.5, 5.0),
}


def first_mode_beta_l(boundary: str = "free-pinned") -> float:
    """First non-rigid root beta*l of an Euler-Bernoulli beam's frequency equation.

    Parameters
    ----------
    boundary : str
        End conditions, e.g. ``"free-pinned"`` (the tractor frame, app. C; frequency
        equation ``tan(beta l) = tanh(beta l)``), ``"pinned-free"`` (same root),
        ``"clamped-free"``, ``"free-free"``, ``"pinned-pinned"``, ...

    Returns
    -------
    float
        beta*l of the first elastic mode (3.926602 for free-pinned, eq. C.11 and the
        footer of Table C.1; C.11 prints 3.923).

    Notes
    -----
    Solved by Brent's method to machine precision; the truck model's assumed modes
    (:data:`BETA_L`) and the frame-section study use this one root.
    """
    one_of("boundary", boundary, tuple(_FREQUENCY_EQUATIONS))
    f, lo, hi = _FREQUENCY_EQUATIONS[boundary]
    return brentq(f, lo, hi, xtol=1e-15, rtol=4.0 * 2.220446049250313e-16)


def beaming_omega_rad_per_s(*, EI_N_m2: float, mass_per_length_kg_per_m: float, length_m: float,
                            beta_l: float) -> float:
    """First bending frequency of a uniform Euler-Bernoulli beam, eq. 4.1 / C.1.

    Parameters
    ----------
    EI_N_m2 : float
        Bending stiffness E * I_xx of the whole frame, N m^2.
    mass_per_length_kg_per_m : float
        Total mass per unit length, rho*A + mu_comp, kg/m.
    length_m : float
        Beam length l, m.
    beta_l : float
        Boundary-condition constant beta*l.

    Returns
    -------
    float
        omega = (beta l)^2 / l^2 * sqrt(EI / mu), rad/s.
    """
    EI = positive("EI_N_m2", EI_N_m2, "N m^2")
    mu = positive("mass_per_length_kg_per_m", mass_per_length_kg_per_m, "kg/m")
    length = positive("length_m", length_m, "m")
    bl = positive("beta_l", beta_l)
    return bl ** 2 / length ** 2 * math.sqrt(EI / mu)


BETA_L = first_mode_beta_l()


def _lib(x):
    return ca if isinstance(x, (ca.SX, ca.MX, ca.DM)) else np


def free_pinned_shape(x: Any, l_pin: Any, derivative: int = 0) -> Any:   # float, ndarray or CasADi, as x
    """Tractor frame shape X_t (eq. 3.10 corrected) or its 2nd derivative.

    Parameters
    ----------
    x : float, ndarray or CasADi expression
        Position from the free (front) end, m.
    l_pin : float or CasADi expression
        Distance from the free end to the pin (fifth wheel), m.
    derivative : {0, 2}
        0 for X_t, 2 for X_t''.
    """
    lib = _lib(x) if not isinstance(l_pin, (ca.SX, ca.MX)) else ca
    beta = BETA_L / l_pin
    bl = BETA_L
    s = (np.cos(bl) + np.cosh(bl)) / (np.sin(bl) + np.sinh(bl))
    bx = beta * x
    if derivative == 0:
        return lib.cos(bx) + lib.cosh(bx) - s * (lib.sin(bx) + lib.sinh(bx))
    if derivative == 2:
        return beta**2 * (-lib.cos(bx) + lib.cosh(bx) - s * (-lib.sin(bx) + lib.sinh(bx)))
    raise ValueError("derivative must be 0 or 2")


def pinned_free_shape(x: Any, length: Any, derivative: int = 0) -> Any:   # float, ndarray or CasADi, as x
    """Trailer frame shape X_tr (eq. 3.11) or its 2nd derivative; ``x`` from the pinned end (fifth wheel)."""
    lib = _lib(x) if not isinstance(length, (ca.SX, ca.MX)) else ca
    beta = BETA_L / length
    ratio = np.sin(BETA_L) / np.sinh(BETA_L)
    bx = beta * x
    if derivative == 0:
        return lib.sin(bx) + ratio * lib.sinh(bx)
    if derivative == 2:
        return beta**2 * (-lib.sin(bx) + ratio * lib.sinh(bx))
    raise ValueError("derivative must be 0 or 2")


def integrate(fun: Callable[..., Any], lo: int, hi: ca.SX | float) -> ca.SX | float:
    """Gauss-Legendre quadrature (48 nodes) of ``fun`` over ``[lo, hi]`` (works on CasADi expressions)."""
    half = 0.5 * (hi - lo)
    mid = 0.5 * (hi + lo)
    total = 0
    for node, weight in zip(_GL_NODES, _GL_WEIGHTS):
        total = total + weight * fun(mid + half * node)
    return half * total


def modal_integrals(shape: Callable[..., Any], d2shape: Callable[..., Any], length: ca.SX | float,
                    x_cg: ca.SX | float) -> dict[Any, Any]:
    """The modal integrals of the assumed-modes frame (eq. B.9-B.14, B.21-B.26).

    Parameters
    ----------
    shape, d2shape : callables
        ``X(x)`` and ``X''(x)``.
    length : float or expression
        Frame length (integration range ``[0, length]``).
    x_cg : float or expression
        CG position measured in the same coordinate as ``x``.

    Returns
    -------
    dict
        ``int_X`` = int X, ``int_X2`` = int X^2, ``int_rX`` = int (x_cg - x) X,
        ``int_r`` = int (x_cg - x), ``int_d2X2`` = int X''^2.
    """
    return {
        "int_X": integrate(shape, 0, length),
        "int_X2": integrate(lambda x: shape(x) ** 2, 0, length),
        "int_rX": integrate(lambda x: (x_cg - x) * shape(x), 0, length),
        "int_r": integrate(lambda x: (x_cg - x), 0, length),
        "int_d2X2": integrate(lambda x: d2shape(x) ** 2, 0, length),
    }
