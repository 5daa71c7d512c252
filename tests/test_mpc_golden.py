"""Closed-loop results of every MPC preset, recorded before the MPC was rewritten as one problem + solvers.

The values below were produced by ``ride-opt ride --controller C --road R --speed-mph V --seed 3
--duration 20 --json`` (gravel at 40 mph, smooth highway at 60 mph, default truck) on commit 1b957ce,
the last commit with the nine separate controller classes, and are the reference the rewrite must keep.

Tolerances (relative):

* 1e-6 for the SQP, RTI and QP presets: the same algorithm on the same problem gives the same
  iterates up to floating-point reassociation (~1e-15 per step); 1e-6 leaves room for that round-off
  to grow through the 2,000 closed-loop steps of the chaotic (bang-bang) damping sequence, and is far
  below any physical effect (the smallest controller difference on these runs is 4e-6 relative,
  nmpc vs nmpc_sqp on gravel).
* 1e-4 for the IPOPT presets: IPOPT stops at ``tol = 1e-6`` with ``acceptable_tol = 1e-4``
  (:data:`ride_opt.control.mpc.ipopt.IPOPT_OPTIONS`), so two transcriptions of the same NLP may stop at
  different points of that tolerance ball.

A preset whose result is changed on purpose is listed in :data:`CHANGED_ON_PURPOSE` with its new value
and the reason; its ride must stay within 0.5 % of the recorded one.
"""

import pytest

from ride_opt.analysis.ride import run_ride
from ride_opt.control.registry import controller_entry, controller_names
from ride_opt.params import load_truck

#: preset -> road -> (vertical weighted RMS g, max seat stroke m), recorded at 1b957ce
RECORDED = {
    "nmpc": {"gravel": (0.059220174710906015, 0.06983060385512826),
             "smooth_highway": (0.020114355015757823, 0.04849346628142736)},
    "nmpc_rti": {"gravel": (0.059187877737256055, 0.06982992504050214),
                 "smooth_highway": (0.020120996268955155, 0.04848731062413408)},
    "nmpc_sqp": {"gravel": (0.05921994545126974, 0.06983059400683717),
                 "smooth_highway": (0.02012026367391687, 0.048493467871177344)},
    "preview_mpc": {"gravel": (0.03805503574686423, 0.06897284856834436),
                    "smooth_highway": (0.01817153927964577, 0.03741462605881276)},
    "qp_mpc": {"gravel": (0.05933664441194728, 0.06978716970959602),
               "smooth_highway": (0.02043813634753352, 0.04816916093385471)},
    "weighted_nmpc": {"gravel": (0.06609611314809215, 0.06998459274785647),
                      "smooth_highway": (0.020239880665077464, 0.053821511860080246)},
    "weighted_nmpc_rti": {"gravel": (0.06593656416050127, 0.06998706541386607),
                          "smooth_highway": (0.020238783540150827, 0.05381384867926691)},
    "weighted_nmpc_sqp": {"gravel": (0.06609585582651027, 0.06998458742255924),
                          "smooth_highway": (0.02023989549936804, 0.053821529983883266)},
    "weighted_nmpc_thesis": {"gravel": (0.08605422622741042, 0.07010562367922597),
                             "smooth_highway": (0.023916550545012124, 0.06866434087037253)},
}

#: presets whose result changed on purpose: preset -> road -> ((vertical g, max stroke m), reason)
_BUDGET = ("per-step budget: the one step of this run whose hard SQP reached max_iter = 30 now applies its "
           "feasible last iterate (budget_steps = 1) instead of solving the soft problem from scratch")
CHANGED_ON_PURPOSE: dict = {
    "nmpc_sqp": {"gravel": ((0.05922082585107252, 0.06983059401010963), _BUDGET)},            # +1.5e-5 relative
    "weighted_nmpc_sqp": {"gravel": ((0.06609609721994275, 0.06998458742255924), _BUDGET)},   # +3.7e-6 relative
}

IPOPT_PRESETS = ("nmpc", "weighted_nmpc", "weighted_nmpc_thesis")
SPEED_MPH = {"gravel": 40.0, "smooth_highway": 60.0}
CASES = [(name, road) for name in RECORDED for road in SPEED_MPH]


@pytest.fixture(scope="module")
def truck():
    return load_truck()


def test_every_mpc_preset_is_recorded():
    """A new MPC preset needs its recorded run here (the table is the rewrite's reference)."""
    mpc = {n for n in controller_names() if controller_entry(n).predictive}
    assert mpc == set(RECORDED)


@pytest.mark.slow
@pytest.mark.parametrize("name,road", CASES)
def test_closed_loop_equals_the_recorded_run(truck, name, road):
    out = run_ride(truck, road=road, speed_mph=SPEED_MPH[road], method="time", duration_s=20.0, seed=3,
                   controller=name)
    got = (out["weighted_rms_g"]["vertical"], out["max_seat_stroke_m"])
    ref = RECORDED[name][road]
    if name in CHANGED_ON_PURPOSE and road in CHANGED_ON_PURPOSE[name]:
        new, _reason = CHANGED_ON_PURPOSE[name][road]
        # the documented new value, and a ride within 0.5 % of the recorded one
        assert got == pytest.approx(new, rel=1e-6)
        assert got[0] == pytest.approx(ref[0], rel=5e-3)
        return
    rel = 1e-4 if name in IPOPT_PRESETS else 1e-6
    assert got[0] == pytest.approx(ref[0], rel=rel)
    assert got[1] == pytest.approx(ref[1], rel=rel)
