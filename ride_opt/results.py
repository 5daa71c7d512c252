"""Result objects of the Python API (:mod:`ride_opt.api`): frozen dataclasses with one shared behaviour.

Every result has attributes, ``to_dict()`` (JSON-safe: what ``ride-opt COMMAND --json`` prints),
``to_json()``, ``text()`` / ``str()`` (the table ``ride-opt COMMAND`` prints), a short readable
``repr`` and an HTML table for notebooks (``_repr_html_``).  Results with a figure have ``plot()``,
which returns a :class:`matplotlib.figure.Figure` (nothing is written; save it with ``fig.savefig``).

The behaviour comes from one mixin, :class:`ResultMixin`; the classes hold the library objects
they summarise (``study``, ``simulation``, ``run``...) so nothing computed is lost.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ride_opt.result_base import ResultMixin, jsonable, jsonable_dict

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from ride_opt.bench.controller_timing import ControllerTiming
    from ride_opt.bench.mpc_suite import BenchRow

__all__ = ["ResultMixin", "ModesResult", "RideResult", "MountsResult", "DampingResult", "SweepResult",
           "ReproduceResult", "MPCBenchResult", "OptimalityCheckResult", "ControllerBenchResult",
           "CalibrationReport", "BumpResult", "FrameResult", "ExportReport", "NamesResult", "jsonable"]


def _figure(*args: Any, **kwargs: Any) -> tuple[Figure, Any]:
    """A new figure with the ride_opt style (not managed by pyplot's state: nothing is shown or kept)."""
    from matplotlib.figure import Figure

    from ride_opt.plotting.style import use_style

    use_style()
    fig = Figure(figsize=kwargs.pop("figsize", (8.0, 5.0)))
    axes = fig.subplots(*args, **kwargs)
    return fig, axes


# --------------------------------------------------------------------------------------------- modes


@dataclass(frozen=True, repr=False)
class ModesResult(ResultMixin):
    """Natural frequencies and damping ratios of a truck beside Table 4.1 (thesis §4.1).

    Attributes
    ----------
    truck : str
        Name of the truck.
    seat_reading : str
        ``"table_4_1"`` (0.77 Hz) or ``"table_a_6"`` (0.98 Hz): the thesis value of the seat mode compared.
    comparison : list of dict
        One row per Table 4.1 mode: ``mode``, ``thesis_hz``, ``frequency_hz``, ``diff_pct``,
        ``thesis_damping``, ``damping_ratio``, ``damping_diff_pct``, ``dominant_dof``, ``description``.
    readings : list of dict
        The thesis' self-contradictions of the modal table, each reading evaluated.
    modal : ride_opt.analysis.modal.ModalResult
        All modes (with shapes).
    shapes : bool
        Whether :meth:`to_dict` includes the mode shapes.
    """

    truck: str
    seat_reading: str
    comparison: list[dict[str, Any]]
    readings: list[dict[str, Any]]
    modal: Any = field(repr=False)
    shapes: bool = False
    _headline = ("truck", "seat_reading", "frequencies_hz")

    @property
    def frequencies_hz(self) -> list[float]:
        """Frequencies of the modes matched to Table 4.1, in its order, Hz."""
        return [round(r["frequency_hz"], 3) for r in self.comparison]

    def to_dict(self) -> dict[str, Any]:
        out = self.modal.to_dict(shapes=self.shapes)
        out["thesis_comparison"] = self.comparison
        out["readings"] = self.readings
        return jsonable_dict(out)

    def text(self) -> str:
        lines = [f"Modes of {self.truck} (thesis Table 4.1; seat reading {self.seat_reading}); "
                 "f natural frequency, Hz; ζ damping ratio",
                 f"{'#':>2} {'thesis Hz':>9} {'ours Hz':>8} {'diff %':>7} {'thesis ζ':>8} {'ours ζ':>7} {'diff %':>7}"
                 "  dominant  description"]
        for r in self.comparison:
            lines.append(f"{r['mode']:2d} {r['thesis_hz']:9.2f} {r['frequency_hz']:8.2f} {r['diff_pct']:7.2f} "
                         f"{r['thesis_damping']:8.3f} {r['damping_ratio']:7.3f} {r['damping_diff_pct']:7.1f}  "
                         f"{r['dominant_dof']:8s}  {r['description']}")
        lines.append("\nWhere the thesis contradicts itself:")
        for r in self.readings:
            lines.append(f"  {r['what']}: {r['alternative']} -> {r['alternative_result']}; default: {r['default']}")
        return "\n".join(lines)

    def plot(self) -> Figure:
        """Our frequencies against Table 4.1's, mode by mode (log scale)."""
        fig, ax = _figure(figsize=(8.0, 4.5))
        k = [r["mode"] for r in self.comparison]
        ax.semilogy(k, [r["thesis_hz"] for r in self.comparison], "o", mfc="none", ms=9, label="thesis Table 4.1")
        ax.semilogy(k, [r["frequency_hz"] for r in self.comparison], "x", ms=8, mew=2, label=f"ours ({self.truck})")
        ax.set_xticks(k)
        ax.set_xlabel("mode (Table 4.1 order)")
        ax.set_ylabel("natural frequency, Hz")
        ax.set_title(f"Modes of {self.truck} against thesis Table 4.1")
        ax.legend()
        fig.tight_layout()
        return fig


# ---------------------------------------------------------------------------------------------- ride


@dataclass(frozen=True, repr=False)
class RideResult(ResultMixin):
    """Seat ride on a road: ISO 2631-1 weighted RMS, strokes and bump stops (thesis Table 4.2).

    Attributes
    ----------
    truck, road, method, controller : str
        ``method`` is ``"frequency"`` (exact for the linear model, eq. 3.18) or ``"time"``
        (simulation with the nonlinear seat and its bump stops).
    speed_mph, duration_s : float
    weighted_rms_g : dict
        ``vertical``, ``longitudinal``, ``total`` weighted RMS seat acceleration, g (ISO 2631-1 §6.4;
        the continuous (time-filtered) weighting; the thesis' band method of eq. 3.17 is
        ``summary["weighted_rms_bands_g"]`` in the time domain).
    max_seat_stroke_m : float
        Largest seat stroke, m (frequency domain: the expected maximum of the Gaussian response).
    bump_stop_contacts : float
        Counted contacts (time domain) or the expected number in ``duration_s`` (frequency domain, Rice).
    comfort_class : str
        ISO 2631-1 Annex C reading of the total.
    summary : dict
        Everything ``ride-opt ride --json`` prints (parameters, thesis Table 4.2 values, figures...).
    simulation : ride_opt.analysis.simulate.SimulationResult or None
        The time histories (time domain).
    spectra : object
        1/3-octave seat spectra (for :meth:`plot`).
    """

    truck: str
    road: str
    speed_mph: float
    method: str
    controller: str
    duration_s: float
    weighted_rms_g: dict[str, float]
    max_seat_stroke_m: float
    bump_stop_contacts: float
    comfort_class: str
    summary: dict[str, Any] = field(repr=False)
    simulation: Any = field(default=None, repr=False)
    spectra: Any = field(default=None, repr=False)
    _headline = ("road", "speed_mph", "method", "controller", "weighted_rms_g", "max_seat_stroke_m",
                 "bump_stop_contacts")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.summary)

    def text(self) -> str:
        out = self.summary
        w = self.weighted_rms_g
        lines = [f"{out['parameters']['truck']} on {self.road} at {self.speed_mph:g} mph, {self.method} domain, "
                 f"controller {self.controller}",
                 f"  weighted RMS vertical     {w['vertical']:.4f} g",
                 f"  weighted RMS longitudinal {w['longitudinal']:.4f} g",
                 f"  weighted RMS total        {w['total']:.4f} g   ({self.comfort_class})",
                 f"  max seat stroke           {100 * self.max_seat_stroke_m:.2f} cm"
                 + ("  (expected maximum of the Gaussian response)" if self.method == "frequency" else "")]
        if self.method == "frequency":
            lines.append(f"  bump-stop contacts        {self.bump_stop_contacts:.3g} expected in {self.duration_s:g} s "
                         "(Rice level crossings of the Gaussian response)")
        else:
            lines.append(f"  bump-stop contacts        {self.bump_stop_contacts}")
        acc = (out.get("controller") or {}).get("diagnostics", {}).get("prediction_accuracy")
        if acc:
            lines.append(f"  preview {out['controller']['diagnostics']['preview_label']}: RMS prediction error "
                         f"{acc['rms_m_s2']:.3f} m/s^2 over the horizon ({100 * acc['rms_relative']:.1f} % of the "
                         "signal)")
        if out.get("road_file"):
            from ride_opt.excitation.road_files import MeasuredRoad, resolve_road

            road = resolve_road(self.road)
            assert isinstance(road, MeasuredRoad)  # the summary has a road_file only for a measured road
            lines.append(f"  road file: {road.describe()}")
        if out.get("thesis"):
            t = out["thesis"]
            lines.append(f"  thesis Table 4.2 (passive): vertical {t['vertical_g']}, longitudinal {t['longitudinal_g']}, "
                         f"total {t['total_g']} g, max stroke {100 * t['max_seat_stroke_m']:.1f} cm")
        for path in out.get("figures", []):
            lines.append(f"  figure: {path}")
        return "\n".join(lines)

    def plot(self) -> Figure:
        """1/3-octave RMS seat acceleration, vertical and longitudinal (thesis Fig. 4.5/4.6 style)."""
        import numpy as np

        from ride_opt.plotting import frequency_ticks
        from ride_opt.plotting.figures import _spectra_arrays, band_selection

        fc, vert, lon = _spectra_arrays(self.spectra)
        keep = band_selection(fc)
        fig, axes = _figure(1, 2, figsize=(10.0, 4.2), sharey=True)
        for ax, rms, what in ((axes[0], vert, "vertical"), (axes[1], lon, "longitudinal")):
            ax.loglog(fc[keep], np.asarray(rms)[keep], "o-", ms=3)
            frequency_ticks(ax)
            ax.set_xlabel("1/3-octave band centre, Hz")
            ax.set_title(f"seat {what}")
        axes[0].set_ylabel("RMS acceleration, m/s²")
        fig.suptitle(f"{self.truck} on {self.road} at {self.speed_mph:g} mph, {self.method} domain, {self.controller}")
        fig.tight_layout()
        return fig


# ----------------------------------------------------------------------------------------- design


@dataclass(frozen=True, repr=False)
class MountsResult(ResultMixin):
    """Cab-mount optimisation (thesis §4.4, Fig. 4.19-4.26).

    Attributes
    ----------
    cab : str
        ``"rear"`` (rear-suspended) or ``"full"`` (fully suspended).
    baseline, optimum : dict
        ``front_mount_m``, ``rear_mount_m`` (m from the tractor CG, + ahead), ``total_g``, ``vertical_g``,
        ``longitudinal_g``.
    change_pct : dict
        ``total``, ``longitudinal``: 100 (optimum - baseline) / baseline, negative = better.
    converged : bool
        An IPOPT start converged (otherwise the optimum is the best failed start).
    plots : list of str
        Figures written (``plots_dir``).
    wall_s : float
    study : ride_opt.design.mounts.MountStudy
    """

    cab: str
    baseline: dict[str, Any]
    optimum: dict[str, Any]
    change_pct: dict[str, float]
    converged: bool
    plots: list[str]
    wall_s: float
    study: Any = field(repr=False)
    _headline = ("cab", "optimum", "change_pct", "converged")

    def to_dict(self) -> dict[str, Any]:
        study = self.study
        keys = ("front_mount_m", "rear_mount_m", "total_g", "longitudinal_g")
        full = study.to_dict()
        out = {"baseline": {k: study.baseline[k] for k in keys}, "optimum": {k: study.optimum[k] for k in keys},
               "change_pct": {k: study.change_pct[k] for k in ("total", "longitudinal")},
               "change_sign": "change % = 100 (optimum - baseline) / baseline, negative = better",
               "optimisation_status": study.optimisation.status, "converged_starts": study.optimisation.n_converged,
               "starts_run": len(study.optimisation.starts),
               "beaming_nodes_m": study.beaming_nodes_m, "wall_s": self.wall_s,
               "cab": study.cab, "position_convention": full["position_convention"],
               "details": {k: full[k] for k in ("baseline", "optimum", "change_pct", "band_energy", "parameters")
                           if k in full},
               "starts": full["optimisation"]["starts"], "grid_check": full.get("grid_check"), "plots": self.plots}
        return jsonable_dict(out)

    def text(self) -> str:
        study = self.study
        b, o = study.baseline, study.optimum
        cab = "rear-suspended" if study.cab == "rear" else "fully suspended"
        lines = [f"Cab mount optimisation, {cab} cab, {study.parameters['road']['name']} "
                 f"({study.parameters['speed_m_s']:.2f} m/s); positions m from the tractor CG, + ahead",
                 "  beaming nodes: " + ", ".join(f"{x:+.3f}" for x in study.beaming_nodes_m)]
        for name, d in (("baseline", b), ("optimum", o)):
            lines.append(f"  {name:8s} front {d['front_mount_m']:+.3f}  rear {d['rear_mount_m']:+.3f}  total "
                         f"{d['total_g']:.4f} g  vertical {d['vertical_g']:.4f} g  longitudinal {d['longitudinal_g']:.4f} g")
        lines.append(f"  change % vs baseline (negative = better): total {study.change_pct['total']:+.1f} %, "
                     f"longitudinal {study.change_pct['longitudinal']:+.1f} %  (IPOPT "
                     f"{study.optimisation.status_text()}, {self.wall_s:.1f} s)")
        if not study.optimisation.converged:
            lines.append("  NOT AN OPTIMUM: no IPOPT start converged; the point shown is the best failed start")
        if study.grid is not None:
            g = study.grid.best
            lines.append(f"  best grid point ({study.grid.x.size}x{study.grid.y.size}): front {g['z'][0]:+.3f} rear "
                         f"{g['z'][1]:+.3f} total {g['total_g']:.4f} g")
        for pth in self.plots:
            lines.append(f"  wrote {pth}")
        return "\n".join(lines)

    def plot(self) -> Figure:
        """The objective map over (front, rear) mount positions with baseline and optimum (Fig. 4.19/4.23);
        without a map (``grid=0``), baseline and optimum ride side by side."""
        study = self.study
        if study.grid is None:
            fig, ax = _figure(figsize=(6.0, 4.0))
            keys = ("total_g", "vertical_g", "longitudinal_g")
            x = range(len(keys))
            ax.bar([i - 0.2 for i in x], [study.baseline[k] for k in keys], 0.4, label="baseline mounts")
            ax.bar([i + 0.2 for i in x], [study.optimum[k] for k in keys], 0.4, label="optimal mounts")
            ax.set_xticks(list(x), [k[:-2] for k in keys])
            ax.set_ylabel("weighted RMS, g")
        else:
            import numpy as np

            g = study.grid
            fig, ax = _figure(figsize=(7.0, 5.6))
            X, Y = np.meshgrid(g.x, g.y, indexing="ij")
            cf = ax.contourf(X, Y, g.total_g, levels=21, cmap="viridis")
            fig.colorbar(cf, ax=ax, label="total weighted RMS, g")
            ax.plot(study.baseline["front_mount_m"], study.baseline["rear_mount_m"], "o", mfc="w", mec="k", ms=9,
                    label="baseline")
            ax.plot(study.optimum["front_mount_m"], study.optimum["rear_mount_m"], "*", color="r", mec="k", ms=15,
                    label="IPOPT optimum")
            ax.set_xlabel("front mount, m from tractor CG (+ ahead)")
            ax.set_ylabel("rear mount, m from tractor CG (+ ahead)")
        ax.legend()
        ax.set_title(f"{'Rear' if study.cab == 'rear' else 'Fully'} suspended cab mounts, "
                     f"{study.parameters['road']['name']}")
        fig.tight_layout()
        return fig


@dataclass(frozen=True, repr=False)
class DutyCycleResult(ResultMixin):
    """Design over a duty cycle (:func:`ride_opt.api.optimize_duty_cycle`): baseline, the single-point
    optimum at the cycle's heaviest case (the thesis' way, §4.4) and the robust optimum over every case.

    Attributes
    ----------
    study : ride_opt.design.robust.DutyCycleStudy
        The cases, the three designs evaluated on every case, the solves and the parameters used.
    plots : list of str
        Figures written (``plots_dir``): per-case bars and the payload sensitivity.
    """

    study: Any = field(repr=False)
    plots: list[str] = field(default_factory=list)
    _headline = ("design", "expected_change_pct", "worst_case_change_pct", "converged")

    @property
    def design(self) -> str:
        """``mounts`` (with the cab), ``codesign`` or ``damping``."""
        k = self.study.kind
        return f"{k.cab} cab mounts" if k.name == "mounts" else k.name

    @property
    def converged(self) -> bool:
        """Both solves (single point and robust) converged."""
        return bool(self.study.converged)

    @property
    def expected_change_pct(self) -> dict[str, float]:
        """Weighted mean change % vs baseline of the single-point and the robust optimum."""
        return {"single_point": self.study.single_point_optimum.expected_change_pct,
                "robust": self.study.robust_optimum.expected_change_pct}

    @property
    def worst_case_change_pct(self) -> dict[str, float]:
        """Largest change % vs baseline over the cases (positive = worse than baseline)."""
        return {"single_point": self.study.single_point_optimum.worst_case_change_pct,
                "robust": self.study.robust_optimum.worst_case_change_pct}

    def to_dict(self) -> dict[str, Any]:
        out = self.study.to_dict()
        out["plots"] = list(self.plots)
        return jsonable_dict(out)

    def text(self) -> str:
        study = self.study
        cyc = study.cycle
        what = {"mounts": f"{study.kind.cab} cab mounts", "damping": "cab dampers, fully suspended cab",
                "codesign": "co-design: mounts, rear cab damper, seat damper"}[study.kind.name]
        lines = [f"Duty cycle '{cyc.name}' ({len(cyc.cases)} cases), {what}, truck {study.parameters['truck']['name']}; "
                 f"metric: {cyc.metric} weighted RMS (eq. 3.18), objective: {cyc.objective}"
                 + (f", no case worse than +{cyc.max_worsening_pct:g} %" if cyc.max_worsening_pct is not None else ""),
                 "  change % vs baseline per case (negative = better); single point = the thesis' way, at "
                 f"{cyc.single_point}"]
        b, sp, rob = study.baseline.per_case, study.single_point_optimum.per_case, study.robust_optimum.per_case
        w = max(len(r["name"]) for r in b)
        lines.append(f"  {'case':{w}s}  payload  road            mph  occupant  weight  baseline g  single pt  robust")
        for rb, rs, rr in zip(b, sp, rob):
            pl = rb["payload"] if isinstance(rb["payload"], str) else f"{rb['payload']:.0f} kg"
            lines.append(f"  {rb['name']:{w}s}  {pl:7s}  {rb['road']:14s}  {rb['speed_mph']:3.0f}  "
                         f"{rb['occupant_kg']:6.1f}  {rb['weight']:6.3f}  {rb['value_g']:10.4f}  "
                         f"{rs['change_pct']:+8.2f}  {rr['change_pct']:+7.2f}")
        for e in (study.single_point_optimum, study.robust_optimum):
            z = "  ".join(f"{k} {v:.4g}" for k, v in e.z.items())
            starts = f"{e.solve.n_converged} of {len(e.solve.starts)} starts" if e.solve else "no solve"
            lines.append(f"  {e.label:21s} expected {e.expected_change_pct:+.3f} %  worst case "
                         f"{e.worst_case_change_pct:+.3f} %  ({z}; IPOPT {e.status}, {starts})")
            if e.status != "converged":
                lines.append(f"  NOT AN OPTIMUM: {e.label}: no IPOPT start converged; the best failed start is shown")
        lines.append(f"  {study.wall_s:.1f} s wall, {study.cpu_s:.1f} CPU-s (this process; workers > 1 adds the "
                     "workers')")
        lines += [f"  wrote {p}" for p in self.plots]
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class DampingResult(ResultMixin):
    """Cab-damping map and optimum of the fully suspended cab (thesis §4.3, Fig. 4.15/4.16).

    Attributes
    ----------
    road, method : str
    nominal, optimum : dict
        ``c_cf``, ``c_cr`` (N s/m), ``total_g``; the optimum also ``source``, ``status``,
        ``change_vs_nominal_pct`` (negative = better).
    plots : list of str
    wall_s : float
    study : ride_opt.design.damping.DampingStudy
    """

    road: str
    method: str
    nominal: dict[str, Any]
    optimum: dict[str, Any]
    plots: list[str]
    wall_s: float
    study: Any = field(repr=False)
    _headline = ("road", "method", "optimum")

    def to_dict(self) -> dict[str, Any]:
        out = self.study.to_dict()
        out["plots"] = self.plots
        return jsonable_dict(out)

    def text(self) -> str:
        study = self.study
        o, nom = study.optimum, study.nominal
        lines = [f"Cab damping, fully suspended cab, {study.road} ({study.method} domain, "
                 f"{study.grid.x.size}x{study.grid.y.size}); c_cf, c_cr in N s/m, total weighted RMS in g",
                 f"  nominal  c_cf {nom['c_cf']:.0f}  c_cr {nom['c_cr']:.0f}  total {nom['total_g']:.4f} g"]
        label = "optimum " if o.get("is_optimum", True) else "best pt "
        lines.append(f"  {label} c_cf {o['c_cf']:.0f}  c_cr {o['c_cr']:.0f}  total {o['total_g']:.4f} g  "
                     f"({o['source']}; {o.get('status')}, change vs nominal "
                     f"{o.get('change_vs_nominal_pct', float('nan')):+.1f} %, negative = better"
                     + (f"; IPOPT {o['ipopt_status']}" if o.get("ipopt_status") else "") + ")")
        if not o.get("is_optimum", True):
            lines.append(f"  NOT AN OPTIMUM: {o.get('status')}")
        lines.append(f"  thesis optimum (gravel): c_cf 13500, c_cr 10800 N s/m;  {study.wall_s:.1f} s")
        for pth in self.plots:
            lines.append(f"  wrote {pth}")
        return "\n".join(lines)

    def plot(self) -> Figure:
        """Total weighted RMS over the front/rear cab dampers with the nominal, optimum and thesis points."""
        import numpy as np

        study = self.study
        g = study.grid
        fig, ax = _figure(figsize=(7.0, 5.6))
        X, Y = np.meshgrid(g.x, g.y, indexing="ij")
        cf = ax.contourf(X, Y, g.total_g, levels=21, cmap="viridis")
        fig.colorbar(cf, ax=ax, label="total weighted RMS, g")
        ax.plot(study.optimum["c_cf"], study.optimum["c_cr"], "*", color="r", mec="k", ms=15, label="optimum")
        ax.plot(study.thesis_optimum["c_cf"], study.thesis_optimum["c_cr"], "D", color="orange", mec="k", ms=8,
                label="thesis optimum (gravel)")
        ax.plot(study.nominal["c_cf"], study.nominal["c_cr"], "o", mfc="w", mec="k", ms=8, label="nominal")
        ax.set_xlabel("front cab damping c_cf, N s/m")
        ax.set_ylabel("rear cab damping c_cr, N s/m")
        ax.set_title(f"Fully suspended cab, {study.road} ({study.method} domain)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        return fig


@dataclass(frozen=True, repr=False)
class FrameResult(ResultMixin):
    """Ride against the tractor frame's beaming frequency (thesis §4.2, Fig. 4.13/4.14).

    Attributes
    ----------
    f0_hz : float
        Beaming frequency of the nominal model, Hz.
    rows : list of dict
        One per frame variant (stiffness, plates, channels): frequencies, added mass, ride per road.
    plots : list of str
    study : ride_opt.design.frame.FrameStudy
    """

    f0_hz: float
    rows: list[dict[str, Any]]
    plots: list[str]
    study: Any = field(repr=False)
    _headline = ("f0_hz", "rows")

    def to_dict(self) -> dict[str, Any]:
        out = self.study.to_dict()
        out["plots"] = self.plots
        return jsonable_dict(out)

    def text(self) -> str:
        lines = [f"Frame beaming study (nominal model beaming mode {self.f0_hz:.2f} Hz)",
                 f"{'variant':10s} {'item':10s} {'f_frame':>7s} {'f_model':>7s} {'+mass kg':>8s} {'smooth %':>8s} "
                 f"{'gravel %':>8s}  (change % vs nominal, negative = better)"]
        for r in self.rows:
            item = r.get("channel", f"{r['frame_frequency_hz']:.1f} Hz")
            lines.append(f"{r['variant']:10s} {item:10s} {r['frame_frequency_hz']:7.2f} {r['model_beaming_hz']:7.2f} "
                         f"{r['added_mass_kg']:8.0f} {r['ride']['smooth_highway']['change_pct']:8.1f} "
                         f"{r['ride']['gravel']['change_pct']:8.1f}")
            if r["model_beaming_note"]:
                lines.append(f"{'':21s}note: {r['model_beaming_note']}")
        for pth in self.plots:
            lines.append(f"wrote {pth}")
        return "\n".join(lines)

    def plot(self) -> Figure:
        """Change % of the total weighted RMS against the frame frequency, per variant and road (Fig. 4.14)."""
        fig, axes = _figure(1, 2, figsize=(10.0, 4.2), sharey=True)
        for ax, road in zip(axes, ("smooth_highway", "gravel")):
            for variant in dict.fromkeys(r["variant"] for r in self.rows):
                r = [x for x in self.rows if x["variant"] == variant]
                ax.plot([x["frame_frequency_hz"] for x in r], [x["ride"][road]["change_pct"] for x in r], "o-",
                        ms=4, label=variant)
            ax.axhline(0.0, color="k", lw=0.8)
            ax.set_xlabel("frame beaming frequency, Hz")
            ax.set_title(road)
            ax.legend(fontsize=8)
        axes[0].set_ylabel("total weighted RMS change vs nominal, %")
        fig.tight_layout()
        return fig


# ------------------------------------------------------------------------------------ studies, sweeps


@dataclass(frozen=True, repr=False)
class SweepResult(ResultMixin):
    """A sweep run (``ride-opt sweep``): rows, summary table and files.

    Attributes
    ----------
    name, baseline : str
        The sweep's name and the controller its changes are paired against.
    n_points, n_failed, n_missing : int
    ok : bool
        Every point has an ok row (the command's exit status 0).
    files : dict
        Name -> path of everything written into the output folder.
    run : ride_opt.sweep.runner.SweepRun
    """

    name: str
    baseline: str
    n_points: int
    n_failed: int
    n_missing: int
    ok: bool
    files: dict[str, Any]
    run: Any = field(repr=False)
    _headline = ("name", "n_points", "n_failed", "n_missing", "ok")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.run.to_dict())

    def text(self) -> str:
        result = self.run
        lines = [f"sweep {self.name}: {result.n_points} points, {len(result.rows)} rows ({result.n_evaluated} "
                 f"evaluated, {result.n_skipped} skipped), {result.n_failed} failed, {result.n_missing} missing, "
                 f"{result.wall_s:.1f} s on {result.executor.get('executor')} ({result.executor.get('workers')} "
                 "workers)"]
        if result.worker_losses:
            lines.append(f"  {result.worker_losses} worker process{'es' if result.worker_losses != 1 else ''} lost; "
                         f"{result.points_retried} point evaluations retried")
        lines += ["", result.summary.text(), "",
                  "n ok: successful points / points of the group; 95 % Student-t CI half-widths after ±; (%) is the "
                  "change vs " + self.baseline + ", paired by seed; for counts (+n) is the paired difference"]
        for name in ("results_csv", "summary_csv", "sweep_parameters"):
            lines.append(f"  {name.replace('_', ' ')}: {result.files[name]}")
        for path in result.files.get("figures", []):
            lines.append(f"  figure: {path}")
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class ReproduceResult(ResultMixin):
    """The thesis study written into a folder (``ride-opt reproduce``).

    Attributes
    ----------
    out_dir : str
    results : dict
        As written to ``out_dir/results.json``.
    failures : list of dict
        ``where`` / ``what`` of every part of a stage that failed (the command then exits 1).
    figures : int
        Number of files in ``out_dir/figures``.
    note : str
        Set when nothing was run (``resume=True`` on a finished run).
    """

    out_dir: str
    results: dict[str, Any] = field(repr=False)
    failures: list[dict[str, Any]]
    figures: int
    note: str = ""
    _headline = ("out_dir", "figures", "failures")

    @property
    def ok(self) -> bool:
        """No stage failed."""
        return not self.failures

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.results)

    def text(self) -> str:
        if self.note:
            return self.note
        return (f"wrote {os.path.join(self.out_dir, 'results.json')}, {os.path.join(self.out_dir, 'report.md')} and "
                f"{self.figures} figures")


# -------------------------------------------------------------------------------------------- bench


@dataclass(frozen=True, repr=False)
class MPCBenchResult(ResultMixin):
    """Closed-loop MPC benchmark (thesis §5.9, Table 5.4) and horizon sweeps (``ride-opt mpc-bench``).

    Attributes
    ----------
    rows : list of ride_opt.bench.mpc_suite.BenchRow
        One per problem and controller variant.
    notes : list of str
    horizon_summary : list of dict
        Horizon sweeps: mean over the seeds per variant and horizon.
    """

    rows: list[BenchRow]
    notes: list[str]
    horizon_summary: list[dict[str, Any]]
    _headline = ("rows", "notes")

    def to_dict(self) -> dict[str, Any]:
        from ride_opt.bench.accounting import DEFINITIONS
        from ride_opt.bench.mpc_suite import BenchResult

        out = BenchResult(rows=self.rows, notes=self.notes).to_dict()
        for row in out["results"]:
            row.pop("diagnostics", None)
        if self.horizon_summary:
            out["horizon_summary"] = self.horizon_summary
        out["accounting_definitions"] = DEFINITIONS
        return jsonable_dict(out)

    def text(self, wide: bool = False) -> str:
        """The table of ``ride-opt mpc-bench``: rows grouped by problem, at most 120 columns; ``wide=True``
        the table with every column (``--wide``: unweighted RMS, change vs skyhook, p99 and each status)."""
        from ride_opt.bench.horizon import format_summary
        from ride_opt.bench.mpc_suite import BenchResult, format_table

        text: str
        if wide:
            text = format_table(BenchResult(rows=self.rows, notes=self.notes))  # type: ignore[no-untyped-call, unused-ignore]
        else:
            text = self._narrow_table()
        if self.horizon_summary:
            text += "\n\nhorizon sweep, mean over seeds:\n" + format_summary(self.horizon_summary)
        return text

    def _narrow_table(self) -> str:
        from ride_opt.bench.accounting import definition_text

        def f(x: Any, fmt: str) -> str:
            # None (not computed) and negative counts (a solver that reports none) show as '-'
            return "-" if x is None or (isinstance(x, (int, float)) and x < 0) else format(x, fmt)

        def signed(x: Any, fmt: str) -> str:
            # a change % has either sign: only None (no passive row to compare with) shows as '-'
            return "-" if x is None else format(x, fmt)

        wv = max([len("variant")] + [len(r.variant) for r in self.rows])
        wp = max([len("preview")] + [len(r.preview_source or "-") for r in self.rows])
        head = (f"{'variant':{wv}s} {'preview':{wp}s} {'N':>3s} {'vert g':>7s} {'total g':>7s} {'max z cm':>8s} "
                f"{'stops':>5s} {'chg%pa':>6s} {'share%':>6s} {'med ms':>7s} {'iter':>5s} {'ok/solves':>11s} "
                f"{'soft':>4s} {'safe':>4s}")
        lines = [head, "-" * len(head)]
        for problem in dict.fromkeys(r.problem for r in self.rows):
            lines.append(f"{problem}:")
            for r in (x for x in self.rows if x.problem == problem):
                a = r.accounting
                ok = f"{a['solved'] + a['acceptable']}/{a['solves']}" if a else "-"
                lines.append(
                    f"{r.variant:{wv}s} {r.preview_source or '-':{wp}s} {r.horizon:3d} {r.vertical_g:7.4f} "
                    f"{r.total_g:7.4f} {100 * r.max_stroke_m:8.2f} {r.bump_stop_contacts:5d} "
                    f"{signed(r.change_vs_passive_pct, '+6.1f'):>6s} {signed(r.gain_share_pct, '6.1f'):>6s} "
                    f"{f(r.median_solve_ms, '7.3f'):>7s} "
                    f"{f(r.iterations_mean, '5.1f'):>5s} {ok:>11s} {f(a['soft'] if a else None, '4d'):>4s} "
                    f"{f(a['safe_law'] if a else None, '4d'):>4s}")
        import textwrap

        notes = ["note: " + n for n in self.notes]
        notes.append("note: ok/solves: solver calls that ended solved or acceptable / all calls; 'ride-opt mpc-bench "
                     "--wide' shows every status, the unweighted RMS, chg%sk, p99 ms and wall s; --json every field")
        for n in notes + definition_text():
            lines += textwrap.wrap(n, 120, subsequent_indent="    ", break_on_hyphens=False)
        return "\n".join(lines)

    def plot(self) -> Figure:
        """Total weighted RMS of every variant, one group of bars per problem."""
        fig, ax = _figure(figsize=(9.0, 4.5))
        problems = list(dict.fromkeys(r.problem for r in self.rows))
        variants = list(dict.fromkeys(r.variant for r in self.rows))
        width = 0.8 / max(len(variants), 1)
        for j, v in enumerate(variants):
            xs, ys = [], []
            for i, p in enumerate(problems):
                r = [x for x in self.rows if x.problem == p and x.variant == v]
                if r:
                    xs.append(i + (j - (len(variants) - 1) / 2) * width)
                    ys.append(r[0].total_g)
            ax.bar(xs, ys, width, label=v)
        ax.set_xticks(range(len(problems)), problems, rotation=15, fontsize=8)
        ax.set_ylabel("total weighted RMS, g")
        ax.legend(fontsize=7, ncol=3)
        ax.set_title("MPC benchmark: closed-loop seat ride")
        fig.tight_layout()
        return fig


@dataclass(frozen=True, repr=False)
class OptimalityCheckResult(ResultMixin):
    """Global-optimality check of IPOPT's MPC solutions (``ride-opt mpc-bench --optimality``).

    Attributes
    ----------
    problems : int
    gap_pct : dict
        ``median``, ``p95``, ``max`` gap of IPOPT's cost against the global search, %.
    share_within_0_1_pct : float
        Fraction (0-1) of the problems whose gap is at most 0.1 %.
    check : ride_opt.bench.optimality.OptimalityResult
    """

    problems: int
    gap_pct: dict[str, float]
    share_within_0_1_pct: float
    check: Any = field(repr=False)
    _headline = ("problems", "gap_pct", "share_within_0_1_pct")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.check.to_dict())

    def text(self) -> str:
        from ride_opt.bench.optimality import format_optimality

        return format_optimality(self.check)


@dataclass(frozen=True, repr=False)
class ControllerBenchResult(ResultMixin):
    """Controller timing (``ride-opt bench controllers``): per-step time and full-truck loop wall time.

    Attributes
    ----------
    rows : list of ride_opt.bench.controller_timing.ControllerTiming
    machine, settings : dict
    notes : list of str
    timing : ride_opt.bench.controller_timing.TimingResult
    """

    rows: list[ControllerTiming]
    machine: dict[str, Any]
    settings: dict[str, Any]
    notes: list[str]
    timing: Any = field(repr=False)
    _headline = ("rows", "machine")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.timing.to_dict())

    def text(self) -> str:
        from ride_opt.bench.controller_timing import format_timing

        return format_timing(self.timing)

    def plot(self) -> Figure:
        """Median and p99 per-step controller time, log scale."""
        fig, ax = _figure(figsize=(9.0, 4.5))
        names = [f"{r.name}" + ("" if r.horizon is None else f" N={r.horizon}") for r in self.rows]
        x = range(len(names))
        ax.bar([i - 0.2 for i in x], [r.per_step_us_median for r in self.rows], 0.4, label="median")
        ax.bar([i + 0.2 for i in x], [r.per_step_us_p99 for r in self.rows], 0.4, label="p99")
        ax.set_yscale("log")
        ax.set_xticks(list(x), names, rotation=60, ha="right", fontsize=7)
        ax.set_ylabel("per-step controller time, µs")
        ax.legend()
        fig.tight_layout()
        return fig


# ----------------------------------------------------------------------------------------- the rest


@dataclass(frozen=True, repr=False)
class CalibrationReport(ResultMixin):
    """Fit of the parameters the thesis does not give to Table 4.1 and Table 3.5 (``ride-opt calibrate``).

    Attributes
    ----------
    truck : str
        The truck fitted (name or path).
    values : dict
        Fitted parameter values.
    status : str
    cost : float
        Least-squares cost, %².
    written : str
        The truck file the values were written into ("" if not written).
    calibration : ride_opt.analysis.calibration.CalibrationResult
    """

    truck: str
    values: dict[str, float]
    status: str
    cost: float
    written: str
    calibration: Any = field(repr=False)
    _headline = ("truck", "status", "cost", "values")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.calibration.to_dict())

    def text(self) -> str:
        from ride_opt.params import PARAMETER_INFO

        result = self.calibration
        lines = [f"calibration of {self.truck}: {result.status} (least-squares cost {result.cost:.3g} %², residuals "
                 f"in % of the thesis values; {result.wall_s:.2f} s)"]
        at = result.at_bounds()
        lines.append(f"{'parameter':10s} {'unit':7s} {'start':>12s} {'fitted':>12s} {'bounds':>24s}  note")
        for k, v in result.values.items():
            lo, hi = result.bounds[k]
            unit = PARAMETER_INFO[k][1] if k in PARAMETER_INFO else ""
            note = (f"at its {at[k]} bound" if k in at else "") + (f" = {result.ties[k]}" if k in (result.ties or {})
                                                                  else "")
            lines.append(f"{k:10s} {unit:7s} {result.start[k]:12.4g} {v:12.4g} {f'[{lo:.3g}, {hi:.3g}]':>24s}  {note}")
        lines.append(f"{len(at)} of {len(result.values)} values at a bound" + (f": {', '.join(at)}" if at else ""))
        lines.append("\nresiduals, modes:")
        for r in result.modes:
            lines.append(f"  mode {r['mode']:2d} {r['thesis_hz']:7.2f} Hz -> {r['frequency_hz']:7.2f} Hz "
                         f"({r['diff_pct']:+.2f} %), ζ {r['thesis_damping']:.3f} -> {r['damping_ratio']:.3f} "
                         f"({r['damping_diff_pct']:+.1f} %)")
        lines.append("residuals, static loads:")
        for r in result.static:
            lines.append(f"  {r['location']:12s} {r['thesis_N']:9.1f} -> {r['value_N']:9.1f} N ({r['diff_pct']:+.3f} %)")
        if self.written:
            lines.append(f"\nwritten to {self.written}")
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class BumpResult(ResultMixin):
    """Half-sine bump traverse (thesis §3.4.2) with the stiffened model of Table G.1 (``ride-opt validate-bump``).

    Attributes
    ----------
    speed_mph : float
    stiffen : bool
        Table G.1's stiffened model (True) or the nominal one.
    peak : dict
        Peak absolute value of every recorded output (units in ``units``).
    units : dict
    reference : dict
        What the traverse is checked against (bump, passing frequency, Table 3.5 static loads).
    summary : dict
        Everything ``ride-opt validate-bump --json`` prints.
    simulation : ride_opt.analysis.simulate.SimulationResult
    """

    speed_mph: float
    stiffen: bool
    peak: dict[str, float]
    units: dict[str, str]
    reference: dict[str, Any]
    summary: dict[str, Any] = field(repr=False)
    simulation: Any = field(repr=False)
    _headline = ("speed_mph", "stiffen", "peak")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.summary)

    def text(self) -> str:
        ref, sim = self.reference, self.simulation
        b = ref["bump"]
        lines = [f"bump traverse at {self.speed_mph:g} mph ({sim.parameters['truck']}): {100 * b['height_m']:g} cm x "
                 f"{100 * b['length_m']:g} cm half-sine, passing frequency {b['passing_frequency_hz']:.1f} Hz "
                 "(thesis §3.4.2: 26.8 Hz at 60 mph)"]
        fb = ref["frame_beaming_hz"]
        lines.append(f"model: {ref['model']}; frame beaming tractor {fb['tractor']:.1f} Hz, trailer {fb['trailer']:.1f} Hz"
                     + (" (Table G.1: beyond 100 Hz, rigid frames)" if self.stiffen else ""))
        lines.append(f"  {'output':20s} {'peak':>11s} {'unit':5s}  reference")
        for k, v in self.peak.items():
            unit = self.units[k]
            note = ""
            if k in ref["static_loads_N"]:
                note = (f"static axle load {ref['static_loads_N'][k]:.0f} N (Table 3.5), peak is "
                        f"{100 * v / ref['static_loads_N'][k]:.0f} % of it")
            elif k.endswith("stroke") and self.stiffen:
                note = "~0 expected: Table G.1 mounts are rigid"
            lines.append(f"  {k:20s} {v:11.4g} {unit:5s}  {note}".rstrip())
        if "figure" in self.summary:
            lines.append(f"figure: {self.summary['figure']}")
        return "\n".join(lines)

    def plot(self) -> Figure:
        """Seat and seat-mount acceleration and the dynamic tyre forces against time."""
        sim = self.simulation
        fig, axes = _figure(2, 1, figsize=(9.0, 6.0), sharex=True)
        axes[0].plot(sim.t, sim.outputs["seat_mount_accel"], lw=0.8, label="seat mount")
        axes[0].plot(sim.t, sim.outputs["seat_accel"], lw=0.8, label="seat")
        axes[0].set_ylabel("acceleration, m/s²")
        axes[0].legend()
        for k in range(1, 6):
            axes[1].plot(sim.t, sim.outputs[f"tyre_force_{k}"], lw=0.8, label=f"axle {k}")
        axes[1].set_ylabel("dynamic tyre force, N")
        axes[1].set_xlabel("time, s")
        axes[1].legend(fontsize=7, ncol=5)
        axes[0].set_title(f"Half-sine bump at {self.speed_mph:g} mph")
        fig.tight_layout()
        return fig


@dataclass(frozen=True, repr=False)
class ExportReport(ResultMixin):
    """A fast MPC exported as self-contained C (``ride-opt export-controller``).

    Attributes
    ----------
    out_dir, variant : str
    horizon : int
    files : list of str
    built : bool
        The replay harness was compiled.
    build_note : str
    export : ride_opt.control.mpc.export.ExportResult
    """

    out_dir: str
    variant: str
    horizon: int
    files: list[str]
    built: bool
    build_note: str
    export: Any = field(repr=False)
    _headline = ("variant", "horizon", "out_dir", "built")

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict(self.export.to_dict())

    def text(self) -> str:
        res = self.export
        lines = [f"{res.variant} N = {res.horizon}: {len(res.files)} files in {res.out_dir} ({', '.join(res.files)}); "
                 f"{res.replay_steps} recorded steps", f"  {res.build_note}"]
        if res.built:
            lines.append(f"  run: {Path(res.out_dir) / 'bench'} --json")
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class NamesResult(ResultMixin):
    """The names one kind of argument accepts (``ride-opt list KIND``).

    Attributes
    ----------
    kind : str
        ``trucks``, ``roads``, ``controllers``, ``problems`` or ``sweeps``.
    entries : list of dict
        ``name``, ``description`` and what else the kind has (options, path, parameters).
    files : list of dict
        For ``roads``: the measured road files of ``problems/roads`` (name, description, path, ISO 8608 class).
    """

    kind: str
    entries: list[dict[str, Any]]
    files: list[dict[str, Any]] = field(default_factory=list)
    _headline = ("kind", "names")

    @property
    def names(self) -> list[str]:
        """The names alone."""
        return [r["name"] for r in self.entries]

    def to_dict(self) -> dict[str, Any]:
        return jsonable_dict({"kind": self.kind, "names": self.entries,
                         **({"files": self.files} if self.kind == "roads" else {})})

    def text(self) -> str:
        rows = self.entries + self.files
        width = max([len(r["name"]) for r in rows] + [4])
        lines = []
        for r in rows:
            extra = f"  [{r['kind']}]" if "kind" in r else ("  (MPC, preview)" if r.get("predictive") else "")
            lines.append(f"{r['name']:{width}s}  {r['description']}{extra}".rstrip())
            if r.get("options"):
                lines.append(" " * (width + 2) + "options: " + ", ".join(f"{k}={v}" for k, v in r["options"].items()))
        return "\n".join(lines)
