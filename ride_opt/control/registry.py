"""The controller registry: one entry per seat controller, used by every command, sweep, study and benchmark.

An entry names the class (``"module:Class"``, imported when first used) and declares how it is
built for a seat: which seat quantities its constructor takes (:data:`SEAT_ARGUMENTS`), and
whether it is a preview (MPC) controller that takes a ``horizon``.  Adding a controller is
one class and one :func:`register_controller` call::

    from ride_opt.control.registry import register_controller
    register_controller("my_law", "my_package.my_module:MyController", seat_args=("limits",))

after which ``ride-opt ride --controller my_law``, sweep files (``axes.controller``), the study's
controller comparison and ``ride-opt mpc-bench`` (``variants``) accept it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ride_opt.control.base import DamperLimits, SeatController
from ride_opt.errors import ParameterError

if TYPE_CHECKING:
    from ride_opt.models.seat import SeatParameters
    from ride_opt.params import TruckParameters

__all__ = ["ControllerEntry", "SEAT_ARGUMENTS", "register_controller", "controller_entry", "controller_names",
           "available_controllers", "build_controller", "controller_for_truck", "solver_twin"]

#: seat quantity a constructor may take -> how it is computed from :class:`~ride_opt.models.seat.SeatParameters`
SEAT_ARGUMENTS = {
    "limits": lambda seat: DamperLimits(c_min=seat.c_min, c_max=seat.c_max, c_passive=seat.c_passive),
    "seat": lambda seat: seat,
    "mass_kg": lambda seat: seat.mass_kg,
    "k_spring": lambda seat: seat.k_N_per_m,
}


@dataclass(frozen=True)
class ControllerEntry:
    """How one controller is built.

    Attributes
    ----------
    name : str
        Registry name (``--controller NAME``).
    target : str or type
        ``"module:Class"`` (imported when first used) or the class itself; the class takes
        ``dt`` and the keywords named in ``seat_args``.  A class registered at run time is
        known to the process that registered it (serial sweeps, ``workers=1``); for process
        pools register a ``"module:Class"`` string from an importable module.
    seat_args : tuple of str
        Keys of :data:`SEAT_ARGUMENTS` passed to the constructor, computed from the seat.
    predictive : bool
        A preview (MPC) controller: takes ``horizon`` (sweep axis ``horizon``, benchmark horizons).
    relative_cost : float
        Rough cost of a simulated second relative to the passive run (orders sweep points, ETA).
    options : dict
        Constructor keywords of the entry (an MPC preset of :mod:`ride_opt.control.mpc.presets`); a
        caller's overrides win over them.
    description : str
        One line for ``ride-opt list controllers``.
    cost_follows_problem : bool
        MPC presets whose stage cost an MPC benchmark problem's ``weighting`` sets (option ``cost``).
    """

    name: str
    target: str | type[Any]
    seat_args: tuple = ("limits",)
    predictive: bool = False
    relative_cost: float = 5.0
    options: dict = field(default_factory=dict)
    description: str = ""
    cost_follows_problem: bool = False

    def load(self) -> type[Any]:
        """The controller class (ImportError / AttributeError if its module is not importable)."""
        if isinstance(self.target, type):
            return self.target
        module_name, cls_name = self.target.split(":")
        return getattr(importlib.import_module(module_name), cls_name)

    def available(self) -> bool:
        """True if the class can be imported here."""
        try:
            self.load()
        except (ImportError, AttributeError):
            return False
        return True

    def to_dict(self) -> dict[str, Any]:
        target = self.target if isinstance(self.target, str) else f"{self.target.__module__}:{self.target.__qualname__}"
        return {"name": self.name, "target": target, "seat_args": list(self.seat_args),
                "predictive": self.predictive, "relative_cost": self.relative_cost, "options": dict(self.options),
                "description": self.description}


_REGISTRY: dict[Any, Any] = {}


def register_controller(name: str, target: type[Any] | str, seat_args: tuple[str, ...] = ("limits",),
                        predictive: bool = False,
                        relative_cost: float = 5.0, replace: bool = False,
                        options: Any | None = None, description: str = "",
                        cost_follows_problem: bool = False) -> ControllerEntry:
    """Add a controller to the registry and return its :class:`ControllerEntry`."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ParameterError("controller", name, "an identifier-like name")
    if name in _REGISTRY and not replace:
        raise ParameterError("controller", name, "a name not registered yet (or replace=True)")
    if not isinstance(target, type) and (not isinstance(target, str) or target.count(":") != 1):
        raise ParameterError(f"controller {name!r} target", target, "'module:Class' or a SeatController class")
    bad = [a for a in seat_args if a not in SEAT_ARGUMENTS]
    if bad:
        raise ParameterError(f"controller {name!r} seat_args", bad[0], "one of " + ", ".join(SEAT_ARGUMENTS))
    entry = ControllerEntry(name, target, tuple(seat_args), bool(predictive), float(relative_cost),
                            dict(options or {}), str(description), bool(cost_follows_problem))
    _REGISTRY[name] = entry
    return entry


def controller_names() -> tuple[str, ...]:
    """Registered controller names, in registration order."""
    return tuple(_REGISTRY)


def available_controllers() -> list[str]:
    """Names of the registered controllers whose implementation is importable."""
    return [n for n, e in _REGISTRY.items() if e.available()]


def controller_entry(name: str) -> ControllerEntry:
    """The :class:`ControllerEntry` of ``name`` (ParameterError naming the registered ones otherwise)."""
    if name not in _REGISTRY:
        raise ParameterError("controller", name, "one of " + ", ".join(_REGISTRY))
    return _REGISTRY[name]


def build_controller(name: str, seat: SeatParameters | None = None, dt: float = 0.01, **overrides: Any) -> SeatController:
    """Create controller ``name`` for ``seat`` at control step ``dt``.

    Parameters
    ----------
    name : str
        Registry name.
    seat : SeatParameters, optional
        The seat; its quantities named by the entry's ``seat_args`` are passed to the
        constructor.  None: the class defaults (thesis Table A.4 seat).
    dt : float
        Control step, s.
    **overrides
        Further constructor keywords (e.g. ``horizon=20``); they win over the seat's.
    """
    entry = controller_entry(name)
    try:
        cls = entry.load()
    except (ImportError, AttributeError) as exc:
        raise ParameterError("controller", name, "an installed controller: " + ", ".join(available_controllers())
                             + f" ({entry.target} is not importable: {exc})") from None
    kwargs = {"dt": dt}
    if seat is not None:
        kwargs.update({a: SEAT_ARGUMENTS[a](seat) for a in entry.seat_args})
    kwargs.update(entry.options)
    if entry.options:
        kwargs["preset"] = name  # type: ignore[assignment]
    kwargs.update(overrides)
    return cls(**kwargs)


def controller_for_truck(name: str | None, truck: TruckParameters, dt: float = 0.01,
                         **overrides: Any) -> SeatController | None:
    """Controller ``name`` for the seat of ``truck`` (:attr:`TruckParameters.seat`) in the truck simulator.

    ``"passive"`` without overrides returns None: :func:`ride_opt.analysis.simulate.simulate`
    then runs the passive damper ``c = c_s`` as one linear ``mapaccum`` call.
    """
    if name in (None, "passive") and not overrides:
        return None
    return build_controller(name, truck.seat, dt=dt, **overrides)  # type: ignore[arg-type]  # None with overrides: the registry rejects it


def solver_twin(name: str) -> tuple | None:
    """``(twin_name, overrides)`` of the converged SQP controller solving the same NLP as ``name``, or None.

    Only the IPOPT presets have one: their optimum is reached by the SQP twin (a fixed point of
    Gauss-Newton SQP is a KKT point of the NLP, :mod:`ride_opt.control.mpc.sqp_ocp`), at a
    tenth of the cost, so studies may run the twin and cross-check IPOPT on a subset of seeds.
    """
    from ride_opt.control.mpc.presets import SQP_TWINS

    controller_entry(name)
    twin = SQP_TWINS.get(name)
    return None if twin is None else (twin[0], dict(twin[1]))


register_controller("passive", "ride_opt.control.base:PassiveController", relative_cost=1.0,
                    description="passive damper c = c_passive (Table A.4)")
register_controller("skyhook", "ride_opt.control.skyhook:SkyhookController", relative_cost=3.0,
                    description="semi-active skyhook (§5.2, eq. 5.13-5.17)")
register_controller("quadrant", "ride_opt.control.quadrant:QuadrantController", seat_args=("limits", "k_spring"),
                    relative_cost=3.0, description="Rakheja-Sankar quadrant law (§5.10, eq. 5.31-5.36)")
register_controller("fuzzy", "ride_opt.control.fuzzy:FuzzySwitchController", relative_cost=3.5,
                    description="fuzzy switch between skyhook and passive (§5.4, Fig. 5.12)")
register_controller("lqg", "ride_opt.control.lqg:LQGController", seat_args=("limits", "mass_kg", "k_spring"),
                    relative_cost=3.5, description="LQG optimal policy, clipped to the damper (§5.1, app. D)")


def _register_mpc_presets():
    """One registry entry per preset of :mod:`ride_opt.control.mpc.presets`, all of them :class:`SeatMPC`."""
    from ride_opt.control.mpc import presets

    for name, options in presets.PRESETS.items():
        register_controller(name, "ride_opt.control.mpc.controller:SeatMPC", seat_args=("seat", "limits"),
                            predictive=True, relative_cost=presets.PRESET_COSTS[name], options=options,
                            description=presets.PRESET_NOTES.get(name, ""),
                            cost_follows_problem=name in presets.COST_FOLLOWS_PROBLEM)


_register_mpc_presets()
