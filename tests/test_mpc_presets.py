"""Every MPC registry name is a preset of one controller class; options checked before any work; reset()."""

import numpy as np
import pytest

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration
from ride_opt.control.mpc.controller import SeatMPC
from ride_opt.control.mpc.export import export_options, exportable
from ride_opt.control.mpc.presets import PRESETS
from ride_opt.control.mpc.problem import default_blocks
from ride_opt.control.registry import build_controller, controller_entry, controller_names, register_controller
from ride_opt.errors import ParameterError

MPC = [n for n in controller_names() if controller_entry(n).predictive]


def test_every_mpc_name_is_a_preset_of_one_class():
    assert set(MPC) == set(PRESETS)
    assert {type(build_controller(n)) for n in MPC} == {SeatMPC}
    for n in MPC:
        assert controller_entry(n).options == PRESETS[n]


@pytest.mark.parametrize("name", MPC)
def test_reset_gives_the_commands_of_a_new_object(name):
    """A second run with the same object equals the first, and a fresh object's (bit for bit)."""
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 1.0, 4, 0.01)
    ctl = build_controller(name)
    first = simulate_seat(ctl, w, 0.01).damping.copy()
    ctl.reset()
    second = simulate_seat(ctl, w, 0.01).damping
    fresh = simulate_seat(build_controller(name), w, 0.01).damping
    np.testing.assert_array_equal(second, first)
    np.testing.assert_array_equal(fresh, first)


@pytest.mark.parametrize("kw,field,allowed", [
    ({"bogus": 1}, "nmpc_sqp option", "one of"),
    ({"warm_start": False}, "nmpc_sqp option", "an option of solver 'sqp'"),
    ({"qp": "osqp"}, "nmpc_sqp qp", "qrqp with solver 'sqp'"),
    ({"solver": "acados"}, "nmpc_sqp solver", "ipopt, sqp or qp"),
    ({"cost": "jerk"}, "cost", "one of"),
    ({"blocks": (3, 3)}, "blocks", "summing to horizon = 10"),
    ({"slack": "l2"}, "slack", "one of"),
])
def test_bad_options_are_one_line_errors_before_any_work(kw, field, allowed):
    with pytest.raises(ParameterError) as exc:
        build_controller("nmpc_sqp", **kw)
    assert exc.value.field == field and allowed in str(exc.value)


def test_ipopt_presets_do_not_export_and_the_others_do():
    assert set(exportable()) == {n for n in MPC if PRESETS[n]["solver"] != "ipopt"}
    with pytest.raises(ParameterError) as exc:
        export_options("nmpc")
    assert exc.value.field == "variant" and "preview_mpc" in str(exc.value)
    assert export_options("preview_mpc")["solver"] == "sqp"


@pytest.fixture
def registered_variant():
    from ride_opt.control import registry

    register_controller("test_preview_mpc_n20", "ride_opt.control.mpc.controller:SeatMPC",
                        seat_args=("seat", "limits"), predictive=True, replace=True,
                        options=dict(PRESETS["preview_mpc"], horizon=20))
    yield "test_preview_mpc_n20"
    registry._REGISTRY.pop("test_preview_mpc_n20")      # later tests see the shipped registry


def test_a_new_variant_is_one_registry_entry(registered_variant):
    ctl = build_controller(registered_variant)
    assert ctl.horizon == 20 and ctl.blocks == default_blocks(20) and sum(ctl.blocks) == 20 and ctl.name == "test_preview_mpc_n20"
    assert ctl.diagnostics()["controller"] == "test_preview_mpc_n20"
