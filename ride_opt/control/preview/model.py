"""Linear 15-d.o.f. prediction model of the seat-mount acceleration and of the truck's sensors.

Built once per truck, control step and sub-step count (:func:`preview_model`), from the
first-order form of the 15-d.o.f. model (thesis eq. 3.1-3.3, app. B) as assembled by
:func:`ride_opt.models.truck.model_functions`: the linear truck *without* the seat
connection, ``xdot = A0 x + B0 u + G F``, closed with the reference linear seat
(``k_s``, ``c_ref = c_s``, Table A.4) so that

    xdot = A x + B0 u + G dF,    A = A0 + G [k_s g, c_ref g],
    dF   = F_bump(g x_pos) + (c - c_ref) g x_vel        (Fig. B.2, eq. 5.13)

is the seat-force deviation from the reference seat (bump stops and semi-active
damping), ``u`` the road displacement and velocity at the five tyres.

Discretisation
--------------
Exact zero-order hold (the matrix exponential of the augmented matrix
``[[A, B0, G], [0, 0, 0]] h``) at the input-sample interval ``h = dt / substeps``; a
control step is ``substeps`` such maps.  The road input of sub-step ``j`` is the road at
its midpoint, and ``dF`` is evaluated from the state at its start: the time-stepping of
:mod:`ride_opt.analysis.simulate`, so that with the exact road and state the prediction is the
simulated response (tested in ``tests/test_preview_predictor.py``).

Prediction assumption (the seat)
--------------------------------
Over the horizon the seat damper is held at the damping applied last (``c_hold``) and
the bump-stop curve is the default :class:`ride_opt.models.seat.BumpStop`; everything
else is linear.  The MPC then chooses other dampings, which changes the seat force
on the cab (``(c - c_hold) v_rel``, tens of N on a 1471 kg cab); that part of the
prediction error is measured separately (``seat_assumption`` in
:mod:`ride_opt.control.preview.sources`).

Sensors (:data:`SENSORS`)
-------------------------
Signals a production tractor has or can have cheaply: the cab-floor (seat-mount)
accelerometer of an active seat; frame accelerometers at the two cab mounts (used by
cab-suspension control); the five axle accelerometers (used by ABS / tyre-load
estimation, they see the road through the tyre stiffness directly); the five ride-height
sensors of the air suspensions (levelling valves; they anchor the low-frequency body
positions that accelerometers alone leave weakly observable under noise); and the seat
stroke and stroke rate the seat controller already measures.
"""

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from ride_opt.models.seat import BumpStop, bump_stop_force
from ride_opt.models.truck import IDX, N_DOF, N_P, TruckModel, _symbols, cab_point, connections, tractor_point

__all__ = ["SENSORS", "SENSOR_NOISE", "PreviewModel", "preview_model", "exact_zoh"]

#: sensor name -> (kind, description); kind "accel" (m/s^2), "disp" (m) or "vel" (m/s)
SENSORS = {
    "seat_mount_accel": ("accel", "cab floor under the seat (the base acceleration the seat sees)"),
    "frame_accel_front_cab_mount": ("accel", "tractor frame at the front cab mount"),
    "frame_accel_rear_cab_mount": ("accel", "tractor frame at the rear cab mount"),
    **{f"axle_accel_{a}": ("accel", f"axle {a}") for a in range(1, 6)},
    **{f"ride_height_{a}": ("disp", f"suspension deflection frame-axle {a} (levelling sensor)") for a in range(1, 6)},
    "seat_stroke": ("disp", "seat suspension stroke"),
    "seat_stroke_rate": ("vel", "seat suspension stroke rate"),
}

#: default white measurement noise (standard deviation per sample at the control rate):
#: MEMS accelerometer ~200 ug/sqrt(Hz) over 50 Hz -> 0.015 m/s^2, rounded up to 0.02;
#: ride-height sensors 0.5 mm; seat stroke 0.2 mm; differentiated stroke rate 2 mm/s
SENSOR_NOISE = {"accel": 0.02, "disp": 5e-4, "vel": 2e-3}
SENSOR_NOISE_OVERRIDE = {"seat_stroke": 2e-4}


def exact_zoh(A: NDArray, B: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """Exact ZOH ``(Ad, Bd)`` of ``xdot = A x + B u`` over ``h`` (expm of the augmented matrix)."""
    n, m = A.shape[0], B.shape[1]
    blk = np.zeros((n + m, n + m))
    blk[:n, :n] = A * h
    blk[:n, n:] = B * h
    E = scipy.linalg.expm(blk)
    return E[:n, :n], E[:n, n:]


@lru_cache(maxsize=None)
def _sensor_rows_function():
    p = ca.SX.sym("p", N_P)
    P = _symbols(p)
    conns, seat_g = connections(P, include_seat=True)
    gmap = {name: g for name, g, _, _ in conns}
    rows = [cab_point(P, -P.s), tractor_point(P, P.u), tractor_point(P, -P.i)]
    rows += [ca.DM(np.eye(N_DOF)[IDX[f"z_{a}"]]) for a in range(1, 6)]
    rows += [gmap[f"axle_{a}"] for a in range(1, 6)]
    rows += [seat_g, seat_g]
    return ca.Function("preview_sensor_rows", [p], [ca.horzcat(*rows).T])


@dataclass
class PreviewModel:
    """Discrete prediction and measurement model of one truck (see module notes).

    Attributes
    ----------
    dt, substeps, h : float, int, float
        Control step, sub-steps per control step, sub-step (s).
    Ad, Bu, Bf : ndarray
        Exact ZOH at ``h``: ``x+ = Ad x + Bu u_mid + Bf dF``.
    Phi, Gam_u, Gam_f : ndarray
        One control step: ``x_{k+1} = Phi x_k + Gam_u vec(U_mid,k) + Gam_f dF_k`` (``dF`` held),
        ``vec`` stacking the ``substeps`` road samples of the step column by column.
    Gam_u_held : ndarray
        ``Gam_u`` for one road value held over the step (the road-error input of the filter).
    C_mount, D_mount, G_mount : ndarray
        Seat-mount acceleration ``C x + D u + G dF`` (u at the same instant).
    H, Du, Hf : ndarray
        The :data:`SENSORS` outputs ``H x + Du u + Hf dF``.
    gz, gv : ndarray
        Rows of the seat stroke and stroke rate (30 states).
    """

    dt: float
    substeps: int
    h: float
    c_ref: float
    k_s: float
    bump_stop: BumpStop
    A: np.ndarray
    Ad: np.ndarray
    Bu: np.ndarray
    Bf: np.ndarray
    Phi: np.ndarray
    Gam_u: np.ndarray
    Gam_u_held: np.ndarray
    Gam_f: np.ndarray
    C_mount: np.ndarray
    D_mount: np.ndarray
    G_mount: float
    H: np.ndarray
    Du: np.ndarray
    Hf: np.ndarray
    gz: np.ndarray
    gv: np.ndarray
    sensor_names: tuple
    sensor_noise: np.ndarray
    axle_offsets_m: np.ndarray
    _predictors: dict = field(default_factory=dict, repr=False)

    def seat_force_deviation(self, stroke: float | NDArray, stroke_rate: float | NDArray,
                             c: float | NDArray) -> Any:
        """``dF = F_bump(stroke) + (c - c_ref) stroke_rate`` (N), floats or arrays (or CasADi expressions)."""
        return bump_stop_force(stroke, self.bump_stop) + (c - self.c_ref) * stroke_rate  # type: ignore[arg-type]

    def sensors(self, x: NDArray, u: NDArray, dF: float) -> NDArray:
        """Noise-free :data:`SENSORS` outputs for state ``x``, road ``u`` (10) and ``dF``."""
        return self.H @ x + self.Du @ u + self.Hf * dF

    def predictor(self, horizon: int) -> ca.Function:
        """CasADi Function ``(x0, U_start, U_mid, c) -> a`` (built once per horizon).

        ``U_start``/``U_mid``: road (10 rows) at the start/midpoint of each of the
        ``horizon * substeps`` sub-steps; ``a``: seat-mount acceleration at the start of
        each control step ``0 .. horizon-1``, the damper held at ``c`` (module notes).
        """
        if horizon not in self._predictors:
            ns = self.substeps
            x0 = ca.MX.sym("x0", 30)
            Us = ca.MX.sym("U_start", 10, horizon * ns)
            Um = ca.MX.sym("U_mid", 10, horizon * ns)
            c = ca.MX.sym("c")
            Ad, Bu, Bf = ca.DM(self.Ad), ca.DM(self.Bu), ca.DM(self.Bf)
            Cm, Dm = ca.DM(self.C_mount).T, ca.DM(self.D_mount).T
            gz, gv = ca.DM(self.gz).T, ca.DM(self.gv).T
            BuUm = Bu @ Um                      # road terms of all sub-steps in one product
            DmUs = Dm @ Us
            x = x0
            out = []
            for i in range(horizon):
                for j in range(ns):
                    col = i * ns + j
                    dF = bump_stop_force(gz @ x, self.bump_stop) + (c - self.c_ref) * (gv @ x)  # type: ignore[operator]
                    if j == 0:
                        out.append(Cm @ x + DmUs[col] + self.G_mount * dF)
                    x = Ad @ x + BuUm[:, col] + Bf * dF
            self._predictors[horizon] = ca.Function("seat_mount_predictor", [x0, Us, Um, c], [ca.vertcat(*out)],
                                                    ["x0", "U_start", "U_mid", "c"], ["a_mount"])
        return self._predictors[horizon]

    def predict(self, x0: NDArray, U_start: NDArray, U_mid: NDArray, c: float, horizon: int) -> NDArray:
        """Predicted seat-mount acceleration (m/s^2) over ``horizon`` control steps (see :meth:`predictor`)."""
        return np.array(self.predictor(horizon)(x0, U_start, U_mid, c)).ravel()


def _build(model, dt, substeps, c_ref, bump_stop):
    A0, B0, Gcol, _, _, _ = model.nonlinear_parts()
    Gcol = np.asarray(Gcol, dtype=float).ravel()
    g = model.seat_gradient()
    k_s = model.params.k_s
    Fx = np.concatenate([k_s * g, c_ref * g])
    A = A0 + np.outer(Gcol, Fx)
    h = dt / substeps
    Ad, Bd = exact_zoh(A, np.column_stack([B0, Gcol]), h)
    Bu, Bf = Bd[:, :10], Bd[:, 10]
    Phi = np.linalg.matrix_power(Ad, substeps)
    pows = [np.linalg.matrix_power(Ad, substeps - 1 - j) for j in range(substeps)]
    Gam_u = np.hstack([Pj @ Bu for Pj in pows])
    Gam_u_held = sum(Pj @ Bu for Pj in pows)
    Gam_f = sum(Pj @ Bf for Pj in pows)
    low = slice(N_DOF, 2 * N_DOF)
    rows = np.array(_sensor_rows_function()(model.p))          # (n_sensors, 15)
    names = tuple(SENSORS)
    H = np.zeros((len(names), 30))
    Du = np.zeros((len(names), 10))
    Hf = np.zeros(len(names))
    noise = np.zeros(len(names))
    for i, name in enumerate(names):
        kind = SENSORS[name][0]
        r = rows[i]
        if kind == "accel":
            H[i] = r @ A[low]
            Du[i] = r @ B0[low]
            Hf[i] = r @ Gcol[low]
        elif kind == "disp":
            H[i, :N_DOF] = r
        else:
            H[i, N_DOF:] = r
        noise[i] = SENSOR_NOISE_OVERRIDE.get(name, SENSOR_NOISE[kind])
    gz = np.concatenate([g, np.zeros(N_DOF)])
    gv = np.concatenate([np.zeros(N_DOF), g])
    return PreviewModel(dt=dt, substeps=substeps, h=h, c_ref=c_ref, k_s=k_s, bump_stop=bump_stop, A=A, Ad=Ad,
                        Bu=Bu, Bf=Bf, Phi=Phi, Gam_u=Gam_u, Gam_u_held=Gam_u_held, Gam_f=Gam_f,
                        C_mount=H[0].copy(), D_mount=Du[0].copy(), G_mount=float(Hf[0]), H=H, Du=Du, Hf=Hf,
                        gz=gz, gv=gv, sensor_names=names, sensor_noise=noise,
                        axle_offsets_m=np.asarray(model.params.axle_positions, dtype=float))


_CACHE: dict[Any, Any] = {}


def preview_model(truck: Any, dt: float = 0.01, substeps: int = 4, c_ref: float | None = None,
                  bump_stop: BumpStop | None = None) -> PreviewModel:
    """The :class:`PreviewModel` of a truck, built once per (truck parameters, dt, substeps, c_ref, bump stop).

    Parameters
    ----------
    truck : TruckModel or TruckParameters
    dt : float
        Control step, s.
    substeps : int
        Road-input samples per control step (as the simulator's sub-steps).
    c_ref : float, optional
        Reference seat damping (default the truck's ``c_s``).
    bump_stop : BumpStop, optional
    """
    model = truck if isinstance(truck, TruckModel) else TruckModel(truck)
    c_ref = float(model.params.c_s if c_ref is None else c_ref)
    stop = bump_stop if bump_stop is not None else BumpStop()
    key = (model.p.tobytes(), float(dt), int(substeps), c_ref, stop)
    if key not in _CACHE:
        _CACHE[key] = _build(model, float(dt), int(substeps), c_ref, stop)
    return _CACHE[key]
