"""``ride-opt reproduce``: run the whole thesis study and write results.json, report.md and figures.

Stages (each a key of results.json): ``modes`` (Table 4.1), ``static_loads`` (Table 3.5),
``beaming`` (app. C, Table C.1), ``ride`` (Table 4.2), ``design`` (Table 4.3),
``rls`` (Table 5.2), ``controllers`` (Tables 5.4, 5.5, FSO1/FSO2), ``mpc`` (the MPC
benchmark suite), ``timing`` and ``meta`` (parameters, seeds, versions, wall times).
Every reproduced number is ``{"value", "thesis", "diff_pct", "unit"}``.  A stage that
fails is recorded with its error and the run goes on; every failure -- a stage, a part
of one, or seeds of a group (``seeds_failed``) -- is listed in ``meta.failures``
(:func:`collect_failures`), and ``ride-opt reproduce`` then exits non-zero naming them.
results.json and report.md are rewritten (atomically) as each stage ends; until the run has
finished results.json says ``"partial": true`` with ``stages_done``, and a run that SIGINT or
SIGTERM ended is finished by ``reproduce(..., resume=...)`` (:mod:`ride_opt.study.resume`).
"""


from __future__ import annotations

import json
import os
import platform
import signal
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import ride_opt
from ride_opt.machine import library_versions, machine_info
from ride_opt.params import load_truck
from ride_opt.study import stage_control, stage_design, stage_model, stage_ride
from ride_opt.study.common import Progress, write_files_atomically

REPRODUCE_KEYS = ("modes", "static_loads", "beaming", "ride", "design", "rls", "controllers", "mpc", "timing", "meta")

#: run sizes: quick (a smoke test, what the end-to-end test runs) and full.  Every controller (MPC
#: included) runs the same seeds and duration (``seeds_mpc``/``mpc_duration_s`` None = the same).
SETTINGS = {
    "quick": {"ride_seeds": 1, "ride_duration_s": 30.0, "seeds_smooth": 1, "seeds_gravel": 2, "seeds_mpc": None,
              "controller_duration_s": 10.0, "mpc_duration_s": None, "gravel_sweep_seeds": 0,
              "crosscheck_seeds": (0,)},
    "full": {"ride_seeds": 5, "ride_duration_s": 120.0, "seeds_smooth": 3, "seeds_gravel": 5, "seeds_mpc": None,
             "controller_duration_s": 120.0, "mpc_duration_s": None, "gravel_sweep_seeds": 20,
             "crosscheck_seeds": (0,)},
}
#: ``crosscheck_seeds``: gravel seeds on which the IPOPT presets run themselves against the SQP twins
#: that produce their rows (ride_opt.study.crosscheck)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if hasattr(obj, "to_dict"):
        return _jsonable(obj.to_dict())
    return obj


def _versions():
    return {"ride_opt": ride_opt.__version__, "python": platform.python_version(), **library_versions()}


class ReproduceTerminated(KeyboardInterrupt):
    """SIGTERM arrived during :func:`reproduce`: handled like Ctrl-C (the finished stages are kept), exit 143."""

    exit_status = 128 + signal.SIGTERM


def _terminated(signum: int) -> ReproduceTerminated:
    """The exception for SIGTERM (see :func:`ride_opt.runtime.interrupts.latched`)."""
    return ReproduceTerminated(f"terminated by {signal.Signals(signum).name}")


#: the interrupts a run latches (SIGINT -> KeyboardInterrupt is always latched)
INTERRUPTS: dict[int, Callable[[int], BaseException]] = {signal.SIGTERM: _terminated}


class ReproduceInterrupted(KeyboardInterrupt):
    """A run of :func:`reproduce` ended by SIGINT or SIGTERM; ``results.json`` holds its finished stages.

    Attributes
    ----------
    signal_name : str
        ``"SIGINT"`` or ``"SIGTERM"``.
    stage : str or None
        The stage that was running (None: between stages).
    stages_done : list of str
        The stages finished (and written), in order.
    results_path : str
        The partial results.json (``"partial": true``).
    exit_status : int
        130 (SIGINT) or 143 (SIGTERM), the shell's 128 + signal number.
    """

    def __init__(self, signal_name, stage, stages_done, results_path):
        self.signal_name, self.stage = signal_name, stage
        self.stages_done, self.results_path = list(stages_done), results_path
        self.exit_status = 128 + getattr(signal, signal_name)
        super().__init__(f"{'interrupted' if signal_name == 'SIGINT' else 'terminated'} by {signal_name}"
                         + (f" during stage {stage}" if stage else ""))


def reproduce(out_dir: str, quick: bool = False, workers: int | None = None, progress: object = True,
              stages: list[str] | None = None, truck_file: str = "baseline_rear_cab", resume: object = None) -> dict:
    """Run the study; write ``out_dir/results.json``, ``out_dir/report.md`` and ``out_dir/figures/*.png``.

    results.json and report.md are rewritten (atomically) after every stage, marked
    ``"partial": true`` with ``stages_done`` until the run has finished
    (:mod:`ride_opt.study.resume`); SIGINT and SIGTERM are latched
    (:func:`ride_opt.runtime.interrupts.latched`) and end the run with the stage they
    interrupted recorded, as :class:`ReproduceInterrupted`.

    Parameters
    ----------
    out_dir : str
    quick : bool
        Short version (seeds, durations and grids reduced; 92 CPU s -- user + sys, workers
        included -- and 96 s wall on a 2-core VM at load average 2-3).
    workers : int, optional
        Processes for the simulation batches (default: all cores).
    progress : bool or Progress
        True: a line per stage and, for the work of a stage past ~3 s, its progress with the
        stage's ETA and the run's ETA on stderr (a live line on a terminal; off a terminal a
        line per quarter of a stage or every 30 s).  False: nothing but the final summary line.
        A :class:`~ride_opt.runtime.progress.Progress`: that reporter (its mode decides).
    stages : sequence of str, optional
        Subset of stages to run (default all).
    truck_file : str
        The rear-suspended baseline truck (name or TOML path) used for the modes, static
        loads, ride, RLS, controller, bump-stop and rear-cab mount stages.  Table 4.3, the
        full-cab studies, the gravel seed ensemble and the MPC problems use the default
        problem files.
    resume : ride_opt.study.resume.PreviousRun, optional
        An interrupted run in ``out_dir`` to finish (:func:`ride_opt.study.resume.check_out_dir`
        checks that its parameters are these): its finished stages are taken over, not run again.

    Returns
    -------
    dict
        The results (as written to results.json).

    Raises
    ------
    ReproduceInterrupted
        SIGINT or SIGTERM ended the run (results.json then holds the finished stages).
    """
    from ride_opt.runtime import interrupts
    from ride_opt.runtime.executors import default_workers, shared_pool

    # SIGTERM is handled like Ctrl-C; both are latched, so an interrupt a C extension swallows is raised again
    with interrupts.latched(INTERRUPTS):
        # one worker pool for every batch of the run (workers start and import the numerical stack once)
        with shared_pool(workers or default_workers()) as pool:
            return _reproduce(out_dir, quick, workers, progress, stages, truck_file,
                              lambda: cpu_seconds() + pool.worker_cpu_s(), resume)


def _failed(exc, with_traceback=True):
    out = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
    if with_traceback:
        out["traceback"] = traceback.format_exc(limit=5)
    return out


def _reproduce(out_dir, quick, workers, progress, stages, truck_file, cpu_seconds, previous=None):
    from ride_opt.runtime import interrupts
    from ride_opt.study.report import report_text
    from ride_opt.study.resume import PART_KEYS

    t_run = time.perf_counter()
    cfg = SETTINGS["quick" if quick else "full"]
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    prog = progress if isinstance(progress, Progress) else Progress(enabled=bool(progress))
    wanted = set(stages or REPRODUCE_KEYS)
    results = {k: None if k in wanted or k in ("timing", "meta") else {"status": "skipped"} for k in REPRODUCE_KEYS}
    wall, cpu = {}, {}
    extra = {}
    done = []        # the stages finished (taken over or run), in order
    reused = previous.reusable() if previous is not None else []
    before = (previous.results.get("timing") or {}) if previous is not None else {}
    for name in reused:   # an interrupted run's finished stages: taken over with their times
        if name in PART_KEYS:
            results["controllers"][PART_KEYS[name]] = previous.stage_result(name)
        else:
            results[name] = previous.stage_result(name)
        for mine, theirs in ((wall, "stage_wall_s"), (cpu, "stage_cpu_s")):
            if name in (before.get(theirs) or {}):
                mine[name] = before[theirs][name]
        done.append(name)
    if "design" in reused:
        extra.update(previous.extra_configs)
    current = [None]   # the stage running
    truck = load_truck(truck_file)
    cpu_start = cpu_seconds()
    from ride_opt.study.runs import RunCache

    cache = RunCache()   # the simulations the controller stage and the gravel ensemble share
    from ride_opt.runtime.executors import default_workers
    from ride_opt.study import costs

    plan = costs.reproduce_plan(cfg, quick, wanted, workers or default_workers())
    prog.plan({k: v for k, v in plan.items() if k not in reused})
    load_start = _load_average()
    meta = {"quick": quick, "settings": cfg, "truck_file": str(truck_file), "versions": _versions(),
            "machine": machine_info(), "load_average": None,
            "trucks": {"baseline": truck.to_dict(), "full_cab": load_truck("full_cab").to_dict()},
            "seeds": "road seeds 0..n-1 per configuration (see settings)",
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    if previous is not None:
        meta["resumed"] = {"stages_taken_over": list(reused), "from_created": (previous.results.get("meta") or
                                                                               {}).get("created"),
                           "note": "stages taken over from the interrupted run in this folder (their times are "
                                   "that run's); totals add both runs"}

    def snapshot(partial: bool, interrupted_by: str | None = None) -> dict[str, Any]:
        """The results as written now (``partial``: with what a resumed run needs)."""
        res = dict(results)
        res["timing"] = {"stage_wall_s": wall,
                         "total_wall_s": time.perf_counter() - t_run + (before.get("total_wall_s") or 0.0),
                         "stage_cpu_s": cpu,
                         "total_cpu_s": cpu_seconds() - cpu_start + (before.get("total_cpu_s") or 0.0),
                         "cpu_note": CPU_NOTE, "simulations": cache.to_dict(), **_timing(results)}
        res["meta"] = dict(meta, load_average={"start": load_start, "end": _load_average(),
                                               "note": "1, 5, 15 min load averages of the machine (None: not "
                                                       "available)"})
        res = _jsonable(res)
        res["meta"]["failures"] = collect_failures(res)
        if partial:
            res.update({"partial": True, "stages_done": list(done), "stage_interrupted": current[0],
                        "interrupted_by": interrupted_by, "resume": {"extra_configs": _jsonable(extra)}})
        return res

    def save(res: dict[str, Any]) -> None:
        from ride_opt.study.report_thesis import comparison_page, page_inputs

        write_files_atomically({os.path.join(out_dir, "results.json"): json.dumps(res, indent=1, allow_nan=False),
                                os.path.join(out_dir, "report.md"): report_text(res, out_dir),
                                os.path.join(out_dir, "thesis_comparison.md"): comparison_page(page_inputs(res))})

    def run(name: str, fn: Callable[[], Any], units: Sequence[tuple[str, float]] | None = None,
            part: bool = False) -> None:
        """Run stage ``name`` (``part``: a part of the controller stage, stored inside it) and save the results."""
        if name in reused:
            return
        if not part and name not in wanted:
            return
        current[0] = name
        prog.start(name)
        if units:   # a stage of one piece of work: its units are declared here, advanced when it ends
            prog.work(sum(c for _, c in units), len(units), label=units[0][0])
        t0, c0 = time.perf_counter(), cpu_seconds()
        try:
            value = fn()
            interrupts.check()   # an interrupt a C extension swallowed: this stage is the interrupted one
            status = ""
            if units:
                prog.advance(sum(c for _, c in units), len(units))
        except Exception as exc:  # recorded, the study goes on
            interrupts.check()   # ... unless the error was the interrupt's doing
            value = _failed(exc, with_traceback=not part)
            status = "(FAILED)" if part else f"(FAILED: {type(exc).__name__}: {exc})"
        if part:
            results["controllers"][PART_KEYS[name]] = value
        else:
            results[name] = value
        wall[name] = time.perf_counter() - t0
        cpu[name] = cpu_seconds() - c0
        prog.done(name, status)
        done.append(name)
        current[0] = None
        save(snapshot(partial=True))

    def controllers_ran() -> bool:
        return "controllers" in wanted and isinstance(results["controllers"], dict) \
            and "by_road" in results["controllers"]

    def design() -> dict[str, Any]:
        res, ex = stage_design.design_stage(fig_dir, quick=quick, progress=prog, truck_file=truck_file)
        extra.update(ex)
        return res

    try:
        model = costs.model_units()
        run("modes", lambda: stage_model.modes_stage(truck), model["modes"])
        run("static_loads", lambda: stage_model.static_stage(truck), model["static_loads"])
        run("beaming", stage_model.beaming_stage, model["beaming"])
        run("ride", lambda: stage_ride.ride_stage(truck, fig_dir, cfg["ride_seeds"], cfg["ride_duration_s"], workers,
                                                  prog, truck_file))
        run("design", design)
        run("rls", lambda: stage_control.rls_stage(truck, progress=prog))
        run("controllers", lambda: stage_control.controllers_stage(
            fig_dir, cfg["seeds_smooth"], cfg["seeds_gravel"], cfg["seeds_mpc"], cfg["controller_duration_s"],
            cfg["mpc_duration_s"], extra_configs=extra, workers=workers, progress=prog, truck_file=truck_file,
            cache=cache, crosscheck_seeds=cfg["crosscheck_seeds"]))
        if cfg["gravel_sweep_seeds"] and controllers_ran():
            run("controllers: gravel seed ensemble", lambda: _jsonable(stage_control.gravel_ensemble_stage(
                cfg["gravel_sweep_seeds"], 120.0, workers, prog, cache, fig_dir=fig_dir)), part=True)
        if controllers_ran():
            run("controllers: bump-stop sensitivity", lambda: stage_control.bump_stop_sensitivity(
                seeds=1 if quick else 3, duration_s=30.0 if quick else 120.0, workers=workers, progress=prog,
                truck_file=truck_file), part=True)
        run("mpc", lambda: stage_control.mpc_stage(quick=quick, progress=prog))
        final = snapshot(partial=False)
        save(final)
    except KeyboardInterrupt as exc:   # Ctrl-C or SIGTERM: the finished stages are written, marked partial
        name = "SIGTERM" if isinstance(exc, ReproduceTerminated) else "SIGINT"
        save(snapshot(partial=True, interrupted_by=name))
        raise ReproduceInterrupted(name, current[0], done, os.path.join(out_dir, "results.json")) from exc
    results = final
    n_failed = len(results["meta"]["failures"])
    n_stages = len(wanted & set(REPRODUCE_KEYS) - {"timing", "meta"})
    prog.finish(f"reproduce: done in {results['timing']['total_wall_s']:.1f} s "
                f"({n_stages} stage{'s' if n_stages != 1 else ''}"
                + (f", {len(reused)} taken over from the interrupted run" if reused else "")
                + (f", {n_failed} failure(s)" if n_failed else "") + ")")
    return results


#: what ``timing.stage_cpu_s`` counts
CPU_NOTE = ("CPU s = user + sys of this process, of its finished child processes (compilers, pools) and of the "
            "live workers of the run's shared pool (resource.getrusage RUSAGE_SELF + RUSAGE_CHILDREN, "
            "/proc/<pid>/stat), per stage")


def cpu_seconds() -> float:
    """User + system CPU s of this process and its waited-for children (every pool is joined at a stage's end)."""
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _load_average():
    """The 1, 5, 15 min load averages (None where the OS has none): the times of a run depend on them."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):  # pragma: no cover - not Unix
        return None


def collect_failures(results: dict) -> list[dict]:
    """Every failure recorded in ``results``: ``[{"where": "controllers.by_road.gravel.nmpc", "what": ...}]``.

    A dict with ``status == "failed"`` (a stage or part of one that raised) and a group
    with ``seeds_failed > 0`` (an average that left seeds out) each count.
    """
    out = []

    def walk(obj: object, path: str) -> None:
        if isinstance(obj, dict):
            if obj.get("status") == "failed":
                out.append({"where": path, "what": str(obj.get("error") or "; ".join(map(str, obj.get("errors") or []))
                                                       or "failed")})
                return
            if isinstance(obj.get("seeds_failed"), int) and obj["seeds_failed"] > 0:
                first = (obj.get("failed") or [{}])[0]
                out.append({"where": path, "what": f"{obj['seeds_failed']} of {obj.get('seeds_requested')} seeds "
                                                   f"failed (seed {first.get('seed')}: {first.get('error')})"})
            if isinstance(obj.get("n_failed"), int) and obj["n_failed"] > 0:   # sweep-ensemble groups
                out.append({"where": path, "what": f"{obj['n_failed']} of {obj['n_failed'] + obj.get('n', 0)} "
                                                   f"points failed ({(obj.get('errors') or ['?'])[0]})"})
            for k, v in obj.items():
                if k != "meta":
                    walk(v, f"{path}.{k}" if path else str(k))
        elif isinstance(obj, list):
            for k, v in enumerate(obj):
                walk(v, f"{path}[{k}]")

    walk(results, "")
    return out


def _timing(results):
    """Controller timing comparison: wall time per simulated 120 s and MPC solve times."""
    out = {}
    ctrl = results.get("controllers") or {}
    for road, table in (ctrl.get("by_road") or {}).items():
        out[road] = {}
        for name, row in table.items():
            if isinstance(row, dict) and "wall_s_per_run" in row:
                out[road][name] = {"wall_s_per_120s": row["wall_s_per_run"] * 120.0 / row["duration_s"],
                                   "diagnostics": row.get("diagnostics", {})}
    return {"controllers": out}
