"""``ride-opt validate-bump``: the half-sine bump traverse of §3.4.2 with the stiffened model of Table G.1."""

import os

from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_json, truck_from_args
from ride_opt.analysis.validation_bump import bump_reference, bump_run
from ride_opt.units import mph


def register(subparsers):
    p = command_parser(subparsers, "validate-bump", "1 cm x 50 cm bump at 60 mph, stiffened model (Table G.1)",
                       "ride-opt validate-bump --plots figs")
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--speed-mph", type=float, default=60.0, help="speed, mph (default %(default)s)")
    p.add_argument("--no-stiffen", action="store_true", help="use the nominal model instead of Table G.1")
    p.add_argument("--plots", metavar="DIR", help="write the response figure (Fig. 3.4/3.5 style) into DIR")
    p.set_defaults(func=run)


def run(args):
    sim = bump_run(truck_from_args(args), speed_m_s=mph(args.speed_mph), stiffen=not args.no_stiffen)
    peak = {k: float(abs(v).max()) for k, v in sim.outputs.items()}
    out = {"peak": peak, "parameters": sim.parameters, "wall_s": sim.wall_s}
    if args.plots:
        from ride_opt.plotting.figures import bump_figure

        ref = bump_reference(truck_from_args(args), speed_m_s=mph(args.speed_mph), stiffen=not args.no_stiffen)
        out["reference_peak"] = ref.peaks()
        os.makedirs(args.plots, exist_ok=True)
        model = "stiffened model, Table G.1" if not args.no_stiffen else "nominal model"
        out["figure"] = bump_figure(os.path.join(args.plots, "bump_validation.png"), sim, reference=ref,
                                    title=f"Half-sine bump, 1 cm x 50 cm at {args.speed_mph:g} mph ({model})")
    if args.json:
        print_json(out)
        return 0
    print(f"bump traverse at {args.speed_mph:g} mph ({sim.parameters['truck']}), peaks:")
    for k, v in peak.items():
        print(f"  {k:22s} {v:.4g}")
    if args.plots:
        print(f"figure: {out['figure']}")
    return 0
