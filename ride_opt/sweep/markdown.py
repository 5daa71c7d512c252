"""A controller ensemble's summary as a markdown table (README "Choosing an MPC", reports).

The table is rendered from a sweep's ``summary.json`` (:func:`ride_opt.sweep.results.summarize`):
one row per group, best first by the mean of the ranking metric, with its 95 % Student-t
half-width, the change vs the baseline paired by seed (change % = 100 (x − b)/b, negative =
better), the largest stroke over all seeds, the mean bump-stop contacts, the controller's
problem counters summed over the seeds (:func:`ride_opt.control.diagnostics.problem_text`)
and the mean wall time of one run.  Groups with failed or missing points say so in the row.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ride_opt.control.diagnostics import problem_text

__all__ = ["ensemble_markdown"]


def _label(group):
    name = str(group.get("controller"))
    return name if group.get("horizon") is None else f"{name} (N = {group['horizon']})"


def ensemble_markdown(summary: Mapping[str, Any], metric: str = "weighted_rms_vertical_g",
                      unit_scale: float = 1.0) -> list[str]:
    """Markdown lines of a controller ensemble, best first.

    Parameters
    ----------
    summary : dict
        A sweep summary as written to ``summary.json``.
    metric : str
        The ranking metric (default the W_k weighted vertical RMS seat acceleration in g,
        ISO 2631-1 / thesis eq. 3.17).
    unit_scale : float
        Factor applied to the metric before printing.

    Returns
    -------
    list of str
    """
    groups = [g for g in summary["groups"] if metric in g.get("metrics", {})]
    groups.sort(key=lambda g: g["metrics"][metric]["mean"])
    lines = ["| controller | seeds ok / run | weighted vertical RMS, g (mean ± 95 % CI) | change % vs passive "
             "(paired, negative = better) | max stroke, cm | contacts (mean per run) | controller problem counts "
             "(sum over seeds) | wall s per run |",
             "|---|---|---|---|---|---|---|---|---|"]
    for g in groups:
        m = g["metrics"][metric]
        hw = m.get("ci95_half_width")
        value = f"{unit_scale * m['mean']:.4f}" + (f" ± {unit_scale * hw:.4f}" if hw is not None else "")
        change = (g.get("vs_baseline") or {}).get(metric, {}).get("change_pct")
        stroke = g["metrics"].get("max_seat_stroke_m", {}).get("max")
        contacts = g["metrics"].get("bump_stop_contacts", {}).get("mean")
        problems = problem_text(g.get("diagnostics") or {}) or "none"
        missing = g.get("n_failed", 0) + g.get("n_missing", 0)
        ok = f"{g['n_ok']} / {g.get('n_expected', g['n_points'])}" + (f" (**{missing} failed or missing**)"
                                                                       if missing else "")
        wall = g.get("wall_s_mean")
        lines.append(f"| {_label(g['group'])} | {ok} | {value} | "
                     f"{'' if change is None else f'{change:+.1f} %'} | "
                     f"{'–' if stroke is None else f'{100 * stroke:.2f}'} | "
                     f"{'–' if contacts is None else f'{contacts:.2f}'} | {problems} | "
                     f"{'–' if wall is None else f'{wall:.1f}'} |")
    return lines
