"""Figures of a duty-cycle design (:mod:`ride_opt.design.robust`): per-case bars and the payload sensitivity."""

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ride_opt.design.robust import DutyCycleStudy


def plot_duty_cases(study: "DutyCycleStudy", path: "str | Path") -> str:
    """Bars of the change % vs the baseline per case: single-point optimum and robust optimum.

    Parameters
    ----------
    study : ride_opt.design.robust.DutyCycleStudy
    path : str or Path
        PNG file (its folder is created).

    Returns
    -------
    str
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sp, rob = study.single_point_optimum.per_case, study.robust_optimum.per_case
    names = [r["name"] for r in sp]
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(max(7.0, 0.65 * len(names) + 2), 5.4))
    ax.bar(x - 0.2, [r["change_pct"] for r in sp], 0.4, label=(
        f"single-point optimum (at {study.cycle.single_point}): expected "
        f"{study.single_point_optimum.expected_change_pct:+.1f} %, worst {study.single_point_optimum.worst_case_change_pct:+.1f} %"),
        color="tab:orange")
    ax.bar(x + 0.2, [r["change_pct"] for r in rob], 0.4, label=(
        f"robust optimum: expected {study.robust_optimum.expected_change_pct:+.1f} %, "
        f"worst {study.robust_optimum.worst_case_change_pct:+.1f} %"), color="tab:blue")
    ax.axhline(0.0, color="k", lw=0.8)
    if study.cycle.max_worsening_pct is not None:
        ax.axhline(study.cycle.max_worsening_pct, color="tab:red", ls="--", lw=0.8,
                   label=f"limit: no case worse than +{study.cycle.max_worsening_pct:g} %")
    ax.set_xticks(x)
    ax.set_xticklabels([f"{n}\nw={r['weight']:.3f}" for n, r in zip(names, sp)], rotation=45, ha="right", fontsize=7)
    ax.set_ylabel(f"{study.cycle.metric} weighted RMS change vs baseline, %\n(negative = better)")
    what = {"mounts": f"{study.kind.cab} cab mounts", "damping": "cab dampers (full cab)",
            "codesign": "mounts + cab and seat dampers"}[study.kind.name]
    ax.set_title(f"Duty cycle '{study.cycle.name}': {what}, {len(names)} cases", fontsize=10)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.32), ncol=1, frameon=False)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)


def plot_payload_sensitivity(study: "DutyCycleStudy", path: "str | Path") -> str:
    """Change % of both optima vs payload on each road, and the single-point optimum re-optimised per payload.

    Parameters
    ----------
    study : ride_opt.design.robust.DutyCycleStudy
        With ``sensitivity`` (:func:`ride_opt.design.robust.payload_sensitivity`).
    path : str or Path

    Returns
    -------
    str
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = study.sensitivity
    if s is None:
        from ride_opt.errors import ParameterError

        raise ParameterError("study.sensitivity", None, "a study with its payload sensitivity (payload_sensitivity)")
    m = np.asarray(s["payload_kg"]) / 1000.0
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.0, 4.3))
    styles = ("-", "--", ":", "-.")
    for k, (road, d) in enumerate(s["roads"].items()):
        ls = styles[k % len(styles)]
        a1.plot(m, d["single_point_change_pct"], ls, color="tab:orange", marker="o", ms=6, lw=3.5, alpha=0.8,
                label=f"single-point optimum, {road} {d['speed_mph']:g} mph")
        a1.plot(m, d["robust_change_pct"], ls, color="tab:blue", marker="s", ms=3,
                label=f"robust optimum, {road} {d['speed_mph']:g} mph")
    a1.axhline(0.0, color="k", lw=0.8)
    a1.set_xlabel("trailer payload, t (CG 2.29 m behind the hitch)")
    a1.set_ylabel(f"{study.cycle.metric} weighted RMS change vs baseline, %")
    a1.set_title("fixed designs across payloads", fontsize=10)
    a1.legend(fontsize=7, loc="best")
    a1.grid(alpha=0.3)
    r = s["reoptimised"]
    z = np.asarray(r["z"])
    sp_z, rob_z = study.single_point_optimum.z, study.robust_optimum.z
    for j, name in enumerate(r["names"]):
        scale = 1e-3 if name.startswith("c_") else 1.0
        unit = "kN s/m" if name.startswith("c_") else "m"
        line, = a2.plot(m, z[:, j] * scale, marker="o", ms=3, label=f"{name} ({unit}), re-optimised per payload")
        a2.axhline(rob_z[name] * scale, color=line.get_color(), ls="--", lw=0.9, label=f"{name}, robust optimum")
        a2.plot([m[-1]], [sp_z[name] * scale], "*", color=line.get_color(), ms=10)
    c = r["case"]
    a2.set_xlabel("trailer payload, t")
    a2.set_ylabel("design variable")
    a2.set_title(f"single-point optimum re-optimised per payload\n({c['road']} {c['speed_mph']:g} mph; "
                 f"* = at the heaviest; {r['n_converged']}/{len(r['status'])} IPOPT solves converged)", fontsize=9)
    a2.legend(fontsize=7)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)
