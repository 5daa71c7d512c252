"""Figures of a sweep (matplotlib, Agg backend); each function writes PNGs and returns their paths.

* :func:`plot_metric_boxes` -- one figure per metric: a panel per road/speed/design/truck,
  a box of the per-seed values per controller, the points themselves, and the mean with
  its 95 % confidence interval.
* :func:`plot_vs_baseline` -- the change of the main metrics against the passive seat,
  % with the 95 % CI of the paired per-seed differences, one row per controller.
* :func:`plot_ensemble_distribution` -- one metric of a controller ensemble: every seed, its box
  and the mean with its 95 % t CI, and the change vs the baseline paired by seed with its CI.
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


def _group_label(group: dict[str, Any]) -> str:
    """``controller`` or ``controller N=h`` of a summary group."""
    h = group.get("horizon")
    return str(group.get("controller", "?")) + (f" N={h}" if h is not None else "")


def plot_ensemble_distribution(rows: Sequence[dict[str, Any]], summary: SweepSummary, path: str | Path,
                               metric: str = "weighted_rms_vertical_g", title: str = "") -> str:
    """Per-controller distribution of a metric over the seeds of an ensemble, with the 95 % t intervals.

    Two panels, one row per controller (the summary's group order), sharing the controller
    axis.  Left: the metric of every seed (dots), its box (quartiles) and the mean with the
    95 % Student-t interval of :attr:`GroupSummary.metrics` (:func:`ride_opt.sweep.results.t_interval`),
    the baseline's mean as a dashed line.  Right: the change against the baseline paired by
    seed, ``100 (x_i - b_i) / mean(b)`` per seed (so the dots average to the summary's
    ``change_pct``), with the interval of :class:`~ride_opt.sweep.results.BaselineComparison`.
    Both statistics are the summary's own (no second computation); a mean beyond the right
    panel's clipped axis (:func:`clip_limits`) is an arrow with its value written, seeds beyond
    it are counted.

    Parameters
    ----------
    rows : sequence of dict
        The ensemble's result rows (``controller``, ``horizon``, ``seed``, ``status`` and
        ``metric``); failed rows are counted in the labels (``n ok/n``), not drawn.
    summary : SweepSummary
        :func:`ride_opt.sweep.results.summarize` of ``rows`` grouped by controller (and horizon);
        one road/speed/truck/design.
    path : str or Path
        Output PNG.
    metric : str
        A numeric metric of ``summary.metrics``.
    title : str
        Figure title (e.g. ``"gravel 40 mph, 20 seeds x 120 s"``).

    Returns
    -------
    str
        The PNG path.

    Raises
    ------
    ParameterError
        If ``metric`` is not a numeric metric of the summary, the summary is not grouped by
        controller or holds several roads/speeds/designs.
    """
    from ride_opt.errors import ParameterError
    from ride_opt.sweep.spec import GROUP_KEYS

    if metric not in summary.metrics or not METRICS[metric][2]:
        raise ParameterError("metric", metric, f"a numeric metric of the summary {list(summary.metrics)}")
    if "controller" not in summary.group_by:
        raise ParameterError("summary", list(summary.group_by), "a summary grouped by controller")
    facet = [k for k in summary.group_by if k not in ("controller", "horizon")]
    if len({tuple(g.group.get(k) for k in facet) for g in summary.groups}) > 1:
        raise ParameterError("summary", "several roads/speeds/designs", "the groups of one road, speed and design")
    base = summary.baseline
    pair_cols = ("seed",) + tuple(k for k in GROUP_KEYS if k not in summary.group_by
                                  and k not in ("controller", "horizon"))

    def key(r: dict[str, Any]) -> tuple[Any, ...]:
        return tuple(r.get(c) for c in pair_cols)

    ok = [r for r in rows if r.get("status") == "ok" and r.get(metric) is not None]
    base_rows = {key(r): float(r[metric]) for r in ok if r.get("controller") == base}
    groups = list(summary.groups)
    labels = [f"{_group_label(g.group)} ({g.n_ok}/{g.n_expected})" for g in groups]
    values, changes = [], []
    for g in groups:
        mine = [r for r in ok if r.get("controller") == g.group.get("controller")
                and r.get("horizon") == g.group.get("horizon")]
        values.append(np.array([float(r[metric]) for r in mine]))
        c = g.vs_baseline.get(metric)
        if c is None or not c.baseline_mean:
            changes.append(np.array([]))
            continue
        changes.append(np.array([100.0 * (float(r[metric]) - base_rows[key(r)]) / c.baseline_mean for r in mine
                                 if key(r) in base_rows]))
    y = np.arange(len(groups))
    name, unit = UNITS.get(metric, (metric, ""))
    fig, (ax0, ax1) = subplots(1, 2, figsize=(13.0, 0.42 * len(groups) + 2.2), sharey=True,
                               gridspec_kw={"width_ratios": (1.0, 1.15)})
    rng = np.random.default_rng(0)   # vertical jitter of the dots only
    box = {"orientation": "horizontal", "widths": 0.5, "showfliers": False, "patch_artist": True, "manage_ticks": False,
           "boxprops": {"facecolor": "#dbe7f3", "edgecolor": "#4a6f96"}, "medianprops": {"color": "#1f3f66"},
           "whiskerprops": {"color": "#4a6f96"}, "capprops": {"color": "#4a6f96"}}
    has = [len(v) >= 3 for v in values]
    if any(has):
        ax0.boxplot([v for v, h in zip(values, has) if h], positions=y[np.array(has)], **box)
    for k, (g, v) in enumerate(zip(groups, values)):
        if len(v):
            ax0.plot(v, k + rng.uniform(-0.18, 0.18, len(v)), "o", ms=3, color="0.35", alpha=0.6, zorder=3)
        st = g.metrics.get(metric)
        if st is not None and st.mean is not None:
            lo = st.mean if st.ci95_low is None else st.ci95_low
            hi = st.mean if st.ci95_high is None else st.ci95_high
            ax0.errorbar([st.mean], [k - 0.3], xerr=[[st.mean - lo], [hi - st.mean]], fmt="D", ms=5, color="#c0392b",
                         capsize=3, zorder=4, label="mean ± 95 % t CI" if k == 0 else None)
    bg = summary.find(controller=base)
    if bg is not None and bg.metrics.get(metric) is not None and bg.metrics[metric].mean is not None:
        ax0.axvline(bg.metrics[metric].mean, color="0.4", ls="--", lw=0.9, zorder=1, label=f"{base} mean")
    allv = np.concatenate([v for v in values if len(v)]) if any(len(v) for v in values) else np.array([])
    if allv.size and allv.min() > 0 and allv.max() / allv.min() > 3.0:
        ax0.set_xscale("log")   # one controller far off must not flatten the others
        ax0.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 3.0, 5.0)))
        ax0.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%.3g"))
        ax0.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax0.set_yticks(y)
    ax0.set_yticklabels(labels)
    ax0.set_ylim(len(groups) - 0.4, -0.6)
    ax0.set_xlabel(f"{name}, {unit} (one dot per seed)")
    ax0.set_title(f"{name} per seed\nbox = quartiles, diamond = mean ± 95 % Student-t CI", fontsize=9)
    ax0.legend(loc="lower right", fontsize=7)
    ax0.grid(axis="x", alpha=0.3)
    pts = []
    for k, g in enumerate(groups):
        c = g.vs_baseline.get(metric)
        if c is not None and c.pct_mean is not None:
            pts.append((k - 0.3, c.pct_mean, c.pct_mean if c.pct_ci95_low is None else c.pct_ci95_low,
                        c.pct_mean if c.pct_ci95_high is None else c.pct_ci95_high))
    means = {round(p[0] + 0.3): p[1] for p in pts}
    # the axis holds every seed of every controller but the outliers (their mean far beyond the others' seeds)
    lim = clip_limits([(p[0], p[1], min(p[2], float(np.min(changes[round(p[0] + 0.3)]))),
                        max(p[3], float(np.max(changes[round(p[0] + 0.3)])))) if len(changes[round(p[0] + 0.3)])
                       else p for p in pts])
    # a box whose mean is off the clipped axis is not drawn (its arrow carries the mean and CI)
    has = [len(v) >= 3 and (lim is None or lim[0] <= means.get(k, 0.0) <= lim[1]) for k, v in enumerate(changes)]
    if any(has):
        ax1.boxplot([v for v, h in zip(changes, has) if h], positions=y[np.array(has)], **box)
    for k, v in enumerate(changes):
        if not len(v):
            continue
        inside = v if lim is None else v[(v >= lim[0]) & (v <= lim[1])]
        ax1.plot(inside, k + rng.uniform(-0.18, 0.18, len(inside)), "o", ms=3, color="0.35", alpha=0.6, zorder=3)
        if lim is not None and len(inside) < len(v) and has[k]:
            side = "left" if np.any(v < lim[0]) and not np.any(v > lim[1]) else "right"
            ax1.annotate(f"{len(v) - len(inside)} of {len(v)} seeds off the axis", (lim[0 if side == "left" else 1], k),
                         xytext=(3 if side == "left" else -3, -6), textcoords="offset points", ha=side, va="top",
                         fontsize=7, color="0.3")
    _interval_points(ax1, pts, lim, "#c0392b", "mean ± 95 % t CI (paired)")
    if lim is not None:
        ax1.set_xlim(*lim)
    ax1.axvline(0.0, color="0.3", lw=0.9)
    for k, g in enumerate(groups):
        if g.group.get("controller") == base:
            ax1.text(0.0, k, f"  baseline ({base})", va="center", ha="left", fontsize=7, color="0.3")
    ax1.set_yticks(y)   # the boxes of this panel must not replace the controller labels
    ax1.set_ylim(len(groups) - 0.4, -0.6)
    ax1.set_xlabel(f"{name} change vs {base}, % (< 0 is better; arrow: off the axis, value written)")
    ax1.set_title(f"change vs {base}, paired by seed\ndot = 100 (x_i - b_i) / mean b, circle = mean change ± 95 % t CI",
                  fontsize=9)
    ax1.legend(loc="lower right", fontsize=7)
    ax1.grid(axis="x", alpha=0.3)
    n_seeds = len({r.get("seed") for r in rows})
    fig.suptitle((f"{title}: " if title else "") + f"{name} over {n_seeds} road seeds per controller "
                 "(every controller on the same seeds; labels: seeds ok / seeds run)", fontsize=10)
    return save_figure(fig, Path(path), rect=(0, 0, 1, 0.97))
