"""``ride-opt static-loads``: static axle loads beside Table 3.5."""

from ride_opt.cli.commands._common import (
    add_json_argument,
    add_truck_argument,
    command_parser,
    print_json,
    truck_from_args,
)


def register(subparsers):
    p = command_parser(subparsers, "static-loads", "static axle and fifth-wheel loads (app. G) against Table 3.5",
                       "ride-opt static-loads --json")
    add_truck_argument(p)
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args):
    truck = truck_from_args(args)
    from ride_opt.analysis.static import static_loads

    result = static_loads(truck)
    if args.json:
        print_json(result.to_dict())
        return 0
    print(f"{'location':12s} {'Table 3.5 Matlab N':>18s} {'ours N':>10s} {'diff %':>7s}")
    for r in result.comparison():
        print(f"{r['location']:12s} {r['thesis_N']:18.1f} {r['value_N']:10.1f} {r['diff_pct']:7.3f}")
    return 0
