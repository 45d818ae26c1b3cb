"""Flying one case: the task an executor runs, in a worker process or a Dask worker.

A case is one scenario; its runs (every plant × controller × seed) fly one after another in
the worker, and what comes back is data: the table rows and, with ``keep: timeseries``, the
time histories. Nothing is written by the worker, so no folder is shared between workers.
The plants are built afresh for every case (trim and linearisation take a few tens of
milliseconds), so a case's results do not depend on which worker flew which cases before it.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from flightsim.campaign.rows import summary_row
from flightsim.campaign.spec import Success
from flightsim.scenario import PlantKind, Scenario


@dataclass(frozen=True)
class CaseTask:
    """What a worker needs to fly one case.

    Attributes
    ----------
    case_id, index
        The case's identity and position.
    params
        Axis key → table entry.
    scenario
        The validated scenario.
    success
        The success bounds for the ``success`` column.
    timeseries
        Whether to send back every run's time history.
    """

    case_id: str
    index: int
    params: dict[str, Any]
    scenario: Scenario
    success: Success
    timeseries: bool = False


@dataclass(frozen=True)
class CaseResult:
    """What comes back from a flown case.

    Attributes
    ----------
    case_id, index
        The case's identity and position.
    rows
        One table row per run (column → scalar).
    histories
        With ``keep: timeseries``: run name → (column names, samples × columns array).
    wall_s
        Wall time of the whole case in the worker (set-up, flights, summaries), seconds.
    worker
        Which process flew it (``host:pid``).
    """

    case_id: str
    index: int
    rows: list[dict[str, Any]]
    histories: dict[str, tuple[tuple[str, ...], np.ndarray]] | None
    wall_s: float
    worker: str


def fly_case(task: CaseTask) -> CaseResult:
    """Fly every run of a case in this process and return its rows (a worker task)."""
    from flightsim.onerun import fly_run, summary_of
    from flightsim.scenario.build import build_setups

    start = time.perf_counter()
    scenario = task.scenario
    rows: list[dict[str, Any]] = []
    histories: dict[str, tuple[tuple[str, ...], np.ndarray]] | None = (
        {} if task.timeseries else None)
    specs = {spec.name: spec for spec in scenario.controllers}
    setups: dict[PlantKind, Any] = {}
    for run in scenario.run_ids:
        kind = PlantKind(run.plant)
        if kind not in setups:  # build a plant kind only when a run needs it
            setups[kind] = build_setups(_only(scenario, kind))[kind]
        flown = fly_run(scenario, setups[kind], specs[run.controller], kind, seed=run.seed)
        summary = summary_of(scenario, flown)
        rows.append(summary_row(task.case_id, task.index, task.params, summary, task.success))
        if histories is not None and flown.record is not None:
            h = flown.record.history
            histories[summary.name] = (h.columns, np.column_stack([h.t_s, h.data]))
    wall = time.perf_counter() - start
    return CaseResult(task.case_id, task.index, rows, histories, wall,
                      f"{os.uname().nodename}:{os.getpid()}")


def _only(scenario: Scenario, kind: PlantKind) -> Scenario:
    return replace(scenario, plants=(kind,))
