"""Frequency-domain ride of the linear 15-d.o.f. model (thesis §3.3, §4.1; exact for the linear model).

One road profile ``z_r(t)`` reaches axle ``k`` after ``tau_k = x_k / V`` (the wheels follow one track), so
the five tyre inputs are fully coherent: ``z_rk(jw) = e^{-jw tau_k} z_r(jw)``,
``zdot_rk = jw z_rk``.  The transfer function from the road under the front axle to an
output ``y`` is therefore::

    H_y(jw) = sum_k [H_{y, z_k}(jw) + jw H_{y, zdot_k}(jw)] e^{-jw tau_k}

and the one-sided output PSD is ``S_y(f) = |H_y(j 2 pi f)|^2 S_road(f)`` with the
temporal road PSD of :mod:`ride_opt.excitation.profiles`.  ``H`` is evaluated through the
eigen-decomposition of ``A`` (``(jwI - A)^-1 = V diag(1/(jw - lambda)) V^-1``), so a
few thousand frequencies cost a few milliseconds.

Ride metrics follow §3.3: 1/3-octave band RMS (eq. 3.15-3.16), the weighted RMS of
eq. 3.17 (band method, W at the band centres; or the continuous integral
``sqrt(int |W|^2 S df)`` as an option), vertical with Wk and fore-aft with Wd, and the
total of eq. 3.18.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ride_opt import comfort
from ride_opt import validation as val
from ride_opt.excitation.psd import RoadPSD, road_psd
from ride_opt.excitation.road_files import MeasuredRoad, check_road_for_run
from ride_opt.models.truck import OUT, TruckModel
from ride_opt.units import G

if TYPE_CHECKING:
    from ride_opt.params import TruckParameters

DEFAULT_FREQUENCIES_HZ = np.geomspace(0.08, 100.0, 3000)


def road_transfer(model: TruckModel | TruckParameters, f_hz: npt.ArrayLike,
                  outputs: tuple[Any, ...] = ("seat_accel", "seat_fore_aft_accel"),
                  speed_m_s: float = 26.8224) -> npt.NDArray[np.complex128]:
    """Complex transfer functions from the road under the front axle to ``outputs``.

    Parameters
    ----------
    model : TruckModel or TruckParameters
    f_hz : array_like
        Frequencies, Hz.
    outputs : sequence of str
        Output names (:data:`ride_opt.models.truck.OUTPUT_NAMES`).
    speed_m_s : float
        Vehicle speed (sets the axle delays).

    Returns
    -------
    ndarray, shape (len(outputs), len(f_hz)), complex
    """
    model = model if isinstance(model, TruckModel) else TruckModel(model)
    v = val.positive("speed_m_s", speed_m_s, "m/s")
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    A, B, Cy, Dy = model.state_space()
    rows = [OUT[o] if isinstance(o, str) else int(o) for o in outputs]
    tau = model.params.axle_positions / v
    w = 2 * np.pi * f
    delay = np.exp(-1j * np.outer(tau, w))                       # (5, nf)
    U = np.vstack([delay, 1j * w[None, :] * delay])              # (10, nf) road -> tyre inputs
    lam, V = np.linalg.eig(A)
    Wm = np.linalg.solve(V, B @ U)                               # (30, nf)
    modal = Wm / (1j * w[None, :] - lam[:, None])
    return (Cy[rows] @ V) @ modal + Dy[rows] @ U


@dataclass
class FrequencyRide:
    """Frequency-domain ride result.

    Attributes
    ----------
    f_hz : ndarray
    psd_vertical, psd_longitudinal : ndarray
        One-sided PSDs of seat vertical and fore-aft acceleration, (m/s^2)^2/Hz.
    bands_vertical, bands_longitudinal : comfort.BandSpectrum
        1/3-octave RMS spectra (eq. 3.16).
    weighted_rms_m_s2 : dict
        ``vertical`` (Wk), ``longitudinal`` (Wd), ``total`` (eq. 3.18), m/s^2.
    rms_seat_stroke_m : float
        RMS of the seat stroke (linear model).
    comfort_class : str
    parameters : dict
        Road, speed, method used.
    wall_s : float
    """

    f_hz: np.ndarray
    psd_vertical: np.ndarray
    psd_longitudinal: np.ndarray
    bands_vertical: comfort.BandSpectrum
    bands_longitudinal: comfort.BandSpectrum
    weighted_rms_m_s2: dict
    rms_seat_stroke_m: float
    comfort_class: str
    stroke_zero_crossing_hz: float = 0.0
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def expected_max_seat_stroke_m(self, duration_s: float = 120.0) -> float:
        """Expected largest |stroke| over ``duration_s`` of the Gaussian linear response.

        Cartwright & Longuet-Higgins (1956) for a narrow-band Gaussian process:
        ``sigma (sqrt(2 ln(nu T)) + 0.5772 / sqrt(2 ln(nu T)))`` with ``nu`` the zero
        up-crossing rate from the spectral moments (Rice) and both signs counted (2 nu T
        extremes).
        """
        n = max(2.0 * self.stroke_zero_crossing_hz * duration_s, np.e)
        r = np.sqrt(2.0 * np.log(n))
        return float(self.rms_seat_stroke_m * (r + 0.5772 / r))

    def expected_bump_stop_contacts(self, duration_s: float = 120.0, z_linear_m: float = 0.075) -> float:
        """Expected number of excursions beyond ``±z_linear`` (Rice's level-crossing rate, both signs)."""
        s = self.rms_seat_stroke_m
        return float(2.0 * self.stroke_zero_crossing_hz * duration_s * np.exp(-z_linear_m**2 / (2 * s * s)))

    @property
    def weighted_rms_g(self) -> dict[str, float]:
        return {k: v / G for k, v in self.weighted_rms_m_s2.items()}

    def to_dict(self, spectra: bool = False) -> dict[str, Any]:
        out = {"weighted_rms_g": self.weighted_rms_g, "weighted_rms_m_s2": dict(self.weighted_rms_m_s2),
               "rms_seat_stroke_m": self.rms_seat_stroke_m, "comfort_class": self.comfort_class,
               "parameters": self.parameters, "wall_s": self.wall_s, "method": "frequency"}
        if spectra:
            out["third_octave"] = {"centre_hz": self.bands_vertical.centre_hz.tolist(),
                                   "vertical_rms_m_s2": self.bands_vertical.rms.tolist(),
                                   "longitudinal_rms_m_s2": self.bands_longitudinal.rms.tolist()}
        return out


def ride_frequency_domain(truck: TruckParameters, road: str | RoadPSD | MeasuredRoad = "smooth_highway", speed_m_s: float = 26.8224,
                          f_hz: npt.ArrayLike | None = None,
                          weighting_method: str = "bands", bands: Any | None = None) -> FrequencyRide:
    """Seat ride of the linear model on a random road, exactly, in the frequency domain.

    Parameters
    ----------
    truck : TruckParameters or TruckModel
    road : str or RoadPSD
        Road PSD (Table 3.2 names or ISO 8608 classes, see :func:`ride_opt.excitation.psd.road_psd`), or a
        measured road file (its PSD: :class:`ride_opt.excitation.road_files.MeasuredRoadPSD`).
    speed_m_s : float
    f_hz : array_like, optional
        Frequency grid (default 3000 log-spaced points, 0.08-100 Hz, dense enough for the
        0.8 %-damped trailer beaming mode).
    weighting_method : {"bands", "continuous"}
        Eq. 3.17 band method (default, as the thesis) or ``sqrt(int |W|^2 S df)``.
    bands : comfort.ThirdOctaveBands, optional
        Default 0.1-80 Hz.

    Returns
    -------
    FrequencyRide
    """
    t0 = time.perf_counter()
    model = truck if isinstance(truck, TruckModel) else TruckModel(truck)
    v = val.positive("speed_m_s", speed_m_s, "m/s")
    psd = road if isinstance(road, RoadPSD) else road_psd(road)
    check_road_for_run(psd, v)   # a measured road: its spacing resolves 80 Hz at this speed
    val.one_of("weighting_method", weighting_method, ("bands", "continuous"))
    f = DEFAULT_FREQUENCIES_HZ if f_hz is None else np.asarray(f_hz, dtype=float)
    H = road_transfer(model, f, ("seat_accel", "seat_fore_aft_accel", "seat_stroke"), v)
    S_road = psd.temporal_psd(f, v)
    S = np.abs(H) ** 2 * S_road[None, :]
    bands = bands or comfort.third_octave_bands()
    bv = comfort.band_rms_from_psd(f, S[0], bands)
    bl = comfort.band_rms_from_psd(f, S[1], bands)
    if weighting_method == "bands":
        az = comfort.weighted_rms_from_bands(bv, "Wk")
        ax = comfort.weighted_rms_from_bands(bl, "Wd")
    else:
        az = float(np.sqrt(np.trapezoid(comfort.weighting_gain("Wk", f) ** 2 * S[0], f)))
        ax = float(np.sqrt(np.trapezoid(comfort.weighting_gain("Wd", f) ** 2 * S[1], f)))
    total = comfort.total_weighted_rms(ax, az)
    m0 = float(np.trapezoid(S[2], f))
    m2 = float(np.trapezoid((2 * np.pi * f) ** 2 * S[2], f))
    stroke = np.sqrt(m0)
    nu0 = float(np.sqrt(m2 / m0) / (2 * np.pi)) if m0 > 0 else 0.0
    return FrequencyRide(
        f_hz=f, psd_vertical=S[0], psd_longitudinal=S[1], bands_vertical=bv, bands_longitudinal=bl,
        weighted_rms_m_s2={"vertical": az, "longitudinal": ax, "total": total},
        rms_seat_stroke_m=float(stroke), comfort_class=comfort.comfort_class(total).label,
        stroke_zero_crossing_hz=nu0,
        parameters={"road": psd.name, "speed_m_s": v, "weighting_method": weighting_method,
                    "truck": model.params.name, "n_frequencies": int(f.size)},
        wall_s=time.perf_counter() - t0,
    )
