"""``ride-opt calibrate``: fit tyre, fifth-wheel and frame parameters to Table 4.1 and Table 3.5."""

from ride_opt.cli.commands._common import add_json_argument, add_truck_argument, command_parser, print_json


def register(subparsers):
    p = command_parser(subparsers, "calibrate",
                       "fit the parameters the thesis does not give to Table 4.1 and Table 3.5",
                       ["cp problems/trucks/baseline_rear_cab.toml my_truck.toml", "ride-opt calibrate --truck my_truck.toml --write"])
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--write", action="store_true",
                   help="write the fitted values into the truck file (comments kept); only a file of yours given "
                        "by its path (--truck my_truck.toml): a shipped truck (a name, or a file of problems/trucks) "
                        "is refused, copy it first")
    p.add_argument("--targets", default=None, metavar="FILE",
                   help="targets file (.toml or a name in problems/targets) with the modes and static loads to fit "
                        "(default: thesis_baseline = Table 4.1 and Table 3.5)")
    p.set_defaults(func=run)


def run(args):
    from ride_opt.cli import checks
    from ride_opt.cli.checks import input_path
    from ride_opt.params import PARAMETER_INFO, load_truck, truck_file

    input_path("--truck", args.truck)
    load_truck(args.truck)  # validate before the fit
    if args.write:
        from ride_opt.analysis.calibration import user_truck_file

        checks.output_file("--write", user_truck_file(args.truck, "--truck"))
    if args.targets is not None:
        input_path("--targets", args.targets)
    from ride_opt.analysis.calibration import calibrate, write_calibration
    from ride_opt.cli.commands._common import progress_for
    from ride_opt.study.costs import CALIBRATE_S

    progress, finish = progress_for(args, "calibrate", min_s=3.0)
    with progress.ticker(f"calibrate: least-squares fit of {args.truck}", CALIBRATE_S):
        result = calibrate(args.truck, targets=args.targets)
    finish(f"{result.status}, cost {result.cost:.3g} %²")
    if args.write:
        write_calibration(result, truck_file(args.truck))
    if args.json:
        print_json(result.to_dict())
        return 0
    print(f"calibration of {args.truck}: {result.status} (least-squares cost {result.cost:.3g} %², residuals in % of the thesis values; {result.wall_s:.2f} s)")
    at = result.at_bounds()
    print(f"{'parameter':10s} {'unit':7s} {'start':>12s} {'fitted':>12s} {'bounds':>24s}  note")
    for k, v in result.values.items():
        lo, hi = result.bounds[k]
        unit = PARAMETER_INFO[k][1] if k in PARAMETER_INFO else ""
        note = (f"at its {at[k]} bound" if k in at else "") + (f" = {result.ties[k]}" if k in (result.ties or {}) else "")
        print(f"{k:10s} {unit:7s} {result.start[k]:12.4g} {v:12.4g} {f'[{lo:.3g}, {hi:.3g}]':>24s}  {note}")
    print(f"{len(at)} of {len(result.values)} values at a bound" + (f": {', '.join(at)}" if at else ""))
    print("\nresiduals, modes:")
    for r in result.modes:
        print(f"  mode {r['mode']:2d} {r['thesis_hz']:7.2f} Hz -> {r['frequency_hz']:7.2f} Hz ({r['diff_pct']:+.2f} %),"
              f" ζ {r['thesis_damping']:.3f} -> {r['damping_ratio']:.3f} ({r['damping_diff_pct']:+.1f} %)")
    print("residuals, static loads:")
    for r in result.static:
        print(f"  {r['location']:12s} {r['thesis_N']:9.1f} -> {r['value_N']:9.1f} N ({r['diff_pct']:+.3f} %)")
    if args.write:
        print(f"\nwritten to {truck_file(args.truck)}")
    return 0
