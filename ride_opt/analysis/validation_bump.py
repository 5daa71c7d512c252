"""Model validation on a small bump (thesis §3.4.2, app. G Table G.1).

For the comparison with TruckSim's rigid sprung masses the thesis stiffened the cab,
seat and engine mounts and pushed both frame beaming modes beyond 100 Hz (Table G.1),
then drove over a 1 cm x 50 cm half-sine bump at 60 mph.  :func:`stiffened_model`
builds that parameter set; :func:`bump_run` simulates the traverse; :func:`bump_reference`
computes the same traverse independently of the simulator (for Fig. 3.4/3.5 and the peaks).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_opt.analysis.simulate import simulate
from ride_opt.excitation.bump import HalfSineBump
from ride_opt.models import beam

if TYPE_CHECKING:
    from ride_opt.analysis.simulate import SimulationResult
    from ride_opt.params import TruckParameters

TABLE_G_1 = {"k_e": 1e9, "c_e": 13300.0, "k_s": 2.5e8, "c_s": 230976.0, "k_cf": 1e9, "k_cr": 1e9,
             "c_cf": 6430.0, "c_cr": 6430.0}
BEAMING_HZ = 150.0


def _frame_rayleigh(params):
    """``{frame: (int X''^2, mu int X^2)}`` of the tractor and trailer assumed modes (B.12-B.14, B.24-B.26)."""
    l_pin = params.b_a1 + params.a + params.j
    xt = lambda x: beam.free_pinned_shape(x, l_pin)
    xt2 = lambda x: beam.free_pinned_shape(x, l_pin, 2)
    xr = lambda x: beam.pinned_free_shape(x, params.L_tr)
    xr2 = lambda x: beam.pinned_free_shape(x, params.L_tr, 2)
    it = beam.modal_integrals(xt, xt2, params.L_t, params.x_cg_tractor)
    ir = beam.modal_integrals(xr, xr2, params.L_tr, params.l)
    return {"tractor": (float(it["int_d2X2"]), params.m_t / params.L_t * float(it["int_X2"])),
            "trailer": (float(ir["int_d2X2"]), params.trailer_body_mass / params.L_tr * float(ir["int_X2"]))}


def frame_beaming_hz(params: TruckParameters) -> dict[str, Any]:
    """Beaming natural frequencies of the frames on their own, Hz: ``sqrt(EI int X''^2 / (mu int X^2)) / 2 pi``.

    This is the frame's Euler-Bernoulli beaming frequency of eq. C.1 (for the trailer's
    pinned-free mode exactly ``(beta l)^2 / l^2 sqrt(EI / mu)``), the quantity Table G.1 sets to
    150 Hz; the coupled modes of the full model also carry the mounts and suspensions.

    Returns
    -------
    dict
        ``{"tractor": Hz, "trailer": Hz}``.
    """
    ray = _frame_rayleigh(params)
    return {"tractor": float(np.sqrt(params.EI_t * ray["tractor"][0] / ray["tractor"][1]) / (2 * np.pi)),
            "trailer": float(np.sqrt(params.EI_tr * ray["trailer"][0] / ray["trailer"][1]) / (2 * np.pi))}


def stiffened_model(params: TruckParameters, beaming_hz: Any = BEAMING_HZ) -> TruckParameters:
    """Table G.1 parameter set: stiff cab/seat/engine mounts, both frames' beaming at ``beaming_hz``.

    The mounts take the Table G.1 values; the frame EIs are set so that each frame's own
    beaming frequency (:func:`frame_beaming_hz`, eq. C.1) is ``beaming_hz``:
    ``EI = (2 pi f)^2 mu int X^2 / int X''^2``.
    """
    stiff = params.replace(**TABLE_G_1)
    ray = _frame_rayleigh(stiff)
    w2 = (2 * np.pi * beaming_hz) ** 2
    return stiff.replace(EI_t=w2 * ray["tractor"][1] / ray["tractor"][0], EI_tr=w2 * ray["trailer"][1] / ray["trailer"][0],
                         name=params.name + "_stiffened_table_G1")


def bump_run(params: TruckParameters, speed_m_s: float = 26.8224, duration_s: float = 2.0, dt: float = 0.001,
             substeps: int = 4, stiffen: bool = True) -> SimulationResult:
    """Traverse the 1 cm x 50 cm half-sine bump (§3.4.2) and return the SimulationResult.

    The bump starts 1 m ahead of the front axle at t = 0.
    """
    model = stiffened_model(params) if stiffen else params
    bump = HalfSineBump(height_m=0.01, length_m=0.5, start_m=1.0)
    return simulate(model, bump, speed_m_s, duration_s, dt=dt, substeps=substeps, settle_s=0.0, x_front0_m=0.0)


@dataclass
class BumpReference:
    """Independent reference response to the bump (see :func:`bump_reference`).

    Attributes
    ----------
    t : ndarray
        Times, s.
    states : dict of ndarray
        The 15 displacements (:data:`ride_opt.models.truck.DOF_NAMES`), m or rad.
    outputs : dict of ndarray
        Every model output (:data:`ride_opt.models.truck.OUTPUT_NAMES`), SI units.
    axle_deflection_m : ndarray, shape (5, nt)
        Tyre compression ``z_road - z_axle`` (positive in compression, as Fig. 3.5).
    parameters : dict
    """

    t: np.ndarray
    states: dict
    outputs: dict
    axle_deflection_m: np.ndarray
    parameters: dict = field(default_factory=dict)

    def peaks(self) -> dict[str, Any]:
        """``{output: max |value|}`` of the outputs, SI units."""
        return {k: float(np.max(np.abs(v))) for k, v in self.outputs.items()}

    def to_dict(self) -> dict[str, Any]:
        return {"peaks": self.peaks(), "parameters": self.parameters,
                "axle_deflection_peak_m": [float(np.max(np.abs(a))) for a in self.axle_deflection_m]}


def bump_reference(params: TruckParameters, speed_m_s: float = 26.8224, duration_s: float = 2.0, dt: float = 0.001,
                   stiffen: bool = True, rtol: float = 1e-8) -> BumpReference:
    """The bump traverse of :func:`bump_run` computed without the time simulator.

    The linear model ``xdot = A x + B u(t)`` (app. A/B, :meth:`TruckModel.state_space`) is
    integrated by SciPy's implicit Radau method with error control (``rtol``), the axle inputs
    evaluated exactly (the half-sine's elevation and ``V dz/dx`` at ``t - x_k/V``) instead of
    the simulator's exact zero-order hold of mid-step samples with the seat force split into a
    reference part and a deviation.  Agreement of the two therefore checks the simulator's
    discretisation and input timing on the §3.4.2 case; it does not check the model matrices
    (the thesis checked those against TruckSim, Fig. 3.4/3.5, which print no numbers).

    Parameters
    ----------
    params : TruckParameters
    speed_m_s, duration_s : float
        As :func:`bump_run`.
    dt : float
        Output spacing, s.
    stiffen : bool
        Use the Table G.1 model (as :func:`bump_run`).

    Returns
    -------
    BumpReference
    """
    import scipy.integrate

    from ride_opt.models.truck import DOF_NAMES, N_DOF, OUTPUT_NAMES, TruckModel

    model = stiffened_model(params) if stiffen else params
    A, B, Cy, Dy = TruckModel(model).state_space()
    bump = HalfSineBump(height_m=0.01, length_m=0.5, start_m=1.0)
    offs = np.asarray(model.axle_positions, dtype=float)
    v = float(speed_m_s)

    def road(t: Any) -> Any:
        x = v * np.atleast_1d(t)[None, :] - offs[:, None]
        return bump.elevation(x), v * bump.slope_at(x)

    lo, hi = bump.start_m, bump.start_m + bump.length_m

    def rhs(t: Any, x: Any) -> Any:
        ax = v * t - offs
        if not np.any((ax >= lo) & (ax <= hi)):   # no axle on the bump: the input is exactly 0
            return A @ x
        z, zd = road(t)
        return A @ x + B @ np.concatenate([z[:, 0], zd[:, 0]])

    t = np.arange(int(round(duration_s / dt)) + 1) * dt
    sol = scipy.integrate.solve_ivp(rhs, (0.0, t[-1]), np.zeros(A.shape[0]), method="Radau", t_eval=t, jac=A,
                                    rtol=rtol, atol=1e-12, max_step=0.5 / v / 20)
    if not sol.success:
        raise RuntimeError(f"bump reference integration failed: {sol.message}")
    z, zd = road(t)
    y = Cy @ sol.y + Dy @ np.vstack([z, zd])
    states = {name: sol.y[k] for k, name in enumerate(DOF_NAMES)}
    defl = np.array([z[k] - sol.y[DOF_NAMES.index(f"z_{k + 1}")] for k in range(5)])
    assert N_DOF == len(DOF_NAMES)
    return BumpReference(t=t, states=states, outputs={n: y[i] for i, n in enumerate(OUTPUT_NAMES)},
                         axle_deflection_m=defl,
                         parameters={"truck": model.name, "speed_m_s": v, "duration_s": duration_s, "dt": dt,
                                     "method": f"scipy Radau, rtol {rtol:g}", "bump": bump.to_dict()})
