"""Tests of road PSDs, generators, the bump and axle delays (thesis §3.2, §3.4.2)."""

import numpy as np
import pytest
import scipy.signal
import scipy.stats
from _tolerances import periodic_spline_error, print_half_unit

from ride_opt.errors import ParameterError
from ride_opt.excitation.bump import HalfSineBump
from ride_opt.excitation.profiles import axle_inputs, generate_profile
from ride_opt.excitation.psd import RoadPSD, road_psd
from ride_opt.params import load_truck
from ride_opt.units import MPH

#: the five axles of the default truck, m behind the front axle (Table A.1)
AXLES = tuple(load_truck().axle_positions)

V60 = 60 * MPH  # 26.8 m/s
V40 = 40 * MPH  # 17.9 m/s


def _band_errors(z, fs, psd, speed, f_lo=0.25, f_hi=50.0, nperseg=2**14):
    """Band-mean PSD error against the band-mean target, with its standard error.

    Hann periodograms of non-overlapping segments (independent for a stationary road much
    longer than its correlation length); the estimate is their mean, its standard error the
    segments' scatter / sqrt(K).  Returns ``(errors, standard errors, K)`` relative to the target.
    """
    f, _, p = scipy.signal.spectrogram(z, fs=fs, window="hann", nperseg=nperseg, noverlap=0,
                                       detrend="constant", scaling="density", mode="psd")
    n_seg = p.shape[1]
    n = np.arange(int(round(10 * np.log10(f_lo))), int(round(10 * np.log10(f_hi))) + 1)
    errs, ses = [], []
    for fc in 10.0 ** (n / 10):
        lo, hi = fc * 10**-0.05, fc * 10**0.05
        m = (f >= lo) & (f < hi)
        ff = np.linspace(lo, hi, 400)
        target = np.trapezoid(psd.temporal_psd(ff, speed), ff) / (hi - lo)
        per_segment = p[m].mean(axis=0) / target
        errs.append(per_segment.mean() - 1.0)
        ses.append(per_segment.std(ddof=1) / np.sqrt(n_seg))
    return np.array(errs), np.array(ses), n_seg


@pytest.mark.parametrize("name, speed", [("smooth_highway", V60), ("gravel", V40)])
def test_welch_psd_matches_target_per_third_octave(name, speed):
    psd = road_psd(name)
    prof = generate_profile(psd, duration_s=1200.0, speed_m_s=speed, seed=3)
    tp = prof.to_time(speed, 1 / 200)
    errs, se, k = _band_errors(tp.z, 200.0, psd, speed)
    assert errs.size == 24  # 0.25 ... 50 Hz
    # statistical bound: each band's error within its Student-t interval from the segment
    # scatter (K - 1 d.o.f.), Bonferroni-corrected for the 24 bands at a 1 % family level
    t_crit = scipy.stats.t.ppf(1 - 0.01 / (2 * errs.size), k - 1)
    assert np.all(np.abs(errs) <= t_crit * se), (errs, t_crit * se)
    # no bias over the bands: their mean within 3 standard errors of that mean (bands independent)
    assert abs(np.mean(errs)) <= 3 * np.sqrt(np.sum(se**2)) / errs.size


def test_component_power_equals_target_integral():
    # the sum of cosines carries S(n_k) dn per component (dn = 1/L): the grid variance
    # equals that sum, and the sum is the band integral of the target PSD plus the rectangle
    # rule's Euler-Maclaurin terms (closed forms below)
    psd = road_psd("smooth_highway")
    prof = generate_profile(psd, length_m=2000.0, n_band_cycles_per_m=(0.05, 2.0), seed=0)
    dn = 1.0 / prof.length_m
    # Parseval on the exactly periodic grid: round-off of an FFT of 6e4 points (1e-12)
    assert np.var(prof.z) == pytest.approx(np.sum(psd.spatial_psd(prof.n_cycles_per_m)) * dn, rel=1e-12)
    # the components sit on n_k = k / L inside the band
    n = prof.n_cycles_per_m
    np.testing.assert_allclose(np.diff(n), dn, rtol=1e-9)
    assert n[0] >= 0.05 and n[0] - dn < 0.05 and n[-1] <= 2.0 and n[-1] + dn > 2.0
    # Euler-Maclaurin: sum_k S(n_k) dn = int_{n_0}^{n_K} S dn + dn/2 (S(n_0) + S(n_K))
    # + dn^2/12 (S'(n_K) - S'(n_0)) + O(dn^4 S^(3)); the integral in closed form (S = C n^-N)
    C, N = psd.parameters["C_sp"], psd.parameters["N"]
    integral = C * (n[0] ** (1 - N) - n[-1] ** (1 - N)) / (N - 1)
    ends = dn / 2 * (C * n[0] ** -N + C * n[-1] ** -N)
    second = dn**2 / 12 * (-N * C * n[-1] ** (-N - 1) + N * C * n[0] ** (-N - 1))
    third = dn**4 / 720 * N * (N + 1) * (N + 2) * C * n[0] ** (-N - 3)     # size of the next term
    assert prof.rms_m**2 == pytest.approx(integral + ends + second, abs=2 * abs(third) + 1e-12 * integral)
    # against the band [0.05, 2.0] c/m itself: the rectangle rule's half bin at each edge
    # (0.55 % at the steep low edge) and the bits of band outside [n_0, n_K] are the whole difference
    band = C * (0.05 ** (1 - N) - 2.0 ** (1 - N)) / (N - 1)
    edge = C * (0.05 ** (1 - N) - n[0] ** (1 - N)) / (N - 1) + C * (n[-1] ** (1 - N) - 2.0 ** (1 - N)) / (N - 1)
    assert prof.rms_m**2 - band == pytest.approx(ends + second - edge, abs=2 * abs(third) + 1e-12 * band)


def test_psd_conventions_and_eq_3_12():
    psd = road_psd("smooth_highway")
    # Wong: S(n) = C_sp n^-N, n in cycles/m
    assert psd.spatial_psd(1.0) == pytest.approx(4.8e-7, rel=1e-12)
    assert psd.spatial_psd(0.1) == pytest.approx(4.8e-7 * 0.1**-2.1, rel=1e-12)
    # temporal: S_t(f) = S(f/V)/V ; closed form C V^(N-1) f^-N
    assert psd.temporal_psd(3.0, V60) == pytest.approx(4.8e-7 * V60**1.1 * 3.0**-2.1, rel=1e-12)
    # eq. 3.12 (rad/s) equals the Hz form divided by 2π
    w = 2 * np.pi * 3.0
    assert psd.temporal_psd_rad_s(w, V60) == pytest.approx(psd.temporal_psd(3.0, V60) / (2 * np.pi),
                                                           rel=1e-12)
    assert psd.temporal_psd_rad_s(w, V60) == pytest.approx((2 * np.pi * V60) ** 1.1 * 4.8e-7 / w**2.1,
                                                           rel=1e-12)


def test_road_table_values():
    # thesis Table 3.2 (Wong), the printed values exactly
    assert road_psd("gravel").parameters == {"C_sp": 4.4e-6, "N": 2.1}
    assert road_psd("smooth_runway").parameters == {"C_sp": 4.3e-11, "N": 3.8}
    assert road_psd("rough_runway").parameters == {"C_sp": 8.1e-6, "N": 2.1}
    # ISO 8608 geometric means: A 16e-6, B 64e-6, C 256e-6 ... H = 16e-6 * 4^7 m^3 at n0
    assert road_psd("iso_A").spatial_psd(0.1) == pytest.approx(16e-6, rel=1e-12)
    assert road_psd("iso_C").spatial_psd(0.1) == pytest.approx(256e-6, rel=1e-12)
    assert road_psd("iso_H").spatial_psd(0.1) == pytest.approx(16e-6 * 4**7, rel=1e-12)
    assert road_psd("iso_B").spatial_psd(1.0) == pytest.approx(64e-6 * 0.01, rel=1e-12)


def test_seed_reproducible_and_different_seeds_differ():
    a = generate_profile("gravel", length_m=500.0, speed_m_s=V40, seed=7)
    b = generate_profile("gravel", length_m=500.0, speed_m_s=V40, seed=7)
    c = generate_profile("gravel", length_m=500.0, speed_m_s=V40, seed=8)
    np.testing.assert_array_equal(a.z, b.z)
    assert a.rms_m == pytest.approx(c.rms_m, rel=1e-12)  # amplitudes are deterministic
    assert not np.allclose(a.phases_rad, c.phases_rad)
    # a different realisation.  Parseval on the periodic grid: the mean square of the difference is
    # exactly sum_k A_k^2 (1 - cos(phi_a,k - phi_c,k)) (round-off) ...
    np.testing.assert_allclose(a.n_cycles_per_m, c.n_cycles_per_m)
    msd = np.mean((a.z - c.z) ** 2)
    amp2 = a.amplitudes_m**2
    assert msd == pytest.approx(np.sum(amp2 * (1 - np.cos(a.phases_rad - c.phases_rad))), rel=1e-9)
    # ... whose mean over independent uniform phases is sum A_k^2 = 2 sigma^2 with standard deviation
    # sqrt(sum A_k^4 / 2) (Var cos = 1/2): within 3 standard deviations
    assert abs(msd - 2 * a.rms_m**2) <= 3 * np.sqrt(np.sum(amp2**2) / 2)


def test_slope_and_time_velocity_are_consistent():
    prof = generate_profile("smooth_highway", duration_s=20.0, speed_m_s=V60, seed=1)
    # between grid points the periodic cubic splines of z and of the spectral slope against the exact
    # sums: bounded by sum_k |amplitude_k| e(omega_k dx), e = scipy's periodic-spline error for a
    # unit sinusoid at that phase step (triangle inequality; 10 points per shortest wavelength)
    amp, om = prof.amplitudes_m, 2 * np.pi * prof.n_cycles_per_m
    e = periodic_spline_error(om * prof.dx_m)
    x = np.linspace(3.0, 40.0, 97) + 0.37 * prof.dx_m
    assert np.max(np.abs(prof.slope_at(x) - prof._direct(x, derivative=True))) <= np.sum(amp * om * e)
    assert np.max(np.abs(prof.elevation(x) - prof._direct(x, derivative=False))) <= np.sum(amp * e)
    # in time: z(t) = z(x0 + V t) and zdot = V dz/dx at the sampled positions, against the exact sums
    tp = prof.to_time(V60, 1e-3, duration_s=2.0, x0_m=5.0)
    xs = 5.0 + V60 * tp.t
    assert np.max(np.abs(tp.z - prof._direct(xs, derivative=False))) <= np.sum(amp * e)
    assert np.max(np.abs(tp.zdot - V60 * prof._direct(xs, derivative=True))) <= V60 * np.sum(amp * om * e)


def test_axle_delays():
    prof = generate_profile("gravel", duration_s=10.0, speed_m_s=V40, seed=4)
    t = np.arange(0, 9.0, 0.01)
    out = axle_inputs(prof, AXLES, V40, t, x_front0_m=15.0)
    assert out.z.shape == (5, t.size)
    np.testing.assert_allclose(out.delays_s, np.array(AXLES) / V40)
    # axle i at time t + d_i/V sees what the front axle saw at t (same road, delayed)
    d = AXLES[4]
    later = axle_inputs(prof, [d], V40, t + d / V40, x_front0_m=15.0)
    # the same road positions, x = x0 + V t - d, up to the round-off of forming x (1e-15 x): the
    # spline's change over that is |slope| 1e-15 x (1e-12 m, 1e-10 m/s bounds)
    np.testing.assert_allclose(later.z[0], out.z[0], atol=1e-12)
    np.testing.assert_allclose(later.zdot[0], out.zdot[0], atol=1e-10)
    # Table A.1: a+b, a+d, a+j+l+e, a+j+l+f
    a, b, dd, j, l, e, f = 2.21, 2.44, 3.76, 2.9, 5.725, 0.46, 1.83
    np.testing.assert_allclose(AXLES, [0, a + b, a + dd, a + j + l + e, a + j + l + f])


def test_half_sine_bump():
    bump = HalfSineBump()
    # §3.4.2 closed forms (round-off): half sine, 1 cm high, 50 cm long
    assert bump.elevation(0.25) == pytest.approx(0.01, rel=1e-12)  # 1 cm at mid-length
    assert bump.elevation(-0.1) == 0.0 and bump.elevation(0.6) == 0.0
    assert bump.slope_at(0.0) == pytest.approx(0.01 * np.pi / 0.5, rel=1e-12)
    # §3.4.2: "26.8 Hz" at 60 mph, printed to 0.1 Hz (V / 2L = 26.82 Hz)
    assert bump.input_frequency_hz(V60) == pytest.approx(26.8, abs=print_half_unit("26.8"))
    dt = 1e-4
    t = np.arange(0, 0.2, dt)
    out = axle_inputs(bump, [0.0, 1.32], V60, t, x_front0_m=-1.0)
    # front axle meets the bump at 1/V, rear one 1.32/V later: the sampled peaks lie within dt/2 of
    # the true ones (and their difference within dt); peak velocity h pi V / L, sampled within
    # 1 - cos(omega dt / 2) of it, omega = pi V / L
    i0 = np.argmax(out.z[0])
    assert t[i0] == pytest.approx((1.0 + 0.25) / V60, abs=dt / 2 + 1e-12)
    assert t[np.argmax(out.z[1])] - t[i0] == pytest.approx(1.32 / V60, abs=dt + 1e-12)
    omega = np.pi * V60 / 0.5
    assert np.max(out.zdot[0]) == pytest.approx(0.01 * omega, rel=1 - np.cos(omega * dt / 2) + 1e-12)


def test_thesis_generator_matches_wong_smooth_highway_at_60mph():
    psd = road_psd("smooth_highway")
    prof = generate_profile(psd, duration_s=10.0, speed_m_s=V60, seed=0, method="thesis")
    f = prof.n_cycles_per_m * V60
    assert f[0] == pytest.approx(0.125) and np.allclose(np.diff(f), 0.125)
    # the FFT/tiled evaluation equals eq. 3.14's direct sum of sines: between the grid points to the
    # periodic spline's error bound sum_k c_k e(omega_k dx) (as in test_slope_and_time_velocity_are_consistent)
    bound = np.sum(prof.amplitudes_m * periodic_spline_error(2 * np.pi * prof.n_cycles_per_m * prof.dx_m))
    x = np.linspace(0.0, 250.0, 301) + 0.013
    direct = prof._direct(x, derivative=False)
    assert np.max(np.abs(prof.elevation(x) - direct)) <= bound
    tp = prof.to_time(V60, 0.01, duration_s=10.0)
    xi = sum(a / (2 * np.pi * fk) * np.sin(2 * np.pi * fk * tp.t + ph) for a, fk, ph in
             zip(0.013282 * f**-0.045, f, prof.phases_rad + np.pi / 2))
    np.testing.assert_allclose(tp.z, xi, rtol=0, atol=bound)
    # line-spectrum PSD c^2/(2 df) against Wong: with c = A f^Q / (2 pi f) (eq. 3.13-3.14, Table 3.3)
    # it is K f^(2Q - 2 + N), K = A^2 / ((2 pi)^2 2 df C V^(N-1)) (closed form, round-off) ...
    ratio = prof.amplitudes_m**2 / (2 * 0.125) / psd.temporal_psd(f, V60)
    np.testing.assert_allclose(ratio, _thesis_ratio(0.013282, -0.045, psd, V60, f), rtol=1e-12)
    # ... and at 1 Hz, where the exponent drops out, Table 3.3's smooth-highway A gives Wong's level
    # to the print precision of Wong's C_sp = 4.8e-7 (+-0.05e-7, 1.04 %; A's 5 digits add 0.008 %)
    k_smooth = _thesis_ratio(0.013282, -0.045, psd, V60, 1.0)
    assert abs(k_smooth - 1) <= print_half_unit("4.8") / 4.8 + 2 * print_half_unit("0.013282") / 0.013282


def _thesis_ratio(A, Q, psd, speed, f):
    """Closed-form ratio of the thesis generator's line PSD (0.125 Hz grid) to Wong's PSD."""
    C, N = psd.parameters["C_sp"], psd.parameters["N"]
    return A**2 / ((2 * np.pi) ** 2 * 2 * 0.125 * C * speed ** (N - 1)) * np.asarray(f) ** (2 * Q - 2 + N)


def test_thesis_gravel_generator_closed_form():
    g = generate_profile("gravel", duration_s=10.0, speed_m_s=V40, seed=0, method="thesis")
    fg = g.n_cycles_per_m * V40
    rg = g.amplitudes_m**2 / (2 * 0.125) / road_psd("gravel").temporal_psd(fg, V40)
    np.testing.assert_allclose(rg, _thesis_ratio(0.0402018, -0.045, road_psd("gravel"), V40, fg), rtol=1e-12)
    # at 60 mph the same amplitudes give Wong's gravel level, to C_sp's print precision (4.4e-6: 1.1 %)
    assert abs(_thesis_ratio(0.0402018, -0.045, road_psd("gravel"), V60, 1.0) - 1) <= print_half_unit("4.4") / 4.4


@pytest.mark.xfail(strict=True, reason="Table 3.3 labels its gravel A 'Gravel Road @ 40 mph'; with the 0.125 Hz "
                   "grid that reproduces the smooth highway at 60 mph, its level at 1 Hz is 1.56x Wong's gravel "
                   "at 40 mph (= (60/40)^1.1, it matches at 60 mph) vs 1 +- 0.011 (C_sp = 4.4e-6 print "
                   "precision): the thesis does not state its frequency grid (0.2 Hz would match at 40 mph)")
def test_thesis_gravel_generator_matches_wong_at_40mph():
    k = _thesis_ratio(0.0402018, -0.045, road_psd("gravel"), V40, 1.0)
    assert abs(k - 1) <= print_half_unit("4.4") / 4.4, k


@pytest.mark.parametrize("kwargs, field", [
    (dict(psd="smooth_highway", duration_s=10.0, speed_m_s=0.0), "speed_m_s"),
    (dict(psd="smooth_highway", duration_s=0.0, speed_m_s=20.0), "duration_s"),
    (dict(psd="cobblestones", length_m=100.0), "road"),
    (dict(psd="smooth_highway", length_m=100.0), "speed_m_s"),
    (dict(psd="smooth_highway", length_m=100.0, speed_m_s=20.0, method="magic"), "method"),
    (dict(psd="smooth_highway", length_m=100.0, speed_m_s=20.0, seed=-1), "seed"),
    (dict(psd="smooth_highway", length_m=100.0, speed_m_s=20.0, dx_m=1.0), "dx_m"),
    (dict(psd="iso_C", length_m=100.0, speed_m_s=20.0, method="thesis"), "psd.name"),
])
def test_generate_profile_validation(kwargs, field):
    psd = kwargs.pop("psd")
    with pytest.raises(ParameterError) as err:
        generate_profile(psd, **kwargs)
    assert err.value.field == field
    assert "expected" in str(err.value)


def test_other_validation():
    with pytest.raises(ParameterError, match="speed_m_s"):
        road_psd("gravel").temporal_psd(1.0, 0.0)
    with pytest.raises(ParameterError, match="n_cycles_per_m"):
        road_psd("gravel").spatial_psd([0.0, 1.0])
    with pytest.raises(ParameterError, match="axle_offsets_m"):
        axle_inputs(HalfSineBump(), [-1.0], 20.0, [0.0])
    with pytest.raises(ParameterError, match="bump.height_m"):
        HalfSineBump(height_m=0.0)
    with pytest.raises(ParameterError, match="road_psd.model"):
        RoadPSD("x", "fourier", {})
