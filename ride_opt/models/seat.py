"""The 1-d.o.f. base-excited seat (thesis eq. 5.1, 5.21-5.22, app. E eq. E.1-E.8).

Sign conventions (used everywhere in ride_opt)
----------------------------------------------
* ``z_rel = z_s - z_base`` is the suspension stroke (positive when the seat rises
  above its mount), ``v_rel`` its rate.
* The suspension force acting *downwards* on the seated mass is
  ``u = F_spring(z_rel) + c * v_rel`` (eq. E.6), so ``m * a_s = -u`` (eq. 5.1/E.5 with
  the thesis' sign of u).
* The base acceleration ``w = z''_base`` is the disturbance (eq. E.7).

State ``x = [z_rel, v_rel]``:  ``z_rel' = v_rel``,
``v_rel' = -u/m - w`` (eq. E.1-E.4 with the spring/damper force of E.6).

The seat spring has bump stops (thesis Fig. B.2, §3.1): linear within
``±z_linear`` (7.5 cm), then a smooth transition to stiff stops.  The thesis does not
publish the stop curve; ours is::

    F(z) = k_s z + k_stop (softplus(z - z_linear) - softplus(-z - z_linear))
    softplus(x) = delta * log(1 + exp(x / delta))

i.e. a stop of stiffness ``k_stop`` engaging over a transition of width ``delta``.
Defaults (``BumpStop``): ``k_stop = 1e5 N/m``, ``delta = 2 mm``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ride_opt import validation as val

if TYPE_CHECKING:
    import casadi as ca
    import numpy as np
    import numpy.typing as npt

# numpy, scipy and CasADi are imported inside the functions that use them: the controller registry
# imports this module (SeatParameters), and the command line reads the registry to parse its flags.


@dataclass(frozen=True)
class BumpStop:
    """Seat bump-stop curve parameters (thesis Fig. B.2; values assumed, see module doc).

    Attributes
    ----------
    z_linear_m : float
        Half-width of the linear regime, m (thesis: 0.075).
    k_stop_N_per_m : float
        Stiffness of the stop once engaged, N/m (assumed).
    transition_m : float
        Width of the smooth transition, m (assumed).
    """

    z_linear_m: float = 0.075
    k_stop_N_per_m: float = 1.0e5
    transition_m: float = 0.002

    def __post_init__(self):
        val.positive("bump_stop.z_linear_m", self.z_linear_m, "m")
        val.non_negative("bump_stop.k_stop_N_per_m", self.k_stop_N_per_m, "N/m")
        val.positive("bump_stop.transition_m", self.transition_m, "m")


def _softplus(x, delta):
    # numerically safe softplus for CasADi and numpy alike (a CasADi object exists only once casadi is imported)
    ca = sys.modules.get("casadi")
    if ca is not None and isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return delta * ca.log1p(ca.exp(-ca.fabs(x) / delta)) + ca.fmax(x, 0)
    import numpy as np

    x = np.asarray(x, dtype=float)
    return delta * np.log1p(np.exp(-np.abs(x) / delta)) + np.maximum(x, 0.0)


def bump_stop_force(z_rel: ca.MX | ca.SX | float, stop: BumpStop = BumpStop()) -> ca.MX | ca.SX | float:
    """Extra spring force of the bump stops, N (zero inside the linear regime).

    Works on floats, numpy arrays and CasADi expressions alike.
    """
    d = stop.transition_m
    zl = stop.z_linear_m
    # subtract the value at z = 0 so the stop force is exactly 0 at equilibrium
    return stop.k_stop_N_per_m * (_softplus(z_rel - zl, d) - _softplus(-z_rel - zl, d))


def seat_spring_force(z_rel: ca.MX | ca.SX | float, k_s: float, stop: BumpStop = BumpStop()) -> ca.MX | ca.SX | float:
    """Seat spring force ``k_s z_rel`` plus bump stops (Fig. B.2), N, positive in compression of the mass."""
    return k_s * z_rel + bump_stop_force(z_rel, stop)  # type: ignore[operator]


def count_contacts(stroke: npt.ArrayLike, z_linear: float) -> int:
    """Number of entries into the bump-stop region ``|stroke| > z_linear`` of a stroke history (Fig. B.2).

    A history that starts inside the region counts one entry.
    """
    import numpy as np

    outside = np.abs(np.asarray(stroke)) > z_linear
    return int(np.count_nonzero(outside[1:] & ~outside[:-1]) + int(outside[0]))


@dataclass(frozen=True)
class SeatParameters:
    """Seat + driver (thesis Table A.2/A.4, eq. 5.17-5.19).

    Attributes
    ----------
    mass_kg : float
        Seat plus 200 lb driver, Table A.2: 106.7 kg.
    k_N_per_m : float
        Seat spring rate, Table A.4: 2500 N/m.
    c_passive : float
        Passive damping, Table A.4: 730 N s/m.
    c_min, c_max : float
        Semi-active damper limits, eq. 5.18-5.19: 0.1 and 2 times c_passive.
    """

    mass_kg: float = 106.7
    k_N_per_m: float = 2500.0
    c_passive: float = 730.0
    c_min: float = 73.0
    c_max: float = 1460.0
    bump_stop: BumpStop = BumpStop()

    def __post_init__(self):
        val.positive("seat.mass_kg", self.mass_kg, "kg")
        val.positive("seat.k_N_per_m", self.k_N_per_m, "N/m")
        val.positive("seat.c_passive", self.c_passive, "N s/m")
        val.non_negative("seat.c_min", self.c_min, "N s/m")
        val.positive("seat.c_max", self.c_max, "N s/m")
        if self.c_min > self.c_max:
            raise val.ParameterError("seat.c_min", self.c_min, f"<= seat.c_max = {self.c_max}")

    @property
    def natural_frequency_hz(self) -> float:
        """Undamped seat natural frequency sqrt(k/m)/2pi, Hz."""
        return math.sqrt(self.k_N_per_m / self.mass_kg) / (2 * math.pi)

    @property
    def c_optimal(self) -> float:
        """Optimal passive/skyhook damping sqrt(2 m k) of eq. 5.12, N s/m."""
        return math.sqrt(2.0 * self.mass_kg * self.k_N_per_m)


def seat_dynamics_function(params: SeatParameters = SeatParameters(), nonlinear: bool = True) -> ca.Function:
    """Continuous-time seat dynamics as a CasADi Function.

    ``f(x[2], c, w) -> (xdot[2], a_s)`` with ``x = [z_rel, v_rel]``, damping ``c``
    (N s/m) and base acceleration ``w`` (m/s^2); ``a_s`` is the absolute seat
    acceleration.  With ``nonlinear=True`` the spring includes the bump stops.
    """
    import casadi as ca

    x = ca.SX.sym("x", 2)
    c = ca.SX.sym("c")
    w = ca.SX.sym("w")
    if nonlinear:
        spring = seat_spring_force(x[0], params.k_N_per_m, params.bump_stop)
    else:
        spring = params.k_N_per_m * x[0]
    u = spring + c * x[1]  # type: ignore[operator]
    a_s = -u / params.mass_kg
    xdot = ca.vertcat(x[1], a_s - w)
    return ca.Function("seat_dynamics", [x, c, w], [xdot, a_s], ["x", "c", "w"], ["xdot", "a_s"])


def seat_state_space(params: SeatParameters = SeatParameters(),
                     c: float | None = None) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                     npt.NDArray[np.float64]]:
    """Linear seat model matrices (eq. E.1-E.4), with the damper either as input or fixed.

    Parameters
    ----------
    c : float or None
        If None, return the thesis form with the *force* ``u`` as input:
        ``A = [[0, 1], [0, 0]]``, ``B = [[0], [-1/m]]``, ``Bw = [[0], [-1]]``.
        If a number, spring and damper are closed into ``A`` and only ``w`` remains.

    Returns
    -------
    A, B, Bw : ndarray
    """
    import numpy as np

    m = params.mass_kg
    if c is None:
        A = np.array([[0.0, 1.0], [0.0, 0.0]])
        B = np.array([[0.0], [-1.0 / m]])
    else:
        k = params.k_N_per_m
        A = np.array([[0.0, 1.0], [-k / m, -c / m]])
        B = np.zeros((2, 0))
    Bw = np.array([[0.0], [-1.0]])
    return A, B, Bw


def discretize_zoh(A: npt.ArrayLike, B: npt.ArrayLike, dt: float) -> tuple[npt.NDArray[np.float64],
                   npt.NDArray[np.float64]]:
    """Exact zero-order-hold discretisation (eq. E.8): ``(Ad, Bd)`` via the matrix exponential."""
    import numpy as np
    import scipy.linalg

    dt = val.positive("dt", dt, "s")
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n, m = A.shape[0], B.shape[1]
    blk = np.zeros((n + m, n + m))
    blk[:n, :n] = A
    blk[:n, n:] = B
    E = scipy.linalg.expm(blk * dt)
    return E[:n, :n], E[:n, n:]


def seat_discrete_model(params: SeatParameters = SeatParameters(), dt: float = 0.01) -> tuple[npt.NDArray[np.float64],
                        npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """ZOH-discretised linear seat with force ``u`` and base acceleration ``w`` as inputs (eq. E.8).

    Returns ``(Ad, Bd, Bwd)`` for ``x[i+1] = Ad x[i] + Bd u[i] + Bwd w[i]``.
    """
    import numpy as np

    A, B, Bw = seat_state_space(params)
    Ad, BB = discretize_zoh(A, np.hstack([B, Bw]), dt)
    return Ad, BB[:, :1], BB[:, 1:]


def seat_discrete_function(params: SeatParameters = SeatParameters(), dt: float = 0.01) -> ca.Function:
    """Exact ZOH step of the *linear* seat with damping ``c`` held over the step.

    ``F(x[2], c, w) -> x_next[2]``: for fixed ``c`` the closed-loop seat is LTI, so the
    step is ``expm([[A(c), Bw], [0, 0]] dt)``.  CasADi has no symbolic ``expm`` for
    SX, so it is evaluated by scaling and squaring of a Taylor series
    (:func:`expm_taylor`), exact to machine precision for the damping and step sizes
    of a seat (``||A dt|| < 1``) and differentiable in ``c``.
    """
    import casadi as ca

    dt = val.positive("dt", dt, "s")
    m, k = params.mass_kg, params.k_N_per_m
    x = ca.SX.sym("x", 2)
    c = ca.SX.sym("c")
    w = ca.SX.sym("w")
    Ac = ca.vertcat(ca.horzcat(0, 1, 0), ca.horzcat(-k / m, -c / m, -1), ca.horzcat(0, 0, 0))
    E = expm_taylor(Ac * dt)
    x_next = E[:2, :2] @ x + E[:2, 2] * w
    return ca.Function("seat_step", [x, c, w], [x_next], ["x", "c", "w"], ["x_next"])


def expm_taylor(M: ca.SX, order: int = 12, squarings: int = 2) -> ca.SX:
    """Matrix exponential of a (symbolic) square matrix by Taylor series with scaling and squaring.

    With ``||M|| / 2**squarings <= 0.5`` the truncation error of order 12 is below
    ``0.5**13 / 13! ~ 2e-14`` relative, i.e. machine precision for our use.
    """
    import casadi as ca

    n = M.shape[0]
    S = M / (2.0**squarings)
    term = ca.SX.eye(n) if isinstance(M, ca.SX) else ca.DM.eye(n)
    E = term
    for j in range(1, order + 1):
        term = term @ S / j
        E = E + term
    for _ in range(squarings):
        E = E @ E
    return E
