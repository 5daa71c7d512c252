"""Peer comparison: the seat-MPC NLP in do-mpc and rockit, interleaved with ours in one process.

The NLP (thesis app. E, :mod:`ride_opt.control.mpc.problem`): seat state ``x = [z, v]``, decision
``u_i in [0, 1]`` with damping ``c_i = c_min + (c_max - c_min) u_i``, the exact ZOH step of the seat
with ``c`` held (eq. E.8, :func:`ride_opt.control.mpc.seat_step.seat_zoh_step_expr`), cost
``sum_i a_i^2 + rate_weight sum_i (u_i - u_{i-1})^2`` with ``a_i = -(k z_i + c_i v_i) / m`` (eq. E.9) and
``u_{-1}`` the damping applied last, and the hard stroke bound ``|z_i| <= z_lim`` for ``i = 1..N``
(E.12).  It is written here once more in each peer's own API:

* **do-mpc** -- a discrete-time ``Model`` (rhs: the ZOH step), ``MPC`` with ``n_horizon = N``,
  ``t_step = dt``, ``lterm = a^2``, ``rterm u = rate_weight``, bounds on ``u`` and ``z`` and the
  terminal bounds on ``z`` equal to the path bounds; solved by ``make_step`` (do-mpc's warm start:
  the previous primal solution).
* **rockit** -- an ``Ocp`` with the same discrete dynamics (``set_next``; the damping applied last is
  a third state ``u_last`` with ``u_last+ = u``, so ``sum (u - u_last)^2`` is the rate term),
  ``MultipleShooting(N)``, IPOPT, called through ``Ocp.to_function`` (rockit's fast path for a
  control loop; warm start: the previous primal solution).

Each peer is run as configured by its documentation with IPOPT ``tol = 1e-8`` (print off).  rockit is
run once more with ``expand = True`` (its NLP expanded from MX to SX, the one option a user tuning
for speed sets first), so the ratio is reported against its faster configuration too; do-mpc builds
its NLP in SX already (``expand`` changes nothing there, measured), so it runs once.

The inputs are recorded from our ``nmpc_sqp`` closed loop on gravel at 40 mph (state, padded
preview, damping applied last, per step); every tool then solves every recorded step, interleaved
(per step: each tool once, the order rotated by one tool per step), timed with
``time.process_time`` (CPU of the whole process: every thread) beside ``time.perf_counter``.  The
replay is repeated (fresh warm starts each time) and the median over repeats of each tool's median
and p99 per step is reported; our solvers are then timed once more each alone (interleaved, they
take more CPU per step; the caches IPOPT's solves leave behind are the likely cause, not measured).
Control differences are against ``nmpc_sqp`` on the steps both solved the hard problem; the cost
of every plan is evaluated by one function (:class:`PlanEvaluator`), never taken from the tool (it
is checked against the cost ``nmpc_sqp`` reports on the steps it solved the hard problem).

Table columns: ``x sqp`` / ``x rti`` the CPU-time ratio of the medians to ``nmpc_sqp`` /
``nmpc_rti``; ``max|dc0|`` the largest ``|c_0 - c_0(nmpc_sqp)|``; ``dJ/J`` the relative cost
difference (largest and median absolute value); ``lower`` the steps whose plan costs less than
``nmpc_sqp``'s by more than 1e-6 relative, ``l+feas`` those of them whose plan keeps
``|z_i| <= z_lim`` exactly; ``z excess`` the largest ``max_i |z_i| / z_lim - 1`` of the plans.
IPOPT's default ``bound_relax_factor = 1e-8`` lets a peer's plan pass the stroke bound by up to
1e-8 m (``z excess`` 1.4e-7), which lowers its cost where the bound is active (``lower`` without
``l+feas``); a lower feasible plan is another local minimum of the non-convex NLP.

Usage::

    python benchmarks/bench_peers.py                        # N = 10 and 50, 3 s of gravel, 3 repeats
    python benchmarks/bench_peers.py --quick --json out.json

A peer that is not installed (``pip install 'ride-opt[peers]'``) is named and skipped; the command
exits 1 when no peer can run.  Timing is measured here, never asserted in tests.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field

import casadi as ca
import numpy as np

from ride_opt.analysis.seat_loop import simulate_seat
from ride_opt.bench.mpc_suite import synthetic_seat_mount_acceleration
from ride_opt.control.mpc.problem import SeatMPCProblem
from ride_opt.control.mpc.seat_step import seat_zoh_step_expr, seat_zoh_step_function
from ride_opt.control.registry import build_controller
from ride_opt.errors import ParameterError
from ride_opt.machine import machine_info, machine_line

#: IPOPT options of both peers: tolerance 1e-8 on IPOPT's scaled NLP error (IPOPT option ``tol``), output off
PEER_IPOPT = {"ipopt.tol": 1e-8, "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False}
#: road of the recorded closed loop (problems/mpc/gravel_40mph_n10.toml's road and speed)
ROAD, SPEED_MPH = "gravel", 40.0
#: our solvers compared ("ours" = the first: the reference of the control and cost differences)
OURS = ("nmpc_sqp", "nmpc_rti")


@dataclass(frozen=True)
class RecordedStep:
    """One recorded control step: what the controller saw and what it applied.

    Attributes
    ----------
    x0 : ndarray
        Stroke (m) and stroke rate (m/s).
    preview : ndarray
        The preview padded to the horizon, m/s^2.
    c_prev : float
        Damping applied at the previous step, N s/m (``c_passive`` at the first).
    c_applied : float
        Damping the closed loop applied at this step, N s/m.
    """

    x0: np.ndarray
    preview: np.ndarray
    c_prev: float
    c_applied: float


@dataclass
class Answer:
    """One tool's answer to one step: the plan (N s/m per step), status, solved flag, the cost the tool
    reports (ours only) and its times."""

    c: np.ndarray
    status: str
    solved: bool
    cost: float | None = None
    cpu_s: float = 0.0
    wall_s: float = 0.0


def _check_problem(pr: SeatMPCProblem) -> None:
    """The peers are written for the plain NLP only (cost E.9, no blocking, no stroke penalty)."""
    if pr.cost != "accel" or pr.blocks is not None or pr.stroke_weight > 0 or pr.terminal_weight > 0:
        raise ParameterError("problem", pr.to_dict(), "the acceleration cost E.9 without blocking, "
                             "stroke penalty or terminal cost (the NLP written in the peers)")


def record_closed_loop(horizon: int, seconds: float, seed: int) -> list:
    """Run our ``nmpc_sqp`` closed loop (1-d.o.f. seat, gravel 40 mph) and record every step's inputs.

    Returns
    -------
    list of RecordedStep
    """
    ctl = build_controller(OURS[0], horizon=horizon)
    dt = ctl.problem.dt
    w = synthetic_seat_mount_acceleration(ROAD, SPEED_MPH, seconds, seed, dt)
    steps = []
    step = ctl.step

    def recording(meas):
        c_prev = steps[-1].c_applied if steps else ctl.limits.c_passive
        c = step(meas)
        steps.append(RecordedStep(np.array([meas.stroke, meas.stroke_rate]), ctl.padded_preview(meas.preview),
                                  float(c_prev), float(c)))
        return c

    ctl.step = recording
    simulate_seat(ctl, w, dt)
    return steps


class PlanEvaluator:
    """The NLP's cost and stroke bound evaluated for any plan (one definition for every tool).

    ``cost = sum_i a_i^2 + rate_weight sum_i (u_i - u_{i-1})^2`` along the ZOH prediction of the plan
    (module notes), ``stroke_excess = max_i |z_i| / z_lim - 1`` (``<= 0``: feasible).
    """

    def __init__(self, problem: SeatMPCProblem):
        self.pr = problem
        self._step = seat_zoh_step_function(problem.seat, problem.dt, problem.limits.c_max)

    def __call__(self, c, x0, preview, c_prev):
        pr, lim = self.pr, self.pr.limits
        m, k, span = pr.seat.mass_kg, pr.seat.k_N_per_m, lim.c_max - lim.c_min
        u = (np.asarray(c, float) - lim.c_min) / span
        u_last = (c_prev - lim.c_min) / span
        x = np.asarray(x0, float)
        cost, zmax = 0.0, 0.0
        for i in range(pr.horizon):
            cost += ((k * x[0] + c[i] * x[1]) / m) ** 2 + pr.rate_weight * (u[i] - u_last) ** 2
            x = np.array(self._step(x, c[i], preview[i])).ravel()
            zmax = max(zmax, abs(x[0]))
            u_last = u[i]
        return cost, zmax / pr.z_lim - 1.0


class OursTool:
    """One of our presets answering the recorded steps through ``SeatMPC.solve``."""

    def __init__(self, preset: str, horizon: int):
        self.name = preset
        self.ctl = build_controller(preset, horizon=horizon)
        self.problem = self.ctl.problem

    def reset(self):
        self.ctl.reset()

    def solve(self, st: RecordedStep) -> Answer:
        sol = self.ctl.solve(st.x0, st.preview, c_prev=st.c_prev)
        return Answer(sol.c, sol.status, sol.success and not sol.soft, sol.cost)


def _u(pr, c):
    lim = pr.limits
    return (c - lim.c_min) / (lim.c_max - lim.c_min)


def _c(pr, u):
    lim = pr.limits
    return lim.c_min + (lim.c_max - lim.c_min) * np.asarray(u, float).ravel()


def build_do_mpc(problem: SeatMPCProblem):
    """The NLP as a do-mpc ``MPC`` (module notes); returns ``(mpc, tvp_template)``."""
    import do_mpc

    _check_problem(problem)
    pr, seat, lim = problem, problem.seat, problem.limits
    N = pr.horizon
    model = do_mpc.model.Model("discrete", "SX")
    z, v = model.set_variable("_x", "z"), model.set_variable("_x", "v")
    u = model.set_variable("_u", "u")
    w = model.set_variable("_tvp", "w")
    c = lim.c_min + (lim.c_max - lim.c_min) * u
    nxt = seat_zoh_step_expr(ca.vertcat(z, v), c, w, seat, pr.dt, lim.c_max)
    model.set_rhs("z", nxt[0])
    model.set_rhs("v", nxt[1])
    model.set_expression("accel", -(seat.k_N_per_m * z + c * v) / seat.mass_kg)
    model.setup()
    mpc = do_mpc.controller.MPC(model)
    s = mpc.settings
    s.n_horizon, s.t_step, s.n_robust, s.store_full_solution = N, pr.dt, 0, False
    s.nlpsol_opts = dict(PEER_IPOPT)
    mpc.set_objective(lterm=model.aux["accel"] ** 2, mterm=ca.DM(0))
    mpc.set_rterm(u=pr.rate_weight)
    mpc.bounds["lower", "_u", "u"], mpc.bounds["upper", "_u", "u"] = 0.0, 1.0
    mpc.bounds["lower", "_x", "z"], mpc.bounds["upper", "_x", "z"] = -pr.z_lim, pr.z_lim
    mpc.terminal_bounds["lower", "z"], mpc.terminal_bounds["upper", "z"] = -pr.z_lim, pr.z_lim
    tvp = mpc.get_tvp_template()
    mpc.set_tvp_fun(lambda t: tvp)
    mpc.setup()
    return mpc, tvp


class DoMPCTool:
    """do-mpc answering the recorded steps through ``MPC.make_step``."""

    def __init__(self, problem: SeatMPCProblem):
        self.name = "do-mpc"
        self.pr = problem
        self.mpc, self._tvp = build_do_mpc(problem)
        self._fresh = True

    def reset(self):
        """A new ``MPC`` object: no warm start, no stored history."""
        self.mpc, self._tvp = build_do_mpc(self.pr)
        self._fresh = True

    def solve(self, st: RecordedStep) -> Answer:
        mpc, N = self.mpc, self.pr.horizon
        for i in range(N + 1):
            self._tvp["_tvp", i, "w"] = st.preview[min(i, N - 1)]
        u_prev = np.array([[_u(self.pr, st.c_prev)]])
        x0 = st.x0.reshape(2, 1)
        if self._fresh:           # do-mpc's documented start: initial guess from x0 and u0
            mpc.x0, mpc.u0 = x0, u_prev
            mpc.set_initial_guess()
            self._fresh = False
        mpc.u0 = u_prev           # the rate term's u_{-1}: the damping applied last (recorded)
        mpc.make_step(x0)
        stats = mpc.solver_stats
        u = np.array([float(mpc.opt_x_num["_u", i, 0][0]) for i in range(N)])
        return Answer(_c(self.pr, u), str(stats["return_status"]), bool(stats["success"]))


def build_rockit(problem: SeatMPCProblem, expand: bool = False):
    """The NLP as a rockit ``Ocp`` (module notes) and its ``to_function``:
    ``(x0, u_prev, w[1 x N], X_guess[3 x N+1], U_guess[1 x N]) -> (U, X)``."""
    import rockit

    _check_problem(problem)
    pr, seat, lim = problem, problem.seat, problem.limits
    N = pr.horizon
    ocp = rockit.Ocp(T=N * pr.dt)
    z, v, u_last = ocp.state(), ocp.state(), ocp.state()
    u = ocp.control()
    w = ocp.parameter(grid="control")
    x0, u_prev = ocp.parameter(2), ocp.parameter()
    c = lim.c_min + (lim.c_max - lim.c_min) * u
    nxt = seat_zoh_step_expr(ca.vertcat(z, v), c, w, seat, pr.dt, lim.c_max)
    ocp.set_next(z, nxt[0])
    ocp.set_next(v, nxt[1])
    ocp.set_next(u_last, u)
    a = -(seat.k_N_per_m * z + c * v) / seat.mass_kg
    ocp.add_objective(ocp.sum(a ** 2 + pr.rate_weight * (u - u_last) ** 2))
    ocp.subject_to(0 <= (u <= 1))
    ocp.subject_to(-pr.z_lim <= (z <= pr.z_lim), include_first=False)   # i = 1..N
    ocp.subject_to(ocp.at_t0(z) == x0[0])
    ocp.subject_to(ocp.at_t0(v) == x0[1])
    ocp.subject_to(ocp.at_t0(u_last) == u_prev)
    ocp.method(rockit.MultipleShooting(N=N))
    ocp.solver("ipopt", dict(PEER_IPOPT, **({"expand": True} if expand else {})))
    for par, val0 in ((w, np.zeros(N)), (x0, np.zeros(2)), (u_prev, 0.0)):
        ocp.set_value(par, val0)          # placeholders: the Function's inputs replace them
    X = ocp.sample(ca.vertcat(z, v, u_last), grid="control")[1]
    U = ocp.sample(u, grid="control-")[1]
    W = ocp.sample(w, grid="control-")[1]
    return ocp.to_function("rockit_seat_mpc", [ocp.value(x0), ocp.value(u_prev), W, X, U], [U, X])


class RockitTool:
    """rockit answering the recorded steps through its ``to_function`` Function."""

    def __init__(self, problem: SeatMPCProblem, expand: bool = False):
        self.name = "rockit" + (" (expand)" if expand else "")
        self.pr = problem
        self.fn = build_rockit(problem, expand)
        self.reset()

    def reset(self):
        self._X = self._U = None

    def solve(self, st: RecordedStep) -> Answer:
        N = self.pr.horizon
        u_prev = _u(self.pr, st.c_prev)
        if self._X is None:        # first step: x0 held, u_prev held
            self._X = np.tile(np.r_[st.x0, u_prev][:, None], (1, N + 1))
            self._U = np.full((1, N), u_prev)
        U, X = self.fn(st.x0, u_prev, st.preview.reshape(1, N), self._X, self._U)
        stats = self.fn.stats()
        self._X, self._U = np.array(X), np.array(U)
        return Answer(_c(self.pr, self._U), str(stats["return_status"]), bool(stats["success"]))


def available_peers() -> dict:
    """``{peer: None if importable else the import error}`` for do-mpc and rockit."""
    out = {}
    for name, mod in (("do-mpc", "do_mpc"), ("rockit", "rockit")):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")      # do-mpc warns about its optional features
                __import__(mod)
            out[name] = None
        except ImportError as exc:
            out[name] = f"{type(exc).__name__}: {exc}"
    return out


def replay(tools, steps, repeat):
    """Every tool answers every step, interleaved (order rotated per step), ``repeat`` times.

    Returns ``{tool name: [list of Answer per step] per repeat}``."""
    runs = {t.name: [] for t in tools}
    for r in range(repeat):
        for t in tools:
            t.reset()
            runs[t.name].append([])
        for i, st in enumerate(steps):
            j = (i + r) % len(tools)
            for t in tools[j:] + tools[:j]:
                c0, w0 = time.process_time(), time.perf_counter()
                ans = t.solve(st)
                ans.cpu_s, ans.wall_s = time.process_time() - c0, time.perf_counter() - w0
                runs[t.name][-1].append(ans)
    return runs


@dataclass
class ToolRow:
    """One tool at one horizon: times (ms, median over repeats), statuses, differences to the reference."""

    tool: str
    horizon: int
    cpu_median_ms: float
    cpu_p99_ms: float
    wall_median_ms: float
    wall_p99_ms: float
    runs_cpu_median_ms: list
    unsolved_steps: int
    statuses: dict
    cpu_ratio_vs: dict = field(default_factory=dict)
    cpu_ratio_vs_alone: dict = field(default_factory=dict)
    max_abs_dc0_vs_ref: float | None = None
    compared_steps: int = 0
    max_rel_cost_diff_vs_ref: float | None = None
    median_rel_cost_diff_vs_ref: float | None = None
    steps_lower_cost_by_1e_6: int = 0
    steps_lower_cost_and_feasible: int = 0
    max_stroke_excess: float | None = None
    worst_steps: list = field(default_factory=list)
    solo_cpu_median_ms: float | None = None
    solo_cpu_p99_ms: float | None = None


def _stats(answers, key):
    x = 1e3 * np.array([getattr(a, key) for a in answers])
    return float(np.median(x)), float(np.percentile(x, 99))


def summarise(runs, steps, problem, horizon):
    """:class:`ToolRow` per tool; differences against ``OURS[0]`` on the first repeat's plans."""
    ev = PlanEvaluator(problem)
    ref_name = OURS[0]
    ref = runs[ref_name][0]
    ref_cost = [ev(a.c, st.x0, st.preview, st.c_prev)[0] for a, st in zip(ref, steps)]
    rows = []
    for name, reps in runs.items():
        per = [(_stats(rep, "cpu_s"), _stats(rep, "wall_s")) for rep in reps]
        first = reps[0]
        statuses = {}
        for a in first:
            statuses[a.status] = statuses.get(a.status, 0) + 1
        row = ToolRow(name, horizon, statistics.median(p[0][0] for p in per), statistics.median(p[0][1] for p in per),
                      statistics.median(p[1][0] for p in per), statistics.median(p[1][1] for p in per),
                      [p[0][0] for p in per], sum(not a.solved for a in first), statuses)
        if name != ref_name:
            both = [i for i, a in enumerate(first) if a.solved and ref[i].solved]
            row.compared_steps = len(both)
            if both:
                ev_i = [ev(first[i].c, steps[i].x0, steps[i].preview, steps[i].c_prev) for i in both]
                rel = np.array([(e[0] - ref_cost[i]) / ref_cost[i] for e, i in zip(ev_i, both)])
                row.max_abs_dc0_vs_ref = float(max(abs(first[i].c[0] - ref[i].c[0]) for i in both))
                row.max_rel_cost_diff_vs_ref = float(np.max(np.abs(rel)))
                row.median_rel_cost_diff_vs_ref = float(np.median(np.abs(rel)))
                excess = np.array([e[1] for e in ev_i])
                row.steps_lower_cost_by_1e_6 = int(np.sum(rel < -1e-6))
                row.steps_lower_cost_and_feasible = int(np.sum((rel < -1e-6) & (excess <= 0)))
                row.max_stroke_excess = float(excess.max())
                dc0 = np.array([first[i].c[0] - ref[i].c[0] for i in both])
                row.worst_steps = [{"step": both[j], "c0_ref": float(ref[both[j]].c[0]),
                                    "c0": float(first[both[j]].c[0]), "rel_cost_diff": float(rel[j]),
                                    "stroke_excess": float(excess[j])}
                                   for j in np.argsort(-np.abs(dc0))[:3]]
        rows.append(row)
    by = {r.tool: r for r in rows}
    for r in rows:
        r.cpu_ratio_vs = {o: r.cpu_median_ms / by[o].cpu_median_ms for o in OURS if o in by}
    return rows


def run_horizon(horizon, seconds, seed, repeat, peers):
    """Record, build every tool, replay interleaved, summarise; returns a JSON-ready dict."""
    t0 = time.perf_counter()
    steps = record_closed_loop(horizon, seconds, seed)
    print(f"N = {horizon}: recorded {len(steps)} steps of the {OURS[0]} closed loop "
          f"({time.perf_counter() - t0:.1f} s)", flush=True)
    tools, build = [], {}

    def add(make):
        t0 = time.perf_counter()
        tools.append(make())
        build[tools[-1].name] = time.perf_counter() - t0

    for preset in OURS:
        add(lambda: OursTool(preset, horizon))
    pr = tools[0].problem
    _check_problem(pr)
    if "do-mpc" in peers:
        add(lambda: DoMPCTool(pr))
    if "rockit" in peers:
        add(lambda: RockitTool(pr))
        add(lambda: RockitTool(pr, expand=True))
    print(f"N = {horizon}: built " + ", ".join(f"{k} {v:.1f} s" for k, v in build.items()), flush=True)
    ev = PlanEvaluator(pr)
    load0 = os.getloadavg()
    runs = replay(tools, steps, repeat)
    load1 = os.getloadavg()
    ref = runs[OURS[0]][0]
    replay_dc = max(abs(a.c[0] - st.c_applied) for a, st in zip(ref, steps))
    cost_check = max(abs(ev(a.c, st.x0, st.preview, st.c_prev)[0] - a.cost) / a.cost
                     for a, st in zip(ref, steps) if a.solved)      # the soft problem's cost has the slacks
    rows = summarise(runs, steps, pr, horizon)
    for row, tool in zip(rows, tools):     # ours once more, each alone: what the interleaving costs it
        if tool.name in OURS:
            per = [_stats(rep, "cpu_s") for rep in replay([tool], steps, repeat)[tool.name]]
            row.solo_cpu_median_ms = statistics.median(m for m, _ in per)
            row.solo_cpu_p99_ms = statistics.median(q for _, q in per)
    solo = {r.tool: r.solo_cpu_median_ms for r in rows if r.solo_cpu_median_ms is not None}
    for row in rows:
        row.cpu_ratio_vs_alone = {o: row.cpu_median_ms / m for o, m in solo.items()}
    return {"horizon": horizon, "steps": len(steps), "repeat": repeat, "seconds": seconds, "seed": seed,
            "road": ROAD, "speed_mph": SPEED_MPH, "max_abs_stroke_recorded_m": float(max(abs(s.x0[0]) for s in steps)),
            "replay_vs_closed_loop_max_abs_dc0": float(replay_dc),
            "evaluator_vs_ours_max_rel_cost": float(cost_check), "build_s": build,
            "load_before": list(load0), "load_after": list(load1), "rows": [asdict(r) for r in rows]}


def format_table(res):
    """Text table of one horizon's rows."""
    lines = [f"N = {res['horizon']}: {res['steps']} steps of {res['road']} {res['speed_mph']:.0f} mph "
             f"(seed {res['seed']}), {res['repeat']} interleaved repeats, load {res['load_before'][0]:.2f} -> "
             f"{res['load_after'][0]:.2f}; replay of nmpc_sqp vs its closed loop max|dc0| "
             f"{res['replay_vs_closed_loop_max_abs_dc0']:.1e} N s/m; cost evaluator vs nmpc_sqp's cost "
             f"{res['evaluator_vs_ours_max_rel_cost']:.1e} rel",
             f"{'tool':18s} {'CPU med':>9s} {'CPU p99':>9s} {'wall med':>9s} {'wall p99':>9s} "
             f"{'x sqp':>8s} {'x rti':>8s} {'unsolved':>8s} {'max|dc0|':>9s} {'max dJ/J':>9s} {'med dJ/J':>9s} "
             f"{'lower':>5s} {'l+feas':>6s} {'z excess':>9s}",
             f"{'':18s} {'ms':>9s} {'ms':>9s} {'ms':>9s} {'ms':>9s} {'CPU':>8s} {'CPU':>8s} {'steps':>8s} "
             f"{'N s/m':>9s}"]

    def num(x, fmt):
        return format(x, fmt) if x is not None else f"{'-':>{fmt.split('.')[0]}s}"

    for r in res["rows"]:
        rat = r["cpu_ratio_vs"]
        lines.append(f"{r['tool']:18s} {r['cpu_median_ms']:9.3f} {r['cpu_p99_ms']:9.3f} {r['wall_median_ms']:9.3f} "
                     f"{r['wall_p99_ms']:9.3f} {rat.get(OURS[0], float('nan')):8.1f} "
                     f"{rat.get(OURS[1], float('nan')):8.1f} {r['unsolved_steps']:8d} "
                     f"{num(r['max_abs_dc0_vs_ref'], '9.2e')} {num(r['max_rel_cost_diff_vs_ref'], '9.1e')} "
                     f"{num(r['median_rel_cost_diff_vs_ref'], '9.1e')} {r['steps_lower_cost_by_1e_6']:5d} "
                     f"{r['steps_lower_cost_and_feasible']:6d} "
                     f"{num(r['max_stroke_excess'], '9.1e')}")
        solo = (f"; alone (not interleaved): CPU median {r['solo_cpu_median_ms']:.3f} ms, "
                f"p99 {r['solo_cpu_p99_ms']:.3f} ms" if r["solo_cpu_median_ms"] is not None else "")
        if r["tool"] not in OURS:
            solo = "; CPU ratio to ours alone: " + ", ".join(f"{o} {x:.0f}x"
                                                             for o, x in r["cpu_ratio_vs_alone"].items())
        lines.append(f"{'':18s} statuses {r['statuses']}{solo}")
        if r["worst_steps"]:
            lines.append(f"{'':18s} largest |dc0| at steps: " + "; ".join(
                f"{w['step']} (c0 {w['c0_ref']:.2f} -> {w['c0']:.2f} N s/m, dJ/J {w['rel_cost_diff']:+.1e}, "
                f"z excess {w['stroke_excess']:+.1e})" for w in r["worst_steps"]))
    return "\n".join(lines)


def _uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError) as exc:
        return f"uptime unavailable ({exc})"


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (exit 2)."""

    def error(self, message):
        self.exit(2, f"bench_peers: error: {message}\n")


def _parse(argv):
    ap = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--horizon", type=int, action="append", help="horizon(s) N (default 10 and 50)")
    ap.add_argument("--seconds", type=float, default=None, help="closed-loop recording, s (default 3; --quick 0.5)")
    ap.add_argument("--repeat", type=int, default=None, help="interleaved replays (default 3; --quick 1)")
    ap.add_argument("--seed", type=int, default=1, help="road seed (default 1)")
    ap.add_argument("--quick", action="store_true", help="0.5 s recording, one replay")
    ap.add_argument("--json", metavar="PATH", help="write the results as JSON to PATH")
    args = ap.parse_args(argv)
    args.horizon = args.horizon or [10, 50]
    args.seconds = args.seconds if args.seconds is not None else (0.5 if args.quick else 3.0)
    args.repeat = args.repeat if args.repeat is not None else (1 if args.quick else 3)
    for h in args.horizon:
        if h < 1:
            raise ParameterError("--horizon", h, "a positive integer")
    if not args.seconds >= 0.05:
        raise ParameterError("--seconds", args.seconds, "at least 0.05 s (five control steps)")
    if args.repeat < 1:
        raise ParameterError("--repeat", args.repeat, "a positive integer")
    if args.json:
        d = os.path.dirname(os.path.abspath(args.json))
        if not os.path.isdir(d):
            raise ParameterError("--json", args.json, "a path in an existing directory")
    return args


def main(argv=None):
    try:
        args = _parse(argv)
    except ParameterError as exc:
        print(f"bench_peers: error: {exc}", file=sys.stderr)
        return 2
    peers = available_peers()
    missing = {k: v for k, v in peers.items() if v is not None}
    print(machine_line())
    print("uptime:", _uptime())
    for name, why in missing.items():
        print(f"{name}: NOT measured, not importable ({why}); pip install 'ride-opt[peers]'")
    if len(missing) == len(peers):
        print("bench_peers: no peer installed, nothing to compare", file=sys.stderr)
        return 1
    warnings.filterwarnings("ignore", module="do_mpc")
    results = []
    for N in args.horizon:
        res = run_horizon(N, args.seconds, args.seed, args.repeat, [k for k, v in peers.items() if v is None])
        results.append(res)
        print()
        print(format_table(res), flush=True)
    print("\nuptime:", _uptime())
    if args.json:
        out = {"machine": machine_info(), "peer_versions": _versions(), "missing_peers": missing,
               "peer_ipopt_options": PEER_IPOPT, "results": results}
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2, default=float)
        print(f"wrote {args.json}")
    return 0


def _versions():
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for dist in ("do-mpc", "rockit-meco", "casadi"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            out[dist] = None
    return out


if __name__ == "__main__":
    sys.exit(main())
