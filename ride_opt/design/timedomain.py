"""Seed-averaged time-domain ride with the nonlinear seat (bump stops), for verifying design optima.

The frequency-domain objective is exact for the linear model; on rough roads the seat
reaches its bump stops (Fig. B.2, thesis §4.1/§4.3), which only a time simulation
(:func:`ride_opt.analysis.simulate.simulate`) captures.  Each configuration is run on the same
fixed seeds (common random numbers), so differences between designs are not masked by
road-sample noise.
"""

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ride_opt.analysis.simulate import simulate
from ride_opt.design.objective import default_speed
from ride_opt.params import TruckParameters


@dataclass
class TimeDomainRide:
    """Mean (and spread) over seeds of the time-domain ride metrics.

    Attributes
    ----------
    vertical_g, longitudinal_g, total_g : float
        Seed means of the Wk / Wd / total weighted RMS (ISO 2631-1 time filtering), g.
    total_g_per_seed : list of float
    bump_stop_contacts : float
        Mean number of bump-stop entries per run.
    max_seat_stroke_m : float
        Largest seat stroke over all runs.
    """

    vertical_g: float
    longitudinal_g: float
    total_g: float
    total_g_per_seed: list
    bump_stop_contacts: float
    max_seat_stroke_m: float
    parameters: dict = field(default_factory=dict)
    third_octave: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"vertical_g": self.vertical_g, "longitudinal_g": self.longitudinal_g, "total_g": self.total_g,
                "total_g_per_seed": list(self.total_g_per_seed), "bump_stop_contacts": self.bump_stop_contacts,
                "max_seat_stroke_m": self.max_seat_stroke_m, "parameters": self.parameters}


def time_domain_ride(truck: TruckParameters, road: str = "gravel", speed_m_s: "float | None" = None,
                     seeds: Sequence[int] = (0, 1, 2),
                     duration_s: float = 120.0, dt: float = 0.01) -> "TimeDomainRide":
    """Simulate ``truck`` on each seed of ``road`` (nonlinear seat) and average the ride metrics.

    Parameters
    ----------
    truck : TruckParameters
    road : str
    speed_m_s : float, optional
        Default: the thesis speed of the road.
    seeds : sequence of int
        Road seeds (the same seeds should be used for every design compared).
    duration_s, dt : float
        Run length and control step of :func:`ride_opt.analysis.simulate.simulate`.

    Returns
    -------
    TimeDomainRide
    """
    v = default_speed(road) if speed_m_s is None else float(speed_m_s)
    runs = [simulate(truck, road, v, duration_s, seed=int(s), dt=dt) for s in seeds]
    w = np.array([[r.metrics["weighted_rms_g"][k] for k in ("vertical", "longitudinal", "total")] for r in runs])
    bands_v = np.mean([r.metrics["third_octave"]["vertical_rms_m_s2"] for r in runs], axis=0)
    bands_l = np.mean([r.metrics["third_octave"]["longitudinal_rms_m_s2"] for r in runs], axis=0)
    return TimeDomainRide(
        vertical_g=float(w[:, 0].mean()), longitudinal_g=float(w[:, 1].mean()), total_g=float(w[:, 2].mean()),
        total_g_per_seed=w[:, 2].tolist(),
        bump_stop_contacts=float(np.mean([r.metrics["bump_stop_contacts"] for r in runs])),
        max_seat_stroke_m=float(max(r.metrics["max_seat_stroke_m"] for r in runs)),
        parameters={"road": road, "speed_m_s": v, "seeds": [int(s) for s in seeds], "duration_s": duration_s,
                    "dt_s": dt, "seat": "nonlinear (bump stops)", "metric": "ISO 2631-1 time filtering, seed mean"},
        third_octave={"centre_hz": runs[0].metrics["third_octave"]["centre_hz"],
                      "vertical_rms_m_s2": bands_v.tolist(), "longitudinal_rms_m_s2": bands_l.tolist()})
