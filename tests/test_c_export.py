"""C export of the fast NMPC (ride_opt.control.mpc.export): builds, replays, matches Python."""

import json
import subprocess

import pytest

from ride_opt.bench.c_export import export_controller
from ride_opt.errors import ParameterError
from ride_opt.runtime.casadi_compile import find_c_compiler

CC = find_c_compiler()


@pytest.mark.slow
def test_export_builds_and_replays_python_sequence(tmp_path):
    if CC is None:
        pytest.skip("no C compiler found ($CC, gcc, cc): the C export cannot be built here")
    res = export_controller("nmpc_sqp", 10, tmp_path / "c", duration_s=1.0)
    assert res.built, res.build_note
    for f in ("ride_mpc.h", "ride_mpc.c", "bench.c", "Makefile", "build.sh", "replay.txt"):
        assert f in res.files
    out = subprocess.run([str(tmp_path / "c" / "bench"), "--json", "--repeat", "1"], capture_output=True, text=True,
                         check=True, cwd=tmp_path)
    data = json.loads(out.stdout)
    assert set(data) >= {"steps", "median_us", "p99_us", "max_us", "max_abs_diff_vs_python"}
    assert data["steps"] == res.replay_steps == 100
    # same generated code as the Python controller's compiled Function, same C99 flags (no FP
    # contraction): identical up to round-off; 1e-6 N s/m is the acceptance tolerance
    assert data["max_abs_diff_vs_python"] <= 1e-6
    assert data["non_finite"] == 0


def test_export_rejects_unknown_variant(tmp_path):
    with pytest.raises(ParameterError, match="variant"):
        export_controller("nmpc", 10, tmp_path)
