"""The scenario runner: fly every plant × controller combination and write the results.

``python -m flightsim run FILE`` calls :func:`run_scenario_file`. For each run the plant starts at
trim with healthy surfaces; at every plant step the runner injects the faults that are due, reads
the signals, stops the run if they diverged, runs the controller when its step is due (on the
signals plus seeded sensor noise), clips the command to the actuator limits, records one row and
steps the plant with the held command. A run that diverges or fails stops with its reason and
time; the others go on. Nothing non-finite is ever sent to a plant.

Output folder ``<out>/<scenario name>/``: ``scenario.resolved.yaml`` first, then ``summary.json``
(every run ``"pending"``), rewritten after each run; per run ``<run>.csv`` and ``<run>.png``.
Every file is written atomically, so the folder holds only whole files at any moment.

:func:`record_qps` flies the same runs without writing anything and returns every QP the MPCs
solved (for ``qp-check``).
"""

from __future__ import annotations

import shutil
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flightsim import __version__
from flightsim.errors import FlightsimError, ScenarioError
from flightsim.ids import RunId
from flightsim.progress import ProgressBar
from flightsim.results.csv import write_history_csv
from flightsim.results.files import atomic_write_text
from flightsim.results.summarise import summarise
from flightsim.results.summary import RunSummary, write_summary
from flightsim.results.table import format_run_table
from flightsim.scenario import (
    ControllerSpec,
    PlantKind,
    Scenario,
    dump_resolved,
    load_scenario,
)
from flightsim.scenario.build import (
    PlantSetup,
    build_guidance,
    build_plan,
    build_setups,
    setup_run,
)
from flightsim.sim.controller import Controller
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import LimitSet
from flightsim.sim.loop import FlightRecord, fly
from flightsim.sim.qprecord import RecordedQP
from flightsim.sim.status import RunStatus

if TYPE_CHECKING:  # matplotlib is imported only when figures are drawn
    from flightsim.plots.scenario import FigureTask

__all__ = ["EXIT_BAD_INPUT", "EXIT_OK", "EXIT_RUN_FAILED", "OutputFolderError", "PlantSetup",
           "record_qps", "run_scenario", "run_scenario_file"]

#: Exit statuses: all runs completed / any diverged or failed / bad input (nothing flown).
EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT = 0, 1, 2

RESOLVED_NAME = "scenario.resolved.yaml"
SUMMARY_NAME = "summary.json"
REFERENCE_NAME = "reference.csv"


class OutputFolderError(FlightsimError):
    """An output folder that cannot be used (it exists without --force, or is not a run folder)."""


def run_scenario_file(path: Path, out_dir: Path, plots: bool, force: bool = False,
                      jobs: int | None = 1) -> int:
    """Load a scenario, fly all its runs into ``out_dir/<name>/`` and return the exit status.

    Parameters
    ----------
    path
        Scenario YAML file.
    out_dir
        Parent of the scenario's output folder.
    plots
        Write a PNG per run (also needs ``outputs.plots`` in the scenario).
    force
        Replace an existing output folder (without it, an existing folder is refused).
    jobs
        Processes for the runs and figures (1: all in this one; None: one per core, at most
        one per run).

    Returns
    -------
    int
        0 when every run completed, 1 when any diverged or failed, 2 for bad input (an invalid
        scenario or an unusable output folder; nothing is written).
    """
    try:
        scenario = load_scenario(path)
        folder = prepare_output_folder(Path(out_dir) / scenario.name, force=force)
    except (ScenarioError, OutputFolderError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if jobs is None:
        from flightsim.parallel import default_jobs

        jobs = default_jobs(len(scenario.run_names))
    runs = run_scenario(scenario, folder, plots=plots and scenario.outputs.plots, jobs=jobs)
    print(f"wrote {folder / SUMMARY_NAME}")
    return exit_status(runs)


def exit_status(runs: list[RunSummary]) -> int:
    """Return 0 when every run completed, else 1."""
    ok = all(r.status is RunStatus.COMPLETED for r in runs)
    return EXIT_OK if ok else EXIT_RUN_FAILED


def prepare_output_folder(folder: Path, *, force: bool) -> Path:
    """Create an empty output folder; an existing one is refused, or replaced with ``force``.

    Only a folder that looks like a run folder (it holds summary.json or the resolved scenario)
    or an empty one is replaced, so a mistyped ``--out`` cannot delete unrelated files.
    """
    if folder.exists() or folder.is_symlink():
        if not force:
            raise OutputFolderError(f"output folder {folder} already exists; pass --force to "
                                    "replace it, or choose another --out")
        if not folder.is_dir() or folder.is_symlink():
            raise OutputFolderError(f"{folder} exists and is not a folder; not replacing it")
        is_run = (folder / SUMMARY_NAME).exists() or (folder / RESOLVED_NAME).exists()
        if not is_run and any(folder.iterdir()):
            raise OutputFolderError(f"{folder} is not a flightsim run folder (no {SUMMARY_NAME}); "
                                    "not replacing it")
        shutil.rmtree(folder)
    try:
        folder.mkdir(parents=True)
    except OSError as exc:
        raise OutputFolderError(f"cannot create output folder {folder}: {exc.strerror}") from None
    return folder


def run_scenario(scenario: Scenario, folder: Path, *, plots: bool, jobs: int = 1
                 ) -> list[RunSummary]:
    """Fly every run of ``scenario`` and write its files into the (empty) ``folder``.

    After the runs: with guidance, ``reference.csv`` (the waypoint polyline); with both plants,
    the ``comparison`` of each controller's linear and JSBSim runs in summary.json; the figures;
    and the table of runs on stdout. ``jobs`` > 1 flies the runs and draws the figures in that
    many worker processes (:mod:`flightsim.parallel`; the files are the same).
    """
    atomic_write_text(folder / RESOLVED_NAME, dump_resolved(scenario))
    extra: dict[str, object] = {
        "description": scenario.description, "seed": scenario.seed,
        "source": str(scenario.source) if scenario.source else None,
        "resolved_scenario": RESOLVED_NAME, "flightsim_version": __version__}
    pending = [(p, c) for p in scenario.plants for c in scenario.controllers]
    runs = [_pending(RunId(p.value, c.name), c) for p, c in pending]
    out = _Outcome(runs)
    write_summary(folder / SUMMARY_NAME, scenario.name, runs, finished=False, extra=extra)
    try:
        if jobs > 1 and len(pending) > 1:
            _run_parallel(scenario, folder, pending, out, extra, plots=plots, jobs=jobs)
        else:
            setups = build_setups(scenario)
            for i, (kind, spec) in enumerate(pending):
                out.record(i, fly_or_fail(scenario, setups[kind], kind, spec, folder,
                                          plots=plots))
                _written(scenario, folder, out, extra, i)
            extra.update(_scenario_results(scenario, folder, out))
            if plots:
                extra["plots"] = _draw(_figures(scenario, folder, out), None)
    except KeyboardInterrupt:  # leave a valid summary: finished runs kept, the rest marked
        from flightsim.parallel import remove_temporaries

        remove_temporaries(folder)
        out.runs = [replace(r, status=RunStatus.INTERRUPTED)
                    if r.status is RunStatus.PENDING else r for r in out.runs]
        write_summary(folder / SUMMARY_NAME, scenario.name, out.runs, finished=True,
                      extra=extra)
        raise
    write_summary(folder / SUMMARY_NAME, scenario.name, out.runs, finished=True, extra=extra)
    print()
    print(format_run_table([r.to_json() for r in out.runs]))
    return out.runs


@dataclass
class _Outcome:
    """The runs' results as they come in: summaries, histories, the reference path."""

    runs: list[RunSummary]
    histories: dict[str, TimeHistory] = field(default_factory=dict)
    reference: np.ndarray | None = None

    def record(self, i: int, result: tuple[RunSummary, TimeHistory | None, np.ndarray | None]
               ) -> None:
        summary, history, reference = result
        self.runs[i] = summary
        if history is not None:
            self.histories[summary.name] = history
        if reference is not None and self.reference is None:
            self.reference = reference


def _written(scenario: Scenario, folder: Path, out: _Outcome, extra: dict[str, object],
             i: int) -> None:
    print(_one_line(out.runs[i]))
    write_summary(folder / SUMMARY_NAME, scenario.name, out.runs, finished=False, extra=extra)


def _run_parallel(scenario: Scenario, folder: Path, pending: list[tuple[PlantKind,
                  ControllerSpec]], out: _Outcome, extra: dict[str, object], *, plots: bool,
                  jobs: int) -> None:
    """Fly the runs with this process as one of ``jobs`` workers, then draw the figures.

    The runs are shared by estimated cost (controller steps, JSBSim counted 1.5×): this process
    flies its share while ``jobs − 1`` spawned workers fly the rest (one process less to load
    JSBSim, numba and matplotlib into, which keeps the peak memory down). This process draws a
    progress bar for its own runs (on a terminal); the workers draw none.
    """
    from flightsim import parallel

    mine = _share(scenario, pending, jobs)
    index = {spec.name: j for j, spec in enumerate(scenario.controllers)}
    with parallel.worker_pool(jobs - 1) as pool:
        remote = {i: pool.apply_async(parallel.fly_one, (scenario, kind.value,
                                                         index[spec.name], folder, plots))
                  for i, (kind, spec) in enumerate(pending) if i not in mine}
        if mine:
            kinds = tuple(dict.fromkeys(pending[i][0] for i in mine))
            setups = build_setups(replace(scenario, plants=kinds))
            for i in sorted(mine):
                kind, spec = pending[i]
                out.record(i, fly_or_fail(scenario, setups[kind], kind, spec, folder,
                                          plots=plots))
                _written(scenario, folder, out, extra, i)
        for i, task in remote.items():
            out.record(i, task.get())
            _written(scenario, folder, out, extra, i)
    # The workers are gone before the scenario's figures are drawn here: their memory (JSBSim,
    # numba, a run's history) is not held while this process draws.
    extra.update(_scenario_results(scenario, folder, out))
    if plots:
        extra["plots"] = _draw(_figures(scenario, folder, out), None)


def _share(scenario: Scenario, pending: list[tuple[PlantKind, ControllerSpec]], jobs: int
           ) -> set[int]:
    """Return the runs this process flies: its bin of a greedy split over ``jobs`` bins."""
    cost = [scenario.duration_s / spec.dt_s * (1.5 if kind is PlantKind.JSBSIM else 1.0)
            for kind, spec in pending]
    bins: list[list[int]] = [[] for _ in range(jobs)]
    load = [0.0] * jobs
    for i in sorted(range(len(pending)), key=lambda j: -cost[j]):
        b = min(range(jobs), key=lambda j: load[j])
        bins[b].append(i)
        load[b] += cost[i]
    return set(bins[0])


def _figures(scenario: Scenario, folder: Path, out: _Outcome) -> list[FigureTask]:
    from flightsim.plots.scenario import figure_tasks

    return figure_tasks(scenario, folder, out.runs, out.histories, out.reference)


def _draw(tasks: list[FigureTask], pool: Any) -> list[str]:
    """Draw the figures (in the pool when given); warn about the ones that failed."""
    from flightsim.parallel import draw

    names = pool.map(draw, tasks) if pool is not None else [draw(t) for t in tasks]
    for (_, args, _), name in zip(tasks, names, strict=True):
        if name is None:
            print(f"warning: figure {Path(args[-1]).name} failed", file=sys.stderr)
    return [n for n in names if n is not None]


def _scenario_results(scenario: Scenario, folder: Path, out: _Outcome) -> dict[str, object]:
    """Write reference.csv; return summary.json's top-level additions (the comparison)."""
    from flightsim.results.flight_metrics import compare_runs, write_reference_csv

    extra: dict[str, object] = {}
    if out.reference is not None:
        write_reference_csv(folder / REFERENCE_NAME, out.reference)
        extra["reference"] = REFERENCE_NAME
    comparison: dict[str, object] = {}
    for spec in scenario.controllers:
        lin = out.histories.get(RunId(PlantKind.LINEAR.value, spec.name).name)
        jsb = out.histories.get(RunId(PlantKind.JSBSIM.value, spec.name).name)
        if lin is None or jsb is None or not lin.t_s.size or not jsb.t_s.size:
            continue
        cvs = [cv for cv in spec.cvs if cv in lin and cv in jsb]
        comparison[spec.name] = compare_runs(lin, jsb, cvs)
    if comparison:
        extra["comparison"] = comparison
    return extra


def fly_or_fail(scenario: Scenario, setup: PlantSetup | str, kind: PlantKind,
                spec: ControllerSpec, folder: Path, *, plots: bool, progress: bool = True
                ) -> tuple[RunSummary, TimeHistory | None, np.ndarray | None]:
    """Fly one run (:func:`fly_and_write`), or fail it when its plant could not be built.

    ``setup`` is what :func:`build_setups` gave for ``kind``: the setup, or why it failed.
    """
    if isinstance(setup, str):
        return _failed(_pending(RunId(kind.value, spec.name), spec), setup), None, None
    return fly_and_write(scenario, setup, spec, folder, plots=plots, progress=progress)


def _pending(run: RunId, spec: ControllerSpec) -> RunSummary:
    return RunSummary(name=run.name, plant=run.plant, controller=run.controller,
                      controller_type=spec.type, status=RunStatus.PENDING)


def _failed(run: RunSummary, reason: str) -> RunSummary:
    return RunSummary(name=run.name, plant=run.plant, controller=run.controller,
                      controller_type=run.controller_type, status=RunStatus.FAILED,
                      reason=reason, event_time_s=0.0)


def _one_line(run: RunSummary) -> str:
    line = f"{run.name}: {run.status.value}"
    if run.reason:
        line += f" at t = {run.event_time_s or 0.0:.2f} s ({run.reason})"
    if run.real_time_factor is not None:
        line += (f"; {run.sim_time_s:.1f} s simulated in {run.wall_time_s:.2f} s "
                 f"({run.real_time_factor:.0f}x real time)")
    return line


# --- one run ----------------------------------------------------------------------------------


def fly_and_write(scenario: Scenario, setup: PlantSetup, spec: ControllerSpec, folder: Path, *,
                  plots: bool, progress: bool = True
                  ) -> tuple[RunSummary, TimeHistory | None, np.ndarray | None]:
    """Fly one run and write its CSV (and PNG).

    Returns
    -------
    tuple
        The run's summary entry, its time history (None when it could not be set up) and its
        reference waypoints (None without guidance).
    """
    run = RunId(setup.kind.value, spec.name)
    name = run.name
    base = _pending(run, spec)
    try:
        plant, controller, limits = setup_run(scenario, setup, spec)
        guided = build_guidance(scenario, plant, controller)
    except Exception as exc:  # a plant that will not build, a design that fails
        return _failed(base, f"setting up the run failed: {exc}"), None, None
    with ProgressBar(scenario.duration_s, name, enabled=None if progress else False) as bar:
        flight = fly(plant, controller, build_plan(scenario, plant.signal_names), guided,
                     bar.update)
        bar.close(flight.status.value)
    csv_name = f"{name}.csv"
    write_history_csv(flight.history, folder / csv_name)
    plot_name = _run_figures(scenario, folder, name, flight, controller, limits) if plots \
        else None
    reference = guided.law.waypoints_m if guided is not None else None
    summary = summarise(scenario, base, flight, controller, limits, csv_name, plot_name,
                        reference)
    return summary, flight.history.select(_kept_columns(scenario)), reference


def _kept_columns(scenario: Scenario) -> list[str]:
    """Columns the scenario-level results need (comparison, path and overlay figures).

    The rest of a run's history is in its CSV; keeping only these keeps every process's memory
    (and what a worker sends back) small.
    """
    from flightsim.results.flight_metrics import COMPARED_EXTRAS, OVERLAY_SIGNALS, POSITION_COLUMNS

    cvs = [cv for spec in scenario.controllers for cv in spec.cvs]
    return [*POSITION_COLUMNS, *COMPARED_EXTRAS, *OVERLAY_SIGNALS, *cvs,
            *(f"sp_{cv}" for cv in cvs), "ref_north_m", "ref_east_m", "ref_alt_m"]


def _run_figures(scenario: Scenario, folder: Path, name: str, flight: FlightRecord,
                 controller: Controller, limits: LimitSet) -> str | None:
    """Draw one run's own figures; return the main one's file name (None if none was drawn)."""
    from flightsim.plots.scenario import run_figure_tasks

    names = []
    if scenario.guidance is None:
        from flightsim.plots.run import plot_run

        try:
            plot_run(flight.history, controller, limits, folder / f"{name}.png",
                     title=f"{scenario.name}: {name} ({flight.status.value})")
            names.append(f"{name}.png")
        except Exception as exc:  # a plot must not lose a run's results
            print(f"warning: {name}: plot failed: {exc}", file=sys.stderr)
    names += _draw(run_figure_tasks(scenario, folder, name, flight.history), None)
    return names[0] if names else None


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
        Run name (``<plant>-<controller>``) → every QP the MPC loops actually invoked, in solve
        order (not the steps where the unconstrained optimum met the constraints).

    Raises
    ------
    ScenarioError
        When the scenario is invalid.
    """
    scenario = load_scenario(path)
    setups = build_setups(scenario)
    out: dict[str, list[RecordedQP]] = {}
    for kind in scenario.plants:
        for spec in scenario.controllers:
            name = RunId(kind.value, spec.name).name
            setup = setups[kind]
            out[name] = []
            if isinstance(setup, str):
                continue
            try:
                plant, controller, _ = setup_run(scenario, setup, spec)
            except Exception:  # the same runs fail in ``run``; nothing to record
                continue
            recorder = controller.record_qps(name)
            fly(plant, controller, build_plan(scenario, plant.signal_names))
            out[name] = recorder.records
    return out
