"""The argument checks of the command line: those of :mod:`ride_opt.checks` (shared with :mod:`ride_opt.api`)."""

from ride_opt.checks import (ParameterError, duration, fields_as_flags, input_path, integer, number, output_dir,
                             output_file, seed, seeds, speed_mph, steps, workers)

__all__ = ["ParameterError", "duration", "fields_as_flags", "input_path", "integer", "number", "output_dir",
           "output_file", "seed", "seeds", "speed_mph", "steps", "workers"]
