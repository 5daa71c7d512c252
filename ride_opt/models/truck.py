"""The 15-d.o.f. tractor semi-trailer vertical ride model (thesis ch. 3, app. A, B) in CasADi.

Degrees of freedom (Table 3.1 order), measured from static equilibrium, heave up
positive, pitch nose-down positive (as Table A.7)::

    0 z_s  seat          5 theta_t tractor frame pitch   10-14 z_1 .. z_5 axles
    1 z_c  cab           6 q_t     tractor beaming
    2 theta_c cab pitch  7 z_tr    trailer
    3 z_e  engine        8 theta_tr trailer pitch
    4 z_t  tractor frame 9 q_tr    trailer beaming

A point a distance ``x`` *ahead* of a body's CG moves ``z - x theta``; a point on a
frame at ``xi`` from its front end moves ``z - (x_cg - xi) theta + X(xi) q`` (eq. B.9,
B.21).  The equations are derived from the energies of app. B rather than copied
(several printed equations carry sign typos): every spring/damper pair is a
*connection* between two points, contributing ``k g g^T`` to K and ``c g g^T`` to C,
where ``g`` is the gradient of its deflection with respect to the 15 coordinates.  The
frames' mass matrices follow eq. B.9/B.21 with uniform mass per length (B.6, B.18) for the
beaming terms; their rigid-body heave-pitch coupling is zero by default (``model.tractor_inertia
= "about_cg"``: ``m_t``, ``I_t`` about the frame CG, B.37-B.38) or the literal uniform-mass
integral of B.12 (``"uniform_frame"``), see :func:`frame_first_moment`.

Everything is a CasADi function of the parameter vector ``p`` (see
:mod:`ride_opt.params`), so gradients with respect to mount positions, spring and
damper rates, frame EIs and tyre stiffnesses are exact.

Inputs: road displacement and velocity at the five tyres, ``u = [z_r1..z_r5, zdot_r1..zdot_r5]``.
First-order form ``x = [q, qdot]`` (30 states): ``xdot = A x + B u``.

Outputs (:data:`OUTPUT_NAMES`): seat vertical acceleration, seat fore-aft acceleration
(seat height ``ds`` above the cab CG times cab pitch acceleration, eq. 3.18's channels), seat
stroke, front and rear cab strokes, the five dynamic tyre forces, the seat-mount
acceleration (the base acceleration the seat controller sees) and the seat stroke rate.
"""

from __future__ import annotations

from functools import lru_cache
from types import SimpleNamespace
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt.models import beam
from ride_opt.params import PARAMETER_NAMES, TruckParameters

DOF_NAMES = ("z_s", "z_c", "theta_c", "z_e", "z_t", "theta_t", "q_t", "z_tr", "theta_tr", "q_tr",
             "z_1", "z_2", "z_3", "z_4", "z_5")
N_DOF = 15
N_STATES = 30
N_INPUTS = 10
OUTPUT_NAMES = ("seat_accel", "seat_fore_aft_accel", "seat_stroke", "cab_front_stroke", "cab_rear_stroke",
                "tyre_force_1", "tyre_force_2", "tyre_force_3", "tyre_force_4", "tyre_force_5",
                "seat_mount_accel", "seat_stroke_rate")
IDX = {name: k for k, name in enumerate(DOF_NAMES)}
OUT = {name: k for k, name in enumerate(OUTPUT_NAMES)}


def _symbols(p):
    return SimpleNamespace(**{name: p[k] for k, name in enumerate(PARAMETER_NAMES)})


def _unit(k):
    g = ca.SX.zeros(N_DOF)
    g[k] = 1
    return g


def _tractor_shape(P):
    l_pin = P.b_a1 + P.a + P.j
    return (lambda x: beam.free_pinned_shape(x, l_pin), lambda x: beam.free_pinned_shape(x, l_pin, 2))


def _trailer_shape(P):
    return (lambda x: beam.pinned_free_shape(x, P.L_tr), lambda x: beam.pinned_free_shape(x, P.L_tr, 2))


def tractor_point(P: Any, ahead_of_cg: ca.SX) -> ca.SX:
    """Gradient row of the vertical displacement of a tractor-frame point ``ahead_of_cg`` metres ahead of its CG."""
    X, _ = _tractor_shape(P)
    xi = P.b_a1 + P.a - ahead_of_cg
    return _unit(IDX["z_t"]) - ahead_of_cg * _unit(IDX["theta_t"]) + X(xi) * _unit(IDX["q_t"])


def trailer_point(P: Any, behind_fifth_wheel: ca.SX | float) -> ca.SX:
    """Gradient row of a trailer-frame point ``behind_fifth_wheel`` metres behind the fifth wheel."""
    X, _ = _trailer_shape(P)
    ahead = P.l - behind_fifth_wheel
    return _unit(IDX["z_tr"]) - ahead * _unit(IDX["theta_tr"]) + X(behind_fifth_wheel) * _unit(IDX["q_tr"])


def cab_point(P: Any, ahead_of_cab_cg: ca.SX) -> ca.SX:
    return _unit(IDX["z_c"]) - ahead_of_cab_cg * _unit(IDX["theta_c"])


def connections(P: Any, include_seat: bool = True) -> tuple[list[tuple[Any, ...]], ca.SX]:
    """Spring/damper connections ``(name, g, k, c)``; deflection = ``g @ q`` (B.1-B.28 from energies)."""
    out = []
    seat_g = _unit(IDX["z_s"]) - cab_point(P, -P.s)          # seat s behind cab CG (B.1)
    if include_seat:
        out.append(("seat", seat_g, P.k_s, P.c_s))
    out.append(("cab_front", cab_point(P, P.q) - tractor_point(P, P.u), P.k_cf, P.c_cf))   # B.2
    out.append(("cab_rear", cab_point(P, -P.r) - tractor_point(P, -P.i), P.k_cr, P.c_cr))
    out.append(("engine", _unit(IDX["z_e"]) - tractor_point(P, P.h), P.k_e, P.c_e))        # B.4 (b -> h)
    out.append(("axle_1", tractor_point(P, P.a) - _unit(IDX["z_1"]), P.k_1, P.c_1))        # B.15
    out.append(("axle_2", tractor_point(P, -P.b) - _unit(IDX["z_2"]), P.k_2, P.c_2))       # B.16
    out.append(("axle_3", tractor_point(P, -P.d) - _unit(IDX["z_3"]), P.k_3, P.c_3))       # B.17
    out.append(("fifth_wheel", tractor_point(P, -P.j) - trailer_point(P, 0.0), P.k_fw, P.c_fw))
    out.append(("axle_4", trailer_point(P, P.l + P.e) - _unit(IDX["z_4"]), P.k_4, P.c_4))  # B.27
    out.append(("axle_5", trailer_point(P, P.l + P.f) - _unit(IDX["z_5"]), P.k_5, P.c_5))  # B.28
    return out, seat_g


def frame_first_moment(mass: ca.SX, length: ca.SX, x_cg: ca.SX, uniform_frame: ca.SX) -> ca.SX:
    """Rigid-body heave-pitch entry ``M[z, theta]`` of a frame's mass matrix.

    With the kinetic energy of eq. B.9, ``T = 1/2 int_0^L mu (zdot - (x_cg - x) thdot + X qdot)^2 dx``,
    the entry is ``-mu int_0^L (x_cg - x) dx = mass (L/2 - x_cg)`` (B.12, B.32): minus the first
    moment of the frame's mass about the point ``x_cg``.

    * ``uniform_frame = 0`` (``model.tractor_inertia = "about_cg"``, default): ``mass`` and the pitch
      inertia are those of the whole frame *about its CG* (Table A.2, B.37-B.38), and the first
      moment of mass about the CG vanishes by definition, so the entry is 0 and the dynamic mass
      centre is the CG of the static model (G.1-G.2).
    * ``uniform_frame = 1`` (``"uniform_frame"``): the literal uniform-mass integral,
      ``mass (L/2 - x_cg)``: ``+2080.65 kg m`` for the baseline tractor
      (``m_t = 3783 kg``, ``L_t/2 - (b_a1 + a) = 3.935 - 3.385 = 0.55 m``); 0 for the trailer, whose
      CG ``l = 5.725 m`` is at mid-length of ``L_tr = 11.45 m``.

    Parameters
    ----------
    mass, length, x_cg : float or CasADi expression
        Frame mass, length, CG from the frame's front (tractor) or pinned end (trailer).
    uniform_frame : 0/1 or CasADi expression
        Selector (the trailing flag of the parameter vector).
    """
    return uniform_frame * mass * (length / 2 - x_cg)


def _frame_mass_block(mass, inertia, length, x_cg, shape, d2shape, EI, uniform_frame):
    """3x3 frame block of M (eq. B.12-B.14 / B.39) and the beaming stiffness ``EI int X''^2``.

    The flexible-mode entries ``mu int X``, ``-mu int (x_cg - x) X`` and ``mu int X^2`` use the
    uniform mass per length ``mu = mass / length`` (B.6, B.18); the rigid-body heave-pitch entry
    is :func:`frame_first_moment`.
    """
    ints = beam.modal_integrals(shape, d2shape, length, x_cg)
    mu = mass / length
    m_zt = frame_first_moment(mass, length, x_cg, uniform_frame)   # = -mu int (x_cg - x) dx if uniform
    m_zq = mu * ints["int_X"]
    m_tq = -mu * ints["int_rX"]
    m_qq = mu * ints["int_X2"]
    Mb = ca.vertcat(ca.horzcat(mass, m_zt, m_zq), ca.horzcat(m_zt, inertia, m_tq), ca.horzcat(m_zq, m_tq, m_qq))
    k_qq = EI * ints["int_d2X2"]
    return Mb, k_qq, ints


def _assemble(p, include_seat=True):
    P = _symbols(p)
    M = ca.SX.zeros(N_DOF, N_DOF)
    for name, mass in (("z_s", P.m_s), ("z_c", P.m_c), ("theta_c", P.I_c), ("z_e", P.m_e),
                       ("z_1", P.m_1), ("z_2", P.m_2), ("z_3", P.m_3), ("z_4", P.m_4), ("z_5", P.m_5)):
        M[IDX[name], IDX[name]] = mass
    Xt, d2Xt = _tractor_shape(P)
    Mt, kqt, _ = _frame_mass_block(P.m_t, P.I_t, P.L_t, P.b_a1 + P.a, Xt, d2Xt, P.EI_t, _inertia_flag(p))
    Xr, d2Xr = _trailer_shape(P)
    m_trailer = P.m_tr + P.m_load * _payload_flag(p)
    Mr, kqr, _ = _frame_mass_block(m_trailer, P.I_tr, P.L_tr, P.l, Xr, d2Xr, P.EI_tr, _inertia_flag(p))
    it = [IDX["z_t"], IDX["theta_t"], IDX["q_t"]]
    ir = [IDX["z_tr"], IDX["theta_tr"], IDX["q_tr"]]
    M[it, it] = Mt
    M[ir, ir] = Mr
    K = ca.SX.zeros(N_DOF, N_DOF)
    C = ca.SX.zeros(N_DOF, N_DOF)
    K[IDX["q_t"], IDX["q_t"]] = kqt
    K[IDX["q_tr"], IDX["q_tr"]] = kqr
    conns, seat_g = connections(P, include_seat)
    for _, g, k, c in conns:
        K = K + k * (g @ g.T)
        C = C + c * (g @ g.T)
    Kr = ca.SX.zeros(N_DOF, 5)
    Cr = ca.SX.zeros(N_DOF, 5)
    tyres_k = (P.kt_1, P.kt_2, P.kt_3, P.kt_4, P.kt_5)
    tyres_c = (P.ct_1, P.ct_2, P.ct_3, P.ct_4, P.ct_5)
    for a in range(5):
        ia = IDX[f"z_{a + 1}"]
        K[ia, ia] += tyres_k[a]
        C[ia, ia] += tyres_c[a]
        Kr[ia, a] = tyres_k[a]
        Cr[ia, a] = tyres_c[a]
    return P, M, C, K, Kr, Cr, seat_g


# The model options are strings; they enter p through trailing flags:
# p[len(PARAMETER_NAMES)] = 1 if model.payload == "distributed",
# p[len(PARAMETER_NAMES) + 1] = 1 if model.tractor_inertia == "uniform_frame".


def _payload_flag(p):
    return p[len(PARAMETER_NAMES)]


def _inertia_flag(p):
    return p[len(PARAMETER_NAMES) + 1]


N_P = len(PARAMETER_NAMES) + 2


def parameter_vector(params: TruckParameters) -> npt.NDArray[np.float64]:
    """The numeric CasADi parameter vector ``p`` for ``params`` (fields, payload flag, tractor-inertia flag)."""
    return np.concatenate([params.to_vector(), [1.0 if params.payload == "distributed" else 0.0,
                                                1.0 if params.tractor_inertia == "uniform_frame" else 0.0]])


def _block_inverse(M):
    """Inverse of the block-diagonal mass matrix (diagonal entries and two 3x3 frame blocks)."""
    Minv = ca.SX.zeros(N_DOF, N_DOF)
    frames = ([IDX["z_t"], IDX["theta_t"], IDX["q_t"]], [IDX["z_tr"], IDX["theta_tr"], IDX["q_tr"]])
    in_frames = set(frames[0]) | set(frames[1])
    for k in range(N_DOF):
        if k not in in_frames:
            Minv[k, k] = 1 / M[k, k]
    for blk in frames:
        Minv[blk, blk] = ca.inv(M[blk, blk])
    return Minv


@lru_cache(maxsize=None)
def model_functions() -> SimpleNamespace:
    """Build (once) and return the CasADi Functions of the model.

    Returns
    -------
    types.SimpleNamespace
        The CasADi Functions of the parameter vector ``p``::

            matrices(p) -> (M, C, K, Kr, Cr)      second-order form, M q'' + C q' + K q = Kr zr + Cr zr'
            state_space(p) -> (A, B, Cy, Dy)      30-state first-order form and outputs
            seat_input(p) -> g_seat               seat-stroke gradient (force direction of the seat)
            nonlinear(p) -> (A0, B0, G, Cy0, Dy0, Gy)  linear part *without* the seat connection, plus
                                                  the seat-force input column G (xdot = A0 x + B0 u + G F_seat)
    """
    p = ca.SX.sym("p", N_P)
    P, M, C, K, Kr, Cr, seat_g = _assemble(p, include_seat=True)
    Minv = _block_inverse(M)
    A, B, Cy, Dy = _first_order(P, Minv, C, K, Kr, Cr, seat_g)
    # linear part without the seat spring/damper; the seat force enters as an input
    _, _, C0, K0, _, _, _ = _assemble(p, include_seat=False)
    A0, B0, Cy0, Dy0 = _first_order(P, Minv, C0, K0, Kr, Cr, seat_g)
    # seat force F (the force the seat suspension exerts pulling z_s down / the cab point up):
    # generalized force -g_seat * F
    G = ca.vertcat(ca.SX.zeros(N_DOF), -(Minv @ seat_g))
    Gy = _output_accel_rows(P) @ (-(Minv @ seat_g))
    opts = {"cse": True}
    return SimpleNamespace(
        matrices=ca.Function("truck_matrices", [p], [M, C, K, Kr, Cr], ["p"], ["M", "C", "K", "Kr", "Cr"], opts),
        state_space=ca.Function("truck_ss", [p], [A, B, Cy, Dy], ["p"], ["A", "B", "Cy", "Dy"], opts),
        seat_input=ca.Function("truck_seat_g", [p], [seat_g], ["p"], ["g_seat"]),
        nonlinear=ca.Function("truck_nl_parts", [p], [A0, B0, G, Cy0, Dy0, Gy], ["p"],
                              ["A0", "B0", "G", "Cy0", "Dy0", "Gy"], opts),
    )


def _output_accel_rows(P):
    """Rows mapping the 15 accelerations to the outputs (zero for non-acceleration outputs)."""
    R = ca.SX.zeros(len(OUTPUT_NAMES), N_DOF)
    R[OUT["seat_accel"], IDX["z_s"]] = 1
    R[OUT["seat_fore_aft_accel"], IDX["theta_c"]] = P.ds
    R[OUT["seat_mount_accel"], :] = cab_point(P, -P.s).T
    return R


def _first_order(P, Minv, C, K, Kr, Cr, seat_g):
    A = ca.vertcat(ca.horzcat(ca.SX.zeros(N_DOF, N_DOF), ca.SX.eye(N_DOF)),
                   ca.horzcat(-Minv @ K, -Minv @ C))
    B = ca.vertcat(ca.SX.zeros(N_DOF, N_INPUTS), ca.horzcat(Minv @ Kr, Minv @ Cr))
    ny = len(OUTPUT_NAMES)
    Ra = _output_accel_rows(P)
    # acceleration outputs: Ra qdd = Ra (A_lower x + B_lower u)
    Cy = Ra @ A[N_DOF:, :]
    Dy = Ra @ B[N_DOF:, :]
    # displacement / velocity outputs
    Cd = ca.SX.zeros(ny, N_STATES)
    Dd = ca.SX.zeros(ny, N_INPUTS)
    Cd[OUT["seat_stroke"], :N_DOF] = seat_g.T
    Cd[OUT["seat_stroke_rate"], N_DOF:] = seat_g.T
    Cd[OUT["cab_front_stroke"], :N_DOF] = (cab_point(P, P.q) - tractor_point(P, P.u)).T
    Cd[OUT["cab_rear_stroke"], :N_DOF] = (cab_point(P, -P.r) - tractor_point(P, -P.i)).T
    tk = (P.kt_1, P.kt_2, P.kt_3, P.kt_4, P.kt_5)
    tc = (P.ct_1, P.ct_2, P.ct_3, P.ct_4, P.ct_5)
    for a in range(5):
        row = OUT[f"tyre_force_{a + 1}"]
        ia = IDX[f"z_{a + 1}"]
        Cd[row, ia] = -tk[a]
        Cd[row, N_DOF + ia] = -tc[a]
        Dd[row, a] = tk[a]
        Dd[row, 5 + a] = tc[a]
    return A, B, Cy + Cd, Dy + Dd


class TruckModel:
    """Numeric view of the 15-d.o.f. model for one parameter set.

    Parameters
    ----------
    params : TruckParameters

    Attributes
    ----------
    p : ndarray
        Parameter vector passed to the CasADi functions.
    """

    def __init__(self, params: TruckParameters):
        self.params = params
        self.p = parameter_vector(params)
        self.fns = model_functions()
        self._cache: dict[Any, Any] = {}

    def matrices(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64],
                 npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(M, C, K, Kr, Cr)`` as numpy arrays (second-order form)."""
        if "mat" not in self._cache:
            self._cache["mat"] = tuple(np.array(m) for m in self.fns.matrices(self.p))
        return self._cache["mat"]

    def state_space(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64],
                    npt.NDArray[np.float64]]:
        """``(A, B, Cy, Dy)`` as numpy arrays; outputs in :data:`OUTPUT_NAMES` order."""
        if "ss" not in self._cache:
            self._cache["ss"] = tuple(np.array(m) for m in self.fns.state_space(self.p))
        return self._cache["ss"]

    def nonlinear_parts(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64],
                        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(A0, B0, G, Cy0, Dy0, Gy)``: linear model without the seat, and the seat-force input."""
        if "nl" not in self._cache:
            self._cache["nl"] = tuple(np.array(m) for m in self.fns.nonlinear(self.p))
        return self._cache["nl"]

    def seat_gradient(self) -> npt.NDArray[np.float64]:
        """Gradient of the seat stroke w.r.t. the 15 coordinates."""
        return np.array(self.fns.seat_input(self.p)).ravel()


def output_index(name: str) -> int:
    """Index of an output by name (see :data:`OUTPUT_NAMES`)."""
    from ride_opt.errors import ParameterError

    if name not in OUT:
        raise ParameterError("output", name, "one of " + ", ".join(OUTPUT_NAMES))
    return OUT[name]
