"""Flying a campaign: validate every case, skip those already done, fly the rest, one table.

:func:`sweep` is what ``python -m flightsim sweep CAMPAIGN.yaml`` calls. Every case is
validated before anything is written or flown. The rows stream to the campaign folder as cases
finish (:mod:`flightsim.campaign.store`); on SIGINT or SIGTERM (a ``KeyboardInterrupt``,
:mod:`flightsim.interrupts`) the rows so far are written and the table compiled before the
interrupt goes on, so the folder always holds a valid table, and the same command resumes.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from flightsim.campaign.cases import Case, resolve_cases
from flightsim.campaign.executors import Lost, dask_client, run_dask, run_local, warm
from flightsim.campaign.rows import ID_COLUMNS, RUN_COLUMNS, summary_row
from flightsim.campaign.spec import Campaign, Keep, load_campaign
from flightsim.campaign.store import (
    RowSink,
    compile_table,
    done_cases,
    open_folder,
    read_rows,
    remove_temporaries,
    write_series,
)
from flightsim.campaign.task import CaseResult, CaseTask
from flightsim.errors import FlightsimError

Executor = Literal["local", "dask"]


@dataclass
class SweepStats:
    """Where a campaign's wall time went (``table.attrs["stats"]``).

    Attributes
    ----------
    cases, distinct, flown, skipped, failed_cases
        Cases in the campaign; distinct scenarios among them; flown now; skipped (rows
        already there); flown cases with a run that did not complete.
    validate_s
        Building and validating every case, s.
    wall_s
        From the first case submitted (the workers started and flightsim imported in them) to
        the last result, s.
    flight_s
        Sum over flown cases of their wall time in the workers, s.
    bookkeeping_s
        Time this process spent on results (rows, parts, time histories, progress), s.
    compile_s
        Writing the final table (Parquet and CSV), s.
    workers
        Workers the cases were spread over.
    """

    cases: int = 0
    distinct: int = 0
    flown: int = 0
    skipped: int = 0
    failed_cases: int = 0
    validate_s: float = 0.0
    wall_s: float = 0.0
    flight_s: float = 0.0
    bookkeeping_s: float = 0.0
    compile_s: float = 0.0
    workers: int = 1

    @property
    def cases_per_min(self) -> float | None:
        """Flown cases per wall-clock minute (None when nothing was flown)."""
        return 60.0 * self.flown / self.wall_s if self.flown and self.wall_s > 0 else None

    def line(self) -> str:
        """Return one line for the terminal."""
        rate = f", {self.cases_per_min:.1f} cases/min" if self.cases_per_min else ""
        return (f"{self.flown} case(s) flown, {self.skipped} already done, "
                f"{self.failed_cases} with a run not completed; {self.wall_s:.1f} s on "
                f"{self.workers} worker(s){rate}; bookkeeping "
                f"{1e3 * self.bookkeeping_s / max(self.flown, 1):.2f} ms per case; table "
                f"written in {self.compile_s:.2f} s")


def sweep(campaign: Campaign | Mapping[str, Any] | str | Path, out: str | Path = "runs", *,
          executor: Executor = "local", workers: int | None = None,
          scheduler: str | None = None, force: bool = False, plots: bool = True,
          progress: bool | None = None) -> Any:
    """Fly a campaign into ``out/<name>/`` and return its table as a pandas DataFrame.

    Parameters
    ----------
    campaign
        A :class:`Campaign`, a mapping of the campaign file's keys, a campaign file, or a
        shipped campaign's name (``"fault_envelope"``).
    out
        Parent of the campaign folder.
    executor
        ``"local"`` (worker processes on this machine) or ``"dask"`` (a LocalCluster, or the
        cluster at ``scheduler``).
    workers
        Worker processes (default one per core); ignored with ``scheduler``.
    scheduler
        Address of an existing Dask scheduler (``tcp://host:8786``); implies ``"dask"``.
    force
        Empty an existing campaign folder instead of resuming it.
    plots
        Draw the envelope figures (into ``<out>/<name>/plots/``).
    progress
        Draw a progress bar (default: :func:`flightsim.progress.progress_wanted`: on a
        terminal or in Jupyter, or as ``FLIGHTSIM_PROGRESS`` says).

    Returns
    -------
    pandas.DataFrame
        One row per (case, run), in case order: ``case_id``, ``case``, the axes' columns,
        ``run``, ``status``, ``success`` and every scalar metric. ``attrs["stats"]`` holds the
        :class:`SweepStats`, ``attrs["folder"]`` the folder.

    Raises
    ------
    FlightsimError
        For an invalid campaign or case (nothing is written), or an unusable folder.
    """
    import multiprocessing

    spec = campaign if isinstance(campaign, Campaign) else load_campaign(
        campaign if isinstance(campaign, Mapping) else Path(campaign))
    if executor not in ("local", "dask"):
        raise FlightsimError(f"executor must be 'local' or 'dask', got {executor!r}")
    if scheduler is not None:
        executor = "dask"
    stats = SweepStats()
    start = time.perf_counter()
    cases = resolve_cases(spec)
    stats.validate_s = time.perf_counter() - start
    stats.cases = len(cases)
    distinct = _distinct(cases)
    stats.distinct = len(distinct)
    folder = Path(out) / spec.name
    open_folder(folder, _spec_text(spec), force=force)
    remove_temporaries(folder)
    done = done_cases(read_rows(folder))
    todo = [c for c in distinct if c.case_id not in done]
    stats.skipped = len(distinct) - len(todo)
    n = workers or multiprocessing.cpu_count()
    stats.workers = n
    tasks = [CaseTask(c.case_id, c.index, c.params, c.scenario, spec.success,
                      timeseries=spec.keep is Keep.TIMESERIES) for c in todo]
    first = [*ID_COLUMNS, *(a.key for a in spec.axes), *RUN_COLUMNS]
    order = [(c.case_id, c.index) for c in distinct]
    sink = RowSink(folder, flush_s=spec.flush_s)
    import pandas  # noqa: F401 - imported before the first case, not counted as bookkeeping
    import pyarrow.parquet  # noqa: F401
    try:
        _fly(tasks, executor, n, scheduler, spec.retries, folder, sink, stats, progress)
    except KeyboardInterrupt:  # keep what finished: a valid table, and the same command resumes
        sink.flush()
        compile_table(folder, order, first)
        raise
    t0 = time.perf_counter()
    sink.flush()
    stats.bookkeeping_s += time.perf_counter() - t0
    t0 = time.perf_counter()
    table = compile_table(folder, order, first)
    stats.compile_s = time.perf_counter() - t0
    if plots and len(table):
        from flightsim.campaign.envelope import draw_envelopes

        draw_envelopes(table, spec, folder / "plots")
    table.attrs["stats"] = stats
    table.attrs["folder"] = str(folder)
    return table


def _distinct(cases: list[Case]) -> list[Case]:
    """Return the cases with distinct scenarios (two cases that fly the same are one)."""
    seen: set[str] = set()
    out = []
    for c in cases:
        if c.case_id not in seen:
            seen.add(c.case_id)
            out.append(c)
    return out


def _spec_text(spec: Campaign) -> str:
    """Return the campaign file's text (or, for a mapping, a note that it was given in code)."""
    if spec.source is not None:
        return spec.source.read_text(encoding="utf-8")
    return f"# campaign {spec.name!r} given as a mapping in Python\nname: {spec.name}\n"


def _fly(tasks: list[CaseTask], executor: str, workers: int, scheduler: str | None,
         retries: int, folder: Path, sink: RowSink, stats: SweepStats,
         progress: bool | None) -> None:
    """Fly the tasks on the chosen executor, streaming each case's rows into ``sink``."""
    if not tasks:
        return
    bar = _bar(len(tasks), progress)
    client = cluster = results = None
    try:
        clock = [time.perf_counter()]

        def ready() -> None:  # the workers are up: the campaign's clock starts
            clock[0] = time.perf_counter()

        if executor == "dask":
            client, cluster = dask_client(workers, scheduler, retries)
            stats.workers = len(client.scheduler_info()["workers"])
            client.run(warm)
            ready()
            results = run_dask(tasks, client)
        else:
            stats.workers = min(workers, len(tasks))
            results = run_local(tasks, stats.workers, retries, on_ready=ready)
        failed = 0
        for outcome in results:
            t0 = time.perf_counter()
            if isinstance(outcome, Lost):
                rows = _lost_rows(outcome)
            else:
                rows = _stamped(outcome)
                stats.flight_s += outcome.wall_s
                if outcome.histories:
                    write_series(folder, outcome.case_id, outcome.histories)
            if any(r["status"] != "completed" for r in rows):
                failed += 1
            sink.add(rows)
            stats.flown += 1
            if bar is not None:
                bar.set_postfix_str(f"{failed} failed", refresh=False)
                bar.update(1)
            stats.bookkeeping_s += time.perf_counter() - t0
        stats.failed_cases = failed
        stats.wall_s = time.perf_counter() - clock[0]
    finally:
        if results is not None:
            results.close()  # stops the workers when an interrupt came between two results
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def _stamped(result: CaseResult) -> list[dict[str, Any]]:
    """Return a result's rows with the case's wall time and worker."""
    return [{**r, "case_wall_s": result.wall_s, "worker": result.worker} for r in result.rows]


def _lost_rows(lost: Lost) -> list[dict[str, Any]]:
    """Return the rows of a case not flown: every run failed with the reason."""
    from flightsim.onerun import failed, pending

    task = lost.task
    specs = {s.name: s for s in task.scenario.controllers}
    rows = []
    for run in task.scenario.run_ids:
        summary = failed(pending(run, specs[run.controller]), lost.reason)
        rows.append(summary_row(task.case_id, task.index, task.params, summary, task.success))
    return rows


def _bar(total: int, enabled: bool | None) -> Any:
    """Return a tqdm bar over cases (None when off: :func:`flightsim.progress.progress_wanted`)."""
    from flightsim.progress import progress_wanted

    if not progress_wanted(enabled):
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="case", desc="cases", smoothing=0.1)
