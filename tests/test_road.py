"""Tests of road PSDs, generators, the bump and axle delays (thesis §3.2, §3.4.2)."""

import numpy as np
import pytest
import scipy.signal

from ride_opt.excitation.bump import HalfSineBump
from ride_opt.excitation.profiles import axle_inputs, generate_profile
from ride_opt.excitation.psd import RoadPSD, road_psd
from ride_opt.units import MPH
from ride_opt.errors import ParameterError
from ride_opt.params import load_truck

#: the five axles of the default truck, m behind the front axle (Table A.1)
AXLES = tuple(load_truck().axle_positions)

V60 = 60 * MPH  # 26.8 m/s
V40 = 40 * MPH  # 17.9 m/s


def _band_errors(z, fs, psd, speed, f_lo=0.25, f_hi=50.0, nperseg=2**14):
    """Relative error of the band-mean Welch PSD against the band-mean target."""
    f, p = scipy.signal.welch(z, fs=fs, nperseg=nperseg)
    n = np.arange(int(round(10 * np.log10(f_lo))), int(round(10 * np.log10(f_hi))) + 1)
    errs = []
    for fc in 10.0 ** (n / 10):
        lo, hi = fc * 10**-0.05, fc * 10**0.05
        m = (f >= lo) & (f < hi)
        ff = np.linspace(lo, hi, 400)
        target = np.trapezoid(psd.temporal_psd(ff, speed), ff) / (hi - lo)
        errs.append(p[m].mean() / target - 1.0)
    return np.array(errs)


@pytest.mark.parametrize("name, speed", [("smooth_highway", V60), ("gravel", V40)])
def test_welch_psd_matches_target_per_third_octave(name, speed):
    psd = road_psd(name)
    prof = generate_profile(psd, duration_s=1200.0, speed_m_s=speed, seed=3)
    tp = prof.to_time(speed, 1 / 200)
    errs = _band_errors(tp.z, 200.0, psd, speed)
    assert errs.size == 24  # 0.25 ... 50 Hz
    # 10 %: the brief's criterion.  Amplitudes are deterministic, so the scatter is only
    # the random-phase beating inside each Welch bin: with 1200 s and 82 s segments it
    # was at most 7 % in any band over seeds 0-7 (measured).
    assert np.max(np.abs(errs)) < 0.10
    # no bias: the mean over bands is within 2 % (measured below 1 %)
    assert abs(np.mean(errs)) < 0.02


def test_component_power_equals_target_integral():
    # the sum of cosines carries S(n_k) dn per component (dn = 1/L): the grid variance
    # equals that sum (FFT scaling; round-off), and the sum equals the integral of the
    # target PSD over the band to 1 % (rectangle rule: half a bin at the steep low
    # edge adds 0.5 dn (N-1)/n_lo = 0.55 % here)
    psd = road_psd("smooth_highway")
    prof = generate_profile(psd, length_m=2000.0, n_band_cycles_per_m=(0.05, 2.0), seed=0)
    dn = 1.0 / prof.length_m
    assert np.var(prof.z) == pytest.approx(np.sum(psd.spatial_psd(prof.n_cycles_per_m)) * dn, rel=1e-9)
    n = np.linspace(0.05, 2.0, 20001)
    assert prof.rms_m**2 == pytest.approx(np.trapezoid(psd.spatial_psd(n), n), rel=1e-2)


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
    # a different realisation: independent phases give an RMS difference of about
    # sqrt(2) sigma; a few low-frequency components dominate gravel, so require > 0.5 sigma
    assert not np.allclose(a.phases_rad, c.phases_rad)
    assert np.sqrt(np.mean((a.z - c.z) ** 2)) > 0.5 * a.rms_m


def test_slope_and_time_velocity_are_consistent():
    prof = generate_profile("smooth_highway", duration_s=20.0, speed_m_s=V60, seed=1)
    # spline of the spectral slope vs the exact derivative of the sum, between grid
    # points: < 0.5 % of the slope RMS (10 points per shortest wavelength)
    x = np.linspace(3.0, 40.0, 97) + 0.37 * prof.dx_m
    exact_slope = prof._direct(x, derivative=True)
    slope_rms = np.sqrt(np.mean(prof.slope**2))
    assert np.max(np.abs(prof.slope_at(x) - exact_slope)) < 5e-3 * slope_rms
    exact = prof._direct(x, derivative=False)
    assert np.max(np.abs(prof.elevation(x) - exact)) < 1e-3 * prof.rms_m
    # zdot = V dz/dx vs a central difference of z(t) at dt = 0.1 ms (error (ω dt)²/6 is
    # 0.04 % at 80 Hz, plus spline noise): within 1 % of the velocity RMS
    tp = prof.to_time(V60, 1e-4, duration_s=2.0)
    fd = np.gradient(tp.z, tp.t)
    vrms = np.sqrt(np.mean(tp.zdot**2))
    assert np.max(np.abs(tp.zdot[2:-2] - fd[2:-2])) < 1e-2 * vrms


def test_axle_delays():
    prof = generate_profile("gravel", duration_s=10.0, speed_m_s=V40, seed=4)
    t = np.arange(0, 9.0, 0.01)
    out = axle_inputs(prof, AXLES, V40, t, x_front0_m=15.0)
    assert out.z.shape == (5, t.size)
    np.testing.assert_allclose(out.delays_s, np.array(AXLES) / V40)
    # axle i at time t + d_i/V sees what the front axle saw at t (same road, delayed)
    d = AXLES[4]
    later = axle_inputs(prof, [d], V40, t + d / V40, x_front0_m=15.0)
    np.testing.assert_allclose(later.z[0], out.z[0], atol=1e-12)
    np.testing.assert_allclose(later.zdot[0], out.zdot[0], atol=1e-10)
    # Table A.1: a+b, a+d, a+j+l+e, a+j+l+f
    a, b, dd, j, l, e, f = 2.21, 2.44, 3.76, 2.9, 5.725, 0.46, 1.83
    np.testing.assert_allclose(AXLES, [0, a + b, a + dd, a + j + l + e, a + j + l + f])


def test_half_sine_bump():
    bump = HalfSineBump()
    assert bump.elevation(0.25) == pytest.approx(0.01)  # 1 cm at mid-length
    assert bump.elevation(-0.1) == 0.0 and bump.elevation(0.6) == 0.0
    assert bump.slope_at(0.0) == pytest.approx(0.01 * np.pi / 0.5)
    # §3.4.2: 26.8 Hz at 60 mph
    assert bump.input_frequency_hz(V60) == pytest.approx(26.8, abs=0.05)
    t = np.arange(0, 0.2, 1e-4)
    out = axle_inputs(bump, [0.0, 1.32], V60, t, x_front0_m=-1.0)
    # front axle meets the bump at 1/V, rear one 1.32/V later; peak velocity h π V / L
    i0 = np.argmax(out.z[0])
    assert t[i0] == pytest.approx((1.0 + 0.25) / V60, abs=2e-4)
    assert t[np.argmax(out.z[1])] - t[i0] == pytest.approx(1.32 / V60, abs=2e-4)
    assert np.max(out.zdot[0]) == pytest.approx(0.01 * np.pi * V60 / 0.5, rel=1e-3)


def test_thesis_generator_matches_wong_smooth_highway_at_60mph():
    psd = road_psd("smooth_highway")
    prof = generate_profile(psd, duration_s=10.0, speed_m_s=V60, seed=0, method="thesis")
    f = prof.n_cycles_per_m * V60
    assert f[0] == pytest.approx(0.125) and np.allclose(np.diff(f), 0.125)
    # the FFT/tiled evaluation equals eq. 3.14's direct sum of sines (round-off + spline)
    x = np.linspace(0.0, 250.0, 301) + 0.013
    direct = prof._direct(x, derivative=False)
    assert np.max(np.abs(prof.elevation(x) - direct)) < 1e-3 * prof.rms_m
    tp = prof.to_time(V60, 0.01, duration_s=10.0)
    xi = sum(a / (2 * np.pi * fk) * np.sin(2 * np.pi * fk * tp.t + ph) for a, fk, ph in
             zip(0.013282 * f**-0.045, f, prof.phases_rad + np.pi / 2))
    np.testing.assert_allclose(tp.z, xi, atol=1e-3 * prof.rms_m)
    # line-spectrum PSD c²/(2Δf) against Wong at 60 mph: within 5 % for 1-50 Hz
    # (the exponent 2-2Q = 2.09 vs N = 2.1 drifts by f^0.01, measured -0.3 ... +3.9 %)
    m = (f >= 1.0) & (f <= 50.0)
    ratio = prof.amplitudes_m[m] ** 2 / (2 * 0.125) / psd.temporal_psd(f[m], V60)
    assert np.all(np.abs(ratio - 1) < 0.05)
    # Table 3.3's gravel A with the same grid matches Wong's gravel at 60 mph, not 40 mph:
    # at 40 mph it is 1.6x (+2 dB) above the target (reported, not a thesis claim)
    g = generate_profile("gravel", duration_s=10.0, speed_m_s=V40, seed=0, method="thesis")
    fg = g.n_cycles_per_m * V40
    mg = (fg >= 1.0) & (fg <= 50.0)
    rg = g.amplitudes_m[mg] ** 2 / (2 * 0.125) / road_psd("gravel").temporal_psd(fg[mg], V40)
    assert np.median(rg) == pytest.approx(1.6, rel=0.05)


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
