"""The seat-control sections of ``report.md``: Tables 5.4/5.5, §5.6, bump-stop sensitivity, the gravel
seed ensemble and the MPC benchmark suite.

Every explanation of a deviation is computed from the run's own numbers (or stated as a
condition on them), never fixed prose that a run could contradict.
"""


from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeGuard

from ride_opt.control.diagnostics import problem_text
from ride_opt.study.common import CHANGE_CONVENTION


def _pct(x, nd=1):
    return "–" if x is None else f"{x:+.{nd}f} %"


def _fmt(x, nd=4):
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def _row(table, name):
    r = table.get(name) or {}
    return None if r.get("status") == "failed" or not r else r


def controllers_section(st: object, dev: list[tuple[str, str]], ok: Callable[[dict[str, Any]], str],
                        stage_ok: Callable[[object], TypeGuard[dict[str, Any]]]) -> list[str]:
    """Markdown lines of the controller stage; appends ``(key, explanation)`` to ``dev`` for every ✗."""
    if not stage_ok(st):
        return ["## Seat controllers (Tables 5.4, 5.5)", "", f"not available: {st}", ""]
    out = ["## Seat controllers on the full truck (Tables 5.4, 5.5, §5.6)", "",
           f"Change %: {st.get('change_convention', CHANGE_CONVENTION)} (± two standard errors of the per-seed "
           "change). Every row ran the seeds listed; `weighted_nmpc` is our variant (eq. 5.29 plus the W_k "
           "terminal cost), `weighted_nmpc_thesis` the thesis' cost alone; FSO1/FSO2 are the fuzzy switch on "
           "the optimal-mount trucks of Table 4.3. Controller diagnostics are summed over every seed.", ""]
    for road, table in st["by_road"].items():
        out += [f"**{road}** (mean ± 95 % CI over seeds)", "",
                "| controller | solver | seeds ok/run | vertical g | total g | vertical change | total change | "
                "max stroke cm | contacts per seed | controller diagnostics | wall s/120 s |",
                "|---|---|---|---|---|---|---|---|---|---|---|"]
        for name, row in table.items():
            if row.get("status") == "failed":
                out.append(f"| {name} | {row.get('solver', 'own')} | 0/{row.get('seeds_requested', '?')} | "
                           f"failed: {row.get('errors')} | | | | | | | |")
                continue
            v, t = row["vertical_g"], row["total_g"]
            ci = lambda s: f"{s['ci95']:.4f}" if s["n"] > 1 else "–"  # noqa: E731

            def chg(key: str) -> str:
                c, se = row.get(f"{key}_change_pct"), row.get(f"{key}_change_se_pp")
                if c is None:
                    return "–"
                return f"{c:+.1f} %" + (f" ± {2 * se:.1f}" if len(row.get("paired_seeds") or []) > 1 else " (1 seed)")

            diag = problem_text(row.get("diagnostics") or {}) or "none"
            out.append(f"| {name} | {row.get('solver', 'own')} | {row.get('seeds_ok', v['n'])}/"
                       f"{row.get('seeds_requested', v['n'])} (seeds "
                       f"{row.get('seeds')}) | {v['mean']:.4f} ± {ci(v)} | {t['mean']:.4f} ± {ci(t)} | "
                       f"{chg('vertical')} | {chg('total')} | {100 * row['max_stroke_m']['mean']:.1f} | "
                       f"{row['bump_stop_contacts']['per_seed']} | {diag} | "
                       f"{row['wall_s_per_run'] * 120 / row['duration_s']:.1f} |")
        out.append("")
    out += ["Against the thesis (wall times: other machine and solver, not checked):", "",
            "| source | road | controller | variant | quantity | ours | thesis | diff | check |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in st.get("thesis_comparison", []):
        for key in ("vertical_change", "total_change", "vertical_g", "total_g", "max_stroke_m", "comfort_class",
                    "wall_s_120s"):
            if key not in r or r[key].get("thesis") is None:
                continue
            q = r[key]
            diff = q.get("diff_pp")
            dtxt = f"{diff:+.1f} pp" if diff is not None else _pct(q.get("diff_pct"))
            if key == "comfort_class":
                dtxt = ""
            out.append(f"| {r['table']} | {r['road']} | {r['controller']} | {r.get('variant', '')} | {key} | "
                       f"{_fmt(q['value'])} | {_fmt(q['thesis'])} | {dtxt} | {ok(q)} |")
            if q.get("within_tolerance") is False:
                dev.append((f"{r['table']} {r['road']} {r['controller']} {key} ({dtxt or q['value']})",
                            explain_controller_row(r, key, st)))
    metrics = sorted({r.get("metric") for r in st.get("thesis_comparison", []) if r.get("metric")})
    out += ["", f"Tolerance: {st.get('tolerance_rule', '')}. A change row whose tolerance is as wide as the thesis "
                "effect is 'not checked at this sample size' (with the seeds it would need).", ""]
    out += [f"Metric of the compared rows: {m}." for m in metrics] + ([""] if metrics else [])
    out += crosscheck_section(st.get("solver_crosscheck"))
    out += _bump_stops(st.get("bump_stop_sensitivity"))
    out += _ensemble(st.get("gravel_seed_ensemble"))
    return out + [""]


def crosscheck_section(cc: dict[str, Any] | None) -> list[str]:
    """The IPOPT-vs-twin table (:func:`ride_opt.study.crosscheck.solver_crosscheck`), its tolerance and verdict."""
    if not cc:
        return []
    rows = cc.get("rows") or []
    verdict = "FAILED" if cc.get("status") == "failed" else "passed"
    out = [f"**Solver cross-check** ({verdict}): a row whose solver is an SQP twin was simulated by the converged "
           "SQP controller that solves the same NLP; here IPOPT itself drives the same seeds "
           f"(per-seed vertical weighted RMS; tolerance ±{cc.get('tolerance', float('nan')):.2g}, "
           f"{cc.get('tolerance_rule', '')}):", "",
           "| controller | twin | road | seed | s | IPOPT vertical g | twin vertical g | relative difference | "
           "IPOPT status | twin status | IPOPT CPU s | twin CPU s | check |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = r.get("relative_difference")
        out.append(f"| {r['controller']} | {r['twin']} | {r['road']} | {r['seed']} | {r['duration_s']:g} | "
                   f"{_fmt(r.get('ipopt_vertical_g'), 6)} | {_fmt(r.get('twin_vertical_g'), 6)} | "
                   f"{'–' if d is None else f'{d:+.2e}'} | {r.get('ipopt_status')} | {r.get('twin_status')} | "
                   f"{_fmt(r.get('ipopt_cpu_s'), 3)} | {_fmt(r.get('twin_cpu_s'), 3)} | "
                   f"{'✓' if r.get('within_tolerance') else '✗'}{' (' + r['note'] + ')' if r.get('note') else ''} |")
    if cc.get("status") == "failed":
        out += ["", f"Cross-check FAILED: {cc.get('error')}"]
    return out + [""]


def explain_controller_row(r: dict[str, Any], key: str, st: dict[str, Any]) -> str:
    """Why a controller row misses the thesis, from this run's numbers (conditional where it is an inference)."""
    road, name = r["road"], r["controller"]
    table = st["by_road"][road]
    row = _row(table, name) or {}
    parts = []
    contacts = row.get("bump_stop_contacts", {}).get("mean")
    passive = _row(table, "passive") or {}
    if contacts or passive.get("bump_stop_contacts", {}).get("mean"):
        parts.append(f"{contacts:.1f} bump-stop contacts per seed (passive {passive.get('bump_stop_contacts', {}).get('mean', 0):.1f})")
    if road == "gravel":
        parts.append("our gravel road follows Wong's PSD exactly while the thesis' generator (Table 3.3) is 1.6x "
                     "rougher at 40 mph, and the bump-stop curve is not published: results that depend on stop "
                     "impacts move with it (bump-stop table below)")
    q = r.get(key) or {}
    if key.endswith("_change") and q.get("value") is not None and q.get("thesis") is not None:
        same = q["value"] * q["thesis"] > 0 if q["thesis"] else None
        parts.append(f"ours {q['value']:+.1f} % vs thesis {q['thesis']:+.1f} %"
                     + ("" if same is None else (": same direction" if same else ": opposite direction")))
    if name.startswith("FSO"):
        fz = _row(table, "fuzzy") or {}
        if fz.get("total_change_pct") is not None and row.get("total_change_pct") is not None:
            parts.append(f"FSO = fuzzy switch ({fz['total_change_pct']:+.1f} % alone in this run) on the optimal-mount "
                         f"truck; the remaining {row['total_change_pct'] - fz['total_change_pct']:+.1f} pp come from "
                         "the mounts, whose gain in Table 4.3 is compared there")
    if name == "quadrant" and road == "gravel":
        bs = (st.get("bump_stop_sensitivity") or {}).get("curves") or {}
        vals = {lab: c["controllers"].get("quadrant", {}).get("total_g") for lab, c in bs.items()}
        vals = {k: v for k, v in vals.items() if v is not None}
        if vals:
            parts.append("quadrant total g by bump-stop curve: " + ", ".join(f"{k} {v:.3f}" for k, v in vals.items()))
    if name.startswith("weighted_nmpc"):
        a, b, n = _row(table, "weighted_nmpc_thesis"), _row(table, "weighted_nmpc"), _row(table, "nmpc")
        if a and b and n:
            parts.append(f"vertical g in this run: eq. 5.29 cost {a['vertical_g']['mean']:.4f}, with terminal cost "
                         f"{b['vertical_g']['mean']:.4f}, plain NMPC {n['vertical_g']['mean']:.4f} (W_k's memory, "
                         "0.4 Hz, is much longer than the 0.1 s horizon)")
    diag = problem_text(row.get("diagnostics") or {})
    if diag:
        parts.append(f"controller diagnostics over the seeds: {diag}")
    if not row.get("seeds") or len(row.get("seeds", [])) < 2:
        parts.append("one seed: no seed scatter in the tolerance")
    return "; ".join(parts) + "."


def _bump_stops(bs):
    if not isinstance(bs, dict) or "curves" not in bs:
        return []
    out = [f"How the gravel results move with the (unpublished) bump-stop curve ({bs['seeds']} seeds x "
           f"{bs['duration_s']:g} s; vertical g, change % vs passive, contacts per run):", "",
           "| bump stop | passive | skyhook | fuzzy | quadrant | quadrant total g |", "|---|---|---|---|---|---|"]
    for label, v in bs["curves"].items():
        c = v["controllers"]
        cells = [f"{c['passive'].get('vertical_g', float('nan')):.4f}"]
        for n in ("skyhook", "fuzzy", "quadrant"):
            x = c.get(n, {})
            cells.append("failed" if "vertical_g" not in x else
                         f"{x['vertical_g']:.4f} ({_pct(x.get('vertical_change_pct'), 0)}, {x['contacts_per_run']:.0f})")
        cells.append(_fmt(c.get("quadrant", {}).get("total_g")))
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    # which curve comes closest to the thesis, from this table (not fixed prose)
    sky = {lab: v["controllers"].get("skyhook", {}).get("vertical_change_pct") for lab, v in bs["curves"].items()}
    quad = {lab: v["controllers"].get("quadrant", {}).get("total_g") for lab, v in bs["curves"].items()}
    sky = {k: x for k, x in sky.items() if x is not None}
    quad = {k: x for k, x in quad.items() if x is not None}
    notes = []
    if quad:
        k = min(quad, key=lambda lab: abs(quad[lab] - 0.53))
        notes.append(f"closest to the thesis' quadrant total (0.53 g, Table 5.5): {k} ({quad[k]:.3f} g)")
    if sky:
        k = min(sky, key=lambda lab: abs(sky[lab] - 14.0))
        notes.append(f"closest to the thesis' skyhook change (+14 %, §5.6): {k} ({sky[k]:+.1f} %)")
    return out + ["", "In this run: " + "; ".join(notes) + "." if notes else "", ""]


def _ensemble(ens):
    if not ens:
        return []
    if ens.get("status") == "failed":
        return [f"Gravel seed ensemble: failed: {ens.get('error')}", ""]
    p = ens.get("parameters") or {}
    out = [f"**Gravel seed ensemble** ({p.get('seeds')} seeds x {p.get('duration_s')} s at {p.get('speed_mph')} mph, "
           "every controller on the same seeds; mean ± 95 % Student-t CI; change % vs passive paired by seed with its "
           "95 % CI, negative = better):", "",
           "| controller | solver | n ok | failed | vertical g | total g | vertical change % [95 % CI] | "
           "total change % [95 % CI] | contacts | controller diagnostics |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, c in (ens.get("controllers") or {}).items():
        if not c.get("n"):
            out.append(f"| {name} | {c.get('solver', 'own')} | 0 | {c.get('n_failed')} | failed: "
                       f"{(c.get('errors') or ['?'])[0]} | | | | | |")
            continue

        def ms(m: str) -> str:
            s = c.get(m) or {}
            h = s.get("ci95_half_width")
            return f"{s.get('mean', float('nan')):.4f}" + (f" ± {h:.4f}" if h is not None else "")

        def chg(m: str) -> str:
            x = (c.get("change_pct_vs_passive") or {}).get(m)
            if not x or x.get("change_pct") is None:
                return "–"
            lo, hi = x.get("change_pct_ci95") or [None, None]
            return f"{x['change_pct']:+.1f}" + (f" [{lo:+.1f}, {hi:+.1f}]" if lo is not None else "")

        out.append(f"| {name} | {c.get('solver', 'own')} | {c['n']} | {c.get('n_failed', 0)} | "
                   f"{ms('weighted_rms_vertical_g')} | "
                   f"{ms('weighted_rms_total_g')} | {chg('weighted_rms_vertical_g')} | {chg('weighted_rms_total_g')} | "
                   f"{(c.get('bump_stop_contacts') or {}).get('mean', float('nan')):.2f} | "
                   f"{problem_text(c.get('diagnostics') or {}) or 'none'} |")
    return out + [""]


#: what the mpc-bench counters mean (the controllers' own definitions)
MPC_COUNTER_DEFINITIONS = (
    "The same rule and counters for every MPC variant (ride_opt.control.mpc.fallback): soft_steps: the hard "
    "stroke bound E.12 was unreachable (or its solve did not converge) and the converged exact-penalty problem "
    "(L1 slack, the minimum-violation plan) was applied; safe_law: neither converged and the safe law (c_max "
    "within 80 % of z_lim, else c_passive) was applied; fallbacks: steps not answered by the regular problem "
    "(soft or safe law); failures: steps with no usable solution. A non-converged iterate is never applied.")


def mpc_section(st: object, stage_ok: Callable[[object], TypeGuard[dict[str, Any]]]) -> list[str]:
    if not stage_ok(st):
        return ["## MPC benchmarks", "", f"not available: {st}", ""]
    rows = st.get("results") or []
    out = ["## MPC benchmark suite (problems/mpc)", "",
           "| problem | variant | N | vertical g | change vs passive | max stroke cm | contacts | median ms | p99 ms | "
           "fallbacks | failures |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r.get('problem')} | {r.get('variant')} | {r.get('horizon')} | {_fmt(r.get('vertical_g'))} | "
                   f"{_pct(r.get('change_vs_passive_pct'))} | {100 * (r.get('max_stroke_m') or 0):.2f} | "
                   f"{r.get('bump_stop_contacts')} | {_fmt(r.get('median_solve_ms'), 3)} | "
                   f"{_fmt(r.get('p99_solve_ms'), 3)} | {r.get('fallbacks')} | {r.get('failures')} |")
    out += ["", f"Change %: {CHANGE_CONVENTION}. {MPC_COUNTER_DEFINITIONS}"]
    with_fb = [r for r in rows if r.get("fallbacks") or r.get("failures")]
    if with_fb:
        out += ["", "In this run: " + "; ".join(
            f"{r['problem']} {r['variant']}: {r.get('fallbacks')} fallbacks, {r.get('failures')} failures of "
            f"{(r.get('diagnostics') or {}).get('solves', '?')} steps, with {r.get('bump_stop_contacts')} bump-stop "
            f"contacts and max stroke {100 * (r.get('max_stroke_m') or 0):.1f} cm" for r in with_fb) + "."]
    for n in st.get("notes") or []:
        out += [f"- {n}"]
    return out + [""]
