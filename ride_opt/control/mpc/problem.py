"""The seat-MPC optimal control problem (thesis §5.9, app. E) and its one transcription.

:class:`SeatMPCProblem` describes the problem -- seat model and its exact ZOH discretisation
(eq. E.8), ``dt``, horizon, stage cost (the seat acceleration, eq. E.9, or the ISO 2631-1
``W_k``-weighted one, eq. 5.29-5.30 / E.31-E.43, with its filter states), the ``W_k`` terminal
cost, the damper-rate term, the stroke bound E.12 (hard, or soft with an L1 / L-infinity slack),
the damping bounds (E.11 holds by construction with the damping coefficient as decision), move
blocking -- and :func:`transcribe` writes it, once, in least-squares form

.. math::

    \\min_y \\; \\|R(y, p)\\|^2 + q^T y \\quad \\text{s.t.} \\; l_g \\le g(y, p) \\le u_g, \\;
    l_y \\le y \\le u_y

with the parameters ``p = [z0, v0, w_0..w_{N-1}, u_prev, x_a0]``.  It is the only prediction loop
of the package: the IPOPT NLP, the Gauss-Newton SQP (compiled, ``qrqp``) and the QP real-time
iteration (OSQP, DAQP) of :mod:`ride_opt.control.mpc.solvers` are all built from it.

Residuals, per prediction step ``i`` in order: the stage cost (``a_s(i)``, or ``a_w(i+1) = C_w
x_a(i+1)``), the stroke penalty near the limit ``sqrt(w_z) max(0, |z_{i+1}|/z_lim - z_soft)`` if
``stroke_weight > 0``, and at the first step of every damping block ``sqrt(rho) (u_b - u_{b-1})``;
last, ``sqrt(terminal_weight) L' x_a(N)`` with ``L L' = P`` the free-response energy of ``W_k``
(:func:`free_response_energy`).  Soft problems add the slacks ``sigma`` (``s = slack_scale
sigma``): one per step (L1) or one for the horizon (L-infinity), with the rows ``-1 - s <= z_i /
z_lim <= 1 + s`` and the cost ``slack_weight s``.

Forms: ``"condensed"`` (decisions: the damping blocks; states eliminated by the ZOH map, E.14) and
``"stagewise"`` (multiple shooting: ``u_0, X_1, u_1, X_2, ...`` with ``X = [z, v, x_a]`` and the
dynamics as equalities; one decision per step, so no move blocking), and ``"multiple_shooting"`` (the
same with ``X = [z, v]``, the ``W_k`` states eliminated: the IPOPT NLP).
"""

from dataclasses import dataclass, fields

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt import validation as val
from ride_opt.control.base import DamperLimits
from ride_opt.control.mpc.seat_step import seat_acceleration, seat_zoh_step_expr, wk_discrete
from ride_opt.errors import ParameterError
from ride_opt.models.seat import SeatParameters

__all__ = ["SeatMPCProblem", "Transcription", "transcribe", "free_response_energy", "default_blocks",
           "DEFAULT_BLOCKS"]

#: damping blocks of the N = 50 preview MPC: 10 decisions, the first blocks one step
DEFAULT_BLOCKS = (1, 1, 1, 2, 2, 3, 4, 6, 10, 20)


def default_blocks(N: int) -> tuple:
    """Block lengths for horizon ``N``: :data:`DEFAULT_BLOCKS` scaled to sum to ``N`` (first blocks 1)."""
    if N == sum(DEFAULT_BLOCKS):
        return DEFAULT_BLOCKS
    out, left, b = [], N, 1.0
    while left > 0:
        n = min(left, max(1, int(round(b))))
        out.append(n)
        left -= n
        b *= 1.45
    return tuple(out)


def free_response_energy(A: npt.ArrayLike, C: npt.ArrayLike, doublings: int = 40) -> np.ndarray:
    """``P = sum_{k>=1} (A^k)' C' C A^k``: energy of the output's free response from a state.

    The terminal cost of the weighted MPC: the ``W_k``-weighted acceleration that the filter state
    left at the end of the horizon still produces after it.  Solved by Smith's doubling iteration
    (``P <- P + M' P M``, ``M <- M^2``), which stays accurate for the slow poles of the 0.4 Hz band
    limit where a Kronecker solve of the discrete Lyapunov equation is ill-conditioned;
    ``scipy.linalg.solve_discrete_lyapunov(A', A' C' C A)`` agrees to ~2e-13 (``tests/test_mpc.py``).
    """
    A = np.asarray(A, dtype=float)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    P = A.T @ C.T @ C @ A
    M = A.copy()
    for _ in range(doublings):
        P = P + M.T @ P @ M
        M = M @ M
        if np.max(np.abs(M)) < 1e-300:
            break
    return 0.5 * (P + P.T)


@dataclass(frozen=True)
class SeatMPCProblem:
    """The seat-MPC problem (see module notes); every solver takes any instance.

    Attributes
    ----------
    seat : SeatParameters
        The prediction model's seat (Table A.2/A.4).
    limits : DamperLimits
        Damping bounds ``[c_min, c_max]`` and ``c_passive`` (eq. 5.17-5.19).
    dt : float
        Control step, s (Table 5.3: 0.01).
    horizon : int
        Prediction = preview steps ``N`` (Table 5.3: 10).
    cost : {"accel", "wk"}
        Seat acceleration (eq. E.9) or its ``W_k``-weighted value (eq. 5.29, E.31).
    terminal_weight : float
        Weight of the ``W_k`` terminal cost ``x_a' P x_a`` ("wk" only; 0 = the thesis' cost).
    filter_state : {"carried", "reset"}
        ``W_k`` state at the start of each prediction: carried from the past, or zero (E.34).
    rate_weight : float
        Damper-rate term on the normalised damping, (m/s^2)^2 per unit step.
    z_lim : float
        Stroke bound of E.12, m.
    slack : {"l1", "linf"}
        Slack of the soft (exact-penalty) stroke bound: one per step, or one for the horizon.
    slack_weight : float
        Cost per unit of slack (units of ``z_lim``).
    slack_scale : float
        Decision scaling of the slack (``s = slack_scale sigma``) in the SQP's QPs.
    blocks : tuple of int or None
        Steps per damping block, summing to ``horizon``; None: one block a step.
    stroke_weight, stroke_soft : float
        Stroke penalty ``stroke_weight max(0, |z|/z_lim - stroke_soft)^2`` per predicted step.
    """

    seat: SeatParameters = SeatParameters()
    limits: DamperLimits | None = None
    dt: float = 0.01
    horizon: int = 10
    cost: str = "accel"
    terminal_weight: float = 0.0
    filter_state: str = "carried"
    rate_weight: float = 1e-4
    z_lim: float = 0.07
    slack: str = "l1"
    slack_weight: float = 1e4
    slack_scale: float = 0.1
    blocks: tuple | None = None
    stroke_weight: float = 0.0
    stroke_soft: float = 0.8

    def __post_init__(self):
        if not isinstance(self.seat, SeatParameters):
            raise ParameterError("seat", self.seat, "a SeatParameters")
        if self.limits is None:
            object.__setattr__(self, "limits", DamperLimits(c_min=self.seat.c_min, c_max=self.seat.c_max,
                                                            c_passive=self.seat.c_passive))
        val.positive("dt", self.dt, "s")
        N = val.positive_int("horizon", self.horizon)
        val.one_of("cost", self.cost, ("accel", "wk"))
        val.one_of("filter_state", self.filter_state, ("carried", "reset"))
        val.one_of("slack", self.slack, ("l1", "linf"))
        for name in ("terminal_weight", "rate_weight", "stroke_weight", "stroke_soft"):
            val.non_negative(name, getattr(self, name))
        for name in ("z_lim", "slack_weight", "slack_scale"):
            val.positive(name, getattr(self, name))
        if self.terminal_weight > 0 and self.cost != "wk":
            raise ParameterError("terminal_weight", self.terminal_weight, "0 with cost 'accel' (a W_k-state cost)")
        if self.blocks is not None:
            b = tuple(self.blocks)
            if not b or any(isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1 for n in b) \
                    or sum(b) != N:
                raise ParameterError("blocks", list(b), f"positive integers summing to horizon = {N}")
            object.__setattr__(self, "blocks", tuple(int(n) for n in b))

    @property
    def weighted(self) -> bool:
        """True for the ``W_k``-weighted cost."""
        return self.cost == "wk"

    @property
    def block_lengths(self) -> tuple:
        """Steps per damping decision (one per step without blocking)."""
        return self.blocks if self.blocks is not None else (1,) * self.horizon

    @property
    def n_decisions(self) -> int:
        """Damping decisions of the problem."""
        return len(self.block_lengths)

    def to_dict(self) -> dict:
        """The fields as plain values (seat and limits as their own dicts)."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("seat", "limits")}
        out["blocks"] = None if self.blocks is None else list(self.blocks)
        out["limits"] = {"c_min": self.limits.c_min, "c_max": self.limits.c_max, "c_passive": self.limits.c_passive}  # type: ignore[union-attr]
        return out


@dataclass
class Transcription:
    """:func:`transcribe`'s symbolic least-squares problem (all expressions SX).

    Attributes
    ----------
    y, p : SX
        Decisions and parameters ``p = [z0, v0, w_0..w_{N-1}, u_prev, x_a0]``.
    R, q, g : SX, ndarray, SX
        Residuals, linear cost vector, constraints.
    lby, uby, lbg, ubg : ndarray
        Bounds.
    u_index, z_index : ndarray
        Indices in ``y`` of the damping decisions and (stage-wise) of ``z_{i+1}``.
    owner : ndarray
        Decision index of each prediction step (move blocking).
    z_pred, v_pred : SX
        Predicted stroke and stroke rate ``i = 1..N``.
    y_sim : SX
        ``y`` with the stage-wise states replaced by the forward simulation of its damping and, soft,
        the slacks by the smallest ones the simulated strokes allow (the soft optimum's values).
    """

    y: ca.SX
    p: ca.SX
    R: ca.SX
    q: np.ndarray
    g: ca.SX
    lby: np.ndarray
    uby: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    u_index: np.ndarray
    z_index: np.ndarray
    owner: np.ndarray
    z_pred: ca.SX
    v_pred: ca.SX
    y_sim: ca.SX
    slack_scale: float
    form: str
    soft: bool
    N: int
    nw: int
    n_s: int
    stage_size: int
    dyn_rows: int

    @property
    def n_y(self) -> int:
        return int(self.y.numel())

    @property
    def n_g(self) -> int:
        return int(self.g.numel())

    @property
    def n_p(self) -> int:
        return int(self.p.numel())

    @property
    def n_u(self) -> int:
        return int(self.u_index.size)

    @property
    def objective(self) -> ca.SX:
        """``||R||^2 + q' y``."""
        return ca.sumsqr(self.R) + ca.dot(ca.DM(self.q), self.y)


def _psd_sqrt(P):
    """``L`` with ``L L' = P`` for a symmetric positive semi-definite ``P`` (eigen-decomposition)."""
    ev, V = np.linalg.eigh(0.5 * (P + P.T))
    return V * np.sqrt(np.clip(ev, 0.0, None))


def _min_slack(z_scaled, slack, slack_scale):
    """Smallest feasible scaled slacks for the strokes ``z / z_lim`` (per step, or their maximum)."""
    s = ca.fmax(0, ca.fabs(z_scaled) - 1) / slack_scale
    return s if slack == "l1" else ca.mmax(s)


def _decision_bounds(pr, n_y, u_index, z_index, n_s, soft, stagewise, slack_scale):
    """Bounds ``lby, uby`` and linear cost ``q`` of the decisions: u in [0, 1], slacks >= 0 (cost
    ``slack_weight * slack_scale`` per scaled unit), stage-wise hard strokes in [-z_lim, z_lim]."""
    lby, uby = np.full(n_y, -np.inf), np.full(n_y, np.inf)
    lby[u_index], uby[u_index] = 0.0, 1.0
    q = np.zeros(n_y)
    if soft:
        lby[n_y - n_s:] = 0.0
        q[n_y - n_s:] = pr.slack_weight * slack_scale
    elif stagewise:
        lby[z_index], uby[z_index] = -pr.z_lim, pr.z_lim
    return lby, uby, q


def _stroke_rows(zs, s, slack, slack_scale, soft, stagewise):
    """``[(rows, lower, upper)]`` of E.12 on ``z / z_lim``: softened by the slacks, or hard (condensed form;
    the stage-wise form bounds the stroke states themselves)."""
    N = zs.numel()
    if soft:
        s_rows = slack_scale * (s if slack == "l1" else ca.repmat(s, N, 1))
        return [(zs + s_rows, np.full(N, -1.0), np.full(N, np.inf)), (zs - s_rows, np.full(N, -np.inf), np.full(N, 1.0))]
    return [] if stagewise else [(zs, np.full(N, -1.0), np.full(N, 1.0))]


def transcribe(problem: SeatMPCProblem, form: str = "condensed", soft: bool = False) -> Transcription:
    """Write ``problem`` in least-squares form (module notes): the one prediction loop every solver uses.

    ``form``: "condensed" (decisions only, E.14), "stagewise" or "multiple_shooting" (states as decisions:
    all of them, or the seat's only); ``soft``: the exact-penalty version of E.12 with the problem's slack
    kind.  Returns a :class:`Transcription`.
    """
    pr = problem
    val.one_of("form", form, ("condensed", "stagewise", "multiple_shooting"))
    N = pr.horizon
    stagewise = form != "condensed"
    if stagewise and pr.blocks is not None:
        raise ParameterError("form", form, "'condensed' with move blocking (the stage-wise form has one "
                             "damping decision per step)")
    seat, lim = pr.seat, pr.limits
    assert lim is not None  # SeatMPCProblem.__post_init__ sets the limits
    c_min, span = lim.c_min, lim.c_max - lim.c_min
    slack_scale = float(pr.slack_scale) if soft else 1.0
    if pr.weighted:
        Aw, Bw, Cw, _ = (ca.DM(M) for M in wk_discrete(pr.dt))
        nw = Aw.shape[0]
    else:
        nw = 0
    owner = np.repeat(np.arange(pr.n_decisions), pr.block_lengths)
    starts = set(np.cumsum((0,) + pr.block_lengths[:-1]).tolist())
    x0, wp, u_prev, xa0 = ca.SX.sym("x0", 2), ca.SX.sym("w", N), ca.SX.sym("u_prev"), ca.SX.sym("xa0", nw)
    p = ca.vertcat(x0, wp, u_prev, xa0)
    u = ca.SX.sym("u", pr.n_decisions)
    n_s = (N if pr.slack == "l1" else 1) if soft else 0
    s = ca.SX.sym("s", n_s)
    ns = 2 + nw if form == "stagewise" else 2     # states among the decisions
    X = [ca.SX.sym(f"X{i + 1}", ns) for i in range(N)] if stagewise else []

    def advance(xs: ca.SX, c: ca.SX, w: ca.SX) -> tuple[ca.SX, ca.SX]:
        """One prediction step: (next state [z, v, x_a], stage residual)."""
        a = seat_acceleration(seat, xs[0], xs[1], c)
        nxt = [seat_zoh_step_expr(xs[:2], c, w, seat, pr.dt, lim.c_max)]
        if pr.weighted:
            xa_next = Aw @ xs[2:] + Bw * a
            nxt.append(xa_next)
            return ca.vertcat(*nxt), Cw @ xa_next
        return ca.vertcat(*nxt), a

    R, g, lbg, ubg, z_pred, v_pred, X_sim = [], [], [], [], [], [], []
    xs = xsim = ca.vertcat(x0, xa0)
    for i in range(N):
        b = int(owner[i])
        c = c_min + span * u[b]
        x_next, r = advance(xs, c, wp[i])
        R.append(r)
        if stagewise:
            g.append(X[i] - x_next[:ns])
            lbg.append(np.zeros(ns))
            ubg.append(np.zeros(ns))
            xs = ca.vertcat(X[i], x_next[ns:])
            xsim = advance(xsim, c, wp[i])[0]
            X_sim.append(xsim[:ns])
        else:
            xs = x_next
        if pr.stroke_weight > 0:
            R.append(np.sqrt(pr.stroke_weight) * ca.fmax(0, ca.fabs(xs[0] / pr.z_lim) - pr.stroke_soft))
        if i in starts:
            R.append(np.sqrt(pr.rate_weight) * (u[b] - (u_prev if b == 0 else u[b - 1])))
        z_pred.append(xs[0])
        v_pred.append(xs[1])
    if pr.weighted and pr.terminal_weight > 0:
        L = _psd_sqrt(free_response_energy(np.array(Aw), np.array(Cw)))
        R.append(np.sqrt(pr.terminal_weight) * (ca.DM(L.T) @ xs[2:]))
    z_pred, v_pred = ca.vertcat(*z_pred), ca.vertcat(*v_pred)  # type: ignore[assignment]
    zs = z_pred / pr.z_lim  # type: ignore[operator]
    for rows, lo, hi in _stroke_rows(zs, s, pr.slack, slack_scale, soft, stagewise):
        g.append(rows)
        lbg.append(lo)
        ubg.append(hi)

    if stagewise:
        y = ca.vertcat(*[ca.vertcat(u[i], X[i]) for i in range(N)], s)
        z_sim = ca.vertcat(*[xx[0] for xx in X_sim]) / pr.z_lim
        y_sim = ca.vertcat(*[ca.vertcat(u[i], X_sim[i]) for i in range(N)],
                           _min_slack(z_sim, pr.slack, slack_scale) if soft else s)
        blk = 1 + ns
        u_index = np.arange(N) * blk
        z_index = u_index + 1
    else:
        y = ca.vertcat(u, s)
        y_sim = ca.vertcat(u, _min_slack(zs, pr.slack, slack_scale)) if soft else y
        blk = 1
        u_index = np.arange(pr.n_decisions)
        z_index = np.zeros(0, dtype=int)
    lby, uby, q = _decision_bounds(pr, int(y.numel()), u_index, z_index, n_s, soft, stagewise, slack_scale)
    return Transcription(y=y, p=p, R=ca.vertcat(*R), q=q, g=ca.vertcat(*g) if g else ca.SX(0, 1),
                         lby=lby, uby=uby, lbg=np.concatenate(lbg) if lbg else np.zeros(0),
                         ubg=np.concatenate(ubg) if ubg else np.zeros(0), u_index=u_index, z_index=z_index,
                         owner=owner, z_pred=z_pred, v_pred=v_pred, y_sim=y_sim, slack_scale=slack_scale,  # type: ignore[arg-type]
                         form=form, soft=soft, N=N, nw=nw, n_s=n_s, stage_size=blk,
                         dyn_rows=ns if stagewise else 0)
