"""A sweep: controllers x roads x seeds on a process pool, resumable, with per-group statistics.
=============================================================================================

``python examples/sweep_demo.py [--quick] [--out DIR] [--workers N]``: runs
``problems/sweeps/quick_demo.toml`` (``--quick``: 1 road, 2 controllers, 2 seeds of 5 s) and prints
the mean and 95 % Student-t interval of each group and its change against passive, paired by seed.
Without ``--out`` the sweep goes into a new temporary folder (printed), never into the working
directory.  Run it twice with the same ``--out``: the second run finds every point done and evaluates nothing.
"""

import argparse
import tempfile

from ride_opt.params import read_toml
from ride_opt.sweep import run_sweep, sweep_from_mapping
from ride_opt.sweep.spec import sweep_file


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="4 points of 5 s")
    ap.add_argument("--out", default=None, help="sweep folder (default: a new temporary folder)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    out = args.out or tempfile.mkdtemp(prefix="ride_opt_sweep_demo_")
    print(f"sweep folder: {out}")

    path = sweep_file("quick_demo")
    data = read_toml(path)
    if args.quick:
        data.update(duration_s=5.0, name="quick_demo_quick")
        data["axes"].update(road=["gravel"], controller=["passive", "skyhook"])
    run = run_sweep(sweep_from_mapping(data, source=str(path)), out, workers=args.workers, plots=False)
    print(f"{run.n_points} points, {run.n_evaluated} evaluated, {run.n_skipped} found done, {run.n_failed} failed")
    for g in run.summary.groups:
        s = g.metrics["weighted_rms_vertical_g"]
        ci = "" if s.half_width is None else f" ± {s.half_width:.4f}"
        change = g.vs_baseline.get("weighted_rms_vertical_g")
        vs = "" if change is None or change.pct_mean is None else f"  (change {change.pct_mean:+.1f} % vs passive, negative = better)"
        print(f"  {g.group['road']:15s} {g.group['controller']:8s} vertical {s.mean:.4f}{ci} g (n = {s.n}){vs}")
    return run


if __name__ == "__main__":
    main()
