"""Every shipped scenario flown in full on both engines: the largest difference of the histories.

    python benchmarks/engine_equivalence.py [SCENARIO ...] [--seed-limit N]

Each run of each scenario (every plant × controller; the first ``--seed-limit`` seeds of a
scenario that lists seeds) is flown with ``engine: reference`` and ``engine: compiled`` in this
process, and the table prints, per run, both statuses, the largest difference over every column
of the time histories relative to max(1, |reference value|), the column it is in, and the parts
the compiled run stepped compiled. The test suite flies the same comparison on shortened flights
(tests/test_engine.py); this is the full-length check.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from flightsim.onerun import fly_run
from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_setups
from flightsim.sim.engine import Engine

ROOT = Path(__file__).resolve().parents[1]


def worst_difference(a: object, b: object) -> tuple[float, str]:
    """Return the largest relative difference of two time histories and its column."""
    worst, where = 0.0, ""
    for column in a.columns:  # type: ignore[attr-defined]
        x, y = a[column], b[column]  # type: ignore[index]
        if x.shape != y.shape or not np.array_equal(np.isfinite(x), np.isfinite(y)):
            return float("inf"), column
        finite = np.isfinite(x)
        if finite.any():
            d = float(np.max(np.abs(x[finite] - y[finite]) / np.maximum(1.0, np.abs(x[finite]))))
            if d > worst:
                worst, where = d, column
    return worst, where


def compare(path: Path, seed_limit: int) -> list[str]:
    """Fly every run of one scenario on both engines; return the table's lines."""
    scenario = load_scenario(path)
    setups = build_setups(scenario)
    lines = []
    for kind in scenario.plants:
        for spec in scenario.controllers:
            for seed in scenario.seeds[:seed_limit] or (None,):
                flown = {e: fly_run(replace(scenario, engine=e), setups[PlantKind(kind)], spec,
                                    kind, seed=seed) for e in Engine}
                ref, comp = flown[Engine.REFERENCE], flown[Engine.COMPILED]
                name = f"{kind.value}-{spec.name}" + ("" if seed is None else f"-s{seed}")
                if ref.record is None or comp.record is None:
                    lines.append(f"{path.stem:<36}{name:<28}not flown: {ref.summary.reason}")
                    continue
                worst, column = worst_difference(ref.record.history, comp.record.history)
                parts = comp.controller.engine.parts if comp.controller is not None else ()
                lines.append(f"{path.stem:<36}{name:<28}{ref.record.status.value:<11}"
                             f"{comp.record.status.value:<11}{worst:>10.1e}  {column:<22}"
                             f"{len(parts)}")
    return lines


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path)
    parser.add_argument("--seed-limit", type=int, default=2)
    args = parser.parse_args()
    paths = args.scenarios or sorted((ROOT / "scenarios").glob("*.yaml"))
    print(f"{'scenario':<36}{'run':<28}{'reference':<11}{'compiled':<11}{'largest':>10}  "
          f"{'in column':<22}compiled parts")
    for path in paths:
        for line in compare(path, args.seed_limit):
            print(line, flush=True)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
