"""Design optimisation (issue 6): objective, gradients, eq. 4.4-4.7, IPOPT vs grid, thesis targets."""

import json

import casadi as ca
import numpy as np
import pytest

from ride_opt.design.mounts import (beaming_nodes, full_cab_rates, full_cab_space, mounts_truck, optimize_mounts,
                                    rear_cab_space)
from ride_opt.design.objective import SpectralObjective
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.units import mph
from ride_opt.analysis.modal import modal_analysis
from ride_opt.models.truck import parameter_vector
from ride_opt.params import index_of, load_truck


@pytest.fixture(scope="module")
def base():
    return load_truck("baseline_rear_cab")


@pytest.fixture(scope="module")
def full():
    return load_truck("full_cab")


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
    # same quantity (continuous weighting), different grids: 800 points 0.2-40 Hz vs 3000 points
    # 0.08-100 Hz; 1 %: the seat response outside 0.2-40 Hz (W_k below 0.4 Hz and above 12.5 Hz
    # falls as 1/f) carries well under 1 % of the weighted mean square.
    v = SpectralObjective(road, mph(speed)).evaluate(base)
    ref = ride_frequency_domain(base, road, mph(speed), weighting_method="continuous").weighted_rms_g
    assert v.total_g == pytest.approx(ref["total"], rel=1e-2)
    assert v.vertical_g == pytest.approx(ref["vertical"], rel=1e-2)
    assert v.longitudinal_g == pytest.approx(ref["longitudinal"], rel=1e-2)
    # the band method (eq. 3.17, the thesis') differs from the continuous integral by < 1 % here
    bands = ride_frequency_domain(base, road, mph(speed)).weighted_rms_g
    assert v.total_g == pytest.approx(bands["total"], rel=1e-2)


@pytest.mark.parametrize("name", ["u", "i", "q", "r", "k_cr", "c_cr", "ds", "EI_t", "c_s", "m_t"])
def test_adjoint_gradient_matches_finite_differences(base, smooth, name):
    p = parameter_vector(base)
    _, g = smooth.mean_squares_and_gradient(p)
    j = index_of(name)
    h = 1e-6 * max(abs(p[j]), 1.0)
    pp, pm = p.copy(), p.copy()
    pp[j] += h
    pm[j] -= h
    fd = (smooth.mean_squares(pp) - smooth.mean_squares(pm)) / (2 * h)
    # central differences with h ~ 1e-6 relative: truncation + rounding ~1e-5 relative
    np.testing.assert_allclose(g[:, j], fd, rtol=2e-4, atol=1e-12 * np.abs(fd).max())


def test_casadi_callback_jacobian_is_the_adjoint(base, smooth):
    p = parameter_vector(base)
    F = smooth.casadi_function()
    x = ca.MX.sym("x", p.size)
    J = ca.Function("J", [x], [ca.jacobian(F(x), x)])
    _, g = smooth.mean_squares_and_gradient(p)
    np.testing.assert_allclose(np.array(J(p)), g, rtol=1e-12, atol=0)
    np.testing.assert_allclose(np.array(F(p)).ravel(), smooth.mean_squares(p), rtol=1e-12)


def test_design_space_gradient_chain_rule(base, smooth):
    sp = rear_cab_space(base)
    z = ca.MX.sym("z", 2)
    ms = smooth.casadi_function()(sp.p_of_z(z))
    f = ca.Function("f", [z], [ca.sqrt(ms[0] + ms[1]), ca.gradient(ca.sqrt(ms[0] + ms[1]), z)])
    z0 = np.array([1.6, -1.5])
    _, grad = f(z0)
    h = 1e-6
    fd = [(float(f(z0 + h * e)[0]) - float(f(z0 - h * e)[0])) / (2 * h) for e in np.eye(2)]
    np.testing.assert_allclose(np.array(grad).ravel(), fd, rtol=1e-4)


# ------------------------------------------------------------------ eq. 4.4-4.7
def test_eq_4_4_keeps_hinge_pitch_stiffness_and_documents_cab_mode(base):
    nominal = modal_analysis(base).matched()[10].frequency_hz
    assert nominal == pytest.approx(1.84, abs=0.01)             # Table 4.1: 1.84 Hz
    for z in [(1.53, -2.9), (1.0, -1.5), (2.5, -0.5)]:
        t = mounts_truck(base, *z)
        assert t.k_cr * (t.q + t.r) ** 2 == pytest.approx(base.k_cr * (base.q + base.r) ** 2, rel=1e-12)
        assert t.c_cr * (t.q + t.r) ** 2 == pytest.approx(base.c_cr * (base.q + base.r) ** 2, rel=1e-12)
        assert t.u - t.q == pytest.approx(base.u - base.q) and t.r - t.i == pytest.approx(base.r - base.i)
    # Documented: eq. 4.4 keeps the stiffness about the hinge, not the inertia I_c + m_c q^2, so the
    # cab mode drifts (measured 2.00 Hz at the optimum, 1.40-2.38 Hz at these points) ...
    f_opt = modal_analysis(mounts_truck(base, 1.53, -2.9)).matched()[10].frequency_hz
    assert 1.9 < f_opt < 2.1
    # ... and the inertia-corrected rule keeps it at 1.8 Hz within 5 % (measured 1.76-1.89 Hz)
    for z in [(1.53, -2.9), (1.0, -1.5), (2.5, -0.5), (3.0, -2.9)]:
        f = modal_analysis(mounts_truck(base, *z, rates="eq_4_4_inertia")).matched()[10].frequency_hz
        assert f == pytest.approx(nominal, rel=0.05) and abs(f - 1.8) <= 0.1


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
def test_rear_cab_ipopt_matches_best_grid_point(rear_study):
    d = rear_study.to_dict()
    check = d["grid_check"]
    assert check["within_spacing"]
    assert abs(check["objective_diff_pct"]) < 0.5
    assert rear_study.optimum["total_g"] <= check["grid_best"]["total_g"] * (1 + 1e-9)
    assert all(s["success"] for s in d["optimisation"]["starts"])


def test_rear_cab_targets(rear_study, base):
    nodes = beaming_nodes(base)
    assert nodes[0] == pytest.approx(1.724, abs=0.01) and nodes[-1] == pytest.approx(-base.j, abs=0.01)
    front = rear_study.optimum["front_mount_m"]
    assert 0.0 <= nodes[0] - front <= 0.3                       # inside the front node by <= 0.3 m (0.19)
    chg = rear_study.change_pct
    # the direction is the thesis' claim (§4.4.1: both channels reduced by the optimal mounts)
    assert chg["total"] < 0 and chg["longitudinal"] < 0


# The smooth-highway objective is exact (frequency domain, no seed scatter): the only tolerance a
# comparison of a change % with the thesis' printed integer % can claim is its print rounding.
PRINT_ROUNDING_PP = 0.5


@pytest.mark.xfail(strict=True, reason="thesis Fig. 4.22: total -24 %, longitudinal -39 %; ours about -9 % and "
                   "-20 %: our optimum keeps the front mount near the beaming node like the thesis, but the gain "
                   "depends on the unpublished cab-mount stiffness split and seat height ds")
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
                   "-48 % against the baseline; ours about -12 % / -22 % and -27 % / -45 %: the full-cab "
                   "suspension's rates and dampers are partly unpublished (calibrated)")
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


@pytest.mark.xfail(strict=True, reason="Fig. 4.18: full cab -18 % total, -26 % longitudinal against the baseline; "
                   "ours about -16 % and -30 %: the full-cab rates/dampers are partly calibrated, not published")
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
    from ride_opt.design.frame import frame_variant

    tr, info = frame_variant(base, "plates", 10.5)
    # §4.2: "~625 kg ... an additional 16 % mass" of the 3783 kg frame; the printed 16 % (two digits)
    # allows 15.5-16.5 % of 3783 kg = 586-624 kg
    assert 0.155 * 3783.0 <= info["added_mass_kg"] <= 0.165 * 3783.0
    assert info["frame_frequency_hz"] == pytest.approx(10.5, rel=1e-4)  # eq. 4.3 vs the section model
    s = SpectralObjective("smooth_highway")
    chg = 100 * (s.evaluate(tr).total_g / s.evaluate(base).total_g - 1)
    assert chg < 0                                                    # Table 4.3: the stiffer frame rides better


@pytest.mark.xfail(strict=True, reason="Table 4.3 smooth highway: the 10.5 Hz frame gives -14 % (0.045 vs 0.052 g); "
                   "ours about -5 %: in our model the 5-10 Hz band carries less of the seat response, so moving "
                   "the beaming mode out of it gains less")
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
    assert out["baseline"]["front_mount_m"] == pytest.approx(1.825)
    assert out["baseline"]["rear_mount_m"] == pytest.approx(-0.725)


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
