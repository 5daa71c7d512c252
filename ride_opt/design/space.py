"""Design spaces, gradient-based optimisation (IPOPT through ``ca.nlpsol``) and grid maps.

A :class:`DesignSpace` maps a few design variables ``z`` (mount positions, damping
rates, ...) to the full CasADi parameter vector ``p`` of the 15-d.o.f. model by a CasADi
Function built once, together with general constraints ``g(z)``.  :func:`minimise`
composes it with the exact-gradient ride objective of :mod:`ride_opt.design.objective`
and solves the NLP from several starts; :func:`grid_map` evaluates the same objective on
a tensor grid (thesis Fig. 4.15/4.16/4.19/4.23), so both answer the same question.
"""

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from ride_opt.errors import ParameterError
from ride_opt.models.truck import parameter_vector
from ride_opt.params import PARAMETER_NAMES, TruckParameters
from ride_opt.units import G

if TYPE_CHECKING:
    from typing import TypeAlias

    from ride_opt.design.objective import SpectralObjective

    #: ``(name, f(z, ms) -> expression, lower, upper)``: a constraint on the ride channels (see :func:`minimise`)
    RideConstraint: TypeAlias = tuple[str, Callable[[Any, Any], Any], float, float]

IPOPT_OPTIONS: dict[str, Any] = {
    "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
    "ipopt.hessian_approximation": "limited-memory",   # the adjoint gives exact first derivatives only
    "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-7, "ipopt.max_iter": 200,
    "ipopt.mu_strategy": "adaptive",
}


@dataclass
class DesignSpace:
    """Design variables, their bounds, the map to ``p`` and the general constraints.

    Attributes
    ----------
    names : tuple of str
        Design-variable names (with units in :attr:`units`).
    lower, upper : ndarray
        Simple bounds.
    base : TruckParameters
        The truck whose other parameters are kept.
    p_of_z : casadi.Function
        ``z -> p`` (the model's parameter vector), built once.
    g_of_z : casadi.Function or None
        ``z -> g`` general constraints with bounds ``g_lower <= g <= g_upper``.
    g_names : tuple of str
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    base: TruckParameters
    p_of_z: ca.Function
    g_of_z: ca.Function | None = None
    g_lower: np.ndarray | None = None
    g_upper: np.ndarray | None = None
    g_names: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    description: str = ""
    scale: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self):
        self.lower = np.asarray(self.lower, dtype=float)
        self.upper = np.asarray(self.upper, dtype=float)
        if self.scale is None:
            self.scale = np.ones(len(self.names))
        self.scale = np.asarray(self.scale, dtype=float)
        if np.any(self.lower >= self.upper):
            k = int(np.argmax(self.lower >= self.upper))
            raise ParameterError(f"bounds.{self.names[k]}", [self.lower[k], self.upper[k]], "lower < upper")

    @property
    def n(self) -> int:
        return len(self.names)

    def p(self, z: npt.ArrayLike) -> np.ndarray:
        """Numeric parameter vector for ``z``."""
        return np.array(self.p_of_z(np.asarray(z, dtype=float))).ravel()

    def g(self, z: npt.ArrayLike) -> np.ndarray:
        return np.array(self.g_of_z(np.asarray(z, dtype=float))).ravel() if self.g_of_z is not None else np.zeros(0)

    def feasible(self, z: npt.ArrayLike, tol: float = 1e-9) -> bool:
        """Whether ``z`` satisfies the bounds and general constraints."""
        z = np.asarray(z, dtype=float)
        if np.any(z < self.lower - tol) or np.any(z > self.upper + tol):
            return False
        g = self.g(z)
        if not g.size:
            return True
        assert self.g_lower is not None and self.g_upper is not None   # set with g_of_z (build_space)
        return bool(np.all(g >= self.g_lower - tol) and np.all(g <= self.g_upper + tol))

    def truck(self, z: npt.ArrayLike) -> TruckParameters:
        """:class:`TruckParameters` at ``z`` (validated again by the dataclass)."""
        p = self.p(z)
        return self.base.with_vector(p[:len(PARAMETER_NAMES)])

    def to_dict(self) -> dict:
        return {"variables": [{"name": n, "unit": u, "lower": float(lo), "upper": float(hi)}
                              for n, u, lo, hi in zip(self.names, self.units or [""] * self.n, self.lower, self.upper)],
                "constraints": [{"name": n, "lower": float(lo), "upper": float(hi)}
                                for n, lo, hi in zip(self.g_names, self.g_lower if self.g_lower is not None else [],
                                                     self.g_upper if self.g_upper is not None else [])],
                "truck": self.base.name, "description": self.description}


def build_space(base: TruckParameters, names: Sequence[str], lower: npt.ArrayLike, upper: npt.ArrayLike,
                expressions: "dict[str, ca.SX]", z: ca.SX,
                constraints: "Sequence[tuple[str, ca.SX, float, float]]" = (), units: Sequence[str] = (),
                description: str = "", scale: "npt.ArrayLike | None" = None) -> "DesignSpace":
    """Create a :class:`DesignSpace` from symbolic expressions of ``z`` (an SX vector).

    Parameters
    ----------
    expressions : dict
        ``{parameter name: SX expression of z}``.
    constraints : sequence of (name, expression, lower, upper)
    """
    p0 = parameter_vector(base)
    entries = [ca.SX(float(v)) for v in p0]
    for key, expr in expressions.items():
        entries[PARAMETER_NAMES.index(key)] = expr
    p_expr = ca.vertcat(*entries)
    p_fn = ca.Function("p_of_z", [z], [p_expr], ["z"], ["p"])
    g_fn = None
    gl = gu = None
    gn: tuple[str, ...] = ()
    if constraints:
        gn = tuple(c[0] for c in constraints)
        g_fn = ca.Function("g_of_z", [z], [ca.vertcat(*[c[1] for c in constraints])], ["z"], ["g"])
        gl = np.array([c[2] for c in constraints], dtype=float)
        gu = np.array([c[3] for c in constraints], dtype=float)
    sc = np.ones(len(names)) if scale is None else np.asarray(scale, dtype=float)   # as DesignSpace.__post_init__
    return DesignSpace(tuple(names), np.asarray(lower, float), np.asarray(upper, float), base, p_fn, g_fn, gl, gu, gn,
                       tuple(units), description, sc)


@dataclass
class StartResult:
    """One IPOPT run of a multi-start."""

    z0: np.ndarray
    z: np.ndarray
    total_g: float
    status: str
    success: bool
    iterations: int
    wall_s: float

    def to_dict(self) -> dict:
        return {"z0": self.z0.tolist(), "z": self.z.tolist(), "total_g": self.total_g, "status": self.status,
                "success": self.success, "iterations": self.iterations, "wall_s": self.wall_s}


@dataclass
class OptimisationResult:
    """Best of a multi-start IPOPT solve.

    Attributes
    ----------
    z : ndarray
        Optimal design variables.
    total_g : float
        Objective (total weighted RMS, continuous weighting) at ``z``, g.
    starts : list of StartResult
    n_evaluations, n_gradients : int
        Objective evaluations (value / value+gradient) over all starts.
    wall_s : float
    status : str
        ``"converged"`` when at least one start ended with IPOPT success at a feasible
        point (``z`` is the best of those); ``"no_start_converged"`` otherwise: ``z`` is
        then only the best *failed* start, not an optimum.
    n_converged : int
        Starts that ended with IPOPT success at a feasible point (of ``len(starts)``).
    """

    z: np.ndarray
    total_g: float
    starts: list
    space: DesignSpace
    n_evaluations: int = 0
    n_gradients: int = 0
    wall_s: float = 0.0
    solver: dict = field(default_factory=dict)
    status: str = "converged"
    n_converged: int = 0

    @property
    def converged(self) -> bool:
        """Whether ``z`` comes from a start IPOPT solved (see :attr:`status`)."""
        return self.status == "converged"

    def status_text(self) -> str:
        """``"converged (k of n starts)"`` or ``"NO START CONVERGED (0 of n; best failed start shown)"``."""
        n = len(self.starts)
        if self.converged:
            return f"converged ({self.n_converged} of {n} starts)"
        return f"NO START CONVERGED (0 of {n}; best failed start shown: {self.starts_status()})"

    def starts_status(self) -> dict:
        """IPOPT return statuses of the starts, counted: ``{"Solve_Succeeded": 2, ...}``."""
        out: dict[str, int] = {}
        for s in self.starts:
            out[s.status] = out.get(s.status, 0) + 1
        return out

    def to_dict(self) -> dict:
        return {"z": dict(zip(self.space.names, self.z.tolist())), "total_g": self.total_g,
                "status": self.status, "n_converged": self.n_converged, "n_starts": len(self.starts),
                "start_statuses": self.starts_status(),
                "starts": [s.to_dict() for s in self.starts], "n_evaluations": self.n_evaluations,
                "n_gradients": self.n_gradients, "wall_s": self.wall_s, "solver": self.solver,
                "space": self.space.to_dict()}


def objective_expression(space: "DesignSpace", objective: "SpectralObjective", z: ca.MX) -> "tuple[ca.MX, ca.MX]":
    """Total weighted RMS (eq. 3.18) in g as a CasADi expression of ``z`` (through the adjoint callback)."""
    ms = objective.casadi_function()(space.p_of_z(z))
    return ca.sqrt(ms[0] + ms[1]) / G, ms


def minimise(space: "DesignSpace", objective: "SpectralObjective", starts: Sequence[npt.ArrayLike],
             extra_objective: "Callable[[ca.MX, ca.MX], ca.MX] | None" = None,
             extra_constraints: "Sequence[RideConstraint]" = (), options: "dict[str, Any] | None" = None
             ) -> "OptimisationResult":
    """Minimise the total weighted RMS over ``space`` with IPOPT from each start.

    Parameters
    ----------
    space : DesignSpace
    objective : SpectralObjective
    starts : sequence of array_like
        Initial points (infeasible starts are allowed; IPOPT restores feasibility).
    extra_objective : callable, optional
        ``f(z, ms) -> expression`` replacing the default total RMS (e.g. with a penalty).
    extra_constraints : sequence of (name, callable(z, ms) -> expr, lower, upper)
        Constraints on the ride channels (e.g. RMS seat stroke).
    options : dict, optional
        IPOPT options merged over :data:`IPOPT_OPTIONS`.

    Returns
    -------
    OptimisationResult
        ``status`` says whether any start converged; when none did, ``z`` is the best
        failed start and must not be reported as an optimum without that flag.
    """
    t0 = time.perf_counter()
    n0, g0 = objective.n_evaluations, objective.n_gradients
    zs = ca.MX.sym("zs", space.n)     # scaled variables z = scale * zs; MX because the callback needs MX
    z = zs * ca.DM(space.scale)
    total, ms = objective_expression(space, objective, z)
    f = total if extra_objective is None else extra_objective(z, ms)
    g_parts: list[ca.MX] = []
    gl: list[float] = []
    gu: list[float] = []
    if space.g_of_z is not None:
        assert space.g_lower is not None and space.g_upper is not None   # set with g_of_z (build_space)
        g_parts.append(space.g_of_z(z))
        gl.extend(space.g_lower)
        gu.extend(space.g_upper)
    for _, fun, lo, hi in extra_constraints:
        g_parts.append(fun(z, ms))
        gl.append(lo)
        gu.append(hi)
    nlp: dict[str, ca.MX] = {"x": zs, "f": f}
    if g_parts:
        nlp["g"] = ca.vertcat(*g_parts)
    opts = dict(IPOPT_OPTIONS)
    opts.update(options or {})
    solver = ca.nlpsol("design", "ipopt", nlp, opts)
    results = []
    for z_init in starts:
        z_init = np.clip(np.asarray(z_init, dtype=float), space.lower, space.upper)
        ts = time.perf_counter()
        args = {"x0": z_init / space.scale, "lbx": space.lower / space.scale, "ubx": space.upper / space.scale}
        if g_parts:
            args["lbg"] = np.array(gl)
            args["ubg"] = np.array(gu)
        sol = solver(**args)
        st = solver.stats()
        zopt = np.array(sol["x"]).ravel() * space.scale
        val = objective.evaluate(space.p(zopt)).total_g
        results.append(StartResult(z_init, zopt, float(val), st.get("return_status", "?"), bool(st.get("success", False)),
                                   int(st.get("iter_count", -1)), time.perf_counter() - ts))
    ok = [r for r in results if r.success and space.feasible(r.z, 1e-6)]
    best = min(ok or results, key=lambda r: r.total_g)
    return OptimisationResult(best.z.copy(), best.total_g, results, space, objective.n_evaluations - n0,
                              objective.n_gradients - g0, time.perf_counter() - t0,
                              {"name": "ipopt", "options": {k: v for k, v in opts.items()}},
                              status="converged" if ok else "no_start_converged", n_converged=len(ok))


@dataclass
class GridMap:
    """Objective on a tensor grid of two design variables (thesis Fig. 4.15/4.16/4.19/4.23).

    Attributes
    ----------
    names : (str, str)
    x, y : ndarray
        Grid values of the first and second design variable.
    total_g : ndarray, shape (len(x), len(y))
        Total weighted RMS, g (nan where infeasible).
    vertical_g, longitudinal_g : ndarray
    best : dict
        ``{"z": [x, y], "total_g": ...}`` of the best grid point.
    """

    names: tuple
    x: np.ndarray
    y: np.ndarray
    total_g: np.ndarray
    vertical_g: np.ndarray
    longitudinal_g: np.ndarray
    wall_s: float = 0.0
    parameters: dict = field(default_factory=dict)

    @property
    def normalised(self) -> np.ndarray:
        """``total_g / min(total_g)`` (Fig. 4.19 normalisation)."""
        return self.total_g / np.nanmin(self.total_g)

    @property
    def best(self) -> dict:
        k = int(np.nanargmin(self.total_g))
        a, b = np.unravel_index(k, self.total_g.shape)
        return {"z": [float(self.x[a]), float(self.y[b])], "total_g": float(self.total_g[a, b]), "index": [int(a), int(b)]}

    @property
    def spacing(self) -> tuple:
        return (float(self.x[1] - self.x[0]) if self.x.size > 1 else 0.0,
                float(self.y[1] - self.y[0]) if self.y.size > 1 else 0.0)

    def to_dict(self, values: bool = True) -> dict:
        out = {"names": list(self.names), "x": self.x.tolist(), "y": self.y.tolist(), "best": self.best,
               "spacing": list(self.spacing), "wall_s": self.wall_s, "parameters": self.parameters}
        if values:
            # None where nan (JSON null): an object array, which numpy's where() overloads do not describe
            out["total_g"] = np.where(np.isnan(self.total_g), None, self.total_g).tolist()  # type: ignore[call-overload]
        return out


def grid_map(space: "DesignSpace", objective: "SpectralObjective", n: int = 21, x: "np.ndarray | None" = None,
             y: "np.ndarray | None" = None) -> "GridMap":
    """Evaluate the objective on an ``n x n`` grid over the bounds of a 2-variable space.

    Infeasible points (general constraints violated) are ``nan``.
    """
    if space.n != 2:
        raise ParameterError("space", space.names, "a design space with two variables")
    t0 = time.perf_counter()
    xs = np.linspace(space.lower[0], space.upper[0], n) if x is None else np.asarray(x, float)
    ys = np.linspace(space.lower[1], space.upper[1], n) if y is None else np.asarray(y, float)
    shape = (xs.size, ys.size)
    tot, ver, lon = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    for a, xa in enumerate(xs):
        for b, yb in enumerate(ys):
            z = np.array([xa, yb])
            if not space.feasible(z):
                continue
            v = objective.evaluate(space.p(z))
            tot[a, b], ver[a, b], lon[a, b] = v.total_g, v.vertical_g, v.longitudinal_g
    return GridMap(tuple(space.names), xs, ys, tot, ver, lon, time.perf_counter() - t0,
                   {"n": [int(xs.size), int(ys.size)], "objective": objective.to_dict()})
