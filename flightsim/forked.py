"""A list of independent tasks shared by this process and one forked child.

The scenario's figures (paths, overlays) need every run's time history, which only the parent
holds once the workers are gone: sending them to a spawned worker would pickle hundreds of MB,
and the parent alone would draw them one after another while the other core idles. A forked
child inherits them (copy on write) with matplotlib already imported; parent and child take the
tasks one by one as they become free, each writes its files itself (atomically, as every figure
is), and the child reports its results through a pipe. Fork is used only where it is safe: on
Linux and with this process single-threaded (no thread can hold a lock the child would inherit
taken); elsewhere, or with ``jobs`` < 2, the tasks are done here in order.

Whatever happens to the child, nothing is lost: a child that dies, is killed or sends an
unreadable report has its tasks done again by the parent; an interrupt of the parent kills the
child and removes the temporary file it may have been writing.
"""

from __future__ import annotations

import json
import os
import signal
import struct
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, BinaryIO

from flightsim.results.files import remove_temporaries

__all__ = ["can_fork", "split_map"]


def can_fork() -> bool:
    """Whether a forked child can take a share of the tasks here (Linux, one thread)."""
    return (sys.platform.startswith("linux") and hasattr(os, "fork")
            and threading.active_count() == 1)


def split_map(fn: Callable[[Any], str | None], tasks: Sequence[Any], *, jobs: int,
              folder: Path | None = None) -> list[str | None]:
    """Return ``[fn(t) for t in tasks]``, shared with a forked child as each becomes free.

    The two processes take the next task from one pipe of task numbers (a read of one number
    is atomic), so neither waits while the other has work queued: no cost model is needed.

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
    queue_r, queue_w = os.pipe()
    with os.fdopen(queue_w, "wb") as queue:  # every number queued before the fork
        queue.write(b"".join(_TOKEN.pack(i) for i in range(len(tasks))))
    report_r, report_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: its share, the results on the pipe, never back into the caller
        os.close(report_r)
        _child(fn, tasks, queue_r, report_w)
    os.close(report_w)
    report = os.fdopen(report_r, "rb")
    results: list[str | None] = [None] * len(tasks)
    mine: set[int] = set()
    try:
        for i in _taken(queue_r):
            mine.add(i)
            results[i] = fn(tasks[i])
        theirs = _collect(report, pid, folder)
    except BaseException:
        _kill(pid, report, folder)
        raise
    finally:
        os.close(queue_r)
    for i in range(len(tasks)):  # what the child did not report is done here
        if i not in mine:
            results[i] = theirs[i] if i in theirs else fn(tasks[i])
    return results


#: A task number on the queue pipe (4 bytes: one read takes one whole number).
_TOKEN = struct.Struct("<I")


def _taken(queue_r: int) -> Iterator[int]:
    """Yield task numbers read from the queue pipe until it is empty."""
    while len(data := os.read(queue_r, _TOKEN.size)) == _TOKEN.size:
        yield _TOKEN.unpack(data)[0]


def _child(fn: Callable[[Any], str | None], tasks: Sequence[Any], queue_r: int,
           report_w: int) -> None:
    """Take tasks off the queue, write their results to ``report_w`` as JSON, and exit."""
    status = 1
    try:
        for s in (signal.SIGINT, signal.SIGTERM):  # the parent's handlers would unwind its stack
            signal.signal(s, signal.SIG_DFL)
        done = {i: fn(tasks[i]) for i in _taken(queue_r)}
        with os.fdopen(report_w, "wb") as pipe:
            pipe.write(json.dumps(done).encode())
        status = 0
    finally:
        os._exit(status)  # no atexit handlers, no flush of the parent's buffered output


def _collect(pipe: BinaryIO, pid: int, folder: Path | None) -> dict[int, str | None]:
    """Read the child's results and reap it; empty when it did not exit cleanly.

    A child that died may have left the file it was writing half-done in ``folder``: removed
    (this process has finished its own tasks by now, so none of its files is half-done).
    """
    with pipe:
        data = pipe.read()
    _, status = os.waitpid(pid, 0)
    if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
        if folder is not None:
            remove_temporaries(folder)
        return {}
    try:
        done = json.loads(data)
    except ValueError:
        return {}
    if not isinstance(done, dict):
        return {}
    return {int(k): v for k, v in done.items() if v is None or isinstance(v, str)}


def _kill(pid: int, pipe: BinaryIO, folder: Path | None) -> None:
    """Kill and reap the child; remove the temporary file it may have left half-written."""
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except (ProcessLookupError, ChildProcessError):
        pass  # already reaped by the reader
    pipe.close()
    if folder is not None:
        remove_temporaries(folder)
