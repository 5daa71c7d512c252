"""Run-time infrastructure below every domain layer: the process-pool executors and the progress reporter.

:mod:`ride_opt.runtime.executors` (serial, local process pool with worker-loss retries, Dask) and
:mod:`ride_opt.runtime.progress` (one progress bar with ETA) are used by the design studies, the
benchmarks, the sweeps and the study alike.
"""
