"""The figures of a scenario as independent tasks (``flightsim.plots.flight``).

Per run (:func:`run_figure_tasks`, drawn right after the run by the process that flew it): with
guidance, its CVs against the setpoints and its inputs and increments against the limits; with
estimates, f̂ against the truth; with disturbances or a filter's disturbance states, w and ŵ
(without guidance the per-run PNG of :mod:`flightsim.plots.run` covers CVs and inputs). After
all runs (:func:`figure_tasks`, with guidance): the 3-D path, the
ground track and the altitude of every run against the reference, the linear-versus-JSBSim
overlay of each controller and the efficient-versus-integral-action overlay on each plant.

The work is done by :func:`run_tasks` and :func:`scenario_tasks`, which take plain data (names,
controller steps, limits, the controllers' ``(name, type)`` and the plants' names);
:func:`run_figure_tasks` and :func:`figure_tasks` read those from a scenario (anything shaped
like :class:`flightsim.scenario.Scenario`, see :class:`ScenarioLike`; this module does not
import the scenario package).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from flightsim.plots import flight as fp
from flightsim.plots.disturbance import disturbance_targets, plot_disturbances
from flightsim.plots.save import DEFAULT_STYLE, FigureStyle
from flightsim.plots.style import FaultMark, fault_marks
from flightsim.results.flight_metrics import OVERLAY_SIGNALS, loe_surfaces
from flightsim.results.summary import RunSummary
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import ActuatorLimits
from flightsim.sim.status import RunStatus

__all__ = ["PATH_SAMPLE_S", "FigureTask", "ScenarioLike", "figure_tasks", "run_figure_tasks",
           "run_tasks", "scenario_tasks"]

#: Sample spacing of the histories the path-based figures use (the path error needs the nearest
#: point of the polyline for every sample drawn; 0.1 s is ~15 m of flight, below a line width).
PATH_SAMPLE_S = 0.1
#: Plant names of the linear-versus-JSBSim overlay, in legend order.
_PLANT_PAIR = ("linear", "jsbsim")


class ControllerLike(Protocol):
    """What the figure tasks read of a controller (:class:`flightsim.scenario.ControllerSpec`)."""

    @property
    def name(self) -> str:
        """Controller name (runs are named ``<plant>-<name>``)."""
        ...

    @property
    def type(self) -> str:
        """Controller type (``"empc"``, ``"impc"``, ...)."""
        ...

    @property
    def dt_s(self) -> float:
        """Controller step, s."""
        ...


class ScenarioLike(Protocol):
    """What the figure tasks read of a scenario (:class:`flightsim.scenario.Scenario`)."""

    @property
    def name(self) -> str:
        """Scenario name (figure titles)."""
        ...

    @property
    def guidance(self) -> object | None:
        """The guidance spec, or None (no path figures)."""
        ...

    @property
    def controllers(self) -> Sequence[ControllerLike]:
        """Controller specs, in scenario order."""
        ...

    @property
    def plants(self) -> Sequence[str]:
        """Plant names (``"linear"``, ``"jsbsim"``), in scenario order."""
        ...

    @property
    def limits(self) -> ActuatorLimits:
        """The scenario's actuator limits (drawn on the input figures)."""
        ...

    @property
    def faults(self) -> Sequence[Any]:
        """Fault specs (each with ``t_s`` and ``surface``), marked on the time axes."""
        ...


def scenario_faults(scenario: ScenarioLike) -> list[FaultMark]:
    """Return the scenario's fault marks: one per fault time, naming its surfaces."""
    return fault_marks((f.t_s, f.surface) for f in scenario.faults)


#: One figure to draw: (function, positional arguments, keyword arguments).
FigureTask = tuple[Callable[..., Path], tuple[Any, ...], dict[str, Any]]


def run_tasks(folder: Path, run: str, h: TimeHistory, *, guided: bool,
              dt_s: float | Mapping[str, float] | None = None,
              limits: ActuatorLimits | None = None, faults: Sequence[FaultMark] = (),
              style: FigureStyle = DEFAULT_STYLE) -> list[FigureTask]:
    """Return one run's own figures from plain data.

    Parameters
    ----------
    folder
        Output folder of the PNGs.
    run
        Run name (``<plant>-<controller>``), the PNGs' prefix.
    h
        The run's time history.
    guided
        Whether the run flew under guidance (adds the CVs and inputs figures).
    dt_s
        Controller step of the run, s (the increments' rate lines of the inputs figure).
    limits
        Actuator limits drawn on the inputs figure (None: the F-16's).
    faults
        Fault marks ``(t_s, label)`` drawn on every time axis.
    style
        File format and resolution.

    Returns
    -------
    list of FigureTask
        ``(function, args, kwargs)`` per figure; ``args[1]`` is the file's path.
    """
    if h.t_s.size < 2:
        return []
    tasks: list[FigureTask] = []
    common = {"dpi": style.dpi, "faults": list(faults)}

    def task(fn: Callable[..., Path], what: str, **kwargs: Any) -> FigureTask:
        return (fn, (h, folder / f"{run}-{what}{style.suffix}"), {**common, **kwargs})

    if guided:
        tasks.append(task(fp.plot_cvs, "cvs", title=f"{run}: CVs"))
        tasks.append(task(fp.plot_inputs, "inputs", dt_s=dt_s, limits=limits,
                          title=f"{run}: inputs"))
    if loe_surfaces(h):
        tasks.append(task(fp.plot_loe, "loe", title=f"{run}: fault estimates"))
    if any(n.startswith("ma_u_") for n in h.names):
        tasks.append(task(fp.plot_filtered_inputs, "filtered-inputs",
                          title=f"{run}: moving-average-filtered inputs"))
    if disturbance_targets(h):
        tasks.append(task(plot_disturbances, "disturbances",
                          title=f"{run}: disturbances and their estimates"))
    return tasks


def run_figure_tasks(scenario: ScenarioLike, folder: Path, run: str, h: TimeHistory, *,
                     style: FigureStyle = DEFAULT_STYLE) -> list[FigureTask]:
    """Return one run's own figures (drawn by the process that flew it).

    Parameters
    ----------
    scenario
        The scenario (its guidance, controllers and limits are read).
    folder
        Output folder of the PNGs.
    run
        Run name, ``<plant>-<controller>``.
    h
        The run's time history.
    style
        File format and resolution.

    Returns
    -------
    list of FigureTask
        See :func:`run_tasks`.
    """
    guided = scenario.guidance is not None
    dt_s = None
    if guided:
        dt_s = next(c for c in scenario.controllers if run.endswith(f"-{c.name}")).dt_s
    return run_tasks(folder, run, h, guided=guided, dt_s=dt_s, limits=_limits(scenario),
                     faults=scenario_faults(scenario), style=style)


def scenario_tasks(name: str, folder: Path, runs: Sequence[RunSummary],
                   histories: Mapping[str, TimeHistory], reference_m: np.ndarray | None, *,
                   controllers: Sequence[tuple[str, str]], plants: Sequence[str],
                   faults: Sequence[FaultMark] = (), style: FigureStyle = DEFAULT_STYLE
                   ) -> list[FigureTask]:
    """Return the figures of a whole guided scenario from plain data: paths and overlays.

    Parameters
    ----------
    name
        Scenario name (figure titles).
    folder
        Output folder of the PNGs.
    runs
        The runs' summaries (failed runs are left out).
    histories
        ``{run: history}``.
    reference_m
        Reference polyline N×3 (north_m, east_m, alt_m), or None.
    controllers
        ``(name, type)`` of each controller, in scenario order (type ``"empc"``/``"impc"``
        picks the pair of the efficient-versus-integral-action overlay).
    plants
        Plant names (``"linear"``, ``"jsbsim"``), in scenario order.
    faults
        Fault marks ``(t_s, label)`` drawn on every time axis.
    style
        File format and resolution.

    Returns
    -------
    list of FigureTask
        ``(function, args, kwargs)`` per figure; none when no run has a history.
    """
    done = {r.name: histories[r.name] for r in runs
            if r.name in histories and r.status is not RunStatus.FAILED
            and histories[r.name].t_s.size > 1}
    if not done:
        return []
    coarse = {run: _every(h, PATH_SAMPLE_S) for run, h in done.items()}
    ref = {"reference_points_m": reference_m, "faults": list(faults), "dpi": style.dpi}
    tasks: list[FigureTask] = [
        (fp.plot_path_3d, (coarse, folder / f"path_3d{style.suffix}"),
         {**ref, "title": f"{name}: 3-D path"}),
        (fp.plot_ground_track, (coarse, folder / f"ground_track{style.suffix}"),
         {**ref, "title": f"{name}: ground track"}),
        (fp.plot_altitude, (coarse, folder / f"altitude{style.suffix}"),
         {**ref, "title": f"{name}: altitude"}),
    ]
    return tasks + _overlays(folder, coarse, ref, controllers, plants, style.suffix)


def figure_tasks(scenario: ScenarioLike, folder: Path, runs: Sequence[RunSummary],
                 histories: Mapping[str, TimeHistory], reference_m: np.ndarray | None, *,
                 style: FigureStyle = DEFAULT_STYLE) -> list[FigureTask]:
    """Return the figures of the whole scenario (with guidance: paths and overlays).

    Parameters
    ----------
    scenario
        The scenario (its name, guidance, controllers and plants are read).
    folder
        Output folder of the PNGs.
    runs
        The runs' summaries.
    histories
        ``{run: history}``.
    reference_m
        Reference polyline N×3, or None.
    style
        File format and resolution.

    Returns
    -------
    list of FigureTask
        See :func:`scenario_tasks`; none without guidance.
    """
    if scenario.guidance is None:
        return []
    return scenario_tasks(scenario.name, folder, runs, histories, reference_m,
                          controllers=[(c.name, str(c.type)) for c in scenario.controllers],
                          plants=[str(p) for p in scenario.plants],
                          faults=scenario_faults(scenario), style=style)


def _every(h: TimeHistory, spacing_s: float) -> TimeHistory:
    """Return every sample of ``h`` about ``spacing_s`` apart (and the last one)."""
    if h.t_s.size < 3:
        return h
    step = max(1, int(round(spacing_s / float(h.t_s[1] - h.t_s[0]))))
    keep = np.arange(0, h.t_s.size, step)
    if keep[-1] != h.t_s.size - 1:
        keep = np.append(keep, h.t_s.size - 1)
    return TimeHistory(t_s=h.t_s[keep], names=h.names, data=h.data[keep])


def _limits(scenario: ScenarioLike) -> ActuatorLimits:
    return scenario.limits


def _overlays(folder: Path, done: Mapping[str, TimeHistory], common: Mapping[str, Any],
              controllers: Sequence[tuple[str, str]], plants: Sequence[str], suffix: str
              ) -> list[FigureTask]:
    out: list[FigureTask] = []
    any_h = next(iter(done.values()))
    signals = [s for s in OVERLAY_SIGNALS if s in any_h or s in fp.DERIVED_SIGNALS]
    for controller, _ in controllers:
        pair = {plant: done.get(f"{plant}-{controller}") for plant in _PLANT_PAIR}
        if all(h is not None for h in pair.values()):
            out.append((fp.plot_overlay, (
                {k: v for k, v in pair.items() if v is not None}, signals,
                folder / f"overlay-{controller}-linear-vs-jsbsim{suffix}"),
                {**common, "title": f"{controller}: linear vs JSBSim"}))
    empc = next((c for c, kind in controllers if kind == "empc"), None)
    impc = next((c for c, kind in controllers if kind == "impc"), None)
    if empc is None or impc is None:
        return out
    for plant in plants:
        a = done.get(f"{plant}-{empc}")
        b = done.get(f"{plant}-{impc}")
        if a is not None and b is not None:
            out.append((fp.plot_overlay, (
                {empc: a, impc: b}, signals,
                folder / f"overlay-{plant}-{empc}-vs-{impc}{suffix}"),
                {**common, "title": f"{plant}: {empc} vs {impc}"}))
    return out
