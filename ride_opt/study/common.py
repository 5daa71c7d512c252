"""Small helpers shared by the study stages: reference objects, intervals, the study's runs as sweep points."""


from __future__ import annotations

import math
import os
import signal
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ride_opt.runtime.progress import Progress, StageWork  # noqa: F401  (the study's progress lines and units)
from ride_opt.sweep.results import t_interval

if TYPE_CHECKING:
    from ride_opt.sweep.spec import PointSpec


def ref(value: float | None, thesis: object, unit: str, tolerance_pct: float | None = None) -> dict[str, Any]:
    """A reproduced number: ``{"value", "thesis", "diff_pct", "unit"}`` (diff relative to the thesis)."""
    value = None if value is None else float(value)
    out: dict[str, Any] = {"value": value, "thesis": thesis, "diff_pct": None, "unit": unit}
    if value is not None and isinstance(thesis, (int, float)) and thesis not in (0, None):
        out["diff_pct"] = 100.0 * (value / float(thesis) - 1.0)
    if tolerance_pct is not None and out["diff_pct"] is not None:
        out["tolerance_pct"] = tolerance_pct
        out["within_tolerance"] = abs(out["diff_pct"]) <= tolerance_pct
    return out


#: the check of a change % whose tolerance is as wide as the thesis effect itself: it cannot fail
NOT_CHECKED = "not checked at this sample size"


def seeds_needed(scatter_pp: float | None, effect_pp: float, rounding_pp: float) -> int | None:
    """Seeds a paired seed mean needs before its tolerance is narrower than the effect it checks.

    The tolerance of a change % is ``rounding_pp + 2 scatter_pp / sqrt(n)``
    (:data:`ride_opt.study.stage_control.TOLERANCE_RULE`); it is narrower than ``|effect_pp|``
    once ``n > (2 scatter_pp / (|effect_pp| - rounding_pp))^2`` (seeds grow as
    (scatter / effect)^2).

    Parameters
    ----------
    scatter_pp : float or None
        Standard deviation of the per-seed paired change, pp (None or 0: unknown or no scatter).
    effect_pp : float
        The thesis' change %, pp.
    rounding_pp : float
        Half a unit of the thesis' last printed digit, pp.

    Returns
    -------
    int or None
        The smallest such ``n`` (at least 2); None when no number of seeds can (the print
        rounding alone covers the effect, or the scatter is unknown).
    """
    margin = abs(float(effect_pp)) - float(rounding_pp)
    if margin <= 0.0 or not scatter_pp:
        return None
    return max(2, int(math.floor((2.0 * float(scatter_pp) / margin) ** 2)) + 1)


def ref_pp(value_pct: float | None, thesis_pct: float | None, tolerance_pp: float | None = None,
           scatter_pp: float | None = None, seeds: int | None = None) -> dict[str, Any]:
    """A reproduced percentage: the difference is in percentage points (``diff_pp``).

    Parameters
    ----------
    value_pct, thesis_pct : float or None
        Ours and the thesis' change %.
    tolerance_pp : float, optional
        Tolerance of the comparison, pp.  When it is at least ``|thesis_pct|`` the check could
        not fail (ours would pass with no effect at all): ``within_tolerance`` is then None,
        ``check`` is :data:`NOT_CHECKED` and ``seeds_needed`` says how many seeds would make it
        a check (:func:`seeds_needed`, from ``scatter_pp``).
    scatter_pp : float, optional
        Standard deviation of the per-seed paired change, pp (for ``seeds_needed``).
    seeds : int, optional
        Seeds the value is a mean over (recorded beside ``seeds_needed``).

    Returns
    -------
    dict
        ``value``, ``thesis``, ``unit``, ``diff_pp`` and, with a tolerance, ``tolerance_pp``,
        ``within_tolerance`` (True / False / None) and ``check`` (``"pass"``, ``"fail"`` or
        :data:`NOT_CHECKED`).
    """
    out: dict[str, Any] = {"value": None if value_pct is None else float(value_pct), "thesis": thesis_pct, "unit": "%",
           "diff_pct": None, "diff_pp": None}
    if value_pct is not None and thesis_pct is not None:
        out["diff_pp"] = float(value_pct) - float(thesis_pct)
    if tolerance_pp is not None and out["diff_pp"] is not None:
        assert thesis_pct is not None  # diff_pp is only set with a thesis value
        out["tolerance_pp"] = tolerance_pp
        if tolerance_pp >= abs(float(thesis_pct)):
            out["within_tolerance"] = None
            out["check"] = NOT_CHECKED
            out["seeds"] = seeds
            out["scatter_pp"] = scatter_pp
            out["seeds_needed"] = seeds_needed(scatter_pp, float(thesis_pct), print_rounding_pp(thesis_pct))
        else:
            out["within_tolerance"] = abs(out["diff_pp"]) <= tolerance_pp
            out["check"] = "pass" if out["within_tolerance"] else "fail"
    return out


def seed_accounting(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """How many of a group's runs (seeds) succeeded: ``{"seeds_requested", "seeds_ok", "seeds_failed", "failed"}``.

    ``failed`` lists ``{"seed", "error"}`` of every failed run, so an average over the
    successful seeds always says how many it left out and why.
    """
    failed = [{"seed": r.get("seed"), "error": r.get("error")} for r in runs if r.get("status") != "ok"]
    return {"seeds_requested": len(runs), "seeds_ok": len(runs) - len(failed), "seeds_failed": len(failed),
            "failed": failed}


#: the one sign convention for "% vs baseline" in every table, JSON key and header
CHANGE_CONVENTION = "change % = 100 (ours - baseline) / baseline, negative = better (less acceleration)"


def change_pct(baseline: float, value: float) -> float:
    """Change in % against ``baseline``: ``100 (value - baseline) / baseline``, negative = better.

    The thesis prints the opposite sign ("% improvement"); compare with ``-improvement``.
    """
    return 100.0 * (value / baseline - 1.0)


def print_rounding_pp(printed: float) -> float:
    """Half a unit of the last printed digit of a thesis percentage (``14`` -> 0.5, ``8.3`` -> 0.05)."""
    text = repr(float(printed)).rstrip("0").rstrip(".") if float(printed) != int(printed) else str(int(printed))
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


def rounding_tolerance_pct(thesis_value: float, stats: dict[str, Any] | None = None) -> float:
    """Tolerance (%) of our number against a printed thesis value.

    Half a unit of the thesis' last printed digit, relative to the value, plus -- for a
    seed mean -- two standard errors of our mean (``stats`` from :func:`mean_ci`).
    """
    tol = 100.0 * print_rounding_pp(thesis_value) / abs(float(thesis_value))
    if stats and stats.get("n", 0) > 1 and stats.get("mean"):
        tol += 200.0 * stats["std"] / (abs(stats["mean"]) * math.sqrt(stats["n"]))
    return tol


def paired_change(base: dict[Any, float], ours: dict[Any, float]) -> dict[str, Any]:
    """Change % of ``ours`` against ``base`` on the seeds both ran (paired), with its seed scatter.

    Parameters
    ----------
    base, ours : dict
        ``{seed: value}``.

    Returns
    -------
    dict
        ``change_pct`` (100 (mean ours - mean base) / mean base over the common seeds),
        ``se_pp`` (standard error of the per-seed change, pp; 0 for one seed), ``seeds``.
    """
    seeds = sorted(set(base) & set(ours))
    if not seeds:
        return {"change_pct": None, "se_pp": None, "seeds": []}
    b = np.array([base[s] for s in seeds], dtype=float)
    x = np.array([ours[s] for s in seeds], dtype=float)
    per = 100.0 * (x / b - 1.0)
    se = float(np.std(per, ddof=1) / math.sqrt(per.size)) if per.size > 1 else 0.0
    return {"change_pct": float(100.0 * (x.mean() / b.mean() - 1.0)), "se_pp": se, "seeds": seeds}


def mean_ci(values: Sequence[float], confidence: float = 0.95) -> dict[str, Any]:
    """Mean, standard deviation and half-width of the Student-t confidence interval.

    The interval is :func:`ride_opt.sweep.results.t_interval` (the one Student-t interval of
    the package); ``std`` is 0 and ``ci95`` NaN for a single value.
    """
    s = t_interval(values, confidence)
    std = s.std if s.std is not None else 0.0
    half = s.half_width if s.half_width is not None else float("nan")
    return {"mean": s.mean, "std": std, "ci95": half, "n": int(s.n)}


#: what the study's stages read from a time-domain point (names in :mod:`ride_opt.analysis.ride_metrics`)
STUDY_METRICS = ("weighted_rms_vertical_g", "weighted_rms_longitudinal_g", "weighted_rms_total_g",
                 "weighted_rms_bands_vertical_g", "weighted_rms_bands_longitudinal_g", "weighted_rms_bands_total_g",
                 "max_seat_stroke_m", "bump_stop_contacts")


def time_points(specs: Sequence[dict[str, Any]]) -> list[PointSpec]:
    """Sweep points (:class:`~ride_opt.sweep.spec.PointSpec`) of the study's time-domain runs.

    Parameters
    ----------
    specs : sequence of dict
        ``truck`` (name or path, default ``baseline_rear_cab``), ``truck_overrides`` (dict,
        optional), ``road``, ``speed_mph``, ``duration_s``, ``seed``, ``controller`` (registry
        name, default passive), ``controller_options`` (constructor overrides, optional), ``dt``
        (default 0.01), ``bump_stop`` (dict of :class:`ride_opt.models.seat.BumpStop` fields,
        optional), ``metrics`` (default :data:`STUDY_METRICS`) and ``label`` (optional: the
        design label of the row, e.g. ``"FSO1"``).

    Returns
    -------
    list of PointSpec
        With ``details`` on (the rows carry the simulation wall time and the controller diagnostics).
    """
    from pathlib import Path

    from ride_opt.params import load_truck
    from ride_opt.sweep.spec import PointSpec

    trucks, out = {}, []
    for i, s in enumerate(specs):
        name = str(s.get("truck", "baseline_rear_cab"))
        if name not in trucks:
            trucks[name] = load_truck(name).to_dict()
        overrides = {k: float(v) for k, v in (s.get("truck_overrides") or {}).items()}
        out.append(PointSpec(index=i, method="time", road=s["road"], speed_mph=float(s["speed_mph"]),
                             seed=int(s.get("seed", 0)), controller=s.get("controller", "passive"), horizon=None,
                             truck=Path(name).stem, design=s.get("label", "baseline"), overrides=overrides,
                             duration_s=float(s.get("duration_s", 120.0)), dt=float(s.get("dt", 0.01)),
                             metrics=tuple(s.get("metrics") or STUDY_METRICS), truck_parameters=trucks[name],
                             bump_stop=s.get("bump_stop"), details=True,
                             controller_options=s.get("controller_options") or None))
    return out


def item_axes(item: dict[str, Any]) -> dict[str, Any]:
    """The axis columns of a point sent to a worker (its ``to_dict()`` form), with None for its metrics."""
    from ride_opt.sweep.spec import PointSpec

    p = PointSpec.from_dict(item)
    return dict(p.axes(), **{m: None for m in p.metrics})


def run_points(points: Sequence[PointSpec], workers: int | None = None, progress: Any = None,
               label: str = "runs") -> list[dict[str, Any]]:
    """Evaluate sweep points with :func:`ride_opt.sweep.evaluate.evaluate_point`, keeping their order.

    A local process pool (:func:`~ride_opt.runtime.executors.local_pool`: the job's shared pool if one
    is open, else a new one; one BLAS thread per worker) when there is more than one point and one
    worker, else in this process.

    Returns
    -------
    list of dict
        The result rows, in the order of ``points`` (a failed point -- an exception in the
        evaluation, or a worker lost beyond the executor's retries -- is a row with
        ``status = "failed"`` and its ``error``; the stages count and show them).
    """
    from ride_opt.runtime.executors import SerialExecutor, default_workers, local_pool
    from ride_opt.sweep.evaluate import evaluate_point

    points = list(points)
    workers = workers or min(default_workers(), len(points)) or 1
    rows: list[dict[str, Any] | None] = [None] * len(points)
    where = {p.index: k for k, p in enumerate(points)}
    if len(where) != len(points):
        raise ValueError("run_points: two points with the same index")
    serial = workers <= 1 or len(points) <= 1
    if not serial:   # compile the truck stepper here, once, before the workers would each compile it
        from ride_opt.analysis.simulate import compiled_step

        compiled_step(4)
    executor = SerialExecutor() if serial else local_pool(workers)
    # a reporter with ``to`` (a StageWork unit) is moved by the runs' expected costs (ride_opt.study.costs)
    from ride_opt.runtime.progress import BatchEstimate
    from ride_opt.study.costs import POOL_START_S, point_cost

    w = 1 if serial else min(workers, len(points))
    start = 0.0 if serial else POOL_START_S
    batch = BatchEstimate([point_cost(p) for p in points], w)
    total = start + batch.total / w
    with executor:
        for done, (item, row, exc) in enumerate(executor.results(evaluate_point, [p.to_dict() for p in points]), 1):
            if exc is not None:  # evaluate_point records failures itself; this is a worker that was lost
                row = dict(item_axes(item), status="failed", error=f"{type(exc).__name__}: {exc}".splitlines()[0],
                           details={})
            rows[where[item["index"]]] = row
            share = batch.complete(where[item["index"]])
            if progress is not None and hasattr(progress, "to"):
                progress.to((start + share * batch.total / w) / total, f"{label} {done}/{len(points)}")
            elif progress:
                progress.bar(label, done, len(points))
    return cast("list[dict[str, Any]]", rows)  # every point's row is set: the executor yields each item once



#: the signals held off while the study's files are replaced (their handlers run right after)
_HELD = {signal.SIGINT, signal.SIGTERM}


def write_files_atomically(files: dict[str, str]) -> None:
    """Write ``{path: text}``: each file to a temporary beside it, then ``os.replace`` over the old one.

    A reader (or a run killed part-way) sees every file either whole and old or whole and new,
    never cut short.  SIGINT and SIGTERM are held off while the files are written, so an
    interrupt between two stages cannot leave ``results.json`` new and ``report.md`` old.

    Parameters
    ----------
    files : dict
        Path -> the file's text (UTF-8).
    """
    held = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD) if hasattr(signal, "pthread_sigmask") else None
    try:
        for path, text in files.items():
            tmp = f"{path}.tmp"
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
    finally:
        if held is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
