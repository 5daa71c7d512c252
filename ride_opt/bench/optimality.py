"""Global-optimality check of the IPOPT seat MPC (thesis §5.9, app. E; cost E.9, dynamics E.8, bound E.12).

The thesis solved the MPC with ``fmincon`` and suspected local optima.  This module samples MPC
problems -- the state ``(z, v)``, the preview ``w_0..w_{N-1}`` and the previous damping; half where
the predicted stroke comes nearest the bound, half at random -- from closed-loop runs of :class:`ride_opt.control.mpc.controller.SeatMPC` (preset ``nmpc``) (1-d.o.f. nonlinear seat driven
by the recorded seat-mount acceleration of the 15-d.o.f. truck, gravel 40 mph and smooth highway
60 mph), keeps the damping sequence IPOPT returned in the loop (warm started, as used) and
compares its cost with an independent global search of the same problem:

* the cost is re-evaluated here in numpy, independently of the CasADi model: the exact ZOH map
  ``Phi(c) = exp(A(c) h)`` in closed form from the eigenvalues of ``A(c)`` (complex square root,
  tested against :func:`scipy.linalg.expm`), ``J = sum a_i^2 + rho sum (u_i - u_{i-1})^2`` with
  ``a_i = -(k z_i + c_i v_i)/m`` and the hard bound ``|z_i| <= z_lim``, ``i = 1..N``;
* ``N <= 4``: **exhaustive search** over a fine grid of damping sequences (``grid_levels[N]``
  levels per step from ``c_min`` to ``c_max``, all ``G^N`` sequences), then SLSQP polishing of
  the best grid points;
* ``N > 4`` (10): a **fine grid on a reduced parameterisation** (damping held over the blocks
  ``BLOCKS_10`` = 1, 1, 2, 3, 3 steps, 9 levels each: 59 049 sequences) polished by SLSQP in the
  full ``N`` dimensions, plus **many-start local search** (SLSQP from constant sequences at
  ``c_min``, ``c_passive``, ``c_max`` and ``starts`` random sequences).  No branch-and-bound.

The gap is ``100 (J(c_ipopt) - J*) / J*`` with ``J*`` the best cost the search found
(negative when IPOPT beat the search).  Steps where the loop used the soft (exact-penalty)
problem or the safe law are excluded and counted.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import scipy.optimize

from ride_opt import validation as val

if TYPE_CHECKING:
    from ride_opt.control.base import SeatMeasurement

__all__ = ["SeatCost", "exhaustive_grid_search", "blocked_grid_search", "multistart_local", "global_search",
           "sample_problems", "run_optimality", "OptimalityResult", "format_optimality", "BLOCKS_10",
           "GRID_LEVELS"]

#: grid levels per step for the exhaustive search
GRID_LEVELS = {1: 201, 2: 101, 3: 41, 4: 21}
#: reduced parameterisation for N = 10: steps per block
BLOCKS_10 = (1, 1, 2, 3, 3)


class SeatCost:
    """The MPC cost E.9 (+ damping-step regularisation) and predicted strokes, in numpy.

    Parameters
    ----------
    seat : SeatParameters
    limits : DamperLimits
    dt : float
    z_lim : float
    rate_weight : float
        ``rho`` of the damping-step term on the normalised damping (as the NMPC, 1e-4).
    """

    def __init__(self, seat, limits, dt, z_lim, rate_weight=1e-4):
        self.m, self.k = seat.mass_kg, seat.k_N_per_m
        self.c_min, self.c_max = limits.c_min, limits.c_max
        self.span = self.c_max - self.c_min
        self.h = float(dt)
        self.z_lim = float(z_lim)
        self.rho = float(rate_weight)

    def zoh(self, c: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``Phi`` (..., 2, 2) and ``Gamma`` (..., 2) of the seat with damping ``c`` held (eq. E.8)."""
        c = np.asarray(c, dtype=float)
        a, b, h = self.k / self.m, c / self.m, self.h
        alpha = -b / 2
        q = (alpha * alpha - a).astype(complex)
        s = np.sqrt(q)
        sh = s * h
        small = np.abs(sh) < 1e-6
        ch = np.cosh(sh)
        S = np.where(small, h * (1 + q * h * h / 6), np.sinh(sh) / np.where(small, 1.0, s))
        e = np.exp(alpha * h)
        # exp(A h) = e^{alpha h} [cosh(s h) I + sinh(s h)/s (A - alpha I)],  A = [[0, 1], [-a, -b]]
        P = np.empty(c.shape + (2, 2))
        P[..., 0, 0] = (e * (ch + S * (-alpha))).real
        P[..., 0, 1] = (e * S).real
        P[..., 1, 0] = (e * S * (-a)).real
        P[..., 1, 1] = (e * (ch + S * (-b - alpha))).real
        # Gamma = A^{-1} (Phi - I) B, B = [0, -1],  A^{-1} = (1/a) [[-b, -1], [a, 0]]
        r0, r1 = -P[..., 0, 1], -(P[..., 1, 1] - 1.0)
        G = np.empty(c.shape + (2,))
        G[..., 0] = (-b * r0 - r1) / a
        G[..., 1] = r0
        return P, G

    def rollout_tables(self, P: npt.NDArray[np.float64], G: npt.NDArray[np.float64], x0: tuple[float, float],
                       w: npt.NDArray[np.float64], u_prev: float, idx: npt.NDArray[np.int64],
                       levels_u: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Cost and max |z|/z_lim of many sequences given as level indices ``idx`` (B, N)."""
        B, N = idx.shape
        z = np.full(B, float(x0[0]))
        v = np.full(B, float(x0[1]))
        J = np.zeros(B)
        zmax = np.zeros(B)
        c_lv = self.c_min + self.span * levels_u
        up = np.full(B, u_prev)
        for i in range(N):
            li = idx[:, i]
            ci = c_lv[li]
            a_i = -(self.k * z + ci * v) / self.m
            ui = levels_u[li]
            J += a_i * a_i + self.rho * (ui - up) ** 2
            up = ui
            Pi, Gi = P[li], G[li]
            z, v = (Pi[:, 0, 0] * z + Pi[:, 0, 1] * v + Gi[:, 0] * w[i],
                    Pi[:, 1, 0] * z + Pi[:, 1, 1] * v + Gi[:, 1] * w[i])
            zmax = np.maximum(zmax, np.abs(z) / self.z_lim)
        return J, zmax

    def evaluate(self, u: npt.ArrayLike, x0: tuple[float, float], w: npt.NDArray[np.float64],
                 u_prev: float) -> tuple[float, npt.NDArray[np.float64]]:
        """Cost and predicted strokes ``z_1..z_N`` of one normalised sequence ``u`` (N,)."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        c = self.c_min + self.span * u
        P, G = self.zoh(c)
        z, v = float(x0[0]), float(x0[1])
        J, zs = 0.0, np.empty(u.size)
        up = u_prev
        for i in range(u.size):
            a_i = -(self.k * z + c[i] * v) / self.m
            J += a_i * a_i + self.rho * (u[i] - up) ** 2
            up = u[i]
            z, v = (P[i, 0, 0] * z + P[i, 0, 1] * v + G[i, 0] * w[i], P[i, 1, 0] * z + P[i, 1, 1] * v + G[i, 1] * w[i])
            zs[i] = z
        return J, zs


def multistart_local(fun_cons: Callable[..., Any], starts: Sequence[npt.NDArray[np.float64]] | npt.NDArray[np.float64],
                     n: int) -> tuple[npt.NDArray[np.float64], float, int]:
    """SLSQP from each start in the unit box; return ``(best_u, best_J, n_feasible_runs)``.

    ``fun_cons(u) -> (J, g)`` with ``g >= 0`` the feasibility margins.
    """
    best_u, best_J, n_ok = None, np.inf, 0
    cache: dict[Any, Any] = {}

    def ev(u: Any) -> Any:
        key = u.tobytes()
        if key not in cache:
            if len(cache) > 4096:
                cache.clear()
            cache[key] = fun_cons(u)
        return cache[key]

    cons = {"type": "ineq", "fun": lambda u: ev(np.asarray(u, dtype=float))[1]}
    for u0 in starts:
        res = scipy.optimize.minimize(lambda u: ev(np.asarray(u, dtype=float))[0], np.clip(u0, 0, 1),
                                      method="SLSQP", bounds=[(0.0, 1.0)] * n, constraints=[cons],
                                      options={"maxiter": 200, "ftol": 1e-14})
        u = np.clip(res.x, 0.0, 1.0)
        J, g = fun_cons(u)
        if np.min(g) >= -1e-9:
            n_ok += 1
            if J < best_J:
                best_u, best_J = u, J
    return best_u, best_J, n_ok  # type: ignore[return-value]


def _fun_cons(cost, x0, w, u_prev):
    def f(u: Any) -> Any:
        J, zs = cost.evaluate(u, x0, w, u_prev)
        r = zs / cost.z_lim
        return J, np.concatenate([1.0 - r, 1.0 + r])
    return f


def exhaustive_grid_search(cost: SeatCost, x0: tuple[float, float], w: npt.ArrayLike, u_prev: float,
                           levels: Any | None = None, polish: int = 5) -> tuple[npt.NDArray[np.float64], float,
                           dict[str, float]]:
    """All ``G^N`` damping sequences on a grid of ``G`` levels, best feasible ones polished by SLSQP.

    Returns
    -------
    (u, J, info) : best normalised sequence, its cost, and ``{"grid_size", "grid_best", "feasible"}``.
    """
    w = np.asarray(w, dtype=float)
    N = w.size
    G = levels or GRID_LEVELS.get(N, 11)
    lv = np.linspace(0.0, 1.0, G)
    P, Gm = cost.zoh(cost.c_min + cost.span * lv)
    idx = np.stack(np.meshgrid(*[np.arange(G)] * N, indexing="ij"), axis=-1).reshape(-1, N)
    J, zmax = cost.rollout_tables(P, Gm, x0, w, u_prev, idx, lv)
    return _finish(cost, x0, w, u_prev, J, zmax, lambda sel: lv[idx[sel]], polish, G ** N)


def blocked_grid_search(cost: SeatCost, x0: tuple[float, float], w: npt.ArrayLike, u_prev: float,
                        blocks: tuple[int, int, int, int, int] = BLOCKS_10, levels: int = 9,
                        polish: int = 5) -> tuple[npt.NDArray[np.float64], float, dict[str, float]]:
    """Grid over damping held constant on ``blocks`` (reduced parameterisation), polished in full N."""
    w = np.asarray(w, dtype=float)
    N = w.size
    if sum(blocks) != N:
        raise ValueError(f"blocks {blocks} do not sum to N = {N}")
    lv = np.linspace(0.0, 1.0, levels)
    P, Gm = cost.zoh(cost.c_min + cost.span * lv)
    nb = len(blocks)
    bidx = np.stack(np.meshgrid(*[np.arange(levels)] * nb, indexing="ij"), axis=-1).reshape(-1, nb)
    idx = np.repeat(bidx, blocks, axis=1)
    J, zmax = cost.rollout_tables(P, Gm, x0, w, u_prev, idx, lv)
    return _finish(cost, x0, w, u_prev, J, zmax, lambda sel: lv[idx[sel]], polish, levels ** nb)


def _finish(cost, x0, w, u_prev, J, zmax, seqs, polish, size):
    feas = zmax <= 1.0
    info = {"grid_size": int(size), "feasible": int(feas.sum()), "grid_best": None}
    if not feas.any():
        return None, np.inf, info
    Jf = np.where(feas, J, np.inf)
    order = np.argsort(Jf)[:polish]
    order = order[np.isfinite(Jf[order])]
    info["grid_best"] = float(Jf[order[0]])
    starts = seqs(order)
    u, Jp, _ = multistart_local(_fun_cons(cost, x0, w, u_prev), starts, w.size)
    if u is None or Jp > Jf[order[0]]:
        return starts[0], float(Jf[order[0]]), info
    return u, float(Jp), info


def global_search(cost: SeatCost, x0: tuple[float, float], w: npt.ArrayLike, u_prev: float, starts: int = 20,
                  seed: int | None = 0) -> tuple[npt.NDArray[np.float64], float, str]:
    """Independent global search of one MPC problem (see module notes). Returns ``(u, J, method)``."""
    w = np.asarray(w, dtype=float)
    N = w.size
    if N <= 4:
        u, J, _ = exhaustive_grid_search(cost, x0, w, u_prev)
        return u, J, f"exhaustive grid {GRID_LEVELS.get(N, 11)}^{N} + SLSQP polish"
    blocks = BLOCKS_10 if N == 10 else _blocks(N)
    u, J, _ = blocked_grid_search(cost, x0, w, u_prev, blocks=blocks)
    rng = np.random.default_rng(seed)
    st = [np.full(N, f) for f in (0.0, (cost.c_max * 0.5 - cost.c_min) / cost.span, 1.0)] + \
         list(rng.uniform(0.0, 1.0, (starts, N)))
    um, Jm, _ = multistart_local(_fun_cons(cost, x0, w, u_prev), st, N)
    if Jm < J:
        u, J = um, Jm
    return u, J, f"blocked grid {tuple(blocks)} x 9 levels + SLSQP polish + {starts + 3}-start SLSQP"


def _blocks(N):
    base = [1, 1] + [2] * max(0, (N - 2) // 2)
    base[-1] += N - sum(base)
    return tuple(base)


@dataclass
class SampledProblem:
    road: str
    horizon: int
    step: int
    x0: tuple
    preview: list
    c_prev: float
    c_ipopt: list
    status: str
    soft: bool


def sample_problems(n_per_run: Any, horizons: Any = (3, 4, 10),
                    roads: Any = (("gravel", 40.0), ("smooth_highway", 60.0)),
                    duration_s: float = 10.0, seed: int | None = 0, dt: float = 0.01, z_lim: float = 0.07) -> Any:
    """Closed-loop NMPC runs (1-d.o.f. seat, truck preview); ``n_per_run`` steps of each.

    Half of the steps are those where IPOPT's predicted stroke comes closest to ``z_lim`` (the
    stroke bound makes the problem non-convex), half are drawn uniformly at random from the rest.

    Returns
    -------
    (problems, seat, limits)
        A list of :class:`SampledProblem` (with the in-loop IPOPT solution), the seat and the
        damper limits used.
    """
    from ride_opt.analysis.seat_loop import simulate_seat
    from ride_opt.analysis.simulate import record_seat_mount_acceleration
    from ride_opt.control.base import DamperLimits
    from ride_opt.control.registry import build_controller
    from ride_opt.models.seat import SeatParameters

    seat = SeatParameters()
    limits = DamperLimits(c_min=seat.c_min, c_max=seat.c_max, c_passive=seat.c_passive)
    cost = SeatCost(seat, limits, dt, z_lim)
    rng = np.random.default_rng(seed)
    out = []
    for r, (road, speed) in enumerate(roads):
        base = record_seat_mount_acceleration(road, speed, duration_s, seed=seed + r, dt=dt)  # type: ignore[operator]
        for N in horizons:
            ctl = build_controller("nmpc", seat, dt=dt, horizon=N, z_lim=z_lim, limits=limits)
            rec: list[Any] = []
            orig_step = ctl.step

            def step(meas: SeatMeasurement, ctl: Any = ctl, rec: Any = rec, N: Any = N, road: Any = road) -> Any:
                c_prev = ctl._c_last
                c0 = orig_step(meas)
                s = ctl.last_solution
                rec.append(SampledProblem(road, N, len(rec), (meas.stroke, meas.stroke_rate),
                                          ctl.padded_preview(meas.preview).tolist(), float(c_prev),
                                          np.asarray(s.c, dtype=float).tolist(), s.status, bool(s.soft)))
                return c0

            ctl.step = step  # type: ignore[method-assign]  # records each solved problem
            simulate_seat(ctl, base, dt, seat=seat)
            cand = rec[50:]
            # half of the picks where IPOPT's predicted stroke comes closest to the bound (where a
            # non-convex problem would show local optima), half uniformly at random from the rest
            reach = np.array([np.max(np.abs(cost.evaluate((np.asarray(p.c_ipopt) - cost.c_min) / cost.span, p.x0,
                                                          p.preview, (p.c_prev - cost.c_min) / cost.span)[1]))
                              for p in cand])
            n_near = n_per_run // 2
            near = list(np.argsort(-reach)[:n_near])
            rest = np.setdiff1d(np.arange(len(cand)), near)
            picks = near + list(rng.choice(rest, size=n_per_run - n_near, replace=False))
            out += [cand[i] for i in sorted(picks)]
    return out, seat, limits


@dataclass
class OptimalityResult:
    """Result of :func:`run_optimality` (``to_dict()`` is the ``--json`` output)."""

    problems: int
    horizon: list
    gap_pct: dict
    share_within_0_1_pct: float
    method: str
    per_horizon: dict = field(default_factory=dict)
    excluded: dict = field(default_factory=dict)
    search_better_than_ipopt: int = 0
    ipopt_better_than_search: int = 0
    bound_active: int = 0
    wall_s: float = 0.0
    cases: list = field(default_factory=list)

    def to_dict(self, cases: bool = False) -> dict[str, Any]:
        d = asdict(self)
        if not cases:
            d.pop("cases")
        return {"optimality": d}


def _stats(g):
    g = np.asarray(g, dtype=float)
    if g.size == 0:
        return {"median": None, "p95": None, "max": None}
    return {"median": float(np.median(g)), "p95": float(np.percentile(g, 95)), "max": float(g.max())}


def run_optimality(n_problems: int = 264, horizons: Any = (3, 4, 10), quick: bool = False, starts: int = 20,
                   seed: int | None = 0, progress: Any | None = None) -> OptimalityResult:
    """Sample ``n_problems`` MPC problems and compare IPOPT with the global search (module notes).

    ``n_problems`` is split evenly over the two roads and ``horizons`` (rounded up).  ``quick``
    halves the multi-start count.
    """
    n_problems = val.positive_int("problems", n_problems)
    t0 = time.perf_counter()
    runs = 2 * len(horizons)
    n_per = -(-n_problems // runs)
    probs, seat, limits = sample_problems(n_per, horizons=horizons, seed=seed)
    if progress:
        progress(f"sampled {len(probs)} problems from {runs} closed-loop runs in {time.perf_counter() - t0:.1f} s")
    cost = SeatCost(seat, limits, 0.01, 0.07)
    gaps, per, cases = [], {}, []  # type: ignore[var-annotated]
    excluded = {"soft_or_safe_law": 0, "ipopt_infeasible_in_numpy_model": 0, "search_found_nothing": 0}
    better = worse = active = 0
    methods = {}
    for j, p in enumerate(probs):
        if p.soft or not p.status.startswith(("Solve_Succeeded", "Solved_To_Acceptable")):
            excluded["soft_or_safe_law"] += 1
            continue
        u_ip = (np.asarray(p.c_ipopt) - cost.c_min) / cost.span
        u_prev = (p.c_prev - cost.c_min) / cost.span
        J_ip, z_ip = cost.evaluate(u_ip, p.x0, p.preview, u_prev)
        if np.max(np.abs(z_ip)) > cost.z_lim * (1 + 1e-4):
            excluded["ipopt_infeasible_in_numpy_model"] += 1
            continue
        u_g, J_g, meth = global_search(cost, p.x0, np.asarray(p.preview), u_prev,
                                       starts=starts // 2 if quick else starts, seed=seed + j)  # type: ignore[operator]
        methods[p.horizon] = meth
        if u_g is None:
            excluded["search_found_nothing"] += 1
            continue
        _, z_g = cost.evaluate(u_g, p.x0, p.preview, u_prev)
        if np.max(np.abs(z_g)) > 0.999 * cost.z_lim:
            active += 1
        J_star = min(J_g, J_ip)
        gap = 100.0 * (J_ip - J_g) / max(J_g, 1e-300)
        better += J_g < J_ip * (1 - 1e-9)
        worse += J_ip < J_g * (1 - 1e-9)
        gaps.append(gap)
        per.setdefault(p.horizon, []).append(gap)
        cases.append({"road": p.road, "horizon": p.horizon, "step": p.step, "J_ipopt": J_ip, "J_search": J_g,
                      "J_best": J_star, "gap_pct": gap})
        if progress and (j + 1) % 40 == 0:
            progress(f"{j + 1}/{len(probs)} problems compared")
    g = np.asarray(gaps)
    return OptimalityResult(
        problems=int(g.size), horizon=sorted(per), gap_pct=_stats(g),
        share_within_0_1_pct=float(np.mean(g <= 0.1)) if g.size else 0.0,
        method="; ".join(f"N = {N}: {m}" for N, m in sorted(methods.items()))
        + ". Problems (state, preview, previous damping) and IPOPT's in-loop (warm-started) solution sampled "
          "(half nearest the stroke bound, half at random) from closed-loop NMPC runs (1-d.o.f. seat, 15-d.o.f. truck preview) on gravel 40 mph and smooth "
          "highway 60 mph; cost re-evaluated in numpy (closed-form ZOH); gap = 100 (J_ipopt - J_search)/J_search",
        per_horizon={str(N): dict(_stats(v), problems=len(v), share_within_0_1_pct=float(np.mean(np.asarray(v) <= 0.1)))
                     for N, v in sorted(per.items())},
        excluded=excluded, search_better_than_ipopt=int(better), ipopt_better_than_search=int(worse),
        bound_active=int(active), wall_s=time.perf_counter() - t0, cases=cases)


def format_optimality(res: OptimalityResult) -> str:
    """Plain-text summary of an :class:`OptimalityResult`."""
    g = res.gap_pct
    lines = [f"global-optimality check: {res.problems} MPC problems, horizons {res.horizon}",
             f"gap of IPOPT vs global search, %: median {g['median']:.2e}, p95 {g['p95']:.2e}, max {g['max']:.2e}",
             f"share within 0.1 %: {100 * res.share_within_0_1_pct:.1f} %",
             f"search better than IPOPT: {res.search_better_than_ipopt}; IPOPT better than search: "
             f"{res.ipopt_better_than_search}; stroke bound active at the optimum: {res.bound_active}",
             f"excluded: {res.excluded}"]
    for N, s in res.per_horizon.items():
        lines.append(f"  N = {N}: {s['problems']} problems, gap median {s['median']:.2e} %, p95 {s['p95']:.2e} %, "
                     f"max {s['max']:.2e} %, within 0.1 %: {100 * s['share_within_0_1_pct']:.1f} %")
    lines += [f"method: {res.method}", f"wall time {res.wall_s:.1f} s"]
    return "\n".join(lines)
