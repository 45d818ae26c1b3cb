"""How often each MPC's commands ride the actuators' rate limits, and how much they chatter.

    python benchmarks/rate_chatter.py RUN_FOLDER [RUN_FOLDER ...]

For every run of a ``flightsim run`` / ``seed_study.py`` folder (its summary.json, the CSVs and
``scenario.resolved.yaml``) prints, per surface, over the controller's steps (the CSV holds one
row per plant step; a controller step is every ``dt_s / plant_dt_s``-th row):

- ``unc``: share of steps whose *unconstrained* optimum moves faster than the rate limit
  (summary.json ``unconstrained_input.<s>.steps_over_rate`` / the controller's steps);
- ``lim``: share of steps whose applied increment ``du_<s>`` is at the rate limit
  (|Δu| ≥ 0.999 · rate_max_per_s · dt_s);
- ``rev``: share of steps whose increment reverses the sign of the previous step's (both
  nonzero, |Δu| > 1e-9): 1 is a command alternating every step, a smooth command has few;
- ``rms``: RMS of ``du_<s>`` as a share of the rate limit's step (rate_max_per_s · dt_s): how
  large the increments are whatever their sign.

Then the median over the folder's runs per controller. A benchmark, not a test: the figures
the noisy main job's header and tests/test_noisy_main_job.py quote come from here.
"""

from __future__ import annotations

import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

SURFACES = ("throttle", "elevator", "aileron", "rudder")
AT_LIMIT = 0.999


def shares(du: np.ndarray, step_limit: float) -> tuple[float, float, float]:
    """Return (share at the rate limit, share of sign reversals, RMS / limit) of increments."""
    at = float(np.mean(np.abs(du) >= AT_LIMIT * step_limit)) if du.size else 0.0
    moving = np.abs(du) > 1e-9
    both = moving[1:] & moving[:-1]
    rev = float(np.mean(both & (np.sign(du[1:]) != np.sign(du[:-1])))) if du.size > 1 else 0.0
    rms = float(np.sqrt(np.mean(du**2))) / step_limit if du.size else 0.0
    return at, rev, rms


def run_figures(folder: Path, run: dict, resolved: dict) -> dict[str, tuple[float, ...]]:
    """Surface → (unc, lim, rev, rms) of one run (module notes)."""
    import pandas as pd

    ctrl = next(c for c in resolved["controllers"] if c["name"] == run["controller"])
    every = round(float(ctrl["dt_s"]) / float(resolved["plant_dt_s"]))
    df = pd.read_csv(folder / run["timeseries"])
    rows = df.iloc[every - 1::every] if every > 1 else df
    # du_<s> holds the controller step's value on each of its plant rows; take one per step.
    n_steps = len(rows)
    unc = run.get("unconstrained_input") or {}
    out = {}
    for s in SURFACES:
        col = f"du_{s}"
        if col not in df.columns or s not in unc:
            continue
        limit = float(resolved["limits"][s]["rate_max_per_s"]) * float(ctrl["dt_s"])
        at, rev, rms = shares(rows[col].to_numpy(dtype=float), limit)
        out[s] = (unc[s]["steps_over_rate"] / max(n_steps, 1), at, rev, rms)
    return out


def main(argv: list[str]) -> int:
    """Print the table of every folder given."""
    for name in argv:
        folder = Path(name)
        doc = json.loads((folder / "summary.json").read_text())
        resolved = yaml.safe_load((folder / "scenario.resolved.yaml").read_text())
        per_ctrl: dict[str, dict[str, list[tuple[float, ...]]]] = defaultdict(
            lambda: defaultdict(list))
        print(f"{folder}: unc / lim / rev / rms per surface (module notes)")
        for run in doc["runs"]:
            if run["status"] not in ("completed", "diverged"):
                continue
            figs = run_figures(folder, run, resolved)
            print(f"  {run['name']:<22}{run['status']:<10}" + "  ".join(
                f"{s[:3]} " + "/".join(f"{v:.2f}" for v in f) for s, f in figs.items()))
            for s, f in figs.items():
                per_ctrl[f"{run['plant']}-{run['controller']}"][s].append(f)
        for key, surfaces in per_ctrl.items():
            print(f"  median {key:<15}" + "  ".join(
                f"{s[:3]} " + "/".join(f"{statistics.median(v[i] for v in vals):.2f}"
                                       for i in range(4))
                for s, vals in surfaces.items()))
            print(f"  max    {key:<15}" + "  ".join(
                f"{s[:3]} " + "/".join(f"{max(v[i] for v in vals):.2f}" for i in range(4))
                for s, vals in surfaces.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
