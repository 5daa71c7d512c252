"""Timing of reading a measured road file: parse, Welch PSD, ISO 8608 class (prints figures; not a test).

Median of repeats, CPU seconds beside wall seconds, the machine and its load printed.
Run: python benchmarks/bench_road_files.py
"""

import os
import statistics
import time

from _machine import machine_line

from ride_opt.excitation import road_files
from ride_opt.excitation.road_files import read_road_file, shipped_road_files


def _median(fn, repeat=7):
    fn()   # warm-up: imports (scipy.signal, scipy.interpolate)
    wall, cpu = [], []
    for _ in range(repeat):
        road_files._CACHE.clear()   # every repeat reads and classifies the file again
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def main():
    print(machine_line())
    print(f"load average {os.getloadavg()[0]:.1f}")
    for name, path in shipped_road_files().items():
        road = read_road_file(path)
        w, c = _median(lambda p=path: read_road_file(p))
        print(f"{name:15s} {road.file_format:9s} {road.distance_m.size:6d} samples: read + PSD + class "
              f"{1e3 * w:7.1f} ms wall, {1e3 * c:7.1f} ms CPU (median of 7)")


if __name__ == "__main__":
    main()
