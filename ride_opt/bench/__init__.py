"""Benchmarks of the seat controllers and the MPC (thesis §5.9, Table 5.4).

Modules
-------
:mod:`ride_opt.bench.controller_timing`
    Per-step controller time in the 1-d.o.f. loop and the wall time of a 120 s full-truck
    closed loop for every controller of the registry (``ride-opt bench controllers``).
:mod:`ride_opt.bench.horizon`
    The MPC horizon sweep (``ride-opt mpc-bench --problem horizon_sweep``).
:mod:`ride_opt.bench.optimality`
    Global-optimality check of the IPOPT MPC solutions (``ride-opt mpc-bench --optimality``).
:mod:`ride_opt.bench.accounting`
    Solver-status accounting shared by every MPC table.
"""
