"""Preview study: how much of the oracle MPC's gain over passive a preview a truck can have keeps.

Grid: preview sources (oracle, road_sensor over look-ahead ``L`` x noise ``sigma``, wheelbase,
none) x roads (smooth highway 60 mph, gravel 40 mph) x seeds, plus passive and the
non-preview controllers (skyhook, fuzzy, LQG), every run with the 15-d.o.f. truck in the
loop (:func:`ride_opt.bench.preview_suite.run_preview_ride`).  The retained share of a
source is ``(mean passive - mean source) / (mean passive - mean oracle)`` of the W_k
weighted vertical RMS seat acceleration over the seeds (ISO 2631-1, thesis eq. 3.17).

Run: ``python -m ride_opt.bench.preview_study --out results/preview_study [--quick] [--workers 2]``.
Writes ``rows.jsonl`` (one run per line, appended as runs finish), ``summary.json``,
``table.md`` and ``retained_share.png``.
"""

import argparse
import json
import multiprocessing as mp
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["StudyConfig", "study_points", "run_study", "summarise", "plot_share", "main"]


@dataclass
class StudyConfig:
    """The study grid (defaults: the full study)."""

    roads: tuple = (("smooth_highway", 60.0), ("gravel", 40.0))
    seeds: tuple = tuple(range(10))
    lookahead_m: tuple = (2.0, 5.0, 10.0, 20.0)
    noise_mm: tuple = (0.0, 1.0, 3.0)
    latency_ms: float = 10.0
    rate_hz: float = 1000.0
    duration_s: float = 16.0
    variant: str = "qp_mpc"
    horizon: int = 25
    weighted: bool = True
    baselines: tuple = ("passive", "skyhook", "fuzzy", "lqg")
    none_models: tuple = ("hold", "zero")
    budget_noise_mm: tuple = (1.0,)
    budget_lookahead_m: tuple = (10.0,)
    tier1_sensor: tuple = ((10.0, 1.0),)
    tier: int = 0
    mpc_sources: tuple = ("oracle", "wheelbase", "none", "road_sensor")
    workers: int = 2

    def to_dict(self):
        return asdict(self)


def study_points(cfg):
    """All runs of the study as plain dicts (picklable), in the order they are run.

    Seed-major in two tiers, so that an interrupted study has complete seeds: tier 1 (every
    seed first) holds passive, the non-preview controllers, the oracle, wheelbase, none and
    the road sensors of the target (``cfg.tier1_sensor``); tier 2 the rest of the L x sigma grid.
    """
    tier1, tier2 = [], []
    for seed in cfg.seeds:
        for road, mph in cfg.roads:
            base = {"road": road, "speed_mph": mph, "seed": int(seed)}
            for b in cfg.baselines:
                tier1.append(dict(base, kind=b, source=None))
            if "oracle" in cfg.mpc_sources:
                tier1.append(dict(base, kind="mpc", source="oracle"))
            if "wheelbase" in cfg.mpc_sources:
                tier1.append(dict(base, kind="mpc", source="wheelbase"))
            for nm in (cfg.none_models if "none" in cfg.mpc_sources else ()):
                tier1.append(dict(base, kind="mpc", source="none", none_model=nm))
            for L in (cfg.lookahead_m if "road_sensor" in cfg.mpc_sources else ()):
                for s in cfg.noise_mm:
                    pt = dict(base, kind="mpc", source="road_sensor", lookahead_m=float(L), noise_mm=float(s),
                              error_budget=(float(s) in cfg.budget_noise_mm and float(L) in cfg.budget_lookahead_m))
                    (tier1 if (float(L), float(s)) in cfg.tier1_sensor else tier2).append(pt)
    if cfg.tier == 1:
        return tier1
    if cfg.tier == 2:
        return tier2
    return tier1 + tier2


def _evaluate(args):
    point, cfg = args
    from ride_opt.bench.preview_suite import run_preview_ride
    from ride_opt.control.preview.road import RoadSensorSpec
    from ride_opt.control.preview.sources import PreviewSpec
    from ride_opt.params import load_truck

    truck = load_truck("baseline_rear_cab")
    t0, c0 = time.perf_counter(), time.process_time()
    if point["kind"] != "mpc":
        spec, variant = None, point["kind"]
    else:
        variant = cfg["variant"]
        sensor = RoadSensorSpec(lookahead_m=point.get("lookahead_m", 10.0), noise_mm=point.get("noise_mm", 0.0),
                                latency_ms=cfg["latency_ms"], rate_hz=cfg["rate_hz"])
        spec = PreviewSpec(source=point["source"], sensor=sensor, error_budget=bool(point.get("error_budget", False)),
                           none_model=point.get("none_model", "hold"))
    try:
        r = run_preview_ride(truck, variant, spec, point["road"], point["speed_mph"], cfg["duration_s"], point["seed"],
                             horizon=cfg["horizon"], weighted=cfg["weighted"])
        r["status"], r["error"] = "ok", None
    except Exception as exc:  # noqa: BLE001 -- a failed run is a counted row, not a crash of the study
        r = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"[:500]}
    r.update(point)
    r["cpu_s"] = time.process_time() - c0
    r["wall_s"] = time.perf_counter() - t0
    return r


def _key(p):
    return json.dumps({k: p.get(k) for k in ("road", "seed", "kind", "source", "lookahead_m", "noise_mm", "none_model")},
                      sort_keys=True)


def run_study(cfg, out_dir, resume=True):
    """Run (or resume) the study; rows are appended to ``out_dir/rows.jsonl``. Returns all rows."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "rows.jsonl"
    done = {}
    if resume and path.exists():
        for line in path.read_text().splitlines():
            r = json.loads(line)
            if r.get("status") == "ok":
                done[_key(r)] = r
    pts = [p for p in study_points(cfg) if _key(p) not in done]
    c = cfg.to_dict()
    t0 = time.perf_counter()
    n = len(pts)
    print(f"preview study: {n} runs to do ({len(done)} done), {cfg.workers} workers, {cfg.duration_s:g} s per run",
          file=sys.stderr, flush=True)
    rows = list(done.values())
    with path.open("a") as fh:
        if cfg.workers > 1:
            os.environ.setdefault("OMP_NUM_THREADS", "1")
            os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
            ctx = mp.get_context("spawn")
            with ctx.Pool(cfg.workers) as pool:
                it = pool.imap(_evaluate, [(p, c) for p in pts])
                for i, r in enumerate(it, 1):
                    fh.write(json.dumps(r, allow_nan=False) + "\n")
                    fh.flush()
                    rows.append(r)
                    if i % max(n // 20, 1) == 0 or i == n:
                        el = time.perf_counter() - t0
                        print(f"  {i}/{n} runs, {el:.0f} s, ETA {el / i * (n - i):.0f} s", file=sys.stderr, flush=True)
        else:
            for i, p in enumerate(pts, 1):
                r = _evaluate((p, c))
                fh.write(json.dumps(r, allow_nan=False) + "\n")
                fh.flush()
                rows.append(r)
    return rows


def _mean(rows, key):
    vals = [r[key] for r in rows if r.get(key) is not None]
    return float(np.mean(vals)) if vals else None


def summarise(rows, cfg):
    """Per road: 10-seed means of every configuration, retained share of the oracle's gain, target verdicts."""
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") != "ok"]
    out = {"config": cfg.to_dict(), "failed_runs": len(failed), "roads": {}}
    for road, mph in cfg.roads:
        rr = [r for r in ok if r["road"] == road]

        def group(**sel):
            return [r for r in rr if all(r.get(k) == v for k, v in sel.items())]

        def stats(g):
            seeds = sorted(r["seed"] for r in g)
            return {"n_seeds": len(seeds), "vertical_g": _mean(g, "vertical_g"), "total_g": _mean(g, "total_g"),
                    "max_stroke_m": _mean(g, "max_stroke_m"), "bump_stop_contacts": _mean(g, "bump_stop_contacts"),
                    "prediction_rms_m_s2": _mean(g, "prediction_rms_m_s2"),
                    "prediction_rms_relative": _mean(g, "prediction_rms_relative"),
                    "fallbacks": int(sum(r.get("fallbacks", 0) for r in g)),
                    "failures": int(sum(r.get("failures", 0) for r in g))}

        base = {b: stats(group(kind=b)) for b in cfg.baselines}

        def share(st, g):
            """Paired: means over the seeds this configuration has."""
            seeds = {r["seed"] for r in g}
            p = [r["vertical_g"] for r in group(kind="passive") if r["seed"] in seeds]
            o = [r["vertical_g"] for r in group(kind="mpc", source="oracle") if r["seed"] in seeds]
            if not g or len(p) != len(seeds) or len(o) != len(seeds) or np.mean(p) == np.mean(o):
                return None
            return float((np.mean(p) - st["vertical_g"]) / (np.mean(p) - np.mean(o)))

        # per-seed shares (spread)
        def seed_shares(g):
            vals = []
            for r in g:
                p = group(kind="passive", seed=r["seed"])
                o = group(kind="mpc", source="oracle", seed=r["seed"])
                if p and o and p[0]["vertical_g"] != o[0]["vertical_g"]:
                    vals.append((p[0]["vertical_g"] - r["vertical_g"]) / (p[0]["vertical_g"] - o[0]["vertical_g"]))
            return (float(np.mean(vals)), float(np.std(vals))) if vals else (None, None)

        best_non_preview = min(((base[b]["vertical_g"], b) for b in cfg.baselines if b != "passive"
                                and base[b]["vertical_g"] is not None), default=(None, None))
        entries = []

        def add(label, g, **extra):
            st = stats(g)
            st.update(extra, label=label, share=share(st, g))
            st["share_seed_mean"], st["share_seed_std"] = seed_shares(g)
            seeds = {r["seed"] for r in g}
            rivals = [[r["vertical_g"] for r in group(kind=b) if r["seed"] in seeds]
                      for b in cfg.baselines if b != "passive"]
            complete = bool(g) and all(len(x) == len(seeds) for x in rivals)
            st["beats_all_non_preview"] = bool(complete and st["vertical_g"] < min(np.mean(x) for x in rivals))
            budget = {}
            for r in g:
                for k, v in (r.get("error_budget_rms_m_s2") or {}).items():
                    if v is not None:
                        budget.setdefault(k, []).append(v)
            st["error_budget_rms_m_s2"] = {k: float(np.mean(v)) for k, v in budget.items()}
            entries.append(st)

        add("oracle", group(kind="mpc", source="oracle"), source="oracle")
        for L in cfg.lookahead_m:
            for s in cfg.noise_mm:
                add(f"road_sensor L={L:g} m sigma={s:g} mm", group(kind="mpc", source="road_sensor", lookahead_m=L,
                                                                   noise_mm=s),
                    source="road_sensor", lookahead_m=L, noise_mm=s)
        add("wheelbase", group(kind="mpc", source="wheelbase"), source="wheelbase")
        for nm in cfg.none_models:
            add(f"none ({nm})", group(kind="mpc", source="none", none_model=nm), source="none", none_model=nm)
        for b in cfg.baselines:
            add(b, group(kind=b), source=None, controller=b)
        target = [e for e in entries if e.get("source") == "road_sensor" and e["lookahead_m"] >= 10 and e["noise_mm"] == 1]
        out["roads"][road] = {
            "speed_mph": mph, "entries": entries, "best_non_preview": {"controller": best_non_preview[1],
                                                                       "vertical_g": best_non_preview[0]},
            "targets": [{"label": e["label"], "share": e["share"], "share_ok": e["share"] is not None and e["share"] >= 0.8,
                         "beats_all_non_preview": e["beats_all_non_preview"]} for e in target]}
    return out


def format_table(summary):
    """Markdown tables (one per road) of the summary."""
    lines = []
    for road, d in summary["roads"].items():
        bnp = d["best_non_preview"]
        lines.append(f"\n**{road} {d['speed_mph']:g} mph** (means over seeds; best non-preview: "
                     f"{bnp['controller']} {bnp['vertical_g'] if bnp['vertical_g'] is None else round(bnp['vertical_g'], 4)} g)\n")
        lines.append("| configuration | seeds | vertical g | total g | max stroke cm | contacts | share of oracle gain "
                     "| per-seed share (mean ± sd) | beats skyhook/fuzzy/LQG | prediction RMS m/s² (rel.) |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|")
        for e in d["entries"]:
            f = lambda x, fmt: "–" if x is None else format(x, fmt)  # noqa: E731
            pr = "–" if e["prediction_rms_m_s2"] is None else \
                f"{e['prediction_rms_m_s2']:.3f} ({100 * e['prediction_rms_relative']:.1f} %)"
            sh = "–" if e["share"] is None or e.get("controller") == "passive" else f"{100 * e['share']:.0f} %"
            ss = "–" if e["share_seed_mean"] is None or e.get("controller") == "passive" else \
                f"{100 * e['share_seed_mean']:.0f} ± {100 * e['share_seed_std']:.0f} %"
            lines.append(f"| {e['label']} | {e['n_seeds']} | {f(e['vertical_g'], '.4f')} | {f(e['total_g'], '.4f')} | "
                         f"{f(None if e['max_stroke_m'] is None else 100 * e['max_stroke_m'], '.2f')} | "
                         f"{f(e['bump_stop_contacts'], '.1f')} | {sh} | {ss} | "
                         f"{'yes' if e['beats_all_non_preview'] else 'no'} | {pr} |")
    lines.append(f"\nfailed runs: {summary['failed_runs']}")
    return "\n".join(lines)


def plot_share(summary, path):
    """Retained share of the oracle's gain against L, one line per sensor noise, one panel per road."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401

    roads = list(summary["roads"])
    fig, axes = plt.subplots(2, len(roads), figsize=(6.0 * len(roads), 8.0), sharey="row", squeeze=False,
                             gridspec_kw={"height_ratios": [3, 2]})
    for j, road in enumerate(roads):
        ax2 = axes[1][j]
        d = summary["roads"][road]
        es = [e for e in d["entries"] if e.get("source") == "road_sensor" and e["prediction_rms_relative"] is not None]
        for s in sorted({e["noise_mm"] for e in es}):
            g = sorted((e for e in es if e["noise_mm"] == s), key=lambda e: e["lookahead_m"])
            ax2.plot([e["lookahead_m"] for e in g], [100 * e["prediction_rms_relative"] for e in g], marker="o",
                     label=f"road sensor, σ = {s:g} mm")
        for e in d["entries"]:
            if e.get("source") in ("oracle", "wheelbase") and e["prediction_rms_relative"] is not None:
                ax2.axhline(100 * e["prediction_rms_relative"], color="k" if e["source"] == "wheelbase" else "0.5",
                            ls="--" if e["source"] == "wheelbase" else "-", lw=1,
                            label=f"{e['source']}: {100 * e['prediction_rms_relative']:.0f} %")
        ax2.set_xscale("log")
        ax2.set_yscale("log")
        ax2.set_xticks([2, 5, 10, 20])
        ax2.set_xticklabels(["2", "5", "10", "20"])
        ax2.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax2.set_xlabel("look-ahead L ahead of the front axle, m")
        ax2.grid(True, which="both", alpha=0.3)
        ax2.legend(fontsize=6.5, loc="upper right")
    axes[1][0].set_ylabel("RMS error of the previewed\nseat-mount acceleration, % of its RMS")
    for ax, road in zip(axes[0], roads):
        d = summary["roads"][road]
        es = [e for e in d["entries"] if e.get("source") == "road_sensor"]
        for s in sorted({e["noise_mm"] for e in es}):
            g = sorted((e for e in es if e["noise_mm"] == s and e["share"] is not None), key=lambda e: e["lookahead_m"])
            if not g:
                continue
            x = [e["lookahead_m"] for e in g]
            y = [100 * e["share"] for e in g]
            err = [100 * (e["share_seed_std"] or 0) / np.sqrt(max(e["n_seeds"], 1)) for e in g]
            nmin = min(e["n_seeds"] for e in g)
            ax.errorbar(x, y, yerr=err, marker="o", capsize=3, label=f"road sensor, σ = {s:g} mm ({nmin}+ seeds)")
        styles = {"wheelbase": ("k", "--"), "none": ("tab:red", ":")}
        for e in d["entries"]:
            src = e.get("source")
            if src in styles and e["share"] is not None:
                col, ls = styles[src]
                lab = e["label"] if src != "none" else f"none ({e.get('none_model')})"
                ax.axhline(100 * e["share"], color=col, ls=ls, lw=1.2 if e.get("none_model") != "zero" else 0.8,
                           label=f"{lab}: {100 * e['share']:.0f} %")
            base_ls = {"skyhook": (0, (1, 1)), "fuzzy": (0, (3, 1)), "lqg": "-."}
            if e.get("controller") in base_ls and e["share"] is not None:
                ax.axhline(100 * e["share"], color="0.55", lw=1.0, ls=base_ls[e["controller"]],
                           label=f"{e['controller']} (no preview): {100 * e['share']:.0f} %")
        ax.axhline(80, color="tab:green", lw=0.8)
        ax.text(2.05, 81, "target 80 %", fontsize=7, color="tab:green")
        ax.axhline(100, color="0.3", lw=0.8)
        ax.set_xscale("log")
        ax.set_xticks([2, 5, 10, 20])
        ax.set_xticklabels(["2", "5", "10", "20"])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(f"{road} {d['speed_mph']:g} mph ({es[0]['n_seeds'] if es else 0} seeds)", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6.5, loc="lower left", ncol=2)
    axes[0][0].set_ylabel("share of the oracle MPC's gain over passive, %")
    fig.suptitle("Preview a truck can have: W_k vertical RMS gain kept vs the oracle preview", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return str(path)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m ride_opt.bench.preview_study", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/preview_study", help="output directory (default %(default)s)")
    ap.add_argument("--quick", action="store_true", help="2 seeds, L 5 and 20 m, sigma 0 and 3 mm, 8 s runs")
    ap.add_argument("--seeds", type=int, default=None, help="number of seeds (default 10)")
    ap.add_argument("--duration", type=float, default=None, help="seconds per run (default 16; the first 2 s are excluded from the metrics)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tier", type=int, choices=[0, 1, 2], default=0,
                    help="1: target configuration, oracle, wheelbase, none and non-preview controllers; "
                         "2: the rest of the road-sensor grid; 0: both (default)")
    ap.add_argument("--horizon", type=int, default=None, help="MPC horizon, steps (default 25)")
    ap.add_argument("--road", choices=["smooth_highway", "gravel"], help="one road only")
    ap.add_argument("--sources", nargs="+", choices=["oracle", "wheelbase", "none", "road_sensor"],
                    help="MPC preview sources to run (default all)")
    ap.add_argument("--no-resume", action="store_true", help="ignore rows already in OUT/rows.jsonl")
    ap.add_argument("--summarise-only", action="store_true", help="only rebuild summary, table and figure")
    a = ap.parse_args(argv)
    cfg = StudyConfig(workers=a.workers, tier=a.tier)
    if a.quick:
        cfg.seeds, cfg.lookahead_m, cfg.noise_mm, cfg.duration_s = (0, 1), (5.0, 20.0), (0.0, 3.0), 8.0
    if a.seeds is not None:
        cfg.seeds = tuple(range(a.seeds))
    if a.duration is not None:
        cfg.duration_s = a.duration
    if a.horizon is not None:
        cfg.horizon = a.horizon
    if a.road:
        cfg.roads = tuple(r for r in cfg.roads if r[0] == a.road)
    if a.sources:
        cfg.mpc_sources = tuple(a.sources)
    out = Path(a.out)
    if a.summarise_only:
        rows = [json.loads(x) for x in (out / "rows.jsonl").read_text().splitlines()]
    else:
        rows = run_study(cfg, out, resume=not a.no_resume)
    summary = summarise(rows, cfg)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False))
    table = format_table(summary)
    (out / "table.md").write_text(table + "\n")
    fig = plot_share(summary, out / "retained_share.png")
    print(table)
    print(f"figure: {fig}")
    return 1 if summary["failed_runs"] else 0


if __name__ == "__main__":
    sys.exit(main())
