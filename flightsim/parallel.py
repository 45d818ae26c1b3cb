"""Runs and figures of one scenario spread over worker processes (``run --jobs N``).

Each run is independent (its own plant, controller and noise generator seeded with the run's
seed), so the runs can fly in separate processes and give the same files as flown one after
another: a worker builds the plant kind it needs once (JSBSim load, trim, linearisation; cached
per worker), flies the run, writes its CSV and its own figures and returns the summary entry and
the time history.
The scenario's figures (paths, overlays) are drawn by the parent once the workers have exited,
so that their memory is not held meanwhile, half of them by a forked child of it
(:mod:`flightsim.forked`).

Workers are started with ``spawn`` (no state inherited from the parent: JSBSim and numba are
built fresh in each) and ignore SIGINT: an interrupt reaches the parent, which terminates the
pool, removes any temporary file a worker was writing and marks the unfinished runs
``"interrupted"``. Workers draw no progress bars: they put their runs' progress on a queue
that the parent draws (:func:`progress_queue`, :mod:`flightsim.progress`). A worker that dies
(SIGKILL, the OOM killer) breaks the pool (``concurrent.futures`` reports it, where
``multiprocessing.Pool`` silently replaced the worker and waited forever for its task): the runs
it had not returned are marked ``"failed"`` with the reason. On Linux a worker is also killed
when its parent dies, so it cannot go on writing into a folder a rerun has since taken over.

``run`` on the command line starts its workers first thing (:func:`prestart`), so that their
imports overlap this process's; a worker, and ``python -m flightsim`` itself, leaves without the
interpreter's teardown once everything is written (:func:`leave_now`).
"""

from __future__ import annotations

import atexit
import ctypes
import ctypes.util
import multiprocessing
import os
import queue
import signal
import sys
import threading
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

#: prctl option: the signal the kernel sends this process when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1

#: Per-worker cache of built plant setups: (scenario name, plant kind, the vehicle with its trim
#: condition, plant step) → setup or reason.
_SETUPS: dict[tuple[Any, ...], Any] = {}

#: This worker's progress queue (set by :func:`start_worker`; None: report nothing).
_PROGRESS: Any = None


#: Workers started ahead by :func:`prestart`: (pool, its workers, its progress queue or None).
_AHEAD: list[tuple[ProcessPoolExecutor, int, Any]] = []

#: Largest scenario file :func:`runs_in_file` looks into, bytes (the shipped ones are < 10 kB).
_PEEK_BYTES = 1 << 16
#: Most aliases :func:`runs_in_file` accepts in it (the shipped ones have at most 7).
_PEEK_ALIASES = 30


def progress_queue() -> Any:
    """Return a queue that ``spawn`` workers can be given to report their runs' progress on.

    The queue of the workers started ahead (:func:`prestart`) when they have one.
    """
    for _, _, ahead in _AHEAD:
        if ahead is not None:
            return ahead
    return multiprocessing.get_context("spawn").Queue()


def prestart(workers: int, *, progress: bool) -> None:
    """Start ``workers`` spawned workers now, importing what a run needs meanwhile.

    A spawned worker takes ~1.1 s to import JSBSim, numba and matplotlib; started by the
    :class:`WorkerFeed`, it spends it after this process has made the same imports and loaded
    the scenario, and its runs end that much later. ``run`` on the command line starts them
    first thing; the next feed of at most ``workers`` jobs with progress bars as ``progress``
    says takes them over; :func:`discard_prestarted` ends them when none did.
    """
    if workers < 1 or _AHEAD:
        return
    queue = multiprocessing.get_context("spawn").Queue() if progress else None
    pool = _spawn_pool(workers, queue)
    for _ in range(workers):  # a task per worker: each is spawned at once
        pool.submit(_load)
    _AHEAD.append((pool, workers, queue))


def discard_prestarted() -> None:
    """End the workers :func:`prestart` started that no feed took (bad input, fewer runs)."""
    while _AHEAD:
        _end_ahead(*_AHEAD.pop())


def _end_ahead(pool: ProcessPoolExecutor, _: int, queue: Any) -> None:
    """Terminate workers started ahead and free their pool's and queue's semaphores now."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.terminate()  # idle or still importing: nothing of theirs to keep
    # Shut down waiting for the pool's thread: it frees the queues' semaphores before this
    # process leaves (leave_now: without them the tracker warns of leaked semaphores).
    pool.shutdown(wait=True, cancel_futures=True)
    if queue is not None:
        queue.close()
        queue.join_thread()


def runs_in_file(path: Path) -> int | None:
    """Return how many runs a scenario file asks for (plants × controllers × seeds), or None.

    A look at the YAML alone, nothing validated, to size :func:`prestart`: None for anything
    but a small regular file holding a YAML mapping with those lists and a few aliases (a
    device, a FIFO, an alias bomb, a bad document: the loader then says what is wrong).
    """
    import stat

    import yaml

    try:
        with open(path, "rb", opener=_nonblocking) as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                return None
            raw = f.read(_PEEK_BYTES + 1)
        if len(raw) > _PEEK_BYTES:
            return None
        text = raw.decode("utf-8")
        # an alias shares its object, but a merge key copies its entries: with a few aliases the
        # copies stay few (n aliases nested in merges copy at most ~3^(n/3) entries)
        if sum(isinstance(token, yaml.AliasToken) for token in yaml.scan(text)) > _PEEK_ALIASES:
            return None
        doc = yaml.safe_load(text)
        plants, controllers = doc["plants"], doc["controllers"]
        seeds = doc.get("seeds") or [None]
        if not all(isinstance(x, list) for x in (plants, controllers, seeds)):
            return None
        return len(plants) * len(controllers) * len(seeds)
    except Exception:  # anything unreadable: no workers ahead
        return None


def _nonblocking(name: str, flags: int) -> int:
    """Open without blocking (a FIFO without a writer would wait for one)."""
    return os.open(name, flags | getattr(os, "O_NONBLOCK", 0))


def _load() -> None:
    """Import what flying a run and drawing its figures need (a prestarted worker's first task)."""
    import flightsim.onerun
    import flightsim.plots.flight
    import flightsim.scenario.build  # noqa: F401


def start_worker(progress: Any = None) -> None:
    """Worker initializer: ignore SIGINT (the parent handles it); die with the parent (Linux).

    ``progress``: a :func:`progress_queue` to put ``(run name, simulated s)`` messages on.
    The worker leaves without the interpreter's teardown (:func:`leave_now`).
    """
    global _PROGRESS
    _PROGRESS = progress
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    atexit.register(leave_now, 0, exit_functions=False)


def leave_now(status: int, *, exit_functions: bool = True) -> None:
    """End this process with ``status`` now, without the interpreter's teardown.

    Freeing a flown process's JSBSim, numba and matplotlib objects one by one took 0.45 s of
    the main job's wall time at its end, and as long again in the parent's wait for its
    worker. ``python -m flightsim`` calls it after the command, when everything is written:
    the ``atexit`` functions run first (``exit_functions``; multiprocessing's among them,
    which frees the semaphores of its queues), then the streams are flushed and the process
    ends. A pool worker calls it from ``atexit`` (``exit_functions=False``: multiprocessing
    has flushed its queues and run its finalizers by then; its status is not read). Under a
    tracer or profiler (coverage, cProfile) it does nothing, so that they write their results.
    """
    if sys.gettrace() is not None or sys.getprofile() is not None or "coverage" in sys.modules:
        return
    if exit_functions:
        atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more can reach it
            pass
    os._exit(status)


#: What a task ended with: its result, or the reason it has none.
Outcome = tuple[Any, str | None]

#: Why a task has no result when its pool broke.
WORKER_DIED = ("its worker process died before returning (killed by a signal, e.g. the "
               "out-of-memory killer)")


class WorkerFeed:
    """Tasks fed to ``jobs`` spawned workers from a background thread, at most one per worker.

    At most one task per worker is in flight, so when a worker dies (the pool then breaks and
    fails every unfinished task) the tasks in flight are the ones it may have been flying: they
    end with :data:`WORKER_DIED`, and the tasks not yet started go on in a fresh pool. With one
    worker (``run --jobs 2``) exactly the dead worker's run fails; a worker started ahead
    (:func:`prestart`) that died before it took a task fails none. This process meanwhile does
    its own share of the work; :meth:`outcomes` then yields the tasks' outcomes by key.
    """

    def __init__(self, jobs: int, fn: Any, tasks: dict[int, tuple[Any, ...]], *,
                 progress: Any = None) -> None:
        self._jobs, self._fn, self._todo = jobs, fn, list(tasks.items())
        self._progress = progress
        self._done: queue.Queue[tuple[int, Outcome]] = queue.Queue()
        self._stop = threading.Event()
        self._pool: ProcessPoolExecutor | None = None
        self._thread = threading.Thread(target=self._feed, name="flightsim-feed", daemon=True)
        self._thread.start()

    def outcomes(self) -> Iterator[tuple[int, Outcome]]:
        """Yield ``(key, (result, None))`` or ``(key, (None, reason))`` as tasks end."""
        for _ in range(len(self._todo)):
            yield self._done.get()

    def join(self) -> None:
        """Wait until the last pool has shut down (its workers' memory released)."""
        self._thread.join()

    def close(self) -> None:
        """Stop feeding and kill the workers (after an interrupt or error in this process)."""
        self._stop.set()
        if self._pool is not None:
            kill_workers(self._pool)
        self._thread.join()

    def _feed(self) -> None:
        pending = list(self._todo)
        while pending and not self._stop.is_set():
            pool = self._pool = _new_pool(self._jobs, self._progress)
            flying: dict[Future[Any], int] = {}
            broken = False
            while (pending or flying) and not broken and not self._stop.is_set():
                while pending and len(flying) < self._jobs and not broken:
                    try:
                        flying[pool.submit(self._fn, *pending[0][1])] = pending[0][0]
                    except BrokenProcessPool:  # broke before this task reached it (a worker
                        broken = True  # started ahead died): the task goes to a fresh pool
                        break
                    pending.pop(0)
                if broken:
                    break
                done, _ = wait(flying, timeout=0.5, return_when=FIRST_COMPLETED)
                for future in done:
                    key = flying.pop(future)
                    try:
                        self._done.put((key, (future.result(), None)))
                    except BrokenProcessPool:
                        broken = True
                        self._done.put((key, (None, WORKER_DIED)))
                    except Exception as exc:  # the task's own error: fly_one returns those
                        self._done.put((key, (None, f"{type(exc).__name__}: {exc}")))
            for key in flying.values():  # in flight when the pool broke
                self._done.put((key, (None, WORKER_DIED)))
            if self._stop.is_set():
                return
            pool.shutdown(wait=not broken, cancel_futures=True)


def kill_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes now, whatever they are doing (also campaigns')."""
    kill = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if kill is not None:
        kill()
        return
    workers = list((getattr(pool, "_processes", None) or {}).values())  # < 3.14: no public way
    pool.shutdown(wait=False, cancel_futures=True)
    for process in workers:
        if process.is_alive():
            process.terminate()
    for process in workers:
        process.join(timeout=5.0)


def _new_pool(jobs: int, progress: Any = None) -> ProcessPoolExecutor:
    """Return the workers started ahead if they fit (as many or more, same queue), or new ones."""
    while _AHEAD:
        pool, workers, queue = _AHEAD.pop()
        if workers >= jobs and queue is progress:
            return pool
        _end_ahead(pool, workers, queue)
    return _spawn_pool(jobs, progress)


def _spawn_pool(jobs: int, progress: Any = None) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                               initializer=start_worker, initargs=(progress,))


def fly_one(scenario: Any, plant: str, controller: int, folder: Path, plots: bool,
            seed: int | None = None, style: Any = None) -> Any:
    """Worker task: fly run (``plant``, ``controllers[controller]``, ``seed``), write its files.

    ``seed`` is the run's (one of the scenario's ``seeds``; None for a single ``seed``);
    ``style`` the figures' :class:`flightsim.plots.save.FigureStyle` (None: the default).

    Returns what :func:`flightsim.onerun.fly_or_fail` returns.
    """
    from dataclasses import replace

    from flightsim.ids import RunId
    from flightsim.onerun import fly_or_fail
    from flightsim.progress import queue_reporter
    from flightsim.scenario import PlantKind
    from flightsim.scenario.build import build_setups

    kind = PlantKind(plant)
    # the trim (heading included) and the step are in the key: a setup is trimmed and
    # linearised at them, so another scenario of the same name must not reuse it
    key = (scenario.name, plant, scenario.aircraft, scenario.model, scenario.plant_dt_s)
    if key not in _SETUPS:
        _SETUPS[key] = build_setups(replace(scenario, plants=(kind,)))[kind]
    from flightsim.plots.save import DEFAULT_STYLE

    spec = scenario.controllers[controller]
    report = None if _PROGRESS is None else queue_reporter(
        _PROGRESS, RunId(plant, spec.name, seed=seed).name)
    return fly_or_fail(scenario, _SETUPS[key], kind, spec, folder, seed=seed, plots=plots,
                       progress=report, style=style or DEFAULT_STYLE)


def default_jobs(n_runs: int) -> int:
    """Return the default number of workers: one per core, at most one per run, at least 1."""
    return max(1, min(n_runs, multiprocessing.cpu_count()))


