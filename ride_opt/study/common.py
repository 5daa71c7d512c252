"""Small helpers shared by the study stages: reference objects, progress lines, parallel runs."""

import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
import multiprocessing

import numpy as np


def ref(value, thesis, unit, tolerance_pct=None):
    """A reproduced number: ``{"value", "thesis", "diff_pct", "unit"}`` (diff relative to the thesis)."""
    value = None if value is None else float(value)
    out = {"value": value, "thesis": thesis, "diff_pct": None, "unit": unit}
    if value is not None and isinstance(thesis, (int, float)) and thesis not in (0, None):
        out["diff_pct"] = 100.0 * (value / float(thesis) - 1.0)
    if tolerance_pct is not None and out["diff_pct"] is not None:
        out["tolerance_pct"] = tolerance_pct
        out["within_tolerance"] = abs(out["diff_pct"]) <= tolerance_pct
    return out


def ref_pp(value_pct, thesis_pct, tolerance_pp=None):
    """A reproduced percentage: the difference is in percentage points (``diff_pp``)."""
    out = {"value": None if value_pct is None else float(value_pct), "thesis": thesis_pct, "unit": "%",
           "diff_pct": None, "diff_pp": None}
    if value_pct is not None and thesis_pct is not None:
        out["diff_pp"] = float(value_pct) - float(thesis_pct)
    if tolerance_pp is not None and out["diff_pp"] is not None:
        out["tolerance_pp"] = tolerance_pp
        out["within_tolerance"] = abs(out["diff_pp"]) <= tolerance_pp
    return out


def seed_accounting(runs):
    """How many of a group's runs (seeds) succeeded: ``{"seeds_requested", "seeds_ok", "seeds_failed", "failed"}``.

    ``failed`` lists ``{"seed", "error"}`` of every failed run, so an average over the
    successful seeds always says how many it left out and why.
    """
    failed = [{"seed": r["spec"].get("seed"), "error": r.get("error")} for r in runs if r.get("status") != "ok"]
    return {"seeds_requested": len(runs), "seeds_ok": len(runs) - len(failed), "seeds_failed": len(failed),
            "failed": failed}


#: the one sign convention for "% vs baseline" in every table, JSON key and header
CHANGE_CONVENTION = "change % = 100 (ours - baseline) / baseline, negative = better (less acceleration)"


def change_pct(baseline, value):
    """Change in % against ``baseline``: ``100 (value - baseline) / baseline``, negative = better.

    The thesis prints the opposite sign ("% improvement"); compare with ``-improvement``.
    """
    return 100.0 * (value / baseline - 1.0)


def print_rounding_pp(printed):
    """Half a unit of the last printed digit of a thesis percentage (``14`` -> 0.5, ``8.3`` -> 0.05)."""
    text = repr(float(printed)).rstrip("0").rstrip(".") if float(printed) != int(printed) else str(int(printed))
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


def rounding_tolerance_pct(thesis_value, stats=None):
    """Tolerance (%) of our number against a printed thesis value.

    Half a unit of the thesis' last printed digit, relative to the value, plus -- for a
    seed mean -- two standard errors of our mean (``stats`` from :func:`mean_ci`).
    """
    tol = 100.0 * print_rounding_pp(thesis_value) / abs(float(thesis_value))
    if stats and stats.get("n", 0) > 1 and stats.get("mean"):
        tol += 200.0 * stats["std"] / (abs(stats["mean"]) * math.sqrt(stats["n"]))
    return tol


def paired_change(base, ours):
    """Change % of ``ours`` against ``base`` on the seeds both ran (paired), with its seed scatter.

    Parameters
    ----------
    base, ours : dict
        ``{seed: value}``.

    Returns
    -------
    dict
        ``change_pct`` (100 (mean ours - mean base) / mean base over the common seeds),
        ``se_pp`` (standard error of the per-seed change, pp; 0 for one seed), ``seeds``.
    """
    seeds = sorted(set(base) & set(ours))
    if not seeds:
        return {"change_pct": None, "se_pp": None, "seeds": []}
    b = np.array([base[s] for s in seeds], dtype=float)
    x = np.array([ours[s] for s in seeds], dtype=float)
    per = 100.0 * (x / b - 1.0)
    se = float(np.std(per, ddof=1) / math.sqrt(per.size)) if per.size > 1 else 0.0
    return {"change_pct": float(100.0 * (x.mean() / b.mean() - 1.0)), "se_pp": se, "seeds": seeds}


def mean_ci(values, confidence=0.95):
    """Mean, standard deviation and half-width of the Student-t confidence interval."""
    import scipy.stats

    x = np.asarray(values, dtype=float)
    n = x.size
    mean = float(np.mean(x))
    std = float(np.std(x, ddof=1)) if n > 1 else 0.0
    half = float(scipy.stats.t.ppf(0.5 + confidence / 2, n - 1) * std / math.sqrt(n)) if n > 1 else float("nan")
    return {"mean": mean, "std": std, "ci95": half, "n": int(n)}


class Progress:
    """One line per stage with elapsed time, and a progress bar for long loops (stderr)."""

    def __init__(self, stream=None, enabled=True):
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.stage_t0 = self.t0

    def elapsed(self):
        return time.perf_counter() - self.t0

    def start(self, name):
        self.stage_t0 = time.perf_counter()
        self._print(f"[{self.elapsed():7.1f} s] {name} ...")

    def done(self, name, extra=""):
        dt = time.perf_counter() - self.stage_t0
        self._print(f"[{self.elapsed():7.1f} s] {name} done in {dt:.1f} s {extra}".rstrip())

    def bar(self, label, k, n):
        """A progress bar on a terminal; on a log file, a line at every quarter (with the ETA)."""
        if not self.enabled:
            return
        width = 30
        fill = int(width * k / max(n, 1))
        elapsed = time.perf_counter() - self.stage_t0
        eta = elapsed / max(k, 1) * (n - k)
        text = f"    {label} [{'#' * fill}{'.' * (width - fill)}] {k}/{n}, ETA {eta:.0f} s"
        if getattr(self.stream, "isatty", lambda: False)():
            self.stream.write("\r" + text + ("\n" if k >= n else ""))
        elif k == n or k * 4 // max(n, 1) != (k - 1) * 4 // max(n, 1):
            self.stream.write(text + "\n")
        self.stream.flush()

    def _print(self, text):
        if self.enabled:
            print(text, file=self.stream, flush=True)


def parallel_map(fn, items, workers=None, progress=None, label="runs"):
    """Map ``fn`` over ``items`` in a process pool (spawn context), keeping the order."""
    items = list(items)
    workers = workers or min(os.cpu_count() or 1, len(items)) or 1
    results = [None] * len(items)
    if workers <= 1 or len(items) <= 1:
        for k, it in enumerate(items):
            results[k] = fn(it)
            if progress:
                progress.bar(label, k + 1, len(items))
        return results
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as ex:
        futures = {ex.submit(fn, it): k for k, it in enumerate(items)}
        done = 0
        from concurrent.futures import as_completed

        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            done += 1
            if progress:
                progress.bar(label, done, len(items))
    return results
