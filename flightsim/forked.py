"""A list of independent tasks done by this process and one forked child, half each.

The scenario's figures (paths, overlays) need every run's time history, which only the parent
holds once the workers are gone: sending them to a spawned worker would pickle hundreds of MB,
and the parent alone would draw them one after another while the other core idles. A forked
child inherits them (copy on write) with matplotlib already imported, draws every other task,
writes its files itself (atomically, as every figure is) and reports the results through a
pipe. Fork is used only where it is safe: on Linux and with this process single-threaded (no
thread can hold a lock the child would inherit taken); elsewhere, or with ``jobs`` < 2, the
tasks are done here in order.

Whatever happens to the child, nothing is lost: a child that dies, is killed or sends an
unreadable report has its tasks done again by the parent; an interrupt of the parent kills the
child and removes the temporary file it may have been writing.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, BinaryIO

__all__ = ["can_fork", "split_map"]


def can_fork() -> bool:
    """Whether a forked child can take a share of the tasks here (Linux, one thread)."""
    return (sys.platform.startswith("linux") and hasattr(os, "fork")
            and threading.active_count() == 1)


def split_map(fn: Callable[[Any], str | None], tasks: Sequence[Any], *, jobs: int,
              folder: Path | None = None) -> list[str | None]:
    """Return ``[fn(t) for t in tasks]``, every other task done by a forked child.

    Parameters
    ----------
    fn
        The task: returns a short string (a file name) or None for a task that failed; it must
        not raise (the figures' :func:`flightsim.onerun.draw` catches its errors).
    tasks
        The tasks, independent of each other.
    jobs
        Processes allowed; the child is forked only with ``jobs`` ≥ 2 (and :func:`can_fork`).
    folder
        Where the tasks write, for removing a killed child's temporary files; None: nothing.
    """
    if jobs < 2 or len(tasks) < 2 or not can_fork():
        return [fn(t) for t in tasks]
    theirs = list(range(1, len(tasks), 2))
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: its share, the results on the pipe, never back into the caller
        os.close(read_fd)
        _child(fn, [tasks[i] for i in theirs], write_fd)
    os.close(write_fd)
    pipe = os.fdopen(read_fd, "rb")
    results: list[str | None] = [None] * len(tasks)
    try:
        for i in range(0, len(tasks), 2):
            results[i] = fn(tasks[i])
        reported = _collect(pipe, pid, len(theirs))
    except BaseException:
        _kill(pid, pipe, folder)
        raise
    for i, result in zip(theirs, reported or [fn(tasks[i]) for i in theirs], strict=True):
        results[i] = result
    return results


def _child(fn: Callable[[Any], str | None], tasks: list[Any], write_fd: int) -> None:
    """Do ``tasks``, write their results to ``write_fd`` as JSON and exit (no clean-up runs)."""
    status = 1
    try:
        for s in (signal.SIGINT, signal.SIGTERM):  # the parent's handlers would unwind its stack
            signal.signal(s, signal.SIG_DFL)
        data = json.dumps([fn(t) for t in tasks]).encode()
        with os.fdopen(write_fd, "wb") as pipe:
            pipe.write(data)
        status = 0
    finally:
        os._exit(status)  # no atexit handlers, no flush of the parent's buffered output


def _collect(pipe: BinaryIO, pid: int, n: int) -> list[str | None] | None:
    """Read the child's results and reap it; None when it did not report all ``n``."""
    with pipe:
        data = pipe.read()
    _, status = os.waitpid(pid, 0)
    if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
        return None
    try:
        results = json.loads(data)
    except ValueError:
        return None
    if (not isinstance(results, list) or len(results) != n
            or not all(r is None or isinstance(r, str) for r in results)):
        return None
    return results


def _kill(pid: int, pipe: BinaryIO, folder: Path | None) -> None:
    """Kill and reap the child; remove the temporary file it may have left half-written."""
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except (ProcessLookupError, ChildProcessError):
        pass  # already reaped by the reader
    pipe.close()
    if folder is not None:
        from flightsim.parallel import remove_temporaries

        remove_temporaries(folder)
