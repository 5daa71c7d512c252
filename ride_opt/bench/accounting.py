"""Solver accounting of the MPC controllers: one set of definitions for every variant.

Every MPC table (``mpc-bench``, ``bench controllers``, the horizon sweep) reports, per run,
the counts defined in :data:`DEFINITIONS`, computed from the controller's ``diagnostics()``
by :func:`solver_accounting`.  Status counts are per *solver call*: an IPOPT NMPC step may
call the hard problem and then the exact-penalty problem, a QP-MPC step runs
``sqp_iterations`` OSQP solves.  ``soft`` and ``safe_law`` are per *control step*: every MPC
variant follows the one fallback rule of :mod:`ride_opt.control.mpc.fallback` (hard problem,
else the exact-penalty problem of eq. E.12 softened, else the safe law) and reports it under the
same keys, ``soft_steps`` and ``safe_law``.

IPOPT statuses map as ``Solve_Succeeded`` -> solved, ``Solved_To_Acceptable_Level`` ->
acceptable, ``Maximum_Iterations_Exceeded`` -> max_iter, ``Infeasible_Problem_Detected``
-> infeasible; OSQP statuses as ``solved`` -> solved, ``solved inaccurate`` -> inaccurate,
``maximum iterations reached`` -> max_iter, ``primal infeasible`` / ``dual infeasible``
(and their ``inaccurate`` forms) -> infeasible.  Any other status string -> other.  The QP-MPC
*uses* the iterate of "solved inaccurate" solves (clipped to the damper range), never that of a
"maximum iterations reached" one (safe law instead); both are counted here, not hidden.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["DEFINITIONS", "STATUS_KEYS", "solver_accounting", "definition_text"]

#: key -> definition (printed with every MPC table)
DEFINITIONS = {
    "solves": "solver calls (IPOPT NLP solves incl. fallbacks; OSQP QP solves)",
    "solved": "calls that converged to the requested tolerance (IPOPT Solve_Succeeded, OSQP solved)",
    "acceptable": "IPOPT Solved_To_Acceptable_Level (acceptable_tol 1e-4)",
    "max_iter": "calls stopped at the iteration limit (IPOPT Maximum_Iterations_Exceeded, OSQP maximum "
                "iterations reached); the iterate is never applied",
    "infeasible": "calls reporting infeasibility (IPOPT Infeasible_Problem_Detected, OSQP primal/dual infeasible)",
    "inaccurate": "OSQP solved inaccurate (iterate applied)",
    "other": "any other solver status (restoration failure, numerical error, ...)",
    "soft": "control steps whose applied damping came from a converged solve of the stroke-softened "
            "(exact-penalty, E.12) problem with a slack in use (> 1e-6 z_lim; SQP NMPC > 1e-9 z_lim)",
    "safe_law": "control steps on the safe law (c_max within 80 % of z_lim, else c_passive): no converged solution",
}
STATUS_KEYS = ("solved", "acceptable", "max_iter", "infeasible", "inaccurate", "other")

_MAP = {
    "Solve_Succeeded": "solved", "solved": "solved",
    "Solved_To_Acceptable_Level": "acceptable",
    "Maximum_Iterations_Exceeded": "max_iter", "maximum iterations reached": "max_iter",
    "Infeasible_Problem_Detected": "infeasible", "primal infeasible": "infeasible",
    "dual infeasible": "infeasible", "primal infeasible inaccurate": "infeasible",
    "dual infeasible inaccurate": "infeasible",
    "solved inaccurate": "inaccurate",
}


def solver_accounting(diagnostics: Mapping[Any, Any]) -> dict[str, int] | None:
    """Counts of :data:`DEFINITIONS` from a controller's ``diagnostics()`` dict.

    Parameters
    ----------
    diagnostics : dict
        ``statuses`` (status string -> count), ``soft_steps``, ``safe_law`` as written by every MPC
        variant (:mod:`ride_opt.control.mpc.fallback`).  Without ``soft_steps`` (diagnostics
        recorded before it existed) ``soft`` is inferred from ``fallbacks``.

    Returns
    -------
    dict or None
        None for a controller without solver statistics (passive, skyhook, ...).
    """
    d = diagnostics or {}
    statuses = d.get("statuses")
    if statuses is None:
        return None
    out = {k: 0 for k in ("solves",) + STATUS_KEYS}
    for status, n in statuses.items():
        key = _MAP.get(str(status), "other")
        out[key] += int(n)
        out["solves"] += int(n)
    safe = int(d.get("safe_law", 0))
    if "soft_steps" in d:
        soft = int(d["soft_steps"])
    else:
        fallbacks = int(d.get("fallbacks", 0))
        # IPOPT NMPC: 'fallbacks' counts steps that went to the soft problem, safe-law steps among them
        soft = fallbacks - safe if "precheck_infeasible" in d else fallbacks
    out["soft"] = max(soft, 0)
    out["safe_law"] = safe
    return out


def definition_text() -> list[str]:
    """The definitions as printable lines."""
    return ["accounting: " + f"{k}: {v}" for k, v in DEFINITIONS.items()]
