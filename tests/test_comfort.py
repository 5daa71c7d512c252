"""Tests of the ISO 2631-1 metrics (thesis §3.3, eq. 2.1, 3.15-3.18, Table 3.4)."""

import numpy as np
import pytest
import scipy.signal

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
    # 0.1 %: the table is the exact function rounded to 4 significant figures (<= 0.05 %)
    np.testing.assert_allclose(got, expected, rtol=1e-3)


@pytest.mark.parametrize("name, table", [("Wk", WK_TABLE3), ("Wd", WD_TABLE3)])
def test_weighting_gain_matches_iso2631_table3(name, table):
    f = np.array(list(table))
    # 0.5 %: Table 3 is printed to 3 digits (x 1000), i.e. up to 0.16 % rounding at 0.3
    # and 1.6 % at 0.0312; measured worst case 0.2 % (Wk, 4 Hz)
    np.testing.assert_allclose(comfort.weighting_gain(name, f), list(table.values()), rtol=5e-3)


def test_tf_and_state_space_agree_with_gain():
    f = np.array([0.2, 1.0, 5.0, 20.0, 70.0])
    for name in comfort.WEIGHTING_NAMES:
        num, den = comfort.weighting_tf(name)
        h_tf = np.abs(np.polyval(num, 2j * np.pi * f) / np.polyval(den, 2j * np.pi * f))
        A, B, C, D = comfort.weighting_state_space(name)
        h_ss = np.array([abs((C @ np.linalg.solve(2j * np.pi * fi * np.eye(A.shape[0]) - A, B) + D)[0, 0])
                         for fi in f])
        g = comfort.weighting_gain(name, f)
        np.testing.assert_allclose(h_tf, g, rtol=1e-9)  # round-off
        np.testing.assert_allclose(h_ss, g, rtol=1e-9)
        assert np.all(np.linalg.eigvals(A).real < 0)  # stable
    assert comfort.weighting_state_space("Wk")[0].shape == (8, 8)
    assert comfort.weighting_state_space("Wd", include_lowpass=False)[0].shape == (4, 4)


@pytest.mark.parametrize("fs", [100.0, 200.0, 1000.0])
@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_digital_matches_analog_below_fs_over_10(name, fs):
    sos = comfort.digital_weighting_sos(name, fs)
    f = np.logspace(-1, np.log10(fs / 10), 300)
    _, h = scipy.signal.sosfreqz(sos, worN=f, fs=fs)
    err = np.abs(np.abs(h) / comfort.weighting_gain(name, f) - 1)
    # 2 %: the brief's criterion (measured at most 0.86 %, Wd at fs = 200 Hz)
    assert err.max() < 0.02
    b, a = comfort.digital_weighting(name, fs)
    _, h2 = scipy.signal.freqz(b, a, worN=f[::30], fs=fs)
    # same filter; 0.5 %: the expanded 8th-order polynomial loses digits to round-off when
    # its poles crowd z = 1 (0.15 % measured at fs = 1000 Hz) - use the SOS form
    np.testing.assert_allclose(np.abs(h2), np.abs(h[::30]), rtol=5e-3)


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


def test_band_rms_of_a_sine_lands_in_its_band():
    fs, f0, amp = 200.0, 5.0, 0.7
    t = np.arange(int(120 * fs)) / fs
    x = amp * np.sin(2 * np.pi * f0 * t)
    for method in ("welch", "filter"):
        sp = comfort.band_rms_from_signal(x, fs, method=method)
        k = int(np.argmax(sp.rms))
        assert sp.nominal_hz[k] == 5.0
        # the band holds the sine's RMS A/sqrt(2): 3 % (Hann leakage / Butterworth ripple)
        assert sp.rms[k] == pytest.approx(amp / np.sqrt(2), rel=0.03)


def test_band_method_matches_time_filtering_on_broadband_signal():
    rng = np.random.default_rng(0)
    fs = 400.0
    x = rng.standard_normal(int(300 * fs))
    x = scipy.signal.sosfilt(scipy.signal.butter(4, [0.5, 60.0], "bandpass", fs=fs, output="sos"), x)
    for name in ("Wk", "Wd"):
        a_time = comfort.weighted_rms(x, fs, name, settle_s=5.0)
        seg = x[int(5 * fs):]
        for method in ("welch", "filter"):
            a_band = comfort.weighted_rms_from_bands(comfort.band_rms_from_signal(seg, fs, method=method), name)
            # 5 %: the band method evaluates W at band centres only (measured: 0.1-0.3 %
            # via Welch, 2.4 % via 6-pole band filters, whose skirts overlap)
            assert a_band == pytest.approx(a_time, rel=0.05)


def test_vdv_mtvv_crest_factor_of_a_sine():
    fs, f0, amp, T = 1000.0, 5.0, 1.3, 20.0  # 200 samples per period: the peak is sampled
    t = np.arange(int(T * fs)) / fs
    x = amp * np.sin(2 * np.pi * f0 * t)
    # closed forms: ∫ A^4 sin^4 = 3 A^4 T / 8 ; running RMS over whole periods = A/sqrt(2)
    assert comfort.vdv(x, fs) == pytest.approx(amp * (3 * T / 8) ** 0.25, rel=1e-6)
    assert comfort.mtvv(x, fs) == pytest.approx(amp / np.sqrt(2), rel=1e-6)
    assert comfort.crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-6)
    # exponential running RMS approaches A/sqrt(2) from below with a 2f ripple of
    # relative size ~ 1/(4π f τ) = 2 %
    assert comfort.mtvv(x, fs, method="exponential") == pytest.approx(amp / np.sqrt(2), rel=0.03)


def test_weighted_rms_of_sine_equals_gain_times_rms():
    fs, f0 = 500.0, 6.3
    t = np.arange(int(60 * fs)) / fs
    x = np.sin(2 * np.pi * f0 * t)
    # after 10 s the 0.4 Hz high pass has settled; 0.9 % is the digital filter's accuracy
    assert comfort.weighted_rms(x, fs, "Wk", settle_s=10.0) == pytest.approx(
        comfort.weighting_gain("Wk", f0) / np.sqrt(2), rel=0.009)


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
