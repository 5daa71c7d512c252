"""The clairvoyant offline optimum (ride_opt.bench.clairvoyant): exact objective, passive limit, and the bound
no causal controller beats."""

import numpy as np
import pytest

from ride_opt.bench import clairvoyant as cv
from ride_opt.bench.mpc_suite import (
    G,
    MPCProblem,
    add_gain_shares,
    base_acceleration,
    run_problem,
    synthetic_seat_mount_acceleration,
    weighted_rms,
)
from ride_opt.models.seat import SeatParameters

DT = 0.01


@pytest.fixture(scope="module")
def gravel_2s():
    """2 s of the synthetic gravel seat-mount acceleration (the passive seat reaches the stops on it)."""
    return synthetic_seat_mount_acceleration("gravel", 40.0, 2.0, 3, DT)


def _numpy_replay(w, c, seat, dt=DT, substeps=4):
    """A second, loop-free replay: the seat's RK4 written again in numpy, the metric by scipy's lfilter."""
    from ride_opt.models.seat import seat_spring_force

    m, k, stop = seat.mass_kg, seat.k_N_per_m, seat.bump_stop
    z = v = 0.0
    a = np.zeros(w.size)
    h = dt / substeps
    for i in range(w.size):
        a[i] = -(seat_spring_force(z, k, stop) + c[i] * v) / m

        def f(zz, vv, ci=c[i], wi=w[i]):
            return vv, -(seat_spring_force(zz, k, stop) + ci * vv) / m - wi
        for _ in range(substeps):
            k1 = f(z, v)
            k2 = f(z + h / 2 * k1[0], v + h / 2 * k1[1])
            k3 = f(z + h / 2 * k2[0], v + h / 2 * k2[1])
            k4 = f(z + h * k3[0], v + h * k3[1])
            z += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return a


def test_nlp_metric_equals_the_independent_replay_of_its_damping(gravel_2s):
    """The NLP's objective is the benchmark metric: its optimum's value equals the numpy/scipy replay of the
    optimal damping (simulate_seat + weighted_rms) to BOUND_RTOL (IPOPT tol 1e-9 and summation order)."""
    b = cv.solve_clairvoyant(gravel_2s, DT)
    assert b.solved, b.status
    assert b.vertical_g == pytest.approx(b.replay_g, rel=cv.BOUND_RTOL)
    # and a replay sharing no code with the benchmark either (RK4 again, the tf form of the filter)
    a = _numpy_replay(gravel_2s, b.damping, SeatParameters())
    assert weighted_rms(a, DT)[0] / G == pytest.approx(b.vertical_g, rel=cv.BOUND_RTOL)
    # it gains over passive and stays within the damping bounds
    assert b.vertical_g < b.passive_g
    assert np.all(b.damping >= SeatParameters().c_min - 1e-9) and np.all(b.damping <= SeatParameters().c_max + 1e-9)


def test_settle_window_is_excluded_as_the_truck_metric_does(gravel_2s):
    """With settle_s the filter starts from rest after the window (ride_metrics_time): NLP = replay of w[n0:]."""
    b = cv.solve_clairvoyant(gravel_2s, DT, settle_s=0.5)
    assert b.solved, b.status
    a = _numpy_replay(gravel_2s, b.damping, SeatParameters())
    assert weighted_rms(a[50:], DT)[0] / G == pytest.approx(b.vertical_g, rel=cv.BOUND_RTOL)


def test_bound_reduces_to_passive_when_the_damping_bounds_collapse(gravel_2s):
    """c_min = c_max = c_passive: no freedom left, the NLP's metric is the passive run's (replayed
    independently) to BOUND_RTOL."""
    seat = SeatParameters(c_min=730.0, c_max=730.0, c_passive=730.0)
    b = cv.solve_clairvoyant(gravel_2s, DT, seat)
    assert b.solved, b.status
    assert np.all(b.damping == 730.0)
    a = _numpy_replay(gravel_2s, np.full(gravel_2s.size, 730.0), seat)
    assert b.vertical_g == pytest.approx(weighted_rms(a, DT)[0] / G, rel=cv.BOUND_RTOL)
    assert b.vertical_g == pytest.approx(b.passive_g, rel=cv.BOUND_RTOL)


def test_narrow_damping_band_bound_is_between_passive_and_the_full_band(gravel_2s):
    """A narrower admissible set can only cost: bound(full band) <= bound(narrow band) <= passive."""
    full = cv.solve_clairvoyant(gravel_2s, DT)
    narrow = cv.solve_clairvoyant(gravel_2s, DT, SeatParameters(c_min=650.0, c_max=810.0))
    assert full.vertical_g <= narrow.vertical_g * (1 + cv.BOUND_RTOL)
    assert narrow.vertical_g <= narrow.passive_g * (1 + cv.BOUND_RTOL)
    assert narrow.vertical_g < narrow.passive_g


def test_stroke_bound_is_respected_and_costs(gravel_2s):
    """z_lim_m = 4 cm: the replayed optimum keeps |z| <= 4 cm (to the RK4 replay's 1e-9 m) and is no better."""
    free = cv.solve_clairvoyant(gravel_2s, DT)
    assert free.max_stroke_m > 0.04      # the bound binds on this record
    tight = cv.solve_clairvoyant(gravel_2s, DT, z_lim_m=0.04)
    assert tight.solved, tight.status
    assert tight.max_stroke_m <= 0.04 + 1e-6
    assert tight.vertical_g >= free.vertical_g * (1 - cv.BOUND_RTOL)


CONTROLLERS = ("passive", "skyhook", "quadrant", "fuzzy", "lqg", "qp_mpc", "nmpc", "preview_mpc")


def test_no_causal_controller_beats_the_bound_on_a_short_record():
    """Every registered controller family on 3 s of the recorded gravel seat-mount acceleration: none is below
    the bound solved from the passive start only (BOUND_RTOL), and the bench's clairvoyant row needed no
    restart from a controller's damping."""
    prob = MPCProblem(name="short", road="gravel", speed_mph=40.0, duration_s=3.0, seed=2, horizon=50,
                      preview_source="truck", weighting=True, variants=CONTROLLERS)
    w, src = base_acceleration(prob)
    rows = run_problem(prob, base=(w, src), bound="on")
    b = cv.solve_clairvoyant(w, DT)
    assert b.solved, b.status
    by = {r.variant: r for r in rows}
    for name in CONTROLLERS:
        assert by[name].vertical_g >= b.vertical_g * (1 - cv.BOUND_RTOL), name
        assert by[name].gain_share_pct <= 100.0 + 1e-3, name
    assert by["clairvoyant"].vertical_g == pytest.approx(b.vertical_g, rel=cv.BOUND_RTOL)
    assert len(by["clairvoyant"].bound["starts"]) == 1      # the passive start only
    assert by["passive"].gain_share_pct == pytest.approx(0.0, abs=1e-12)
    assert by["clairvoyant"].gain_share_pct == pytest.approx(100.0)


def test_gain_share_closed_form():
    """share = 100 (passive - row) / (passive - bound); None if a value is missing or nothing is to gain."""
    assert cv.gain_share(2.0, 1.5, 1.0) == pytest.approx(50.0)
    assert cv.gain_share(2.0, 2.5, 1.0) == pytest.approx(-50.0)
    assert cv.gain_share(2.0, 1.5, None) is None
    assert cv.gain_share(2.0, 1.5, 2.0) is None


def test_unsolved_bound_gives_no_share():
    """A clairvoyant row that failed (failures = 1) sets no share (no silent use of an unsolved bound)."""
    from ride_opt.bench.mpc_suite import BenchRow

    def row(variant, g, failures=0):
        return BenchRow(problem="p", variant=variant, horizon=0, vertical_g=g, total_g=g, max_stroke_m=0.0,
                        bump_stop_contacts=0, median_solve_ms=None, p99_solve_ms=None, wall_s=0.0, fallbacks=0,
                        failures=failures)
    rows = [row("passive", 2.0), row("lqg", 1.5), row("clairvoyant", 1.0, failures=1)]
    add_gain_shares(rows)
    assert all(r.gain_share_pct is None for r in rows)
    rows[-1].failures = 0
    add_gain_shares(rows)
    assert rows[1].gain_share_pct == pytest.approx(50.0)


def test_damping_sequence_controller_replays_in_the_full_truck():
    """The player's sequence is what the truck simulator applies (clipped to the limits)."""
    from ride_opt.analysis.simulate import simulate
    from ride_opt.control.base import DamperLimits
    from ride_opt.params import load_truck

    P = load_truck("baseline_rear_cab")
    seq = np.linspace(0.0, 3000.0, 100)
    lim = DamperLimits(c_min=P.seat.c_min, c_max=P.seat.c_max, c_passive=P.seat.c_passive)
    sim = simulate(P, "gravel", 17.88, 1.0, seed=0, controller=cv.DampingSequenceController(seq, lim, DT),
                   dt=DT, settle_s=0.0)
    np.testing.assert_array_equal(sim.damping, np.clip(seq, P.seat.c_min, P.seat.c_max))


def test_bad_inputs_are_parameter_errors(gravel_2s):
    from ride_opt.errors import ParameterError

    with pytest.raises(ParameterError, match="settle_s"):
        cv.solve_clairvoyant(gravel_2s, DT, settle_s=5.0)
    with pytest.raises(ParameterError, match="base_accel"):
        cv.solve_clairvoyant([0.0, np.nan], DT)
    with pytest.raises(ParameterError, match="starts"):
        cv.solve_clairvoyant(gravel_2s, DT, starts={"x": np.ones(3)})
    with pytest.raises(ParameterError, match="bound"):
        run_problem(MPCProblem(name="p", road="gravel", speed_mph=40.0, duration_s=1.0, preview_source="synthetic",
                               variants=("passive",)), bound="maybe")


def test_substep_metric_equals_its_replay_and_the_truck_replay_is_close():
    """metric='substep' (the truck's sampling): the NLP's value = replay_substeps of its damping (BOUND_RTOL);
    replayed in the full truck the seat's reaction on the cab moves it by a few percent (2.5-3.3 % measured on
    8-10 s gravel and smooth records; asserted < 10 %), while the passive run -- whose base motion the NLP is
    given -- agrees to 0.1 % (the truck's own record, sampled the same way)."""
    from ride_opt.params import load_truck

    tb = cv.full_truck_bound(load_truck("baseline_rear_cab"), "gravel", 40.0, 4.0, 1, settle_s=1.0)
    b = tb.nlp
    assert b.solved, b.status
    assert b.metric == "substep"
    assert b.vertical_g == pytest.approx(b.replay_g, rel=cv.BOUND_RTOL)
    assert abs(tb.passive_discrepancy_pct) < 0.1
    assert abs(tb.discrepancy_pct) < 10.0
    assert tb.truck_g < tb.truck_passive_g


@pytest.mark.slow   # ~1-3 min under load: 6 s bound plus three full-truck controllers
def test_no_controller_beats_the_truck_replayed_bound():
    """Full truck, 6 s of gravel (4 s after the 2 s settle): skyhook, LQG and preview_mpc (exact preview) all stay
    above the bound's truck replay; shares below 100 %.  A physical check of the 1-d.o.f. NLP against the truck,
    with no tolerance: the first solve's replay alone let skyhook reach 101.6 % on this record (the seat's
    reaction on the cab); with the re-solve on the replay's own base motion (default base_iterations = 1)
    skyhook reaches 96.7 %, preview_mpc 94.4 % (measured)."""
    res = cv.ensemble_shares("gravel", 40.0, (0,), 6.0, controllers=("skyhook", "lqg", "preview_mpc"))
    for name, share in res.share_pct.items():
        assert share < 100.0, (name, share)
