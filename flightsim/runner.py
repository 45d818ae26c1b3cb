"""Scheduling a scenario's runs into its output folder: in this process or over workers.

``flightsim run FILE`` (through :func:`flightsim.api.run`) calls :func:`run_scenario`: every
plant × controller run is flown by :func:`flightsim.onerun.fly_or_fail` (the loop itself is
:func:`flightsim.sim.loop.fly`); a run that diverges or fails stops with its reason and time and
the others go on.

Output folder ``<out>/<scenario name>/``: ``scenario.resolved.yaml`` first, then ``summary.json``
(every run ``"pending"``), rewritten after each run; per run ``<run>.csv`` and its figures.
Every file is written atomically, so the folder holds only whole files at any moment.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from flightsim import __version__
from flightsim.ids import RunId
from flightsim.onerun import draw_all, fly_or_fail, pending
from flightsim.output import (
    REFERENCE_NAME,
    RESOLVED_NAME,
    SUMMARY_NAME,
)
from flightsim.results.files import atomic_write_text
from flightsim.results.summary import RunSummary, write_summary
from flightsim.results.table import format_run_table
from flightsim.scenario import ControllerSpec, PlantKind, Scenario, dump_resolved
from flightsim.scenario.build import build_setups
from flightsim.sim.history import TimeHistory
from flightsim.sim.status import RunStatus

if TYPE_CHECKING:  # matplotlib is imported only when figures are drawn
    from flightsim.plots.scenario import FigureTask

__all__ = ["run_scenario"]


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
    todo = [(p, c) for p in scenario.plants for c in scenario.controllers]
    runs = [pending(RunId(p.value, c.name), c) for p, c in todo]
    out = _Outcome(runs)
    write_summary(folder / SUMMARY_NAME, scenario.name, runs, finished=False, extra=extra)
    try:
        if jobs > 1 and len(todo) > 1:
            _run_parallel(scenario, folder, todo, out, extra, plots=plots, jobs=jobs)
        else:
            setups = build_setups(scenario)
            for i, (kind, spec) in enumerate(todo):
                out.record(i, fly_or_fail(scenario, setups[kind], kind, spec, folder,
                                          plots=plots))
                _written(scenario, folder, out, extra, i)
            extra.update(_scenario_results(scenario, folder, out))
            if plots:
                extra["plots"] = draw_all(_figures(scenario, folder, out))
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


def _run_parallel(scenario: Scenario, folder: Path, todo: list[tuple[PlantKind,
                  ControllerSpec]], out: _Outcome, extra: dict[str, object], *, plots: bool,
                  jobs: int) -> None:
    """Fly the runs with this process as one of ``jobs`` workers, then draw the figures.

    The runs are shared by estimated cost (controller steps, JSBSim counted 1.5×): this process
    flies its share while ``jobs − 1`` spawned workers fly the rest (one process less to load
    JSBSim, numba and matplotlib into, which keeps the peak memory down). This process draws a
    progress bar for its own runs (on a terminal); the workers draw none.
    """
    from flightsim import parallel

    mine = _share(scenario, todo, jobs)
    index = {spec.name: j for j, spec in enumerate(scenario.controllers)}
    with parallel.worker_pool(jobs - 1) as pool:
        remote = {i: pool.apply_async(parallel.fly_one, (scenario, kind.value,
                                                         index[spec.name], folder, plots))
                  for i, (kind, spec) in enumerate(todo) if i not in mine}
        if mine:
            kinds = tuple(dict.fromkeys(todo[i][0] for i in mine))
            setups = build_setups(replace(scenario, plants=kinds))
            for i in sorted(mine):
                kind, spec = todo[i]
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
        extra["plots"] = draw_all(_figures(scenario, folder, out))


def _share(scenario: Scenario, todo: list[tuple[PlantKind, ControllerSpec]], jobs: int
           ) -> set[int]:
    """Return the runs this process flies: its bin of a greedy split over ``jobs`` bins."""
    cost = [scenario.duration_s / spec.dt_s * (1.5 if kind is PlantKind.JSBSIM else 1.0)
            for kind, spec in todo]
    bins: list[list[int]] = [[] for _ in range(jobs)]
    load = [0.0] * jobs
    for i in sorted(range(len(todo)), key=lambda j: -cost[j]):
        b = min(range(jobs), key=lambda j: load[j])
        bins[b].append(i)
        load[b] += cost[i]
    return set(bins[0])


def _figures(scenario: Scenario, folder: Path, out: _Outcome) -> list[FigureTask]:
    from flightsim.plots.scenario import figure_tasks

    return figure_tasks(scenario, folder, out.runs, out.histories, out.reference)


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


def _one_line(run: RunSummary) -> str:
    line = f"{run.name}: {run.status.value}"
    if run.reason:
        line += f" at t = {run.event_time_s or 0.0:.2f} s ({run.reason})"
    if run.real_time_factor is not None:
        line += (f"; {run.sim_time_s:.1f} s simulated in {run.wall_time_s:.2f} s "
                 f"({run.real_time_factor:.0f}x real time)")
    return line


