"""Thesis Table 4.3 reproduced: driver's seat ride of all the design studies (§4.5).

Five configurations on two roads:

=============================  ==============================================================
baseline                       rear-suspended cab, nominal frame (``baseline_rear_cab``)
frame_10_5_hz                  frame stiffened by flange plates to 10.5 Hz, plate mass included
                               (:func:`ride_opt.design.frame.frame_variant`, ``plates``)
rear_cab_optimal_mounts        rear cab, mounts at the IPOPT optimum on the smooth highway (§4.4.1)
full_cab                       fully suspended cab (``full_cab``: 80 kN/m, 13500 N s/m both ends)
full_cab_optimal_mounts        full cab, mounts at the optimum with eq. 4.6-4.7 rates (§4.4.2)
=============================  ==============================================================

The smooth highway at 60 mph is evaluated in the frequency domain (exact for the
linear model; band method of eq. 3.17 as the thesis, the continuous value alongside);
the gravel road at 40 mph by time simulation with the nonlinear seat (bump stops),
averaged over fixed seeds.  The mount optima are those of the smooth highway (as in the
thesis, which optimised on the smooth highway and reported both roads).
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from ride_opt import comfort
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.analysis.reference import TABLE_4_3
from ride_opt.design.frame import frame_variant
from ride_opt.design.mounts import optimize_mounts
from ride_opt.design.objective import SpectralObjective, default_speed
from ride_opt.design.timedomain import time_domain_ride
from ride_opt.params import load_truck
from ride_opt.units import G

CONFIGURATIONS = ("baseline", "frame_10_5_hz", "rear_cab_optimal_mounts", "full_cab", "full_cab_optimal_mounts")
ROADS = ("smooth_highway", "gravel")
LABELS = {
    "baseline": "Baseline (rear suspended cab, tractor frame 7 Hz)",
    "frame_10_5_hz": "Tractor frame 10.5 Hz",
    "rear_cab_optimal_mounts": "Rear suspended cab, optimal cab mount positions",
    "full_cab": "Fully suspended cab",
    "full_cab_optimal_mounts": "Fully suspended cab, optimal cab mount positions",
}


@dataclass
class Table43:
    """Table 4.3 reproduction.

    Attributes
    ----------
    rows : list of dict
        ``configuration``, ``road``, ``total_g``, ``change_pct`` (change % vs the baseline
        = 100 (ours - baseline) / baseline, negative = better; the thesis prints the
        opposite sign as "% improvement"), ``thesis_total_g``, ``thesis_change_pct`` (the
        thesis' improvement with the sign turned), ``difference_pp``,
        ``comfort_class`` and details (``vertical_g``, ``longitudinal_g``, ``method``, ...).
    ordering : dict
        Per road: our and the thesis' configurations sorted best first, and whether they agree.
    """

    rows: list
    ordering: dict
    designs: dict
    parameters: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return {"rows": self.rows, "ordering": self.ordering, "designs": self.designs,
                "parameters": self.parameters, "wall_s": self.wall_s}

    def markdown(self) -> str:
        """The table as markdown (ours beside the thesis)."""
        lines = ["| road | configuration | total g | change % vs baseline (negative = better) | thesis g | "
                 "thesis change % | class |",
                 "|---|---|---|---|---|---|---|"]
        for r in self.rows:
            imp = "" if r["change_pct"] is None else f"{r['change_pct']:+.1f}"
            timp = "" if r["thesis_change_pct"] is None else f"{r['thesis_change_pct']:+.1f}"
            lines.append(f"| {r['road']} | {r['configuration']} | {r['total_g']:.4f} | {imp} | "
                         f"{r['thesis_total_g']:.3f} | {timp} | {r['comfort_class']} |")
        return "\n".join(lines)


def table_4_3(quick: bool = False, seeds: "Sequence[int] | None" = None, duration_s: "float | None" = None,
              n_starts: "int | None" = None, progress: object = True) -> "Table43":
    """Reproduce Table 4.3.

    Parameters
    ----------
    quick : bool
        Coarse settings for a fast check (8 s on the 2-core Xeon at load average 10-13): 2 IPOPT
        starts per branch, gravel on one 60 s seed.  Default: 5 starts, gravel on seeds 0-2 of 120 s.
    seeds : sequence of int, optional
        Gravel seeds (overrides the default).
    duration_s : float, optional
        Gravel run length, s.
    n_starts : int, optional
        Multi-start count of each mount optimisation.
    progress : bool, Progress, reporter or None
        True: a progress line with ETA on stderr once the run passes ~3 s (live on a terminal,
        a line per quarter or 30 s otherwise) and a final line; False: the final line only;
        None: nothing; a :class:`~ride_opt.runtime.progress.Progress` or a ``to(fraction)``
        reporter: advanced over the units (the two mount optimisations with their starts,
        then each configuration x road) weighted by :func:`ride_opt.study.costs.table43_units`.

    Returns
    -------
    Table43
    """
    t0 = time.perf_counter()
    seeds = tuple(seeds) if seeds is not None else ((0,) if quick else (0, 1, 2))
    duration = float(duration_s) if duration_s is not None else (60.0 if quick else 120.0)
    n_starts = int(n_starts) if n_starts is not None else (2 if quick else 5)
    work, own = _progress(progress, quick, seeds, duration, n_starts)
    base = load_truck("baseline_rear_cab")
    full = load_truck("full_cab")
    smooth = SpectralObjective("smooth_highway")
    rear_opt = optimize_mounts("rear", base, objective=smooth, n_starts=n_starts)
    work.done("rear-cab mount optimisation")
    full_opt = optimize_mounts("full", full, objective=smooth, n_starts=n_starts)
    work.done("full-cab mount optimisation")
    frame, frame_info = frame_variant(base, "plates", 10.5)
    work.done("frame 10.5 Hz variant")
    trucks = {"baseline": base, "frame_10_5_hz": frame, "rear_cab_optimal_mounts": rear_opt.optimum_truck,
              "full_cab": full, "full_cab_optimal_mounts": full_opt.optimum_truck}
    thesis = {road: {c: (g, imp) for c, g, imp in TABLE_4_3[road]} for road in ROADS}
    rows: list[dict[str, Any]] = []
    ordering: dict[str, dict[str, Any]] = {}
    for road in ROADS:
        values: dict[str, dict[str, Any]] = {}
        for name in CONFIGURATIONS:
            tr = trucks[name]
            if road == "smooth_highway":
                fr = ride_frequency_domain(tr, road, default_speed(road))
                cont = smooth.evaluate(tr)
                values[name] = {"total_g": fr.weighted_rms_g["total"], "vertical_g": fr.weighted_rms_g["vertical"],
                                "longitudinal_g": fr.weighted_rms_g["longitudinal"],
                                "total_continuous_g": cont.total_g,
                                "method": "frequency domain, band method (eq. 3.17)"}
            else:
                td = time_domain_ride(tr, road, default_speed(road), seeds, duration)
                values[name] = {"total_g": td.total_g, "vertical_g": td.vertical_g, "longitudinal_g": td.longitudinal_g,
                                "total_g_per_seed": td.total_g_per_seed, "bump_stop_contacts": td.bump_stop_contacts,
                                "max_seat_stroke_m": td.max_seat_stroke_m,
                                "method": f"time domain, nonlinear seat, mean of seeds {list(seeds)} x {duration:g} s"}
            work.done(f"{road} {name}")
        b = values["baseline"]["total_g"]
        for name in CONFIGURATIONS:
            v = values[name]
            imp = None if name == "baseline" else 100.0 * (v["total_g"] / b - 1.0)
            tg, t_improvement = thesis[road][name]
            timp = None if t_improvement is None else -t_improvement     # the thesis prints improvement (+ = better)
            rows.append({"configuration": name, "label": LABELS[name], "road": road, "total_g": v["total_g"],
                         "change_pct": imp, "thesis_total_g": tg, "thesis_change_pct": timp,
                         "difference_pp": None if imp is None else imp - timp,
                         "comfort_class": comfort.comfort_class(v["total_g"] * G).label,
                         **{k: val for k, val in v.items() if k != "total_g"}})
        ours = sorted(CONFIGURATIONS[1:], key=lambda c: next(r["change_pct"] for r in rows
                                                            if r["road"] == road and r["configuration"] == c))
        theirs = sorted(CONFIGURATIONS[1:], key=lambda c: -_improvement(thesis[road][c][1]))
        ordering[road] = {"ours": ours, "thesis": theirs, "same": ours == theirs}
    designs = {"rear_cab_optimal_mounts": {k: rear_opt.optimum[k] for k in ("front_mount_m", "rear_mount_m", "k_cr", "c_cr")},
               "full_cab_optimal_mounts": {k: full_opt.optimum[k] for k in ("front_mount_m", "rear_mount_m", "k_cf", "k_cr",
                                                                            "c_cf", "c_cr")},
               "frame_10_5_hz": frame_info}
    params = {"quick": bool(quick), "gravel_seeds": list(seeds), "gravel_duration_s": duration, "n_starts": n_starts,
              "trucks": {k: v.to_dict() for k, v in trucks.items()}, "smooth_objective": smooth.to_dict(),
              "change_sign": "change % = 100 (ours - baseline) / baseline, negative = better (less acceleration); "
                             "thesis_change_pct is the thesis' printed improvement with the sign turned"}
    wall = time.perf_counter() - t0
    if own is not None:
        own.done("table 4.3")
        own.finish(f"table_4_3: done in {wall:.1f} s ({len(rows)} rows)")
    return Table43(rows, ordering, designs, params, wall)


def _improvement(pct: "float | None") -> float:
    """A thesis improvement of Table 4.3 that is printed (every configuration but the baseline has one)."""
    assert pct is not None
    return pct


# ---------------------------------------------------------------- expected costs of the units (progress ETA)
#: in reference seconds (one process, the 2-core Intel Xeon reference machine under the shared load they
#: were measured at; see ride_opt.study.costs): only their ratios matter for the ETA of table_4_3
#: one frequency-domain ride evaluation (:func:`ride_opt.analysis.frequency.ride_frequency_domain`), s
FREQ_EVAL_S = 0.003
#: one :func:`ride_opt.analysis.frequency.ride_frequency_domain` (3000 frequencies, band method), s
RIDE_FD_S = 0.06
#: one cell of a frequency-domain grid map (:func:`ride_opt.design.space.grid_map`), s
GRID_CELL_S = 0.0013
#: one IPOPT start of a mount optimisation (per branch), and the set-up of an optimisation, s
IPOPT_START_S = 0.45
MOUNT_SETUP_S = 1.2
#: :func:`ride_opt.design.timedomain.time_domain_ride`: per simulated s of a seed, and per seed, s
TD_SIM_S_PER_S = 0.0055
TD_SEED_S = 0.15


def td_ride_cost(n_seeds: int, duration_s: float) -> float:
    """Expected wall s of :func:`ride_opt.design.timedomain.time_domain_ride`."""
    return n_seeds * (TD_SEED_S + TD_SIM_S_PER_S * duration_s)


def mount_cost(cab: str, n_starts: int = 5, grid: "int | None" = None) -> float:
    """Expected wall s of :func:`ride_opt.design.mounts.optimize_mounts` (the full cab has two branches)."""
    branches = 1 if cab == "rear" else 2
    cells = (grid or 0) ** 2 * branches
    return MOUNT_SETUP_S + branches * n_starts * IPOPT_START_S + cells * GRID_CELL_S + 6 * FREQ_EVAL_S


def table43_units(quick: bool = False, seeds: "Sequence[int] | None" = None, duration_s: "float | None" = None,
                  n_starts: "int | None" = None) -> "list[tuple[str, float]]":
    """The units of :func:`ride_opt.design.table43.table_4_3`: ``[(label, cost)]``."""
    seeds = tuple(seeds) if seeds is not None else ((0,) if quick else (0, 1, 2))
    duration = float(duration_s) if duration_s is not None else (60.0 if quick else 120.0)
    n_starts = int(n_starts) if n_starts is not None else (2 if quick else 5)
    units = [("rear-cab mount optimisation", mount_cost("rear", n_starts)),
             ("full-cab mount optimisation", mount_cost("full", n_starts)),
             ("frame 10.5 Hz variant", 0.05)]
    for road in ROADS:
        for name in CONFIGURATIONS:
            units.append((f"{road} {name}", RIDE_FD_S + FREQ_EVAL_S if road == "smooth_highway"
                          else td_ride_cost(len(seeds), duration)))
    return units


def _progress(progress, quick, seeds, duration, n_starts):
    """The units of :func:`table_4_3` on ``progress``; returns ``(work, own Progress or None)``."""
    from ride_opt.runtime.progress import Progress, StageWork

    own = None
    if progress is True or progress is False:
        own = progress = Progress(enabled=progress)
        own.start("table 4.3")
    return StageWork(progress, table43_units(quick, seeds, duration, n_starts)), own
