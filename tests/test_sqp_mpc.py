"""Fast SQP NMPC (ride_opt.control.mpc.sqp_controllers): same problem and optimum as the IPOPT NMPC."""

import casadi as ca
import numpy as np
import pytest
from _mpc_presets import preset

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration
from ride_opt.control.base import DamperLimits, SeatMeasurement
from ride_opt.control.mpc.problem import SeatMPCProblem, free_response_energy, transcribe
from ride_opt.control.mpc.seat_step import wk_discrete
from ride_opt.control.registry import build_controller, controller_names
from ride_opt.models.seat import SeatParameters, seat_discrete_function

SEAT = SeatParameters()
LIM = DamperLimits(SEAT.c_min, SEAT.c_max, SEAT.c_passive)
#: IPOPT as an independent reference: tight tolerance and no bound relaxation (its default
#: bound_relax_factor 1e-8 lets it go past active bounds, which lowers its cost by ~lambda * 1e-8)
TIGHT = {"tol": 1e-12, "bound_relax_factor": 0.0, "acceptable_tol": 1e-12, "acceptable_iter": 0, "max_iter": 200}


def _numpy_objective(u, p, N, weighted, tw, rate_weight=1e-4):
    """The MPC cost (E.9 / E.31 + rate term + W_k terminal cost) by a plain numpy forward simulation with
    the seat's matrix-exponential ZOH map (models.seat, independent of the closed form of seat_step)."""
    step = seat_discrete_function(SEAT, 0.01)
    Aw, Bw, Cw, _ = wk_discrete(0.01)
    x, xa = p[:2].copy(), p[3 + N:].copy()
    c = LIM.c_min + (LIM.c_max - LIM.c_min) * u
    J, u_last = 0.0, p[2 + N]
    for i in range(N):
        a = -(SEAT.k_N_per_m * x[0] + c[i] * x[1]) / SEAT.mass_kg
        if weighted:
            xa = Aw @ xa + Bw.ravel() * a
            J += float((Cw @ xa).item()) ** 2
        else:
            J += a * a
        J += rate_weight * (u[i] - u_last) ** 2
        u_last = u[i]
        x = np.array(step(x, c[i], p[2 + i])).ravel()
    if weighted and tw > 0:
        J += tw * float(xa @ free_response_energy(Aw, Cw) @ xa)
    return J


@pytest.mark.parametrize("weighted,form", [(False, "condensed"), (False, "stagewise"), (True, "condensed"),
                                           (True, "multiple_shooting")])
def test_transcribed_objective_equals_a_numpy_simulation(weighted, form):
    """||R||^2 of the one transcription equals the cost simulated in numpy at random points."""
    N, tw = 8, (1.0 if weighted else 0.0)
    tr = transcribe(SeatMPCProblem(seat=SEAT, limits=LIM, horizon=N, cost="wk" if weighted else "accel",
                                   terminal_weight=tw), form)
    J = ca.Function("J", [tr.y, tr.p], [tr.objective])
    sim = ca.Function("sim", [tr.y, tr.p], [tr.y_sim])
    rng = np.random.default_rng(3)
    for _ in range(5):
        p = np.concatenate([rng.normal(0, 0.02, 2), rng.normal(0, 2, N), [0.4], rng.normal(0, 1e-3, tr.nw)])
        u = rng.uniform(0, 1, N)
        y = np.zeros(tr.n_y)
        y[tr.u_index] = u
        y = np.array(sim(y, p)).ravel()          # states consistent with u (the forward simulation)
        # same value to round-off of the two ZOH maps (expm vs closed form, 1e-13 per step): 1e-10 relative;
        # weighted 1e-8 (the companion-form W_k terminal cost sums terms up to ~1e15 times the result)
        assert float(J(y, p)) == pytest.approx(_numpy_objective(u, p, N, weighted, tw), rel=1e-8 if weighted else 1e-10)


@pytest.mark.parametrize("weighted,N", [(False, 10), (True, 10), pytest.param(False, 50, marks=pytest.mark.slow)])
def test_sqp_reaches_ipopt_optimum_on_the_same_sequence(weighted, N):
    """Per step, on the input sequence of a tight-IPOPT closed loop, the SQP optimum equals IPOPT's.

    IPOPT at tol 1e-12 (no bound relaxation) is at the KKT point to ~1e-10; the SQP stops when
    its QP model predicts a decrease below 1e-12 (1 + |J|) (or ||d||_inf <= 1e-10), its QP at dual
    tolerance 1e-8.  Measured worst 2e-8 relative (N = 10), asserted 1e-7 (ten times under the
    1e-6 target).  N = 50 (stage-wise form, 2 s of gravel: stroke bounds active) also checks
    that no step needs the soft problem or the safe law where IPOPT solves the hard one."""
    kw = dict(horizon=N, dt=0.01, z_lim=0.07)
    ref_cls = "weighted_nmpc" if weighted else "nmpc"
    ipopt = build_controller(ref_cls, form="condensed", ipopt_options=TIGHT, **kw)
    sqp = build_controller("weighted_nmpc_sqp" if weighted else "nmpc_sqp", **kw)
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 2.0, 5, 0.01)
    rec = []
    solve = ipopt.solver.solve

    def recording(x0, w_prev, c_prev, xa0):
        out = solve(x0, w_prev, c_prev, xa0)
        rec.append((np.array(x0, float), w_prev.copy(), c_prev, out))
        return out

    ipopt.solver.solve = recording
    simulate_seat(ipopt, w, 0.01)
    worst = 0.0
    for x0, pv, c_prev, ref in rec:
        sol = sqp.solve(x0, pv, c_prev=c_prev)
        assert not ref.safe_law and sol.success
        worst = max(worst, abs(sol.cost - ref.cost) / abs(ref.cost))
    assert worst <= 1e-7
    d = sqp.diagnostics()
    assert d["solves"] == len(rec) and d["safe_law"] == 0 and d["fallbacks"] == 0


def test_unreachable_bound_goes_to_soft_and_is_counted():
    """Stroke already past z_lim and moving out: precheck says unreachable, the soft problem solves it."""
    ctl = build_controller("nmpc_sqp", horizon=10)
    c = ctl.step(SeatMeasurement(t=0.0, seat_accel=0.0, stroke=0.074, stroke_rate=0.5, preview=np.zeros(10)))
    d = ctl.diagnostics()
    assert d["precheck_infeasible"] == 1 and d["fallbacks"] == 1 and d["safe_law"] == 0
    assert c == pytest.approx(LIM.c_max, rel=1e-6)     # the soft optimum stops the outward motion hardest


def test_closed_loop_matches_ipopt_nmpc_on_smooth_road():
    """Closed loop (synthetic smooth highway, 3 s): same damping history as the IPOPT NMPC.

    On this road no stroke bound is active and every step's optimum is unique, so the
    histories agree to IPOPT's own accuracy (tight options; 1e-6 relative closed-loop cost)."""
    w = synthetic_seat_mount_acceleration("smooth_highway", 60.0, 3.0, 1, 0.01)
    a = simulate_seat(preset("nmpc", horizon=10, ipopt_options=TIGHT), w, 0.01)
    b = simulate_seat(build_controller("nmpc_sqp", horizon=10), w, 0.01)
    cost = [np.mean(r.seat_accel ** 2) for r in (a, b)]
    assert abs(cost[1] - cost[0]) / cost[0] <= 1e-6
    assert np.max(np.abs(a.damping - b.damping)) <= 1e-3   # N s/m, out of 73..1460


def test_registry_names():
    for name in ("nmpc_sqp", "weighted_nmpc_sqp", "nmpc_rti", "weighted_nmpc_rti"):
        assert name in controller_names()


@pytest.mark.slow
def test_closed_loop_matches_ipopt_at_n50_on_gravel():
    """N = 50 (stage-wise QP), 10 s of gravel at 40 mph (stroke bounds active, bang-bang plans):
    closed-loop cost of the SQP NMPC equals tight IPOPT's (measured equal to 1e-10; 1e-6 asserted),
    with no fallback, elastic restart or safe-law step (IPOPT solves every hard problem here)."""
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 10.0, 1, 0.01)
    a = simulate_seat(preset("nmpc", horizon=50, ipopt_options=TIGHT), w, 0.01)
    ctl = build_controller("nmpc_sqp", horizon=50)
    b = simulate_seat(ctl, w, 0.01)
    assert a.diagnostics["fallbacks"] == 0
    d = ctl.diagnostics()
    assert d["formulation"] == "stagewise"
    assert d["fallbacks"] == 0 and d["safe_law"] == 0 and d["elastic"] == 0
    assert set(d["statuses"]) <= {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
    cost = [np.mean(r.seat_accel ** 2) for r in (a, b)]
    assert abs(cost[1] - cost[0]) / cost[0] <= 1e-6


@pytest.mark.parametrize("N", [10, pytest.param(50, marks=pytest.mark.slow)])
def test_soft_problem_matches_ipopt_soft_problem(N):
    """Unreachable bound (stroke past z_lim, moving out): the exact-penalty problem's optimum equals
    IPOPT's on the same soft NLP (transcribe(soft=True); tight options; 1e-7 relative, as above)."""
    pv = 3.0 * np.sin(np.arange(N) * 0.3)
    sqp = build_controller("nmpc_sqp", horizon=N)
    ref = preset("nmpc", horizon=N, ipopt_options=TIGHT, warm_start=False)
    for x0 in ((0.074, 0.5), (-0.072, -0.2), (0.0705, 0.05)):
        a = ref.solve(x0, pv, c_prev=LIM.c_passive)
        b = sqp.solve(x0, pv, c_prev=LIM.c_passive)
        assert a.soft and b.soft and a.success and b.success
        assert abs(b.cost - a.cost) / abs(a.cost) <= 1e-7
    assert sqp.diagnostics()["safe_law"] == 0


def test_compiled_step_writes_outputs_when_a_qp_fails():
    """The generated step Function must not return early when an inner qrqp reports failure
    (CasADi's generated call sites do, unless patched): patch_qp_flags removes exactly those."""
    from ride_opt.runtime.casadi_compile import patch_qp_flags

    x = ca.MX.sym("x", 2)
    qp = ca.conic("tqp", "qrqp", {"h": ca.Sparsity.dense(2, 2), "a": ca.Sparsity.dense(1, 2)},
                  {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False})
    sol = qp(h=ca.DM.eye(2), g=x, a=ca.DM([[1, 1]]), lba=1, uba=1)
    inner = ca.Function("inner", [x], [ca.sin(x)], {"never_inline": True})
    f = ca.Function("tf", [x], [sol["x"] + inner(x)])
    cg = ca.CodeGenerator("tf.c")
    cg.add(f)
    src = cg.dump()
    out, n = patch_qp_flags(src)
    assert n == 1                                   # the one QP call site
    assert out.count(") return 1;") == src.count(") return 1;") - 1   # every other check kept


@pytest.mark.slow
def test_iteration_budget_applies_the_feasible_iterate_and_counts_it():
    """At its per-step budget (max_iter) the SQP applies its last, feasible iterate (budget_steps) instead of
    going on to the soft problem; without budget_accept those steps take the soft problem (measured at max_iter 2,
    2 s of gravel: 25 budget steps and 7 safe-law steps with it, 133 safe-law steps without)."""
    w = synthetic_seat_mount_acceleration("gravel", 40.0, 2.0, 5, 0.01)
    a = build_controller("nmpc_sqp", horizon=10, max_iter=2)
    b = build_controller("nmpc_sqp", horizon=10, max_iter=2, budget_accept=False)
    simulate_seat(a, w, 0.01)
    simulate_seat(b, w, 0.01)
    da, db = a.diagnostics(), b.diagnostics()
    assert da["budget_steps"] > 0
    assert da["budget_steps"] <= da["max_iter"]            # every budget stop counted under its status too
    # without it, a budget stop goes to the soft problem, whose own 2 iterations rarely converge: safe law
    assert db["budget_steps"] == 0 and db["safe_law"] > da["safe_law"]
