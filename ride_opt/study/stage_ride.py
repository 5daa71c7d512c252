"""Study stage: baseline ride (Table 4.2), roads (Fig. 3.2), spectra and strokes (Fig. 4.5-4.7), bump (Fig. 3.4/3.5)."""


from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from ride_opt import plotting
from ride_opt.analysis import reference
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.analysis.simulate import simulate
from ride_opt.analysis.validation_bump import bump_reference, bump_run
from ride_opt.excitation.profiles import generate_profile
from ride_opt.plotting import figures
from ride_opt.study.common import (
    StageWork,
    mean_ci,
    ref,
    rounding_tolerance_pct,
    run_points,
    seed_accounting,
    time_points,
)
from ride_opt.study.costs import ride_units
from ride_opt.units import mph

if TYPE_CHECKING:
    from ride_opt.params import TruckParameters

ROADS = (("smooth_highway", 60.0), ("gravel", 40.0))


def ride_stage(truck: TruckParameters, fig_dir: str | None, seeds: int = 5, duration_s: float = 120.0,
               workers: int | None = None, progress: Any = None, truck_file: str = "baseline_rear_cab") -> dict[str, Any]:
    """Table 4.2 in the frequency and time domains, the seat-height sensitivity and the ride figures.

    ``progress``: a :class:`~ride_opt.runtime.progress.Progress` (this stage's units of
    :func:`ride_opt.study.costs.ride_units`) or None.
    """
    from ride_opt.runtime.executors import default_workers

    work = StageWork(progress, ride_units(seeds, duration_s, workers or default_workers()))
    out: dict[str, Any] = {"frequency_domain": {}, "time_domain": {}, "figures": []}
    for road, speed in ROADS:
        t = reference.TABLE_4_2[road]
        fr = ride_frequency_domain(truck, road, mph(speed))
        w = fr.weighted_rms_g
        out["frequency_domain"][road] = {
            "speed_mph": speed,
            "vertical_g": ref(w["vertical"], t["vertical_g"], "g", rounding_tolerance_pct(t["vertical_g"])),
            "longitudinal_g": ref(w["longitudinal"], t["longitudinal_g"], "g", rounding_tolerance_pct(t["longitudinal_g"])),
            "total_g": ref(w["total"], t["total_g"], "g", rounding_tolerance_pct(t["total_g"])),
            "expected_max_seat_stroke_m": ref(fr.expected_max_seat_stroke_m(duration_s), t["max_seat_stroke_m"], "m",
                                              rounding_tolerance_pct(t["max_seat_stroke_m"])),
            "comfort_class": {"value": fr.comfort_class, "thesis": t["comfort_class"],
                              "match": fr.comfort_class == t["comfort_class"]},
        }
    specs = [{"truck": str(truck_file), "road": road, "speed_mph": speed, "duration_s": duration_s, "seed": s,
              "controller": "passive", "dt": 0.01} for road, speed in ROADS for s in range(seeds)]
    work.done("frequency domain")
    runs = run_points(time_points(specs), workers, work.part("baseline runs"), "baseline runs")
    work.done("baseline runs")
    for road, speed in ROADS:
        t = reference.TABLE_4_2[road]
        group = [r for r in runs if r["road"] == road]
        acct = seed_accounting(group)
        rs = [r for r in group if r["status"] == "ok"]
        if not rs:
            raise RuntimeError(f"every baseline run on {road} failed: {acct['failed'][0]['error']}")
        get = lambda key: [r[key] for r in rs]  # noqa: E731
        # the thesis' method (§3.3: pwelch, 1/3-octave bands, eq. 3.17): weighted_rms_bands_*; the filter values beside
        v, lo, tot = (mean_ci(get(f"weighted_rms_bands_{k}_g")) for k in ("vertical", "longitudinal", "total"))
        filt = {k: mean_ci(get(f"weighted_rms_{k}_g")) for k in ("vertical", "longitudinal", "total")}
        mx, cont = mean_ci(get("max_seat_stroke_m")), get("bump_stop_contacts")
        from ride_opt.comfort import comfort_class
        from ride_opt.units import G

        cls = comfort_class(tot["mean"] * G).label
        out["time_domain"][road] = {
            "speed_mph": speed, "seeds": len(rs), "duration_s": duration_s, **acct,
            "metric": "weighted_rms_bands_g (thesis §3.3, eq. 3.15-3.18)",
            "filtered_g": {k: x["mean"] for k, x in filt.items()},
            "vertical_g": dict(ref(v["mean"], t["vertical_g"], "g", rounding_tolerance_pct(t["vertical_g"], v)), spread=v),
            "longitudinal_g": dict(ref(lo["mean"], t["longitudinal_g"], "g",
                                       rounding_tolerance_pct(t["longitudinal_g"], lo)), spread=lo),
            "total_g": dict(ref(tot["mean"], t["total_g"], "g", rounding_tolerance_pct(t["total_g"], tot)), spread=tot),
            "max_seat_stroke_m": dict(ref(mx["mean"], t["max_seat_stroke_m"], "m",
                                          rounding_tolerance_pct(t["max_seat_stroke_m"], mx)), spread=mx),
            "bump_stop_contacts": {"per_seed": cont, "total": int(sum(cont)),
                                   "thesis": "8 in 30 s (gravel, thesis' own rougher road generator)" if road == "gravel" else 0},
            "comfort_class": {"value": cls, "thesis": t["comfort_class"], "match": cls == t["comfort_class"]},
        }
    # sensitivity of the fore-aft share to the seat height ds above the cab CG (eq. 3.18 channels; ds not in Table A.1)
    out["seat_height_sensitivity"] = [
        {"ds_m": ds, **{k: v for k, v in ride_frequency_domain(truck.replace(ds=ds), "smooth_highway", mph(60))
                        .weighted_rms_g.items()}} for ds in (0.8, 1.0, 1.2, 1.4)]
    if fig_dir:
        out["figures"] = ride_figures(truck, fig_dir, duration_s=min(duration_s, 120.0), progress=work.part("figures"))
    work.done("figures")
    return out


def ride_figures(truck: TruckParameters, fig_dir: str, duration_s: float = 120.0, progress: Any = None) -> list[str]:
    """Fig. 3.2 (road PSDs), 4.5-4.7 (spectra, strokes) and 3.4/3.5 (bump, with its stiffened-model reference).

    ``progress``: a ``to(fraction)`` reporter (a :class:`~ride_opt.runtime.progress.StageWork` part) or None.
    """
    from ride_opt.study.costs import BUMP_REFERENCE_S, BUMP_RUN_S, FIGURE_S, PLAIN_SIM_S_PER_S

    sim_s = 0.1 + PLAIN_SIM_S_PER_S * duration_s
    work = StageWork(progress, [("road PSDs", FIGURE_S), ("simulations", 2 * sim_s), ("spectra", 2 * FIGURE_S),
                                ("strokes", 2 * FIGURE_S), ("bump", BUMP_RUN_S + BUMP_REFERENCE_S + FIGURE_S)])
    paths = []
    profiles = [generate_profile("smooth_highway", duration_s=duration_s, speed_m_s=mph(60), seed=0),
                generate_profile("gravel", duration_s=duration_s, speed_m_s=mph(40), seed=0)]
    paths.append(plotting.plot_road_psd(profiles, [mph(60), mph(40)], os.path.join(fig_dir, "fig3_2_road_psd.png"),
                                        labels=["smooth highway @ 60 mph", "gravel @ 40 mph"]))
    work.done("road PSDs")
    sims = {road: simulate(truck, road, mph(speed), duration_s, seed=0) for road, speed in ROADS}
    work.done("simulations")
    paths.append(figures.third_octave_figure(os.path.join(fig_dir, "fig4_5_seat_rms_smooth_highway.png"),
                                             sims["smooth_highway"].metrics["third_octave"], "baseline, smooth highway 60 mph"))
    paths.append(figures.third_octave_figure(os.path.join(fig_dir, "fig4_6_seat_rms_roads.png"),
                                             [sims[r].metrics["third_octave"] for r, _ in ROADS],
                                             ["smooth highway 60 mph", "gravel 40 mph"]))
    work.done("spectra")
    for road, speed in ROADS:
        paths.append(figures.stroke_figure(os.path.join(fig_dir, f"fig4_7_strokes_{road}.png"), sims[road],
                                           f"{road.replace('_', ' ')} {speed:g} mph"))
    work.done("strokes")
    paths.append(figures.bump_figure(os.path.join(fig_dir, "fig3_4_3_5_bump.png"), bump_run(truck),
                                     reference=bump_reference(truck)))
    work.done("bump")
    return paths
