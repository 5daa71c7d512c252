"""Cab damping of the fully suspended cab (thesis §4.3, Fig. 4.15-4.18).

The front and rear cab dampers ``c_cf``, ``c_cr`` of the fully suspended cab are varied
on a grid and the total weighted RMS seat acceleration (eq. 3.18) is mapped, normalised
to its minimum:

* smooth highway at 60 mph (Fig. 4.15): the frequency-domain objective of the linear
  model (exact), with the IPOPT optimum through the adjoint gradient;
* gravel at 40 mph (Fig. 4.16): low cab damping drives the seat into its bump stops,
  which the linear model cannot see, so the map is by time simulation with the nonlinear
  seat (:func:`ride_opt.design.timedomain.time_domain_ride`) on fixed seeds (common random
  numbers), e.g. 9 x 9 of 60 s runs on 3 seeds.  The optimum is the best grid point,
  refined by a quadratic fit over its 3 x 3 neighbourhood (reported separately).

Thesis optimum (gravel): 13500 N s/m front, 10800 N s/m rear.
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ride_opt.design.objective import SpectralObjective, default_speed
from ride_opt.design.space import DesignSpace, GridMap, build_space, grid_map, minimise
from ride_opt.design.timedomain import time_domain_ride
from ride_opt.errors import ParameterError
from ride_opt.params import TruckParameters, load_truck

THESIS_OPTIMUM_N_S_PER_M = {"c_cf": 13500.0, "c_cr": 10800.0}
DEFAULT_RANGE_N_S_PER_M = (2000.0, 30000.0)


def cab_damping_space(truck: TruckParameters, c_range: Sequence[float] = DEFAULT_RANGE_N_S_PER_M) -> DesignSpace:
    """Design space ``z = (c_cf, c_cr)`` in N s/m (scaled by 1e4 inside IPOPT)."""
    lo, hi = float(c_range[0]), float(c_range[1])
    if not (0 <= lo < hi):
        raise ParameterError("c_range", c_range, "0 <= lower < upper, N s/m")
    z = ca.SX.sym("z", 2)
    return build_space(truck, ("c_cf", "c_cr"), [lo, lo], [hi, hi], {"c_cf": z[0], "c_cr": z[1]}, z, (),
                       ("N s/m", "N s/m"), "front and rear cab dampers of the fully suspended cab (§4.3)",
                       scale=[1e4, 1e4])


@dataclass
class DampingStudy:
    """Cab-damping map and optimum (Fig. 4.15/4.16).

    Attributes
    ----------
    road, method : str
        ``method`` is ``"frequency"`` (linear, exact) or ``"time"`` (nonlinear seat, seed mean).
    grid : GridMap
    optimum : dict
        ``c_cf``, ``c_cr``, ``total_g`` (and ``source``: IPOPT, grid or quadratic fit),
        ``is_optimum`` / ``status`` (``"optimum"``, ``"worse_than_nominal"`` or
        ``"no_start_converged"``) and ``change_vs_nominal_pct`` (negative = better).
    nominal : dict
        The truck's own dampers and their ride.
    contacts : ndarray or None
        Mean bump-stop contacts per run on the grid (time method).
    """

    road: str
    method: str
    grid: GridMap
    optimum: dict
    nominal: dict
    thesis_optimum: dict
    contacts: "np.ndarray | None" = None
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self, grid_values: bool = True) -> dict:
        out = {"road": self.road, "method": self.method, "optimum": self.optimum, "nominal": self.nominal,
               "thesis_optimum": self.thesis_optimum, "grid": self.grid.to_dict(values=grid_values),
               "parameters": self.parameters, "wall_s": self.wall_s}
        if self.contacts is not None:
            out["bump_stop_contacts"] = self.contacts.tolist()
        return out


def _quadratic_refine(x, y, Z, a, b):
    """Minimum of a quadratic fitted to the 3 x 3 neighbourhood of grid point (a, b), clipped to it."""
    ia = np.clip(np.arange(a - 1, a + 2), 0, x.size - 1)
    ib = np.clip(np.arange(b - 1, b + 2), 0, y.size - 1)
    X, Y = np.meshgrid(x[ia], y[ib], indexing="ij")
    V = Z[np.ix_(ia, ib)]
    ok = np.isfinite(V)
    M = np.column_stack([np.ones(ok.sum()), X[ok], Y[ok], X[ok] ** 2, X[ok] * Y[ok], Y[ok] ** 2])
    if np.linalg.matrix_rank(M) < 6:
        return float(x[a]), float(y[b]), float(Z[a, b])
    c = np.linalg.lstsq(M, V[ok], rcond=None)[0]
    H = np.array([[2 * c[3], c[4]], [c[4], 2 * c[5]]])
    try:
        if np.any(np.linalg.eigvalsh(H) <= 0):
            raise np.linalg.LinAlgError
        s = np.linalg.solve(H, -c[1:3])
    except np.linalg.LinAlgError:
        return float(x[a]), float(y[b]), float(Z[a, b])
    s = np.clip(s, [x[ia].min(), y[ib].min()], [x[ia].max(), y[ib].max()])
    val = c[0] + c[1] * s[0] + c[2] * s[1] + c[3] * s[0] ** 2 + c[4] * s[0] * s[1] + c[5] * s[1] ** 2
    return float(s[0]), float(s[1]), float(val)


def damping_study(truck: "TruckParameters | None" = None, road: str = "smooth_highway", method: "str | None" = None,
                  n: int = 9, c_range: Sequence[float] = DEFAULT_RANGE_N_S_PER_M, seeds: Sequence[int] = (0, 1, 2),
                  duration_s: float = 60.0, speed_m_s: "float | None" = None, starts: "list | None" = None,
                  workers: "int | None" = None, progress: Any | None = None) -> "DampingStudy":
    """Map the total weighted RMS over the cab dampers of the fully suspended cab (Fig. 4.15/4.16).

    Parameters
    ----------
    truck : TruckParameters, optional
        Default ``load_truck("full_cab")``.
    road : {"smooth_highway", "gravel", ...}
    method : {"frequency", "time"}, optional
        Default ``"frequency"`` on the smooth highway and ``"time"`` on gravel (bump stops).
    n : int
        Grid points per damper (``n x n`` map).
    seeds, duration_s : time method only
        Road seeds (same for every grid point) and run length.
    workers : int, optional
        Processes for the time-method grid (default: all cores; 1 runs in this process).
    progress : ride_opt.runtime.progress.Progress or a StageWork part reporter, optional
        Progress bar with ETA for the time-method grid (anything with ``start`` and ``bar``).

    Returns
    -------
    DampingStudy
    """
    t0 = time.perf_counter()
    truck = truck or load_truck("full_cab")
    method = method or ("time" if road == "gravel" else "frequency")
    if method not in ("frequency", "time"):
        raise ParameterError("method", method, "'frequency' or 'time'")
    v = default_speed(road) if speed_m_s is None else float(speed_m_s)
    space = cab_damping_space(truck, c_range)
    params = {"truck": truck.to_dict(), "road": road, "speed_m_s": v, "method": method, "n": int(n),
              "c_range_N_s_per_m": list(map(float, c_range))}
    contacts = None
    if method == "frequency":
        obj = SpectralObjective(road, v)
        gm = grid_map(space, obj, int(n))
        b = gm.best
        st = starts or [b["z"], [truck.c_cf, truck.c_cr]]
        res = minimise(space, obj, st)
        optimum = {"c_cf": float(res.z[0]), "c_cr": float(res.z[1]), "total_g": res.total_g, "source": "ipopt",
                   "grid_best": b, "ipopt_status": res.status_text()}
        nominal = {"c_cf": truck.c_cf, "c_cr": truck.c_cr, "total_g": obj.evaluate(truck).total_g}
        params["objective"] = obj.to_dict()
    else:
        xs = np.linspace(space.lower[0], space.upper[0], int(n))
        ys = np.linspace(space.lower[1], space.upper[1], int(n))
        tot = np.zeros((xs.size, ys.size))
        ver, lon, contacts = np.zeros_like(tot), np.zeros_like(tot), np.zeros_like(tot)
        from ride_opt.runtime.executors import map_ordered

        cells = [(a, bb) for a in range(xs.size) for bb in range(ys.size)]
        jobs = [(truck.replace(c_cf=float(xs[a]), c_cr=float(ys[bb])), road, v, tuple(seeds), duration_s)
                for a, bb in cells]
        if progress:
            progress.start(f"damping map {xs.size}x{ys.size} x {len(seeds)} seeds")
        runs = map_ordered(_time_cell, jobs, workers=workers, progress=progress, label="grid points")
        for (a, bb), r in zip(cells, runs):
            tot[a, bb], ver[a, bb], lon[a, bb], contacts[a, bb] = r.total_g, r.vertical_g, r.longitudinal_g, \
                r.bump_stop_contacts
        gm = GridMap(("c_cf", "c_cr"), xs, ys, tot, ver, lon, time.perf_counter() - t0,
                     {"n": [int(n), int(n)], "seeds": list(seeds), "duration_s": duration_s,
                      "objective": "time-domain total weighted RMS, nonlinear seat, seed mean"})
        b = gm.best
        cf, cr, val = _quadratic_refine(xs, ys, tot, *b["index"])
        optimum = {"c_cf": cf, "c_cr": cr, "total_g": val, "source": "quadratic fit around the best grid point",
                   "grid_best": b}
        nom = time_domain_ride(truck, road, v, seeds, duration_s)
        nominal = {"c_cf": truck.c_cf, "c_cr": truck.c_cr, "total_g": nom.total_g,
                   "bump_stop_contacts": nom.bump_stop_contacts}
        params.update({"seeds": [int(s) for s in seeds], "duration_s": duration_s})
    optimum.update(_optimum_status(optimum, nominal, res if method == "frequency" else None))
    return DampingStudy(road, method, gm, optimum, nominal, dict(THESIS_OPTIMUM_N_S_PER_M), contacts, params,
                        time.perf_counter() - t0)


def _optimum_status(optimum, nominal, ipopt=None):
    """``is_optimum`` and ``status`` of a damping optimum.

    The reported point is an optimum only if IPOPT converged (frequency method) and its
    ride is no worse than the truck's own dampers: a grid/fit point above the nominal
    ride (e.g. a coarse grid that misses the nominal's neighbourhood, or seed noise in
    the time method) is flagged ``"worse_than_nominal"``, not called an optimum.
    """
    if ipopt is not None and not ipopt.converged:
        return {"is_optimum": False, "status": "no_start_converged"}
    if optimum["total_g"] > nominal["total_g"]:
        return {"is_optimum": False, "status": "worse_than_nominal",
                "change_vs_nominal_pct": 100.0 * (optimum["total_g"] / nominal["total_g"] - 1.0)}
    return {"is_optimum": True, "status": "optimum",
            "change_vs_nominal_pct": 100.0 * (optimum["total_g"] / nominal["total_g"] - 1.0)}


def _time_cell(job):
    """One grid point of the time-method map (top level: runs in a worker process)."""
    truck, road, v, seeds, duration_s = job
    return time_domain_ride(truck, road, v, seeds, duration_s)


def full_cab_comparison(road: str = "smooth_highway", speed_m_s: "float | None" = None, c_front: "float | None" = None,
                        c_rear: "float | None" = None) -> dict:
    """Fig. 4.17/4.18: baseline rear cab, full cab with the rear suspension replicated, and with optimised damping.

    Returns
    -------
    dict
        Weighted RMS (continuous weighting) of each configuration and its change % vs the
        baseline = 100 (config - baseline) / baseline, negative = better.
    """
    obj = SpectralObjective(road, speed_m_s)
    base = load_truck("baseline_rear_cab")
    full = load_truck("full_cab")
    replicated = full.replace(c_cf=base.c_cr, c_cr=base.c_cr)
    optimised = full.replace(c_cf=c_front or THESIS_OPTIMUM_N_S_PER_M["c_cf"], c_cr=c_rear or THESIS_OPTIMUM_N_S_PER_M["c_cr"])
    rows = {}
    b = obj.evaluate(base)
    for name, tr in (("baseline", base), ("full_cab_replicated", replicated), ("full_cab_nominal", full),
                     ("full_cab_optimised_damping", optimised)):
        v = obj.evaluate(tr)
        rows[name] = {"c_cf": tr.c_cf, "c_cr": tr.c_cr, **v.to_dict(),
                      "change_total_pct": 100 * (v.total_g / b.total_g - 1),
                      "change_longitudinal_pct": 100 * (v.longitudinal_g / b.longitudinal_g - 1)}
    return {"road": obj.psd.name, "speed_m_s": obj.speed_m_s, "configurations": rows, "objective": obj.to_dict()}
