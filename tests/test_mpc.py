"""Tests of the IPOPT seat MPC (thesis §5.9, app. E) and the MPC benchmark suite."""

import itertools
import json

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from _mpc_presets import preset

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.mpc_suite import load_problem, synthetic_seat_mount_acceleration
from ride_opt.control import build_controller
from ride_opt.control.base import PassiveController
from ride_opt.control.mpc.seat_step import seat_zoh_step_function, wk_discrete, wk_state_space
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.models.seat import SeatParameters, seat_discrete_function

SEAT = SeatParameters()


def _condensed_cost(c, x0, w, c_prev, dt=0.01, rate_weight=1e-4, c_min=73.0, c_max=1460.0):
    """Independent evaluation of E.9 + regularisation with scipy.linalg.expm (E.8)."""
    m, k = SEAT.mass_kg, SEAT.k_N_per_m
    span = c_max - c_min
    u = (np.asarray(c) - c_min) / span
    up = (c_prev - c_min) / span
    x = np.asarray(x0, dtype=float)
    J, z = 0.0, []
    for i, ci in enumerate(c):
        J += ((k * x[0] + ci * x[1]) / m) ** 2 + rate_weight * (u[i] - (up if i == 0 else u[i - 1])) ** 2
        E = scipy.linalg.expm(np.array([[0, 1, 0], [-k / m, -ci / m, -1], [0, 0, 0]]) * dt)
        x = E[:2, :2] @ x + E[:2, 2] * w[i]
        z.append(x[0])
    return J, np.array(z)


@pytest.mark.slow   # 9-37 s per case under load (an independent optimisation per case)
@pytest.mark.parametrize("case", ["interior", "bound_active"])
def test_nlp_optimum_matches_independent_optimisation(case):
    # N = 3: IPOPT's c* against a grid search + SLSQP refinement of the same condensed cost
    if case == "interior":
        x0, w, z_lim = (0.02, 0.25), np.array([1.5, 1.0, 0.5]), 0.07
    else:
        x0, w, z_lim = (0.06, 0.4), np.array([-0.5, -0.5, -0.5]), 0.07
    ctl = preset("nmpc", horizon=3, z_lim=z_lim)
    sol = ctl.solve(x0, w, c_prev=730.0)
    assert sol.success and not sol.soft

    def fun(c):
        return _condensed_cost(c, x0, w, 730.0)[0]

    cons = {"type": "ineq", "fun": lambda c: z_lim - np.abs(_condensed_cost(c, x0, w, 730.0)[1])}
    grid = np.linspace(73.0, 1460.0, 15)
    best = None
    for c in itertools.product(grid, repeat=3):
        J, z = _condensed_cost(np.array(c), x0, w, 730.0)
        if np.all(np.abs(z) <= z_lim) and (best is None or J < best[0]):
            best = (J, np.array(c))
    ref = scipy.optimize.minimize(fun, best[1], method="SLSQP", bounds=[(73.0, 1460.0)] * 3,
                                  constraints=[cons], options={"ftol": 1e-14, "maxiter": 500})
    J_ipopt, z_ipopt = _condensed_cost(sol.c, x0, w, 730.0)
    # the NLP's own cost equals the independent evaluation (same model); 1e-6 because IPOPT
    # relaxes the bounds of u by 1e-8 and sol.c is clipped to [c_min, c_max]
    assert sol.cost == pytest.approx(J_ipopt, rel=1e-6, abs=1e-10)
    assert np.all(np.abs(z_ipopt) <= z_lim * (1 + 1e-6))
    # optimum: IPOPT tol 1e-6 -> cost within 1e-6 relative of the reference; c within 0.5 % of range
    assert J_ipopt <= ref.fun * (1 + 1e-6) + 1e-9
    np.testing.assert_allclose(sol.c, ref.x, atol=0.005 * 1387.0)
    if case == "bound_active":
        assert np.max(np.abs(z_ipopt)) == pytest.approx(z_lim, rel=1e-5)


@pytest.mark.parametrize("c", [73.0, 730.0, 1032.957, 1460.0])
def test_closed_form_zoh_equals_taylor_zoh(c):
    # the NLP's step (Cayley-Hamilton) equals models.seat.seat_discrete_function: round-off
    F = seat_discrete_function(SEAT, 0.01)
    Fc = seat_zoh_step_function(SEAT, 0.01)
    x, w = np.array([0.012, -0.3]), 0.7
    np.testing.assert_allclose(np.array(Fc(x, c, w)).ravel(), np.array(F(x, c, w)).ravel(), rtol=1e-13)


class _Constant(PassiveController):
    def __init__(self, c):
        super().__init__()
        self.c = c

    def step(self, meas):
        return self.c


def test_zoh_prediction_matches_simulator_over_one_step():
    # linear region (|z| << 7.5 cm: stop force < 1e-9 N); fine RK4 in simulate_seat
    x0, w0, c = (0.01, 0.2), 1.3, 900.0
    res = simulate_seat(_Constant(c), np.array([w0, w0]), 0.01, x0=x0, substeps=50)
    pred = np.array(seat_zoh_step_function(SEAT, 0.01)(x0, c, w0)).ravel()
    np.testing.assert_allclose([res.stroke[1], res.stroke_rate[1]], pred, rtol=1e-9, atol=1e-12)


def _aggressive_input(seconds=6.0, rms=2.6, seed=3):
    return synthetic_seat_mount_acceleration("gravel", 40.0, seconds, seed, 0.01) * rms / 2.0


def test_stroke_bound_respected_in_closed_loop_where_passive_hits_stops():
    w = _aggressive_input()
    passive = simulate_seat(PassiveController(), w, 0.01)
    assert passive.bump_stop_contacts > 0
    ctl = preset("nmpc")
    res = simulate_seat(ctl, w, 0.01)
    assert res.bump_stop_contacts == 0
    # z_lim = 7 cm; the plant (bump-stop curve, RK4) differs slightly from the linear model
    assert res.max_stroke <= 0.07 + 1e-3
    d = res.diagnostics
    assert d["safe_law"] == 0 and d["solves"] == w.size


def test_fallback_counted_from_infeasible_state():
    ctl = preset("nmpc")
    sol = ctl.solve((0.08, 0.4), np.zeros(10))        # beyond z_lim, moving outwards
    assert sol.soft and ctl.diagnostics()["fallbacks"] == 1
    assert np.all((sol.c >= 73.0 - 1e-6) & (sol.c <= 1460.0 + 1e-6))
    assert sol.c[0] == pytest.approx(1460.0, abs=1.0)  # brake the outward motion
    res = simulate_seat(preset("nmpc"), np.zeros(200), 0.01, x0=(0.08, 0.4))
    assert res.diagnostics["fallbacks"] >= 1 and res.diagnostics["safe_law"] == 0
    assert abs(res.stroke[-1]) < 0.07


def test_safe_law_when_ipopt_fails():
    # max_iter = 0: IPOPT stops at its (constant-damping, E.44) guess.  Where the guess meets E.12 it is the
    # feasible iterate at the per-step budget: applied and counted.  Where it does not, the soft problem
    # cannot converge either -> safe law (c_max within 0.8 z_lim, else c_passive)
    ctl = preset("nmpc", ipopt_options={"max_iter": 0}, warm_start=False)
    sol = ctl.solve((0.0, 0.1), np.zeros(10))
    assert not sol.status.startswith("safe_law") and np.all(sol.c == 730.0)
    assert ctl.diagnostics()["budget_steps"] == 1
    sol = ctl.solve((0.069, 0.5), np.zeros(10))     # c_passive would carry the stroke past z_lim
    assert sol.status.startswith("safe_law")
    assert sol.c[0] == 1460.0
    sol = ctl.solve((0.05, 1.0), np.zeros(10))
    assert sol.status.startswith("safe_law") and sol.c[0] == 730.0
    d = ctl.diagnostics()
    assert d["safe_law"] == 2 and d["max_iter"] >= 4 and d["budget_steps"] == 1


def test_warm_start_reduces_iterations():
    w = _aggressive_input(seconds=2.0, rms=1.5)
    warm = simulate_seat(preset("nmpc"), w, 0.01).diagnostics
    cold = simulate_seat(preset("nmpc", warm_start=False), w, 0.01).diagnostics
    assert warm["iterations_mean"] < 0.8 * cold["iterations_mean"]


def test_formulations_agree():
    x0, w = (0.03, 0.3), np.linspace(1.0, -1.0, 10)
    a = preset("nmpc", formulation="condensed", warm_start=False).solve(x0, w, c_prev=500.0)
    b = preset("nmpc", formulation="multiple_shooting", warm_start=False).solve(x0, w, c_prev=500.0)
    # same NLP, two transcriptions; IPOPT tol 1e-6
    assert a.cost == pytest.approx(b.cost, rel=1e-5, abs=1e-8)


def test_wk_filter_against_iso_table():
    # ISO 2631-1 Table 3 Wk factors (x1000): 0.5 Hz 418, 1 Hz 482, 6.3 Hz 1054, 16 Hz 768
    # on the prediction model's filter (no 100 Hz low pass: its gain at 16 Hz is 1 - 3e-4, inside the tolerance
    # of the table's 3 printed digits)
    A, B, C, D = wk_state_space(band_limit=False)
    for f, ref in [(0.5, 0.418), (1.0, 0.482), (6.3, 1.054), (16.0, 0.768)]:
        s = 2j * np.pi * f
        h = (C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D).item()
        assert abs(h) == pytest.approx(ref, abs=2e-3)
    Ad, Bd, Cd, Dd = wk_discrete(0.01)
    assert Ad.shape == (6, 6) and np.allclose(Dd, 0.0)
    assert np.max(np.abs(np.linalg.eigvals(Ad))) < 1.0


def test_weighted_nmpc_and_registry():
    ctl = build_controller("weighted_nmpc")
    assert (ctl.name == "weighted_nmpc") and ctl.preview_steps == 10
    assert (build_controller("nmpc").name == "nmpc")
    w = _aggressive_input(seconds=1.0, rms=1.0)
    res = simulate_seat(ctl, w, 0.01)
    assert res.diagnostics["solves"] == w.size and res.diagnostics["safe_law"] == 0


@pytest.mark.parametrize("kw,field", [({"horizon": 0}, "horizon"), ({"z_lim": -0.1}, "z_lim"),
                                      ({"formulation": "direct"}, "form"), ({"warm_start": "x"}, "warm_start")])
def test_controller_argument_errors(kw, field):
    with pytest.raises(ParameterError) as exc:
        preset("nmpc", **kw)
    assert exc.value.field == field


# -- problem files ---------------------------------------------------------------------

GOOD = """road = "gravel"
speed_mph = 40.0
duration_s = 5.0
horizon = 10
variants = ["passive", "nmpc"]
"""


def _write(tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text)
    return p


def test_problem_file_loads(tmp_path):
    prob = load_problem(_write(tmp_path, GOOD))
    assert prob.name == "p" and prob.horizon == 10 and prob.variants == ("passive", "nmpc")


@pytest.mark.parametrize("line,field", [
    ("horizon = 0", "horizon"), ("speed_mph = 0.0", "speed_mph"), ("c_min = 2000.0", "c_min"),
    ('preview_source = "radar"', "preview_source"), ('variants = ["lqr"]', "variants"),
    ('road = "moon"', "road"), ("z_lim_m = 0.1", "z_lim_m"), ("dt = 0.5", "dt"), ("weighting = 1", "weighting"),
])
def test_problem_file_field_errors(tmp_path, line, field):
    key = line.split("=")[0].strip()
    text = "\n".join(l for l in GOOD.splitlines() if not l.startswith(key + " ")) + "\n" + line + "\n"
    with pytest.raises(ParameterError) as exc:
        load_problem(_write(tmp_path, text))
    assert exc.value.field.endswith(field)
    assert "expected" in str(exc.value)


def test_problem_file_unknown_key_and_missing(tmp_path):
    with pytest.raises(ProblemFileError, match="unknown key.*horizn"):
        load_problem(_write(tmp_path, GOOD + "horizn = 3\n"))
    with pytest.raises(ProblemFileError, match="does not exist"):
        load_problem(tmp_path / "nope.toml")
    with pytest.raises(ProblemFileError, match="invalid TOML"):
        load_problem(_write(tmp_path, "road = \n"))


def test_cli_mpc_bench_quick_json(tmp_path, capsys):
    from ride_opt.cli import main
    p = _write(tmp_path, GOOD.replace("duration_s = 5.0", "duration_s = 5.0\nquick_duration_s = 1.0")
               .replace('["passive", "nmpc"]', '["passive", "nmpc", "qp_mpc"]') + 'preview_source = "synthetic"\n')
    assert main(["mpc-bench", "--problem", str(p), "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    keys = {"problem", "variant", "horizon", "vertical_g", "total_g", "max_stroke_m", "bump_stop_contacts",
            "median_solve_ms", "p99_solve_ms", "wall_s", "fallbacks"}
    # the clairvoyant bound's row follows the controllers (--bound auto: 100 steps), every row has its share
    assert [r["variant"] for r in out["results"]] == ["passive", "nmpc", "qp_mpc", "clairvoyant"]
    for r in out["results"]:
        assert keys <= set(r)
    assert out["results"][1]["median_solve_ms"] > 0
    shares = {r["variant"]: r["gain_share_pct"] for r in out["results"]}
    assert shares["passive"] == 0.0 and shares["clairvoyant"] == pytest.approx(100.0)
    assert all(s <= 100.0 + 1e-3 for s in shares.values())


def test_cli_mpc_bench_bad_file_is_one_line_error(tmp_path, capsys):
    from ride_opt.cli import main
    p = _write(tmp_path, GOOD.replace("horizon = 10", "horizon = 0"))
    assert main(["mpc-bench", "--problem", str(p), "--quick"]) == 2
    err = capsys.readouterr().err
    assert "horizon" in err and len(err.strip().splitlines()) == 1


def test_shipped_problem_files_are_valid():
    from ride_opt.bench.mpc_suite import default_problem_paths
    probs = [load_problem(p) for p in default_problem_paths()]
    assert {(p.road, p.horizon) for p in probs} >= {("smooth_highway", 10), ("gravel", 10), ("gravel", 50)}
    assert any("weighted_nmpc" in p.variants for p in probs)


def test_free_response_energy_matches_brute_force_sum():
    # independent computation: sum_k (C A^k x)^2 over 20000 steps (the slowest W_k pole at dt = 0.01
    # is |lambda| ~ 0.98, so the tail beyond is < 1e-150); agreement to 1e-9 relative
    from ride_opt.control.mpc.problem import free_response_energy
    from ride_opt.control.mpc.seat_step import wk_discrete

    A, B, C, D = wk_discrete(0.01)
    P = free_response_energy(A, C)
    x = np.random.default_rng(0).normal(size=A.shape[0])
    total, xk = 0.0, x.copy()
    for _ in range(20000):
        xk = A @ xk
        total += float(np.squeeze(C @ xk)) ** 2
    assert x @ P @ x == pytest.approx(total, rel=1e-9)


def test_free_response_energy_matches_scipy_discrete_lyapunov():
    # independent: scipy's solver of P = A' P A + A' C' C A (Bartels-Stewart on the bilinear transform);
    # 1e-9 relative to max |P| covers its ill-conditioning on the 0.4 Hz band-limit pole (cond(P) ~ 1e14)
    import scipy.linalg

    from ride_opt.control.mpc.problem import free_response_energy
    from ride_opt.control.mpc.seat_step import wk_discrete

    for dt in (0.01, 0.005):
        A, B, C, D = wk_discrete(dt)
        P = free_response_energy(A, C)
        X = scipy.linalg.solve_discrete_lyapunov(A.T, A.T @ C.T @ C @ A, method="bilinear")
        assert np.max(np.abs(X - P)) <= 1e-9 * np.max(np.abs(P))


@pytest.mark.slow   # ~14 s under load
def test_weighted_mpc_terminal_cost_improves_weighted_ride():
    # On a recorded truck seat-mount acceleration (smooth highway, 10 s) the terminal cost on the
    # W_k state lowers the closed-loop weighted RMS against the thesis' cost (eq. 5.29) alone
    from _mpc_presets import preset

    from ride_opt.analysis.seat_loop import simulate_seat
    from ride_opt.analysis.simulate import record_seat_mount_acceleration
    from ride_opt.comfort import weighted_rms

    w = record_seat_mount_acceleration("smooth_highway", 60.0, 10.0, seed=0, dt=0.01)
    out = {}
    for tw in (0.0, 1.0):
        run = simulate_seat(preset("weighted_nmpc", terminal_weight=tw), w, 0.01)
        out[tw] = weighted_rms(run.seat_accel[200:], 100.0, "Wk")
    assert out[1.0] < out[0.0], out
