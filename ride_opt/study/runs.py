"""The study's time-domain runs: one simulation per distinct point, shared by the stages of a run, and
the solver twins of the IPOPT presets.

The controller stage (Tables 5.4, 5.5) and the gravel seed ensemble drive the same truck on the
same gravel seeds with the same controllers; :class:`RunCache` keeps every finished row by the key
of the simulated point (:attr:`ride_opt.sweep.spec.PointSpec.key`: truck, road, seed, controller,
its constructor options, duration, step, metrics), so a simulation the study has already run is
not run again.

An IPOPT preset with a converged SQP twin (:func:`ride_opt.control.registry.solver_twin`: the same
NLP -- horizon, cost, weights, stroke bound, fallback rule -- solved to a KKT point by Gauss-Newton
SQP) is simulated with its twin; its rows say so (``solver``), and
:func:`ride_opt.study.crosscheck.solver_crosscheck` runs IPOPT itself on a subset of seeds
against them.
"""


from __future__ import annotations

from dataclasses import dataclass, field, replace

from ride_opt.control.registry import solver_twin

__all__ = ["RunAs", "run_as", "RunCache", "run_shared"]


@dataclass(frozen=True)
class RunAs:
    """How a registry controller's rows are produced.

    Attributes
    ----------
    controller : str
        The registry name the rows are reported under.
    run_controller : str
        The registry name that is simulated (the twin's, or ``controller`` itself).
    options : dict
        Constructor overrides of ``run_controller``.
    solver : str
        ``"own"`` or ``"sqp twin (nmpc_sqp)"`` (with the overrides, if any): shown per row.
    """

    controller: str
    run_controller: str
    options: dict = field(default_factory=dict)
    solver: str = "own"

    @property
    def twinned(self) -> bool:
        return self.run_controller != self.controller or bool(self.options)

    def to_dict(self) -> dict:
        return {"controller": self.controller, "run_controller": self.run_controller, "options": dict(self.options),
                "solver": self.solver}


def run_as(name: str, twins: bool = True) -> RunAs:
    """The :class:`RunAs` of registry controller ``name`` (its solver twin when ``twins`` and it has one)."""
    twin = solver_twin(name) if twins else None
    if twin is None:
        return RunAs(name, name)
    twin_name, options = twin
    opts = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(options.items()))
    return RunAs(name, twin_name, dict(options), f"sqp twin ({twin_name}{', ' + opts if opts else ''})")


class RunCache:
    """Finished result rows by the key of the point that was simulated (one reproduce run's memory).

    ``n_runs`` counts the simulations evaluated through the cache, ``n_reused`` the rows served
    from it (both shown in the run's timing).
    """

    def __init__(self):
        self.rows = {}
        self.n_runs = 0
        self.n_reused = 0

    def to_dict(self) -> dict:
        return {"simulations": self.n_runs, "rows_reused": self.n_reused}


def _plan(points, twins):
    """``[(row point, RunAs, simulated point)]`` of ``points`` (twin substituted where ``twins``)."""
    out = []
    for p in points:
        how = run_as(p.controller, twins) if p.method == "time" else RunAs(p.controller, p.controller)
        sim = p if not how.twinned else replace(p, controller=how.run_controller,
                                                controller_options=dict(p.controller_options or {}, **how.options))
        out.append((p, how, sim))
    return out


def missing_points(points: list, cache: RunCache | None = None, twins: bool = True) -> list:
    """The distinct simulated points of ``points`` that ``cache`` does not hold (what :func:`run_shared` runs)."""
    have = cache.rows if cache is not None else {}
    todo = {}
    for _, _, sim in _plan(points, twins):
        if sim.key not in have and sim.key not in todo:
            todo[sim.key] = sim
    return list(todo.values())


def run_shared(points: list, cache: RunCache | None = None, workers: int | None = None, progress: object = None,
               label: str = "runs", twins: bool = True) -> list[dict]:
    """Rows of ``points`` (in their order), each simulated once across the study.

    Parameters
    ----------
    points : sequence of PointSpec
        The rows wanted, labelled as reported (their controller is the registry name of the row).
    cache : RunCache, optional
        Rows already simulated in this study; the new ones are added.
    workers, progress, label
        As :func:`ride_opt.study.common.run_points` (which evaluates the missing simulations).
    twins : bool
        Simulate an IPOPT preset with its converged SQP twin (:func:`run_as`); False runs every
        controller itself (the cross-check).

    Returns
    -------
    list of dict
        One row per point: the simulated row with the point's own axes (``index``, ``key``,
        ``controller``, ``design``), ``solver`` (:attr:`RunAs.solver`) and ``run_key`` (the
        key of the simulation that produced it).
    """
    from ride_opt.study.common import run_points

    cache = cache if cache is not None else RunCache()
    plan = _plan(points, twins)
    todo = missing_points(points, cache, twins)
    if todo:
        sims = [replace(p, index=k) for k, p in enumerate(todo)]
        for p, row in zip(todo, run_points(sims, workers, progress, label)):
            cache.rows[p.key] = row
        cache.n_runs += len(todo)
    cache.n_reused += len(plan) - len(todo)
    rows = []
    for p, how, sim in plan:
        row = dict(cache.rows[sim.key])
        row["details"] = dict(row.get("details") or {})
        row.update(p.axes())
        row["solver"] = how.solver
        row["run_key"] = sim.key
        rows.append(row)
    return rows
