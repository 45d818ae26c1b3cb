"""Computation time of the thesis's §5.2 runs against the thesis's (issue 19, item 6).

    python benchmarks/bench_thesis_time.py [SCENARIO] [--runs NAME ...] [--repeats N]

The thesis (§5.2.3): "the simulation run time was about 180s for the efficient MPC simulation
and 1175s for the integral action MPC", on the §4.2.5 generic longitudinal model with Table
5.10's settings, which fly the efficient MPC 45 s and the integral-action MPC 20 s (the issue
reads both as 45 s; both readings are printed). This script flies the named runs of
``scenarios/thesis_generic_faults.yaml`` (45 s each; the integral-action MPC with Hildreth and the
observer bank, the efficient MPC with eq. 58 and its bank) in this process, ``--repeats`` times
each, interleaved (run A, run B, run A, …, so that a change of machine load hits both), and
prints the median wall time of a whole flight (set-up included), per second of flight, and the
controller's own share (laws and estimators, without the plant): its total and its mean per
controller step. The QP
kernels are compiled and cached by a warm-up flight first.

It times; it asserts nothing (a benchmark, not a test). Quote the machine (``lscpu``) and its
load (``uptime``) with the numbers.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from flightsim.onerun import fly_run
from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_setups

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "thesis_generic_faults.yaml"
THESIS_S = {"impc": (1175.0, 20.0), "empc": (180.0, 45.0)}
"""Thesis §5.2.3 run time (s) and Table 5.10 flight time (s), by controller type."""


def cpu_model() -> str:
    """Return the CPU's model name (``lscpu``'s), or the platform's processor string."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def fly_once(path: Path, name: str) -> tuple[float, float, int, float]:
    """Fly run ``name`` once; return (wall s, flight s, controller steps, controller s).

    The controller's time is the sum over its steps (laws and estimators): a mean, not a
    median, since the bank's FFT and a slow QP make a few steps far dearer than the rest.
    """
    scenario = load_scenario(path)
    spec = next(s for s in scenario.controllers if s.name == name)
    kind = scenario.plants[0]
    start = time.perf_counter()
    setups = build_setups(scenario)
    flown = fly_run(scenario, setups[kind], spec, PlantKind(kind))
    wall = time.perf_counter() - start
    if flown.record is None:
        raise SystemExit(f"{name}: {flown.summary.reason}")
    ns = flown.record.controller_ns
    return wall, scenario.duration_s, int(ns.size), float(np.sum(ns)) / 1e9


def main() -> None:
    """Print the table (medians of ``--repeats``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(DEFAULT))
    parser.add_argument("--runs", nargs="+", default=["impc", "empc"],
                        help="controller names of the scenario (default: impc empc)")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    path = Path(args.scenario)
    scenario = load_scenario(path)
    types = {s.name: s.type for s in scenario.controllers}
    for name in args.runs:  # warm-up: numba kernels compiled or loaded from the cache
        fly_once(path, name)
    samples: dict[str, list[tuple[float, float, int, float]]] = {n: [] for n in args.runs}
    for _ in range(args.repeats):
        for name in args.runs:
            samples[name].append(fly_once(path, name))
    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs; load average "
          f"{os.getloadavg()[0]:.2f} at the end; {args.repeats} repeats, medians")
    print(f"{'run':<16}{'flight s':>9}{'steps':>7}{'wall s':>9}{'s per flight s':>16}"
          f"{'ctrl s':>8}{'ctrl us/step':>14}{'thesis s':>10}{'thesis s/flight s':>19}"
          f"{'x faster':>10}")
    for name in args.runs:
        walls = [s[0] for s in samples[name]]
        flight_s, steps = samples[name][0][1], samples[name][0][2]
        wall = float(np.median(walls))
        ctrl = float(np.median([s[3] for s in samples[name]]))  # controller seconds
        thesis_s, thesis_flight = THESIS_S.get(types[name], (float("nan"), float("nan")))
        per = wall / flight_s
        thesis_per = thesis_s / thesis_flight
        print(f"{name:<16}{flight_s:>9.1f}{steps:>7d}{wall:>9.2f}{per:>16.3f}{ctrl:>8.2f}"
              f"{ctrl / steps * 1e6:>14.1f}"
              f"{thesis_s:>10.0f}{thesis_per:>19.2f}{thesis_per / per:>10.0f}")
    print("thesis s/flight s: 1175 s / 20 s (Table 5.10's I-MPC time) and 180 s / 45 s; "
          f"read as 45 s both, the I-MPC's is {1175.0 / 45.0:.2f}")


if __name__ == "__main__":
    main()
