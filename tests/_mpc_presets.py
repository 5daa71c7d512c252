"""The MPC presets by the names the tests use: ``preset("nmpc", horizon=20)`` is the registry controller.

Keyword names of the tests: ``weighted=True`` is ``cost="wk"`` (with the W_k terminal cost unless a
``terminal_weight`` is given), ``sqp_iterations`` is ``max_iter``, ``qp_solver`` is ``qp``.
"""

from ride_opt.control.registry import build_controller


def preset(name, seat=None, **kw):
    """Registry MPC ``name`` built for ``seat`` with the options ``kw``."""
    if "weighted" in kw:
        if kw.pop("weighted"):
            kw["cost"] = "wk"
            kw.setdefault("terminal_weight", 1.0)
        else:
            kw.setdefault("cost", "accel")
    if "sqp_iterations" in kw:
        kw["max_iter"] = kw.pop("sqp_iterations")
    if "formulation" in kw:
        kw["form"] = kw.pop("formulation")
    if "qp_solver" in kw:
        kw["qp"] = kw.pop("qp_solver")
    dt = kw.pop("dt", 0.01)
    return build_controller(name, seat, dt=dt, **kw)
