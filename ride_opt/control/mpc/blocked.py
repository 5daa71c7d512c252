"""Long-preview weighted MPC with move blocking on OSQP, and the thesis' weighted MPC as a variant.

:class:`BlockedPreviewMPCController` (registry name ``preview_mpc``) is the MPC formulation that makes
the preview pay off (see the README section "Choosing an MPC" for the measurements):

* **long preview** ``N`` (default 50 steps = 0.5 s at dt = 0.01 s instead of the thesis' 0.1 s):
  the seat's 0.77 Hz natural period is 1.3 s, so 0.1 s of preview sees almost nothing coming;
* **weighted cost** (eq. 5.29-5.30, E.31): the ISO 2631-1 ``W_k``-weighted acceleration, with the
  ``W_k`` filter state **carried** from the past (``filter_state="carried"``; the thesis resets it,
  E.34, ``"reset"``) and the **terminal cost** ``x_a' P x_a`` of
  :class:`ride_opt.control.mpc.WeightedNMPCController` (``terminal_weight``);
* **move blocking**: the damping is held over ``blocks`` (default 1, 1, 1, 2, 2, 3, 4, 6, 10, 20
  steps), so the QP has 10 damping decisions whatever ``N``; the first block is one step, so the
  applied damping is still chosen every step;
* the **damper-rate term** ``rate_weight sum (u_b - u_{b-1})^2`` on the normalised damping and an
  optional **stroke penalty near the limit** ``stroke_weight sum max(0, |z_i|/z_lim - stroke_soft)^2``;
* the stroke bound E.12 ``|z_i| <= z_lim`` as an exact L-infinity penalty (one slack for all
  ``i``, weight ``slack_weight``), so the QP is always feasible; a positive slack counts as a
  soft step.

Each control step solves one Gauss-Newton QP (real-time iteration, as
:class:`ride_opt.control.mpc.qp.QPMPCController`) about the previous solution, OSQP set up once,
values updated and warm started every step.  Fallbacks follow the rule of
:mod:`ride_opt.control.mpc.fallback`, as every MPC variant: a converged QP (DAQP solved; OSQP
"solved" / "solved inaccurate") is applied -- a soft-constraint solve (``soft_steps``) when its
stroke slack exceeds ``SLACK_TOL`` --, any other status (infeasible, "maximum iterations
reached", ...) gives the safe law (``safe_law``); statuses are counted per solve.
"""

import time

import casadi as ca
import numpy as np
import osqp
import scipy.sparse as sp

from ride_opt import validation as val
from ride_opt.control.base import PreviewSeatController, StepTimer, safe_law_damping
from ride_opt.control.mpc.controllers import WeightedNMPCController
from ride_opt.control.mpc.fallback import SLACK_TOL, QPCounterViews, QPStatusCounter, daqp_status
from ride_opt.control.mpc.nlp import free_response_energy
from ride_opt.control.mpc.seat_step import seat_zoh_step_function, wk_discrete
from ride_opt.control.mpc.qp import osqp_settings_with
from ride_opt.errors import ParameterError

__all__ = ["BlockedPreviewMPCController", "ThesisWeightedNMPCController", "DEFAULT_BLOCKS", "default_blocks"]

DEFAULT_BLOCKS = (1, 1, 1, 2, 2, 3, 4, 6, 10, 20)


def default_blocks(N):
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


class ThesisWeightedNMPCController(WeightedNMPCController):
    """The thesis' weighted MPC (eq. 5.29-5.30): ``N = 10``, no terminal cost (registry ``weighted_nmpc_thesis``)."""

    name = "weighted_nmpc_thesis"

    def __init__(self, horizon=10, dt=0.01, z_lim=0.07, seat=None, limits=None, **kwargs):
        kwargs["terminal_weight"] = 0.0
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits, **kwargs)


def _lin_function(N, blocks, dt, seat, limits, z_lim, rate_weight, terminal_weight, stroke_weight, stroke_soft):
    """``lin(x0, w, ub, u_prev, xa0) -> (r, J_r, z~, J_z)`` of the blocked, weighted problem (condensed)."""
    m, k = seat.mass_kg, seat.k_N_per_m
    span = limits.c_max - limits.c_min
    step = seat_zoh_step_function(seat, dt, limits.c_max)
    Aw, Bw, Cw, _ = (ca.DM(M) for M in wk_discrete(dt))
    nw = Aw.shape[0]
    nb = len(blocks)
    x0, w = ca.SX.sym("x0", 2), ca.SX.sym("w", N)
    ub, u_prev, xa0 = ca.SX.sym("u", nb), ca.SX.sym("u_prev"), ca.SX.sym("xa0", nw)
    owner = np.repeat(np.arange(nb), blocks)
    r, z = [], []
    x, xa = x0, xa0
    for i in range(N):
        c = limits.c_min + span * ub[int(owner[i])]
        a_i = -(k * x[0] + c * x[1]) / m
        xa = Aw @ xa + Bw * a_i
        r.append(Cw @ xa)
        x = step(x, c, w[i])
        zt = x[0] / z_lim
        z.append(zt)
        if stroke_weight > 0:
            r.append(np.sqrt(stroke_weight) * ca.fmax(0, ca.fabs(zt) - stroke_soft))
    sq = np.sqrt(rate_weight)
    for b in range(nb):
        r.append(sq * (ub[b] - (u_prev if b == 0 else ub[b - 1])))
    if terminal_weight > 0:
        P = free_response_energy(np.array(Aw), np.array(Cw))
        vals, vecs = np.linalg.eigh(P)
        L = np.sqrt(np.clip(vals, 0.0, None))[:, None] * vecs.T
        r.append(np.sqrt(terminal_weight) * (ca.DM(L) @ xa))
    r, z = ca.vertcat(*r), ca.vertcat(*z)
    f = ca.Function("preview_mpc_lin", [x0, w, ub, u_prev, xa0],
                    [r, ca.densify(ca.jacobian(r, ub)), z, ca.densify(ca.jacobian(z, ub))])
    return f.expand(), nw


class BlockedPreviewMPCController(QPCounterViews, PreviewSeatController):
    """Long-preview, ``W_k``-weighted, move-blocked Gauss-Newton MPC on OSQP (see module notes).

    Parameters
    ----------
    horizon : int
        Prediction = preview steps ``N`` (default 50 = 0.5 s at 0.01 s).
    dt, z_lim, seat, limits :
        As :class:`ride_opt.control.mpc.NMPCController`.
    blocks : sequence of int, optional
        Steps per damping block, summing to ``N`` (default :func:`default_blocks`).
    terminal_weight : float
        Weight of the ``W_k`` terminal cost (default 1; 0 = eq. 5.29 without it).
    filter_state : {"carried", "reset"}
        ``W_k`` filter state at the start of each prediction: carried from the past, or zero (E.34).
    rate_weight : float
        Damper-rate term on the normalised damping blocks.
    stroke_weight, stroke_soft : float
        Stroke penalty ``stroke_weight * max(0, |z|/z_lim - stroke_soft)^2`` per predicted step.
    slack_weight : float
        L-infinity exact-penalty weight of the stroke bound.
    hessian_reg : float
        Added to the Gauss-Newton Hessian diagonal.
    osqp_settings : dict, optional
        Overrides of :data:`ride_opt.control.mpc.qp.OSQP_SETTINGS`.
    """

    name = "preview_mpc"
    weighted = True

    def __init__(self, horizon=50, dt=0.01, z_lim=0.07, seat=None, limits=None, blocks=None, terminal_weight=1.0,
                 filter_state="carried", rate_weight=1e-4, stroke_weight=0.0, stroke_soft=0.8, slack_weight=1e3,
                 hessian_reg=1e-8, osqp_settings=None, qp_solver="daqp"):
        super().__init__(horizon=horizon, dt=dt, z_lim=z_lim, seat=seat, limits=limits)
        N = self.horizon
        blocks = default_blocks(N) if blocks is None else tuple(blocks)
        if not blocks or any(isinstance(b, bool) or not isinstance(b, (int, np.integer)) or b < 1 for b in blocks) \
                or sum(blocks) != N:
            raise ParameterError("blocks", list(blocks), f"positive integers summing to horizon = {N}")
        self.blocks = tuple(int(b) for b in blocks)
        self.terminal_weight = val.non_negative("terminal_weight", terminal_weight)
        self.filter_state = val.one_of("filter_state", filter_state, ("carried", "reset"))
        self.rate_weight = val.non_negative("rate_weight", rate_weight)
        self.stroke_weight = val.non_negative("stroke_weight", stroke_weight)
        self.stroke_soft = val.non_negative("stroke_soft", stroke_soft)
        self.slack_weight = val.positive("slack_weight", slack_weight)
        self.hessian_reg = val.non_negative("hessian_reg", hessian_reg)
        self.osqp_settings = osqp_settings_with(osqp_settings)
        self.qp_solver = val.one_of("qp_solver", qp_solver, ("daqp", "osqp"))
        self._span = self.limits.c_max - self.limits.c_min
        self._lin, self._nw = _lin_function(N, self.blocks, self.dt, self.seat, self.limits, self.z_lim,
                                            self.rate_weight, self.terminal_weight, self.stroke_weight,
                                            self.stroke_soft)
        self._Aw, self._Bw, _, _ = wk_discrete(self.dt)
        if self.qp_solver == "osqp":
            self._setup_qp()
        else:
            self._setup_daqp()
        self.reset()

    def _setup_daqp(self):
        """One CasADi Function for the QP data, one dense active-set QP solver (DAQP via ``ca.conic``)."""
        N, nb = self.horizon, len(self.blocks)
        x0, w = ca.SX.sym("x0", 2), ca.SX.sym("w", N)
        ub, up, xa0 = ca.SX.sym("u", nb), ca.SX.sym("u_prev"), ca.SX.sym("xa0", self._nw)
        r, Jr, z, Jz = self._lin(x0, w, ub, up, xa0)
        H = ca.blockcat([[Jr.T @ Jr + self.hessian_reg * ca.DM.eye(nb), ca.DM.zeros(nb, 1)],
                         [ca.DM.zeros(1, nb), ca.DM([[self.hessian_reg]])]])
        g = ca.vertcat(Jr.T @ r, self.slack_weight)
        A = ca.vertcat(ca.horzcat(Jz, ca.DM.ones(N, 1)), ca.horzcat(Jz, -ca.DM.ones(N, 1)))
        lba = ca.vertcat(-1 - z, -np.inf * ca.DM.ones(N, 1))
        uba = ca.vertcat(np.inf * ca.DM.ones(N, 1), 1 - z)
        lbx = ca.vertcat(-ub, 0)
        ubx = ca.vertcat(1 - ub, np.inf)
        self._qpdata = ca.Function("preview_mpc_qpdata", [x0, w, ub, up, xa0],
                                   [ca.densify(H), g, ca.densify(A), lba, uba, lbx, ubx]).expand()
        self._conic = ca.conic("preview_mpc_qp", "daqp", {"h": ca.Sparsity.dense(nb + 1, nb + 1),
                                                           "a": ca.Sparsity.dense(2 * N, nb + 1)},
                               {"error_on_fail": False})

    def _solve_daqp(self, x0, w, ubar, xa0):
        H, g, A, lba, uba, lbx, ubx = self._qpdata(x0, w, ubar, self._u_prev, xa0)
        sol = self._conic(h=H, g=g, a=A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        st = self._conic.stats()
        return np.array(sol["x"]).ravel(), daqp_status(st), int(st.get("iter_count", 0) or 0)

    def _setup_qp(self):
        N, nb = self.horizon, len(self.blocks)
        nv = nb + 1
        P_pat = np.zeros((nv, nv))
        P_pat[:nb, :nb] = np.triu(np.ones((nb, nb)))
        P_pat[nb, nb] = 1.0
        ones = np.ones((N, nb))
        A_pat = np.block([[np.eye(nb), np.zeros((nb, 1))], [ones, np.ones((N, 1))], [ones, -np.ones((N, 1))],
                          [np.zeros((1, nb)), np.ones((1, 1))]])
        self._P = sp.csc_matrix(P_pat)
        self._A = sp.csc_matrix(A_pat)
        self._P_rc = self._rc(self._P)
        self._A_rc = self._rc(self._A)
        self._Pd = np.zeros((nv, nv))
        self._Ad = A_pat.copy()
        self._q = np.zeros(nv)
        self._q[nb] = self.slack_weight
        self._l = np.concatenate([np.zeros(nb), -np.ones(N), np.full(N, -np.inf), [0.0]])
        self._u = np.concatenate([np.ones(nb), np.full(N, np.inf), np.ones(N), [np.inf]])
        self._osqp = osqp.OSQP()
        self._osqp.setup(P=self._P, q=self._q, A=self._A, l=self._l, u=self._u, **self.osqp_settings)

    @staticmethod
    def _rc(M):
        return M.indices.copy(), np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))

    def reset(self):
        """Forget the linearisation point, the warm start, the W_k state and the statistics."""
        nb = len(self.blocks)
        self._u_prev = (self.limits.c_passive - self.limits.c_min) / self._span if self._span > 0 else 0.0
        self._ubar = np.full(nb, self._u_prev)
        self._xa = np.zeros(self._nw)
        self._last = None
        self._warm = None
        self.timer = StepTimer()
        self.qp_iterations = []
        self.counters = QPStatusCounter()

    def diagnostics(self):
        """Run statistics: solves, QP iterations, statuses, the fallback counters of
        :mod:`ride_opt.control.mpc.fallback` (``soft_steps``, ``safe_law``, ...), solve times (ms)."""
        it = np.asarray(self.qp_iterations) if self.qp_iterations else np.zeros(1)
        out = {"controller": self.name, "horizon": self.horizon, "blocks": list(self.blocks),
               "solves": len(self.qp_iterations), "osqp_iterations_mean": float(it.mean()),
               "osqp_iterations_max": int(it.max())}
        out.update(self.counters.to_dict())
        out.update({f"solve_{k}": v for k, v in self.timer.summary().items()})
        return out

    def solve(self, x0, preview, xa0=None):
        """One Gauss-Newton QP from state ``x0``; returns ``(c_blocks, ok)`` (N s/m per block)."""
        N, nb = self.horizon, len(self.blocks)
        x0 = np.asarray(x0, dtype=float).ravel()
        w = self.padded_preview(preview)
        xa0 = np.zeros(self._nw) if xa0 is None else np.asarray(xa0, dtype=float).ravel()
        ubar = self._ubar
        if self.qp_solver == "daqp":
            xs, status, iters = self._solve_daqp(x0, w, ubar, xa0)
            self.qp_iterations.append(iters)
            if not self.counters.count_status(status):
                return self._safe(x0)
            if xs[nb] > SLACK_TOL:
                self.counters.soft_steps += 1
            self._ubar = np.clip(ubar + xs[:nb], 0.0, 1.0)
            return self.limits.c_min + self._span * self._ubar, True
        r, Jr, z, Jz = (np.array(v) for v in self._lin(x0, w, ubar, self._u_prev, xa0))
        r, z = r.ravel(), z.ravel()
        H = Jr.T @ Jr
        H[np.diag_indices(nb)] += self.hessian_reg
        self._Pd[:nb, :nb] = H
        self._Pd[nb, nb] = self.hessian_reg
        self._q[:nb] = Jr.T @ r
        self._Ad[nb:nb + N, :nb] = Jz
        self._Ad[nb + N:nb + 2 * N, :nb] = Jz
        self._l[:nb] = -ubar
        self._u[:nb] = 1.0 - ubar
        self._l[nb:nb + N] = -1.0 - z
        self._u[nb + N:nb + 2 * N] = 1.0 - z
        self._osqp.update(q=self._q, l=self._l, u=self._u, Px=self._Pd[self._P_rc], Ax=self._Ad[self._A_rc])
        if self._warm is not None:
            self._osqp.warm_start(x=self._warm[0], y=self._warm[1])
        res = self._osqp.solve(raise_error=False)
        self.qp_iterations.append(int(res.info.iter))
        if not self.counters.count_status(res.info.status):
            return self._safe(x0)
        du = np.asarray(res.x[:nb])
        if res.x[nb] > SLACK_TOL:
            self.counters.soft_steps += 1
        self._ubar = np.clip(ubar + du, 0.0, 1.0)
        self._warm = (np.concatenate([np.zeros(nb), res.x[nb:]]), np.asarray(res.y).copy())
        return self.limits.c_min + self._span * self._ubar, True

    def _safe(self, x0):
        """Safe law (c_max within 80 % of z_lim, else c_passive) when no converged QP solution exists."""
        nb = len(self.blocks)
        self.counters.safe_law += 1
        self._warm = None
        c_safe = safe_law_damping(self.limits, x0[0], self.z_lim)
        self._ubar = np.full(nb, (c_safe - self.limits.c_min) / self._span if self._span > 0 else 0.0)
        return np.full(nb, c_safe), False

    def step(self, meas):
        """Return the first damping of the QP solution (N s/m)."""
        t0 = time.perf_counter()
        if self._last is not None and self.filter_state == "carried":
            z, v, c = self._last
            a_prev = -(self.seat.k_N_per_m * z + c * v) / self.seat.mass_kg
            self._xa = self._Aw @ self._xa + self._Bw.ravel() * a_prev
        c_seq, _ = self.solve((meas.stroke, meas.stroke_rate), meas.preview,
                              xa0=self._xa if self.filter_state == "carried" else None)
        c0 = float(self.limits.clip(c_seq[0]))
        self._u_prev = (c0 - self.limits.c_min) / self._span if self._span > 0 else 0.0
        self._last = (meas.stroke, meas.stroke_rate, c0)
        # next linearisation point: the sequence shifted by one block (the first blocks are one step)
        self._ubar = np.concatenate([self._ubar[1:], self._ubar[-1:]])
        self.timer.add(time.perf_counter() - t0)
        return c0
