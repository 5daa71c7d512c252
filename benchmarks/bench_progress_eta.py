"""Benchmark: how right the progress ETA is (issue 14: within a factor 1.5 of the truth from ~10 % on).

Runs ``reproduce --quick`` (every stage) and ``table_4_3(quick=True)`` with a
:class:`ride_opt.runtime.progress.Progress` that writes its log-mode stream to a file and
keeps a trace of every report; then, for each stage, prints the stage ETA shown when the
stage had done ~10 %, 25 % and 50 % of its expected work against the true remaining time
of the stage (ratio = ETA / truth; 1 is exact, the target is 0.67 to 1.5), and the same for
the run's overall ETA at 10/25/50 % of the run's wall time.  The machine and its load
(before and after) are printed: the ETA calibrates itself on the measured speed, but a
load that changes during the run moves the truth away from it.

A reduced gravel seed ensemble (the sweep path of the full run's "controllers: gravel seed
ensemble" stage, which ``--quick`` skips) runs too: ``--ensemble 2x30`` (seeds x seconds, 0 to skip).

    python benchmarks/bench_progress_eta.py [--out DIR] [--skip-reproduce] [--skip-table] [--ensemble 2x30]
"""

import argparse
import io
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_line  # noqa: E402

from ride_opt.runtime.progress import Progress  # noqa: E402

FRACTIONS = (0.10, 0.25, 0.50)
TARGET = 1.5


def loadavg():
    return " ".join(open("/proc/loadavg").read().split()[:3])


def stage_table(trace):
    """Per stage: (wall s, [(fraction asked, fraction seen, ETA s, true remaining s, ratio) ...])."""
    starts, ends = {}, {}
    for e in trace:
        if e["event"] == "start":
            starts[e["stage"]] = e["t"]
        elif e["event"] == "done":
            ends[e["stage"]] = e["t"]
    out = {}
    for stage, t_end in ends.items():
        adv = [e for e in trace if e["event"] == "advance" and e["stage"] == stage and e["stage_eta_s"] is not None]
        rows = []
        for f in FRACTIONS:
            hit = next((e for e in adv if e["fraction"] >= f - 1e-9 and e["fraction"] < 1.0), None)
            if hit is None:
                rows.append((f, None, None, None, None))
                continue
            left = t_end - hit["t"]
            rows.append((f, hit["fraction"], hit["stage_eta_s"], left, hit["stage_eta_s"] / left if left > 0 else None))
        out[stage] = (t_end - starts.get(stage, t_end), rows)
    return out


def run_table(trace, total):
    """The run's ETA at 10/25/50 % of its wall time: (fraction, ETA s, true remaining s, ratio)."""
    rows = []
    reports = [e for e in trace if e.get("run_eta_s") is not None]
    for f in FRACTIONS:
        hit = next((e for e in reports if e["t"] >= f * total), None)
        if hit is None:
            rows.append((f, None, None, None))
            continue
        left = total - hit["t"]
        rows.append((f, hit["run_eta_s"], left, hit["run_eta_s"] / left if left > 0 else None))
    return rows


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def print_stages(title, table, min_wall=3.0):
    print(f"\n{title}: stage ETA at ~10/25/50 % of the stage's expected work vs the true remaining time")
    print("(each cell: the share done at the first report past the mark, then the ETA shown / the true time left, s, "
          "= their ratio)")
    print(f"{'stage':40s} {'wall s':>7s}  " + "  ".join(f"{'@' + str(int(f * 100)) + '%':>28s}"
                                                      for f in FRACTIONS) + "  within 1.5x")
    n_in = n_all = 0
    for stage, (wall, rows) in table.items():
        cells, ok = [], []
        for f, seen, eta, left, ratio in rows:
            at = "" if seen is None else f"({100 * seen:.0f}%) "
            cells.append(f"{at}{fmt(eta, '.1f')}/{fmt(left, '.1f')} = {fmt(ratio, '.2f')}")
            if ratio is not None and wall >= min_wall:
                ok.append(1 / TARGET <= ratio <= TARGET)
        n_in += sum(ok)
        n_all += len(ok)
        verdict = ("yes" if all(ok) else "NO") if ok else f"(under {min_wall:g} s: no progress shown)" \
            if wall < min_wall else "-"
        print(f"{stage:40s} {wall:7.1f}  " + "  ".join(f"{c:>28s}" for c in cells) + f"  {verdict}")
    print(f"readings within {TARGET}x (stages of >= {min_wall:g} s): {n_in} of {n_all}")
    return n_in, n_all


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="output folder of the reproduce run (default: a temporary one)")
    ap.add_argument("--skip-reproduce", action="store_true")
    ap.add_argument("--skip-table", action="store_true")
    ap.add_argument("--ensemble", default="2x30", help="reduced gravel ensemble SEEDSxSECONDS (0: skip)")
    args = ap.parse_args(argv)
    print(machine_line())
    print(f"load average before: {loadavg()} (other work on the machine slows the runs; the ETA calibrates on "
          "the speed it measures)")
    if not args.skip_table:
        from ride_opt.design.table43 import table_4_3

        trace, stream = [], io.StringIO()
        prog = Progress(stream=stream, mode="log", trace=trace)
        prog.start("table_4_3(quick=True)")
        table_4_3(quick=True, progress=prog)
        prog.done("table_4_3(quick=True)")
        print("\n--- progress stream of table_4_3(quick=True) (log mode) ---")
        print(stream.getvalue().rstrip())
        print_stages("table_4_3(quick=True)", stage_table(trace))
    if args.ensemble not in ("0", ""):
        from ride_opt.study.stage_control import gravel_ensemble_stage

        seeds, duration = args.ensemble.lower().split("x")
        trace, stream = [], io.StringIO()
        prog = Progress(stream=stream, mode="log", trace=trace)
        name = f"gravel ensemble {seeds} seeds x {duration} s"
        prog.start(name)
        gravel_ensemble_stage(int(seeds), float(duration), None, prog)
        prog.done(name)
        print(f"\n--- progress stream of the {name} (log mode) ---")
        print(stream.getvalue().rstrip())
        print_stages(name, stage_table(trace))
    if not args.skip_reproduce:
        from ride_opt.study.pipeline import reproduce

        out = args.out or tempfile.mkdtemp(prefix="bench_progress_eta_")
        trace = []
        log = Path(out) / "progress.log"
        Path(out).mkdir(parents=True, exist_ok=True)
        with open(log, "w") as fh:
            prog = Progress(stream=fh, mode="log", trace=trace)
            t0 = time.perf_counter()
            res = reproduce(out, quick=True, progress=prog)
            total = time.perf_counter() - t0
        import json

        (Path(out) / "progress_trace.json").write_text(json.dumps(trace, indent=0))
        print(f"\n--- progress stream of reproduce --quick (log mode, {log}) ---")
        print(log.read_text().rstrip())
        print_stages("reproduce --quick", stage_table(trace))
        print(f"\nreproduce --quick: run ETA at 10/25/50 % of the run's wall time ({total:.1f} s), vs the truth")
        for f, eta, left, ratio in run_table(trace, prog.elapsed()):
            print(f"  @{int(f * 100):2d} %: ETA {fmt(eta, '.1f')} s, true {fmt(left, '.1f')} s, ratio {fmt(ratio, '.2f')}")
        failures = res["meta"]["failures"]
        if failures:
            print(f"reproduce: {len(failures)} failure(s): {failures}")
    print(f"\nload average after: {loadavg()}")


if __name__ == "__main__":
    main()
