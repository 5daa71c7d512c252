"""Units and physical constants used across ride_opt (one definition each)."""

G = 9.80665
"""Standard gravity, m/s² (the thesis gives ride results in g)."""

MPH = 0.44704
"""One mile per hour in m/s (exact, 1609.344 m / 3600 s)."""


def mph(speed_mph: float) -> float:
    """Convert a speed in mph to m/s."""
    return float(speed_mph) * MPH
