"""Algorithm 2 against the path-following law: mission metrics side by side, and ground tracks.

Reads run folders written by ``python -m flightsim run`` (nothing is flown here), prints one
table per mission (every plant × controller, both laws) and draws the JSBSim ground tracks of both
laws on one figure per mission::

    for s in helix_faults{,_path} waypoints_climbs{,_path} helix_path_{low,high}
    do python -m flightsim run scenarios/$s.yaml; done
    python benchmarks/guidance_compare.py --runs runs

The figures go to ``<runs>/guidance_compare/ground_track_<mission>.png``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.plots.flight import ground_track_figure
from flightsim.plots.save import save_figure
from flightsim.results.csv import read_history_csv

#: mission → (Algorithm 2's run folder, the path-following one); None: no Algorithm 2 run.
MISSIONS: dict[str, tuple[str | None, str]] = {
    "helix_faults": ("helix_faults", "helix_faults_path"),
    "waypoints_climbs": ("waypoints_climbs", "waypoints_climbs_path"),
    "helix_path_low": (None, "helix_path_low"),
    "helix_path_high": (None, "helix_path_high"),
}


def _stat(entry: dict[str, Any], key: str, part: str) -> str:
    value = (entry.get(key) or {}).get(part)
    return "—" if value is None else f"{value:.1f}"


def _row(law: str, entry: dict[str, Any], bank_rad: float | None) -> str:
    status = entry["status"] + (f" at {entry['event_time_s']:.1f} s"
                                if entry["status"] != "completed" else "")
    done = entry.get("mission_complete_s")
    fraction = entry.get("path_fraction_flown")
    return (f"| {law} | {entry['plant']}-{entry['controller']} | {status} "
            f"| {_stat(entry, 'path_error_m', 'rms')} / {_stat(entry, 'path_error_m', 'max')} "
            f"| {_stat(entry, 'cross_track_m', 'max')} | {_stat(entry, 'vertical_track_m', 'max')} "
            f"| {'—' if done is None else f'{done:.1f}'} "
            f"| {'—' if fraction is None else f'{fraction:.3f}'} "
            f"| {'—' if bank_rad is None else f'{bank_rad:.3f}'} |")


def main() -> None:
    """Print the tables and draw the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="parent of the run folders")
    args = parser.parse_args()
    out = args.runs / "guidance_compare"
    out.mkdir(parents=True, exist_ok=True)
    for mission, (a2, pf) in MISSIONS.items():
        folders = [(law, args.runs / name) for law, name in (("algorithm2", a2),
                                                              ("path_following", pf))
                   if name is not None and (args.runs / name / "summary.json").exists()]
        if not folders:
            print(f"{mission}: no run folder under {args.runs}; skipped")
            continue
        print(f"\n{mission}\n")
        print("| law | run | status | path RMS / max [m] | cross-track max [m] "
              "| vertical track max [m] | mission complete [s] | path flown | bank max [rad] |")
        print("|---|---|---|---|---|---|---|---|---|")
        histories = {}
        reference = None
        for law, folder in folders:
            summary = json.loads((folder / "summary.json").read_text())
            for entry in summary["runs"]:
                h = read_history_csv(folder / entry["timeseries"]) \
                    if entry.get("timeseries") else None
                bank = float(np.max(np.abs(h["phi_rad"]))) if h is not None else None
                print(_row(law, entry, bank))
                if entry["plant"] == "jsbsim" and h is not None:
                    histories[f"{law}: {entry['controller']}"] = h.select(
                        ["north_m", "east_m", "alt_m"])
            if reference is None:  # Algorithm 2's waypoints when it flew the mission
                reference = np.loadtxt(folder / "reference.csv", delimiter=",", skiprows=1,
                                       ndmin=2)
        figure = out / f"ground_track_{mission}.png"
        save_figure(ground_track_figure(histories, reference_points_m=reference,
                                        title=f"{mission}: ground track on JSBSim, both laws"),
                    figure)
        print(f"\nfigure: {figure}")


if __name__ == "__main__":
    main()
