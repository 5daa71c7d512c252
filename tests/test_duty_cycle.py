"""Payload as a truck parameter, axle-limit check, duty-cycle files and the robust design NLP."""

import json
import re

import numpy as np
import pytest

from ride_opt.analysis.static import (
    GRAVITY,
    check_axle_limits,
    legal_full_payload_kg,
    payload_preset,
    static_loads,
)
from ride_opt.design.duty_cycle import DutyCase, DutyCycle, load_duty_cycle
from ride_opt.design.mounts import mounts_truck
from ride_opt.design.objective import SpectralObjective
from ride_opt.design.robust import case_models, design_kind, duty_objective_function
from ride_opt.errors import ParameterError
from ride_opt.params import (
    DRIVER_KG,
    LB,
    THESIS_PAYLOAD_KG,
    block_payload,
    load_truck,
    unladen_mass_kg,
    with_occupant,
    with_payload,
)
from ride_opt.units import MPH
from tests._cli import run_cli

ROUND_OFF = 1e-9   # relative: the same sums by two routes differ by floating-point round-off only


@pytest.fixture(scope="module")
def truck():
    return load_truck("baseline_rear_cab")


def _positions_behind_axle1(t, payload):
    """Every mass of the (unfolded) truck and its position behind axle 1, m (thesis Table A.1 geometry)."""
    hitch = t.a + t.j
    return [(t.m_1, 0.0), (t.m_2, t.a + t.b), (t.m_3, t.a + t.d), (t.m_t, t.a), (t.m_c, t.a - t.w),
            (t.m_s, t.a - (t.w - t.s)), (t.m_e, t.a - t.h), (t.m_tr, hitch + t.l), (t.m_4, hitch + t.l + t.e),
            (t.m_5, hitch + t.l + t.f), (payload.mass_kg, hitch + payload.cg_behind_hitch_m)]


@pytest.mark.parametrize("mass", [0.0, 6000.0, 12000.0])
def test_payload_static_loads_closed_form(truck, mass):
    """Sum of the axle loads = total weight, and their moment about axle 1 = the weights' moment (rigid body)."""
    p = block_payload(mass)
    loads = np.array(static_loads(with_payload(truck, p)).axle_loads_N)
    masses = _positions_behind_axle1(truck, p)
    assert loads.sum() == pytest.approx(sum(m for m, _ in masses) * GRAVITY, rel=ROUND_OFF)
    x_axles = truck.axle_positions            # behind axle 1, unchanged by the payload
    assert np.dot(loads, x_axles) == pytest.approx(sum(m * x for m, x in masses) * GRAVITY, rel=1e-8)


def test_payload_folding_mass_and_inertia_about_the_hitch(truck):
    """The folded trailer keeps the mass, first and second moments about the hitch of trailer + payload."""
    p = block_payload(9000.0, 3.0)
    f = with_payload(truck, p)
    assert f.m_tr == pytest.approx(truck.m_tr + 9000.0, rel=ROUND_OFF)
    assert f.m_tr * f.l == pytest.approx(truck.m_tr * truck.l + 9000.0 * 3.0, rel=ROUND_OFF)
    second = truck.I_tr + truck.m_tr * truck.l**2 + p.pitch_inertia_kg_m2 + 9000.0 * 3.0**2
    assert f.I_tr + f.m_tr * f.l**2 == pytest.approx(second, rel=ROUND_OFF)
    assert f.l + f.e == pytest.approx(truck.l + truck.e, rel=ROUND_OFF) and f.m_load == 0.0


def test_thesis_payload_reproduces_the_thesis_static_model(truck):
    """The 'thesis' preset (11,367 kg 2.29 m behind the hitch, Fig. G.17) gives the loads of G.1-G.10 with m_load."""
    folded = static_loads(with_payload(truck, payload_preset("thesis", truck))).axle_loads_N
    assert np.allclose(folded, static_loads(truck).axle_loads_N, rtol=1e-9)
    assert truck.m_load == THESIS_PAYLOAD_KG


def test_the_truck_files_own_load_folds_to_the_same_dynamic_model(truck):
    """``m_load`` of a shipped truck (added to the trailer at its CG, no inertia of its own) as a Payload
    gives the same mass matrix, so the same ride to round-off."""
    from ride_opt.models.truck import parameter_vector
    from ride_opt.params import trailer_load_of

    obj = SpectralObjective("smooth_highway")
    folded = with_payload(truck, trailer_load_of(truck))
    assert folded.m_tr == truck.m_tr + truck.m_load and folded.I_tr == truck.I_tr and folded.l == truck.l
    assert np.allclose(obj.mean_squares(parameter_vector(folded)), obj.mean_squares(parameter_vector(truck)),
                       rtol=1e-9, atol=0)


def test_occupant_mass(truck):
    assert with_occupant(truck, DRIVER_KG).m_s == pytest.approx(truck.m_s, rel=ROUND_OFF)
    assert with_occupant(truck, 120.0).m_s - truck.m_s == pytest.approx(120.0 - 200 * LB, rel=1e-9)
    with pytest.raises(ParameterError, match="occupant_kg"):
        with_occupant(truck, 500.0)


def test_axle_limit_check_triggers(truck):
    full = legal_full_payload_kg(truck)
    # closed form: the binding group sits exactly at its limit at the full payload, gross below 80,000 lb
    groups = {g["group"]: g for g in check_axle_limits(with_payload(truck, block_payload(full))).groups}
    assert max(g["load_lb"] / g["limit_lb"] for g in groups.values()) == pytest.approx(1.0, rel=1e-9)
    assert unladen_mass_kg(truck) + full <= 80000 * LB
    over = check_axle_limits(with_payload(truck, block_payload(full + 100.0)))
    assert not over.ok and "trailer tandem" in over.message() and "34,000 lb" in over.message()
    assert check_axle_limits(with_payload(truck, payload_preset("half", truck))).ok
    heavy = check_axle_limits(with_payload(truck, block_payload(20000.0)))
    assert {g["group"] for g in heavy.exceeded} == {"drive tandem", "trailer tandem", "gross"}


def _small_cycle(truck):
    cases = (DutyCase("a", payload_preset("full", truck), "smooth_highway", 60.0, DRIVER_KG, 0.5),
             DutyCase("b", payload_preset("empty", truck), "gravel", 40.0, 70.0, 0.3),
             DutyCase("c", payload_preset("half", truck), "smooth_highway", 70.0, 110.0, 0.2))
    return DutyCycle("small", cases, single_point="a")


def test_duty_objective_is_the_weighted_mean_of_separate_cases(truck):
    cyc = _small_cycle(truck)
    models = case_models(cyc, truck, design_kind("mounts"))
    z = np.array([1.4, -2.2])
    value = float(duty_objective_function(models, [c.weight for c in cyc.cases])(z))
    separate = []
    for c in cyc.cases:   # independent route: move the mounts on the case truck, fresh objective, evaluate()
        case_truck = c.truck(truck)
        obj = SpectralObjective(c.road, c.speed_mph * MPH)
        moved = mounts_truck(case_truck, z[0], z[1], "rear")
        separate.append(100 * (obj.evaluate(moved).total_g / obj.evaluate(case_truck).total_g - 1))
    assert value == pytest.approx(float(np.dot([c.weight for c in cyc.cases], separate)), rel=1e-9, abs=1e-9)


def test_duty_objective_gradient_matches_finite_differences(truck):
    """The adjoint Jacobian vs central differences (h = 1e-5 m: truncation ~h^2 f''' and round-off
    ~1e-16 |f| / h are both below 1e-8 of the gradient, so 1e-5 relative is a safe bound)."""
    import casadi as ca

    cyc = _small_cycle(truck)
    models = case_models(cyc, truck, design_kind("mounts"))
    f = duty_objective_function(models, [c.weight for c in cyc.cases])
    z = ca.MX.sym("z", 2)
    jac = ca.Function("j", [z], [ca.jacobian(f(z), z)])
    z0 = np.array([1.3, -2.0])
    exact = np.array(jac(z0)).ravel()
    h = 1e-5
    fd = np.array([(float(f(z0 + h * e)) - float(f(z0 - h * e))) / (2 * h) for e in np.eye(2)])
    assert np.allclose(exact, fd, rtol=1e-5, atol=1e-7), (exact, fd)


def test_fleet_file_loads(truck):
    cyc = load_duty_cycle("fleet", truck)
    assert len(cyc.cases) == 12 and sum(c.weight for c in cyc.cases) == pytest.approx(1.0, rel=1e-12)
    assert {c.road for c in cyc.cases} == {"smooth_highway", "gravel"}
    assert len({c.payload.mass_kg for c in cyc.cases}) == 3
    assert cyc.single_point_case.payload.mass_kg == max(c.payload.mass_kg for c in cyc.cases)
    json.dumps(cyc.to_dict())


GOOD_CASE = 'name = "x"\npayload = "half"\nroad = "gravel"\nspeed_mph = 40.0\nweight = 1.0\n'


@pytest.mark.parametrize("case,words", [
    ('name = "x"\npayload = "half"\nroad = "gravel"\nspeed_mph = 40.0\nweight = 0.0\n', ["cases[1] (x).weight", "> 0"]),
    ('name = "x"\npayload = "half"\nroad = "gravel"\nspeed_mph = 40.0\nweight = -1.0\n', ["cases[1] (x).weight"]),
    ('name = "x"\npayload = "half"\nroad = "moon"\nspeed_mph = 40.0\nweight = 1.0\n', ["cases[1] (x).road", "'moon'"]),
    ('name = "x"\npayload = 16000\nroad = "gravel"\nspeed_mph = 40.0\nweight = 1.0\n',
     ["cases[1] (x).payload", "axle limits", "tandem"]),
    ('name = "x"\npayload = 30000\nroad = "gravel"\nspeed_mph = 40.0\nweight = 1.0\n',
     ["cases[1] (x).payload", "valid range"]),
    ('name = "x"\npayload = "heavy"\nroad = "gravel"\nspeed_mph = 40.0\nweight = 1.0\n', ["cases[1] (x).payload", "preset"]),
    ('name = "x"\npayload = "half"\nroad = "gravel"\nspeed_mph = 400.0\nweight = 1.0\n', ["cases[1] (x).speed_mph"]),
    ('name = "x"\npayload = "half"\nroad = "gravel"\nspeed_mph = 40.0\nweight = 1.0\ncolour = 1\n',
     ["cases[1] (x)", "unknown key 'colour'"]),
    ('name = "x"\npayload = "half"\nroad = "gravel"\nspeed_mph = 40.0\nweight = 1e308\n', ["cases.weight", "finite"]),
])
def test_bad_duty_cycle_files_exit_2_before_any_work(tmp_path, monkeypatch, case, words):
    from ride_opt.design import robust

    monkeypatch.setattr(robust, "optimize_duty_cycle", lambda *a, **k: pytest.fail("work started"))
    path = tmp_path / "bad.toml"
    first = GOOD_CASE.replace('"x"', '"w"')
    if "1e308" in case:   # both weights finite and positive, their sum overflows
        first = first.replace("weight = 1.0", "weight = 1e308")
    path.write_text('study = "duty_cycle"\n[[cases]]\n' + first + '[[cases]]\n' + case)
    code, out, err = run_cli(["optimize-mounts", "--duty-cycle", path])
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    for w in ["bad.toml"] + words:
        assert w in err, (w, err)


def test_empty_case_list_and_flag_conflicts(tmp_path, monkeypatch):
    from ride_opt.design import robust

    monkeypatch.setattr(robust, "optimize_duty_cycle", lambda *a, **k: pytest.fail("work started"))
    path = tmp_path / "empty.toml"
    path.write_text('study = "duty_cycle"\ncases = []\n')
    code, _, err = run_cli(["optimize-damping", "--duty-cycle", path])
    assert code == 2 and "empty.toml: cases" in err and "non-empty" in err and len(err.strip().splitlines()) == 1
    code, _, err = run_cli(["optimize-mounts", "--duty-cycle", "fleet", "--road", "gravel"])
    assert code == 2 and "--road" in err and "--duty-cycle" in err
    code, _, err = run_cli(["optimize-mounts", "--duty-cycle", "nonesuch"])
    assert code == 2 and re.search(r"nonesuch.*fleet", err)


def _own_changes(truck, cyc, z):
    """Per-case change % of rear-cab mounts ``z``, evaluated case by case without the NLP's code."""
    out = []
    for c in cyc.cases:
        case_truck = c.truck(truck)
        obj = SpectralObjective(c.road, c.speed_mph * MPH)
        out.append(100 * (obj.evaluate(mounts_truck(case_truck, *z, "rear")).total_g
                          / obj.evaluate(case_truck).total_g - 1))
    return np.array(out)


@pytest.mark.slow
def test_robust_optimum_no_case_worse_and_beats_single_point(truck):
    from ride_opt.design.robust import optimize_duty_cycle

    cyc = load_duty_cycle("fleet", truck)
    study = optimize_duty_cycle(cyc, truck, design_kind("mounts"), n_starts=2)
    assert study.converged
    rob = _own_changes(truck, cyc, list(study.robust_optimum.z.values()))
    sp = _own_changes(truck, cyc, list(study.single_point_optimum.z.values()))
    w = np.array([c.weight for c in cyc.cases])
    assert rob.max() <= 1e-6                           # max_worsening_pct = 0 in fleet.toml
    assert np.dot(w, rob) <= np.dot(w, sp) + 1e-6      # the robust NLP starts from the single-point optimum
    assert np.allclose(rob, [r["change_pct"] for r in study.robust_optimum.per_case], atol=1e-9)


@pytest.mark.slow
def test_cli_duty_cycle_json(tmp_path):
    path = tmp_path / "two.toml"
    path.write_text('study = "duty_cycle"\nmax_worsening_pct = 0.0\n'
                    '[[cases]]\npayload = "full"\nroad = "smooth_highway"\nspeed_mph = 60.0\nweight = 2.0\n'
                    '[[cases]]\npayload = 3000\nroad = "gravel"\nspeed_mph = 40.0\noccupant_kg = 80.0\nweight = 1.0\n')
    code, out, err = run_cli(["optimize-mounts", "--duty-cycle", path, "--starts", "1", "--json"])
    assert code == 0, err
    d = json.loads(out)
    for key in ("robust_optimum", "single_point_optimum"):
        r = d[key]
        assert {"per_case", "expected_change_pct", "worst_case_change_pct"} <= set(r)
        row = r["per_case"][1]
        assert row["payload"] == 3000.0 and row["road"] == "gravel" and row["speed_mph"] == 40.0
        assert row["occupant_kg"] == 80.0 and row["weight"] == pytest.approx(1 / 3, rel=1e-12)
        ch = [x["change_pct"] for x in r["per_case"]]
        assert r["worst_case_change_pct"] == max(ch)
        assert r["expected_change_pct"] == pytest.approx(2 / 3 * ch[0] + 1 / 3 * ch[1], rel=1e-12)
    assert d["robust_optimum"]["worst_case_change_pct"] <= 1e-6


@pytest.mark.slow
def test_full_cab_robust_optimum_beats_the_single_point_one():
    """The fully suspended cab: the laden single-point optimum is worse than the baseline in some cases;
    the robust one is no worse in any and has the better expected change (own per-case evaluation)."""
    from ride_opt.design.robust import optimize_duty_cycle

    full = load_truck("full_cab")
    cyc = load_duty_cycle("fleet", full)
    study = optimize_duty_cycle(cyc, full, design_kind("mounts", "full"), n_starts=2)
    assert study.converged

    def changes(z):
        out = []
        for c in cyc.cases:
            case_truck = c.truck(full)
            obj = SpectralObjective(c.road, c.speed_mph * MPH)
            out.append(100 * (obj.evaluate(mounts_truck(case_truck, *z, "full")).total_g
                              / obj.evaluate(case_truck).total_g - 1))
        return np.array(out)

    w = np.array([c.weight for c in cyc.cases])
    rob = changes(list(study.robust_optimum.z.values()))
    sp = changes(list(study.single_point_optimum.z.values()))
    assert rob.max() <= 1e-6 and sp.max() > 0
    assert np.dot(w, rob) < np.dot(w, sp)
