"""The one style and the one save helper of every ride_opt figure.

Every plotting module (:mod:`ride_opt.plotting`, :mod:`ride_opt.plotting.figures`,
:mod:`ride_opt.design.plots`, :mod:`ride_opt.sweep.plots`, the study stages) creates its
figures with :func:`subplots` and writes them with :func:`save_figure`, so fonts, grids,
resolution, controller colours and the checks on the output path are the same everywhere.

* :data:`STYLE` - the rcParams applied to every figure.
* :func:`figure_path` - check that a path ends in ``.png`` and create its directory.
* :func:`subplots` - :func:`matplotlib.pyplot.subplots` with :data:`STYLE` applied.
* :func:`save_figure` - grid, tight layout, write the PNG, close; returns the path.
* :func:`controller_style` - one colour/line style per controller name across figures.
* :func:`slug` - a file-name-safe form of a label (road, controller, seed).
* :func:`speed_text` - a speed as every figure writes it, in mph (the thesis' unit).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

if TYPE_CHECKING:
    from matplotlib.figure import Figure

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ride_opt.errors import ParameterError  # noqa: E402

#: resolution of every PNG, dots per inch
DPI = 120

#: rcParams of every ride_opt figure
STYLE = {
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "legend.framealpha": 0.9,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.3,
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
}

#: fixed colours of the controllers (and study configurations) so that a controller looks the same in
#: every figure; names not listed get the next colour of the default cycle
CONTROLLER_COLORS = {
    "passive": "k", "skyhook": "#1f77b4", "fuzzy": "#2ca02c", "quadrant": "#d62728", "lqg": "#9467bd",
    "nmpc": "#ff7f0e", "weighted_nmpc": "#8c564b", "qp_mpc": "#e377c2", "FSO1": "#17becf", "FSO2": "#bcbd22",
}
_EXTRA = ("#7f7f7f", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5")
_LINESTYLES = {"passive": "-", "FSO1": "--", "FSO2": "--", "nmpc": "-.", "weighted_nmpc": "-.", "qp_mpc": "-."}


def use_style() -> None:
    """Apply :data:`STYLE` to matplotlib's rcParams (done by :func:`subplots`)."""
    matplotlib.rcParams.update(STYLE)  # type: ignore[arg-type]


def figure_path(path: Path | int | str) -> str:
    """Check an output path and create its directory.

    Parameters
    ----------
    path : str or os.PathLike
        Must end in ``.png``.

    Returns
    -------
    str

    Raises
    ------
    ParameterError
        If ``path`` is not a path ending in ``.png``.
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).lower().endswith(".png"):
        raise ParameterError("path", path, "a file path ending in .png")
    path = os.fspath(path)
    d = os.path.dirname(path)
    if d:
        os.makedirs(d, exist_ok=True)
    return path


def subplots(*args: Any, **kwargs: Any) -> tuple[Figure, Any]:
    """:func:`matplotlib.pyplot.subplots` with the ride_opt style applied."""
    use_style()
    return plt.subplots(*args, **kwargs)


def save_figure(fig: Figure, path: Path | str, rect: tuple[int, int, int, float] | None = None) -> str:
    """Lay out, write and close a figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        Output PNG (checked by :func:`figure_path`, directory created).
    rect : tuple, optional
        ``tight_layout`` rectangle (e.g. to leave room for a suptitle or a side legend).

    Returns
    -------
    str
        The path written.
    """
    path = figure_path(path)
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def controller_style(name: str, index: int = 0) -> dict[str, str]:
    """``{"color": ..., "ls": ...}`` of a controller (or study configuration) name.

    Parameters
    ----------
    name : str
        Registry name (``passive``, ``skyhook``, ...) or a label such as ``FSO1``; a suffix after a
        space (``"nmpc N=10"``) is ignored for the colour.
    index : int
        Position of the name in its figure, used for names without a fixed colour.
    """
    base = str(name).split(" ")[0]
    color = CONTROLLER_COLORS.get(base, _EXTRA[index % len(_EXTRA)])
    return {"color": color, "ls": _LINESTYLES.get(base, "-")}


def slug(*parts) -> str:
    """File-name-safe join of labels, spaces dropped: ``slug("gravel", "40 mph", "seed 3") == "gravel_40mph_seed3"``."""
    text = "_".join(str(p).replace(" ", "") for p in parts if p is not None and str(p) != "")
    return re.sub(r"[^A-Za-z0-9_.=-]+", "-", text).strip("-_")


def speed_text(speed_m_s: float) -> str:
    """A speed as every figure title and label writes it: mph, the thesis' unit (§4.1), ``"60 mph"``.

    Parameters
    ----------
    speed_m_s : float
        Speed, m/s (``ride_opt.units.mph(60.0)`` = 26.8224 m/s gives ``"60 mph"``).

    Returns
    -------
    str
        The speed in mph to 0.1 mph, trailing zeros dropped.
    """
    from ride_opt.units import MPH

    return f"{round(float(speed_m_s) / MPH, 1):g} mph"
