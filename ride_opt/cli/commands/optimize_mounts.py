"""``ride-opt optimize-mounts``: cab mount location by IPOPT with exact gradients (thesis §4.4)."""

import time

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, add_road_argument, command_parser, print_json, problem_file
from ride_opt.cli.commands._duty import add_duty_cycle_arguments, check_duty_conflicts, run_duty

#: flags that describe the problem; a --problem file sets them all
PROBLEM_FLAGS = {"cab": "rear", "road": "smooth_highway", "speed_mph": None, "truck": None, "grid": 0, "starts": None}


def register(subparsers):
    p = command_parser(
        subparsers, "optimize-mounts",
        "optimise the cab mount positions (thesis §4.4, Fig. 4.19-4.26)",
        ["ride-opt optimize-mounts --cab rear --grid 21 --plots out/ --json",
         "ride-opt optimize-mounts --problem rear_cab_mounts",
         "ride-opt optimize-mounts --duty-cycle fleet --plots out/"],
        description="Optimise the front and rear cab mount positions along the tractor frame with IPOPT "
                    "(exact adjoint gradients of the frequency-domain total weighted RMS, eq. 3.18), from "
                    "several starts; rear cab: rear rates by eq. 4.4-4.5; fully suspended cab: eq. 4.6-4.7. "
                    "Positions are m from the tractor frame CG, positive ahead of it.")
    p.add_argument("--cab", choices=["rear", "full"], default="rear", help="rear-suspended or fully suspended cab")
    add_road_argument(p, help_extra="; objective road")
    p.add_argument("--speed-mph", type=float, default=None,
                   help="speed, mph (default: the road's thesis speed, 40 on gravel, otherwise 60)")
    p.add_argument("--truck", default=None, metavar="NAME|FILE",
                   help="truck: a name in problems/trucks or a .toml file (default: baseline_rear_cab for --cab "
                        "rear, full_cab for --cab full)")
    p.add_argument("--problem", default=None, metavar="NAME|FILE",
                   help="design problem, a name in problems/design ('ride-opt list problems') or a .toml file; it "
                        "sets the cab, road, truck, grid and starts, so it cannot be combined with those flags")
    p.add_argument("--grid", type=int, default=0, metavar="N",
                   help=f"also map the objective on an N x N grid, 2 to {limits.GRID} (default 0: no map)")
    p.add_argument("--starts", type=int, default=None, metavar="K",
                   help=f"IPOPT starts per feasible branch, 1 to {limits.STARTS} (default 5; 2 with --duty-cycle, "
                        "which solves over every case)")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the map and 1/3-octave PNGs to DIR")
    add_duty_cycle_arguments(p)
    p.add_argument("--codesign", action="store_true",
                   help="with --duty-cycle: also the rear cab damper and the seat damper (rear cab; every case's RMS "
                        "seat stroke kept at or below its baseline's, as the co-design of ride_opt.design.codesign)")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="with --duty-cycle: processes evaluating the cases (default 1: this process)")
    add_json_argument(p)
    p.set_defaults(func=run)


def validate(args):
    """Check every flag before any work (conflicts with --problem included)."""
    checks.output_dir("--plots", args.plots)
    checks.workers("--workers", args.workers)
    if args.codesign and not args.duty_cycle:
        raise checks.ParameterError("--codesign", True, "--codesign with --duty-cycle")
    if args.codesign and args.cab != "rear":
        raise checks.ParameterError("--cab", args.cab, "'rear' with --codesign (the co-design is of the rear cab)")
    if args.duty_cycle:
        check_duty_conflicts(args, {"problem": None, "road": "smooth_highway", "speed_mph": None, "grid": 0})
        checks.input_path("--truck", args.truck)
        if args.starts is not None:
            checks.integer("--starts", args.starts, 1, limits.STARTS)
        return
    if args.problem:
        for key, default in PROBLEM_FLAGS.items():
            if getattr(args, key) != default:
                raise checks.ParameterError("--" + key.replace("_", "-"), getattr(args, key),
                                            "no value with --problem (the problem file sets the cab, road, speed, "
                                            "truck, grid and starts)")
        checks.input_path("--problem", args.problem)
        return
    checks.input_path("--truck", args.truck)
    if args.grid != 0:
        checks.integer("--grid", args.grid, 2, limits.GRID)
    if args.starts is not None:
        checks.integer("--starts", args.starts, 1, limits.STARTS)
    if args.speed_mph is not None:
        checks.speed_mph("--speed-mph", args.speed_mph)
    checks.road_for_speed("--road", args.road, args.speed_mph)


def run(args):
    validate(args)
    if args.duty_cycle:
        return run_duty(args, "codesign" if args.codesign else "mounts", args.cab,
                        "baseline_rear_cab" if args.cab == "rear" else "full_cab", args.starts or 2)
    from ride_opt.cli.commands._common import progress_for
    from ride_opt.study.costs import mount_cost

    progress, finish = progress_for(args, "optimize-mounts", min_s=3.0)
    t0 = time.perf_counter()
    with progress.ticker(f"optimize-mounts: {args.cab} cab", mount_cost(args.cab, args.starts or 5, args.grid or None)):
        study = _study(args)
    finish(f"{study.cab} cab, IPOPT {study.optimisation.status}")
    return _report(args, study, t0)


def _study(args):
    from ride_opt.design.mounts import optimize_mounts

    if args.problem:
        from ride_opt.design.problem import load_design_problem, run_design_problem

        prob = load_design_problem(problem_file("design", args.problem))
        if prob.study == "duty_cycle":
            raise checks.ParameterError("--problem", args.problem, "a mounts problem (study = 'mounts'); this one is a "
                                        f"duty cycle: use --duty-cycle {args.problem}")
        if prob.study != "mounts":
            raise checks.ParameterError("--problem", args.problem, f"a mounts problem (study = 'mounts'); this one "
                                        f"has study = {prob.study!r}: use 'ride-opt optimize-damping' or frame-study")
        study = run_design_problem(prob)
    else:
        from ride_opt.params import load_truck
        from ride_opt.units import mph

        truck = load_truck(args.truck) if args.truck else None
        speed = None if args.speed_mph is None else mph(args.speed_mph)
        study = optimize_mounts(args.cab, truck, args.road, speed_m_s=speed, grid=args.grid or None,
                                n_starts=args.starts or 5)
    return study


def _report(args, study, t0):
    plots = []
    if args.plots:
        import os

        from ride_opt.design import plots as dp

        if study.grid is not None:
            plots.append(dp.plot_mount_map(study, os.path.join(args.plots, f"mount_map_{study.cab}_cab.png")))
        plots.append(dp.plot_mount_before_after(study, os.path.join(args.plots, f"third_octave_{study.cab}_cab_mounts.png"),
                                                labels=("nominal mounts", "optimal mounts")))
    keys = ("front_mount_m", "rear_mount_m", "total_g", "longitudinal_g")
    out = {"baseline": {k: study.baseline[k] for k in keys}, "optimum": {k: study.optimum[k] for k in keys},
           "change_pct": {k: study.change_pct[k] for k in ("total", "longitudinal")},
           "change_sign": "change % = 100 (optimum - baseline) / baseline, negative = better",
           "optimisation_status": study.optimisation.status, "converged_starts": study.optimisation.n_converged,
           "starts_run": len(study.optimisation.starts),
           "beaming_nodes_m": study.beaming_nodes_m, "wall_s": time.perf_counter() - t0}
    if args.json:
        full = study.to_dict()
        out.update({"cab": study.cab, "position_convention": full["position_convention"],
                    "details": {k: full[k] for k in ("baseline", "optimum", "change_pct", "band_energy",
                                                     "parameters") if k in full},
                    "starts": full["optimisation"]["starts"], "grid_check": full.get("grid_check"), "plots": plots})
        print_json(out)
        return 0
    b, o = study.baseline, study.optimum
    cab = "rear-suspended" if study.cab == "rear" else "fully suspended"
    print(f"Cab mount optimisation, {cab} cab, {study.parameters['road']['name']} "
          f"({study.parameters['speed_m_s']:.2f} m/s); positions m from the tractor CG, + ahead")
    print("  beaming nodes: " + ", ".join(f"{x:+.3f}" for x in study.beaming_nodes_m))
    for name, d in (("baseline", b), ("optimum", o)):
        print(f"  {name:8s} front {d['front_mount_m']:+.3f}  rear {d['rear_mount_m']:+.3f}  total {d['total_g']:.4f} g  "
              f"vertical {d['vertical_g']:.4f} g  longitudinal {d['longitudinal_g']:.4f} g")
    print(f"  change % vs baseline (negative = better): total {study.change_pct['total']:+.1f} %, "
          f"longitudinal {study.change_pct['longitudinal']:+.1f} %  (IPOPT {study.optimisation.status_text()}, "
          f"{out['wall_s']:.1f} s)")
    if not study.optimisation.converged:
        print("  NOT AN OPTIMUM: no IPOPT start converged; the point shown is the best failed start")
    if study.grid is not None:
        g = study.grid.best
        print(f"  best grid point ({study.grid.x.size}x{study.grid.y.size}): front {g['z'][0]:+.3f} rear {g['z'][1]:+.3f} "
              f"total {g['total_g']:.4f} g")
    for pth in plots:
        print(f"  wrote {pth}")
    return 0
