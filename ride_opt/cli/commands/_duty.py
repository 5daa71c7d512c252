"""``--duty-cycle NAME|FILE`` of ``optimize-mounts`` and ``optimize-damping``: robust design over weighted cases.

The flag and its conflicts are written once here; the work and the report (a table per case, JSON,
figures) are :func:`ride_opt.api.optimize_duty_cycle` and its :class:`ride_opt.results.DutyCycleResult`.
"""

import argparse

from ride_opt.cli import checks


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


def run_duty(args: argparse.Namespace, kind_name: str, cab: str, default_truck: str, n_starts: int) -> int:
    """:func:`ride_opt.api.optimize_duty_cycle`, printed; exit code 0, or 1 when a solve did not converge
    (the table says so)."""
    from ride_opt import api
    from ride_opt.cli.commands._common import print_result

    flags = {"duty_cycle": "--duty-cycle", "truck": "--truck", "starts": "--starts", "workers": "--workers",
             "plots_dir": "--plots", "cab": "--cab"}
    with checks.fields_as_flags(flags):
        result = api.optimize_duty_cycle(args.duty_cycle, design=kind_name, cab=cab,
                                         truck=args.truck or default_truck, starts=n_starts, workers=args.workers,
                                         plots_dir=args.plots)
    print_result(result, args.json)
    return 0 if result.converged else 1
