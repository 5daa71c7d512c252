"""The README and the documentation pages say what the code does now.

* Every ```python block of README.md and of docs/**/*.md runs, each in a fresh interpreter in a
  temporary folder (the blocks are promises: the tour, "Where to add things" in
  docs/guide/architecture.md; a block that no longer runs against the package is a page that lies).
* Every console block of README.md (``    $ ride-opt ARGS`` then its indented output, ``...`` where
  lines are left out) is run, and each shown line must be a line the command prints, in order, at its
  printed precision (character for character).  Only wall times are masked (``12.3 s)`` and the
  ``med ms``/``p99 ms``/``wall s`` columns): they depend on the machine and its load, not on the code.
"""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md"] + sorted(p for p in (ROOT / "docs").rglob("*.md")
                                      if not {"_build", "generated", "auto_examples"} & set(p.parts))
BLOCKS = [(p.relative_to(ROOT), b) for p in PAGES for b in re.findall(r"```python\n(.*?)```", p.read_text(), re.DOTALL)]
#: blocks over ~5 s on a loaded 2-core machine (a 120 s simulation, an IPOPT design study, an MPC run)
SLOW = ("simulate(truck, \"gravel\", mph(40), 120.0", "run_design_problem", "run_problem(")
#: console commands of the README over ~60 s of CPU (run by the slow tests only)
SLOW_COMMANDS = ("mpc-bench",)


def _id(page, block):
    first = next((ln for ln in block.splitlines() if ln.startswith(("register_", "shutil", "truck =", "Path(",
                                                                       "import ride_opt"))), "")
    return f"{page.stem}-" + (re.sub(r"\W+", "_", first)[:40] or "block")


def test_the_docs_have_the_extension_examples():
    text = "\n".join(b for _, b in BLOCKS)
    for call in ("register_road(", "register_metric(", "register_controller(", "predictive=True",
                 "run_design_problem(", "load_truck(\"my_truck.toml\")"):
        assert call in text, call


@pytest.mark.parametrize("block", [pytest.param(b, id=_id(p, b), marks=[pytest.mark.slow] if any(s in b for s in SLOW)
                                                else []) for p, b in BLOCKS])
def test_python_block_runs(block, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip(), "the block printed nothing"


def console_blocks(text):
    """``[(args, shown lines)]`` of the ``    $ ride-opt ARGS`` blocks of a markdown text."""
    out, lines, k = [], text.splitlines(), 0
    while k < len(lines):
        m = re.match(r"^    \$ ride-opt (.*?)\s*(#.*)?$", lines[k])
        k += 1
        if m:
            shown = []
            while k < len(lines) and lines[k].startswith("    ") and not lines[k].startswith("    $ "):
                shown.append(lines[k][4:])
                k += 1
            out.append((m.group(1), shown))
    return out


def masked(lines):
    """The lines with the machine-dependent wall times masked: ``12.3 s)`` and the timing columns of a table."""
    spans = []
    out = []
    for ln in lines:
        for head in ("med ms", "p99 ms", "wall s"):
            if head in ln:   # a table header: its timing columns are the header's span (values right-aligned)
                i = ln.index(head)
                spans.append((i - 2, i + len(head)))
        ln = re.sub(r"\b\d+(\.\d+)? s\)", "<t> s)", ln)
        for a, b in spans:
            ln = ln[:a] + "#" * max(min(b, len(ln)) - a, 0) + ln[b:] if len(ln) > a else ln
        out.append(ln.rstrip())
    return out


def run_cli(args):
    """stdout of ``ride-opt ARGS`` run against this checkout (a fresh interpreter)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-m", "ride_opt.cli", *shlex.split(args)], check=False, cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-3000:]
    return res.stdout.splitlines()


def check_shown(shown, printed):
    """Every shown line (``...``: lines left out) is a printed line, in order; returns the lines not found."""
    printed, missing, at = masked(printed), [], 0
    for ln in masked(shown):
        if ln.strip() == "...":
            continue
        try:
            at = printed.index(ln, at) + 1
        except ValueError:
            missing.append(ln)
    return missing


CONSOLE = console_blocks((ROOT / "README.md").read_text())


def test_the_readme_shows_command_outputs():
    assert {a.split()[0] for a, _ in CONSOLE} >= {"modes", "static-loads", "ride", "optimize-mounts", "mpc-bench"}


@pytest.mark.parametrize("args,shown", [pytest.param(a, s, id=a.split()[0], marks=[pytest.mark.slow] if a.split()[0]
                                                     in SLOW_COMMANDS else []) for a, s in CONSOLE])
def test_readme_console_output_is_what_the_command_prints(args, shown):
    assert shown, f"`ride-opt {args}` shows no output"
    missing = check_shown(shown, run_cli(args))
    assert not missing, f"`ride-opt {args}` no longer prints these README lines:\n" + "\n".join(missing)


def test_the_output_check_catches_a_stale_number():
    # the check itself: the stale README line (0.0456 g; the code prints 0.0515 g) is caught, a wall
    # time is not a difference
    printed = ["  weighted RMS vertical     0.0515 g", "x (IPOPT converged (5 of 5 starts), 10.9 s)"]
    assert check_shown(["  weighted RMS vertical     0.0456 g"], printed) == ["  weighted RMS vertical     0.0456 g"]
    assert check_shown(["  weighted RMS vertical     0.0515 g", "...", "x (IPOPT converged (5 of 5 starts), 1.0 s)"],
                       printed) == []
