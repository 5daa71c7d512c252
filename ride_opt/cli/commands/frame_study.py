"""``ride-opt frame-study``: ride against tractor frame beaming frequency (thesis §4.2, Fig. 4.13/4.14)."""

from ride_opt import limits
from ride_opt.cli import checks
from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_json

F_MAX_HZ = 100.0


def register(subparsers):
    p = command_parser(
        subparsers, "frame-study",
        "ride against tractor frame beaming frequency: stiffness, flange plates, Table C.1 channels (§4.2)",
        "ride-opt frame-study --fmin 6 --fmax 14 --n 17 --plots out/ --json",
        description="Vary the tractor frame bending stiffness so its beaming frequency spans fmin..fmax "
                    "(EI only; flange plates with their mass; standard C-channels of Table C.1) and report "
                    "the frequency-domain weighted RMS on the smooth highway (60 mph) and gravel (40 mph).")
    add_truck_argument(p)
    p.add_argument("--fmin", type=float, default=6.0, help="lowest frame frequency, Hz (default %(default)s)")
    p.add_argument("--fmax", type=float, default=14.0,
                   help=f"highest frame frequency, Hz, at most {F_MAX_HZ:g} (default %(default)s)")
    p.add_argument("--n", type=int, default=17,
                   help=f"frequencies between fmin and fmax, 2 to {limits.FRAME_FREQUENCIES} (default %(default)s)")
    p.add_argument("--plots", default=None, metavar="DIR", help="write the Fig. 4.14-style PNG to DIR")
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args):
    checks.input_path("--truck", args.truck)
    checks.number("--fmin", args.fmin, 0.0, F_MAX_HZ, "Hz", lo_open=True)
    checks.number("--fmax", args.fmax, args.fmin, F_MAX_HZ, "Hz (above --fmin)", lo_open=True)
    checks.integer("--n", args.n, 2, limits.FRAME_FREQUENCIES)
    checks.output_dir("--plots", args.plots)
    import numpy as np

    from ride_opt.cli.commands._common import progress_for
    from ride_opt.design.frame import frame_study
    from ride_opt.params import load_truck
    from ride_opt.study.costs import frame_study_cost

    progress, finish = progress_for(args, "frame-study", min_s=3.0)
    with progress.ticker(f"frame-study: {args.n} frequencies", frame_study_cost(args.n)):
        study = frame_study(load_truck(args.truck), np.linspace(args.fmin, args.fmax, args.n))
    finish(f"{len(study.rows)} frame variants")
    plots = []
    if args.plots:
        import os

        from ride_opt.design.plots import plot_frame_study

        for road in ("smooth_highway", "gravel"):
            plots.append(plot_frame_study(study, os.path.join(args.plots, f"frame_study_{road}.png"), road))
    if args.json:
        out = study.to_dict()
        out["plots"] = plots
        print_json(out)
        return 0
    print(f"Frame beaming study (nominal model beaming mode {study.f0_hz:.2f} Hz)")
    print(f"{'variant':10s} {'item':10s} {'f_frame':>7s} {'f_model':>7s} {'+mass kg':>8s} {'smooth %':>8s} {'gravel %':>8s}  (change % vs nominal, negative = better)")
    for r in study.rows:
        item = r.get("channel", f"{r['frame_frequency_hz']:.1f} Hz")
        print(f"{r['variant']:10s} {item:10s} {r['frame_frequency_hz']:7.2f} {r['model_beaming_hz']:7.2f} "
              f"{r['added_mass_kg']:8.0f} {r['ride']['smooth_highway']['change_pct']:8.1f} "
              f"{r['ride']['gravel']['change_pct']:8.1f}")
        if r["model_beaming_note"]:
            print(f"{'':21s}note: {r['model_beaming_note']}")
    for pth in plots:
        print(f"wrote {pth}")
    return 0
