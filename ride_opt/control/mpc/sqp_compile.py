"""Compile a CasADi Function to a shared library with the system C compiler, cached per user.

:func:`compile_function` generates the Function's C code (CasADi's own code
generator: self-contained C99 + libm), hashes it together with the compiler and its
flags, and builds ``<cache>/<name>_<hash>.so`` once; later calls (other tests,
benchmarks, processes) load the cached library.  The cache directory is
``$RIDE_OPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/ride_opt/casadi``, else
``~/.cache/ride_opt/casadi``.

When no compiler is found or the build fails, the Function is returned unchanged
(CasADi's virtual machine, same numbers, slower) with the reason; the reason is
printed once per process on stderr, never silently swallowed.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

__all__ = ["find_c_compiler", "cache_dir", "compile_function", "CompileResult", "CFLAGS"]

#: flags of the shared library (ISO C99: no FP contraction, so the numbers match the exported C)
CFLAGS = ("-O3", "-std=c99", "-fPIC", "-shared")
_REPORTED = set()


def find_c_compiler():
    """Path of the C compiler: ``$CC`` if set and found, else ``gcc``, else ``cc``; None if none."""
    for cand in (os.environ.get("CC"), "gcc", "cc"):
        if cand:
            path = shutil.which(cand)
            if path:
                return path
    return None


def cache_dir():
    """Per-user cache directory of compiled controllers (created on demand)."""
    root = os.environ.get("RIDE_OPT_CACHE_DIR")
    if root:
        d = Path(root)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        d = Path(base) / "ride_opt" / "casadi"
    d.mkdir(parents=True, exist_ok=True)
    return d


@dataclass
class CompileResult:
    """The Function to call and how it was obtained."""

    function: ca.Function
    compiled: bool
    note: str
    path: str = ""

    def to_dict(self):
        return {"compiled": self.compiled, "note": self.note, "path": self.path}


def _report_once(note):
    if note not in _REPORTED:
        _REPORTED.add(note)
        print(f"ride_opt: {note}", file=sys.stderr)


def _compiler_id(cc):
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30, check=False)
        return (out.stdout or out.stderr).splitlines()[0] if (out.stdout or out.stderr) else cc
    except (OSError, subprocess.SubprocessError):
        return cc


def compile_function(f, enabled=True):
    """Return :class:`CompileResult` with ``f`` compiled (cached) or, failing that, ``f`` itself.

    Parameters
    ----------
    f : casadi.Function
        Must be code-generatable (SX/MX with qrqp QPs are).
    enabled : bool
        False: return ``f`` uncompiled (note says so, nothing printed).
    """
    if not enabled:
        return CompileResult(f, False, "compilation disabled (CasADi virtual machine)")
    cc = find_c_compiler()
    if cc is None:
        note = "no C compiler found ($CC, gcc, cc): controllers run in the CasADi virtual machine"
        _report_once(note)
        return CompileResult(f, False, note)
    name = f.name()
    cg = ca.CodeGenerator(name + ".c", {"with_header": False})
    cg.add(f)
    src = cg.dump()
    key = hashlib.sha256("\n".join([src, _compiler_id(cc), " ".join(CFLAGS), ca.__version__]).encode()).hexdigest()
    d = cache_dir()
    so = d / f"{name}_{key[:20]}.so"
    if not so.is_file():
        with tempfile.TemporaryDirectory(dir=d) as tmp:
            c_file = Path(tmp) / (name + ".c")
            c_file.write_text(src)
            tmp_so = Path(tmp) / (name + ".so")
            proc = subprocess.run([cc, *CFLAGS, str(c_file), "-o", str(tmp_so), "-lm"], capture_output=True,
                                  text=True, check=False)
            if proc.returncode != 0:
                first = (proc.stderr or proc.stdout or "").strip().splitlines()[:1]
                note = (f"compiling {name} with {cc} failed ({first[0] if first else 'exit ' + str(proc.returncode)})"
                        ": controller runs in the CasADi virtual machine")
                _report_once(note)
                return CompileResult(f, False, note)
            os.replace(tmp_so, so)   # atomic: concurrent builders never see half a library
    return CompileResult(ca.external(name, str(so)), True, f"compiled with {os.path.basename(cc)} (cached)",
                         str(so))
