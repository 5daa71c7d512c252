"""Co-design beyond the thesis: cab mounts, cab damping and seat damping in one IPOPT problem.

Rear-suspended cab, design variables ``z = (front_mount_m, rear_mount_m, c_cr, c_s)``:
mount positions as in §4.4.1 (rear spring by eq. 4.4, so the cab's pitch stiffness about
the hinge is kept), the rear cab damper ``c_cr`` and the passive seat damper ``c_s`` free
(seat spring ``k_s`` fixed).  Objective: total weighted RMS (eq. 3.18) on the smooth
highway at 60 mph, frequency domain, exact adjoint gradients.  Constraint: the RMS seat
stroke may not exceed the baseline's (otherwise a softer seat damper trades stroke,
and bump-stop contacts on rough roads, for acceleration).

*Sequential* design: first the mounts (eq. 4.4-4.5 rates, :func:`optimize_mounts`), then
``(c_cr, c_s)`` at those mounts.  *Joint* design: all four at once, started from the
sequential result and from the baseline.  The joint optimum can only be as good or better.
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ride_opt.design.mounts import MountBounds, check_bounds, default_bounds, optimize_mounts
from ride_opt.design.objective import SpectralObjective
from ride_opt.design.space import DesignSpace, build_space, minimise
from ride_opt.params import TruckParameters, load_truck

if TYPE_CHECKING:
    from ride_opt.design.space import RideConstraint

C_CR_RANGE = (1000.0, 40000.0)
C_S_RANGE = (200.0, 3000.0)


def codesign_space(truck: TruckParameters, bounds: "MountBounds | None" = None,
                   fix_mounts: "Sequence[float] | None" = None) -> DesignSpace:
    """Design space ``(front, rear, c_cr, c_s)``; ``fix_mounts=(front, rear)`` pins the mounts (sequential step 2)."""
    bounds = check_bounds(truck, bounds or default_bounds(truck))
    z = ca.SX.sym("z", 4)
    off_f, off_r = truck.u - truck.q, truck.r - truck.i
    q = z[0] - off_f
    r = -z[1] + off_r
    expr = {"u": z[0], "i": -z[1], "q": q, "r": r,
            "k_cr": truck.k_cr * (truck.q + truck.r) ** 2 / (q + r) ** 2,   # eq. 4.4
            "c_cr": z[2], "c_s": z[3]}
    lo = [bounds.front_m[0], bounds.rear_m[0], C_CR_RANGE[0], C_S_RANGE[0]]
    hi = [bounds.front_m[1], bounds.rear_m[1], C_CR_RANGE[1], C_S_RANGE[1]]
    if fix_mounts is not None:
        lo[0] = hi[0] = float(fix_mounts[0])
        lo[1] = hi[1] = float(fix_mounts[1])
        hi[0] += 1e-9
        hi[1] += 1e-9
    cons = [("mount_spacing_m", z[0] - z[1], bounds.min_spacing_m, np.inf),
            ("q_m", q, bounds.min_cab_lever_m, np.inf), ("r_m", r, bounds.min_cab_lever_m, np.inf)]
    return build_space(truck, ("front_mount_m", "rear_mount_m", "c_cr", "c_s"), lo, hi, expr, z, cons,
                       ("m", "m", "N s/m", "N s/m"), "co-design: mounts (eq. 4.4 spring), rear cab damper, seat damper",
                       scale=[1.0, 1.0, 1e4, 1e3])


@dataclass
class CodesignResult:
    """Sequential vs joint design (``z``, ride and stroke of each)."""

    baseline: dict
    sequential: dict
    joint: dict
    stroke_limit_m: float
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return {"baseline": self.baseline, "sequential": self.sequential, "joint": self.joint,
                "stroke_limit_m": self.stroke_limit_m, "parameters": self.parameters, "wall_s": self.wall_s}


def _summary(space, objective, z, base_total):
    v = objective.evaluate(space.p(z))
    return {**dict(zip(space.names, map(float, z))), **v.to_dict(),
            "change_pct": 100.0 * (v.total_g / base_total - 1.0)}


def codesign(truck: "TruckParameters | None" = None, road: str = "smooth_highway", n_starts: int = 3) -> "CodesignResult":
    """Joint optimisation of mounts, rear cab damping and seat damping against the sequential design.

    Returns
    -------
    CodesignResult
    """
    t0 = time.perf_counter()
    truck = truck or load_truck("baseline_rear_cab")
    obj = SpectralObjective(road)
    b = obj.evaluate(truck)
    limit = b.rms_seat_stroke_m
    stroke: "list[RideConstraint]" = [("rms_seat_stroke_m", lambda z, ms: ca.sqrt(ms[2]), 0.0, limit)]
    z_base = np.array([truck.u, -truck.i, truck.c_cr, truck.c_s])
    mounts = optimize_mounts("rear", truck, objective=obj, n_starts=n_starts)
    zm = [mounts.optimum["front_mount_m"], mounts.optimum["rear_mount_m"]]
    sp_seq = codesign_space(truck, fix_mounts=zm)
    seq = minimise(sp_seq, obj, [np.array([*zm, mounts.optimum["c_cr"], truck.c_s])], extra_constraints=stroke)
    sp = codesign_space(truck)
    joint = minimise(sp, obj, [seq.z, z_base, np.array([1.6, -2.0, 8000.0, 1000.0])][:max(n_starts, 2)],
                     extra_constraints=stroke)
    base_row = {**dict(zip(sp.names, map(float, z_base))), **b.to_dict(), "change_pct": 0.0}
    return CodesignResult(base_row, _summary(sp, obj, seq.z, b.total_g), _summary(sp, obj, joint.z, b.total_g), limit,
                          {"truck": truck.to_dict(), "objective": obj.to_dict(), "space": sp.to_dict(),
                           "constraint": "RMS seat stroke <= baseline", "mounts_step": mounts.optimum,
                           "joint_starts": [s.to_dict() for s in joint.starts]},
                          time.perf_counter() - t0)
