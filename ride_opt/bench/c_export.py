"""Export a fast MPC controller as self-contained C (CasADi-generated code, C99 + libm).

:func:`export_controller` writes to ``out_dir``:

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

import casadi as ca
import numpy as np

from ride_opt.control.mpc.sqp_compile import find_c_compiler, patch_qp_flags
from ride_opt.errors import ParameterError

__all__ = ["export_controller", "ExportResult", "EXPORTABLE", "record_replay"]

#: registry names that can be exported
EXPORTABLE = ("nmpc_sqp", "weighted_nmpc_sqp", "nmpc_rti", "weighted_nmpc_rti")
#: default flags of the export's build (portable: no -march); $CFLAGS replaces them (e.g. "-O3 -march=native")
_CFLAGS = "-O2 -std=c99"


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

    def to_dict(self):
        return {"out_dir": self.out_dir, "variant": self.variant, "horizon": self.horizon, "files": self.files,
                "replay_steps": self.replay_steps, "built": self.built, "build_note": self.build_note,
                "problem": self.problem, "python": self.python}


def record_replay(ctl, base_accel, dt, seat):
    """Run ``ctl`` in closed loop on the seat and record its inputs and outputs per step.

    Returns an array ``(steps, 2 + N + 2)``: stroke, stroke rate, ``w_0..w_{N-1}``,
    previous damping, and the damping the Python controller returned.
    """
    from ride_opt.analysis.seat_loop import simulate_seat

    rows = []
    call = ctl._call

    def recording(stroke, stroke_rate, preview, c_prev):
        c0 = call(stroke, stroke_rate, preview, c_prev)
        rows.append(np.concatenate([[stroke, stroke_rate], ctl._w, [c_prev, c0]]))
        return c0

    ctl._call = recording
    try:
        simulate_seat(ctl, base_accel, dt, seat=seat)
    finally:
        del ctl._call
    return np.array(rows)


_HEADER = """/* ride_mpc.h -- semi-active seat-damper NMPC, exported by ride_opt (ride-opt export-controller).
 *
 * Variant {variant}, horizon N = {N}, control step dt = {dt} s, stroke bound z_lim = {z_lim} m,
 * damping range [{c_min}, {c_max}] N s/m, passive {c_pas} N s/m.
 *
 * One call per control step:
 *
 *   ride_mpc_state s;  ride_mpc_init(&s);            once, before the first step
 *   ride_mpc_step(&s, x0, preview, &c, info, traj);  every dt
 *
 *   x0[2]        stroke z = z_seat - z_base (m) and stroke rate (m/s), measured now
 *   preview[N]   base (seat-mount) acceleration at this and the next N-1 steps, m/s^2
 *   c            OUT: damping coefficient to apply over the next dt, N s/m, in [c_min, c_max]
 *   info[8]      OUT (may be NULL): status of the hard SQP (0 solved, 1 acceptable, 2 max-iter,
 *                3 infeasible, 4 inaccurate, -1 not run), status of the soft (L1 slack) retry,
 *                precheck-infeasible flag, soft-used flag, safe-law flag, SQP iterations hard,
 *                soft, optimal cost
 *   traj[3N]     OUT (may be NULL): planned damping c_0..c_{{N-1}}, predicted stroke z_1..z_N,
 *                predicted stroke rate v_1..v_N
 *
 * The state s holds the warm start, the W_k filter state (weighted variant) and the damping
 * applied at the previous step (s.c_prev, used by the rate penalty); ride_mpc_step_ex() takes
 * that previous damping explicitly instead.  Returns the generated code's flag (0; the inner QP
 * solvers' failure flags are not propagated: the step checks every QP result itself and retries it,
 * falls back to the soft problem or the safe law, as info[] says); c is always set.  Static work
 * memory: one controller per program, not re-entrant; no dynamic memory.
 */
#ifndef RIDE_MPC_H
#define RIDE_MPC_H

#define RIDE_MPC_N {N}
#define RIDE_MPC_NMEM {n_mem}
#define RIDE_MPC_C_PASSIVE {c_pas!r}

typedef struct {{
    double mem[RIDE_MPC_NMEM];
    double c_prev;
}} ride_mpc_state;

void ride_mpc_init(ride_mpc_state *s);
int ride_mpc_step(ride_mpc_state *s, const double x0[2], const double preview[RIDE_MPC_N], double *c,
                  double info[8], double traj[3 * RIDE_MPC_N]);
int ride_mpc_step_ex(ride_mpc_state *s, const double x0[2], const double preview[RIDE_MPC_N], double c_prev,
                     double *c, double info[8], double traj[3 * RIDE_MPC_N]);

#endif
"""

_WRAPPER = """/* ride_mpc.c -- step() API over the CasADi-generated {fn}() (see ride_mpc.h). */
#include <string.h>
#include "ride_mpc.h"
#include "{fn}.h"

static const casadi_real *arg_[{sz_arg}];
static casadi_real *res_[{sz_res}];
static casadi_int iw_[{sz_iw} + 1];
static casadi_real w_[{sz_w} + 1];
static double mem_next_[RIDE_MPC_NMEM];

void ride_mpc_init(ride_mpc_state *s) {{
    memset(s->mem, 0, sizeof(s->mem));
    s->c_prev = RIDE_MPC_C_PASSIVE;
}}

int ride_mpc_step_ex(ride_mpc_state *s, const double x0[2], const double preview[RIDE_MPC_N], double c_prev,
                     double *c, double info[8], double traj[3 * RIDE_MPC_N]) {{
    static double info_tmp[8], traj_tmp[3 * RIDE_MPC_N];
    int flag, mem;
    arg_[0] = x0;
    arg_[1] = preview;
    arg_[2] = &c_prev;
    arg_[3] = s->mem;
    res_[0] = c;
    res_[1] = info ? info : info_tmp;
    res_[2] = traj ? traj : traj_tmp;
    res_[3] = mem_next_;
    mem = {fn}_checkout();
    flag = {fn}(arg_, res_, iw_, w_, mem);
    {fn}_release(mem);
    memcpy(s->mem, mem_next_, sizeof(mem_next_));
    s->c_prev = *c;
    return flag;
}}

int ride_mpc_step(ride_mpc_state *s, const double x0[2], const double preview[RIDE_MPC_N], double *c,
                  double info[8], double traj[3 * RIDE_MPC_N]) {{
    return ride_mpc_step_ex(s, x0, preview, s->c_prev, c, info, traj);
}}
"""

_BENCH = r"""/* bench.c -- replay a closed-loop input sequence recorded from the Python controller (replay.txt)
 * through ride_mpc_step_ex() and compare the damping with the Python controller's.
 * usage: ./bench [--json] [--repeat R] [replay.txt]
 * replay.txt: "steps N" then per step: stroke, stroke rate, N preview samples, previous damping,
 * Python damping (C99 hex floats, exact). Timing: per step, the fastest of R replays. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "ride_mpc.h"

static double now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    const char *path = "replay.txt";
    int json = 0, repeat = 5, i, k, r, steps, n;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--json")) json = 1;
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = atoi(argv[++i]);
        else path = argv[i];
    }
    if (repeat < 1) repeat = 1;
    FILE *fp = fopen(path, "r");
    if (!fp) {   /* default: replay.txt next to the executable */
        static char buf[4096];
        const char *slash = strrchr(argv[0], '/');
        if (slash && (size_t)(slash - argv[0]) < sizeof(buf) - 16) {
            memcpy(buf, argv[0], slash - argv[0] + 1);
            strcpy(buf + (slash - argv[0] + 1), "replay.txt");
            fp = fopen(buf, "r");
        }
    }
    if (!fp) { fprintf(stderr, "bench: cannot open %s\n", path); return 2; }
    if (fscanf(fp, "%d %d", &steps, &n) != 2 || n != RIDE_MPC_N || steps < 1) {
        fprintf(stderr, "bench: bad header in %s (need \"steps %d\")\n", path, RIDE_MPC_N); return 2;
    }
    int width = 2 + RIDE_MPC_N + 2;
    double *rec = malloc(sizeof(double) * (size_t)steps * width), *t = malloc(sizeof(double) * steps);
    if (!rec || !t) return 2;
    for (k = 0; k < steps * width; ++k)
        if (fscanf(fp, "%la", &rec[k]) != 1) { fprintf(stderr, "bench: short file %s\n", path); return 2; }
    fclose(fp);
    double maxdiff = 0.0;
    int errors = 0, flagged = 0;   /* flagged: nonzero return of the step (not expected) */
    for (k = 0; k < steps; ++k) t[k] = 1e300;
    for (r = 0; r < repeat; ++r) {
        ride_mpc_state s;
        ride_mpc_init(&s);
        for (k = 0; k < steps; ++k) {
            const double *row = rec + (size_t)k * width;
            double c, t0 = now_us();
            if (ride_mpc_step_ex(&s, row, row + 2, row[2 + RIDE_MPC_N], &c, NULL, NULL)) ++flagged;
            if (!isfinite(c)) ++errors;
            double dt = now_us() - t0;
            if (dt < t[k]) t[k] = dt;
            double d = fabs(c - row[3 + RIDE_MPC_N]);
            if (!(d <= maxdiff)) maxdiff = d;   /* NaN propagates */
        }
    }
    double *sorted = malloc(sizeof(double) * steps);
    memcpy(sorted, t, sizeof(double) * steps);
    qsort(sorted, steps, sizeof(double), cmp);
    double med = steps % 2 ? sorted[steps / 2] : 0.5 * (sorted[steps / 2 - 1] + sorted[steps / 2]);
    int i99 = (int)ceil(0.99 * steps) - 1;
    if (i99 < 0) i99 = 0;
    if (json)
        printf("{\"steps\": %d, \"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, "
               "\"max_abs_diff_vs_python\": %.6e, \"non_finite\": %d, \"qp_retry_flags\": %d, \"repeat\": %d, "
               "\"horizon\": %d}\n", steps, med, sorted[i99], sorted[steps - 1], maxdiff, errors, flagged, repeat,
               RIDE_MPC_N);
    else
        printf("steps %d  median %.2f us  p99 %.2f us  max %.2f us  max |c - c_python| %.3e N s/m  errors %d\n",
               steps, med, sorted[i99], sorted[steps - 1], maxdiff, errors);
    free(rec); free(t); free(sorted);
    return errors ? 1 : 0;
}
"""

_MAKEFILE = """# Build the exported controller and its replay harness (C99 + libm).
CC ?= cc
CFLAGS ?= {cflags}
bench: bench.c ride_mpc.c {fn}.c ride_mpc.h {fn}.h
\t$(CC) $(CFLAGS) -o bench bench.c ride_mpc.c {fn}.c -lm
clean:
\trm -f bench
.PHONY: clean
"""

_BUILD_SH = """#!/bin/sh
# Build the exported controller and its replay harness (C99 + libm).
set -e
cd "$(dirname "$0")"
${{CC:-cc}} ${{CFLAGS:-{cflags}}} -o bench bench.c ride_mpc.c {fn}.c -lm
"""


def export_controller(variant, horizon, out_dir, problem=None, build=True, duration_s=None):
    """Write (and build) the C export of ``variant`` at ``horizon`` into ``out_dir``.

    Parameters
    ----------
    variant : str
        One of :data:`EXPORTABLE`.
    horizon : int
    out_dir : path
    problem : path, optional
        MPC benchmark problem (``problems/mpc/*.toml``) for the seat, damper range,
        stroke bound, dt and the replayed road; default ``gravel_40mph_n10.toml``.
    build : bool
        Compile the harness when a C compiler is found.
    duration_s : float, optional
        Length of the recorded closed-loop run (default: the problem's ``quick_duration_s``).

    Returns
    -------
    ExportResult
    """
    from ride_opt.control.registry import build_controller
    from ride_opt.bench.mpc_suite import base_acceleration, default_problem_paths, load_problem
    from ride_opt.models.seat import SeatParameters

    if variant not in EXPORTABLE:
        raise ParameterError("variant", variant, "one of " + ", ".join(EXPORTABLE))
    if problem is None:
        paths = [p for p in default_problem_paths() if p.name == "gravel_40mph_n10.toml"]
        problem = paths[0] if paths else default_problem_paths()[0]
    prob = load_problem(problem)
    seat = SeatParameters(c_min=prob.c_min, c_max=prob.c_max, c_passive=prob.c_passive)
    ctl = build_controller(variant, horizon=horizon, dt=prob.dt, z_lim=prob.z_lim_m, seat=seat, limits=prob.limits)
    w, source = base_acceleration(prob, duration_s or prob.quick_duration_s)
    rec = record_replay(ctl, w, prob.dt, seat)
    f = ctl.step_function_uncompiled
    fn = f.name()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cg = ca.CodeGenerator(fn, {"with_header": True})
    cg.add(f)
    cg.generate(str(out) + "/")
    c_src = out / f"{fn}.c"      # QP calls: the step checks their results itself (sqp_compile notes)
    c_src.write_text(patch_qp_flags(c_src.read_text())[0])
    lim = ctl.limits
    (out / "ride_mpc.h").write_text(_HEADER.format(variant=variant, N=ctl.horizon, dt=ctl.dt, z_lim=ctl.z_lim,
                                                   c_min=lim.c_min, c_max=lim.c_max, c_pas=float(lim.c_passive),
                                                   n_mem=ctl.layout.n_mem))
    (out / "ride_mpc.c").write_text(_WRAPPER.format(fn=fn, sz_arg=f.sz_arg(), sz_res=f.sz_res(), sz_iw=f.sz_iw(),
                                                    sz_w=f.sz_w()))
    (out / "bench.c").write_text(_BENCH)
    (out / "Makefile").write_text(_MAKEFILE.format(fn=fn, cflags=_CFLAGS))
    sh = out / "build.sh"
    sh.write_text(_BUILD_SH.format(fn=fn, cflags=_CFLAGS))
    sh.chmod(0o755)
    with open(out / "replay.txt", "w") as fh:
        fh.write(f"{rec.shape[0]} {ctl.horizon}\n")
        for row in rec:
            fh.write(" ".join(float(v).hex() for v in row) + "\n")
    files = sorted(p.name for p in out.iterdir())
    d = ctl.diagnostics()
    py = {"median_us": 1e3 * d["solve_median_ms"], "p99_us": 1e3 * d["solve_p99_ms"], "statuses": d["statuses"],
          "fallbacks": d["fallbacks"], "safe_law": d["safe_law"], "compiled": d["compiled"],
          "preview_source": source}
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
                        replay_steps=int(rec.shape[0]), built=built, build_note=note, problem=str(problem),
                        python=json.loads(json.dumps(py)))
