"""Time-domain ride simulation of the 15-d.o.f. truck with the nonlinear seat and a controller in the loop.

Integration scheme
------------------
The model is split into the linear truck with a *reference* linear seat (spring
``k_s``, damper ``c_ref = c_s``) and the seat-force deviation

    dF = F_bump(z_rel) + (c(t) - c_ref) v_rel

(bump stops of Fig. B.2, :mod:`ride_opt.models.seat`, and the semi-active damping),
which enters through the seat-force input column of
:meth:`ride_opt.models.truck.TruckModel.nonlinear_parts`.  The linear part is
discretised *exactly* (zero-order hold, matrix exponential) at the sub-step
``h = dt / substeps``, so the stiff 147 Hz fifth-wheel mode is integrated exactly and
stably; the road inputs are sampled at the sub-step midpoints (second-order accurate)
and ``dF`` is evaluated from the state at the start of each sub-step.  For a passive run
that never reaches the bump stops ``dF = 0`` and the simulation is exact for the
sampled input.

Each control step (``dt``, 0.005-0.01 s) is one CasADi Function call holding ``c``
(the controller's output, clipped to its limits); without a controller the whole run is
a single ``mapaccum`` call.  Preview controllers (MPC) receive the seat-mount
acceleration of the next ``N`` control steps, recorded from a passive run of the same
road (the thesis' setting, §5.9: exact preview; the seat's feedback on the 1471 kg cab
is negligible).  A controller with ``start_truck_run`` / ``observe_truck`` /
``end_truck_run`` (:class:`ride_opt.control.preview.sources.PreviewMPCController`) also
gets the run context and, every control step, the true state and the damping in effect,
for its *sensor models* (a preview a truck can have), and the seat-mount acceleration
at the control steps at the end (its prediction accuracy).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt import comfort
from ride_opt import validation as val
from ride_opt.control.base import CommandGuard, SeatMeasurement
from ride_opt.errors import ParameterError
from ride_opt.excitation.bump import HalfSineBump
from ride_opt.excitation.profiles import RoadProfile, axle_inputs, generate_profile
from ride_opt.excitation.road_files import MeasuredRoad, check_road_for_run, is_road_file
from ride_opt.models.seat import BumpStop, bump_stop_force, count_contacts, discretize_zoh
from ride_opt.models.truck import OUT, OUTPUT_NAMES, TruckModel
from ride_opt.params import TruckParameters
from ride_opt.units import MPH, G

RECORDED = ("seat_accel", "seat_fore_aft_accel", "seat_stroke", "cab_front_stroke", "cab_rear_stroke",
            "seat_mount_accel", "seat_stroke_rate", "tyre_force_1", "tyre_force_2", "tyre_force_3",
            "tyre_force_4", "tyre_force_5")
ROAD_LEAD_IN_M = 15.0  # the front axle starts this far into the profile, so every axle is on the road


@dataclass
class SimulationResult:
    """Histories and metrics of one time-domain run.

    Attributes
    ----------
    t : ndarray
        Output times (every sub-step), s.
    outputs : dict of ndarray
        ``seat_accel``, ``seat_fore_aft_accel`` (m/s^2), ``seat_stroke``, ``cab_front_stroke``,
        ``cab_rear_stroke`` (m), ``seat_mount_accel`` (m/s^2), ``seat_stroke_rate`` (m/s),
        ``tyre_force_1..5`` (N, dynamic part).
    road_at_axles : ndarray, shape (5, nt)
        Road elevation under each axle, m.
    t_control, damping : ndarray
        Control times and the damping applied, N s/m.
    metrics : dict
        From :func:`ride_metrics_time` (the first ``settle_s`` = 2 s excluded from each):

        * ``weighted_rms_g``, ``weighted_rms_m_s2``: ``vertical`` (Wk), ``longitudinal`` (Wd) and
          ``total`` weighted RMS seat acceleration by time filtering with the digital weighting
          filters (ISO 2631-1 §6.1, the standard's basic method; ``total`` by §6.5).  Not the
          thesis' method.
        * ``weighted_rms_bands_g``: the same three by the thesis' band method, eq. 3.17 on a Welch
          PSD (Matlab's ``pwelch``): **the one to compare with the thesis' Tables 4.2 and 5.x.**
          The two methods differ by tens of per cent on rough roads (gravel at 40 mph, skyhook, 10 s:
          bands 57 % above filtering vertically, 26 % longitudinally, 43 % in total).
        * ``vdv_vertical_m_s1_75`` (ISO 2631-1 §6.3.2), ``mtvv_vertical_m_s2`` (1 s running RMS,
          §6.3.1), ``crest_factor_vertical`` (§6.2.1): of the Wk-weighted vertical signal.
        * ``max_seat_stroke_m``, ``rms_seat_stroke_m``: seat suspension stroke, m (thesis Table 4.2
          compares the maximum).
        * ``bump_stop_contacts``: entries of the stroke beyond the linear range ``z_linear`` (7.5 cm).
        * ``comfort_class``: ISO 2631-1 Annex C reading of the filtered ``total``.
        * ``third_octave``: 1/3-octave band RMS, vertical and longitudinal (thesis Fig. 4.5/4.6).
    parameters : dict
        Everything needed to reproduce the run (truck, road, speed, seed, dt, ...).
    controller : dict
        Controller name and diagnostics.
    wall_s : float
    """

    t: np.ndarray
    outputs: dict
    road_at_axles: np.ndarray
    t_control: np.ndarray
    damping: np.ndarray
    metrics: dict
    parameters: dict
    controller: dict = field(default_factory=dict)
    wall_s: float = 0.0

    @property
    def fs_hz(self) -> float:
        return 1.0 / (self.t[1] - self.t[0])

    def to_dict(self, histories: bool = False) -> dict[str, Any]:
        out = {"metrics": self.metrics, "parameters": self.parameters, "controller": self.controller,
               "wall_s": self.wall_s}
        if histories:
            out["t"] = self.t.tolist()
            out["outputs"] = {k: v.tolist() for k, v in self.outputs.items()}
            out["road_at_axles"] = self.road_at_axles.tolist()
            out["t_control"] = self.t_control.tolist()
            out["damping"] = self.damping.tolist()
        return out


def ride_metrics_time(a_z: npt.NDArray[np.float64], a_x: npt.NDArray[np.float64], stroke: npt.NDArray[np.float64],
                      fs: float, z_linear: float = 0.075, settle_s: float = 2.0) -> dict[str, Any]:
    """Ride metrics of seat accelerations recorded in time (ISO 2631-1; thesis §3.3).

    The weighted RMS values are by time filtering with the digital Wk/Wd filters
    (ISO 2631-1 §6.1, the standard's basic method); ``weighted_rms_bands_g`` gives the
    thesis' band method (eq. 3.17 on a Welch PSD, as with Matlab's ``pwelch``) for
    comparison.  The first ``settle_s`` seconds (start-up transient from rest) are
    excluded from every metric.
    """
    n0 = int(round(settle_s * fs))
    az, ax, st = a_z[n0:], a_x[n0:], stroke[n0:]
    bz = comfort.band_rms_from_signal(az, fs)
    bx = comfort.band_rms_from_signal(ax, fs)
    wz_b = comfort.weighted_rms_from_bands(bz, "Wk")
    wx_b = comfort.weighted_rms_from_bands(bx, "Wd")
    wz_f = comfort.weighted_rms(az, fs, "Wk")
    wx_f = comfort.weighted_rms(ax, fs, "Wd")
    az_w = comfort.weight_signal(az, fs, "Wk")
    total_b = comfort.total_weighted_rms(wx_b, wz_b)
    total_f = comfort.total_weighted_rms(wx_f, wz_f)
    return {
        "weighted_rms_g": {"vertical": wz_f / G, "longitudinal": wx_f / G, "total": total_f / G},
        "weighted_rms_m_s2": {"vertical": wz_f, "longitudinal": wx_f, "total": total_f},
        "weighted_rms_bands_g": {"vertical": wz_b / G, "longitudinal": wx_b / G, "total": total_b / G},
        "vdv_vertical_m_s1_75": comfort.vdv(az_w, fs),
        "mtvv_vertical_m_s2": comfort.mtvv(az_w, fs),
        "crest_factor_vertical": comfort.crest_factor(az_w),
        "max_seat_stroke_m": float(np.max(np.abs(st))),
        "rms_seat_stroke_m": float(np.sqrt(np.mean(st**2))),
        "bump_stop_contacts": count_contacts(st, z_linear),
        "comfort_class": comfort.comfort_class(total_f).label,
        "third_octave": {"centre_hz": bz.centre_hz.tolist(), "vertical_rms_m_s2": bz.rms.tolist(),
                         "longitudinal_rms_m_s2": bx.rms.tolist()},
    }


class _Stepper:
    """Exact-ZOH sub-step propagator of the truck with the seat-force deviation, as CasADi Functions."""

    def __init__(self, model, dt, substeps, bump_stop, c_ref):
        A0, B0, Gcol, Cy0, Dy0, Gy = model.nonlinear_parts()
        g = model.seat_gradient()
        k_s = model.params.k_s
        Fx = np.concatenate([k_s * g, c_ref * g])
        A = A0 + np.outer(Gcol, Fx)
        Cy = Cy0 + np.outer(Gy, Fx)
        h = dt / substeps
        n = A.shape[0]
        Ad, Bd = discretize_zoh(A, np.column_stack([B0, Gcol]), h)
        rows = [OUT[o] for o in RECORDED]
        Cr, Dr, Gr = Cy[rows], Dy0[rows], Gy[rows]
        self.g = g
        self.c_ref = c_ref
        self.substeps = substeps
        self.rows = rows

        x = ca.MX.sym("x", n)
        Us = ca.MX.sym("U_start", 10, substeps)
        Um = ca.MX.sym("U_mid", 10, substeps)
        c = ca.MX.sym("c")
        gz = ca.DM(np.concatenate([g, np.zeros(15)])).T
        gv = ca.DM(np.concatenate([np.zeros(15), g])).T
        Ad_, Bu_, Bf_ = ca.DM(Ad), ca.DM(Bd[:, :10]), ca.DM(Bd[:, 10])
        Cr_, Dr_, Gr_ = ca.DM(Cr), ca.DM(Dr), ca.DM(Gr)
        ys = []
        xk = x
        for j in range(substeps):
            z_rel = gz @ xk
            v_rel = gv @ xk
            dF = bump_stop_force(z_rel, bump_stop) + (c - c_ref) * v_rel
            ys.append(Cr_ @ xk + Dr_ @ Us[:, j] + Gr_ * dF)
            xk = Ad_ @ xk + Bu_ @ Um[:, j] + Bf_ * dF
        self.step = ca.Function("truck_control_step", [x, Us, Um, c], [xk, ca.horzcat(*ys)],
                                ["x", "U_start", "U_mid", "c"], ["x_next", "Y"])
        # the same step with the matrices as data (compiled once for every truck, :func:`compiled_step`)
        self.params = np.concatenate([np.ravel(a, order="F") for a in (
            Ad, Bd[:, :10], Bd[:, 10], Cr, Dr, Gr, g,
            [c_ref, bump_stop.k_stop_N_per_m, bump_stop.transition_m, bump_stop.z_linear_m])]).astype(float)

    CHUNK = 200

    def run_fixed(self, x0: npt.ArrayLike, U_start: npt.NDArray[np.float64], U_mid: npt.NDArray[np.float64], c: float,
                  n_steps: int) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """All control steps at constant ``c``, ``CHUNK`` steps per mapaccum call.

        Returns the final state and the outputs ``Y`` (len(RECORDED), n_steps * substeps).
        """
        if not hasattr(self, "_acc"):
            self._acc = self.step.mapaccum("truck_run", self.CHUNK)
        ns = self.substeps
        Y = np.zeros((len(self.rows), n_steps * ns))
        x = np.asarray(x0, dtype=float)
        k = 0
        while k < n_steps:
            m = min(self.CHUNK, n_steps - k)
            sl = slice(k * ns, (k + m) * ns)
            if m == self.CHUNK:
                xs, Yk = self._acc(x, U_start[:, sl], U_mid[:, sl], c)
                x = np.array(xs[:, -1]).ravel()
            else:
                Yk = []
                for j in range(m):
                    sj = slice((k + j) * ns, (k + j + 1) * ns)
                    x_next, Yj = self.step(x, U_start[:, sj], U_mid[:, sj], c)
                    x = np.array(x_next).ravel()
                    Yk.append(np.array(Yj))
                Yk = np.hstack(Yk)
            Y[:, sl] = np.array(Yk)
            k += m
        return x, Y


def _generic_step(substeps, n=30, n_rec=len(RECORDED)):
    """The control step of :class:`_Stepper` with its matrices, seat gradient, ``c_ref`` and bump-stop
    curve as one data vector ``p`` (SX, so that it compiles to plain C): ``(x, U_start, U_mid, c, p)
    -> (x_next, Y)``, the same operations as ``_Stepper.step``."""
    from types import SimpleNamespace

    x = ca.SX.sym("x", n)
    Us = ca.SX.sym("U_start", 10, substeps)
    Um = ca.SX.sym("U_mid", 10, substeps)
    c = ca.SX.sym("c")
    sizes = [n * n, n * 10, n, n_rec * n, n_rec * 10, n_rec, n // 2, 4]
    p = ca.SX.sym("p", sum(sizes))
    parts, k = [], 0
    for m in sizes:
        parts.append(p[k:k + m])
        k += m
    Ad, Bu, Bf = ca.reshape(parts[0], n, n), ca.reshape(parts[1], n, 10), parts[2]
    Cr, Dr, Gr = ca.reshape(parts[3], n_rec, n), ca.reshape(parts[4], n_rec, 10), parts[5]
    g, (c_ref, k_stop, width, z_lin) = parts[6], ca.vertsplit(parts[7])
    stop = SimpleNamespace(k_stop_N_per_m=k_stop, transition_m=width, z_linear_m=z_lin)
    ys, xk = [], x
    for j in range(substeps):
        z_rel = ca.dot(g, xk[:n // 2])
        v_rel = ca.dot(g, xk[n // 2:])
        dF = bump_stop_force(z_rel, stop) + (c - c_ref) * v_rel
        ys.append(ca.mtimes(Cr, xk) + ca.mtimes(Dr, Us[:, j]) + Gr * dF)
        xk = ca.mtimes(Ad, xk) + ca.mtimes(Bu, Um[:, j]) + Bf * dF
    return ca.Function(f"truck_step_ss{substeps}", [x, Us, Um, c, p], [xk, ca.horzcat(*ys)],
                       ["x", "U_start", "U_mid", "c", "p"], ["x_next", "Y"])


_COMPILED: dict[Any, Any] = {}


def compiled_step(substeps: int) -> ca.Function | None:
    """:func:`_generic_step` compiled with the system C compiler (once per machine, cached on disk by
    :func:`ride_opt.runtime.casadi_compile.compile_function`; once per process in memory), or None
    when there is no compiler -- the closed loop then calls ``_Stepper.step`` in CasADi's virtual
    machine (same model, about 5x slower per step).  ``RIDE_OPT_COMPILED_STEPPER=0`` turns it off."""
    import os

    if os.environ.get("RIDE_OPT_COMPILED_STEPPER", "1") == "0":
        return None
    if substeps not in _COMPILED:
        from ride_opt.runtime.casadi_compile import compile_function

        res = compile_function(_generic_step(int(substeps)))
        _COMPILED[substeps] = res.function if res.compiled else None
    return _COMPILED[substeps]


def _make_road(road, speed, duration, seed, wheelbase, method="fft"):
    if isinstance(road, (RoadProfile, HalfSineBump)):
        return road
    if isinstance(road, MeasuredRoad) or is_road_file(road):   # a measured profile (ride_opt.excitation.road_files)
        return check_road_for_run(road, speed, duration, wheelbase)
    if isinstance(road, str):
        return generate_profile(road, length_m=speed * duration + wheelbase + 2 * ROAD_LEAD_IN_M,
                                speed_m_s=speed, seed=seed, method=method)
    if callable(getattr(road, "elevation", None)) and callable(getattr(road, "slope_at", None)):
        return road   # any road with elevation(x) and slope_at(x), as axle_inputs takes
    raise ParameterError("road", type(road).__name__, "a road name, a road file, a RoadProfile or a HalfSineBump")


def simulate(truck: TruckParameters, road: str | RoadProfile | MeasuredRoad | HalfSineBump = "smooth_highway",
             speed_m_s: float = 26.8224, duration_s: float = 120.0, seed: int = 0, controller: Any = None,
             dt: float = 0.01, substeps: int = 4, bump_stop: BumpStop | None = None, settle_s: float = 2.0,
             x_front0_m: float | None = None, preview_accel: npt.ArrayLike | None = None,
             road_method: str = "fft") -> SimulationResult:
    """Simulate the truck on a road with the nonlinear seat and an optional seat controller.

    Parameters
    ----------
    truck : TruckParameters or TruckModel
    road : str, RoadProfile, MeasuredRoad or HalfSineBump
        A road name (a profile is generated with ``seed``), a road file (``.csv``/``.crg`` or a name in
        ``problems/roads``: the measured profile, detrended, starts under the rear axle; ``seed`` is
        unused; see :mod:`ride_opt.excitation.road_files`), or a profile/bump object.
    speed_m_s : float
        Constant speed, m/s (> 0).
    duration_s : float
        Simulated time, s (> 0).
    seed : int
        Seed of the random road.
    controller : SeatController, optional
        Seat-damper controller; None is the passive damper ``c = c_s``.
    dt : float
        Control step, s (0.001-0.02; the thesis used 0.005-0.01).
    substeps : int
        Exact-ZOH sub-steps per control step (outputs are recorded at every sub-step).
    bump_stop : BumpStop, optional
        Seat bump-stop curve (default :class:`ride_opt.models.seat.BumpStop`).
    settle_s : float
        Initial transient excluded from the metrics, s.
    x_front0_m : float, optional
        Front-axle position on the profile at t = 0 (default 15 m lead-in; 0 for a bump
        placed at ``HalfSineBump.start_m``).
    preview_accel : array_like, optional
        Seat-mount acceleration at the control steps to preview to an MPC controller
        (default: recorded from a passive run of the same road).
    road_method : {"fft", "thesis"}
        Generator of a named road: the PSD-exact sum of cosines (default) or the thesis'
        own generator (eq. 3.13-3.14, Table 3.3; smooth_highway and gravel only).

    Returns
    -------
    SimulationResult
    """
    t_wall = time.perf_counter()
    model = truck if isinstance(truck, TruckModel) else TruckModel(truck)
    P = model.params
    v = val.positive("speed_m_s", speed_m_s, "m/s")
    T = val.positive("duration_s", duration_s, "s")
    dt = val.in_range("dt", dt, 1e-3, 0.02, "s")
    substeps = val.positive_int("substeps", substeps, 1)
    settle = val.non_negative("settle_s", settle_s, "s")
    if settle >= T:
        raise ParameterError("settle_s", settle_s, f"less than duration_s = {T:g} s")
    stop = bump_stop if bump_stop is not None else BumpStop()
    c_ref = P.c_s
    wheelbase = float(P.axle_positions[-1])
    road_obj = _make_road(road, v, T, seed, wheelbase, road_method)
    x0_front = (ROAD_LEAD_IN_M + wheelbase if isinstance(road_obj, RoadProfile) else
                road_obj.start_m + wheelbase if isinstance(road_obj, MeasuredRoad) else 0.0) if x_front0_m is None \
        else val.finite("x_front0_m", x_front0_m)

    n_ctrl = int(round(T / dt))
    h = dt / substeps
    n_sub = n_ctrl * substeps
    t_half = np.arange(2 * n_sub + 1) * (h / 2)
    ai = axle_inputs(road_obj, P.axle_positions, v, t_half, x_front0_m=x0_front)
    U_all = np.vstack([ai.z, ai.zdot])                         # (10, 2 n_sub + 1)
    U_start = U_all[:, 0:2 * n_sub:2]
    U_mid = U_all[:, 1:2 * n_sub:2]
    stepper = _Stepper(model, dt, substeps, stop, c_ref)
    x = np.zeros(30)
    damping = np.full(n_ctrl, c_ref)
    diagnostics = {}
    name = "passive" if controller is None else getattr(controller, "name", type(controller).__name__)

    if controller is None:
        _, Y = stepper.run_fixed(x, U_start, U_mid, c_ref, n_ctrl)
    else:
        N = int(getattr(controller, "preview_steps", 0))
        if N > 0:
            if preview_accel is None:
                _, Yp = stepper.run_fixed(x, U_start, U_mid, c_ref, n_ctrl)
                preview_accel = Yp[RECORDED.index("seat_mount_accel"), ::substeps]
            w = np.asarray(preview_accel, dtype=float).ravel()
            if w.size < n_ctrl:
                raise ParameterError("preview_accel", f"{w.size} samples", f"at least {n_ctrl} samples at dt")
            w_pad = np.concatenate([w, np.full(N, w[-1])])
        controller.reset()
        guard = CommandGuard(controller, stop.z_linear_m)
        # truck-signal hook (ride_opt.control.preview.sources): the controller's plant-side sensor models get
        # the run (road, positions, steps) and, every control step, the true state and the damping in effect
        hook = controller if hasattr(controller, "start_truck_run") else None
        if hook is not None:
            hook.start_truck_run(model=model, road=road_obj, x_front0_m=x0_front, speed_m_s=v, dt=dt,
                                 substeps=substeps, n_ctrl=n_ctrl, bump_stop=stop, c_ref=c_ref, seed=int(seed))
        c_prev = c_ref
        Y = np.zeros((len(RECORDED), n_sub))
        ia, iz, iv = RECORDED.index("seat_accel"), RECORDED.index("seat_stroke"), RECORDED.index("seat_stroke_rate")
        y_now = np.zeros(len(RECORDED))
        # one Function call per control step through CasADi's buffer interface: bound numpy
        # arrays, no per-call conversion (same Function, so bit-identical to a plain call)
        ss, n_rec = substeps, len(RECORDED)
        UsT = np.ascontiguousarray(U_start.T)     # rows k*ss..(k+1)*ss: step k's (10, ss) input, column-major
        UmT = np.ascontiguousarray(U_mid.T)
        YT = np.zeros((n_sub, n_rec))
        bx, bxn, bc = np.zeros(30), np.zeros(30), np.zeros(1)
        bus, bum, byk = np.zeros((ss, 10)), np.zeros((ss, 10)), np.zeros((ss, n_rec))
        fast = compiled_step(substeps)
        buf, step_eval = (stepper.step if fast is None else fast).buffer()
        args = (bx, bus, bum, bc) if fast is None else (bx, bus, bum, bc, stepper.params)
        for i, a in enumerate(args):
            buf.set_arg(i, memoryview(a))  # type: ignore[arg-type, call-arg]
        for i, a in enumerate((bxn, byk)):
            buf.set_res(i, memoryview(a))  # type: ignore[arg-type, call-arg]
        for k in range(n_ctrl):
            meas = SeatMeasurement(t=k * dt, seat_accel=float(y_now[ia]), stroke=float(y_now[iz]),
                                   stroke_rate=float(y_now[iv]),
                                   preview=w_pad[k:k + N].copy() if N > 0 else None)
            if hook is not None:
                hook.observe_truck(k, bx.copy(), c_prev)
            c = guard(controller.step(meas), meas.stroke)
            c_prev = c
            damping[k] = c
            bus[:] = UsT[k * ss:(k + 1) * ss]
            bum[:] = UmT[k * ss:(k + 1) * ss]
            bc[0] = c
            step_eval()
            YT[k * ss:(k + 1) * ss] = byk
            bx[:] = bxn
            y_now = byk[-1]
        Y = np.ascontiguousarray(YT.T)
        if hook is not None:
            hook.end_truck_run(Y[RECORDED.index("seat_mount_accel"), ::substeps], settle)
        diagnostics = {**(controller.diagnostics() or {}), **guard.diagnostics()}

    t = np.arange(n_sub) * h
    outputs = {nm: Y[k] for k, nm in enumerate(RECORDED)}
    fs = 1.0 / h
    metrics = ride_metrics_time(outputs["seat_accel"], outputs["seat_fore_aft_accel"], outputs["seat_stroke"],
                                fs, stop.z_linear_m, settle)
    road_desc = road if isinstance(road, str) else road_obj.name if isinstance(road_obj, MeasuredRoad) \
        else type(road_obj).__name__
    params = {"truck": P.name, "road": road_desc,
              **({"road_file": road_obj.to_dict()} if isinstance(road_obj, MeasuredRoad) else {}), "speed_m_s": v, "speed_mph": v / MPH,
              "duration_s": T, "seed": int(seed), "road_method": road_method, "dt_s": dt, "substeps": substeps, "settle_s": settle,
              "bump_stop": {"z_linear_m": stop.z_linear_m, "k_stop_N_per_m": stop.k_stop_N_per_m,
                            "transition_m": stop.transition_m},
              "c_ref_N_s_per_m": c_ref, "controller": name}
    return SimulationResult(t=t, outputs=outputs, road_at_axles=ai.z[:, 0:2 * n_sub:2], t_control=np.arange(n_ctrl) * dt,
                            damping=damping, metrics=metrics, parameters=params,
                            controller={"name": name, "diagnostics": diagnostics},
                            wall_s=time.perf_counter() - t_wall)


def record_seat_mount_acceleration(road: str = "gravel", speed_mph: float = 40.0, duration_s: float = 120.0,
                                   seed: int = 0, dt: float = 0.01,
                                   truck: TruckParameters | None = None) -> npt.NDArray[np.float64]:
    """Seat-mount (cab floor under the seat) acceleration of a passive 15-d.o.f. run, sampled at ``dt``.

    This is the base acceleration the thesis' MPC previews (§5.9, eq. E.7: "recorded
    using the 15 d.o.f. model traversing different roads").

    Returns
    -------
    ndarray, m/s^2
    """
    from ride_opt.params import load_truck

    P = truck if isinstance(truck, (TruckParameters, TruckModel)) else load_truck(truck or "baseline_rear_cab")
    res = simulate(P, road, val.positive("speed_mph", speed_mph, "mph") * MPH, duration_s, seed=seed, dt=dt,
                   substeps=4, settle_s=0.0)
    return res.outputs["seat_mount_accel"][::4].copy()


__all__ = ["SimulationResult", "simulate", "record_seat_mount_acceleration", "ride_metrics_time", "count_contacts",
           "OUTPUT_NAMES"]
