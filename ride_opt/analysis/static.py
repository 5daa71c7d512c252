"""Static axle loads (thesis §3.4.1, app. G eq. G.1-G.10, Table 3.5).

The tractor and trailer frames are rigid here (frame deflection is neglected, §3.4.1);
each axle is a suspension spring ``k_i`` in series with its tyre ``kt_i``, and the
fifth wheel a spring ``k_fw``.  Ten linear equations in ten unknowns (frame heave and
pitch of tractor and trailer, five axle loads, the fifth-wheel load).

The printed equations carry sign and term typos; the system solved here is
derived from the free-body diagrams and differs from the print in:

* G.2: ``+ j f_FW`` and ``+ h m_e`` (engine ahead of the CG by h);
* G.3: ``f4 + f5 + f_FW`` (the print has f_z3);
* G.4: the load term ``- (l - 2.29) m_load`` (payload 2.29 m behind the hitch, Fig. G.17);
* G.7: ``- d k3 theta_t``;
* G.8: ``theta_t`` in the j-term, and ``+ l k_v theta_tr``: the fifth wheel lies *ahead* of
  the trailer CG, so its point moves opposite to the trailer axles' under pitch (the
  printed ``- l k_v theta_tr`` gives loads 25 % off Table 3.5).

Positions: the cab CG is ``w`` ahead of the tractor CG, the seat ``w - s``, the engine ``h``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ride_opt import validation as val
from ride_opt.analysis.reference import TABLE_3_5_MATLAB
from ride_opt.params import (
    PAYLOAD_RANGE_KG,
    THESIS_PAYLOAD_BEHIND_HITCH_M,
    THESIS_PAYLOAD_KG,
    Payload,
    TruckParameters,
    block_payload,
    with_payload,
)
from ride_opt.result_base import ResultMixin

GRAVITY = 9.81  # m/s^2; Table 3.5's loads sum to the weights with g = 9.81


@dataclass(frozen=True, repr=False)
class StaticLoads(ResultMixin):
    """Static loads and frame deflections.

    Attributes
    ----------
    axle_loads_N : tuple of float
        Tyre loads of axles 1-5, N.
    fifth_wheel_N : float
        Load transmitted by the fifth wheel, N.
    frame_deflection : dict
        ``z_t, theta_t, z_tr, theta_tr`` (m, rad) in the sign convention of app. G.
    """

    axle_loads_N: tuple
    fifth_wheel_N: float
    frame_deflection: dict

    def comparison(self, reference: tuple[float, float, float, float, float, float] = TABLE_3_5_MATLAB) -> list[Any]:
        names = ["axle_1", "axle_2", "axle_3", "axle_4", "axle_5", "fifth_wheel"]
        ours = list(self.axle_loads_N) + [self.fifth_wheel_N]
        return [{"location": n, "thesis_N": r, "value_N": v, "diff_pct": 100 * (v / r - 1)}
                for n, r, v in zip(names, reference, ours)]

    def to_dict(self) -> dict[str, Any]:
        return {"axle_loads_N": list(self.axle_loads_N), "fifth_wheel_N": self.fifth_wheel_N,
                "frame_deflection": dict(self.frame_deflection)}

    _headline = ("axle_loads_N", "fifth_wheel_N")

    def text(self):
        """The table of ``ride-opt static-loads``: ours against Table 3.5 (Matlab column)."""
        lines = [f"{'location':12s} {'Table 3.5 Matlab N':>18s} {'ours N':>10s} {'diff %':>7s}"]
        for r in self.comparison():
            lines.append(f"{r['location']:12s} {r['thesis_N']:18.1f} {r['value_N']:10.1f} {r['diff_pct']:7.3f}")
        return "\n".join(lines)


def static_loads(params: TruckParameters, payload_behind_hitch_m: float = 2.29,
                 gravity: float = GRAVITY) -> StaticLoads:
    """Solve eq. G.1-G.10 (typos fixed, see module docstring).

    Parameters
    ----------
    params : TruckParameters
    payload_behind_hitch_m : float
        Payload CG behind the fifth wheel, m (TruckSim payload, Fig. G.17: 2290 mm).
    gravity : float
        m/s^2.

    Returns
    -------
    StaticLoads
    """
    P = params
    xl = val.non_negative("payload_behind_hitch_m", payload_behind_hitch_m, "m")
    g = val.positive("gravity", gravity, "m/s^2")
    Z, T, ZR, TR, F1, F2, F3, F4, F5, FW = range(10)
    A = np.zeros((10, 10))
    rhs = np.zeros(10)
    # G.1 forces on the tractor (incl. unsprung masses, cab, seat, engine)
    A[0, [F1, F2, F3]] = 1.0
    A[0, FW] = -1.0
    rhs[0] = (P.m_t + P.m_1 + P.m_2 + P.m_3 + P.m_s + P.m_c + P.m_e) * g
    # G.2 moments about the tractor CG (ahead positive)
    A[1, F1], A[1, F2], A[1, F3], A[1, FW] = P.a, -P.b, -P.d, P.j
    rhs[1] = (P.a * P.m_1 - P.b * P.m_2 - P.d * P.m_3 + (P.w - P.s) * P.m_s + P.w * P.m_c + P.h * P.m_e) * g
    # G.3 forces on the trailer
    A[2, [F4, F5, FW]] = 1.0
    rhs[2] = (P.m_tr + P.m_4 + P.m_5 + P.m_load) * g
    # G.4 moments about the trailer CG (behind positive)
    A[3, F4], A[3, F5], A[3, FW] = P.e, P.f, -P.l
    rhs[3] = (P.e * P.m_4 + P.f * P.m_5 - (P.l - xl) * P.m_load) * g
    # G.5-G.7, G.9-G.10: axle spring in series with the tyre
    for row, F, k, kt, m, zcol, tcol, arm in (
        (4, F1, P.k_1, P.kt_1, P.m_1, Z, T, -P.a),
        (5, F2, P.k_2, P.kt_2, P.m_2, Z, T, P.b),
        (6, F3, P.k_3, P.kt_3, P.m_3, Z, T, P.d),
        (8, F4, P.k_4, P.kt_4, P.m_4, ZR, TR, P.e),
        (9, F5, P.k_5, P.kt_5, P.m_5, ZR, TR, P.f),
    ):
        A[row, F] = 1.0 + k / kt
        A[row, zcol] = -k
        A[row, tcol] = -arm * k
        rhs[row] = m * g
    # G.8 fifth-wheel spring
    A[7, FW] = 1.0
    A[7, Z], A[7, T], A[7, ZR], A[7, TR] = P.k_fw, P.j * P.k_fw, -P.k_fw, P.l * P.k_fw
    x = np.linalg.solve(A, rhs)
    return StaticLoads(
        axle_loads_N=tuple(float(v) for v in x[F1:F5 + 1]),
        fifth_wheel_N=float(x[FW]),
        frame_deflection={"z_t": float(x[Z]), "theta_t": float(x[T]), "z_tr": float(x[ZR]), "theta_tr": float(x[TR])},
    )


# ---------------------------------------------------------------------------- legal axle limits
_LB_N = 0.45359237 * GRAVITY   # N per pound-force at the g of this module


@dataclass(frozen=True)
class AxleLimits:
    """Axle-group weight limits, lb (US federal, 23 CFR 658.17; steer: typical rating, not a federal limit).

    Attributes
    ----------
    single_lb : float
        Any single axle, 20,000 lb (23 CFR 658.17(c)): the legal limit of the steer axle (axle 1).
    steer_rating_lb : float
        12,000 lb, the usual steer-axle (front-tyre) rating of a class-8 tractor: reported
        (``over_rating``), not enforced, because it is a rating, not a federal limit, and the thesis
        tractor exceeds it unladen (12,298 lb on axle 1: its 2,030 kg engine sits 1.4 m ahead of the CG).
    tandem_lb : float
        A tandem group (drive axles 2-3, trailer axles 4-5), 34,000 lb (23 CFR 658.17(d)).
    gross_lb : float
        Gross vehicle weight, 80,000 lb (23 CFR 658.17(b)).
    """

    single_lb: float = 20000.0
    steer_rating_lb: float = 12000.0
    tandem_lb: float = 34000.0
    gross_lb: float = 80000.0
    source: str = "23 CFR 658.17 (b) gross 80,000 lb, (c) single axle 20,000 lb, (d) tandem 34,000 lb; steer 12,000 lb typical rating (reported, not enforced)"


US_FEDERAL_LIMITS = AxleLimits()


@dataclass(frozen=True)
class AxleCheck:
    """Static axle-group loads against legal limits (:func:`check_axle_limits`).

    Attributes
    ----------
    groups : tuple of dict
        ``{"group", "axles", "load_lb", "limit_lb", "margin_lb", "ok"}`` for the steer axle, the drive
        tandem, the trailer tandem and the gross weight (loads from eq. G.1-G.10).
    """

    groups: tuple
    limits: AxleLimits

    @property
    def ok(self) -> bool:
        """Whether every group is within its limit."""
        return all(g["ok"] for g in self.groups)

    @property
    def exceeded(self) -> list:
        """The groups over their limit."""
        return [g for g in self.groups if not g["ok"]]

    def message(self) -> str:
        """One line naming each group over its limit (empty when all are within)."""
        return "; ".join(f"{g['group']} {g['load_lb']:,.0f} lb > {g['limit_lb']:,.0f} lb" for g in self.exceeded)

    def to_dict(self) -> dict:
        """Groups, overall verdict and the source of the limits."""
        return {"ok": self.ok, "groups": [dict(g) for g in self.groups], "source": self.limits.source}


def check_axle_limits(params: TruckParameters, limits: AxleLimits = US_FEDERAL_LIMITS,
                      payload_behind_hitch_m: float = 2.29) -> AxleCheck:
    """Static axle-group loads of ``params`` (eq. G.1-G.10) against ``limits``.

    Parameters
    ----------
    params : TruckParameters
        E.g. :func:`ride_opt.params.with_payload` of a truck and a payload (its ``m_load`` is then 0).
    limits : AxleLimits
        Default US federal (23 CFR 658.17).
    payload_behind_hitch_m : float
        Where a remaining ``m_load`` sits (see :func:`static_loads`).

    Returns
    -------
    AxleCheck
    """
    sl = static_loads(params, payload_behind_hitch_m)
    f = [v / _LB_N for v in sl.axle_loads_N]
    rows = (("steer axle", (1,), f[0], limits.single_lb),
            ("drive tandem", (2, 3), f[1] + f[2], limits.tandem_lb),
            ("trailer tandem", (4, 5), f[3] + f[4], limits.tandem_lb),
            ("gross", (1, 2, 3, 4, 5), sum(f), limits.gross_lb))
    groups = tuple({"group": g, "axles": list(ax), "load_lb": float(load), "limit_lb": float(lim),
                    "margin_lb": float(lim - load), "ok": bool(load <= lim + 1e-6)} for g, ax, load, lim in rows)
    groups[0]["steer_rating_lb"] = float(limits.steer_rating_lb)
    groups[0]["over_rating"] = bool(f[0] > limits.steer_rating_lb)
    return AxleCheck(groups, limits)


# ---------------------------------------------------------------------------- payload presets
def legal_full_payload_kg(truck: TruckParameters, cg_behind_hitch_m: float = THESIS_PAYLOAD_BEHIND_HITCH_M) -> float:
    """The heaviest payload (a :func:`block_payload` at ``cg_behind_hitch_m``) within every US federal limit, kg.

    The static axle loads (eq. G.1-G.10) are linear in the payload mass at a fixed CG, so each limit of
    :func:`ride_opt.analysis.static.check_axle_limits` (80,000 lb gross, 34,000 lb per tandem,
    20,000 lb single axle; 23 CFR 658.17) gives its largest mass in closed form from the loads at 0 and
    at 10 t; the smallest is returned.  For the thesis trucks (tare 22,685 kg = 50,011 lb, Table A.2, with
    a heavy 10,800 kg trailer) at 2.29 m the trailer tandem binds first: 12,701 kg (28,002 lb), gross
    78,013 lb.  (A typical 53-ft dry-van combination has a tare near 34,000-35,000 lb and some 45,000 lb
    of legal payload; the tare here is the thesis'.)

    Parameters
    ----------
    truck : TruckParameters
    cg_behind_hitch_m : float
        Payload CG behind the hitch, m.

    Returns
    -------
    float
    """
    m1 = 10000.0
    g0 = check_axle_limits(with_payload(truck, block_payload(0.0, cg_behind_hitch_m))).groups
    g1 = check_axle_limits(with_payload(truck, block_payload(m1, cg_behind_hitch_m))).groups
    best = PAYLOAD_RANGE_KG[1]
    for a, b in zip(g0, g1):
        slope = (b["load_lb"] - a["load_lb"]) / m1
        if a["load_lb"] > a["limit_lb"]:
            return 0.0
        if slope > 0:
            best = min(best, (a["limit_lb"] - a["load_lb"]) / slope)
    return float(best)


PAYLOAD_PRESETS = ("empty", "half", "full", "thesis")
"""``empty`` 0 kg; ``full`` the heaviest legal payload (:func:`legal_full_payload_kg`, 12,701 kg for the
thesis trucks, trailer tandem at its 34,000 lb); ``half`` half of it.  All three sit where the thesis puts its load, CG 2.29 m behind the
hitch (Fig. G.17), spread over the 4.58 m from the hitch (pitch inertia ``m 4.58^2 / 12``): on the thesis
trailer, whose tandem is only 0.46-1.83 m behind its CG (Table A.1), a load spread over the whole deck
(CG at ``L_tr / 2``) puts 36,800 lb on the trailer tandem already at half payload (limit 34,000 lb), the
load forward at 2.29 m keeps the tandems nearly balanced.  ``thesis``: the thesis' 11,367 kg
point mass 2.29 m behind the hitch, zero inertia (Fig. G.17; Table A.2's ``m_l``)."""


def payload_preset(name: str, truck: TruckParameters) -> Payload:
    """The :class:`Payload` of preset ``name`` (:data:`PAYLOAD_PRESETS`) for ``truck``.

    Parameters
    ----------
    name : {"empty", "half", "full", "thesis"}
    truck : TruckParameters
        Sets the tare (legal payload, :func:`legal_full_payload_kg`).

    Returns
    -------
    Payload
    """
    val.one_of("payload", name, PAYLOAD_PRESETS)
    if name == "thesis":
        return Payload(THESIS_PAYLOAD_KG, THESIS_PAYLOAD_BEHIND_HITCH_M, 0.0, "thesis")
    full = legal_full_payload_kg(truck)
    return block_payload({"empty": 0.0, "half": 0.5 * full, "full": full}[name], name=name)
