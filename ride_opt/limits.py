"""Documented upper (and lower) bounds on every size a user can ask for.

Without bounds a typo -- ``--duration 1e9``, ``--speed-mph 1e-9``, ``--grid 100000``,
``seeds = { count = 100000000 }`` -- allocates terabytes or runs for years before it
fails.  Every command line flag and problem-file entry that sets a size is checked
against these limits before any work starts; the error names the flag or field, the
value and the limit.  The limits are far above what the thesis studies need (shown in
brackets) and keep one evaluation within minutes and megabytes on a laptop.

=========================  =================  =============================================
quantity                   allowed            why / thesis use
=========================  =================  =============================================
speed                      1 .. 100 mph       road PSDs are given per metre; below 1 mph the
                                              profile needs > 10^6 samples per minute [40, 60]
time-domain duration       3 .. 3600 s        2 s start-up transient excluded, then at least
                                              the 1 s running-RMS window of the MTVV (ISO
                                              2631-1 §6.3.3); one hour of driving at 10 ms
                                              is 3.6e5 steps [120 s]
frequency-domain duration  1 .. 86400 s       only sets the window of the expected maximum
                                              stroke and expected bump-stop contacts; it
                                              needs many seat periods (1.3 s) [120 s]
control step dt            0.001 .. 0.02 s    truck simulation (ZOH sub-steps) [0.01 s]
MPC step dt                0.001 .. 0.1 s     [0.01 s]
MPC horizon                1 .. 200 steps     IPOPT/OSQP problem size [10, 50]
closed-loop steps          <= 360 000         duration / dt (one hour at 10 ms), truck and MPC
grid (N x N maps)          2 .. 101           optimize-mounts / design grid [41]
damping time-domain map    <= 250 000 s       grid^2 x seeds x duration of simulated time
                                              (about 10 min of one core) [9^2 x 3 x 60 s]
IPOPT starts               1 .. 50            [5]
seeds (one list)           <= 1000            [20]
sweep points               <= 100 000         after expanding every axis
frame-study frequencies    2 .. 200           [17]
road-sensor look-ahead     (0, 200] m         the sensed profile is stored ahead of the truck
                                              at the sensor's spacing [10 m]
road-sensor noise          0 .. 50 mm         [1 mm]
road-sensor latency        0 .. 1000 ms       [10 ms]
road-sensor rate           10 .. 20000 Hz     readings per second [1000 Hz]
sensor errors              SENSOR_ERRORS      the errors of a road sensor on the truck
                                              (ride_opt.control.preview.sensors): mount,
                                              IMU, odometry, dropouts; one table for the
                                              Python API, problem files and sweep files
input file (TOML)          <= 10 MiB          the shipped problem files are below 10 kB
=========================  =================  =============================================
"""

SPEED_MPH = (1.0, 100.0)
SETTLE_S = 2.0                           # start-up transient excluded from the time-domain metrics
MTVV_WINDOW_S = 1.0                      # running-RMS window of the MTVV (ISO 2631-1 §6.3.3)
TIME_DURATION_S = (SETTLE_S + MTVV_WINDOW_S, 3600.0)
FREQUENCY_DURATION_S = (1.0, 86400.0)
DT_S = (1e-3, 0.02)
MPC_DT_S = (1e-3, 0.1)
MPC_HORIZON = 200
STEPS = 360_000
GRID = 101
DAMPING_SIMULATED_S = 250_000.0
STARTS = 50
SEEDS = 1000
SWEEP_POINTS = 100_000
FRAME_FREQUENCIES = 200
SENSOR_LOOKAHEAD_M = (0.0, 200.0)        # lower bound exclusive
SENSOR_NOISE_MM = (0.0, 50.0)
SENSOR_LATENCY_MS = (0.0, 1000.0)
SENSOR_RATE_HZ = (10.0, 20000.0)
INPUT_FILE_BYTES = 10 * 2**20

#: errors of a road sensor mounted on the truck (ride_opt.control.preview.sensors.SensorErrors field ->
#: (unit, (lo, hi))); the defaults and their sources are in that module.  Closed ranges.
SENSOR_ERRORS = {
    "mount_ahead_m": ("m", (0.0, 3.0)),              # sensor ahead of the front axle (bumper overhang) [1.2 m]
    "mount_height_m": ("m", (0.2, 4.0)),             # above the road: bumper .. cab roof [0.8 m]
    "gyro_noise_dps_rthz": ("deg/s/sqrt(Hz)", (0.0, 1.0)),      # [0.014]
    "gyro_bias_dps": ("deg/s", (-10.0, 10.0)),                  # [1]
    "accel_noise_ug_rthz": ("ug/sqrt(Hz)", (0.0, 10000.0)),     # [175]
    "accel_bias_mg": ("mg", (-200.0, 200.0)),                   # [20]
    "imu_filter_tau_s": ("s", (0.1, 60.0)),          # high-pass time constant of the compensation [3 s]
    "odometry_error_pct": ("%", (-10.0, 10.0)),      # wheel-speed scale error [1 %]
    "dropout_pct": ("%", (0.0, 50.0)),               # randomly missed readings [1 %]
    "burst_rate_hz": ("1/s", (0.0, 10.0)),           # dropout bursts per second [0.2]
    "burst_ms": ("ms", (0.0, 1000.0)),               # mean burst length [50 ms]
}
