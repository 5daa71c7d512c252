"""The peer comparison's do-mpc formulation (benchmarks/bench_peers.py) solves our NLP: same first damping.

Tolerance (per step, first order in IPOPT's termination errors; IPOPT's options reference for ``tol``,
``bound_relax_factor``): IPOPT with ``tol = 1e-8`` stops with dual infeasibility and complementarity
``<= tol`` (their scaling factors are 1 here: multipliers far below IPOPT's ``s_max = 100``), and with
every bound relaxed by ``bound_relax_factor = 1e-8`` (IPOPT's default; ``max(1, |bound|)`` is 1 for the
damping in [0, 1] and the stroke bound 0.07 m).  So an active bound ``j`` with multiplier ``nu_j`` is
left ``tol / |nu_j| + 1e-8`` away, an inactive one at distance ``s_j`` acts as a multiplier ``<= tol /
s_j``, and stationarity is off by ``<= tol``.  Propagated through the KKT matrix of the condensed NLP
at our solution (exact Hessian of the Lagrangian, active bounds and stroke rows; triangle inequality),
that bounds ``|u_0(do-mpc) - u_0(ours)|``; ours adds ``SQPSettings.tol`` (1e-10, the SQP step in ``u``).
A weakly active bound (multiplier 0) gives an infinite bound, which fails the test rather than
passing it.
"""

import importlib.util
import sys
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ride_opt.control.mpc.problem import transcribe
from ride_opt.control.mpc.sqp_step import SQPSettings

pytestmark = pytest.mark.slow

try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")        # do-mpc warns about its optional features on import
        import do_mpc  # noqa: F401  (importable or not: the skip condition)
    HAVE_DO_MPC = True
except ImportError:
    HAVE_DO_MPC = False

IPOPT_TOL = 1e-8            # bench_peers.PEER_IPOPT["ipopt.tol"]
BOUND_RELAX = 1e-8          # IPOPT's default bound_relax_factor (not changed by bench_peers)
ACTIVE = 1e-9               # our solution at a bound within this (u in [0, 1], z / z_lim in [-1, 1])


def _bench():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_peers.py"
    spec = importlib.util.spec_from_file_location("bench_peers", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_peers"] = mod
    spec.loader.exec_module(mod)
    return mod


def _u0_bound(problem, tr, fns, st, u_ours, lam_u, lam_z):
    """First-order bound on |u_0(IPOPT) - u_0(ours)| (module notes)."""
    lim = problem.limits
    p = np.concatenate([st.x0, st.preview, [(st.c_prev - lim.c_min) / (lim.c_max - lim.c_min)]])
    N = problem.horizon
    lam_g = lam_z * problem.z_lim                 # multiplier of g = z / z_lim from that of z
    H, g, Jg = (np.array(f(u_ours, p, lam_g)) for f in fns)
    g = g.ravel()
    rows, shifts = [], []
    resid = np.full(N, IPOPT_TOL)                 # stationarity error
    for j in range(N):
        s = min(u_ours[j], 1.0 - u_ours[j])
        if s <= ACTIVE:
            rows.append(np.eye(N)[j])
            shifts.append(IPOPT_TOL / abs(lam_u[j]) + BOUND_RELAX)
        else:
            resid[j] += IPOPT_TOL / s
    for i in range(N):
        s = 1.0 - abs(g[i])
        if s <= ACTIVE:
            rows.append(Jg[i])
            shifts.append(IPOPT_TOL / abs(lam_g[i]) + BOUND_RELAX / problem.z_lim)
        else:
            resid += np.abs(Jg[i]) * IPOPT_TOL / s
    A = np.array(rows).reshape(len(rows), N)
    K = np.block([[H, A.T], [A, np.zeros((len(rows), len(rows)))]])
    Kinv = np.linalg.inv(K)
    return float(np.abs(Kinv[0, :N]) @ resid + np.abs(Kinv[0, N:]) @ np.array(shifts)) + SQPSettings().tol


@pytest.mark.skipif(not HAVE_DO_MPC, reason="do-mpc is not installed (pip install 'ride-opt[peers]'); "
                                            "the peer comparison's do-mpc formulation cannot be checked")
def test_do_mpc_formulation_reaches_our_first_damping():
    b = _bench()
    warnings.filterwarnings("ignore", module="do_mpc")
    steps = b.record_closed_loop(10, 0.05, 1)
    assert len(steps) == 5
    ours = b.OursTool("nmpc_sqp", 10)
    pr = ours.problem
    peer = b.DoMPCTool(pr)
    tr = transcribe(pr, "condensed")
    lam = ca.SX.sym("lam", tr.n_g)
    lag = tr.objective + ca.dot(lam, tr.g)
    fns = [ca.Function(n, [tr.y, tr.p, lam], [e]) for n, e in
           (("H", ca.hessian(lag, tr.y)[0]), ("g", tr.g), ("Jg", ca.jacobian(tr.g, tr.y)))]
    span = pr.limits.c_max - pr.limits.c_min
    diffs, bounds = [], []
    for st in steps:
        a, d = ours.solve(st), peer.solve(st)
        assert a.solved and a.status == "Solve_Succeeded"
        assert d.solved and d.status == "Solve_Succeeded"
        lx = peer.mpc._opt_x(peer.mpc.lam_x_num)    # do-mpc's multipliers by variable
        lam_u = np.array([float(lx["_u", k, 0]) for k in range(pr.horizon)])
        lam_z = np.array([float(lx["_x", k + 1, 0, -1, "z"]) for k in range(pr.horizon)])
        u_ours = (a.c - pr.limits.c_min) / span
        bounds.append(span * _u0_bound(pr, tr, fns, st, u_ours, lam_u, lam_z))
        diffs.append(abs(d.c[0] - a.c[0]))
    assert np.all(np.isfinite(bounds)), bounds
    np.testing.assert_array_less(diffs, bounds)
