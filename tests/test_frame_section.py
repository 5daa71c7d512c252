"""Tests of the frame section and beaming frequency (thesis §4.2, eq. 4.1-4.3, app. C)."""

import math

import numpy as np
import pytest
from _tolerances import print_half_unit

from ride_opt.errors import ParameterError
from ride_opt.models.beam import beaming_omega_rad_per_s, first_mode_beta_l
from ride_opt.models.channels import STANDARD_CHANNELS, standard_channel_study
from ride_opt.models.frame_section import (
    COMPONENTS_MASS_KG_C9,
    COMPONENTS_MASS_KG_TABLE_C1,
    ChannelSection,
    FrameSection,
    frame_beaming,
    frequency_ratio_eq_4_3,
    plate_curve,
    plate_result,
    plates_for_frequency,
)

# ---------------------------------------------------------------- beta*l roots

def test_free_pinned_root_matches_table_c1():
    # Table C.1 footer / C.17 print 3.926602 (6 decimals); C.11's 3.923 is a typo
    bl = first_mode_beta_l()
    assert bl == pytest.approx(3.926602, abs=5e-7)
    assert first_mode_beta_l("pinned-free") == bl
    # independent check: it is a root of tan x = tanh x to round-off
    assert math.tan(bl) - math.tanh(bl) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("boundary, expected", [
    # textbook first roots (Blevins), quoted to 4-5 decimals
    ("clamped-free", 1.87510), ("free-free", 4.73004), ("pinned-pinned", math.pi),
    ("clamped-clamped", 4.73004), ("clamped-pinned", 3.92660),
])
def test_other_boundary_roots(boundary, expected):
    assert first_mode_beta_l(boundary) == pytest.approx(expected, abs=1e-5)


def test_unknown_boundary():
    with pytest.raises(ParameterError, match="boundary"):
        first_mode_beta_l("hinged-ish")


# ---------------------------------------------------------------- channel section

def test_nominal_channel_properties_c4_c7():
    ch = ChannelSection()  # h = 300, b = 75, t = 7 mm (C.3)
    # C.4: 36.19e6 mm^4 printed to 4 digits -> 0.02 %; uses h - 2t = 286 (C.6), not C.3's 284
    assert ch.second_moment_mm4 == pytest.approx(36.19e6, rel=2e-4)
    assert ch.second_moment_mm4 == pytest.approx((75 * 300**3 - 68 * 286**3) / 12, rel=1e-12)
    # C.7: 3.05e3 mm^2 printed to 3 digits (exact 3052 mm^2)
    assert ch.area_mm2 == pytest.approx(3.05e3, rel=2e-3)
    # independent: web + two flange overhangs
    assert ch.area_mm2 == pytest.approx(300 * 7 + 2 * 68 * 7, rel=1e-12)


def test_channel_inertia_independent_composition():
    # independent: web rectangle + two flange overhangs via parallel axis
    h, b, t = 254.0, 90.0, 9.5
    ch = ChannelSection(web_depth_mm=h, flange_width_mm=b, thickness_mm=t)
    web = t * h**3 / 12
    fw = b - t
    flange = fw * t**3 / 12 + fw * t * (h / 2 - t / 2) ** 2
    assert ch.second_moment_mm4 == pytest.approx(web + 2 * flange, rel=1e-12)


def test_frame_section_two_channels_c5_c8():
    fs = FrameSection()
    assert fs.second_moment_m4 == pytest.approx(7.237e-5, rel=2e-4)  # C.5, 4 digits
    assert fs.area_m2 == pytest.approx(6.1e-3, rel=1e-3)  # C.8, printed 6.1e-3 (6.104e-3)
    assert fs.mass_per_length_kg_per_m == pytest.approx(7800 * 6.104e-3, rel=1e-12)
    d = fs.to_dict()
    assert d["channel"]["web_depth_mm"] == 300.0 and d["plate_thickness_mm"] == 0.0


def test_plates_c14_c16():
    fs = FrameSection(plate_thickness_mm=50.0)
    assert fs.plate_area_m2 == pytest.approx(0.015, rel=1e-12)  # C.14, exact arithmetic
    # C.15/C.16: 198.4e6 mm^4 printed to 4 digits (exact 198.4375e6)
    assert fs.plate_second_moment_m4 == pytest.approx(198.4e-6, rel=3e-4)
    assert fs.plate_second_moment_m4 == pytest.approx(300 * (350**3 - 300**3) / 24 * 1e-12,
                                                      rel=1e-12)
    # exact plate spanning 150..200 mm: 4 b (200^3 - 150^3)/3 (closed form)
    ex = FrameSection(plate_thickness_mm=50.0, plate_model="exact")
    assert ex.plate_second_moment_m4 == pytest.approx(300 * (200**3 - 150**3) / 3 * 1e-12,
                                                      rel=1e-12)
    assert ex.plate_area_m2 == fs.plate_area_m2


@pytest.mark.parametrize("kwargs, field", [
    (dict(thickness_mm=-1.0), "thickness_mm"),
    (dict(thickness_mm=0.0), "thickness_mm"),
    (dict(web_depth_mm=14.0, thickness_mm=7.0), "web_depth_mm"),
    (dict(flange_width_mm=5.0, thickness_mm=7.0), "flange_width_mm"),
    (dict(flange_width_mm=float("nan")), "flange_width_mm"),
    (dict(web_depth_mm="deep"), "web_depth_mm"),
])
def test_channel_validation(kwargs, field):
    with pytest.raises(ParameterError) as err:
        ChannelSection(**kwargs)
    assert err.value.field == field
    assert "expected" in str(err.value) and field in str(err.value)


def test_web_depth_message_states_limit():
    with pytest.raises(ParameterError, match=r"> 2 \* thickness_mm = 14 mm"):
        ChannelSection(web_depth_mm=10.0, thickness_mm=7.0)


@pytest.mark.parametrize("kwargs, field", [
    (dict(plate_thickness_mm=-5.0), "plate_thickness_mm"),
    (dict(plate_model="approx"), "plate_model"),
    (dict(n_channels=0), "n_channels"),
    (dict(channel="C12"), "channel"),
    (dict(density_kg_per_m3=0.0), "density_kg_per_m3"),
])
def test_frame_section_validation(kwargs, field):
    with pytest.raises(ParameterError) as err:
        FrameSection(**kwargs)
    assert err.value.field == field


# ---------------------------------------------------------------- beaming frequency

def test_nominal_beaming_c9_c13():
    res = frame_beaming()
    # C.10: omega = (beta l)^2 * 2.81; C.9 evaluated with its own printed inputs gives 2.8020
    # (so 2.81 is the thesis' slip, -0.3 %); ours within the inputs' print rounding
    # (I 7.237e-5 +-0.0005e-5, mu +-(7800 * 0.05e-3 + 0.5) of 480.6 kg/m; f ~ sqrt(I/mu))
    c9 = math.sqrt(200e9 * 7.237e-5 / (7800 * 6.1e-3 + 433)) / 7.87**2
    rel_inputs = 0.5 * (0.0005 / 7.237 + (7800 * 0.05e-3 + 0.5) / 480.58)
    assert res.omega_rad_per_s / res.beta_l**2 == pytest.approx(c9, rel=rel_inputs)
    # C.13: 6.89 Hz; exact root and unrounded factor give 6.876 Hz (-0.2 %)
    assert res.frequency_hz == pytest.approx(6.89, rel=3e-3)
    # the thesis' own arithmetic (3.923^2 * 2.81 rad/s) is 6.883 Hz, printed 6.89
    assert 3.923**2 * 2.81 / (2 * math.pi) == pytest.approx(6.89, rel=2e-3)
    # C.9: mu_comp = 3408 kg / 7.87 m = 433 kg/m (printed to 3 digits)
    assert res.components_mass_per_length_kg_per_m == pytest.approx(433.0, abs=print_half_unit("433"))
    # §4.2: total mass of the nominal frame 3783 kg (whole kg: +-0.5; ours 3782.7)
    assert res.total_mass_kg == pytest.approx(3783.0, abs=print_half_unit("3783"))
    d = res.to_dict()
    assert set(d) >= {"frequency_hz", "total_mass_kg", "beta_l"}


def test_beaming_with_50mm_plates_c17():
    res = frame_beaming(FrameSection(plate_thickness_mm=50.0))
    # C.17: 74.97 rad/s = 11.93 Hz; printed I sum (0.7237 + 198.4)e-6 is a typo for
    # 72.37e-6 (0.7237e-6 would give 10.2 Hz). The thesis' own line with its printed inputs:
    w_thesis = 3.9266**2 / 7.87**2 * math.sqrt(2e11 * (72.37 + 198.4) * 1e-6
                                               / (7800 * (6.1 + 15) * 1e-3 + 433))   # 74.938 rad/s
    # ours differs from it only by the inputs' print rounding: I +-(0.005 + 0.05)e-6 of 270.8e-6,
    # mu +-(7800 * 0.05e-3 + 0.5) of 597.8 kg/m; f ~ sqrt(I/mu) -> half the sum of the relative errors
    rel_inputs = 0.5 * ((0.005 + 0.05) / 270.77 + (7800 * 0.05e-3 + 0.5) / 597.8)   # 8.5e-4
    assert res.omega_rad_per_s == pytest.approx(w_thesis, rel=rel_inputs)
    assert res.frequency_hz == pytest.approx(11.93, abs=print_half_unit("11.93"))
    # exact plate inertia: much stiffer (closed form below)
    ex = frame_beaming(FrameSection(plate_thickness_mm=50.0, plate_model="exact"))
    # closed form (C.1) with the plates' exact second moment: 2 channels (C.3, C.6: b = 75, h = 300,
    # t = 7 mm) plus, top and bottom, 2 x 75 mm wide 50 mm plates spanning 150..200 mm from the axis
    import scipy.optimize

    I_ch = 2 * (75 * 300**3 - 68 * 286**3) / 12 * 1e-12     # h - 2t = 286 (C.3 prints 284; C.4 is 286)
    I_pl = 2 * (2 * 75) * (200**3 - 150**3) / 3 * 1e-12
    A = (2 * (75 * 300 - 68 * 286) + 2 * 2 * 75 * 50) * 1e-6
    mu = 7800 * A + 3408 / 7.87
    bl = scipy.optimize.brentq(lambda x: np.tan(x) - np.tanh(x), 3.5, 4.5, xtol=1e-14)
    f_closed = bl**2 / 7.87**2 * np.sqrt(200e9 * (I_ch + I_pl) / mu) / (2 * np.pi)
    assert ex.frequency_hz == pytest.approx(f_closed, rel=1e-9)


@pytest.mark.xfail(strict=True, reason=(
    "C.17 prints 74.97 rad/s; its own line evaluated with its printed inputs gives 74.938 rad/s and "
    "ours 74.939 rad/s (-0.04 %), outside the print half-unit 0.005 rad/s (11.93 Hz matches)"))
def test_beaming_with_50mm_plates_c17_printed_rad_per_s():
    res = frame_beaming(FrameSection(plate_thickness_mm=50.0))
    assert res.omega_rad_per_s == pytest.approx(74.97, abs=print_half_unit("74.97"))


def test_eq_4_3_ratio_equals_direct_computation():
    nom = frame_beaming()
    fs = FrameSection(plate_thickness_mm=50.0)
    ratio = frequency_ratio_eq_4_3(
        I_nom_m4=FrameSection().second_moment_m4, I_plates_m4=fs.plate_second_moment_m4,
        mass_per_length_nom_kg_per_m=(nom.structure_mass_per_length_kg_per_m
                                      + nom.components_mass_per_length_kg_per_m),
        plate_mass_per_length_kg_per_m=fs.plate_mass_per_length_kg_per_m)
    direct = frame_beaming(fs).frequency_hz / nom.frequency_hz
    assert ratio == pytest.approx(direct, rel=1e-12)  # same algebra, round-off only
    assert nom.frequency_hz * ratio == pytest.approx(11.93, rel=1e-3)  # C.17


def test_beaming_closed_form_and_validation():
    # eq. C.1 by hand: (bl)^2/l^2 sqrt(EI/mu)
    w = beaming_omega_rad_per_s(EI_N_m2=1e7, mass_per_length_kg_per_m=400.0, length_m=8.0,
                                beta_l=4.0)
    assert w == pytest.approx(16 / 64 * math.sqrt(1e7 / 400), rel=1e-14)
    with pytest.raises(ParameterError, match="length_m"):
        frame_beaming(length_m=-7.87)
    with pytest.raises(ParameterError, match="components_mass_kg"):
        frame_beaming(components_mass_kg=-1.0)
    with pytest.raises(ParameterError, match="section"):
        frame_beaming(ChannelSection())


# ---------------------------------------------------------------- Table C.1

TABLE_C1 = {  # designation: (2-ch kg/m, beaming Hz, mass kg, mass total kg)
    "C15x50": (148.8, 13.63, 1171, 4471), "C15x40": (119.1, 13.02, 937, 4237),
    "C15x33.9": (100.9, 12.58, 794, 4094), "C12x30": (89.3, 9.12, 703, 4003),
    "C12x25": (74.4, 8.73, 586, 3886), "C12x20.7": (61.6, 8.37, 485, 3785),
    "C10x30": (89.3, 7.27, 703, 4003), "C10x25": (74.4, 6.95, 586, 3886),
    "C10x20": (59.5, 6.56, 468, 3768), "C10x15.3": (45.5, 6.16, 358, 3658),
}


def test_standard_channel_study_reproduces_table_c1():
    rows = standard_channel_study()
    assert [r.designation for r in rows] == list(TABLE_C1)
    for r in rows:
        mpl, f, m, mt = TABLE_C1[r.designation]
        # every column at its print precision (half a unit of the last printed digit):
        # kg/m to 0.1 (+-0.05), masses to whole kg (+-0.5), beaming to 0.01 Hz (+-0.005);
        # measured worst: 0.038 kg/m, 0.47 kg, 0.00496 Hz (C10x30: 7.27496 vs 7.27)
        assert r.mass_per_length_kg_per_m == pytest.approx(mpl, abs=print_half_unit(str(mpl))), \
            r.designation
        assert r.channel_mass_kg == pytest.approx(m, abs=print_half_unit(str(m))), r.designation
        assert r.total_mass_kg == pytest.approx(mt, abs=print_half_unit(str(mt))), r.designation
        assert r.frequency_hz == pytest.approx(f, abs=print_half_unit(str(f))), r.designation
    assert rows[0].to_dict()["designation"] == "C15x50"
    # I_x (m^4) column, one channel, printed 1.7E-04: +-0.05e-4
    assert rows[0].I_x_m4 == pytest.approx(1.7e-4, abs=print_half_unit("1.7e-4"))


def test_table_c1_needs_its_own_components_mass():
    # 3300 kg / 7.87 m = 419.3 kg/m (footer, 4 digits)
    assert COMPONENTS_MASS_KG_TABLE_C1 / 7.87 == pytest.approx(419.3, abs=print_half_unit("419.3"))
    rows = standard_channel_study(components_mass_kg=COMPONENTS_MASS_KG_C9)
    base = {r.designation: r for r in standard_channel_study()}
    for r in rows:
        mu_ch = base[r.designation].mass_per_length_kg_per_m
        # closed form, eq. C.1: only mu changes, f(3408)/f(3300) = sqrt((mu_ch + 3300/l)/(mu_ch + 3408/l))
        ratio = math.sqrt((mu_ch + 3300.0 / 7.87) / (mu_ch + 3408.0 / 7.87))
        assert r.frequency_hz / base[r.designation].frequency_hz == pytest.approx(ratio, rel=1e-12)
        # and with C.9's 3408 kg no row reproduces the table at its print precision (1.1-1.6 % low)
        f_tab = TABLE_C1[r.designation][1]
        assert abs(r.frequency_hz - f_tab) > print_half_unit(str(f_tab)), r.designation


def test_section_2_c12_to_c15_mass_increase():
    # §4.2: C12x20.7 -> C15x33.9 "an increase of 315 kg", "8.3 %" of 3783 kg.
    rows = {r.designation: r for r in standard_channel_study()}
    dm = rows["C15x33.9"].channel_mass_kg - rows["C12x20.7"].channel_mass_kg
    # closed form: 2 channels x (33.9 - 20.7) lb/ft, exact lb and ft, over 7.87 m
    assert dm == pytest.approx(2 * (33.9 - 20.7) * 0.45359237 / 0.3048 * 7.87, rel=1e-12)
    # Table C.1's own mass column: 794 - 485 = 309 kg, each to +-0.5 kg
    assert dm == pytest.approx(794 - 485, abs=1.0)
    # the thesis' 315 kg is its rounded arithmetic (100 - 60 kg/m) x 7.87 m
    assert (100 - 60) * 7.87 == pytest.approx(315.0, abs=print_half_unit("315"))
    assert 315.0 / frame_beaming().total_mass_kg == pytest.approx(0.083, abs=print_half_unit("0.083"))


@pytest.mark.xfail(strict=True, reason=(
    "§4.2 prints an increase of 315 kg (C12x20.7 -> C15x33.9); the AISC weights give "
    "309.2 kg (Table C.1's own columns 794 - 485 = 309 kg); 315 = (100 - 60) kg/m x 7.87 m"))
def test_section_2_c12_to_c15_mass_increase_thesis_315_kg():
    rows = {r.designation: r for r in standard_channel_study()}
    dm = rows["C15x33.9"].channel_mass_kg - rows["C12x20.7"].channel_mass_kg
    assert dm == pytest.approx(315.0, abs=print_half_unit("315"))


def test_standard_channel_study_validation_and_area_basis():
    with pytest.raises(ParameterError, match="mass_basis"):
        standard_channel_study(mass_basis="volume")
    with pytest.raises(ParameterError, match="n_channels"):
        standard_channel_study(n_channels=0)
    with pytest.raises(ParameterError, match="channels"):
        standard_channel_study(channels=[ChannelSection()])
    # rho*area (7800 kg/m^3) is ~0.6 % lighter than the AISC weights: frequencies within 0.2 %
    by_w = standard_channel_study()
    by_a = standard_channel_study(mass_basis="area")
    for a, w in zip(by_a, by_w):
        assert a.frequency_hz == pytest.approx(w.frequency_hz, rel=2e-3)
    assert len(STANDARD_CHANNELS) == 10


# ---------------------------------------------------------------- Fig. 4.11

def test_plate_curve_fig_4_11():
    curve = plate_curve()
    assert [p.plate_thickness_mm for p in curve] == [float(t) for t in range(0, 51, 5)]
    assert curve[0].added_mass_kg == 0.0 and curve[0].frequency_ratio == 1.0
    # 50 mm: 11.93 Hz (C.17), 4 plates * 75 mm * 50 mm * 7.87 m * 7800 = 920.8 kg
    assert curve[-1].frequency_hz == pytest.approx(11.93, rel=1e-3)
    assert curve[-1].added_mass_kg == pytest.approx(0.015 * 7.87 * 7800, rel=1e-12)
    f = [p.frequency_hz for p in curve]
    assert all(b > a for a, b in zip(f, f[1:]))
    assert curve[3].to_dict()["plate_model"] == "thesis"


# ---------------------------------------------------------------- §4.2 plates for +50 %
# Independent re-derivation (not through ride_opt.models.frame_section): app. C's two 300 x 75 x 7 mm
# channels (C.3-C.8, h - 2t = 286 mm as in C.6), E = 200 GPa, rho = 7800 kg/m^3, l = 7.87 m,
# 3408 kg of components (C.9), beta*l the first root of tan x = tanh x (C.11/C.17), eq. C.1 for the
# frequency. Plates: 4 plates of the flange width b = 75 mm (C.14); their second moment by the
# parallel-axis theorem integrated over each plate, int y^2 dA = b (y_out^3 - y_in^3) / 3 with
# y_in = h/2 and y_out = h/2 + t_add/2 (C.15 as printed: ((h + t_add)/2)^3 - (h/2)^3) or
# y_out = h/2 + t_add ("exact": the plate really sits on the flange). Plate mass = rho * 4 b t_add * l.

_E, _RHO, _L, _H, _B, _T, _M_COMP = 200e9, 7800.0, 7.87, 300.0, 75.0, 7.0, 3408.0
_ROOT_XTOL_MM = 1e-12        # this test's own root find
_CODE_XTOL_MM = 1e-10        # brentq xtol in plates_for_frequency
# scipy's brentq returns x0 with |x0 - root| <= xtol + rtol |root| (rtol = 4 eps); the two root finds
# differ by at most the sum; f(t) round-off (~1e-15 Hz, slope ~0.15 Hz/mm) adds < 1e-13 mm
_T_TOL_MM = _ROOT_XTOL_MM + _CODE_XTOL_MM + 1e-12
_KG_PER_MM = _RHO * 4 * _B * 1e-3 * _L * 1e-3      # plate mass per mm of thickness, 18.4 kg/mm


def _ref_beta_l():
    import scipy.optimize

    return scipy.optimize.brentq(lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5, xtol=1e-15)


def _ref_frequency_hz(t_add_mm, model="thesis"):
    """Beaming frequency (eq. C.1) of the frame with plates t_add_mm thick, written from app. C."""
    I_ch = 2 * (_B * _H**3 - (_B - _T) * (_H - 2 * _T) ** 3) / 12.0          # mm^4, C.2/C.5
    A_ch = 2 * (_B * _H - (_B - _T) * (_H - 2 * _T))                          # mm^2, C.6/C.8
    y_in = _H / 2.0
    y_out = y_in + (t_add_mm / 2.0 if model == "thesis" else t_add_mm)
    I_pl = 4 * _B * (y_out**3 - y_in**3) / 3.0                                # mm^4, C.15
    A_pl = 4 * _B * t_add_mm                                                  # mm^2, C.14
    mu = _RHO * (A_ch + A_pl) * 1e-6 + _M_COMP / _L                           # kg/m
    omega = _ref_beta_l() ** 2 / _L**2 * math.sqrt(_E * (I_ch + I_pl) * 1e-12 / mu)
    return omega / (2 * math.pi)


def _ref_thickness_mm(target_hz, model="thesis"):
    import scipy.optimize

    return scipy.optimize.brentq(lambda t: _ref_frequency_hz(t, model) - target_hz, 0.0, 200.0,
                                 xtol=_ROOT_XTOL_MM)


def test_reference_derivation_reproduces_appendix_c():
    # the independent formula against app. C's own printed results: C.13 6.89 Hz (the thesis rounds
    # the factor 2.802 to 2.81, +0.3 %: 6.876 Hz here -> 3e-3) and C.17 11.93 Hz (4 digits; C.15's
    # 198.4e-6 rounding moves f by < 1e-4, print half-unit 0.005 Hz = 4e-4)
    assert _ref_frequency_hz(0.0) == pytest.approx(6.89, rel=3e-3)
    assert _ref_frequency_hz(50.0) == pytest.approx(11.93, abs=0.005 + 11.93 * 1e-4)
    # and the plate mass at 50 mm: 0.015 m^2 (C.14) * 7.87 m * 7800
    assert 50.0 * _KG_PER_MM == pytest.approx(0.015 * 7.87 * 7800, rel=1e-12)


@pytest.mark.parametrize("model", ["thesis", "exact"])
def test_plates_for_10_5_hz_matches_independent_root(model):
    # §4.2 "+50 % (~10.5 Hz)": code vs this file's own root find, tolerance = both root-find
    # tolerances (see _T_TOL_MM); measured: 32.84 mm / 604.8 kg (C.15), 14.60 mm / 268.8 kg (exact)
    t_ref = _ref_thickness_mm(10.5, model)
    res = plates_for_frequency(10.5, plate_model=model)
    assert res.frequency_hz == pytest.approx(10.5, abs=1e-9)   # |df/dt| * _T_TOL_MM < 1e-10 Hz
    assert res.plate_thickness_mm == pytest.approx(t_ref, abs=_T_TOL_MM)
    assert res.added_mass_kg == pytest.approx(t_ref * _KG_PER_MM, abs=_T_TOL_MM * _KG_PER_MM + 1e-9)


def test_plates_for_fifty_percent_of_nominal_matches_independent_root():
    # exactly +50 % of the nominal frequency (6.876 Hz -> 10.31 Hz), both computed independently
    target = 1.5 * _ref_frequency_hz(0.0)
    nom = frame_beaming().frequency_hz
    assert nom == pytest.approx(_ref_frequency_hz(0.0), rel=1e-12)   # same formula, round-off only
    t_ref = _ref_thickness_mm(target)
    res = plates_for_frequency(1.5 * nom)
    assert res.plate_thickness_mm == pytest.approx(t_ref, abs=_T_TOL_MM)
    assert res.added_mass_kg == pytest.approx(t_ref * _KG_PER_MM, abs=_T_TOL_MM * _KG_PER_MM + 1e-9)


def test_plate_result_at_625_kg_matches_independent_formula():
    # the plate thickness whose mass is §4.2's 625 kg (33.94 mm) -> frequency by eq. C.1 here;
    # pure function evaluation, round-off only (measured 10.598 Hz)
    t625 = 625.0 / _KG_PER_MM
    assert plate_result(t625).frequency_hz == pytest.approx(_ref_frequency_hz(t625), rel=1e-12)


@pytest.mark.xfail(strict=True, reason=(
    "§4.2 prints ~625 kg of plates for ~10.5 Hz (read off Fig. 4.11); eq. C.1 with C.15's plate "
    "inertia and C.9's 3408 kg gives 32.84 mm / 604.8 kg (-3.2 %), the exact plate inertia "
    "268.8 kg; 625 kg of plates gives 10.60 Hz"))
def test_plates_for_10_5_hz_match_thesis_625_kg():
    # print precision of "625": +-0.5 kg
    assert plates_for_frequency(10.5).added_mass_kg == pytest.approx(625.0, abs=0.5)


def test_plate_mass_fraction_section_4_2():
    # "The mass of the plates represents an additional 16 %" of 3783 kg: print half-unit 0.5 %.
    # ours: 604.8 / 3783 = 15.99 %; the thesis' own 625 / 3783 = 16.52 % is just outside it
    frac = plates_for_frequency(10.5).added_mass_kg / frame_beaming().total_mass_kg
    assert frac == pytest.approx(0.16, abs=0.005)


def test_plates_for_frequency_validation():
    with pytest.raises(ParameterError, match="target_hz"):
        plates_for_frequency(5.0)  # below the nominal 6.88 Hz
    with pytest.raises(ParameterError, match="target_hz"):
        plates_for_frequency(30.0, max_thickness_mm=50.0)  # above 11.93 Hz
    with pytest.raises(ParameterError, match="target_hz"):
        plates_for_frequency(-1.0)
    with pytest.raises(ParameterError, match="plate_model"):
        plates_for_frequency(10.5, plate_model="nope")

