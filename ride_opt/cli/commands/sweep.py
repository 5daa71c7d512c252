"""``ride-opt sweep``: run a sweep file (ensembles over seeds, grids over designs/controllers/roads) in parallel."""

import sys
from pathlib import Path

from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, command_parser, print_json


def register(subparsers):
    p = command_parser(
        subparsers, "sweep", "run a sweep file over seeds, speeds, roads, controllers and designs, in parallel",
        ["ride-opt sweep quick_demo --out sweep_demo --workers 2",
         "ride-opt sweep gravel_controllers --out results/gravel --workers 2 --truck full_cab"],
        description="Evaluate every point of a sweep file (problems/sweeps/*.toml) on a local process pool "
                    "(default: all cores) or a Dask cluster (--scheduler), appending each row to DIR/results.jsonl "
                    "as it completes. A rerun into the same DIR skips the finished points. Writes results.csv/.json, "
                    "summary.csv/.json (mean, std, 95 % t CI, n per group; change vs passive paired by seed), "
                    "sweep_parameters.json and PNG figures.")
    p.add_argument("file", metavar="NAME|FILE",
                   help="sweep: a name in problems/sweeps ('ride-opt list sweeps') or a .toml file")
    p.add_argument("--truck", default=None, metavar="NAME|FILE",
                   help="run the sweep on this truck (a name in problems/trucks or a .toml file) instead of the "
                        "file's axes.truck")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (reused: finished points are skipped)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: all cores); ignored with --scheduler")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address, e.g. tcp://HOST:8786 (needs pip install -e '.[dask]')")
    p.add_argument("--keep-failed", action="store_true",
                   help="do not re-evaluate points whose stored row failed (default: retry them)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--wait", action="store_true",
                   help="if another run is writing DIR, wait for it to finish (default: refuse, exit 2)")
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args):
    checks.input_path("FILE", args.file)
    checks.output_dir("--out", args.out)
    checks.workers("--workers", args.workers)
    if args.truck is not None:
        checks.input_path("--truck", args.truck)
    from ride_opt.runtime import interrupts

    try:
        # latched from here: an interrupt while the spec's trucks are built (CasADi) is not lost; the spec is
        # read (and bad input refused) before the sweep machinery is imported
        with interrupts.latched():
            spec = _load(args)
            from ride_opt.sweep import run_sweep
            from ride_opt.sweep.runner import INTERRUPTS

            with interrupts.latched(INTERRUPTS):
                interrupts.check()
                result = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler,
                                   progress=not args.json, retry_failed=not args.keep_failed, plots=not args.no_plots,
                                   wait=args.wait)
    except KeyboardInterrupt as exc:  # Ctrl-C (130) or SIGTERM (143): the finished rows and the tables are saved
        from ride_opt.sweep.runner import SweepTerminated

        status = exc.exit_status if isinstance(exc, SweepTerminated) else 130
        what = str(exc) if isinstance(exc, SweepTerminated) else "interrupted"
        print(f"ride-opt sweep: {what}; the finished points are in {args.out}/results.jsonl and the tables; "
              f"rerun the same command to resume (exit {status})", file=sys.stderr)
        return status
    if args.json:
        print_json(result.to_dict())
        return _exit_status(result)
    print(f"sweep {spec.name}: {result.n_points} points, {len(result.rows)} rows ({result.n_evaluated} evaluated, "
          f"{result.n_skipped} skipped), {result.n_failed} failed, {result.n_missing} missing, "
          f"{result.wall_s:.1f} s on {result.executor.get('executor')} ({result.executor.get('workers')} workers)")
    if result.worker_losses:
        print(f"  {result.worker_losses} worker process{'es' if result.worker_losses != 1 else ''} lost; "
              f"{result.points_retried} point evaluations retried")
    print()
    print(result.summary.text())
    print()
    print("n ok: successful points / points of the group; 95 % Student-t CI half-widths after ±; (%) is the change vs "
          + spec.baseline + ", paired by seed; for counts (+n) is the paired difference")
    for name in ("results_csv", "summary_csv", "sweep_parameters"):
        print(f"  {name.replace('_', ' ')}: {result.files[name]}")
    for path in result.files.get("figures", []):
        print(f"  figure: {path}")
    status = _exit_status(result)
    if status:
        print(f"ride-opt sweep: {result.n_failed} failed and {result.n_missing} missing of {result.n_points} points "
              f"(exit {status}; rerun into {args.out} to retry them)", file=sys.stderr)
    return status


def _exit_status(result):
    """0 when every point has an ok row; 1 when a point failed or has no row (the work did not all succeed)."""
    return 0 if result.ok else 1


def _load(args):
    """The sweep spec, with ``--truck`` replacing the file's truck axis."""
    from ride_opt.files import read_input_text
    from ride_opt.params import parse_toml
    from ride_opt.sweep.spec import load_sweep, sweep_file, sweep_from_mapping

    if args.truck is None:
        return load_sweep(args.file)
    path = sweep_file(args.file)
    text = read_input_text(path, "sweep file")
    data = parse_toml(text, path)
    if isinstance(data.get("axes"), dict):   # a path typed on the command line is relative to the working directory
        data["axes"]["truck"] = [str(Path(args.truck).absolute()) if args.truck.endswith(".toml") else str(args.truck)]
    return sweep_from_mapping(data, source=str(path), base_dir=path.parent, text=text
                              + f"\n# ride-opt sweep --truck {args.truck}: axes.truck = [{str(args.truck)!r}]\n")
