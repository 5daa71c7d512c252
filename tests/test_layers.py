"""The package layers of README "Architecture": every import (module level or inside a function) goes to
the same layer or one below it, and nothing but the console entry point imports the CLI.

Imports under ``if TYPE_CHECKING:`` are not edges: they are never executed, only read by the type
checker (a plotting function may name the ``SimulationResult`` it draws)."""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "ride_opt"

#: README "Architecture", bottom to top
LAYERS = (
    ("errors",),
    ("__init__", "params", "units", "validation", "machine", "limits", "runtime", "files", "checks",
     "result_base"),   # the package root re-exports the errors (and the API's names, lazily: PEP 562)
    ("models",),
    ("excitation", "comfort", "plotting"),
    ("control",),
    ("analysis",),
    ("design",),
    ("bench",),
    ("sweep",),
    ("study",),
    ("api", "results"),   # the Python API (import ride_opt as ro) and its result objects
    ("cli",),
)
LAYER = {name: k for k, names in enumerate(LAYERS) for name in names}
#: known, documented upward edges: TruckParameters.seat builds the seat's SeatParameters (a dataclass
#: of the seat model's parameters, imported when the property is used)
#: and load_truck validates a truck's physical consistency once, at load (positive-definite M, positive
#: static axle loads: ride_opt.analysis.consistency), imported inside load_truck
#: and the package ride_opt.sweep, called (ro.sweep(...): the package is also the API's name), runs
#: ride_opt.api.sweep, imported when it is called
ALLOWED = {("params", "models.seat"), ("params", "analysis.consistency"), ("sweep", "api")}


def _type_checking_only(tree):
    """The import nodes under ``if TYPE_CHECKING:`` (not run at import time)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            out.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return out


def _edges():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).with_suffix("")
        top = rel.parts[0]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = _type_checking_only(tree)
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            if isinstance(node, ast.ImportFrom) and node.module == "ride_opt" and node.level == 0:
                names = [f"ride_opt.{a.name}" for a in node.names]       # from ride_opt import comfort
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            for name in names:
                parts = name.split(".")
                if parts[0] != "ride_opt" or len(parts) < 2:
                    continue
                yield str(rel), top, ".".join(parts[1:]), parts[1]


def test_cli_entry_point_runs_as_a_module(tmp_path):
    # the only entry points are the console script and ``python -m ride_opt.cli``: nothing else imports the CLI
    import os
    import subprocess
    import sys

    root = PKG.parent
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    res = subprocess.run([sys.executable, "-m", "ride_opt.cli", "--help"], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0 and "reproduce" in res.stdout


def test_every_module_is_in_a_layer():
    tops = {p.relative_to(PKG).with_suffix("").parts[0] for p in PKG.rglob("*.py")}
    assert tops <= set(LAYER), tops - set(LAYER)


def test_imports_go_down_the_layers():
    bad = [f"{src} imports ride_opt.{target}" for src, top, target, dst in _edges()
           if dst in LAYER and LAYER[dst] > LAYER[top] and (top, target) not in ALLOWED]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("name", ["ride_opt.control.rls", "ride_opt.control.registry"])
def test_controllers_do_not_import_a_simulator(name):
    src = PKG / (name.split(".", 1)[1].replace(".", "/") + ".py")
    targets = {t for s, _, t, _ in _edges() if s == str(src.relative_to(PKG).with_suffix(""))}
    assert not any(t.startswith("analysis") for t in targets), targets
