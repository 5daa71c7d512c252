"""Solvers of the seat-MPC problem: each takes any :class:`~ride_opt.control.mpc.problem.SeatMPCProblem`.

* :class:`~ride_opt.control.mpc.ipopt.IpoptSolver` -- the NLP of :func:`~ride_opt.control.mpc.problem.transcribe` (multiple
  shooting by default) through ``nlpsol("ipopt")``, built once (``expand=True``), warm started from
  the shifted previous primal and dual solution (``warm_start_init_point``).
* :class:`CompiledStepSolver` -- Gauss-Newton SQP with the ``qrqp`` active-set QP, line search on the
  exact-penalty merit, the whole control step (precheck, hard SQP, soft retries, safe law, warm start)
  ONE CasADi Function (:mod:`ride_opt.control.mpc.sqp_step`) compiled with the system C compiler and
  exportable to C (:mod:`ride_opt.control.mpc.export`).  ``max_iter = 1`` is the real-time iteration.
* :class:`QPIterationSolver` -- Gauss-Newton SQP iterations (default one: the real-time iteration) on the
  condensed problem with the stroke bound as an exact penalty in the QP (L1: a slack per step,
  L-infinity: one), so every QP is feasible; the QP by OSQP (set up once, values updated and warm
  started every step) or by DAQP (dense active set, through ``casadi.conic``).

Every solver answers a step with a :class:`StepOutcome`; the controller
(:class:`~ride_opt.control.mpc.controller.SeatMPC`) counts it under the fallback rule of
:mod:`ride_opt.control.mpc.fallback` (hard -> soft -> safe law).
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt.control.base import safe_law_damping
from ride_opt.control.mpc.fallback import CONVERGED, SLACK_TOL, daqp_status
from ride_opt.control.mpc.problem import SeatMPCProblem, Transcription, transcribe
from ride_opt.control.mpc.sqp_step import STATUS_NAMES, SQPSettings, build_step_function
from ride_opt.errors import ParameterError
from ride_opt.runtime.casadi_compile import compile_function

__all__ = ["StepOutcome", "CompiledStepSolver", "QPIterationSolver", "OSQP_SETTINGS", "CONDENSED_MAX_N",
           "choose_form"]

#: OSQP settings (osqp 1.x names)
OSQP_SETTINGS = {"verbose": False, "eps_abs": 1e-4, "eps_rel": 1e-4, "max_iter": 1000, "polishing": True,
                 "warm_starting": True, "adaptive_rho": True}
#: largest horizon solved in the condensed form by ``form="auto"`` (measured: N = 12 condensed 54 us vs
#: stage-wise 62 us, N = 15 94 vs 76 us, compiled, gravel, median per step from Python)
CONDENSED_MAX_N = 12


def choose_form(horizon: int, form: str = "auto", blocked: bool = False,
                allowed: tuple = ("auto", "condensed", "stagewise")) -> str:
    """``"condensed"`` or ``"stagewise"`` (``"auto"``: condensed up to :data:`CONDENSED_MAX_N` or when blocked)."""
    if form not in allowed:
        raise ParameterError("form", form, "one of " + ", ".join(allowed))
    if form == "auto":
        return "condensed" if blocked or horizon <= CONDENSED_MAX_N else "stagewise"
    return form


@dataclass
class StepOutcome:
    """How one control step was answered.

    Attributes
    ----------
    c : ndarray
        The applied plan, damping per prediction step, N s/m.
    statuses : list of str
        Solver status of every solve of this step, in order.
    soft : bool
        A converged soft (exact-penalty) solution with a slack above ``SLACK_TOL`` was applied.
    elastic : bool
        The soft problem returned the hard solution (zero slacks).
    safe_law : bool
        No converged solution: the safe law was applied.
    precheck_infeasible : bool
        The stroke bound was unreachable in one step (hard problem skipped).
    iterations : int
        Solver iterations of the step.
    cost : float
        Objective of the applied plan (NaN for the safe law).
    z_pred, v_pred : ndarray or None
        Predicted stroke and stroke rate of the plan.
    """

    c: np.ndarray
    statuses: list
    soft: bool = False
    elastic: bool = False
    safe_law: bool = False
    precheck_infeasible: bool = False
    iterations: int = 0
    cost: float = float("nan")
    budget: bool = False
    z_pred: np.ndarray | None = None
    v_pred: np.ndarray | None = None


def u_prev_of(problem: SeatMPCProblem, c_prev: float) -> float:
    """The normalised damping ``u = (c - c_min)/(c_max - c_min)`` of ``c_prev``, in [0, 1]."""
    lim = problem.limits
    assert lim is not None  # SeatMPCProblem.__post_init__ sets the limits
    span = lim.c_max - lim.c_min
    return float(np.clip((c_prev - lim.c_min) / span, 0.0, 1.0)) if span > 0 else 0.0


def safe_outcome(problem: SeatMPCProblem, x0: npt.NDArray[np.float64], statuses: list[str],
                 iterations: int) -> StepOutcome:
    """The safe law's step (:func:`ride_opt.control.base.safe_law_damping`), counted as such."""
    assert problem.limits is not None  # SeatMPCProblem.__post_init__ sets the limits
    c = safe_law_damping(problem.limits, x0[0], problem.z_lim)
    return StepOutcome(np.full(problem.horizon, c), statuses, safe_law=True, iterations=iterations)


class CompiledStepSolver:
    """Gauss-Newton SQP (``qrqp``), the whole step one compiled CasADi Function called through bound buffers.

    Parameters
    ----------
    problem : SeatMPCProblem
    form : {"auto", "condensed", "stagewise"}
        QP form of the SQP (:func:`choose_form`).
    settings : SQPSettings
        SQP tolerances, ``max_iter`` (the per-step iteration budget), ``rti``, ``budget_accept``.
    compiled : {"auto", True, False}
        Compile with the system C compiler (cached); "auto" falls back to CasADi's virtual machine
        with the reason printed once; True raises instead.
    """

    owns_filter_state = True

    def __init__(self, problem: SeatMPCProblem, form: str = "auto", settings: SQPSettings | None = None,
                 compiled="auto", name: str = "mpc_step"):
        self.problem = problem
        if compiled not in ("auto", True, False):
            raise ParameterError("compiled", compiled, "'auto', True or False")
        self.form = choose_form(problem.horizon, form, problem.blocks is not None)
        if settings is None:
            settings = SQPSettings()
        if not isinstance(settings, SQPSettings):
            raise ParameterError("settings", settings, "an SQPSettings")
        self.settings = settings
        fn, self.layout = build_step_function(problem, self.form, settings, name=name)
        self.step_function_uncompiled = fn
        res = compile_function(fn, enabled=compiled is not False)
        if compiled is True and not res.compiled:
            raise ParameterError("compiled", True, f"a working C compiler ({res.note})")
        self.compile_info = res
        self.step_function = res.function
        N, lay = problem.horizon, self.layout
        self._x0, self._w, self._cp, self._mem = np.zeros(2), np.zeros(N), np.zeros(1), np.zeros(lay.n_mem)
        self._c0, self._info, self._traj, self._mem_out = np.zeros(1), np.zeros(8), np.zeros(3 * N), np.zeros(lay.n_mem)
        buf, self._eval = self.step_function.buffer()
        for i, a in enumerate((self._x0, self._w, self._cp, self._mem)):
            buf.set_arg(i, memoryview(a))  # type: ignore[arg-type, call-arg]
        for i, a in enumerate((self._c0, self._info, self._traj, self._mem_out)):
            buf.set_res(i, memoryview(a))  # type: ignore[arg-type, call-arg]
        self._buf = buf        # keep alive
        self.reset()

    def reset(self) -> None:
        """Forget the warm start and the ``W_k`` state (the Function's memory)."""
        self._mem[:] = 0.0

    def set_filter_state(self, xa0: npt.ArrayLike) -> None:
        """Overwrite the ``W_k`` state held in the Function's memory."""
        xa0 = np.asarray(xa0, dtype=float).ravel()
        if xa0.size != self.layout.nw:
            raise ParameterError("xa0", f"{xa0.size} values", f"{self.layout.nw} W_k filter states")
        self._mem[self.layout.n_mem - self.layout.nw:] = xa0

    def solve(self, x0: npt.NDArray[np.float64], w: npt.NDArray[np.float64], c_prev: float,
              xa0: npt.NDArray[np.float64] | None = None) -> StepOutcome:
        """One control step (``xa0`` is ignored: the ``W_k`` state lives in the Function's memory)."""
        self._x0[:] = x0
        self._w[:] = w
        self._cp[0] = c_prev
        self._eval()
        np.copyto(self._mem, self._mem_out)
        info = self._info
        st_h, st_s = int(info[0]), int(info[1])
        statuses = ([STATUS_NAMES[st_h]] if st_h >= 0 else []) + ([STATUS_NAMES[st_s]] if st_s >= 0 and info[3]
                                                                   else [])
        N = self.problem.horizon
        return StepOutcome(self._traj[:N].copy(), statuses, soft=bool(info[3]) and not info[4],
                           elastic=st_s >= 0 and not info[3], safe_law=bool(info[4]),
                           precheck_infeasible=bool(info[2]), iterations=int(info[5] + info[6]), cost=float(info[7]),
                           budget=st_h == 2 and not info[3], z_pred=self._traj[N:2 * N].copy(),
                           v_pred=self._traj[2 * N:].copy())


def penalty_qp_data(problem: SeatMPCProblem, hessian_reg: float, name: str,
                    tr: Transcription | None = None) -> ca.Function:
    """``(u_bar, p) -> (H, g, A, lba, uba, lbx, ubx)`` of the Gauss-Newton penalty QP in the step ``(du, s)``."""
    tr = transcribe(problem, "condensed") if tr is None else tr
    nu, N = tr.n_u, problem.horizon
    ns = N if problem.slack == "l1" else 1
    S = ca.DM(np.eye(N) if ns == N else np.ones((N, 1)))
    zs = tr.z_pred / problem.z_lim
    y, p = tr.y, tr.p
    r, Jr, Jz = tr.R, ca.densify(ca.jacobian(tr.R, y)), ca.densify(ca.jacobian(zs, y))
    H = ca.blockcat([[Jr.T @ Jr + hessian_reg * ca.DM.eye(nu), ca.DM.zeros(nu, ns)],
                     [ca.DM.zeros(ns, nu), hessian_reg * ca.DM.eye(ns)]])
    inf = np.inf * ca.DM.ones(N, 1)
    return ca.Function(name + "_qpdata", [y, p], [
        ca.densify(H), ca.vertcat(Jr.T @ r, problem.slack_weight * ca.DM.ones(ns)),
        ca.densify(ca.vertcat(ca.horzcat(Jz, S), ca.horzcat(Jz, -S))), ca.vertcat(-1 - zs, -inf),
        ca.vertcat(inf, 1 - zs), ca.vertcat(-y, ca.DM.zeros(ns)), ca.vertcat(1 - y, np.inf * ca.DM.ones(ns))
    ]).expand()


class QPIterationSolver:
    """Gauss-Newton QP iterations on the condensed problem, the stroke bound an exact penalty in the QP.

    Parameters
    ----------
    problem : SeatMPCProblem
        Its ``slack`` ("l1" / "linf") and ``slack_weight`` define the QP's penalty.
    qp : {"osqp", "daqp"}
        QP solver.
    max_iter : int
        QPs per control step (1 = real-time iteration); a QP that does not converge ends the step, and an
        earlier converged iterate stands.
    hessian_reg : float
        Added to the Gauss-Newton Hessian diagonal (strict convexity).
    osqp_settings : dict, optional
        Overrides of :data:`OSQP_SETTINGS`.
    """

    owns_filter_state = False

    def __init__(self, problem: SeatMPCProblem, qp: str = "osqp", max_iter: int = 1, hessian_reg: float = 1e-8,
                 osqp_settings: dict | None = None, name: str = "mpc_qp"):
        if qp not in ("osqp", "daqp"):
            raise ParameterError("qp", qp, "osqp or daqp (qrqp: CompiledStepSolver)")
        self.problem, self.qp, self.max_iter, self.hessian_reg = problem, qp, int(max_iter), float(hessian_reg)
        if osqp_settings is not None and not isinstance(osqp_settings, dict):
            raise ParameterError("osqp_settings", osqp_settings, "a dict of OSQP settings")
        self.osqp_settings = dict(OSQP_SETTINGS, **(osqp_settings or {}))
        self._tr = tr = transcribe(problem, "condensed")
        self.n_u, N = tr.n_u, problem.horizon
        self.n_s = N if problem.slack == "l1" else 1
        self._S = np.eye(N) if self.n_s == N else np.ones((N, 1))
        self._used = False
        self._setup_daqp(name) if qp == "daqp" else self._setup_osqp(name)
        self.setup_calls = 1
        self.reset()

    def _setup_daqp(self, name):
        nu, ns, N = self.n_u, self.n_s, self.problem.horizon
        self._qpdata = penalty_qp_data(self.problem, self.hessian_reg, name, self._tr)
        self._conic = ca.conic(name + "_daqp", "daqp", {"h": ca.Sparsity.dense(nu + ns, nu + ns),
                                                        "a": ca.Sparsity.dense(2 * N, nu + ns)},
                               {"error_on_fail": False})

    def _setup_osqp(self, name="mpc_qp"):
        import osqp
        import scipy.sparse as sp

        if not hasattr(self, "_lin"):     # residuals and strokes with their Jacobians, assembled in numpy
            tr = self._tr
            zs = tr.z_pred / self.problem.z_lim
            self._lin = ca.Function(name + "_lin", [tr.y, tr.p], [tr.R, ca.densify(ca.jacobian(tr.R, tr.y)), zs,
                                                                 ca.densify(ca.jacobian(zs, tr.y))]).expand()

        nu, ns, N = self.n_u, self.n_s, self.problem.horizon
        P_pat = np.zeros((nu + ns, nu + ns))
        P_pat[:nu, :nu] = np.triu(np.ones((nu, nu)))
        P_pat[nu:, nu:] = np.eye(ns)          # tiny weight on s keeps P's pattern fixed
        # z_{i+1} depends on the decisions up to its own block
        Lpat = (np.arange(nu)[None, :] <= self._tr.owner[:, None]).astype(float)
        A_pat = np.block([[np.eye(nu), np.zeros((nu, ns))], [Lpat, self._S], [Lpat, -self._S],
                          [np.zeros((ns, nu)), np.eye(ns)]])
        self._P, self._A = sp.csc_matrix(P_pat), sp.csc_matrix(A_pat)
        self._P_rc = (self._P.indices.copy(), np.repeat(np.arange(nu + ns), np.diff(self._P.indptr)))
        self._A_rc = (self._A.indices.copy(), np.repeat(np.arange(nu + ns), np.diff(self._A.indptr)))
        self._Pd, self._Ad = np.zeros((nu + ns, nu + ns)), A_pat.copy()
        self._q = np.concatenate([np.zeros(nu), np.full(ns, self.problem.slack_weight)])
        self._l = np.concatenate([np.zeros(nu), -np.ones(N), np.full(N, -np.inf), np.zeros(ns)])
        self._u = np.concatenate([np.ones(nu), np.full(N, np.inf), np.ones(N), np.full(ns, np.inf)])
        self._osqp = osqp.OSQP()
        self._osqp.setup(P=self._P, q=self._q, A=self._A, l=self._l, u=self._u, **self.osqp_settings)
        self._used = False

    def reset(self) -> None:
        """Forget the linearisation point and the warm start (OSQP: set up anew once it has solved, since it
        keeps its own iterate and adapted step size between solves)."""
        self._ubar = np.full(self.n_u, u_prev_of(self.problem, self.problem.limits.c_passive))  # type: ignore[union-attr]
        self._x_warm = self._y_warm = None
        if self.qp == "osqp" and self._used:
            self._setup_osqp()
            self.setup_calls += 1

    def _qp_osqp(self, ubar, p):
        nu, N = self.n_u, self.problem.horizon
        r, Jr, z, Jz = (np.array(v) for v in self._lin(ubar, p))
        H = Jr.T @ Jr
        H[np.diag_indices(nu)] += self.hessian_reg
        self._Pd[:nu, :nu] = H
        self._Pd[nu:, nu:] = np.eye(self.n_s) * self.hessian_reg
        self._q[:nu] = Jr.T @ r.ravel()
        self._Ad[nu:nu + N, :nu] = Jz
        self._Ad[nu + N:nu + 2 * N, :nu] = Jz
        z = z.ravel()
        self._l[:nu], self._u[:nu] = -ubar, 1.0 - ubar
        self._l[nu:nu + N], self._u[nu + N:nu + 2 * N] = -1.0 - z, 1.0 - z
        self._osqp.update(q=self._q, l=self._l, u=self._u, Px=self._Pd[self._P_rc], Ax=self._Ad[self._A_rc])
        self._used = True
        if self._y_warm is not None:
            self._osqp.warm_start(x=self._x_warm, y=self._y_warm)
        res = self._osqp.solve(raise_error=False)
        if res.info.status in CONVERGED:
            self._x_warm = np.concatenate([np.zeros(nu), res.x[nu:]])
            self._y_warm = np.asarray(res.y).copy()
        return np.asarray(res.x), res.info.status, int(res.info.iter)

    def _qp_daqp(self, ubar, p):
        H, g, A, lba, uba, lbx, ubx = self._qpdata(ubar, p)
        sol = self._conic(h=H, g=g, a=A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        st = self._conic.stats()
        return np.array(sol["x"]).ravel(), daqp_status(st), int(st.get("iter_count", 0) or 0)

    def solve(self, x0: npt.NDArray[np.float64], w: npt.NDArray[np.float64], c_prev: float,
              xa0: npt.NDArray[np.float64]) -> StepOutcome:
        """``max_iter`` Gauss-Newton QPs from the shifted plan (module notes)."""
        pr, nu = self.problem, self.n_u
        p = np.concatenate([x0, w, [u_prev_of(pr, c_prev)], xa0])
        ubar = self._ubar.copy()
        statuses, iters, converged, slack_used = [], 0, 0, False
        solve_qp = self._qp_daqp if self.qp == "daqp" else self._qp_osqp
        for _ in range(self.max_iter):
            xs, status, it = solve_qp(ubar, p)
            statuses.append(status)
            iters += it
            if status not in CONVERGED:
                break       # never applied (ride_opt.control.mpc.fallback); an earlier converged iterate stands
            converged += 1
            slack_used = bool(np.max(xs[nu:]) > SLACK_TOL)
            ubar = np.clip(ubar + xs[:nu], 0.0, 1.0)
        if not converged:
            out = safe_outcome(pr, x0, statuses, iters)
            self._ubar = np.full(nu, u_prev_of(pr, out.c[0]))
            return out
        self._ubar = ubar
        lim = pr.limits
        return StepOutcome(lim.c_min + (lim.c_max - lim.c_min) * ubar[self._tr.owner], statuses, soft=slack_used,  # type: ignore[union-attr]
                           iterations=iters)

    def shift(self) -> None:
        """Shift the linearisation point by one decision and (one decision a step) the OSQP warm start."""
        self._ubar = np.concatenate([self._ubar[1:], self._ubar[-1:]])
        N = self.problem.horizon
        if self._y_warm is not None and self.n_u == N and self.n_s == N:
            def shift(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
                return np.concatenate([b for j in range(v.size // N)
                                       for b in (v[j * N + 1:(j + 1) * N], v[(j + 1) * N - 1:(j + 1) * N])])
            self._x_warm = shift(self._x_warm)
            self._x_warm[:N] = 0.0
            self._y_warm = shift(self._y_warm)
