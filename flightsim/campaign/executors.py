"""Executors: where a campaign's cases fly — local worker processes, or a Dask cluster.

Both take the cases as :class:`~flightsim.campaign.task.CaseTask` objects and yield a
:class:`~flightsim.campaign.task.CaseResult` per case as it finishes (in finishing order), or a
:class:`Lost` for a case whose worker died on every one of its ``1 + retries`` attempts. At most
a few cases per worker are in flight, so memory does not grow with the campaign.

- ``local``: a pool of spawned processes (``concurrent.futures``). A worker that dies breaks
  the pool: the cases in flight are counted one attempt each and flown again in a new pool.
- ``dask``: ``distributed.Client`` on a LocalCluster started here (one single-threaded worker
  process per ``workers``) or, with ``scheduler``, on an existing cluster: the same code path.
  The scheduler reschedules the task of a worker that died; after ``retries`` such deaths
  (``distributed.scheduler.allowed-failures``, set for a LocalCluster; an existing
  scheduler uses its own setting) the task fails with ``KilledWorker``. Results travel back
  as data; workers need only flightsim installed.

Workers start as `run --jobs` workers do (flightsim.parallel.start_worker: they ignore SIGINT and,
on Linux, die with this process); an interrupt reaches this process, which stops the workers.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Generator, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from flightsim.campaign.task import CaseResult, CaseTask, fly_case
from flightsim.errors import FlightsimError
from flightsim.parallel import kill_workers, start_worker

#: Cases in flight per worker: one running, one queued (no idle worker between two cases).
IN_FLIGHT_PER_WORKER = 2


@dataclass(frozen=True)
class Lost:
    """A case not flown: its worker died on every attempt, or the task raised.

    Attributes
    ----------
    task
        The case.
    reason
        Why (``"worker died"`` for a dead worker).
    """

    task: CaseTask
    reason: str


def warm(pause_s: float = 0.0) -> int:
    """Worker start-up: import what a case needs; return the process id.

    ``pause_s`` keeps the worker busy a moment so that a pool hands one warm-up to each worker.
    """
    import flightsim.campaign.task
    import flightsim.onerun
    import flightsim.scenario.build  # noqa: F401

    time.sleep(pause_s)
    return os.getpid()


#: What an executor yields: a case's result as it comes, or the case lost.
Outcomes = Generator[CaseResult | Lost, None, None]


def run_local(tasks: list[CaseTask], workers: int, retries: int,
              on_ready: Callable[[], None] | None = None) -> Outcomes:
    """Fly ``tasks`` in ``workers`` spawned processes; yield each result as it comes.

    ``on_ready`` is called once the first pool's workers have started and imported flightsim
    (so that a campaign's clock can leave the start-up out, as for a running Dask cluster).
    """
    queue = list(reversed(tasks))  # popped from the end: campaign order
    attempts: dict[str, int] = {}
    with single_threaded_children():
        yield from _run_pools(queue, attempts, workers, retries, on_ready)


#: Thread-count variables of the numerical libraries (OpenBLAS, OpenMP, MKL, numexpr).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                         "NUMEXPR_NUM_THREADS")


@contextmanager
def single_threaded_children() -> Iterator[None]:
    """Start worker processes with one BLAS thread each (what Dask's nanny does).

    A worker is one case at a time on one core: with OpenBLAS's default of a thread per core,
    two workers on two cores would oversubscribe them (and one worker would borrow the second
    core, so a speed-up over one worker would not measure the workers). A value the user set
    is kept. The variables are set while the pools start their processes, then restored.
    """
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    for key in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(key, "1")
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _run_pools(queue: list[CaseTask], attempts: dict[str, int], workers: int, retries: int,
               on_ready: Callable[[], None] | None) -> Outcomes:
    """Fly the queue in pools of ``workers`` processes, a new pool after each broken one."""
    import multiprocessing

    from flightsim.campaign.store import LOST_REASON

    while queue:
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=start_worker)
        if on_ready is not None:
            wait([pool.submit(warm, 0.5) for _ in range(workers)])
            on_ready()
            on_ready = None
        flying: dict[Future[CaseResult], CaseTask] = {}
        broken = False
        try:
            while queue or flying:
                while queue and len(flying) < workers * IN_FLIGHT_PER_WORKER:
                    try:
                        future = pool.submit(fly_case, queue[-1])
                    except BrokenProcessPool:  # a worker died before this case was handed out
                        broken = True
                        break
                    flying[future] = queue.pop()
                if broken and not flying:
                    break
                done, _ = wait(flying, return_when=FIRST_COMPLETED)
                for future in done:
                    task = flying.pop(future)
                    outcome: CaseResult | Lost | None = None
                    try:
                        outcome = future.result()
                    except BrokenProcessPool:
                        broken = True
                        attempts[task.case_id] = attempts.get(task.case_id, 0) + 1
                        if attempts[task.case_id] > retries:
                            outcome = Lost(task, LOST_REASON)
                        else:
                            queue.append(task)
                    except Exception as exc:  # a bug in the task: the case fails, others go on
                        outcome = Lost(task, f"the case raised {type(exc).__name__}: {exc}")
                    if outcome is not None:
                        yield outcome
                if broken:  # every future of a broken pool fails; start a new pool
                    for task in flying.values():
                        attempts[task.case_id] = attempts.get(task.case_id, 0) + 1
                        if attempts[task.case_id] > retries:
                            yield Lost(task, LOST_REASON)
                        else:
                            queue.append(task)
                    flying.clear()
                    break
        finally:
            kill_workers(pool)


def dask_client(workers: int, scheduler: str | None, retries: int) -> tuple[Any, Any]:
    """Return a ``distributed.Client`` and its LocalCluster (None with ``scheduler``)."""
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise FlightsimError("--executor dask needs dask[distributed]: pip install "
                             "'flightsim[dask]'") from None
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except OSError as exc:
            raise FlightsimError(f"cannot reach the Dask scheduler at {scheduler}: {exc}"
                                 ) from None
    with dask.config.set({"distributed.scheduler.allowed-failures": retries,
                          "distributed.worker.daemon": False}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run_dask(tasks: list[CaseTask], client: Any) -> Outcomes:
    """Fly ``tasks`` on a Dask cluster through ``client``; yield each result as it comes."""
    from distributed import as_completed

    from flightsim.campaign.store import LOST_REASON

    try:
        from distributed import KilledWorker
    except ImportError:  # older releases keep it in the scheduler module
        from distributed.scheduler import KilledWorker

    threads = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
    window = max(2, threads * IN_FLIGHT_PER_WORKER)
    queue = list(reversed(tasks))
    owner: dict[str, tuple[Any, CaseTask]] = {}

    def submit() -> Any:
        task = queue.pop()
        future = client.submit(fly_case, task, key=f"case-{task.case_id}-{task.index}",
                               pure=False)
        owner[future.key] = (future, task)
        return future

    flying = as_completed([submit() for _ in range(min(window, len(queue)))])
    try:
        for future in flying:
            _, task = owner.pop(future.key)
            outcome: CaseResult | Lost
            try:
                outcome = future.result()
            except KilledWorker:
                outcome = Lost(task, LOST_REASON)
            except Exception as exc:  # a bug in the task: the case fails, others go on
                outcome = Lost(task, f"the case raised {type(exc).__name__}: {exc}")
            future.release()
            if queue:
                flying.add(submit())
            yield outcome
    finally:
        if owner:
            client.cancel([f for f, _ in owner.values()])
