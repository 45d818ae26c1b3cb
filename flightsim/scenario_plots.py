"""The plots of a whole scenario, drawn after its runs (``flightsim.flight_plots``).

With guidance: the 3-D path, the ground track and the altitude of every run against the
reference; per run its CVs against the setpoints, its inputs and increments against the limits,
and its fault estimates against the truth; the linear-versus-JSBSim overlay of each controller
and the efficient-versus-integral-action overlay on each plant. Without guidance, the fault
estimates of the runs that have them (the per-run PNG of :mod:`flightsim.plots` covers the rest).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from flightsim import flight_plots as fp
from flightsim.flight_metrics import loe_surfaces
from flightsim.limits import ActuatorLimit
from flightsim.results import RunStatus, RunSummary, TimeHistory
from flightsim.scenario import ControllerType, PlantKind, Scenario

#: Signals drawn in the overlays, when the runs have them.
OVERLAY_SIGNALS = ("path_error_m", "alt_m", "airspeed_mps", "theta_rad", "phi_rad", "beta_rad",
                   "u_elevator", "u_aileron")


def plot_scenario(scenario: Scenario, folder: Path, runs: Sequence[RunSummary],
                  histories: Mapping[str, TimeHistory], reference_m: np.ndarray | None
                  ) -> list[str]:
    """Write the scenario's plots into ``folder``; return their file names."""
    done = {r.name: histories[r.name] for r in runs
            if r.name in histories and r.status is not RunStatus.FAILED
            and histories[r.name].t_s.size > 1}
    if not done:
        return []
    written: list[Path] = []
    name = scenario.name
    if scenario.guidance is not None:
        written += [
            fp.plot_path_3d(done, folder / "path_3d.png", reference_points_m=reference_m,
                            title=f"{name}: 3-D path"),
            fp.plot_ground_track(done, folder / "ground_track.png",
                                 reference_points_m=reference_m,
                                 title=f"{name}: ground track"),
            fp.plot_altitude(done, folder / "altitude.png", reference_points_m=reference_m,
                             title=f"{name}: altitude"),
        ]
        limits = _limits(scenario)
        for run, h in done.items():
            spec = next(c for c in scenario.controllers if run.endswith(f"-{c.name}"))
            written.append(fp.plot_cvs(h, folder / f"{run}-cvs.png", title=f"{run}: CVs"))
            written.append(fp.plot_inputs(h, folder / f"{run}-inputs.png", dt_s=spec.dt_s,
                                          limits=limits, title=f"{run}: inputs"))
        written += _overlays(scenario, folder, done, reference_m)
    for run, h in done.items():
        if loe_surfaces(h):
            written.append(fp.plot_loe(h, folder / f"{run}-loe.png",
                                       title=f"{run}: fault estimates"))
    return [p.name for p in written]


def _limits(scenario: Scenario) -> dict[str, ActuatorLimit]:
    return {lim.surface: lim for lim in scenario.limits}


def _overlays(scenario: Scenario, folder: Path, done: Mapping[str, TimeHistory],
              reference_m: np.ndarray | None) -> list[Path]:
    out: list[Path] = []
    any_h = next(iter(done.values()))
    signals = [s for s in OVERLAY_SIGNALS if s in any_h or s in fp.DERIVED_SIGNALS]
    for spec in scenario.controllers:
        pair = {plant.value: done.get(f"{plant.value}-{spec.name}")
                for plant in (PlantKind.LINEAR, PlantKind.JSBSIM)}
        if all(h is not None for h in pair.values()):
            out.append(fp.plot_overlay(
                {k: v for k, v in pair.items() if v is not None}, signals,
                folder / f"overlay-{spec.name}-linear-vs-jsbsim.png",
                reference_points_m=reference_m, title=f"{spec.name}: linear vs JSBSim"))
    first = {kind: next((c for c in scenario.controllers if c.type is kind), None)
             for kind in (ControllerType.EMPC, ControllerType.IMPC)}
    empc, impc = first[ControllerType.EMPC], first[ControllerType.IMPC]
    if empc is None or impc is None:
        return out
    for plant in scenario.plants:
        a = done.get(f"{plant.value}-{empc.name}")
        b = done.get(f"{plant.value}-{impc.name}")
        if a is not None and b is not None:
            out.append(fp.plot_overlay(
                {empc.name: a, impc.name: b}, signals,
                folder / f"overlay-{plant.value}-{empc.name}-vs-{impc.name}.png",
                reference_points_m=reference_m,
                title=f"{plant.value}: {empc.name} vs {impc.name}"))
    return out
