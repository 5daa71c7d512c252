"""Cab mount location optimisation (thesis §4.4, eq. 4.4-4.7, Fig. 4.19-4.26).

Positions convention
--------------------
Mount positions are measured along the tractor frame **from the tractor frame CG,
positive ahead of it** (the thesis' Fig. 4.19 axes): ``front_mount_m = u`` and
``rear_mount_m = -i`` with the thesis symbols of :mod:`ride_opt.params`.  The cab-side
positions move with them so each mount stays vertically under the same cab point:
``q = u - (u0 - q0)`` and ``r = i + (r0 - i0)``.

Rear-suspended cab (§4.4.1)
    The front hinge keeps its rates; the rear spring and damper follow eq. 4.4-4.5,
    ``(q + r)^2 k_cr = (q0 + r0)^2 k_cr0`` (same for ``c_cr``), so the cab's pitch
    stiffness about the hinge, and with it the 1.8 Hz cab mode, stays (to the change of
    the cab's inertia about the moved hinge, ``I_c + m_c q^2``).
Fully suspended cab (§4.4.2)
    Both rates from eq. 4.6-4.7: ``k_cf + k_cr = K0`` and ``q^2 k_cf + r^2 k_cr = Q0``,
    i.e. ``k_cf = (Q0 - r^2 K0) / (q^2 - r^2)``, ``k_cr = (q^2 K0 - Q0) / (q^2 - r^2)``
    (the same for the dampers).  Both are positive only if ``rho = sqrt(Q0/K0)`` lies
    between ``q`` and ``r``; negative solutions are **excluded by constraints**
    ``k, c >= min_rate_fraction x nominal`` (the thesis "ignored" them), and since the
    system is singular at ``q = r`` the feasible set has two branches, ``q < r`` (the
    nominal one) and ``q > r``, each solved separately with ``|q - r| >= 0.05 m``.

Bounds (documented defaults, overridable in ``problems/design/*.toml``)
    front mount in ``[-0.5, x_cg - 0.1]`` m (0.1 m from the frame's front end), rear
    mount in ``[-j, 1.5]`` m (not behind the fifth wheel: the trailer nose is there),
    ``front - rear >= 1.0`` m (a cab needs its mounts apart; eq. 4.4 also blows up
    as ``q + r -> 0``), and cab-side levers ``q, r >= 0.3`` m (one mount ahead of and
    one behind the cab CG, so the cab rests statically on both; without it the
    fully suspended cab's optimum puts both mounts behind the cab CG, q = -0.45 m).
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import scipy.optimize

from ride_opt.design.objective import SpectralObjective, default_speed
from ride_opt.design.space import DesignSpace, GridMap, OptimisationResult, build_space, grid_map, minimise
from ride_opt.errors import ParameterError
from ride_opt.models import beam
from ride_opt.params import TruckParameters, load_truck

BRANCH_GAP_M = 0.05
MIN_RATE_FRACTION = 0.05


def beaming_nodes(truck: TruckParameters) -> "list[float]":
    """Nodes of the tractor frame's first bending mode, m from the tractor CG (positive ahead).

    Zeros of the free-pinned shape (eq. 3.10 corrected, pinned at the fifth wheel) on the
    frame; the rear node is the fifth wheel, the front one near the steer axle.
    """
    lp = truck.x_fifth_wheel
    xs = np.linspace(0.0, truck.L_t, 4001)
    X = beam.free_pinned_shape(xs, lp)
    nodes = []
    for k in np.nonzero(np.sign(X[:-1]) != np.sign(X[1:]))[0]:
        x = scipy.optimize.brentq(lambda s: beam.free_pinned_shape(s, lp), xs[k], xs[k + 1], xtol=1e-12)
        nodes.append(truck.x_cg_tractor - x)
    return sorted(nodes, reverse=True)


@dataclass(frozen=True)
class MountBounds:
    """Bounds of the mount positions (m from the tractor CG, positive ahead) and their minimum spacing."""

    front_m: tuple
    rear_m: tuple
    min_spacing_m: float = 1.0
    min_cab_lever_m: float = 0.3

    def to_dict(self) -> dict:
        return {"front_mount_m": list(self.front_m), "rear_mount_m": list(self.rear_m),
                "min_spacing_m": self.min_spacing_m, "min_cab_lever_m": self.min_cab_lever_m}


def default_bounds(truck: TruckParameters) -> "MountBounds":
    """Default :class:`MountBounds` for ``truck`` (see the module notes)."""
    return MountBounds((-0.5, truck.x_cg_tractor - 0.1), (-truck.j, 1.5), 1.0, 0.3)


def check_bounds(truck: TruckParameters, bounds: "MountBounds") -> "MountBounds":
    """Raise :class:`ParameterError` unless ``bounds`` keep both mounts on the tractor frame."""
    front_max = truck.x_cg_tractor
    rear_min = truck.x_cg_tractor - truck.L_t
    for name, (lo, hi) in (("front_mount_m", bounds.front_m), ("rear_mount_m", bounds.rear_m)):
        if not lo < hi:
            raise ParameterError(f"bounds.{name}", [lo, hi], "lower < upper")
        if lo < rear_min or hi > front_max:
            raise ParameterError(f"bounds.{name}", [lo, hi],
                                 f"positions on the tractor frame, {rear_min:.3f} <= x <= {front_max:.3f} m from the CG")
    if not bounds.min_cab_lever_m >= 0:
        raise ParameterError("bounds.min_cab_lever_m", bounds.min_cab_lever_m, "a lever >= 0 m")
    if not bounds.min_spacing_m > 0:
        raise ParameterError("bounds.min_spacing_m", bounds.min_spacing_m, "a positive spacing in m")
    if bounds.front_m[1] - bounds.rear_m[0] < bounds.min_spacing_m:
        raise ParameterError("bounds.min_spacing_m", bounds.min_spacing_m,
                             "a spacing the bounds can satisfy (front upper - rear lower >= spacing)")
    # cab-side levers q (front mount ahead of the cab CG) and r (rear mount behind it) of _geometry: both
    # grow as the front mount moves forward and the rear mount back, so the bounds allow at most these
    q_max = bounds.front_m[1] - (truck.u - truck.q)
    r_max = (truck.r - truck.i) - bounds.rear_m[0]
    if bounds.min_cab_lever_m > min(q_max, r_max):
        raise ParameterError("bounds.min_cab_lever_m", bounds.min_cab_lever_m,
                             f"a lever the mount bounds allow: at most {min(q_max, r_max):.3f} m (front mount "
                             f"lever up to {q_max:.3f} m at front_mount_m <= {bounds.front_m[1]:g}, rear up to "
                             f"{r_max:.3f} m at rear_mount_m >= {bounds.rear_m[0]:g})")
    return bounds


def _geometry(truck, z):
    off_f = truck.u - truck.q
    off_r = truck.r - truck.i
    u = z[0]
    i = -z[1]
    return u, i, u - off_f, i + off_r


def full_cab_rates(q: Any, r: Any, q0: float, r0: float, front0: float, rear0: float) -> tuple[Any, Any]:
    """Front and rear rates of eq. 4.6-4.7 (stiffness or damping) for cab-side positions ``q``, ``r``.

    Works on floats, arrays and CasADi expressions; singular at ``q = r``.
    """
    total = front0 + rear0
    moment = q0**2 * front0 + r0**2 * rear0
    det = q**2 - r**2
    return (moment - r**2 * total) / det, (q**2 * total - moment) / det


REAR_RATE_RULES = ("eq_4_4", "eq_4_4_inertia")


def rear_cab_space(truck: TruckParameters, bounds: "MountBounds | None" = None, rates: str = "eq_4_4") -> DesignSpace:
    """Design space of §4.4.1: ``z = (front_mount_m, rear_mount_m)``, rear rates by eq. 4.4-4.5.

    Parameters
    ----------
    rates : {"eq_4_4", "eq_4_4_inertia"}
        ``eq_4_4`` (thesis): ``(q + r)^2 k_cr`` and ``(q + r)^2 c_cr`` constant, i.e. the
        cab's pitch stiffness about the hinge is kept, but its inertia about the hinge
        ``I_c + m_c q^2`` changes with ``q``, so the cab mode drifts (measured: 1.84 Hz
        nominal, 1.99 Hz at the IPOPT optimum, 1.1-2.4 Hz over the bounds).  ``eq_4_4_inertia``
        also scales both by ``(I_c + m_c q^2) / (I_c + m_c q0^2)``, which keeps the
        hinge-pitch frequency and damping ratio of the rigid-hinge cab.
    """
    bounds = check_bounds(truck, bounds or default_bounds(truck))
    if rates not in REAR_RATE_RULES:
        raise ParameterError("rates", rates, "one of " + ", ".join(REAR_RATE_RULES))
    z = ca.SX.sym("z", 2)
    u, i, q, r = _geometry(truck, z)
    s0 = (truck.q + truck.r) ** 2
    factor = s0 / (q + r) ** 2
    if rates == "eq_4_4_inertia":
        factor = factor * (truck.I_c + truck.m_c * q**2) / (truck.I_c + truck.m_c * truck.q**2)
    expr = {"u": u, "i": i, "q": q, "r": r,
            "k_cr": truck.k_cr * factor,     # eq. 4.4
            "c_cr": truck.c_cr * factor}     # eq. 4.5
    cons = [("mount_spacing_m", z[0] - z[1], bounds.min_spacing_m, np.inf),
            ("q_m", q, bounds.min_cab_lever_m, np.inf), ("r_m", r, bounds.min_cab_lever_m, np.inf)]
    return build_space(truck, ("front_mount_m", "rear_mount_m"), [bounds.front_m[0], bounds.rear_m[0]],
                       [bounds.front_m[1], bounds.rear_m[1]], expr, z, cons, ("m", "m"),
                       "rear-suspended cab, mounts moved along the frame, eq. 4.4-4.5 rear rates")


def full_cab_space(truck: TruckParameters, bounds: "MountBounds | None" = None, branch: str = "q<r",
                   min_rate_fraction: float = MIN_RATE_FRACTION) -> DesignSpace:
    """Design space of §4.4.2 on one branch (``"q<r"`` or ``"q>r"``) of eq. 4.6-4.7."""
    bounds = check_bounds(truck, bounds or default_bounds(truck))
    if branch not in ("q<r", "q>r"):
        raise ParameterError("branch", branch, "'q<r' or 'q>r'")
    z = ca.SX.sym("z", 2)
    u, i, q, r = _geometry(truck, z)
    k_cf, k_cr = full_cab_rates(q, r, truck.q, truck.r, truck.k_cf, truck.k_cr)
    c_cf, c_cr = full_cab_rates(q, r, truck.q, truck.r, truck.c_cf, truck.c_cr)
    k_min = min_rate_fraction * 0.5 * (truck.k_cf + truck.k_cr)
    c_min = min_rate_fraction * 0.5 * (truck.c_cf + truck.c_cr)
    sign = 1.0 if branch == "q<r" else -1.0
    expr = {"u": u, "i": i, "q": q, "r": r, "k_cf": k_cf, "k_cr": k_cr, "c_cf": c_cf, "c_cr": c_cr}
    cons = [("mount_spacing_m", z[0] - z[1], bounds.min_spacing_m, np.inf),
            ("q_m", q, bounds.min_cab_lever_m, np.inf), ("r_m", r, bounds.min_cab_lever_m, np.inf),
            ("branch_gap_m", sign * (r - q), BRANCH_GAP_M, np.inf),
            ("k_cf_N_per_m", k_cf, k_min, np.inf), ("k_cr_N_per_m", k_cr, k_min, np.inf),
            ("c_cf_N_s_per_m", c_cf, c_min, np.inf), ("c_cr_N_s_per_m", c_cr, c_min, np.inf)]
    return build_space(truck, ("front_mount_m", "rear_mount_m"), [bounds.front_m[0], bounds.rear_m[0]],
                       [bounds.front_m[1], bounds.rear_m[1]], expr, z, cons, ("m", "m"),
                       f"fully suspended cab, branch {branch} of eq. 4.6-4.7 (negative rates excluded)")


def default_starts(space: DesignSpace, baseline_z: "np.ndarray", n: int = 5) -> "list[np.ndarray]":
    """Deterministic multi-start: the baseline and points at 1/4 and 3/4 of the box, made feasible if possible."""
    lo, hi = space.lower, space.upper
    cand = [np.asarray(baseline_z, float)]
    for fx, fy in ((0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75), (0.5, 0.5), (0.9, 0.1), (0.1, 0.1)):
        cand.append(lo + np.array([fx, fy]) * (hi - lo))
    starts = [c for c in cand if space.feasible(c)]
    if len(starts) < n:   # push infeasible candidates inside along the feasible grid points
        pts = feasible_grid_points(space)
        step = max(1, len(pts) // (n + 1))
        starts += pts[step::step]
    return starts[:n]


def feasible_grid_points(space: DesignSpace, n: int = 15) -> "list[np.ndarray]":
    """The points of an ``n x n`` grid of the bounds of ``space`` that meet its constraints."""
    lo, hi = space.lower, space.upper
    return [np.array([a, b]) for a in np.linspace(lo[0], hi[0], n) for b in np.linspace(lo[1], hi[1], n)
            if space.feasible(np.array([a, b]))]


def mount_spaces(truck: TruckParameters, cab: str, bounds: "MountBounds", rates: str = "eq_4_4") -> "list[DesignSpace]":
    """The design space(s) of ``cab``: one for the rear cab, the two branches of eq. 4.6-4.7 for the full cab.

    Raises :class:`ParameterError` (field ``bounds``) when no point of a 15 x 15 grid of the bounds is
    feasible on any of them, before any optimisation.
    """
    if cab == "rear":
        spaces = [rear_cab_space(truck, bounds, rates)]
    else:
        spaces = [full_cab_space(truck, bounds, "q<r"), full_cab_space(truck, bounds, "q>r")]
    if not any(feasible_grid_points(sp) for sp in spaces):
        raise ParameterError("bounds", bounds.to_dict(), "bounds with a feasible design: no point of a 15 x 15 "
                             "grid of the bounds meets the spacing, lever" + (" and positive-rate (eq. 4.6-4.7)"
                                                                               if cab == "full" else "")
                             + " constraints")
    return spaces


@dataclass
class MountStudy:
    """Result of a cab-mount study (§4.4): baseline, optimum, grid map and multi-start record.

    Attributes
    ----------
    cab : {"rear", "full"}
    baseline, optimum : dict
        ``front_mount_m``, ``rear_mount_m`` (m from the tractor CG, positive ahead),
        ``total_g``, ``vertical_g``, ``longitudinal_g`` (continuous weighting) and
        ``total_bands_g`` (band method, eq. 3.17) plus the cab rates.
    change_pct : dict
        ``total``, ``longitudinal``, ``vertical``, ``total_bands``: change % of the optimum
        vs the baseline = 100 (optimum - baseline) / baseline, negative = better.
    beaming_nodes_m : list
    grid : GridMap or None
    optimisation : OptimisationResult
    band_energy : dict
        Weighted mean square per band (1-2.5 Hz, 5-10 Hz), before and after.
    """

    cab: str
    baseline: dict
    optimum: dict
    change_pct: dict
    beaming_nodes_m: list
    optimisation: OptimisationResult
    grid: GridMap | None = None
    band_energy: dict = field(default_factory=dict)
    time_domain: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0
    optimum_truck: TruckParameters = None  # type: ignore[assignment]
    baseline_truck: TruckParameters = None  # type: ignore[assignment]

    def to_dict(self, grid_values: bool = False) -> dict:
        out = {"cab": self.cab, "baseline": self.baseline, "optimum": self.optimum,
               "change_pct": self.change_pct,
               "change_sign": "change % = 100 (optimum - baseline) / baseline, negative = better",
               "optimisation_status": self.optimisation.status_text(),
               "beaming_nodes_m": self.beaming_nodes_m,
               "position_convention": "m along the tractor frame from its CG, positive ahead of the CG",
               "wall_s": self.wall_s, "optimisation": self.optimisation.to_dict(),
               "band_energy": self.band_energy, "time_domain": self.time_domain, "parameters": self.parameters}
        if self.grid is not None:
            out["grid"] = self.grid.to_dict(values=grid_values)
            g = self.grid.best
            dz = self.grid.spacing
            out["grid_check"] = {"grid_best": g, "within_spacing": bool(
                abs(g["z"][0] - self.optimum["front_mount_m"]) <= dz[0] + 1e-9
                and abs(g["z"][1] - self.optimum["rear_mount_m"]) <= dz[1] + 1e-9),
                "objective_diff_pct": 100.0 * (self.optimum["total_g"] / g["total_g"] - 1.0)}
        return out


def _describe(truck, objective, z=None):
    from ride_opt.analysis.frequency import ride_frequency_domain

    v = objective.evaluate(truck)
    bands = ride_frequency_domain(truck, objective.psd, objective.speed_m_s, f_hz=None, weighting_method="bands")
    out = {"front_mount_m": float(truck.u), "rear_mount_m": float(-truck.i), "q_m": truck.q, "r_m": truck.r,
           "total_g": v.total_g, "vertical_g": v.vertical_g, "longitudinal_g": v.longitudinal_g,
           "total_bands_g": bands.weighted_rms_g["total"], "vertical_bands_g": bands.weighted_rms_g["vertical"],
           "longitudinal_bands_g": bands.weighted_rms_g["longitudinal"],
           "k_cf": truck.k_cf, "k_cr": truck.k_cr, "c_cf": truck.c_cf, "c_cr": truck.c_cr,
           "comfort_class": bands.comfort_class}
    return out


def _pct(new, old):
    return 100.0 * (new / old - 1.0)


def optimize_mounts(cab: str = "rear", truck: "TruckParameters | None" = None, road: str = "smooth_highway",
                    speed_m_s: "float | None" = None, bounds: "MountBounds | None" = None, grid: "int | None" = None,
                    starts: "list | None" = None, n_starts: int = 5, objective: "SpectralObjective | None" = None,
                    time_domain_seeds: Sequence[int] = (), time_domain_duration_s: float = 120.0,
                    rates: str = "eq_4_4") -> "MountStudy":
    """Optimise the cab mount positions (thesis §4.4) by IPOPT with exact gradients, optionally with a grid map.

    Parameters
    ----------
    cab : {"rear", "full"}
        Rear-suspended (§4.4.1, default truck ``baseline_rear_cab``) or fully suspended
        cab (§4.4.2, default truck ``full_cab``).
    truck : TruckParameters, optional
        The nominal configuration (its mounts are the baseline).
    road : str
        Objective road (frequency domain; thesis: smooth highway at 60 mph).
    speed_m_s : float, optional
    bounds : MountBounds, optional
    grid : int, optional
        ``n`` for an ``n x n`` grid map of the objective (Fig. 4.19/4.23).
    starts : sequence, optional
        Multi-start points; default :func:`default_starts` (per branch for the full cab).
    rates : {"eq_4_4", "eq_4_4_inertia"}
        Rear-cab rate rule (see :func:`rear_cab_space`).
    time_domain_seeds : sequence of int
        If given, verify baseline and optimum by :func:`ride_opt.design.timedomain.time_domain_ride`.

    Returns
    -------
    MountStudy
    """
    t0 = time.perf_counter()
    if cab not in ("rear", "full"):
        raise ParameterError("cab", cab, "'rear' or 'full'")
    truck = truck or load_truck("baseline_rear_cab" if cab == "rear" else "full_cab")
    objective = objective or SpectralObjective(road, speed_m_s)
    bounds = bounds or default_bounds(truck)
    z_base = np.array([truck.u, -truck.i])
    spaces = mount_spaces(truck, cab, bounds, rates)
    results = []
    starts_of = [starts if starts is not None else default_starts(sp, z_base, n_starts) for sp in spaces]
    spaces = [sp for sp, st in zip(spaces, starts_of) if len(st)]   # a branch without a feasible point is dropped
    for sp, st in zip(spaces, [st for st in starts_of if len(st)]):
        st = [s for s in st if sp.feasible(s)] or st
        results.append(minimise(sp, objective, st))
    # the best branch among those with a converged start (all branches only if none converged)
    pool = [k for k, r in enumerate(results) if r.converged] or list(range(len(results)))
    best_idx = min(pool, key=lambda k: results[k].total_g)
    best = results[best_idx]
    if len(results) > 1:   # keep every start in the record
        for k, r in enumerate(results):
            if k != best_idx:
                best.starts.extend(r.starts)
                best.n_evaluations += r.n_evaluations
                best.n_gradients += r.n_gradients
                best.wall_s += r.wall_s
                best.n_converged += r.n_converged
    opt_truck = best.space.truck(best.z)
    gm = None
    if grid:
        gm = grid_map(spaces[0], objective, int(grid)) if len(spaces) == 1 else _merge_grids(
            [grid_map(sp, objective, int(grid)) for sp in spaces])
    base = _describe(truck, objective)
    opt = _describe(opt_truck, objective)
    imp = {"total": _pct(opt["total_g"], base["total_g"]), "longitudinal": _pct(opt["longitudinal_g"], base["longitudinal_g"]),
           "vertical": _pct(opt["vertical_g"], base["vertical_g"]),
           "total_bands": _pct(opt["total_bands_g"], base["total_bands_g"])}
    band = {"baseline": objective.band_breakdown(truck), "optimum": objective.band_breakdown(opt_truck)}
    td = {}
    if time_domain_seeds:
        from ride_opt.design.timedomain import time_domain_ride

        tb = time_domain_ride(truck, objective.psd.name, objective.speed_m_s, time_domain_seeds, time_domain_duration_s)
        to = time_domain_ride(opt_truck, objective.psd.name, objective.speed_m_s, time_domain_seeds, time_domain_duration_s)
        td = {"baseline": tb.to_dict(), "optimum": to.to_dict(),
              "change_pct": {"total": _pct(to.total_g, tb.total_g),
                                  "longitudinal": _pct(to.longitudinal_g, tb.longitudinal_g)}}
    params = {"truck": truck.to_dict(), "road": objective.psd.to_dict(), "speed_m_s": objective.speed_m_s,
              "bounds": bounds.to_dict(), "objective": objective.to_dict(),
              "spaces": [sp.to_dict() for sp in spaces],
              "rates": f"eq. 4.4-4.5 (rear rates, rule {rates})" if cab == "rear" else
              f"eq. 4.6-4.7, negative solutions excluded (rates >= {MIN_RATE_FRACTION:g} x nominal mean, |q-r| >= {BRANCH_GAP_M} m)"}
    return MountStudy(cab, base, opt, imp, beaming_nodes(truck), best, gm, band, td, params,
                      time.perf_counter() - t0, opt_truck, truck)


def _merge_grids(maps):
    """Union of grid maps over the same grid (different feasible branches)."""
    first = maps[0]
    tot, ver, lon = first.total_g.copy(), first.vertical_g.copy(), first.longitudinal_g.copy()
    for m in maps[1:]:
        sel = np.isnan(tot) & ~np.isnan(m.total_g)
        tot[sel], ver[sel], lon[sel] = m.total_g[sel], m.vertical_g[sel], m.longitudinal_g[sel]
    first.total_g, first.vertical_g, first.longitudinal_g = tot, ver, lon
    first.wall_s = sum(m.wall_s for m in maps)
    return first


def mounts_truck(truck: TruckParameters, front_mount_m: float, rear_mount_m: float, cab: str = "rear",
                 rates: str = "eq_4_4") -> TruckParameters:
    """The truck with its mounts moved (eq. 4.4-4.5 for ``cab="rear"``, eq. 4.6-4.7 for ``"full"``)."""
    if cab == "rear":
        sp = rear_cab_space(truck, MountBounds((truck.x_cg_tractor - truck.L_t, truck.x_cg_tractor),
                                               (truck.x_cg_tractor - truck.L_t, truck.x_cg_tractor), 1e-6, 0.0),
                            rates)
    else:
        q = front_mount_m - (truck.u - truck.q)
        r = -rear_mount_m + (truck.r - truck.i)
        sp = full_cab_space(truck, MountBounds((truck.x_cg_tractor - truck.L_t, truck.x_cg_tractor),
                                               (truck.x_cg_tractor - truck.L_t, truck.x_cg_tractor), 1e-6, 0.0),
                            "q<r" if q < r else "q>r")
    return sp.truck([front_mount_m, rear_mount_m])


def speed_for(road: str) -> float:
    return default_speed(road)
