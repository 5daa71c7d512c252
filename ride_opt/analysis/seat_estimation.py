"""RLS estimate of the seat mass and spring rate from a simulated seat run (thesis §5.5, Table 5.2).

The estimator (:mod:`ride_opt.control.rls`) consumes signals; this module produces them: it runs
the 1-d.o.f. seat (:func:`ride_opt.analysis.seat_loop.simulate_seat`) with the damper held at
``c_min`` and passes the acceleration, stroke, stroke rate and damping to
:func:`ride_opt.control.rls.estimate_seat`.  The full-truck version (the seat on the 15-d.o.f.
truck) is the study's ``rls`` stage (:func:`ride_opt.study.stage_control.rls_stage`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.control.base import DamperLimits, FixedDampingController
from ride_opt.control.rls import estimate_seat
from ride_opt.excitation.noise import band_limited_noise
from ride_opt.models.seat import SeatParameters

if TYPE_CHECKING:
    import numpy.typing as npt

    from ride_opt.control.rls import RLSResult


def run_seat_estimation(seat: SeatParameters | None = None, base_accel: npt.ArrayLike | None = None,
                        duration_s: float = 30.0, dt: float = 0.005, forgetting: float = 0.98, p0: float = 1.0e4,
                        snr: float = 50.0, snr_kind: str = "db", seed: int = 0, base_rms: float = 0.3,
                        base_band: Any = (0.5, 20.0)) -> RLSResult:
    """Simulate the 1-d.o.f. seat with the damper at ``c_min`` and estimate ``m_s, k_s`` (thesis §5.5, Table 5.2).

    Parameters
    ----------
    seat : SeatParameters, optional
        Simulated seat; default the Table 5.2 seat: 106.9 kg, 2500 N/m (Table A.2
        lists 106.7 kg; Table 5.2 simulates 106.9 kg).
    base_accel : array_like, optional
        Seat-mount acceleration at ``dt`` (e.g. from the truck model).  Default:
        :func:`band_limited_noise` over ``base_band`` Hz (0.5-20) with RMS ``base_rms``
        (0.3 m/s^2, see module notes), seed ``seed``.
    duration_s, dt : float
        Run length (30 s) and sample time (200 Hz), s.
    forgetting, p0, snr, snr_kind, seed
        As :func:`estimate_seat` (the noise uses ``seed + 1``).

    Returns
    -------
    RLSResult
    """
    seat = seat if seat is not None else SeatParameters(mass_kg=106.9)
    if base_accel is None:
        base_accel = band_limited_noise(duration_s, dt, base_band[0], base_band[1], base_rms, seed)

    ctl = FixedDampingController(seat.c_min, limits=DamperLimits(c_min=seat.c_min, c_max=seat.c_max,
                                                                c_passive=seat.c_passive), dt=dt)
    run = simulate_seat(ctl, base_accel, dt, seat=seat)
    res = estimate_seat(run.seat_accel, run.stroke, run.stroke_rate, run.damping, dt=dt, forgetting=forgetting,
                        p0=p0, snr=snr, snr_kind=snr_kind, seed=seed + 1,
                        true_mass_kg=seat.mass_kg, true_k_N_per_m=seat.k_N_per_m)
    res.settings["max_stroke_m"] = run.max_stroke
    res.settings["bump_stop_contacts"] = run.bump_stop_contacts
    return res
