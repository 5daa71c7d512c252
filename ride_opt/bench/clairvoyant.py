"""The clairvoyant offline optimum: the bound every causal seat controller is measured against.

For one record (road, speed, seed) the whole damping sequence ``c_0 .. c_{n-1}`` of the semi-active
seat is solved as **one** nonlinear program with the true base (seat-mount) acceleration known for
the whole record -- no causality, no prediction error, no horizon -- under the limits every
controller has:

* the damping bounds ``c_min <= c_k <= c_max`` (eq. 5.17-5.19),
* the control update interval ``dt`` (one damping value held over each control step, as the
  closed-loop simulators apply a controller's command),
* the seat's physical stroke limit: the bump stops of Fig. B.2 are in the model
  (:func:`ride_opt.models.seat.seat_spring_force`); the MPC's own stroke bound ``z_lim`` (E.12) is a
  design choice of those controllers, not a limit of the seat (passive and skyhook exceed it), so it
  is optional here (``z_lim_m``) and off by default: the bound is then below every controller,
  whatever stroke it uses.

Model (the one of :func:`ride_opt.analysis.seat_loop.simulate_seat`, so the NLP is exact for the
1-d.o.f. benchmark): the nonlinear 1-d.o.f. seat (eq. E.1-E.6 with the bump stops), integrated by
``substeps`` classical RK4 sub-steps per control step with ``c`` and the base acceleration held;
the seat acceleration of step ``k`` is ``a_k = -(F(z_k) + c_k v_k) / m`` at its start.

Objective: the ranking metric of ``mpc-bench`` (:func:`ride_opt.bench.mpc_suite.weighted_rms`),
the RMS of the ISO 2631-1 ``W_k``-weighted seat acceleration (ISO 2631-1:1997 §6.1, Annex A), with
the digital filter of :func:`ride_opt.comfort.digital_weighting_sos` at ``1/dt`` carried as states
of the NLP (each second-order section in transposed direct form II, as ``scipy.signal.sosfilt``),
so the objective is the metric itself, not a surrogate.  ``settle_s`` excludes a start-up window
as :func:`ride_opt.analysis.simulate.ride_metrics_time` does: the filter starts from rest at the
first step after it.

Transcription: multiple shooting with the control step as the stage, decisions per stage
``[u_k, z_{k+1}, v_{k+1}, s_{k+1}]`` (``u`` the damping scaled to [0, 1], ``s`` the filter states),
the stage map a CasADi ``Function.map`` so the NLP is built in O(1) symbolic size, the dynamics as
equalities (a banded Jacobian / KKT matrix), solved by IPOPT (MUMPS) with the exact Hessian of the
Lagrangian from CasADi's algorithmic differentiation.  The problem is non-convex (the damper force
``c v`` is bilinear), so IPOPT returns a local optimum; it starts from the passive run and, if
given, from other damping sequences (``starts``), and keeps the best, so the bound is at least as
good as every start.

Seat-base motion.  The record is the seat-mount acceleration of a passive 15-d.o.f. run
(:func:`ride_opt.analysis.simulate.record_seat_mount_acceleration`, the thesis' setting, §5.9)
sampled at the control steps.  In the full truck the seat's force on the 1471 kg cab changes that
motion a little, and the truck's metric is computed at the sub-step rate with the 100 Hz band
limit: :func:`full_truck_bound` replays the optimal sequence in the full truck and reports both,
the NLP's metric and the truck's, and their difference.
"""

import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ride_opt import validation as val
from ride_opt.control.base import DamperLimits, SeatController, SeatMeasurement
from ride_opt.errors import ParameterError
from ride_opt.models.seat import SeatParameters, seat_spring_force

__all__ = [
    "BOUND_RTOL",
    "SOLVED_STATUSES",
    "ClairvoyantBound",
    "DampingSequenceController",
    "EnsembleShares",
    "TruckBound",
    "cached_bound",
    "cached_truck_bound",
    "ensemble_shares",
    "full_truck_bound",
    "gain_share",
    "replay_seat_metric",
    "replay_substeps",
    "solve_clairvoyant",
    "wk_sections",
]

#: IPOPT status strings accepted as a solved bound
SOLVED_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: relative tolerance of the bound's metric: IPOPT's tol (1e-9 on the mean square normalised by the passive
#: one, i.e. ~5e-10 on the RMS) and the NLP-vs-replay agreement (the same RK4, sums in another order: ~1e-8
#: measured), with a margin of 10x
BOUND_RTOL = 1e-6
_CACHE: dict = {}
_CACHE_SIZE = 16


@dataclass(frozen=True)
class ClairvoyantBound:
    """The clairvoyant offline optimum of one record (:func:`solve_clairvoyant`).

    Attributes
    ----------
    vertical_g : float
        The NLP's ``W_k``-weighted RMS seat acceleration of the optimum, g (its own objective).
    replay_g : float
        The same damping sequence replayed by :func:`ride_opt.analysis.seat_loop.simulate_seat`
        and :func:`ride_opt.bench.mpc_suite.weighted_rms` (numpy/scipy), g.
    passive_g : float
        The passive run (``c = c_passive``) by the same replay, g.
    damping : ndarray
        The optimal damping at the control steps, N s/m.
    max_stroke_m : float
        Largest absolute stroke of the replayed optimum, m.
    bump_stop_contacts : int
        Bump-stop entries of the replayed optimum.
    rms_accel_m_s2 : float
        Unweighted RMS seat acceleration of the replayed optimum, m/s^2.
    status : str
        IPOPT's return status of the best start.
    solved : bool
        ``status`` in :data:`SOLVED_STATUSES`.
    iterations : int
        IPOPT iterations of the best start.
    n_steps, n_variables, n_constraints : int
        Control steps, NLP decisions and equality constraints.
    build_s, solve_wall_s, solve_cpu_s : float
        Wall time of building the NLP; wall and process-CPU time of the IPOPT solves (all starts).
    starts : tuple of (str, float, str)
        ``(start name, vertical_g reached, status)`` of every start.
    dt, settle_s : float
        Control step and excluded start-up window, s.
    z_lim_m : float or None
        The hard stroke bound imposed (None: only the bump stops of the model).
    metric : str
        ``"control"`` or ``"substep"`` (:func:`solve_clairvoyant`).
    """

    vertical_g: float
    replay_g: float
    passive_g: float
    damping: np.ndarray = field(repr=False)
    max_stroke_m: float
    bump_stop_contacts: int
    rms_accel_m_s2: float
    status: str
    solved: bool
    iterations: int
    n_steps: int
    n_variables: int
    n_constraints: int
    build_s: float
    solve_wall_s: float
    solve_cpu_s: float
    starts: tuple
    dt: float
    settle_s: float
    z_lim_m: float | None
    metric: str = "control"

    def to_dict(self) -> dict:
        """Plain values (the damping sequence summarised by its mean, min and max).

        Returns
        -------
        dict
        """
        return {"vertical_g": self.vertical_g, "replay_g": self.replay_g, "passive_g": self.passive_g,
                "damping_mean": float(np.mean(self.damping)), "damping_min": float(np.min(self.damping)),
                "damping_max": float(np.max(self.damping)), "max_stroke_m": self.max_stroke_m,
                "bump_stop_contacts": self.bump_stop_contacts, "rms_accel_m_s2": self.rms_accel_m_s2,
                "status": self.status, "solved": self.solved, "iterations": self.iterations,
                "n_steps": self.n_steps, "n_variables": self.n_variables, "n_constraints": self.n_constraints,
                "build_s": self.build_s, "solve_wall_s": self.solve_wall_s, "solve_cpu_s": self.solve_cpu_s,
                "starts": [list(s) for s in self.starts], "dt": self.dt, "settle_s": self.settle_s,
                "z_lim_m": self.z_lim_m, "metric": self.metric}


@dataclass(frozen=True)
class TruckBound:
    """The clairvoyant optimum of a full-truck record and its replay in the truck (:func:`full_truck_bound`).

    Attributes
    ----------
    nlp : ClairvoyantBound
        The optimum on the recorded seat-mount acceleration of the passive truck run.
    truck_g : float
        ``W_k`` RMS of the seat when the best sequence (``nlp``'s, or a re-solve's, ``base_iterations``) is
        replayed in the full 15-d.o.f. truck (:func:`ride_opt.analysis.simulate.simulate`, its metric), g:
        the value reported as the bound.
    truck_passive_g : float
        The passive truck run's metric, g.
    truck_total_g : float
        The replay's combined vertical and fore-aft value (eq. 3.18), g.
    truck_max_stroke_m : float
        Largest seat stroke of the replay, m.
    truck_bump_stop_contacts : int
        Bump-stop entries of the replay.
    discrepancy_pct : float
        ``100 (replay - nlp.vertical_g) / nlp.vertical_g`` for the truck replay of ``nlp``'s own sequence:
        the seat's reaction on the cab (and, with ``metric="control"``, the sub-step base motion and metric)
        that the 1-d.o.f. NLP does not see.
    passive_discrepancy_pct : float
        The same for the passive run (the part due to the sub-step base motion and metric alone,
        as the passive record is the truck's own).
    base_iterations : tuple of (float, float)
        ``(NLP g, truck replay g)`` of the first solve and of each re-solve on the replay's base motion.
    """

    nlp: ClairvoyantBound
    truck_g: float
    truck_passive_g: float
    truck_total_g: float
    truck_max_stroke_m: float
    truck_bump_stop_contacts: int
    discrepancy_pct: float
    passive_discrepancy_pct: float
    base_iterations: tuple = ()

    def to_dict(self) -> dict:
        """Plain values, the NLP's under ``"nlp"``.

        Returns
        -------
        dict
        """
        return {"nlp": self.nlp.to_dict(), "truck_g": self.truck_g, "truck_passive_g": self.truck_passive_g,
                "truck_total_g": self.truck_total_g, "truck_max_stroke_m": self.truck_max_stroke_m,
                "truck_bump_stop_contacts": self.truck_bump_stop_contacts,
                "discrepancy_pct": self.discrepancy_pct, "passive_discrepancy_pct": self.passive_discrepancy_pct,
                "base_iterations": [list(h) for h in self.base_iterations]}


class DampingSequenceController(SeatController):
    """Open-loop playback of a damping sequence: ``c_k`` at control step ``k`` (the bound's replay).

    Parameters
    ----------
    damping : array_like
        Damping at the control steps, N s/m (held at the last value past its end).
    limits : DamperLimits
    dt : float
        Control step, s.
    """

    name = "clairvoyant"

    def __init__(self, damping: npt.ArrayLike, limits: DamperLimits | None = None, dt: float = 0.01) -> None:
        super().__init__(limits, dt)
        self.damping = np.asarray(damping, dtype=float).ravel()
        if self.damping.size < 1 or not np.all(np.isfinite(self.damping)):
            raise ParameterError("damping", f"array of {self.damping.size} values", "at least one finite value")
        self._k = 0

    def reset(self) -> None:
        """Restart the playback at step 0."""
        self._k = 0

    def step(self, meas: SeatMeasurement) -> float:
        """The next damping of the sequence, N s/m.

        Parameters
        ----------
        meas : SeatMeasurement
            Ignored (open loop).

        Returns
        -------
        float
        """
        c = self.damping[min(self._k, self.damping.size - 1)]
        self._k += 1
        return float(c)


def wk_sections(dt: float) -> np.ndarray:
    """Second-order sections of the digital ``W_k`` filter at ``1/dt`` (the metric's filter).

    Parameters
    ----------
    dt : float
        Sample step, s.

    Returns
    -------
    ndarray, shape (n_sections, 6)
        ``[b0, b1, b2, 1, a1, a2]`` rows (:func:`ride_opt.comfort.digital_weighting_sos`).
    """
    from ride_opt.comfort.weighting import digital_weighting_sos

    return np.asarray(digital_weighting_sos("Wk", 1.0 / dt), dtype=float)


def _filter_step(sos, s, a):
    """One sample of the cascaded sections (transposed direct form II): ``(output, next states)``."""
    import casadi as ca

    x = a
    nxt = []
    for j, (b0, b1, b2, _, a1, a2) in enumerate(sos):
        s1, s2 = s[2 * j], s[2 * j + 1]
        y = b0 * x + s1
        nxt += [b1 * x - a1 * y + s2, b2 * x - a2 * y]
        x = y
    return x, ca.vertcat(*nxt)


def _stage_function(seat: SeatParameters, dt: float, substeps: int, sos: np.ndarray, c_min: float, span: float,
                    metric: str = "control"):
    """CasADi stage map ``F(X[2+ns], u, w, on) -> (X_next, a_w)`` of the NLP (module notes).

    ``metric="control"``: ``w`` is the base acceleration of the step (held over it), ``a_w`` the weighted
    acceleration at the step's start.  ``metric="substep"``: ``w`` holds one base acceleration per sub-step
    (each held over its sub-step) and ``a_w`` the weighted acceleration at every sub-step's start (the
    filter ``sos`` at the sub-step rate).
    """
    import casadi as ca

    ns = 2 * sos.shape[0]
    X = ca.SX.sym("X", 2 + ns)
    per_sub = metric == "substep"
    u, w, on = ca.SX.sym("u"), ca.SX.sym("w", substeps if per_sub else 1), ca.SX.sym("on")
    m, k, stop = seat.mass_kg, seat.k_N_per_m, seat.bump_stop
    c = c_min + span * u
    z, v, s_f = X[0], X[1], X[2:]
    h = dt / substeps
    outs = []

    def vdot(zz: Any, vv: Any, wj: Any) -> Any:
        return -(seat_spring_force(zz, k, stop) + c * vv) / m - wj

    for j in range(substeps):          # the RK4 of simulate_seat, term by term
        if j == 0 or per_sub:
            a_s = -(seat_spring_force(z, k, stop) + c * v) / m  # type: ignore[operator]
            yw, s_f = _filter_step(sos, s_f, a_s)
            outs.append(on * yw)
        wj = w[j] if per_sub else w[0]
        k1z, k1v = v, vdot(z, v, wj)
        k2z, k2v = v + 0.5 * h * k1v, vdot(z + 0.5 * h * k1z, v + 0.5 * h * k1v, wj)
        k3z, k3v = v + 0.5 * h * k2v, vdot(z + 0.5 * h * k2z, v + 0.5 * h * k2v, wj)
        k4z, k4v = v + h * k3v, vdot(z + h * k3z, v + h * k3v, wj)
        z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    X_next = ca.vertcat(z, v, on * s_f)
    return ca.Function("clairvoyant_stage", [X, u, w, on], [X_next, ca.vertcat(*outs)], ["X", "u", "w", "on"],
                       ["X_next", "a_w"])


def replay_substeps(base_sub: npt.ArrayLike, damping: npt.ArrayLike, dt: float, seat: SeatParameters | None = None,
                    settle_s: float = 0.0, substeps: int = 4) -> tuple:
    """Numpy replay of a damping sequence with the base acceleration and the metric at the sub-step rate.

    The seat of :func:`ride_opt.analysis.seat_loop.simulate_seat` (RK4, ``c`` held over the control step),
    the base held over each sub-step, the seat acceleration sampled at every sub-step's start (as the truck
    simulator records it) and weighted by ``scipy.signal.sosfilt`` with the ``W_k`` filter at
    ``substeps / dt`` (:func:`ride_opt.comfort.weight_signal`).

    Parameters
    ----------
    base_sub : array_like
        Base acceleration at the sub-steps, m/s^2 (``substeps`` per control step).
    damping : array_like
        Damping at the control steps, N s/m.
    dt : float
        Control step, s.
    seat : SeatParameters, optional
    settle_s : float
        Excluded start-up window, s.
    substeps : int

    Returns
    -------
    (float, ndarray, ndarray)
        ``W_k`` RMS (in the benchmark's g), the seat acceleration and the stroke at the sub-steps.
    """
    from ride_opt.bench.mpc_suite import G
    from ride_opt.comfort import weight_signal

    seat = seat if seat is not None else SeatParameters()
    wsub = np.asarray(base_sub, dtype=float).ravel()
    c_all = np.repeat(np.clip(np.asarray(damping, dtype=float).ravel(), seat.c_min, seat.c_max), substeps)
    if c_all.size != wsub.size:
        raise ParameterError("base_sub", f"{wsub.size} samples", f"{c_all.size} ({substeps} per control step)")
    m, k, stop = seat.mass_kg, seat.k_N_per_m, seat.bump_stop
    h = dt / substeps
    z = v = 0.0
    a = np.zeros(wsub.size)
    zz = np.zeros(wsub.size)

    def acc(zq: Any, vq: Any, c: Any) -> Any:
        return -(float(seat_spring_force(zq, k, stop)) + c * vq) / m

    for i in range(wsub.size):
        c, wj = c_all[i], wsub[i]
        a[i], zz[i] = acc(z, v, c), z
        k1z, k1v = v, acc(z, v, c) - wj
        k2z, k2v = v + 0.5 * h * k1v, acc(z + 0.5 * h * k1z, v + 0.5 * h * k1v, c) - wj
        k3z, k3v = v + 0.5 * h * k2v, acc(z + 0.5 * h * k2z, v + 0.5 * h * k2v, c) - wj
        k4z, k4v = v + h * k3v, acc(z + h * k3z, v + h * k3v, c) - wj
        z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    n0 = round(settle_s / dt) * substeps
    aw = weight_signal(a[n0:], substeps / dt, "Wk")
    return float(np.sqrt(np.mean(aw**2))) / G, a, zz


def replay_seat_metric(base_accel: npt.ArrayLike, damping: npt.ArrayLike, dt: float,
                       seat: SeatParameters | None = None, settle_s: float = 0.0, substeps: int = 4) -> tuple:
    """Independent replay of a damping sequence on the 1-d.o.f. seat (numpy RK4 + scipy filter).

    Runs :func:`ride_opt.analysis.seat_loop.simulate_seat` with a :class:`DampingSequenceController`
    and takes the metric by :func:`ride_opt.bench.mpc_suite.weighted_rms` -- the benchmark's own
    code, sharing nothing with the NLP but the seat parameters.

    Parameters
    ----------
    base_accel : array_like
        Seat-mount acceleration at the control steps, m/s^2.
    damping : array_like
        Damping at the control steps, N s/m.
    dt : float
        Control step, s.
    seat : SeatParameters, optional
    settle_s : float
        Start-up window excluded from the metric, s.
    substeps : int
        RK4 sub-steps per control step.

    Returns
    -------
    (float, SeatRunResult)
        The ``W_k`` RMS, g, and the run.
    """
    from ride_opt.analysis.seat_loop import simulate_seat
    from ride_opt.bench.mpc_suite import G, weighted_rms

    seat = seat if seat is not None else SeatParameters()
    lim = DamperLimits(c_min=seat.c_min, c_max=seat.c_max, c_passive=seat.c_passive)
    res = simulate_seat(DampingSequenceController(damping, lim, dt), base_accel, dt, seat=seat, substeps=substeps)
    n0 = round(settle_s / dt)
    wrms, _ = weighted_rms(res.seat_accel[n0:], dt)
    return wrms / G, res


def _cpu() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def solve_clairvoyant(base_accel: npt.ArrayLike, dt: float = 0.01, seat: SeatParameters | None = None,
                      settle_s: float = 0.0, z_lim_m: float | None = None, substeps: int = 4,
                      starts: dict | None = None, tol: float = 1e-9, max_iter: int = 500,
                      print_level: int = 0, metric: str = "control", passive_start: bool = True) -> ClairvoyantBound:
    """Solve the clairvoyant offline optimum of one record (module notes) with IPOPT.

    Parameters
    ----------
    base_accel : array_like
        True seat-mount acceleration at the control steps, m/s^2 (the whole record); with
        ``metric="substep"`` at the sub-steps (``substeps`` samples per control step).
    dt : float
        Control step = stage of the NLP, s (below 0.036 s for the ``W_k`` filter).
    seat : SeatParameters, optional
        Seat, driver and damper limits ``c_min``, ``c_max``, ``c_passive`` (default Table A.2/A.4).
    settle_s : float
        Start-up window excluded from the objective, s (0 in ``mpc-bench``, 2 in the truck runs).
    z_lim_m : float, optional
        Hard stroke bound ``|z_k| <= z_lim`` (E.12); None (default): only the bump stops of the model.
    substeps : int
        RK4 sub-steps per control step (as the simulator).
    starts : dict of str -> array_like, optional
        Further initial damping sequences (e.g. a controller's); the passive start is always run.
    tol : float
        IPOPT ``tol`` on the objective normalised by the passive one.
    max_iter : int
        IPOPT iteration limit per start.
    print_level : int
        IPOPT print level.
    metric : {"control", "substep"}
        The metric's samples: at the control steps (``mpc-bench``'s 1-d.o.f. rows, exact for them), or at
        every sub-step with the base acceleration per sub-step (the truck simulator's metric,
        :func:`full_truck_bound`); ``replay_g`` is then :func:`replay_substeps`'s.
    passive_start : bool
        Also start from the passive sequence (default; ``False`` needs ``starts``).

    Returns
    -------
    ClairvoyantBound
    """
    import casadi as ca

    from ride_opt.bench.mpc_suite import G  # the benchmark's g (its vertical_g)

    seat = seat if seat is not None else SeatParameters()
    dt = val.positive("dt", dt, "s")
    val.one_of("metric", metric, ("control", "substep"))
    substeps = val.positive_int("substeps", substeps)
    per_sub = metric == "substep"
    w = np.asarray(base_accel, dtype=float).ravel()
    if w.size < 2 or not np.all(np.isfinite(w)) or (per_sub and w.size % substeps):
        raise ParameterError("base_accel", f"array of {w.size} samples", "at least 2 finite samples"
                             + (f", {substeps} per control step" if per_sub else ""))
    n = w.size // substeps if per_sub else w.size
    W = w.reshape(n, substeps).T if per_sub else w[None, :]     # the stage inputs, one column a step
    n0 = round(val.non_negative("settle_s", settle_s, "s") / dt)
    if n0 >= n - 1:
        raise ParameterError("settle_s", settle_s, f"less than the record ({n * dt:g} s)")
    if z_lim_m is not None:
        z_lim_m = val.positive("z_lim_m", z_lim_m, "m")
    sos = wk_sections(dt / substeps if per_sub else dt)
    ns = 2 * sos.shape[0]
    nx = 2 + ns
    c_min, c_max = seat.c_min, seat.c_max
    span = c_max - c_min
    # span = 0 (the bounds collapsed) leaves the NLP with states only: it then returns the passive run
    on = (np.arange(n) >= n0).astype(float)

    t_build = time.perf_counter()
    F = _stage_function(seat, dt, substeps, sos, c_min, span, metric)
    V = ca.MX.sym("V", (1 + nx) * n)
    Vm = ca.reshape(V, 1 + nx, n)
    U = Vm[0, :]
    Xn = Vm[1:, :]
    X0 = ca.DM.zeros(nx, 1)
    Xprev = ca.horzcat(X0, Xn[:, :n - 1])
    # MX over a serial map: the NLP's symbolic size (and build time) does not grow with the record
    Xnext, Y = F.map(n, "serial")(Xprev, U, ca.DM(W), ca.DM(on).T)
    n_eff = (n - n0) * (substeps if per_sub else 1)

    def replay(seq: Any) -> Any:
        if per_sub:
            g_r, a_r, z_r = replay_substeps(w, seq, dt, seat, settle_s, substeps)
            from ride_opt.models.seat import count_contacts
            return g_r, (float(np.max(np.abs(z_r))), count_contacts(z_r, seat.bump_stop.z_linear_m),
                         float(np.sqrt(np.mean(a_r**2))))
        g_r, run_r = replay_seat_metric(w, seq, dt, seat, settle_s, substeps)
        return g_r, (run_r.max_stroke, run_r.bump_stop_contacts, run_r.rms_accel)

    # scale: the objective is the mean square of the weighted acceleration over the passive one
    passive_g, _ = replay(np.full(n, seat.c_passive))
    J_ref = max((passive_g * G) ** 2, 1e-12)
    J = ca.sumsqr(Y) / (n_eff * J_ref)
    g = ca.reshape(Xnext - Xn, -1, 1)
    lbx = np.full((1 + nx, n), -np.inf)
    ubx = np.full((1 + nx, n), np.inf)
    lbx[0], ubx[0] = 0.0, 1.0
    if z_lim_m is not None:
        lbx[1], ubx[1] = -z_lim_m, z_lim_m
    opts: dict[str, Any] = {"ipopt.tol": tol, "ipopt.max_iter": int(max_iter), "ipopt.print_level": int(print_level),
            "print_time": False, "ipopt.linear_solver": "mumps", "ipopt.mu_strategy": "monotone",
            "ipopt.sb": "yes"}
    solver = ca.nlpsol("clairvoyant", "ipopt", {"x": V, "f": J, "g": g}, opts)  # type: ignore[dict-item]
    build_s = time.perf_counter() - t_build

    # initial guesses: the state trajectory of each start's damping through the stage map itself
    Facc = F.mapaccum(n)
    inits = {"passive": np.full(n, seat.c_passive)} if passive_start or not starts else {}
    for name, seq in (starts or {}).items():
        seq = np.clip(np.asarray(seq, dtype=float).ravel(), c_min, c_max)
        if seq.size != n:
            raise ParameterError(f"starts[{name!r}]", f"{seq.size} values", f"{n} (one per control step)")
        inits[name] = seq
    results = []
    wall0, cpu0 = time.perf_counter(), _cpu()
    for name, seq in inits.items():
        u0 = (seq - c_min) / span if span > 0 else np.zeros(n)
        Xs, _ = Facc(X0, ca.DM(u0).T, ca.DM(W), ca.DM(on).T)
        v0 = np.vstack([u0[None, :], np.array(Xs)]).ravel(order="F")
        sol = solver(x0=v0, lbx=lbx.ravel(order="F"), ubx=ubx.ravel(order="F"), lbg=0.0, ubg=0.0)
        st = solver.stats()
        Vopt = np.array(sol["x"]).ravel().reshape(n, 1 + nx).T
        results.append((float(sol["f"]), name, st["return_status"], int(st.get("iter_count", -1)), Vopt))
    solve_wall, solve_cpu = time.perf_counter() - wall0, _cpu() - cpu0
    solved = [r for r in results if r[2] in SOLVED_STATUSES]
    best = min(solved or results, key=lambda r: r[0])
    f_best, _, status, iters, Vopt = best
    damping = c_min + span * np.clip(Vopt[0], 0.0, 1.0)
    replay_g, (max_stroke, contacts, rms_a) = replay(damping)
    return ClairvoyantBound(
        vertical_g=float(np.sqrt(f_best * J_ref) / G), replay_g=replay_g, passive_g=passive_g, damping=damping,
        max_stroke_m=max_stroke, bump_stop_contacts=int(contacts),
        rms_accel_m_s2=rms_a, status=status, solved=status in SOLVED_STATUSES, iterations=iters,
        n_steps=n, n_variables=int(V.numel()), n_constraints=int(g.numel()), build_s=build_s,
        solve_wall_s=solve_wall, solve_cpu_s=solve_cpu,
        starts=tuple((r[1], float(np.sqrt(r[0] * J_ref) / G), r[2]) for r in results),
        dt=dt, settle_s=float(settle_s), z_lim_m=z_lim_m, metric=metric)


def _remember(key, make):
    """The cached value of ``key`` or ``make()`` stored under it (at most :data:`_CACHE_SIZE` entries)."""
    if key not in _CACHE:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = make()
    return _CACHE[key]


def _starts_key(starts):
    import hashlib

    return tuple(sorted((k, hashlib.sha1(np.ascontiguousarray(v, dtype=float).tobytes()).hexdigest())
                        for k, v in (starts or {}).items()))


def cached_bound(base_accel: npt.ArrayLike, dt: float, seat: SeatParameters, settle_s: float = 0.0,
                 starts: dict | None = None) -> ClairvoyantBound:
    """:func:`solve_clairvoyant` remembered per record (problems sharing a record share its solve).

    Parameters
    ----------
    base_accel : array_like
        Seat-mount acceleration at the control steps, m/s^2.
    dt : float
        Control step, s.
    seat : SeatParameters
    settle_s : float
        Excluded start-up window, s.
    starts : dict, optional
        Further initial damping sequences.

    Returns
    -------
    ClairvoyantBound
    """
    import hashlib

    w = np.ascontiguousarray(base_accel, dtype=float).ravel()
    key = ("seat", hashlib.sha1(w.tobytes()).hexdigest(), float(dt), seat, float(settle_s), _starts_key(starts))
    return _remember(key, lambda: solve_clairvoyant(w, dt, seat, settle_s=settle_s, starts=starts))


def cached_truck_bound(truck: Any, road: str, speed_mph: float, duration_s: float, seed: int,
                       dt: float = 0.01, metric: str = "substep") -> "TruckBound":
    """:func:`full_truck_bound` remembered per truck, road, speed, duration, seed and step.

    Parameters
    ----------
    truck : TruckParameters
    road : str
    speed_mph, duration_s : float
    seed : int
    dt : float
    metric : {"substep", "control"}

    Returns
    -------
    TruckBound
    """
    key = ("truck", repr(truck), road, float(speed_mph), float(duration_s), int(seed), float(dt), metric)
    return _remember(key, lambda: full_truck_bound(truck, road, speed_mph, duration_s, seed, dt, metric=metric))


def full_truck_bound(truck: Any, road: str, speed_mph: float, duration_s: float, seed: int, dt: float = 0.01,
                     settle_s: float = 2.0, starts: dict | None = None, metric: str = "substep",
                     base_iterations: int = 1, **solve_kw) -> TruckBound:
    """Clairvoyant optimum of a full-truck record, replayed in the full 15-d.o.f. truck.

    The seat is driven in the NLP by the seat-mount acceleration of the passive truck run of the same
    road and seed (the base motion of :func:`ride_opt.analysis.simulate.record_seat_mount_acceleration`,
    at every sub-step with ``metric="substep"``, the default: the NLP's metric is then sampled as the
    truck's, at the sub-steps); the optimal
    sequence is then played back by :class:`DampingSequenceController` in
    :func:`ride_opt.analysis.simulate.simulate`, whose metric (``weighted_rms_g["vertical"]``, the
    truck runs' ranking metric) is the bound reported.

    Parameters
    ----------
    truck : TruckParameters or str
        Truck (or a truck file name).
    road : str
        Registered road.
    speed_mph : float
        Speed, mph.
    duration_s : float
        Record length, s.
    seed : int
        Road seed.
    dt : float
        Control step, s.
    settle_s : float
        Start-up window excluded (the truck metric's, :func:`ride_opt.analysis.simulate.simulate`).
    starts : dict, optional
        Further initial damping sequences (:func:`solve_clairvoyant`).
    metric : {"substep", "control"}
        The NLP's base motion and metric samples (:func:`solve_clairvoyant`).
    base_iterations : int
        Re-solves on the seat-mount motion of the truck replay of the previous optimum (the seat's
        reaction on the cab), each from the previous optimum, kept while the truck replay improves.
    **solve_kw
        Passed to :func:`solve_clairvoyant`.

    Returns
    -------
    TruckBound
    """
    from ride_opt.analysis.simulate import simulate
    from ride_opt.params import TruckParameters, load_truck
    from ride_opt.units import MPH

    val.one_of("metric", metric, ("control", "substep"))
    P = truck if isinstance(truck, TruckParameters) else load_truck(truck)
    substeps = 4
    pas = simulate(P, road, speed_mph * MPH, duration_s, seed=seed, dt=dt, substeps=substeps, settle_s=settle_s)
    w_sub = pas.outputs["seat_mount_accel"]        # the passive truck's seat-mount acceleration, every sub-step
    w = w_sub if metric == "substep" else w_sub[::substeps].copy()
    nlp = solve_clairvoyant(w, dt, P.seat, settle_s=settle_s, starts=starts, substeps=substeps, metric=metric,
                            **solve_kw)
    seat = P.seat
    lim = DamperLimits(c_min=seat.c_min, c_max=seat.c_max, c_passive=seat.c_passive)

    def replay(seq: Any) -> Any:
        return simulate(P, road, speed_mph * MPH, duration_s, seed=seed, controller=DampingSequenceController(
            seq, lim, dt), dt=dt, substeps=substeps, settle_s=settle_s)

    sim = first_sim = replay(nlp.damping)
    history = [(nlp.vertical_g, sim.metrics["weighted_rms_g"]["vertical"])]
    seq = nlp.damping
    for _ in range(int(base_iterations)):
        # the seat's reaction on the cab: solve again on the base motion the best sequence so far produces in
        # the truck, from that sequence; a re-solve is kept only if its truck replay is better
        w_it = sim.outputs["seat_mount_accel"]
        w_it = w_it if metric == "substep" else w_it[::substeps].copy()
        nxt = solve_clairvoyant(w_it, dt, P.seat, settle_s=settle_s, starts={"previous": seq},
                                substeps=substeps, metric=metric, passive_start=False, **solve_kw)
        sim_n = replay(nxt.damping)
        history.append((nxt.vertical_g, sim_n.metrics["weighted_rms_g"]["vertical"]))
        if not nxt.solved or history[-1][1] >= min(h[1] for h in history[:-1]):
            break
        seq, sim = nxt.damping, sim_n
    from ride_opt.bench.mpc_suite import (
        G as bench_g,  # nlp values are in the benchmark's g
    )

    tg = sim.metrics["weighted_rms_g"]["vertical"]
    pg = pas.metrics["weighted_rms_g"]["vertical"]
    t_ms2 = first_sim.metrics["weighted_rms_m_s2"]["vertical"]
    p_ms2 = pas.metrics["weighted_rms_m_s2"]["vertical"]
    return TruckBound(nlp=nlp, truck_g=tg, truck_passive_g=pg, truck_total_g=sim.metrics["weighted_rms_g"]["total"],
                      truck_max_stroke_m=sim.metrics["max_seat_stroke_m"],
                      truck_bump_stop_contacts=int(sim.metrics["bump_stop_contacts"]),
                      discrepancy_pct=100.0 * (t_ms2 / (nlp.vertical_g * bench_g) - 1.0),
                      passive_discrepancy_pct=100.0 * (p_ms2 / (nlp.passive_g * bench_g) - 1.0),
                      base_iterations=tuple(history))


def gain_share(passive: float | None, controller: float | None, bound: float | None) -> float | None:
    """Share of the achievable gain over passive a controller reaches, %.

    ``100 (passive - controller) / (passive - bound)``: 100 % is the clairvoyant optimum, 0 % passive,
    negative worse than passive.

    Parameters
    ----------
    passive, controller, bound : float or None
        The metric of the passive run, the controller and the bound (same units).

    Returns
    -------
    float or None
        None if a value is missing or the bound gains nothing over passive.
    """
    if passive is None or controller is None or bound is None:
        return None
    gain = passive - bound
    if not gain > 0:
        return None
    return 100.0 * (passive - controller) / gain


@dataclass(frozen=True)
class EnsembleShares:
    """A controller ensemble on the full truck with the clairvoyant bound of every seed (:func:`ensemble_shares`).

    Attributes
    ----------
    road : str
    speed_mph, duration_s, dt : float
    seeds : tuple of int
    truck : str
        Truck name.
    passive_g, bound_g, bound_nlp_g : tuple of float
        Per seed: the passive truck run, the bound's truck replay (reported) and the NLP's own value, g.
    controller_g : dict of str -> tuple of float
        Per controller and seed: the closed-loop truck metric, g.
    share_pct : dict of str -> float
        Per controller: ``100 sum_s (p_s - x_s) / sum_s (p_s - b_s)``, paired by seed.
    seed_share_pct : dict of str -> tuple of float
        Per controller and seed: ``100 (p_s - x_s) / (p_s - b_s)``.
    discrepancy_pct : tuple of float
        Per seed: the truck replay vs the NLP (:attr:`TruckBound.discrepancy_pct`).
    bound_solve_cpu_s : tuple of float
        Per seed: CPU time of the NLP solve, s.
    bound_status : tuple of str
        Per seed: IPOPT status.
    """

    road: str
    speed_mph: float
    duration_s: float
    dt: float
    seeds: tuple
    truck: str
    passive_g: tuple
    bound_g: tuple
    bound_nlp_g: tuple
    controller_g: dict
    share_pct: dict
    seed_share_pct: dict
    discrepancy_pct: tuple
    bound_solve_cpu_s: tuple
    bound_status: tuple

    def to_dict(self) -> dict:
        """Plain values.

        Returns
        -------
        dict
        """
        from dataclasses import asdict

        return asdict(self)

    def markdown(self) -> list:
        """Markdown lines: one row per controller (best first) and the bound's row.

        Returns
        -------
        list of str
        """
        n = len(self.seeds)
        mean = {k: float(np.mean(v)) for k, v in self.controller_g.items()}
        lines = [("| controller | weighted vertical RMS, g (mean) | share of the clairvoyant gain over passive "
                 "(paired, mean of seeds) | per-seed share min / max |"), "|---|---|---|---|"]
        for name in sorted(mean, key=lambda n: mean[n]):
            s = self.seed_share_pct[name]
            lines.append(f"| {name} | {mean[name]:.4f} | {self.share_pct[name]:.1f} % | "
                         f"{min(s):.1f} / {max(s):.1f} % |")
        lines.append(f"| **clairvoyant** (truck replay; NLP {np.mean(self.bound_nlp_g):.4f}) | "
                     f"{np.mean(self.bound_g):.4f} | 100 % | |")
        lines.append(f"| passive | {np.mean(self.passive_g):.4f} | 0 % | |")
        lines.append(f"\n{self.road} {self.speed_mph:g} mph, {n} seeds x {self.duration_s:g} s, truck {self.truck}; "
                     f"replay vs NLP {min(self.discrepancy_pct):+.2f} .. {max(self.discrepancy_pct):+.2f} %; "
                     f"NLP solve CPU {np.mean(self.bound_solve_cpu_s):.0f} s per record (mean); "
                     f"IPOPT: {', '.join(sorted(set(self.bound_status)))}")
        return lines


def ensemble_shares(road: str, speed_mph: float, seeds: tuple, duration_s: float,
                    controllers: tuple = ("skyhook", "fuzzy", "lqg", "preview_mpc"), truck: str = "baseline_rear_cab",
                    dt: float = 0.01, progress: Any = None) -> EnsembleShares:
    """Run a controller ensemble in the full truck and the clairvoyant bound of each seed; shares paired by seed.

    Each controller runs as in the controller ensembles (``problems/sweeps/gravel_controllers.toml``:
    :func:`ride_opt.analysis.simulate.simulate` with the registry controller for the truck, MPCs with the
    exact preview of the passive run); the bound is :func:`full_truck_bound` (its truck replay).

    Parameters
    ----------
    road : str
    speed_mph : float
    seeds : tuple of int
    duration_s : float
        Record length per seed, s.
    controllers : tuple of str
        Registry controllers (passive is always run, by the bound).
    truck : str
        Truck file name.
    dt : float
        Control step, s.
    progress : callable, optional
        Called with a one-line message after each run.

    Returns
    -------
    EnsembleShares
    """
    from ride_opt.analysis.simulate import simulate
    from ride_opt.control.registry import controller_for_truck
    from ride_opt.params import load_truck
    from ride_opt.units import MPH

    P = load_truck(truck)
    seeds = tuple(int(s) for s in seeds)
    bounds = []
    cg: dict[str, list[Any]] = {c: [] for c in controllers}
    for s in seeds:
        tb = full_truck_bound(P, road, speed_mph, duration_s, s, dt)
        bounds.append(tb)
        if progress:
            progress(f"{road} seed {s}: bound {tb.truck_g:.4f} g (NLP {tb.nlp.vertical_g:.4f}, "
                     f"{tb.nlp.solve_cpu_s:.0f} s CPU, {tb.nlp.status}), passive {tb.truck_passive_g:.4f}")
        for c in controllers:
            sim = simulate(P, road, speed_mph * MPH, duration_s, seed=s, controller=controller_for_truck(c, P, dt=dt),
                           dt=dt)
            cg[c].append(float(sim.metrics["weighted_rms_g"]["vertical"]))
            if progress:
                progress(f"{road} seed {s}: {c} {cg[c][-1]:.4f}")
    p = np.array([b.truck_passive_g for b in bounds])
    b = np.array([x.truck_g for x in bounds])
    share = {c: float(100.0 * np.sum(p - np.array(v)) / np.sum(p - b)) for c, v in cg.items()}
    seed_share = {c: tuple(float(x) for x in 100.0 * (p - np.array(v)) / (p - b)) for c, v in cg.items()}
    return EnsembleShares(
        road=road, speed_mph=float(speed_mph), duration_s=float(duration_s), dt=float(dt), seeds=seeds, truck=truck,
        passive_g=tuple(p.tolist()), bound_g=tuple(b.tolist()), bound_nlp_g=tuple(x.nlp.vertical_g for x in bounds),
        controller_g={c: tuple(v) for c, v in cg.items()}, share_pct=share, seed_share_pct=seed_share,
        discrepancy_pct=tuple(x.discrepancy_pct for x in bounds),
        bound_solve_cpu_s=tuple(x.nlp.solve_cpu_s for x in bounds), bound_status=tuple(x.nlp.status for x in bounds))
