"""Share of public functions' parameters and returns that carry a type hint (issue target: >= 90 %).

The count: every ``def`` whose name does not start with ``_`` (methods and nested functions
included) in every ``ride_opt/**/*.py`` whose path parts below ``ride_opt/`` do not start with
``_`` (``__init__.py`` counts); each contributes its parameters (positional and keyword-only,
without ``self``/``cls``) plus one for its return.  The share is annotated slots over all slots.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ride_opt"


def _files() -> list[Path]:
    out = []
    for p in sorted(PACKAGE.rglob("*.py")):
        rel = p.relative_to(PACKAGE)
        if any(part.startswith("_") and part != "__init__.py" for part in rel.parts):
            continue
        out.append(p)
    return out


def annotated_slots(path: Path) -> tuple[int, int]:
    """Return ``(annotated, total)`` parameter-and-return slots of the public defs in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    done = total = 0
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
            args = [a for a in node.args.args + node.args.kwonlyargs if a.arg not in ("self", "cls")]
            total += len(args) + 1
            done += sum(a.annotation is not None for a in args) + (node.returns is not None)
    return done, total


def share(paths: list[Path]) -> float:
    """Annotated share of the slots of ``paths`` (1.0 for no slot)."""
    done = total = 0
    for p in paths:
        d, t = annotated_slots(p)
        done += d
        total += t
    return done / total if total else 1.0


def _owned(rel: str) -> bool:
    """The modules the typing branch annotated (issue 24, item 2)."""
    parts = rel.split("/")
    if len(parts) == 1:
        return rel not in ("params.py", "__init__.py")
    top = parts[0]
    if top in ("analysis", "comfort", "excitation", "models", "plotting", "sweep"):
        return True
    if top == "control":
        return len(parts) == 2
    if top == "runtime":
        return parts[-1] != "progress.py"
    if top == "bench":
        return parts[-1] not in ("mpc_suite.py", "preview_suite.py")
    return False


def _group(rel: str) -> str:
    parts = rel.split("/")
    return "top-level" if len(parts) == 1 else parts[0]


OWNED: dict[str, list[Path]] = {}
for _p in _files():
    _rel = _p.relative_to(PACKAGE).as_posix()
    if _owned(_rel):
        OWNED.setdefault(_group(_rel), []).append(_p)


def test_metric_counts_self_nested_and_returns(tmp_path: Path) -> None:
    src = (
        "def f(a: int, b, *, c: float = 1.0) -> int:\n"
        "    def inner(x):\n"
        "        return x\n"
        "    return a\n"
        "class K:\n"
        "    def m(self, y: str) -> None: ...\n"
        "    def _private(self, z): ...\n"
    )
    p = tmp_path / "m.py"
    p.write_text(src)
    # f: a, b, c + return = 4 slots, 3 annotated; inner: x + return, none; K.m: y + return, both
    assert annotated_slots(p) == (5, 8)


@pytest.mark.parametrize("group", sorted(OWNED))
def test_owned_package_is_annotated(group: str) -> None:
    """Each package the typing branch owns has >= 95 % of its public slots annotated."""
    s = share(OWNED[group])
    assert s >= 0.95, f"ride_opt/{group}: {100 * s:.1f} % of public parameters and returns annotated"


def test_package_is_annotated() -> None:
    """The whole package: >= 90 % of public parameters and returns annotated (every public module's functions)."""
    s = share(_files())
    assert s >= 0.90, f"ride_opt: {100 * s:.1f} % of public parameters and returns annotated"
