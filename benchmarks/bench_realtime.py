"""``--realtime``: how long a 10 s flight takes on the wall clock, on each plant.

Run: ``python benchmarks/bench_realtime.py [--duration-s 10] [--flightgear HOST:PORT]``. The
short bank-and-pull scenario of the FlightGear tests (``tests/data/flightgear_short.yaml``,
integral-action MPC) is flown with its duration set to ``--duration-s`` on the JSBSim and the
linear plant, each with ``Live(realtime=True)`` (and the stream, when given), and once more
without pacing. Printed per run: the loop's wall time (``summary.wall_time_s``, what
``--realtime`` holds to the simulated time) and the whole call's (set-up, trim and controller
design included). Real time is met when the loop's wall time is the duration within 0.3 s.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import flightsim

SCENARIO = Path(__file__).resolve().parent.parent / "tests" / "data" / "flightgear_short.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=10.0)
    parser.add_argument("--flightgear", metavar="HOST:PORT", default=None)
    args = parser.parse_args()
    scenario = dataclasses.replace(flightsim.load_scenario(SCENARIO), duration_s=args.duration_s)
    live = flightsim.Live(flightgear=args.flightgear, realtime=True)
    print(f"{'plant':<8} {'paced':<6} {'loop wall [s]':>14} {'call wall [s]':>14} "
          f"{'loop - duration [s]':>20}")
    for plant in ("jsbsim", "linear"):
        for paced in (True, False):
            t0 = time.monotonic()
            flight = flightsim.simulate(scenario, plant=plant, live=live if paced else None)
            call = time.monotonic() - t0
            loop = flight.summary.wall_time_s
            print(f"{plant:<8} {str(paced):<6} {loop:>14.3f} {call:>14.3f} "
                  f"{loop - args.duration_s:>+20.3f}")


if __name__ == "__main__":
    main()
