"""The one fallback rule of every MPC variant when the stroke bound E.12 cannot be met, and its counters.

Every MPC controller of :mod:`ride_opt.control.registry` (IPOPT NMPC, SQP/RTI NMPC, QP-MPC,
blocked preview MPC, weighted or not) answers a control step in exactly one of three ways, and
counts it under the same diagnostics keys:

1. **hard** -- a converged solution of the problem with the hard stroke bound
   ``|z_i| <= z_lim``, i = 1..N (thesis eq. E.12; eq. 5.28 in §5.9).  For the QP variants this
   is the exact-penalty QP below with every slack <= :data:`SLACK_TOL` (an exact penalty returns
   the hard solution whenever one exists).
2. **soft-constraint solve** (``soft_steps``) -- when the hard bound is unreachable (e.g. the
   stroke is already beyond ``z_lim`` and moving outwards, or the road forces more stroke than
   ``c_max`` can stop) or the hard solve fails, the controller solves the *exact-penalty*
   problem: ``|z_i| / z_lim <= 1 + s_i``, ``s_i >= 0`` and ``slack_weight * sum s_i`` (QP-MPC:
   per step; blocked MPC: one L-infinity slack) added to the cost.  With a weight above the
   largest multiplier it returns the hard solution whenever one exists; otherwise, at the
   weights used (1e3-1e4 per unit of ``z_lim`` against (m/s^2)^2), the violation dominates the
   cost: the minimum-violation plan.  It is applied only if that solve *converged*
   (:data:`CONVERGED`); a step is counted in ``soft_steps`` when a slack larger than
   :data:`SLACK_TOL` (units of ``z_lim``) is in use.
3. **safe law** (``safe_law``) -- when no converged solution exists (the soft solve also failed,
   stopped at its iteration limit, or reported infeasibility), the documented safe law of
   :func:`ride_opt.control.base.safe_law_damping` is applied: ``c_max`` when
   ``|stroke| >= 0.8 z_lim`` (stop the motion), otherwise ``c_passive``.  With an unreachable
   bound that is ``c_max``: the stroke-minimising damping.

A non-converged iterate (OSQP "maximum iterations reached", IPOPT
``Maximum_Iterations_Exceeded``) is never applied: with the bound unreachable such an
iterate is whatever the solver stopped at (the QP-MPC used to apply it and drove the damper
towards ``c_min``).  Solver statuses are counted per call in ``statuses`` and mapped by
:func:`ride_opt.bench.accounting.solver_accounting`; ``fallbacks`` (steps not answered by
the hard problem = ``soft_steps + safe_law``, plus for the IPOPT/SQP NMPC the steps whose
soft problem returned zero slacks, ``elastic``) and ``failures`` (solver calls with a status
other than converged, max_iter or infeasible) keep their meaning for every variant.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ride_opt.control.mpc.solvers import StepOutcome

__all__ = ["SLACK_TOL", "CONVERGED", "MPCCounters", "DAQP_STATUS", "daqp_status"]

#: a slack above this (units of z_lim) means the stroke-softened problem's slack is in use
SLACK_TOL = 1e-6

#: solver statuses whose solution is applied: IPOPT, OSQP, DAQP (DAQP as mapped by :func:`daqp_status`)
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level", "solved", "solved inaccurate")

#: DAQP exit flags -> the status names of :mod:`ride_opt.bench.accounting`
DAQP_STATUS = {1: "solved", 2: "solved", -1: "primal infeasible", -4: "maximum iterations reached"}


def daqp_status(stats: Mapping[str, Any]) -> str:
    """Status name of a CasADi ``conic`` DAQP solve from its ``stats()`` (``"daqp exit <flag>"`` if unknown)."""
    flag: Any = stats.get("return_status")  # an int, a numeric string, or missing
    try:
        flag = int(flag)
    except (TypeError, ValueError):
        pass
    status = DAQP_STATUS.get(flag, f"daqp exit {flag}")
    if not stats.get("success", False) and status == "solved":
        status = f"daqp exit {flag}"
    return status


_MAX_ITER = ("Maximum_Iterations_Exceeded", "maximum iterations reached")
_INFEASIBLE = ("Infeasible_Problem_Detected", "primal infeasible", "dual infeasible",
               "primal infeasible inaccurate", "dual infeasible inaccurate")


class MPCCounters:
    """Per-call status and per-step outcome counters of every MPC variant (one set of keys).

    Attributes
    ----------
    solves : int
        Control steps.
    iterations : list of int
        Solver iterations per step.
    statuses : dict
        Status string -> solver calls.
    max_iter, infeasible, failures : int
        Calls stopped at the iteration limit, reporting infeasibility, any other non-converged status.
    soft_steps, elastic, safe_law, precheck_infeasible, budget_steps : int
        Steps answered by the soft solve with a slack > :data:`SLACK_TOL` / by the soft solve with zero
        slacks (a hard solution) / by the safe law; steps whose bound was unreachable in one step; steps
        that applied the feasible iterate at the iteration budget.
    """

    def __init__(self):
        self.solves = 0
        self.iterations = []
        self.statuses = {}
        self.max_iter = self.infeasible = self.failures = 0
        self.soft_steps = self.elastic = self.safe_law = self.precheck_infeasible = self.budget_steps = 0

    @property
    def fallbacks(self) -> int:
        """Steps not answered by the hard problem directly: soft solves (elastic included) and the safe law."""
        return self.soft_steps + self.elastic + self.safe_law

    def count_status(self, status: str) -> bool:
        """Count one solver call; return True if its solution may be applied (:data:`CONVERGED`)."""
        self.statuses[status] = self.statuses.get(status, 0) + 1
        if status in CONVERGED:
            return True
        if status in _MAX_ITER:
            self.max_iter += 1
        elif status in _INFEASIBLE:
            self.infeasible += 1
        else:
            self.failures += 1
        return False

    def count_step(self, outcome: StepOutcome) -> None:
        """Count one control step's :class:`~ride_opt.control.mpc.solvers.StepOutcome`."""
        self.solves += 1
        for status in outcome.statuses:
            self.count_status(status)
        self.iterations.append(int(outcome.iterations))
        self.soft_steps += bool(outcome.soft)
        self.elastic += bool(outcome.elastic)
        self.safe_law += bool(outcome.safe_law)
        self.precheck_infeasible += bool(outcome.precheck_infeasible)
        self.budget_steps += bool(outcome.budget)

    def to_dict(self) -> dict:
        """The counters under the keys every MPC variant reports."""
        it = np.asarray(self.iterations) if self.iterations else np.zeros(1, dtype=int)
        return {"solves": self.solves, "iterations_total": int(it.sum()), "iterations_mean": float(it.mean()),
                "iterations_median": float(np.median(it)), "iterations_max": int(it.max()),
                "statuses": dict(self.statuses), "fallbacks": self.fallbacks, "soft_steps": self.soft_steps,
                "elastic": self.elastic, "safe_law": self.safe_law, "precheck_infeasible": self.precheck_infeasible,
                "budget_steps": self.budget_steps, "max_iter": self.max_iter, "infeasible": self.infeasible,
                "failures": self.failures}
