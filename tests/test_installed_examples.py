"""Every command's ``--help`` example works after a regular (non-editable) ``pip install .``, run from
another directory (the problem files come from ``<prefix>/share/ride_opt/problems``)."""

import json
import os
import re
import shlex
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: examples too long for a test (minutes of work, a C build); their flags are covered by
#: tests/test_cli_robustness.py and the runs by the other tests
SKIP = ("ride-opt reproduce --out results --quick",
        "ride-opt sweep gravel_controllers --out results/gravel --workers 2 --truck full_cab",
        "ride-opt mpc-bench --quick",
        "ride-opt bench controllers --quick --json",
        "ride-opt mpc-bench --problem horizon_sweep --quick --figure horizon.png",
        "ride-opt mpc-bench --optimality --json")


def _outer_site_dirs():
    """The site-packages directories of the interpreter running the tests (its venv's, if any)."""
    dirs = list(site.getsitepackages())
    if site.ENABLE_USER_SITE:
        dirs.append(site.getusersitepackages())
    dirs += [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    out = []
    for d in dirs:
        if d not in out and Path(d).is_dir():
            out.append(d)
    return out


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("install")
    venv = base / "venv"
    # the run-time dependencies come from the environment running the tests: a venv made with
    # ``--system-site-packages`` would see the *base* interpreter's site-packages, not this environment's
    # (a venv's), so the nested venv gets a plain .pth listing this environment's site directories instead.
    # Plain path lines do not run the .pth files found there, so an editable install of the checkout
    # (an import hook installed by a .pth) stays invisible.
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    purelib = subprocess.run([str(venv / "bin" / "python"), "-c",
                              "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    (Path(purelib) / "_outer_env.pth").write_text("\n".join(_outer_site_dirs()) + "\n")
    pip = venv / "bin" / "pip"
    # a copy of the source without build artefacts: the install must not depend on the checkout
    src = base / "src"
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files"], check=True, capture_output=True, text=True).stdout
    for rel in files.split():
        if (ROOT / rel).is_file():
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            (src / rel).write_bytes((ROOT / rel).read_bytes())
    # a regular install: isolated build (setuptools/wheel from the configured index), no editable mode;
    # the run-time dependencies come from the outer environment (see above)
    p = subprocess.run([str(pip), "install", "--no-deps", "-q", str(src)], capture_output=True, text=True)
    if p.returncode != 0:
        pytest.fail("pip install . failed: " + p.stderr[-1500:])
    exe = venv / "bin" / "ride-opt"
    assert exe.exists()
    cwd = base / "work"
    cwd.mkdir()
    return exe, cwd


#: ``ride-opt CMD --help`` for every CMD given, in one interpreter of the installed package (one start-up and
#: import instead of one per command): a JSON map command -> help text; a help that does not exit 0 fails it
HELP_TEXTS = """
import contextlib, io, json, sys
from ride_opt.cli import main
out = {}
for cmd in sys.argv[1:]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        try:
            main([cmd, "--help"])
        except SystemExit as exc:
            if exc.code != 0:
                sys.exit(f"ride-opt {cmd} --help: exit {exc.code}")
    out[cmd] = buf.getvalue()
print(json.dumps(out))
"""


def _examples(exe, cwd, env):
    h = subprocess.run([str(exe), "--help"], capture_output=True, text=True, cwd=cwd, env=env, check=True).stdout
    commands = sorted(set(re.findall(r"^\s{4}([a-z][a-z-]+)\s", h, re.M)))
    helps = subprocess.run([str(exe.parent / "python"), "-c", HELP_TEXTS, *commands], capture_output=True, text=True,
                           cwd=cwd, env=env)
    assert helps.returncode == 0, helps.stderr[-2000:]
    texts = json.loads(helps.stdout)
    out = []
    for cmd in commands:
        block = texts[cmd].split("example:\n", 1)[1]
        out += [(cmd, line.strip()) for line in block.splitlines()
                if line.strip().startswith(("ride-opt ", "cp problems/"))]
    return out


@pytest.mark.slow
def test_help_examples_after_regular_install(installed):
    exe, cwd = installed
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "RIDE_OPT_PROBLEMS")}
    env["MPLBACKEND"] = "Agg"
    where = subprocess.run([str(exe.parent / "python"), "-c", "import ride_opt; print(ride_opt.__file__)"],
                           capture_output=True, text=True, cwd=cwd, env=env, check=True).stdout
    assert str(ROOT) not in where, where  # a real install, not the checkout
    examples = _examples(exe, cwd, env)
    assert len({c for c, _ in examples}) >= 12
    for cmd, line in examples:
        if line in SKIP or cmd == "export-controller" or line.startswith("/"):
            continue
        if line.startswith("cp problems/"):      # a help's step "copy a shipped file first" (calibrate --write)
            src, dst = shlex.split(line)[1:]
            shutil.copyfile(ROOT / src, cwd / dst)
            continue
        argv = shlex.split(line)[1:]
        p = subprocess.run([str(exe), *argv], capture_output=True, text=True, cwd=cwd, env=env, timeout=900)
        assert p.returncode == 0, (line, p.stderr[-2000:])
