"""The shared helpers that replaced duplicated code: problem-file schema check, Student-t interval,
bump-stop contact count, BLAS thread limit, comment-preserving calibration write."""

import tomllib

import numpy as np
import pytest
from scipy import stats
from threadpoolctl import threadpool_info

from ride_opt import validation as val
from ride_opt.analysis.calibration import CalibrationResult, write_calibration
from ride_opt.design._blas import blas_info, single_threaded_blas
from ride_opt.errors import ProblemFileError
from ride_opt.models.seat import count_contacts
from ride_opt.params import PROBLEMS_DIR
from ride_opt.study.common import mean_ci


def test_check_table_messages_name_file_key_and_allowed():
    with pytest.raises(ProblemFileError, match=r"f\.toml: unknown key 'axes\.wind' in \[axes\]; allowed: road, speed"):
        val.check_table("f.toml", "axes", {"wind": 1}, ("road", "speed_mph"))
    with pytest.raises(ProblemFileError, match=r"unknown key 'colour' in the top level; allowed: a, b"):
        val.check_table("f.toml", "", {"colour": 1}, {"b", "a"})  # a set is listed sorted
    with pytest.raises(ProblemFileError, match=r"missing key 'road' in the top level \(required: road\)"):
        val.check_table("f.toml", "", {}, ("road",), required=("road",))
    with pytest.raises(ProblemFileError, match=r"\[seat\] must be a table, got int"):
        val.check_table("f.toml", "seat", 3, ("k_s",))


@pytest.mark.parametrize("x", [[1.0, 2.0, 4.0], [0.031, 0.029, 0.034, 0.030, 0.033], [5.0, 5.0]])
def test_mean_ci_is_the_student_t_interval(x):
    # independent: scipy's own t.interval around the mean with the standard error; 1e-12 relative
    # covers the half-width recovered from the interval ends (a few ulps of the mean)
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=np.mean(x), scale=stats.sem(x)) if np.std(x) > 0 \
        else (np.mean(x), np.mean(x))
    out = mean_ci(x)
    assert out["n"] == len(x) and out["mean"] == pytest.approx(np.mean(x), rel=1e-15)
    assert out["ci95"] == pytest.approx(0.5 * (hi - lo), rel=1e-12, abs=1e-15)
    assert out["std"] == pytest.approx(np.std(x, ddof=1), rel=1e-15)


def test_mean_ci_of_one_value_has_no_interval():
    out = mean_ci([0.5])
    assert out["std"] == 0.0 and np.isnan(out["ci95"])


def test_count_contacts_counts_entries_not_samples():
    z = 0.075
    stroke = np.array([0.0, 0.08, 0.09, 0.0, -0.08, -0.01, 0.076, 0.076])
    assert count_contacts(stroke, z) == 3           # three excursions beyond |z| > 0.075
    assert count_contacts(np.array([0.1, 0.0]), z) == 1  # a start inside the region is one entry
    assert count_contacts(np.zeros(5), z) == 0


def test_single_threaded_blas_limits_and_restores():
    before = [d["num_threads"] for d in blas_info()]
    if not before:
        pytest.skip("numpy uses no threaded BLAS here")
    with single_threaded_blas():
        assert all(d["num_threads"] == 1 for d in threadpool_info() if d["user_api"] == "blas")
    assert [d["num_threads"] for d in blas_info()] == before


def test_write_calibration_keeps_comments_and_bounds(tmp_path):
    src = PROBLEMS_DIR / "trucks" / "baseline_rear_cab.toml"
    path = tmp_path / "t.toml"
    text = src.read_text()
    path.write_text(text)
    old = tomllib.loads(text)["calibrated"]
    values = {k: v["value"] * 1.01 for k, v in old.items()}
    res = CalibrationResult(values=values, start={}, bounds={}, modes=[], static=[], cost=0.0, status="",
                            wall_s=0.0, ties={"ct_3": "ct_2"})
    write_calibration(res, path)
    new_text = path.read_text()
    new = tomllib.loads(new_text)["calibrated"]
    for k, v in values.items():
        assert new[k]["value"] == pytest.approx(v, rel=5e-6)  # 6 significant digits written
        assert (new[k]["lower"], new[k]["upper"]) == (old[k]["lower"], old[k]["upper"])
    assert "one damping per tyre type" in new["ct_3"]["method"]
    # every comment line and every line outside [calibrated] is unchanged
    changed = {ln.split("=")[0].strip() for ln in set(text.splitlines()) ^ set(new_text.splitlines())}
    assert changed <= set(values)
    bad = tmp_path / "bad.toml"
    bad.write_text('[calibrated]\nkt_1 = 3.0\n')
    with pytest.raises(ProblemFileError, match="calibrated.kt_1 must be an inline table"):
        write_calibration(CalibrationResult(values={"kt_1": 1.0}, start={}, bounds={}, modes=[], static=[], cost=0.0,
                                            status="", wall_s=0.0), bad)
