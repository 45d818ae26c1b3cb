"""The thesis's open claims answered from two campaigns (issue 19, item 7; docs/thesis-claims.md).

Fly the campaigns first, then read their tables::

    python -m flightsim sweep thesis_fault_magnitude --workers 2
    python -m flightsim sweep thesis_bank_vs_tskf --workers 2
    python benchmarks/thesis_claims.py fault-magnitude [--runs runs] [--figure PNG]
    python benchmarks/thesis_claims.py bank-vs-tskf [--runs runs] [--figure PNG]
    python benchmarks/thesis_claims.py detail     # how each MPC uses the elevator (flies 9 runs)

``fault-magnitude`` prints, per controller, the final altitude and speed tracking errors of the
§5.2 flight for every throttle × elevator loss (or where the run stopped) and draws them against
the elevator loss; ``bank-vs-tskf`` prints, per noise level and controller, the median over seeds
of the largest fault-estimate error after settling and of the tracking error, and draws them.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

THROTTLE, ELEVATOR = "faults[0].loe", "faults[1].loe"
Z_FINAL, U_FINAL = "tracking_error.z_down_m.final", "tracking_error.u_mps.final"
Z_RMS, U_RMS = "tracking_error.z_down_m.rms", "tracking_error.u_mps.rms"
F_ERR = "fault_estimate_error.max"
F_SURFACE = {"throttle": "fault_estimate_error.surfaces.throttle",
             "elevator": "fault_estimate_error.surfaces.elevator"}


def _cell(row: pd.Series) -> str:
    """Return the final |Δz| / |Δu| of a completed run, or where it stopped."""
    if row["status"] != "completed":
        return f"{row['status']} {row['event_time_s']:.1f} s"
    return f"{abs(row[Z_FINAL]):.2f} m / {abs(row[U_FINAL]):.2f} m/s"


def fault_magnitude(table: pd.DataFrame) -> str:
    """Return one markdown grid per controller: elevator loss (rows) × throttle loss (columns)."""
    out = []
    throttles = sorted(table[THROTTLE].unique(), reverse=True)
    for controller, runs in table.groupby("controller", sort=False):
        out.append(f"**{controller}** — final |altitude error| / |speed error| "
                   "(or the run's end)\n")
        out.append("| elevator LOE \\ throttle LOE | " + " | ".join(f"{t:g}" for t in throttles)
                   + " |")
        out.append("|---" * (len(throttles) + 1) + "|")
        for elevator, row_runs in runs.groupby(ELEVATOR, sort=True):
            cells = {r[THROTTLE]: _cell(r) for _, r in row_runs.iterrows()}
            out.append(f"| {elevator:g} | " + " | ".join(cells.get(t, "—") for t in throttles)
                       + " |")
        out.append("")
    return "\n".join(out)


def bank_vs_tskf(table: pd.DataFrame) -> str:
    """Return the median over seeds per noise level and controller (markdown table)."""
    lines = ["| noise (× unit) | controller | completed | max \\|f̂ − f\\| after settling, "
             "throttle / elevator: median [range] | altitude error RMS, median |",
             "|---|---|---|---|---|"]
    for (noise, controller), runs in table.groupby(["noise", "controller"], sort=False):
        done = runs[runs["status"] == "completed"]
        spreads = []
        for column in F_SURFACE.values():
            err = done[column].dropna()
            spreads.append(f"{err.median():.3f} [{err.min():.3f}, {err.max():.3f}]"
                           if len(err) else "—")
        lines.append(f"| {noise} | {controller} | {len(done)} / {len(runs)} | "
                     f"{' / '.join(spreads)} | {done[Z_RMS].median():.2f} m |")
    return "\n".join(lines)


def detail(elevator_losses: tuple[float, ...] = (-0.6, -0.9, -0.95)) -> str:
    """Fly the §5.2 flight with a −50 % throttle and each elevator loss; how the elevator is used.

    Returns a markdown table: per controller and loss, the largest |altitude error| after the
    fault, the largest |δe| and the share of the time after the fault with δe on its limit.
    """
    import flightsim
    from flightsim.resources import scenario_file
    from flightsim.scenario.fields import read_yaml

    lines = ["| controller | elevator LOE | max \\|altitude error\\| after 8.25 s | max \\|δe\\| | "
             "δe on its ±0.4363 rad limit after the fault |", "|---|---|---|---|---|"]
    for controller in ("impc", "empc", "empc-noreconf"):
        for loe in elevator_losses:
            doc = read_yaml(scenario_file("thesis_generic_faults"))
            doc["faults"] = [{"t_s": 8.25, "surface": "throttle", "loe": -0.5},
                             {"t_s": 8.25, "surface": "elevator", "loe": loe}]
            doc["outputs"] = {"plots": False}
            flight = flightsim.simulate(doc, plant="linear", controller=controller)
            after = flight.t_s > 8.25
            pos = flight["u_elevator"]
            err = np.abs(flight["z_down_m"] - flight["sp_z_down_m"])[after]
            on_limit = np.mean(np.abs(pos[after]) >= 0.4363 - 1e-6)
            lines.append(f"| {controller} | {loe:g} | {err.max():.2f} m | "
                         f"{np.abs(pos).max():.4f} rad | {100 * on_limit:.1f} % |")
    return "\n".join(lines)


def _figure_fault_magnitude(table: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    throttles = sorted(table[THROTTLE].unique(), reverse=True)
    fig, axes = plt.subplots(2, len(throttles), figsize=(12, 5.6), sharex=True, sharey="row",
                             constrained_layout=True)
    floor = {Z_FINAL: 1e-3, U_FINAL: 1e-3}  # below this: tracked (the numerics' noise)
    for col, throttle in enumerate(throttles):
        for row, (column, label) in enumerate(((Z_FINAL, "final |altitude error| [m]"),
                                               (U_FINAL, "final |speed error| [m/s]"))):
            ax = axes[row, col]
            for controller, runs in table[table[THROTTLE] == throttle].groupby(
                    "controller", sort=False):
                runs = runs.sort_values(ELEVATOR)
                value = np.where(runs["status"] == "completed",
                                 np.maximum(np.abs(runs[column]), floor[column]), np.nan)
                ax.plot(-100 * runs[ELEVATOR], value, marker="o", ms=3, label=controller)
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            if row == 0:
                ax.set_title(f"throttle loss {-100 * throttle:.0f} %")
            else:
                ax.set_xlabel("elevator loss [%]")
            if col == 0:
                ax.set_ylabel(label)
    axes[0, -1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    done = int((table["status"] == "completed").sum())
    fig.suptitle("Thesis §5.2 flight, one throttle and one elevator loss at 8.25 s: errors at "
                 f"the end\n(floor 1e-3: tracked; {done} of {len(table)} runs completed, the "
                 "others not drawn)")
    fig.savefig(path, dpi=110)


def _figure_bank_vs_tskf(table: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True, constrained_layout=True)
    levels = list(dict.fromkeys(table["noise"]))
    for ax, (surface, column) in zip(axes, F_SURFACE.items(), strict=True):
        for controller, runs in table.groupby("controller", sort=False):
            done = runs[runs["status"] == "completed"]
            med = [max(done[done["noise"] == n][column].median(), 1e-4) for n in levels]
            ax.plot([str(n) for n in levels], med, marker="o", label=controller)
        ax.set_title(f"{surface}")
        ax.set_xlabel("measurement noise level (× the unit σ)")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("max |f̂ − f| after settling, median of 5 seeds (floor 1e-4)")
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    fig.suptitle("Thesis §5.2 flight, Table 5.8 faults: the observer banks against the TSKF "
                 "(R = σ²) under measurement noise\nunit σ: 0.01 m/s on u and w, 1e-4 rad/s on "
                 "q, 1e-4 rad on θ, 0.01 m on z")
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> None:
    """Print the tables (and draw the figure) of one campaign."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("study", choices=("fault-magnitude", "bank-vs-tskf", "detail"))
    parser.add_argument("--runs", default="runs", help="the campaigns' output folder")
    parser.add_argument("--figure", help="also draw the figure into this PNG")
    args = parser.parse_args(argv)
    if args.study == "detail":  # flies its own six runs: no campaign table needed
        print(detail())
        return
    name = {"fault-magnitude": "thesis_fault_magnitude",
            "bank-vs-tskf": "thesis_bank_vs_tskf"}[args.study]
    table: Any = pd.read_parquet(Path(args.runs) / name / "campaign.parquet")
    if args.study == "fault-magnitude":
        print(fault_magnitude(table))
        if args.figure:
            _figure_fault_magnitude(table, Path(args.figure))
    else:
        print(bank_vs_tskf(table))
        if args.figure:
            _figure_bank_vs_tskf(table, Path(args.figure))


if __name__ == "__main__":
    main()
