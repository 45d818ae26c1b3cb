"""One run of a scenario: build it, fly it, and (for the command line) write its files.

:func:`fly_run` flies one plant × controller of a scenario in memory (what
:func:`flightsim.simulate` returns); :func:`fly_and_write` also writes the run's CSV and figures
into a run folder (what ``python -m flightsim run`` does for each run, in this process or in a
worker).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.ids import RunId
from flightsim.plots.save import DEFAULT_STYLE, FigureStyle
from flightsim.results.csv import write_history_csv
from flightsim.results.summarise import summarise
from flightsim.results.summary import RunSummary
from flightsim.scenario import ControllerSpec, PlantKind, Scenario, load_scenario
from flightsim.scenario.build import (
    PlantSetup,
    build_guidance,
    build_plan,
    build_setups,
    setup_run,
)
from flightsim.sim.controller import Controller
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import ActuatorLimits
from flightsim.sim.loop import FlightRecord, Progress, fly
from flightsim.sim.qprecord import RecordedQP
from flightsim.sim.status import RunStatus
from guidance.paths import Path as ReferencePath

if TYPE_CHECKING:
    from flightsim.flightgear.live import Live


@dataclass
class FlownRun:
    """One run flown in memory.

    Attributes
    ----------
    run
        Which run.
    summary
        Its summary entry: pending after a flight (see :func:`summary_of`), failed when it
        could not be set up.
    record
        The flight (None when the run could not be set up).
    controller
        The controller it flew (None when it could not be set up).
    limits
        The actuator limits of its plant inputs (None when it could not be set up).
    reference_m
        The reference waypoints (N, 3) of its guidance, or None.
    """

    run: RunId
    summary: RunSummary
    record: FlightRecord | None = None
    controller: Controller | None = None
    limits: ActuatorLimits | None = None
    reference_m: np.ndarray | None = None
    path: ReferencePath | None = None


def pending(run: RunId, spec: ControllerSpec) -> RunSummary:
    """Return the summary entry of a run not flown yet."""
    return RunSummary(name=run.name, plant=run.plant, controller=run.controller,
                      controller_type=spec.type, status=RunStatus.PENDING, seed=run.seed)


def failed(run: RunSummary, reason: str) -> RunSummary:
    """Return ``run``'s entry marked failed at t = 0 with ``reason``."""
    return RunSummary(name=run.name, plant=run.plant, controller=run.controller,
                      controller_type=run.controller_type, status=RunStatus.FAILED,
                      reason=reason, event_time_s=0.0, seed=run.seed)


def fly_run(scenario: Scenario, setup: PlantSetup | str, spec: ControllerSpec, kind: PlantKind,
            *, seed: int | None = None, progress: Progress | None = None,
            live: Live | None = None) -> FlownRun:
    """Fly one run in memory; a run that cannot be set up comes back failed with the reason.

    ``setup`` is what :func:`flightsim.scenario.build.build_setups` gave for ``kind``: the
    setup, or why it failed. ``seed`` is the run's (:attr:`RunId.seed`: one of the scenario's
    ``seeds``; None for a scenario with a single ``seed``): it seeds every random draw of the
    run and names it ``<plant>-<controller>-s<seed>``. ``live`` streams it to FlightGear
    and/or holds it to wall-clock time (:class:`flightsim.flightgear.live.Live`).
    """
    run = RunId(kind.value, spec.name, seed=seed)
    base = pending(run, spec)
    if isinstance(setup, str):
        return FlownRun(run, failed(base, setup))
    try:
        plant, controller, limits = setup_run(scenario, setup, spec, seed)
        plant, pace = live.attach(plant, run.name) if live is not None else (plant, None)
        guided = build_guidance(scenario, plant, controller)
    except Exception as exc:  # a plant that will not build, a design that fails
        return FlownRun(run, failed(base, f"setting up the run failed: {exc}"))
    plan = build_plan(scenario, plant.signal_names, seed)
    try:
        record = fly(plant, controller, plan, guided, progress, pace)
    except FlightsimError as exc:  # a history too large to hold: refused before flying
        return FlownRun(run, failed(base, str(exc)))
    reference = guided.law.waypoints_m if guided is not None else None
    path = guided.path if guided is not None else None
    return FlownRun(run, base, record, controller, limits, reference, path)


def summary_of(scenario: Scenario, flown: FlownRun, csv_name: str | None = None,
               plot_name: str | None = None) -> RunSummary:
    """Return the summary entry of a flown run (its files named when they were written)."""
    if flown.record is None or flown.controller is None or flown.limits is None:
        return flown.summary
    return summarise(scenario, flown.summary, flown.record, flown.controller, flown.limits,
                     csv_name, plot_name, flown.reference_m, flown.path)


def fly_or_fail(scenario: Scenario, setup: PlantSetup | str, kind: PlantKind,
                spec: ControllerSpec, folder: Path, *, seed: int | None = None, plots: bool,
                progress: Progress | None = None, style: FigureStyle = DEFAULT_STYLE,
                live: Live | None = None
                ) -> tuple[RunSummary, TimeHistory | None, np.ndarray | None]:
    """Fly one run (``seed``, ``live`` as for :func:`fly_run`); write its CSV and figures.

    ``progress`` is called with the simulated time at every controller step (a progress bar's
    reporter, :mod:`flightsim.progress`); ``style`` is the figures' file format and resolution.

    Returns
    -------
    tuple
        The run's summary entry, its time history (only the columns the scenario-level results
        need; None when it could not be set up) and its reference waypoints (None without
        guidance).
    """
    name = RunId(kind.value, spec.name, seed=seed).name
    flown = fly_run(scenario, setup, spec, kind, seed=seed, progress=progress, live=live)
    record, controller, limits = flown.record, flown.controller, flown.limits
    if record is None or controller is None or limits is None:
        return flown.summary, None, None
    csv_name = f"{name}.csv"
    try:
        write_history_csv(record.history, folder / csv_name)
    except OSError as exc:  # a full disk: this run failed, its metrics kept, the next ones go on
        reason = f"cannot write {csv_name}: {exc.strerror or exc}"
        summary = replace(summary_of(scenario, flown), status=RunStatus.FAILED, reason=reason)
        return summary, record.history.select(_kept_columns(scenario)), flown.reference_m
    plot_name = _run_figures(scenario, spec, folder, name, record, controller, limits,
                             style) if plots else None
    summary = summary_of(scenario, flown, csv_name, plot_name)
    fraction = summary.path_fraction_flown
    if summary.status is RunStatus.COMPLETED and fraction is not None and fraction < 1.0 \
            and flown.path is not None:
        from tqdm.auto import tqdm

        tqdm.write(f"warning: {name}: the flight ended before the path's end: "  # bars kept whole
                   f"{100.0 * fraction:.1f} % of the path flown "
                   f"({fraction * flown.path.length_m / 1000.0:.1f} of "
                   f"{flown.path.length_m / 1000.0:.1f} km)", file=sys.stderr)
    return summary, record.history.select(_kept_columns(scenario)), flown.reference_m


def _kept_columns(scenario: Scenario) -> list[str]:
    """Columns the scenario-level results need (comparison, path and overlay figures).

    The rest of a run's history is in its CSV; keeping only these keeps every process's memory
    (and what a worker sends back) small.
    """
    from flightsim.results.flight_metrics import COMPARED_EXTRAS, OVERLAY_SIGNALS, POSITION_COLUMNS

    cvs = [cv for spec in scenario.controllers for cv in spec.cvs]
    return [*POSITION_COLUMNS, *COMPARED_EXTRAS, *OVERLAY_SIGNALS, *cvs,
            *(f"sp_{cv}" for cv in cvs), "ref_north_m", "ref_east_m", "ref_alt_m"]


def _run_figures(scenario: Scenario, spec: ControllerSpec, folder: Path, name: str,
                 flight: FlightRecord, controller: Controller, limits: ActuatorLimits,
                 style: FigureStyle) -> str | None:
    """Draw one run's own figures; return the main one's file name (None if none was drawn)."""
    from flightsim.plots.scenario import run_tasks, scenario_faults

    names = []
    faults = scenario_faults(scenario)
    if scenario.guidance is None:
        from flightsim.plots.run import plot_run

        try:
            plot_run(flight.history, controller, limits, folder / f"{name}{style.suffix}",
                     title=f"{scenario.name}: {name} ({flight.status.value})", faults=faults,
                     dpi=style.dpi)
            names.append(f"{name}{style.suffix}")
        except Exception as exc:  # a plot must not lose a run's results
            print(f"warning: {name}: plot failed: {exc}", file=sys.stderr)
    guided = scenario.guidance is not None  # the run's controller by spec, not by its name
    names += draw_all(run_tasks(folder, name, flight.history, guided=guided,
                                dt_s=spec.dt_s if guided else None, limits=scenario.limits,
                                faults=faults, style=style))
    return names[0] if names else None


def draw(task: tuple[Any, tuple[Any, ...], dict[str, Any]]) -> str | None:
    """Draw one figure task; return its file name, or None when it failed (a worker task too)."""
    fn, args, kwargs = task
    try:
        return Path(fn(*args, **kwargs)).name
    except Exception:  # a figure must not lose the results; the caller reports the gap
        return None


def draw_all(tasks: list[Any], *, jobs: int = 1, folder: Path | None = None) -> list[str]:
    """Draw figure tasks; warn about the ones that failed.

    With ``jobs`` ≥ 2 a forked child shares them, each process taking the next as it is free
    (:func:`flightsim.forked.split_map`; ``folder``: where they are written, cleaned of a dead
    child's temporary files).
    """
    from flightsim.forked import split_map

    names = split_map(draw, tasks, jobs=jobs, folder=folder)
    for (_, args, _), name in zip(tasks, names, strict=True):
        if name is None:
            print(f"warning: figure {Path(args[-1]).name} failed", file=sys.stderr)
    return [n for n in names if n is not None]


def record_qps(path: Path) -> dict[str, list[RecordedQP]]:
    """Fly every run of a scenario file and return the QPs its controllers solved.

    Nothing is written (no output folder, no plots). Runs whose controllers solve no QP (LQR, an
    unconstrained MPC, or a run that could not be set up) map to an empty list.

    Parameters
    ----------
    path
        Scenario YAML file.

    Returns
    -------
    dict
        Run name (``<plant>-<controller>``, ``-s<seed>`` with seeds) → every QP the MPC loops
        actually invoked, in solve order (not the steps where the unconstrained optimum met
        the constraints).

    Raises
    ------
    ScenarioError
        When the scenario is invalid.
    """
    scenario = load_scenario(path)
    setups = build_setups(scenario)
    specs = {spec.name: spec for spec in scenario.controllers}
    out: dict[str, list[RecordedQP]] = {}
    for run in scenario.run_ids:
        setup, spec = setups[PlantKind(run.plant)], specs[run.controller]
        out[run.name] = []
        if isinstance(setup, str):
            continue
        try:
            plant, controller, _ = setup_run(scenario, setup, spec, run.seed)
        except Exception:  # the same runs fail in ``run``; nothing to record
            continue
        recorder = controller.record_qps(run.name)
        # with the scenario's guidance, as the run flies: without it a guided scenario holds
        # trim and its constraints never become active
        fly(plant, controller, build_plan(scenario, plant.signal_names, run.seed),
            build_guidance(scenario, plant, controller))
        out[run.name] = recorder.records
    return out
