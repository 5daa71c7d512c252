"""The thesis-comparison page (``docs/thesis_comparison.md``, MyST markdown) and the report's sensitivity section.

Everything on the page is rendered from a ``results.json`` of ``ride-opt reproduce``
(``reproduce`` writes ``thesis_comparison.md`` beside ``report.md``), so the page cannot say
something the run did not compute.  Regenerate the committed page with::

    python -m ride_opt.study.report_thesis RESULTS.json docs/thesis_comparison.md

``tests/test_thesis_comparison_page.py`` re-renders the committed page from the committed
inputs (``docs/thesis_comparison.json``) and fails if the two differ.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator

from ride_opt.study.common import NOT_CHECKED

#: how each compared quantity is computed, and where the thesis says it is its method
METRICS_USED: tuple[tuple[str, str, str], ...] = (
    ("Table 4.1 frequencies and damping ratios", "eigenvalues of the linearised 15-d.o.f. model",
     "the thesis' Table 4.1 is the eigen-analysis of the same linear model (§4.1)"),
    ("Table 4.2 frequency domain; Table 4.3 and §4.4 design rows", "`weighted_rms_bands_g` for Table 4.2; the design "
     "objective integrates W(f)^2 S(f) continuously (`SpectralObjective`), its band value is reported beside it",
     "§3.3: PSD (pwelch), 1/3-octave band RMS (eq. 3.15-3.16), weights at the band centres (eq. 3.17), total by "
     "eq. 3.18. For the design changes the two weightings differ by <= 0.9 pp (sensitivity row 'method' below)"),
    ("Table 4.2 time domain; Tables 5.4/5.5 and §5.6 (seat controllers)", "`weighted_rms_bands_g` (Welch PSD of the "
     "seat acceleration, eq. 3.15-3.17); `weighted_rms_g` (ISO 2631-1 §6.1 time filters) is shown beside it",
     "§3.3: 'The Matlab function pwelch was used to obtain the frequency domain response from the time history "
     "results' and eq. 3.16-3.17 band the PSD; the ISO filter method is the standard's, not the thesis'. On a "
     "road without bump-stop contacts the two agree to 2 %; with contacts the filter counts the impact peaks the "
     "Welch bands spread (roughness-2x row of the controller diagnosis: -73 % vs -45 %)"),
    ("Tables 4.2 and 5.4 maximum stroke", "`max_seat_stroke_m`: the largest absolute seat stroke of the run",
     "Table 4.2 'Maximum Seat Suspension Stroke', Table 5.4 'Max Stroke, cm' of the 120 s runs"),
)


def _d(x: object) -> dict:
    """``x`` if it is a dict, else {} (a stage that did not run is a string or None in results.json)."""
    return x if isinstance(x, dict) else {}


def _check(r: dict) -> str:
    w = r.get("within_tolerance")
    if r.get("check") == NOT_CHECKED:
        need = r.get("seeds_needed")
        return f"{NOT_CHECKED} (needs {need} seeds)" if need else f"{NOT_CHECKED} (no seed count can)"
    return "–" if w is None else ("✓" if w else "✗")


def _tol(r: dict) -> str:
    if r.get("tolerance_pct") is not None:
        return f"±{r['tolerance_pct']:.2g} %"
    if r.get("tolerance_pp") is not None:
        return f"±{r['tolerance_pp']:.2g} pp"
    return str(r.get("tolerance", "–"))


def _num(x: object) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


def comparison_rows(results: dict) -> Iterator[tuple[str, str, dict, str]]:
    """Every thesis number of ``results`` next to ours: ``(source, quantity, ref, tolerance source)``.

    Parameters
    ----------
    results : dict
        A ``results.json`` of ``ride-opt reproduce``.

    Yields
    ------
    tuple
        Source (thesis table/section), quantity, the reference dict (``value``, ``thesis``,
        tolerance and check fields of :func:`ride_opt.study.common.ref` / ``ref_pp``) and where
        its tolerance comes from.
    """
    from ride_opt.study.report import TOLERANCES
    from ride_opt.study.stage_control import TOLERANCE_RULE
    from ride_opt.study.stage_design import TABLE_4_3_TOLERANCE

    modes = _d(results.get("modes"))
    for r in modes.get("table_4_1") or []:
        yield "Table 4.1", f"mode {r['mode']} ({r['description']}) frequency, Hz", r["frequency"], TOLERANCES["4.1"]
        yield "Table 4.1", f"mode {r['mode']} damping ratio", r["damping_ratio"], TOLERANCES["4.1"]
    for r in _d(results.get("static_loads")).get("table_3_5") or []:
        yield "Table 3.5", f"static load, {r['location']}, N", r["load"], TOLERANCES["3.5"]
    bm = _d(results.get("beaming"))
    for key, label in (("nominal_c13", "beaming, nominal frame (C.13), Hz"),
                       ("plates_50mm_c17", "beaming, 50 mm plates (C.17), Hz")):
        if key in bm:
            yield "app. C", label, bm[key], TOLERANCES["C"]
    for row in bm.get("table_c_1") or []:
        yield "Table C.1", f"beaming, {row['designation']}, Hz", row["beaming"], TOLERANCES["C"]
    ride = _d(results.get("ride"))
    for dom in ("frequency_domain", "time_domain"):
        for road, row in (ride.get(dom) or {}).items():
            for key in ("vertical_g", "longitudinal_g", "total_g", "max_seat_stroke_m", "expected_max_seat_stroke_m"):
                if isinstance(row.get(key), dict):
                    yield f"Table 4.2 ({dom.replace('_', ' ')})", f"{road} {key}", row[key], TOLERANCES["4.2"]
    t43 = _d(results.get("design")).get("table_4_3") or {}
    for r in t43.get("rows") or []:
        if isinstance(r.get("change"), dict) and r["change"].get("thesis") is not None:
            yield "Table 4.3", f"{r['road']} {r['configuration']} change %", r["change"], TABLE_4_3_TOLERANCE
    for r in _d(results.get("controllers")).get("thesis_comparison") or []:
        for key in ("vertical_change", "total_change", "vertical_g", "total_g", "max_stroke_m"):
            q = r.get(key)
            if isinstance(q, dict) and q.get("thesis") is not None:
                yield (f"{'Table ' if r['table'][0].isdigit() else ''}{r['table']}",
                       f"{r['road']} {r['controller']} {key}", q, TOLERANCE_RULE)


def sensitivity_lines(results: dict) -> list[str]:
    """Markdown of the sensitivity runs behind the misses (design stage and controller diagnosis)."""
    out: list[str] = []
    sens = _d(results.get("design")).get("thesis_sensitivity")
    if isinstance(sens, dict) and sens.get("sweeps"):
        out += ["### Design rows (frequency domain, exact): the blamed parameters over their ranges", "",
                "| thesis number | parameter range | ours over the range | thesis | reproduced at |",
                "|---|---|---|---|---|"]
        for s in sens["sweeps"]:
            r = s.get("reproducing_value")
            at = "not in the range" if r is None else f"{r:.3g} {s['unit']}"
            out.append(f"| {s['source']} | {s['parameter']} {min(s['values']):g}–{max(s['values']):g} {s['unit']} | "
                       f"{min(s['ours']):+.1f} … {max(s['ours']):+.1f} % | {s['thesis']:+.1f} % | "
                       f"{at} |")
        out += ["", "Ranges and their sources:", ""]
        out += [f"- `{k}` ({', '.join(f'{x:g}' for x in v['values'])} {v['unit']}): {v['source']}"
                for k, v in (sens.get("ranges") or {}).items()]
        bd = (sens.get("band_decomposition") or {})
        for name, d in bd.items():
            bands = ", ".join(f"{a:g}–{b:g} Hz" for a, b in d["bands_hz"])
            label = {"rear_cab_optimum": "rear-cab optimal mounts vs baseline",
                     "frame_plates_10_5_hz": "10.5 Hz frame (plates) vs baseline"}.get(name, name)
            out += ["", f"**Where the gain is made: {label}** (bands {bands}; weighted mean square "
                        "of the baseline per band, and its change in the variant)", "",
                    "| channel | change of the RMS | baseline share per band | change of the band's mean square |",
                    "|---|---|---|---|"]
            for ch in ("vertical", "longitudinal", "total"):
                out.append(f"| {ch} | {d['change_pct'][ch]:+.1f} % | "
                           + " / ".join(f"{x:.0%}" for x in d["baseline_share"][ch]) + " | "
                           + " / ".join(f"{x:+.0f} %" for x in d["band_change_pct"][ch]) + " |")
        jf = sens.get("fig_4_18_joint_fit")
        if jf:
            vals = ", ".join(f"{p} = {v:.3g}" for p, v in zip(jf["parameters"], jf["values"]))
            out += ["", f"Fig. 4.18 with both parameters solved together: {vals} reproduce "
                        f"{jf['targets']['total']:+g} % / {jf['targets']['longitudinal']:+g} % (residual "
                        f"{jf['residual_pp']:.2g} pp); "
                        + ("within" if jf["within_ranges"] else "outside") + " the stated ranges "
                        + ", ".join(f"{lo:g}–{hi:g}" for lo, hi in jf["ranges"]) + ".", ""]
        modes = sens.get("cab_mode_hz") or {}
        if modes.get("ds"):
            out += [f"Cab mode at the rear-cab optimum (§4.4.1 '1.8 Hz'): ds range {min(modes['ds']):.2f}–"
                    f"{max(modes['ds']):.2f} Hz, rear spring 0.5–2x {min(modes['k_cr_scale']):.2f}–"
                    f"{max(modes['k_cr_scale']):.2f} Hz.", ""]
    for key, title in (("smooth_road_diagnosis", "Smooth-highway controller magnitudes (§5.6.1): candidate causes"),
                       ("gravel_fuzzy_diagnosis", "Gravel fuzzy gain (§5.6.2): the road generator")):
        out += _diagnosis_lines(_d(results.get("controllers")).get(key) or results.get(key), title)
    return out


def _diagnosis_lines(diag: object, title: str) -> list[str]:
    out: list[str] = []
    if isinstance(diag, dict) and diag.get("candidates"):
        out += [f"### {title}", "",
                "| candidate | range source | seeds | " + " | ".join(
                    f"{c} filtered / bands (single-run sd)" for c in diag["thesis_improvement_pct"]) + " |",
                "|---|---|---|" + "---|" * len(diag["thesis_improvement_pct"])]
        for c in diag["candidates"]:
            cells = []
            for ctrl in diag["thesis_improvement_pct"]:
                if ctrl in c["mean"]["filtered"]:
                    cells.append(f"{c['mean']['filtered'][ctrl]:.1f} / {c['mean']['bands'][ctrl]:.1f} % "
                                 f"({c['single_run_std_pp']['filtered'][ctrl]:.1f} pp)")
                else:
                    cells.append("–")
            out.append(f"| {c['name']} | {c['source']} | {len(c['seeds'])} | " + " | ".join(cells) + " |")
        th = ", ".join(f"{k} {lo:g}" + (f"–{hi:g}" if hi != lo else "") + " %"
                       for k, (lo, hi) in diag["thesis_improvement_pct"].items())
        out += ["", f"Thesis (improvement over passive, + = better): {th}. {diag.get('note', '')}".rstrip(), ""]
    return out


def comparison_page(results: dict) -> str:
    """The MyST page: every reproduced thesis number, ours, tolerance and its source, and the misses' computations.

    Parameters
    ----------
    results : dict
        A ``results.json`` of ``ride-opt reproduce`` (a quick run is enough; the controller
        diagnosis is included when the run has it).

    Returns
    -------
    str
        Markdown (MyST).
    """
    meta = _d(results.get("meta"))
    lines = ["(thesis-comparison)=", "# Thesis comparison", "",
             f"Generated from a {'quick' if meta.get('quick') else 'full'} `ride-opt reproduce` run "
             f"({meta.get('created', 'unknown date')}) by `ride_opt.study.report_thesis`; do not edit by hand. "
             "A check is ✓ / ✗ against the tolerance beside it; a change % whose tolerance is as wide as the "
             f"thesis effect itself is '{NOT_CHECKED}' with the seeds it would need "
             "(seeds ∝ (scatter / effect)², from the run's own per-seed scatter).", "",
             "## How each quantity is computed", "", "| quantity | our metric | why it is the thesis' method |",
             "|---|---|---|"]
    lines += [f"| {q} | {m} | {w} |" for q, m, w in METRICS_USED]
    lines += ["", "## Every reproduced thesis number", "",
              "| source | quantity | ours | thesis | diff | tolerance | check |", "|---|---|---|---|---|---|---|"]
    sources: dict[str, str] = {}
    counts = {"✓": 0, "✗": 0, NOT_CHECKED: 0, "–": 0}
    for src, q, r, tol_src in comparison_rows(results):
        key = sources.setdefault(tol_src, f"T{len(sources) + 1}")
        d = r.get("diff_pp")
        diff = f"{d:+.1f} pp" if d is not None else ("–" if r.get("diff_pct") is None else f"{r['diff_pct']:+.2f} %")
        c = _check(r)
        counts[NOT_CHECKED if c.startswith(NOT_CHECKED) else c] += 1
        lines.append(f"| {src} | {q} | {_num(r.get('value'))} | {_num(r.get('thesis'))} | {diff} | {_tol(r)} "
                     f"[{key}] | {c} |")
    lines += ["", f"{counts['✓']} within tolerance, {counts['✗']} outside, {counts[NOT_CHECKED]} {NOT_CHECKED}, "
                  f"{counts['–']} without a tolerance.", "", "Tolerance sources:", ""]
    lines += [f"- [{k}] {src}" for src, k in sources.items()]
    lines += ["", "## The misses and the computations that explain them", "",
              "Each strict xfail in `tests/` names its cause and the sensitivity test that computes it "
              "(`tests/test_thesis_sensitivity.py`); the numbers behind them:", ""]
    lines += sensitivity_lines(results)
    return "\n".join(lines).rstrip() + "\n"


def page_inputs(results: dict) -> dict:
    """The parts of ``results`` the page reads (committed as ``docs/thesis_comparison.json``)."""
    keep = {k: _d(results.get(k)) or None for k in ("modes", "static_loads", "beaming", "ride")}
    keep["meta"] = {k: _d(results.get("meta")).get(k) for k in ("quick", "created")}
    design = _d(results.get("design"))
    keep["design"] = {"table_4_3": design.get("table_4_3"), "thesis_sensitivity": design.get("thesis_sensitivity")}
    ctrl = _d(results.get("controllers"))
    keep["controllers"] = {"thesis_comparison": ctrl.get("thesis_comparison"),
                           "smooth_road_diagnosis": ctrl.get("smooth_road_diagnosis")}
    for key in ("smooth_road_diagnosis", "gravel_fuzzy_diagnosis"):
        if results.get(key):
            keep[key] = results[key]
    return keep


def main(argv: list[str] | None = None) -> int:
    """``python -m ride_opt.study.report_thesis RESULTS.json PAGE.md [DIAGNOSIS.json]``: write the page and its inputs.

    Parameters
    ----------
    argv : list of str, optional
        ``RESULTS.json PAGE.md`` and optionally a JSON with ``smooth_road_diagnosis`` and/or
        ``gravel_fuzzy_diagnosis`` (:meth:`ride_opt.study.sensitivity.ControllerDiagnosis.to_dict`
        of :func:`~ride_opt.study.sensitivity.controller_diagnosis` /
        :func:`~ride_opt.study.sensitivity.gravel_fuzzy_sensitivity`) to include.

    Returns
    -------
    int
        0, or 2 with a one-line message on bad arguments.
    """
    args = sys.argv[1:] if argv is None else argv
    if len(args) not in (2, 3):
        print("usage: python -m ride_opt.study.report_thesis RESULTS.json PAGE.md [DIAGNOSIS.json]", file=sys.stderr)
        return 2
    try:
        with open(args[0]) as fh:
            results = json.load(fh)
        if len(args) == 3:   # {"smooth_road_diagnosis": ..., "gravel_fuzzy_diagnosis": ...}
            with open(args[2]) as fh:
                results.update({k: v for k, v in json.load(fh).items()
                                if k in ("smooth_road_diagnosis", "gravel_fuzzy_diagnosis")})
    except (OSError, json.JSONDecodeError) as exc:
        print(f"report_thesis: cannot read {getattr(exc, 'filename', None) or 'the JSON input'}: {exc}",
              file=sys.stderr)
        return 2
    text = json.dumps(page_inputs(results), indent=1, allow_nan=False)
    with open(args[1][:-3] + ".json" if args[1].endswith(".md") else args[1] + ".json", "w") as fh:
        fh.write(text + "\n")
    with open(args[1], "w") as fh:   # rendered from the JSON as written (the page test reads it back)
        fh.write(comparison_page(json.loads(text)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
