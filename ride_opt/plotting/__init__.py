"""Figures in the thesis' style (matplotlib, Agg backend); each function writes a PNG
and returns its path.

* :func:`plot_road_psd` - generated road PSD (Welch) against its target (Fig. 3.2).
* :func:`plot_third_octave_vs_iso1974` - seat 1/3-octave RMS against the ISO 2631:1974
  8 h and 2.5 h fatigue-decreased-proficiency boundaries (Fig. 4.5 / 4.6).
"""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

from ride_opt import comfort  # noqa: E402
from ride_opt import validation as val  # noqa: E402
from ride_opt.units import MPH  # noqa: E402
from ride_opt.errors import ParameterError  # noqa: E402


def _path(path):
    if not isinstance(path, (str, os.PathLike)) or not str(path).lower().endswith(".png"):
        raise ParameterError("path", path, "a file path ending in .png")
    d = os.path.dirname(os.fspath(path))
    if d:
        os.makedirs(d, exist_ok=True)
    return os.fspath(path)


def plot_road_psd(profiles, speed_m_s, path, labels=None, dt_s=0.005, nperseg=None,
                  f_range_hz=(0.25, 50.0), title=None):
    """Welch PSD of generated road profiles against their target PSDs (thesis Fig. 3.2).

    Parameters
    ----------
    profiles : RoadProfile or sequence of RoadProfile
        Profiles from :func:`ride_opt.excitation.profiles.generate_profile` (each with its ``psd``).
    speed_m_s : float or sequence of float
        Speed at which each profile is sampled in time, m/s.
    path : str
        Output PNG.
    labels : sequence of str, optional
        Legend labels (default: the PSD names and speeds).
    dt_s : float
        Sampling step of the time series, s.
    nperseg : int, optional
        Welch segment length (default: the power of two closest to 60 s).
    f_range_hz : (float, float)
        Plotted frequency range, Hz.

    Returns
    -------
    str
        ``path``.
    """
    path = _path(path)
    profs = list(profiles) if isinstance(profiles, (list, tuple)) else [profiles]
    speeds = list(speed_m_s) if isinstance(speed_m_s, (list, tuple)) else [speed_m_s] * len(profs)
    if len(speeds) != len(profs):
        raise ParameterError("speed_m_s", speed_m_s, f"one speed or {len(profs)} speeds")
    if labels is not None and len(labels) != len(profs):
        raise ParameterError("labels", labels, f"{len(profs)} labels")
    dt = val.positive("dt_s", dt_s, "s")
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (p, v) in enumerate(zip(profs, speeds)):
        v = val.positive("speed_m_s", v, "m/s")
        tp = p.to_time(v, dt)
        nps = nperseg or int(2 ** round(np.log2(60.0 / dt)))
        f, s = scipy.signal.welch(tp.z, fs=1.0 / dt, nperseg=min(nps, tp.z.size))
        m = (f >= f_range_hz[0]) & (f <= f_range_hz[1])
        name = p.psd.name if p.psd is not None else "profile"
        lab = labels[i] if labels else f"{name} @ {v / MPH:.0f} mph ({p.method})"
        c = colors[i % len(colors)]
        ax.loglog(f[m], s[m], color=c, lw=0.5, alpha=0.35, label=f"{lab}: generated (Welch)")
        bands = comfort.third_octave_bands(f_range_hz[0], f_range_hz[1])
        band_mean = [np.mean(s[(f >= lo) & (f < hi)]) if np.any((f >= lo) & (f < hi)) else np.nan
                     for lo, hi in zip(bands.lower_hz, bands.upper_hz)]
        ax.loglog(bands.centre_hz, band_mean, color=c, ls="none", marker="o", ms=5,
                  markeredgecolor="k", label=f"{lab}: generated, 1/3-octave mean")
        if p.psd is not None:
            ff = np.logspace(np.log10(f_range_hz[0]), np.log10(f_range_hz[1]), 200)
            ax.loglog(ff, p.psd.temporal_psd(ff, v), color=c, lw=2.2, ls="--",
                      label=f"{lab}: target (Wong/ISO)")
    ax.set_xlabel("Frequency (Hz)")
    ax.set_ylabel("Road elevation PSD (m$^2$/Hz)")
    ax.set_title(title or "PSD of generated road profiles")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _curves(freqs, rms, name):
    arr = np.asarray(rms, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(freqs):
        raise ParameterError(name, f"array of shape {np.shape(rms)}",
                             f"one or several curves of {len(freqs)} values (one per frequency)")
    return arr


def plot_third_octave_vs_iso1974(freqs, rms_vertical, rms_longitudinal, path, labels=None,
                                 exposures_h=(8.0, 2.5), title=None):
    """Seat 1/3-octave RMS against the ISO 2631:1974 FDP boundaries (thesis Fig. 4.5/4.6).

    Parameters
    ----------
    freqs : array_like
        1/3-octave centre frequencies, Hz (e.g. ``BandSpectrum.nominal_hz``).
    rms_vertical, rms_longitudinal : array_like, shape (n_f,) or (n_curves, n_f)
        Band RMS of the seat vertical and fore-aft accelerations, m/s².
    path : str
        Output PNG.
    labels : sequence of str, optional
        One label per curve.
    exposures_h : sequence of float
        Exposure times of the boundaries drawn (8 h and 2.5 h tabulated).

    Returns
    -------
    str
        ``path``.
    """
    path = _path(path)
    f = np.asarray(freqs, dtype=float)
    if f.ndim != 1 or f.size == 0 or np.any(f <= 0):
        raise ParameterError("freqs", freqs, "a 1-d array of positive frequencies in Hz")
    zs = _curves(f, rms_vertical, "rms_vertical")
    xs = _curves(f, rms_longitudinal, "rms_longitudinal")
    if zs.shape[0] != xs.shape[0]:
        raise ParameterError("rms_longitudinal", f"{xs.shape[0]} curves",
                             f"as many curves as rms_vertical ({zs.shape[0]})")
    if labels is not None and len(labels) != zs.shape[0]:
        raise ParameterError("labels", labels, f"{zs.shape[0]} labels")
    fb = comfort.third_octave_bands(1.0, 80.0).nominal_hz
    fig, axes = plt.subplots(2, 1, figsize=(10.0, 8.0), sharex=True)
    styles = ("-", "--", "-.", ":")
    for ax, direction, curves, name in ((axes[0], "vertical", zs, "Vertical"),
                                        (axes[1], "fore_aft", xs, "Fore-aft (longitudinal)")):
        for j, e in enumerate(exposures_h):
            fb_, lim = comfort.iso2631_1974_boundary(direction, e, "fdp", fb)
            ax.loglog(fb_, lim, color="k", lw=1.6, ls=styles[j % 4], label=f"ISO 2631:1974 FDP {e:g} h")
        for i, c in enumerate(curves):
            lab = labels[i] if labels else f"curve {i + 1}"
            ax.loglog(f, c, marker="o", ms=3.5, lw=1.3, label=lab)
        ax.set_ylabel("RMS acceleration (m/s$^2$)")
        ax.set_title(f"{name} seat acceleration, 1/3-octave bands")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[1].set_xlabel("1/3-octave centre frequency (Hz)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
