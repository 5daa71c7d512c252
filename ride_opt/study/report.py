"""``report.md`` of ``ride-opt reproduce``: the thesis tables side by side with ours, figures, deviations."""


from __future__ import annotations

import os
from typing import Any, TypeGuard

from ride_opt.study.common import CHANGE_CONVENTION, NOT_CHECKED, write_files_atomically
from ride_opt.study.report_control import _fmt, controllers_section, mpc_section

# Why a number deviates beyond its tolerance: model facts that do not depend on the run (each names what it
# explains); explanations that depend on the run's numbers are computed where the row is written.
EXPLANATIONS = {
    "modes:13": "Mode 13 (tractor pitch about the fifth wheel) depends on the tractor frame's heave-pitch coupling: "
                "with m_t and I_t about the frame CG (model.tractor_inertia = \"about_cg\", default, B.37-B.38) the "
                "coupling is 0; the literal uniform-frame integral of B.12 (\"uniform_frame\", 2080.65 kg m, mass "
                "centre 0.55 m behind the CG) raises the mode by ~4.5 %.",
    "modes:2:damping": "Mode 2 (54 Hz cab pitch about the rear mount) is damped by c_cf, printed as 227000 N s/m; "
                       "we read 2270 (the printed value damps the mode heavily, see the line below the table).",
    "ride:longitudinal_g": "The fore-aft seat acceleration is the seat height above the cab CG (ds = 1.0 m, printed "
                         "with a footnote mark) times the cab pitch acceleration; the sensitivity table below shows "
                         "how it grows with ds.",
    "ride:comfort_class": "The ISO 2631-1 class follows the total weighted RMS; see the total_g and longitudinal_g "
                          "rows of the same road.",
    "ride:total_g": "The total is the root sum of squares of the vertical and fore-aft channels (eq. 3.18): it "
                    "follows the vertical_g and longitudinal_g rows of the same road.",
    "ride:gravel": "Our gravel road follows Wong's PSD exactly; the thesis' own generator (eq. 3.13-3.14, "
                   "Table 3.3) is rougher (1.6x Wong's PSD at 40 mph), so every gravel level is lower here.",
    "ride:max_seat_stroke_m": "Our roads are generated from Wong's PSD exactly; the thesis' own generator "
                              "(Table 3.3) is rougher (1.6x Wong's PSD at 40 mph), so its seat stroke and "
                              "bump-stop contacts are larger.",
}

#: tolerance of each table and its reason (printed under the table)
TOLERANCES = {
    "4.1": "frequency 1.5 %, damping ratio 10 %: the calibration targets (the parameters the thesis does not publish "
           "are fitted to Table 4.1, see README 'Calibration'), wider than the printed precision (2-3 digits)",
    "3.5": "0.05 %: the calibration target (loads printed to 0.1 N)",
    "C": "1 %: closed forms of app. C from the printed section properties (3 significant figures)",
    "4.2": "half a unit of the thesis' last printed digit + two standard errors of our seed mean (time domain); "
           "the frequency domain is exact (no scatter)",
}


def _pct(x):
    return "–" if x is None else f"{x:+.1f} %"


#: a deviation without a recorded model cause is still listed (never hidden)
UNEXPLAINED = "outside its tolerance; no model difference recorded for it (reported as measured)"


def _ok(r):
    """``"✓ (±1.5 %)"`` / ``"✗ (±0.6 pp)"``: the check and the tolerance it was made against."""
    w = r.get("within_tolerance") if isinstance(r, dict) else None
    if w is None and isinstance(r, dict) and r.get("check") == NOT_CHECKED:
        need = r.get("seeds_needed")
        return (f"{NOT_CHECKED} (±{r['tolerance_pp']:.2g} pp covers the thesis' {r['thesis']:+g} %; "
                + (f"needs ≥ {need} seeds, has {r.get('seeds')})" if need else "no seed count can: print rounding)"))
    if w is None:
        return "not checked"
    tol = r.get("tolerance_pct")
    tol = f"±{tol:.2g} %" if tol is not None else (f"±{r['tolerance_pp']:.2g} pp" if r.get("tolerance_pp") is not None
                                                  else r.get("tolerance", ""))
    return f"{'✓' if w else '✗'} ({tol})"


def write_report(results: dict[str, Any], out_dir: str) -> str:
    """Write ``out_dir/report.md`` (atomically) from ``results``; returns its path."""
    path = os.path.join(out_dir, "report.md")
    write_files_atomically({path: report_text(results, out_dir)})
    return path


#: the stages of results.json that have a section of the report
_STAGE_SECTIONS = ("modes", "static_loads", "beaming", "ride", "design", "rls", "controllers", "mpc")


def partial_line(results: dict[str, Any]) -> str | None:
    """The line at the top of the report of an interrupted run (``results["partial"]``), else None."""
    if not results.get("partial"):
        return None
    done = results.get("stages_done") or []
    what = (f"interrupted by {results['interrupted_by']} during stage `{results.get('stage_interrupted')}`"
            if results.get("interrupted_by") else "not finished (the run is going on, or was killed)")
    return (f"**PARTIAL RUN**: {what}; {len(done)} stage(s) finished"
            + (f" ({', '.join(done)})" if done else "") + ". Finish it with `ride-opt reproduce --out DIR "
            + ("--quick " if (results.get("meta") or {}).get("quick") else "") + "--resume` (the same flags).")


def report_text(results: dict[str, Any], out_dir: str) -> str:
    """The text of report.md for ``results`` (the figures listed are those in ``out_dir/figures``)."""
    lines = ["# ride_opt: reproduction of the thesis (J. Roy, Clemson 2015)", ""]
    partial = partial_line(results)
    if partial:
        lines += [partial, ""]
        results = {**results, **{k: "not run yet (the run was interrupted)" for k in _STAGE_SECTIONS
                                 if results.get(k) is None}}
    meta = results.get("meta") or {}
    lines += [f"Run: {'quick' if meta.get('quick') else 'full'}; ride_opt {meta.get('versions', {}).get('ride_opt')}, "
              f"CasADi {meta.get('versions', {}).get('casadi')}; total wall time "
              f"{(results.get('timing') or {}).get('total_wall_s', 0):.0f} s, CPU "
              f"{(results.get('timing') or {}).get('total_cpu_s') or 0:.0f} s (user + sys, workers included) at load "
              f"{((meta.get('load_average') or {}).get('start') or ['?'])[0]}.", "",
              "Columns: ours, thesis, difference, and the check ✓/✗ with the tolerance it was made against "
              "(✓: |difference| <= tolerance); each table states where its tolerance comes from. "
              f"Sign of every '% vs baseline': {CHANGE_CONVENTION}; the thesis prints '% improvement' (+ = better), "
              "shown here with its sign turned.", ""]
    from ride_opt.study.report_thesis import METRICS_USED, sensitivity_lines

    lines += ["## How each compared quantity is computed", "", "| quantity | our metric | why it is the thesis' method |",
              "|---|---|---|"] + [f"| {q} | {m} | {w} |" for q, m, w in METRICS_USED] + [""]
    deviations: list[tuple[str, str]] = []
    lines += _modes(results.get("modes"), deviations)
    lines += _static(results.get("static_loads"), deviations)
    lines += _beaming(results.get("beaming"), deviations)
    lines += _ride(results.get("ride"), deviations)
    lines += _design(results.get("design"), deviations)
    lines += _rls(results.get("rls"))
    lines += controllers_section(results.get("controllers"), deviations, _ok, _stage_ok)
    lines += mpc_section(results.get("mpc"), _stage_ok)
    sens = sensitivity_lines(results)
    if sens:
        lines += ["## Sensitivity of the misses to their blamed causes", ""] + sens
    lines += _figure_index(out_dir)
    lines += _figures(out_dir)
    lines += ["## Deviations beyond tolerance", ""]
    if deviations:
        seen = set()
        for key, text in deviations:
            if key in seen:
                continue
            seen.add(key)
            lines += [f"- **{key}**: {text}", ""]
    else:
        lines += ["None.", ""]
    failures = meta.get("failures")
    if failures is None:   # results written before failures were collected
        failures = [{"where": k, "what": v.get("error")} for k, v in results.items()
                    if isinstance(v, dict) and v.get("status") == "failed"]
    lines += ["## Failures (stages, parts of stages, seeds)", ""]
    if failures:
        lines += [f"- `{f['where']}`: {str(f['what']).splitlines()[0]}" for f in failures]
        lines += ["", f"{len(failures)} failure(s): `ride-opt reproduce` exits with status 1.", ""]
    else:
        lines += ["None: every stage ran and every seed of every group succeeded.", ""]
    return "\n".join(lines)


def _stage_ok(stage: object) -> TypeGuard[dict[str, Any]]:
    return isinstance(stage, dict) and stage.get("status") not in ("failed", "skipped")


def _modes(st, dev):
    if not _stage_ok(st):
        return ["## Modes (Table 4.1)", "", f"not available: {st}", ""]
    out = ["## Natural frequencies and damping ratios (Table 4.1)", "",
           "| # | mode | ours Hz | thesis Hz | diff | check | ours ζ | thesis ζ | diff | check |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in st["table_4_1"]:
        f, z = r["frequency"], r["damping_ratio"]
        out.append(f"| {r['mode']} | {r['description']} | {f['value']:.2f} | {f['thesis']} | {_pct(f['diff_pct'])} | "
                   f"{_ok(f)} | {z['value']:.3f} | {z['thesis']} | {_pct(z['diff_pct'])} | {_ok(z)} |")
        if f.get("within_tolerance") is False:
            dev.append((f"Table 4.1 mode {r['mode']} frequency ({_pct(f['diff_pct'])})",
                        EXPLANATIONS.get(f"modes:{r['mode']}", UNEXPLAINED)))
        if z.get("within_tolerance") is False:
            dev.append((f"Table 4.1 mode {r['mode']} damping ({_pct(z['diff_pct'])})",
                        EXPLANATIONS.get(f"modes:{r['mode']}:damping", UNEXPLAINED)))
    a6 = st.get("seat_mode_vs_table_a_6", {})
    out += ["", f"Tolerance: {TOLERANCES['4.1']}.", "", f"Seat mode against Table A.6's 0.98 Hz: {a6.get('value', 0):.3f} Hz ({_pct(a6.get('diff_pct'))}); "
                f"Table 4.1/A.7 and k_s, m_s give 0.77 Hz (the default). With the printed c_cf = 227000 N s/m "
                f"mode 2 would have ζ = {st.get('printed_c_cf_mode_2_damping', 0):.3f}.", ""]
    return out


def _static(st, dev):
    if not _stage_ok(st):
        return ["## Static loads (Table 3.5)", "", f"not available: {st}", ""]
    out = ["## Static axle loads (Table 3.5, Matlab column)", "", "| location | ours N | thesis N | diff | check | TruckSim N |",
           "|---|---|---|---|---|---|"]
    for r in st["table_3_5"]:
        L = r["load"]
        out.append(f"| {r['location']} | {L['value']:.1f} | {L['thesis']} | {L['diff_pct']:+.3f} % | {_ok(L)} | {r['trucksim_N']} |")
        if L.get("within_tolerance") is False:
            dev.append((f"Table 3.5 {r['location']}", UNEXPLAINED))
    return out + ["", f"Tolerance: {TOLERANCES['3.5']}.", ""]


def _beaming(st, dev):
    if not _stage_ok(st):
        return ["## Beaming (app. C)", "", f"not available: {st}", ""]
    out = ["## Frame beaming (app. C, Table C.1)", "", "| quantity | ours | thesis | diff | check |",
           "|---|---|---|---|---|"]
    for key, label in (("nominal_c13", "nominal frame (C.13), Hz"), ("plates_50mm_c17", "50 mm plates (C.17), Hz"),
                       ("plates_for_10_5_hz_mass", "plate mass for 10.5 Hz (Fig. 4.11), kg")):
        r = st[key]
        out.append(f"| {label} | {r['value']:.2f} | {r['thesis']} | {_pct(r['diff_pct'])} | {_ok(r)} |")
    for row in st["table_c_1"]:
        r = row["beaming"]
        out.append(f"| Table C.1 {row['designation']}, Hz | {r['value']:.2f} | {r['thesis']} | {_pct(r['diff_pct'])} | {_ok(r)} |")
    m = st["plates_for_10_5_hz_mass"]
    out += ["", f"Tolerance: {TOLERANCES['C']}. The plate mass for +50 % frequency is read off the thesis' figure "
                f"(~625 kg, not checked); eq. C.15 as printed gives {_fmt(m.get('value'))} kg (its plate moment of "
                "inertia counts half the plate thickness).", ""]
    for key in ("nominal_c13", "plates_50mm_c17"):
        if st[key].get("within_tolerance") is False:
            dev.append((f"app. C {key}", UNEXPLAINED))
    return out


def _ride(st, dev):
    if not _stage_ok(st):
        return ["## Baseline ride (Table 4.2)", "", f"not available: {st}", ""]
    out = ["## Baseline ride (Table 4.2)", ""]
    for dom, title in (("frequency_domain", "frequency domain (exact, linear model)"),
                       ("time_domain", "time domain (nonlinear seat, seed mean)")):
        out += [f"**{title}**", "", "| road | measure | ours | thesis | diff | check |", "|---|---|---|---|---|---|"]
        for road, row in st[dom].items():
            for key in ("vertical_g", "longitudinal_g", "total_g", "max_seat_stroke_m", "expected_max_seat_stroke_m"):
                if key in row:
                    r = row[key]
                    out.append(f"| {road} | {key} | {_fmt(r['value'])} | {r['thesis']} | {_pct(r['diff_pct'])} | {_ok(r)} |")
                    if r.get("within_tolerance") is False:
                        k = key.replace("expected_", "")
                        text = EXPLANATIONS.get(f"ride:{k}") or (EXPLANATIONS["ride:gravel"] if road == "gravel"
                                                                 else UNEXPLAINED)
                        if road == "gravel" and k != "max_seat_stroke_m" and text != EXPLANATIONS["ride:gravel"]:
                            text += " " + EXPLANATIONS["ride:gravel"]
                        if dom == "time_domain" and row.get("seeds", 2) < 2:
                            text += " (One seed: the record's own scatter is not in the tolerance.)"
                        dev.append((f"Table 4.2 {road} {key} ({dom})", text))
            c = row["comfort_class"]
            out.append(f"| {road} | comfort class | {c['value']} | {c['thesis']} | | {'✓' if c['match'] else '✗'} (same class) |")
            if not c["match"]:
                dev.append((f"Table 4.2 {road} comfort class", EXPLANATIONS["ride:comfort_class"]))
            if "bump_stop_contacts" in row:
                b = row["bump_stop_contacts"]
                out.append(f"| {road} | bump-stop contacts | {b['per_seed']} over {row['seeds']} seeds of "
                           f"{row['duration_s']:g} s | {b['thesis']} | | |")
        out.append("")
    out += [f"Tolerance: {TOLERANCES['4.2']}.", ""]
    sens = st.get("seat_height_sensitivity") or []
    if sens:
        out += ["Sensitivity of the smooth-highway ride to the seat height above the cab CG (ds):", "",
                "| ds m | vertical g | longitudinal g | total g |", "|---|---|---|---|"]
        out += [f"| {s['ds_m']} | {s['vertical']:.4f} | {s['longitudinal']:.4f} | {s['total']:.4f} |" for s in sens]
        out.append("")
    return out


def _design(st, dev):
    if not _stage_ok(st):
        return ["## Design studies (Table 4.3)", "", f"not available: {st}", ""]
    out = ["## Design studies (Table 4.3)", ""]
    t43 = st.get("table_4_3")
    rows = t43.get("rows") if isinstance(t43, dict) else None
    if rows:
        out += ["| road | configuration | ours total g | thesis g | ours change % | thesis change % | diff pp | check | class |",
                "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            c = r.get("change") or {}
            dpp = c.get("diff_pp")
            out.append(f"| {r.get('road')} | {r.get('configuration')} | {_fmt(r.get('total_g'))} | {_fmt(r.get('thesis_total_g'))} | "
                       f"{_pct(r.get('change_pct'))} | {_pct(r.get('thesis_change_pct'))} | "
                       f"{'' if dpp is None else f'{dpp:+.1f}'} | {_ok(c) if c.get('thesis') is not None else 'baseline'} | "
                       f"{r.get('comfort_class', '')} |")
            if c.get("within_tolerance") is False:
                dev.append((f"Table 4.3 {r['road']} {r['configuration']} ({dpp:+.1f} pp)", _t43_explanation(r, t43)))
        out += ["", f"Tolerance: {t43.get('tolerance_rule', '')}.", ""]
        for road, o in (t43.get("ordering") or {}).items():
            out += [f"- {road}: ranking best first, ours {', '.join(o['ours'])}; thesis {', '.join(o['thesis'])} "
                    f"({'same' if o['same'] else 'different'} order)."]
        for note in (t43.get("notes") or []):
            out += [f"- {note}"]
        out.append("")
    else:
        out += [f"Table 4.3: {t43}", ""]
    for key, title in (("rear_cab_mounts", "rear-suspended cab"), ("full_cab_mounts", "fully suspended cab")):
        m = st.get(key)
        if isinstance(m, dict) and "optimum" in m:
            b, o, i = m["baseline"], m["optimum"], m.get("change_pct") or {}
            status = m.get("optimisation_status") or (m.get("optimisation") or {}).get("status", "")
            out += [f"Mount optimisation, {title}: baseline front/rear {b['front_mount_m']:.3f}/{b['rear_mount_m']:.3f} m, "
                    f"{'optimum' if 'NO START' not in status else 'best failed start (NOT an optimum)'} "
                    f"{o['front_mount_m']:.3f}/{o['rear_mount_m']:.3f} m (from the tractor CG, positive ahead; IPOPT "
                    f"{status}); change total {_pct(i.get('total'))}, longitudinal {_pct(i.get('longitudinal'))}; "
                    f"beaming nodes {', '.join(f'{x:.3f}' for x in m.get('beaming_nodes_m', []))} m.", ""]
    for key in ("cab_damping_smooth", "cab_damping_gravel"):
        d = st.get(key)
        if isinstance(d, dict) and "optimum" in d:
            o, nom = d["optimum"], d["nominal"]
            out += [f"Cab damping ({d['road']}, {d['method']} domain): "
                    f"{'optimum' if o.get('is_optimum') else 'best point, NOT an optimum (' + str(o.get('status')) + ')'} "
                    f"c_cf {o['c_cf']:.0f}, c_cr {o['c_cr']:.0f} N s/m, {o['total_g']:.4f} g vs nominal "
                    f"{nom['total_g']:.4f} g ({_pct(o.get('change_vs_nominal_pct'))}); thesis (gravel) 13500/10800.", ""]
    return out


def _t43_explanation(row, t43):
    """Why a Table 4.3 row is outside its tolerance, from the row itself (direction, size, ranking)."""
    ours, th = row.get("change_pct"), row.get("thesis_change_pct")
    same_dir = ours is not None and th is not None and ours * th > 0
    order = (t43.get("ordering") or {}).get(row["road"], {})
    parts = [f"ours {ours:+.1f} % vs thesis {th:+.1f} %: "
             + ("same direction, " + ("smaller" if abs(ours) < abs(th) else "larger") + " magnitude"
                if same_dir else "opposite direction")]
    parts.append("the ranking of the configurations " + ("agrees" if order.get("same") else "differs")
                 + " with the thesis on this road")
    cfg = row["configuration"]
    if "optimal_mounts" in cfg:
        parts.append("the optimum depends on the unpublished mount stiffness split and on the objective's band "
                     "weighting; our optimum mounts are listed below")
    elif cfg == "frame_10_5_hz":
        parts.append("the stiffened frame moves the beaming mode to 10.5 Hz in both; its effect depends on how "
                     "strongly the 5-10 Hz band carries the seat response in each model")
    elif cfg == "full_cab":
        parts.append("the full-cab suspension's rates and dampers are partly unpublished (calibrated)")
    if row["road"] == "gravel":
        parts.append("gravel is a seed mean on our Wong-PSD road (the thesis' generator is rougher)")
    return "; ".join(parts) + "."


def _rls(st):
    if not _stage_ok(st):
        return ["## RLS estimator (Table 5.2)", "", f"not available: {st}", ""]
    m, k = st["mass_kg"], st["stiffness_N_per_m"]
    me, ke = st["mass_error_pct"], st["stiffness_error_pct"]
    return ["## RLS seat estimator (Table 5.2)", "",
            "| parameter | true (ours / thesis) | estimate (ours / thesis) | error ours | error thesis | target |",
            "|---|---|---|---|---|---|",
            f"| seat mass kg | {m['true_value']} / {m['thesis_true_value']} | {m['value']:.2f} / {m['thesis']} | "
            f"{me['value']:+.2f} % | {me['thesis']:+.2f} % | {me['target']} {'✓' if me['met'] else '✗'} |",
            f"| spring N/m | {k['true_value']} / {k['thesis_true_value']} | {k['value']:.1f} / {k['thesis']} | "
            f"{ke['value']:+.2f} % | {ke['thesis']:+.2f} % | {ke['target']} {'✓' if ke['met'] else '✗'} |", "",
            f"Settings: {st['settings']}.", "",
            "Gains from the estimate (Fig. 5.18 scheme), weighted vertical RMS on the smooth highway at 60 mph: " + "; ".join(
                f"{n}: {v['estimated']:.4f} g with estimated gains vs {v['nominal']:.4f} g nominal ({v['difference_pct']:+.2f} %)"
                for n, v in (st.get("estimated_gains_ride") or {}).items()) + ".", ""]


def _figure_index(out_dir):
    """The figure index (one line per figure: the question it answers), see :mod:`ride_opt.study.figure_index`."""
    from ride_opt.study.figure_index import figure_index_lines

    return figure_index_lines(os.path.join(out_dir, "figures"))


def _figures(out_dir):
    fig_dir = os.path.join(out_dir, "figures")
    if not os.path.isdir(fig_dir):
        return []
    names = sorted(f for f in os.listdir(fig_dir) if f.endswith(".png"))
    out = ["## Figures", ""]
    for n in names:
        out += [f"![{n}](figures/{n})", ""]
    return out


def summary_table(results: dict[str, Any]) -> str:
    """A compact markdown table of the headline numbers against the thesis (for the README)."""
    rows = [f"Change %: {CHANGE_CONVENTION} (the thesis' '% improvement' with its sign turned).", "",
            "| quantity | ours | thesis | diff |", "|---|---|---|---|"]

    def add(label: str, r: object, unit_scale: float = 1.0, nd: int = 3, pp: bool = False) -> None:
        if not isinstance(r, dict) or r.get("value") is None:
            return
        if pp:
            d = r.get("diff_pp")
            diff = "–" if d is None else f"{d:+.1f} pp"
            if r.get("check") == NOT_CHECKED:
                diff += f" ({NOT_CHECKED})"
        else:
            diff = _pct(r.get("diff_pct"))
        th = r.get("thesis")
        th = "–" if th is None else (f"{th * unit_scale:.{nd}g}" if isinstance(th, (int, float)) else th)
        rows.append(f"| {label} | {r['value'] * unit_scale:.{nd}g} | {th} | {diff} |")

    modes = results.get("modes") or {}
    for r in modes.get("table_4_1", []):
        if r["mode"] in (1, 2, 9, 10, 11, 12, 13, 14, 15):
            add(f"mode {r['mode']} ({r['description']}), Hz", r["frequency"], nd=4)
    st = results.get("static_loads") or {}
    worst = max((abs(r["load"]["diff_pct"]) for r in st.get("table_3_5", [])), default=None)
    if worst is not None:
        rows.append(f"| static loads, worst of 6 vs Table 3.5 Matlab | {worst:.3f} % | – | – |")
    bm = results.get("beaming") or {}
    add("beaming, nominal frame (C.13), Hz", bm.get("nominal_c13"))
    add("beaming, 50 mm plates (C.17), Hz", bm.get("plates_50mm_c17"))
    ride = (results.get("ride") or {}).get("time_domain", {})
    for road in ("smooth_highway", "gravel"):
        for key in ("vertical_g", "longitudinal_g", "total_g", "max_seat_stroke_m"):
            if road in ride:
                add(f"Table 4.2 {road} {key}", ride[road][key])
    rls = results.get("rls") or {}
    if rls.get("mass_error_pct"):
        add("Table 5.2 RLS mass error, %", rls["mass_error_pct"], pp=True)
        add("Table 5.2 RLS stiffness error, %", rls["stiffness_error_pct"], pp=True)
    design = (results.get("design") or {}).get("table_4_3") or {}
    for r in design.get("rows", []) if isinstance(design, dict) else []:
        if r.get("thesis_change_pct") is not None and r.get("change_pct") is not None:
            rows.append(f"| Table 4.3 {r['road']} {r['configuration']} change % | {r['change_pct']:+.1f} % | "
                        f"{r['thesis_change_pct']:+.1f} % | {r['change_pct'] - r['thesis_change_pct']:+.1f} pp |")
    for r in (results.get("controllers") or {}).get("thesis_comparison", []):
        for key in ("vertical_change", "total_change"):
            if key in r and r[key].get("thesis") is not None:
                add(f"{'Table ' if r['table'][0].isdigit() else ''}{r['table']} {r['road']} {r['controller']} "
                    f"{key.replace('_', ' ')} %", r[key], pp=True)
    return "\n".join(rows)


def update_readme(results_path: str, readme_path: str) -> None:
    """Replace the block between ``<!-- results:start -->`` and ``<!-- results:end -->`` in the README."""
    import json

    with open(results_path) as fh:
        results = json.load(fh)
    text = open(readme_path).read()
    start, end = "<!-- results:start -->", "<!-- results:end -->"
    if start not in text or end not in text:
        from ride_opt.errors import ProblemFileError

        raise ProblemFileError(f"{readme_path} has no {start} ... {end} block")
    meta = results.get("meta") or {}
    head = (f"Generated from `{results_path}` ({'quick' if meta.get('quick') else 'full'} run, "
            f"{(results.get('timing') or {}).get('total_wall_s', 0):.0f} s) by "
            f"`python -m ride_opt.study.report {results_path} {readme_path}`.\n\n")
    new = text[:text.index(start) + len(start)] + "\n" + head + summary_table(results) + "\n" + text[text.index(end):]
    with open(readme_path, "w") as fh:
        fh.write(new)


if __name__ == "__main__":  # pragma: no cover
    import sys

    update_readme(sys.argv[1], sys.argv[2])
