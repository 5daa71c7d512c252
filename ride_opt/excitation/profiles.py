"""Random road profiles in space and time, and the road inputs at each axle (thesis §3.2, eq. 3.13-3.14,
Table 3.3).

:func:`generate_profile` builds a Gaussian, stationary, band-limited profile as a sum
of cosines ``z(x) = Σ_k A_k cos(2π n_k x + φ_k)`` with deterministic amplitudes
``A_k = sqrt(2 S(n_k) Δn)`` on the grid ``n_k = k/L`` (``L`` the profile length, so the
profile is exactly ``L``-periodic) and independent uniform phases ``φ_k ∈ [0, 2π)``
drawn from ``numpy.random.default_rng(seed)``.  The sum is evaluated on a uniform
grid with one inverse real FFT, and in between by a periodic cubic spline; the slope
``dz/dx`` is the exact derivative of the same sum (spectral derivative), so the road
velocity ``V dz/dx`` at an axle is consistent with the displacement.

The thesis' own generator (eq. 3.13-3.14, Table 3.3) is ``method="thesis"``: it sums
``ξ(t) = a/(2πf) sin(2πft + Φ)``, ``a = A f^Q``, ``Φ ~ N(0, 1)`` in time at the speed it
was tuned for.  The thesis does not state its frequency grid; we use a uniform grid
``f = Δf, 2Δf, ...`` with ``Δf = 0.125 Hz`` up to the band's upper edge, because with
that spacing Table 3.3's smooth-highway ``A`` reproduces Wong's smooth-highway PSD at
60 mph to within 4 % over 1-50 Hz (the one-sided PSD of the sum is
``a²/((2πf)² 2Δf)``).  A uniform grid makes the road periodic in time with period
``1/Δf`` (8 s); with the same grid Table 3.3's gravel ``A`` matches Wong's gravel PSD
at 60 mph, i.e. 1.6x (+2 dB) above it at the 40 mph the table names (0.2 Hz spacing
would match at 40 mph).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import scipy.interpolate

from ride_opt import validation as val
from ride_opt.errors import ParameterError
from ride_opt.excitation.psd import RoadPSD, road_names, road_psd
from ride_opt.units import MPH

if TYPE_CHECKING:
    from ride_opt.excitation.bump import HalfSineBump

#: Thesis Table 3.3: road -> (A, Q, speed it was tuned for in m/s, Wong road it targets).
THESIS_GENERATOR = {
    "smooth_highway": (0.013282, -0.045, 60 * MPH, "smooth_highway"),
    "gravel": (0.0402018, -0.045, 40 * MPH, "gravel"),
}


@dataclass(frozen=True)
class TimeProfile:
    """A road profile sampled in time at constant speed.

    Attributes
    ----------
    t : ndarray
        Time, s.
    z : ndarray
        Elevation under the (front) wheel, m.
    zdot : ndarray
        Its time derivative ``V dz/dx``, m/s.
    speed_m_s : float
    """

    t: np.ndarray
    z: np.ndarray
    zdot: np.ndarray
    speed_m_s: float

    @property
    def fs_hz(self) -> float:
        """Sampling rate, Hz."""
        return 1.0 / (self.t[1] - self.t[0])

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t.tolist(), "z": self.z.tolist(), "zdot": self.zdot.tolist(),
                "speed_m_s": self.speed_m_s}


@dataclass(frozen=True)
class RoadProfile:
    """A random road profile ``z(x) = Σ A_k cos(2π n_k x + φ_k)``.

    Produced by :func:`generate_profile`.  ``x``/``z``/``slope`` hold the profile on
    its uniform generation grid; :meth:`elevation` and :meth:`slope_at` evaluate it
    anywhere (periodic continuation for the FFT method, the exact sum otherwise).

    Attributes
    ----------
    x : ndarray
        Distance, m.
    z : ndarray
        Elevation, m.
    slope : ndarray
        ``dz/dx`` (exact derivative of the sum).
    n_cycles_per_m, amplitudes_m, phases_rad : ndarray
        The components of the sum.
    psd : RoadPSD or None
        Target PSD (None only if built by hand).
    method : str
        ``"fft"`` or ``"thesis"``.
    seed : int
    band_cycles_per_m : tuple
        Spatial band ``(n_lo, n_hi)`` the components cover.
    """

    x: np.ndarray
    z: np.ndarray
    slope: np.ndarray
    n_cycles_per_m: np.ndarray
    amplitudes_m: np.ndarray
    phases_rad: np.ndarray
    psd: RoadPSD | None
    method: str
    seed: int
    band_cycles_per_m: tuple
    periodic: bool = True

    @property
    def length_m(self) -> float:
        """Profile length (period of the FFT profile), m."""
        return float(self.x[-1] + (self.x[1] - self.x[0]))

    @property
    def dx_m(self) -> float:
        return float(self.x[1] - self.x[0])

    @property
    def rms_m(self) -> float:
        """RMS elevation of the sum of cosines, ``sqrt(Σ A_k²/2)``, m."""
        return float(np.sqrt(0.5 * np.sum(self.amplitudes_m**2)))

    def _splines(self):
        # cached on the instance (frozen dataclass: use object.__setattr__)
        sp = self.__dict__.get("_spl")
        if sp is None:
            xs = np.append(self.x, self.length_m)
            sp = (scipy.interpolate.CubicSpline(xs, np.append(self.z, self.z[0]), bc_type="periodic"),
                  scipy.interpolate.CubicSpline(xs, np.append(self.slope, self.slope[0]),
                                                bc_type="periodic"))
            object.__setattr__(self, "_spl", sp)
        return sp

    def _direct(self, x, derivative):
        x = np.asarray(x, dtype=float)
        out = np.zeros(x.shape)
        flat = x.ravel()
        res = out.ravel()
        k = 2 * np.pi * self.n_cycles_per_m
        for i in range(0, flat.size, 4096):
            arg = np.outer(flat[i:i + 4096], k) + self.phases_rad
            if derivative:
                res[i:i + 4096] = -(np.sin(arg) * (self.amplitudes_m * k)).sum(axis=1)
            else:
                res[i:i + 4096] = (np.cos(arg) * self.amplitudes_m).sum(axis=1)
        return res.reshape(x.shape)

    def elevation(self, x_m: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Elevation ``z(x)`` in m at any distance (vectorised)."""
        if self.periodic:
            return self._splines()[0](np.mod(np.asarray(x_m, dtype=float), self.length_m))
        return self._direct(x_m, derivative=False)

    def slope_at(self, x_m: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Slope ``dz/dx`` at any distance (vectorised)."""
        if self.periodic:
            return self._splines()[1](np.mod(np.asarray(x_m, dtype=float), self.length_m))
        return self._direct(x_m, derivative=True)

    def to_time(self, speed_m_s: float, dt_s: float, duration_s: float | None = None, x0_m: float = 0.0) -> TimeProfile:
        """Sample the profile in time at constant speed: ``z(t) = z(x0 + V t)``.

        Parameters
        ----------
        speed_m_s : float
            Vehicle speed, m/s.
        dt_s : float
            Time step, s.
        duration_s : float, optional
            Default: the time to cover the profile length.
        x0_m : float
            Position at ``t = 0``, m.

        Returns
        -------
        TimeProfile
        """
        v = val.positive("speed_m_s", speed_m_s, "m/s")
        dt = val.positive("dt_s", dt_s, "s")
        dur = self.length_m / v if duration_s is None else val.positive("duration_s", duration_s, "s")
        t = np.arange(int(round(dur / dt))) * dt
        x = val.finite("x0_m", x0_m) + v * t
        return TimeProfile(t=t, z=self.elevation(x), zdot=v * self.slope_at(x), speed_m_s=v)

    def to_dict(self) -> dict[str, Any]:
        return {"x": self.x.tolist(), "z": self.z.tolist(), "slope": self.slope.tolist(),
                "method": self.method, "seed": self.seed,
                "band_cycles_per_m": list(self.band_cycles_per_m),
                "psd": None if self.psd is None else self.psd.to_dict(),
                "rms_m": self.rms_m}


def _band(psd_speed, f_band_hz, n_band):
    if n_band is not None:
        lo = val.positive("n_band_cycles_per_m[0]", n_band[0], "cycles/m")
        hi = val.positive("n_band_cycles_per_m[1]", n_band[1], "cycles/m")
    else:
        if psd_speed is None:
            raise ParameterError("speed_m_s", None,
                                 "a positive speed in m/s (needed to turn f_band_hz into a spatial "
                                 "band), or pass n_band_cycles_per_m")
        lo = val.positive("f_band_hz[0]", f_band_hz[0], "Hz") / psd_speed
        hi = val.positive("f_band_hz[1]", f_band_hz[1], "Hz") / psd_speed
    if hi <= lo:
        raise ParameterError("band", (lo, hi), "an upper band edge above the lower edge")
    return lo, hi


def generate_profile(psd: RoadPSD | str, *, length_m: float | None = None, duration_s: float | None = None,
                     speed_m_s: float | None = None, dx_m: float | None = None,
                     seed: int = 0, f_band_hz: Any = (0.1, 80.0),
                     n_band_cycles_per_m: tuple[float, float] | None = None, method: str = "fft",
                     thesis_A: float | None = None, thesis_Q: float | None = None, thesis_df_hz: float = 0.125,
                     thesis_phase: str = "normal") -> RoadProfile:
    """Generate a random, band-limited road profile from a PSD (thesis §3.2).

    Parameters
    ----------
    psd : RoadPSD or str
        Target PSD or a name for :func:`road_psd`.
    length_m : float, optional
        Profile length, m.  Alternatively give ``duration_s`` and ``speed_m_s``
        (length = V · duration).
    duration_s, speed_m_s : float, optional
        Run duration (s) and speed (m/s).  The speed also turns ``f_band_hz`` into a
        spatial band ``f/V``.
    dx_m : float, optional
        Grid step, m.  Default: ``1/(10 n_hi)`` (10 points per shortest wavelength, so
        the spline interpolation error is below 0.1 %).
    seed : int
        Seed of ``numpy.random.default_rng``: the same seed gives the same profile.
    f_band_hz : (float, float)
        Temporal band at ``speed_m_s``, Hz (default 0.1-80 Hz).
    n_band_cycles_per_m : (float, float), optional
        Spatial band, overrides ``f_band_hz``.
    method : {"fft", "thesis"}
        ``"fft"``: uniform-phase sum of cosines on the ``k/L`` grid matching ``psd``
        (see module notes).  ``"thesis"``: eq. 3.13-3.14 with Table 3.3's ``A, Q``.
    thesis_A, thesis_Q : float, optional
        Override Table 3.3's constants (default: those of ``psd.name``, which must be
        ``"smooth_highway"`` or ``"gravel"``).
    thesis_df_hz : float
        Frequency spacing of the thesis generator, Hz (not stated in the thesis;
        default 0.125 Hz, see module notes).
    thesis_phase : {"normal", "uniform"}
        Phase law: ``"normal"`` is the thesis' Φ ~ N(0, 1); ``"uniform"`` on [0, 2π).

    Returns
    -------
    RoadProfile
    """
    if isinstance(psd, str):
        psd = road_psd(psd)
    if not isinstance(psd, RoadPSD):
        raise ParameterError("psd", psd, "a RoadPSD or a road name: " + ", ".join(road_names()))
    val.one_of("method", method, ("fft", "thesis"))
    v = None if speed_m_s is None else val.positive("speed_m_s", speed_m_s, "m/s")
    if length_m is not None:
        length = val.positive("length_m", length_m, "m")
    elif duration_s is not None:
        dur = val.positive("duration_s", duration_s, "s")
        if v is None:
            raise ParameterError("speed_m_s", None, "a positive speed in m/s when duration_s is given")
        length = v * dur
    else:
        raise ParameterError("length_m", None, "a positive length in m (or duration_s with speed_m_s)")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError("seed", seed, "a non-negative integer")
    rng = np.random.default_rng(int(seed))

    if method == "thesis":
        return _thesis_profile(psd, length, v, dx_m, rng, int(seed), f_band_hz,
                               n_band_cycles_per_m, thesis_A, thesis_Q, thesis_df_hz, thesis_phase)

    n_lo, n_hi = _band(v, f_band_hz, n_band_cycles_per_m)
    dx = 1.0 / (10.0 * n_hi) if dx_m is None else val.positive("dx_m", dx_m, "m")
    if dx > 1.0 / (2.0 * n_hi):
        raise ParameterError("dx_m", dx_m, f"a step <= 1/(2 n_hi) = {1 / (2 * n_hi):.4g} m "
                                           "(Nyquist of the highest spatial frequency)")
    npts = int(np.ceil(length / dx))
    npts += npts % 2
    L = npts * dx  # the profile is exactly L-periodic
    dn = 1.0 / L
    k = np.arange(npts // 2 + 1)
    n = k * dn
    sel = (n >= n_lo) & (n <= n_hi) & (k > 0)
    if not np.any(sel):
        raise ParameterError("length_m", length_m, f"a profile longer than 1/n_lo = {1 / n_lo:.4g} m so "
                                                   "that the band holds at least one component")
    amp = np.zeros(n.size)
    amp[sel] = np.sqrt(2.0 * psd.spatial_psd(n[sel]) * dn)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=n.size)
    spec = amp * np.exp(1j * phase) * (npts / 2.0)
    z = np.fft.irfft(spec, n=npts)
    slope = np.fft.irfft(spec * (2j * np.pi * n), n=npts)
    return RoadProfile(x=np.arange(npts) * dx, z=z, slope=slope, n_cycles_per_m=n[sel],
                       amplitudes_m=amp[sel], phases_rad=phase[sel], psd=psd, method="fft",
                       seed=int(seed), band_cycles_per_m=(float(n_lo), float(n_hi)), periodic=True)


def _thesis_profile(psd, length, v, dx_m, rng, seed, f_band_hz, n_band, A, Q, df, phase_law):
    if A is None or Q is None:
        if psd.name not in THESIS_GENERATOR:
            raise ParameterError("psd.name", psd.name, "'smooth_highway' or 'gravel' for method='thesis' "
                                                       "(or pass thesis_A and thesis_Q)")
        A0, Q0, _, _ = THESIS_GENERATOR[psd.name]
        A = A0 if A is None else A
        Q = Q0 if Q is None else Q
    A = val.positive("thesis_A", A)
    Q = val.finite("thesis_Q", Q)
    df = val.positive("thesis_df_hz", df, "Hz")
    val.one_of("thesis_phase", phase_law, ("normal", "uniform"))
    if v is None:
        raise ParameterError("speed_m_s", None, "a positive speed in m/s for method='thesis' "
                                                "(eq. 3.14 is a function of time)")
    f_lo, f_hi = (f_band_hz if n_band is None else (n_band[0] * v, n_band[1] * v))
    f_lo = val.positive("f_band_hz[0]", f_lo, "Hz")
    f_hi = val.positive("f_band_hz[1]", f_hi, "Hz")
    f = np.arange(1, int(np.floor(f_hi / df)) + 1) * df
    f = f[f >= f_lo]
    if f.size == 0:
        raise ParameterError("f_band_hz", f_band_hz, f"a band wider than thesis_df_hz = {df:g} Hz")
    c = A * f**Q / (2 * np.pi * f)  # eq. 3.13-3.14 amplitude, m
    phi = rng.standard_normal(f.size) if phase_law == "normal" else rng.uniform(0, 2 * np.pi, f.size)
    # sin(θ) = cos(θ - π/2); spatial frequency n = f / V.  The grid f_k = k Δf is
    # uniform, so the sum is periodic in x with period V/Δf: evaluate one period by an
    # inverse FFT and tile it over a whole number of periods covering `length`.
    n = f / v
    k = np.rint(f / df).astype(int)
    period = v / df
    n_hi = n[-1]
    dx_req = 1.0 / (10.0 * n_hi) if dx_m is None else val.positive("dx_m", dx_m, "m")
    if dx_req > 1.0 / (2.0 * n_hi):
        raise ParameterError("dx_m", dx_m, f"a step <= 1/(2 n_hi) = {1 / (2 * n_hi):.4g} m")
    m = int(np.ceil(period / dx_req))
    m += m % 2
    dx = period / m
    phases = phi - np.pi / 2
    spec = np.zeros(m // 2 + 1, dtype=complex)
    spec[k] = c * np.exp(1j * phases) * (m / 2.0)
    nn = np.arange(m // 2 + 1) / period
    z1 = np.fft.irfft(spec, n=m)
    s1 = np.fft.irfft(spec * (2j * np.pi * nn), n=m)
    reps = max(1, int(np.ceil(length / period - 1e-9)))
    return RoadProfile(x=np.arange(m * reps) * dx, z=np.tile(z1, reps), slope=np.tile(s1, reps),
                       n_cycles_per_m=n, amplitudes_m=c, phases_rad=phases, psd=psd, method="thesis",
                       seed=seed, band_cycles_per_m=(float(n[0]), float(n_hi)), periodic=True)


@dataclass(frozen=True)
class AxleInputs:
    """Road displacement and velocity at each axle.

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Time, s.
    axle_offsets_m : ndarray, shape (na,)
        Distance of each axle behind the front axle, m.
    z : ndarray, shape (na, nt)
        Road elevation under each axle, m.
    zdot : ndarray, shape (na, nt)
        Its time derivative, m/s.
    speed_m_s : float
    delays_s : ndarray, shape (na,)
        ``x_axle / V``.
    """

    t: np.ndarray
    axle_offsets_m: np.ndarray
    z: np.ndarray
    zdot: np.ndarray
    speed_m_s: float
    delays_s: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t.tolist(), "axle_offsets_m": self.axle_offsets_m.tolist(),
                "z": self.z.tolist(), "zdot": self.zdot.tolist(), "speed_m_s": self.speed_m_s,
                "delays_s": self.delays_s.tolist()}


def axle_inputs(road: HalfSineBump | RoadProfile, axle_offsets_m: npt.ArrayLike, speed_m_s: float, t_s: npt.ArrayLike,
                x_front0_m: float = 0.0) -> AxleInputs:
    """Road displacement and velocity at each axle (the same road, delayed by x_axle/V).

    The front axle is at ``x_front0 + V t``; an axle ``d`` metres behind it is at
    ``x_front0 + V t - d``, so it sees the front axle's input ``d/V`` seconds later.
    Velocities are ``V dz/dx`` from the road's exact slope (not a finite difference).

    Parameters
    ----------
    road : RoadProfile or HalfSineBump
        Anything with ``elevation(x)`` and ``slope_at(x)``.
    axle_offsets_m : sequence of float
        Distances behind the front axle, m (>= 0), e.g. :attr:`ride_opt.params.TruckParameters.axle_positions`.
    speed_m_s : float
        Constant speed, m/s.
    t_s : array_like
        Times, s.
    x_front0_m : float
        Front-axle position at t = 0, m.  Random profiles are periodic, so positions
        before the start of the grid wrap around; the bump is zero off its extent.

    Returns
    -------
    AxleInputs
    """
    if not (hasattr(road, "elevation") and hasattr(road, "slope_at")):
        raise ParameterError("road", type(road).__name__, "a RoadProfile or HalfSineBump")
    v = val.positive("speed_m_s", speed_m_s, "m/s")
    offs = np.atleast_1d(np.asarray(axle_offsets_m, dtype=float))
    if offs.ndim != 1 or offs.size == 0 or np.any(~np.isfinite(offs)) or np.any(offs < 0):
        raise ParameterError("axle_offsets_m", axle_offsets_m, "a non-empty list of distances >= 0 m")
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    if t.ndim != 1 or np.any(~np.isfinite(t)):
        raise ParameterError("t_s", t_s, "a 1-d array of finite times in s")
    x = val.finite("x_front0_m", x_front0_m) + v * t[None, :] - offs[:, None]
    return AxleInputs(t=t, axle_offsets_m=offs, z=road.elevation(x), zdot=v * road.slope_at(x),
                      speed_m_s=v, delays_s=offs / v)
