"""Runs and figures of one scenario spread over worker processes (``run --jobs N``).

Each run is independent (its own plant, controller and noise generator seeded with the run's
seed), so the runs can fly in separate processes and give the same files as flown one after
another: a worker builds the plant kind it needs once (JSBSim load, trim, linearisation; cached
per worker), flies the run, writes its CSV and its own figures and returns the summary entry and
the time history.
The scenario's figures (paths, overlays) are drawn by the parent once the workers have exited,
so that their memory is not held meanwhile.

Workers are started with ``spawn`` (no state inherited from the parent: JSBSim and numba are
built fresh in each) and ignore SIGINT: an interrupt reaches the parent, which terminates the
pool, removes any temporary file a worker was writing and marks the unfinished runs
``"interrupted"``. Worker processes do not draw progress bars.
"""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from multiprocessing.pool import Pool
from pathlib import Path
from typing import Any

#: Per-worker cache of built plant setups: (scenario name, plant kind, the vehicle with its trim
#: condition, plant step) → setup or reason.
_SETUPS: dict[tuple[Any, ...], Any] = {}


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def worker_pool(jobs: int) -> Iterator[Pool]:
    """Yield a pool of ``jobs`` spawned workers; terminated (not joined) on any exception."""
    pool = multiprocessing.get_context("spawn").Pool(jobs, initializer=_ignore_sigint)
    try:
        yield pool
    except BaseException:
        pool.terminate()
        pool.join()
        raise
    pool.close()
    pool.join()


def fly_one(scenario: Any, plant: str, controller: int, folder: Path, plots: bool,
            seed: int | None = None) -> Any:
    """Worker task: fly run (``plant``, ``controllers[controller]``, ``seed``), write its files.

    ``seed`` is the run's (one of the scenario's ``seeds``; None for a single ``seed``).

    Returns what :func:`flightsim.onerun.fly_or_fail` returns.
    """
    from dataclasses import replace

    from flightsim.onerun import fly_or_fail
    from flightsim.scenario import PlantKind
    from flightsim.scenario.build import build_setups

    kind = PlantKind(plant)
    # the trim (heading included) and the step are in the key: a setup is trimmed and
    # linearised at them, so another scenario of the same name must not reuse it
    key = (scenario.name, plant, scenario.aircraft, scenario.model, scenario.plant_dt_s)
    if key not in _SETUPS:
        _SETUPS[key] = build_setups(replace(scenario, plants=(kind,)))[kind]
    return fly_or_fail(scenario, _SETUPS[key], kind, scenario.controllers[controller], folder,
                       seed=seed, plots=plots, progress=False)


def remove_temporaries(folder: Path) -> None:
    """Delete the hidden temporary files (``.<name>.<pid>.<hex>.tmp``) a terminated worker left."""
    for tmp in folder.glob(".*.tmp"):
        tmp.unlink(missing_ok=True)


def default_jobs(n_runs: int) -> int:
    """Return the default number of workers: one per core, at most one per run, at least 1."""
    return max(1, min(n_runs, multiprocessing.cpu_count()))


