"""Entry point for ``python -m flightsim``."""

import sys

from flightsim.cli import main

sys.exit(main())
