"""``ride-opt optimize-damping``: front/rear cab damping of the fully suspended cab (thesis §4.3)."""

from ride_opt.cli.commands._common import add_json_argument, command_parser, print_json
from ride_opt.params import load_truck
from ride_opt.errors import ParameterError


def register(subparsers):
    p = command_parser(
        subparsers, "optimize-damping",
        "map and optimise the cab dampers of the fully suspended cab (thesis §4.3, Fig. 4.15/4.16)",
        "ride-opt optimize-damping --road gravel --grid 9 --seeds 0 1 2 --plots out/ --json",
        description="Map the total weighted RMS seat acceleration over the front and rear cab dampers. "
                    "Smooth highway: frequency domain (linear, exact) with the IPOPT optimum; gravel: time "
                    "simulation with the nonlinear seat (bump stops) on fixed seeds, optimum from the grid "
                    "refined by a local quadratic fit.")
    p.add_argument("--road", choices=["smooth_highway", "gravel"], default="smooth_highway")
    p.add_argument("--truck", default="full_cab", metavar="FILE", help="truck file or name (default: %(default)s)")
    p.add_argument("--problem", default=None, metavar="FILE", help="design problem file (problems/design/*.toml)")
    p.add_argument("--method", choices=["frequency", "time"], default=None,
                   help="default: frequency on the smooth highway, time on gravel")
    p.add_argument("--grid", type=int, default=None, metavar="N", help="N x N map (default 21 frequency, 9 time)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="road seeds of the time method")
    p.add_argument("--duration", type=float, default=60.0, help="run length of the time method, s")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the damping map PNG to DIR")
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args):
    from ride_opt.design.damping import damping_study

    if args.problem:
        from ride_opt.design.problem import load_design_problem, run_design_problem

        prob = load_design_problem(args.problem)
        if prob.study != "damping":
            raise ParameterError(f"--problem {args.problem}: study", prob.study, "'damping'")
        study = run_design_problem(prob)
    else:
        method = args.method or ("time" if args.road == "gravel" else "frequency")
        n = args.grid if args.grid is not None else (9 if method == "time" else 21)
        if n < 2:
            raise ParameterError("--grid", n, "an integer >= 2")
        if not args.duration > 5:  # also NaN
            raise ParameterError("--duration", args.duration, "more than 5 s")
        study = damping_study(load_truck(args.truck), args.road, method, n, seeds=tuple(args.seeds),
                              duration_s=args.duration)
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
    print(f"Cab damping, fully suspended cab, {study.road} ({study.method} domain, {study.grid.x.size}x{study.grid.y.size})")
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
