"""The third robustness round of the command line: light parsing, and one mechanism per class of bad input.

Each class has its mechanism in one place and a test here:

* parsing (``--help``, a refused flag) imports none of the numerical stack (the speed of it is
  measured by ``benchmarks/bench_cli_help.py``, not asserted here);
* no abbreviated flags, and a command group without its sub-command is a usage error (exit 2);
* outputs that cannot be written are refused before any work (:func:`ride_opt.cli.checks.output_dir`,
  :func:`ride_opt.cli.checks.output_file`);
* input files are read through one bounded reader (:func:`ride_opt.files.read_input_text`);
* errors name the user's flag, or the file and its key;
* sizes have a bound before anything is allocated;
* relative paths inside a file are resolved against the file's folder;
* ``export-controller`` takes ``--json`` and never writes into a folder it did not write.
"""

import contextlib
import io
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from ride_opt.cli import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("numpy", "scipy", "casadi", "matplotlib", "osqp", "tomlkit")


def run_cli(argv):
    """Run the CLI in-process: ``(exit code, stdout, stderr)``; an exception escaping main fails the test."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse usage errors
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def assert_one_line_error(code, err, *words):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], lines[0]


def _subcommands(parser):
    import argparse

    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


# ------------------------------------------------------------------------------------- light parsing
def test_parsing_help_and_refusals_import_no_numerical_library():
    """Building every parser, formatting every help text and refusing bad flags leave numpy, scipy, CasADi,
    matplotlib, OSQP and tomlkit unimported (they are imported when a command runs)."""
    code = textwrap.dedent(f"""
        import contextlib, io, sys
        from ride_opt.cli import build_parser, main
        import argparse
        parser = build_parser()
        parser.format_help()
        def subs(p):
            for a in p._actions:
                if isinstance(a, argparse._SubParsersAction):
                    for q in a.choices.values():
                        q.format_help()
                        subs(q)
        subs(parser)
        bad = [["ride", "--duration", "1e9"], ["ride", "--controller", "nope"],
               ["sweep", "quick_demo", "--out", "/tmp/x", "--workers", "0"], ["frame-study", "--n", "1"],
               ["optimize-mounts", "--starts", "0"], ["optimize-damping", "--grid", "1"],
               ["mpc-bench", "--optimality", "--problems", "0"], ["reproduce", "--out", "/tmp/x", "--stages", "x"],
               ["export-controller", "--variant", "nmpc_sqp", "--horizon", "0", "--out", "/tmp/x"],
               ["validate-bump", "--speed-mph", "0"], ["bench", "controllers", "--passes", "0"], ["list", "x"],
               ["ride", "--bogus"]]
        for argv in bad:
            with contextlib.redirect_stderr(io.StringIO()):
                try:
                    code = main(argv)
                except SystemExit as exc:
                    code = exc.code
            assert code == 2, (argv, code)
        print(sorted({{m.split(".")[0] for m in sys.modules}} & set({HEAVY!r})))
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout
