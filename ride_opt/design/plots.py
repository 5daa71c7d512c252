"""Figures of the design studies (matplotlib Agg PNGs), each returning its path.

* :func:`plot_mount_map` - normalised objective over the mount positions with the optimum,
  the baseline and the beaming nodes (Fig. 4.19/4.20, 4.23/4.24).
* :func:`plot_before_after` - 1/3-octave seat RMS before/after against ISO 2631:1974 (Fig. 4.22/4.26).
* :func:`plot_damping_map` - normalised objective over the cab dampers (Fig. 4.15/4.16).
* :func:`plot_frame_study` - weighted RMS against frame beaming frequency (Fig. 4.14) and the
  band spectra of selected frames (Fig. 4.13).
"""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ride_opt.errors import ParameterError  # noqa: E402
from ride_opt.analysis.frequency import ride_frequency_domain  # noqa: E402
from ride_opt.plotting import plot_third_octave_vs_iso1974  # noqa: E402


def _path(path):
    if not str(path).lower().endswith(".png"):
        raise ParameterError("path", path, "a file path ending in .png")
    d = os.path.dirname(os.fspath(path))
    if d:
        os.makedirs(d, exist_ok=True)
    return os.fspath(path)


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


def plot_mount_map(study, path, title=None):
    """Normalised total weighted RMS over (front, rear) mount positions (Fig. 4.19/4.23) with markers.

    Parameters
    ----------
    study : ride_opt.design.mounts.MountStudy
        With a grid map (``grid=N``).
    path : str
        Output PNG.
    """
    path = _path(path)
    if study.grid is None:
        raise ParameterError("study.grid", None, "a MountStudy computed with grid=N")
    g = study.grid
    fig, ax = plt.subplots(figsize=(8.0, 6.4))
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
                          f"({study.parameters['road']['name']}, {study.parameters['speed_m_s']:.1f} m/s), "
                          f"normalised to its minimum; blank = infeasible", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_before_after(before, after, path, labels=("baseline", "optimum"), road="smooth_highway", speed_m_s=26.8224,
                      title=None):
    """1/3-octave seat RMS of two trucks against the ISO 2631:1974 boundaries (Fig. 4.22/4.26)."""
    rb = ride_frequency_domain(before, road, speed_m_s)
    ra = ride_frequency_domain(after, road, speed_m_s)
    f = rb.bands_vertical.nominal_hz
    sel = f >= 1.0
    return plot_third_octave_vs_iso1974(
        f[sel], np.vstack([rb.bands_vertical.rms[sel], ra.bands_vertical.rms[sel]]),
        np.vstack([rb.bands_longitudinal.rms[sel], ra.bands_longitudinal.rms[sel]]), _path(path),
        labels=[f"{labels[0]} ({rb.weighted_rms_g['total']:.4f} g)", f"{labels[1]} ({ra.weighted_rms_g['total']:.4f} g)"],
        title=title)


def plot_damping_map(study, path, title=None):
    """Normalised total weighted RMS over the front/rear cab dampers (Fig. 4.15/4.16)."""
    path = _path(path)
    g = study.grid
    fig, ax = plt.subplots(figsize=(7.6, 6.2))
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
    ax.set_title(title or f"Fully suspended cab, {study.road} ({study.method} domain):\n"
                          "total weighted RMS normalised to its minimum", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_frame_study(study, path, road="smooth_highway", title=None):
    """Total/longitudinal weighted RMS against frame beaming frequency per variant (Fig. 4.14)."""
    path = _path(path)
    fig, axes = plt.subplots(1, 2, figsize=(12.0, 4.8))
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
    fig.suptitle(title or f"Effect of tractor frame beaming frequency on the seat ride, {road}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
