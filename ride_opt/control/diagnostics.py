"""Controller diagnostics carried from every run into the tables that summarise runs.

A controller's :meth:`~ride_opt.control.base.SeatController.diagnostics` (plus the
simulators' own ``nonfinite_commands`` count, :class:`ride_opt.control.base.CommandGuard`)
holds counters -- fallbacks, failures, safe-law steps, solver statuses -- and timing
figures.  A table over several runs (seeds, sweep points) keeps the counters of *every*
run: :func:`counters` extracts them from one run, :func:`combine` adds them over runs,
and :func:`problem_text` says in one line what went wrong, if anything.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

__all__ = ["COUNTER_KEYS", "PROBLEM_KEYS", "counters", "combine", "problem_text"]

#: counters of a run that mean a step was not the controller's regular answer
PROBLEM_KEYS = ("fallbacks", "soft_steps", "failures", "safe_law", "nonfinite_commands", "max_iter", "infeasible",
                "precheck_infeasible")
#: the counters kept (others: timing figures, not summed)
COUNTER_KEYS = PROBLEM_KEYS + ("elastic", "solves", "steps")


def _is_count(v):
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def counters(diagnostics: Mapping[Any, Any]) -> dict[Any, Any]:
    """The integer counters of one run's diagnostics (and count dicts such as solver statuses).

    Keys in :data:`COUNTER_KEYS` with integer values, and every value that is a dict of
    integer counts (e.g. ``{"solved": 2990, "maximum iterations reached": 10}``), are kept.
    """
    out: dict[str, Any] = {}
    for k, v in (diagnostics or {}).items():
        if k in COUNTER_KEYS and _is_count(v):
            out[k] = int(v)
        elif isinstance(v, dict) and v and all(_is_count(x) for x in v.values()):
            out[k] = {str(s): int(x) for s, x in v.items()}
    return out


def combine(per_run: Iterator[Any] | Sequence[Any]) -> dict[Any, Any]:
    """Sum the counters of several runs: ``{"runs": n, "fallbacks": total, ..., "statuses": {...}}``."""
    out = {"runs": 0}
    for d in per_run:
        out["runs"] += 1
        for k, v in counters(d).items():
            if isinstance(v, dict):
                acc = out.setdefault(k, {})  # type: ignore[arg-type]
                for s, x in v.items():
                    acc[s] = acc.get(s, 0) + x  # type: ignore[attr-defined, index]
            else:
                out[k] = out.get(k, 0) + v
    return out


def problem_text(combined: Mapping[Any, Any]) -> str:
    """``"fallbacks 3, safe_law 1"`` for the non-zero problem counters, or ``""``."""
    return ", ".join(f"{k} {combined[k]}" for k in PROBLEM_KEYS if combined.get(k))
