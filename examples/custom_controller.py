"""A custom seat controller: one class and one registry line, then it runs everywhere.
===================================================================================

``python examples/custom_controller.py [--quick]`` registers a damper held at the geometric mean of the
seat's damping limits and rides it on the gravel road against the passive seat.
"""

import math

import ride_opt as ro


class MidRangeController(ro.SeatController):
    """Constant damping ``sqrt(c_min c_max)`` (a toy law: no feedback)."""

    name = "mid_range"

    def step(self, meas):
        return math.sqrt(self.limits.c_min * self.limits.c_max)


def register():
    """Add ``mid_range`` to the controller registry (idempotent): then ``ride-opt``, sweeps and benchmarks know it."""
    if "mid_range" not in ro.names("controllers").names:
        ro.register_controller("mid_range", MidRangeController, seat_args=("limits",), relative_cost=1.5)


def main(duration_s=8.0):
    register()
    truck = ro.load_truck()
    out = {}
    for name in ("passive", "mid_range"):
        res = ro.simulate(truck, "gravel", speed_mph=40, duration_s=duration_s, seed=1, controller=name)
        out[name] = res.weighted_rms_g["vertical"]
        print(f"{name:10s} vertical weighted RMS {out[name]:.4f} g")
    return out


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="4 s instead of 8 s")
    main(duration_s=4.0 if ap.parse_args().quick else 8.0)
