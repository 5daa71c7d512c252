"""``ride-opt optimize-damping``: front/rear cab damping of the fully suspended cab (thesis §4.3)."""

import contextlib

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import (
    add_json_argument,
    add_road_argument,
    add_seeds_argument,
    add_truck_argument,
    add_workers_argument,
    command_parser,
    print_json,
    progress_for,
)
from ride_opt.cli.commands._duty import add_duty_cycle_arguments, check_duty_conflicts, run_duty

GRID_FLAGS = ("road", "speed_mph", "truck", "method", "grid", "seeds", "duration")


def register(subparsers):
    p = command_parser(
        subparsers, "optimize-damping",
        "map and optimise the cab dampers of the fully suspended cab (thesis §4.3, Fig. 4.15/4.16)",
        ["ride-opt optimize-damping --road smooth_highway --grid 9 --plots out/",
         "ride-opt optimize-damping --road gravel --grid 3 --seeds 0 1 --duration 20 --workers 2 --json",
         "ride-opt optimize-damping --problem cab_damping_smooth",
         "ride-opt optimize-damping --duty-cycle fleet --json"],
        description="Map the total weighted RMS seat acceleration over the front and rear cab dampers. "
                    "Frequency method (default on every road but gravel): linear model, exact, with the IPOPT "
                    "optimum. Time method (default on gravel): simulation with the nonlinear seat (bump stops) "
                    "on fixed seeds, optimum from the grid refined by a local quadratic fit.")
    add_road_argument(p, help_extra="; ignored with --problem")
    p.add_argument("--speed-mph", type=float, default=None,
                   help="speed, mph (default: the road's thesis speed, 40 on gravel, otherwise 60)")
    add_truck_argument(p, default="full_cab")
    p.add_argument("--problem", default=None, metavar="NAME|FILE",
                   help="design problem, a name in problems/design ('ride-opt list problems') or a .toml file; "
                        "it sets the road, truck and map, so it cannot be combined with those flags")
    p.add_argument("--method", choices=["frequency", "time"], default=None,
                   help="default: time on gravel, frequency on the other roads")
    p.add_argument("--grid", type=int, default=None, metavar="N",
                   help=f"N x N map, 2 to {limits.GRID} (default 21 frequency, 9 time)")
    add_seeds_argument(p, what="road seeds of the time method")
    p.add_argument("--duration", type=float, default=60.0,
                   help=f"run length of the time method, s, above 5 up to {limits.TIME_DURATION_S[1]:g} "
                        "(default %(default)s)")
    add_workers_argument(p, what="time-method grid")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the damping map PNG to DIR")
    add_duty_cycle_arguments(p)
    add_json_argument(p)
    p.set_defaults(func=run)


def _given(args, parser_defaults):
    return [f for f in GRID_FLAGS if getattr(args, f) != parser_defaults[f]]


DEFAULTS = {"road": "smooth_highway", "speed_mph": None, "truck": "full_cab", "method": None, "grid": None,
            "seeds": [0, 1, 2], "duration": 60.0}


def validate(args):
    """Check every flag before any work; returns the settings of the map."""
    checks.workers("--workers", args.workers)
    checks.output_dir("--plots", args.plots)
    if args.duty_cycle:
        check_duty_conflicts(args, {"problem": None, **{k: DEFAULTS[k] for k in GRID_FLAGS if k != "truck"}})
        checks.input_path("--truck", args.truck)
        return None
    if args.problem:
        given = _given(args, DEFAULTS)
        if given:
            flag = "--" + given[0].replace("_", "-")
            raise checks.ParameterError(flag, getattr(args, given[0]), "no value with --problem (the problem file "
                                        "sets the road, speed, truck, method, grid, seeds and duration)")
        checks.input_path("--problem", args.problem)
        return None
    checks.input_path("--truck", args.truck)
    method = args.method or ("time" if args.road == "gravel" else "frequency")
    n = args.grid if args.grid is not None else (9 if method == "time" else 21)
    checks.integer("--grid", n, 2, limits.GRID)
    if args.speed_mph is not None:
        checks.speed_mph("--speed-mph", args.speed_mph)
    checks.road_for_speed("--road", args.road, args.speed_mph, args.duration if method == "time" else None,
                          args.truck)
    if method == "time":
        checks.seeds("--seeds", args.seeds)
        checks.number("--duration", args.duration, 5.0, limits.TIME_DURATION_S[1], "s", lo_open=True)
        total = n * n * len(args.seeds) * args.duration
        if total > limits.DAMPING_SIMULATED_S:
            raise checks.ParameterError("--grid", n, f"a map of at most {limits.DAMPING_SIMULATED_S:g} s of simulated "
                                        f"time: {n}x{n} points x {len(args.seeds)} seeds x {args.duration:g} s = "
                                        f"{total:.3g} s (about {total / 120 * 0.5 / 60:.0f} min of one core)")
    return {"method": method, "n": n}


def run(args):
    settings = validate(args)
    if args.duty_cycle:
        return run_duty(args, "damping", "full", "full_cab", 2)
    from ride_opt.design.damping import damping_study
    from ride_opt.params import load_truck

    progress, finish = progress_for(args, "optimize-damping")
    if args.problem:
        from ride_opt.cli.commands._common import problem_file
        from ride_opt.design.problem import load_design_problem, run_design_problem

        prob = load_design_problem(problem_file("design", args.problem))
        if prob.study == "duty_cycle":
            raise checks.ParameterError("--problem", args.problem, "a damping problem (study = 'damping'); this one "
                                        f"is a duty cycle: use --duty-cycle {args.problem}")
        if prob.study != "damping":
            raise checks.ParameterError("--problem", args.problem, f"a damping problem (study = 'damping'); this one "
                                        f"has study = {prob.study!r}: use 'ride-opt optimize-mounts' or frame-study")
        study = run_design_problem(prob, workers=args.workers, progress=progress)
    else:
        from ride_opt.study.costs import DAMPING_CELL_S, DAMPING_MAP_S
        from ride_opt.units import mph

        speed = None if args.speed_mph is None else mph(args.speed_mph)
        # the time-domain map reports per grid point; the frequency-domain one is one piece of work
        ticker = progress.ticker(f"optimize-damping: {settings['n']}x{settings['n']} frequency-domain map",
                                 DAMPING_MAP_S + settings["n"] ** 2 * DAMPING_CELL_S) \
            if settings["method"] == "frequency" else contextlib.nullcontext()
        with ticker:
            study = damping_study(load_truck(args.truck), args.road, settings["method"], settings["n"],
                                  seeds=tuple(args.seeds), duration_s=args.duration, speed_m_s=speed,
                                  workers=args.workers, progress=progress)
    finish(f"{study.grid.x.size}x{study.grid.y.size} map, {study.method} domain, {study.wall_s:.1f} s")
    plots = []
    if args.plots:
        import os

        from ride_opt.design.plots import plot_damping_map

        plots.append(plot_damping_map(study, os.path.join(args.plots, f"damping_map_{study.road}.png")))
    if args.json:
        out = study.to_dict()
        out["plots"] = plots
        print_json(out)
        return 0
    o, nom = study.optimum, study.nominal
    print(f"Cab damping, fully suspended cab, {study.road} ({study.method} domain, {study.grid.x.size}x{study.grid.y.size}); "
          "c_cf, c_cr in N s/m, total weighted RMS in g")
    print(f"  nominal  c_cf {nom['c_cf']:.0f}  c_cr {nom['c_cr']:.0f}  total {nom['total_g']:.4f} g")
    label = "optimum " if o.get("is_optimum", True) else "best pt "
    print(f"  {label} c_cf {o['c_cf']:.0f}  c_cr {o['c_cr']:.0f}  total {o['total_g']:.4f} g  ({o['source']}; "
          f"{o.get('status')}, change vs nominal {o.get('change_vs_nominal_pct', float('nan')):+.1f} %, negative = better"
          + (f"; IPOPT {o['ipopt_status']}" if o.get("ipopt_status") else "") + ")")
    if not o.get("is_optimum", True):
        print(f"  NOT AN OPTIMUM: {o.get('status')}")
    print(f"  thesis optimum (gravel): c_cf 13500, c_cr 10800 N s/m;  {study.wall_s:.1f} s")
    for pth in plots:
        print(f"  wrote {pth}")
    return 0
