"""The figures of a scenario as independent tasks (``flightsim.plots.flight``).

Per run (:func:`run_figure_tasks`, drawn right after the run by the process that flew it): with
guidance, its CVs against the setpoints and its inputs and increments against the limits; with
estimates, f̂ against the truth (without guidance the per-run PNG of :mod:`flightsim.plots.run`
covers CVs and inputs). After all runs (:func:`figure_tasks`, with guidance): the 3-D path, the
ground track and the altitude of every run against the reference, the linear-versus-JSBSim
overlay of each controller and the efficient-versus-integral-action overlay on each plant.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.plots import flight as fp
from flightsim.results.flight_metrics import OVERLAY_SIGNALS, loe_surfaces
from flightsim.results.summary import RunSummary
from flightsim.scenario import ControllerType, PlantKind, Scenario
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import ActuatorLimit
from flightsim.sim.status import RunStatus

#: Sample spacing of the histories the path-based figures use (the path error needs the nearest
#: point of the polyline for every sample drawn; 0.1 s is ~15 m of flight, below a line width).
PATH_SAMPLE_S = 0.1



#: One figure to draw: (function, positional arguments, keyword arguments).
FigureTask = tuple[Callable[..., Path], tuple[Any, ...], dict[str, Any]]


def run_figure_tasks(scenario: Scenario, folder: Path, run: str, h: TimeHistory
                     ) -> list[FigureTask]:
    """Return one run's own figures (drawn by the process that flew it)."""
    if h.t_s.size < 2:
        return []
    tasks: list[FigureTask] = []
    if scenario.guidance is not None:
        spec = next(c for c in scenario.controllers if run.endswith(f"-{c.name}"))
        tasks.append((fp.plot_cvs, (h, folder / f"{run}-cvs.png"), {"title": f"{run}: CVs"}))
        tasks.append((fp.plot_inputs, (h, folder / f"{run}-inputs.png"),
                      {"dt_s": spec.dt_s, "limits": _limits(scenario),
                       "title": f"{run}: inputs"}))
    if loe_surfaces(h):
        tasks.append((fp.plot_loe, (h, folder / f"{run}-loe.png"),
                      {"title": f"{run}: fault estimates"}))
    if any(n.startswith("ma_u_") for n in h.names):
        tasks.append((fp.plot_filtered_inputs, (h, folder / f"{run}-filtered-inputs.png"),
                      {"title": f"{run}: moving-average-filtered inputs"}))
    return tasks


def figure_tasks(scenario: Scenario, folder: Path, runs: Sequence[RunSummary],
                 histories: Mapping[str, TimeHistory], reference_m: np.ndarray | None
                 ) -> list[FigureTask]:
    """Return the figures of the whole scenario (with guidance: paths and overlays)."""
    done = {r.name: histories[r.name] for r in runs
            if r.name in histories and r.status is not RunStatus.FAILED
            and histories[r.name].t_s.size > 1}
    if not done or scenario.guidance is None:
        return []
    name = scenario.name
    coarse = {run: _every(h, PATH_SAMPLE_S) for run, h in done.items()}
    ref = {"reference_points_m": reference_m}
    tasks: list[FigureTask] = [
        (fp.plot_path_3d, (coarse, folder / "path_3d.png"),
         {**ref, "title": f"{name}: 3-D path"}),
        (fp.plot_ground_track, (coarse, folder / "ground_track.png"),
         {**ref, "title": f"{name}: ground track"}),
        (fp.plot_altitude, (coarse, folder / "altitude.png"),
         {**ref, "title": f"{name}: altitude"}),
    ]
    return tasks + _overlays(scenario, folder, coarse, reference_m)


def _every(h: TimeHistory, spacing_s: float) -> TimeHistory:
    """Return every sample of ``h`` about ``spacing_s`` apart (and the last one)."""
    if h.t_s.size < 3:
        return h
    step = max(1, int(round(spacing_s / float(h.t_s[1] - h.t_s[0]))))
    keep = np.arange(0, h.t_s.size, step)
    if keep[-1] != h.t_s.size - 1:
        keep = np.append(keep, h.t_s.size - 1)
    return TimeHistory(t_s=h.t_s[keep], names=h.names, data=h.data[keep])


def _limits(scenario: Scenario) -> dict[str, ActuatorLimit]:
    return {lim.surface: lim for lim in scenario.limits}


def _overlays(scenario: Scenario, folder: Path, done: Mapping[str, TimeHistory],
              reference_m: np.ndarray | None) -> list[FigureTask]:
    out: list[FigureTask] = []
    any_h = next(iter(done.values()))
    signals = [s for s in OVERLAY_SIGNALS if s in any_h or s in fp.DERIVED_SIGNALS]
    for spec in scenario.controllers:
        pair = {plant.value: done.get(f"{plant.value}-{spec.name}")
                for plant in (PlantKind.LINEAR, PlantKind.JSBSIM)}
        if all(h is not None for h in pair.values()):
            out.append((fp.plot_overlay, (
                {k: v for k, v in pair.items() if v is not None}, signals,
                folder / f"overlay-{spec.name}-linear-vs-jsbsim.png"),
                {"reference_points_m": reference_m,
                 "title": f"{spec.name}: linear vs JSBSim"}))
    first = {kind: next((c for c in scenario.controllers if c.type is kind), None)
             for kind in (ControllerType.EMPC, ControllerType.IMPC)}
    empc, impc = first[ControllerType.EMPC], first[ControllerType.IMPC]
    if empc is None or impc is None:
        return out
    for plant in scenario.plants:
        a = done.get(f"{plant.value}-{empc.name}")
        b = done.get(f"{plant.value}-{impc.name}")
        if a is not None and b is not None:
            out.append((fp.plot_overlay, (
                {empc.name: a, impc.name: b}, signals,
                folder / f"overlay-{plant.value}-{empc.name}-vs-{impc.name}.png"),
                {"reference_points_m": reference_m,
                 "title": f"{plant.value}: {empc.name} vs {impc.name}"}))
    return out
