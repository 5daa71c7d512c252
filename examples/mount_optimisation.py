"""Cab-mount optimisation (thesis §4.4.1): IPOPT with exact gradients through the 15-d.o.f. model.
===============================================================================================

``python examples/mount_optimisation.py [--quick] [--cab rear|full]``: the baseline and optimal mount
positions (m from the tractor CG, positive ahead), the total weighted RMS seat acceleration of each
(eq. 3.18, smooth highway at 60 mph, frequency domain) and the frame's beaming nodes.  ``--quick``
uses one IPOPT start instead of five.
"""

import argparse

import ride_opt as ro


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=(__doc__ or "").partition("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one IPOPT start")
    ap.add_argument("--cab", default="rear", choices=("rear", "full"))
    args = ap.parse_args(argv)
    result = ro.optimize_mounts(args.cab, starts=1 if args.quick else 5)
    print(result)                      # the report of 'ride-opt optimize-mounts'
    o = result.optimum
    print(f"optimum: front {o['front_mount_m']:+.3f} m, rear {o['rear_mount_m']:+.3f} m; "
          f"total {result.change_pct['total']:+.1f} % vs baseline")
    return result


if __name__ == "__main__":
    main()
