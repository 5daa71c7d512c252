"""Benchmark: model build, modal analysis and state-space evaluation (issue 2 item 9).

Targets: model build + modal analysis < 10 ms after import; state-space matrices for a
new parameter vector < 1 ms.  Prints medians of repeated runs.
"""

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_line, median_time  # noqa: E402

t0 = time.perf_counter()
from ride_opt.analysis.modal import modal_analysis  # noqa: E402
from ride_opt.models import truck as truck_mod  # noqa: E402
from ride_opt.params import load_truck  # noqa: E402

t_import = time.perf_counter() - t0


def main():
    print(machine_line())
    params = load_truck()
    t0 = time.perf_counter()
    fns = truck_mod.model_functions()
    t_symbolic = time.perf_counter() - t0
    p0 = truck_mod.parameter_vector(params)
    rng = np.random.default_rng(0)

    def new_p():
        return p0 * (1 + 0.01 * rng.standard_normal(p0.size))

    t_ss = median_time(lambda: fns.state_space(new_p()), repeat=200)
    t_model_modal = median_time(lambda: modal_analysis(truck_mod.TruckModel(params)), repeat=50)
    t_modal_nomatch = median_time(lambda: modal_analysis(truck_mod.TruckModel(params), match=False), repeat=50)
    t_load = median_time(lambda: load_truck(), repeat=50)
    print(f"import ride_opt model modules            {t_import * 1e3:8.1f} ms (once)")
    print(f"symbolic build of the CasADi Functions  {t_symbolic * 1e3:8.1f} ms (once per process, cached)")
    print(f"load + validate a truck TOML            {t_load * 1e3:8.2f} ms")
    print(f"state-space A,B,C,D for a new p         {t_ss * 1e3:8.3f} ms   (target < 1 ms)")
    print(f"model build + modal analysis            {t_model_modal * 1e3:8.2f} ms   (target < 10 ms after import)")
    print(f"  of which without Table 4.1 matching   {t_modal_nomatch * 1e3:8.2f} ms")


if __name__ == "__main__":
    main()
