"""IPOPT on the transcribed seat-MPC NLP (thesis app. E), with the fallback chain in Python.

The NLP of :func:`ride_opt.control.mpc.problem.transcribe` (multiple shooting by default) through
``nlpsol("ipopt")``, built once (``expand=True``) with pre-allocated arguments, warm started from the
shifted previous primal and dual solution (``warm_start_init_point``).  A step: the one-step
reachability precheck of E.12, the hard NLP, the exact-penalty NLP, the safe law
(:mod:`ride_opt.control.mpc.fallback`).  The per-step budget is IPOPT's ``max_iter`` (50) and, where
set, ``max_wall_time`` (s): a hard solve stopped by it at a feasible iterate applies that iterate
(counted in ``budget_steps``) instead of going on to the exact-penalty problem.
"""

import dataclasses
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt.control.mpc.fallback import CONVERGED, SLACK_TOL
from ride_opt.control.mpc.problem import SeatMPCProblem, transcribe
from ride_opt.control.mpc.seat_step import seat_zoh_step_function
from ride_opt.control.mpc.solvers import StepOutcome, choose_form, safe_outcome, u_prev_of
from ride_opt.errors import ParameterError

__all__ = ["IpoptSolver", "IPOPT_OPTIONS", "IPOPT_WARM_OPTIONS", "BUDGET_STATUSES"]

#: IPOPT statuses of a solve stopped by its per-step budget (``max_iter``, ``max_wall_time``)
BUDGET_STATUSES = ("Maximum_Iterations_Exceeded", "Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded")

#: Default IPOPT options (chosen by the measurements in benchmarks/bench_mpc.py)
IPOPT_OPTIONS: dict[str, float | str] = {"print_level": 0, "sb": "yes", "tol": 1e-6, "acceptable_tol": 1e-4, "acceptable_iter": 5,
                 "max_iter": 50, "hessian_approximation": "exact", "mu_strategy": "adaptive"}
#: Options added when warm starting (primal + dual) from the shifted previous solution
IPOPT_WARM_OPTIONS: dict[str, float | str] = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-6, "warm_start_bound_frac": 1e-6,
                      "warm_start_slack_bound_push": 1e-6, "warm_start_slack_bound_frac": 1e-6,
                      "warm_start_mult_bound_push": 1e-6, "mu_init": 1e-4}

class _IpoptNLP:
    """A prebuilt ``nlpsol`` of one transcription with pre-allocated arguments."""

    def __init__(self, tr, options, name):
        self.tr = tr
        self.solver = ca.nlpsol(name, "ipopt", {"x": tr.y, "p": tr.p, "f": tr.objective, "g": tr.g}, options)
        self.args = {"x0": ca.DM.zeros(tr.n_y), "p": ca.DM.zeros(tr.n_p), "lbx": ca.DM(tr.lby),
                     "ubx": ca.DM(tr.uby), "lbg": ca.DM(tr.lbg), "ubg": ca.DM(tr.ubg),
                     "lam_x0": ca.DM.zeros(tr.n_y), "lam_g0": ca.DM.zeros(tr.n_g)}
        self.sim = ca.Function(name + "_sim", [tr.y, tr.p], [tr.y_sim])
        self.plan = ca.Function(name + "_plan", [tr.y, tr.p], [tr.z_pred, tr.v_pred])

    def guess(self, u: npt.ArrayLike, p: npt.ArrayLike) -> np.ndarray:
        """The decision vector holding the damping ``u`` with its simulated states and smallest slacks."""
        y = np.zeros(self.tr.n_y)
        y[self.tr.u_index] = u
        return np.array(self.sim(y, p)).ravel()

    def solve(self, x0: npt.ArrayLike, p: npt.ArrayLike, lam_x0: npt.ArrayLike | None = None,
              lam_g0: npt.ArrayLike | None = None) -> tuple[dict[str, Any], str, int]:
        a = self.args
        a["x0"], a["p"] = x0, p
        a["lam_x0"] = lam_x0 if lam_x0 is not None else 0.0 * a["lam_x0"]
        a["lam_g0"] = lam_g0 if lam_g0 is not None else 0.0 * a["lam_g0"]
        res = self.solver(**a)
        st = self.solver.stats()
        return res, st["return_status"], int(st["iter_count"])


class IpoptSolver:
    """IPOPT on the transcribed NLP (module notes), with the fallback chain in Python.

    Parameters
    ----------
    problem : SeatMPCProblem
    form : {"auto", "multiple_shooting", "stagewise", "condensed"}
        Multiple shooting with the seat states (sparse Hessian, scales best with ``N``), with the
        ``W_k`` states too, or condensed; "auto": multiple shooting, condensed with move blocking.
    warm_start : {True, "primal", False}
        Shifted primal and dual / shifted primal only / the constant-damping guess of E.44.
    ipopt_options : dict, optional
        Overrides of :data:`IPOPT_OPTIONS`.
    """

    kind = "ipopt"
    owns_filter_state = False

    def __init__(self, problem: SeatMPCProblem, form: str = "auto", warm_start=True,
                 ipopt_options: dict | None = None, name: str = "nmpc"):
        self.problem = problem
        choose_form(problem.horizon, form, allowed=("auto", "condensed", "stagewise", "multiple_shooting"))
        if form == "auto":
            form = "condensed" if problem.blocks is not None else "multiple_shooting"
        self.form = form
        if warm_start not in (True, False, "primal"):
            raise ParameterError("warm_start", warm_start, "True, False or 'primal'")
        self.warm_start = warm_start
        if ipopt_options is not None and not isinstance(ipopt_options, dict):
            raise ParameterError("ipopt_options", ipopt_options, "a dict of IPOPT options")
        opts = dict(IPOPT_OPTIONS, **(ipopt_options or {}))
        self.ipopt_options = opts
        base = {"expand": True, "print_time": False, "error_on_fail": False}
        cold = dict(base, ipopt=dict(opts))
        warm = dict(base, ipopt=dict(opts, **IPOPT_WARM_OPTIONS))
        for key in ("warm_start_init_point", "mu_init"):
            if key in opts:           # an explicit user choice wins
                warm["ipopt"][key] = opts[key]  # type: ignore[index]
        hard = transcribe(problem, self.form)
        self._cold = _IpoptNLP(hard, cold, name + "_cold")
        self._warm = _IpoptNLP(hard, warm, name + "_warm") if warm_start is True else None
        # the slack unscaled: its scaling is for qrqp's active-set QPs (SeatMPCProblem.slack_scale)
        soft = dataclasses.replace(problem, slack_scale=1.0)
        self._soft = _IpoptNLP(transcribe(soft, self.form, soft=True), cold, name + "_soft")
        # Phi, Gamma of z_1 at c_min and c_max for the one-step reachability test (z_1 monotone in c_0)
        step = seat_zoh_step_function(problem.seat, problem.dt, problem.limits.c_max)  # type: ignore[union-attr]
        self._edges = [(np.array([float(step([1, 0], c, 0)[0]), float(step([0, 1], c, 0)[0])]),
                        float(step([0, 0], c, 1)[0])) for c in (problem.limits.c_min, problem.limits.c_max)]  # type: ignore[union-attr]
        self.reset()

    def reset(self) -> None:
        """Forget the warm start."""
        self._prev = None

    @staticmethod
    def _feasible(nlp, res, tol=1e-6):
        """The iterate meets the bounds and constraints to ``tol`` (stroke rows in units of ``z_lim``)."""
        tr = nlp.tr
        g, y = np.array(res["g"]).ravel(), np.array(res["x"]).ravel()
        viol = max(np.max(tr.lbg - g, initial=0.0), np.max(g - tr.ubg, initial=0.0),
                   np.max(tr.lby - y, initial=0.0), np.max(y - tr.uby, initial=0.0))
        return bool(np.isfinite(viol) and viol <= tol)

    def _reachable(self, x0, w0):
        zs = [float(row @ x0 + g * w0) for row, g in self._edges]
        return max(zs) >= -self.problem.z_lim and min(zs) <= self.problem.z_lim

    def _shifted(self, tr):
        xo, lx, lg = self._prev
        b = tr.stage_size
        gb = tr.dyn_rows if tr.form != "condensed" else 1
        return (np.concatenate([xo[b:], xo[-b:]]), np.concatenate([lx[b:], lx[-b:]]),
                np.concatenate([lg[gb:], lg[-gb:]]))

    def _outcome(self, nlp, res, p, statuses, iterations, **flags):
        xo = np.array(res["x"]).ravel()
        lim = self.problem.limits
        u = np.clip(xo[nlp.tr.u_index], 0.0, 1.0)
        z, v = (np.array(e).ravel() for e in nlp.plan(xo, p))
        return StepOutcome(lim.c_min + (lim.c_max - lim.c_min) * u[nlp.tr.owner], statuses,
                           iterations=iterations, cost=float(res["f"]), z_pred=z, v_pred=v, **flags)

    def solve(self, x0: npt.NDArray[np.float64], w: npt.NDArray[np.float64], c_prev: float,
              xa0: npt.NDArray[np.float64]) -> StepOutcome:
        """One control step from state ``x0`` with preview ``w`` (module notes)."""
        pr = self.problem
        u_prev = u_prev_of(pr, c_prev)
        p = np.concatenate([x0, w, [u_prev], xa0])
        statuses, iters = [], 0
        if self._reachable(x0, w[0]):
            nlp = self._warm if (self._warm is not None and self._prev is not None) else self._cold
            if self.warm_start and self._prev is not None:
                xg, lxg, lgg = self._shifted(nlp.tr)
                if nlp is not self._warm:
                    lxg = lgg = None
            else:
                xg, lxg, lgg = nlp.guess(u_prev, p), None, None
            res, status, it = nlp.solve(xg, p, lxg, lgg)
            statuses.append(status)
            iters += it
            if status in CONVERGED:
                self._prev = tuple(np.array(res[k]).ravel() for k in ("x", "lam_x", "lam_g"))  # type: ignore[assignment]
                return self._outcome(nlp, res, p, statuses, iters)
            if status in BUDGET_STATUSES and self._feasible(nlp, res):
                # the per-step budget (max_iter, max_wall_time) reached at a feasible iterate: applied, counted
                self._prev = None
                return self._outcome(nlp, res, p, statuses, iters, budget=True)
            precheck = False
        else:
            precheck = True
        # exact-penalty fallback (ride_opt.control.mpc.fallback)
        self._prev = None
        guess = self._soft.guess(u_prev, p)
        # slacks from zero (an infeasible start): from the smallest feasible slacks (~1e6 at z_lim = 1e-8 m)
        # IPOPT ended at 1.33x the safe law's weighted RMS (tests/test_mpc_unreachable_stroke.py)
        guess[self._soft.tr.n_y - self._soft.tr.n_s:] = 0.0
        res, status, it = self._soft.solve(guess, p)
        statuses.append(status)
        iters += it
        if status not in CONVERGED:
            out = safe_outcome(pr, x0, statuses, iters)
            out.precheck_infeasible = precheck
            return out
        tr = self._soft.tr
        slack = tr.slack_scale * float(np.max(np.array(res["x"]).ravel()[tr.n_y - tr.n_s:]))
        return self._outcome(self._soft, res, p, statuses, iters, soft=slack > SLACK_TOL,
                             elastic=slack <= SLACK_TOL, precheck_infeasible=precheck)
