"""``python -m ride_opt.cli``: the ``ride-opt`` command line."""

import sys

from ride_opt.cli import main

sys.exit(main())
