"""Every MPC variant under a stroke bound it cannot meet: the one documented fallback, counted the same way.

The rule (ride_opt.control.mpc.fallback, thesis eq. E.12 softened): the converged hard problem,
else the converged exact-penalty (minimum-violation) problem -- ``soft_steps`` --, else the safe law
of ride_opt.control.base -- ``safe_law``; a non-converged iterate is never applied.  The variants come
from the registry, so a new MPC variant is covered without editing this file.

Bounds, against the safe law applied at every step (SafeLawController: ``c_max`` once
``|z| >= 0.8 z_lim``, i.e. nearly always here), the rule's own last resort.  With the bound unreachable
the exact-penalty cost is dominated by the slack term (weight 1e3-1e4 per unit of violation against
(m/s^2)^2 accelerations): its plan minimises the stroke beyond ``z_lim``, and ``c_max`` is the
stiffest damping there is, so

* RMS stroke <= ``STROKE_MAX = 1.2`` x the safe law's (the horizon's minimum is not the closed loop's,
  hence a margin): measured 0.90 (5 mm) to 1.07 (1e-8 m, RTI); the QP-MPC that applied OSQP's
  non-converged iterates before this rule gave 1.58 (2 s) / 1.87 (5 s) at 1e-8 m, its damper driven
  towards ``c_min`` (mean 590-700 N s/m against 1460);
* weighted RMS <= ``RATIO_MAX = 1.3`` x the safe law's: the plan opens the damper while the stroke
  returns, which costs some comfort: measured 0.99-1.22.
"""

import numpy as np
import pytest

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.accounting import solver_accounting
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration, weighted_rms
from ride_opt.control.base import SafeLawController, SeatMeasurement
from ride_opt.control.registry import build_controller, controller_entry, controller_names
from ride_opt.models.seat import SeatParameters

MPC_VARIANTS = [n for n in controller_names() if controller_entry(n).predictive]
SEAT = SeatParameters()
DT = 0.01
#: weighted RMS / RMS stroke of a variant over those of the safe law at every step (module notes)
RATIO_MAX = 1.3
STROKE_MAX = 1.2


def _check_run(ctl, res, steps, z_lim):
    """Finite commands within the damper range, the fallback counters under the shared keys."""
    lim = ctl.limits
    assert np.all(np.isfinite(res.commanded_damping))
    assert np.all((res.damping >= lim.c_min - 1e-9) & (res.damping <= lim.c_max + 1e-9))
    d = res.diagnostics
    assert d["nonfinite_commands"] == 0
    # the same keys for every variant (ride_opt.control.mpc.fallback), read the same way by the accounting
    for key in ("soft_steps", "safe_law", "fallbacks", "max_iter", "infeasible", "failures", "statuses"):
        assert key in d, key
    acc = solver_accounting(d)
    assert (acc["soft"], acc["safe_law"]) == (d["soft_steps"], d["safe_law"])
    assert d["soft_steps"] + d["safe_law"] <= steps
    return d


def _check_against_safe_law(res, w, z_lim, x0, limits):
    """Weighted RMS and RMS stroke of ``res`` within RATIO_MAX / STROKE_MAX of the safe law's (module notes)."""
    ref = simulate_seat(SafeLawController(z_lim=z_lim, limits=limits, dt=DT), w, DT, seat=SEAT, x0=x0)
    ratio = weighted_rms(res.seat_accel, DT)[0] / weighted_rms(ref.seat_accel, DT)[0]
    stroke = np.sqrt(np.mean(res.stroke ** 2)) / np.sqrt(np.mean(ref.stroke ** 2))
    assert ratio <= RATIO_MAX and stroke <= STROKE_MAX, (ratio, stroke)


@pytest.fixture(scope="module")
def gravel_short():
    return synthetic_seat_mount_acceleration("gravel", 40.0, 0.5, 2, DT)


def test_every_mpc_variant_is_covered():
    # the parametrisation below is the registry's predictive entries, the nine MPC variants today
    assert {"nmpc", "weighted_nmpc", "qp_mpc", "nmpc_sqp", "weighted_nmpc_sqp", "nmpc_rti", "weighted_nmpc_rti",
            "weighted_nmpc_thesis", "preview_mpc"} <= set(MPC_VARIANTS)


@pytest.mark.parametrize("variant", MPC_VARIANTS)
def test_stroke_limit_below_start_and_road(variant, gravel_short):
    """z_lim = 5 mm, the stroke starting at 2 cm moving out at 0.3 m/s, 0.5 s of gravel at 40 mph (the
    passive seat strokes 4-6 cm there): E.12 is out of reach, the steps are soft-constraint solves
    or the safe law (measured: 48-50 soft steps of 50; weighted RMS 1.07-1.08 x the safe law's)."""
    z_lim, x0 = 0.005, (0.02, 0.3)
    ctl = build_controller(variant, SEAT, dt=DT, z_lim=z_lim)
    res = simulate_seat(ctl, gravel_short, DT, seat=SEAT, x0=x0)
    d = _check_run(ctl, res, gravel_short.size, z_lim)
    assert d["soft_steps"] + d["safe_law"] >= 0.9 * gravel_short.size
    _check_against_safe_law(res, gravel_short, z_lim, x0, ctl.limits)


@pytest.mark.slow
@pytest.mark.parametrize("variant", MPC_VARIANTS)
def test_vanishing_stroke_limit(variant):
    """z_lim = 1e-8 m (allowed by the problem files' (0, 0.075] m): the stroke rows scale by 1/z_lim,
    OSQP converges on no QP and IPOPT/SQP mostly stop unconverged.  Every step must still be a soft
    solve or the safe law, comfort and stroke within RATIO_MAX / STROKE_MAX of the safe law's."""
    z_lim, x0 = 1e-8, (0.02, 0.3)
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 2.0, 2, DT)
    ctl = build_controller(variant, SEAT, dt=DT, z_lim=z_lim)
    res = simulate_seat(ctl, w, DT, seat=SEAT, x0=x0)
    d = _check_run(ctl, res, w.size, z_lim)
    assert d["soft_steps"] + d["safe_law"] == w.size
    _check_against_safe_law(res, w, z_lim, x0, ctl.limits)


@pytest.mark.slow
@pytest.mark.parametrize("variant", MPC_VARIANTS)
def test_full_truck_unreachable_stroke_limit(variant):
    """The 15-d.o.f. truck in the loop, gravel 40 mph, 5 s, z_lim = 5 mm: same rule, same keys; total
    (vertical + fore-aft) weighted RMS within RATIO_MAX of the safe law's in the same loop."""
    from ride_opt.analysis.simulate import simulate
    from ride_opt.control.registry import controller_for_truck
    from ride_opt.params import load_truck
    from ride_opt.units import MPH

    truck = load_truck("baseline_rear_cab")
    z_lim = 0.005
    ctl = controller_for_truck(variant, truck, dt=DT, z_lim=z_lim)
    res = simulate(truck, "gravel", 40 * MPH, 5.0, seed=2, controller=ctl, dt=DT)
    steps = res.damping.size
    lim = ctl.limits
    assert np.all(np.isfinite(res.damping))
    assert np.all((res.damping >= lim.c_min - 1e-9) & (res.damping <= lim.c_max + 1e-9))
    d = res.controller["diagnostics"]
    assert d["nonfinite_commands"] == 0
    acc = solver_accounting(d)
    assert (acc["soft"], acc["safe_law"]) == (d["soft_steps"], d["safe_law"])
    assert d["soft_steps"] + d["safe_law"] >= 0.9 * steps
    ref = simulate(truck, "gravel", 40 * MPH, 5.0, seed=2, dt=DT,
                   controller=SafeLawController(z_lim=z_lim, limits=lim, dt=DT))
    tot = res.metrics["weighted_rms_g"]["total"] / ref.metrics["weighted_rms_g"]["total"]
    assert tot <= RATIO_MAX


@pytest.mark.parametrize("make", [
    lambda: build_controller("qp_mpc", SEAT, dt=DT, z_lim=0.005, osqp_settings={"max_iter": 1, "polishing": False}),
    lambda: build_controller("preview_mpc", SEAT, dt=DT, z_lim=0.005, qp="osqp",
                             osqp_settings={"max_iter": 1, "polishing": False}),
], ids=["qp_mpc", "preview_mpc_osqp"])
@pytest.mark.parametrize("stroke, expected", [(0.002, "c_passive"), (0.0045, "c_max")])
def test_unconverged_qp_iterate_is_never_applied(make, stroke, expected):
    """One OSQP iteration cannot converge: the step must be the safe law (c_max at |z| >= 0.8 z_lim =
    4 mm, else c_passive), counted, whatever the iterate says."""
    ctl = make()
    ctl.reset()
    pv = np.full(ctl.horizon, 3.0)       # m/s^2, pushing the stroke outwards
    c = ctl.step(SeatMeasurement(t=0.0, seat_accel=0.0, stroke=stroke, stroke_rate=0.2, preview=pv))
    d = ctl.diagnostics()
    assert d["statuses"] == {"maximum iterations reached": 1}
    assert (d["safe_law"], d["soft_steps"], d["max_iter"]) == (1, 0, 1)
    assert c == getattr(ctl.limits, expected)
