"""Sub-commands of the ``ride-opt`` CLI, one module each (see :mod:`ride_opt.cli`)."""
