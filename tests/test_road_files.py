"""Measured road files (ride_opt.excitation.road_files): CSV and ASAM OpenCRG readers, the ISO 8608 class
estimate, rides on the shipped samples, and the one-line errors of bad road files."""

import json
import math
import struct

import numpy as np
import pytest

from ride_opt.errors import RoadFileError
from ride_opt.excitation.iso8608 import (
    N0_CYCLES_PER_M,
    estimate_iso_class,
    iso_class_of,
    welch_psd,
)
from ride_opt.excitation.profiles import generate_profile
from ride_opt.excitation.road_files import (
    read_road_crg,
    read_road_csv,
    read_road_file,
    resolve_road,
    write_road_crg,
    write_road_csv,
)
from ride_opt.excitation.road_samples import SAMPLES
from ride_opt.params import PROBLEMS_DIR
from tests._cli import run_cli

ROADS = PROBLEMS_DIR / "roads"


def _known_profile(n=400, dx=0.05):
    """Distances 12.5 + i dx and elevations of a few sines (mm to cm), plus a grade."""
    x = 12.5 + dx * np.arange(n)
    z = 0.004 * np.sin(2 * np.pi * x / 7.3) + 0.0011 * np.cos(2 * np.pi * x / 0.91) - 0.02 + 1e-3 * x
    return x, z


# ------------------------------------------------------------------------------------------ round trips


def test_csv_round_trip(tmp_path):
    x, z = _known_profile()
    p = write_road_csv(tmp_path / "r.csv", x, z, elevation_unit="mm", decimals=4)
    xr, zr, cols = read_road_csv(p)
    assert cols == {"distance_m": "m", "elevation_mm": "mm"}
    # written with 6 decimals of m and 4 decimals of mm: half a unit of the last digit
    assert np.max(np.abs(xr - x)) <= 0.5e-6 + 1e-12
    assert np.max(np.abs(zr - z)) <= 0.5e-7 + 1e-12


def test_csv_header_units_and_comments(tmp_path):
    p = tmp_path / "r.csv"
    rows = "\n".join(f"{0.001 * i:.3f},{0.1 * i:.1f}" for i in range(70))
    p.write_text("# measured somewhere\n\ndistance [km], elevation (cm)\n" + rows + "\n")
    x, z, cols = read_road_csv(p)
    assert cols == {"distance [km]": "km", "elevation (cm)": "cm"}
    assert x[1] == pytest.approx(1.0) and z[1] == pytest.approx(1e-3)   # 0.001 km = 1 m; 0.1 cm = 1 mm


@pytest.mark.parametrize("fmt, tol", [("LRFI", 0.5e-7 + 1e-12), ("LDFI", 1e-15)])
def test_crg_round_trip(tmp_path, fmt, tol):
    x, z = _known_profile()
    p = write_road_crg(tmp_path / "r.crg", x, z, fmt=fmt)
    u, zr, cols = read_road_crg(p)
    assert cols["format"] == fmt and cols["channel"] == "long section at v = 0"
    assert np.max(np.abs(u - x)) <= 1e-9
    # LRFI: 10-character fields with 7 decimals of m; LDFI: 14 significant digits of values below 0.1 m
    assert np.max(np.abs(zr - z)) <= tol


MINIMAL_CRG = """\
$CT
hand-written CRG: 3 long sections 1 m apart, slope channel, comments
$
$ROAD_CRG                           ! road parameters
REFERENCE_LINE_START_U   = 10.0
REFERENCE_LINE_END_U     = 12.0
REFERENCE_LINE_INCREMENT = 0.5
REFERENCE_LINE_START_Z   = 100.0
LONG_SECTION_V_RIGHT     = -1.0
LONG_SECTION_V_LEFT      = 1.0
$
$KD_Definition
#:LRFI
* the slope of each step, then the sections right to left
D:reference line slope,m/m
D:long section 1,m
D:long section 2,m          ! on the reference line
D:long section 3,m
$
$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$
**unused** 0.0000000 0.0010000 *missing*
 0.0100000 0.0000000 0.0020000 0.0000000
 0.0200000 0.0000000-0.0030000 0.0000000
 0.0000000 0.0000000 0.0040000 0.0000000
-0.0100000 0.0000000 0.0050000 0.0000000
"""


def test_crg_reader_parses_a_hand_written_minimal_file(tmp_path):
    p = tmp_path / "minimal.crg"
    p.write_text(MINIMAL_CRG, encoding="latin-1")
    u, z, cols = read_road_crg(p)
    assert u.tolist() == [10.0, 10.5, 11.0, 11.5, 12.0]
    # reference-line elevation: 100 m + sum of (slope of the step arriving at the row) x 0.5 m
    z_ref = 100.0 + np.array([0.0, 0.005, 0.015, 0.015, 0.010])
    assert z == pytest.approx(z_ref + [0.001, 0.002, -0.003, 0.004, 0.005], abs=1e-12)
    assert cols["format"] == "LRFI"


def test_crg_explicit_v_interpolates_the_centre_line_and_binary_kdbi(tmp_path):
    head = ("$ROAD_CRG\nREFERENCE_LINE_INCREMENT = 0.25\n$\n$KD_Definition\n#:KDBI\n"
            "D:long section at v = -0.5,m\nD:long section at v = 1.5,m\n$\n" + "$" * 80 + "\n")
    rows = [(0.0, 4.0), (1.0, 5.0), (2.0, 2.0)]
    payload = b"".join(struct.pack(">dd", *r) for r in rows)
    payload += struct.pack(">d", math.nan) * ((-len(payload) // 8) % 10)   # last 80-byte record padded with NaN
    p = tmp_path / "bin.crg"
    p.write_bytes(head.encode("latin-1") + payload)
    u, z, cols = read_road_crg(p)
    assert u.tolist() == [0.0, 0.25, 0.5]
    # v = 0 lies a quarter of the way from v = -0.5 to v = 1.5
    assert z.tolist() == pytest.approx([1.0, 2.0, 2.0])
    assert "interpolated" in cols["channel"]


# ------------------------------------------------------------------------------------------ ISO 8608 class


def test_iso_class_limits_of_table_1():
    assert iso_class_of(16e-6) == "A" and iso_class_of(1e-9) == "A"
    assert iso_class_of(31.9e-6) == "A" and iso_class_of(32.1e-6) == "B"
    assert iso_class_of(256e-6) == "C" and iso_class_of(511e-6) == "C" and iso_class_of(513e-6) == "D"
    assert iso_class_of(262144e-6) == "H" and iso_class_of(1.0) == "H"


def _random_walk_scatter(n_records, n_pts, dx, gd, seed=0):
    """Estimates of Gd(n0) on Gaussian random walks of known Gd: one-sided PSD q dx^2 / (2 sin^2(pi n dx)),
    -> q / (2 pi^2 n^2) for small n dx, so Gd(n0) = q / (2 pi^2 n0^2)."""
    q = gd * 2 * np.pi**2 * N0_CYCLES_PER_M**2
    rng = np.random.default_rng(seed)
    est, last = [], None
    for _ in range(n_records):
        z = np.cumsum(rng.normal(0.0, math.sqrt(q * dx), n_pts))
        last = estimate_iso_class(welch_psd(z, dx), dx)
        est.append(last.gd_n0_m3)
    # the discrete walk's PSD exceeds q/(2 pi^2 n^2) by (pi n dx / sin(pi n dx))^2: its 1/n-weighted mean over the
    # fit band is the expectation of the estimate
    n = np.linspace(*last.band_cycles_per_m, 2000)
    r = (np.pi * n * dx / np.sin(np.pi * n * dx)) ** 2
    expected = gd * float(np.sum(r / n) / np.sum(1 / n))
    return np.array(est), expected


def test_iso_class_estimate_is_unbiased_on_random_walks():
    est, expected = _random_walk_scatter(20, 20000, 0.02, 256e-6)
    sigma = est.std(ddof=1)
    assert abs(est.mean() - expected) <= 3 * sigma / math.sqrt(est.size)


def test_iso_class_estimate_recovers_the_class_of_a_generated_profile():
    # the generator's PSD parameter (iso_D: Gd(n0) = 1024e-6 m^3) against the estimate from its profile; the
    # tolerance is 3 sigma of the estimator's scatter for this record (400 m at 0.02 m), measured on Gaussian
    # random walks of the same length and spacing (the generator's deterministic amplitudes scatter less)
    est, expected = _random_walk_scatter(20, 20000, 0.02, 1024e-6, seed=1)
    rel_sigma = est.std(ddof=1) / expected
    for seed in (0, 1, 2):
        prof = generate_profile("iso_D", length_m=400.0, dx_m=0.02, n_band_cycles_per_m=(0.005, 10.0), seed=seed)
        e = estimate_iso_class(welch_psd(prof.z, prof.dx_m), prof.dx_m)
        assert e.iso_class == "D"
        assert abs(e.gd_n0_m3 / 1024e-6 - 1) <= 3 * rel_sigma, (seed, e.gd_n0_m3, rel_sigma)


# ------------------------------------------------------------------------------------------ shipped samples


def test_shipped_samples_are_the_generators_profiles():
    for s in SAMPLES:
        road = read_road_file(ROADS / s.file)
        prof = s.profile()
        assert road.distance_m.size == prof.x.size
        assert np.max(np.abs(road.distance_m - prof.x)) <= 0.5e-6 + 1e-9
        # CSV: 4 decimals of mm; CRG LRFI: 7 decimals of m
        assert np.max(np.abs(road.elevation_m - prof.z)) <= 0.5e-7 + 1e-12


def _wong_w2_fit(road, band):
    """ISO fit (w = 2, weight 1/n) of Wong's C n^-N over the fit band, in closed form on a fine grid."""
    from ride_opt.excitation.psd import road_psd

    psd = road_psd(road)
    n = np.geomspace(*band, 4000)
    w = np.gradient(n) / n
    return float(np.sum(w * psd.spatial_psd(n) * (n / 0.1) ** 2) / np.sum(w))


def test_ride_cli_on_the_sample_gravel_csv_prints_its_class():
    code, out, err = run_cli(["ride", "--road", ROADS / "sample_gravel.csv", "--speed-mph", 40, "--duration", 10])
    assert code == 0, err
    road = resolve_road(str(ROADS / "sample_gravel.csv"))
    # Wong's gravel (C n^-2.1) fitted with w = 2 over the band: 4.7e-4 m^3, class C (128e-6 to 512e-6)
    fit = _wong_w2_fit("gravel", road.iso.band_cycles_per_m)
    assert iso_class_of(fit) == "C" and road.iso.iso_class == "C"
    assert "ISO 8608 class C" in out
    code, out, err = run_cli(["ride", "--road", "sample_gravel", "--speed-mph", 40, "--duration", 10, "--json"])
    assert code == 0, err
    data = json.loads(out)
    assert data["road_file"]["iso8608"]["iso_class"] == "C"
    assert data["road_file"]["samples"] == 8400
    assert data["parameters"]["road"] == "sample_gravel"


def test_frequency_ride_on_the_sample_highway_crg_uses_its_psd():
    code, out, err = run_cli(["ride", "--road", "sample_highway", "--method", "frequency", "--json"])
    assert code == 0, err
    data = json.loads(out)
    assert data["road_file"]["format"] == "crg:LRFI"
    # smooth highway C n^-2.1 (4.8e-7 m^3): class B (32e-6 to 128e-6) as fitted with w = 2
    fit = _wong_w2_fit("smooth_highway", tuple(data["road_file"]["iso8608"]["band_cycles_per_m"]))
    assert iso_class_of(fit) == "B" == data["road_file"]["iso8608"]["iso_class"]


def test_ride_on_the_sample_csv_equals_the_ride_on_the_generated_profile():
    from ride_opt.analysis.simulate import simulate
    from ride_opt.params import load_truck
    from ride_opt.units import mph

    s = SAMPLES[0]
    gen = s.profile()                      # same recipe and seed as the file
    slope, offset = np.polyfit(gen.x, gen.z, 1)   # the file road drives the truck detrended: so does the reference

    class Reference:
        def elevation(self, x):
            return gen.elevation(x) - offset - slope * np.asarray(x)

        def slope_at(self, x):
            return gen.slope_at(x) - slope

    truck = load_truck("baseline_rear_cab")
    wb = float(truck.axle_positions[-1])
    v, T = mph(s.speed_mph), 12.0
    path = str(ROADS / s.file)
    a = simulate(truck, path, v, T)
    b = simulate(truck, Reference(), v, T, x_front0_m=wb)   # the file road starts with the rear axle on x = 0
    # interpolation error of the road input: the file's cubic spline (slope = its derivative) against the
    # generator's exact sum of cosines, over the axle positions of the run (relative RMS)
    road = resolve_road(path)
    x = wb - np.asarray(truck.axle_positions)[:, None] + v * np.arange(0.0, T, 0.00125)[None, :]
    ref = Reference()
    eps = max(np.sqrt(np.mean((road.elevation(x) - ref.elevation(x)) ** 2) / np.mean(ref.elevation(x) ** 2)),
              np.sqrt(np.mean((road.slope_at(x) - ref.slope_at(x)) ** 2) / np.mean(ref.slope_at(x) ** 2)))
    assert 0 < eps < 0.05
    for k in ("seat_accel", "seat_fore_aft_accel", "seat_stroke"):
        d = a.outputs[k] - b.outputs[k]
        assert np.sqrt(np.mean(d**2) / np.mean(b.outputs[k] ** 2)) <= eps, k
    for k, val in b.metrics["weighted_rms_g"].items():
        assert a.metrics["weighted_rms_g"][k] == pytest.approx(val, rel=eps), k
    assert a.parameters["road_file"]["file"] == path


# ------------------------------------------------------------------------------------------ bad input


def _csv(tmp_path, rows, header="distance_m,elevation_mm", name="bad.csv"):
    p = tmp_path / name
    p.write_text(header + "\n" + "\n".join(rows) + "\n")
    return p


def _good_rows(n=200, dx=0.05):
    return [f"{i * dx:.3f},{math.sin(i / 3.0):.4f}" for i in range(n)]


def _one_line_error(argv, *needles):
    code, out, err = run_cli(argv)
    assert code == 2, (code, out, err)
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for s in needles:
        assert s in err, (s, err)
    return err


def test_bad_csv_non_increasing_distance(tmp_path):
    rows = _good_rows()
    rows[50] = rows[49].split(",")[0] + ",1.0"          # data row 51 is line 52 (the header is line 1)
    p = _csv(tmp_path, rows)
    _one_line_error(["ride", "--road", p], str(p), "line 52", "distances must increase")


def test_bad_csv_gap(tmp_path):
    rows = _good_rows()
    rows = rows[:100] + [f"{float(r.split(',')[0]) + 1.0:.3f},{r.split(',')[1]}" for r in rows[100:]]
    p = _csv(tmp_path, rows)
    _one_line_error(["ride", "--road", p], str(p), "line 102", "a gap")


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_bad_csv_nan(tmp_path, value):
    rows = _good_rows()
    rows[10] = rows[10].split(",")[0] + "," + value
    p = _csv(tmp_path, rows)
    _one_line_error(["ride", "--road", p], str(p), "line 12", "elevation_mm", "not a finite number")


def test_bad_csv_unknown_columns_and_no_header(tmp_path):
    p = _csv(tmp_path, _good_rows(), header="distance_m,roughness_mm")
    _one_line_error(["ride", "--road", p], str(p), "line 1", "unknown column 'roughness_mm'")
    p = _csv(tmp_path, _good_rows(), header="distance_m,elevation_ft", name="ft.csv")
    _one_line_error(["ride", "--road", p], "unit 'ft'")
    p = _csv(tmp_path, _good_rows(), header="distance_m,elevation_mm,speed_m_s", name="three.csv")
    _one_line_error(["ride", "--road", p], "3 columns")
    p = tmp_path / "noheader.csv"
    p.write_text("\n".join(_good_rows()) + "\n")
    _one_line_error(["ride", "--road", p], str(p), "no header row")


def test_bad_spacing_too_coarse_for_the_speed():
    # sample_highway: 0.1 m; at 30 mph (13.4 m/s) the Nyquist rule allows V/160 Hz = 0.084 m
    _one_line_error(["ride", "--road", "sample_highway", "--speed-mph", 30, "--method", "frequency"],
                    "--road sample_highway", "spacing 0.1 m is too coarse", "0.08382 m")
    _one_line_error(["optimize-mounts", "--road", "sample_highway", "--speed-mph", 30], "too coarse")


def test_bad_profile_shorter_than_the_run():
    # 420 m of gravel at 40 mph: at most (420 - 12.665) / 17.88 = 22.8 s
    _one_line_error(["ride", "--road", "sample_gravel", "--speed-mph", 40, "--duration", 30],
                    "--road sample_gravel", "shorter than the run", "at most 22.7")


def _crg(tmp_path, text, name="bad.crg"):
    p = tmp_path / name
    p.write_text(text, encoding="latin-1")
    return p


def test_bad_crg_missing_required_keys(tmp_path):
    good = "\n".join(MINIMAL_CRG.splitlines()[:-5] + [" 0.0000000 0.0000000 0.0010000 0.0000000"] * 80) + "\n"
    p = _crg(tmp_path, good.replace("REFERENCE_LINE_INCREMENT = 0.5\n", ""), "noinc.crg")
    _one_line_error(["ride", "--road", p], str(p), "REFERENCE_LINE_INCREMENT is missing")
    p = _crg(tmp_path, good.replace("$$$$$$$$", "********"), "nodata.crg")
    _one_line_error(["ride", "--road", p], "no $$$$ line")
    p = _crg(tmp_path, good.replace("$ROAD_CRG  ", "$ROAD_XYZ  "), "noroad.crg")
    _one_line_error(["ride", "--road", p], "no $ROAD_CRG block")
    text = good.replace("D:long section 1,m\n", "").replace("D:long section 2,m          ! on the reference line\n",
                                                             "").replace("D:long section 3,m\n", "")
    p = _crg(tmp_path, text, "nosection.crg")
    _one_line_error(["ride", "--road", p], "no 'D:long section' channel")
    p = _crg(tmp_path, good.replace("#:LRFI", "#:XXXX"), "fmt.crg")
    _one_line_error(["ride", "--road", p], "data format #:XXXX")


def test_bad_crg_nan_on_the_centre_line_and_a_truncated_file(tmp_path):
    good = "\n".join(MINIMAL_CRG.splitlines()[:-5] + [" 0.0000000 0.0000000 0.0010000 0.0000000"] * 80) + "\n"
    lines = good.splitlines()
    lines[-7] = " 0.0000000 0.0000000 *missing* 0.0000000"
    p = _crg(tmp_path, "\n".join(lines) + "\n", "nan.crg")
    _one_line_error(["ride", "--road", p], "data row 74", "NaN")
    p = _crg(tmp_path, good.replace("REFERENCE_LINE_END_U     = 12.0", "REFERENCE_LINE_END_U     = 90.0"), "end.crg")
    _one_line_error(["ride", "--road", p], "REFERENCE_LINE_END_U = 90", "truncated")


def test_unknown_road_and_missing_file(tmp_path):
    _one_line_error(["ride", "--road", "cobblestones"], "--road", "cobblestones", "sample_gravel")
    _one_line_error(["ride", "--road", tmp_path / "none.csv"], "road file does not exist")
    with pytest.raises(RoadFileError, match="cases\\[2\\].road .*does not exist"):
        resolve_road(str(tmp_path / "none.crg"), field="cases[2].road")


def test_road_file_in_a_design_problem_relative_to_the_problem_folder(tmp_path):
    from ride_opt.design.problem import parse_design_problem

    x, z = _known_profile(n=20000, dx=0.05)
    write_road_csv(tmp_path / "mine.csv", x, z)
    prob = parse_design_problem({"study": "mounts", "objective": {"road": "mine.csv", "speed_mph": 50.0}},
                                base_dir=tmp_path)
    assert prob.road == str(tmp_path / "mine.csv")
    with pytest.raises(RoadFileError, match="objective.road .*too coarse"):
        parse_design_problem({"study": "mounts", "objective": {"road": "mine.csv", "speed_mph": 10.0}},
                             base_dir=tmp_path)


def test_road_files_in_sweep_axes_and_mpc_problems(tmp_path):
    from ride_opt.bench.mpc_suite import MPCProblem
    from ride_opt.sweep.spec import sweep_from_mapping

    def sweep(road, duration):
        return sweep_from_mapping({"name": "s", "method": "time", "duration_s": duration,
                                   "axes": {"road": [road, "gravel"], "speed_mph": [40.0], "controller": ["passive"]}},
                                  source="s.toml", base_dir=tmp_path)

    spec = sweep("sample_gravel", 10.0)
    assert {p.road for p in spec.points} == {"sample_gravel", "gravel"}
    with pytest.raises(RoadFileError, match=r"axes\.road\[0\] sample_gravel: the profile is 419.9 m long"):
        sweep("sample_gravel", 30.0)
    assert MPCProblem(name="m", road="sample_gravel", speed_mph=40.0, duration_s=20.0).road == "sample_gravel"
    with pytest.raises(RoadFileError, match="road sample_highway: spacing 0.1 m is too coarse"):
        MPCProblem(name="m", road="sample_highway", speed_mph=20.0, duration_s=5.0)
