"""``python -m ride_opt.cli``: the ``ride-opt`` command line (the same as the console script)."""

import sys

from ride_opt.cli import main

sys.exit(main())
