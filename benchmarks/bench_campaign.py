"""Campaign throughput: local processes and a Dask LocalCluster, 1 and 2 workers, side by side.

Run: ``python benchmarks/bench_campaign.py [--cases 40] [--duration-s 20] [--repeats 3]``. One
campaign of short linear flights (the main job's helix, integral-action MPC with its observer
banks, a random elevator and aileron loss per case) is flown with the local executor and with a
Dask LocalCluster, each with 1 and 2 workers, and the same cases are flown by 1 and 2 bare
worker processes (``ProcessPoolExecutor`` calling the campaign's own ``fly_case``: no campaign
bookkeeping, no Dask) — the machine's own two-process scaling, the ceiling any executor can
reach here. The six configurations are interleaved and repeated ``--repeats`` times, each
repeat in its own order (shuffled, seeded: ``--order-seed``), so a slow spell of the machine
and a configuration's place in the sequence hit every configuration alike; the table gives the
median and the range of each speed-up (a repeat's one-worker wall over its two-worker wall),
and each executor's speed-up as a share of the bare processes'.

The clock of each starts once the workers are up and have imported flightsim (a LocalCluster's
start-up, ~3-5 s, is left out) and stops at the last result. The machine's load
(``os.getloadavg``) is printed before and after. Takes ~3 min per repeat on two idle cores with
the defaults.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import random
import statistics
import tempfile
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import flightsim
from flightsim.campaign.cases import resolve_cases
from flightsim.campaign.executors import single_threaded_children, warm
from flightsim.campaign.spec import load_campaign
from flightsim.campaign.task import CaseTask, fly_case
from flightsim.parallel import start_worker
from flightsim.resources import scenarios_dir
from flightsim.scenario.fields import read_yaml


def campaign(cases: int, duration_s: float) -> dict[str, Any]:
    """Return the benchmark's campaign document."""
    base = read_yaml(scenarios_dir() / "helix_faults.yaml")
    base["controllers"] = [base["controllers"][1]]  # impc: dT 0.05 s
    onset = min(duration_s / 2, 8.0)
    return {"name": "bench", "base": base, "seed": 3, "mode": "zip",
            "set": {"plants": ["linear"], "duration_s": duration_s,
                    "guidance.capture_s": min(5.0, onset), "outputs.settle_s": 2.0},
            "axes": [{"key": "faults[0].loe", "uniform": [-0.9, -0.1], "count": cases},
                     {"key": "faults[1].loe", "uniform": [-0.9, -0.1], "count": cases},
                     {"key": "faults[*].t_s", "uniform": [onset, onset + 2.0],
                      "count": cases}]}


def bare(doc: dict[str, Any], workers: int) -> float:
    """Fly the campaign's cases in ``workers`` bare processes; return the wall time, s."""
    spec = load_campaign(doc)
    tasks = [CaseTask(c.case_id, c.index, c.params, c.scenario, spec.success)
             for c in resolve_cases(spec)]
    with single_threaded_children(), ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=start_worker) as pool:
        list(pool.map(warm, [0.5] * workers))  # every worker up and importing done
        start = time.perf_counter()
        results = list(pool.map(fly_case, tasks))
        wall = time.perf_counter() - start
    assert len(results) == len(tasks)
    return wall


def swept(doc: dict[str, Any], folder: Path, executor: str, workers: int) -> float:
    """Fly the campaign with ``executor`` and ``workers``; return the workers-up wall time, s."""
    table = flightsim.sweep(doc, folder, executor=executor, workers=workers, plots=False,
                            progress=False)
    stats = table.attrs["stats"]
    assert stats.flown == len(table)
    return float(stats.wall_s)


def main() -> None:
    """Fly every configuration ``--repeats`` times, interleaved, and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--duration-s", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--order-seed", type=int, default=0,
                        help="seed of each repeat's shuffled order of the six configurations")
    args = parser.parse_args()
    doc = campaign(args.cases, args.duration_s)
    load_before = os.getloadavg()
    walls: dict[tuple[str, int], list[float]] = defaultdict(list)
    order = random.Random(args.order_seed)
    configurations = [(kind, workers) for kind in ("bare", "local", "dask") for workers in (1, 2)]
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats):
            order.shuffle(configurations)
            for kind, workers in configurations:
                folder = Path(tmp) / f"{kind}{workers}-{repeat}"
                wall = bare(doc, workers) if kind == "bare" else \
                    swept(doc, folder, kind, workers)
                walls[(kind, workers)].append(wall)
                print(f"  repeat {repeat + 1}: {kind} x{workers}: {wall:.1f} s", flush=True)
    load_after = os.getloadavg()
    print()
    print(f"{args.cases} cases of {args.duration_s:g} s (linear plant, impc), {args.repeats} "
          f"repeats interleaved in shuffled orders; load average before {load_before[0]:.2f} / "
          f"after {load_after[0]:.2f} on {os.cpu_count()} cores")
    print()
    print(_table(walls, args.cases))


def _table(walls: dict[tuple[str, int], list[float]], cases: int) -> str:
    """Return the markdown table of medians, speed-ups and their share of the bare one."""
    speedups = {kind: [one / two for one, two in zip(walls[(kind, 1)], walls[(kind, 2)],
                                                     strict=True)]
                for kind in ("bare", "local", "dask")}
    ceiling = statistics.median(speedups["bare"])
    lines = ["| executor | 1 worker, median | 2 workers, median | cases / min (2) | "
             "speed-up median [min, max] | share of the bare processes' |",
             "|---|---|---|---|---|---|"]
    for kind in ("bare", "local", "dask"):
        s = speedups[kind]
        two = statistics.median(walls[(kind, 2)])
        lines.append(f"| {kind} | {statistics.median(walls[(kind, 1)]):.1f} s | {two:.1f} s | "
                     f"{60.0 * cases / two:.0f} | {statistics.median(s):.2f}x "
                     f"[{min(s):.2f}, {max(s):.2f}] | "
                     f"{100.0 * statistics.median(s) / ceiling:.0f} % |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
