"""Robust design over a duty cycle: one IPOPT problem over every case, exact gradients (frequency domain).

The thesis optimises the cab mounts (§4.4) and dampers (§4.3) at one operating point.  Here
the design ``z`` (the same design variables as :mod:`ride_opt.design.mounts`,
:mod:`ride_opt.design.damping` and :mod:`ride_opt.design.codesign`) is optimised over the weighted
cases of a :class:`ride_opt.design.duty_cycle.DutyCycle`.  Each case ``i`` has its own truck
(payload folded into the trailer, occupant on the seat: :func:`ride_opt.params.with_payload`,
:func:`ride_opt.params.with_occupant`), its own design space ``z -> p_i`` and its own
:class:`ride_opt.design.objective.SpectralObjective` (road PSD, speed); its ride metric ``a_i(z)``
(eq. 3.18 total, or the Wk vertical / Wd fore-aft weighted RMS) enters CasADi through the exact
adjoint callback, so the NLP::

    expected:  min_z  sum_i w_i c_i(z),          c_i(z) = 100 (a_i(z) / a_i(z_0) - 1)   [%]
    minimax:   min_{z,t} t   s.t.  c_i(z) <= t
    optional:  c_i(z) <= X   (no case worse than its baseline by more than X %)

is one ``ca.nlpsol("ipopt")`` problem with exact first derivatives (``w_i`` normalised weights,
``z_0`` the truck's own design).  The *single-point optimum* is the thesis' way: the same NLP with
the one case of :attr:`DutyCycle.single_point` (default the heaviest payload).  Baseline, single-point
and robust designs are then evaluated on every case (outside the NLP) in parallel on the project's
executor (:func:`ride_opt.runtime.executors.map_ordered`).
"""

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ride_opt.design.duty_cycle import DutyCase, DutyCycle
from ride_opt.design.objective import SpectralObjective
from ride_opt.design.space import IPOPT_OPTIONS, DesignSpace
from ride_opt.errors import ParameterError
from ride_opt.params import TruckParameters
from ride_opt.units import MPH, G

KINDS = ("mounts", "damping", "codesign")
DUTY_IPOPT_OPTIONS = {"ipopt.tol": 1e-7, "ipopt.acceptable_tol": 1e-5, "ipopt.acceptable_iter": 5,
                      "ipopt.max_iter": 150}
"""Tolerances of the duty-cycle NLP: its objective is in % (a change of 1e-7 % is far below the
0.03 % accuracy of the frequency grid, :data:`ride_opt.design.objective.DESIGN_FREQUENCIES_HZ`)."""


@dataclass(frozen=True)
class DesignKind:
    """What is designed: the design space of a truck (one per feasible branch) and its own design.

    Attributes
    ----------
    name : {"mounts", "damping", "codesign"}
    cab : {"rear", "full"}
        Mounts only.
    stroke_limited : bool
        Co-design: every case's RMS seat stroke may not exceed its baseline's (as :func:`ride_opt.design.codesign.codesign`).
    options : dict
        ``bounds`` (mounts, :class:`ride_opt.design.mounts.MountBounds`) or ``c_range`` (damping).
    """

    name: str
    cab: str = "rear"
    stroke_limited: bool = False
    options: dict = field(default_factory=dict)

    def spaces(self, truck: TruckParameters) -> "list[DesignSpace]":
        """The design space(s) on ``truck`` (the two branches of eq. 4.6-4.7 for the full cab)."""
        if self.name == "mounts":
            from ride_opt.design.mounts import default_bounds, mount_spaces

            return mount_spaces(truck, self.cab, self.options.get("bounds") or default_bounds(truck))
        if self.name == "damping":
            from ride_opt.design.damping import (
                DEFAULT_RANGE_N_S_PER_M,
                cab_damping_space,
            )

            return [cab_damping_space(truck, self.options.get("c_range", DEFAULT_RANGE_N_S_PER_M))]
        from ride_opt.design.codesign import codesign_space

        return [codesign_space(truck, self.options.get("bounds"))]

    def baseline_z(self, truck: TruckParameters) -> np.ndarray:
        """The truck's own design (its mounts / dampers)."""
        if self.name == "mounts":
            return np.array([truck.u, -truck.i])
        if self.name == "damping":
            return np.array([truck.c_cf, truck.c_cr])
        return np.array([truck.u, -truck.i, truck.c_cr, truck.c_s])

    def to_dict(self) -> dict:
        """Name, cab and options as plain data."""
        return {"name": self.name, "cab": self.cab, "stroke_limited": self.stroke_limited,
                "options": {k: (v.to_dict() if hasattr(v, "to_dict") else v) for k, v in self.options.items()}}


def design_kind(name: str, cab: str = "rear", **options: object) -> DesignKind:
    """A :class:`DesignKind`: ``"mounts"`` (``cab`` rear or full), ``"damping"`` (full cab) or ``"codesign"``.

    Parameters
    ----------
    name : {"mounts", "damping", "codesign"}
    cab : {"rear", "full"}
    **options
        ``bounds`` or ``c_range``.

    Returns
    -------
    DesignKind
    """
    if name not in KINDS:
        raise ParameterError("design", name, "one of " + ", ".join(KINDS))
    if cab not in ("rear", "full"):
        raise ParameterError("cab", cab, "'rear' or 'full'")
    return DesignKind(name, cab if name == "mounts" else ("full" if name == "damping" else "rear"),
                      name == "codesign", dict(options))


@dataclass
class CaseModel:
    """One case ready for the NLP: its truck, design spaces, objective and baseline ride."""

    case: DutyCase
    truck: TruckParameters
    spaces: list
    objective: SpectralObjective
    baseline_metric: float
    baseline_stroke_m: float


def metric_of(ms: Any, metric: str) -> Any:
    """The ride metric in g from the channel mean squares (numbers or CasADi): eq. 3.18 total, Wk or Wd."""
    sqrt = ca.sqrt if isinstance(ms, (ca.MX, ca.SX, ca.DM)) else np.sqrt
    if metric == "total":
        return sqrt(ms[0] + ms[1]) / G
    return sqrt(ms[0] if metric == "vertical" else ms[1]) / G


def case_models(cycle: DutyCycle, truck: TruckParameters, kind: DesignKind) -> "list[CaseModel]":
    """Trucks, design spaces and objectives of every case, with the baseline ride (the truck's own design).

    Parameters
    ----------
    cycle : DutyCycle
    truck : TruckParameters
        The base truck (its ``m_load`` is replaced by each case's payload).
    kind : DesignKind

    Returns
    -------
    list of CaseModel
    """
    out = []
    for c in cycle.cases:
        tr = c.truck(truck)
        obj = SpectralObjective(c.road, c.speed_mph * MPH)
        ms = obj.mean_squares(obj_p(tr))
        out.append(CaseModel(c, tr, kind.spaces(tr), obj, float(metric_of(ms, cycle.metric)), float(np.sqrt(ms[2]))))
    return out


def obj_p(truck: TruckParameters) -> np.ndarray:
    """The model's parameter vector of ``truck`` (:func:`ride_opt.models.truck.parameter_vector`)."""
    from ride_opt.models.truck import parameter_vector

    return parameter_vector(truck)


def change_expressions(models: "list[CaseModel]", metric: str, branch: int, z: object) -> "tuple[list, list]":
    """Per-case change % ``c_i(z)`` and mean squares as CasADi expressions of ``z`` (one branch)."""
    changes, mss = [], []
    for m in models:
        ms = m.objective.casadi_function()(m.spaces[branch].p_of_z(z))
        changes.append(100.0 * (metric_of(ms, metric) / m.baseline_metric - 1.0))
        mss.append(ms)
    return changes, mss


def duty_objective_function(models: "list[CaseModel]", weights: "list[float]", metric: str = "total",
                            branch: int = 0) -> ca.Function:
    """``z -> sum_i w_i c_i(z)`` as a CasADi Function (exact adjoint Jacobian), for tests and studies.

    Parameters
    ----------
    models : list of CaseModel
    weights : list of float
        Normalised weights.
    metric : str
    branch : int
        Design-space branch.

    Returns
    -------
    casadi.Function
    """
    z = ca.MX.sym("z", models[0].spaces[branch].n)
    changes, _ = change_expressions(models, metric, branch, z)
    return ca.Function("duty_expected_change", [z], [sum(w * c for w, c in zip(weights, changes))])


@dataclass(frozen=True)
class DutySolve:
    """The best start of a duty-cycle NLP.

    Attributes
    ----------
    z : ndarray
    objective_pct : float
        Its objective (expected or worst change %) from the NLP.
    status : {"converged", "no_start_converged"}
    starts : tuple of dict
        Every start: ``z0``, ``z``, ``objective_pct``, IPOPT ``status``, ``success``, ``iterations``, ``branch``.
    branch : int
    wall_s, cpu_s : float
    """

    z: np.ndarray
    objective_pct: float
    status: str
    starts: tuple
    branch: int
    wall_s: float
    cpu_s: float

    @property
    def n_converged(self) -> int:
        """Starts IPOPT solved (at a feasible point)."""
        return sum(1 for s in self.starts if s["success"])

    def to_dict(self) -> dict:
        """Plain data (JSON)."""
        return {"z": self.z.tolist(), "objective_pct": self.objective_pct, "status": self.status,
                "n_converged": self.n_converged, "n_starts": len(self.starts), "branch": self.branch,
                "starts": list(self.starts), "wall_s": self.wall_s, "cpu_s": self.cpu_s}


def _generic_starts(space: DesignSpace, z0: np.ndarray, extra: "list", n: int) -> "list[np.ndarray]":
    cand = [np.asarray(z, float) for z in extra] + [np.asarray(z0, float)]
    lo, hi = space.lower, space.upper
    for f in (0.5, 0.25, 0.75, 0.9, 0.1):
        cand.append(lo + f * (hi - lo))
    feasible = [c for c in cand if space.feasible(np.clip(c, lo, hi), 1e-6)]
    if space.n == 2 and len(feasible) < n:
        from ride_opt.design.mounts import feasible_grid_points

        pts = feasible_grid_points(space)
        feasible += pts[max(1, len(pts) // (n + 1))::max(1, len(pts) // (n + 1))]
    return feasible[:n] or cand[:n]


def solve_duty(models: "list[CaseModel]", weights: "list[float]", metric: str = "total", objective: str = "expected",
               max_worsening_pct: "float | None" = None, stroke_limited: bool = False, starts: "list | None" = None,
               n_starts: int = 3, options: "dict | None" = None) -> DutySolve:
    """Solve the duty-cycle NLP (module docstring) over ``models`` from several starts on every branch.

    Parameters
    ----------
    models : list of CaseModel
    weights : list of float
        Normalised case weights.
    metric : {"total", "vertical", "longitudinal"}
    objective : {"expected", "minimax"}
    max_worsening_pct : float, optional
        ``c_i(z) <= X`` for every case.
    stroke_limited : bool
        RMS seat stroke of every case <= its baseline's.
    starts : list of array_like, optional
        Tried first (e.g. the single-point optimum), then the baseline and points of the box.
    n_starts : int
        Starts per branch.
    options : dict, optional
        IPOPT options over :data:`ride_opt.design.space.IPOPT_OPTIONS` and :data:`DUTY_IPOPT_OPTIONS`.

    Returns
    -------
    DutySolve
        ``status`` ``"no_start_converged"`` when no start ended with IPOPT success at a feasible point
        (``z`` is then the best failed start, never to be reported as an optimum without the flag).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    opts = {**IPOPT_OPTIONS, **DUTY_IPOPT_OPTIONS, **(options or {})}
    records = []
    for branch, space in enumerate(models[0].spaces):
        n = space.n
        zs = ca.MX.sym("zs", n)
        z = zs * ca.DM(space.scale)
        changes, mss = change_expressions(models, metric, branch, z)
        g, gl, gu = [], [], []
        if space.g_of_z is not None:
            g.append(space.g_of_z(z))
            gl += list(space.g_lower)
            gu += list(space.g_upper)
        if stroke_limited:
            for m, ms in zip(models, mss):
                g.append(ca.sqrt(ms[2]))
                gl.append(0.0)
                gu.append(m.baseline_stroke_m)
        if max_worsening_pct is not None:
            g += changes
            gl += [-np.inf] * len(changes)
            gu += [float(max_worsening_pct)] * len(changes)
        f: Any
        if objective == "minimax":
            t = ca.MX.sym("t")
            x = ca.vertcat(zs, t)
            f = t
            g += [c - t for c in changes]
            gl += [-np.inf] * len(changes)
            gu += [0.0] * len(changes)
        else:
            x = zs
            f = sum(w * c for w, c in zip(weights, changes))
        nlp = {"x": x, "f": f, "g": ca.vertcat(*g)} if g else {"x": x, "f": f}
        solver = ca.nlpsol("duty_cycle", "ipopt", nlp, opts)
        change_fn = ca.Function("changes", [zs], [ca.vertcat(*changes)])
        z_base = np.clip(np.asarray(_baseline_z(models[0], space), float), space.lower, space.upper)
        for z_init in _generic_starts(space, z_base, list(starts or []), n_starts):
            z_init = np.clip(z_init, space.lower, space.upper)
            lbx, ubx, x0 = space.lower / space.scale, space.upper / space.scale, z_init / space.scale
            if objective == "minimax":
                t_init = float(np.max(np.array(change_fn(x0)).ravel()))
                lbx, ubx, x0 = np.append(lbx, -1e3), np.append(ubx, 1e3), np.append(x0, t_init)
            args = {"x0": x0, "lbx": lbx, "ubx": ubx}
            if g:
                args.update(lbg=np.array(gl, float), ubg=np.array(gu, float))
            sol = solver(**args)
            st = solver.stats()
            zopt = np.array(sol["x"]).ravel()[:n] * space.scale
            ch = np.array(change_fn(zopt / space.scale)).ravel()
            obj_val = float(np.max(ch)) if objective == "minimax" else float(np.dot(weights, ch))
            feasible = space.feasible(zopt, 1e-6) and (max_worsening_pct is None
                                                      or bool(np.all(ch <= max_worsening_pct + 1e-6)))
            records.append({"z0": z_init.tolist(), "z": zopt.tolist(), "objective_pct": obj_val,
                            "status": st.get("return_status", "?"),
                            "success": bool(st.get("success", False)) and feasible,
                            "iterations": int(st.get("iter_count", -1)), "branch": branch})
    ok = [r for r in records if r["success"]]
    best = min(ok or records, key=lambda r: r["objective_pct"])
    return DutySolve(np.array(best["z"]), best["objective_pct"], "converged" if ok else "no_start_converged",
                     tuple(records), best["branch"], time.perf_counter() - t0, time.process_time() - c0)


def _baseline_z(model: CaseModel, space: DesignSpace) -> np.ndarray:
    names = space.names
    tr = model.truck
    table = {"front_mount_m": tr.u, "rear_mount_m": -tr.i, "c_cf": tr.c_cf, "c_cr": tr.c_cr, "c_s": tr.c_s}
    return np.array([table[n] for n in names])


# ---------------------------------------------------------------------------- evaluation on every case
def _evaluate_case(job: tuple) -> "list[dict]":
    """Ride of one case at several designs (module level: runs in a worker process).

    ``job = (trucks, road, speed_m_s)``; returns the :class:`ObjectiveValue` dicts in order.
    """
    trucks, road, speed = job
    obj = SpectralObjective(road, speed)
    return [obj.evaluate(tr).to_dict() for tr in trucks]


@dataclass(frozen=True)
class DesignEvaluation:
    """A design evaluated on every case of a duty cycle.

    Attributes
    ----------
    label : str
        ``"baseline"``, ``"single_point_optimum"`` or ``"robust_optimum"``.
    z : dict
        Design variables by name.
    per_case : tuple of dict
        Case fields (``name``, ``payload`` preset or kg, ``road``, ``speed_mph``, ``occupant_kg``,
        ``weight``) with ``baseline_g``, ``value_g`` (the metric), ``total_g``, ``vertical_g``,
        ``longitudinal_g``, ``rms_seat_stroke_m`` and ``change_pct`` = 100 (value / baseline - 1),
        negative = better.
    expected_change_pct : float
        Weighted mean of ``change_pct``.
    worst_case_change_pct : float
        Its maximum over the cases.
    status : str
        IPOPT status of the design's solve (``"baseline"`` for the baseline).
    """

    label: str
    z: dict
    per_case: tuple
    expected_change_pct: float
    worst_case_change_pct: float
    status: str
    solve: "DutySolve | None" = None

    def to_dict(self) -> dict:
        """Plain data (JSON): ``per_case``, ``expected_change_pct``, ``worst_case_change_pct``, ``z``, ``status``."""
        out = {"z": dict(self.z), "per_case": [dict(r) for r in self.per_case],
               "expected_change_pct": self.expected_change_pct, "worst_case_change_pct": self.worst_case_change_pct,
               "status": self.status}
        if self.solve is not None:
            out["optimisation"] = self.solve.to_dict()
        return out


def evaluate_designs(models: "list[CaseModel]", metric: str, designs: "dict[str, tuple]",
                     workers: "int | None" = 1) -> "dict[str, DesignEvaluation]":
    """Evaluate designs on every case, the cases in parallel on :func:`ride_opt.runtime.executors.map_ordered`.

    Parameters
    ----------
    models : list of CaseModel
    metric : str
    designs : dict
        ``{label: (z, branch, status, solve)}``.
    workers : int, optional
        Worker processes (1: this process; None: all cores).

    Returns
    -------
    dict of DesignEvaluation
    """
    from ride_opt.runtime.executors import map_ordered

    labels = list(designs)
    jobs = [([m.spaces[designs[k][1]].truck(designs[k][0]) for k in labels], m.case.road, m.case.speed_mph * MPH)
            for m in models]
    runs = map_ordered(_evaluate_case, jobs, workers=workers, label="duty-cycle cases")
    out = {}
    for j, k in enumerate(labels):
        z, branch, status, solve = designs[k]
        rows = []
        for m, r in zip(models, runs):
            v = r[j]
            value = {"total": v["total_g"], "vertical": v["vertical_g"], "longitudinal": v["longitudinal_g"]}[metric]
            rows.append({**m.case.fields(), "baseline_g": m.baseline_metric, "value_g": value,
                         "total_g": v["total_g"], "vertical_g": v["vertical_g"],
                         "longitudinal_g": v["longitudinal_g"], "rms_seat_stroke_m": v["rms_seat_stroke_m"],
                         "change_pct": 100.0 * (value / m.baseline_metric - 1.0)})
        ch = np.array([r["change_pct"] for r in rows])
        w = np.array([r["weight"] for r in rows])
        names = models[0].spaces[branch].names
        out[k] = DesignEvaluation(k, dict(zip(names, map(float, z))), tuple(rows), float(np.dot(w, ch)),
                                  float(np.max(ch)), status, solve)
    return out


@dataclass(frozen=True)
class DutyCycleStudy:
    """Baseline, single-point optimum and robust optimum of a design over a duty cycle.

    Attributes
    ----------
    kind : DesignKind
    cycle : DutyCycle
    baseline, single_point_optimum, robust_optimum : DesignEvaluation
    sensitivity : dict or None
        :func:`payload_sensitivity` (when computed).
    parameters : dict
        Truck, cycle, design and solver settings used.
    wall_s, cpu_s : float
        Of the optimisation (both solves and the evaluations; this process).
    """

    kind: DesignKind
    cycle: DutyCycle
    baseline: DesignEvaluation
    single_point_optimum: DesignEvaluation
    robust_optimum: DesignEvaluation
    parameters: dict
    wall_s: float
    cpu_s: float
    sensitivity: "dict | None" = None

    @property
    def converged(self) -> bool:
        """Both solves converged."""
        return self.single_point_optimum.status == "converged" and self.robust_optimum.status == "converged"

    def to_dict(self) -> dict:
        """Plain data (JSON): ``robust_optimum`` and ``single_point_optimum`` with ``per_case``, ``baseline``, etc."""
        out = {"design": self.kind.to_dict(), "duty_cycle": self.cycle.name, "metric": self.cycle.metric,
               "objective": self.cycle.objective, "max_worsening_pct": self.cycle.max_worsening_pct,
               "single_point_case": self.cycle.single_point,
               "change_sign": "change % = 100 (design - baseline) / baseline per case, negative = better",
               "baseline": self.baseline.to_dict(), "single_point_optimum": self.single_point_optimum.to_dict(),
               "robust_optimum": self.robust_optimum.to_dict(), "parameters": self.parameters,
               "wall_s": self.wall_s, "cpu_s": self.cpu_s}
        if self.sensitivity is not None:
            out["payload_sensitivity"] = self.sensitivity
        return out


def optimize_duty_cycle(cycle: DutyCycle, truck: TruckParameters, kind: DesignKind, n_starts: int = 3,
                        workers: "int | None" = 1) -> DutyCycleStudy:
    """Single-point optimum (at ``cycle.single_point``) and robust optimum over all cases, evaluated on every case.

    Parameters
    ----------
    cycle : DutyCycle
    truck : TruckParameters
        Base truck (its own design is the baseline).
    kind : DesignKind
    n_starts : int
        IPOPT starts per branch of each solve.
    workers : int, optional
        Processes of the per-case evaluation (1: this process).

    Returns
    -------
    DutyCycleStudy
    """
    t0, c0 = time.perf_counter(), time.process_time()
    models = case_models(cycle, truck, kind)
    k_sp = [m.case.name for m in models].index(cycle.single_point)
    sp = solve_duty([models[k_sp]], [1.0], cycle.metric, "expected", None, kind.stroke_limited, n_starts=n_starts)
    rob = solve_duty(models, [m.case.weight for m in models], cycle.metric, cycle.objective, cycle.max_worsening_pct,
                     kind.stroke_limited, starts=[sp.z], n_starts=n_starts)
    z0 = _baseline_z(models[0], models[0].spaces[0])
    ev = evaluate_designs(models, cycle.metric, {"baseline": (z0, 0, "baseline", None),
                                                 "single_point_optimum": (sp.z, sp.branch, sp.status, sp),
                                                 "robust_optimum": (rob.z, rob.branch, rob.status, rob)}, workers)
    params = {"truck": truck.to_dict(), "duty_cycle": cycle.to_dict(), "design": kind.to_dict(),
              "spaces": [s.to_dict() for s in models[0].spaces], "objective": models[0].objective.to_dict(),
              "ipopt": {**IPOPT_OPTIONS, **DUTY_IPOPT_OPTIONS}, "n_starts": n_starts,
              "case_trucks": [{"case": m.case.name, "m_tr": m.truck.m_tr, "I_tr": m.truck.I_tr, "l": m.truck.l,
                               "m_s": m.truck.m_s} for m in models]}
    return DutyCycleStudy(kind, cycle, ev["baseline"], ev["single_point_optimum"], ev["robust_optimum"], params,
                          time.perf_counter() - t0, time.process_time() - c0)


def payload_sensitivity(study: DutyCycleStudy, truck: TruckParameters, n: int = 6,
                        workers: "int | None" = 1) -> dict:
    """How the designs and the thesis-style optimum depend on the payload.

    For ``n`` payloads from empty to the heaviest of the cycle (:func:`ride_opt.params.block_payload`):
    the change % of the single-point and robust designs vs the baseline on each road of the cycle (at the
    road's first case's speed and occupant), and the single-point optimum re-optimised at each payload on
    the single-point case's road and speed (one start from the single-point optimum).

    Parameters
    ----------
    study : DutyCycleStudy
    truck : TruckParameters
    n : int
    workers : int, optional

    Returns
    -------
    dict
        ``payload_kg``, ``roads`` ``{road: {"speed_mph", "single_point_change_pct", "robust_change_pct"}}``,
        ``reoptimised`` ``{"z": [[...], ...], "names", "status"}``.
    """
    from ride_opt.params import block_payload

    cyc, kind = study.cycle, study.kind
    heaviest = max(c.payload.mass_kg for c in cyc.cases)
    masses = np.linspace(0.0, heaviest, int(n))
    roads: dict[str, DutyCase] = {}
    for c in cyc.cases:
        roads.setdefault(c.road, c)
    cases = [DutyCase(f"{m:.0f} kg/{r}", block_payload(float(m)), r, c.speed_mph, c.occupant_kg, 1.0)
             for r, c in roads.items() for m in masses]
    sub = DutyCycle("sensitivity", tuple(cases), cyc.metric, "expected", None, cases[0].name)
    models = case_models(sub, truck, kind)
    sp, rob = study.single_point_optimum, study.robust_optimum
    ev = evaluate_designs(models, cyc.metric, {
        "single_point": (np.array(list(sp.z.values())), sp.solve.branch if sp.solve else 0, sp.status, None),
        "robust": (np.array(list(rob.z.values())), rob.solve.branch if rob.solve else 0, rob.status, None)}, workers)
    out_roads = {}
    for k, (r, c) in enumerate(roads.items()):
        sl = slice(k * masses.size, (k + 1) * masses.size)
        out_roads[r] = {"speed_mph": c.speed_mph, "occupant_kg": c.occupant_kg,
                        "single_point_change_pct": [x["change_pct"] for x in ev["single_point"].per_case[sl]],
                        "robust_change_pct": [x["change_pct"] for x in ev["robust"].per_case[sl]]}
    spc = cyc.single_point_case
    reopt, status = [], []
    for m in masses:
        one = DutyCycle("one", (DutyCase("one", block_payload(float(m)), spc.road, spc.speed_mph, spc.occupant_kg, 1.0),),
                        cyc.metric, "expected", None, "one")
        mod = case_models(one, truck, kind)
        s = solve_duty(mod, [1.0], cyc.metric, "expected", None, kind.stroke_limited,
                       starts=[np.array(list(sp.z.values()))], n_starts=1)
        reopt.append(s.z.tolist())
        status.append(s.status)
    return {"payload_kg": masses.tolist(), "roads": out_roads,
            "reoptimised": {"case": {"road": spc.road, "speed_mph": spc.speed_mph, "occupant_kg": spc.occupant_kg},
                            "names": list(sp.z), "z": reopt, "status": status,
                            "n_converged": sum(1 for s in status if s == "converged")},
            "payload_model": "block_payload: CG 2.29 m behind the hitch (Fig. G.17), spread over 4.58 m"}
