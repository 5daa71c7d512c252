"""Reference numbers printed in the thesis (J. Roy, Clemson 2015), for comparison and tests.

Only numbers are stored here, each with its table; nothing in the library computes
from them except the calibration targets and the comparison reports.
"""

# Table 4.1 (baseline): (frequency Hz, damping ratio, description, dominant d.o.f. in Table A.7)
TABLE_4_1 = (
    (146.95, 0.015, "Out of phase heave motion of the frames", "z_t"),
    (54.06, 0.008, "Cab pitch about rear mount", "z_c"),
    (13.74, 0.073, "Engine heave", "z_e"),
    (11.92, 0.677, "First trailer axle suspension", "z_4"),
    (11.51, 0.582, "Second trailer axle suspension", "z_5"),
    (9.54, 0.371, "Third tractor axle suspension", "z_3"),
    (8.96, 0.271, "Second tractor axle suspension", "z_2"),
    (8.70, 0.190, "First tractor axle suspension", "z_1"),
    (8.14, 0.008, "Trailer frame beaming", "q_tr"),
    (6.90, 0.054, "Tractor frame beaming", "q_t"),
    (1.84, 0.976, "Cab pitch about front hinge", "z_c"),
    (0.77, 0.700, "Seat heave", "z_s"),
    (1.36, 0.078, "Tractor sprung mass pitch about fifth wheel (engine heave)", "z_e"),
    (1.98, 0.193, "Counter pitch of tractor and trailer frames (tractor frame heave)", "z_t"),
    (1.77, 0.078, "Trailer sprung mass pitch about fifth wheel (trailer frame heave)", "z_tr"),
)

# Table A.6 differs from Table 4.1 only in the seat mode: 0.98 Hz, damping 0.695.
TABLE_A_6_SEAT = (0.98, 0.695)

# Table A.7 eigenvector magnitudes, rows in TABLE_4_1 order, columns in Table 3.1 d.o.f. order
# (z_s, z_c, th_c, z_e, z_t, th_t, q_t, z_tr, th_tr, q_tr, z_1..z_5).  For the 1.36 Hz mode the
# table prints "z_c" twice; the second (magnitude 1) is read as z_e, as the mode title says.
TABLE_A_7_MAGNITUDES = (
    (0, 0.04, 0.03, 0, 1, 0.23, 0.62, 0.2, 0.13, 0.48, 0.02, 0.04, 0.08, 0.02, 0.02),
    (0.02, 1, 0.81, 0.02, 0.31, 0.08, 0.09, 0.03, 0.02, 0.07, 0.03, 0.01, 0.01, 0.01, 0.01),
    (0.02, 0.25, 0.18, 1, 0.31, 0.08, 0.26, 0.02, 0.01, 0.05, 0.13, 0.12, 0.11, 0.03, 0.02),
    (0, 0.02, 0.01, 0.01, 0.05, 0.02, 0.04, 0.06, 0.03, 0.23, 0.01, 0.03, 0.07, 1, 0.76),
    (0, 0, 0, 0, 0, 0, 0, 0.02, 0, 0.04, 0, 0, 0.01, 0.75, 1),
    (0.01, 0.08, 0.04, 0.05, 0.1, 0.03, 0.3, 0.04, 0.02, 0.11, 0.16, 0.11, 1, 0.12, 0.08),
    (0, 0.03, 0.02, 0.06, 0.02, 0.01, 0.09, 0.01, 0.01, 0.05, 0.1, 1, 0.07, 0.04, 0.02),
    (0.01, 0.05, 0.03, 0.05, 0.04, 0.01, 0.11, 0.01, 0, 0.03, 1, 0.08, 0.22, 0.03, 0.02),
    (0.01, 0.1, 0.13, 0.07, 0.28, 0.08, 0.59, 0.11, 0.07, 1, 0.56, 0.26, 0.92, 0.67, 0.36),
    (0.04, 0.24, 0.29, 0.32, 0.13, 0.02, 1, 0.03, 0.01, 0.41, 0.68, 0.26, 0.56, 0.3, 0.14),
    (0.74, 1, 0.88, 0.1, 0.09, 0, 0.04, 0.02, 0.01, 0, 0.02, 0.01, 0.01, 0, 0),
    (1, 0.02, 0.01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0),
    (0.75, 0.88, 0.19, 1, 0.68, 0.21, 0.04, 0.01, 0.01, 0, 0.34, 0.04, 0.03, 0, 0.01),
    (0.6, 0.96, 0.82, 0.38, 1, 0.52, 0.22, 0.85, 0.3, 0.07, 0.08, 0.55, 0.62, 0.4, 0.24),
    (0.13, 0.19, 0.18, 0.04, 0.22, 0.13, 0.04, 1, 0.26, 0.18, 0.03, 0.13, 0.16, 0.54, 0.77),
)

# Table 3.5: static axle loads, N (TruckSim, Matlab) - axles 1..5, then fifth wheel
TABLE_3_5_TRUCKSIM = (57749.0, 68732.0, 60864.0, 81321.0, 65296.0, 90527.0)
TABLE_3_5_MATLAB = (58167.7, 68520.2, 60586.0, 81188.6, 65584.7, 90442.3)

# Table 4.2: baseline ride, weighted RMS in g and max seat stroke in m
TABLE_4_2 = {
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
