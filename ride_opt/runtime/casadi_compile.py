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

QP failure flags (:func:`generate_source`): CasADi's generated code returns from the
whole Function as soon as a called Function returns nonzero, and the generated
``qrqp`` returns nonzero whenever the active-set QP stops unsolved -- even with
``error_on_fail = False``, which only affects the virtual machine.  The control step
checks every QP result itself (its bounds, then a cold / row-scaled retry, the soft
problem, the safe law), so that early return would skip all of it and leave the
outputs unwritten (stale from the previous call).  :func:`generate_source` therefore
drops the flag test on the calls of the QP solvers only (one textual edit of the
generated call statements, checked); every other call keeps it.  The compiled
Function then computes exactly what the virtual machine computes.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca

__all__ = ["find_c_compiler", "cache_dir", "compile_function", "CompileResult", "CFLAGS", "generate_source",
           "patch_qp_flags"]

#: flags of the shared library (ISO C99: no FP contraction, so the numbers match the exported C)
CFLAGS = ("-O2", "-std=c99", "-fPIC", "-shared")
_REPORTED: set[Any] = set()


def find_c_compiler() -> str | None:
    """Path of the C compiler: ``$CC`` if set and found, else ``gcc``, else ``cc``; None if none."""
    for cand in (os.environ.get("CC"), "gcc", "cc"):
        if cand:
            path = shutil.which(cand)
            if path:
                return path
    return None


def cache_dir() -> Path:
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

    def to_dict(self) -> dict:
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


_CALL = re.compile(r"if \((casadi_f\d+)\(([^()]*)\)\) return 1;")
_FN_DEF = re.compile(r"^static int (casadi_f\d+)\(", re.M)


def patch_qp_flags(src: str) -> tuple:
    """Drop the early return on the calls of the generated QP solvers (module notes).

    A generated function is a QP solver when its body runs ``casadi_qrqp_reset``.
    Returns ``(patched source, number of call sites changed)``; raises RuntimeError
    when the source has QP solvers but no call of them was found (a changed CasADi
    code generator: better to fail than to compile the early return).
    """
    starts = [(m.start(), m.group(1)) for m in _FN_DEF.finditer(src)]
    qp_fns = set()
    for i, (pos, fname) in enumerate(starts):
        end = starts[i + 1][0] if i + 1 < len(starts) else len(src)
        if "casadi_qrqp_reset(" in src[pos:end]:
            qp_fns.add(fname)
    count = 0

    def repl(m: re.Match[str]) -> str:
        nonlocal count
        if m.group(1) in qp_fns:
            count += 1
            return f"{m.group(1)}({m.group(2)});  /* QP flag: result checked by the caller */"
        return m.group(0)

    out = _CALL.sub(repl, src)
    if qp_fns and count == 0:
        raise RuntimeError("generated code has QP solvers " + ", ".join(sorted(qp_fns)) +
                           " but no call site matched: CasADi code generator changed")
    return out, count


def generate_source(f: ca.Function, with_header: bool = False) -> str:
    """C source of ``f`` (CasADi code generator) with :func:`patch_qp_flags` applied."""
    cg = ca.CodeGenerator(f.name() + ".c", {"with_header": with_header})
    cg.add(f)
    return patch_qp_flags(cg.dump())[0]


def compile_function(f: ca.Function, enabled: bool = True) -> "CompileResult":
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
    src = generate_source(f)
    key = hashlib.sha256("\n".join([src, _compiler_id(cc), " ".join(CFLAGS), ca.__version__]).encode()).hexdigest()  # type: ignore[attr-defined]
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
