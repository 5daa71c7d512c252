"""``ride-opt optimize-mounts``: cab mount location by IPOPT with exact gradients (thesis §4.4)."""

import time

from ride_opt.cli.commands._common import add_json_argument, command_parser, print_json
from ride_opt.params import load_truck
from ride_opt.excitation.psd import road_names


def register(subparsers):
    p = command_parser(
        subparsers, "optimize-mounts",
        "optimise the cab mount positions (thesis §4.4, Fig. 4.19-4.26)",
        "ride-opt optimize-mounts --cab rear --grid 41 --plots out/ --json",
        description="Optimise the front and rear cab mount positions along the tractor frame with IPOPT "
                    "(exact adjoint gradients of the frequency-domain total weighted RMS, eq. 3.18), from "
                    "several starts; rear cab: rear rates by eq. 4.4-4.5; full cab: eq. 4.6-4.7. Positions "
                    "are m from the tractor frame CG, positive ahead of it.")
    p.add_argument("--cab", choices=["rear", "full"], default="rear", help="rear-suspended or fully suspended cab")
    p.add_argument("--road", choices=list(road_names()), default="smooth_highway",
                   help="objective road at its thesis speed (default: %(default)s)")
    p.add_argument("--truck", default=None, metavar="FILE",
                   help="truck file or name (default: baseline_rear_cab for --cab rear, full_cab for --cab full)")
    p.add_argument("--problem", default=None, metavar="FILE", help="design problem file (problems/design/*.toml)")
    p.add_argument("--grid", type=int, default=0, metavar="N", help="also map the objective on an N x N grid")
    p.add_argument("--starts", type=int, default=5, metavar="K", help="IPOPT starts per feasible branch (default 5)")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the map and 1/3-octave PNGs to DIR")
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args):
    from ride_opt.design.mounts import optimize_mounts

    t0 = time.perf_counter()
    if args.problem:
        from ride_opt.design.problem import load_design_problem, run_design_problem

        prob = load_design_problem(args.problem)
        if prob.study != "mounts":
            raise ValueError(f"--problem {args.problem}: study = {prob.study!r}, expected 'mounts'")
        if args.grid:
            prob.settings["grid"] = args.grid
        study = run_design_problem(prob)
    else:
        if args.grid < 0 or args.grid == 1:
            raise ValueError(f"--grid = {args.grid} is invalid: expected 0 (no map) or an integer >= 2")
        if args.starts < 1:
            raise ValueError(f"--starts = {args.starts} is invalid: expected an integer >= 1")
        truck = load_truck(args.truck) if args.truck else None
        study = optimize_mounts(args.cab, truck, args.road, grid=args.grid or None, n_starts=args.starts)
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
           "improvement_pct": {k: study.improvement_pct[k] for k in ("total", "longitudinal")},
           "beaming_nodes_m": study.beaming_nodes_m, "wall_s": time.perf_counter() - t0}
    if args.json:
        full = study.to_dict()
        out.update({"cab": study.cab, "position_convention": full["position_convention"],
                    "details": {k: full[k] for k in ("baseline", "optimum", "improvement_pct", "band_energy",
                                                     "parameters") if k in full},
                    "starts": full["optimisation"]["starts"], "grid_check": full.get("grid_check"), "plots": plots})
        print_json(out)
        return 0
    b, o = study.baseline, study.optimum
    print(f"Cab mount optimisation, {study.cab}-suspended cab, {study.parameters['road']['name']} "
          f"({study.parameters['speed_m_s']:.2f} m/s); positions m from the tractor CG, + ahead")
    print("  beaming nodes: " + ", ".join(f"{x:+.3f}" for x in study.beaming_nodes_m))
    for name, d in (("baseline", b), ("optimum", o)):
        print(f"  {name:8s} front {d['front_mount_m']:+.3f}  rear {d['rear_mount_m']:+.3f}  total {d['total_g']:.4f} g  "
              f"vertical {d['vertical_g']:.4f} g  longitudinal {d['longitudinal_g']:.4f} g")
    print(f"  change: total {study.improvement_pct['total']:+.1f} %, longitudinal {study.improvement_pct['longitudinal']:+.1f} %"
          f"  ({len(study.optimisation.starts)} IPOPT starts, {out['wall_s']:.1f} s)")
    if study.grid is not None:
        g = study.grid.best
        print(f"  best grid point ({study.grid.x.size}x{study.grid.y.size}): front {g['z'][0]:+.3f} rear {g['z'][1]:+.3f} "
              f"total {g['total_g']:.4f} g")
    for pth in plots:
        print(f"  wrote {pth}")
    return 0
