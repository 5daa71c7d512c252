"""``ride-opt validate-bump``: the half-sine bump traverse of §3.4.2 with the stiffened model of Table G.1."""

import os

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import (
    add_json_argument,
    add_truck_argument,
    command_parser,
    print_json,
    truck_from_args,
)

#: units of the recorded outputs (ride_opt.analysis.simulate.RECORDED)
UNITS = {"seat_accel": "m/s²", "seat_fore_aft_accel": "m/s²", "seat_mount_accel": "m/s²", "seat_stroke": "m",
         "cab_front_stroke": "m", "cab_rear_stroke": "m", "seat_stroke_rate": "m/s"}
BUMP_HEIGHT_M, BUMP_LENGTH_M = 0.01, 0.5


def register(subparsers):
    p = command_parser(subparsers, "validate-bump", "1 cm x 50 cm bump at 60 mph, stiffened model (Table G.1)",
                       "ride-opt validate-bump --plots figs")
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--speed-mph", type=float, default=60.0,
                   help=f"speed, mph, {limits.SPEED_MPH[0]:g} to {limits.SPEED_MPH[1]:g} (default %(default)s)")
    p.add_argument("--no-stiffen", action="store_true", help="use the nominal model instead of Table G.1")
    p.add_argument("--plots", metavar="DIR", help="write the response figure (Fig. 3.4/3.5 style) into DIR")
    p.set_defaults(func=run)


def reference_values(truck, speed_mph, stiffen):
    """What the traverse is checked against (thesis §3.4.2, Table G.1, Table 3.5)."""
    from ride_opt.analysis import reference
    from ride_opt.analysis.validation_bump import TABLE_G_1, frame_beaming_hz, stiffened_model
    from ride_opt.units import mph

    model = stiffened_model(truck) if stiffen else truck
    v = mph(speed_mph)
    return {"bump": {"height_m": BUMP_HEIGHT_M, "length_m": BUMP_LENGTH_M,
                     "passing_frequency_hz": v / (2 * BUMP_LENGTH_M),  # half a wavelength 2 L
                     "note": "thesis §3.4.2: 26.8 Hz at 60 mph, above every rigid-body and wheel-hop mode (8-12 Hz)"},
            "model": "stiffened (Table G.1)" if stiffen else "nominal",
            "table_g_1": dict(TABLE_G_1) if stiffen else None,
            "frame_beaming_hz": frame_beaming_hz(model),
            "static_loads_N": {f"tyre_force_{k + 1}": x for k, x in enumerate(reference.TABLE_3_5_MATLAB[:5])},
            "static_loads_source": "Table 3.5 (Matlab column): the tyre forces' dynamic part is relative to these"}


def run(args):
    checks.input_path("--truck", args.truck)
    checks.speed_mph("--speed-mph", args.speed_mph)
    checks.output_dir("--plots", args.plots)
    truck = truck_from_args(args)
    from ride_opt.analysis.validation_bump import bump_reference, bump_run
    from ride_opt.cli.commands._common import progress_for
    from ride_opt.study.costs import BUMP_REFERENCE_S, BUMP_RUN_S
    from ride_opt.units import mph

    progress, finish = progress_for(args, "validate-bump", min_s=3.0)
    with progress.ticker("validate-bump: bump traverse" + (" and its reference" if args.plots else ""),
                         BUMP_RUN_S + (BUMP_REFERENCE_S if args.plots else 0.0)):
        sim = bump_run(truck, speed_m_s=mph(args.speed_mph), stiffen=not args.no_stiffen)
        peak = {k: float(abs(v).max()) for k, v in sim.outputs.items()}
        ref = reference_values(truck, args.speed_mph, not args.no_stiffen)
        out = {"peak": peak, "units": {k: UNITS.get(k, "N" if k.startswith("tyre_force") else "") for k in peak},
               "reference": ref, "parameters": sim.parameters, "wall_s": sim.wall_s}
        if args.plots:
            from ride_opt.plotting.figures import bump_figure

            reference_run = bump_reference(truck, speed_m_s=mph(args.speed_mph), stiffen=not args.no_stiffen)
            out["reference_peak"] = reference_run.peaks()
            os.makedirs(args.plots, exist_ok=True)
            model = "stiffened model, Table G.1" if not args.no_stiffen else "nominal model"
            out["figure"] = bump_figure(os.path.join(args.plots, "bump_validation.png"), sim, reference=reference_run,
                                        title=f"Half-sine bump, 1 cm x 50 cm at {args.speed_mph:g} mph ({model})")
    finish(f"{args.speed_mph:g} mph")
    if args.json:
        print_json(out)
        return 0
    b = ref["bump"]
    print(f"bump traverse at {args.speed_mph:g} mph ({sim.parameters['truck']}): {100 * b['height_m']:g} cm x "
          f"{100 * b['length_m']:g} cm half-sine, passing frequency {b['passing_frequency_hz']:.1f} Hz "
          "(thesis §3.4.2: 26.8 Hz at 60 mph)")
    fb = ref["frame_beaming_hz"]
    print(f"model: {ref['model']}; frame beaming tractor {fb['tractor']:.1f} Hz, trailer {fb['trailer']:.1f} Hz"
          + (" (Table G.1: beyond 100 Hz, rigid frames)" if not args.no_stiffen else ""))
    print(f"  {'output':20s} {'peak':>11s} {'unit':5s}  reference")
    for k, v in peak.items():
        unit = out["units"][k]
        note = ""
        if k in ref["static_loads_N"]:
            note = f"static axle load {ref['static_loads_N'][k]:.0f} N (Table 3.5), peak is {100 * v / ref['static_loads_N'][k]:.0f} % of it"
        elif k.endswith("stroke") and not args.no_stiffen:
            note = "~0 expected: Table G.1 mounts are rigid"
        print(f"  {k:20s} {v:11.4g} {unit:5s}  {note}".rstrip())
    if args.plots:
        print(f"figure: {out['figure']}")
    return 0
