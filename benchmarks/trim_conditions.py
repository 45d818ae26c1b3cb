"""A guided scenario flown at other trim conditions: whether its reference is flyable there.

    python benchmarks/trim_conditions.py [SCENARIO] [--at ALT_M:SPEED_MPS[:RADIUS_M|auto] ...]
                                         [--heading-rad H] [--law NAME] [--fit-duration]
                                         [--plants jsbsim linear]

Flies SCENARIO (a file or a shipped name; default ``helix_faults``) with ``aircraft.trim`` set
to each ``--at`` condition (default: the shipped 3048 m / 152.4 m/s with its 8 km, the issue's
7620 m / 200 m/s with 8 km and with ``auto``, 1500 m / 120 m/s and 9000 m / 220 m/s with
``auto``) and prints per condition the radius flown and its steady bank at the trim airspeed,
then per run: status, path error RMS / max and altitude error max after capture, the share of
guidance steps after capture with the bank command on its limit (``phi_limit_rad``), and the
largest |φ| flown. ``--fit-duration`` ends each flight when the aircraft, at trim airspeed,
would reach the end of the reference (a flight that outlasts its reference is measured against
a finished path: issue 14). ``--law`` flies another guidance law on the same reference.
Nothing is written; the flights run one after another in this process (``flightsim.simulate``).
docs/results.md quotes this script's output.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

import flightsim
from guidance.trajectories import polyline_length_m, steady_bank_rad

DEFAULT_AT = ("3048:152.4:8000", "7620:200:8000", "7620:200:auto", "1500:120:auto",
              "9000:220:auto")


def _condition(text: str) -> tuple[float, float, float | str | None]:
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise argparse.ArgumentTypeError(f"expected ALT_M:SPEED_MPS[:RADIUS_M|auto], got {text!r}")
    radius: float | str | None = None
    if len(parts) == 3:
        radius = parts[2] if parts[2] == "auto" else float(parts[2])
    return float(parts[0]), float(parts[1]), radius


def _scenario(base: dict[str, Any], alt_m: float, speed_mps: float,
              radius: float | str | None, args: argparse.Namespace) -> flightsim.Scenario:
    doc = {**base, "aircraft": {**base["aircraft"]}, "guidance": {**base["guidance"]}}
    doc["aircraft"]["trim"] = {**base["aircraft"]["trim"], "altitude_m": alt_m,
                               "airspeed_mps": speed_mps, "heading_rad": args.heading_rad}
    if radius is not None:
        doc["guidance"]["radius_m"] = radius
    if args.law:
        doc["guidance"]["law"] = args.law
    doc["plants"] = args.plants
    scenario = flightsim.Scenario.build(**doc)
    if args.fit_duration:
        reference = flightsim.simulate(scenario.replace(duration_s=1.0, faults=[], guidance={
            **scenario.to_dict()["guidance"], "capture_s": 0.0}), plant="linear").reference_m
        assert reference is not None
        fitted = math.floor(10.0 * polyline_length_m(reference) / speed_mps) / 10.0
        if fitted < scenario.duration_s:
            faults = [f for f in doc.get("faults", []) if f["t_s"] < fitted]
            scenario = scenario.replace(duration_s=fitted, faults=faults)
    return scenario


def main(argv: Sequence[str] | None = None) -> int:
    """Fly the conditions and print the table."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", nargs="?", default="helix_faults")
    p.add_argument("--at", nargs="+", type=_condition, default=None)
    p.add_argument("--heading-rad", type=float, default=0.0)
    p.add_argument("--law", default=None)
    p.add_argument("--fit-duration", action="store_true")
    p.add_argument("--plants", nargs="+", default=["jsbsim", "linear"])
    args = p.parse_args(argv)
    base = flightsim.load_scenario(args.scenario).to_dict()
    conditions = args.at or [_condition(c) for c in DEFAULT_AT]
    print("| trim | radius flown | steady bank / limit | run | status | path RMS / max [m] | "
          "altitude max [m] | φ_cmd on its limit | max \\|φ\\| [rad] | flight |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for alt_m, speed_mps, radius in conditions:
        try:
            scenario = _scenario(base, alt_m, speed_mps, radius, args)
        except flightsim.FlightsimError as exc:
            print(f"| {alt_m:g} m, {speed_mps:g} m/s | {radius} | refused: {exc} |||||||")
            continue
        g = scenario.guidance
        limit = float(getattr(g, "phi_limit_rad", float("nan")))
        label, bank = "—", f"— / {limit:g} rad"
        if str(getattr(g, "trajectory", "")) == "semi_helix":  # a turn of one radius
            flown = float(g.radius_m)
            label = f"{flown:.0f} m{' (auto)' if g.radius_auto else ''}"
            bank = f"{steady_bank_rad(speed_mps, flown):.3f} / {limit:g} rad"
        for plant in args.plants:
            for c in scenario.controllers:
                t0 = time.perf_counter()
                f = flightsim.simulate(scenario, plant=plant, controller=c.name)
                s = f.summary
                after = f.t_s >= g.capture_s
                on_limit = (float(np.mean(np.abs(f["sp_phi_rad"][after]) >= limit - 1e-9))
                            if "sp_phi_rad" in f.signals else float("nan"))
                pe, ae = s.path_error_m, s.altitude_error_m
                print(f"| {alt_m:g} m, {speed_mps:g} m/s | {label} | {bank} | {plant}-{c.name} | "
                      f"{s.status.value} | {pe.rms:.1f} / {pe.max:.1f} | {ae.max:.1f} | "
                      f"{on_limit:.0%} | {np.max(np.abs(f['phi_rad'])):.3f} | "
                      f"{scenario.duration_s:g} s ({time.perf_counter() - t0:.0f} s wall) |",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
