"""Physical consistency of a truck, checked once when its problem file is loaded.

Each field of :class:`ride_opt.params.TruckParameters` is checked on its own (signs,
geometry on the frames); these checks look at the assembled truck, so that a truck
which would run in the frequency domain and fail in the time domain (or give 900 000 g)
is refused at load with the reason:

* the mass matrix ``M`` of eq. 3.1 (B.32-B.39) is symmetric positive definite and not
  singular to working precision (condition number <= :data:`MAX_MASS_CONDITION`) --
  ``I_c = 1e-9 kg m^2`` or ``m_t = 1e30 kg`` fail here;
* the stiffness matrix ``K`` is positive definite: the truck stands on its springs and
  tyres (no rigid-body or unstable mode);
* the undamped natural frequencies lie below :data:`MAX_FREQUENCY_HZ`: the ISO 2631
  bands end at 80 Hz and the time simulation's 2.5 ms sub-steps resolve modes up to
  200 Hz (the stiff cab-mount modes of the thesis are 147 Hz, Table 4.1);
* the static axle and fifth-wheel loads of app. G (eq. G.1-G.2) are positive;
* the seat damper has usable semi-active limits: ``c_min = 0.1 c_s < c_s < c_max = 2 c_s``
  (eq. 5.18) needs ``c_s > 0``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from ride_opt.errors import ParameterError

if TYPE_CHECKING:
    from ride_opt.params import TruckParameters

MAX_MASS_CONDITION = 1e10
MAX_FREQUENCY_HZ = 1000.0


def _fail(source, field, value, allowed):
    exc = ParameterError(field, value, allowed)
    if source:
        exc.args = (f"{source}: {exc.args[0]}",)
    return exc


def check_physical_consistency(truck: TruckParameters, source: str = "") -> None:
    """Raise :class:`ParameterError` (with the reason) unless ``truck`` is physically consistent.

    Parameters
    ----------
    truck : TruckParameters
    source : str
        File name put in front of the message.
    """
    if truck.c_s <= 0.0:
        raise _fail(source, "seat.c_s", truck.c_s, "a positive passive seat damping, N s/m: the semi-active "
                    "damper limits are 0.1 c_s and 2 c_s (eq. 5.18) and the passive value must lie between them")
    from ride_opt.models.truck import model_functions, parameter_vector

    M, _, K, _, _ = (np.array(x, dtype=float) for x in model_functions().matrices(parameter_vector(truck)))
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(K))):
        raise _fail(source, "inertia", "non-finite mass or stiffness matrix", "masses, inertias and rates whose "
                    "products stay finite")
    Ms, Ks = 0.5 * (M + M.T), 0.5 * (K + K.T)
    with np.errstate(all="ignore"):
        em = np.linalg.eigvalsh(Ms)
        ek = np.linalg.eigvalsh(Ks)
    if em[0] <= 0.0 or em[-1] / em[0] > MAX_MASS_CONDITION:
        cond = "not positive definite" if em[0] <= 0.0 else f"condition number {em[-1] / em[0]:.3g}"
        raise _fail(source, "inertia", f"mass matrix {cond} (eigenvalues {em[0]:.3g} .. {em[-1]:.3g})",
                    f"a positive-definite mass matrix with condition number <= {MAX_MASS_CONDITION:g}: check the "
                    "masses and inertias of Table A.2 (e.g. I_c, m_t) for a value far too small or too large")
    if ek[0] <= 0.0:
        raise _fail(source, "suspension", f"stiffness matrix with eigenvalue {ek[0]:.3g}",
                    "a positive-definite stiffness matrix (the truck stands on its springs and tyres)")
    with np.errstate(all="ignore"):
        w2 = scipy.linalg.eigh(Ks, Ms, eigvals_only=True)
    f_max = float(np.sqrt(max(w2[-1], 0.0)) / (2 * np.pi))
    if not np.isfinite(f_max) or f_max > MAX_FREQUENCY_HZ:
        raise _fail(source, "inertia", f"highest natural frequency {f_max:.4g} Hz",
                    f"natural frequencies below {MAX_FREQUENCY_HZ:g} Hz (the model's range; thesis Table 4.1 "
                    "tops at 147 Hz): a mass or inertia is far too small for its springs")
    from ride_opt.analysis.static import static_loads

    st = static_loads(truck)
    names = [f"axle_{k + 1}" for k in range(len(st.axle_loads_N))] + ["fifth_wheel"]
    for name, load in zip(names, list(st.axle_loads_N) + [st.fifth_wheel_N]):
        if not (np.isfinite(load) and load > 0.0):
            raise _fail(source, "inertia", f"static {name} load {load:.4g} N",
                        "positive static axle and fifth-wheel loads (app. G, eq. G.1-G.2): check the masses "
                        "of Table A.2 and the axle positions of Table A.1")
