"""Result rows of a sweep: the tables and the per-group statistics.

Rows are appended to ``results.jsonl`` as each point completes (one JSON object a line,
written whole and synced; see :mod:`ride_opt.sweep.store`), so an interrupted sweep
keeps every finished point and a rerun finds them by their key.  ``results.csv`` and
``results.json`` are rebuilt from the store at the end of every run, in the sweep's
point order.

The summary groups the rows (by default by truck, design, road, speed, controller and
horizon -- the seeds are the replicates) and gives, per numeric metric, the mean, the
sample standard deviation, the 95 % confidence interval of the mean (Student t with
n - 1 degrees of freedom) and n.  Against the baseline controller (passive) the change
is computed *paired by seed*: every controller drives the same road realisations (common
random numbers), so the per-seed differences ``x_i - b_i`` carry far less scatter than
the two groups separately.  The percentage is ``100 mean(x - b) / mean(b)`` with the
t interval of the paired differences scaled the same way (the uncertainty of
``mean(b)`` in the denominator is neglected; it is second order for the CIs reported).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import stats

from ride_opt.control.diagnostics import PROBLEM_KEYS, combine, problem_text
from ride_opt.sweep.preview import PREVIEW_AXES, retained_shares
from ride_opt.sweep.spec import GROUP_KEYS, METRICS

AXIS_COLUMNS = ("index", "key", "method", "road", "speed_mph", "seed", "controller", "horizon", "truck", "design",
                "overrides", "duration_s", "dt") + PREVIEW_AXES
TRAILING_COLUMNS = ("diagnostics", "wall_s", "cpu_s", "status", "error", "worker", "version")


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if hasattr(obj, "to_dict"):
        return obj.to_dict()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def finite_or_none(obj: Any) -> Any:
    """``obj`` with NaN/inf floats replaced by None, recursively (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_none(v) for v in obj]
    return obj


def write_json(path: Path, obj: Mapping[Any, Any]) -> Path:
    """Write ``obj`` as indented strict JSON (numpy values converted, NaN -> null); returns the path."""
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    plain = finite_or_none(json.loads(json.dumps(obj, default=_json_default)))
    tmp.write_text(json.dumps(plain, indent=2, allow_nan=False) + "\n")
    os.replace(tmp, path)
    return path


def table_columns(metrics: tuple[Any, ...]) -> list[str]:
    """Column order of the result tables."""
    return list(AXIS_COLUMNS) + list(metrics) + list(TRAILING_COLUMNS)


def write_tables(out_dir: Path, rows: Sequence[Any], metrics: tuple[Any, ...]) -> dict[str, str]:
    """Write ``results.csv`` and ``results.json`` (rows in point order); returns their paths."""
    out_dir = Path(out_dir)
    cols = table_columns(metrics)
    csv_path = out_dir / "results.csv"
    tmp = csv_path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([_csv_cell(r.get(c)) for c in cols])
    os.replace(tmp, csv_path)
    json_path = write_json(out_dir / "results.json", {"columns": cols + ["traceback"], "rows": rows})
    return {"results_csv": str(csv_path), "results_json": str(json_path)}


def _csv_cell(v):
    if v is None:
        return ""
    if isinstance(v, dict):
        return json.dumps(v, sort_keys=True) if v else ""
    if isinstance(v, float):
        return repr(v)
    return v


# ------------------------------------------------------------------------------ statistics

@dataclass
class MetricStats:
    """Mean, standard deviation and 95 % t confidence interval of one metric over a group.

    Attributes
    ----------
    n : int
        Number of successful points.
    mean, std : float or None
        Sample mean and standard deviation (``ddof = 1``; None if ``n < 2``).
    ci95_low, ci95_high : float or None
        ``mean -/+ t_{0.975, n-1} std / sqrt(n)`` (None if ``n < 2``).
    minimum, maximum : float or None
    """

    n: int
    mean: float | None
    std: float | None
    ci95_low: float | None
    ci95_high: float | None
    minimum: float | None
    maximum: float | None

    @property
    def half_width(self) -> float | None:
        return None if self.ci95_high is None else 0.5 * (self.ci95_high - self.ci95_low)  # type: ignore[operator]

    def to_dict(self) -> dict[str, Any]:
        return {"n": self.n, "mean": self.mean, "std": self.std, "ci95": [self.ci95_low, self.ci95_high],
                "ci95_half_width": self.half_width, "min": self.minimum, "max": self.maximum}


def t_interval(values: Sequence[Any] | npt.NDArray[np.float64], level: float = 0.95) -> MetricStats:
    """:class:`MetricStats` of ``values`` with a Student-t interval of the mean."""
    x = np.asarray([v for v in values if v is not None], dtype=float)
    n = int(x.size)
    if n == 0:
        return MetricStats(0, None, None, None, None, None, None)
    mean = float(np.mean(x))
    if n < 2:
        return MetricStats(n, mean, None, None, None, float(x.min()), float(x.max()))
    std = float(np.std(x, ddof=1))
    h = float(stats.t.ppf(0.5 + level / 2, n - 1)) * std / math.sqrt(n)
    return MetricStats(n, mean, std, mean - h, mean + h, float(x.min()), float(x.max()))


@dataclass
class BaselineComparison:
    """Change of a metric against the baseline group, paired by seed.

    Attributes
    ----------
    n_pairs : int
    diff : MetricStats
        Statistics of the paired differences ``x_i - b_i`` (metric units).
    baseline_mean : float
        Mean of the baseline over the pairs.
    pct_mean, pct_ci95_low, pct_ci95_high : float or None
        ``100 diff / baseline_mean`` and its interval (None if the baseline mean is 0,
        e.g. no bump-stop contacts).
    """

    n_pairs: int
    diff: MetricStats
    baseline_mean: float | None
    pct_mean: float | None
    pct_ci95_low: float | None
    pct_ci95_high: float | None

    def to_dict(self) -> dict[str, Any]:
        return {"n_pairs": self.n_pairs, "diff": self.diff.to_dict(), "baseline_mean": self.baseline_mean,
                "change_pct": self.pct_mean, "change_pct_ci95": [self.pct_ci95_low, self.pct_ci95_high]}


@dataclass
class GroupSummary:
    """Statistics of one group of points (e.g. one controller on one road at one speed).

    ``n_points`` rows were found, ``n_ok`` of them successful (the statistics are over
    these), ``n_failed`` failed (``errors`` lists their distinct messages) and
    ``n_missing`` points of the group have no row at all (an interrupted run); the
    text table shows all three so that a mean over fewer seeds is never mistaken for
    the full ensemble.
    """

    group: dict
    n_points: int
    n_ok: int
    n_failed: int
    errors: list
    metrics: dict = field(default_factory=dict)
    categorical: dict = field(default_factory=dict)
    vs_baseline: dict = field(default_factory=dict)
    wall_s_mean: float | None = None
    diagnostics: dict = field(default_factory=dict)
    n_missing: int = 0

    @property
    def n_expected(self) -> int:
        return self.n_points + self.n_missing

    def label(self, keys: Sequence[Any] | None = None) -> str:
        keys = keys or [k for k in self.group]
        parts = []
        for k in keys:
            v = self.group.get(k)
            if v is None:
                continue
            parts.append(_LABELS[k](v) if k in _LABELS else str(v))
        return " ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {"group": self.group, "n_points": self.n_points, "n_ok": self.n_ok, "n_failed": self.n_failed,
                "n_missing": self.n_missing, "n_expected": self.n_expected, "errors": self.errors,
                "metrics": {k: v.to_dict() for k, v in self.metrics.items()},
                "categorical": self.categorical, "vs_baseline": {k: v.to_dict() for k, v in self.vs_baseline.items()},
                "wall_s_mean": self.wall_s_mean, "diagnostics": self.diagnostics}


_LABELS = {"speed_mph": lambda v: f"{v:g} mph", "horizon": lambda v: f"N={v}", "lookahead_m": lambda v: f"L={v:g}m",
           "sensor_noise_mm": lambda v: f"{v:g}mm", "sensor_latency_ms": lambda v: f"{v:g}ms"}


@dataclass
class SweepSummary:
    """Per-group statistics of a sweep (see the module docstring for the method).

    ``preview_shares`` (sweeps with a ``preview_source`` axis): the
    :class:`~ride_opt.sweep.preview.RetainedShare` of every preview group, the share of the
    oracle preview's gain over the baseline in ``weighted_rms_vertical_g`` it keeps.
    """

    group_by: tuple
    baseline: str
    metrics: tuple
    groups: list
    preview_shares: list = field(default_factory=list)

    def find(self, **group) -> GroupSummary | None:
        """The first group whose keys match ``group`` (e.g. ``controller="lqg"``), or None."""
        for g in self.groups:
            if all(g.group.get(k) == v for k, v in group.items()):
                return g
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"group_by": list(self.group_by), "baseline": self.baseline, "metrics": list(self.metrics),
                "method": "mean, sample std, 95 % Student-t CI of the mean over the points of each group; change % vs "
                          "baseline paired by seed, change_pct = 100 mean(x_i - b_i) / mean(b_i), negative = less "
                          "than the baseline (better for accelerations, strokes and contacts)",
                "groups": [g.to_dict() for g in self.groups],
                **({"preview_shares": [s.to_dict() for s in self.preview_shares],
                    "preview_share_method": "share = (mean b - mean x) / (mean b - mean oracle) of "
                                            "weighted_rms_vertical_g over the seeds the configuration, the baseline "
                                            "b and the oracle preview of the same MPC all have"}
                   if self.preview_shares else {})}

    def table_rows(self) -> list[Any]:
        """Flat rows (one per group) for ``summary.csv``."""
        rows = []
        for g in self.groups:
            r = dict(g.group)
            r.update(n_points=g.n_points, n_ok=g.n_ok, n_failed=g.n_failed, n_missing=g.n_missing)
            r.update({f"diag_{k}": g.diagnostics.get(k, 0) for k in PROBLEM_KEYS})
            for m, s in g.metrics.items():
                r[f"{m}_mean"] = s.mean
                r[f"{m}_std"] = s.std
                r[f"{m}_ci95_low"] = s.ci95_low
                r[f"{m}_ci95_high"] = s.ci95_high
                r[f"{m}_n"] = s.n
                c = g.vs_baseline.get(m)
                if c is not None:
                    r[f"{m}_change_pct_vs_{self.baseline}"] = c.pct_mean
                    r[f"{m}_change_pct_ci95_low"] = c.pct_ci95_low
                    r[f"{m}_change_pct_ci95_high"] = c.pct_ci95_high
            rows.append(r)
        return rows

    def text(self, metrics: Any | None = None, width: int = 120) -> str:
        """A plain-text table: mean +/- CI half-width per group and metric, (change % vs baseline, negative = better).

        Group columns that are the same in every group are left out of the labels (and named
        in a first line); the metric columns are as wide as their content, split into several
        tables if needed so that each line fits ``width`` columns.  Counts (bump-stop
        contacts) are not quoted in % of the baseline (a count of 0 makes a percentage
        meaningless): their change is the paired difference, in contacts.  ``n ok`` is the
        successful points over the points of the group; failed and missing points, and the
        controller's problem counters (fallbacks, failures, safe-law steps, ...), are noted.
        """
        metrics = [m for m in (metrics or self.metrics) if METRICS[m][2]]
        keys = [k for k in self.group_by if len({str(g.group.get(k)) for g in self.groups}) > 1]
        common = [k for k in self.group_by if k not in keys]
        labels = [g.label(keys) or "all" for g in self.groups]
        w0 = max([len("group")] + [len(s) for s in labels]) + 2
        wn = max([len("n ok")] + [len(f"{g.n_ok}/{g.n_expected}") for g in self.groups])
        cols = {}
        for m in metrics:
            cells = []
            for g in self.groups:
                st = g.metrics.get(m)
                if st is None or st.mean is None:
                    cells.append("-")
                    continue
                txt = f"{st.mean:.4g}" + (f" ±{st.half_width:.2g}" if st.half_width is not None else "")
                c = g.vs_baseline.get(m)
                if m in COUNT_METRICS:
                    if c is not None and c.diff is not None and c.diff.mean is not None:
                        txt += f" ({c.diff.mean:+.3g})"
                elif c is not None and c.pct_mean is not None:
                    txt += f" ({c.pct_mean:+.1f}%)"
                cells.append(txt)
            cols[m] = cells
        lines = []
        if common and self.groups:
            lines.append("all groups: " + (self.groups[0].label(common) or "-"))
        lines.append("(brackets: change % = 100 (x - b) / b vs the baseline b, paired by seed, negative = better; "
                     "counts: difference)")
        blocks, cur, used = [], [], w0 + wn + 2  # type: ignore[var-annotated]
        for m in metrics:
            cw = max(len(_short(m)), max((len(c) for c in cols[m]), default=1)) + 2
            if cur and used + cw > width:
                blocks.append(cur)
                cur, used = [], w0 + wn + 2
            cur.append((m, cw))
            used += cw
        if cur:
            blocks.append(cur)
        for b, block in enumerate(blocks):
            if b:
                lines.append("")
            lines.append("group".ljust(w0) + f"{'n ok':>{wn}s}  " + "".join(f"{_short(m):>{cw}s}" for m, cw in block))
            for k, (g, lab) in enumerate(zip(self.groups, labels)):
                notes = []
                if b == len(blocks) - 1:
                    if g.n_failed:
                        notes.append(f"{g.n_failed} failed: {g.errors[0]}" + (
                            f" (+{len(g.errors) - 1} other errors)" if len(g.errors) > 1 else ""))
                    if g.n_missing:
                        notes.append(f"{g.n_missing} missing")
                    probs = problem_text(g.diagnostics)
                    if probs:
                        notes.append(f"controller: {probs} over {g.n_ok} runs")
                fail = f"  [{'; '.join(notes)}]" if notes else ""
                lines.append(lab.ljust(w0) + f"{f'{g.n_ok}/{g.n_expected}':>{wn}s}  "
                             + "".join(f"{cols[m][k]:>{cw}s}" for m, cw in block) + fail)
        if self.preview_shares:
            lines += ["", f"share of the oracle preview's gain over {self.baseline} (a_w vert., paired seeds; "
                      "per-seed mean ± sd):"]
            for sh in self.preview_shares:
                lab = GroupSummary(sh.group, 0, 0, 0, []).label(keys) or "all"
                txt = "-" if sh.share is None else f"{100 * sh.share:.0f} %"
                if sh.share_seed_mean is not None and sh.share_seed_std is not None:
                    txt += f"  ({100 * sh.share_seed_mean:.0f} ± {100 * sh.share_seed_std:.0f} %)"
                lines.append(f"  {lab.ljust(w0)} {sh.n_seeds:>3d} seeds  {txt}")
        return "\n".join(lines)


#: metrics that are counts: their change vs the baseline is a difference, never a percentage
COUNT_METRICS = ("bump_stop_contacts",)


def _short(metric):
    return {"weighted_rms_vertical_g": "a_w vert. g", "weighted_rms_longitudinal_g": "a_w long. g",
            "weighted_rms_total_g": "a_w total g", "max_seat_stroke_m": "max stroke m",
            "rms_seat_stroke_m": "rms stroke m", "bump_stop_contacts": "bump-stop contacts",
            "vdv_vertical_m_s1_75": "VDV m/s^1.75", "mtvv_vertical_m_s2": "MTVV m/s^2"}.get(metric, metric)


def summarize(rows: Sequence[Any], metrics: Sequence[str] | tuple[Any, ...], group_by: Sequence[str] | tuple[Any, ...],
              baseline: str = "passive", expected: Sequence[Any] | None = None) -> SweepSummary:
    """Group result rows and compute the statistics of each metric.

    Parameters
    ----------
    rows : list of dict
        Result rows (failed rows count in ``n_failed`` and are left out of the statistics).
    metrics : sequence of str
    group_by : sequence of str
        Row columns that define a group (from :data:`ride_opt.sweep.spec.GROUP_KEYS`).
    baseline : str
        Controller the other groups are compared with (when ``controller`` is a group key).
    expected : sequence of PointSpec, optional
        Every point of the sweep: points without a row count in their group's
        ``n_missing`` (a group with no row at all is listed with ``n_points = 0``).

    Returns
    -------
    SweepSummary
    """
    group_by = tuple(group_by)
    groups: dict[Any, Any] = OrderedDict()
    missing: dict[Any, Any] = {}
    have = {r.get("key") for r in rows}
    for p in expected or ():
        gk = tuple(p.axes().get(k) for k in group_by)
        groups.setdefault(gk, [])
        if p.key not in have:
            missing[gk] = missing.get(gk, 0) + 1
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in group_by), []).append(r)
    # the columns that identify a replicate inside a group: pairs match on these
    pair_cols = ("seed",) + tuple(k for k in GROUP_KEYS if k not in group_by and k not in ("controller", "horizon"))
    out = []
    for gkey, grows in groups.items():
        ok = [r for r in grows if r.get("status") == "ok"]
        failed = [r for r in grows if r.get("status") != "ok"]
        errors = sorted({r.get("error") or "unknown error" for r in failed})
        g = GroupSummary(group=dict(zip(group_by, gkey)), n_points=len(grows), n_ok=len(ok), n_failed=len(failed),
                         errors=errors, n_missing=missing.get(gkey, 0),
                         wall_s_mean=float(np.mean([r["wall_s"] for r in ok])) if ok else None,
                         diagnostics=combine(r.get("diagnostics") or {} for r in ok))
        for m in metrics:
            if METRICS[m][2]:
                g.metrics[m] = t_interval([r.get(m) for r in ok])
            else:
                counts: dict[Any, Any] = OrderedDict()
                for r in ok:
                    counts[r.get(m)] = counts.get(r.get(m), 0) + 1
                g.categorical[m] = dict(counts)
        out.append((gkey, g, ok))

    if "controller" in group_by:
        ic = group_by.index("controller")
        ih = group_by.index("horizon") if "horizon" in group_by else None
        by_key = {gkey: ok for gkey, _, ok in out}
        for gkey, g, ok in out:
            if gkey[ic] == baseline:
                continue
            bkey = list(gkey)
            bkey[ic] = baseline
            if ih is not None:
                bkey[ih] = None
            for k in PREVIEW_AXES:  # the baseline has no preview
                if k in group_by:
                    bkey[group_by.index(k)] = None
            base = by_key.get(tuple(bkey))
            if not base:
                continue
            base_by_pair = {tuple(r.get(c) for c in pair_cols): r for r in base}
            for m in metrics:
                if not METRICS[m][2]:
                    continue
                pairs = [(r[m], base_by_pair[tuple(r.get(c) for c in pair_cols)][m]) for r in ok
                         if tuple(r.get(c) for c in pair_cols) in base_by_pair]
                pairs = [(x, b) for x, b in pairs if x is not None and b is not None]
                if not pairs:
                    continue
                x = np.array(pairs, dtype=float)
                d = t_interval(x[:, 0] - x[:, 1])
                bmean = float(np.mean(x[:, 1]))
                if bmean != 0.0:
                    s = 100.0 / bmean
                    pct = (d.mean * s, None if d.ci95_low is None else d.ci95_low * s,  # type: ignore[operator]
                           None if d.ci95_high is None else d.ci95_high * s)
                    if s < 0:  # pragma: no cover - negative baselines do not occur for ride metrics
                        pct = (pct[0], pct[2], pct[1])
                else:
                    pct = (None, None, None)  # type: ignore[assignment]
                g.vs_baseline[m] = BaselineComparison(n_pairs=len(pairs), diff=d, baseline_mean=bmean,
                                                      pct_mean=pct[0], pct_ci95_low=pct[1], pct_ci95_high=pct[2])
    shares = retained_shares(rows, group_by, baseline) if "weighted_rms_vertical_g" in metrics else []
    return SweepSummary(group_by=group_by, baseline=baseline, metrics=tuple(metrics), groups=[g for _, g, _ in out],
                        preview_shares=shares)


def write_summary(out_dir: Path, summary: SweepSummary) -> dict[str, str]:
    """Write ``summary.json`` and ``summary.csv``; returns their paths."""
    out_dir = Path(out_dir)
    jpath = write_json(out_dir / "summary.json", summary.to_dict())
    rows = summary.table_rows()
    cols: list[Any] = []
    for r in rows:
        cols.extend(c for c in r if c not in cols)
    cpath = out_dir / "summary.csv"
    with open(cpath, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([_csv_cell(r.get(c)) for c in cols])
    return {"summary_json": str(jpath), "summary_csv": str(cpath)}
