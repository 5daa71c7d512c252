"""The clairvoyant bound (ride_opt.bench.clairvoyant): NLP solve time per record length, and the share of the
achievable gain over passive that the controllers reach in small full-truck ensembles.

Usage::

    python benchmarks/bench_clairvoyant.py --timing [--lengths 5 10 30 60] [--repeat 1] [--json]
        # IPOPT solve time (wall and process CPU) of the whole-record NLP on the recorded gravel
        # seat-mount acceleration (mpc-bench's 1-d.o.f. metric), per record length
    python benchmarks/bench_clairvoyant.py --ensemble --seeds 3 --duration 20 --out DIR
        # gravel 40 mph and smooth highway 60 mph: skyhook, fuzzy, LQG, preview_mpc (exact preview) and the
        # bound of every seed in the full truck; shares paired by seed; writes DIR/clairvoyant_<road>.json
        # (the parameters beside the results) and prints markdown

Timing is measured here, never asserted in tests (shared 2-core machine: the load is printed; CPU time is
the process's, so cpu < wall shows a machine shared with other work).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from ride_opt.machine import machine_line


def _load():
    return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()


def timing(lengths, repeat):
    from ride_opt.analysis.simulate import record_seat_mount_acceleration
    from ride_opt.bench.clairvoyant import solve_clairvoyant

    rows = []
    for T in lengths:
        w = record_seat_mount_acceleration("gravel", 40.0, T, 2, 0.01)
        runs = [solve_clairvoyant(w, 0.01) for _ in range(repeat)]
        rows.append({"duration_s": T, "steps": runs[0].n_steps, "variables": runs[0].n_variables,
                     "iterations": runs[0].iterations, "status": runs[0].status,
                     "build_s": statistics.median(r.build_s for r in runs),
                     "solve_wall_s": statistics.median(r.solve_wall_s for r in runs),
                     "solve_cpu_s": statistics.median(r.solve_cpu_s for r in runs),
                     "bound_g": runs[0].vertical_g, "passive_g": runs[0].passive_g, "repeat": repeat})
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timing", action="store_true")
    ap.add_argument("--lengths", type=float, nargs="+", default=[5.0, 10.0, 30.0, 60.0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--ensemble", action="store_true")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--roads", nargs="+", default=["gravel", "smooth_highway"])
    ap.add_argument("--out", default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    print(machine_line(), "|", _load(), file=sys.stderr)
    out = {"machine": machine_line(), "load_before": _load()}
    if args.timing:
        out["timing"] = timing(args.lengths, args.repeat)
        if not args.json:
            print("| record s | steps | NLP variables | IPOPT iterations | status | build s | solve wall s | "
                  "solve CPU s | bound g | passive g |\n|---|---|---|---|---|---|---|---|---|---|")
            for r in out["timing"]:
                print(f"| {r['duration_s']:g} | {r['steps']} | {r['variables']} | {r['iterations']} | {r['status']} | "
                      f"{r['build_s']:.1f} | {r['solve_wall_s']:.1f} | {r['solve_cpu_s']:.1f} | {r['bound_g']:.4f} | "
                      f"{r['passive_g']:.4f} |")
    if args.ensemble:
        from ride_opt.bench.clairvoyant import ensemble_shares

        speeds = {"gravel": 40.0, "smooth_highway": 60.0}
        for road in args.roads:
            res = ensemble_shares(road, speeds[road], tuple(range(args.seeds)), args.duration,
                                  progress=lambda m: print(m, file=sys.stderr, flush=True))
            out[road] = res.to_dict()
            if args.out:
                d = Path(args.out)
                d.mkdir(parents=True, exist_ok=True)
                params = {"road": road, "speed_mph": speeds[road], "seeds": list(range(args.seeds)),
                          "duration_s": args.duration, "dt": 0.01, "truck": "baseline_rear_cab",
                          "controllers": list(res.controller_g), "bound": "ride_opt.bench.clairvoyant.full_truck_bound "
                          "(metric='substep', settle_s=2, IPOPT tol 1e-9, passive start)"}
                (d / f"clairvoyant_{road}.json").write_text(json.dumps({"parameters": params, "result": res.to_dict()},
                                                                       indent=1))
            if not args.json:
                print(f"\n{road}:")
                print("\n".join(res.markdown()))
    out["load_after"] = _load()
    if args.json:
        print(json.dumps(out, indent=1))
    print(_load(), file=sys.stderr)
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
