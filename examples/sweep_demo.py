"""A sweep: controllers x roads x seeds on a process pool, resumable, with per-group statistics.
=============================================================================================

``python examples/sweep_demo.py [--quick] [--out DIR] [--workers N]``: runs the sweep of
``problems/sweeps/quick_demo.toml``, given here as a mapping (``--quick``: 1 road, 2 controllers,
2 seeds of 5 s), and prints the mean and 95 % Student-t interval of each group and its change against
passive, paired by seed.  Without ``--out`` the sweep goes into a new temporary folder (printed),
never into the working directory.  Run it twice with the same ``--out``: the second run finds every
point done and evaluates nothing.
"""

import argparse
import tempfile

import ride_opt as ro

#: problems/sweeps/quick_demo.toml as a mapping (a sweep file's keys)
QUICK_DEMO = {
    "name": "quick_demo", "method": "time", "duration_s": 10.0, "dt": 0.01,
    "metrics": ["weighted_rms_vertical_g", "weighted_rms_total_g", "max_seat_stroke_m", "bump_stop_contacts"],
    "axes": {"road": ["smooth_highway", "gravel"], "speed_mph": [40.0], "seeds": {"start": 0, "count": 2},
             "controller": ["passive", "skyhook", "lqg"]},
}


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="4 points of 5 s")
    ap.add_argument("--out", default=None, help="sweep folder (default: a new temporary folder)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    out = args.out or tempfile.mkdtemp(prefix="ride_opt_sweep_demo_")
    print(f"sweep folder: {out}")
    sweep = dict(QUICK_DEMO)
    if args.quick:
        sweep.update(duration_s=5.0, name="quick_demo_quick",
                     axes=dict(QUICK_DEMO["axes"], road=["gravel"], controller=["passive", "skyhook"]))
    result = ro.sweep(sweep, out, workers=args.workers, plots=False, progress=False)
    run = result.run
    print(f"{run.n_points} points, {run.n_evaluated} evaluated, {run.n_skipped} found done, {run.n_failed} failed")
    for g in run.summary.groups:
        s = g.metrics["weighted_rms_vertical_g"]
        ci = "" if s.half_width is None else f" ± {s.half_width:.4f}"
        change = g.vs_baseline.get("weighted_rms_vertical_g")
        vs = "" if change is None or change.pct_mean is None else f"  (change {change.pct_mean:+.1f} % vs passive, negative = better)"
        print(f"  {g.group['road']:15s} {g.group['controller']:8s} vertical {s.mean:.4f}{ci} g (n = {s.n}){vs}")
    return result


if __name__ == "__main__":
    main()
