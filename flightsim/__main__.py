"""Entry point for ``python -m flightsim``."""

import sys

try:
    from flightsim.cli import main
except KeyboardInterrupt:  # Ctrl-C while the imports load: nothing has started yet
    print("interrupted by SIGINT", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
