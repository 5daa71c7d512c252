"""Sweeps: ensembles over road seeds and speeds, grids over designs, controllers and roads.

On rough roads a single run is a rare-event statistic (bump-stop impacts decide it), so
controllers and designs are compared over ensembles of road seeds.  A sweep file in
``problems/sweeps/`` declares the axes; :func:`run_sweep` evaluates every point in
parallel (local process pool or a Dask cluster), resumably, and writes the rows, a
per-group summary with 95 % confidence intervals and the figures.

Examples
--------
>>> from ride_opt.sweep import load_sweep, run_sweep
>>> run = run_sweep(load_sweep("quick_demo"), "out/quick_demo", workers=2)   # doctest: +SKIP
>>> print(run.summary.text())                                                 # doctest: +SKIP
"""

import sys as _sys
import types as _types

from ride_opt.runtime.executors import DaskExecutor, LocalPoolExecutor, SerialExecutor, make_executor
from ride_opt.sweep.evaluate import evaluate_point
from ride_opt.sweep.results import MetricStats, SweepSummary, summarize, t_interval
from ride_opt.sweep.runner import (
    ControllerComparison,
    SweepRun,
    gravel_controller_comparison,
    machine_info,
    run_sweep,
)
from ride_opt.sweep.spec import METRICS, PointSpec, SweepSpec, load_sweep, sweep_from_mapping
from ride_opt.sweep.store import ResultStore

__all__ = ["load_sweep", "sweep_from_mapping", "SweepSpec", "PointSpec", "METRICS", "run_sweep", "SweepRun",
           "evaluate_point", "LocalPoolExecutor", "DaskExecutor", "SerialExecutor", "make_executor", "ResultStore",
           "summarize", "t_interval", "MetricStats", "SweepSummary", "gravel_controller_comparison",
           "ControllerComparison", "machine_info"]


class _SweepPackage(_types.ModuleType):
    """``ride_opt.sweep`` is this package and, called, the API function :func:`ride_opt.api.sweep`.

    ``import ride_opt as ro; ro.sweep("quick_demo", "out")`` runs a sweep, while
    ``ride_opt.sweep.run_sweep`` and ``import ride_opt.sweep.runner`` keep working (a package
    attribute of ``ride_opt`` cannot also be a plain function).
    """

    def __call__(self, *args, **kwargs):
        from ride_opt.api import sweep

        return sweep(*args, **kwargs)


_sys.modules[__name__].__class__ = _SweepPackage
