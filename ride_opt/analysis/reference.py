"""Reference numbers printed in the thesis (J. Roy, Clemson 2015), for comparison and tests.

Only numbers are stored here, each with its table; nothing in the library computes
from them except the comparison reports.  The calibration targets (Table 4.1, A.7, 3.5) live
in ``problems/targets/thesis_baseline.toml`` and are re-exported here under their table names.
"""

from typing import Any

from ride_opt.analysis.targets import DEFAULT_TARGETS, load_targets

# Table 4.1 (baseline) with the Table A.7 mode-shape magnitudes and Table 3.5, read from the default
# targets file problems/targets/thesis_baseline.toml (the calibration and the mode match use that file,
# or another one the user passes: ride_opt.analysis.targets).
_BASELINE = load_targets(DEFAULT_TARGETS)

#: Table 4.1: (frequency Hz, damping ratio, description, dominant d.o.f. in Table A.7)
TABLE_4_1 = tuple((m.frequency_hz, m.damping_ratio, m.description, m.dominant_dof) for m in _BASELINE.modes)

# Table A.6 differs from Table 4.1 only in the seat mode: 0.98 Hz, damping 0.695.
TABLE_A_6_SEAT = (0.98, 0.695)

#: Table A.7 eigenvector magnitudes, rows in TABLE_4_1 order, columns in Table 3.1 d.o.f. order
#: (z_s, z_c, th_c, z_e, z_t, th_t, q_t, z_tr, th_tr, q_tr, z_1..z_5)
TABLE_A_7_MAGNITUDES = tuple(m.shape for m in _BASELINE.modes)

#: Table 3.5: static axle loads, N (TruckSim, Matlab) - axles 1..5, then fifth wheel
TABLE_3_5_TRUCKSIM = _BASELINE.loads("trucksim_N")
TABLE_3_5_MATLAB = _BASELINE.loads("matlab_N")

# Table 4.2: baseline ride, weighted RMS in g and max seat stroke in m
TABLE_4_2: dict[str, dict[str, Any]] = {   # per road: numbers and the comfort class (a str)
    "smooth_highway": {"speed_mph": 60.0, "vertical_g": 0.031, "longitudinal_g": 0.042, "total_g": 0.052,
                       "max_seat_stroke_m": 0.035, "comfort_class": "fairly uncomfortable"},
    "gravel": {"speed_mph": 40.0, "vertical_g": 0.074, "longitudinal_g": 0.099, "total_g": 0.12,
               "max_seat_stroke_m": 0.079, "comfort_class": "uncomfortable"},
}

# Table 4.3: total weighted RMS in g and % improvement against the baseline
TABLE_4_3 = {
    "smooth_highway": (
        ("baseline", 0.052, None), ("frame_10_5_hz", 0.045, 14.0), ("rear_cab_optimal_mounts", 0.040, 24.0),
        ("full_cab", 0.043, 18.0), ("full_cab_optimal_mounts", 0.036, 31.0)),
    "gravel": (
        ("baseline", 0.12, None), ("frame_10_5_hz", 0.11, 8.3), ("rear_cab_optimal_mounts", 0.095, 21.0),
        ("full_cab", 0.10, 17.0), ("full_cab_optimal_mounts", 0.087, 28.0)),
}

# Table 5.2: RLS estimates (simulation value, estimate)
TABLE_5_2 = {"mass_kg": (106.9, 106.3), "stiffness_N_per_m": (2500.0, 2456.0)}

# Table 5.4: weighted vertical RMS (g), % improvement, max stroke (m), time to simulate 120 s (s)
TABLE_5_4 = {
    "smooth_highway": {"passive": (0.031, None, 0.034, 13.0), "skyhook": (0.016, 48.0, 0.05, 15.0),
                       "nmpc": (0.019, 39.0, 0.056, 400.0), "weighted_nmpc": (0.018, 42.0, 0.056, 400.0)},
    "gravel": {"passive": (0.074, None, 0.079, 13.0), "skyhook": (0.084, -18.0, 0.093, 15.0),
               "nmpc": (0.074, 0.03, 0.079, 552.0), "weighted_nmpc": (0.068, 8.0, 0.078, 552.0)},
}

# Table 5.5: weighted total RMS (g), % improvement, ISO class
TABLE_5_5 = {
    "smooth_highway": {"passive": (0.052, None, "fairly uncomfortable"),
                       "fuzzy": (0.045, 14.0, "a little uncomfortable"),
                       "weighted_nmpc": (0.046, 12.0, "a little uncomfortable"),
                       "quadrant": (0.046, 12.0, "a little uncomfortable"),
                       "FSO1": (0.031, 40.0, "not uncomfortable"),
                       "FSO2": (0.028, 46.0, "not uncomfortable")},
    "gravel": {"passive": (0.12, None, "uncomfortable"),
               "fuzzy": (0.11, 8.3, "uncomfortable"),
               "weighted_nmpc": (0.12, 3.2, "uncomfortable"),
               "quadrant": (0.53, -341.0, "extremely uncomfortable"),
               "FSO1": (0.079, 34.0, "fairly uncomfortable"),
               "FSO2": (0.071, 40.0, "fairly uncomfortable")},
}

# §5.6 text: weighted vertical RMS improvements against passive (%)
SECTION_5_6_VERTICAL = {
    "smooth_highway": {"skyhook": 45.0, "fuzzy": 45.0, "quadrant": 42.0},
    "gravel": {"skyhook": -14.0, "fuzzy": 36.0},
}

# Table C.1 beaming column (Hz)
TABLE_C_1_BEAMING_HZ = {"C15x50": 13.63, "C15x40": 13.02, "C15x33.9": 12.58, "C12x30": 9.12, "C12x25": 8.73,
                        "C12x20.7": 8.37, "C10x30": 7.27, "C10x25": 6.95, "C10x20": 6.56, "C10x15.3": 6.16}
