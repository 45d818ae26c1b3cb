"""Entry point for ``python -m flightsim``."""

import sys

try:
    from flightsim.cli import main
except KeyboardInterrupt:  # Ctrl-C while the imports load: nothing has started yet
    print("interrupted by SIGINT", file=sys.stderr)
    sys.exit(130)

status = main()
from flightsim.parallel import leave_now  # noqa: E402  (after the command: nothing left to write)

leave_now(status)  # every file is written and closed, every worker joined
sys.exit(status)  # under a tracer or profiler
