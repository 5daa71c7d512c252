"""Figures of ride results (thesis Fig. 3.4/3.5, 4.5-4.7, 5.19/5.21 style): PNG files a person can look at.

Style and saving: :mod:`ride_opt.plotting.style`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ride_opt import plotting
from ride_opt.plotting.style import controller_style, save_figure, slug, subplots

if TYPE_CHECKING:
    from ride_opt.analysis.simulate import SimulationResult
    from ride_opt.comfort.bands import BandSpectrum


def _spectra_arrays(spectra: Any) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Band centres, vertical and longitudinal RMS of a spectra dict (``centre_hz``...) or a
    ``(vertical, longitudinal)`` pair of :class:`~ride_opt.comfort.bands.BandSpectrum`."""
    if isinstance(spectra, dict):
        return (np.asarray(spectra["centre_hz"]), np.asarray(spectra["vertical_rms_m_s2"]),
                np.asarray(spectra["longitudinal_rms_m_s2"]))
    bv, bl = spectra
    return bv.centre_hz, bv.rms, bl.rms


def band_selection(fc: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
    """Bands shown on the seat spectra: 0.5 Hz (below the 0.77 Hz seat mode) to 80 Hz."""
    return (fc >= 0.99 * plotting.F_MIN_HZ) & (fc <= 81.0)


def third_octave_figure(path: str, spectra: Mapping[str, list[float]] | tuple[BandSpectrum, BandSpectrum]
                        | list[Mapping[str, list[float]] | tuple[BandSpectrum, BandSpectrum]],
                        labels: str | Sequence[str], title: str | None = None) -> str:
    """1/3-octave seat RMS of one or several runs against the ISO 2631:1974 boundaries (Fig. 4.5/4.6).

    The bands start at 0.5 Hz (the seat heave mode is at 0.77-0.79 Hz); the 1974 boundaries are
    drawn where they are defined, 1 to 80 Hz.
    """
    if not isinstance(spectra, list):
        spectra, labels = [spectra], [labels]  # type: ignore[assignment, list-item]
    arrays = [_spectra_arrays(s) for s in spectra]
    fc = arrays[0][0]
    keep = band_selection(fc)
    return plotting.plot_third_octave_vs_iso1974(fc[keep], np.array([a[1][keep] for a in arrays]),
                                                 np.array([a[2][keep] for a in arrays]), path, labels=labels,
                                                 title=title)


def stroke_figure(path: str, sim: SimulationResult, label: str = "", z_linear_m: float = 0.075) -> str:
    """Seat and cab strokes against time with the bump-stop lines (Fig. 4.7)."""
    fig, axes = subplots(2, 1, figsize=(9, 6), sharex=True)
    t = sim.t
    axes[0].plot(t, 100 * sim.outputs["seat_stroke"], lw=0.6, label="seat stroke")
    for s in (1, -1):
        axes[0].axhline(100 * s * z_linear_m, color="r", ls="--", lw=1, label="bump stop" if s == 1 else None)
    axes[0].set_ylabel("seat stroke, cm")
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"Seat and cab suspension strokes, {label}" if label else "Seat and cab suspension strokes")
    axes[1].plot(t, 100 * sim.outputs["cab_rear_stroke"], lw=0.6, label="rear cab")
    axes[1].plot(t, 100 * sim.outputs["cab_front_stroke"], lw=0.6, label="front cab")
    axes[1].set_ylabel("cab stroke, cm")
    axes[1].set_xlabel("time, s")
    axes[1].legend(loc="upper right")
    return save_figure(fig, path)


def ride_figures(plots_dir: str | Path, spectra: Mapping[str, list[float]] | tuple[BandSpectrum, BandSpectrum],
                 sim: SimulationResult | None = None,
                 label: str = "", road: str | None = None, speed_mph: float | None = None,
                 controller: str | None = None, seed: int | None = None,
                 method: str | None = None) -> list[str]:
    """Write the figures of one ride run into ``plots_dir`` and return their paths.

    File names and titles carry the road, speed, controller and seed (time domain) or
    ``frequency`` (frequency domain), so runs written into one directory do not overwrite
    each other: ``third_octave_<road>_<speed>mph_<controller>_seed<seed>.png`` and
    ``strokes_<...>.png``.
    """
    os.makedirs(plots_dir, exist_ok=True)
    run = "frequency domain" if method == "frequency" else (f"seed {seed}" if seed is not None else None)
    parts = [p for p in (road, f"{speed_mph:g} mph" if speed_mph is not None else None, controller, run) if p]
    title = ", ".join(parts) or label
    name = slug(road, f"{speed_mph:g}mph" if speed_mph is not None else None, controller,
                "frequency" if method == "frequency" else (f"seed{seed}" if seed is not None else None)) or slug(label)
    paths = [third_octave_figure(os.path.join(plots_dir, f"third_octave_{name}.png"), spectra, controller or label,
                                 title=f"Seat 1/3-octave RMS: {title}")]
    if sim is not None:
        paths.append(stroke_figure(os.path.join(plots_dir, f"strokes_{name}.png"), sim, title))
    return paths


#: the controller families of the comparison figure, one row of panels each: (short name, title, names); a name
#: matches with an ``_N<h>`` or `` N=<h>`` horizon suffix; names of no family go to a last "other" row
CONTROLLER_FAMILIES: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("semi-active laws", "semi-active laws: skyhook §5.2, fuzzy §5.4, quadrant §5.10", ("skyhook", "fuzzy", "quadrant")),
    ("LQG, FSO", "LQG §5.1; fuzzy with optimal cab mounts: FSO1 §5.7, FSO2 §5.8", ("lqg", "FSO1", "FSO2")),
    ("thesis MPCs", "thesis MPC formulations §5.9 (cost E.9, eq. 5.29): IPOPT, our SQP and RTI",
     ("nmpc", "weighted_nmpc_thesis", "nmpc_sqp", "nmpc_rti")),
    ("our MPCs", "our MPCs: W_k cost with terminal cost, one QP per step, preview",
     ("weighted_nmpc", "weighted_nmpc_sqp", "weighted_nmpc_rti", "qp_mpc", "preview_mpc")),
)


def _base_name(name: str) -> str:
    """A configuration name without its horizon suffix (``nmpc_N20``, ``nmpc N=20`` -> ``nmpc``)."""
    import re

    return re.sub(r"(_N\d+| N=\d+)$", "", str(name).split(" (")[0])


def controller_families(names: Sequence[str]) -> list[tuple[str, str, list[str]]]:
    """Split configuration names into :data:`CONTROLLER_FAMILIES` (in their order), dropping ``passive``.

    Parameters
    ----------
    names : sequence of str
        Controller or configuration names (``passive`` is the reference of every family).

    Returns
    -------
    list of (str, str, list of str)
        ``(short name, title, names in it)`` of the families that have a name, then
        ``("other", ...)`` for names of no family.
    """
    out: list[tuple[str, str, list[str]]] = []
    taken: set[str] = set()
    for short, title, members in CONTROLLER_FAMILIES:
        mine = [n for m in members for n in names if _base_name(n) == m and n not in taken]
        taken.update(mine)
        if mine:
            out.append((short, title, mine))
    rest = [n for n in names if n not in taken and n != "passive"]
    if rest:
        out.append(("other", "other configurations", rest))
    return out


def _panel_styles(names: Sequence[str]) -> dict[str, dict[str, str]]:
    """:func:`controller_style` of each name of one panel; a name without a fixed colour, or whose colour is
    already used in the panel, gets the first free colour of the tab10 cycle (strong colours, not the pale extras).

    Parameters
    ----------
    names : sequence of str

    Returns
    -------
    dict
        ``{name: {"color", "ls"}}``.
    """
    from ride_opt.plotting.style import CONTROLLER_COLORS

    palette = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
               "#7f7f7f")
    fixed = {n: CONTROLLER_COLORS.get(_base_name(n)) for n in names}
    used = {"k"} | {c for c in fixed.values() if c}
    out = {}
    for i, n in enumerate(names):
        st = dict(controller_style(n, i))
        if fixed[n] is None or list(fixed.values()).index(fixed[n]) != i:
            st["color"] = next((c for c in palette if c not in used), st["color"])
        used.add(st["color"])
        out[n] = st
    return out


def controller_comparison_figure(path: str, road_label: str, spectra: Mapping[Any, Any],
                                 summary: Mapping[str, dict[str, float]] | None = None,
                                 names: Sequence[str] | None = None, notes: dict[str, Any] | None = None) -> str:
    """Controller comparison on one road (thesis Fig. 5.19 / 5.21), one row of panels per controller family.

    Every family of :func:`controller_families` (semi-active laws; LQG and FSO1/FSO2; the
    thesis' MPC formulations; ours) gets a row of two panels, each with the passive seat as
    the reference: left, the seat's vertical 1/3-octave RMS against the ISO 2631:1974 FDP
    boundaries; right, the change of each band against the passive seat, dB.  The panels of
    a column share their axes, so the rows compare directly.  A last panel gives the weighted
    vertical RMS and maximum seat stroke of each controller (mean over the study's seeds)
    against the passive seat, %, grouped by family.  The fore-aft spectrum is not shown: the
    seat damper acts along the seat's vertical axis and leaves the cab's fore-aft motion, hence
    the seat's fore-aft acceleration (``ds`` times the cab pitch acceleration), unchanged.

    Parameters
    ----------
    path : str
        Output PNG.
    road_label : str
        Road and speed, e.g. ``"gravel 40 mph"``; goes into the title.
    spectra : dict
        ``{name: third_octave dict}`` (``centre_hz``, ``vertical_rms_m_s2``, ...), one run per
        controller; must contain ``passive``.
    summary : dict, optional
        ``{name: {"vertical_g": float, "max_stroke_m": float}}`` means over the seeds.
    names : sequence of str, optional
        Plotting order inside a family (default: the keys of ``spectra``).
    notes : dict, optional
        ``{name: str}`` appended to the legend label (e.g. the simulated duration).

    Returns
    -------
    str
        The PNG path.

    Raises
    ------
    ParameterError
        If ``spectra`` has no ``passive`` run.
    """
    names = list(names or spectra)
    if "passive" not in spectra:
        from ride_opt.errors import ParameterError

        raise ParameterError("spectra", sorted(spectra), "a dict with a 'passive' run")
    names = [n for n in names if n in spectra]
    fc, _, _ = _spectra_arrays(spectra["passive"])
    keep = band_selection(fc)
    f = fc[keep]
    vert = {n: _spectra_arrays(spectra[n])[1][keep] for n in names}
    families = controller_families(names)
    order = [n for _, _, members in families for n in members]
    styles = {"passive": {"color": "k", "ls": "-"}}
    for _, _, members in families:
        styles.update(_panel_styles(members))
    label = {n: n + (f" ({notes[n]})" if notes and notes.get(n) else "") for n in names}
    fig = _figure_with_grid((15.0, 3.3 * len(families) + (3.6 if summary else 0.6)),
                            [3.0] * len(families) + ([3.0] if summary else []), len(families))
    band = f <= 20.5   # the weighted RMS comes from below ~20 Hz (Wk); above, the ratios of tiny values say little
    p = vert["passive"]
    spec_axes, db_axes = fig.axes[0:2 * len(families):2], fig.axes[1:2 * len(families):2]
    for k, ((_, title, members), ax0, ax1) in enumerate(zip(families, spec_axes, db_axes)):
        shown = ["passive"] + members
        plotting.draw_iso1974_panel(ax0, "vertical", f, np.array([vert[n] for n in shown]),
                                    [label[n] for n in shown], styles=[styles[n] for n in shown])
        ax0.get_legend().remove()
        ax0.set_title(title, fontsize=9.5, fontweight="bold")
        ax0.set_ylabel("vertical RMS (m/s$^2$)")
        for j, n in enumerate(members):
            with np.errstate(divide="ignore", invalid="ignore"):
                db = 20.0 * np.log10(vert[n][band] / p[band])
            # a marker and size per curve: curves that coincide (an IPOPT preset and its SQP twin) stay visible
            ax1.semilogx(f[band], db, marker="osD^v*"[j % 6], ms=6.5 - 0.9 * (j % 6), mfc="none" if j else None,
                         label=label[n], **styles[n])
        ax1.axhline(0.0, color="k", lw=1.0, label="passive (0 dB)")
        ax1.set_ylabel("band vs passive, dB")
        ax1.set_title("change of each band vs passive, dB (+6 dB = x2; < 0: better)", fontsize=9)
        # one legend per row, beside its dB panel: the family's curves, passive, the ISO boundaries
        h1, l1 = ax1.get_legend_handles_labels()
        h0, l0 = ax0.get_legend_handles_labels()
        iso = [(h, lab) for h, lab in zip(h0, l0) if lab.startswith("ISO")]
        passive = [(h, lab) for h, lab in zip(h0, l0) if lab == label["passive"]]
        pairs = list(zip(h1, l1))[:len(members)] + passive + iso
        ax1.legend([h for h, _ in pairs], [lab for _, lab in pairs], loc="upper left", bbox_to_anchor=(1.01, 1.0),
                   fontsize=7.5)
        if k == len(families) - 1:
            ax0.set_xlabel("1/3-octave centre frequency (Hz)")
            ax1.set_xlabel("1/3-octave centre frequency (Hz)")
    ax1 = db_axes[0]
    ax1.set_xlim(0.9 * f[0], 1.12 * f[band][-1])
    for ax in db_axes:
        plotting.frequency_ticks(ax, (0.5, 1, 2, 5, 10, 20))
    lo, hi = ax1.get_ylim()
    ax1.set_ylim(max(lo, -20.0), min(hi, 30.0))
    if summary:
        _summary_bars(fig.axes[-1], ["passive"] + order, summary, [styles[n] for n in ["passive"] + order],
                      families=families)
    fig.suptitle(f"Seat controllers on {road_label}: one row per controller family, passive (black) in every panel",
                 fontsize=12)
    return save_figure(fig, path, rect=(0, 0, 1, 0.985))


def _figure_with_grid(figsize: tuple[float, float], heights: Sequence[float], n_pairs: int) -> Any:
    """A figure of ``n_pairs`` rows of two panels (spectrum, dB change; each column's axes shared) and, if
    ``heights`` has one more row, a full-width panel below them.

    Parameters
    ----------
    figsize : (float, float)
        Inches.
    heights : sequence of float
        Height ratios of the rows.
    n_pairs : int
        Rows of two panels.

    Returns
    -------
    matplotlib.figure.Figure
        Axes in the order row 0 left, row 0 right, row 1 left, ..., then the full-width panel.
    """
    import matplotlib.pyplot as plt

    from ride_opt.plotting.style import use_style

    use_style()
    fig = plt.figure(figsize=figsize)
    gs = fig.add_gridspec(len(heights), 2, height_ratios=heights, width_ratios=(1.0, 1.0))
    first: list[Any] = [None, None]   # the first axes of each column: the others share its x and y
    for k in range(n_pairs):
        for j in range(2):
            ax = fig.add_subplot(gs[k, j], sharex=first[j], sharey=first[j])
            first[j] = first[j] or ax
    for k in range(n_pairs, len(heights)):
        fig.add_subplot(gs[k, :])
    return fig


def _summary_bars(ax: Any, names: Sequence[str], summary: Mapping[str, dict[str, float]],
                  styles: Sequence[dict[str, str]], factor: float = 2.5,
                  families: Sequence[tuple[str, str, list[str]]] | None = None) -> None:
    """Weighted vertical RMS and max seat stroke of each controller relative to passive, % (grouped bars).

    A bar more than ``factor`` times the largest other bar is cut at the axis top with its value written.

    Parameters
    ----------
    ax : matplotlib Axes
    names : sequence of str
        Bar order (``passive`` is the reference, not drawn).
    summary : dict
        ``{name: {"vertical_g", "max_stroke_m"}}``.
    styles : sequence of dict
        One :func:`controller_style` per name (the bar colours).
    factor : float
    families : sequence of (short name, title, names), optional
        :func:`controller_families`: drawn as separated, named groups of bars.
    """
    base = summary.get("passive") or {}
    rows = [(n, st) for n, st in zip(names, styles) if n != "passive" and summary.get(n)]
    x = np.arange(len(rows))
    series = []
    for key in ("vertical_g", "max_stroke_m"):
        series.append(np.array([100.0 * (summary[n][key] / base[key] - 1.0) if base.get(key) else np.nan
                                for n, _ in rows]))
    allv = np.concatenate(series)
    allv = allv[np.isfinite(allv)]
    top = None
    if allv.size >= 3:
        srt = np.sort(np.abs(allv))
        if srt[-1] > factor * srt[-2]:
            top = 1.25 * srt[-2]
    for k, (vals, name, hatch) in enumerate(zip(series, ("weighted RMS vertical", "max seat stroke"), (None, "//"))):
        shown = np.clip(vals, -top, top) if top else vals
        bars = ax.bar(x + (k - 0.5) * 0.38, shown, width=0.36, color=[st["color"] for _, st in rows],
                      alpha=1.0 if hatch is None else 0.45, hatch=hatch, edgecolor="k", lw=0.5, label=name)
        for b, v, sv in zip(bars, vals, shown):
            if np.isfinite(v):
                ax.annotate(f"{v:+.0f}" + (" (cut)" if sv != v else ""), (b.get_x() + b.get_width() / 2, sv),
                            ha="center", va="bottom" if v >= 0 else "top", fontsize=7)
    ax.axhline(0.0, color="k", lw=1.0)
    ax.margins(y=0.12)   # room for the value labels
    if families:
        shown = [n for n, _ in rows]
        k0 = 0
        for short, _, members in families:
            k1 = k0 + sum(1 for n in members if n in shown)
            if k1 > k0:
                if k0:
                    ax.axvline(k0 - 0.5, color="0.5", lw=0.8, ls=":")
                ax.text(0.5 * (k0 + k1 - 1), 1.0, short, transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=8, color="0.25")
            k0 = k1
    ax.set_xticks(x)
    ax.set_xticklabels([n for n, _ in rows], rotation=25, ha="right")
    ax.set_ylabel("change vs passive, %")
    ax.set_title("Weighted vertical RMS (solid) and max seat stroke (hatched) vs passive, % (mean over the seeds)",
                 pad=16 if families else 6)
    ax.grid(True, axis="y")
    ax.grid(False, axis="x")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))


def bump_figure(path: str | Path, sim: SimulationResult, reference: Any | None = None,
                title: str = "Half-sine bump, 1 cm x 50 cm at 60 mph (stiffened model, Table G.1)") -> Any:
    """Response to the §3.4.2 bump (Fig. 3.4/3.5): what the thesis compared with TruckSim.

    Panels: the road under the five axles; the sprung-mass response (tractor and trailer
    heave and pitch, Fig. 3.4) and the axle deflections (Fig. 3.5) of the independent
    reference; the dynamic tyre forces and the seat acceleration of the time simulation
    (lines) against the reference (markers), with their peaks.

    Parameters
    ----------
    sim : SimulationResult
        The :func:`ride_opt.analysis.validation_bump.bump_run` traverse.
    reference : BumpReference, optional
        :func:`ride_opt.analysis.validation_bump.bump_reference` of the same model; without it
        only the simulation is drawn.
    """
    t = sim.t
    nrows = 5 if reference is not None else 3
    fig, axes = subplots(nrows, 1, figsize=(10, 2.35 * nrows + 0.8), sharex=True)
    for k in range(sim.road_at_axles.shape[0]):
        axes[0].plot(t, 1000 * sim.road_at_axles[k], label=f"axle {k + 1}")
    axes[0].set_ylabel("road, mm")
    axes[0].legend(loc="upper right", ncol=5)
    axes[0].set_title(title)
    row = 1
    if reference is not None:
        r = reference
        ax = axes[row]
        ax.plot(r.t, 1000 * r.states["z_t"], label="tractor heave, mm")
        ax.plot(r.t, 1000 * r.states["theta_t"], label="tractor pitch, mrad")
        ax.plot(r.t, 1000 * r.states["z_tr"], ls="--", label="trailer heave, mm")
        ax.plot(r.t, 1000 * r.states["theta_tr"], ls="--", label="trailer pitch, mrad")
        ax.set_ylabel("mm / mrad")
        ax.set_title("Fig. 3.4: sprung masses (up and nose-down positive)")
        ax.legend(loc="upper right", ncol=2)
        ax = axes[row + 1]
        for k in range(5):
            ax.plot(r.t, 1000 * r.axle_deflection_m[k], label=f"axle {k + 1}")
        ax.set_ylabel("axle deflection, mm")
        ax.set_title("Fig. 3.5: axle deflections (compression positive)")
        ax.legend(loc="upper right", ncol=5)
        row += 2
    ax = axes[row]
    for k in range(5):
        key = f"tyre_force_{k + 1}"
        line, = ax.plot(t, sim.outputs[key] / 1000, lw=1.0, label=f"axle {k + 1}")
        if reference is not None:
            step = max(1, len(reference.t) // 200)
            ax.plot(reference.t[::step], reference.outputs[key][::step] / 1000, "o", ms=2.5, mfc="none",
                    color=line.get_color())
    ax.set_ylabel("dynamic tyre force, kN")
    ax.set_title("Dynamic tyre forces: time simulation (lines)"
                 + (" vs independent reference (circles)" if reference is not None else ""))
    ax.legend(loc="upper right", ncol=5)
    ax = axes[row + 1]
    ax.plot(t, sim.outputs["seat_accel"], color="k", lw=1.0, label="seat vertical, time simulation")
    if reference is not None:
        step = max(1, len(reference.t) // 400)
        ax.plot(reference.t[::step], reference.outputs["seat_accel"][::step], "o", ms=2.5, mfc="none", color="C3",
                label="seat vertical, reference")
        ax.text(0.99, 0.04, _peak_table(sim, reference), transform=ax.transAxes, fontsize=7, family="monospace",
                va="bottom", ha="right", bbox={"facecolor": "w", "alpha": 0.85, "edgecolor": "0.7"})
    ax.set_title("Seat vertical acceleration" + (": time simulation vs reference, peaks in the table"
                                                 if reference is not None else ""))
    ax.set_ylabel("acceleration, m/s²")
    ax.set_xlabel("time, s")
    ax.legend(loc="upper right")
    return save_figure(fig, path)


def _peak_table(sim, reference):
    lines = ["peak           simulation  reference   diff"]
    for key, unit, scale in (("seat_accel", "m/s2", 1.0), ("tyre_force_1", "kN", 1e-3), ("tyre_force_2", "kN", 1e-3),
                             ("tyre_force_4", "kN", 1e-3)):
        a = float(np.max(np.abs(sim.outputs[key]))) * scale
        b = float(np.max(np.abs(reference.outputs[key]))) * scale
        lines.append(f"{key:13s} {a:8.3f} {b:10.3f} {unit:4s} {100 * (a / b - 1):+5.1f} %")
    return "\n".join(lines)
