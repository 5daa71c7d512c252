"""Steady-state Kalman filter of the truck state from its sensors (the preview's current state).

Model at the control step ``dt`` (from :class:`ride_opt.control.preview.model.PreviewModel`)::

    x_{k+1} = Phi x_k + Gam_u vec(U_k) + Gam_f dF_k + w_k,     w_k ~ N(0, Q)
    y_k     = H x_k + Du u_k + Hf dF_k + v_k,                  v_k ~ N(0, R)

with the road inputs ``U_k``/``u_k`` taken from the preview source's road knowledge (a
look-ahead sensor or the wheelbase estimate), ``dF`` the seat-force deviation computed from
the measured stroke, stroke rate and the damping command, and ``w_k`` the effect of the
road error: ``Q = Gam_e S_road Gam_e' + q0 I`` where ``Gam_e`` is the control-step response
to a road error held over the step and ``S_road`` its covariance at the five axles.  ``R``
is the sensor noise plus the road error seen directly by the axle accelerometers
(``Du S_road Du'``; its correlation with ``w_k`` is neglected).

The gain is the steady-state (predictor-form Riccati) gain, the solution of the filter's discrete
algebraic Riccati equation by ``scipy.linalg.solve_discrete_are`` (:func:`are_gain`, used by the
preview sources); iterating the Riccati recursion to convergence (:func:`riccati_gain`) gives the
same gain (tested in ``tests/test_preview_kalman.py``), 8x slower on the gravel wheelbase model
(2095 iterations).  With a constant gain a filter step is two mat-vecs.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from ride_opt.errors import SolverError

__all__ = ["KalmanGain", "riccati_gain", "are_gain", "SteadyKalmanFilter"]


@dataclass
class KalmanGain:
    """Steady-state filter gain and covariances.

    Attributes
    ----------
    K : ndarray
        Filter (measurement-update) gain: ``x_k|k = x_k|k-1 + K (y_k - y_hat)``.
    P_pred, P_filt : ndarray
        Prior and posterior error covariances.
    iterations : int
        Riccati iterations (0 for the ARE solution).
    last_change : float
        ``max |P_{i+1} - P_i| / max |P_i|`` of the last iteration.
    rate : float
        Estimated linear convergence rate of the iteration (ratio of the last two changes).
    method : str
        ``"riccati_iteration"`` or ``"solve_discrete_are"``.
    residual : float
        ``max |Phi P_filt Phi' + Q - P_pred| / max |P_pred|``: how well the returned covariances solve
        the Riccati equation (the ARE solution's check).
    """

    K: np.ndarray
    P_pred: np.ndarray
    P_filt: np.ndarray
    iterations: int = 0
    last_change: float = 0.0
    rate: float = 0.0
    method: str = "riccati_iteration"
    residual: float = 0.0

    def to_dict(self) -> dict:
        if self.method == "solve_discrete_are":
            return {"method": self.method, "residual": self.residual, "trace_P_pred": float(np.trace(self.P_pred))}
        return {"method": self.method, "iterations": self.iterations, "last_change": self.last_change,
                "rate": self.rate, "trace_P_pred": float(np.trace(self.P_pred))}


def _gain(P, H, R):
    S = H @ P @ H.T + R
    return np.linalg.solve(S, H @ P).T


def riccati_gain(Phi: NDArray, H: NDArray, Q: NDArray, R: NDArray, tol: float = 1e-13,
                 max_iter: int = 200000) -> "KalmanGain":
    """Steady-state Kalman gain by iterating the Riccati recursion from ``P = Q``.

    ``P <- Phi (P - P H' (H P H' + R)^-1 H P) Phi' + Q`` until the relative change is below ``tol``.

    Raises
    ------
    SolverError
        No convergence within ``max_iter`` iterations.
    """
    P = np.array(Q, dtype=float)
    prev = None
    rate = 0.0
    for it in range(1, max_iter + 1):
        K = _gain(P, H, R)
        Pf = P - K @ H @ P
        Pf = 0.5 * (Pf + Pf.T)
        Pn = Phi @ Pf @ Phi.T + Q
        Pn = 0.5 * (Pn + Pn.T)
        change = float(np.max(np.abs(Pn - P)) / max(np.max(np.abs(Pn)), 1e-300))
        if prev is not None and prev > 0:
            rate = change / prev
        prev = change
        P = Pn
        if change < tol:
            K = _gain(P, H, R)
            Pf = P - K @ H @ P
            return KalmanGain(K=K, P_pred=P, P_filt=0.5 * (Pf + Pf.T), iterations=it, last_change=change,
                              rate=rate)
    raise SolverError(f"Riccati iteration did not converge in {max_iter} iterations (last change {prev:.3g})")


def are_gain(Phi: NDArray, H: NDArray, Q: NDArray, R: NDArray) -> "KalmanGain":
    """Steady-state Kalman gain from ``scipy.linalg.solve_discrete_are`` (the filter's dual ARE).

    ``P = Phi (P - P H' (H P H' + R)^-1 H P) Phi' + Q`` solved directly (the fixed point of
    :func:`riccati_gain`'s recursion).

    Raises
    ------
    SolverError
        The equation has no stabilising solution (scipy's error named), or the solution returned does
        not satisfy it to 1e-8 relative.
    """
    try:
        P = scipy.linalg.solve_discrete_are(Phi.T, H.T, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SolverError(f"the Kalman filter's Riccati equation has no stabilising solution: {exc}") from None
    P = 0.5 * (P + P.T)
    K = _gain(P, H, R)
    Pf = P - K @ H @ P
    Pf = 0.5 * (Pf + Pf.T)
    residual = float(np.max(np.abs(Phi @ Pf @ Phi.T + Q - P)) / max(np.max(np.abs(P)), 1e-300))
    if not residual < 1e-8:
        raise SolverError(f"scipy.linalg.solve_discrete_are returned a covariance with relative residual "
                          f"{residual:.3g} (at most 1e-8 expected)")
    return KalmanGain(K=K, P_pred=P, P_filt=Pf, method="solve_discrete_are", residual=residual)


class SteadyKalmanFilter:
    """Constant-gain Kalman filter (predictor-corrector form).

    Parameters
    ----------
    Phi, H : ndarray
        State transition over the control step and measurement matrix.
    gain : KalmanGain
    x0 : ndarray, optional
        Initial prior estimate (default zero: the simulated truck starts at rest).
    """

    def __init__(self, Phi: NDArray, H: NDArray, gain: "KalmanGain", x0: NDArray | None = None) -> None:
        self.Phi = np.asarray(Phi, dtype=float)
        self.H = np.asarray(H, dtype=float)
        self.K = np.asarray(gain.K, dtype=float)
        self.gain = gain
        self.n = self.Phi.shape[0]
        self.x0 = np.zeros(self.n) if x0 is None else np.asarray(x0, dtype=float)
        self.reset()

    def reset(self) -> None:
        self.x_pred = self.x0.copy()
        self.x_filt = self.x0.copy()
        self.innovations = 0

    def update(self, y: NDArray, y_known: NDArray) -> NDArray:
        """Measurement update with ``y`` (sensors) and ``y_known`` (the known-input part ``Du u + Hf dF``)."""
        r = np.asarray(y, dtype=float) - self.H @ self.x_pred - y_known
        self.x_filt = self.x_pred + self.K @ r
        self.innovations += 1
        return self.x_filt

    def predict(self, known_input: NDArray) -> NDArray:
        """Time update: ``x_{k+1|k} = Phi x_k|k + known_input``."""
        self.x_pred = self.Phi @ self.x_filt + known_input
        return self.x_pred
