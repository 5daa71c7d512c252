"""Problem-file loading and validation (issue 2 item 2)."""

import pytest

from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.params import PARAMETER_INFO, load_truck, parameters_from_mapping, read_toml, truck_file


def _baseline_mapping():
    return read_toml(truck_file("baseline_rear_cab"))


def test_both_trucks_load_with_thesis_values():
    rear = load_truck("baseline_rear_cab")
    full = load_truck("full_cab")
    # Table A.1-A.5 spot checks (exact: values are copied from the tables)
    assert (rear.a, rear.j, rear.L_t, rear.m_c, rear.k_cr, rear.k_cf) == (2.21, 2.9, 7.87, 1471.0, 80000.0, 68.88e6)
    assert (full.k_cf, full.c_cf, full.k_cr, full.c_cr) == (80000.0, 13500.0, 80000.0, 13500.0)
    assert rear.kt_1 == full.kt_1  # calibrated values shared


def test_every_table_parameter_is_in_the_problem_files():
    data = _baseline_mapping()
    for name, (table, *_rest) in PARAMETER_INFO.items():
        assert name in data[table]


def test_unknown_key_is_rejected_with_its_name():
    data = _baseline_mapping()
    data["inertia"]["m_cabb"] = 1.0
    with pytest.raises(ProblemFileError, match="m_cabb"):
        parameters_from_mapping(data)


def test_missing_key_is_rejected_with_its_name():
    data = _baseline_mapping()
    del data["seat"]["k_s"]
    with pytest.raises(ProblemFileError, match="seat.k_s"):
        parameters_from_mapping(data)


@pytest.mark.parametrize("table,key,value", [("inertia", "m_c", -1471.0), ("suspension", "k_1", 0.0),
                                             ("geometry", "L_t", -7.87), ("cab", "k_cr", -5.0)])
def test_non_positive_values_are_rejected(table, key, value):
    data = _baseline_mapping()
    data[table][key] = value
    with pytest.raises(ParameterError) as err:
        parameters_from_mapping(data)
    msg = str(err.value)
    assert f"{table}.{key}" in msg and repr(value) in msg and "positive" in msg


def test_mount_off_the_frame_is_rejected():
    rear = load_truck()
    with pytest.raises(ParameterError, match=r"geometry\.u.*on the tractor frame"):
        rear.replace(u=4.0)  # 4 m ahead of a CG that is 3.385 m from the frame front
    with pytest.raises(ParameterError, match=r"geometry\.i"):
        rear.replace(i=5.0)


def test_calibrated_value_outside_its_bounds_is_rejected():
    data = _baseline_mapping()
    data["calibrated"]["kt_1"]["value"] = 5e6
    with pytest.raises(ParameterError, match="calibrated.kt_1"):
        parameters_from_mapping(data)


def test_unknown_truck_and_bad_toml(tmp_path):
    with pytest.raises(ProblemFileError, match="neither"):
        load_truck("no_such_truck")
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry\na = 1")
    with pytest.raises(ProblemFileError, match="invalid TOML"):
        load_truck(bad)


def test_vector_round_trip():
    rear = load_truck()
    again = rear.with_vector(rear.to_vector())
    assert again == rear


def test_tractor_inertia_option_is_validated_with_its_name():
    data = _baseline_mapping()
    data["model"]["tractor_inertia"] = "lumped"
    with pytest.raises(ParameterError) as err:
        parameters_from_mapping(data)
    msg = str(err.value)
    assert "model.tractor_inertia" in msg and "'lumped'" in msg and "about_cg" in msg and "uniform_frame" in msg
    data["model"]["tractor_inertia"] = "uniform_frame"
    assert parameters_from_mapping(data).tractor_inertia == "uniform_frame"
    del data["model"]["tractor_inertia"]
    assert parameters_from_mapping(data).tractor_inertia == "about_cg"
