"""How far averaging f̂ would take the LOE estimates into the ±0.1 band (issue 11, offline).

    python benchmarks/fhat_smoothing.py RUN_FOLDER [--windows 0 2 4 6 8] [--settle 5]

Reads a seed study's run folder (``benchmarks/seed_study.py``: ``<run>.csv`` with
``loe_est_<surface>`` and ``loe_true_<surface>``) and, per controller and faulty surface, prints
how many seeds keep f̂ within ±0.1 of the true loss from ``--settle`` s after the fault to the
end — as flown (window 0) and with f̂ replaced by its trailing mean over each window — with the
median of the largest |f̂ − f| and f̂'s mean and standard deviation over that stretch.

Offline: for a controller whose f̂ does not feed back (the integral-action MPC's banks only
diagnose) the numbers are what the flight would give; for one that reconfigures with f̂ (the
efficient MPC's eq. 58) the flight would change too.
"""

from __future__ import annotations

import argparse
import re
import statistics
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd

BAND = 0.1


def trailing_mean(y: np.ndarray, n: int) -> np.ndarray:
    """Return the mean of the last ``n`` samples at each sample (fewer at the start)."""
    c = np.cumsum(np.insert(y, 0, 0.0))
    i = np.arange(1, y.size + 1)
    lo = np.maximum(i - n, 0)
    return (c[i] - c[lo]) / (i - lo)


def surfaces(h: pd.DataFrame) -> list[tuple[str, float]]:
    """Return (surface, fault onset s) of every surface whose true LOE leaves 0."""
    out = []
    for col in h.columns:
        if col.startswith("loe_true_") and f"loe_est_{col[9:]}" in h:
            on = np.flatnonzero(np.abs(h[col].to_numpy()) > 1e-9)
            if on.size:
                out.append((col[9:], float(h["t_s"].iloc[on[0]])))
    return out


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--windows", type=float, nargs="+", default=[0.0, 2.0, 4.0, 6.0, 8.0])
    parser.add_argument("--settle", type=float, default=5.0)
    args = parser.parse_args()
    rows: dict[tuple[str, str, float], list[tuple[float, float, float]]] = defaultdict(list)
    for csv in sorted(args.folder.glob("*.csv")):
        match = re.match(r"(?P<run>.+)-s\d+$", csv.stem)
        if match is None:
            continue
        h = pd.read_csv(csv, usecols=lambda c: c == "t_s" or c.startswith("loe_"))
        t = h["t_s"].to_numpy()
        dt = float(t[1] - t[0])
        for surface, onset in surfaces(h):
            est = h[f"loe_est_{surface}"].to_numpy()
            true = h[f"loe_true_{surface}"].to_numpy()
            after = t >= onset + args.settle
            for window in args.windows:
                f = est if window <= 0 else trailing_mean(est, max(1, round(window / dt)))
                err = f[after] - true[after]
                rows[(match["run"], surface, window)].append(
                    (float(np.max(np.abs(err))), float(np.mean(f[after])),
                     float(np.std(f[after]))))
    print(f"{'run':<14} {'surface':<9} {'window s':>8} {'in band':>8} {'max err median':>15} "
          f"{'mean f̂ median':>14} {'std median':>10}")
    for (run, surface, window), values in sorted(rows.items()):
        inside = sum(v[0] <= BAND for v in values)
        print(f"{run:<14} {surface:<9} {window:>8g} {inside:>4}/{len(values):<3} "
              f"{statistics.median(v[0] for v in values):>15.3f} "
              f"{statistics.median(v[1] for v in values):>14.3f} "
              f"{statistics.median(v[2] for v in values):>10.3f}")


if __name__ == "__main__":
    main()
