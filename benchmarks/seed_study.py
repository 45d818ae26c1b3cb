"""A scenario flown over many seeds: the seed-to-seed spread of tracking and fault decisions.

    python benchmarks/seed_study.py SCENARIO [--seeds N] [--first-seed S] [--plants jsbsim ...]
                                             [--out DIR] [--jobs J] [--replace KEY=YAML ...]

Flies SCENARIO (a file or a shipped name) with ``seeds: [1 … N]`` on the chosen plants
(default: JSBSim only), writes the runs under ``DIR/<name>/`` as ``flightsim run`` does, and
prints per plant × controller: runs completed, path error RMS and altitude error max after
capture (median and range), QP fallbacks as a share of the solves, constraint violations, the
faulty surfaces' f̂ within ±0.1 of the truth from 5 s after the fault to the end, and — when
the scenario has a fault-decision layer (summary.json ``fault_decisions``) — declarations on
the right surface within 3 s, their type and delay, and false alarms; then per faulty surface
the seeds in which it was declared within 3 s, isolated with the true fault's type, and its
estimates within the band: the observer bank's f̂ (``loe_est_<surface>``) and the declared
fault's estimate (``loe_fault_<surface>``: mean f̂ since the declaration). It saves
``DIR/<name>/seed_spread.png``: per controller the spread of path RMS, altitude error and
detection delay over the seeds. ``--replace`` changes a top-level key for the study (e.g.
``--replace faults=[]`` for the same flight without faults, or
``--replace 'atmosphere={turbulence: {model: milspec, severity: moderate}}'``).

Many-seed studies live here, not in the tests (the suite has a small-seed version); docs/results.md
quotes this script's output.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

BAND = 0.1
"""|f̂ − f| allowed on a faulty surface from ``SETTLE_S`` after its fault to the end."""
SETTLE_S = 5.0
DECLARE_WITHIN_S = 3.0


@dataclass
class Group:
    """The runs of one plant × controller over the seeds."""

    name: str
    runs: list[dict[str, Any]] = field(default_factory=list)
    in_band: list[bool] = field(default_factory=list)
    declared: list[bool] = field(default_factory=list)
    delays: list[float] = field(default_factory=list)
    false_alarms: int = 0
    surface_flights: int = 0
    surfaces: dict[str, dict[str, int]] = field(default_factory=dict)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Return the command-line options (module notes)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario")
    parser.add_argument("--seeds", type=int, default=20, help="N seeds (default 20)")
    parser.add_argument("--first-seed", type=int, default=1,
                        help="the first seed (default 1: seeds 1..N)")
    parser.add_argument("--plants", nargs="+", default=["jsbsim"])
    parser.add_argument("--out", default="runs/seed_study")
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--name", default=None, help="run folder name (default: derived)")
    parser.add_argument("--replace", nargs="*", default=[], metavar="KEY=YAML")
    parser.add_argument("--report-only", action="store_true",
                        help="do not fly: report on the runs already in the folder")
    return parser.parse_args(argv)


def build(args: argparse.Namespace) -> Any:
    """Return the study's scenario: N seeds from ``--first-seed``, the plants, the keys."""
    import flightsim

    scenario = flightsim.load_scenario(args.scenario)
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    changes: dict[str, Any] = {"seeds": seeds, "seed": None,
                               "plants": list(args.plants)}
    for item in args.replace:
        key, _, text = item.partition("=")
        changes[key] = yaml.safe_load(text)
    scenario = scenario.replace(**changes)
    first = "" if args.first_seed == 1 else f"_from{args.first_seed}"
    name = args.name or f"{scenario.name}_{args.seeds}seeds{first}"
    return scenario.replace(name=name, outputs={**scenario.to_dict().get("outputs", {}),
                                                "plots": False})


def fault_truth(folder: Path, doc: dict[str, Any]) -> dict[str, tuple[float, float]]:
    """Surface → (fault time s, true LOE; NaN for other fault types) of the scenario's faults."""
    resolved = yaml.safe_load((folder / doc["resolved_scenario"]).read_text())
    faults = resolved.get("faults") or []
    return {f["surface"]: (float(f["t_s"]), float(f.get("loe", math.nan))) for f in faults}


def band_ok(folder: Path, run: dict[str, Any], truth: dict[str, tuple[float, float]]
            ) -> dict[str, tuple[bool, bool]]:
    """Per faulty surface: whether f̂ and the declared fault's estimate stay within BAND.

    From SETTLE_S after the fault to the end, of its LOE (``loe_est_<surface>``,
    ``loe_fault_<surface>``; False without the column or for a fault that is no LOE).
    """
    from flightsim.results.csv import read_history_csv

    history = read_history_csv(folder / run["timeseries"])
    out = {}
    for surface, (t_s, loe) in truth.items():
        after = history.t_s >= t_s + SETTLE_S - 1e-9
        inside = []
        for column in (f"loe_est_{surface}", f"loe_fault_{surface}"):
            inside.append(column in history.columns and not math.isnan(loe)
                          and bool(np.any(after))
                          and float(np.max(np.abs(history[column][after] - loe))) <= BAND)
        out[surface] = (inside[0], inside[1])
    return out


def tally(folder: Path, doc: dict[str, Any]) -> dict[str, Group]:
    """Group the runs by plant × controller and evaluate each seed."""
    truth = fault_truth(folder, doc)
    groups: dict[str, Group] = {}
    for run in doc["runs"]:
        key = run["name"].rsplit("-s", 1)[0]
        group = groups.setdefault(key, Group(key))
        group.runs.append(run)
        completed = run["status"] == "completed"
        bands = band_ok(folder, run, truth) if completed and truth else {}
        group.in_band.append(bool(bands) and all(raw for raw, _ in bands.values()))
        decisions = run.get("fault_decisions") or {}
        right = bool(truth)
        for surface in truth:
            counts = group.surfaces.setdefault(surface, dict.fromkeys(
                ("declared", "isolated", "raw", "fault"), 0))
            raw, fault = bands.get(surface, (False, False))
            counts["raw"] += raw
            counts["fault"] += fault
        for surface, decision in decisions.items():
            group.surface_flights += 1
            group.false_alarms += int(decision.get("false_alarms") or 0)
            if surface in truth:
                delay = decision.get("detection_delay_s")
                if delay is not None:
                    group.delays.append(float(delay))
                if delay is None or delay > DECLARE_WITHIN_S:
                    right = False
                else:
                    group.surfaces[surface]["declared"] += 1
                group.surfaces[surface]["isolated"] += bool(decision.get("isolated"))
        for surface in truth:
            if surface not in decisions:
                right = False
        group.declared.append(right and bool(decisions))
    return groups


def _spread(values: Sequence[float], fmt: str = "{:.0f}") -> str:
    if not values:
        return "—"
    return (f"{fmt.format(statistics.median(values))} "
            f"[{fmt.format(min(values))}, {fmt.format(max(values))}]")


def report(groups: dict[str, Group], has_decisions: bool, faulty: bool) -> None:
    """Print one row per plant × controller."""
    print(f"{'run':<14}{'completed':>10}  {'path RMS m':<18}{'alt max m':<18}"
          f"{'fallbacks':>11}{'violations':>11}{'f̂ in band':>11}"
          f"{'declared ≤3 s':>14}{'delay s':>20}{'false alarms':>14}")
    for group in groups.values():
        done = [r for r in group.runs if r["status"] == "completed"]
        rms = [r["path_error_m"]["rms"] for r in done if r.get("path_error_m")]
        alt = [r["altitude_error_m"]["max"] for r in done if r.get("altitude_error_m")]
        solves = sum(r["qp"].get("solves", 0) for r in group.runs)
        fallbacks = sum(r["qp"].get("fallbacks", 0) for r in group.runs)
        share = f"{100.0 * fallbacks / solves:.2f} %" if solves else "—"
        violations = sum(r.get("constraint_violations", 0) for r in group.runs)
        n = len(group.runs)
        band = f"{sum(group.in_band)}/{n}" if faulty else "—"
        declared = f"{sum(group.declared)}/{n}" if has_decisions and faulty else "—"
        alarms = (f"{group.false_alarms} in {group.surface_flights}" if has_decisions
                  else "—")
        print(f"{group.name:<14}{len(done):>7}/{n:<2}  {_spread(rms):<18}{_spread(alt):<18}"
              f"{share:>11}{violations:>11}{band:>11}{declared:>14}"
              f"{_spread(group.delays, '{:.2f}'):>20}{alarms:>14}")
    if not faulty:
        return
    print(f"{'run':<14}{'surface':<10}{'declared ≤3 s':>14}{'isolated':>10}"
          f"{'f̂ in band':>11}{'declared fault f̂ in band':>26}")
    for group in groups.values():
        n = len(group.runs)
        for surface, c in group.surfaces.items():
            dec = f"{c['declared']}/{n}" if has_decisions else "—"
            iso = f"{c['isolated']}/{n}" if has_decisions else "—"
            fault = f"{c['fault']}/{n}" if has_decisions else "—"
            print(f"{group.name:<14}{surface:<10}{dec:>14}{iso:>10}{c['raw']:>8}/{n:<2}"
                  f"{fault:>26}")


def figure(groups: dict[str, Group], path: Path, title: str) -> None:
    """Save the seed-to-seed spread: path RMS, altitude error max, detection delay."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("path error RMS after capture [m]",
               lambda g: [r["path_error_m"]["rms"] for r in g.runs
                          if r["status"] == "completed" and r.get("path_error_m")]),
              ("altitude error max after capture [m]",
               lambda g: [r["altitude_error_m"]["max"] for r in g.runs
                          if r["status"] == "completed" and r.get("altitude_error_m")]),
              ("detection delay of each declared fault [s]", lambda g: g.delays)]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    names = list(groups)
    rng = np.random.default_rng(0)  # horizontal jitter only
    for ax, (label, values) in zip(axes, panels, strict=True):
        data = [values(groups[n]) for n in names]
        for i, vals in enumerate(data, start=1):
            if vals:
                ax.boxplot([vals], positions=[i], widths=0.5, showfliers=False)
                ax.plot(i + rng.uniform(-0.12, 0.12, len(vals)), vals, "o", ms=4, alpha=0.7)
            else:
                ax.text(i, 0.5, "none", ha="center", transform=ax.get_xaxis_transform())
        ax.set_xticks(range(1, len(names) + 1), names, rotation=20)
        ax.set_xlim(0.5, len(names) + 0.5)
        ax.set_title(label, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    n_seeds = max((len(g.runs) for g in groups.values()), default=0)
    fig.suptitle(f"{title}: spread over {n_seeds} seeds (dots: one seed each)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    """Fly the study, print the table, save the figure; the exit status of the runs."""
    import flightsim

    args = parse_args(argv)
    scenario = build(args)
    if not args.report_only:
        flightsim.run(scenario, out=args.out, jobs=args.jobs, plots=False, force=True,
                      quiet=True)
    folder = Path(args.out) / scenario.name
    doc = json.loads((folder / "summary.json").read_text())
    groups = tally(folder, doc)
    has_decisions = any(r.get("fault_decisions") for r in doc["runs"])
    last = args.first_seed + args.seeds - 1
    print(f"{scenario.name}: {args.scenario} over seeds {args.first_seed}..{last}, plants "
          f"{', '.join(args.plants)}" + (f", replaced {', '.join(args.replace)}"
                                         if args.replace else ""))
    report(groups, has_decisions, bool(fault_truth(folder, doc)))
    figure(groups, folder / "seed_spread.png", scenario.name)
    print(f"figure: {folder / 'seed_spread.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
