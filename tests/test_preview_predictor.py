"""The seat-mount predictor of ride_opt.control.preview.model against the full-truck simulator.

With the exact state (recorded from inside the simulation) and the exact road at every axle,
the prediction over the horizon must be the simulated seat-mount acceleration: both integrate the
same linear 15-d.o.f. model, the predictor with its own exact ZOH (scipy expm of the augmented
matrix) and its own CasADi graph, the simulator with models.seat.discretize_zoh and its stepper.
The prediction's seat assumption (damper held, bump-stop curve known) is exact when the damper is
held, so the runs below hold it (FixedDampingController), once soft enough to reach the bump stops.
"""

import numpy as np
import pytest

from ride_opt.analysis.simulate import simulate
from ride_opt.control.base import FixedDampingController
from ride_opt.control.preview.model import preview_model
from ride_opt.excitation.profiles import axle_inputs


class _StateRecorder(FixedDampingController):
    """Fixed damping; records the run context and the true state at every control step (the hook)."""

    def start_truck_run(self, **ctx):
        self.ctx = ctx
        self.states = []

    def observe_truck(self, k, x, c_prev):
        self.states.append(np.array(x, dtype=float))

    def end_truck_run(self, a_mount, settle_s):
        self.a_mount = a_mount


def _exact_road(ctx, k, horizon):
    ns, dt = ctx["substeps"], ctx["dt"]
    h = dt / ns
    m = np.arange(2 * horizon * ns + 1)
    t = (2 * k * ns + m) * (h / 2)
    P = ctx["model"].params
    ai = axle_inputs(ctx["road"], P.axle_positions, ctx["speed_m_s"], t, x_front0_m=ctx["x_front0_m"])
    U = np.vstack([ai.z, ai.zdot])
    return U[:, 0:-1:2], U[:, 1::2]


@pytest.mark.parametrize("road,mph,c", [("smooth_highway", 60.0, 730.0), ("gravel", 40.0, 1300.0),
                                        ("gravel", 40.0, 73.0)])
def test_prediction_equals_simulation_with_exact_road_and_state(truck, road, mph, c):
    ctl = _StateRecorder(c)
    simulate(truck, road, mph * 0.44704, 6.0, seed=3, controller=ctl, dt=0.01, substeps=4)
    pm = preview_model(truck, dt=0.01, substeps=4)
    N = 25
    a_sim = ctl.a_mount
    scale = np.sqrt(np.mean(a_sim[200:] ** 2))
    worst = 0.0
    for k in range(150, 550, 37):
        Us, Um = _exact_road(ctl.ctx, k, N)
        a_pred = pm.predict(ctl.states[k], Us, Um, c, N)
        worst = max(worst, np.max(np.abs(a_pred - a_sim[k:k + N])))
    # 1e-9 of the signal's RMS: round-off of two different but exact discretisations over 100 sub-steps
    # (measured ~1e-12 relative); any modelling difference (input timing, a missing term) is >= 1e-3
    assert worst < 1e-9 * scale, (worst, scale)


@pytest.mark.slow
def test_prediction_through_the_bump_stops(truck):
    """At c_min on gravel the seat reaches the bump stops; the known stop curve is part of the prediction."""
    c = 73.0
    ctl = _StateRecorder(c)
    res = simulate(truck, "gravel", 40 * 0.44704, 12.0, seed=5, controller=ctl, dt=0.01, substeps=4)
    stroke = res.outputs["seat_stroke"][::4]
    hits = np.flatnonzero(np.abs(stroke) > 0.075)
    assert hits.size > 0, "the test needs a bump-stop contact (max stroke %.3f m)" % np.abs(stroke).max()
    pm = preview_model(truck, dt=0.01, substeps=4)
    N = 25
    k = max(int(hits[0]) - 10, 0)
    Us, Um = _exact_road(ctl.ctx, k, N)
    a_pred = pm.predict(ctl.states[k], Us, Um, c, N)
    scale = np.sqrt(np.mean(ctl.a_mount[200:] ** 2))
    assert np.max(np.abs(a_pred - ctl.a_mount[k:k + N])) < 1e-9 * scale
    # without the stop curve the prediction would differ: the check above can fail
    from ride_opt.models.seat import BumpStop
    pm_soft = preview_model(truck, dt=0.01, substeps=4, bump_stop=BumpStop(k_stop_N_per_m=1.0))
    a_soft = pm_soft.predict(ctl.states[k], Us, Um, c, N)
    assert np.max(np.abs(a_soft - ctl.a_mount[k:k + N])) > 1e-6 * scale


def test_sensor_rows_match_simulated_outputs(truck):
    """The seat-stroke / rate / mount-acceleration rows of the sensor model equal the simulator's outputs."""
    c = 1000.0
    ctl = _StateRecorder(c)
    res = simulate(truck, "gravel", 40 * 0.44704, 3.0, seed=1, controller=ctl, dt=0.01, substeps=4)
    pm = preview_model(truck, dt=0.01, substeps=4)
    names = list(pm.sensor_names)
    for k in (120, 200, 280):
        Us, _ = _exact_road(ctl.ctx, k, 1)
        x = ctl.states[k]
        dF = pm.seat_force_deviation(pm.gz @ x, pm.gv @ x, c)
        y = pm.sensors(x, Us[:, 0], dF)
        j = 4 * k
        for name in ("seat_mount_accel", "seat_stroke", "seat_stroke_rate"):
            ref = res.outputs[name][j]
            assert abs(y[names.index(name)] - ref) <= 1e-9 * max(abs(ref), 1e-6), name
