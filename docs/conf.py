"""Sphinx configuration of the ride_opt documentation (built offline: ``python -m sphinx -W -q -b html docs OUT``)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

project = "ride_opt"
author = "ride_opt contributors"
copyright = "2026, ride_opt contributors"
from ride_opt import __version__ as release  # noqa: E402

version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "generated/*.examples", "ensembles", "preview_study", "**/*.json",
                    "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip", "sg_execution_times.rst"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
suppress_warnings = ["myst.header"]

# absolute-value bars in docstrings (|stroke|, |z|, |error|) read as text, not as substitutions
rst_prolog = "\n".join(f".. |{w}| replace:: \\|{w}\\|" for w in ("stroke", "z", "error"))
suppress_warnings += ["config.cache"]   # sphinx_gallery_conf holds the examples' argv function

autosummary_generate = True
autosummary_ignore_module_all = False   # a module's __all__ (the lazily exported top-level names too) is its API
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "none"          # numpydoc renders the Parameters sections; the hints stay in the signatures' source
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()


def _quick_argv(script_name: str, gallery_conf: dict[str, object]) -> list[str]:
    """Returns the argv of a gallery example: its ``--quick`` mode (seconds of work, as tests/test_examples.py runs)."""
    return ["--quick"]


sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    # executed: the examples of a few CPU seconds with --quick; the others (IPOPT, MPC, a process pool) are shown
    "filename_pattern": r"/(model_and_modes|ride_on_a_road|custom_controller)\.py$",
    "reset_argv": _quick_argv,
    "download_all_examples": False,
    "plot_gallery": "True",
    "abort_on_example_error": True,
    "show_memory": False,
    "write_computation_times": False,
}

html_theme = "alabaster"
html_static_path: list[str] = []
html_title = f"ride_opt {release}"
