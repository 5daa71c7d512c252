"""Export any SQP/RTI or QP-iteration MPC preset as self-contained C (CasADi-generated code, C99 + libm).

:func:`write_export` writes to ``out_dir`` (:func:`ride_opt.bench.c_export.export_controller` records the
replay on an MPC benchmark problem and calls it):

``<fn>.c``, ``<fn>.h``
    CasADi's generated code of the whole control step
    (:func:`ride_opt.control.mpc.sqp_step.build_step_function`: precheck, Gauss-Newton
    SQP with the ``qrqp`` active-set QP, soft retry, safe law, warm start); nothing
    vendored, no library but libm.
``ride_mpc.h``, ``ride_mpc.c``
    The documented ``ride_mpc_step()`` API with static work memory.
``bench.c``
    Replay harness: reads ``replay.txt`` (a closed-loop input sequence recorded from
    the Python controller on a benchmark problem: state, preview, previous damping per
    step, and the Python controller's damping), calls ``ride_mpc_step`` per step and
    prints ``{"steps", "median_us", "p99_us", "max_us", "max_abs_diff_vs_python"}``
    with ``--json``.
``Makefile``, ``build.sh``
    Build with ``$CC`` (default ``cc``) and ``$CFLAGS`` (default ``-O2 -std=c99``, portable;
    measured: ``-O3`` and ``-march=native`` change the N = 10 replay median by < 10 %) ``... -lm``.

When a C compiler is found the harness is built (``build=True``); otherwise the files
are written and the result says why nothing was built.
"""

import json
import os
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ride_opt.errors import ParameterError
from ride_opt.runtime.casadi_compile import find_c_compiler, patch_qp_flags

if TYPE_CHECKING:
    from ride_opt.control.mpc.controller import SeatMPC

__all__ = ["write_export", "ExportResult", "exportable", "export_options", "TEMPLATES"]

#: the C templates (str.format fields) beside this module
TEMPLATES = Path(__file__).with_name("templates")
#: default flags of the export's build (portable: no -march); $CFLAGS replaces them (e.g. "-O3 -march=native")
_CFLAGS = "-O2 -std=c99"


def exportable() -> tuple:
    """Registry names that export: every MPC preset not solved by IPOPT."""
    from ride_opt.control.registry import controller_entry, controller_names

    return tuple(n for n in controller_names() if controller_entry(n).predictive
                 and controller_entry(n).options.get("solver") in ("sqp", "qp"))


def export_options(name: str) -> dict:
    """Overrides that compile preset ``name``'s step into one Function.

    A QP-iteration preset (OSQP / DAQP, which CasADi cannot generate code for) exports as the same problem
    and iteration budget on the compiled Gauss-Newton SQP with ``qrqp`` (``max_iter`` QPs, real-time
    iteration at 1); ``None`` unsets the options the SQP does not take.
    """
    from ride_opt.control.registry import controller_entry

    if name not in exportable():
        raise ParameterError("variant", name, "an MPC preset solved by SQP or QP iterations: " + ", ".join(exportable()))
    if controller_entry(name).options.get("solver") != "qp":
        return {}
    n = controller_entry(name).options.get("max_iter", 1)
    return {"solver": "sqp", "qp": "qrqp", "max_iter": n, "rti": n == 1, "hessian_reg": None, "osqp_settings": None}


@dataclass
class ExportResult:
    """What :func:`export_controller` wrote and built."""

    out_dir: str
    variant: str
    horizon: int
    files: list
    replay_steps: int
    built: bool
    build_note: str
    problem: str = ""
    python: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"out_dir": self.out_dir, "variant": self.variant, "horizon": self.horizon, "files": self.files,
                "replay_steps": self.replay_steps, "built": self.built, "build_note": self.build_note,
                "problem": self.problem, "python": self.python}


def _template(name: str, **fields) -> str:
    text = (TEMPLATES / name).read_text()
    return text.format(**fields) if fields else text


def write_export(ctl: "SeatMPC", replay: np.ndarray, out_dir: str | os.PathLike[str], variant: str, build: bool = True, problem: str = "",
                 preview_source: str = "") -> ExportResult:
    """Write (and build) the C export of controller ``ctl`` (a compiled-step :class:`SeatMPC`) into ``out_dir``.

    Parameters
    ----------
    ctl : SeatMPC
        Built with :func:`export_options` of its preset, after the closed-loop run that recorded ``replay``.
    replay : ndarray
        ``(steps, 2 + N + 2)`` rows: stroke, stroke rate, preview, previous damping, Python's damping.
    out_dir : path
    variant : str
        Preset name (written into the header).
    build : bool
        Compile the harness when a C compiler is found.

    Returns
    -------
    ExportResult
    """
    f = ctl.solver.step_function_uncompiled
    fn = f.name()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cg = ca.CodeGenerator(fn, {"with_header": True})
    cg.add(f)
    cg.generate(str(out) + "/")
    c_src = out / f"{fn}.c"      # QP calls: the step checks their results itself (ride_opt.runtime.casadi_compile notes)
    c_src.write_text(patch_qp_flags(c_src.read_text())[0])
    lim = ctl.limits
    (out / "ride_mpc.h").write_text(_template("ride_mpc.h.in", variant=variant, N=ctl.horizon, dt=ctl.dt,
                                              z_lim=ctl.z_lim, c_min=lim.c_min, c_max=lim.c_max,
                                              c_pas=float(lim.c_passive), n_mem=ctl.solver.layout.n_mem))
    (out / "ride_mpc.c").write_text(_template("ride_mpc.c.in", fn=fn, sz_arg=f.sz_arg(), sz_res=f.sz_res(),
                                              sz_iw=f.sz_iw(), sz_w=f.sz_w()))
    (out / "bench.c").write_text(_template("bench.c"))
    (out / "Makefile").write_text(_template("Makefile.in", fn=fn, cflags=_CFLAGS))
    sh = out / "build.sh"
    sh.write_text(_template("build.sh.in", fn=fn, cflags=_CFLAGS))
    sh.chmod(0o755)
    with open(out / "replay.txt", "w") as fh:
        fh.write(f"{replay.shape[0]} {ctl.horizon}\n")
        for row in replay:
            fh.write(" ".join(float(v).hex() for v in row) + "\n")
    files = sorted(p.name for p in out.iterdir())
    d = ctl.diagnostics()
    py = {"median_us": 1e3 * d["solve_median_ms"], "p99_us": 1e3 * d["solve_p99_ms"], "statuses": d["statuses"],
          "fallbacks": d["fallbacks"], "safe_law": d["safe_law"], "compiled": d["compiled"],
          "preview_source": preview_source, "options": ctl.options()}
    built, note = False, "build not requested"
    if build:
        cc = find_c_compiler()
        if cc is None:
            note = "no C compiler found ($CC, gcc, cc): sources written, nothing built"
        else:
            flags = (os.environ.get("CFLAGS") or _CFLAGS).split()
            proc = subprocess.run([cc, *flags, "-o", str(out / "bench"), str(out / "bench.c"),
                                   str(out / "ride_mpc.c"), str(out / f"{fn}.c"), "-lm"], capture_output=True,
                                  text=True, check=False)
            if proc.returncode != 0:
                note = f"build with {cc} failed: {(proc.stderr or proc.stdout).strip()[:500]}"
            else:
                built, note = True, f"built {out / 'bench'} with {cc} {' '.join(flags)}"
    return ExportResult(out_dir=str(out), variant=variant, horizon=ctl.horizon, files=files,
                        replay_steps=int(replay.shape[0]), built=built, build_note=note, problem=problem,
                        python=json.loads(json.dumps(py)))
