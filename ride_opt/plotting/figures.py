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


def controller_comparison_figure(path: str, road_label: str, spectra: Mapping[Any, Any],
                                 summary: Mapping[str, dict[str, float]] | None = None,
                                 names: Sequence[str] | None = None, notes: dict[str, Any] | None = None) -> str:
    """Controller comparison on one road (thesis Fig. 5.19 / 5.21).

    Three panels: the seat's vertical 1/3-octave RMS of every controller against the ISO
    2631:1974 FDP boundaries; the change of each band against the passive seat, %; and the
    weighted vertical RMS and maximum seat stroke of each controller (mean over the study's
    seeds) against the passive seat.  The fore-aft spectrum is not shown: the seat damper
    acts along the seat's vertical axis and leaves the cab's fore-aft motion, hence the seat's
    fore-aft acceleration (``ds`` times the cab pitch acceleration), unchanged.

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
        Plotting order (default: the keys of ``spectra``).
    notes : dict, optional
        ``{name: str}`` appended to the legend label (e.g. the simulated duration).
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
    styles = [controller_style(n, i) for i, n in enumerate(names)]
    labels = [n + (f" ({notes[n]})" if notes and notes.get(n) else "") for n in names]
    fig = _figure_with_rows((10.5, 12.0), (3.0, 2.4, 2.2))
    ax0, ax1, ax2 = fig.axes
    plotting.draw_iso1974_panel(ax0, "vertical", f, np.array([vert[n] for n in names]), labels, styles=styles)
    ax0.set_xlabel("1/3-octave centre frequency (Hz)")
    ax0.set_title("Vertical seat acceleration, 1/3-octave bands (the fore-aft one does not depend on the seat damper)")
    p = vert["passive"]
    band = f <= 20.5   # the weighted RMS comes from below ~20 Hz (Wk); above, the ratios of tiny values say little
    for n, st in zip(names, styles):
        if n == "passive":
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            db = 20.0 * np.log10(vert[n][band] / p[band])
        ax1.semilogx(f[band], db, marker="o", ms=3.0, label=n, **st)
    ax1.axhline(0.0, color="k", lw=1.0)
    ax1.set_xlim(0.9 * f[0], 1.12 * f[band][-1])
    plotting.frequency_ticks(ax1, (0.5, 1, 2, 5, 10, 20))
    lo, hi = ax1.get_ylim()
    ax1.set_ylim(max(lo, -20.0), min(hi, 30.0))
    ax1.set_xlabel("1/3-octave centre frequency (Hz)")
    ax1.set_ylabel("band RMS vs passive, dB")
    ax1.set_title("Change of each vertical band against the passive seat, dB (+6 dB = x2; < 0: better isolation)")
    ax1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if summary:
        _summary_bars(ax2, names, summary, styles)
    else:
        ax2.set_visible(False)
    fig.suptitle(f"Seat controllers on {road_label}", fontsize=12)
    return save_figure(fig, path, rect=(0, 0, 1, 0.98))


def _figure_with_rows(figsize, heights):
    import matplotlib.pyplot as plt

    from ride_opt.plotting.style import use_style

    use_style()
    fig = plt.figure(figsize=figsize)
    gs = fig.add_gridspec(len(heights), 1, height_ratios=heights)
    for k in range(len(heights)):
        fig.add_subplot(gs[k])
    return fig


def _summary_bars(ax, names, summary, styles, factor=2.5):
    """Weighted vertical RMS and max seat stroke of each controller relative to passive, % (grouped bars).

    A bar more than ``factor`` times the largest other bar is cut at the axis top with its value written.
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
    ax.set_xticks(x)
    ax.set_xticklabels([n for n, _ in rows], rotation=25, ha="right")
    ax.set_ylabel("change vs passive, %")
    ax.set_title("Weighted vertical RMS (solid) and max seat stroke (hatched) vs passive, % (mean over the seeds)")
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
