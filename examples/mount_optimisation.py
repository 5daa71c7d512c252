"""Cab-mount optimisation (thesis §4.4.1): IPOPT with exact gradients through the 15-d.o.f. model.
===============================================================================================

``python examples/mount_optimisation.py [--quick] [--cab rear|full]``: the baseline and optimal mount
positions (m from the tractor CG, positive ahead), the total weighted RMS seat acceleration of each
(eq. 3.18, smooth highway at 60 mph, frequency domain) and the frame's beaming nodes.  ``--quick``
uses one IPOPT start instead of five.
"""

import argparse

from ride_opt.design.mounts import optimize_mounts
from ride_opt.params import load_truck


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one IPOPT start")
    ap.add_argument("--cab", default="rear", choices=("rear", "full"))
    args = ap.parse_args(argv)

    truck = load_truck("baseline_rear_cab" if args.cab == "rear" else "full_cab")
    study = optimize_mounts(args.cab, truck, n_starts=1 if args.quick else 5)
    b, o = study.baseline, study.optimum
    print(f"{args.cab} cab, beaming nodes {', '.join(f'{x:+.3f}' for x in study.beaming_nodes_m)} m")
    for label, r in (("baseline", b), ("optimum", o)):
        print(f"  {label:8s} front {r['front_mount_m']:+.3f} m  rear {r['rear_mount_m']:+.3f} m  "
              f"total {r['total_g']:.4f} g  longitudinal {r['longitudinal_g']:.4f} g")
    print(f"  change % vs baseline (negative = better): total {study.change_pct['total']:+.1f} %, "
          f"longitudinal {study.change_pct['longitudinal']:+.1f} %")
    return study


if __name__ == "__main__":
    main()
