"""The simulators apply the semi-active damper law they are given, and the damper removes energy.

Checks of the simulators' own records, not of the controllers' return values:

* the seat force applied equals ``k z + c v`` (plus the bump stops outside the linear range) from
  the recorded stroke and stroke rate and the controller's command clipped to the damper limits
  (eq. 5.17-5.19);
* the energy the damper removes over a run is >= 0, computed without the controller: for the
  1-d.o.f. seat from the energy balance of the recorded states (kinetic + spring energy and the
  work of the base), for the full truck from the recorded seat acceleration, stroke and stroke rate.
"""

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.analysis.simulate import simulate
from ride_opt.control.registry import build_controller, controller_for_truck
from ride_opt.models.seat import BumpStop, SeatParameters, seat_spring_force
from ride_opt.params import load_truck
from ride_opt.units import mph

NAMES = ("passive", "skyhook", "quadrant", "fuzzy", "lqg")
DT = 0.002


def _random_base(n, dt, rms=3.0, seed=3):
    """Band-limited (0.5-15 Hz) random base acceleration, m/s^2, strong enough to reach the bump stops."""
    rng = np.random.default_rng(seed)
    sos = scipy.signal.butter(2, [0.5, 15.0], btype="bandpass", fs=1 / dt, output="sos")
    x = scipy.signal.sosfilt(sos, rng.standard_normal(n))
    return x * rms / np.sqrt(np.mean(x * x))


@pytest.fixture(scope="module", params=NAMES)
def seat_run(request):
    ctl = build_controller(request.param, dt=DT)
    return request.param, ctl.limits, simulate_seat(ctl, _random_base(5000, DT), DT)


def test_seat_force_is_the_commanded_damper_law(seat_run):
    name, lim, run = seat_run
    seat = SeatParameters()
    # applied damping = the controller's command clipped to [c_min, c_max] (eq. 5.17), clipped here
    c = np.clip(run.commanded_damping, lim.c_min, lim.c_max)
    np.testing.assert_array_equal(run.damping, c)
    assert np.all(np.isfinite(run.commanded_damping)) and np.all(np.isfinite(run.seat_accel))
    assert np.all((run.damping >= lim.c_min) & (run.damping <= lim.c_max))
    # linear range: 20 transition widths inside the stops their smooth force is < 1e-6 N
    stop = BumpStop()
    lin = np.abs(run.stroke) < stop.z_linear_m - 20 * stop.transition_m
    assert lin.sum() > 0.5 * lin.size
    expected = seat.k_N_per_m * run.stroke + c * run.stroke_rate
    np.testing.assert_allclose(run.seat_force[lin], expected[lin], rtol=1e-12, atol=1e-6)
    # everywhere: the spring with its bump stops (Fig. B.2, ride_opt.models.seat) plus c v
    everywhere = seat_spring_force(run.stroke, seat.k_N_per_m, stop) + c * run.stroke_rate
    np.testing.assert_allclose(run.seat_force, everywhere, rtol=1e-12, atol=1e-9)
    # m a = -F at every step (inside and outside the linear range)
    np.testing.assert_allclose(seat.mass_kg * run.seat_accel, -run.seat_force, rtol=1e-12, atol=1e-9)


def _spring_energy(z, k, stop):
    return scipy.integrate.quad(lambda x: seat_spring_force(x, k, stop), 0.0, z, limit=200)[0]


def test_damper_removes_energy_by_the_energy_balance(seat_run):
    # relative coordinates, base acceleration w held over each step (zero-order hold):
    #   m v' = -F_spring(z) - c v - m w  =>  int c v^2 dt = -[m v^2/2 + V(z)]_0^T - m sum_i w_i (z_{i+1} - z_i)
    # (int v dt over a step is exactly the stroke change). The left side is what the damper removed.
    name, lim, run = seat_run
    seat = SeatParameters()
    stop = BumpStop()
    z, v, w = run.stroke, run.stroke_rate, run.base_accel
    stored = lambda i: 0.5 * seat.mass_kg * v[i] ** 2 + _spring_energy(z[i], seat.k_N_per_m, stop)
    base_work = -seat.mass_kg * np.sum(w[:-1] * np.diff(z))
    removed = stored(0) - stored(-1) + base_work
    assert removed >= 0.0, (name, removed)
    # and it is the damper's c v^2 integrated over the run: trapezoid on the step ends plus its
    # Euler-Maclaurin correction -dt^2/12 [f']_step, f = c v^2, f' = 2 c v v' with v' from the
    # equation of motion at both step ends (c and w held over the step); the next term is
    # (2 omega dt)^2 / 60 of the correction for content at omega (15 Hz band edge of the input)
    c = run.damping[:-1]
    p = c * 0.5 * (v[:-1] ** 2 + v[1:] ** 2) * DT
    acc0 = -(seat_spring_force(z[:-1], seat.k_N_per_m, stop) + c * v[:-1]) / seat.mass_kg - w[:-1]
    acc1 = -(seat_spring_force(z[1:], seat.k_N_per_m, stop) + c * v[1:]) / seat.mass_kg - w[:-1]
    em = -DT**2 / 12 * np.sum(2 * c * (v[1:] * acc1 - v[:-1] * acc0))
    next_term = abs(em) * (2 * 2 * np.pi * 15.0 * DT) ** 2 / 60
    assert removed == pytest.approx(np.sum(p) + em, abs=next_term + 1e-12 * np.sum(p)), name
    # the skyhook run (damping often at c_min) reaches the stops, so the balance covers them too
    if name == "skyhook":
        assert np.max(np.abs(z)) > run.z_linear_m


@pytest.fixture(scope="module")
def truck_run():
    truck = load_truck()
    ctl = controller_for_truck("skyhook", truck)
    sim = simulate(truck, "iso_E", mph(40), 10.0, seed=0, controller=ctl, settle_s=0.0)
    return truck, sim


def test_truck_seat_force_is_the_applied_damper_law(truck_run):
    # the 15-d.o.f. simulator: the only force on the seat mass is the seat suspension, so
    # m_s * seat_accel = -(k_s z + bump stops + c v) at every recorded sub-step, c the damping of its
    # control step (its record), z and v the recorded seat stroke and stroke rate
    truck, sim = truck_run
    ns = sim.parameters["substeps"]
    c = np.repeat(sim.damping, ns)
    z, v = sim.outputs["seat_stroke"], sim.outputs["seat_stroke_rate"]
    stop = BumpStop(**{k: sim.parameters["bump_stop"][k] for k in ("z_linear_m", "k_stop_N_per_m", "transition_m")})
    force = seat_spring_force(z, truck.k_s, stop) + c * v
    scale = np.max(np.abs(force))
    np.testing.assert_allclose(truck.m_s * sim.outputs["seat_accel"], -force, rtol=0, atol=1e-9 * scale)
    assert np.ptp(sim.damping) > 0            # the controller did vary the damping
    assert sim.metrics["bump_stop_contacts"] > 0


def test_truck_damper_removes_energy(truck_run):
    # damper force from the recorded seat acceleration and stroke (not from the controller's c):
    # F_d = -m_s a - F_spring(z); energy removed = int F_d v dt >= 0
    truck, sim = truck_run
    z, v = sim.outputs["seat_stroke"], sim.outputs["seat_stroke_rate"]
    stop = BumpStop(**{k: sim.parameters["bump_stop"][k] for k in ("z_linear_m", "k_stop_N_per_m", "transition_m")})
    f_d = -truck.m_s * sim.outputs["seat_accel"] - seat_spring_force(z, truck.k_s, stop)
    h = sim.t[1] - sim.t[0]
    power = f_d * v
    assert np.sum(power) * h > 0.0
    # instantaneous: a passive-type damper never pushes along the stroke rate (to round-off of the force)
    assert np.min(power) >= -1e-9 * np.max(np.abs(f_d)) * np.max(np.abs(v))
