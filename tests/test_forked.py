"""flightsim.forked: half the tasks in a forked child, nothing lost whatever the child does."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from flightsim import forked


@pytest.fixture(autouse=True)
def _single_threaded() -> None:
    """Fork needs Linux and this process single-threaded (checked when each test runs)."""
    if not forked.can_fork():
        pytest.skip(f"cannot fork here: {threading.active_count()} threads")


def _whose(task: int) -> str:
    return f"{os.getpid()}:{task}"


def test_the_child_does_every_other_task_and_the_results_keep_their_order() -> None:
    results = forked.split_map(_whose, list(range(7)), jobs=2)
    pids = [int(r.split(":")[0]) for r in results if r is not None]
    assert [int(r.split(":")[1]) for r in results if r is not None] == list(range(7))
    assert set(pids[0::2]) == {os.getpid()}
    (child,) = set(pids[1::2])
    assert child != os.getpid()


def test_one_job_or_one_task_stays_in_this_process() -> None:
    assert forked.split_map(_whose, [0, 1, 2], jobs=1) == [_whose(t) for t in (0, 1, 2)]
    assert forked.split_map(_whose, [5], jobs=2) == [_whose(5)]


def test_a_running_thread_keeps_the_tasks_here() -> None:
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait)
    thread.start()
    try:
        assert not forked.can_fork()
        assert forked.split_map(_whose, [0, 1], jobs=2) == [_whose(0), _whose(1)]
    finally:
        stop.set()
        thread.join()


def test_a_killed_child_has_its_tasks_done_again_here() -> None:
    parent = os.getpid()

    def die_in_child(task: int) -> str:
        if os.getpid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return _whose(task)

    assert forked.split_map(die_in_child, [0, 1, 2, 3], jobs=2) == [_whose(t) for t in range(4)]


def test_a_failed_task_in_the_child_stays_failed() -> None:
    parent = os.getpid()

    def fail_odd(task: int) -> str | None:
        return None if task % 2 and os.getpid() != parent else _whose(task)

    results = forked.split_map(fail_odd, [0, 1, 2, 3], jobs=2)
    assert results[1] is None and results[3] is None
    assert results[0] == _whose(0) and results[2] == _whose(2)


def test_an_interrupt_here_kills_the_child_and_removes_its_temporary(tmp_path: Path) -> None:
    parent = os.getpid()
    pid_file = tmp_path / "child.pid"

    def slow_child(task: int) -> str:
        if os.getpid() != parent:
            (tmp_path / f".figure.{os.getpid()}.ab.tmp").write_text("half")
            pid_file.write_text(str(os.getpid()))
            time.sleep(60.0)
            return "never"
        while not pid_file.exists():
            time.sleep(0.01)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        forked.split_map(slow_child, [0, 1], jobs=2, folder=tmp_path)
    child = int(pid_file.read_text())
    with pytest.raises(ChildProcessError):  # killed and reaped: no zombie left
        os.waitpid(child, os.WNOHANG)
    assert not list(tmp_path.glob(".*.tmp"))
