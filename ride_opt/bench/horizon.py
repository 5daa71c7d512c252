"""MPC horizon sweep: comfort, stroke and solve time against the prediction/preview horizon N.

A horizon-sweep file (``problems/mpc/horizon_sweep.toml``, ``kind = "horizon_sweep"``) names
the horizons, roads (road + speed), seeds, durations, the MPC variants and the non-preview
baselines.  For every road and seed the seat-mount acceleration is recorded once
(:func:`ride_opt.mpc_bench.base_acceleration`: a passive 15-d.o.f. run, thesis §5.9) and every
variant at every horizon, and every baseline, runs in closed loop with the nonlinear 1-d.o.f.
seat on it (:func:`ride_opt.mpc_bench.run_problem`).  Rows are the ``results`` rows of
``mpc-bench`` (:class:`ride_opt.mpc_bench.BenchRow`; baselines have ``horizon = 0``);
:func:`summarize_horizons` averages them over seeds and :func:`plot_horizon_sweep` draws
comfort and per-step time against N.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_opt import validation as val
from ride_opt.errors import ParameterError, ProblemFileError

if TYPE_CHECKING:
    from ride_opt.bench.mpc_suite import BenchResult, BenchRow, MPCProblem

__all__ = ["HorizonSweep", "load_horizon_sweep", "is_horizon_sweep", "run_horizon_sweep", "summarize_horizons",
           "plot_horizon_sweep", "format_summary"]

_FIELDS = ("kind", "name", "description", "horizons", "seeds", "duration_s", "quick_duration_s", "dt", "z_lim_m",
           "c_min", "c_max", "c_passive", "preview_source", "mpc_variants", "baselines", "roads")


@dataclass(frozen=True)
class HorizonSweep:
    """A validated horizon sweep (see module notes)."""

    name: str
    horizons: tuple
    seeds: tuple
    roads: tuple            # ((road, speed_mph), ...)
    mpc_variants: tuple
    baselines: tuple
    duration_s: float = 30.0
    quick_duration_s: float = 5.0
    dt: float = 0.01
    z_lim_m: float = 0.07
    c_min: float = 73.0
    c_max: float = 1460.0
    c_passive: float = 730.0
    preview_source: str = "truck"
    description: str = ""
    path: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def problem(self, road: str, speed_mph: float, seed: int, horizon: int, variants: tuple[Any, ...]) -> MPCProblem:
        """The :class:`ride_opt.mpc_bench.MPCProblem` of one road, seed and horizon."""
        from ride_opt.bench.mpc_suite import MPCProblem

        return MPCProblem(name=f"{self.name}/{road}_{speed_mph:g}mph/seed{seed}", road=road, speed_mph=speed_mph,
                          duration_s=self.duration_s, quick_duration_s=self.quick_duration_s, seed=seed,
                          horizon=horizon, dt=self.dt, z_lim_m=self.z_lim_m, c_min=self.c_min, c_max=self.c_max,
                          c_passive=self.c_passive, preview_source=self.preview_source, variants=tuple(variants))


def is_horizon_sweep(path: Path) -> bool:
    """True if the TOML file at ``path`` declares ``kind = "horizon_sweep"``."""
    from ride_opt.params import read_toml

    try:
        return read_toml(path, "MPC problem file").get("kind") == "horizon_sweep"
    except ProblemFileError:
        return False


def _int_list(field, values, lo):
    if not isinstance(values, list) or not values:
        raise ParameterError(field, values, f"a non-empty list of integers >= {lo}")
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ParameterError(field, values, f"a non-empty list of integers >= {lo}")
    if len(set(values)) != len(values):
        raise ParameterError(field, values, "a list without repetitions")
    return tuple(values)


def load_horizon_sweep(path: Path) -> HorizonSweep:
    """Read and validate a horizon-sweep file.

    Raises
    ------
    ProblemFileError
        Missing file, invalid TOML, unknown keys, wrong ``kind``.
    ParameterError
        A value outside its allowed range (names the field, the value and what is allowed).
    """
    from ride_opt.bench.controller_timing import is_mpc
    from ride_opt.bench.mpc_suite import ROADS
    from ride_opt.control import available_controllers
    from ride_opt.params import read_toml

    path = Path(path)
    d = read_toml(path, "horizon-sweep file")
    unknown = sorted(set(d) - set(_FIELDS))
    if unknown:
        raise ProblemFileError(f"{path}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(_FIELDS)}")
    if d.get("kind") != "horizon_sweep":
        raise ProblemFileError(f"{path}: kind = {d.get('kind')!r}; a horizon sweep needs kind = \"horizon_sweep\"")
    for key in ("horizons", "seeds", "roads", "mpc_variants"):
        if key not in d:
            raise ProblemFileError(f"{path}: missing required key {key}")
    roads = d["roads"]
    if not isinstance(roads, list) or not roads or not all(isinstance(r, dict) for r in roads):
        raise ParameterError("roads", roads, "a list of [[roads]] tables with road and speed_mph")
    road_list = []
    for i, r in enumerate(roads):
        if set(r) != {"road", "speed_mph"}:
            raise ParameterError(f"roads[{i}]", r, "a table with exactly road and speed_mph")
        road_list.append((val.one_of(f"roads[{i}].road", r["road"], tuple(ROADS)),
                          val.positive(f"roads[{i}].speed_mph", r["speed_mph"], "mph")))
    installed = tuple(available_controllers())
    mpcs = d["mpc_variants"]
    if not isinstance(mpcs, list) or not mpcs:
        raise ParameterError("mpc_variants", mpcs, "a non-empty list of MPC controller names")
    for v in mpcs:
        val.one_of("mpc_variants", v, installed)
        if not is_mpc(v):
            raise ParameterError("mpc_variants", v, "a preview (MPC) controller; list others under baselines")
    base = d.get("baselines", ["passive"])
    for v in base:
        val.one_of("baselines", v, installed)
    kw = {k: d[k] for k in ("duration_s", "quick_duration_s", "dt", "z_lim_m", "c_min", "c_max", "c_passive",
                            "preview_source", "description") if k in d}
    sweep = HorizonSweep(name=d.get("name", path.stem), horizons=_int_list("horizons", d["horizons"], 1),
                         seeds=_int_list("seeds", d["seeds"], 0), roads=tuple(road_list), mpc_variants=tuple(mpcs),
                         baselines=tuple(base), path=str(path), **kw)
    # validate the shared numeric fields through MPCProblem once
    try:
        sweep.problem(road_list[0][0], road_list[0][1], sweep.seeds[0], sweep.horizons[0], sweep.mpc_variants)
    except ParameterError as exc:
        raise ParameterError(f"{path.name}: {exc.field}", exc.value, exc.allowed) from None
    return sweep


def run_horizon_sweep(sweep: HorizonSweep, quick: bool = False, progress: Any | None = None) -> BenchResult:
    """Run a :class:`HorizonSweep`; return a :class:`ride_opt.mpc_bench.BenchResult`.

    ``quick`` uses ``quick_duration_s``.  Baselines run once per road and seed (``horizon = 0``),
    MPC variants once per road, seed and horizon; ``change_vs_passive_pct`` / ``change_vs_skyhook_pct`` are
    against the baselines on the same road and seed.
    """
    from ride_opt.bench.mpc_suite import BenchResult, base_acceleration, run_problem

    rows = []
    cache: dict[Any, Any] = {}
    for road, speed in sweep.roads:
        for seed in sweep.seeds:
            first = sweep.problem(road, speed, seed, sweep.horizons[0], sweep.mpc_variants)
            duration = first.quick_duration_s if quick else first.duration_s
            base = base_acceleration(first, duration)
            group = run_problem(sweep.problem(road, speed, seed, sweep.horizons[0], sweep.baselines), quick=quick,
                                base=base, cache=cache)
            for N in sweep.horizons:
                group += run_problem(sweep.problem(road, speed, seed, N, sweep.mpc_variants), quick=quick, base=base,
                                     cache=cache)
                if progress:
                    progress(f"{road} seed {seed} N = {N} done")
            ref = {r.variant: r.vertical_g for r in group if r.horizon == 0}
            for r in group:
                r.change_vs_passive_pct = _pct(ref.get("passive"), r.vertical_g)
                r.change_vs_skyhook_pct = _pct(ref.get("skyhook"), r.vertical_g)
            rows += group
    notes = [f"horizon sweep {sweep.name}: N = {list(sweep.horizons)}, seeds {list(sweep.seeds)}, "
             f"{'quick ' if quick else ''}{sweep.quick_duration_s if quick else sweep.duration_s:g} s per run",
             "baselines (no preview) have horizon 0 and run once per road and seed",
             "controllers are built once per variant and horizon and reused (reset) on every road and seed; "
             "wall_s of a reused controller excludes its build",
             "total_g = vertical_g: the 1-d.o.f. seat setting has only the vertical axis"]
    if rows:
        notes.append(f"preview source: {sorted({r.preview_source_used for r in rows})}")
    return BenchResult(rows=rows, notes=notes)


def _pct(ref, x):
    """Change % = 100 (x - ref) / ref: negative = better (less weighted acceleration than ``ref``)."""
    return None if not ref else 100.0 * (x - ref) / ref


def _road_of(problem_name):
    return problem_name.split("/")[1] if "/" in problem_name else problem_name


def summarize_horizons(rows: Sequence[BenchRow]) -> list[Any]:
    """Mean over seeds per (road, variant, horizon).

    Returns
    -------
    list of dict
        ``road, variant, horizon, seeds, vertical_g_mean, total_g_mean, change_vs_passive_pct_mean,
        max_stroke_m (max over seeds), bump_stop_contacts (sum), median_solve_ms (median of the
        per-run medians), p99_solve_ms (max of the per-run p99), soft, safe_law, max_iter``.
    """
    groups: dict[Any, Any] = {}
    for r in rows:
        groups.setdefault((_road_of(r.problem), r.variant, r.horizon), []).append(r)
    out = []
    for (road, variant, N), rs in groups.items():
        med = [r.median_solve_ms for r in rs if r.median_solve_ms is not None]
        p99 = [r.p99_solve_ms for r in rs if r.p99_solve_ms is not None]
        pct = [r.change_vs_passive_pct for r in rs if r.change_vs_passive_pct is not None]
        acc = [r.accounting for r in rs if getattr(r, "accounting", None)]
        out.append({"road": road, "variant": variant, "horizon": N, "seeds": len(rs),
                    "vertical_g_mean": float(np.mean([r.vertical_g for r in rs])),
                    "total_g_mean": float(np.mean([r.total_g for r in rs])),
                    "change_vs_passive_pct_mean": float(np.mean(pct)) if pct else None,
                    "max_stroke_m": float(max(r.max_stroke_m for r in rs)),
                    "bump_stop_contacts": int(sum(r.bump_stop_contacts for r in rs)),
                    "median_solve_ms": float(np.median(med)) if med else None,
                    "p99_solve_ms": float(max(p99)) if p99 else None,
                    "soft": sum(a["soft"] for a in acc) if acc else None,
                    "safe_law": sum(a["safe_law"] for a in acc) if acc else None,
                    "max_iter": sum(a["max_iter"] for a in acc) if acc else None})
    return out


def format_summary(summary: Sequence[Mapping[str, Any]]) -> str:
    """Plain-text table of :func:`summarize_horizons`."""
    def f(x: float | None, fmt: str) -> str:
        return "" if x is None else format(x, fmt)
    head = (f"{'road':20s} {'variant':22s} {'N':>4s} {'seeds':>5s} {'vert g':>7s} {'chg%pa':>6s} {'max z cm':>8s} "
            f"{'stops':>5s} {'med ms':>7s} {'p99 ms':>7s} {'soft':>5s} {'safe':>4s} {'maxit':>5s}")
    lines = [head, "-" * len(head)]
    lines_note = "note: chg%pa = change % of vertical g vs passive = 100 (variant - passive) / passive, negative = better"
    for s in sorted(summary, key=lambda s: (s["road"], s["horizon"] > 0, s["variant"], s["horizon"])):
        lines.append(f"{s['road']:20s} {s['variant']:22s} {s['horizon']:4d} {s['seeds']:5d} {s['vertical_g_mean']:7.4f} "
                     f"{f(s['change_vs_passive_pct_mean'], '+6.1f'):>6s} {100 * s['max_stroke_m']:8.2f} "
                     f"{s['bump_stop_contacts']:5d} {f(s['median_solve_ms'], '7.3f'):>7s} "
                     f"{f(s['p99_solve_ms'], '7.2f'):>7s} {f(s['soft'], 'd'):>5s} {f(s['safe_law'], 'd'):>4s} "
                     f"{f(s['max_iter'], 'd'):>5s}")
    return "\n".join(lines + [lines_note])


def plot_horizon_sweep(summary: Sequence[Any], path: Path) -> Path:
    """Figure: weighted vertical RMS (left) and median / p99 solve time (right) against N, one row per road.

    Baselines (no preview) are drawn as horizontal lines.  Returns the path written.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    roads = sorted({s["road"] for s in summary})
    fig, axes = plt.subplots(len(roads), 2, figsize=(11, 3.6 * len(roads)), squeeze=False)
    for i, road in enumerate(roads):
        ax_c, ax_t = axes[i]
        rs = [s for s in summary if s["road"] == road]
        mpcs = sorted({s["variant"] for s in rs if s["horizon"] > 0})
        for j, v in enumerate(mpcs):
            pts = sorted((s for s in rs if s["variant"] == v), key=lambda s: s["horizon"])
            Ns = [s["horizon"] for s in pts]
            col = f"C{j}"
            ax_c.plot(Ns, [s["vertical_g_mean"] for s in pts], "o-", color=col, label=v)
            bad = [s for s in pts if s["bump_stop_contacts"] > 0]
            if bad:
                ax_c.plot([s["horizon"] for s in bad], [s["vertical_g_mean"] for s in bad], "x", color="k", ms=9)
            if any(s["median_solve_ms"] is not None for s in pts):
                ax_t.plot(Ns, [s["median_solve_ms"] for s in pts], "o-", color=col, label=f"{v} median")
                ax_t.plot(Ns, [s["p99_solve_ms"] for s in pts], "s--", color=col, alpha=0.6, label=f"{v} p99")
        for k, s in enumerate(sorted((s for s in rs if s["horizon"] == 0), key=lambda s: s["variant"])):
            ax_c.axhline(s["vertical_g_mean"], color=f"C{len(mpcs) + k}", ls=":", label=f"{s['variant']} (no preview)")
        ax_c.set_xscale("log")
        ax_c.set_xlabel("horizon N (steps of 0.01 s)")
        ax_c.set_ylabel("weighted vertical RMS, g")
        ax_c.set_title(f"{road}: comfort (x = bump-stop contacts)")
        ax_c.legend(fontsize=7)
        ax_t.set_xscale("log")
        ax_t.set_yscale("log")
        ax_t.axhline(10.0, color="r", ls=":", label="10 ms step")
        ax_t.set_xlabel("horizon N")
        ax_t.set_ylabel("solve time per step, ms")
        ax_t.set_title(f"{road}: solve time (1-d.o.f. loop)")
        ax_t.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
