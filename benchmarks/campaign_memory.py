"""Peak memory of a whole campaign's process tree, and bookkeeping per case at two sizes.

Run: ``python benchmarks/campaign_memory.py [--cases 100 1000] [--workers 2]``. Flies
``scenarios/campaigns/monte_carlo_linear.yaml`` (``keep: summary``) cut to each size as
``python -m flightsim sweep`` in a subprocess, sampling the resident memory of that process and
all its children (the workers) every 0.2 s, and prints per size: the peak of the tree's sum,
the campaign's wall time, and the time the parent spent on results (rows, parts, progress) per
case, with the final table's write apart. Bookkeeping that grows with the number of cases
would show as a larger per-case figure at 1,000 than at 100. ~8 min on two idle cores.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from flightsim.resources import scenarios_dir


def _tree_rss(proc) -> int:
    import psutil

    total = 0
    for p in [proc, *proc.children(recursive=True)]:
        try:
            total += p.memory_info().rss
        except psutil.Error:  # a process that has just exited
            pass
    return total


def fly(cases: int, workers: int, tmp: Path) -> dict[str, float]:
    import psutil

    source = scenarios_dir() / "campaigns" / "monte_carlo_linear.yaml"
    doc = yaml.safe_load(source.read_text())
    doc["base"] = str((source.parent / doc["base"]).resolve())
    doc["name"] = f"mc{cases}"
    for axis in doc["axes"]:
        axis["count"] = cases  # the same draws' first `cases` values: one generator per axis
    path = tmp / f"mc{cases}.yaml"
    path.write_text(yaml.safe_dump(doc))
    env = {**os.environ, "FLIGHTSIM_PROGRESS": "0"}
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "flightsim", "sweep", str(path), "--out",
                             str(tmp / "runs"), "--workers", str(workers), "--no-plots"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    watched = psutil.Process(proc.pid)
    peak = 0
    while proc.poll() is None:
        peak = max(peak, _tree_rss(watched))
        time.sleep(0.2)
    out, err = proc.communicate()
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 1):
        raise SystemExit(f"sweep failed ({proc.returncode}): {err.strip()}")
    found = re.search(r"; ([\d.]+) s on (\d+) worker.*bookkeeping ([\d.]+) ms per case", out)
    if found is None:
        raise SystemExit(f"no statistics line in: {out}")
    import pandas as pd

    table = pd.read_parquet(tmp / "runs" / f"mc{cases}" / "campaign.parquet")
    return {"cases": cases, "rows": len(table), "peak_mb": peak / 2**20, "wall_s": wall,
            "campaign_s": float(found.group(1)), "bookkeeping_ms": float(found.group(3)),
            "completed": float(table["status"].eq("completed").mean())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[100, 1000])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.cases:
            load = os.getloadavg()[0]
            results.append((fly(n, args.workers, Path(tmp)), load))
            print(f"  {n} cases done", flush=True)
    print()
    print(f"monte_carlo_linear.yaml cut to each size, keep: summary, --workers {args.workers}")
    print()
    print("| cases | rows | peak memory, process tree | campaign wall | cases / min | "
          "bookkeeping per case | completed | load average at start |")
    print("|---|---|---|---|---|---|---|---|")
    for r, load in results:
        print(f"| {r['cases']} | {r['rows']} | {r['peak_mb']:.0f} MB | {r['campaign_s']:.1f} s | "
              f"{60 * r['cases'] / r['campaign_s']:.1f} | {r['bookkeeping_ms']:.2f} ms | "
              f"{100 * r['completed']:.1f} % | {load:.2f} |")


if __name__ == "__main__":
    main()
