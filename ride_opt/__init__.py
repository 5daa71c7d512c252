"""ride_opt: vertical ride of tractor semi-trailers on CasADi.

Implements J. Roy, *Design of Cab Suspensions and Semi-Active Seat Damping Control
Strategies for Tractor Semi-Trailers*, PhD thesis, Clemson University, 2015.

``import ride_opt as ro`` gives the toolkit: ``ro.load_truck``, ``ro.modes``, ``ro.ride``,
``ro.simulate``, ``ro.optimize_mounts``... (:mod:`ride_opt.api`), each returning a result object
(:mod:`ride_opt.results`).  The names are imported on first use, so ``import ride_opt`` stays fast.
"""

from __future__ import annotations

import importlib
from typing import Any

from ride_opt.errors import ParameterError, ProblemFileError, RideOptError, SolverError

__version__ = "0.1.0"

#: public name -> module that defines it (imported on first access)
_LAZY: dict[str, str] = {
    **{name: "ride_opt.api" for name in (
        "load_truck", "modes", "static_loads", "ride", "simulate", "controller", "road", "optimize_mounts",
        "optimize_damping", "optimize_duty_cycle", "frame_study", "sweep", "reproduce", "mpc_bench", "mpc_optimality",
        "bench_controllers", "calibrate", "validate_bump", "export_controller", "names")},
    **{name: "ride_opt.results" for name in (
        "ModesResult", "RideResult", "MountsResult", "DampingResult", "DutyCycleResult", "FrameResult", "SweepResult",
        "ReproduceResult", "MPCBenchResult", "OptimalityCheckResult", "ControllerBenchResult",
        "CalibrationReport", "BumpResult", "ExportReport", "NamesResult")},
    "StaticLoads": "ride_opt.analysis.static",
    "SeatController": "ride_opt.control.base",
    "register_controller": "ride_opt.control.registry",
    "SimulationResult": "ride_opt.analysis.simulate",
    "TruckParameters": "ride_opt.params",
}

__all__ = ["ParameterError", "ProblemFileError", "RideOptError", "SolverError", "__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    """Import a public name of :data:`__all__` on first access (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ride_opt' has no attribute {name!r}")
    if name == "sweep":  # the package ride_opt.sweep, callable as ride_opt.api.sweep (see its _SweepPackage)
        return importlib.import_module("ride_opt.sweep")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
