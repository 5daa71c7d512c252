"""Every ```python block of README.md runs, each in a fresh interpreter in a temporary folder.

The blocks are the README's promises (the tour and "Where to add things"); a block that no longer
runs against the package is a README that lies.  Each block's own prints are its output; here
we check that it ran and printed something.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
#: blocks over ~5 s on a loaded 2-core machine (a 120 s simulation, an IPOPT design study, an MPC run)
SLOW = ("simulate(truck, \"gravel\", mph(40), 120.0", "run_design_problem", "run_problem(")


def _id(block):
    first = next((ln for ln in block.splitlines() if ln.startswith(("register_", "shutil", "truck =", "Path("))), "")
    return re.sub(r"\W+", "_", first)[:40] or "block"


def test_readme_has_the_extension_examples():
    text = "\n".join(BLOCKS)
    for call in ("register_road(", "register_metric(", "register_controller(", "predictive=True",
                 "run_design_problem(", "load_truck(\"my_truck.toml\")"):
        assert call in text, call


@pytest.mark.parametrize("block", [pytest.param(b, id=_id(b), marks=[pytest.mark.slow] if any(s in b for s in SLOW)
                                                else []) for b in BLOCKS])
def test_readme_block_runs(block, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip(), "the block printed nothing"
