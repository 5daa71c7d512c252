"""The 15-d.o.f. model as CasADi functions (issue 2 items 3-4)."""

import casadi as ca
import numpy as np
import pytest

from ride_opt.models import beam
from ride_opt.models.truck import DOF_NAMES, N_P, OUT, TruckModel, model_functions, parameter_vector
from ride_opt.params import index_of, load_truck


def test_beta_l_first_root():
    # thesis §3.1 / Table C.1: 3.926602 (printed to 7 digits)
    assert beam.BETA_L == pytest.approx(3.926602, abs=5e-7)


def test_mode_shapes_satisfy_boundary_conditions():
    l = 6.285
    h = 1e-4
    X = lambda x: beam.free_pinned_shape(x, l)
    # free end: X'' = X''' = 0; pinned end: X = X'' = 0 (eq. 3.8-3.9), to round-off
    assert abs(beam.free_pinned_shape(0.0, l, 2)) < 1e-12
    d3 = (beam.free_pinned_shape(2 * h, l, 2) - beam.free_pinned_shape(0.0, l, 2)) / (2 * h)
    assert abs(d3 - 0.0) < 1e-3 * (beam.BETA_L / l) ** 3
    assert abs(X(l)) < 1e-10 and abs(beam.free_pinned_shape(l, l, 2)) < 1e-10
    L = 11.45
    assert abs(beam.pinned_free_shape(0.0, L)) < 1e-15 and abs(beam.pinned_free_shape(L, L, 2)) < 1e-10


def test_beam_rayleigh_quotient_equals_closed_form():
    # A uniform free-pinned beam: EI int X''^2 / (mu int X^2) = (beta l / l)^4 exactly
    l = 5.0
    ints = beam.modal_integrals(lambda x: beam.free_pinned_shape(x, l), lambda x: beam.free_pinned_shape(x, l, 2), l, 0.0)
    assert ints["int_d2X2"] / ints["int_X2"] == pytest.approx((beam.BETA_L / l) ** 4, rel=1e-10)


def test_matrices_symmetric_positive():
    M, C, K, Kr, Cr = TruckModel(load_truck()).matrices()
    for mat in (M, C, K):
        np.testing.assert_allclose(mat, mat.T, rtol=0, atol=1e-6 * np.abs(mat).max())
    assert np.all(np.linalg.eigvalsh(M) > 0)
    assert np.all(np.linalg.eigvalsh(K) > 0)      # tyres ground every body: no rigid-body mode
    assert np.all(np.linalg.eigvalsh(C) > -1e-6 * np.abs(C).max())


def test_rigid_heave_static_check():
    # lifting the road by 1 cm under all tyres lifts every heave d.o.f. by 1 cm, pitches and
    # beaming stay 0: K q = Kr zr has the solution q = rigid heave (exact up to round-off)
    M, C, K, Kr, Cr = TruckModel(load_truck()).matrices()
    q = np.linalg.solve(K, Kr @ np.full(5, 0.01))
    heave = [DOF_NAMES.index(n) for n in ("z_s", "z_c", "z_e", "z_t", "z_tr", "z_1", "z_2", "z_3", "z_4", "z_5")]
    np.testing.assert_allclose(q[heave], 0.01, rtol=1e-9)
    rot = [DOF_NAMES.index(n) for n in ("theta_c", "theta_t", "q_t", "theta_tr", "q_tr")]
    np.testing.assert_allclose(q[rot], 0.0, atol=1e-11)


def test_state_space_outputs_consistent_with_second_order_form():
    model = TruckModel(load_truck())
    A, B, Cy, Dy = model.state_space()
    M, C, K, Kr, Cr = model.matrices()
    rng = np.random.default_rng(0)
    x = rng.normal(size=30) * 1e-3
    u = rng.normal(size=10) * 1e-3
    qdd = np.linalg.solve(M, -K @ x[:15] - C @ x[15:] + Kr @ u[:5] + Cr @ u[5:])
    np.testing.assert_allclose((A @ x + B @ u)[15:], qdd, rtol=1e-9, atol=1e-12)
    y = Cy @ x + Dy @ u
    assert y[OUT["seat_accel"]] == pytest.approx(qdd[0], rel=1e-9)
    # fore-aft: seat height above the cab CG (1.0 m) times cab pitch acceleration
    assert y[OUT["seat_fore_aft_accel"]] == pytest.approx(1.0 * qdd[2], rel=1e-9)
    assert y[OUT["seat_stroke"]] == pytest.approx(x[0] - (x[1] + 0.032 * x[2]), rel=1e-12)


def test_nonlinear_parts_reduce_to_linear_model_for_linear_seat():
    model = TruckModel(load_truck())
    A, B, Cy, Dy = model.state_space()
    A0, B0, G, Cy0, Dy0, Gy = model.nonlinear_parts()
    g = model.seat_gradient()
    P = model.params
    # seat force of a linear spring-damper: F = k_s z_rel + c_s v_rel
    Fx = np.concatenate([P.k_s * g, P.c_s * g])
    np.testing.assert_allclose(A0 + np.outer(G, Fx), A, rtol=1e-9, atol=1e-9 * np.abs(A).max())
    np.testing.assert_allclose(Cy0 + np.outer(Gy, Fx), Cy, rtol=1e-9, atol=1e-9 * np.abs(Cy).max())


@pytest.mark.parametrize("name", ["u", "i", "q", "r", "k_cf", "k_cr", "c_cf", "c_cr", "k_s", "c_s",
                                  "EI_t", "EI_tr", "kt_1", "kt_4"])
def test_gradients_match_finite_differences(name):
    # d/dp of a scalar functional of (A, B) by CasADi AD vs central differences; the
    # step is 1e-5 relative, so central-difference truncation and round-off keep the
    # agreement to ~1e-6 relative
    fns = model_functions()
    p = ca.SX.sym("p", N_P)
    A, B, Cy, Dy = fns.state_space(p)
    weights = np.random.default_rng(1).normal(size=(30, 30))
    J = ca.sum1(ca.sum2(A * weights)) + ca.sum1(ca.sum2(B))
    grad = ca.Function("g", [p], [ca.gradient(J, p)])
    Jf = ca.Function("J", [p], [J])
    p0 = parameter_vector(load_truck())
    k = index_of(name)
    ad = float(grad(p0)[k])
    h = 1e-5 * abs(p0[k])
    pp, pm = p0.copy(), p0.copy()
    pp[k] += h
    pm[k] -= h
    fd = float(Jf(pp) - Jf(pm)) / (2 * h)
    assert ad == pytest.approx(fd, rel=1e-5, abs=1e-8 * (abs(float(Jf(p0))) / abs(p0[k])))


def test_tractor_inertia_about_cg_has_no_heave_pitch_coupling():
    # model.tractor_inertia = "about_cg" (default): m_t, I_t about the frame CG (B.37-B.38), so the
    # first moment of mass about the CG (B.31-B.32) is 0 for both frames; exact zero.
    P = load_truck()
    assert P.tractor_inertia == "about_cg"
    M = TruckModel(P).matrices()[0]
    zt, tt, zr, tr = (DOF_NAMES.index(n) for n in ("z_t", "theta_t", "z_tr", "theta_tr"))
    assert M[zt, tt] == 0.0 and M[tt, zt] == 0.0
    assert M[zr, tr] == 0.0


def test_tractor_inertia_uniform_frame_is_the_literal_integral():
    # "uniform_frame": mu_t int_0^L_t (x - x_cg) dx (B.9/B.12), here by scipy quadrature of the
    # uniform mass per length, independent of the model code; = m_t (L_t/2 - (b_a1 + a)) = 2080.65 kg m.
    import scipy.integrate

    P = load_truck().replace(tractor_inertia="uniform_frame")
    M = TruckModel(P).matrices()[0]
    mu = P.m_t / P.L_t
    ref = scipy.integrate.quad(lambda x: mu * (x - (P.b_a1 + P.a)), 0.0, P.L_t)[0]
    # closed form of the integral (Table A.1 values); quad's default tolerance (1.5e-8 relative)
    assert ref == pytest.approx(P.m_t * (P.L_t / 2 - (P.b_a1 + P.a)), rel=1.5e-8)
    zt, tt = DOF_NAMES.index("z_t"), DOF_NAMES.index("theta_t")
    assert M[zt, tt] == pytest.approx(ref, rel=1e-12) and M[tt, zt] == pytest.approx(ref, rel=1e-12)
    # the trailer's CG is at mid-length (l = L_tr/2), so its literal term vanishes too
    assert P.l == pytest.approx(P.L_tr / 2)
    assert abs(M[DOF_NAMES.index("z_tr"), DOF_NAMES.index("theta_tr")]) < 1e-9
    # only that entry differs between the readings: the beaming terms keep uniform mu
    M0 = TruckModel(load_truck()).matrices()[0]
    diff = np.argwhere(np.abs(M - M0) > 0)
    assert sorted(map(tuple, diff)) == [(zt, tt), (tt, zt)]
