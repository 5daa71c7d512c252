"""Figures: one style/save helper, file names and titles by run, panel contents (issue 14, Figures).

Each figure function is run on small real inputs; the figure objects are captured as they
are saved (``Figure.savefig`` wrapped), so the tests read the titles, legends, axes and
line data that went into the PNG.
"""

import os

import matplotlib.figure
import numpy as np
import pytest

from ride_opt.errors import ParameterError
from ride_opt.params import load_truck
from ride_opt.plotting import figures, style
from ride_opt.units import mph


@pytest.fixture
def saved(monkeypatch):
    """List of ``(path, figure)`` of every figure saved during the test (the PNG is still written)."""
    out = []
    original = matplotlib.figure.Figure.savefig

    def record(fig, path, *args, **kwargs):
        out.append((os.fspath(path), fig))
        return original(fig, path, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", record)
    return out


def _visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def _legend_texts(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg else []


def _suptitle(fig):
    return fig._suptitle.get_text() if fig._suptitle is not None else ""


def test_figure_path_rejects_non_png_and_creates_the_directory(tmp_path):
    with pytest.raises(ParameterError, match="path"):
        style.figure_path(tmp_path / "fig.pdf")
    with pytest.raises(ParameterError, match="path"):
        style.figure_path(3)
    p = style.figure_path(tmp_path / "a" / "b" / "fig.png")
    assert os.path.isdir(os.path.dirname(p))


def test_one_path_helper_for_every_plot_module():
    # the two copies of the path check (plotting/__init__, design/plots) are gone: every module uses style's
    import ride_opt.design.plots as dp
    import ride_opt.plotting as pl
    import ride_opt.sweep.plots as sp

    assert not hasattr(pl, "_path") and not hasattr(dp, "_path")
    assert dp.figure_path is style.figure_path and pl.save_figure is style.save_figure
    assert sp.save_figure is style.save_figure and figures.save_figure is style.save_figure


def test_ride_plots_are_named_and_titled_by_road_controller_and_seed(tmp_path, saved):
    from ride_opt.analysis.ride import run_ride

    truck = load_truck()
    a = run_ride(truck, road="gravel", speed_mph=40.0, duration_s=4.0, seed=3, controller="skyhook",
                 plots_dir=str(tmp_path))
    b = run_ride(truck, road="gravel", speed_mph=40.0, duration_s=4.0, seed=4, controller="skyhook",
                 plots_dir=str(tmp_path))
    names = sorted(os.path.basename(p) for p in a["figures"] + b["figures"])
    assert names == ["strokes_gravel_40mph_skyhook_seed3.png", "strokes_gravel_40mph_skyhook_seed4.png",
                     "third_octave_gravel_40mph_skyhook_seed3.png", "third_octave_gravel_40mph_skyhook_seed4.png"]
    assert all(os.path.getsize(tmp_path / n) > 0 for n in names)   # the second run did not overwrite the first
    by_name = {os.path.basename(p): fig for p, fig in saved}
    spec = by_name["third_octave_gravel_40mph_skyhook_seed3.png"]
    assert "gravel" in _suptitle(spec) and "skyhook" in _suptitle(spec) and "seed 3" in _suptitle(spec)
    strokes = by_name["strokes_gravel_40mph_skyhook_seed4.png"]
    assert "seed 4" in strokes.axes[0].get_title() and "skyhook" in strokes.axes[0].get_title()


def test_third_octave_figure_starts_at_half_a_hertz(tmp_path, saved):
    # the seat heave mode is at 0.77-0.79 Hz (Table 4.1): the 0.5, 0.63 and 0.8 Hz bands must be drawn
    from ride_opt.analysis.frequency import ride_frequency_domain

    fr = ride_frequency_domain(load_truck(), "smooth_highway", mph(60))
    figures.third_octave_figure(str(tmp_path / "t.png"), (fr.bands_vertical, fr.bands_longitudinal), "baseline")
    (_, fig), = saved
    for ax in fig.axes:
        curve = [ln for ln in ax.get_lines() if ln.get_label() == "baseline"][0]
        f = np.asarray(curve.get_xdata())
        # the curve is drawn at the exact band centres 10^(n/10) Hz (0.5 Hz band: n = -3; 0.8 Hz: n = -1)
        assert f.min() == pytest.approx(10 ** (-3 / 10), rel=1e-12)
        assert np.any(np.abs(f - 10 ** (-1 / 10)) < 1e-12)
        assert ax.get_xlim()[0] < 0.5


def test_before_after_legend_shows_each_panels_value(tmp_path, saved):
    from ride_opt.analysis.frequency import ride_frequency_domain
    from ride_opt.design.plots import plot_before_after

    before = load_truck()
    after = before.replace(u=before.u - 0.3)
    plot_before_after(before, after, str(tmp_path / "ba.png"))
    (_, fig), = saved
    rb = ride_frequency_domain(before, "smooth_highway", 26.8224).weighted_rms_g
    ra = ride_frequency_domain(after, "smooth_highway", 26.8224).weighted_rms_g
    vert, fore = fig.axes[0], fig.axes[1]
    assert any(f"{rb['vertical']:.4f} g" in t for t in _legend_texts(vert))
    assert any(f"{ra['vertical']:.4f} g" in t for t in _legend_texts(vert))
    assert any(f"{rb['longitudinal']:.4f} g" in t for t in _legend_texts(fore))
    assert not any(f"{rb['total']:.4f}" in t for t in _legend_texts(vert))   # the total goes to the title
    assert f"{rb['total']:.4f} g" in _suptitle(fig) and f"{ra['total']:.4f} g" in _suptitle(fig)


def _spectrum(scale, fc):
    return {"centre_hz": fc.tolist(), "vertical_rms_m_s2": (scale * np.ones_like(fc)).tolist(),
            "longitudinal_rms_m_s2": np.ones_like(fc).tolist()}


def test_controller_comparison_has_road_every_configuration_and_band_change(tmp_path, saved):
    from ride_opt.comfort import third_octave_bands

    fc = third_octave_bands(0.5, 80.0).nominal_hz
    spectra = {"passive": _spectrum(0.1, fc), "skyhook": _spectrum(0.2, fc), "FSO1": _spectrum(0.05, fc)}
    summary = {"passive": {"vertical_g": 0.05, "max_stroke_m": 0.05},
               "skyhook": {"vertical_g": 0.04, "max_stroke_m": 0.07}, "FSO1": {"vertical_g": 0.03, "max_stroke_m": 0.05}}
    figures.controller_comparison_figure(str(tmp_path / "c.png"), "gravel 40 mph", spectra, summary=summary)
    (_, fig), = saved
    assert "gravel 40 mph" in _suptitle(fig)
    axes = _visible_axes(fig)
    # two families (semi-active laws: skyhook; LQG/FSO: FSO1), a spectrum and a dB panel each, and the bars
    assert len(axes) == 5
    assert not any("fore-aft" in ax.get_title().lower() for ax in axes)
    spec_sky, db_sky, spec_fso, db_fso, bars = axes
    assert {"passive", "skyhook"} == {ln.get_label() for ln in spec_sky.get_lines()} - {
        ln.get_label() for ln in spec_sky.get_lines() if ln.get_label().startswith("ISO")}
    assert "FSO1" in _legend_texts(db_fso) and "passive" in _legend_texts(db_fso)
    assert "skyhook" not in _legend_texts(db_fso)
    # doubling a band is +20 log10(2) = +6.02 dB; halving it -6.02 dB
    assert np.allclose({ln.get_label(): ln for ln in db_sky.get_lines()}["skyhook"].get_ydata(), 20 * np.log10(2.0))
    assert np.allclose({ln.get_label(): ln for ln in db_fso.get_lines()}["FSO1"].get_ydata(), -20 * np.log10(2.0))
    assert spec_fso.get_shared_x_axes().joined(spec_fso, spec_sky) and db_fso.get_shared_y_axes().joined(db_fso, db_sky)
    heights = sorted(round(b.get_height(), 6) for b in bars.patches)
    assert heights == sorted([-20.0, 40.0, -40.0, 0.0])   # (0.04/0.05 - 1), (0.07/0.05 - 1), ... in %


def test_controller_comparison_of_seventeen_curves_has_a_row_per_family(tmp_path, saved):
    from ride_opt.comfort import third_octave_bands
    from ride_opt.sweep.runner import gravel_comparison_spec

    fc = third_octave_bands(0.5, 80.0).nominal_hz
    names = list(gravel_comparison_spec(1, 120.0).axes["controller"]) + ["FSO1", "FSO2", "nmpc_N20"]
    spectra = {n: _spectrum(0.1 + 0.01 * k, fc) for k, n in enumerate(names)}
    figures.controller_comparison_figure(str(tmp_path / "c.png"), "gravel 40 mph", spectra)
    (_, fig), = saved
    families = figures.controller_families(names)
    assert [f[0] for f in families] == ["semi-active laws", "LQG, FSO", "thesis MPCs", "our MPCs"]
    assert sum(len(f[2]) for f in families) == len(names) - 1    # every configuration but passive, once
    assert "nmpc_N20" in families[2][2]                          # a horizon variant stays in its family
    axes = _visible_axes(fig)
    assert len(axes) == 2 * len(families)                         # no summary: no bar panel
    for (_, _, members), db in zip(families, axes[1::2]):
        shown = [t for t in _legend_texts(db) if not t.startswith("ISO")]
        assert shown == members + ["passive"]                     # each curve labelled, passive in every row
        colors = [ln.get_color() for ln in db.get_lines() if ln.get_label() in members]
        assert len(set(colors)) == len(colors)                    # distinct colours inside a panel


def test_controller_comparison_needs_passive(tmp_path):
    with pytest.raises(ParameterError, match="passive"):
        figures.controller_comparison_figure(str(tmp_path / "c.png"), "gravel", {"skyhook": {}})


def test_clip_limits_keep_an_outlier_off_the_axis():
    from ride_opt.sweep.plots import clip_limits

    pts = [(0, -40.0, -45.0, -35.0), (1, 14.0, -23.0, 51.0), (2, 427.0, 10.0, 844.0), (3, -18.0, -25.0, -11.0)]
    lo, hi = clip_limits(pts)
    assert lo < -45.0 and 51.0 < hi < 427.0       # every other interval whole, the outlier beyond the edge
    assert clip_limits(pts[:2] + pts[3:]) is None  # no outlier: autoscale


@pytest.mark.slow
def test_bump_reference_agrees_with_the_time_simulation_and_the_figure_shows_it(tmp_path, saved):
    # independent computation: SciPy Radau (rtol 1e-8) on the continuous model with the exact half-sine input,
    # against the simulator's zero-order hold of mid-step samples. Tolerance from the two discretisations, for a
    # response whose content near the peak is at most the bump's 26.8 Hz (omega_b): each peak is read on a
    # grid (reference dt_ref, simulator dt_sim), which can miss a peak by up to 1 - cos(omega_b dt / 2)
    # ~ (omega_b dt)^2 / 8; the mid-step ZOH of the input errs by (omega_b h)^2 / 24 per sub-step h; plus the
    # reference's rtol.
    from ride_opt.analysis.validation_bump import bump_reference, bump_run

    truck = load_truck()
    sim = bump_run(truck)
    ref = bump_reference(truck)
    omega_b = 2 * np.pi * 26.8
    dt_sim = float(np.median(np.diff(sim.t)))
    dt_ref = float(np.median(np.diff(ref.t)))
    h = dt_sim  # outputs are written every sub-step
    tol = (omega_b * dt_ref) ** 2 / 8 + (omega_b * dt_sim) ** 2 / 8 + (omega_b * h) ** 2 / 24 + 1e-8
    for key in ("seat_accel", "tyre_force_1", "tyre_force_2", "tyre_force_3", "tyre_force_4", "tyre_force_5"):
        assert np.max(np.abs(sim.outputs[key])) == pytest.approx(ref.peaks()[key], rel=tol), key
    # axle deflection (Fig. 3.5) peaks near the 1 cm bump height: the tyre compresses ~ by the bump under the
    # heavy unsprung mass at 26.8 Hz (well above the 8-12 Hz wheel hop)
    assert 0.006 < np.max(ref.axle_deflection_m) < 0.0105
    figures.bump_figure(str(tmp_path / "bump.png"), sim, reference=ref)
    (_, fig), = saved
    titles = [ax.get_title() for ax in fig.axes]
    assert len(fig.axes) == 5 and any("Fig. 3.4" in t for t in titles) and any("Fig. 3.5" in t for t in titles)
    seat = fig.axes[-1]
    assert {"seat vertical, time simulation", "seat vertical, reference"} <= set(_legend_texts(seat))


def test_figure_index_one_line_per_figure(tmp_path):
    from ride_opt.study.figure_index import figure_index_lines, figure_question

    for name in ("fig5_21_controllers_gravel.png", "fig4_7_strokes_gravel.png", "fig3_4_3_5_bump.png",
                 "fig4_22_rear_cab_before_after.png", "fig4_16_cab_damping_gravel.png"):
        assert figure_question(name) is not None, name
    assert figure_question("fig5_21_controllers_gravel.png")[0] == "Fig. 5.21"
    for name in ("fig5_19_controllers_smooth_highway.png", "mystery.png"):
        (tmp_path / name).write_bytes(b"")
    lines = figure_index_lines(str(tmp_path))
    rows = [ln for ln in lines if ln.startswith("| [")]
    assert len(rows) == 2
    assert "Fig. 5.19" in rows[1] or "Fig. 5.19" in rows[0]
    assert any("mystery.png" in r and "(not indexed)" in r for r in rows)


def _ensemble_rows(factors, seeds=8, failed=()):
    """Rows of a synthetic gravel ensemble: controller c on seed s gives base_s * factor_c * (1 + noise)."""
    rng = np.random.default_rng(7)
    base = 0.1 * (1.0 + 0.3 * rng.standard_normal(seeds))
    rows = []
    for c, fac in factors.items():
        for s in range(seeds):
            bad = (c, s) in failed
            rows.append({"key": f"{c}-{s}", "road": "gravel", "speed_mph": 40.0, "controller": c, "horizon": None,
                         "seed": s, "status": "failed" if bad else "ok", "error": "boom" if bad else None,
                         "wall_s": 1.0, "weighted_rms_vertical_g": base[s] * fac * (1 + 0.05 * rng.standard_normal())})
    return rows


def test_ensemble_figure_shows_every_seed_and_the_summary_intervals(tmp_path, saved):
    from scipy import stats

    from ride_opt.sweep.plots import plot_ensemble_distribution
    from ride_opt.sweep.results import summarize

    rows = _ensemble_rows({"passive": 1.0, "skyhook": 1.15, "quadrant": 5.0, "lqg": 0.7}, failed={("lqg", 2)})
    summary = summarize(rows, ["weighted_rms_vertical_g"], ["road", "speed_mph", "controller", "horizon"])
    path = plot_ensemble_distribution(rows, summary, tmp_path / "gravel_seed_ensemble.png", title="gravel 40 mph")
    assert os.path.getsize(path) > 10_000
    (_, fig), = saved
    left, right = _visible_axes(fig)
    assert [t.get_text() for t in left.get_yticklabels()] == ["passive (8/8)", "skyhook (8/8)", "quadrant (8/8)",
                                                              "lqg (7/8)"]
    assert left.get_shared_y_axes().joined(left, right)
    # the mean ± CI drawn is the Student-t interval of the mean: t_{0.975, n-1} s / sqrt(n), computed here again
    sky = np.array([r["weighted_rms_vertical_g"] for r in rows if r["controller"] == "skyhook"])
    half = stats.t.ppf(0.975, sky.size - 1) * sky.std(ddof=1) / np.sqrt(sky.size)
    bars = [c for c in left.containers if hasattr(c, "has_xerr") and c.has_xerr]
    xs = {round(float(b.lines[0].get_ydata()[0]) + 0.3): b for b in bars}
    seg = xs[1].lines[2][0].get_segments()[0]
    assert seg[0][0] == pytest.approx(sky.mean() - half, rel=1e-12)
    assert seg[1][0] == pytest.approx(sky.mean() + half, rel=1e-12)
    # right panel: the per-seed change dots average to the summary's paired change % (lqg: 7 pairs, seed 2 failed)
    c = summary.find(controller="lqg").vs_baseline["weighted_rms_vertical_g"]
    dots = [ln for ln in right.get_lines() if ln.get_marker() == "o" and len(ln.get_xdata()) == c.n_pairs]
    assert c.n_pairs == 7 and dots
    assert np.mean(dots[0].get_xdata()) == pytest.approx(c.pct_mean, rel=1e-12)
    # quadrant (5 x passive, about +400 %) is off the clipped axis: an arrow with the summary's change and CI written
    q = summary.find(controller="quadrant").vs_baseline["weighted_rms_vertical_g"]
    assert 250.0 < q.pct_mean < 550.0 and right.get_xlim()[1] < q.pct_ci95_low
    assert f"{q.pct_mean:+.0f} [{q.pct_ci95_low:+.0f}, {q.pct_ci95_high:+.0f}]" in [t.get_text() for t in right.texts]
    assert "change vs passive" in right.get_xlabel()


def test_ensemble_figure_refuses_a_summary_of_several_roads(tmp_path):
    from ride_opt.sweep.plots import plot_ensemble_distribution
    from ride_opt.sweep.results import summarize

    rows = _ensemble_rows({"passive": 1.0, "skyhook": 1.1})
    rows += [dict(r, road="smooth_highway", key=r["key"] + "s") for r in rows]
    summary = summarize(rows, ["weighted_rms_vertical_g"], ["road", "speed_mph", "controller", "horizon"])
    with pytest.raises(ParameterError, match="summary"):
        plot_ensemble_distribution(rows, summary, tmp_path / "e.png")
    with pytest.raises(ParameterError, match="metric"):
        plot_ensemble_distribution(rows, summary, tmp_path / "e.png", metric="comfort_class")


def test_design_figures_give_speeds_in_mph(tmp_path, saved):
    from ride_opt.design.plots import plot_before_after

    plot_before_after(load_truck(), load_truck(), str(tmp_path / "ba.png"), speed_m_s=mph(60.0))
    plot_before_after(load_truck(), load_truck(), str(tmp_path / "bb.png"), road="gravel", speed_m_s=mph(40.0))
    titles = [_suptitle(fig) for _, fig in saved]
    assert "smooth_highway at 60 mph" in titles[0] and "gravel at 40 mph" in titles[1]
    assert not any("m/s" in t for t in titles)
    assert style.speed_text(26.8224) == "60 mph" and style.speed_text(mph(40.0)) == "40 mph"


def test_gravel_ensemble_stage_writes_its_figure_and_the_index_names_it(tmp_path, monkeypatch, saved):
    # the stage of `ride-opt reproduce` on a small ensemble (2 controllers x 3 seeds x 3 s; the full one is 14 x 20
    # x 120 s): the figure is written into the figures folder, listed in the comparison and in the report's index
    import ride_opt.sweep.runner as runner
    from ride_opt.study import stage_control
    from ride_opt.study.figure_index import figure_index_lines

    full = runner.gravel_comparison_spec
    monkeypatch.setattr(runner, "gravel_comparison_spec",
                        lambda seeds, duration_s, quick=False, controllers=None: full(seeds, duration_s, quick,
                                                                                      ("passive", "skyhook")))
    comp = stage_control.gravel_ensemble_stage(seeds=3, duration_s=3.0, workers=1, fig_dir=str(tmp_path))
    assert [os.path.basename(p) for p in comp.figures] == [stage_control.ENSEMBLE_FIGURE]
    assert comp.to_dict()["figures"] == comp.figures and os.path.getsize(comp.figures[0]) > 10_000
    (_, fig), = saved
    left, right = _visible_axes(fig)
    assert [t.get_text() for t in left.get_yticklabels()] == ["passive (3/3)", "skyhook (3/3)"]
    sky = comp.controllers["skyhook"]
    # the CI drawn in the right panel is the comparison's (the report's table) paired change CI
    lo, hi = sky["change_pct_vs_passive"]["weighted_rms_vertical_g"]["change_pct_ci95"]
    (bar,) = [c for c in right.containers if getattr(c, "has_xerr", False)]
    seg = bar.lines[2][0].get_segments()[0]
    assert (seg[0][0], seg[1][0]) == pytest.approx((lo, hi), rel=1e-12)
    row = [ln for ln in figure_index_lines(str(tmp_path)) if stage_control.ENSEMBLE_FIGURE in ln]
    assert len(row) == 1 and "(not indexed)" not in row[0]
