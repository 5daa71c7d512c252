"""Study stage: design studies of ch. 4 (Table 4.3, mount optimisation, cab damping, frame) via :mod:`ride_opt.design`."""


from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from ride_opt.params import PARAMETER_NAMES

if TYPE_CHECKING:
    from ride_opt.params import TruckParameters

#: tolerance of a Table 4.3 change % against the thesis' printed % improvement
TABLE_4_3_TOLERANCE = ("half a unit of the thesis' printed % (0.5 pp for '14', 0.05 pp for '8.3') + two standard "
                       "errors of our paired per-seed change (gravel: time domain over seeds; smooth highway: exact "
                       "frequency domain, no scatter)")


def overrides_between(base: TruckParameters, other: TruckParameters) -> dict[str, Any]:
    """The parameter changes that turn ``base`` into ``other`` (for picklable run specs)."""
    return {k: getattr(other, k) for k in PARAMETER_NAMES if getattr(other, k) != getattr(base, k)}


def design_stage(fig_dir: str | None, quick: bool = False, progress: Any = None,
                 truck_file: str = "baseline_rear_cab") -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """Table 4.3, the mount optimisations (with grid maps), cab damping and frame studies.

    ``progress``: a :class:`~ride_opt.runtime.progress.Progress` (the units of
    :func:`ride_opt.study.costs.design_units`) or None.
    Returns ``(results, extra_configs)``; ``extra_configs`` holds the FSO1/FSO2 run
    specifications (fuzzy switch with the optimal rear-cab / full-cab mounts, §5.7-5.8)
    for the controller stage.
    """
    from ride_opt.design import damping, frame, mounts
    from ride_opt.design import plots as dp
    from ride_opt.design.table43 import table_4_3
    from ride_opt.params import load_truck
    from ride_opt.study.common import StageWork
    from ride_opt.study.costs import design_units

    work = StageWork(progress, design_units(quick))
    grid = 21 if quick else 41
    out: dict[str, Any] = {"figures": []}
    rear = mounts.optimize_mounts(cab="rear", truck=load_truck(truck_file), grid=grid)
    work.done("rear-cab mounts (map)")
    full = mounts.optimize_mounts(cab="full", grid=grid)
    work.done("full-cab mounts (map)")
    out["rear_cab_mounts"] = rear.to_dict()
    out["full_cab_mounts"] = full.to_dict()
    base_rear, base_full = load_truck(truck_file), load_truck("full_cab")
    extra = {
        "FSO1": {"truck": str(truck_file), "truck_overrides": overrides_between(base_rear, rear.optimum_truck),
                 "controller": "fuzzy"},
        "FSO2": {"truck": "full_cab", "truck_overrides": overrides_between(base_full, full.optimum_truck),
                 "controller": "fuzzy"},
    }
    from ride_opt.study.common import CHANGE_CONVENTION, paired_change, print_rounding_pp, ref, ref_pp

    t43 = table_4_3(quick=quick, progress=work.part("Table 4.3"))
    work.done("Table 4.3")
    out["table_4_3"] = t43.to_dict()
    out["table_4_3"]["change_convention"] = CHANGE_CONVENTION
    out["table_4_3"]["tolerance_rule"] = TABLE_4_3_TOLERANCE
    rows = out["table_4_3"]["rows"]
    for row in rows:
        th = row.get("thesis_change_pct")
        se, n = 0.0, 1
        base = next(r for r in rows if r["road"] == row["road"] and r["configuration"] == "baseline")
        if row.get("total_g_per_seed") and base.get("total_g_per_seed") and len(row["total_g_per_seed"]) > 1:
            n = len(row["total_g_per_seed"])
            se = paired_change(dict(zip(range(n), base["total_g_per_seed"])),
                               dict(zip(range(n), row["total_g_per_seed"])))["se_pp"]
        row["total"] = ref(row["total_g"], row.get("thesis_total_g"), "g")
        row["change"] = ref_pp(row.get("change_pct"), th, None if th is None else print_rounding_pp(th) + 2.0 * se,
                               scatter_pp=se * n ** 0.5 if n > 1 else None, seeds=n)
    dam_smooth = damping.damping_study(road="smooth_highway", n=9 if quick else 15)
    out["cab_damping_smooth"] = dam_smooth.to_dict()
    work.done("cab damping, smooth highway")
    if not quick:
        dam_gravel = damping.damping_study(road="gravel", n=9, seeds=(0, 1, 2), duration_s=60.0,
                                           progress=work.part("cab damping, gravel"))
        out["cab_damping_gravel"] = dam_gravel.to_dict()
        work.done("cab damping, gravel")
    out["full_cab_vs_baseline"] = damping.full_cab_comparison()
    work.done("full cab vs baseline")
    from ride_opt.study.sensitivity import design_report

    # the blamed parameters of every design miss over their plausible ranges (frequency domain)
    out["thesis_sensitivity"] = design_report()
    work.done("thesis sensitivity")
    fr = frame.frame_study()
    out["frame_study"] = fr.to_dict()
    work.done("frame study")
    if fig_dir:
        p = lambda name: os.path.join(fig_dir, name)  # noqa: E731
        figs = [dp.plot_mount_map(rear, p("fig4_19_4_20_mount_map_rear_cab.png")),
                dp.plot_mount_before_after(rear, p("fig4_22_rear_cab_before_after.png")),
                dp.plot_mount_map(full, p("fig4_23_4_24_mount_map_full_cab.png")),
                dp.plot_mount_before_after(full, p("fig4_26_full_cab_before_after.png")),
                dp.plot_damping_map(dam_smooth, p("fig4_15_cab_damping_smooth_highway.png")),
                dp.plot_frame_study(fr, p("fig4_13_4_14_frame_beaming_smooth_highway.png"), road="smooth_highway"),
                dp.plot_frame_study(fr, p("fig4_14_frame_beaming_gravel.png"), road="gravel")]
        if not quick:
            figs.append(dp.plot_damping_map(dam_gravel, p("fig4_16_cab_damping_gravel.png")))
        figs.append(_plate_curve_figure(p("fig4_11_4_12_plates_and_channels.png")))
        out["figures"] = figs
    work.done("figures")
    return out, extra


def _plate_curve_figure(path):
    """Fig. 4.11 (plate thickness vs beaming frequency and mass) and Fig. 4.12 (standard channels)."""
    from ride_opt.models import channels
    from ride_opt.models import frame_section as fs
    from ride_opt.plotting.style import save_figure, subplots

    curve = [r.to_dict() for r in fs.plate_curve(tuple(range(0, 51, 2)))]
    rows = [r.to_dict() for r in channels.standard_channel_study()]
    fig, axes = subplots(1, 2, figsize=(12, 4.6))
    ax = axes[0]
    ax.plot([c["plate_thickness_mm"] for c in curve], [c["frequency_hz"] for c in curve], "o-")
    ax.set_xlabel("plate thickness, mm")
    ax.set_ylabel("tractor frame beaming frequency, Hz")
    top = ax.twiny()
    top.set_xlim(ax.get_xlim())
    ticks = [0, 10, 20, 30, 40, 50]
    masses = {round(c["plate_thickness_mm"]): c["added_mass_kg"] for c in curve}
    top.set_xticks(ticks)
    top.set_xticklabels([f"{masses.get(t, 0):.0f}" for t in ticks])
    top.set_xlabel("added plate mass, kg")
    ax.axhline(10.5, color="r", ls="--", lw=1, label="+50 % (10.5 Hz)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    ax.set_title("Fig. 4.11: plates on the flanges (eq. C.14-C.17)")
    ax = axes[1]
    ax.plot([r["mass_per_length_kg_per_m"] for r in rows], [r["frequency_hz"] for r in rows], "s")
    for r in rows:
        ax.annotate(r["designation"], (r["mass_per_length_kg_per_m"], r["frequency_hz"]), fontsize=8,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("mass per unit length of the 2 channels, kg/m")
    ax.set_ylabel("beaming frequency, Hz")
    ax.grid(True, alpha=0.3)
    ax.set_title("Fig. 4.12: standard C-channels (Table C.1)")
    return save_figure(fig, path)
