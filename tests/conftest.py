"""Artefacts shared by the test modules, built once per session.

Only immutable objects are shared: :class:`ride_opt.params.TruckParams` is a frozen
dataclass (a test that wants another truck makes one with ``.replace``), so a test
cannot change what the next one sees.
"""

import pytest

from ride_opt.params import load_truck


@pytest.fixture(scope="session")
def truck():
    """The baseline rear-cab truck (``problems/trucks/baseline_rear_cab.toml``), loaded and checked once."""
    return load_truck("baseline_rear_cab")


@pytest.fixture(scope="session")
def full_truck():
    """The full-cab truck (``problems/trucks/full_cab.toml``), loaded and checked once."""
    return load_truck("full_cab")
