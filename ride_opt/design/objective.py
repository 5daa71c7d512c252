"""Differentiable frequency-domain ride objective for design optimisation (thesis §3.3, eq. 3.17-3.18).

The design studies of ch. 4 minimise the total weighted RMS seat acceleration
(eq. 3.18) of the linear 15-d.o.f. model on a random road.  For a road that reaches
axle ``k`` after ``tau_k = x_k / V`` the seat output ``y`` has the transfer function
``H_y(jw) = c (jwI - A)^-1 B u(w) + d u(w)`` with ``u = [e^{-jw tau}; jw e^{-jw tau}]``
(see :mod:`ride_opt.analysis.frequency`), and the weighted mean square of eq. 3.17 in its
continuous form is::

    a_w^2 = int |W(f)|^2 |H_y(j 2 pi f)|^2 S_road(f) df  ~=  sum_f omega_f |y_f|^2

with trapezoid weights ``omega_f`` on a fixed frequency grid (default 800 log-spaced
points, 0.2-40 Hz: < 0.03 % from a 40000-point reference and from
:func:`ride_opt.analysis.frequency.ride_frequency_domain`'s 3000-point grid).  A fixed grid
makes the discrete objective a smooth function of the parameters, which is what an
interior-point method needs (a grid refined around the moving modes would not be).

Gradient: exact adjoint
-----------------------------------------------
With ``x_f = R_f B u_f``, ``R_f = (jw_f I - A)^-1`` and the adjoint ``a_f = R_f^T c^T``,
``d|y_f|^2 = 2 Re(conj(y_f) (dc x_f + a_f^T dA x_f + a_f^T dB u_f + dd u_f))``, so the
gradients of the mean square with respect to the *matrices* are the rank-sums::

    G_A = 2 Re sum_f omega_f conj(y_f) a_f x_f^T,    G_B = 2 Re sum_f omega_f conj(y_f) a_f u_f^T,
    G_c = 2 Re sum_f omega_f conj(y_f) x_f^T,        G_d = 2 Re sum_f omega_f conj(y_f) u_f^T,

and the gradient with respect to the parameter vector ``p`` follows from the exact
CasADi Jacobians ``d vec(A)/dp`` etc. of :func:`ride_opt.models.truck.model_functions`.
All frequencies are evaluated at once through the eigen-decomposition of ``A``
(``R_f = V diag(1/(jw_f - lambda)) V^-1``).  One value costs ~3 ms, value + gradient ~8 ms; the
same objective written as 3000 real 60x60 ``ca.solve`` calls in an MX graph (option (a))
is two orders of magnitude slower to build and to differentiate, which is why option
(b) is used (measured in ``benchmarks/bench_design.py``).

The objective enters CasADi as a :class:`casadi.Callback` (:meth:`SpectralObjective.casadi_function`)
whose Jacobian is a second callback, so ``ca.nlpsol(..., "ipopt", ...)`` gets exact
first derivatives through any CasADi expression mapping design variables to ``p``.
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ride_opt import comfort
from ride_opt import validation as val
from ride_opt.design._blas import single_threaded_blas
from ride_opt.errors import ParameterError
from ride_opt.excitation.psd import RoadPSD, road_psd
from ride_opt.models.truck import N_P, OUT, OUTPUT_NAMES, model_functions, parameter_vector
from ride_opt.params import TruckParameters
from ride_opt.units import G, mph

RIDE_CHANNELS = (("seat_accel", "Wk"), ("seat_fore_aft_accel", "Wd"))
STROKE_CHANNEL = ("seat_stroke", None)
DESIGN_FREQUENCIES_HZ = np.geomspace(0.2, 40.0, 800)
"""Default design grid: 800 log-spaced points, 0.2-40 Hz.  Against a 40000-point 0.05-150 Hz
reference the weighted RMS values differ by < 0.03 % on both thesis roads (the Wk/Wd weightings
and the road PSD make the contributions outside 0.2-40 Hz negligible); 4x cheaper than 3000 points."""
BANDS = {"pitch_1_2.5Hz": (1.0, 2.5), "beaming_5_10Hz": (5.0, 10.0)}
ROAD_SPEEDS_M_S = {"smooth_highway": mph(60.0), "gravel": mph(40.0)}


def default_speed(road: "str | RoadPSD") -> float:
    """Thesis speed of a road (§4.1): smooth highway 60 mph, gravel 40 mph, otherwise 60 mph."""
    return ROAD_SPEEDS_M_S.get(road if isinstance(road, str) else road.name, mph(60.0))


def trapezoid_weights(f: "np.ndarray") -> np.ndarray:
    """Weights ``omega`` with ``sum(omega * g) == np.trapezoid(g, f)``."""
    f = np.asarray(f, dtype=float)
    df = np.diff(f)
    w = np.zeros_like(f)
    w[:-1] += 0.5 * df
    w[1:] += 0.5 * df
    return w


@lru_cache(maxsize=None)
def _jacobian_function(rows):
    """CasADi Function ``p -> (dvecA/dp, dvecB/dp, dvec(Cy[rows])/dp, dvec(Dy[rows])/dp)`` (built once per rows)."""
    p = ca.SX.sym("p", N_P)
    A, B, Cy, Dy = model_functions().state_space(p)
    r = list(rows)
    return ca.Function("truck_ss_jac", [p], [ca.jacobian(ca.vec(A), p), ca.jacobian(ca.vec(B), p),
                                             ca.jacobian(ca.vec(Cy[r, :]), p), ca.jacobian(ca.vec(Dy[r, :]), p)],
                       ["p"], ["dA", "dB", "dC", "dD"], {"cse": True})


@dataclass
class ObjectiveValue:
    """Weighted RMS values of one evaluation (continuous weighting, eq. 3.17-3.18).

    Attributes
    ----------
    vertical_g, longitudinal_g, total_g : float
        Wk vertical, Wd fore-aft and total (eq. 3.18) weighted RMS, g.
    rms_seat_stroke_m : float
        RMS seat stroke of the linear model, m (nan if not requested).
    """

    vertical_g: float
    longitudinal_g: float
    total_g: float
    rms_seat_stroke_m: float = float("nan")

    def to_dict(self) -> dict:
        return {"vertical_g": self.vertical_g, "longitudinal_g": self.longitudinal_g, "total_g": self.total_g,
                "rms_seat_stroke_m": self.rms_seat_stroke_m}


class SpectralObjective:
    """Weighted mean squares of seat outputs on a random road, with exact adjoint gradients.

    Parameters
    ----------
    road : str or RoadPSD
        Road PSD (default smooth highway, thesis Table 3.2).
    speed_m_s : float, optional
        Vehicle speed (default: the thesis speed of the road, 60 mph / 40 mph gravel).
    f_hz : array_like, optional
        Fixed frequency grid (default :data:`DESIGN_FREQUENCIES_HZ`).
    channels : sequence of (output, weighting)
        Output names of :data:`ride_opt.models.truck.OUTPUT_NAMES` with ``"Wk"``, ``"Wd"``
        or ``None`` (unweighted).  Default: seat vertical (Wk) and fore-aft (Wd), then the
        seat stroke (unweighted, for stroke constraints).

    Notes
    -----
    :meth:`mean_squares` returns ``int |W|^2 S_y df`` per channel (SI units), so the total
    of eq. 3.18 is ``sqrt(ms[0] + ms[1])`` m/s^2.
    """

    def __init__(self, road: "str | RoadPSD" = "smooth_highway", speed_m_s: "float | None" = None,
                 f_hz: "np.ndarray | None" = None, channels: tuple = RIDE_CHANNELS + (STROKE_CHANNEL,)) -> None:
        self.psd = road if isinstance(road, RoadPSD) else road_psd(road)
        self.speed_m_s = val.positive("speed_m_s", default_speed(road) if speed_m_s is None else speed_m_s, "m/s")
        self.f_hz = np.asarray(DESIGN_FREQUENCIES_HZ if f_hz is None else f_hz, dtype=float)
        if self.f_hz.ndim != 1 or self.f_hz.size < 10 or np.any(np.diff(self.f_hz) <= 0) or self.f_hz[0] <= 0:
            raise ParameterError("f_hz", f"array of shape {self.f_hz.shape}", "at least 10 increasing positive frequencies")
        self.channels = tuple((o, w) for o, w in channels)
        for o, w in self.channels:
            val.one_of("channel output", o, OUTPUT_NAMES)
            if w is not None:
                val.one_of("channel weighting", w, ("Wk", "Wd"))
        self.rows = tuple(OUT[o] for o, _ in self.channels)
        f = self.f_hz
        base = trapezoid_weights(f) * self.psd.temporal_psd(f, self.speed_m_s)
        self.weights = np.array([base * (comfort.weighting_gain(w, f) ** 2 if w else 1.0) for _, w in self.channels])
        self.omega = 2 * np.pi * f
        self._fns = model_functions()
        self._jac = _jacobian_function(self.rows)
        self._cache_key = None
        self._cache = None
        self.n_evaluations = 0
        self.n_gradients = 0

    # ------------------------------------------------------------------ numeric core
    def _inputs(self, p):
        from ride_opt.params import PARAMETER_NAMES

        names = PARAMETER_NAMES
        P = dict(zip(names, p[:len(names)]))
        x_axles = np.array([0.0, P["a"] + P["b"], P["a"] + P["d"], P["a"] + P["j"] + P["l"] + P["e"],
                            P["a"] + P["j"] + P["l"] + P["f"]])
        tau = x_axles / self.speed_m_s
        key = tau.tobytes()
        if getattr(self, "_u_key", None) == key:
            return self._u
        delay = np.exp(-1j * np.outer(tau, self.omega))
        self._u_key = key
        self._u = np.vstack([delay, 1j * self.omega[None, :] * delay])       # (10, nf)
        return self._u

    def _evaluate(self, p, gradient):
        with single_threaded_blas():
            return self._evaluate_core(p, gradient)

    def _evaluate_core(self, p, gradient):
        p = np.asarray(p, dtype=float).ravel()
        key = p.tobytes()
        if self._cache_key == key and (not gradient or self._cache[1] is not None):
            return self._cache
        A, B, Cy, Dy = (np.array(m) for m in self._fns.state_space(p))
        U = self._inputs(p)
        lam, V = np.linalg.eig(A)
        Vinv = np.linalg.inv(V)
        resolvent = 1.0 / (1j * self.omega[None, :] - lam[:, None])           # (30, nf)
        Z = resolvent * ((Vinv @ B) @ U)                                      # modal states (30, nf)
        C = Cy[list(self.rows)]
        D = Dy[list(self.rows)]
        Y = (C @ V) @ Z + D @ U                                               # (nch, nf)
        ms = np.sum(self.weights * np.abs(Y) ** 2, axis=1)
        self.n_evaluations += 1
        grad = None
        if gradient:
            self.n_gradients += 1
            dA, dB, dC, dD = (np.array(m.full()) for m in self._jac(p))
            nch = len(self.rows)
            X = V @ Z                                                         # (30, nf)
            grad = np.zeros((nch, p.size))
            for k in range(nch):
                wy = self.weights[k] * np.conj(Y[k])                            # (nf,)
                # adjoint a_f = R_f^T c^T = V^-T diag(resolvent) V^T c^T
                a = Vinv.T @ (resolvent * (V.T @ C[k])[:, None])              # (30, nf)
                aw = a * wy[None, :]
                GA = 2.0 * np.real(aw @ X.T)
                GB = 2.0 * np.real(aw @ U.T)
                Gc = 2.0 * np.real(X @ wy)
                Gd = 2.0 * np.real(U @ wy)
                g = GA.ravel(order="F") @ dA + GB.ravel(order="F") @ dB
                # rows of the stacked C/D jacobians: vec of (nch x n) in column-major order
                nc = C.shape[1]
                idx_c = k + nch * np.arange(nc)
                idx_d = k + nch * np.arange(D.shape[1])
                g = g + Gc @ dC[idx_c] + Gd @ dD[idx_d]
                grad[k] = g
        self._cache_key = key
        self._cache = (ms, grad)
        return self._cache

    def mean_squares(self, p: np.ndarray) -> np.ndarray:
        """Weighted mean squares ``int |W|^2 S_y df`` of the channels at parameter vector ``p``."""
        return self._evaluate(p, False)[0].copy()

    def mean_squares_and_gradient(self, p: np.ndarray) -> "tuple[np.ndarray, np.ndarray]":
        """``(ms, d ms / dp)`` with the exact adjoint gradient, shapes ``(nch,)`` and ``(nch, N_P)``."""
        ms, g = self._evaluate(p, True)
        return ms.copy(), g.copy()

    def evaluate(self, truck: "TruckParameters | np.ndarray") -> ObjectiveValue:
        """:class:`ObjectiveValue` of a truck (continuous weighting), in g."""
        p = parameter_vector(truck) if isinstance(truck, TruckParameters) else np.asarray(truck, dtype=float)
        ms = self.mean_squares(p)
        idx = {o: k for k, (o, _) in enumerate(self.channels)}
        az = np.sqrt(ms[idx["seat_accel"]]) if "seat_accel" in idx else np.nan
        ax = np.sqrt(ms[idx["seat_fore_aft_accel"]]) if "seat_fore_aft_accel" in idx else np.nan
        st = np.sqrt(ms[idx["seat_stroke"]]) if "seat_stroke" in idx else np.nan
        return ObjectiveValue(float(az / G), float(ax / G), float(np.hypot(az, ax) / G), float(st))

    def band_breakdown(self, truck: "TruckParameters | np.ndarray", bands: "dict | None" = None) -> dict:
        """Weighted mean square of each channel split into frequency bands (for explaining design gains).

        Parameters
        ----------
        truck : TruckParameters or parameter vector
        bands : dict, optional
            ``{name: (f_lo, f_hi)}``; default the cab/tractor pitch band 1-2.5 Hz, the
            beaming band 5-10 Hz and the rest.

        Returns
        -------
        dict
            ``{channel output: {"total_g2": ..., band: {"g2": ..., "share_pct": ...}}}``
            (weighted mean squares in g^2; shares of the channel's weighted mean square).
        """
        bands = bands or BANDS
        p = parameter_vector(truck) if isinstance(truck, TruckParameters) else np.asarray(truck, dtype=float)
        A, B, Cy, Dy = (np.array(m) for m in self._fns.state_space(p))
        U = self._inputs(p)
        lam, V = np.linalg.eig(A)
        Z = (np.linalg.solve(V, B) @ U) / (1j * self.omega[None, :] - lam[:, None])
        Y = (Cy[list(self.rows)] @ V) @ Z + Dy[list(self.rows)] @ U
        contrib = self.weights * np.abs(Y) ** 2 / G**2
        out = {}
        for k, (o, _) in enumerate(self.channels):
            tot = float(contrib[k].sum())
            entry: dict[str, float | dict[str, float]] = {"total_g2": tot}
            covered = np.zeros(self.f_hz.size, dtype=bool)
            for name, (lo, hi) in bands.items():
                m = (self.f_hz >= lo) & (self.f_hz < hi)
                covered |= m
                e = float(contrib[k][m].sum())
                entry[name] = {"g2": e, "share_pct": 100.0 * e / tot if tot > 0 else 0.0}
            e = float(contrib[k][~covered].sum())
            entry["other"] = {"g2": e, "share_pct": 100.0 * e / tot if tot > 0 else 0.0}
            out[o] = entry
        return out

    # ------------------------------------------------------------------ CasADi
    def casadi_function(self, name: str = "ride_ms") -> ca.Callback:
        """A CasADi Function ``p -> ms`` (``nch`` mean squares) with the exact adjoint Jacobian.

        The returned object must be kept alive while Functions built on it are used
        (CasADi callbacks do not own their Python instance); this object keeps a
        reference to it.
        """
        if getattr(self, "_callback", None) is None:
            self._callback = _MeanSquareCallback(name, self)
        return self._callback

    def to_dict(self) -> dict:
        return {"road": self.psd.to_dict(), "speed_m_s": self.speed_m_s, "n_frequencies": int(self.f_hz.size),
                "f_min_hz": float(self.f_hz[0]), "f_max_hz": float(self.f_hz[-1]),
                "channels": [{"output": o, "weighting": w} for o, w in self.channels],
                "weighting_method": "continuous (sqrt of int |W|^2 S df, trapezoid on the fixed grid)",
                "gradient": "exact adjoint through the eigen-decomposition of A and CasADi d(A,B,C,D)/dp"}


class _MeanSquareCallback(ca.Callback):
    """``p -> ms`` as a CasADi callback; its Jacobian is :class:`_MeanSquareJacobian`."""

    def __init__(self, name: str, objective: SpectralObjective) -> None:
        ca.Callback.__init__(self)
        self.objective = objective
        self.n_ch = len(objective.channels)
        self._jac_cb: _MeanSquareJacobian | None = None
        self.construct(name, {"enable_fd": False})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(N_P, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.n_ch, 1)

    def eval(self, arg: Sequence[ca.DM]) -> list[ca.DM]:
        return [ca.DM(self.objective.mean_squares(np.array(arg[0]).ravel()))]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name: str, inames: Sequence[str], onames: Sequence[str],
                     opts: Mapping[str, Any]) -> ca.Callback:
        self._jac_cb = _MeanSquareJacobian(name, self.objective, self.n_ch, opts)
        return self._jac_cb


class _MeanSquareJacobian(ca.Callback):
    """``(p, ms_nominal) -> d ms / dp`` by the adjoint (see the module notes)."""

    def __init__(self, name: str, objective: SpectralObjective, n_ch: int, opts: Mapping[str, Any]) -> None:
        ca.Callback.__init__(self)
        self.objective = objective
        self.n_ch = n_ch
        self.construct(name, {})

    def get_n_in(self) -> int:
        return 2

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(N_P, 1) if i == 0 else ca.Sparsity.dense(self.n_ch, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.n_ch, N_P)

    def eval(self, arg: Sequence[ca.DM]) -> list[ca.DM]:
        _, g = self.objective.mean_squares_and_gradient(np.array(arg[0]).ravel())
        return [ca.DM(g)]


def total_rms_expression(ms: ca.MX) -> ca.MX:
    """Total weighted RMS (eq. 3.18, k = 1) in g from the first two mean squares (CasADi expression)."""
    return ca.sqrt(ms[0] + ms[1]) / G
