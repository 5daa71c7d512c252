"""``--duty-cycle NAME|FILE`` of ``optimize-mounts`` and ``optimize-damping``: robust design over weighted cases.

The flag, its conflicts and the report (a table per case, JSON, figures) are written once here;
the work is :func:`ride_opt.design.robust.optimize_duty_cycle`.
"""

import argparse
import os
from typing import TYPE_CHECKING

from ride_opt.cli import checks

if TYPE_CHECKING:
    from ride_opt.design.robust import DutyCycleStudy


def add_duty_cycle_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--duty-cycle`` (and ``--workers`` if the command has none)."""
    parser.add_argument("--duty-cycle", default=None, metavar="NAME|FILE",
                        help="optimise over the weighted cases of a duty-cycle file (a name in problems/design "
                             "with study = 'duty_cycle', e.g. fleet, or a .toml file): single-point optimum at "
                             "its heaviest case (the thesis' way) against the robust optimum over all cases; sets "
                             "the roads and speeds, so it cannot be combined with --road, --speed-mph, --problem")


def check_duty_conflicts(args: argparse.Namespace, defaults: dict) -> None:
    """One-line error for a flag that a duty cycle sets (roads, speeds, problem, grid), before any work."""
    for key, default in defaults.items():
        if getattr(args, key, default) != default:
            raise checks.ParameterError("--" + key.replace("_", "-"), getattr(args, key),
                                        "no value with --duty-cycle (the duty-cycle file sets the roads, speeds, "
                                        "payloads and occupants of its cases)")
    checks.input_path("--duty-cycle", args.duty_cycle)


def load_inputs(args: argparse.Namespace, default_truck: str) -> tuple:
    """The truck and the validated duty cycle (every bad entry a one-line error naming file, case and field)."""
    from ride_opt.design.duty_cycle import load_duty_cycle
    from ride_opt.params import load_truck

    truck = load_truck(args.truck or default_truck)
    return truck, load_duty_cycle(args.duty_cycle, truck)


def run_duty(args: argparse.Namespace, kind_name: str, cab: str, default_truck: str, n_starts: int) -> int:
    """Validate, optimise, report; exit code 0, or 1 when a solve did not converge (the table says so)."""
    from ride_opt.cli.commands._common import print_json
    from ride_opt.design.robust import (
        design_kind,
        optimize_duty_cycle,
        payload_sensitivity,
    )

    truck, cycle = load_inputs(args, default_truck)
    kind = design_kind(kind_name, cab)
    kind.spaces(truck)  # a feasible design space on this truck, before any work
    study = optimize_duty_cycle(cycle, truck, kind, n_starts=n_starts, workers=args.workers)
    plots = []
    if args.plots:
        import dataclasses

        from ride_opt.design.duty_plots import plot_duty_cases, plot_payload_sensitivity

        study = dataclasses.replace(study, sensitivity=payload_sensitivity(study, truck, workers=args.workers))
        tag = f"{cycle.name}_{kind.name}" + (f"_{kind.cab}" if kind.name == "mounts" else "")
        plots.append(plot_duty_cases(study, os.path.join(args.plots, f"duty_cases_{tag}.png")))
        plots.append(plot_payload_sensitivity(study, os.path.join(args.plots, f"duty_payload_{tag}.png")))
    code = 0 if study.converged else 1
    if args.json:
        out = study.to_dict()
        out["plots"] = plots
        print_json(out)
        return code
    _print_table(study)
    for p in plots:
        print(f"  wrote {p}")
    return code


def _print_table(study: "DutyCycleStudy") -> None:
    cyc = study.cycle
    what = {"mounts": f"{study.kind.cab} cab mounts", "damping": "cab dampers, fully suspended cab",
            "codesign": "co-design: mounts, rear cab damper, seat damper"}[study.kind.name]
    print(f"Duty cycle '{cyc.name}' ({len(cyc.cases)} cases), {what}, truck {study.parameters['truck']['name']}; metric: {cyc.metric} weighted RMS "
          f"(eq. 3.18), objective: {cyc.objective}"
          + (f", no case worse than +{cyc.max_worsening_pct:g} %" if cyc.max_worsening_pct is not None else ""))
    print("  change % vs baseline per case (negative = better); single point = the thesis' way, at "
          f"{cyc.single_point}")
    b, sp, rob = study.baseline.per_case, study.single_point_optimum.per_case, study.robust_optimum.per_case
    w = max(len(r["name"]) for r in b)
    print(f"  {'case':{w}s}  payload  road            mph  occupant  weight  baseline g  single pt  robust")
    for rb, rs, rr in zip(b, sp, rob):
        pl = rb["payload"] if isinstance(rb["payload"], str) else f"{rb['payload']:.0f} kg"
        print(f"  {rb['name']:{w}s}  {pl:7s}  {rb['road']:14s}  {rb['speed_mph']:3.0f}  {rb['occupant_kg']:6.1f}  "
              f"{rb['weight']:6.3f}  {rb['value_g']:10.4f}  {rs['change_pct']:+8.2f}  {rr['change_pct']:+7.2f}")
    for e in (study.single_point_optimum, study.robust_optimum):
        z = "  ".join(f"{k} {v:.4g}" for k, v in e.z.items())
        starts = f"{e.solve.n_converged} of {len(e.solve.starts)} starts" if e.solve else "no solve"
        print(f"  {e.label:21s} expected {e.expected_change_pct:+.3f} %  worst case {e.worst_case_change_pct:+.3f} %  "
              f"({z}; IPOPT {e.status}, {starts})")
        if e.status != "converged":
            print(f"  NOT AN OPTIMUM: {e.label}: no IPOPT start converged; the best failed start is shown")
    print(f"  {study.wall_s:.1f} s wall, {study.cpu_s:.1f} CPU-s (this process; --workers > 1 adds the workers')")
