"""Preview study: how much of the oracle MPC's gain over passive a preview a truck can have keeps.

A thin layer over two sweeps of :mod:`ride_opt.sweep` (``problems/sweeps/preview_smooth.toml``,
``preview_gravel.toml``): preview sources (oracle, road_sensor over look-ahead ``L`` x noise
``sigma``, wheelbase, none) of the best MPC (``preview_mpc``) beside passive, skyhook, fuzzy and
LQG on the same seeds, the 15-d.o.f. truck in the loop.  This module runs (or resumes) the
sweeps into ``OUT/<sweep name>/`` -- or only reads their rows -- and post-processes them:

* the retained share of a configuration, ``(mean passive - mean x) / (mean passive - mean
  oracle)`` of the ISO 2631-1 ``W_k`` weighted vertical RMS seat acceleration (thesis eq. 3.17)
  over the seeds they share (:func:`ride_opt.sweep.preview.retained_shares`, also in each
  sweep's ``summary.json``);
* whether it beats every non-preview controller (skyhook, fuzzy, LQG) on paired means;
* the targets: ``road_sensor`` at ``L >= 10 m`` with 1 mm keeps >= 80 % and beats them all.

Run: ``python -m ride_opt.sweep.preview_study --out docs/preview_study --run --workers 2``
(``--quick``: 1 seed, 4 s runs, L 5 and 20 m, sigma 0 and 3 mm).  Writes ``summary.json``,
``table.md`` and ``retained_share.png`` next to the sweep directories.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_opt.control.diagnostics import counters
from ride_opt.sweep.preview import retained_shares

if TYPE_CHECKING:
    from ride_opt.sweep.spec import SweepSpec

__all__ = ["STUDY_SWEEPS", "NON_PREVIEW", "study_spec", "summarise", "format_table", "share_grid", "plot_share",
           "main"]

STUDY_SWEEPS = ("preview_smooth", "preview_gravel")
NON_PREVIEW = ("skyhook", "fuzzy", "lqg")
BASELINE = "passive"
METRIC = "weighted_rms_vertical_g"
#: lower end of the share axis of the figure, %: lines below it are named in the legend with their value
SHARE_AXIS_MIN = 30.0
QUICK = {"duration_s": 4.0, "seeds": [0], "lookahead_m": [5.0, 20.0], "sensor_noise_mm": [0.0, 3.0]}


def study_spec(name: str | Path, quick: bool = False) -> SweepSpec:
    """The :class:`~ride_opt.sweep.spec.SweepSpec` of study sweep ``name`` (``quick``: the small grid)."""
    from ride_opt.params import read_toml
    from ride_opt.sweep.spec import load_sweep, sweep_file, sweep_from_mapping

    if not quick:
        return load_sweep(name)
    p = sweep_file(name)
    data = read_toml(p)
    data["name"] = f"{data.get('name', name)}_quick"
    data["duration_s"] = QUICK["duration_s"]
    for k in ("seeds", "lookahead_m", "sensor_noise_mm"):
        data["axes"][k] = QUICK[k]
    return sweep_from_mapping(data, source=str(p), base_dir=p.parent)


def _rows(directory):
    """The stored rows of a sweep directory, one per point key (a later row replaces an earlier one, as in the store)."""
    path = Path(directory) / "results.jsonl"
    if not path.exists():
        return []
    rows = {}
    for line in path.read_text().splitlines():
        if line.strip():
            r = json.loads(line)
            rows[r.get("key")] = r
    return list(rows.values())


def _config(r):
    return (r["controller"], r.get("preview_source"), r.get("lookahead_m"), r.get("sensor_noise_mm"),
            r.get("sensor_latency_ms"))


def _label(cfg):
    ctrl, src, L, s, lat = cfg
    if src is None:
        return ctrl
    if src == "road_sensor":
        return f"road_sensor L={L:g} m sigma={s:g} mm"
    return src


def _mean(rows, key):
    vals = [r[key] for r in rows if r.get(key) is not None]
    return float(np.mean(vals)) if vals else None


def summarise_road(rows: Sequence[Any], group_by: tuple[str, ...]) -> dict[str, Any]:
    """The study entries of one sweep's rows (one road and speed): stats, share, rival comparison."""
    ok = [r for r in rows if r.get("status") == "ok"]
    by_cfg: dict[Any, Any] = {}
    for r in ok:
        by_cfg.setdefault(_config(r), []).append(r)
    shares = {(s.group["controller"], s.group.get("preview_source"), s.group.get("lookahead_m"),
               s.group.get("sensor_noise_mm"), s.group.get("sensor_latency_ms")): s
              for s in retained_shares(ok, group_by, BASELINE, METRIC)}
    rivals = {c: {r["seed"]: r[METRIC] for r in by_cfg.get((c, None, None, None, None), [])} for c in NON_PREVIEW}
    base = {r["seed"]: r[METRIC] for r in by_cfg.get((BASELINE, None, None, None, None), [])}

    def order(cfg: Any) -> Any:
        ctrl, src, L, s, lat = cfg
        rank = {BASELINE: 0, "skyhook": 1, "fuzzy": 2, "lqg": 3}
        if src is None:
            return (1, rank.get(ctrl, 9), ctrl, 0, 0, 0)
        return (0, ("oracle", "road_sensor", "wheelbase", "none").index(src), ctrl, L or 0, s or 0, lat or 0)

    entries = []
    for cfg in sorted(by_cfg, key=order):
        g = by_cfg[cfg]
        ctrl, src, L, s, lat = cfg
        seeds = {r["seed"] for r in g}
        diag = [counters(r.get("diagnostics") or {}) for r in g]
        e = {"label": _label(cfg), "controller": ctrl, "source": src, "lookahead_m": L, "sensor_noise_mm": s,
             "sensor_latency_ms": lat, "n_seeds": len(seeds), "seeds": sorted(seeds),
             "vertical_g": _mean(g, METRIC), "total_g": _mean(g, "weighted_rms_total_g"),
             "max_stroke_m": _mean(g, "max_seat_stroke_m"), "bump_stop_contacts": _mean(g, "bump_stop_contacts"),
             "prediction_rms_m_s2": _mean(g, "prediction_rms_m_s2"),
             "prediction_rms_relative": _mean(g, "prediction_rms_relative"),
             "fallbacks": int(sum(d.get("fallbacks", 0) for d in diag)),
             "failures": int(sum(d.get("failures", 0) + d.get("safe_law", 0) for d in diag)),
             "cpu_s_mean": _mean(g, "cpu_s"), "wall_s_mean": _mean(g, "wall_s")}
        sh = shares.get(cfg)
        if sh is not None:
            e.update(share=sh.share, share_seeds=sh.n_seeds, share_seed_mean=sh.share_seed_mean,
                     share_seed_std=sh.share_seed_std)
        elif src is None and ctrl != BASELINE:
            e.update(_rival_share(g, base, by_cfg))
        # paired against every non-preview controller on this configuration's seeds
        x = {r["seed"]: r[METRIC] for r in g}
        beats, vs = True, {}  # type: ignore[var-annotated]
        for c, rv in rivals.items():
            common = sorted(set(x) & set(rv))
            if not common or len(common) < len(x):
                beats, vs[c] = False, None  # type: ignore[assignment]
                continue
            vs[c] = float(np.mean([rv[k] for k in common]))
            beats = beats and float(np.mean([x[k] for k in common])) < vs[c]
        e["rival_means"] = vs
        e["beats_all_non_preview"] = bool(beats) if src is not None else None
        entries.append(e)
    targets = [{"label": e["label"], "share": e.get("share"), "n_seeds": e["n_seeds"],
                "share_ok": e.get("share") is not None and e["share"] >= 0.8,
                "beats_all_non_preview": e["beats_all_non_preview"]}
               for e in entries if e["source"] == "road_sensor" and e["lookahead_m"] >= 10
               and e["sensor_noise_mm"] == 1.0]
    best = min(((e["vertical_g"], e["controller"]) for e in entries if e["source"] is None
                and e["controller"] in NON_PREVIEW and e["vertical_g"] is not None), default=(None, None))
    return {"entries": entries, "targets": targets, "failed_runs": len(rows) - len(ok),
            "best_non_preview": {"controller": best[1], "vertical_g": best[0]}}


def _rival_share(g, base, by_cfg):
    """A non-preview controller's gain over passive as a share of the oracle's (context for the table)."""
    oracle = [v for k, v in by_cfg.items() if k[1] == "oracle"]
    if not oracle:
        return {}
    o = {r["seed"]: r[METRIC] for r in oracle[0]}
    x = {r["seed"]: r[METRIC] for r in g}
    common = sorted(set(x) & set(base) & set(o))
    if not common:
        return {}
    b, xx, oo = (np.mean([d[k] for k in common]) for d in (base, x, o))
    return {"share": float((b - xx) / (b - oo)) if b != oo else None, "share_seeds": len(common)}


def summarise(results: Any) -> Any:
    """Study summary of ``{sweep name: (spec, rows)}``: per road the entries and the target verdicts."""
    out = {"metric": METRIC, "baseline": BASELINE, "non_preview": list(NON_PREVIEW),
           "share_method": "share = (mean passive - mean x) / (mean passive - mean oracle) over the seeds x, passive "
                           "and the oracle preview share (paired); rivals compared on paired means",
           "roads": {}, "failed_runs": 0}
    for name, (spec, rows) in results.items():
        road = f"{spec.axes['road'][0]} {spec.axes['speed_mph'][0]:g} mph"
        d = summarise_road(rows, spec.group_by)
        d.update(sweep=name, duration_s=spec.duration_s, n_points=len(spec.points), n_rows=len(rows))
        out["roads"][road] = d  # type: ignore[index]
        out["failed_runs"] += d["failed_runs"]
    return out


def _f(x, fmt):
    return "–" if x is None else format(x, fmt)


def format_table(summary: Mapping[str, Any]) -> str:
    """Markdown tables (one per road) of the summary."""
    lines = []
    for road, d in summary["roads"].items():
        bnp = d["best_non_preview"]
        lines.append(f"\n**{road}** ({d['duration_s']:g} s runs, means over seeds; best non-preview: "
                     f"{bnp['controller']} {_f(bnp['vertical_g'], '.4f')} g; {d['n_rows']}/{d['n_points']} points)\n")
        lines.append("| configuration | seeds | vertical g | total g | max stroke cm | contacts | share of oracle gain "
                     "| per-seed share (mean ± sd) | beats skyhook/fuzzy/LQG | prediction RMS m/s² (rel.) "
                     "| MPC fallbacks / failures |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
        for e in d["entries"]:
            pr = "–" if e["prediction_rms_m_s2"] is None else \
                f"{e['prediction_rms_m_s2']:.3f} ({100 * e['prediction_rms_relative']:.1f} %)"
            sh = "–" if e.get("share") is None else f"{100 * e['share']:.0f} %"
            ss = "–" if e.get("share_seed_mean") is None or e.get("share_seed_std") is None else \
                f"{100 * e['share_seed_mean']:.0f} ± {100 * e['share_seed_std']:.0f} %"
            beats = "" if e["beats_all_non_preview"] is None else ("yes" if e["beats_all_non_preview"] else "no")
            fb = "" if e["source"] is None else f"{e['fallbacks']} / {e['failures']}"
            lines.append(f"| {e['label']} | {e['n_seeds']} | {_f(e['vertical_g'], '.4f')} | {_f(e['total_g'], '.4f')} | "
                         f"{_f(None if e['max_stroke_m'] is None else 100 * e['max_stroke_m'], '.2f')} | "
                         f"{_f(e['bump_stop_contacts'], '.1f')} | {sh} | {ss} | {beats} | {pr} | {fb} |")
        for t in d["targets"]:
            if t["share"] is None:
                lines.append(f"\ntarget {t['label']}: not measured (no passive or oracle rows on its seeds)")
                continue
            lines.append(f"\ntarget {t['label']}: share {100 * t['share']:.0f} % "
                         f"({'met' if t['share_ok'] else 'missed'} >= 80 %), beats skyhook, fuzzy and LQG: "
                         f"{'met' if t['beats_all_non_preview'] else 'missed'} ({t['n_seeds']} seeds)")
    lines.append(f"\nfailed runs: {summary['failed_runs']}")
    return "\n".join(lines)


def share_grid(summary: Any) -> Any:
    """Markdown grid of the road-sensor shares: road x L rows, sigma columns (the README table)."""
    noises = sorted({e["sensor_noise_mm"] for d in summary["roads"].values() for e in d["entries"]
                     if e["source"] == "road_sensor"})
    lines = ["| road | L \\ σ | " + " | ".join(f"{s:g} mm" for s in noises) + " |",
             "|---|---|" + "---|" * len(noises)]
    for road, d in summary["roads"].items():
        es = [e for e in d["entries"] if e["source"] == "road_sensor"]
        for i, L in enumerate(sorted({e["lookahead_m"] for e in es})):
            cells = []
            for s in noises:
                e = next((x for x in es if x["lookahead_m"] == L and x["sensor_noise_mm"] == s), None)
                cells.append("–" if e is None or e.get("share") is None else f"{100 * e['share']:.0f} %")
            lines.append(f"| {road if i == 0 else ''} | {L:g} m | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot_share(summary: Any, path: str | Path) -> str:
    """Retained share of the oracle's gain against L, one line per sensor noise, one panel per road;
    below, the prediction's RMS error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    roads = list(summary["roads"])
    fig, axes = plt.subplots(2, len(roads), figsize=(6.0 * len(roads), 8.0), sharey="row", squeeze=False,
                             gridspec_kw={"height_ratios": [3, 2]})
    for j, road in enumerate(roads):
        d = summary["roads"][road]
        es = [e for e in d["entries"] if e["source"] == "road_sensor"]
        Ls = sorted({e["lookahead_m"] for e in es}) or [2, 5, 10, 20]
        ax, ax2 = axes[0][j], axes[1][j]
        for s in sorted({e["sensor_noise_mm"] for e in es}):
            g = sorted((e for e in es if e["sensor_noise_mm"] == s and e.get("share") is not None),
                       key=lambda e: e["lookahead_m"])
            if g:
                err = [100 * (e.get("share_seed_std") or 0) / np.sqrt(max(e["n_seeds"], 1)) for e in g]
                ax.errorbar([e["lookahead_m"] for e in g], [100 * e["share"] for e in g], yerr=err, marker="o",
                            capsize=3, label=f"road sensor, σ = {s:g} mm")
            g2 = sorted((e for e in es if e["sensor_noise_mm"] == s and e["prediction_rms_relative"] is not None),
                        key=lambda e: e["lookahead_m"])
            ax2.plot([e["lookahead_m"] for e in g2], [100 * e["prediction_rms_relative"] for e in g2], marker="o",
                     label=f"road sensor, σ = {s:g} mm")
        styles = {"wheelbase": ("k", "--"), "none": ("tab:red", ":")}
        off = lambda v: "" if 100 * v >= SHARE_AXIS_MIN else ", below the axis"  # noqa: E731
        rival_ls = {"skyhook": (0, (1, 1)), "fuzzy": (0, (3, 1)), "lqg": "-."}
        for e in d["entries"]:
            if e["source"] in styles and e.get("share") is not None:
                col, ls = styles[e["source"]]
                ax.axhline(100 * e["share"], color=col, ls=ls, lw=1.2,
                           label=f"{e['label']}: {100 * e['share']:.0f} %{off(e['share'])}")
            if e["source"] is None and e["controller"] in rival_ls and e.get("share") is not None:
                ax.axhline(100 * e["share"], color="0.55", lw=1.0, ls=rival_ls[e["controller"]],
                           label=f"{e['controller']} (no preview): {100 * e['share']:.0f} %{off(e['share'])}")
            if e["source"] in ("oracle", "wheelbase", "none") and e["prediction_rms_relative"] is not None:
                ax2.axhline(100 * e["prediction_rms_relative"], color={"oracle": "0.5", "wheelbase": "k",
                                                                       "none": "tab:red"}[e["source"]],
                            ls={"oracle": "-", "wheelbase": "--", "none": ":"}[e["source"]], lw=1,
                            label=f"{e['source']}: {100 * e['prediction_rms_relative']:.0f} %")
        ax.axhline(80, color="tab:green", lw=0.8)
        ax.text(Ls[0], 81, "target 80 %", fontsize=7, color="tab:green")
        ax.axhline(100, color="0.3", lw=0.8)
        ax.set_ylim(SHARE_AXIS_MIN, 106)
        nmin = min((e["n_seeds"] for e in es), default=0)
        ax.set_title(f"{road} ({nmin}+ seeds, {d['duration_s']:g} s runs)", fontsize=10)
        for a in (ax, ax2):
            a.set_xscale("log")
            a.set_xticks(Ls)
            a.set_xticklabels([f"{L:g}" for L in Ls])
            a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            a.grid(True, which="both", alpha=0.3)
        ax2.set_yscale("log")
        ax2.set_xlabel("look-ahead L ahead of the front axle, m")
        ax.legend(fontsize=6.5, loc="lower right", ncol=2)
        ax2.legend(fontsize=6.5, loc="upper right")
    axes[0][0].set_ylabel("share of the oracle MPC's gain over passive, %")
    axes[1][0].set_ylabel("RMS error of the previewed\nseat-mount acceleration, % of its RMS")
    fig.suptitle("Preview a truck can have (preview_mpc, N = 50): W_k vertical RMS gain kept vs the oracle preview",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return str(path)


def main(argv: Any | None = None) -> Any:
    ap = argparse.ArgumentParser(prog="python -m ride_opt.sweep.preview_study", description=__doc__.splitlines()[0],
                                 allow_abbrev=False)
    ap.add_argument("--out", default="results/preview_study", help="output directory (default %(default)s); the "
                    "sweeps are in OUT/<sweep name>/")
    ap.add_argument("--run", action="store_true", help="run (or resume) the sweeps; default: only read their rows")
    ap.add_argument("--quick", action="store_true", help="1 seed, 4 s runs, L 5 and 20 m, sigma 0 and 3 mm")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sweeps", nargs="+", default=list(STUDY_SWEEPS), help="sweep files (default %(default)s)")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for name in a.sweeps:
        spec = study_spec(name, quick=a.quick)
        d = out / spec.name
        if a.run:
            from ride_opt.sweep import run_sweep

            run_sweep(spec, d, workers=a.workers, plots=False)
        rows = _rows(d)
        keys = {p.key for p in spec.points}
        results[spec.name] = (spec, [r for r in rows if r.get("key") in keys])
    summary = summarise(results)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    table = format_table(summary)
    (out / "table.md").write_text(table + "\n\n" + share_grid(summary) + "\n")
    fig = plot_share(summary, out / "retained_share.png")
    print(table)
    print()
    print(share_grid(summary))
    print(f"figure: {fig}")
    missing = sum(d["n_points"] - d["n_rows"] for d in summary["roads"].values())
    if missing:
        print(f"preview study: {missing} points have no row yet (rerun with --run)", file=sys.stderr)
    return 1 if summary["failed_runs"] or missing else 0


if __name__ == "__main__":
    sys.exit(main())
