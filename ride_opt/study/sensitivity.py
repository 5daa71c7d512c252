"""Sensitivity of the thesis comparisons to the parameters and readings their misses are blamed on.

Every strict xfail of the thesis comparison that names a cause is backed here by a
computation over a stated range of that cause:

* :func:`design_sensitivity` -- the design rows of chapter 4 (Fig. 4.18, Fig. 4.21-4.22,
  §4.4.2, Table 4.3 frame plates, the cab mode at the rear-cab optimum) over the seat
  height ``ds`` (Table A.1 prints "1.0 +", i.e. assumed), the rear cab spring ``k_cr``
  (Table A.5 note: cab suspensions "designed for ~1.8 Hz", no data), the rear-cab front
  hinge damping ``c_cf`` (Table A.5 prints 227000, the model file reads 2270), the
  full-cab rates (Table A.5 "Fully Suspended": designed values, not measured), and the
  thesis' method (eq. 3.15-3.17 1/3-octave bands on a 0.125 Hz line spectrum of the thesis'
  generator, §3.2-3.3, against the continuous Wk/Wd integral).  All in the frequency domain
  (exact, no seed scatter: :class:`ride_opt.design.objective.SpectralObjective`).
* :func:`controller_diagnosis` -- the smooth-highway controller magnitudes of §5.6.1
  (Table 5.4 text, Fig. 5.20, Fig. 5.37) over the seed, the thesis' own road generator
  (eq. 3.13-3.14), the speed, the road roughness, the metric (filter vs bands), the control
  step and the skyhook velocity filter; real time-domain runs.

A range either covers the thesis value -- :attr:`Sweep.reproducing_value` is then the
parameter value that reproduces it (linear interpolation between the two bracketing
points) -- or it does not, and the miss is not explained by that parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from ride_opt.excitation.profiles import RoadProfile
    from ride_opt.params import TruckParameters

#: thesis chapter 4 targets, change % (``-`` = better; the thesis prints "% reduction")
DESIGN_TARGETS: dict[str, tuple[float, str]] = {
    "rear_cab_total": (-24.0, "Fig. 4.21 / §4.4.1: rear-cab optimal mounts, total"),
    "rear_cab_longitudinal": (-39.0, "Fig. 4.21 / §4.4.1: rear-cab optimal mounts, longitudinal"),
    "full_vs_baseline_total": (-18.0, "Fig. 4.18: full cab vs baseline, total"),
    "full_vs_baseline_longitudinal": (-26.0, "Fig. 4.18: full cab vs baseline, longitudinal"),
    "full_opt_vs_nominal_total": (-17.0, "§4.4.2 / Fig. 4.25: full cab optimal vs nominal mounts, total"),
    "full_opt_vs_nominal_longitudinal": (-32.0, "§4.4.2: full cab optimal vs nominal mounts, longitudinal"),
    "full_opt_vs_baseline_total": (-31.0, "§4.4.2: full cab optimal mounts vs baseline, total"),
    "full_opt_vs_baseline_longitudinal": (-48.0, "§4.4.2: full cab optimal mounts vs baseline, longitudinal"),
    "frame_plates_total": (100.0 * (0.045 / 0.052 - 1.0), "Table 4.3: 10.5 Hz frame, total (0.045 vs 0.052 g)"),
}
#: §4.4.1: the cab mode stays "close to the baseline cab mode frequency of 1.8 Hz", Hz
CAB_MODE_TARGET_HZ = 1.8

#: the parameters the design misses are blamed on: name -> (values, unit, where the range comes from)
DESIGN_RANGES: dict[str, tuple[tuple[float, ...], str, str]] = {
    "ds": ((0.5, 0.75, 1.0, 1.25, 1.5), "m",
           "Table A.1 prints ds = 1.0 m with a '+' mark (assumed); a seated driver's hip point lies "
           "0.5-1.5 m above the CG of a 2-2.5 m tall cab"),
    "k_cr_scale": ((0.5, 0.75, 1.0, 1.5, 2.0), "x Table A.5",
                   "Table A.5 note: no cab suspension data, springs 'designed for ~1.8 Hz'; 0.5-2x the rate "
                   "moves the cab mode by 1/sqrt(2)..sqrt(2), beyond any reading of '~1.8 Hz'"),
    "c_cf": ((2270.0, 22700.0, 227000.0), "N s/m",
             "Table A.5 prints 227000 for the rear-suspended cab's front hinge; the truck file reads 2270 "
             "(Table 4.1 mode-2 damping); both readings and the geometric middle"),
    "full_cab_rate_scale": ((0.5, 0.75, 1.0, 1.5, 2.0), "x Table A.5",
                            "Table A.5 'Fully Suspended' (80000 N/m, 13500 N s/m both ends) are designed values "
                            "('~1.8 Hz, xi ~ 1'), not measured; springs and dampers of both ends scaled together"),
    "method": ((0.0, 1.0), "0 = continuous, 1 = thesis",
               "§3.3: pwelch PSD, eq. 3.15-3.17 1/3-octave bands weighted at their centres, on the thesis "
               "generator's 0.125 Hz line spectrum (§3.2, ride_opt.excitation.profiles) vs the continuous "
               "Wk/Wd integral"),
}


@dataclass(frozen=True)
class Sweep:
    """One quantity over one parameter's range, against the thesis value.

    Attributes
    ----------
    parameter, unit, range_source : str
        The blamed parameter, its unit and where its range comes from.
    quantity, source : str
        What is compared (a key of :data:`DESIGN_TARGETS` or a controller) and the thesis place.
    values : tuple of float
        The parameter values run.
    ours : tuple of float
        Our quantity at each value.
    thesis : float
        The thesis value.
    tolerance : float
        Tolerance of "reproduces": the thesis' print rounding (or our seed scatter).
    nominal : float
        The parameter value of the product.
    """

    parameter: str
    unit: str
    range_source: str
    quantity: str
    source: str
    values: tuple
    ours: tuple
    thesis: float
    tolerance: float
    nominal: float

    @property
    def covers(self) -> bool:
        """True if the thesis value lies within the range of ours (widened by the tolerance)."""
        return min(self.ours) - self.tolerance <= self.thesis <= max(self.ours) + self.tolerance

    @property
    def reproducing_value(self) -> float | None:
        """The parameter value at which ours equals the thesis (linear between bracketing points), or None."""
        v, y = np.asarray(self.values, float), np.asarray(self.ours, float) - self.thesis
        for k in range(len(v) - 1):
            if y[k] == 0.0:
                return float(v[k])
            if y[k] * y[k + 1] < 0.0:
                return float(v[k] - y[k] * (v[k + 1] - v[k]) / (y[k + 1] - y[k]))
        if y[-1] == 0.0:
            return float(v[-1])
        if self.covers:  # within the tolerance at an end of the range
            return float(v[int(np.argmin(np.abs(y)))])
        return None

    def verdict(self) -> str:
        """One sentence: the range, ours over it, and whether it reproduces the thesis."""
        lo, hi = min(self.ours), max(self.ours)
        rng = f"{self.parameter} {min(self.values):g}-{max(self.values):g} {self.unit}"
        r = self.reproducing_value
        if r is not None:
            return (f"{rng}: ours {lo:+.1f}..{hi:+.1f} vs thesis {self.thesis:+.1f}: reproduced at "
                    f"{self.parameter} = {r:.3g} {self.unit} (nominal {self.nominal:g})")
        return (f"{rng}: ours {lo:+.1f}..{hi:+.1f} vs thesis {self.thesis:+.1f} (±{self.tolerance:g}): not "
                "reproduced anywhere in the range")

    def to_dict(self) -> dict:
        """JSON-ready dict, with ``covers``, ``reproducing_value`` and ``verdict``."""
        return {"parameter": self.parameter, "unit": self.unit, "range_source": self.range_source,
                "quantity": self.quantity, "source": self.source, "values": list(self.values),
                "ours": list(self.ours), "thesis": self.thesis, "tolerance": self.tolerance,
                "nominal": self.nominal, "covers": self.covers, "reproducing_value": self.reproducing_value,
                "verdict": self.verdict()}


@dataclass(frozen=True)
class DesignSensitivity:
    """The design rows over every blamed parameter (:func:`design_sensitivity`)."""

    sweeps: tuple
    cab_mode_hz: dict = field(default_factory=dict)

    def sweep(self, parameter: str, quantity: str) -> Sweep:
        """The :class:`Sweep` of ``quantity`` over ``parameter``."""
        return next(s for s in self.sweeps if s.parameter == parameter and s.quantity == quantity)

    def explained(self, quantity: str) -> list[Sweep]:
        """The sweeps whose range reproduces the thesis' ``quantity``."""
        return [s for s in self.sweeps if s.quantity == quantity and s.reproducing_value is not None]

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"sweeps": [s.to_dict() for s in self.sweeps], "cab_mode_hz": self.cab_mode_hz,
                "ranges": {k: {"values": list(v[0]), "unit": v[1], "source": v[2]} for k, v in DESIGN_RANGES.items()}}


def _chg(base: float, new: float) -> float:
    return 100.0 * (new / base - 1.0)


def design_quantities(rear: TruckParameters, full: TruckParameters, method: str = "continuous", n_starts: int = 1) -> dict[str, float]:
    """The chapter-4 change % of :data:`DESIGN_TARGETS` and the cab mode at the rear-cab optimum.

    Parameters
    ----------
    rear, full : TruckParameters
        The rear-suspended baseline and the fully suspended cab.
    method : {"continuous", "thesis"}
        ``"continuous"``: the design objective (Wk/Wd integral on the design grid).
        ``"thesis"``: eq. 3.17 1/3-octave bands on the 0.125 Hz line spectrum of the thesis'
        road generator (§3.2-3.3).
    n_starts : int
        IPOPT starts of each mount optimisation.

    Returns
    -------
    dict
        ``{quantity: change %}`` plus ``cab_mode_hz`` (Table 4.1 mode 11 at the rear-cab optimum).
    """
    from ride_opt.analysis.frequency import ride_frequency_domain
    from ride_opt.analysis.modal import modal_analysis
    from ride_opt.design.frame import frame_variant
    from ride_opt.design.mounts import mounts_truck, optimize_mounts
    from ride_opt.units import mph

    def ev(t: TruckParameters) -> tuple[float, float]:
        if method == "continuous":
            r = ride_frequency_domain(t, "smooth_highway", mph(60.0), weighting_method="continuous").weighted_rms_g
        else:
            r = ride_frequency_domain(t, "smooth_highway", mph(60.0), f_hz=np.arange(1, 321) * 0.125,
                                      weighting_method="bands").weighted_rms_g
        return r["total"], r["longitudinal"]

    ro = optimize_mounts("rear", truck=rear, n_starts=n_starts)
    fo = optimize_mounts("full", truck=full, n_starts=n_starts)
    rear_opt = mounts_truck(rear, ro.optimum["front_mount_m"], ro.optimum["rear_mount_m"])
    b, f, r, fopt = ev(rear), ev(full), ev(rear_opt), ev(fo.optimum_truck)
    plates, _ = frame_variant(rear, "plates", 10.5)
    p = ev(plates)
    return {"rear_cab_total": _chg(b[0], r[0]), "rear_cab_longitudinal": _chg(b[1], r[1]),
            "full_vs_baseline_total": _chg(b[0], f[0]), "full_vs_baseline_longitudinal": _chg(b[1], f[1]),
            "full_opt_vs_nominal_total": _chg(f[0], fopt[0]), "full_opt_vs_nominal_longitudinal": _chg(f[1], fopt[1]),
            "full_opt_vs_baseline_total": _chg(b[0], fopt[0]), "full_opt_vs_baseline_longitudinal": _chg(b[1], fopt[1]),
            "frame_plates_total": _chg(b[0], p[0]),
            "cab_mode_hz": float(modal_analysis(rear_opt).matched()[10].frequency_hz)}


def _trucks(parameter: str, value: float, rear: TruckParameters,
            full: TruckParameters) -> tuple[TruckParameters, TruckParameters, str]:
    if parameter == "ds":
        return replace(rear, ds=value), replace(full, ds=value), "continuous"
    if parameter == "k_cr_scale":
        return replace(rear, k_cr=rear.k_cr * value), full, "continuous"
    if parameter == "c_cf":
        return replace(rear, c_cf=value), full, "continuous"
    if parameter == "full_cab_rate_scale":
        return rear, replace(full, k_cf=full.k_cf * value, k_cr=full.k_cr * value, c_cf=full.c_cf * value,
                             c_cr=full.c_cr * value), "continuous"
    if parameter == "method":
        return rear, full, "thesis" if value else "continuous"
    raise KeyError(parameter)


#: which quantities a parameter can move (the others are left out of its sweeps)
_MOVES = {"ds": tuple(DESIGN_TARGETS), "method": tuple(DESIGN_TARGETS),
          "k_cr_scale": ("rear_cab_total", "rear_cab_longitudinal", "frame_plates_total", "full_vs_baseline_total",
                         "full_vs_baseline_longitudinal", "full_opt_vs_baseline_total",
                         "full_opt_vs_baseline_longitudinal"),
          "c_cf": ("rear_cab_total", "rear_cab_longitudinal", "frame_plates_total", "full_vs_baseline_total",
                   "full_vs_baseline_longitudinal", "full_opt_vs_baseline_total", "full_opt_vs_baseline_longitudinal"),
          "full_cab_rate_scale": ("full_vs_baseline_total", "full_vs_baseline_longitudinal", "full_opt_vs_nominal_total",
                                  "full_opt_vs_nominal_longitudinal", "full_opt_vs_baseline_total",
                                  "full_opt_vs_baseline_longitudinal")}
_NOMINAL = {"ds": None, "k_cr_scale": 1.0, "c_cf": None, "full_cab_rate_scale": 1.0, "method": 0.0}

#: tolerance of "reproduces" for the design rows: the thesis prints integer % (half a unit); the
#: frequency-domain objective has no seed scatter
DESIGN_TOLERANCE_PP = 0.5


def design_sensitivity(parameters: tuple[str, ...] | None = None, n_starts: int = 1) -> DesignSensitivity:
    """Every chapter-4 design row over the ranges of :data:`DESIGN_RANGES`.

    Parameters
    ----------
    parameters : tuple of str, optional
        Keys of :data:`DESIGN_RANGES` (default all).
    n_starts : int
        IPOPT starts of each mount optimisation (1: the nominal start; the rear-cab optimum is
        at the fifth-wheel bound and the same from every start, test_design.py).

    Returns
    -------
    DesignSensitivity
        One :class:`Sweep` per (parameter, quantity it moves); ``cab_mode_hz`` per ``ds``/``k_cr``
        value (Table 4.1 mode 11 at the rear-cab optimum, §4.4.1's "close to 1.8 Hz").
    """
    from ride_opt.params import load_truck

    rear0, full0 = load_truck("baseline_rear_cab"), load_truck("full_cab")
    sweeps, modes = [], {}
    for name in parameters or tuple(DESIGN_RANGES):
        values, unit, source = DESIGN_RANGES[name]
        runs = [design_quantities(*_trucks(name, v, rear0, full0), n_starts=n_starts) for v in values]
        modes[name] = [r["cab_mode_hz"] for r in runs]
        nom = _NOMINAL[name]
        nominal = float(getattr(rear0, name)) if nom is None else nom
        for q in _MOVES[name]:
            thesis, where = DESIGN_TARGETS[q]
            tol = 0.05 if q == "frame_plates_total" else DESIGN_TOLERANCE_PP
            sweeps.append(Sweep(name, unit, source, q, where, tuple(values), tuple(r[q] for r in runs),
                                thesis, tol, nominal))
    return DesignSensitivity(tuple(sweeps), modes)


#: the frequency bands of :func:`band_decomposition`, Hz: rigid-body (seat, cab, pitch modes) and flexible/axle
DECOMPOSITION_BANDS_HZ: tuple[tuple[float, float], ...] = ((0.2, 3.0), (3.0, 5.0), (5.0, 10.0), (10.0, 40.0))


@dataclass(frozen=True)
class BandDecomposition:
    """Weighted mean squares of two trucks' seat responses per frequency band (smooth highway, 60 mph).

    Attributes
    ----------
    bands_hz : tuple of (float, float)
    baseline, variant : dict
        ``{channel: per-band weighted mean square, (m/s²)²}`` for ``vertical``, ``longitudinal``
        and ``total`` (the sum of both, eq. 3.18 squared).
    """

    bands_hz: tuple
    baseline: dict
    variant: dict

    def change_pct(self, channel: str) -> float:
        """Change % of the weighted RMS of ``channel`` from baseline to variant."""
        return 100.0 * (math.sqrt(sum(self.variant[channel]) / sum(self.baseline[channel])) - 1.0)

    def share(self, channel: str, band: int) -> float:
        """Share of the baseline's weighted mean square of ``channel`` in band number ``band``."""
        return self.baseline[channel][band] / sum(self.baseline[channel])

    def band_change_pct(self, channel: str, band: int) -> float:
        """Change % of the mean square of ``channel`` within band ``band``."""
        return 100.0 * (self.variant[channel][band] / self.baseline[channel][band] - 1.0)

    def best_without_band(self, channel: str, keep: int = 0) -> float:
        """Change % of ``channel`` if the variant kept only band ``keep`` of the baseline and removed the rest."""
        return 100.0 * (math.sqrt(self.share(channel, keep)) - 1.0)

    def needed_keep_share(self, channel: str, thesis_change_pct: float) -> float:
        """Mean-square share the variant may keep to reach ``thesis_change_pct``: (1 + change/100)^2."""
        return (1.0 + thesis_change_pct / 100.0) ** 2

    def to_dict(self) -> dict:
        """JSON-ready dict with shares and band changes."""
        ch = ("vertical", "longitudinal", "total")
        return {"bands_hz": [list(b) for b in self.bands_hz], "baseline_ms": self.baseline, "variant_ms": self.variant,
                "change_pct": {c: self.change_pct(c) for c in ch},
                "baseline_share": {c: [self.share(c, k) for k in range(len(self.bands_hz))] for c in ch},
                "band_change_pct": {c: [self.band_change_pct(c, k) for k in range(len(self.bands_hz))] for c in ch}}


def band_decomposition(baseline: TruckParameters, variant: TruckParameters) -> BandDecomposition:
    """Where a design change gains: the Wk/Wd-weighted seat mean squares per band of :data:`DECOMPOSITION_BANDS_HZ`.

    Parameters
    ----------
    baseline, variant : TruckParameters
        The two trucks (smooth highway, 60 mph, continuous weighting on the dense default grid).

    Returns
    -------
    BandDecomposition
    """
    from ride_opt import comfort
    from ride_opt.analysis.frequency import ride_frequency_domain
    from ride_opt.units import mph

    def ms(t: TruckParameters) -> dict[str, list[float]]:
        r = ride_frequency_domain(t, "smooth_highway", mph(60.0), weighting_method="continuous")
        f, out = r.f_hz, {}
        for ch, S, w in (("vertical", r.psd_vertical, "Wk"), ("longitudinal", r.psd_longitudinal, "Wd")):
            w2s = comfort.weighting_gain(w, f) ** 2 * S
            out[ch] = [float(np.trapezoid(w2s[(f >= a) & (f <= b)], f[(f >= a) & (f <= b)]))
                       for a, b in DECOMPOSITION_BANDS_HZ]
        out["total"] = [v + lo for v, lo in zip(out["vertical"], out["longitudinal"])]
        return out

    return BandDecomposition(DECOMPOSITION_BANDS_HZ, ms(baseline), ms(variant))


@dataclass(frozen=True)
class JointFit:
    """Two parameters solved together for two thesis numbers (:func:`fig_4_18_joint_fit`)."""

    parameters: tuple
    values: tuple
    ranges: tuple
    targets: dict
    ours: dict
    residual_pp: float

    @property
    def within_ranges(self) -> bool:
        """True if every fitted value lies in its stated range."""
        return all(lo <= v <= hi for v, (lo, hi) in zip(self.values, self.ranges))

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"parameters": list(self.parameters), "values": list(self.values),
                "ranges": [list(r) for r in self.ranges], "targets": self.targets, "ours": self.ours,
                "residual_pp": self.residual_pp, "within_ranges": self.within_ranges}


def fig_4_18_joint_fit() -> JointFit:
    """Seat height ``ds`` and full-cab rate scale solved together for Fig. 4.18 (-18 % total, -26 % longitudinal).

    The longitudinal change of the full cab against the baseline does not depend on ``ds``
    (the seat's fore-aft acceleration is ``ds`` times the cab pitch acceleration in both), so
    the rates fix it and ``ds`` then the total.  Least squares from (1.0, 1.0), Table A.5 rates
    scaled together (:data:`DESIGN_RANGES`).

    Returns
    -------
    JointFit
        ``residual_pp``: the larger of the two misses after the fit.
    """
    import scipy.optimize

    from ride_opt.design.objective import SpectralObjective
    from ride_opt.params import load_truck

    rear, full, obj = load_truck("baseline_rear_cab"), load_truck("full_cab"), SpectralObjective("smooth_highway")
    th = {"total": DESIGN_TARGETS["full_vs_baseline_total"][0],
          "longitudinal": DESIGN_TARGETS["full_vs_baseline_longitudinal"][0]}

    def ours(x: npt.NDArray[np.float64]) -> dict[str, float]:
        ds, k = float(x[0]), float(x[1])
        b = obj.evaluate(replace(rear, ds=ds))
        f = obj.evaluate(replace(full, ds=ds, k_cf=full.k_cf * k, k_cr=full.k_cr * k, c_cf=full.c_cf * k,
                                 c_cr=full.c_cr * k))
        return {"total": _chg(b.total_g, f.total_g), "longitudinal": _chg(b.longitudinal_g, f.longitudinal_g)}

    sol = scipy.optimize.least_squares(lambda x: [ours(x)[c] - th[c] for c in th], [1.0, 1.0],
                                       bounds=([0.2, 0.2], [3.0, 5.0]), xtol=1e-10)
    o = ours(sol.x)
    rng = (tuple(DESIGN_RANGES["ds"][0][::len(DESIGN_RANGES["ds"][0]) - 1]),
           tuple(DESIGN_RANGES["full_cab_rate_scale"][0][::len(DESIGN_RANGES["full_cab_rate_scale"][0]) - 1]))
    return JointFit(("ds", "full_cab_rate_scale"), (float(sol.x[0]), float(sol.x[1])), rng, th, o,
                    float(max(abs(o[c] - th[c]) for c in th)))


# ---------------------------------------------------------------------------- seat controllers, §5.6.1

#: §5.6.1 (Fig. 5.20, Table 5.4 text, Fig. 5.37): vertical improvement over passive on the smooth
#: highway at 60 mph, % (+ = better); skyhook is printed as 45 (Fig. 5.20) and 48 (Table 5.4)
SMOOTH_THESIS: dict[str, tuple[float, float]] = {"skyhook": (45.0, 48.0), "fuzzy": (45.0, 45.0),
                                                 "quadrant": (42.0, 42.0)}

#: the candidates of the smooth-road controller diagnosis: name -> (what changes, range source)
CONTROLLER_CANDIDATES: dict[str, tuple[dict, str]] = {
    "reference": ({}, "the product's runs: Wong smooth highway (FFT), 60 mph, dt 0.01 s, skyhook f_c 0.1 Hz"),
    "thesis road generator": ({"road_method": "thesis"},
                              "eq. 3.13-3.14 with Table 3.3's A, Q on a 0.125 Hz grid (§3.2)"),
    "speed 50 mph": ({"speed_mph": 50.0}, "§3.3 '60 mph to simulate typical highway speeds': +-10 mph"),
    "speed 70 mph": ({"speed_mph": 70.0}, "§3.3 '60 mph to simulate typical highway speeds': +-10 mph"),
    "roughness 0.5x": ({"roughness": 0.5}, "Wong smooth highway C_sp 4.8e-7 halved in amplitude (ISO 8608 A/B)"),
    "roughness 2x": ({"roughness": 2.0}, "twice the amplitude (gravel is 3x, Table 3.2)"),
    "dt 0.005 s": ({"dt": 0.005}, "§5: the thesis' control steps 0.005-0.01 s"),
    "off state c = 0": ({"c_min": 0.0, "seeds": 5},
                        "eq. 5.16 sets the off state to c = 0 and eq. 5.17 clips to c_min only for "
                        "0 < c_desired <= c_min, so a zero demand stays 0 (ours: c_min = 73 N s/m, eq. 5.18-5.19); "
                        "here the damper's lower limit is 0, which also passes positive demands below 73 N s/m"),
    "velocity filter f_c 0.05 Hz": ({"overrides": {"skyhook": {"f_c": 0.05}, "fuzzy": {"f_c": 0.05}}},
                                    "§5.2 '2nd order integral filter', cut-off not printed: 0.05-0.3 Hz keeps it "
                                    "below the 0.77 Hz seat mode"),
    "velocity filter f_c 0.3 Hz": ({"overrides": {"skyhook": {"f_c": 0.3}, "fuzzy": {"f_c": 0.3}}}, "as above"),
    "fuzzy stroke memberships 0.03-0.04 m": ({"overrides": {"fuzzy": {"stroke_lo": 0.03, "stroke_hi": 0.04}},
                                              "controllers": ("passive", "fuzzy")},
                                             "Fig. 5.15 shows plots only: 'High' stroke at 2 standard deviations of a "
                                             "Gaussian stroke at the 7.5 cm stop (0.0375 m), the upper reading"),
    "quadrant k 0.5x": ({"overrides": {"quadrant": {"k_spring": 1250.0}}, "controllers": ("passive", "quadrant")},
                        "eq. 5.35's k is the seat spring (Table A.4 2500 N/m); the thesis' seat spring is nonlinear "
                        "(§4.1), so its local rate is not one number: 0.5-2x"),
    "quadrant k 2x": ({"overrides": {"quadrant": {"k_spring": 5000.0}}, "controllers": ("passive", "quadrant")},
                      "as above"),
}


@dataclass(frozen=True)
class ControllerCandidate:
    """Per-seed smooth-highway improvements over passive (% better) of one candidate, both metrics.

    Attributes
    ----------
    name, change, source : str
        The candidate, what it changes and where its range comes from.
    seeds : tuple of int
    filtered, bands : dict
        ``{controller: per-seed improvement %}`` by the Wk filter (``weighted_rms_g``) and by
        eq. 3.17 1/3-octave bands (``weighted_rms_bands_g``).
    """

    name: str
    change: str
    source: str
    seeds: tuple
    filtered: dict
    bands: dict

    def mean(self, controller: str, metric: str = "filtered") -> float:
        """Seed-mean improvement %, by ``metric`` ("filtered" or "bands")."""
        return float(np.mean(getattr(self, metric)[controller]))

    def std(self, controller: str, metric: str = "filtered") -> float:
        """Single-run standard deviation of the improvement, pp (0 for one seed)."""
        x = getattr(self, metric)[controller]
        return float(np.std(x, ddof=1)) if len(x) > 1 else 0.0

    def to_dict(self) -> dict:
        """JSON-ready dict with means and single-run scatter per controller and metric."""
        return {"name": self.name, "change": self.change, "source": self.source, "seeds": list(self.seeds),
                "per_seed": {"filtered": {k: list(v) for k, v in self.filtered.items()},
                             "bands": {k: list(v) for k, v in self.bands.items()}},
                "mean": {m: {c: self.mean(c, m) for c in self.filtered} for m in ("filtered", "bands")},
                "single_run_std_pp": {m: {c: self.std(c, m) for c in self.filtered} for m in ("filtered", "bands")}}


@dataclass(frozen=True)
class ControllerDiagnosis:
    """:func:`controller_diagnosis`: every candidate and, per controller, which reach the thesis.

    ``thesis``: ``{controller: (low, high)}`` improvement % the thesis prints (default :data:`SMOOTH_THESIS`).
    """

    candidates: tuple
    thesis: dict = field(default_factory=lambda: dict(SMOOTH_THESIS))

    def candidate(self, name: str) -> ControllerCandidate:
        """The candidate called ``name``."""
        return next(c for c in self.candidates if c.name == name)

    def reaches(self, controller: str, name: str, metric: str = "filtered") -> bool:
        """True if candidate ``name`` puts a single run's improvement within the thesis' printed band.

        The thesis' number is one 120 s run: a candidate reaches it if the thesis band
        (widened by its print rounding, 0.5 pp) lies within two single-run standard
        deviations of the candidate's seed mean.
        """
        c = self.candidate(name)
        lo, hi = self.thesis[controller]
        m, s = c.mean(controller, metric), c.std(controller, metric)
        return lo - 0.5 - 2.0 * s <= m <= hi + 0.5 + 2.0 * s

    def summary(self, controller: str) -> str:
        """One line per controller: ours per candidate and metric, and which reach the thesis."""
        lo, hi = self.thesis[controller]
        parts = []
        for c in (c for c in self.candidates if controller in c.filtered):
            parts.append(f"{c.name}: {c.mean(controller):.1f} % (bands {c.mean(controller, 'bands'):.1f} %, "
                         f"single-run sd {c.std(controller):.1f} pp)")
        hits = [f"{c.name} ({m})" for c in self.candidates if controller in c.filtered for m in ("filtered", "bands")
                if self.reaches(controller, c.name, m)]
        th = f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"
        return (f"{controller}, thesis {th} %: " + "; ".join(parts)
                + (". Reaching the thesis: " + ", ".join(hits) if hits else ". No candidate reaches the thesis"))

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"thesis_improvement_pct": {k: list(v) for k, v in self.thesis.items()},
                "candidates": [c.to_dict() for c in self.candidates],
                "summary": {k: self.summary(k) for k in self.thesis}}


def _improvements(opts: dict, seeds: range, controllers: tuple[str, ...], road_name: str = "smooth_highway",
                  speed_mph: float = 60.0) -> tuple[dict, dict]:
    from ride_opt.analysis.simulate import ROAD_LEAD_IN_M, simulate
    from ride_opt.control.registry import build_controller
    from ride_opt.excitation.profiles import generate_profile
    from ride_opt.params import load_truck
    from ride_opt.units import mph

    truck = load_truck("baseline_rear_cab")
    v = mph(opts.get("speed_mph", speed_mph))
    dt = opts.get("dt", 0.01)
    filt: dict[str, list[float]] = {c: [] for c in controllers if c != "passive"}
    band: dict[str, list[float]] = {c: [] for c in controllers if c != "passive"}
    for s in seeds:
        road: str | RoadProfile = road_name
        if "roughness" in opts:
            # the profile simulate() would draw for this seed (a 40 m margin covers the 20 m wheelbase
            # and the lead-in), its amplitudes scaled
            base = generate_profile(road_name, length_m=v * 120.0 + 40.0 + 2 * ROAD_LEAD_IN_M,
                                    speed_m_s=v, seed=s)
            k = float(opts["roughness"])
            road = replace(base, z=base.z * k, slope=base.slope * k, amplitudes_m=base.amplitudes_m * k)
        res = {}
        for c in controllers:
            kw = dict((opts.get("overrides") or {}).get(c, {}))
            if "c_min" in opts:
                from ride_opt.control.base import DamperLimits

                kw["limits"] = DamperLimits(c_min=opts["c_min"], c_max=truck.seat.c_max, c_passive=truck.seat.c_passive)
            ctrl = None if c == "passive" else build_controller(c, truck.seat, dt, **kw)
            stop = None
            if "bump_stop" in opts:
                from ride_opt.models.seat import BumpStop

                stop = BumpStop(**opts["bump_stop"])
            r = simulate(truck, road, v, 120.0, s, ctrl, dt=dt, road_method=opts.get("road_method", "fft"),
                         bump_stop=stop)
            res[c] = (r.metrics["weighted_rms_g"]["vertical"], r.metrics["weighted_rms_bands_g"]["vertical"])
        for c in filt:
            filt[c].append(100.0 * (1.0 - res[c][0] / res["passive"][0]))
            band[c].append(100.0 * (1.0 - res[c][1] / res["passive"][1]))
    return filt, band


def controller_diagnosis(reference_seeds: int = 10, candidate_seeds: int = 3,
                         candidates: tuple[str, ...] | None = None) -> ControllerDiagnosis:
    """The smooth-highway skyhook, fuzzy and quadrant gains over every candidate cause (§5.6.1).

    Parameters
    ----------
    reference_seeds : int
        Seeds of the reference (the single-run scatter the thesis' one run has).
    candidate_seeds : int
        Seeds of each other candidate of :data:`CONTROLLER_CANDIDATES`.
    candidates : tuple of str, optional
        Names of :data:`CONTROLLER_CANDIDATES` (default all).

    Returns
    -------
    ControllerDiagnosis
        Per candidate, per-seed improvements by both metrics (120 s runs, nonlinear seat).
    """
    out = []
    for name in candidates or tuple(CONTROLLER_CANDIDATES):
        opts, source = CONTROLLER_CANDIDATES[name]
        seeds = range(reference_seeds if name == "reference" else opts.get("seeds", candidate_seeds))
        f, b = _improvements(opts, seeds, opts.get("controllers", ("passive",) + tuple(SMOOTH_THESIS)))
        out.append(ControllerCandidate(name, ", ".join(f"{k}={v}" for k, v in opts.items()
                                                       if k not in ("controllers", "seeds"))
                                       or "none", source,
                                       tuple(seeds), {k: tuple(v) for k, v in f.items()},
                                       {k: tuple(v) for k, v in b.items()}))
    return ControllerDiagnosis(tuple(out))


def design_report(n_starts: int = 1) -> dict:
    """What the report and results.json carry of the design sensitivity (``design.thesis_sensitivity``).

    Parameters
    ----------
    n_starts : int
        IPOPT starts of each mount optimisation.

    Returns
    -------
    dict
        ``sweeps`` (:func:`design_sensitivity`), ``band_decomposition`` of the rear-cab optimum
        and of the 10.5 Hz frame against the baseline (:func:`band_decomposition`), and
        ``fig_4_18_joint_fit`` (:func:`fig_4_18_joint_fit`).
    """
    from ride_opt.design.frame import frame_variant
    from ride_opt.design.mounts import mounts_truck, optimize_mounts
    from ride_opt.params import load_truck

    b = load_truck("baseline_rear_cab")
    o = optimize_mounts("rear", truck=b, n_starts=n_starts).optimum
    out = design_sensitivity(n_starts=n_starts).to_dict()
    out["band_decomposition"] = {
        "rear_cab_optimum": band_decomposition(b, mounts_truck(b, o["front_mount_m"], o["rear_mount_m"])).to_dict(),
        "frame_plates_10_5_hz": band_decomposition(b, frame_variant(b, "plates", 10.5)[0]).to_dict()}
    out["fig_4_18_joint_fit"] = fig_4_18_joint_fit().to_dict()
    return out


#: §5.6.2: fuzzy switch on gravel at 40 mph, vertical improvement over passive, % (+ = better)
GRAVEL_FUZZY_THESIS = 36.0


def gravel_fuzzy_sensitivity(seeds: int = 5, candidates: tuple[str, ...] | None = None) -> ControllerDiagnosis:
    """The gravel fuzzy gain (§5.6.2, 36 %) over its candidate causes: road generator, off state, stops, memberships.

    The xfail of tests/test_full_truck_controllers.py blamed the road: the thesis' generator
    is 1.56x rougher at 40 mph than Wong's gravel (tests/test_road.py).  Both roads, the
    damper's off state at 0, the soft and stiff ends of the unpublished bump-stop curve and
    both readings of the assumed stroke memberships; the same seeds, passive and fuzzy,
    120 s at 40 mph.

    Parameters
    ----------
    seeds : int
        Seeds per candidate.
    candidates : tuple of str, optional
        Names of the candidates to run (default all).

    Returns
    -------
    ControllerDiagnosis
        Candidates ``"Wong gravel (FFT)"`` and ``"thesis gravel generator"``.
    """
    out = []
    off = CONTROLLER_CANDIDATES["off state c = 0"][1]
    for name, opts, source in (("Wong gravel (FFT)", {}, "the product's gravel: Wong's PSD (Table 3.2)"),
                               ("thesis gravel generator", {"road_method": "thesis"},
                                "eq. 3.13-3.14 with Table 3.3's gravel A, Q (1.56x Wong at 40 mph)"),
                               ("Wong gravel, off state c = 0", {"c_min": 0.0}, off),
                               ("thesis gravel generator, off state c = 0", {"road_method": "thesis", "c_min": 0.0},
                                off),
                               ("Wong gravel, soft bump stop", {"bump_stop": {"k_stop_N_per_m": 5e4, "transition_m": 0.005}},
                                "the stop curve is not published (Fig. B.2 shape only): 5e4 N/m over 5 mm, the soft end "
                                "of the report's bump-stop sensitivity (default 1e5 N/m, 2 mm)"),
                               ("Wong gravel, stiff bump stop", {"bump_stop": {"k_stop_N_per_m": 5e5, "transition_m": 0.002}},
                                "5e5 N/m over 2 mm, the stiff end"),
                               ("Wong gravel, stroke memberships 0.03-0.04 m",
                                {"overrides": {"fuzzy": {"stroke_lo": 0.03, "stroke_hi": 0.04}}},
                                CONTROLLER_CANDIDATES["fuzzy stroke memberships 0.03-0.04 m"][1]),
                               ("Wong gravel, stroke memberships 0.015-0.025 m",
                                {"overrides": {"fuzzy": {"stroke_lo": 0.015, "stroke_hi": 0.025}}},
                                "the lower reading (ride_opt.control.fuzzy module notes)")):
        if candidates is not None and name not in candidates:
            continue
        f, b = _improvements(opts, range(seeds), ("passive", "fuzzy"), road_name="gravel", speed_mph=40.0)
        out.append(ControllerCandidate(name, ", ".join(f"{k}={v}" for k, v in opts.items()) or "none", source,
                                       tuple(range(seeds)), {k: tuple(v) for k, v in f.items()},
                                       {k: tuple(v) for k, v in b.items()}))
    return ControllerDiagnosis(tuple(out), {"fuzzy": (GRAVEL_FUZZY_THESIS, GRAVEL_FUZZY_THESIS)})


__all__ = ["design_report", "GRAVEL_FUZZY_THESIS", "gravel_fuzzy_sensitivity", "DECOMPOSITION_BANDS_HZ", "BandDecomposition", "JointFit", "band_decomposition", "fig_4_18_joint_fit",
           "DESIGN_TARGETS", "DESIGN_RANGES", "SMOOTH_THESIS", "CONTROLLER_CANDIDATES", "Sweep",
           "DesignSensitivity", "ControllerCandidate", "ControllerDiagnosis", "design_quantities",
           "design_sensitivity", "controller_diagnosis"]
