"""``ride-opt modes``: natural frequencies and damping ratios beside Table 4.1."""

from ride_opt.cli.commands._common import (
    add_json_argument,
    add_truck_argument,
    command_parser,
    print_json,
    truck_from_args,
)


def register(subparsers):
    p = command_parser(subparsers, "modes", "modal analysis of the 15-d.o.f. model against Table 4.1",
                       ["ride-opt modes --truck baseline_rear_cab", "ride-opt modes --truck full_cab --json"])
    add_truck_argument(p)
    add_json_argument(p)
    p.add_argument("--targets", default=None, metavar="FILE",
                   help="targets file (.toml or a name in problems/targets) to match and compare the modes with "
                        "(default: thesis_baseline = Table 4.1)")
    p.add_argument("--shapes", action="store_true", help="include mode shapes (Table A.7 style) in --json")
    p.add_argument("--seat-reading", choices=["table_4_1", "table_a_6"], default="table_4_1",
                   help="thesis value of the seat mode to compare with: Table 4.1 (0.77 Hz) or A.6 (0.98 Hz)")
    p.set_defaults(func=run)


def run(args):
    truck = truck_from_args(args)
    from ride_opt.analysis.modal import modal_analysis

    result = modal_analysis(truck, match=args.targets or True)
    rows = result.comparison(args.seat_reading)
    readings = thesis_readings(truck)
    if args.json:
        out = result.to_dict(shapes=args.shapes)
        out["thesis_comparison"] = rows
        out["readings"] = readings
        print_json(out)
        return 0
    print(f"Modes of {truck.name} (thesis Table 4.1; seat reading {args.seat_reading}); "
          "f natural frequency, Hz; ζ damping ratio")
    print(f"{'#':>2} {'thesis Hz':>9} {'ours Hz':>8} {'diff %':>7} {'thesis ζ':>8} {'ours ζ':>7} {'diff %':>7}  dominant  description")
    for r in rows:
        print(f"{r['mode']:2d} {r['thesis_hz']:9.2f} {r['frequency_hz']:8.2f} {r['diff_pct']:7.2f} "
              f"{r['thesis_damping']:8.3f} {r['damping_ratio']:7.3f} {r['damping_diff_pct']:7.1f}  "
              f"{r['dominant_dof']:8s}  {r['description']}")
    print("\nWhere the thesis contradicts itself:")
    for r in readings:
        print(f"  {r['what']}: {r['alternative']} -> {r['alternative_result']}; default: {r['default']}")
    return 0


def thesis_readings(truck):
    """The two self-contradictions of the thesis' modal table, with both readings evaluated."""
    from ride_opt.analysis.modal import modal_analysis

    out = []
    if truck.k_cf > 1e6:  # rear-suspended cab: stiff front hinge
        alt = modal_analysis(truck.replace(c_cf=227000.0))
        mode2 = alt.matched()[1]
        out.append({"what": "mode 2 (cab pitch about rear mount), Table 4.1 ζ = 0.008",
                    "default": f"c_cf = {truck.c_cf:g} N s/m gives ζ = {modal_analysis(truck).matched()[1].damping_ratio:.4f}",
                    "alternative": "printed c_cf = 227000 N s/m",
                    "alternative_result": f"mode at {mode2.frequency_hz:.2f} Hz with ζ = {mode2.damping_ratio:.3f}"})
    k_alt = truck.k_s * (0.98 / 0.77) ** 2
    seat = modal_analysis(truck.replace(k_s=k_alt)).matched()[11]
    out.append({"what": "seat mode: Table 4.1/A.7 0.77 Hz vs Table A.6 0.98 Hz",
                "default": f"k_s = {truck.k_s:g} N/m (Table A.4) gives {modal_analysis(truck).matched()[11].frequency_hz:.3f} Hz",
                "alternative": f"k_s = {k_alt:.0f} N/m (what 0.98 Hz would need)",
                "alternative_result": f"{seat.frequency_hz:.3f} Hz, ζ {seat.damping_ratio:.3f}"})
    return out
