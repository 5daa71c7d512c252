"""Running a sweep: resumable, fault-tolerant, in parallel; and the thesis' gravel controller comparison.

:func:`run_sweep` evaluates every point of a :class:`~ride_opt.sweep.spec.SweepSpec` that
the output directory does not already hold, on a local process pool (default: all
cores) or a Dask cluster, appending each row as it completes; then it rebuilds the
tables, the per-group summary and the figures from every row of the sweep.

Output directory::

    sweep_parameters.json   the sweep file (text and parsed), package version; per run: machine, executor, times
    results.jsonl           append-only rows (the resume store)
    results.csv, .json      one row per point: axes, metrics, wall time, status, error
    summary.json, .csv      per group: mean, std, 95 % t CI, n; change vs passive (paired by seed)
    box_<metric>.png        per metric: boxes per controller, a panel per road/speed
    vs_passive.png          % change vs passive with 95 % CI
"""

from __future__ import annotations

import json
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any

import ride_opt
from ride_opt import validation as val
from ride_opt.analysis.ride_metrics import metric_entry
from ride_opt.control.diagnostics import problem_text
from ride_opt.control.registry import controller_entry
from ride_opt.machine import machine_info as _machine_info
from ride_opt.params import read_toml
from ride_opt.runtime import interrupts
from ride_opt.runtime.executors import default_workers, make_executor
from ride_opt.runtime.progress import Progress
from ride_opt.runtime.work import SweepLines
from ride_opt.sweep.evaluate import evaluate_point
from ride_opt.sweep.lock import DirectoryLock
from ride_opt.sweep.lock import describe as describe_holder
from ride_opt.sweep.preview import PREVIEW_AXES, preview_metric_applies
from ride_opt.sweep.results import summarize, write_json, write_summary, write_tables
from ride_opt.sweep.spec import SweepSpec, load_sweep, sweep_file, sweep_from_mapping
from ride_opt.sweep.store import ResultStore, is_finite_number, strict_row

if TYPE_CHECKING:
    from ride_opt.sweep.results import SweepSummary
    from ride_opt.sweep.spec import PointSpec


class SweepTerminated(KeyboardInterrupt):
    """SIGTERM arrived during :func:`run_sweep`: handled like Ctrl-C (rows kept, tables written), exit 143."""

    exit_status = 128 + signal.SIGTERM


def _terminated(signum):
    """The exception for SIGTERM (see :func:`ride_opt.runtime.interrupts.latched`)."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # the tables are being written: a second SIGTERM waits
    return SweepTerminated(f"terminated by {signal.Signals(signum).name}")


#: the interrupts a sweep latches (SIGINT -> KeyboardInterrupt is always latched)
INTERRUPTS = {signal.SIGTERM: _terminated}


def machine_info() -> dict[str, Any]:
    """Where the sweep ran: host, CPU model, cores, OS, Python and key library versions."""
    return _machine_info()




def estimated_cost(point: PointSpec) -> float:
    """A point's expected work in passive-run seconds (frequency points are nearly free)."""
    if point.method == "frequency":
        return 0.05
    c = controller_entry(point.controller).relative_cost
    if point.horizon is not None:
        c *= max(1.0, point.horizon / 10.0)
    if point.preview_source in ("road_sensor", "wheelbase"):  # Kalman filter + truck-model prediction every step
        c *= 3.0
    return c * point.duration_s * 0.01 / point.dt


@dataclass
class SweepRun:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    spec : SweepSpec
    out_dir : Path
    rows : list of dict
        One row per point of the sweep, in point order (points not evaluated because
        the run was interrupted are absent).
    summary : SweepSummary
    n_points, n_evaluated, n_skipped, n_failed : int
        Points in the sweep, evaluated in this run, found done, and failed (among the rows).
    n_missing : int
        Points of the sweep without a usable row in the store at the end (interrupted
        runs; never silently: :attr:`complete` is False and the CLI exits non-zero).
    warnings : list of str
        Store problems found and repaired (torn last line, unusable rows), each naming
        the file and line; worker losses.
    worker_losses, points_retried : int
        Local pool breaks in this run (a worker process died) and the points evaluated
        again because of them (see :class:`~ride_opt.runtime.executors.LocalPoolExecutor`).
    wall_s : float
    executor : dict
    files : dict
        Name -> path of everything written.
    """

    spec: SweepSpec
    out_dir: Path
    rows: list
    summary: SweepSummary
    n_points: int
    n_evaluated: int
    n_skipped: int
    n_failed: int
    wall_s: float
    executor: dict
    files: dict = field(default_factory=dict)
    n_missing: int = 0
    warnings: list = field(default_factory=list)
    worker_losses: int = 0
    points_retried: int = 0

    @property
    def complete(self) -> bool:
        """Every point of the sweep has a row (ok or failed) in the store."""
        return self.n_missing == 0 and len(self.rows) == self.n_points

    @property
    def ok(self) -> bool:
        """Complete and no point failed (the CLI's exit status 0)."""
        return self.complete and self.n_failed == 0

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.spec.name, "out_dir": str(self.out_dir), "n_points": self.n_points,
                "n_rows": len(self.rows), "n_missing": self.n_missing,
                "n_evaluated": self.n_evaluated, "n_skipped": self.n_skipped, "n_failed": self.n_failed,
                "complete": self.complete, "warnings": self.warnings, "worker_losses": self.worker_losses,
                "points_retried": self.points_retried, "wall_s": self.wall_s,
                "executor": self.executor, "files": self.files, "summary": self.summary.to_dict()}


def _failed_row(point, exc):
    row = point.axes()
    row.update({m: None for m in point.metrics})
    row.update(status="failed", error=f"{type(exc).__name__}: {exc}".splitlines()[0][:500], traceback=None,
               wall_s=0.0, cpu_s=0.0, worker=None, version=ride_opt.__version__)
    return row


#: the columns of a stored row that must equal its point's (the key is a hash of them, so a mismatch is corruption)
IDENTITY_COLUMNS = ("method", "road", "speed_mph", "seed", "controller", "horizon", "truck", "design", "overrides",
                    "duration_s", "dt") + PREVIEW_AXES


def row_problem(row: Mapping[str, Any], point: PointSpec) -> str | None:
    """Why a stored row cannot stand for ``point`` (None if it can).

    The row must carry the point's axes, and an "ok" row every metric of the point, each
    numeric metric a finite number (an old store's null or infinite "ok" metric is not
    a result).
    """
    axes = point.axes()
    for c in IDENTITY_COLUMNS:
        if row.get(c) != axes[c]:
            return f"{c} = {row.get(c)!r} does not match its point ({axes[c]!r})"
    if row.get("status") == "ok":
        for m in point.metrics:
            if m not in row:
                return f"an ok row without metric {m}"
            if row[m] is None and not preview_metric_applies(m, point):
                continue  # a preview metric of a point without that preview: None by definition
            if metric_entry(m).numeric and not is_finite_number(row[m]):
                return f"an ok row with {m} = {row[m]!r}, not a finite number"
    return None


def _usable_rows(store, stored, spec, warn):
    """The stored rows that stand for points of ``spec`` (the others are warned about and re-evaluated)."""
    usable = {}
    for p in spec.points:
        r = stored.get(p.key)
        if r is None:
            continue
        why = row_problem(r, p)
        if why is None:
            usable[p.key] = r
        elif warn is not None:
            warn(f"{store.path} line {store.line_of.get(p.key, '?')}: {why}; its point is evaluated again")
    return usable


def _stderr_warning(msg):
    print(f"warning: {msg}", file=sys.stderr, flush=True)


def _previous_runs(path):
    """The run records of an earlier ``sweep_parameters.json`` in the same directory (resumed sweeps)."""
    try:
        runs = json.loads(Path(path).read_text()).get("runs", [])
    except (OSError, ValueError, AttributeError):
        return []
    return runs if isinstance(runs, list) else []


def run_sweep(spec: SweepSpec, out_dir: Path | str, workers: int | None = None, scheduler: str | None = None,
              executor: Any = None, progress: bool = True, retry_failed: bool = True,
              plots: bool = True, warn: Callable[..., Any] | None = _stderr_warning, wait: bool = False) -> SweepRun:
    """Evaluate a sweep into ``out_dir``, skipping the points it already holds.

    Parameters
    ----------
    spec : SweepSpec, str or Path
        A sweep, a sweep file, or the name of one in ``problems/sweeps``.
    out_dir : str or Path
        Output directory (see the module docstring for its files).
    workers : int, optional
        Local worker processes (default: every core); ignored with ``scheduler``.
    scheduler : str, optional
        Dask scheduler address (``tcp://HOST:8786``): run on that cluster instead.
    executor : object, optional
        An executor from :mod:`ride_opt.runtime.executors` (overrides ``workers`` and
        ``scheduler``; not closed here).
    progress : bool or Progress-like
        Print a line per completed point with the ETA on stderr.
    retry_failed : bool
        Evaluate again the points whose stored row failed (default); False keeps them.
    plots : bool
        Write the PNG figures.
    warn : callable or None
        Called with each warning line (store repairs, unusable rows); default: print on
        stderr.  The warnings are also in :attr:`SweepRun.warnings`.
    wait : bool
        If another run holds ``out_dir`` (see :mod:`ride_opt.sweep.lock`), wait for it
        to finish instead of raising :class:`~ride_opt.sweep.lock.DirectoryLocked`.

    Returns
    -------
    SweepRun

    Notes
    -----
    A point's key is a hash of its full specification (truck parameters and overrides
    included) and ``ride_opt.__version__``; a row is reused only if its key matches, so
    a changed truck file, design or package version re-evaluates the affected points.
    One run at a time writes a directory: the run holds ``out_dir/.lock`` (``flock``)
    from start to end.  Before anything is appended the store is repaired: a torn last
    line (the writer died mid-row) and every unusable row (not strict JSON, missing
    fields, a non-string key, a non-finite or missing metric in an "ok" row, axes that
    do not match the key) are skipped with a warning naming the file and line, and
    their points evaluated again.  The run counts the points without a row
    (:attr:`SweepRun.n_missing`).
    On ``KeyboardInterrupt`` (Ctrl-C) or SIGTERM (raised here as :class:`SweepTerminated`,
    a ``KeyboardInterrupt``) the workers are killed, the finished rows stay in
    ``results.jsonl`` and the tables of what is done are written before the interrupt
    propagates.
    """
    t0 = time.perf_counter()
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    out = Path(out_dir)
    store = ResultStore(out)
    warnings = []

    def _warn(msg):
        warnings.append(msg)
        if warn is not None:
            warn(msg)

    # SIGTERM (kill, a batch system's time limit) is handled like Ctrl-C: the rows are kept and the tables written;
    # both are latched, so an interrupt that CasADi swallows is raised again at the next check
    with interrupts.latched(INTERRUPTS):  # type: ignore[arg-type]
        interrupts.check()
        lock = DirectoryLock(out).acquire(wait=wait, on_wait=_warn)
        try:
            if lock.previous:
                _warn(f"{lock.path}: the previous run ({describe_holder(lock.previous)}) ended without releasing "
                      "the directory (killed?); its finished rows are kept")
            return _evaluate_into(spec, out, store, warnings, _warn, t0, workers, scheduler, executor, progress,
                                  retry_failed, plots)
        finally:
            lock.release()


def _evaluate_into(spec, out, store, warnings, _warn, t0, workers, scheduler, executor, progress, retry_failed,
                   plots):
    """The body of :func:`run_sweep`, with the directory locked."""
    for msg in store.repair():
        _warn(msg)
    stored = _usable_rows(store, store.load(), spec, _warn)
    pending = [p for p in spec.points
               if p.key not in stored or (retry_failed and stored[p.key].get("status") != "ok")]
    n_skipped = len(spec.points) - len(pending)
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")

    own = executor is None and bool(pending)
    if own:
        n_work = None if workers is None else val.positive_int("workers", workers, 1)
        if scheduler is None:
            n_work = min(n_work or default_workers(), len(pending))
        executor = make_executor(workers=n_work, scheduler=scheduler)
    ex_info = executor.describe() if executor is not None else {"executor": None, "workers": 0}
    if hasattr(executor, "on_event"):  # worker losses, pool restarts and retries
        executor.on_event = _warn
    losses0 = getattr(executor, "n_worker_losses", 0), getattr(executor, "n_retried", 0)
    this_run = {"started_utc": started, "executor": ex_info, "machine": machine_info(),
                "ride_opt_version": ride_opt.__version__, "n_pending": len(pending), "n_skipped": n_skipped}
    params = {"sweep": spec.to_dict(), "ride_opt_version": ride_opt.__version__, "n_points": len(spec.points),
              "runs": _previous_runs(out / "sweep_parameters.json") + [this_run]}
    files = {"sweep_parameters": str(write_json(out / "sweep_parameters.json", params)),
             "results_jsonl": str(store.path)}

    reporter = None
    if progress is True and pending:
        reporter = SweepLines(Progress(), len(pending), n_skipped, ex_info.get("workers", 1), estimated_cost,
                              list(pending))
    elif progress not in (True, False, None):
        reporter = progress
    n_eval = 0
    by_key = {p.key: p for p in pending}
    interrupted = False
    try:
        interrupts.check()  # an interrupt CasADi swallowed while the spec or the executor was built
        if pending:
            # the most expensive points first: fewer idle workers at the end (longest-processing-time order)
            order = sorted(pending, key=lambda p: (-estimated_cost(p), p.index))
            for item, row, exc in executor.results(evaluate_point, [p.to_dict() for p in order]):
                point = by_key[item["key"]]
                row = strict_row(_failed_row(point, exc) if exc is not None else row, point.metrics)
                store.append(row)
                n_eval += 1
                if reporter is not None:
                    reporter.update(point, row)
                interrupts.check()
    except BaseException:  # KeyboardInterrupt, SIGTERM, an error in this process: kill the workers, keep the rows
        interrupted = True
        raise
    finally:
        if own:
            executor.close(abort=interrupted)
        faults = {"worker_losses": getattr(executor, "n_worker_losses", 0) - losses0[0],
                  "points_retried": getattr(executor, "n_retried", 0) - losses0[1]}
        final = _usable_rows(store, store.load(), spec, None)
        rows = []
        for p in spec.points:
            r = final.get(p.key)
            if r is not None:
                r = dict(r)
                r["index"] = p.index
                rows.append(r)
        n_missing = len(spec.points) - len(rows)
        files.update(write_tables(out, rows, spec.metrics))
        summary = summarize(rows, spec.metrics, spec.group_by, spec.baseline, expected=spec.points)
        files.update(write_summary(out, summary))
        if plots and rows and not interrupted:
            from ride_opt.sweep import plots as sweep_plots

            numeric = [m for m in spec.metrics if metric_entry(m).numeric]
            pngs = sweep_plots.plot_metric_boxes(rows, numeric, out, title=spec.name)
            pngs += sweep_plots.plot_vs_baseline(summary, out, title=spec.name)
            files["figures"] = pngs
        wall = time.perf_counter() - t0
        n_failed = sum(1 for r in rows if r.get("status") != "ok")
        this_run.update(finished_utc=datetime.now(timezone.utc).isoformat(timespec="seconds"), wall_s=wall,
                        n_evaluated=n_eval, n_failed=n_failed, n_missing=n_missing, warnings=warnings,
                        interrupted=interrupted, **faults)
        write_json(out / "sweep_parameters.json", params)
    return SweepRun(spec=spec, out_dir=out, rows=rows, summary=summary, n_points=len(spec.points), n_evaluated=n_eval,
                    n_skipped=n_skipped, n_failed=n_failed, wall_s=wall, executor=ex_info, files=files,
                    n_missing=n_missing, warnings=warnings, **faults)


# ------------------------------------------------------------------ gravel controller comparison

GRAVEL_CONTROLLERS = ("passive", "skyhook", "quadrant", "fuzzy", "lqg", "qp_mpc")
COMPARISON_METRICS = ("weighted_rms_vertical_g", "weighted_rms_total_g", "max_seat_stroke_m", "bump_stop_contacts")


@dataclass
class ControllerComparison:
    """Per-controller ensemble statistics of the gravel comparison (thesis ch. 5, Table 5.3 style).

    Attributes
    ----------
    controllers : dict
        Controller -> ``{"n", "n_failed", "errors", metric: {"mean", "std", "ci95", ...},
        "change_pct_vs_passive": {metric: {"change_pct", "change_pct_ci95", ...}}}``
        (change % = 100 (controller - passive) / passive paired by seed, negative = better).
    unavailable : list of str
        Controllers whose points failed because the implementation is not installed.
    parameters : dict
        Road, speed, seeds, duration, dt, quick flag, wall time, machine.
    run : SweepRun
    figures : list of str
        PNGs of the comparison (e.g. ``ride-opt reproduce``'s ensemble figure); empty if none.
    """

    controllers: dict
    unavailable: list
    parameters: dict
    run: object = field(repr=False, default=None)
    figures: list = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"controllers": self.controllers, "unavailable": self.unavailable, "parameters": self.parameters,
                **({"figures": list(self.figures)} if self.figures else {})}

    def text(self) -> str:
        """The comparison as a plain-text table."""
        head = (f"{'controller':12s} {'n':>3s}  {'a_w vertical g':>22s} {'a_w total g':>22s} {'max stroke cm':>20s} "
                f"{'contacts':>14s}")
        lines = [head, "(in brackets: change % vs passive, paired by seed; negative = better)"]
        for name, c in self.controllers.items():
            if not c["n"]:
                lines.append(f"{name:12s} {0:3d}  failed: {c['errors'][0] if c['errors'] else '?'}")
                continue
            cells = []
            for m, scale, fmt in (("weighted_rms_vertical_g", 1, ".4f"), ("weighted_rms_total_g", 1, ".4f"),
                                  ("max_seat_stroke_m", 100, ".2f"), ("bump_stop_contacts", 1, ".2f")):
                s = c[m]
                txt = f"{s['mean'] * scale:{fmt}}"
                if s["ci95_half_width"] is not None:
                    txt += f"±{s['ci95_half_width'] * scale:{fmt}}"
                p = c["change_pct_vs_passive"].get(m)
                if p and p["change_pct"] is not None and m != "bump_stop_contacts":
                    txt += f" ({p['change_pct']:+.0f}%)"
                cells.append(txt)
            probs = problem_text(c.get("diagnostics") or {})
            lines.append(f"{name:12s} {c['n']:3d}  {cells[0]:>22s} {cells[1]:>22s} {cells[2]:>20s} {cells[3]:>14s}"
                         + (f"  [{c['n_failed']} failed]" if c.get("n_failed") else "")
                         + (f"  [controller: {probs}]" if probs else ""))
        return "\n".join(lines)


def gravel_controller_comparison(seeds: int = 20, duration_s: float = 120.0, workers: int | None = None,
                                 quick: bool = False, out_dir: str | Path | None = None, scheduler: str | None = None,
                                 progress: bool = False,
                                 controllers: Sequence[str] | None = None) -> ControllerComparison:
    """Ensemble comparison of the seat controllers on the gravel highway at 40 mph (thesis ch. 5).

    Runs ``problems/sweeps/gravel_controllers.toml`` with the given number of seeds and
    duration: passive, skyhook, quadrant, fuzzy, LQG and the QP-MPC (where installed;
    a controller that is not available is recorded as failed points and listed in
    ``unavailable``), every controller on the same road seeds.

    Parameters
    ----------
    seeds : int
        Road seeds 0 .. seeds-1 (>= 2 for confidence intervals).
    duration_s : float
        Simulated time per run, s.
    workers : int, optional
        Local worker processes (default all cores).
    quick : bool
        A smoke-test size (6 seeds of 30 s; about 12 s on a 2-core machine, < 60 s) overriding
        ``seeds`` and ``duration_s``.
    out_dir : str or Path, optional
        Where to write the sweep files and figures (default: a temporary directory,
        removed afterwards, no figures).  Reusing a directory resumes.
    scheduler : str, optional
        Dask scheduler address.
    progress : bool
        Progress lines on stderr.
    controllers : sequence of str, optional
        Override the controller list (default :data:`GRAVEL_CONTROLLERS`).

    Returns
    -------
    ControllerComparison
    """
    if quick:
        seeds, duration_s = 6, 30.0
    spec = gravel_comparison_spec(seeds, duration_s, quick, controllers)
    if out_dir is None:
        with tempfile.TemporaryDirectory(prefix="ride_opt_gravel_") as tmp:
            run = run_sweep(spec, tmp, workers=workers, scheduler=scheduler, progress=progress, plots=False)
            run.files = {}
    else:
        run = run_sweep(spec, out_dir, workers=workers, scheduler=scheduler, progress=progress)
    return comparison_from_summary(spec, run.summary, quick=quick, wall_s=run.wall_s, executor=run.executor,
                                   out_dir=out_dir, run=run)


def gravel_comparison_spec(seeds: int = 20, duration_s: float = 120.0, quick: bool = False,
                           controllers: Sequence[str] | None = None) -> SweepSpec:
    """The :class:`~ride_opt.sweep.spec.SweepSpec` of :func:`gravel_controller_comparison`.

    ``problems/sweeps/gravel_controllers.toml`` with ``seeds`` road seeds of ``duration_s``
    (``controllers`` overrides its controller axis) and the comparison's metrics.
    """
    n_seeds = val.positive_int("seeds", seeds, 1)
    duration = val.positive("duration_s", duration_s, "s")
    path = sweep_file("gravel_controllers")
    data = read_toml(path)
    data["duration_s"] = duration
    data["axes"]["seeds"] = {"start": 0, "count": n_seeds}
    if controllers is not None:
        data["axes"]["controller"] = list(controllers)
    data["metrics"] = list(COMPARISON_METRICS) + ["weighted_rms_longitudinal_g", "comfort_class"]
    data["name"] = "gravel_controllers" + ("_quick" if quick else "")
    return sweep_from_mapping(data, source=str(path), base_dir=path.parent, text=None)


def comparison_from_summary(spec: SweepSpec, summary: SweepSummary, quick: bool = False, wall_s: float | None = None,
                            executor: Mapping[str, Any] | str | None = None, out_dir: Path | str | None = None,
                            run: SweepRun | None = None) -> ControllerComparison:
    """The :class:`ControllerComparison` of a :func:`gravel_comparison_spec` sweep's summary
    (:func:`ride_opt.sweep.results.summarize` of its rows, however they were evaluated)."""
    out, unavailable = {}, []
    for g in summary.groups:
        name = g.group["controller"] + (f"_N{g.group['horizon']}" if g.group.get("horizon") is not None else "")
        entry = {"n": g.n_ok, "n_failed": g.n_failed, "errors": g.errors}
        for m in COMPARISON_METRICS + ("weighted_rms_longitudinal_g",):
            entry[m] = g.metrics[m].to_dict()
        entry["change_pct_vs_passive"] = {m: c.to_dict() for m, c in g.vs_baseline.items()}
        entry["comfort_class"] = g.categorical.get("comfort_class", {})
        entry["wall_s_mean"] = g.wall_s_mean
        entry["diagnostics"] = g.diagnostics
        out[name] = entry
        if g.n_ok == 0 and any("not available" in e or "installed controller" in e for e in g.errors):
            unavailable.append(name)
    seeds = sorted({p.seed for p in spec.points})
    params = {"road": "gravel", "speed_mph": spec.axes["speed_mph"][0], "seeds": len(seeds),
              "duration_s": spec.duration_s, "dt": spec.dt, "quick": bool(quick),
              "controllers": spec.axes["controller"], "wall_s": wall_s, "executor": executor,
              "sweep_file": spec.source.get("path") if isinstance(spec.source, dict) else None,
              "ride_opt_version": ride_opt.__version__, "machine": machine_info(),
              "out_dir": None if out_dir is None else str(out_dir),
              "statistics": "mean, sample std, 95 % Student-t CI over seeds; change % vs passive paired by seed "
                            "(100 (controller - passive) / passive, negative = better)"}
    return ControllerComparison(controllers=out, unavailable=unavailable, parameters=params, run=run)


__all__ = ["run_sweep", "SweepRun", "SweepTerminated", "Progress", "gravel_controller_comparison", "ControllerComparison",
           "gravel_comparison_spec", "comparison_from_summary",
           "machine_info"]
