"""Figures of ride results (thesis Fig. 3.4/3.5, 4.5-4.7 style): PNG files a person can look at."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ride_opt import plotting  # noqa: E402


def _save(fig, axes, path):
    """Grid every panel, write the PNG and close the figure."""
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _spectra_arrays(spectra):
    if isinstance(spectra, dict):
        return (np.asarray(spectra["centre_hz"]), np.asarray(spectra["vertical_rms_m_s2"]),
                np.asarray(spectra["longitudinal_rms_m_s2"]))
    bv, bl = spectra
    return bv.centre_hz, bv.rms, bl.rms


def third_octave_figure(path, spectra, labels):
    """1/3-octave seat RMS of one or several runs against the ISO 2631:1974 boundaries (Fig. 4.5/4.6)."""
    if not isinstance(spectra, list):
        spectra, labels = [spectra], [labels]
    arrays = [_spectra_arrays(s) for s in spectra]
    fc = arrays[0][0]
    keep = (fc >= 0.99) & (fc <= 81.0)   # the 1974 boundaries are defined from 1 to 80 Hz
    return plotting.plot_third_octave_vs_iso1974(fc[keep], np.array([a[1][keep] for a in arrays]),
                                                 np.array([a[2][keep] for a in arrays]), path, labels=labels)


def stroke_figure(path, sim, label="", z_linear_m=0.075):
    """Seat and cab strokes against time with the bump-stop lines (Fig. 4.7)."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    t = sim.t
    axes[0].plot(t, 100 * sim.outputs["seat_stroke"], lw=0.6, label="seat stroke")
    for s in (1, -1):
        axes[0].axhline(100 * s * z_linear_m, color="r", ls="--", lw=1, label="bump stop" if s == 1 else None)
    axes[0].set_ylabel("seat stroke, cm")
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"Seat and cab suspension strokes, {label}")
    axes[1].plot(t, 100 * sim.outputs["cab_rear_stroke"], lw=0.6, label="rear cab")
    axes[1].plot(t, 100 * sim.outputs["cab_front_stroke"], lw=0.6, label="front cab")
    axes[1].set_ylabel("cab stroke, cm")
    axes[1].set_xlabel("time, s")
    axes[1].legend(loc="upper right")
    return _save(fig, axes, path)


def ride_figures(plots_dir, spectra, sim=None, label=""):
    """Write the ride figures into ``plots_dir`` and return their paths."""
    os.makedirs(plots_dir, exist_ok=True)
    slug = label.replace(" ", "_")
    paths = [third_octave_figure(os.path.join(plots_dir, f"third_octave_{slug}.png"), spectra, label)]
    if sim is not None:
        paths.append(stroke_figure(os.path.join(plots_dir, f"strokes_{slug}.png"), sim, label))
    return paths


def bump_figure(path, sim, title="Half-sine bump, 1 cm x 50 cm at 60 mph (stiffened model, Table G.1)"):
    """Sprung-mass and axle responses to the bump (Fig. 3.4/3.5 style)."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    t = sim.t
    for k in range(sim.road_at_axles.shape[0]):
        axes[0].plot(t, 1000 * sim.road_at_axles[k], label=f"axle {k + 1}")
    axes[0].set_ylabel("road, mm")
    axes[0].legend(loc="upper right", ncol=5, fontsize=8)
    axes[0].set_title(title)
    axes[1].plot(t, sim.outputs["seat_accel"], label="seat vertical")
    axes[1].plot(t, sim.outputs["seat_mount_accel"], label="cab floor (seat mount)", alpha=0.8)
    axes[1].set_ylabel("acceleration, m/s²")
    axes[1].legend(loc="upper right")
    for k in range(5):
        axes[2].plot(t, sim.outputs[f"tyre_force_{k + 1}"] / 1000, label=f"axle {k + 1}")
    axes[2].set_ylabel("dynamic tyre force, kN")
    axes[2].set_xlabel("time, s")
    axes[2].legend(loc="upper right", ncol=5, fontsize=8)
    return _save(fig, axes, path)
