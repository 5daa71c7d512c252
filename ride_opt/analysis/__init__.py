"""Response analyses of the truck model: modes, static loads, frequency- and time-domain ride, seat loop, calibration."""
