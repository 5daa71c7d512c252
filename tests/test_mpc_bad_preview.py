"""MPC under bad data (a NaN preview): every variant falls back the same documented way and counts it.

``PreviewSeatController.padded_preview`` replaces a non-finite preview sample by the last finite one
before it (0 if none) and counts the steps and samples; the run must complete with finite damping
inside the damper limits, and the counters must equal the number of bad steps we injected.
"""

import numpy as np
import pytest

from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration
from ride_opt.control.base import SeatMeasurement
from ride_opt.control.registry import build_controller

VARIANTS = ("nmpc", "weighted_nmpc", "qp_mpc", "nmpc_sqp", "preview_mpc")


@pytest.mark.parametrize("name", VARIANTS)
def test_nan_preview_is_held_and_counted(name):
    dt, N = 0.01, 10
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 1.0, 3, dt)
    w[30:40] = np.nan                      # a 0.1 s sensor gap in the preview signal
    ctl = build_controller(name, dt=dt, horizon=N)
    ctl.reset()
    z, v, bad_steps = 0.0, 0.0, 0
    cs = []
    for k in range(60):
        window = w[k + 1:k + 1 + N]
        bad_steps += int(not np.all(np.isfinite(window)))
        c = ctl.step(SeatMeasurement(t=k * dt, seat_accel=0.0, stroke=z, stroke_rate=v, preview=window))
        cs.append(c)
        z, v = 0.02 * np.sin(0.3 * k), 0.1 * np.cos(0.3 * k)   # a plausible stroke history
    d = ctl.diagnostics()
    cs = np.asarray(cs)
    assert np.all(np.isfinite(cs))
    assert np.all((cs >= ctl.limits.c_min - 1e-9) & (cs <= ctl.limits.c_max + 1e-9))
    assert d["bad_preview_steps"] == bad_steps
    assert d["bad_preview_samples"] >= 10


def test_padded_preview_holds_the_last_finite_sample():
    ctl = build_controller("qp_mpc", dt=0.01, horizon=6)
    ctl.reset()
    w = ctl.padded_preview([1.0, np.nan, 3.0, np.inf, -np.inf, 2.0])
    np.testing.assert_array_equal(w, [1.0, 1.0, 3.0, 3.0, 3.0, 2.0])
    assert ctl.diagnostics()["bad_preview_steps"] == 1
    assert ctl.diagnostics()["bad_preview_samples"] == 3
    w = ctl.padded_preview([np.nan, 2.0])
    np.testing.assert_array_equal(w, [0.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    ctl.reset()
    assert ctl.diagnostics()["bad_preview_steps"] == 0
