"""Tests of the global-optimality check (ride_opt.bench.optimality): the independent cost, the searches."""

import numpy as np
import pytest
import scipy.linalg
from _mpc_presets import preset

from ride_opt.bench.optimality import (
    SeatCost,
    blocked_grid_search,
    exhaustive_grid_search,
    global_search,
    multistart_local,
    run_optimality,
)
from ride_opt.control.base import DamperLimits
from ride_opt.models.seat import SeatParameters

SEAT = SeatParameters()
LIM = DamperLimits(c_min=SEAT.c_min, c_max=SEAT.c_max, c_passive=SEAT.c_passive)
COST = SeatCost(SEAT, LIM, 0.01, 0.07)


@pytest.mark.parametrize("c", [73.0, 400.0, 2 * np.sqrt(SEAT.k_N_per_m * SEAT.mass_kg), 1460.0])
def test_closed_form_zoh_matches_scipy_expm(c):
    # eigenvalue closed form vs the augmented-matrix exponential (Van Loan); round-off only,
    # also at critical damping (c = 2 sqrt(k m), repeated eigenvalue)
    m, k = SEAT.mass_kg, SEAT.k_N_per_m
    E = scipy.linalg.expm(np.array([[0, 1, 0], [-k / m, -c / m, -1], [0, 0, 0]]) * 0.01)
    P, G = COST.zoh(np.array([c]))
    np.testing.assert_allclose(P[0], E[:2, :2], atol=1e-14)
    np.testing.assert_allclose(G[0], E[:2, 2], atol=1e-16)


def test_numpy_cost_equals_ipopt_objective():
    # two independent implementations of E.9 + regularisation (CasADi series ZOH vs numpy
    # eigen-form ZOH); 1e-6 because IPOPT relaxes the box of u by ~1e-8 and c is clipped
    ctl = preset("nmpc", horizon=6, seat=SEAT, limits=LIM)
    x0, w = (0.01, 0.15), np.array([1.0, 0.4, -0.3, -1.2, 0.2, 0.8])
    sol = ctl.solve(x0, w, c_prev=730.0)
    u = (sol.c - LIM.c_min) / (LIM.c_max - LIM.c_min)
    J, z = COST.evaluate(u, x0, w, (730.0 - LIM.c_min) / (LIM.c_max - LIM.c_min))
    assert sol.success
    assert J == pytest.approx(sol.cost, rel=1e-6)


def _n1_optimum(x0, u_prev):
    # N = 1: J(u) = ((k z + c v)/m)^2 + rho (u - u_prev)^2 with c = c_min + span u: a parabola in u
    m, k, span, rho = SEAT.mass_kg, SEAT.k_N_per_m, COST.span, COST.rho
    z, v = x0
    u = (rho * u_prev - (k * z + LIM.c_min * v) * v * span / m**2) / (span**2 * v**2 / m**2 + rho)
    u = float(np.clip(u, 0.0, 1.0))
    c = LIM.c_min + span * u
    return u, ((k * z + c * v) / m) ** 2 + rho * (u - u_prev) ** 2


@pytest.mark.parametrize("x0", [(0.01, 0.05), (-0.02, 0.3), (0.03, -0.02)])
def test_exhaustive_search_finds_closed_form_optimum(x0):
    # known optimum (module-independent closed form); the bound |z_1| <= 7 cm is inactive here
    u_star, J_star = _n1_optimum(x0, 0.5)
    u, J, info = exhaustive_grid_search(COST, x0, np.array([0.3]), 0.5)
    assert info["feasible"] == info["grid_size"]
    assert J == pytest.approx(J_star, rel=1e-9, abs=1e-14)
    assert u[0] == pytest.approx(u_star, abs=1e-5)


def test_multistart_finds_global_minimum_of_multimodal_function():
    # Rastrigin-like function on the unit box, 5 x 5 local minima per dimension, global min 0 at 0.3
    def f(u):
        d = u - 0.3
        return float(np.sum(20 * d**2 - np.cos(2 * np.pi * 5 * d) + 1)), np.ones(1)

    rng = np.random.default_rng(1)
    u, J, n_ok = multistart_local(f, list(rng.uniform(0, 1, (40, 3))), 3)
    assert n_ok == 40
    assert J == pytest.approx(0.0, abs=1e-10)
    np.testing.assert_allclose(u, 0.3, atol=1e-5)
    # a single start far from 0.3 gets stuck in a local minimum: the multi-start is what finds it
    _, J1, _ = multistart_local(f, [np.full(3, 0.95)], 3)
    assert J1 > 0.1


def test_blocked_grid_respects_stroke_bound():
    # a state driving into the bound (7 % of the blocked grid feasible): the returned sequence
    # keeps |z_i| <= z_lim, the bound is active, and IPOPT reaches the same cost (tol 1e-6)
    x0, w = (0.06, 0.3), np.full(10, 1.0)
    u, J, info = blocked_grid_search(COST, x0, w, 0.5)
    assert 0 < info["feasible"] < info["grid_size"]
    _, z = COST.evaluate(u, x0, w, 0.5)
    assert np.max(np.abs(z)) <= 0.07 * (1 + 1e-9)
    assert np.max(np.abs(z)) == pytest.approx(0.07, rel=1e-6)
    u2, J2, _ = global_search(COST, x0, w, 0.5, starts=4)
    assert J2 <= J * (1 + 1e-12)
    sol = preset("nmpc", horizon=10, seat=SEAT, limits=LIM).solve(x0, w, c_prev=LIM.c_min + 0.5 * COST.span)
    J_ip, _ = COST.evaluate((sol.c - LIM.c_min) / COST.span, x0, w, 0.5)
    assert J_ip == pytest.approx(J2, rel=1e-5)


@pytest.mark.slow
def test_ipopt_solutions_are_global_on_sampled_problems():
    # the claim of `mpc-bench --optimality` on a small sample: IPOPT's in-loop solution within
    # 0.1 % of the best the global search finds (a local optimum would show as a larger gap)
    res = run_optimality(n_problems=12, starts=6)
    assert res.problems >= 10
    assert res.share_within_0_1_pct == 1.0
    assert res.gap_pct["max"] < 0.1
