"""Figures of a sweep (matplotlib, Agg backend); each function writes PNGs and returns their paths.

* :func:`plot_metric_boxes` -- one figure per metric: a panel per road/speed/design/truck,
  a box of the per-seed values per controller, the points themselves, and the mean with
  its 95 % confidence interval.
* :func:`plot_vs_baseline` -- the change of the main metrics against the passive seat,
  % with the 95 % CI of the paired per-seed differences, one row per controller.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import matplotlib.ticker
import numpy as np

from ride_opt.plotting.style import save_figure, subplots
from ride_opt.sweep.spec import METRICS

if TYPE_CHECKING:
    from ride_opt.sweep.results import SweepSummary

FACET_KEYS = ("truck", "design", "road", "speed_mph", "method")
HEADLINE_METRICS = ("weighted_rms_vertical_g", "weighted_rms_total_g", "max_seat_stroke_m", "bump_stop_contacts",
                    "rms_seat_stroke_m", "vdv_vertical_m_s1_75")
COUNT_METRICS = ("bump_stop_contacts",)
UNITS = {"weighted_rms_vertical_g": ("weighted RMS vertical", "g"),
         "weighted_rms_longitudinal_g": ("weighted RMS fore-aft", "g"),
         "weighted_rms_total_g": ("weighted RMS total", "g"),
         "max_seat_stroke_m": ("max seat stroke", "m"), "rms_seat_stroke_m": ("RMS seat stroke", "m"),
         "bump_stop_contacts": ("bump-stop contacts", "per run"),
         "vdv_vertical_m_s1_75": ("VDV vertical", "m/s^1.75"), "mtvv_vertical_m_s2": ("MTVV vertical", "m/s^2")}


X_CANDIDATES = ("controller", "design", "truck", "speed_mph", "road")


def _x_key(rows):
    """The column along the x axis: the controller if it varies, else the design, truck, speed or road."""
    for k in X_CANDIDATES:
        vals = {(r.get(k), r.get("horizon")) if k == "controller" else r.get(k) for r in rows}
        if len(vals) > 1:
            return k
    return "controller"


def _x_label(row, key):
    if key == "controller":
        return row["controller"] + (f"\nN={row['horizon']}" if row.get("horizon") is not None else "")
    if key == "speed_mph":
        return f"{row['speed_mph']:g} mph"
    return str(row.get(key))


def _facets(rows, x_key):
    """Facet key -> rows, for the facet columns (other than the x axis) that vary."""
    varying = [k for k in FACET_KEYS if k != x_key and len({r.get(k) for r in rows}) > 1]
    out = {}
    for r in rows:
        out.setdefault(tuple(r.get(k) for k in varying), []).append(r)
    return varying, out


def _facet_title(keys, values, rows, x_key):
    r0 = rows[0]
    fixed = {"road": r0["road"], "speed_mph": r0["speed_mph"]}
    fixed.update(zip(keys, values))
    parts = []
    if x_key != "road":
        parts.append(str(fixed["road"]))
    if x_key != "speed_mph":
        parts.append(f"{fixed['speed_mph']:g} mph")
    for k in ("design", "truck"):
        if k in keys:
            parts.append(str(fixed[k]))
    if x_key != "controller" and len({r["controller"] for r in rows}) == 1:
        parts.append(r0["controller"])
    return ", ".join(parts)


def plot_metric_boxes(rows: Sequence[Any], metrics: Sequence[str], out_dir: Path, title: str = "") -> list[str]:
    """Box plots of each metric per controller, one panel per road/speed (and design/truck).

    Parameters
    ----------
    rows : list of dict
        Result rows (failed ones are marked in the panel, not plotted).
    metrics : sequence of str
        Numeric metrics to plot (one PNG each: ``box_<metric>.png``).
    out_dir : str or Path
    title : str
        Sweep name for the figure titles.

    Returns
    -------
    list of str
        The PNG paths.
    """
    out_dir = Path(out_dir)
    paths = []
    x_key = _x_key(rows)
    keys, facets = _facets(rows, x_key)
    n = len(facets)
    ncol = min(3, n)
    nrow = int(np.ceil(n / ncol))
    rng = np.random.default_rng(0)  # jitter only
    for m in metrics:
        if not METRICS[m][2]:
            continue
        name, unit = UNITS.get(m, (m, ""))
        n_x = max(len({_x_label(r, x_key) for r in frows}) for frows in facets.values())
        panel_w = max(4.8, 0.95 * n_x + 1.6)   # ~1 inch per box, so boxes stay readable
        fig, axes = subplots(nrow, ncol, figsize=(panel_w * ncol + 0.4, 4.8 * nrow + 0.5), squeeze=False)
        for ax, (fkey, frows) in zip(axes.ravel(), facets.items()):
            labels = []
            for r in frows:
                lab = _x_label(r, x_key)
                if lab not in labels:
                    labels.append(lab)
            data, failed = [], []
            for lab in labels:
                vals = [r[m] for r in frows if _x_label(r, x_key) == lab and r["status"] == "ok" and r.get(m) is not None]
                data.append(np.asarray(vals, dtype=float))
                failed.append(sum(1 for r in frows if _x_label(r, x_key) == lab and r["status"] != "ok"))
            pos = np.arange(1, len(labels) + 1)
            has_box = [len(d) >= 3 for d in data]
            if any(has_box):
                ax.boxplot([d for d, b in zip(data, has_box) if b], positions=pos[np.array(has_box)], widths=0.55,
                           showfliers=False, patch_artist=True,
                           boxprops={"facecolor": "#dbe7f3", "edgecolor": "#4a6f96"},
                           medianprops={"color": "#1f3f66"}, whiskerprops={"color": "#4a6f96"},
                           capprops={"color": "#4a6f96"})
            for p, d in zip(pos, data):
                if len(d) >= 2:
                    ax.plot(p + rng.uniform(-0.17, 0.17, len(d)), d, "o", ms=3, color="0.35", alpha=0.55, zorder=3)
                if len(d) >= 2:
                    h = _half_width(d)
                    ax.errorbar(p + 0.33, d.mean(), yerr=h, fmt="D", ms=5, color="#c0392b", capsize=3, zorder=4,
                                label="mean ± 95 % CI" if p == pos[0] else None)
                elif len(d) == 1:
                    ax.plot(p, d[0], "D", ms=6, color="#c0392b", zorder=4)
            passive = [d for lab, d in zip(labels, data) if lab == "passive" and len(d)] if x_key == "controller" else []
            if passive:
                ax.axhline(passive[0].mean(), color="0.4", ls="--", lw=0.9, zorder=1, label="passive mean")
            allv = np.concatenate([d for d in data if len(d)]) if any(len(d) for d in data) else np.array([])
            if m not in COUNT_METRICS and allv.size and allv.min() > 0 and allv.max() / allv.min() > 3.0:
                ax.set_yscale("log")  # one controller far off must not flatten the others
                fmt = matplotlib.ticker.FormatStrFormatter("%.3g")
                ax.yaxis.set_major_formatter(fmt)
                ax.yaxis.set_minor_formatter(fmt)
                ax.tick_params(axis="y", which="minor", labelsize=7)
            ymin, ymax = ax.get_ylim()
            for p, nf in zip(pos, failed):
                if nf:
                    ax.text(p, ymin + 0.04 * (ymax - ymin), f"{nf} failed", ha="center", va="bottom", fontsize=7,
                            color="#c0392b", rotation=90)
            ax.set_xticks(pos)
            ax.set_xticklabels(labels, fontsize=8)
            ax.set_xlim(0.4, len(labels) + 0.8)
            ax.set_title(_facet_title(keys, fkey, frows, x_key), fontsize=10)
            ax.set_ylabel(f"{name}, {unit}")
            ax.grid(axis="y", alpha=0.3)
            n_seeds = len({r.get("seed") for r in frows})
            if n_seeds > 1:
                ax.text(0.99, 0.98, f"{n_seeds} seeds", transform=ax.transAxes, ha="right", va="top", fontsize=8,
                        color="0.3")
        for ax in axes.ravel()[n:]:
            ax.set_visible(False)
        handles, lbls = axes.ravel()[0].get_legend_handles_labels()
        if handles:
            axes.ravel()[0].legend(handles, lbls, fontsize=7, loc="upper left")
        fig.suptitle(f"{title}: {name}" if title else name, fontsize=11)
        paths.append(save_figure(fig, out_dir / f"box_{m}.png"))
    return paths


def clip_limits(points: Sequence[Any], factor: float = 2.5) -> tuple[float, float] | None:
    """x limits that keep an outlier (e.g. quadrant at +400 %) from flattening the other intervals.

    ``points`` are ``(y, mean, low, high)``.  The point with the largest ``|mean|`` is an outlier
    while ``|mean|`` exceeds ``factor`` times the largest ``|low|``, ``|high|`` of the remaining
    intervals (repeated, at most half the points).  Returns ``None`` (autoscale) without
    outliers, else limits covering every remaining interval and zero, with a margin.
    """
    pts = sorted(((m, lo, hi) for _, m, lo, hi in points if np.isfinite(m)), key=lambda p: -abs(p[0]))
    n_out = 0
    while n_out < len(pts) // 2:
        rest = pts[n_out + 1:]
        extent = max(max(abs(lo), abs(hi)) for _, lo, hi in rest) if rest else 0.0
        if extent <= 0.0 or abs(pts[n_out][0]) <= factor * extent:
            break
        n_out += 1
    if n_out == 0:
        return None
    keep = pts[n_out:]
    lo = min(0.0, min(min(p) for p in keep))
    hi = max(0.0, max(max(p) for p in keep))
    pad = 0.08 * (hi - lo)
    return lo - pad, hi + pad


def _interval_points(ax, pts, lim, color, label):
    """Means with their CI; a mean beyond ``lim`` is drawn as an arrow at the edge with its value written."""
    first = True
    for y, mean, low, high in pts:
        if lim is not None and not (lim[0] <= mean <= lim[1]):
            edge = lim[1] if mean > lim[1] else lim[0]
            ax.plot(edge, y, ">" if mean > lim[1] else "<", color=color, ms=8, clip_on=False,
                    label=label if first else None)
            ax.annotate(f"{mean:+.0f} [{low:+.0f}, {high:+.0f}]", (edge, y), xytext=(-4 if mean > lim[1] else 4, 7),
                        textcoords="offset points", ha="right" if mean > lim[1] else "left", fontsize=7,
                        color=color)
        else:
            lo_c = max(low, lim[0]) if lim is not None else low
            hi_c = min(high, lim[1]) if lim is not None else high
            ax.errorbar([mean], [y], xerr=[[mean - lo_c], [hi_c - mean]], fmt="o", color=color, capsize=3, ms=5,
                        label=label if first else None)
            if lo_c != low or hi_c != high:
                ax.annotate(f"CI [{low:+.0f}, {high:+.0f}]", (hi_c if hi_c != high else lo_c, y), xytext=(0, 6),
                            textcoords="offset points", ha="right" if hi_c != high else "left", fontsize=7,
                            color=color)
        first = False


def _half_width(d):
    from ride_opt.sweep.results import t_interval

    return t_interval(d).half_width


def _change(c, metric):
    """(mean, low, high) of the change: % for continuous metrics, absolute for counts (a baseline of ~0 contacts
    makes a percentage meaningless)."""
    if c is None:
        return None, None, None
    if metric in COUNT_METRICS:
        return c.diff.mean, c.diff.ci95_low, c.diff.ci95_high
    return c.pct_mean, c.pct_ci95_low, c.pct_ci95_high


def plot_vs_baseline(summary: SweepSummary, out_dir: Path, title: str = "") -> list[Any]:
    """Interval plot of the % change against the baseline controller, paired by seed.

    Parameters
    ----------
    summary : SweepSummary
    out_dir : str or Path
    title : str

    Returns
    -------
    list of str
        ``[vs_<baseline>.png]``, or ``[]`` if no group has a baseline comparison.

    Notes
    -----
    Bump-stop contacts are shown as the absolute change (contacts per run): the passive
    seat often has none, which makes a percentage meaningless.
    """
    groups = [g for g in summary.groups if g.vs_baseline]
    metrics = [m for m in HEADLINE_METRICS if m in summary.metrics
               and any(_change(g.vs_baseline.get(m), m)[0] is not None for g in groups)][:4]
    if not groups or not metrics:
        return []
    facet_keys = [k for k in summary.group_by if k not in ("controller", "horizon")
                  and len({g.group.get(k) for g in groups}) > 1]
    facets = []
    for g in groups:
        fk = tuple(g.group.get(k) for k in facet_keys)
        if fk not in facets:
            facets.append(fk)
    ctrls = []
    for g in groups:
        lab = g.group.get("controller", "?") + (f" N={g.group['horizon']}" if g.group.get("horizon") is not None else "")
        if lab not in ctrls:
            ctrls.append(lab)
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = subplots(1, len(metrics), figsize=(3.6 * len(metrics) + 1.2, 0.55 * len(ctrls) * max(1, len(facets))
                                                       + 1.6), squeeze=False, sharey=True)
    for ax, m in zip(axes[0], metrics):
        offsets = np.linspace(-0.25, 0.25, len(facets)) if len(facets) > 1 else [0.0]
        series = []
        for fi, fk in enumerate(facets):
            pts = []
            for g in groups:
                if tuple(g.group.get(k) for k in facet_keys) != fk:
                    continue
                mean, low, high = _change(g.vs_baseline.get(m), m)
                if mean is None:
                    continue
                lab = g.group.get("controller", "?") + (f" N={g.group['horizon']}" if g.group.get("horizon") is not None
                                                         else "")
                pts.append((ctrls.index(lab) + offsets[fi], mean, low if low is not None else mean,
                            high if high is not None else mean))
            flab = ", ".join(f"{v:g} mph" if k == "speed_mph" else str(v) for k, v in zip(facet_keys, fk)) or None
            series.append((fi, flab, pts))
        lim = clip_limits([p for _, _, pts in series for p in pts])
        for fi, flab, pts in series:
            _interval_points(ax, pts, lim, colors[fi % len(colors)], flab)
        if lim is not None:
            ax.set_xlim(*lim)
        ax.axvline(0.0, color="0.3", lw=0.9)
        ax.set_yticks(range(len(ctrls)))
        ax.set_yticklabels(ctrls)
        ax.invert_yaxis() if ax is axes[0][0] else None
        name, _ = UNITS.get(m, (m, ""))
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(f"change vs {summary.baseline}, " + ("contacts per run" if m in COUNT_METRICS else "%"))
        ax.grid(axis="x", alpha=0.3)
    if len(facets) > 1:
        axes[0][0].legend(fontsize=7, loc="best")
    fig.suptitle((f"{title}: " if title else "") + f"change vs {summary.baseline} (mean, 95 % CI of paired "
                 "per-seed differences; < 0 is better; arrows: off the axis, value written)", fontsize=10)
    return [save_figure(fig, Path(out_dir) / f"vs_{summary.baseline}.png")]
