"""The fault-decision layer's trade-off over seeds: detections against false alarms per setting.

    python benchmarks/decision_sweep.py SCENARIO [--seeds N] [--controllers empc impc]
        [--plant jsbsim] [--variant NAME=FAULTS_YAML ...] [--grid KEY=V1,V2 ...] [--out DIR]

Flies SCENARIO (a file) once per controller, seed 1 … N and variant — by default ``faults``
(the scenario's own) and ``none`` (``faults: []``) — recording at every decision sample the
window fit each loop's :class:`controllers.fdd.decision.FaultDecider` is given (ĝ, its noise,
held, Û_f's mean and RMS, the motion fit, f̂), cached in ``DIR/logs/``. Then it replays those
samples through a fresh decider for every combination of the ``--grid`` settings (keys of
``DecisionSettings``: ``min_loss``, ``false_alarms_per_h``, ``calibrate_s``, ``sigma_floor``,
``max_residual``, ``memory_s``; ``watch`` as input names joined by ``+``, ``all`` for every
input) and prints per setting and controller: the faulty surfaces declared within 3 s of their
onset and with the true type (seeds), the declared fault's estimate (mean f̂ since the
declaration) within ±0.1 of the true LOE from 5 s after the onset to the end, and every false
declaration (before the onset or on a healthy surface) over all variants' surface-flights.

The replay is exact only when the decisions do not act on the flight: the scenario's loops must
have ``reconfigure: always`` (checked). A tuning instrument: the shipped scenario's settings come
from here, and ``benchmarks/seed_study.py`` then measures them in real flights.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import statistics
import sys
from collections.abc import Sequence
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import numpy as np
import yaml

FIELDS = ("gain", "residual", "held", "mean_effective", "rms_effective", "ac_gain",
          "ac_residual", "loe")
WITHIN_S, SETTLE_S, BAND = 3.0, 5.0, 0.1


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Return the command-line options (module notes)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", type=Path)
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--controllers", nargs="+", default=None)
    p.add_argument("--plant", default="jsbsim")
    p.add_argument("--variant", nargs="*", default=["faults", "none=[]"], metavar="NAME=YAML")
    p.add_argument("--grid", nargs="*", default=[], metavar="KEY=V1,V2")
    p.add_argument("--out", type=Path, default=Path("runs/decision_sweep"))
    p.add_argument("--jobs", type=int, default=2)
    return p.parse_args(argv)


def variants(items: Sequence[str], scenario: Any) -> dict[str, list[dict[str, Any]]]:
    """Return variant name → its faults list (``faults``: the scenario's own)."""
    own = scenario.to_dict().get("faults", [])
    out = {}
    for item in items:
        name, _, text = item.partition("=")
        out[name] = own if not text else list(yaml.safe_load(text) or [])
    return out


def fly(job: tuple[str, str, int, str, list[dict[str, Any]], str]) -> str:
    """Fly one run and save its decision samples; return the log's path (cached)."""
    scenario_path, plant, seed, controller, faults, path = job
    if os.path.exists(path):
        return path
    import flightsim
    import flightsim.scenario.build as build

    deciders: list[Any] = []
    # the pool's processes fly several runs: wrap the module's own function, once
    original = build.__dict__.setdefault("_unrecorded_decider", build._decider)

    def recording(fdd: Any, estimator: Any, dt_s: float, travel: np.ndarray,
                  inputs: Sequence[str]) -> Any:
        decider = original(fdd, estimator, dt_s, travel, inputs)
        if decider is not None:
            decider.names, decider.samples = tuple(inputs), []
            update = decider.update

            def update_and_record(t_s: float, **fit: Any) -> Any:
                if decider._k % decider.settings.every == 0:
                    decider.samples.append([t_s, *(np.asarray(fit[k], float) for k in FIELDS)])
                return update(t_s, **fit)

            decider.update = update_and_record
            deciders.append(decider)
        return decider

    build._decider = recording
    scenario = flightsim.load_scenario(scenario_path).replace(faults=faults)
    flight = flightsim.simulate(scenario, plant=plant, controller=controller, seed=seed)
    arrays: dict[str, Any] = {"completed": flight.success}
    for i, d in enumerate(deciders):
        arrays[f"names{i}"] = np.array(d.names)
        arrays[f"t{i}"] = np.array([s[0] for s in d.samples])
        for j, key in enumerate(FIELDS):
            arrays[f"{key}{i}"] = np.array([s[1 + j] for s in d.samples])
        settings = dataclasses.asdict(d.settings)
        arrays[f"settings{i}"] = np.array(yaml.safe_dump(settings))
        arrays[f"dt{i}"] = d.dt_s
    np.savez(path, **arrays)
    return path


def _read(path: str) -> dict[str, Any]:
    """Return a log's arrays, read once (an npz file re-reads an array at every access)."""
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def replay(log: Any, i: int, overrides: dict[str, Any]) -> tuple[list[str], Any, np.ndarray]:
    """Return (input names, the decider after the replay, times) of loop ``i`` of a log."""
    from controllers.fdd.decision import DecisionSettings, FaultDecider

    names = [str(n) for n in log[f"names{i}"]]
    settings = yaml.safe_load(str(log[f"settings{i}"]))
    settings["position_tolerance"] = tuple(settings["position_tolerance"])
    settings["watch"] = tuple(settings["watch"])
    for key, value in overrides.items():
        if key == "watch":
            value = () if value == "all" else tuple(n in value.split("+") for n in names)
        settings[key] = value
    settings["every"] = 1  # the log holds the decision samples only
    t = log[f"t{i}"]
    decider = FaultDecider(len(names), float(t[1] - t[0]), DecisionSettings(**settings))
    estimate = np.zeros((t.size, len(names)))
    columns = {key: log[f"{key}{i}"] for key in FIELDS}
    for k, t_s in enumerate(t):
        fit = {key: columns[key][k] for key in FIELDS}
        fit["held"] = fit["held"] > 0.5
        decider.update(float(t_s), **fit)
        estimate[k] = decider.loe_estimate
    return names, decider, estimate


def evaluate(logs: dict[tuple[str, str, int], Any], truth: dict[str, dict[str, Any]],
             overrides: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Return per controller the counts of one setting over every log."""
    out: dict[str, dict[str, Any]] = {}
    for (variant, controller, _seed), log in logs.items():
        r = out.setdefault(controller, {"seeds": set(), "declared": {}, "isolated": {},
                                        "band": {}, "false": 0, "flights": 0, "delays": []})
        faults = truth[variant]
        n_loops = sum(1 for k in log if k.startswith("names"))
        for i in range(n_loops):
            names, decider, estimate = replay(log, i, overrides)
            t = log[f"t{i}"]
            for j, name in enumerate(names):
                r["flights"] += 1
                at = float(decider.declared_at_s[j])
                fault = faults.get(name)
                if not np.isnan(at) and (fault is None or at < fault["t_s"] - 1e-9):
                    r["false"] += 1
                if fault is None:
                    continue
                key = f"{variant}:{name}"
                if np.isnan(at) or at < fault["t_s"] - 1e-9:
                    continue
                delay = at - fault["t_s"]
                r["delays"].append(delay)
                r["declared"][key] = r["declared"].get(key, 0) + (delay <= WITHIN_S + 1e-9)
                code = int(decider.code[j])
                r["isolated"][key] = r["isolated"].get(key, 0) + (code == fault["code"])
                after = t >= fault["t_s"] + SETTLE_S - 1e-9
                ok = (fault["loe"] is not None and bool(np.any(after))
                      and float(np.max(np.abs(estimate[after, j] - fault["loe"]))) <= BAND)
                r["band"][key] = r["band"].get(key, 0) + ok
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Fly (or reuse) the logs, replay the grid, print the table."""
    import flightsim
    from controllers.fdd.decision import DECISION_CODES

    args = parse_args(argv)
    scenario = flightsim.load_scenario(args.scenario)
    for spec in scenario.controllers:
        for loop in spec.loops:
            d = loop.fdd.decisions if loop.fdd is not None else None
            if d is not None and d.reconfigure.value != "always":
                sys.exit(f"error: {args.scenario}: {spec.name}.{loop.loop.value}.decisions."
                         "reconfigure is not always: the decisions act on the flight, a replay "
                         "would not be exact")
    controllers = args.controllers or [c.name for c in scenario.controllers]
    faults_of = variants(args.variant, scenario)
    (args.out / "logs").mkdir(parents=True, exist_ok=True)
    jobs = [(str(args.scenario), args.plant, seed, c, faults,
             str(args.out / "logs" / f"{name}-{c}-s{seed}.npz"))
            for name, faults in faults_of.items() for seed in range(1, args.seeds + 1)
            for c in controllers]
    with Pool(args.jobs) as pool:
        paths = pool.map(fly, jobs, chunksize=1)
    logs = {(job[5].split("/")[-1].split("-")[0], job[3], job[2]): _read(path)
            for job, path in zip(jobs, paths, strict=True)}
    truth = {name: {f["surface"]: {"t_s": float(f["t_s"]),
                                    "code": DECISION_CODES.get(f.get("type", "loe"), -1),
                                    "loe": f.get("loe") if f.get("type", "loe") == "loe"
                                    else None} for f in faults}
             for name, faults in faults_of.items()}
    grid = {k: [yaml.safe_load(v) for v in vs.split(",")]
            for k, _, vs in (g.partition("=") for g in args.grid)}
    print(f"{args.scenario}: seeds 1..{args.seeds}, {args.plant}, variants "
          f"{', '.join(faults_of)}; declared within {WITHIN_S:g} s / isolated / declared "
          f"fault's estimate within ±{BAND:g} from {SETTLE_S:g} s, per faulty surface (seeds)")
    for combo in itertools.product(*grid.values()) if grid else [()]:
        overrides = dict(zip(grid, combo, strict=True))
        result = evaluate(logs, truth, overrides)
        label = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "as the scenario"
        for controller, r in result.items():
            cells = [f"{key} {r['declared'].get(key, 0)}/{r['isolated'].get(key, 0)}/"
                     f"{r['band'].get(key, 0)}" for key in sorted(
                         {f"{v}:{s}" for v, f in truth.items() for s in f})]
            delay = (f"{statistics.median(r['delays']):.1f} s [max {max(r['delays']):.1f}]"
                     if r["delays"] else "—")
            print(f"{label:<40} {controller:<6} {'  '.join(cells)}  delay {delay}  "
                  f"false {r['false']} in {r['flights']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
