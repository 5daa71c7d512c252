"""A custom seat controller: one class and one registry line, then it runs everywhere.
===================================================================================

``python examples/custom_controller.py [--quick]`` registers a damper held at the geometric mean of the
seat's damping limits and rides it on the gravel road against the passive seat.
"""

import math

from ride_opt.control.base import SeatController
from ride_opt.control.registry import controller_for_truck, controller_names, register_controller


class MidRangeController(SeatController):
    """Constant damping ``sqrt(c_min c_max)`` (a toy law: no feedback)."""

    name = "mid_range"

    def step(self, meas):
        return math.sqrt(self.limits.c_min * self.limits.c_max)


def register():
    """Add ``mid_range`` to the controller registry (idempotent)."""
    if "mid_range" not in controller_names():
        register_controller("mid_range", MidRangeController, seat_args=("limits",), relative_cost=1.5)


def main(duration_s=8.0):
    from ride_opt.analysis.simulate import simulate
    from ride_opt.params import load_truck
    from ride_opt.units import mph

    register()
    truck = load_truck()
    out = {}
    for name in ("passive", "mid_range"):
        sim = simulate(truck, "gravel", mph(40), duration_s, seed=1, controller=controller_for_truck(name, truck))
        out[name] = sim.metrics["weighted_rms_g"]["vertical"]
        print(f"{name:10s} vertical weighted RMS {out[name]:.4f} g")
    return out


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="4 s instead of 8 s")
    main(duration_s=4.0 if ap.parse_args().quick else 8.0)
