"""Campaign throughput: local processes and a Dask LocalCluster, 1 and 2 workers, side by side.

Run: ``python benchmarks/bench_campaign.py [--cases 40] [--duration-s 20]``. One campaign of
short linear flights (the main job's helix, integral-action MPC with its observer banks, a
random elevator and aileron loss per case) is flown four times in this one run: local executor
with 1 and 2 workers, Dask LocalCluster with 1 and 2 workers. The clock of each starts once the
workers are up and have imported flightsim (a LocalCluster's start-up, ~3-5 s, is printed
apart) and stops at the last result. The machine's load (``os.getloadavg``) is printed before
and after: on a shared machine the ratios, not the absolute rates, are what compare.
Takes ~3 min on two idle cores with the defaults.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import flightsim
from flightsim.resources import scenarios_dir
from flightsim.scenario.fields import read_yaml


def campaign(cases: int, duration_s: float) -> dict:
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--duration-s", type=float, default=20.0)
    args = parser.parse_args()
    doc = campaign(args.cases, args.duration_s)
    load_before = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for executor in ("local", "dask"):
            for workers in (1, 2):
                start = time.perf_counter()
                table = flightsim.sweep(doc, Path(tmp) / f"{executor}{workers}",
                                        executor=executor, workers=workers, plots=False,
                                        progress=False)
                total = time.perf_counter() - start
                stats = table.attrs["stats"]
                assert stats.flown == args.cases and len(table) == args.cases
                rows.append((executor, workers, stats, total))
                print(f"  {executor} x{workers}: {stats.wall_s:.1f} s", flush=True)
    load_after = os.getloadavg()
    one = {e: s.wall_s for e, w, s, _ in rows if w == 1}
    print()
    print(f"{args.cases} cases of {args.duration_s:g} s (linear plant, impc), "
          f"load average before {load_before[0]:.2f} / after {load_after[0]:.2f} "
          f"on {os.cpu_count()} cores")
    print()
    print("| executor | workers | wall (workers up → last result) | cases / min | "
          "speed-up vs 1 worker | whole call incl. start-up | bookkeeping per case |")
    print("|---|---|---|---|---|---|---|")
    for executor, workers, stats, total in rows:
        print(f"| {executor} | {workers} | {stats.wall_s:.1f} s | {stats.cases_per_min:.1f} | "
              f"{one[executor] / stats.wall_s:.2f}x | {total:.1f} s | "
              f"{1e3 * stats.bookkeeping_s / stats.flown:.2f} ms |")


if __name__ == "__main__":
    main()
