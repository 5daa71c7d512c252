"""The MPC registry names as presets: each a mapping of :class:`~ride_opt.control.mpc.controller.SeatMPC` options.

One place for every MPC variant (thesis §5.9, app. E and ours): adding a variant is one entry here
(and a :func:`ride_opt.control.registry.register_controller` line naming it).  The options are those
of :class:`~ride_opt.control.mpc.problem.SeatMPCProblem` (the problem) and of the solver
(``solver``, ``qp``, ``max_iter``, ``form``, ...; :data:`SOLVER_OPTIONS`).  This module imports
nothing numerical, so listing the presets is cheap.
"""

__all__ = ["PRESETS", "PRESET_NOTES", "PRESET_COSTS", "SQP_TWINS", "preset_options", "COST_FOLLOWS_PROBLEM"]

_SQP_WEIGHTED = {"solver": "sqp", "qp": "qrqp", "cost": "wk", "terminal_weight": 1.0, "form": "condensed"}

#: preset name -> SeatMPC options (every option not named takes its default)
PRESETS = {
    # the thesis' MPC (eq. 5.22-5.30, E.8-E.13): cost E.9, N = 10, IPOPT (multiple shooting)
    "nmpc": {"solver": "ipopt", "horizon": 10, "cost": "accel"},
    # ours: the W_k-weighted cost with the W_k terminal cost (eq. 5.29 + x_a' P x_a)
    "weighted_nmpc": {"solver": "ipopt", "horizon": 10, "cost": "wk", "terminal_weight": 1.0},
    # the thesis' weighted MPC (eq. 5.29-5.30): N = 10, no terminal cost
    "weighted_nmpc_thesis": {"solver": "ipopt", "horizon": 10, "cost": "wk", "terminal_weight": 0.0},
    # one Gauss-Newton QP per step on OSQP, L1 stroke slack in the QP
    "qp_mpc": {"solver": "qp", "qp": "osqp", "max_iter": 1, "horizon": 10, "cost": "accel", "slack_weight": 1e3,
               "hessian_reg": 1e-8},
    # the NLPs of nmpc / weighted_nmpc solved to convergence by Gauss-Newton SQP (qrqp), compiled
    "nmpc_sqp": {"solver": "sqp", "qp": "qrqp", "horizon": 10, "cost": "accel", "form": "auto"},
    "weighted_nmpc_sqp": dict(_SQP_WEIGHTED, horizon=10, pred_tol=1e-12),
    # one QP per step of the same SQP: the real-time iteration
    "nmpc_rti": {"solver": "sqp", "qp": "qrqp", "horizon": 10, "cost": "accel", "form": "auto", "max_iter": 1,
                 "rti": True},
    "weighted_nmpc_rti": dict(_SQP_WEIGHTED, horizon=10, max_iter=1, rti=True),
    # ours, the best controller in the ensembles: 0.5 s of preview, W_k cost with terminal cost, 10 damping
    # blocks, L-infinity stroke slack, one DAQP QP per step
    "preview_mpc": {"solver": "qp", "qp": "daqp", "max_iter": 1, "horizon": 50, "cost": "wk", "terminal_weight": 1.0,
                    "blocks": "default", "slack": "linf", "slack_weight": 1e3, "hessian_reg": 1e-8},
}

#: one line per preset for ``ride-opt list controllers``
PRESET_NOTES = {
    "nmpc": "thesis MPC (eq. E.8-E.13), IPOPT",
    "weighted_nmpc": "W_k-weighted MPC with terminal cost, IPOPT",
    "weighted_nmpc_thesis": "thesis weighted MPC (eq. 5.29), no terminal cost, IPOPT",
    "qp_mpc": "one Gauss-Newton QP per step, OSQP",
    "nmpc_sqp": "nmpc's NLP by converged Gauss-Newton SQP (qrqp), compiled",
    "weighted_nmpc_sqp": "weighted_nmpc's NLP by converged SQP, compiled",
    "nmpc_rti": "real-time iteration (one QP per step) of nmpc_sqp",
    "weighted_nmpc_rti": "real-time iteration of weighted_nmpc_sqp",
    "preview_mpc": "0.5 s preview, W_k cost, move-blocked, one DAQP QP per step",
}

#: cost of a simulated second relative to the passive run (orders sweep points, ETA; ride_opt.study.costs)
PRESET_COSTS = {"nmpc": 80.0, "weighted_nmpc": 90.0, "weighted_nmpc_thesis": 90.0, "qp_mpc": 15.0, "nmpc_sqp": 6.0,
                "weighted_nmpc_sqp": 8.0, "nmpc_rti": 5.0, "weighted_nmpc_rti": 6.0, "preview_mpc": 10.0}

#: IPOPT presets -> the preset and overrides of the converged Gauss-Newton SQP solving the same NLP (same
#: horizon, cost, weights, stroke bound and fallback rule) to a KKT point
SQP_TWINS = {"nmpc": ("nmpc_sqp", {}), "weighted_nmpc": ("weighted_nmpc_sqp", {}),
             "weighted_nmpc_thesis": ("weighted_nmpc_sqp", {"terminal_weight": 0.0})}

#: presets whose stage cost follows an MPC benchmark problem's ``weighting`` (their name fixes no cost)
COST_FOLLOWS_PROBLEM = ("qp_mpc",)


def preset_options(name: str) -> dict:
    """A copy of the options of preset ``name`` (KeyError if unknown: the registry checks names first)."""
    return dict(PRESETS[name])
