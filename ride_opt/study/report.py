"""``report.md`` of ``ride-opt reproduce``: the thesis tables side by side with ours, figures, deviations."""

import os

# Why a number deviates beyond its tolerance (filled in from the measured studies; see README).
EXPLANATIONS = {
    "modes:13": "Mode 13 (tractor pitch about the fifth wheel) depends on the tractor frame's heave-pitch coupling: "
                "with m_t and I_t about the frame CG (model.tractor_inertia = \"about_cg\", default, B.37-B.38) the "
                "coupling is 0; the literal uniform-frame integral of B.12 (\"uniform_frame\", 2080.65 kg m, mass "
                "centre 0.55 m behind the CG) raises the mode by ~4.5 %.",
    "modes:2:damping": "Mode 2 (54 Hz cab pitch about the rear mount) with c_cf = 2270 N s/m (our reading of the "
                       "printed 227000, which damps the mode heavily: zeta ~0.56) has zeta = 0.0087 vs 0.008.",
    "ride:longitudinal": "The fore-aft seat acceleration is the seat height above the cab CG (ds = 1.0 m, printed "
                         "with a footnote mark) times the cab pitch acceleration. At 1.0 m a faithful model gives "
                         "less fore-aft acceleration than Table 4.2 (DESIGN.md); the sensitivity table shows the "
                         "thesis' 0.042 g would need ds ~1.35 m.",
    "ride:comfort_class": "The smooth-highway total (0.044 g = 0.43 m/s^2) falls below the 0.5 m/s^2 lower limit "
                          "of 'fairly uncomfortable' because of the smaller fore-aft share (see above).",
    "controllers:weighted_nmpc:smooth_highway": "With the thesis' cost alone (eq. 5.29) the Wk-weighted NMPC at "
        "N = 10 does worse than the plain NMPC: the weighting filter's memory (0.4 Hz band limit) is much longer than "
        "the 0.1 s horizon. Our default adds the filter's free-response energy as a terminal cost "
        "(terminal_weight = 1), which brings it level with the plain NMPC; larger weights improve it further "
        "(see ride_opt.control.mpc.controllers.WeightedNMPCController).",
    "controllers:nmpc:gravel": "The thesis' MPC on gravel (0.03 %) used fmincon, whose author suspected local optima "
        "(§5.9); our NLP with the damping as decision is solved by IPOPT to a local optimum each step and improves on "
        "passive by ~20 %, like the fuzzy switch. The thesis' rougher road (Table 3.3 generator) also keeps its stroke "
        "bound active more often.",
    "controllers:quadrant:gravel": "Quadrant on gravel is 'extremely uncomfortable' in both (ours 0.32 g total, many "
        "bump-stop impacts); the size of the degradation depends on the unpublished bump-stop curve: our stop "
        "(1e5 N/m) is softer than the one implied by the thesis' 0.53 g.",
    "ride:max_seat_stroke_m": "Our gravel road is generated from Wong's PSD exactly; the thesis' own generator "
                              "(Table 3.3) is rougher (1.6x Wong's PSD at 40 mph), so its seat stroke and "
                              "bump-stop contacts are larger.",
}


def _fmt(x, nd=4):
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def _pct(x):
    return "–" if x is None else f"{x:+.1f} %"


def _ok(r):
    w = r.get("within_tolerance") if isinstance(r, dict) else None
    return "" if w is None else ("✓" if w else "✗")


def write_report(results, out_dir):
    lines = ["# ride_opt: reproduction of the thesis (J. Roy, Clemson 2015)", ""]
    meta = results.get("meta") or {}
    lines += [f"Run: {'quick' if meta.get('quick') else 'full'}; ride_opt {meta.get('versions', {}).get('ride_opt')}, "
              f"CasADi {meta.get('versions', {}).get('casadi')}; total wall time "
              f"{(results.get('timing') or {}).get('total_wall_s', 0):.0f} s. "
              "Columns: ours, thesis, difference, and ✓/✗ against the issue's tolerance.", ""]
    deviations = []
    lines += _modes(results.get("modes"), deviations)
    lines += _static(results.get("static_loads"), deviations)
    lines += _beaming(results.get("beaming"), deviations)
    lines += _ride(results.get("ride"), deviations)
    lines += _design(results.get("design"))
    lines += _rls(results.get("rls"))
    lines += _controllers(results.get("controllers"), deviations)
    lines += _mpc(results.get("mpc"))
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
    failed = [k for k, v in results.items() if isinstance(v, dict) and v.get("status") == "failed"]
    if failed:
        lines += ["## Stages that failed", ""]
        for k in failed:
            lines += [f"- `{k}`: {results[k].get('error')}"]
        lines += [""]
    path = os.path.join(out_dir, "report.md")
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
    return path


def _stage_ok(stage):
    return isinstance(stage, dict) and stage.get("status") not in ("failed", "skipped")


def _modes(st, dev):
    if not _stage_ok(st):
        return ["## Modes (Table 4.1)", "", f"not available: {st}", ""]
    out = ["## Natural frequencies and damping ratios (Table 4.1)", "",
           "| # | mode | ours Hz | thesis Hz | diff | | ours ζ | thesis ζ | diff | |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in st["table_4_1"]:
        f, z = r["frequency"], r["damping_ratio"]
        out.append(f"| {r['mode']} | {r['description']} | {f['value']:.2f} | {f['thesis']} | {_pct(f['diff_pct'])} | "
                   f"{_ok(f)} | {z['value']:.3f} | {z['thesis']} | {_pct(z['diff_pct'])} | {_ok(z)} |")
        if f.get("within_tolerance") is False:
            dev.append((f"Table 4.1 mode {r['mode']} frequency ({_pct(f['diff_pct'])})",
                        EXPLANATIONS.get(f"modes:{r['mode']}", "see the issue note.")))
        if z.get("within_tolerance") is False:
            dev.append((f"Table 4.1 mode {r['mode']} damping ({_pct(z['diff_pct'])})",
                        EXPLANATIONS.get(f"modes:{r['mode']}:damping", "see the issue note.")))
    a6 = st.get("seat_mode_vs_table_a_6", {})
    out += ["", f"Seat mode against Table A.6's 0.98 Hz: {a6.get('value', 0):.3f} Hz ({_pct(a6.get('diff_pct'))}); "
                f"Table 4.1/A.7 and k_s, m_s give 0.77 Hz (the default). With the printed c_cf = 227000 N s/m "
                f"mode 2 would have ζ = {st.get('printed_c_cf_mode_2_damping', 0):.3f}.", ""]
    return out


def _static(st, dev):
    if not _stage_ok(st):
        return ["## Static loads (Table 3.5)", "", f"not available: {st}", ""]
    out = ["## Static axle loads (Table 3.5, Matlab column)", "", "| location | ours N | thesis N | diff | | TruckSim N |",
           "|---|---|---|---|---|---|"]
    for r in st["table_3_5"]:
        L = r["load"]
        out.append(f"| {r['location']} | {L['value']:.1f} | {L['thesis']} | {L['diff_pct']:+.3f} % | {_ok(L)} | {r['trucksim_N']} |")
        if L.get("within_tolerance") is False:
            dev.append((f"Table 3.5 {r['location']}", "see the issue note."))
    return out + [""]


def _beaming(st, dev):
    if not _stage_ok(st):
        return ["## Beaming (app. C)", "", f"not available: {st}", ""]
    out = ["## Frame beaming (app. C, Table C.1)", "", "| quantity | ours | thesis | diff | |", "|---|---|---|---|---|"]
    for key, label in (("nominal_c13", "nominal frame (C.13), Hz"), ("plates_50mm_c17", "50 mm plates (C.17), Hz"),
                       ("plates_for_10_5_hz_mass", "plate mass for 10.5 Hz (Fig. 4.11), kg")):
        r = st[key]
        out.append(f"| {label} | {r['value']:.2f} | {r['thesis']} | {_pct(r['diff_pct'])} | {_ok(r)} |")
    for row in st["table_c_1"]:
        r = row["beaming"]
        out.append(f"| Table C.1 {row['designation']}, Hz | {r['value']:.2f} | {r['thesis']} | {_pct(r['diff_pct'])} | {_ok(r)} |")
    out += ["", "The plate mass for +50 % frequency is read off the thesis' figure (~625 kg); eq. C.15 as printed "
                "gives 605 kg (its plate moment of inertia counts half the plate thickness).", ""]
    return out


def _ride(st, dev):
    if not _stage_ok(st):
        return ["## Baseline ride (Table 4.2)", "", f"not available: {st}", ""]
    out = ["## Baseline ride (Table 4.2)", ""]
    for dom, title in (("frequency_domain", "frequency domain (exact, linear model)"),
                       ("time_domain", "time domain (nonlinear seat, seed mean)")):
        out += [f"**{title}**", "", "| road | measure | ours | thesis | diff | |", "|---|---|---|---|---|---|"]
        for road, row in st[dom].items():
            for key in ("vertical_g", "longitudinal_g", "total_g", "max_seat_stroke_m", "expected_max_seat_stroke_m"):
                if key in row:
                    r = row[key]
                    out.append(f"| {road} | {key} | {_fmt(r['value'])} | {r['thesis']} | {_pct(r['diff_pct'])} | {_ok(r)} |")
                    if r.get("within_tolerance") is False:
                        dev.append((f"Table 4.2 {road} {key} ({dom})",
                                    EXPLANATIONS.get(f"ride:{key.replace('expected_', '')}", "see the issue note.")))
            c = row["comfort_class"]
            out.append(f"| {road} | comfort class | {c['value']} | {c['thesis']} | | {'✓' if c['match'] else '✗'} |")
            if not c["match"]:
                dev.append((f"Table 4.2 {road} comfort class", EXPLANATIONS["ride:comfort_class"]))
            if "bump_stop_contacts" in row:
                b = row["bump_stop_contacts"]
                out.append(f"| {road} | bump-stop contacts | {b['per_seed']} over {row['seeds']} seeds of "
                           f"{row['duration_s']:g} s | {b['thesis']} | | |")
        out.append("")
    sens = st.get("seat_height_sensitivity") or []
    if sens:
        out += ["Sensitivity of the smooth-highway ride to the seat height above the cab CG (ds):", "",
                "| ds m | vertical g | longitudinal g | total g |", "|---|---|---|---|"]
        out += [f"| {s['ds_m']} | {s['vertical']:.4f} | {s['longitudinal']:.4f} | {s['total']:.4f} |" for s in sens]
        out.append("")
    return out


def _design(st):
    if not _stage_ok(st):
        return ["## Design studies (Table 4.3)", "", f"not available: {st}", ""]
    out = ["## Design studies (Table 4.3)", ""]
    t43 = st.get("table_4_3")
    rows = t43.get("rows") if isinstance(t43, dict) else None
    if rows:
        out += ["| road | configuration | ours total g | thesis g | ours improvement | thesis improvement | diff pp | class |",
                "|---|---|---|---|---|---|---|---|"]
        for r in rows:
            imp, th = r.get("improvement_pct"), r.get("thesis_improvement_pct")
            dpp = None if imp is None or th is None else imp - th
            out.append(f"| {r.get('road')} | {r.get('configuration')} | {_fmt(r.get('total_g'))} | {_fmt(r.get('thesis_total_g'))} | "
                       f"{_pct(imp)} | {_pct(th)} | {'' if dpp is None else f'{dpp:+.1f}'} | {r.get('comfort_class', '')} |")
        out.append("")
        for note in (t43.get("notes") or []):
            out += [f"- {note}"]
        out.append("")
    else:
        out += [f"Table 4.3: {t43}", ""]
    for key, title in (("rear_cab_mounts", "rear-suspended cab"), ("full_cab_mounts", "fully suspended cab")):
        m = st.get(key)
        if isinstance(m, dict) and "optimum" in m:
            b, o, i = m["baseline"], m["optimum"], m["improvement_pct"]
            out += [f"Mount optimisation, {title}: baseline front/rear {b['front_mount_m']:.3f}/{b['rear_mount_m']:.3f} m, "
                    f"optimum {o['front_mount_m']:.3f}/{o['rear_mount_m']:.3f} m (from the tractor CG, positive ahead); "
                    f"total {_pct(i.get('total'))}, longitudinal {_pct(i.get('longitudinal'))}; beaming nodes "
                    f"{', '.join(f'{x:.3f}' for x in m.get('beaming_nodes_m', []))} m.", ""]
    return out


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


def _controllers(st, dev):
    if not _stage_ok(st):
        return ["## Seat controllers (Tables 5.4, 5.5)", "", f"not available: {st}", ""]
    out = ["## Seat controllers on the full truck (Tables 5.4, 5.5, §5.6)", ""]
    for road, table in st["by_road"].items():
        out += [f"**{road}** (mean ± 95 % CI over seeds)", "",
                "| controller | vertical g | total g | vertical impr. | total impr. | max stroke cm | contacts per seed | wall s/120 s |",
                "|---|---|---|---|---|---|---|---|"]
        for name, row in table.items():
            if row.get("status") == "failed":
                out.append(f"| {name} | failed: {row.get('errors')} | | | | | | |")
                continue
            v, t = row["vertical_g"], row["total_g"]
            out.append(f"| {name} | {v['mean']:.4f} ± {v['ci95'] if v['n'] > 1 else float('nan'):.4f} | "
                       f"{t['mean']:.4f} ± {t['ci95'] if t['n'] > 1 else float('nan'):.4f} | "
                       f"{_pct(row.get('vertical_improvement_pct'))} | {_pct(row.get('total_improvement_pct'))} | "
                       f"{100 * row['max_stroke_m']['mean']:.1f} | {row['bump_stop_contacts']['per_seed']} | "
                       f"{row['wall_s_per_run'] * 120 / row['duration_s']:.1f} |")
        out.append("")
    out += ["Against the thesis:", "", "| source | road | controller | quantity | ours | thesis | diff | |", "|---|---|---|---|---|---|---|---|"]
    for r in st.get("thesis_comparison", []):
        for key in ("vertical_improvement", "total_improvement", "vertical_g", "total_g", "max_stroke_m", "wall_s_120s"):
            if key in r:
                q = r[key]
                diff = q.get("diff_pp")
                dtxt = f"{diff:+.1f} pp" if diff is not None else _pct(q.get("diff_pct"))
                out.append(f"| {r['table']} | {r['road']} | {r['controller']} | {key} | {_fmt(q['value'])} | {_fmt(q['thesis'])} | {dtxt} | {_ok(q)} |")
                if q.get("within_tolerance") is False:
                    dev.append((f"{r['table']} {r['road']} {r['controller']} {key} ({dtxt})",
                                EXPLANATIONS.get(f"controllers:{r['controller']}:{r['road']}",
                                                 "the bump-stop curve, the fuzzy membership functions and the road "
                                                 "generator are not published and differ from the thesis'; gravel "
                                                 "results are seed statistics (see the CI columns).")))
    bs = st.get("bump_stop_sensitivity")
    if isinstance(bs, dict) and "curves" in bs:
        out += ["", f"How the gravel results move with the (unpublished) bump-stop curve ({bs['seeds']} seeds x "
                    f"{bs['duration_s']:g} s; vertical g, improvement vs passive, contacts per run):", "",
                "| bump stop | passive | skyhook | fuzzy | quadrant |", "|---|---|---|---|---|"]
        for label, v in bs["curves"].items():
            c = v["controllers"]
            cells = [f"{c['passive']['vertical_g']:.4f}"] + [
                f"{c[n]['vertical_g']:.4f} ({c[n]['vertical_improvement_pct']:+.0f} %, {c[n]['contacts_per_run']:.0f})"
                for n in ("skyhook", "fuzzy", "quadrant")]
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        out += ["", "The thesis' quadrant level (0.53 g) is reached with a stiff stop; its skyhook degradation "
                    "(+14...18 %) with our default.", ""]
    ens = st.get("gravel_seed_ensemble")
    if ens:
        out += ["", "Gravel seed ensemble (issue 8 sweep): see results.json `controllers.gravel_seed_ensemble`.", ""]
    return out + [""]


def _mpc(st):
    if not _stage_ok(st):
        return ["## MPC benchmarks", "", f"not available: {st}", ""]
    rows = st.get("results") or []
    out = ["## MPC benchmark suite (problems/mpc)", "",
           "| problem | variant | N | vertical g | max stroke cm | contacts | median ms | p99 ms | fallbacks |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r.get('problem')} | {r.get('variant')} | {r.get('horizon')} | {_fmt(r.get('vertical_g'))} | "
                   f"{100 * (r.get('max_stroke_m') or 0):.2f} | {r.get('bump_stop_contacts')} | {_fmt(r.get('median_solve_ms'), 3)} | "
                   f"{_fmt(r.get('p99_solve_ms'), 3)} | {r.get('fallbacks')} |")
    return out + [""]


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


def summary_table(results):
    """A compact markdown table of the headline numbers against the thesis (for the README)."""
    rows = ["| quantity | ours | thesis | diff |", "|---|---|---|---|"]

    def add(label, r, unit_scale=1.0, nd=3, pp=False):
        if not isinstance(r, dict) or r.get("value") is None:
            return
        if pp:
            d = r.get("diff_pp")
            diff = "–" if d is None else f"{d:+.1f} pp"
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
        if r.get("thesis_improvement_pct") is not None and r.get("improvement_pct") is not None:
            rows.append(f"| Table 4.3 {r['road']} {r['configuration']} improvement | {r['improvement_pct']:.1f} % | "
                        f"{r['thesis_improvement_pct']:.1f} % | {r['improvement_pct'] - r['thesis_improvement_pct']:+.1f} pp |")
    for r in (results.get("controllers") or {}).get("thesis_comparison", []):
        for key in ("vertical_improvement", "total_improvement"):
            if key in r and r[key].get("thesis") is not None:
                add(f"{'Table ' if r['table'][0].isdigit() else ''}{r['table']} {r['road']} {r['controller']} {key.replace('_', ' ')}, %", r[key], pp=True)
    return "\n".join(rows)


def update_readme(results_path, readme_path):
    """Replace the block between ``<!-- results:start -->`` and ``<!-- results:end -->`` in the README."""
    import json

    with open(results_path) as fh:
        results = json.load(fh)
    text = open(readme_path).read()
    start, end = "<!-- results:start -->", "<!-- results:end -->"
    if start not in text or end not in text:
        raise ValueError(f"{readme_path} has no {start} ... {end} block")
    meta = results.get("meta") or {}
    head = (f"Generated from `{results_path}` ({'quick' if meta.get('quick') else 'full'} run, "
            f"{(results.get('timing') or {}).get('total_wall_s', 0):.0f} s) by "
            f"`python -m ride_opt.study.report {results_path} README.md`.\n\n")
    new = text[:text.index(start) + len(start)] + "\n" + head + summary_table(results) + "\n" + text[text.index(end):]
    with open(readme_path, "w") as fh:
        fh.write(new)


if __name__ == "__main__":  # pragma: no cover
    import sys

    update_readme(sys.argv[1], sys.argv[2])
