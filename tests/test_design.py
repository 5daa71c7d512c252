"""Design optimisation (issue 6): objective, gradients, eq. 4.4-4.7, IPOPT vs grid, thesis targets."""

import json

import casadi as ca
import numpy as np
import pytest
import scipy.optimize
from _tolerances import band_method_bound, evaluation_noise, print_half_unit, richardson_derivative

from ride_opt import comfort
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.analysis.modal import modal_analysis
from ride_opt.design.mounts import (
    beaming_nodes,
    full_cab_rates,
    full_cab_space,
    mounts_truck,
    optimize_mounts,
    rear_cab_space,
)
from ride_opt.design.objective import DESIGN_FREQUENCIES_HZ, SpectralObjective
from ride_opt.models.truck import parameter_vector
from ride_opt.params import index_of
from ride_opt.units import G, mph


@pytest.fixture(scope="module")
def base(truck):
    return truck  # tests/conftest.py


@pytest.fixture(scope="module")
def full(full_truck):
    return full_truck


@pytest.fixture(scope="module")
def smooth():
    return SpectralObjective("smooth_highway")


@pytest.fixture(scope="module")
def rear_study():
    return optimize_mounts("rear", grid=21)  # 21x21: 0.19 m spacing; 0.15 % from the optimum (41x41: 0.10 %)


@pytest.fixture(scope="module")
def full_study():
    return optimize_mounts("full", n_starts=3)


# ------------------------------------------------------------------ objective
@pytest.mark.parametrize("road,speed", [("smooth_highway", 60.0), ("gravel", 40.0)])
def test_objective_matches_ride_frequency_domain(base, road, speed):
    v = SpectralObjective(road, mph(speed)).evaluate(base)
    # 1. the same integral on the same grid through the analysis path (road_transfer +
    #    trapezoid): round-off only (sums of 800 terms: 1e-12 relative)
    same = ride_frequency_domain(base, road, mph(speed), f_hz=DESIGN_FREQUENCIES_HZ,
                                 weighting_method="continuous").weighted_rms_g
    for ch in ("vertical", "longitudinal", "total"):
        assert getattr(v, ch + "_g") == pytest.approx(same[ch], rel=1e-12)
    # 2. against the dense default grid (3000 points, 0.08-100 Hz): the design grid misses the
    #    weighted mean square outside 0.2-40 Hz (computed here from the dense PSD; a relative
    #    mean-square loss e changes the RMS by e/2) and has the trapezoid error of its own grid,
    #    estimated by Richardson from the same range at half the points (error ~ h^2, so the
    #    800-point error is |I800 - I400| / 3)
    dense = ride_frequency_domain(base, road, mph(speed), weighting_method="continuous")
    half = ride_frequency_domain(base, road, mph(speed), f_hz=np.geomspace(0.2, 40.0, 400),
                                 weighting_method="continuous").weighted_rms_g
    f = dense.f_hz
    inside = (f >= DESIGN_FREQUENCIES_HZ[0]) & (f <= DESIGN_FREQUENCIES_HZ[-1])
    for ch, S, w in (("vertical", dense.psd_vertical, "Wk"), ("longitudinal", dense.psd_longitudinal, "Wd")):
        w2s = comfort.weighting_gain(w, f) ** 2 * S
        outside = 1.0 - np.trapezoid(w2s[inside], f[inside]) / np.trapezoid(w2s, f)
        quad = abs(same[ch] ** 2 - half[ch] ** 2) / 3 / same[ch] ** 2
        tol = outside / 2 + quad / 2
        assert abs(getattr(v, ch + "_g") / dense.weighted_rms_g[ch] - 1.0) <= tol, (ch, outside, quad)


@pytest.mark.parametrize("road,speed", [("smooth_highway", 60.0), ("gravel", 40.0)])
def test_band_method_within_its_weighting_bound(base, road, speed):
    # eq. 3.17 weights each band's mean square MS_b with W(f_c)^2 instead of W(f)^2 across the
    # band, so |sum_b W(f_c)^2 MS_b - int W^2 S| <= sum_b MS_b max_band |W(f)^2 - W(f_c)^2|
    # + the weighted mean square outside the bands (a bound, computed here from the bands)
    bands = ride_frequency_domain(base, road, mph(speed))
    dense = ride_frequency_domain(base, road, mph(speed), weighting_method="continuous")
    for ch, spec, S, w in (("vertical", bands.bands_vertical, dense.psd_vertical, "Wk"),
                           ("longitudinal", bands.bands_longitudinal, dense.psd_longitudinal, "Wd")):
        bound = band_method_bound(spec, dense.f_hz, S, w)
        ms_band = (bands.weighted_rms_g[ch] * G) ** 2
        ms_cont = (dense.weighted_rms_g[ch] * G) ** 2
        assert abs(ms_band - ms_cont) <= bound, (ch, ms_band, ms_cont, bound)


@pytest.mark.parametrize("name", ["u", "i", "q", "r", "k_cr", "c_cr", "ds", "EI_t", "c_s", "m_t"])
def test_adjoint_gradient_matches_finite_differences(base, smooth, name):
    p = parameter_vector(base)
    _, g = smooth.mean_squares_and_gradient(p)
    j = index_of(name)
    e = np.eye(p.size)[j]
    scale = max(abs(p[j]), 1.0)
    h = 1e-3 * scale

    def fun(d):
        return smooth.mean_squares(p + d * e)

    # 4th-order central difference D4(h): error = truncation (Richardson estimate |D4(h) - D4(h/2)|,
    # 3x) + round-off of the 4 evaluations (1.5 delta / h for evaluation noise delta, measured here
    # as the scatter about a straight line over steps of 1e-9; 5 delta / h ~ 3 sigma)
    fd, err = richardson_derivative(fun, h)
    noise = evaluation_noise(fun, 1e-9 * scale)
    assert np.all(np.abs(g[:, j] - fd) <= 3 * err + 5 * noise / h), (g[:, j], fd, err, noise)


def test_casadi_callback_jacobian_is_the_adjoint(base, smooth):
    p = parameter_vector(base)
    F = smooth.casadi_function()
    x = ca.MX.sym("x", p.size)
    J = ca.Function("J", [x], [ca.jacobian(F(x), x)])
    _, g = smooth.mean_squares_and_gradient(p)
    # the callback wraps the same evaluation: only round-off in passing arrays (1e-12)
    np.testing.assert_allclose(np.array(J(p)), g, rtol=1e-12, atol=0)
    np.testing.assert_allclose(np.array(F(p)).ravel(), smooth.mean_squares(p), rtol=1e-12)


def test_design_space_gradient_chain_rule(base, smooth):
    sp = rear_cab_space(base)
    z = ca.MX.sym("z", 2)
    ms = smooth.casadi_function()(sp.p_of_z(z))
    f = ca.Function("f", [z], [ca.sqrt(ms[0] + ms[1]), ca.gradient(ca.sqrt(ms[0] + ms[1]), z)])
    z0 = np.array([1.6, -1.5])
    _, grad = f(z0)
    for k, e in enumerate(np.eye(2)):
        def fun(d):
            return float(f(z0 + d * e)[0])

        # 4th-order difference, h = 1 mm: Richardson truncation estimate (3x) + round-off
        # (as in test_adjoint_gradient_matches_finite_differences)
        fd, err = richardson_derivative(fun, 1e-3)
        noise = evaluation_noise(fun, 1e-9)[0]
        assert abs(float(grad[k]) - fd) <= 3 * err + 5 * noise / 1e-3, (k, float(grad[k]), fd, err, noise)


# ------------------------------------------------------------------ eq. 4.4-4.7
def _hinge_pitch_hz(t):
    """Rigid cab pitching about a fixed front hinge (1 d.o.f.): sqrt(k_cr (q + r)^2 / (I_c + m_c q^2)) / 2 pi."""
    return np.sqrt(t.k_cr * (t.q + t.r) ** 2 / (t.I_c + t.m_c * t.q**2)) / (2 * np.pi)


def _cab_mode_hz(t):
    return modal_analysis(t).matched()[10].frequency_hz


POINTS = [(1.53, -2.9), (1.0, -1.5), (2.5, -0.5), (3.0, -2.9)]


def test_eq_4_4_keeps_hinge_pitch_stiffness_and_documents_cab_mode(base):
    nominal = _cab_mode_hz(base)
    assert nominal == pytest.approx(1.84, abs=print_half_unit("1.84"))   # Table 4.1 mode 11, printed 1.84 Hz
    f1_nom = _hinge_pitch_hz(base)
    # the 1-d.o.f. hinge model ignores the cab's coupling with the frame and sprung-mass modes at
    # 1.36-1.98 Hz (Table 4.1); at the nominal mounts that coupling moves the cab mode by
    # |f_15dof / f_1dof - 1| (6.4 %, computed here).  Ratios to the nominal cancel most of it; the
    # full nominal coupling shift is the tolerance of the ratio predicted by the 1-d.o.f. model.
    coupling = abs(nominal / f1_nom - 1.0)
    for z in POINTS:
        t = mounts_truck(base, *z)
        # eq. 4.4-4.5 exactly (round-off)
        assert t.k_cr * (t.q + t.r) ** 2 == pytest.approx(base.k_cr * (base.q + base.r) ** 2, rel=1e-12)
        assert t.c_cr * (t.q + t.r) ** 2 == pytest.approx(base.c_cr * (base.q + base.r) ** 2, rel=1e-12)
        assert t.u - t.q == pytest.approx(base.u - base.q) and t.r - t.i == pytest.approx(base.r - base.i)
        # eq. 4.4 keeps the stiffness about the hinge, not the inertia I_c + m_c q^2, so the
        # hinge-pitch frequency scales as sqrt(J0 / J): closed form, round-off
        j0, j = base.I_c + base.m_c * base.q**2, t.I_c + t.m_c * t.q**2
        assert _hinge_pitch_hz(t) == pytest.approx(f1_nom * np.sqrt(j0 / j), rel=1e-12)
        assert _cab_mode_hz(t) / nominal == pytest.approx(np.sqrt(j0 / j), rel=coupling)
        # the inertia-corrected rule keeps the 1-d.o.f. frequency exactly, the 15-d.o.f. one to the coupling
        ti = mounts_truck(base, *z, rates="eq_4_4_inertia")
        assert _hinge_pitch_hz(ti) == pytest.approx(f1_nom, rel=1e-12)
        assert _cab_mode_hz(ti) == pytest.approx(nominal, rel=coupling)


@pytest.mark.xfail(strict=True, reason="thesis §4.4.1: eq. 4.4-4.5 keep the cab mode 'close to the baseline cab mode "
                   "frequency of 1.8 Hz' (printed 1.8: +-0.05 Hz); ours 1.99 Hz at our optimum (front mount "
                   "1.55 m, rear -2.90 m): eq. 4.4 keeps the pitch stiffness about the hinge but the inertia "
                   "about it, I_c + m_c q^2, falls as the hinge moves back (1-d.o.f. closed form: 1.93 Hz). "
                   "Sensitivity (tests/test_thesis_sensitivity.py::test_cab_mode_sensitivity): ds 0.5-1.5 m gives "
                   "1.94-2.13 Hz; the rear spring that gives 1.80 Hz at the optimum (0.83x Table A.5) puts the "
                   "nominal cab mode at 1.67 Hz, off Table 4.1's 1.84: '1.8 Hz' is eq. 4.4's intent, not its result")
def test_eq_4_4_keeps_cab_mode_at_1_8_hz_at_the_optimum(base, rear_study):
    o = rear_study.optimum
    f = _cab_mode_hz(mounts_truck(base, o["front_mount_m"], o["rear_mount_m"]))
    assert f == pytest.approx(1.8, abs=print_half_unit("1.8")), f


def test_eq_4_6_4_7_solution_and_negative_exclusion(full):
    q, r = 0.9, 1.8
    kf, kr = full_cab_rates(q, r, full.q, full.r, full.k_cf, full.k_cr)
    assert kf + kr == pytest.approx(full.k_cf + full.k_cr)                                # eq. 4.6
    assert q**2 * kf + r**2 * kr == pytest.approx(full.q**2 * full.k_cf + full.r**2 * full.k_cr)  # eq. 4.7
    assert kf > 0 and kr > 0
    # both levers beyond rho = sqrt(Q0/K0) = 1.286 m: one rate negative -> infeasible in both branches
    kf, kr = full_cab_rates(1.6, 1.9, full.q, full.r, full.k_cf, full.k_cr)
    assert min(kf, kr) < 0
    off_f, off_r = full.u - full.q, full.r - full.i
    z_bad = np.array([1.6 + off_f, -(1.9 - off_r)])
    for branch in ("q<r", "q>r"):
        assert not full_cab_space(full, branch=branch).feasible(z_bad)
    z_ok = np.array([0.9 + off_f, -(1.8 - off_r)])
    assert full_cab_space(full, branch="q<r").feasible(z_ok)


# ------------------------------------------------------------------ optimisation vs grid, targets
def test_rear_cab_ipopt_matches_best_grid_point(rear_study, base, smooth):
    d = rear_study.to_dict()
    check, grid = d["grid_check"], d["grid"]
    assert check["within_spacing"]
    # IPOPT's local optimum (KKT tolerance 1e-8) is no worse than any grid point, to round-off
    assert rear_study.optimum["total_g"] <= check["grid_best"]["total_g"] * (1 + 1e-9)
    assert all(s["success"] for s in d["optimisation"]["starts"])
    # how much worse the best grid point may be: a grid point lies within half a spacing of the
    # optimum per coordinate (exactly on it for a coordinate at a bound, since the grid contains
    # the bounds), so f_grid - f* <= sum |g_i| e_i + 1/2 sum |H_ij| e_i e_j, g and H by central
    # differences (h = 2 cm) at the optimum
    zs = np.array([rear_study.optimum["front_mount_m"], rear_study.optimum["rear_mount_m"]])
    lo = np.array([grid["x"][0], grid["y"][0]])
    hi = np.array([grid["x"][-1], grid["y"][-1]])
    at_bound = (np.abs(zs - lo) < 1e-6) | (np.abs(zs - hi) < 1e-6)
    e = np.where(at_bound, np.minimum(np.abs(zs - lo), np.abs(zs - hi)), np.array(grid["spacing"]) / 2)

    def F(z):
        return smooth.evaluate(mounts_truck(base, *z)).total_g

    h, E = 0.02, np.eye(2)
    g = np.array([(F(zs + h * u) - F(zs - h * u)) / (2 * h) for u in E])
    H = np.array([[(F(zs + h * E[i] + h * E[j]) - F(zs + h * E[i] - h * E[j]) - F(zs - h * E[i] + h * E[j])
                    + F(zs - h * E[i] - h * E[j])) / (4 * h * h) for j in range(2)] for i in range(2)])
    bound_pct = 100 * (np.abs(g) @ e + 0.5 * e @ np.abs(H) @ e) / rear_study.optimum["total_g"]
    assert -check["objective_diff_pct"] <= bound_pct, (check["objective_diff_pct"], bound_pct)


def test_rear_cab_targets(rear_study, base):
    nodes = beaming_nodes(base)
    # independent closed form: the first flexible mode of a beam pinned at the fifth wheel and free
    # at the front end, written from the pin (xi = distance from the pin, l = pin to free end):
    # X = sin(b xi) + sin(b l) / sinh(b l) sinh(b xi), with tan(b l) = tanh(b l); its node ahead of
    # the pin is at xi = 0.736 l.  Tolerance: the root finders' xtol (1e-12 m) and round-off.
    bl = scipy.optimize.brentq(lambda x: np.tan(x) - np.tanh(x), 3.5, 4.5, xtol=1e-14)
    lp = base.x_fifth_wheel
    ratio = np.sin(bl) / np.sinh(bl)
    xi = scipy.optimize.brentq(lambda s: np.sin(bl * s / lp) + ratio * np.sinh(bl * s / lp), 0.5 * lp, 0.95 * lp,
                               xtol=1e-13)
    pin = base.x_cg_tractor - lp                     # the fifth wheel, m from the tractor CG (-j)
    assert pin == pytest.approx(-base.j, abs=1e-12)
    assert nodes[0] == pytest.approx(pin + xi, abs=1e-9) and nodes[-1] == pytest.approx(pin, abs=1e-9)
    # §4.4.1: "the optimum locations are on the 'inside' of the frame nodal points"
    assert rear_study.optimum["front_mount_m"] < nodes[0]
    assert rear_study.optimum["rear_mount_m"] >= nodes[-1] - 1e-6      # at the fifth-wheel bound
    chg = rear_study.change_pct
    # the direction is the thesis' claim (§4.4.1: both channels reduced by the optimal mounts)
    assert chg["total"] < 0 and chg["longitudinal"] < 0


# The smooth-highway objective is exact (frequency domain, no seed scatter): the only tolerance a
# comparison of a change % with the thesis' printed integer % can claim is its print rounding.
PRINT_ROUNDING_PP = 0.5


@pytest.mark.xfail(strict=True, reason="thesis Fig. 4.21: total -24 %, longitudinal -39 % (+-0.5 pp print rounding); ours "
                   "-9.7 % and -21.0 %. Not the blamed parameters (tests/test_thesis_sensitivity.py::"
                   "test_rear_cab_change_sensitivity): ds 0.5-1.5 m gives -4.0..-14.3 % / -19.9..-23.5 %, the rear "
                   "spring 0.5-2x -8.3..-11.1 % / -19.6..-22.4 %, the hinge damping 2270-227000 N s/m and the "
                   "thesis' band method on its 0.125 Hz line road < 0.5 pp. Cause: 80 % of our baseline total's "
                   "weighted mean square (67 % of the longitudinal) lies in 0.2-3 Hz, which the mounts cut by only "
                   "9 % (23 %) while they cut 5-10 Hz by 57 % (68 %); with everything above 3 Hz removed ours "
                   "would gain 10.6 % / 18.2 %: with 0.2-3 Hz kept, the thesis' baseline must carry >= 42 % / 63 % "
                   "above 3 Hz (its Fig. 4.22 gain is 'near 7 Hz')")
def test_rear_cab_change_matches_thesis(rear_study):
    chg = rear_study.change_pct
    assert abs(chg["total"] - (-24.0)) <= PRINT_ROUNDING_PP, chg
    assert abs(chg["longitudinal"] - (-39.0)) <= PRINT_ROUNDING_PP, chg


def test_full_cab_targets(full_study, base, smooth):
    chg = full_study.change_pct
    assert chg["total"] < 0 and chg["longitudinal"] < 0          # §4.4.2: the optimal mounts reduce both
    b = smooth.evaluate(base)
    assert full_study.optimum["total_g"] < b.total_g and full_study.optimum["longitudinal_g"] < b.longitudinal_g
    o = full_study.optimum_truck
    assert o.k_cf > 0 and o.k_cr > 0 and o.c_cf > 0 and o.c_cr > 0


@pytest.mark.xfail(strict=True, reason="thesis §4.4.2: -17 % / -32 % against the nominal full cab and -31 % / "
                   "-48 % against the baseline (+-0.5 pp); ours -9.2 % / -23.9 % and -22.8 % / -46.0 %. The "
                   "full-cab rates are published (Table A.5, designed values): scaled 0.5-2x together the gain "
                   "against the nominal full cab stays 8.5-9.2 % / 23.9-29.6 %; ds 0.5-1.5 m and the thesis' band "
                   "method reproduce neither pair (tests/test_thesis_sensitivity.py::"
                   "test_full_cab_change_sensitivity); as for the rear cab, the gain is capped by our 0.2-3 Hz share "
                   "(test_rear_cab_change_sensitivity)")
def test_full_cab_change_matches_thesis(full_study, base, smooth):
    chg = full_study.change_pct
    b = smooth.evaluate(base)
    tot = 100 * (full_study.optimum["total_g"] / b.total_g - 1)
    lon = 100 * (full_study.optimum["longitudinal_g"] / b.longitudinal_g - 1)
    assert abs(chg["total"] - (-17.0)) <= PRINT_ROUNDING_PP, chg
    assert abs(chg["longitudinal"] - (-32.0)) <= PRINT_ROUNDING_PP, chg
    assert abs(tot - (-31.0)) <= PRINT_ROUNDING_PP, tot
    assert abs(lon - (-48.0)) <= PRINT_ROUNDING_PP, lon


def test_full_cab_against_baseline_fig_4_18_direction(base, full, smooth):
    b, f = smooth.evaluate(base), smooth.evaluate(full)
    assert f.total_g < b.total_g and f.longitudinal_g < b.longitudinal_g   # Fig. 4.18: the full cab rides better


@pytest.mark.xfail(strict=True, reason="Fig. 4.18: full cab -18 % total, -26 % longitudinal against the baseline "
                   "(+-0.5 pp); ours -15.0 % and -29.0 %. The longitudinal change does not depend on ds (it cancels "
                   "from the ratio); ds and the Table A.5 full-cab rates solved together reproduce both only at "
                   "ds = 1.56 m (plausible range 0.5-1.5 m) with the rates 1.15x (tests/test_thesis_sensitivity.py::"
                   "test_fig_4_18_sensitivity)")
def test_full_cab_against_baseline_fig_4_18(base, full, smooth):
    b, f = smooth.evaluate(base), smooth.evaluate(full)
    assert abs(100 * (f.total_g / b.total_g - 1) - (-18.0)) <= PRINT_ROUNDING_PP
    assert abs(100 * (f.longitudinal_g / b.longitudinal_g - 1) - (-26.0)) <= PRINT_ROUNDING_PP


def test_damping_frequency_optimum_matches_grid():
    from ride_opt.design.damping import damping_study

    s = damping_study(n=7)
    g = s.grid.best
    assert s.optimum["total_g"] <= g["total_g"] * (1 + 1e-9)
    assert abs(s.optimum["c_cf"] - g["z"][0]) <= s.grid.spacing[0] and abs(s.optimum["c_cr"] - g["z"][1]) <= s.grid.spacing[1]
    assert set(s.to_dict()) >= {"optimum", "nominal", "grid", "parameters"}


def test_frame_plates_for_10_5_hz(base):
    from ride_opt.design.frame import frame_variant, nominal_beaming_hz

    tr, info = frame_variant(base, "plates", 10.5)
    # §4.2: "~625 kg ... an additional 16 % mass" of the 3783 kg frame; the printed 16 % (two digits)
    # allows 15.5-16.5 % of 3783 kg = 586-624 kg ("~625 kg" is itself approximate: 16.5 %)
    assert 0.155 * 3783.0 <= info["added_mass_kg"] <= 0.165 * 3783.0
    assert tr.m_t - base.m_t == pytest.approx(info["added_mass_kg"], rel=1e-12)
    # eq. 4.3: f ~ sqrt(EI / m), recomputed from the modified truck (round-off) ...
    f_eq_4_3 = nominal_beaming_hz(base) * np.sqrt(tr.EI_t / base.EI_t * base.m_t / tr.m_t)
    assert info["frame_frequency_hz"] == pytest.approx(f_eq_4_3, rel=1e-12)
    # ... on the §4.2 target, printed "~10.5 Hz" (+-0.05 Hz): the plates are sized on the section
    # model, whose mass base differs slightly from the truck's 3783 kg
    assert f_eq_4_3 == pytest.approx(10.5, abs=print_half_unit("10.5"))
    s = SpectralObjective("smooth_highway")
    chg = 100 * (s.evaluate(tr).total_g / s.evaluate(base).total_g - 1)
    assert chg < 0                                                    # Table 4.3: the stiffer frame rides better


@pytest.mark.xfail(strict=True, reason="Table 4.3 smooth highway: the 10.5 Hz frame gives -14 % (0.045 vs 0.052 g, +-0.5 pp); "
                   "ours -6.7 %: ds, the rear spring, the hinge damping and the band method give -3.6..-8.9 %; our "
                   "5-10 Hz band holds 17 % of the baseline total's weighted mean square, so removing all of it "
                   "would gain only 8.7 % (tests/test_thesis_sensitivity.py::test_frame_plates_sensitivity)")
def test_frame_plates_change_matches_table_4_3(base):
    from ride_opt.design.frame import frame_variant

    tr, _ = frame_variant(base, "plates", 10.5)
    s = SpectralObjective("smooth_highway")
    chg = 100 * (s.evaluate(tr).total_g / s.evaluate(base).total_g - 1)
    assert abs(chg - (-14.0)) <= PRINT_ROUNDING_PP, chg


# ------------------------------------------------------------------ problem files
def test_design_problem_files_load():
    from ride_opt.design.problem import DESIGN_DIR, load_design_problem

    names = sorted(p.stem for p in DESIGN_DIR.glob("*.toml"))
    assert {"rear_cab_mounts", "full_cab_mounts", "cab_damping_gravel", "cab_damping_smooth", "frame_beaming"} <= set(names)
    for n in names:
        d = load_design_problem(n).to_dict()
        json.dumps(d)


@pytest.mark.parametrize("patch,message", [
    ({"bogus": 1}, "unknown key 'bogus'"),
    ({"mounts": {"cab": "rear", "colour": 1}}, "unknown key 'mounts.colour' in [mounts]"),
    ({"mounts": {"cab": "middle"}}, "mounts.cab = 'middle'"),
    ({"mounts": {"front_mount_m": [2.0, 1.0]}}, "lower < upper"),
    ({"mounts": {"front_mount_m": [0.0, 4.0]}}, "positions on the tractor frame"),
    ({"mounts": {"rear_mount_m": [-5.0, 0.0]}}, "mounts.rear_mount_m"),
    ({"mounts": {"min_spacing_m": -1.0}}, "mounts.min_spacing_m"),
    ({"objective": {"road": "moon"}}, "objective.road = 'moon'"),
    ({"study": "paint"}, "study = 'paint'"),
    ({"damping": {"n": 3}}, "does not belong to study"),
])
def test_design_problem_validation_errors(patch, message):
    from ride_opt.design.problem import parse_design_problem
    from ride_opt.errors import RideOptError

    data = {"name": "t", "study": "mounts", "truck": "baseline_rear_cab", "objective": {"road": "smooth_highway"},
            "mounts": {"cab": "rear"}}
    for k, v in patch.items():
        if isinstance(v, dict) and isinstance(data.get(k), dict):
            data[k] = {**data[k], **v}
        else:
            data[k] = v
    with pytest.raises(RideOptError) as exc:
        parse_design_problem(data, "t.toml")
    assert message in str(exc.value)


# ------------------------------------------------------------------ CLI
def test_cli_optimize_mounts_json(capsys):
    from ride_opt.cli import main

    assert main(["optimize-mounts", "--cab", "rear", "--starts", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"baseline", "optimum", "change_pct", "change_sign", "optimisation_status", "beaming_nodes_m",
            "wall_s"} <= set(out)
    for k in ("baseline", "optimum"):
        assert set(out[k]) >= {"front_mount_m", "rear_mount_m", "total_g", "longitudinal_g"}
    assert set(out["change_pct"]) >= {"total", "longitudinal"}
    # one sign convention: change % = 100 (optimum - baseline) / baseline, from the printed g values
    b, o = out["baseline"]["total_g"], out["optimum"]["total_g"]
    assert out["change_pct"]["total"] == pytest.approx(100 * (o - b) / b, rel=1e-9)
    assert out["optimisation_status"] == "converged"
    # Table A.1: u = 1.825 m ahead of, i = 0.725 m behind the tractor CG (the truck's own values)
    assert out["baseline"]["front_mount_m"] == pytest.approx(1.825, rel=1e-12)
    assert out["baseline"]["rear_mount_m"] == pytest.approx(-0.725, rel=1e-12)


def test_cli_errors_are_one_line(capsys):
    from ride_opt.cli import main

    assert main(["optimize-mounts", "--grid", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--grid" in err and "\n" not in err
    assert main(["frame-study", "--fmin", "9", "--fmax", "6"]) == 2


def test_cli_help_has_example(capsys):
    from ride_opt.cli import main

    for cmd in ("optimize-mounts", "optimize-damping", "frame-study"):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        assert "example:" in capsys.readouterr().out
