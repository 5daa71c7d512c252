"""Preview study with a road sensor on the truck: share of the oracle's gain kept per sensor-error case.

For each road (gravel 40 mph, smooth highway 60 mph) and seed: passive, ``preview_mpc`` (N = 50)
with the oracle preview (thesis §5.9), and with the mounted road sensor 10 m ahead of the front
axle for each case of :data:`~ride_opt.control.preview.sensors.SENSOR_ERROR_CASES` asked for
(default ``ideal``, ``realistic``, ``uncompensated``).  The share is the paired
``(mean passive - mean x) / (mean passive - mean oracle)`` of the ISO 2631-1 ``W_k`` weighted
vertical RMS seat acceleration (thesis eq. 3.17) over the seeds.

Run: ``python -m ride_opt.bench.sensor_error_study --out results/sensor_errors --seeds 4 --duration 60``.
Writes ``runs.jsonl`` (one line per run, resumable), ``summary.json`` (with the parameters used) and
prints a Markdown table.  A run that raises stops the study (non-zero exit); the MPC's solver failures
and safe-law steps of completed runs are counted per row and printed.
"""

import argparse
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ride_opt import limits
from ride_opt.bench.preview_suite import oracle_gain_share, run_preview_ride
from ride_opt.control.preview.road import RoadSensorSpec
from ride_opt.control.preview.sensors import SENSOR_ERROR_CASES, sensor_error_case
from ride_opt.control.preview.sources import PreviewSpec
from ride_opt.errors import ParameterError

__all__ = ["ROADS", "StudyEntry", "run_study", "summarise", "format_table", "main"]

#: road -> speed, mph (those of problems/sweeps/preview_*.toml)
ROADS = {"gravel": 40.0, "smooth_highway": 60.0}


@dataclass(frozen=True)
class StudyEntry:
    """Means over the seeds of one road and configuration.

    Attributes
    ----------
    road, config : str
        Road name; ``passive``, ``oracle`` or a sensor-error case.
    n_seeds : int
    vertical_g : float
        Mean ``W_k`` vertical RMS, g.
    prediction_rms_m_s2 : float or None
        Mean RMS prediction error of the seat-mount acceleration.
    share : float or None
        Share of the oracle's gain over passive (paired means).
    failures : int
        MPC failures + safe-law steps summed over the seeds.
    """

    road: str
    config: str
    n_seeds: int
    vertical_g: float
    prediction_rms_m_s2: float | None
    share: float | None
    failures: int


def _spec(config: str) -> PreviewSpec | None:
    if config == "passive":
        return None
    if config == "oracle":
        return PreviewSpec("oracle")
    c = sensor_error_case(config)
    return PreviewSpec("road_sensor", sensor=RoadSensorSpec(noise_mm=c.noise_mm, latency_ms=c.latency_ms),
                       errors=c.errors, error_budget=False)


def run_study(out: Path, seeds: list[int], duration_s: float, cases: tuple[str, ...],
              roads: tuple[str, ...] = tuple(ROADS)) -> list[dict]:
    """Run (or resume) every road x configuration x seed; return all run rows.

    Parameters
    ----------
    out : Path
        Directory of ``runs.jsonl``.
    seeds : list of int
    duration_s : float
        Simulated time per run, s.
    cases : tuple of str
        Sensor-error cases.
    roads : tuple of str
        Keys of :data:`ROADS`.

    Returns
    -------
    list of dict
        One row per run (road, config, seed, vertical_g, prediction_rms_m_s2, failures, cpu_s).
    """
    from ride_opt.params import load_truck

    out.mkdir(parents=True, exist_ok=True)
    path = out / "runs.jsonl"
    done = {}
    if path.exists():
        for line in path.read_text().splitlines():
            r = json.loads(line)
            done[(r["road"], r["config"], r["seed"], r["duration_s"])] = r
    truck = load_truck("baseline_rear_cab")
    with path.open("a") as fh:
        for road in roads:
            for seed in seeds:
                for config in ("passive", "oracle") + tuple(cases):
                    key = (road, config, seed, duration_s)
                    if key in done:
                        continue
                    c0 = time.process_time()
                    spec = _spec(config)
                    r = run_preview_ride(truck, "passive" if spec is None else "preview_mpc", spec, road, ROADS[road],
                                         duration_s, seed, horizon=50)
                    row = {"road": road, "config": config, "seed": seed, "duration_s": duration_s,
                           "vertical_g": r["vertical_g"], "prediction_rms_m_s2": r["prediction_rms_m_s2"],
                           "failures": r["failures"], "fallbacks": r["fallbacks"],
                           "cpu_s": time.process_time() - c0, "wall_s": r["wall_s"],
                           "sensor_readings": r.get("sensor_readings")}
                    fh.write(json.dumps(row) + "\n")
                    fh.flush()
                    done[key] = row
                    print(f"{road} seed {seed} {config}: {row['vertical_g']:.4f} g, cpu {row['cpu_s']:.1f} s",
                          file=sys.stderr, flush=True)
    return [r for k, r in done.items() if k[2] in seeds and k[3] == duration_s and k[0] in roads]


def summarise(rows: list[dict]) -> list[StudyEntry]:
    """Per road and configuration: means over the seeds shared with passive and the oracle, and the share.

    Parameters
    ----------
    rows : list of dict
        :func:`run_study` rows.

    Returns
    -------
    list of StudyEntry
    """
    out = []
    for road in dict.fromkeys(r["road"] for r in rows):
        rr = [r for r in rows if r["road"] == road]
        by: dict[str, dict[int, dict]] = {}
        for r in rr:
            by.setdefault(r["config"], {})[r["seed"]] = r
        base, orc = by.get("passive", {}), by.get("oracle", {})
        for config, runs in by.items():
            common = sorted(set(runs) & set(base) & set(orc))
            if not common:
                continue
            def m(d: dict, common: list = common) -> float:
                return float(np.mean([d[s]["vertical_g"] for s in common]))

            preds = [runs[s]["prediction_rms_m_s2"] for s in common if runs[s]["prediction_rms_m_s2"] is not None]
            out.append(StudyEntry(road, config, len(common), m(runs), float(np.mean(preds)) if preds else None,
                                  oracle_gain_share(m(base), m(orc), m(runs)),
                                  int(sum(runs[s]["failures"] for s in common))))
    return out


def format_table(entries: list[StudyEntry]) -> str:
    """Markdown table of the entries.

    Parameters
    ----------
    entries : list of StudyEntry

    Returns
    -------
    str
    """
    lines = ["| road | configuration | seeds | vertical g | prediction RMS m/s² | share of oracle gain | failures |",
             "|---|---|---|---|---|---|---|"]
    for e in entries:
        p = "–" if e.prediction_rms_m_s2 is None else f"{e.prediction_rms_m_s2:.3f}"
        s = "–" if e.share is None else f"{100 * e.share:.0f} %"
        lines.append(f"| {e.road} | {e.config} | {e.n_seeds} | {e.vertical_g:.4f} | {p} | {s} | {e.failures} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line (module notes).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        Exit status (2 bad input, 1 failed runs, 0 otherwise).
    """
    ap = argparse.ArgumentParser(prog="python -m ride_opt.bench.sensor_error_study", description=__doc__.splitlines()[0],
                                 allow_abbrev=False)
    ap.add_argument("--out", default="results/sensor_errors")
    ap.add_argument("--seeds", type=int, default=4, help="seeds 0..N-1 (default %(default)s)")
    ap.add_argument("--duration", type=float, default=60.0, help="s per run (default %(default)s)")
    ap.add_argument("--cases", nargs="+", default=["ideal", "realistic", "uncompensated"])
    ap.add_argument("--roads", nargs="+", default=list(ROADS))
    a = ap.parse_args(argv)
    try:
        if not 1 <= a.seeds <= limits.SEEDS:
            raise ParameterError("--seeds", a.seeds, f"an integer in [1, {limits.SEEDS}]")
        lo, hi = limits.TIME_DURATION_S
        if not lo <= a.duration <= hi:
            raise ParameterError("--duration", a.duration, f"a duration in [{lo:g}, {hi:g}] s (ride_opt.limits)")
        for c in a.cases:
            if c not in SENSOR_ERROR_CASES:
                raise ParameterError("--cases", c, "one of " + ", ".join(SENSOR_ERROR_CASES))
        for r in a.roads:
            if r not in ROADS:
                raise ParameterError("--roads", r, "one of " + ", ".join(ROADS))
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(a.out)
    rows = run_study(out, list(range(a.seeds)), a.duration, tuple(a.cases), tuple(a.roads))
    entries = summarise(rows)
    summary = {"parameters": {"seeds": list(range(a.seeds)), "duration_s": a.duration, "cases": a.cases,
                              "roads": {r: ROADS[r] for r in a.roads}, "controller": "preview_mpc N = 50",
                              "lookahead_m": 10.0,
                              "case_settings": {c: sensor_error_case(c).to_dict() for c in a.cases}},
               "entries": [e.__dict__ for e in entries],
               "cpu_s_total": float(sum(r["cpu_s"] for r in rows))}
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(format_table(entries))
    failed = sum(e.failures for e in entries)
    if failed:
        print(f"sensor-error study: {failed} MPC failure / safe-law steps (see runs.jsonl)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
