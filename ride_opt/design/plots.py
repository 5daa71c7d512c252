"""Figures of the design studies (matplotlib Agg PNGs), each returning its path.

* :func:`plot_mount_map` - normalised objective over the mount positions with the optimum,
  the baseline and the beaming nodes (Fig. 4.19/4.20, 4.23/4.24).
* :func:`plot_before_after` - 1/3-octave seat RMS before/after against ISO 2631:1974 (Fig. 4.22/4.26).
* :func:`plot_mount_before_after` - the same for a mount study, with the map's own numbers.
* :func:`plot_damping_map` - normalised objective over the cab dampers (Fig. 4.15/4.16).
* :func:`plot_frame_study` - weighted RMS against frame beaming frequency (Fig. 4.14) and the
  band spectra of selected frames (Fig. 4.13).

Style and saving: :mod:`ride_opt.plotting.style`.
"""

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.errors import ParameterError
from ride_opt.plotting import F_MIN_HZ, plot_third_octave_vs_iso1974
from ride_opt.plotting.style import figure_path, save_figure, speed_text, subplots

if TYPE_CHECKING:
    from ride_opt.design.damping import DampingStudy
    from ride_opt.design.frame import FrameStudy
    from ride_opt.design.mounts import MountStudy
    from ride_opt.excitation.psd import RoadPSD
    from ride_opt.params import TruckParameters


def _map(ax, x, y, Z, xlabel, ylabel, levels=None):
    N = Z / np.nanmin(Z)
    levels = levels if levels is not None else np.unique(np.round(np.nanquantile(N, np.linspace(0, 1, 12)), 3))
    X, Y = np.meshgrid(x, y, indexing="ij")
    cf = ax.contourf(X, Y, N, levels=np.linspace(1.0, np.nanmax(N), 21), cmap="viridis")
    cs = ax.contour(X, Y, N, levels=[1.005, 1.01, 1.02, 1.05, 1.1, 1.2, 1.3], colors="w", linewidths=0.7)
    ax.clabel(cs, fmt="%.3g", fontsize=7)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return cf


def plot_mount_map(study: "MountStudy", path: str, title: "str | None" = None) -> str:
    """Normalised total weighted RMS over (front, rear) mount positions (Fig. 4.19/4.23) with markers.

    Parameters
    ----------
    study : ride_opt.design.mounts.MountStudy
        With a grid map (``grid=N``).
    path : str
        Output PNG.
    """
    path = figure_path(path)
    if study.grid is None:
        raise ParameterError("study.grid", None, "a MountStudy computed with grid=N")
    g = study.grid
    fig, ax = subplots(figsize=(8.0, 6.4))
    cf = _map(ax, g.x, g.y, g.total_g, "front mount (m from tractor CG, + ahead)",
              "rear mount (m from tractor CG, + ahead)")
    fig.colorbar(cf, ax=ax, label="total weighted RMS / minimum", format="%.2f")
    ax.set_xlim(g.x[0] - 0.1, g.x[-1] + 0.1)
    ax.set_ylim(g.y[0] - 0.15, g.y[-1] + 0.1)
    nodes = study.beaming_nodes_m
    ax.axvline(nodes[0], color="r", ls="--", lw=1.2, label=f"front beaming node {nodes[0]:.2f} m")
    ax.axhline(nodes[-1], color="m", ls="--", lw=1.2, label=f"rear node (fifth wheel) {nodes[-1]:.2f} m")
    ax.plot(study.baseline["front_mount_m"], study.baseline["rear_mount_m"], "o", mfc="w", mec="k", ms=9,
            label=f"baseline ({study.baseline['total_g']:.4f} g)")
    ax.plot(g.best["z"][0], g.best["z"][1], "x", color="orange", ms=10, mew=2, label="best grid point")
    ax.plot(study.optimum["front_mount_m"], study.optimum["rear_mount_m"], "*", color="r", mec="k", ms=15,
            label=f"IPOPT optimum ({study.optimum['total_g']:.4f} g)")
    ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    ax.set_title(title or f"{'Rear' if study.cab == 'rear' else 'Fully'} suspended cab: total weighted RMS\n"
                          f"({study.parameters['road']['name']}, {speed_text(study.parameters['speed_m_s'])}), "
                          f"normalised to its minimum; blank = infeasible", fontsize=10)
    return save_figure(fig, path)


def plot_before_after(before: "TruckParameters", after: "TruckParameters", path: str,
                      labels: Sequence[str] = ("baseline", "optimum"), road: "str | RoadPSD" = "smooth_highway",
                      speed_m_s: float = 26.8224, title: "str | None" = None,
                      values: "dict[str, dict[str, float]] | None" = None) -> str:
    """1/3-octave seat RMS of two trucks against the ISO 2631:1974 boundaries (Fig. 4.22/4.26).

    Each panel's legend carries that panel's weighted RMS (vertical Wk in the vertical panel,
    fore-aft Wd in the fore-aft panel); the total goes into the title.

    Parameters
    ----------
    before, after : TruckParameters
    path : str
        Output PNG.
    labels : (str, str)
    road, speed_m_s :
        Road PSD and speed of the spectra, m/s (the title writes it in mph, :func:`speed_text`).
    values : dict, optional
        ``{"before": {...}, "after": {...}}`` with ``vertical_g``, ``longitudinal_g``,
        ``total_g`` to quote instead of the frequency-domain values of the plotted spectra (a
        mount study passes its objective's numbers so that the figure and the map agree).
    """
    rb = ride_frequency_domain(before, road, speed_m_s)
    ra = ride_frequency_domain(after, road, speed_m_s)
    if values is None:
        values = {k: {f"{d}_g": r.weighted_rms_g[d] for d in ("vertical", "longitudinal", "total")}
                  for k, r in (("before", rb), ("after", ra))}
    vb, va = values["before"], values["after"]
    f = rb.bands_vertical.nominal_hz
    sel = (f >= 0.99 * F_MIN_HZ) & (f <= 81.0)
    road_name = getattr(road, "name", road)
    head = title or f"{labels[0]} vs {labels[1]}"
    return plot_third_octave_vs_iso1974(
        f[sel], np.vstack([rb.bands_vertical.rms[sel], ra.bands_vertical.rms[sel]]),
        np.vstack([rb.bands_longitudinal.rms[sel], ra.bands_longitudinal.rms[sel]]), figure_path(path),
        labels=[f"{labels[0]}: vertical {vb['vertical_g']:.4f} g", f"{labels[1]}: vertical {va['vertical_g']:.4f} g"],
        labels_fore_aft=[f"{labels[0]}: fore-aft {vb['longitudinal_g']:.4f} g",
                         f"{labels[1]}: fore-aft {va['longitudinal_g']:.4f} g"],
        styles=[{"color": "k"}, {"color": "#d62728", "ls": "--"}],
        title=f"{head}, {road_name} at {speed_text(speed_m_s)}; total weighted RMS {vb['total_g']:.4f} g -> "
              f"{va['total_g']:.4f} g")


def plot_mount_before_after(study: "MountStudy", path: str,
                            labels: Sequence[str] = ("baseline mounts", "optimal mounts"),
                            title: "str | None" = None) -> str:
    """:func:`plot_before_after` of a :class:`ride_opt.design.mounts.MountStudy` (Fig. 4.22/4.26).

    The road, speed and the quoted weighted RMS values (vertical, fore-aft, total) are the
    study's own, i.e. the numbers of :func:`plot_mount_map`.
    """
    keys = ("vertical_g", "longitudinal_g", "total_g")
    values = {"before": {k: study.baseline[k] for k in keys}, "after": {k: study.optimum[k] for k in keys}}
    cab = "Rear" if study.cab == "rear" else "Fully"
    return plot_before_after(study.baseline_truck, study.optimum_truck, path, labels=labels,
                             road=study.parameters["road"]["name"], speed_m_s=study.parameters["speed_m_s"],
                             title=title or f"{cab} suspended cab: {labels[0]} vs {labels[1]}", values=values)


def plot_damping_map(study: "DampingStudy", path: str, title: "str | None" = None) -> str:
    """Normalised total weighted RMS over the front/rear cab dampers (Fig. 4.15/4.16)."""
    path = figure_path(path)
    g = study.grid
    fig, ax = subplots(figsize=(7.6, 6.2))
    cf = _map(ax, g.x, g.y, g.total_g, "front cab damping c_cf (N s/m)", "rear cab damping c_cr (N s/m)")
    fig.colorbar(cf, ax=ax, label="total weighted RMS / minimum", format="%.2f")
    ax.plot(study.optimum["c_cf"], study.optimum["c_cr"], "*", color="r", mec="k", ms=15,
            label=f"optimum ({study.optimum['c_cf']:.0f}, {study.optimum['c_cr']:.0f})")
    ax.plot(study.thesis_optimum["c_cf"], study.thesis_optimum["c_cr"], "D", color="orange", mec="k", ms=8,
            label="thesis optimum (13500, 10800)")
    ax.plot(study.nominal["c_cf"], study.nominal["c_cr"], "o", mfc="w", mec="k", ms=8, label="nominal full cab")
    if study.contacts is not None and np.any(study.contacts > 0):
        X, Y = np.meshgrid(g.x, g.y, indexing="ij")
        m = study.contacts > 0
        ax.scatter(X[m], Y[m], s=12 + 6 * study.contacts[m], facecolors="none", edgecolors="r", lw=0.8,
                   label="seat bump-stop contacts (size = mean count)")
    ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    speed = study.parameters.get("speed_m_s")
    at = f" at {speed_text(speed)}" if speed is not None else ""
    ax.set_title(title or f"Fully suspended cab, {study.road}{at} ({study.method} domain):\n"
                          "total weighted RMS normalised to its minimum", fontsize=10)
    return save_figure(fig, path)


def plot_frame_study(study: "FrameStudy", path: str, road: str = "smooth_highway", title: "str | None" = None) -> str:
    """Total/longitudinal weighted RMS against frame beaming frequency per variant (Fig. 4.14)."""
    path = figure_path(path)
    fig, axes = subplots(1, 2, figsize=(12.0, 4.8))
    base = study.baseline[road]
    for ax, key, name in ((axes[0], "total_g", "total"), (axes[1], "longitudinal_g", "longitudinal (Wd)")):
        for variant, style in (("stiffness", "-o"), ("plates", "-s"), ("channels", "^")):
            f, v = study.curve(variant, road, key)
            if f.size:
                order = np.argsort(f)
                ax.plot(f[order], v[order], style, ms=4, label={"stiffness": "EI scaled (no mass)",
                                                                "plates": "flange plates (with mass)",
                                                                "channels": "Table C.1 channels"}[variant])
        ax.axhline(base[key], color="k", lw=0.8, ls=":", label="nominal frame")
        ax.axvline(10.5, color="grey", lw=0.8, ls="--")
        ax.set_xlabel("frame beaming frequency (Hz)")
        ax.set_ylabel(f"{name} weighted RMS (g)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    speed = ((study.parameters.get("roads") or {}).get(road) or {}).get("speed_m_s")
    at = f" at {speed_text(speed)}" if speed is not None else ""
    fig.suptitle(title or f"Effect of tractor frame beaming frequency on the seat ride, {road}{at}")
    return save_figure(fig, path)
