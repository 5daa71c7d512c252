"""Recursive least-squares estimate of the seat mass and spring rate (thesis §5.5, app. F).

Model (eq. 5.21 / F.1), with the damper held at a known coefficient ``c_s``::

    -c_s z_rel'  =  m_s a_s + k_s z_rel       i.e.   y = -F_d = Phi' theta,
    Phi = [a_s, z_rel],  theta = [m_s, k_s]                        (F.2-F.4)

RLS with forgetting factor ``lam`` (eq. F.5-F.7)::

    K  = P Phi / (lam + Phi' P Phi)
    theta <- theta + K (y - Phi' theta)
    P  <- (I - K Phi') P / lam

with ``P(0) = 1e4 I`` and ``theta(0) = 0`` (F.8-F.9).  §5.5 gives ``lam = 0.98`` while
app. F says 0.99; the default here is the chapter's 0.98 (both are accepted).

Measurement noise ("SNR = 50")
------------------------------
§5.5 adds noise with "SNR = 50" to the input signals without saying how SNR is
defined.  Each measured signal ``x`` (seat acceleration, stroke, stroke rate) gets
independent, seeded white Gaussian noise of standard deviation ``rms(x) / g`` with

* ``snr_kind="db"`` (default): SNR in decibels, ``g = 10^(SNR/20)`` - the
  convention of Matlab's ``awgn(x, snr, 'measured')``, which a Simulink study most
  likely used; SNR = 50 dB is a power ratio of 1e5 (noise 0.32 % of RMS);
* ``snr_kind="amplitude"``: ``g = SNR`` (34 dB, noise 2 % of RMS);
* ``snr_kind="power"``: ``g = sqrt(SNR)`` (17 dB, noise 14 % of RMS).

Why dB: the regression is badly conditioned.  With the damper "off" (``c_min``)
the left side ``-c_min v_rel`` is small and ``m a_s`` and ``k z_rel`` nearly cancel,
so regressor noise (errors in variables) biases the estimate towards zero, and the
forgetting factor 0.98 keeps only ~50 samples (0.25 s at 200 Hz) of memory.
Measured over 10 seeds (0.5-20 Hz base, RMS 0.3 m/s^2): 50 dB gives
|error| <= 0.61 % in both parameters, inside the Table 5.2 tolerances
(1 % mass, 2 % stiffness); the amplitude reading gives up to 7 % and the power
reading 60-90 % (the estimator then fails), so only the dB reading reproduces
Table 5.2.  The stroke rate is taken as a separately measured (or
analog-differentiated) signal with its own noise: differentiating the noisy
stroke sample by sample at 200 Hz would make the rate noise larger than the rate.

The estimator consumes signals: :func:`estimate_seat` takes the measured acceleration,
stroke, stroke rate and damping; the runs that produce them are elsewhere
(:func:`ride_opt.analysis.seat_estimation.run_seat_estimation` on the 1-d.o.f. seat,
the study's ``rls`` stage on the full truck).

Excitation (of :func:`~ride_opt.analysis.seat_estimation.run_seat_estimation`): with the damper
at ``c_min`` (damping ratio 0.07) a seat-mount
acceleration of 1 m/s^2 RMS over 0.5-20 Hz drives the 0.77 Hz seat mode into the
bump stops (strokes of 8-9 cm), where the linear model F.1 no longer holds and the
estimate can be far off.  The default test excitation is therefore 0.5-20 Hz at
0.3 m/s^2 RMS (strokes <= 6 cm, no stop contact), about the level of a smooth
highway at the seat mount.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ride_opt import validation as val
from ride_opt.errors import ParameterError


class RLSEstimator:
    """Recursive least squares with exponential forgetting (eq. F.5-F.7).

    Parameters
    ----------
    n_params : int
        Number of parameters (2 for the seat).
    forgetting : float
        Forgetting factor ``lam`` in (0, 1] (app. F: "normally [0.9, 1]").
    p0 : float
        Initial covariance ``P(0) = p0 I`` (F.8: 1e4).
    theta0 : array_like or None
        Initial estimate (F.9: zeros).
    """

    def __init__(self, n_params=2, forgetting=0.98, p0=1.0e4, theta0=None):
        self.n = val.positive_int("n_params", n_params)
        self.forgetting = float(forgetting)
        if not (0.0 < self.forgetting <= 1.0) or not math.isfinite(self.forgetting):
            raise ParameterError("forgetting", forgetting, "a forgetting factor in (0, 1]")
        self.p0 = val.positive("p0", p0)
        th = np.zeros(self.n) if theta0 is None else np.asarray(theta0, dtype=float).ravel()
        if th.size != self.n or not np.all(np.isfinite(th)):
            raise ParameterError("theta0", theta0, f"{self.n} finite numbers")
        self._theta0 = th.copy()
        self.reset()

    def reset(self) -> None:
        self.theta = self._theta0.copy()
        self.P = self.p0 * np.eye(self.n)

    def update(self, phi: npt.ArrayLike, y: float) -> npt.NDArray[np.float64]:
        """One RLS step with regressor ``phi`` and measurement ``y``; returns the new estimate."""
        phi = np.asarray(phi, dtype=float).ravel()
        Pphi = self.P @ phi
        K = Pphi / (self.forgetting + phi @ Pphi)
        self.theta = self.theta + K * (float(y) - phi @ self.theta)
        P = (self.P - np.outer(K, Pphi)) / self.forgetting
        self.P = 0.5 * (P + P.T)  # keep symmetric against rounding
        return self.theta


@dataclass
class RLSResult:
    """Result of a seat-parameter estimation run (thesis Table 5.2, Fig. 5.17).

    Attributes
    ----------
    t : ndarray
        Sample times, s.
    theta : ndarray, shape (n, 2)
        Estimate history ``[m_s, k_s]`` after each sample.
    mass_kg, k_N_per_m : float
        Final estimates (the value at the end of the run, as §5.5 uses them).
    true_mass_kg, true_k_N_per_m : float or None
        Simulated values, if known.
    settings : dict
        Forgetting factor, P(0), SNR and its definition, seed, damping, sample rate.
    """

    t: np.ndarray
    theta: np.ndarray
    mass_kg: float
    k_N_per_m: float
    true_mass_kg: float | None = None
    true_k_N_per_m: float | None = None
    settings: dict = field(default_factory=dict)

    @property
    def mass_error_pct(self) -> float | None:
        """``100 (m_hat - m) / m``, % (None if the true value is unknown)."""
        if self.true_mass_kg is None:
            return None
        return 100.0 * (self.mass_kg - self.true_mass_kg) / self.true_mass_kg

    @property
    def k_error_pct(self) -> float | None:
        """``100 (k_hat - k) / k``, %."""
        if self.true_k_N_per_m is None:
            return None
        return 100.0 * (self.k_N_per_m - self.true_k_N_per_m) / self.true_k_N_per_m

    @property
    def c_optimal(self) -> float:
        """``sqrt(2 m_hat k_hat)`` (eq. 5.12), the gain fed to skyhook and fuzzy (Fig. 5.18), N s/m."""
        return math.sqrt(2.0 * max(self.mass_kg, 0.0) * max(self.k_N_per_m, 0.0))

    def to_dict(self) -> dict[str, Any]:
        return {
            "mass_kg": self.mass_kg, "k_N_per_m": self.k_N_per_m,
            "true_mass_kg": self.true_mass_kg, "true_k_N_per_m": self.true_k_N_per_m,
            "mass_error_pct": self.mass_error_pct, "k_error_pct": self.k_error_pct,
            "c_optimal": self.c_optimal, "settings": dict(self.settings),
        }


def _noise_std(x, snr, snr_kind):
    rms = float(np.sqrt(np.mean(np.square(x))))
    if snr_kind == "power":
        return rms / math.sqrt(snr)
    if snr_kind == "amplitude":
        return rms / snr
    return rms / (10.0 ** (snr / 20.0))  # "db"


def estimate_seat(seat_accel: npt.ArrayLike, stroke: npt.ArrayLike, stroke_rate: npt.ArrayLike, c_damper: npt.ArrayLike,
                  dt: float = 0.005, forgetting: float = 0.98, p0: float = 1.0e4,
                  snr: float | None = 50.0, snr_kind: str = "db", seed: int = 0, true_mass_kg: float | None = None,
                  true_k_N_per_m: float | None = None) -> RLSResult:
    """Estimate seat mass and spring rate from recorded signals by RLS (eq. 5.21, F.1-F.9).

    Parameters
    ----------
    seat_accel, stroke, stroke_rate : array_like
        Clean (simulated) or measured signals at the sample rate ``1/dt``
        (m/s^2, m, m/s).
    c_damper : float or array_like
        Damping applied during the run (the damper is held at ``c_min``, §5.5), N s/m.
    dt : float
        Sample time, s (§5.5: 200 Hz -> 0.005).
    forgetting : float
        RLS forgetting factor in (0, 1] (§5.5: 0.98).
    p0 : float
        ``P(0) = p0 I`` (F.8).
    snr : float or None
        Signal-to-noise ratio of the added measurement noise; None or inf adds none.
    snr_kind : {"power", "amplitude", "db"}
        How ``snr`` is read (module notes).  Default decibels.
    seed : int
        Seed of the noise generator.
    true_mass_kg, true_k_N_per_m : float, optional
        Simulated values, for the % errors.

    Returns
    -------
    RLSResult
    """
    dt = val.positive("dt", dt, "s")
    a = np.asarray(seat_accel, dtype=float).ravel()
    z = np.asarray(stroke, dtype=float).ravel()
    v = np.asarray(stroke_rate, dtype=float).ravel()
    if not (a.size == z.size == v.size) or a.size < 2:
        raise ParameterError("seat_accel/stroke/stroke_rate", (a.size, z.size, v.size),
                             "three arrays of equal length >= 2")
    c = np.broadcast_to(np.asarray(c_damper, dtype=float), a.shape)
    if np.any(c < 0) or not np.all(np.isfinite(c)):
        raise ParameterError("c_damper", c_damper, "finite damping >= 0 N s/m")
    val.one_of("snr_kind", snr_kind, ("power", "amplitude", "db"))
    if snr is not None and math.isfinite(float(snr)):
        snr = val.positive("snr", snr) if snr_kind != "db" else val.finite("snr", snr)
        rng = np.random.default_rng(seed)
        a = a + rng.normal(0.0, _noise_std(a, snr, snr_kind), a.size)
        z = z + rng.normal(0.0, _noise_std(z, snr, snr_kind), z.size)
        v = v + rng.normal(0.0, _noise_std(v, snr, snr_kind), v.size)
    rls = RLSEstimator(n_params=2, forgetting=forgetting, p0=p0)
    hist = np.empty((a.size, 2))
    for i in range(a.size):
        hist[i] = rls.update((a[i], z[i]), -c[i] * v[i])
    return RLSResult(
        t=np.arange(a.size) * dt, theta=hist, mass_kg=float(hist[-1, 0]), k_N_per_m=float(hist[-1, 1]),
        true_mass_kg=true_mass_kg, true_k_N_per_m=true_k_N_per_m,
        settings={"forgetting": rls.forgetting, "p0": rls.p0, "snr": snr, "snr_kind": snr_kind,
                  "seed": seed, "dt": dt, "c_damper_mean": float(np.mean(c))},
    )
