"""Helpers shared by the CLI commands."""

import argparse
import json
import math

from ride_opt.params import DEFAULT_TRUCK, load_truck


def add_truck_argument(parser):
    parser.add_argument("--truck", default=DEFAULT_TRUCK, metavar="FILE",
                        help="truck problem file (.toml) or name in problems/trucks (default: %(default)s)")


def add_json_argument(parser):
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def truck_from_args(args):
    return load_truck(args.truck)


def command_parser(subparsers, name, help_text, example, description=None):
    """Create a sub-command parser whose help ends with an example."""
    return subparsers.add_parser(
        name, help=help_text, description=description or help_text,
        epilog=f"example:\n  {example}", formatter_class=argparse.RawDescriptionHelpFormatter)


def print_json(obj):
    """Print ``obj`` as indented strict JSON (numpy scalars and arrays converted, NaN/inf -> null)."""
    plain = json.loads(json.dumps(obj, default=_json_default))
    print(json.dumps(_finite_or_none(plain), indent=2, allow_nan=False))


def _finite_or_none(obj):
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite_or_none(v) for v in obj]
    return obj


def _json_default(obj):
    try:
        import numpy as np

        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    if hasattr(obj, "to_dict"):
        return obj.to_dict()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")
