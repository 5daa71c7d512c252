"""Semi-active seat-damper control (thesis ch. 5, app. D-F).

Controllers are created by name with :func:`make_controller`; the registry maps each
name to ``module:Class`` and imports lazily, so a controller module is loaded only
when it is used.
"""

import importlib

from ride_opt.control.base import DamperLimits, PassiveController, SeatController, SeatMeasurement
from ride_opt.errors import ParameterError

__all__ = ["DamperLimits", "PassiveController", "SeatController", "SeatMeasurement",
           "CONTROLLERS", "make_controller", "available_controllers"]

#: name -> "module:Class"; modules live in ride_opt.control
CONTROLLERS = {
    "passive": "ride_opt.control.base:PassiveController",
    "skyhook": "ride_opt.control.skyhook:SkyhookController",
    "quadrant": "ride_opt.control.quadrant:QuadrantController",
    "fuzzy": "ride_opt.control.fuzzy:FuzzySwitchController",
    "lqg": "ride_opt.control.lqg:LQGController",
    "nmpc": "ride_opt.control.mpc:NMPCController",
    "weighted_nmpc": "ride_opt.control.mpc:WeightedNMPCController",
    "qp_mpc": "ride_opt.control.mpc_qp:QPMPCController",
    # the thesis' weighted MPC (eq. 5.29, N = 10, no terminal cost), beside ours
    "weighted_nmpc_thesis": "ride_opt.control.mpc_preview:ThesisWeightedNMPCController",
    # long-preview weighted move-blocked QP-MPC (README "Choosing an MPC")
    "preview_mpc": "ride_opt.control.mpc_preview:PreviewMPCController",
}


def _load(name):
    module_name, cls_name = CONTROLLERS[name].split(":")
    try:
        module = importlib.import_module(module_name)
        return getattr(module, cls_name)
    except (ImportError, AttributeError):
        return None


def available_controllers():
    """Names of the controllers whose implementation is installed."""
    return [n for n in CONTROLLERS if _load(n) is not None]


def make_controller(name, **kwargs):
    """Create a controller by registry name, e.g. ``make_controller("skyhook", dt=0.01)``."""
    if name not in CONTROLLERS or _load(name) is None:
        raise ParameterError("controller", name, "one of " + ", ".join(available_controllers()))
    return _load(name)(**kwargs)
