"""Tests of the ISO 2631-1 metrics (thesis §3.3, eq. 2.1, 3.15-3.18, Table 3.4)."""

import numpy as np
import pytest
import scipy.signal
import scipy.stats
from _tolerances import print_half_unit

from ride_opt import comfort
from ride_opt.errors import ParameterError
from ride_opt.units import G

# ISO 8041-1:2017 Annex B design-goal factors at the exact band centres 10^(n/10) Hz
# (Tables B.8 and B.3, printed to 4 significant figures; transcribed in the public
# test data of the `phonometry` package, tests/reference_data/vibration.py).
WK_ANNEX_B = {-10: 0.03121, -7: 0.1207, -3: 0.4188, 0: 0.4825, 3: 0.5308, 5: 0.8071, 6: 0.9648,
              7: 1.039, 8: 1.054, 9: 1.037, 12: 0.7743, 15: 0.4031, 18: 0.1857, 19: 0.1339}
WD_ANNEX_B = {-10: 0.06242, -3: 0.854, 0: 1.011, 1: 1.007, 3: 0.8913, 6: 0.5143, 9: 0.255,
              12: 0.1266, 15: 0.06299, 19: 0.0213}
# ISO 2631-1:1997 Table 3 at nominal frequencies (factors x 1000 printed to 3 digits)
WK_TABLE3 = {0.1: 0.0312, 0.5: 0.418, 1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 5.0: 1.039, 8.0: 1.036,
             16.0: 0.768, 31.5: 0.405, 63.0: 0.186}
WD_TABLE3 = {0.5: 0.853, 1.0: 1.011, 2.0: 0.890, 4.0: 0.512, 8.0: 0.253, 16.0: 0.125}


@pytest.mark.parametrize("name, table", [("Wk", WK_ANNEX_B), ("Wd", WD_ANNEX_B)])
def test_weighting_gain_matches_iso8041_annex_b(name, table):
    n = np.array(list(table))
    expected = np.array(list(table.values()))
    got = comfort.weighting_gain(name, 10.0 ** (n / 10.0))
    # the table is the exact function rounded to its printed digits: within half a unit of the last
    # printed digit of each entry (digits as transcribed above)
    half = np.array([print_half_unit(repr(v)) for v in table.values()])
    assert np.all(np.abs(got - expected) <= half * (1 + 1e-9)), np.abs(got - expected) / half


TABLE3_ENTRIES = [("Wk", f, v) for f, v in WK_TABLE3.items()] + [("Wd", f, v) for f, v in WD_TABLE3.items()]
TABLE3_MISSES = {("Wk", 16.0): "ISO 2631-1 Table 3 prints 768 (x 1000) for Wk at 16 Hz; the exact weighting gives "
                                "0.7687 at 16 Hz (0.7743 at the exact centre 15.85 Hz, which ISO 8041 Annex B "
                                "confirms to 4 digits): outside half a unit of 768 (+-0.0005)"}


@pytest.mark.parametrize("name, f, value", [
    pytest.param(*e, marks=pytest.mark.xfail(strict=True, reason=TABLE3_MISSES[e[:2]])) if e[:2] in TABLE3_MISSES
    else e for e in TABLE3_ENTRIES])
def test_weighting_gain_matches_iso2631_table3(name, f, value):
    # Table 3 gives the factors at the nominal frequencies, x 1000 to 3 digits: half a unit of the
    # last printed digit (0.0312 -> +-0.00005, 0.418 -> +-0.0005)
    assert abs(comfort.weighting_gain(name, f) - value) <= print_half_unit(repr(value)) * (1 + 1e-9)


def test_tf_and_state_space_agree_with_gain():
    f = np.array([0.2, 1.0, 5.0, 20.0, 70.0])
    for name in comfort.WEIGHTING_NAMES:
        num, den = comfort.weighting_tf(name)
        h_tf = np.abs(np.polyval(num, 2j * np.pi * f) / np.polyval(den, 2j * np.pi * f))
        A, B, C, D = comfort.weighting_state_space(name)
        h_ss = np.array([abs((C @ np.linalg.solve(2j * np.pi * fi * np.eye(A.shape[0]) - A, B) + D)[0, 0])
                         for fi in f])
        g = comfort.weighting_gain(name, f)
        # three evaluations of the ISO 2631-1 Annex A sections (expanded polynomial tf, state-space
        # resolvent, product of the factored sections): round-off of 8th-order polynomials (1e-9)
        np.testing.assert_allclose(h_tf, g, rtol=1e-9)
        np.testing.assert_allclose(h_ss, g, rtol=1e-9)
        assert np.all(np.linalg.eigvals(A).real < 0)  # stable
    assert comfort.weighting_state_space("Wk")[0].shape == (8, 8)
    assert comfort.weighting_state_space("Wd", include_lowpass=False)[0].shape == (4, 4)


@pytest.mark.parametrize("fs", [100.0, 200.0, 1000.0])
@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_digital_matches_analog_below_fs_over_10(name, fs):
    sos = comfort.digital_weighting_sos(name, fs)
    f = np.logspace(-1, np.log10(fs / 10), 300)
    g = comfort.weighting_gain(name, f)
    _, h = scipy.signal.sosfreqz(sos, worN=f, fs=fs)
    err = np.abs(np.abs(h) / g - 1)
    # reference: the textbook discretisation, scipy's bilinear transform of the analog weighting
    # (1.1-6.6 % here); the per-section pre-warped design must do at least as well below fs/10
    z, p, k = scipy.signal.tf2zpk(*comfort.weighting_tf(name))
    _, hb = scipy.signal.sosfreqz(scipy.signal.zpk2sos(*scipy.signal.bilinear_zpk(z, p, k, fs)), worN=f, fs=fs)
    assert err.max() <= np.max(np.abs(np.abs(hb) / g - 1)), err.max()
    # the same filter as an expanded polynomial: equal to the round-off of expanding and evaluating
    # it, |delta H| / |H| <= 2 n eps (prod_s sum|b_s| / |B(z)| + prod_s sum|a_s| / |A(z)|), the
    # a-priori bound from the sections' coefficient magnitudes (n = number of coefficients)
    b, a = comfort.digital_weighting(name, fs)
    fz = f[::30]
    _, h2 = scipy.signal.freqz(b, a, worN=fz, fs=fs)
    zi = np.exp(-2j * np.pi * fz / fs)
    bz, az = np.polyval(b[::-1], zi), np.polyval(a[::-1], zi)
    pb, pa = np.prod(np.abs(sos[:, :3]).sum(axis=1)), np.prod(np.abs(sos[:, 3:]).sum(axis=1))
    bound = 2 * a.size * np.finfo(float).eps * (pb / np.abs(bz) + pa / np.abs(az))
    assert np.all(np.abs(np.abs(h2) / np.abs(h[::30]) - 1) <= bound)


def test_third_octave_bands():
    b = comfort.third_octave_bands()
    assert len(b) == 30
    assert b.nominal_hz[0] == 0.1 and b.nominal_hz[-1] == 80.0
    assert list(b.nominal_hz[14:17]) == [2.5, 3.15, 4.0]
    np.testing.assert_allclose(b.centre_hz[10], 1.0)
    np.testing.assert_allclose(b.upper_hz[:-1], b.lower_hz[1:], rtol=1e-12)  # exact edges tile
    t = comfort.third_octave_bands(1.0, 80.0, edges="thesis")
    np.testing.assert_allclose(t.lower_hz / t.centre_hz, 0.89)  # eq. 3.15
    np.testing.assert_allclose(t.upper_hz / t.centre_hz, 1.12)


def test_band_rms_from_psd_is_root_of_integral():
    # flat PSD S0: band mean square = S0 * (f_hi - f_lo), exact (eq. 3.16 as printed)
    f = np.linspace(0.01, 100, 100001)
    s0 = 2e-3
    sp = comfort.band_rms_from_psd(f, np.full(f.size, s0))
    np.testing.assert_allclose(sp.mean_square, s0 * (sp.bands.upper_hz - sp.bands.lower_hz), rtol=1e-9)
    np.testing.assert_allclose(sp.rms, np.sqrt(sp.mean_square))


def _butter_bandpass_gain2(f, lo, hi, fs, order):
    """|H|^2 of a digital Butterworth band-pass (bilinear, pre-warped edges) in closed form."""
    w, wl, wh = (np.tan(np.pi * x / fs) for x in (f, lo, hi))
    return 1.0 / (1.0 + ((w**2 - wl * wh) / (w * (wh - wl))) ** (2 * order))


def test_band_rms_of_a_sine_lands_in_its_band():
    fs, f0, amp = 200.0, 5.0, 0.7
    t = np.arange(int(120 * fs)) / fs
    x = amp * np.sin(2 * np.pi * f0 * t)
    sp = comfort.band_rms_from_signal(x, fs, method="welch")
    k = int(np.argmax(sp.rms))
    assert sp.nominal_hz[k] == 5.0
    # Welch: one Hann segment of 120 s holds 600 whole periods, so the sine sits on a DFT line and
    # the periodic Hann window spreads it over exactly that line and its two neighbours, all inside
    # the 4.47-5.62 Hz band: the band holds A^2/2 exactly (round-off)
    assert sp.rms[k] == pytest.approx(amp / np.sqrt(2), rel=1e-12)
    # filter bank (3rd-order Butterworth per band): mean square = steady state |H(f0)|^2 A^2/2 plus a
    # start-up term C/T fixed once the transient has decayed (e^(-sigma T) ~ 1e-90), so
    # 2 ms(2T) - ms(T) is the steady state; |H|^2 in closed form (pre-warped Butterworth)
    ms = []
    for dur in (120.0, 240.0):
        tt = np.arange(int(dur * fs)) / fs
        ms.append(comfort.band_rms_from_signal(amp * np.sin(2 * np.pi * f0 * tt), fs, method="filter").mean_square[k])
    steady = amp**2 / 2 * _butter_bandpass_gain2(f0, sp.bands.lower_hz[k], sp.bands.upper_hz[k], fs, 3)
    assert 2 * ms[1] - ms[0] == pytest.approx(steady, rel=1e-9)


@pytest.mark.slow
def test_band_method_matches_time_filtering_on_broadband_signal():
    # band-passed white noise (0.5-60 Hz, 4th-order Butterworth), 300 s, 8 seeds.  The band method
    # (eq. 3.17) differs from time-domain weighting by an exact, computable bias: W at the band
    # centres instead of W(f) across each band (Welch), plus the band filters' skirts (filter bank).
    # Its expectation a_band / a_time = sqrt(int g_b G df / int |H_w|^2 G df) from the input PSD G,
    # g_b = sum_b W(f_c)^2 x (band indicator | |H_b|^2), H_w the digital weighting; the measured
    # ratio must match it to 3.5 standard errors of the seed mean (Student t, 7 d.o.f., 1 % two-sided)
    fs, dur, settle = 400.0, 300.0, 5.0
    bp = scipy.signal.butter(4, [0.5, 60.0], "bandpass", fs=fs, output="sos")
    f = np.linspace(1e-3, fs / 2, 100001)
    G = np.abs(scipy.signal.sosfreqz(bp, worN=f, fs=fs)[1]) ** 2
    bands = comfort.third_octave_bands()
    seeds = range(8)
    xs = [scipy.signal.sosfilt(bp, np.random.default_rng(s).standard_normal(int(dur * fs))) for s in seeds]
    t_crit = scipy.stats.t.ppf(0.995, len(xs) - 1)
    for name in ("Wk", "Wd"):
        ms_time = np.trapezoid(np.abs(scipy.signal.sosfreqz(comfort.digital_weighting_sos(name, fs),
                                                            worN=f, fs=fs)[1]) ** 2 * G, f)
        wc2 = comfort.weighting_gain(name, bands.centre_hz) ** 2
        g_welch, g_filter, startup = np.zeros_like(f), np.zeros_like(f), 0.0
        for w2, lo, hi in zip(wc2, bands.lower_hz, bands.upper_hz):
            g_welch += w2 * ((f >= lo) & (f < hi))
            sos = scipy.signal.butter(3, [lo, hi], btype="bandpass", fs=fs, output="sos")
            hb2 = np.abs(scipy.signal.sosfreqz(sos, worN=f, fs=fs)[1]) ** 2
            g_filter += w2 * hb2
            # the filter bank starts from rest: each band's output misses about its first
            # 1/(2 sigma_b) seconds (sigma_b: slowest pole's decay rate), a bias -1/(2 sigma_b T)
            sigma = -fs * np.log(np.abs(scipy.signal.sos2zpk(sos)[1])).max()
            startup += w2 * np.trapezoid(hb2 * G, f) / (2 * sigma * (dur - settle))
        startup /= np.trapezoid(g_filter * G, f)
        for method, g, allowance in (("welch", g_welch, 0.0), ("filter", g_filter, 2 * startup)):
            expected = np.sqrt(np.trapezoid(g * G, f) / ms_time)
            d = []
            for x in xs:
                a_time = comfort.weighted_rms(x, fs, name, settle_s=settle)
                spec = comfort.band_rms_from_signal(x[int(settle * fs):], fs, method=method)
                d.append(comfort.weighted_rms_from_bands(spec, name) / a_time / expected - 1)
            d = np.array(d)
            se = d.std(ddof=1) / np.sqrt(d.size)
            assert abs(d.mean()) <= allowance + t_crit * se, (name, method, d.mean(), se, allowance)


def test_vdv_mtvv_crest_factor_of_a_sine():
    fs, f0, amp, T = 1000.0, 5.0, 1.3, 20.0  # 200 samples per period: the peak is sampled
    t = np.arange(int(T * fs)) / fs
    x = amp * np.sin(2 * np.pi * f0 * t)
    # closed forms: ∫ A^4 sin^4 = 3 A^4 T / 8 ; running RMS over whole periods = A/sqrt(2).  Sums of
    # sin^2 and sin^4 over whole periods at 200 points per period equal the integrals exactly
    # (discrete orthogonality), and the peak is a sample: round-off only (1e-12)
    assert comfort.vdv(x, fs) == pytest.approx(amp * (3 * T / 8) ** 0.25, rel=1e-12)
    assert comfort.mtvv(x, fs) == pytest.approx(amp / np.sqrt(2), rel=1e-12)
    assert comfort.crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-12)
    # exponential running mean square (tau = 1 s) of A^2 sin^2 in steady state:
    # A^2/2 (1 - cos(2 w t - phi) / sqrt(1 + (2 w tau)^2)), so its maximum root is
    # A/sqrt(2) sqrt(1 + 1/sqrt(1 + (2 w tau)^2)) (0.79 % above A/sqrt(2)); tolerance: the
    # discrete-time averager and the sampled maximum, (2 w dt)^2 of the ripple
    w, dt = 2 * np.pi * f0, 1 / fs
    ripple = 1 / np.sqrt(1 + (2 * w * 1.0) ** 2)
    assert comfort.mtvv(x, fs, method="exponential") == pytest.approx(
        amp / np.sqrt(2) * np.sqrt(1 + ripple), rel=ripple * (2 * w * dt) ** 2)


def test_weighted_rms_of_sine_equals_gain_times_rms():
    fs, f0 = 500.0, 6.3
    t = np.arange(int(60 * fs)) / fs
    x = np.sin(2 * np.pi * f0 * t)
    sos = comfort.digital_weighting_sos("Wk", fs)
    h = np.abs(scipy.signal.sosfreqz(sos, worN=[f0], fs=fs)[1][0])
    # time filtering vs the filter's frequency response: after 10 s the start-up transient has
    # decayed by exp(-sigma 10 s) (sigma: slowest pole's decay rate, computed), 315 whole periods
    sigma = -fs * np.log(np.abs(scipy.signal.sos2zpk(sos)[1])).max()
    a_w = comfort.weighted_rms(x, fs, "Wk", settle_s=10.0)
    assert a_w == pytest.approx(h / np.sqrt(2), rel=np.exp(-sigma * 10.0) + 1e-9)
    # and that response against the analog W_k within the textbook bilinear transform's largest
    # error below fs/10 (as in test_digital_matches_analog_below_fs_over_10)
    f = np.logspace(-1, np.log10(fs / 10), 300)
    z, p, k = scipy.signal.tf2zpk(*comfort.weighting_tf("Wk"))
    hb = np.abs(scipy.signal.sosfreqz(scipy.signal.zpk2sos(*scipy.signal.bilinear_zpk(z, p, k, fs)),
                                      worN=f, fs=fs)[1])
    assert abs(h / comfort.weighting_gain("Wk", f0) - 1) <= np.max(np.abs(hb / comfort.weighting_gain("Wk", f) - 1))


def test_total_weighted_rms_eq_3_18():
    assert comfort.total_weighted_rms(0.3, 0.4) == pytest.approx(0.5)
    assert comfort.total_weighted_rms(0.3, 0.4, k_x=1.4) == pytest.approx(np.hypot(0.42, 0.4))


# (total weighted RMS in g as printed in the thesis, class printed beside it)
THESIS_CLASSES = [
    (0.028, "not uncomfortable"), (0.031, "not uncomfortable"),               # Table 5.5
    (0.036, "a little uncomfortable"), (0.04, "a little uncomfortable"),       # Table 4.3
    (0.043, "a little uncomfortable"), (0.045, "a little uncomfortable"),
    (0.046, "a little uncomfortable"), (0.052, "fairly uncomfortable"),
    (0.071, "fairly uncomfortable"), (0.079, "fairly uncomfortable"),
    (0.087, "fairly uncomfortable"), (0.095, "fairly uncomfortable"),
    (0.1, "uncomfortable"), (0.11, "uncomfortable"), (0.12, "uncomfortable"),
    (0.53, "extremely uncomfortable"),
]


@pytest.mark.parametrize("a_g, label", THESIS_CLASSES)
def test_comfort_class_reproduces_thesis(a_g, label):
    assert comfort.comfort_class(a_g * G).label == label


def test_comfort_class_rules_and_overlaps():
    c = comfort.comfort_class(0.9)
    assert c.overlapping == ("fairly uncomfortable", "uncomfortable")
    assert comfort.comfort_class(0.9, rule="lower").label == "uncomfortable"
    assert comfort.comfort_class(0.9, rule="upper").label == "fairly uncomfortable"
    assert comfort.comfort_class(0.3).label == "not uncomfortable"
    assert comfort.comfort_class(2.0).label == "very uncomfortable"
    assert comfort.comfort_class(3.0).label == "extremely uncomfortable"
    assert c.to_dict()["a_w_g"] == pytest.approx(0.9 / 9.80665)


def test_iso1974_boundaries():
    f, a8 = comfort.iso2631_1974_boundary("vertical", 8.0)
    assert f[0] == 1.0 and f[-1] == 80.0 and f.size == 20
    lvl = dict(zip(f, a8))
    assert lvl[4.0] == lvl[8.0] == pytest.approx(0.315)
    assert lvl[1.0] == pytest.approx(0.63)         # ∝ f^-1/2 below 4 Hz
    assert lvl[16.0] == pytest.approx(0.63)        # ∝ f above 8 Hz
    assert lvl[80.0] == pytest.approx(3.15)
    _, ax = comfort.iso2631_1974_boundary("longitudinal", 2.5)
    lx = dict(zip(f, ax))
    assert lx[1.0] == lx[2.0] == pytest.approx(0.50)
    assert lx[8.0] == pytest.approx(2.0)
    _, rc = comfort.iso2631_1974_boundary("vertical", 8.0, "reduced_comfort")
    _, el = comfort.iso2631_1974_boundary("vertical", 8.0, "exposure_limit")
    np.testing.assert_allclose(rc, a8 / 3.15)
    np.testing.assert_allclose(el, 2 * a8)


def test_ride_metrics_result():
    rng = np.random.default_rng(1)
    fs = 200.0
    z = scipy.signal.sosfilt(scipy.signal.butter(2, [1.0, 10.0], "bandpass", fs=fs, output="sos"),
                             rng.standard_normal(int(60 * fs)))
    m = comfort.ride_metrics(z, fs, a_x=0.5 * z)
    assert m.a_total == pytest.approx(np.hypot(m.a_wz, m.a_wx))
    assert m.comfort.label == comfort.comfort_class(m.a_total).label
    d = m.to_dict()
    assert set(d) >= {"a_wz", "a_wx", "a_total", "vdv_z", "mtvv_z", "comfort"}


@pytest.mark.parametrize("call, field", [
    (lambda: comfort.weighting_gain("Wz", 1.0), "weighting"),
    (lambda: comfort.weighting_tf("Wb"), "weighting"),
    (lambda: comfort.digital_weighting_sos("Wk", 0.0), "fs"),
    (lambda: comfort.digital_weighting_sos("Wk", 5.0), "fs"),
    (lambda: comfort.weighted_rms(np.ones(100), 100.0, "Wk", settle_s=5.0), "settle_s"),
    (lambda: comfort.comfort_class(-0.1), "a_w_m_s2"),
    (lambda: comfort.comfort_class(0.5, rule="median"), "rule"),
    (lambda: comfort.vdv([np.nan, 1.0], 100.0), "a_w"),
    (lambda: comfort.mtvv(np.ones(50), 100.0), "tau_s"),
    (lambda: comfort.iso2631_1974_boundary("lateral"), "direction"),
    (lambda: comfort.iso2631_1974_boundary("vertical", 4.0), "exposure_h"),
    (lambda: comfort.iso2631_1974_boundary("vertical", 8.0, f_hz=[0.5]), "f_hz"),
    (lambda: comfort.band_rms_from_signal(np.ones(1000), 100.0), "fs"),
    (lambda: comfort.third_octave_bands(edges="iec"), "edges"),
    (lambda: comfort.crest_factor(np.zeros(10)), "a_w"),
])
def test_validation_errors(call, field):
    with pytest.raises(ParameterError) as err:
        call()
    assert err.value.field == field
    assert "expected" in str(err.value)
