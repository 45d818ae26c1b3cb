"""JSBSim steps per second (stock F-16 against this project's F-16) and trim + linearise time.

Run: ``python benchmarks/bench_plant.py``. Everything is measured side by side in one process;
each figure is the median of several repeats (machines are noisy: compare ratios).
"""

from __future__ import annotations

import statistics
import time

from flightsim.plants.jsbsim import FlightState, JSBSimPlant
from flightsim.plants.prepare import prepare_aircraft, trim_aircraft
from flightsim.plants.trim import TrimCondition

REPEATS = 7
STEPS = 5000


def _steps_per_second(plant: JSBSimPlant) -> float:
    rates = []
    for _ in range(REPEATS):
        plant.reset()
        start = time.perf_counter()
        plant.run_steps(STEPS)
        rates.append(STEPS / (time.perf_counter() - start))
    return statistics.median(rates)


def _stock_plant() -> JSBSimPlant:
    stock = JSBSimPlant(0.01, stock=True)
    # The stock F-16 is flown level at the same condition with its own trim (do_trim 1).
    own = JSBSimPlant(0.01)
    t = trim_aircraft(own, TrimCondition())
    stock.initialize(FlightState(3048.0, 152.4, alpha_rad=t.alpha_rad, theta_rad=t.theta_rad),
                     t.inputs)
    return stock


def _median_seconds(fn, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    """Print the table."""
    ours = JSBSimPlant(0.01)
    trim_aircraft(ours, TrimCondition())
    stock = _stock_plant()
    rows = [
        ("JSBSim stock F-16 (fly-by-wire), steps/s", f"{_steps_per_second(stock):,.0f}"),
        ("JSBSim flightsim F-16 (direct FCS), steps/s", f"{_steps_per_second(ours):,.0f}"),
        ("load + trim + linearise at 3048 m / 152.4 m/s, s",
         f"{_median_seconds(lambda: prepare_aircraft(TrimCondition())):.4f}  (target < 2 s)"),
        ("trim only (loaded plant), s",
         f"{_median_seconds(lambda: trim_aircraft(ours, TrimCondition())):.4f}"),
    ]
    width = max(len(name) for name, _ in rows)
    print(f"{'quantity':<{width}}  median of {REPEATS}")
    print("-" * (width + 30))
    for name, value in rows:
        print(f"{name:<{width}}  {value}")


if __name__ == "__main__":
    main()
