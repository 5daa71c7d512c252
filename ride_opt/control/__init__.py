"""Semi-active seat-damper control (thesis ch. 5, app. D-F).

Controllers are created by name from the one registry, :mod:`ride_opt.control.registry`:
``build_controller("skyhook", seat, dt=0.01)``, or for a truck's seat
``controller_for_truck("fuzzy", truck)``.  Each entry imports its module when first used.
"""

from ride_opt.control.base import DamperLimits, PassiveController, SeatController, SeatMeasurement
from ride_opt.control.registry import (
                                       available_controllers,
                                       build_controller,
                                       controller_entry,
                                       controller_for_truck,
                                       controller_names,
                                       register_controller,
)

__all__ = ["DamperLimits", "PassiveController", "SeatController", "SeatMeasurement", "available_controllers",
           "build_controller", "controller_entry", "controller_for_truck", "controller_names", "register_controller"]
