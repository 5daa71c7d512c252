"""Every script in examples/ runs with --quick (a fresh interpreter, in a temporary folder) and prints
its result; the numbers the examples print are checked where they come from (their library calls
have their own tests), here that each still runs against the package and says what it computed."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
#: (CPU-)slow examples: IPOPT/MPC runs or a process pool; the others take a couple of CPU seconds
SLOW = {"mpc_benchmark.py", "mount_optimisation.py", "sweep_demo.py"}
#: a phrase each example prints when its work succeeded
EXPECT = {"model_and_modes.py": "seat mode", "ride_on_a_road.py": "time domain, fuzzy",
          "custom_controller.py": "mid_range", "mpc_benchmark.py": "qp_mpc", "mount_optimisation.py": "change % vs baseline (negative = better): total",
          "sweep_demo.py": "0 failed"}


def test_there_are_five_to_eight_examples():
    assert 5 <= len(EXAMPLES) <= 8 and set(EXPECT) == {p.name for p in EXAMPLES}


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=[pytest.mark.slow] if p.name in SLOW else [])
                                  for p in EXAMPLES])
def test_example_runs_quick(path, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, str(path), "--quick"], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert EXPECT[path.name] in res.stdout, res.stdout[-2000:]
