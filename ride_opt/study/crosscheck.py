"""Cross-check of the solver twins: each IPOPT preset run itself on a subset of seeds against its SQP twin.

The study reports an IPOPT preset (``nmpc``, ``weighted_nmpc``, ``weighted_nmpc_thesis``) from the
converged SQP controller that solves the same NLP (:func:`ride_opt.control.registry.solver_twin`,
:mod:`ride_opt.study.runs`).  Here IPOPT itself drives the same road seeds, and the per-seed
vertical weighted RMS of the two closed loops is compared with :func:`crosscheck_tolerance`.
A difference beyond it, a failed run, or a step either solver could not answer (``failures``)
fails the check: ``status = "failed"``, listed among the run's failures (``reproduce`` exits 1).
"""


from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from ride_opt.control.registry import controller_entry, controller_names, solver_twin

if TYPE_CHECKING:
    from ride_opt.models.seat import SeatParameters
    from ride_opt.study.runs import RunCache
    from ride_opt.sweep.spec import PointSpec

__all__ = ["crosscheck_tolerance", "solver_crosscheck", "twinned_controllers"]


def twinned_controllers(names: Sequence[str] | None = None) -> list[str]:
    """The registry controllers (of ``names``, default all) that have a solver twin."""
    return [n for n in (controller_names() if names is None else names) if solver_twin(n) is not None]


def crosscheck_tolerance(seat: SeatParameters) -> tuple[float, str]:
    """Relative tolerance of the per-seed vertical weighted RMS, IPOPT vs twin, and its derivation.

    Each step both solvers stop at a KKT point to their acceptance level on the normalised
    damping ``u = (c - c_min) / (c_max - c_min)``: IPOPT's ``acceptable_tol`` (1e-4,
    :data:`ride_opt.control.mpc.ipopt.IPOPT_OPTIONS`; ``tol`` 1e-6 when fully solved) and the
    SQP's ``acceptable_tol`` (1e-6, :class:`ride_opt.control.mpc.sqp_step.SQPSettings`; 1e-10
    when solved).  The commands may then differ by ``du = 1e-4 + 1e-6``, i.e.
    ``dc = du (c_max - c_min)``.  The seat acceleration, and with it its weighted RMS, is
    first order in the damper force ``c v``; the largest relative change of that force for a
    damping error ``dc`` is ``dc / c_min`` (the smallest damping commanded).  Hence
    ``tol = du (c_max - c_min) / c_min`` (1.9e-3 for the baseline seat's 73-1460 N s/m).
    The NLP is non-convex: where two damping plans cost the same within the solver
    tolerance the loops may take different ones for a step; that is within the bound as long
    as its effect on the ride is -- if not, the check fails and says so.
    """
    from ride_opt.control.mpc.ipopt import IPOPT_OPTIONS
    from ride_opt.control.mpc.sqp_step import SQPSettings

    du = float(IPOPT_OPTIONS["acceptable_tol"]) + float(SQPSettings().acceptable_tol)
    tol = du * (seat.c_max - seat.c_min) / seat.c_min
    return tol, (f"relative, per seed: (IPOPT acceptable_tol {IPOPT_OPTIONS['acceptable_tol']:g} + SQP acceptable_tol "
                 f"{SQPSettings().acceptable_tol:g}) in normalised damping x (c_max - c_min) / c_min = "
                 f"{du:.4g} x ({seat.c_max:g} - {seat.c_min:g}) / {seat.c_min:g} = {tol:.3g}: the weighted RMS is "
                 "first order in the damper force, whose largest relative change for a damping error is dc / c_min")


def _status(row):
    """``"ok, fallbacks 7"`` / ``"failed: ..."`` of one run (its counters, :mod:`ride_opt.control.diagnostics`)."""
    from ride_opt.control.diagnostics import problem_text

    if row.get("status") != "ok":
        return f"failed: {row.get('error')}"
    d = row.get("diagnostics") or {}
    txt = problem_text(d)
    return f"{d.get('solves', '?')} solves" + (f", {txt}" if txt else "")


def solver_crosscheck(twin_points: Sequence[PointSpec], seat: SeatParameters, cache: RunCache | None = None,
                      workers: int | None = None, progress: Any = None) -> dict[str, Any]:
    """Run the IPOPT presets of ``twin_points`` themselves and compare each seed with its twin's row.

    Parameters
    ----------
    twin_points : sequence of PointSpec
        The points to check, labelled with the IPOPT preset (their twin rows are in ``cache``
        or are simulated here).
    seat : SeatParameters
        The seat of the truck (the damping range of :func:`crosscheck_tolerance`).
    cache : ride_opt.study.runs.RunCache, optional
    workers, progress
        As :func:`ride_opt.study.runs.run_shared`.

    Returns
    -------
    dict
        ``rows`` (controller, twin, road, seed, both vertical g, relative difference, statuses,
        CPU s, ``within_tolerance``), ``tolerance``, ``tolerance_rule``, ``status`` ("ok" /
        "failed") and ``error`` (what failed).
    """
    from ride_opt.study.runs import RunCache, run_shared

    cache = cache if cache is not None else RunCache()
    pts = list(twin_points)
    for p in pts:
        controller_entry(p.controller)
    n = len(pts)
    both = [replace(p, index=k) for k, p in enumerate(pts)] + [replace(p, index=n + k) for k, p in enumerate(pts)]
    rows = run_shared(both[:n], cache, workers, None, "twin runs") + \
        run_shared(both[n:], cache, workers, progress, "cross-check runs", twins=False)
    tol, rule = crosscheck_tolerance(seat)
    out, bad = [], []
    for twin, own in zip(rows[:n], rows[n:]):
        rec = {"controller": own["controller"], "twin": twin["solver"], "road": own["road"], "seed": own["seed"],
               "duration_s": own["duration_s"], "ipopt_vertical_g": own.get("weighted_rms_vertical_g"),
               "twin_vertical_g": twin.get("weighted_rms_vertical_g"), "ipopt_status": _status(own),
               "twin_status": _status(twin), "ipopt_cpu_s": own.get("cpu_s"), "twin_cpu_s": twin.get("cpu_s"),
               "ipopt_wall_s": own.get("wall_s"), "twin_wall_s": twin.get("wall_s")}
        ok = own.get("status") == "ok" and twin.get("status") == "ok"
        if ok:
            rec["relative_difference"] = rec["twin_vertical_g"] / rec["ipopt_vertical_g"] - 1.0
            ok = abs(rec["relative_difference"]) <= tol
            failures = [(lab, (r.get("diagnostics") or {}).get("failures", 0)) for lab, r in (("IPOPT", own),
                                                                                             ("twin", twin))]
            if any(f for _, f in failures):
                ok = False
                rec["note"] = ", ".join(f"{lab} {f} failed steps" for lab, f in failures if f)
        else:
            rec["relative_difference"] = None
        rec["within_tolerance"] = ok
        out.append(rec)
        if not ok:
            diff = rec["relative_difference"]
            bad.append(f"{rec['controller']} seed {rec['seed']}: "
                       + (f"{diff:+.2e} vs ±{tol:.2e}" if diff is not None else
                          f"IPOPT {rec['ipopt_status']}; twin {rec['twin_status']}")
                       + (f" ({rec['note']})" if rec.get("note") else ""))
    res = {"rows": out, "tolerance": tol, "tolerance_rule": rule, "metric": "weighted_rms_vertical_g",
           "status": "ok" if not bad else "failed"}
    if bad:
        res["error"] = "IPOPT and its SQP twin disagree beyond the solver tolerance: " + "; ".join(bad)
    return res
