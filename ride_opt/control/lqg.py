"""LQG optimal isolation policies (thesis §5.1, app. D) and an LQG semi-active seat controller.

Policy derivations (app. D)
---------------------------
Sign conventions of :mod:`ride_opt.models.seat`: ``u`` is the suspension force pushing
the seated mass *down*, ``m a_s = -u``.  Performance index (eq. 5.7 / D.8-D.9)::

    J = lim 1/2 E int (z_rel^2 + r a_s^2) dt,   a_s = -u/m

* **Policy 1** (base *velocity* white noise, eq. 5.5 / D.3): ``x = [z_rel, v_abs]``,
  ``z_rel' = v_abs - v_base``, ``v_abs' = -u/m``.
* **Policy 2** (base *acceleration* white noise, eq. 5.10 / D.24): ``x = [z_rel, v_rel]``,
  ``z_rel' = v_rel``, ``v_rel' = -u/m - w``.

Both have ``A = [[0, 1], [0, 0]]``, ``B = [[0], [-1/m]]``; the disturbance enters
only through ``L``, which does not affect the LQR gain.  Writing the penalised
output ``a_s = C_a x + D_a u`` gives ``Q = diag(1, 0) + r C_a' C_a``,
``R = r D_a^2`` and the cross term ``S = r C_a' D_a``; for the thesis' force input
``C_a = 0`` and ``S = 0``.  With the physical seat spring ``k0`` kept in the plant and
only the extra force as input, ``C_a = [-k0/m, 0]`` and ``S != 0``: the total law is
unchanged (checked in the tests), which exercises the cross term.

Closed form (app. D, eq. D.16-D.22 corrected)::

    P = [[sqrt(2) r^(1/4), r^(1/2)], [r^(1/2), sqrt(2) r^(3/4)]]   (D.16, with R = r/m^2)
    u* = k z_rel + c v,   k = m r^(-1/2),   c = sqrt(2) m r^(-1/4) = sqrt(2 m k)
    zeta = 1/sqrt(2) = 0.7071,   omega_n = sqrt(k/m) = r^(-1/4)

with ``v = v_abs`` (skyhook, policy 1, eq. 5.8) or ``v = v_rel`` (passive, policy 2,
eq. 5.11).  Typos in the printed appendix: D.1 (``m z'' + u = 0``) and D.3
(``z'' = +u/m``) disagree in sign (harmless: only the sign of ``K`` flips); D.13 must
read ``A'P + PA - (m^2/r) P B B' P + Q = 0`` to be consistent with D.12
(``K = m^2 B'P / r``) and give D.16; D.17-D.18 drop the ``m^2/r`` factor in the
middle expression; D.20 and D.29 print ``z''_r`` where ``z_r`` is meant; the
equation after D.22 is numbered D.33.

LQG seat controller (beyond the thesis)
---------------------------------------
:class:`LQGController` blends the two policies by giving the base velocity a
first-order spectrum: ``v_base' = -w_b v_base + w_b n`` with white ``n``.  Below
``f_b`` the base velocity is white (policy 1), above it the base acceleration is
white (policy 2) - the seat-mount displacement PSD of Fig. 5.2 bends from
``1/w^2`` to ``1/w^4`` between 2 and 3 Hz, so ``f_b = 2.5 Hz`` by default.

* Kalman filter (steady state, discrete at ``dt``) on ``x = [z_rel, v_abs, v_base]``
  with the measured seat acceleration as the input of ``v_abs' = a_s`` (as in an
  inertial navigator; no seat mass or stiffness needed) and the measured stroke
  and stroke rate as outputs (``v_rel = v_abs - v_base``).
* LQR (continuous, ``solve_continuous_are``) on the same states with the total
  suspension force as input and the cost of eq. 5.7; ``r`` defaults to
  ``(m/k)^2`` so that the optimal spring equals the installed one
  (``omega_n = r^(-1/4) = sqrt(k/m)``).
* The desired force ``u = K x_hat`` is realised by the semi-active damper:
  ``c = (u - k z_rel) / v_rel`` if positive, clipped to ``[c_min, c_max]``, else
  ``c_min``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg

from ride_opt import validation as val
from ride_opt.control.base import SeatController
from ride_opt.errors import ParameterError
from ride_opt.models.seat import discretize_zoh

if TYPE_CHECKING:
    from ride_opt.control.base import SeatMeasurement
    from ride_opt.control.rls import RLSResult


def _lqr_with_output(A, B, C_a, D_a, r, q_stroke=1.0, stroke_index=0):
    """Continuous LQR for ``J = int (q z^2 + r a^2)``, ``a = C_a x + D_a u``; returns (P, K) with ``u = -K x``."""
    n = A.shape[0]
    C_a = np.asarray(C_a, dtype=float).reshape(1, n)
    D_a = np.asarray(D_a, dtype=float).reshape(1, B.shape[1])
    Q = np.zeros((n, n))
    Q[stroke_index, stroke_index] = q_stroke
    Q = Q + r * C_a.T @ C_a
    R = r * D_a.T @ D_a
    S = r * C_a.T @ D_a
    P = scipy.linalg.solve_continuous_are(A, B, Q, R, s=S)
    K = np.linalg.solve(R, B.T @ P + S.T)
    return P, K, Q, R, S


@dataclass
class LQGPolicyResult:
    """Optimal isolation policy of app. D, solved numerically and in closed form.

    Attributes
    ----------
    policy : int
        1 (skyhook, base velocity white) or 2 (passive, base acceleration white).
    mass_kg, r : float
        Sprung mass and acceleration weight of eq. 5.7 (s^4).
    state : tuple of str
        State names of the policy's state vector.
    stiffness_numeric, damping_numeric : float
        Force gains ``u = k z_rel + c v`` from the Riccati solution, N/m and N s/m.
    stiffness_closed, damping_closed : float
        ``m r^-1/2`` and ``sqrt(2) m r^-1/4`` (app. D).
    damping_ratio, natural_frequency_rad_s : float
        From the numeric closed-loop poles (``A - B K``).
    damping_ratio_closed, natural_frequency_closed_rad_s : float
        ``1/sqrt(2)`` and ``r^-1/4``.
    c_optimal : float
        ``sqrt(2 m k)`` with the numeric ``k`` (eq. 5.12).
    P, K : ndarray
        Riccati solution and the scipy-convention gain (``u = -K x``).
    plant_spring_N_per_m : float
        Spring kept in the plant (0: thesis force input; >0 uses the cross term).
    """

    policy: int
    mass_kg: float
    r: float
    state: tuple
    stiffness_numeric: float
    damping_numeric: float
    stiffness_closed: float
    damping_closed: float
    damping_ratio: float
    natural_frequency_rad_s: float
    damping_ratio_closed: float
    natural_frequency_closed_rad_s: float
    c_optimal: float
    P: np.ndarray = field(repr=False)
    K: np.ndarray = field(repr=False)
    S: np.ndarray = field(repr=False)
    plant_spring_N_per_m: float = 0.0

    @property
    def max_rel_diff(self) -> float:
        """Largest relative difference numeric vs closed form over k, c, zeta, omega_n."""
        pairs = ((self.stiffness_numeric, self.stiffness_closed), (self.damping_numeric, self.damping_closed),
                 (self.damping_ratio, self.damping_ratio_closed),
                 (self.natural_frequency_rad_s, self.natural_frequency_closed_rad_s))
        return max(abs(a - b) / abs(b) for a, b in pairs)

    @property
    def natural_frequency_hz(self) -> float:
        return self.natural_frequency_rad_s / (2 * math.pi)

    def to_dict(self) -> dict[str, Any]:
        return {
            "policy": self.policy, "mass_kg": self.mass_kg, "r": self.r, "state": list(self.state),
            "stiffness_numeric": self.stiffness_numeric, "damping_numeric": self.damping_numeric,
            "stiffness_closed": self.stiffness_closed, "damping_closed": self.damping_closed,
            "damping_ratio": self.damping_ratio, "damping_ratio_closed": self.damping_ratio_closed,
            "natural_frequency_rad_s": self.natural_frequency_rad_s,
            "natural_frequency_closed_rad_s": self.natural_frequency_closed_rad_s,
            "natural_frequency_hz": self.natural_frequency_hz, "c_optimal": self.c_optimal,
            "plant_spring_N_per_m": self.plant_spring_N_per_m, "max_rel_diff": self.max_rel_diff,
            "cross_term_S": self.S.ravel().tolist(),
        }


def matched_weight(mass_kg: float = 106.7, k_N_per_m: float = 2500.0) -> float:
    """Acceleration weight ``r = (m/k)^2`` whose optimal spring is ``k`` (``omega_n = r^-1/4``), s^4."""
    m = val.positive("mass_kg", mass_kg, "kg")
    k = val.positive("k_N_per_m", k_N_per_m, "N/m")
    return (m / k) ** 2


def lqg_policy(policy: int = 1, mass_kg: float = 106.7, r: float | None = None, k_N_per_m: float = 2500.0,
               plant_spring_N_per_m: float = 0.0) -> LQGPolicyResult:
    """Optimal isolation policy of thesis §5.1 / app. D by Riccati equation and in closed form.

    Parameters
    ----------
    policy : {1, 2}
        1: base velocity white noise, state ``[z_rel, v_abs]`` (skyhook, eq. 5.8);
        2: base acceleration white noise, state ``[z_rel, v_rel]`` (passive, eq. 5.11).
    mass_kg : float
        Sprung mass, kg.
    r : float or None
        Acceleration weight of eq. 5.7, s^4; default :func:`matched_weight`
        ``(m / k_N_per_m)^2``.
    k_N_per_m : float
        Only used for the default ``r``.
    plant_spring_N_per_m : float
        Spring left in the plant (>= 0).  0 is the thesis' form (force input, no cross
        term); a positive value makes the input the *extra* force and brings in the
        cross term ``S = r C_a' D_a``; the reported gains are always of the total force.

    Returns
    -------
    LQGPolicyResult
    """
    if policy not in (1, 2) or isinstance(policy, bool):
        raise ParameterError("policy", policy, "1 (base velocity white noise) or 2 (base acceleration white noise)")
    m = val.positive("mass_kg", mass_kg, "kg")
    r = matched_weight(m, k_N_per_m) if r is None else val.positive("r", r, "s^4")
    k0 = val.non_negative("plant_spring_N_per_m", plant_spring_N_per_m, "N/m")
    # x = [z_rel, v]; v = v_abs (policy 1) or v_rel (policy 2); the disturbance does not enter the gain
    A = np.array([[0.0, 1.0], [-k0 / m, 0.0]])
    B = np.array([[0.0], [-1.0 / m]])
    C_a = np.array([[-k0 / m, 0.0]])
    D_a = np.array([[-1.0 / m]])
    P, K, _, _, S = _lqr_with_output(A, B, C_a, D_a, r)
    gains = -K.ravel() + np.array([k0, 0.0])  # total force u = k z + c v
    k_num, c_num = float(gains[0]), float(gains[1])
    # closed-loop poles of the (total-force) loop: z'' + (c/m) z' + (k/m) z = 0
    poles = np.linalg.eigvals(A - B @ K)
    wn = float(np.sqrt(np.prod(np.abs(poles))))
    zeta = float(-np.sum(poles.real) / (2.0 * wn))
    k_cf = m / math.sqrt(r)
    c_cf = math.sqrt(2.0) * m * r ** -0.25
    return LQGPolicyResult(
        policy=policy, mass_kg=m, r=r,
        state=("z_rel", "v_abs") if policy == 1 else ("z_rel", "v_rel"),
        stiffness_numeric=k_num, damping_numeric=c_num, stiffness_closed=k_cf, damping_closed=c_cf,
        damping_ratio=zeta, natural_frequency_rad_s=wn, damping_ratio_closed=1.0 / math.sqrt(2.0),
        natural_frequency_closed_rad_s=r ** -0.25, c_optimal=math.sqrt(2.0 * m * k_num),
        P=P, K=K, S=S, plant_spring_N_per_m=k0,
    )


def _van_loan(A, Bn, Qc, dt):
    """ZOH transition matrix and process-noise covariance of ``x' = A x + Bn n``, ``E[n n'] = Qc delta``."""
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = Bn @ Qc @ Bn.T
    M[n:, n:] = A.T
    E = scipy.linalg.expm(M * dt)
    F = E[n:, n:].T
    Qd = F @ E[:n, n:]
    return F, 0.5 * (Qd + Qd.T)


class LQGController(SeatController):
    """LQG semi-active seat controller: Kalman filter + LQR, realised by a semi-active damper.

    Parameters
    ----------
    mass_kg, k_spring : float
        Seat mass (kg) and installed spring rate (N/m) used by the LQR and the
        force-to-damping conversion (Table A.2/A.4).
    r : float or None
        Acceleration weight of eq. 5.7, s^4 (default ``(m/k)^2``).
    f_b : float
        Corner of the base-velocity spectrum, Hz (2.5; see module notes).
    v_base_std : float
        Stationary standard deviation of the modelled base velocity, m/s (0.1).
    accel_noise_std, stroke_noise_std, rate_noise_std : float
        Measurement-noise standard deviations per sample of the accelerometer
        (m/s^2), stroke (m) and stroke rate (m/s) used to tune the Kalman filter.
    limits : DamperLimits, optional
    dt : float
        Control step, s.

    Notes
    -----
    The controller is model-agnostic in its estimator (kinematic model, seat
    acceleration as input) and needs ``m`` and ``k`` only for the gains and for the
    conversion ``c = (u - k z) / v_rel``; :meth:`from_estimate` takes them from RLS.
    """

    name = "lqg"

    def __init__(self, mass_kg=106.7, k_spring=2500.0, r=None, f_b=2.5, v_base_std=0.1,
                 accel_noise_std=0.05, stroke_noise_std=1e-3, rate_noise_std=0.01,
                 limits=None, dt=0.01, v_eps=1e-6):
        super().__init__(limits=limits, dt=dt)
        self.mass_kg = val.positive("mass_kg", mass_kg, "kg")
        self.k_spring = val.positive("k_spring", k_spring, "N/m")
        self.r = matched_weight(self.mass_kg, self.k_spring) if r is None else val.positive("r", r, "s^4")
        self.f_b = val.positive("f_b", f_b, "Hz")
        self.v_base_std = val.positive("v_base_std", v_base_std, "m/s")
        self.accel_noise_std = val.positive("accel_noise_std", accel_noise_std, "m/s^2")
        self.stroke_noise_std = val.positive("stroke_noise_std", stroke_noise_std, "m")
        self.rate_noise_std = val.positive("rate_noise_std", rate_noise_std, "m/s")
        self.v_eps = val.positive("v_eps", v_eps, "m/s")
        m, wb, dt = self.mass_kg, 2.0 * math.pi * self.f_b, self.dt
        # --- LQR on x = [z_rel, v_abs, v_base], input: total suspension force u (down on the mass)
        A = np.array([[0.0, 1.0, -1.0], [0.0, 0.0, 0.0], [0.0, 0.0, -wb]])
        B = np.array([[0.0], [-1.0 / m], [0.0]])
        _, K, _, _, _ = _lqr_with_output(A, B, np.zeros((1, 3)), np.array([[-1.0 / m]]), self.r)
        self.force_gain = -K.ravel()  # u = force_gain @ x
        # --- steady-state Kalman filter, input: measured seat acceleration
        Ak = A.copy()
        Bn = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, wb]])
        # white-noise intensities: accelerometer noise integrated into v_abs; n such that
        # the stationary variance of v_base is v_base_std^2 = wb * q_n / 2
        q_a = self.accel_noise_std ** 2 * dt
        q_n = 2.0 * self.v_base_std ** 2 / wb
        F, Qd = _van_loan(Ak, Bn, np.diag([q_a, q_n]), dt)
        # input matrix of the acceleration over one step (ZOH)
        Fa, G = discretize_zoh(Ak, np.array([[0.0], [1.0], [0.0]]), dt)
        H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, -1.0]])
        Rm = np.diag([self.stroke_noise_std ** 2, self.rate_noise_std ** 2])
        Pp = scipy.linalg.solve_discrete_are(F.T, H.T, Qd, Rm)
        self.kalman_gain = Pp @ H.T @ np.linalg.inv(H @ Pp @ H.T + Rm)
        self._F, self._G, self._H = F, G.ravel(), H
        self.reset()

    @classmethod
    def from_estimate(cls, estimate: RLSResult, **kwargs: Any) -> LQGController:
        """LQG controller with the RLS-estimated mass and spring rate (thesis §5.5-5.6)."""
        kwargs.setdefault("mass_kg", estimate.mass_kg)
        kwargs.setdefault("k_spring", estimate.k_N_per_m)
        return cls(**kwargs)

    def reset(self) -> None:
        self.x = np.zeros(3)
        self._a_prev: float | None = None
        self._n = 0
        self._n_active = 0

    def step(self, meas: SeatMeasurement) -> float:
        a = float(meas.seat_accel)
        y = np.array([float(meas.stroke), float(meas.stroke_rate)])
        if self._a_prev is None:
            # first sample: start from the measured stroke and stroke rate, v_base = 0
            self.x = np.array([y[0], y[1], 0.0])
        else:
            # predict with the trapezoidal mean of the acceleration over the step, then correct
            xp = self._F @ self.x + self._G * (0.5 * (a + self._a_prev))
            self.x = xp + self.kalman_gain @ (y - self._H @ xp)
        self._a_prev = a
        u = float(self.force_gain @ self.x)
        f_damper = u - self.k_spring * y[0]
        v_rel = y[1]
        self._n += 1
        if f_damper * v_rel > 0.0:
            self._n_active += 1
            c = abs(f_damper) / max(abs(v_rel), self.v_eps)
            lim = self.limits
            return lim.c_max if c > lim.c_max else (lim.c_min if c < lim.c_min else c)
        return self.limits.c_min

    @property
    def v_abs_estimate(self) -> float:
        """Kalman estimate of the absolute seat velocity, m/s."""
        return float(self.x[1])

    def diagnostics(self) -> dict[str, Any]:
        return {"force_gain": self.force_gain.tolist(), "r": self.r, "f_b": self.f_b,
                "fraction_dissipative_demand": self._n_active / self._n if self._n else None}


