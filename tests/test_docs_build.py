"""The Sphinx site under docs/ builds offline with warnings as errors (``python -m sphinx -W -q -b html docs OUT``).

A docstring that is not valid reStructuredText, a guide page that links to a file that is not
there, or an example that no longer runs (the gallery executes the quick ones) fails the build.
Skipped only where Sphinx and the extensions of ``docs/conf.py`` (the ``docs`` extra) are not installed.
"""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NEEDED = ("sphinx", "numpydoc", "sphinx_gallery", "myst_parser")


@pytest.mark.slow
def test_sphinx_build_with_warnings_as_errors(tmp_path):
    missing = [m for m in NEEDED if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"the docs extra is not installed ({', '.join(missing)} missing): pip install -e '.[docs]'")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                          str(ROOT / "docs"), str(tmp_path / "html")], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=1800)
    assert res.returncode == 0, (res.stdout + res.stderr)[-4000:]
    for page in ("index.html", "api.html", "thesis_comparison.html", "auto_examples/index.html",
                 "guide/usage.html", "guide/architecture.html"):
        assert (tmp_path / "html" / page).is_file(), page
    # the executed examples' output is on their pages
    assert "seat mode" in (tmp_path / "html" / "auto_examples" / "model_and_modes.html").read_text()
