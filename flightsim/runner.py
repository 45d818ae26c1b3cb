"""Scheduling a scenario's runs into its output folder: in this process or over workers.

``flightsim run FILE`` (through :func:`flightsim.api.run`) calls :func:`run_scenario`: every
plant × controller run (× seed, with ``seeds``: :attr:`Scenario.run_ids`) is flown by
:func:`flightsim.onerun.fly_or_fail` (the loop itself is :func:`flightsim.sim.loop.fly`); a run
that diverges or fails stops with its reason and time and the others go on.

Output folder ``<out>/<scenario name>/``: ``scenario.resolved.yaml`` first, then ``summary.json``
(every run ``"pending"``), rewritten after each run; per run ``<run>.csv`` and its figures.
Every file is written atomically, so the folder holds only whole files at any moment.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from flightsim import __version__
from flightsim.ids import RUN_FILE_SUFFIXES, RunId
from flightsim.onerun import draw_all, failed, fly_or_fail, pending
from flightsim.output import (
    REFERENCE_NAME,
    RESOLVED_NAME,
    SUMMARY_NAME,
)
from flightsim.plots.save import DEFAULT_STYLE, FORMATS, FigureStyle
from flightsim.progress import RunBoard
from flightsim.results.files import atomic_write_text, remove_temporaries
from flightsim.results.seeds import over_seeds
from flightsim.results.summary import RunSummary, write_summary
from flightsim.results.table import format_run_table, format_seed_table
from flightsim.scenario import ControllerSpec, PlantKind, Scenario, dump_resolved
from flightsim.scenario.build import build_setups, guidance_record
from flightsim.sim.history import TimeHistory
from flightsim.sim.loop import Progress
from flightsim.sim.status import RunStatus

if TYPE_CHECKING:  # matplotlib is imported only when figures are drawn
    from flightsim.flightgear.live import Live
    from flightsim.plots.scenario import FigureTask

__all__ = ["run_scenario"]


def run_scenario(scenario: Scenario, folder: Path, *, plots: bool, jobs: int = 1,
                 progress: bool | None = None, style: FigureStyle = DEFAULT_STYLE,
                 live: Live | None = None
                 ) -> list[RunSummary]:
    """Fly every run of ``scenario`` and write its files into the (empty) ``folder``.

    After the runs: with guidance, ``reference.csv`` (the waypoint polyline); with both plants,
    the ``comparison`` of each controller's linear and JSBSim runs (per seed, with seeds) in
    summary.json; with seeds, the statistics over seeds (``over_seeds``,
    :mod:`flightsim.results.seeds`); the figures; and the table of runs (and of the statistics
    over seeds) on stdout. ``jobs`` > 1 flies the runs and draws the figures in that many
    worker processes (:mod:`flightsim.parallel`; the files are the same). ``progress``: draw
    progress bars (:class:`flightsim.progress.RunBoard`; None: on a terminal or in Jupyter).
    ``style`` is the figures' file format and resolution. Last, ``report.html``
    (:mod:`flightsim.results.report`).
    ``live`` (a FlightGear stream, real-time pacing) flies the runs one after another here.
    """
    atomic_write_text(folder / RESOLVED_NAME, dump_resolved(scenario))
    seeds = {"seeds": list(scenario.seeds)} if scenario.seeds else {"seed": scenario.seed}
    extra: dict[str, object] = {
        "description": scenario.description, **seeds,
        "source": str(scenario.source) if scenario.source else None,
        "resolved_scenario": RESOLVED_NAME, "flightsim_version": __version__}
    guidance = guidance_record(scenario)  # radius_m: auto as resolved, the start heading
    if guidance is not None:
        extra["guidance"] = guidance
    specs = {spec.name: spec for spec in scenario.controllers}
    todo = [(PlantKind(r.plant), specs[r.controller], r.seed) for r in scenario.run_ids]
    runs = [pending(r, specs[r.controller]) for r in scenario.run_ids]
    out = _Outcome(runs, scenario, RunBoard({r.name: scenario.duration_s for r in runs},
                                            enabled=progress))
    write_summary(folder / SUMMARY_NAME, scenario.name, runs, finished=False, extra=extra)
    try:
        jobs = 1 if live is not None else min(jobs, len(todo))  # a worker per run at most
        if jobs > 1:
            _run_parallel(scenario, folder, todo, out, extra, plots=plots, jobs=jobs,
                          style=style)
        else:
            setups = build_setups(scenario)
            # A seed's runs one after another: once compared, their histories can go.
            for i in _flight_order(todo):
                kind, spec, seed = todo[i]
                out.record(i, fly_or_fail(scenario, setups[kind], kind, spec, folder, seed=seed,
                                          plots=plots, progress=out.reporter(i), style=style,
                                          live=live))
                _written(scenario, folder, out, extra, i)
            extra.update(_scenario_results(scenario, folder, out))
            if plots:
                extra["plots"] = draw_all(_figures(scenario, folder, out, style))
    except KeyboardInterrupt:  # leave a valid summary: finished runs kept, the rest marked
        remove_temporaries(folder)
        out.runs = [replace(r, status=RunStatus.INTERRUPTED)
                    if r.status is RunStatus.PENDING else r for r in out.runs]
        _remove_unrecorded_files(folder, out.runs)
        extra.update(_over_seeds(out.runs))
        write_summary(folder / SUMMARY_NAME, scenario.name, out.runs, finished=True,
                      extra=extra)
        raise
    finally:
        out.board.close()
    write_summary(folder / SUMMARY_NAME, scenario.name, out.runs, finished=True, extra=extra)
    _write_report(scenario, folder, out.runs, extra, plots=plots)
    print()
    print(format_run_table([r.to_json() for r in out.runs]))
    if scenario.seeds:
        print()
        print(f"over seeds {', '.join(map(str, scenario.seeds))}: median [5th, 95th "
              "percentile] of the completed runs")
        print(format_seed_table({k: g.to_json() for k, g in over_seeds(out.runs).items()}))
    return out.runs


#: One run to fly: its plant kind, controller and seed (None: the scenario's single seed).
_Todo = tuple[PlantKind, ControllerSpec, int | None]


def _flight_order(todo: list[_Todo]) -> list[int]:
    """Return the runs' indices seed by seed (summary.json lists them plant by plant)."""
    seeds = list(dict.fromkeys(seed for _, _, seed in todo))
    return sorted(range(len(todo)), key=lambda i: seeds.index(todo[i][2]))


@dataclass
class _Outcome:
    """The runs' results as they come in: summaries, histories, comparisons, the reference.

    A history is kept while the figures need it (the runs of the scenario's first seed) or
    until the other plant's run of the same controller and seed has come in and the two have
    been compared; so with seeds flown in turn only one seed's histories (and the first's) are
    held at a time.
    """

    runs: list[RunSummary]
    scenario: Scenario
    board: RunBoard
    histories: dict[str, TimeHistory] = field(default_factory=dict)
    comparison: dict[tuple[str, int | None], dict[str, object]] = field(default_factory=dict)
    reference: np.ndarray | None = None
    summary_written_at: float = 0.0
    summary_write_s: float = 0.0

    def record(self, i: int, result: tuple[RunSummary, TimeHistory | None, np.ndarray | None]
               ) -> None:
        summary, history, reference = result
        self.runs[i] = summary
        if history is not None:
            self.histories[summary.name] = history
            self._compare(summary.run_id)
        if reference is not None and self.reference is None:
            self.reference = reference

    def reporter(self, i: int) -> Progress | None:
        """Return run ``i``'s progress reporter (None when no bars are drawn)."""
        return self.board.reporter(self.runs[i].name) if self.board.enabled else None

    @property
    def figure_seed(self) -> int | None:
        """The seed whose runs the scenario's figures show (None without seeds)."""
        return self.scenario.seeds[0] if self.scenario.seeds else None

    def _compare(self, run: RunId) -> None:
        """Compare ``run`` with its other plant's run once both are in; drop what is done."""
        pair = [replace(run, plant=kind.value) for kind in (PlantKind.LINEAR, PlantKind.JSBSIM)]
        both = set(self.scenario.plants) == {PlantKind.LINEAR, PlantKind.JSBSIM}
        if both and not all(r.name in self.histories for r in pair):
            return
        if both:
            spec = next(c for c in self.scenario.controllers if c.name == run.controller)
            result = _compared(spec, *(self.histories[r.name] for r in pair))
            if result is not None:
                self.comparison[(run.controller, run.seed)] = result
        if run.seed != self.figure_seed:
            for r in pair:
                self.histories.pop(r.name, None)


#: summary.json is rewritten after a run only once this many times its last write's duration
#: has passed since: its size grows with the runs, so rewriting it after every run cost time
#: growing with the square of their number; this way the writes stay under ~1/this share.
_SUMMARY_SPACING = 20.0


def _written(scenario: Scenario, folder: Path, out: _Outcome, extra: dict[str, object],
             i: int) -> None:
    out.board.finish(out.runs[i].name)  # every run ends here, a worker's failure too
    out.board.write(_one_line(out.runs[i]))
    now = time.perf_counter()
    if now - out.summary_written_at < _SUMMARY_SPACING * out.summary_write_s:
        return
    write_summary(folder / SUMMARY_NAME, scenario.name, out.runs, finished=False, extra=extra)
    out.summary_written_at = time.perf_counter()
    out.summary_write_s = out.summary_written_at - now


def _remove_unrecorded_files(folder: Path, runs: list[RunSummary]) -> None:
    """Delete the files of interrupted runs: a CSV written before the interrupt, never recorded."""
    for run in runs:
        if run.status is RunStatus.INTERRUPTED:
            for suffix in RUN_FILE_SUFFIXES:
                for ext in (".csv", *FORMATS):
                    (folder / f"{run.name}{suffix}{ext}").unlink(missing_ok=True)


def _run_parallel(scenario: Scenario, folder: Path, todo: list[_Todo], out: _Outcome,
                  extra: dict[str, object], *, plots: bool, jobs: int,
                  style: FigureStyle) -> None:
    """Fly the runs with this process as one of ``jobs`` workers, then draw the figures.

    The runs are shared by estimated cost (controller steps, JSBSim counted 1.5×): this process
    flies its share while ``jobs − 1`` spawned workers fly the rest (one process less to load
    JSBSim, numba and matplotlib into, which keeps the peak memory down). This process draws
    the progress bars of its own runs and, from a queue, of the workers'.
    """
    from flightsim import parallel

    mine = _share(scenario, todo, jobs, plots)
    index = {spec.name: j for j, spec in enumerate(scenario.controllers)}
    order = _flight_order(todo)
    queue = parallel.progress_queue() if out.board.enabled else None
    feed = parallel.WorkerFeed(jobs - 1, parallel.fly_one, {
        i: (scenario, todo[i][0].value, index[todo[i][1].name], folder, plots, todo[i][2],
            style)
        for i in order if i not in mine}, progress=queue)
    try:
        with contextlib.nullcontext() if queue is None else out.board.listen(queue):
            if mine:
                kinds = tuple(dict.fromkeys(todo[i][0] for i in mine))
                setups = build_setups(replace(scenario, plants=kinds))
                for i in (j for j in order if j in mine):
                    kind, spec, seed = todo[i]
                    out.record(i, fly_or_fail(scenario, setups[kind], kind, spec, folder,
                                              seed=seed, plots=plots, progress=out.reporter(i),
                                              style=style))
                    _written(scenario, folder, out, extra, i)
            for i, (result, reason) in feed.outcomes():
                if reason is None:
                    out.record(i, result)
                else:
                    remove_temporaries(folder)
                    out.runs[i] = failed(out.runs[i], reason)
                _written(scenario, folder, out, extra, i)
            feed.join()
    except BaseException:
        feed.close()
        raise
    # The workers are gone before the scenario's figures are drawn here: their memory (JSBSim,
    # numba, a run's history) is not held while this process draws.
    extra.update(_scenario_results(scenario, folder, out))
    if plots:  # shared with a forked child: the other core is idle by now
        extra["plots"] = draw_all(_figures(scenario, folder, out, style), jobs=jobs,
                                  folder=folder)


def _write_report(scenario: Scenario, folder: Path, runs: list[RunSummary],
                  extra: dict[str, object], *, plots: bool) -> None:
    """Write report.html (a page that cannot be written is a warning: the results are in)."""
    import sys

    from flightsim.results.report import write_report

    try:
        write_report(folder, scenario.name, scenario.description, runs, extra, plots=plots)
    except OSError as exc:
        print(f"warning: cannot write report.html: {exc.strerror or exc}", file=sys.stderr)


#: Rough wall time, s, per plant step (plant, sensors, recording), per controller step (laws,
#: estimators, guidance; compiled engine) and of one run's own figures: the cost model that
#: splits a scenario's runs between the processes (measured on the main job with
#: benchmarks/bench_loop.py; only the ratios matter).
PLANT_STEP_S = {PlantKind.JSBSIM: 90e-6, PlantKind.LINEAR: 70e-6}
CONTROLLER_STEP_S = 260e-6
RUN_FIGURES_S = 2.5


def run_cost_s(scenario: Scenario, kind: PlantKind, spec: ControllerSpec, plots: bool) -> float:
    """Return the estimated wall time of one run, s (:data:`PLANT_STEP_S` and the rest)."""
    flying = (scenario.duration_s / scenario.plant_dt_s * PLANT_STEP_S[kind]
              + scenario.duration_s / spec.dt_s * CONTROLLER_STEP_S)
    return flying + (RUN_FIGURES_S if plots else 0.0)


def _share(scenario: Scenario, todo: list[_Todo], jobs: int, plots: bool) -> set[int]:
    """Return the runs this process flies: its bin of a greedy split over ``jobs`` bins."""
    cost = [run_cost_s(scenario, kind, spec, plots) for kind, spec, _ in todo]
    bins: list[list[int]] = [[] for _ in range(jobs)]
    load = [0.0] * jobs
    for i in sorted(range(len(todo)), key=lambda j: -cost[j]):
        b = min(range(jobs), key=lambda j: load[j])
        bins[b].append(i)
        load[b] += cost[i]
    return set(bins[0])


def _figures(scenario: Scenario, folder: Path, out: _Outcome, style: FigureStyle
             ) -> list[FigureTask]:
    """Return the scenario's figure tasks.

    With seeds they show the first seed's runs (one line per plant × controller, not one per
    seed), named as without seeds; the titles name the seed.
    """
    from flightsim.plots.scenario import figure_tasks

    seed = out.figure_seed
    if seed is None:
        return figure_tasks(scenario, folder, out.runs, out.histories, out.reference,
                            style=style)
    runs = [replace(r, name=r.run_id.group.name, seed=None) for r in out.runs if r.seed == seed]
    histories = {RunId(r.plant, r.controller).name: out.histories[r.name]
                 for r in out.runs if r.seed == seed and r.name in out.histories}
    titled = replace(scenario, name=f"{scenario.name}, seed {seed}")
    return figure_tasks(titled, folder, runs, histories, out.reference, style=style)


def _compared(spec: ControllerSpec, lin: TimeHistory, jsb: TimeHistory
              ) -> dict[str, object] | None:
    """Return the comparison of a controller's linear and JSBSim runs (None if one is empty)."""
    from flightsim.results.flight_metrics import compare_runs

    if not lin.t_s.size or not jsb.t_s.size:
        return None
    cvs = [cv for cv in spec.cvs if cv in lin and cv in jsb]
    return compare_runs(lin, jsb, cvs)


def _scenario_results(scenario: Scenario, folder: Path, out: _Outcome) -> dict[str, object]:
    """Write reference.csv; return summary.json's top-level additions.

    ``comparison`` is keyed by controller (``<controller>-s<seed>`` with seeds), in scenario
    order; ``over_seeds`` comes with seeds.
    """
    from flightsim.results.flight_metrics import write_reference_csv

    extra: dict[str, object] = {}
    if out.reference is not None:
        write_reference_csv(folder / REFERENCE_NAME, out.reference)
        extra["reference"] = REFERENCE_NAME
    comparison: dict[str, object] = {}
    for spec in scenario.controllers:
        for seed in scenario.seeds or (None,):
            if (spec.name, seed) in out.comparison:
                key = spec.name if seed is None else f"{spec.name}-s{seed}"
                comparison[key] = out.comparison[(spec.name, seed)]
    if comparison:
        extra["comparison"] = comparison
    extra.update(_over_seeds(out.runs))
    return extra


def _over_seeds(runs: list[RunSummary]) -> dict[str, object]:
    """Return ``{"over_seeds": ...}`` for runs with seeds, else nothing."""
    groups = over_seeds(runs)
    return {"over_seeds": {k: g.to_json() for k, g in groups.items()}} if groups else {}


def _one_line(run: RunSummary) -> str:
    line = f"{run.name}: {run.status.value}"
    if run.reason:
        line += f" at t = {run.event_time_s or 0.0:.2f} s ({run.reason})"
    if run.real_time_factor is not None:
        line += (f"; {run.sim_time_s:.1f} s simulated in {run.wall_time_s:.2f} s "
                 f"({run.real_time_factor:.0f}x real time)")
    return line


