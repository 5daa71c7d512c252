"""Study stages on the model itself: modes (Table 4.1), static loads (Table 3.5), beaming (app. C)."""


from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ride_opt.analysis import reference
from ride_opt.analysis.modal import modal_analysis
from ride_opt.analysis.static import static_loads
from ride_opt.models import channels, frame_section
from ride_opt.params import load_truck
from ride_opt.study.common import ref

if TYPE_CHECKING:
    from ride_opt.params import TruckParameters


def modes_stage(truck: TruckParameters) -> dict[str, Any]:
    res = modal_analysis(truck)
    rows = []
    for r in res.comparison():
        rows.append({"mode": r["mode"], "description": r["description"], "dominant_dof": r["dominant_dof"],
                     "frequency": ref(r["frequency_hz"], r["thesis_hz"], "Hz", 1.5),
                     "damping_ratio": ref(r["damping_ratio"], r["thesis_damping"], "-", 10.0)})
    alt = res.comparison("table_a_6")[11]
    return {"table_4_1": rows,
            "seat_mode_vs_table_a_6": ref(alt["frequency_hz"], alt["thesis_hz"], "Hz"),
            "printed_c_cf_mode_2_damping": modal_analysis(truck.replace(c_cf=227000.0)).matched()[1].damping_ratio,
            "all_modes": res.to_dict()["modes"]}


def static_stage(truck: TruckParameters) -> dict[str, Any]:
    s = static_loads(truck)
    ours = list(s.axle_loads_N) + [s.fifth_wheel_N]
    names = ["axle_1", "axle_2", "axle_3", "axle_4", "axle_5", "fifth_wheel"]
    return {"table_3_5": [{"location": n, "load": ref(v, m, "N", 0.05), "trucksim_N": t}
                          for n, v, m, t in zip(names, ours, reference.TABLE_3_5_MATLAB,
                                                reference.TABLE_3_5_TRUCKSIM)],
            "axle_loads_N": list(s.axle_loads_N), "fifth_wheel_N": s.fifth_wheel_N}


def beaming_stage() -> dict[str, Any]:
    nominal = frame_section.frame_beaming()
    plates = frame_section.frame_beaming(frame_section.FrameSection(plate_thickness_mm=50.0))
    rows = []
    for row in channels.standard_channel_study():
        d = row.to_dict()
        name = d.get("designation", "").replace(" ", "")
        rows.append({"designation": d.get("designation"), "beaming": ref(d.get("frequency_hz"),
                     reference.TABLE_C_1_BEAMING_HZ.get(name), "Hz", 1.0), "row": d})
    need = frame_section.plates_for_frequency(10.5).to_dict()
    return {"nominal_c13": ref(nominal.to_dict()["frequency_hz"], 6.89, "Hz", 1.0),
            "plates_50mm_c17": ref(plates.to_dict()["frequency_hz"], 11.93, "Hz", 1.0),
            "table_c_1": rows,
            "plates_for_10_5_hz_mass": ref(need.get("added_mass_kg"), 625.0, "kg"),
            "plates_for_10_5_hz": need}


def load_default_trucks() -> tuple[TruckParameters, TruckParameters]:
    return load_truck("baseline_rear_cab"), load_truck("full_cab")
