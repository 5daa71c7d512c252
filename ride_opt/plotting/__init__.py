"""Figures in the thesis' style (matplotlib, Agg backend); each function writes a PNG
and returns its path.  Style and saving: :mod:`ride_opt.plotting.style` (shared by every
plotting module).

* :func:`plot_road_psd` - generated road PSD (Welch) against its target (Fig. 3.2).
* :func:`plot_third_octave_vs_iso1974` - seat 1/3-octave RMS against the ISO 2631:1974
  8 h and 2.5 h fatigue-decreased-proficiency boundaries (Fig. 4.5 / 4.6).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
import numpy.typing as npt
import scipy.signal

from ride_opt import comfort
from ride_opt import validation as val
from ride_opt.errors import ParameterError
from ride_opt.plotting.style import figure_path, save_figure, subplots
from ride_opt.units import MPH

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: lowest 1/3-octave band shown on the seat spectra: 0.5 Hz, below the seat heave mode (0.77-0.79 Hz,
#: Table 4.1); the ISO 2631:1974 boundaries themselves start at 1 Hz
F_MIN_HZ = 0.5


def plot_road_psd(profiles: Any, speed_m_s: float | Sequence[float], path: str, labels: Sequence[str] | None = None, dt_s: float = 0.005,
                  nperseg: int | None = None,
                  f_range_hz: Any = (0.25, 50.0), title: Any | None = None) -> str:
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
    path = figure_path(path)
    profs = list(profiles) if isinstance(profiles, (list, tuple)) else [profiles]
    speeds = list(speed_m_s) if isinstance(speed_m_s, (list, tuple)) else [speed_m_s] * len(profs)
    if len(speeds) != len(profs):
        raise ParameterError("speed_m_s", speed_m_s, f"one speed or {len(profs)} speeds")
    if labels is not None and len(labels) != len(profs):
        raise ParameterError("labels", labels, f"{len(profs)} labels")
    dt = val.positive("dt_s", dt_s, "s")
    fig, ax = subplots(figsize=(7.5, 5.0))
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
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
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def _curves(freqs, rms, name):
    arr = np.asarray(rms, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(freqs):
        raise ParameterError(name, f"array of shape {np.shape(rms)}",
                             f"one or several curves of {len(freqs)} values (one per frequency)")
    return arr


def plot_third_octave_vs_iso1974(freqs: npt.ArrayLike, rms_vertical: npt.NDArray[np.float64],
                                 rms_longitudinal: npt.NDArray[np.float64], path: str,
                                 labels: Sequence[str] | None = None,
                                 exposures_h: Sequence[float] = (8.0, 2.5), title: str | None = None,
                                 labels_fore_aft: Sequence[str] | None = None,
                                 styles: Sequence[dict[str, str]] | None = None) -> str:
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
        One label per curve (both panels unless ``labels_fore_aft`` is given).
    labels_fore_aft : sequence of str, optional
        Labels of the fore-aft panel (e.g. carrying that panel's own weighted RMS).
    styles : sequence of dict, optional
        Line keyword arguments per curve (e.g. :func:`ride_opt.plotting.style.controller_style`).
    exposures_h : sequence of float
        Exposure times of the boundaries drawn (8 h and 2.5 h tabulated).

    Returns
    -------
    str
        ``path``.
    """
    path = figure_path(path)
    f = np.asarray(freqs, dtype=float)
    if f.ndim != 1 or f.size == 0 or np.any(f <= 0):
        raise ParameterError("freqs", freqs, "a 1-d array of positive frequencies in Hz")
    zs = _curves(f, rms_vertical, "rms_vertical")
    xs = _curves(f, rms_longitudinal, "rms_longitudinal")
    if zs.shape[0] != xs.shape[0]:
        raise ParameterError("rms_longitudinal", f"{xs.shape[0]} curves",
                             f"as many curves as rms_vertical ({zs.shape[0]})")
    for name, labs in (("labels", labels), ("labels_fore_aft", labels_fore_aft), ("styles", styles)):
        if labs is not None and len(labs) != zs.shape[0]:
            raise ParameterError(name, labs, f"{zs.shape[0]} entries (one per curve)")
    fig, axes = subplots(2, 1, figsize=(10.0, 8.0), sharex=True)
    draw_iso1974_panel(axes[0], "vertical", f, zs, labels, exposures_h, styles)
    draw_iso1974_panel(axes[1], "fore_aft", f, xs, labels_fore_aft or labels, exposures_h, styles)
    axes[1].set_xlabel("1/3-octave centre frequency (Hz)")
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def frequency_ticks(ax: Axes, ticks_hz: Sequence[float] = (0.5, 1, 2, 5, 10, 20, 50, 80)) -> None:
    """Plain-number frequency ticks (0.5, 1, 2, 5, ... Hz) on a log x axis."""
    import matplotlib.ticker

    lo, hi = ax.get_xlim()
    ax.set_xticks([t for t in ticks_hz if lo <= t <= hi])
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def draw_iso1974_panel(ax: Axes, direction: str, freqs: npt.NDArray[np.float64], curves: npt.NDArray[np.float64],
                       labels: Sequence[str] | None = None, exposures_h: Sequence[float] = (8.0, 2.5),
                       styles: Sequence[dict[str, str]] | None = None) -> None:
    """One panel of seat 1/3-octave RMS curves with the ISO 2631:1974 FDP boundaries (1-80 Hz).

    Parameters
    ----------
    ax : matplotlib Axes
    direction : {"vertical", "fore_aft"}
    freqs : ndarray
        Band centres, Hz (the x axis starts at the lowest, e.g. 0.5 Hz).
    curves : ndarray, shape (n_curves, n_f)
        Band RMS, m/s².
    """
    fb = comfort.third_octave_bands(1.0, 80.0).nominal_hz
    boundary_ls = ("-", "--", "-.", ":")
    for j, e in enumerate(exposures_h):
        fb_, lim = comfort.iso2631_1974_boundary(direction, e, "fdp", fb)
        ax.loglog(fb_, lim, color="0.25", lw=2.0, ls=boundary_ls[j % 4], alpha=0.7,
                  label=f"ISO 2631:1974 FDP {e:g} h")
    for i, c in enumerate(curves):
        lab = labels[i] if labels else f"curve {i + 1}"
        kw = dict(styles[i]) if styles else {}
        ax.loglog(freqs, c, marker="o", ms=3.0, label=lab, **kw)
    ax.set_xlim(0.9 * float(np.min(freqs)), 1.12 * max(80.0, float(np.max(freqs))))
    frequency_ticks(ax)
    ax.set_ylabel("RMS acceleration (m/s$^2$)")
    name = "Vertical" if direction == "vertical" else "Fore-aft (longitudinal)"
    ax.set_title(f"{name} seat acceleration, 1/3-octave bands")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
