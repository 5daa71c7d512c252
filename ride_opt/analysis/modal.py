"""Modal analysis of the 15-d.o.f. model (thesis §4.1, Table 4.1, Tables A.6-A.7).

The eigenvalues of the 30-state matrix ``A`` come in conjugate pairs
``lambda = -zeta w_n +/- j w_n sqrt(1 - zeta^2)``; each under-damped pair is one mode
with natural frequency ``w_n = |lambda|`` and damping ratio ``zeta = -Re(lambda)/|lambda|``
(an over-damped mode shows as two real eigenvalues; the pair nearest to each other is
combined into ``w_n = sqrt(l1 l2)``, ``zeta = -(l1 + l2)/(2 w_n)``).  Mode shapes are the
displacement part of the eigenvectors, normalised like Table A.7: largest magnitude 1
with phase 0, phases in degrees.  Because the displacement units differ (m and rad),
"dominant d.o.f." is the largest entry as printed in Table A.7.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.optimize

from ride_opt.analysis import reference
from ride_opt.analysis.targets import DEFAULT_TARGETS, load_targets
from ride_opt.models.truck import DOF_NAMES, N_DOF, TruckModel

if TYPE_CHECKING:
    from pathlib import Path

    from ride_opt.analysis.targets import ReferenceTargets
    from ride_opt.params import TruckParameters


@dataclass(frozen=True)
class Mode:
    """One vibration mode.

    Attributes
    ----------
    frequency_hz : float
        Undamped natural frequency, Hz.
    damping_ratio : float
    shape_magnitude, shape_phase_deg : tuple of float
        Normalised mode shape (Table A.7 style), in Table 3.1 d.o.f. order.
    dominant_dof : str
    """

    frequency_hz: float
    damping_ratio: float
    shape_magnitude: tuple
    shape_phase_deg: tuple
    dominant_dof: str

    def to_dict(self, shapes: bool = False) -> dict[str, Any]:
        out = {"frequency_hz": self.frequency_hz, "damping_ratio": self.damping_ratio,
               "dominant_dof": self.dominant_dof}
        if shapes:
            out["shape"] = {n: {"magnitude": m, "phase_deg": ph}
                            for n, m, ph in zip(DOF_NAMES, self.shape_magnitude, self.shape_phase_deg)}
        return out


@dataclass(frozen=True)
class ModalResult:
    """Modes of a truck, sorted by descending frequency, with the match to Table 4.1.

    Attributes
    ----------
    modes : tuple of Mode
    thesis_match : tuple of int
        ``thesis_match[k]`` is the index into ``modes`` matched to Table 4.1 row ``k``.
    """

    modes: tuple
    thesis_match: tuple = field(default=())
    targets: ReferenceTargets | None = field(default=None, repr=False)

    def matched(self) -> list[Mode]:
        """Modes in the order of the targets' modes (Table 4.1 by default; after :func:`match_thesis_modes`)."""
        return [self.modes[i] for i in self.thesis_match]

    def comparison(self, seat_reading: str = "table_4_1") -> list[Any]:
        """Rows ``dict(mode, thesis_hz, ours_hz, diff_pct, thesis_zeta, ours_zeta, zeta_diff_pct, description)``.

        ``thesis_*`` are the targets the modes were matched to (Table 4.1 unless another targets
        file was given); ``seat_reading="table_a_6"`` compares the seat mode with Table A.6 instead.
        """
        if self.targets is None:
            raise ValueError("modal_analysis(..., match=False) has no targets to compare with; pass match=True or a "
                             "targets file")
        rows = []
        for k, (ref, mode) in enumerate(zip(self.targets.modes, self.matched())):
            f_ref, z_ref = ref.frequency_hz, ref.damping_ratio
            if seat_reading == "table_a_6" and ref.dominant_dof == "z_s":
                f_ref, z_ref = reference.TABLE_A_6_SEAT
            rows.append({
                "mode": k + 1, "description": ref.description,
                "thesis_hz": f_ref, "frequency_hz": mode.frequency_hz,
                "diff_pct": 100.0 * (mode.frequency_hz / f_ref - 1.0),
                "thesis_damping": z_ref, "damping_ratio": mode.damping_ratio,
                "damping_diff_pct": 100.0 * (mode.damping_ratio / z_ref - 1.0),
                "dominant_dof": mode.dominant_dof, "thesis_dominant_dof": ref.dominant_dof,
            })
        return rows

    def to_dict(self, shapes: bool = False) -> dict[str, list[dict[Any, Any]]]:
        return {"modes": [m.to_dict(shapes) for m in self.modes]}


def _pair_real_eigenvalues(reals):
    """Combine real (over-damped) eigenvalues into pairs, nearest first."""
    reals = sorted(reals, key=lambda x: x[0])
    pairs = []
    while len(reals) >= 2:
        best = min(((i, i + 1) for i in range(len(reals) - 1)),
                   key=lambda ij: abs(np.log(abs(reals[ij[0]][0]) + 1e-30) - np.log(abs(reals[ij[1]][0]) + 1e-30)))
        i, j = best
        pairs.append((reals[i], reals[j]))
        reals = [r for k, r in enumerate(reals) if k not in (i, j)]
    return pairs


def _normalise(shape):
    k = int(np.argmax(np.abs(shape)))
    v = shape / shape[k]
    mags = np.abs(v)
    phases = np.degrees(np.angle(v))
    phases[mags < 1e-12] = 0.0
    return tuple(float(x) for x in mags), tuple(float(x) for x in phases), DOF_NAMES[k]


def modal_analysis(model_or_params: TruckParameters, match: bool | str | Path | ReferenceTargets = True) -> ModalResult:
    """Natural frequencies, damping ratios and mode shapes of the linear model.

    Parameters
    ----------
    model_or_params : TruckModel or TruckParameters
    match : bool, str, Path or ReferenceTargets
        Also match the modes to reference targets (Hungarian assignment on frequency and
        shape, :func:`match_thesis_modes`): True = the default targets file
        ``problems/targets/thesis_baseline.toml`` (Table 4.1 / A.7), a targets file or name
        (:mod:`ride_opt.analysis.targets`), or False for no match.

    Returns
    -------
    ModalResult
    """
    model = model_or_params if isinstance(model_or_params, TruckModel) else TruckModel(model_or_params)
    A = model.state_space()[0]
    lam, vec = np.linalg.eig(A)
    modes = []
    tol = 1e-9 * np.max(np.abs(lam))
    reals = []
    for k in range(lam.size):
        if lam[k].imag > tol:
            wn = abs(lam[k])
            mag, ph, dom = _normalise(vec[:N_DOF, k])
            modes.append(Mode(float(wn / (2 * np.pi)), float(-lam[k].real / wn), mag, ph, dom))
        elif abs(lam[k].imag) <= tol:
            reals.append((lam[k].real, vec[:N_DOF, k]))
    for (l1, v1), (l2, _) in _pair_real_eigenvalues(reals):
        wn = np.sqrt(l1 * l2)
        mag, ph, dom = _normalise(v1.astype(complex))
        modes.append(Mode(float(wn / (2 * np.pi)), float(-(l1 + l2) / (2 * wn)), mag, ph, dom))
    modes.sort(key=lambda m: -m.frequency_hz)
    if match is False or match is None:
        return ModalResult(tuple(modes))
    targets = load_targets(DEFAULT_TARGETS if match is True else match)
    return ModalResult(tuple(modes), match_thesis_modes(modes, targets), targets)


def match_thesis_modes(modes: Sequence[Mode], targets: ReferenceTargets | None = None) -> tuple[int, ...]:
    """Assign each target mode (Table 4.1 by default) to one of ours (linear-sum assignment).

    The cost of pairing target mode k with our mode m is the log-frequency distance
    plus (1 - MAC) between the target's shape magnitudes (Table A.7) and ours, so that
    modes are matched by character, not by rank; targets without shapes are matched by
    frequency alone.
    """
    targets = load_targets(DEFAULT_TARGETS if targets is None else targets)
    if len(targets.modes) > len(modes):
        raise ValueError(f"{len(targets.modes)} target modes but the model has {len(modes)}")
    f_ref = np.array([r.frequency_hz for r in targets.modes])
    ours = np.array([m.shape_magnitude for m in modes])
    f_ours = np.array([m.frequency_hz for m in modes])
    ref = np.asarray([r.shape for r in targets.modes], dtype=float) if targets.has_shapes else None
    cost = np.zeros((len(f_ref), len(modes)))
    for k in range(len(f_ref)):
        for m in range(len(modes)):
            cost[k, m] = abs(np.log(f_ours[m] / f_ref[k]))
            if ref is not None:
                mac = (ref[k] @ ours[m]) ** 2 / ((ref[k] @ ref[k]) * (ours[m] @ ours[m]) + 1e-30)
                cost[k, m] = abs(np.log(f_ours[m] / f_ref[k])) + 0.5 * (1.0 - mac)
    rows, cols = scipy.optimize.linear_sum_assignment(cost)
    match = [0] * len(f_ref)
    for r, c in zip(rows, cols):
        match[r] = int(c)
    return tuple(match)
