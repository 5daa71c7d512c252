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

from dataclasses import dataclass

import numpy as np

from ride_opt.analysis.reference import TABLE_3_5_MATLAB
from ride_opt import validation as val
from ride_opt.params import TruckParameters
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

    def comparison(self, reference=TABLE_3_5_MATLAB):
        names = ["axle_1", "axle_2", "axle_3", "axle_4", "axle_5", "fifth_wheel"]
        ours = list(self.axle_loads_N) + [self.fifth_wheel_N]
        return [{"location": n, "thesis_N": r, "value_N": v, "diff_pct": 100 * (v / r - 1)}
                for n, r, v in zip(names, reference, ours)]

    def to_dict(self):
        return {"axle_loads_N": list(self.axle_loads_N), "fifth_wheel_N": self.fifth_wheel_N,
                "frame_deflection": dict(self.frame_deflection)}

    _headline = ("axle_loads_N", "fifth_wheel_N")

    def text(self):
        """The table of ``ride-opt static-loads``: ours against Table 3.5 (Matlab column)."""
        lines = [f"{'location':12s} {'Table 3.5 Matlab N':>18s} {'ours N':>10s} {'diff %':>7s}"]
        for r in self.comparison():
            lines.append(f"{r['location']:12s} {r['thesis_N']:18.1f} {r['value_N']:10.1f} {r['diff_pct']:7.3f}")
        return "\n".join(lines)


def static_loads(params: TruckParameters, payload_behind_hitch_m=2.29, gravity=GRAVITY):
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
