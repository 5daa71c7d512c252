"""Prediction model of the seat MPC (thesis app. E): the exact ZOH step of the seat with the damping held
(eq. E.8) and the discrete ISO 2631-1 ``W_k`` filter appended for the weighted MPC (eq. 5.30, E.32-E.33).
"""

from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt.comfort import weighting_state_space, weighting_tf
from ride_opt.models.seat import SeatParameters

#: a state-space matrix of the W_k filter
Matrix = npt.NDArray[np.float64]

__all__ = ["wk_state_space", "wk_discrete", "seat_acceleration", "seat_zoh_step_expr", "seat_zoh_step_function"]


def wk_state_space(band_limit: bool = False) -> tuple[Matrix, ...]:
    """Continuous ISO 2631-1 ``W_k`` state space ``(A, B, C, D)`` (eq. 5.30, E.32).

    ``band_limit=False`` (the prediction model's filter) drops the 100 Hz low pass, which the
    100 Hz control rate cannot represent (its Nyquist frequency is 50 Hz): the controllable
    canonical form of :func:`ride_opt.comfort.weighting_tf` ``("Wk", include_lowpass=False)``,
    a strictly proper 6th-order filter.  ``band_limit=True`` returns
    :func:`ride_opt.comfort.weighting_state_space` ``("Wk")``.
    """
    if band_limit:
        return tuple(np.asarray(m, dtype=float) for m in weighting_state_space("Wk"))
    num, den = weighting_tf("Wk", include_lowpass=False)
    return scipy.signal.tf2ss(num, den)


def wk_discrete(dt: float, method: str = "zoh") -> tuple[Matrix, Matrix, Matrix, Matrix]:
    """Discrete ``W_k`` (no 100 Hz low-pass) at step ``dt``: ``(Ad, Bd, Cd, Dd)`` (eq. E.33)."""
    A, B, C, D = wk_state_space(band_limit=False)
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, C, D), dt, method=method)
    return Ad, Bd, Cd, Dd


def seat_acceleration(seat: SeatParameters, z: Any, v: Any, c: Any) -> Any:
    """Absolute seat acceleration ``a_s = -(k z + c v) / m`` (eq. E.5-E.6) for stroke ``z``, rate ``v``, damping ``c``.

    The one expression of it in the MPC (numbers or CasADi expressions alike).
    """
    return -(seat.k_N_per_m * z + c * v) / seat.mass_kg


def _series_terms(x_max):
    """Terms of the cosh/sinh series in ``q h^2`` needed for 1e-17 at ``|q h^2| <= x_max``."""
    from math import factorial
    n = 1
    while x_max**n / factorial(2 * n) > 1e-17 and n < 40:
        n += 1
    return n + 1


def seat_zoh_step_expr(x: Any, c: Any, w: Any, seat: SeatParameters, dt: float, c_max: float | None = None) -> Any:
    """Exact ZOH step ``x_next = Phi(c) x + Gamma(c) w`` as a CasADi expression (eq. E.8).

    Same map as :func:`ride_opt.models.seat.seat_discrete_function` (tested to 1e-13),
    but in closed form via Cayley-Hamilton, which is ~10x cheaper to evaluate and
    differentiate inside the NLP.  With ``A(c) = [[0, 1], [-k/m, -c/m]]``,
    ``alpha = -c/(2m)``, ``q = alpha^2 - k/m``:

    ``exp(A h) = e^{alpha h} [C(q) I + S(q) (A - alpha I)]``,
    ``C = cosh(sqrt(q) h) = sum q^n h^{2n}/(2n)!``,
    ``S = sinh(sqrt(q) h)/sqrt(q) = sum q^n h^{2n+1}/(2n+1)!``

    (entire in ``q``, so no case split at critical damping), and
    ``Gamma = A^{-1} (exp(A h) - I) [0, -1]'`` with ``exp(A h) - I`` formed with
    ``expm1`` to keep full precision.  ``x``, ``c``, ``w``: CasADi SX or MX expressions (or numbers);
    the result is of their kind.
    """
    m, k, h = seat.mass_kg, seat.k_N_per_m, float(dt)
    c_hi = max(float(c_max) if c_max is not None else 0.0, seat.c_max, 2 * np.sqrt(k * m))
    x_max = max(abs((c_hi / (2 * m)) ** 2 - k / m), k / m) * h * h
    n_terms = _series_terms(x_max)
    alpha = -c / (2 * m)
    q = alpha * alpha - k / m
    qh2 = q * h * h
    from math import factorial
    Cm1: Any = 0      # C - 1 (a number, or a CasADi expression of c)
    S: Any = 0
    term: Any = 1
    for n in range(n_terms):
        if n > 0:
            term = term * qh2
            Cm1 = Cm1 + term / factorial(2 * n)
        S = S + term * h / factorial(2 * n + 1)
    e = ca.exp(alpha * h)
    em1 = ca.expm1(alpha * h)
    # Phi - I = (e C - 1) I + e S (A - alpha I)
    eCm1 = em1 * (1 + Cm1) + Cm1
    a11, a12, a21, a22 = -alpha, 1.0, -k / m, -c / m - alpha
    P11 = eCm1 + e * S * a11
    P12 = e * S * a12
    P21 = e * S * a21
    P22 = eCm1 + e * S * a22
    # Gamma = A^{-1} (Phi - I) [0, -1]^T,  A^{-1} = (m/k) [[-c/m, -1], [k/m, 0]]
    g1 = -(m / k) * (-(c / m) * P12 - P22)
    g2 = -(m / k) * ((k / m) * P12)
    z_next = x[0] + P11 * x[0] + P12 * x[1] + g1 * w
    v_next = x[1] + P21 * x[0] + P22 * x[1] + g2 * w
    return ca.vertcat(z_next, v_next)


def seat_zoh_step_function(seat: SeatParameters, dt: float, c_max: float | None = None) -> ca.Function:
    """:func:`seat_zoh_step_expr` wrapped as ``F(x[2], c, w) -> x_next`` (SX)."""
    x = ca.SX.sym("x", 2)
    c = ca.SX.sym("c")
    w = ca.SX.sym("w")
    return ca.Function("seat_zoh_step", [x, c, w], [seat_zoh_step_expr(x, c, w, seat, dt, c_max)],
                       ["x", "c", "w"], ["x_next"])
