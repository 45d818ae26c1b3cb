"""flightsim.forked: half the tasks in a forked child, nothing lost whatever the child does.

Fork needs a single-threaded process, and the suite's process is not one by the time these
tests run (earlier tests leave threads behind), so :func:`test_in_a_fresh_process` runs this
module again in a fresh interpreter, where every other test must run, not skip.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from flightsim import forked

#: Set in the fresh interpreter of :func:`test_in_a_fresh_process`.
INNER = "FLIGHTSIM_FORKED_INNER"
LINUX = sys.platform.startswith("linux")


@pytest.fixture(autouse=True)
def _fresh_process(request: pytest.FixtureRequest) -> None:
    """Run the fork tests only in the fresh interpreter, and fail there if it cannot fork."""
    if request.node.name == "test_in_a_fresh_process":
        return
    if os.environ.get(INNER) != "1":
        pytest.skip("run by test_in_a_fresh_process in a single-threaded interpreter")
    if LINUX and not forked.can_fork():
        pytest.fail(f"the fresh interpreter has threads: {threading.enumerate()}")
    if not LINUX:
        pytest.skip("fork: Linux only")


@pytest.mark.skipif(not LINUX, reason="fork: Linux only")
def test_in_a_fresh_process() -> None:
    tests = [name for name in globals() if name.startswith("test_")
             and name != "test_in_a_fresh_process"]
    done = subprocess.run(
        [sys.executable, "-m", "pytest", __file__, "-q", "-p", "no:cacheprovider",
         "-k", "not test_in_a_fresh_process"],
        env={**os.environ, INNER: "1"}, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert re.search(rf"\b{len(tests)} passed\b", done.stdout), done.stdout
    assert "skipped" not in done.stdout, done.stdout


def _whose(task: int) -> str:
    return f"{os.getpid()}:{task}"


def test_both_processes_take_tasks_and_the_results_keep_their_order() -> None:
    def slow(task: int) -> str:
        time.sleep(0.05)  # long enough that the child, once forked, takes some
        return _whose(task)

    results = forked.split_map(slow, list(range(8)), jobs=2)
    assert [int(r.split(":")[1]) for r in results if r is not None] == list(range(8))
    pids = {int(r.split(":")[0]) for r in results if r is not None}
    assert os.getpid() in pids and len(pids) == 2


def test_a_task_is_done_once_by_whichever_process_is_free(tmp_path: Path) -> None:
    def mark(task: int) -> str:
        with (tmp_path / f"{task}.{os.getpid()}").open("x"):  # a second run of a task fails
            pass
        time.sleep(0.01 * (task % 3))
        return _whose(task)

    forked.split_map(mark, list(range(30)), jobs=2)
    assert sorted(int(p.name.split(".")[0]) for p in tmp_path.iterdir()) == list(range(30))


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


def test_a_killed_child_has_its_tasks_done_again_here(tmp_path: Path) -> None:
    parent = os.getpid()

    def die_in_child(task: int) -> str:
        if os.getpid() != parent:  # killed in the middle of writing a file
            (tmp_path / f".figure.{os.getpid()}.ab.tmp").write_text("half")
            os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(0.05)  # long enough that the child, once forked, takes one
        return _whose(task)

    results = forked.split_map(die_in_child, list(range(6)), jobs=2, folder=tmp_path)
    assert results == [_whose(t) for t in range(6)]
    assert not list(tmp_path.glob(".*.tmp"))  # its half-written file removed


def test_a_failed_task_in_the_child_stays_failed() -> None:
    parent = os.getpid()

    def fail_in_child(task: int) -> str | None:
        time.sleep(0.05)
        return None if os.getpid() != parent else _whose(task)

    results = forked.split_map(fail_in_child, list(range(6)), jobs=2)
    assert None in results  # the child's failures are reported, not silently redone
    assert all(r == _whose(i) for i, r in enumerate(results) if r is not None)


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
        forked.split_map(slow_child, [0, 1, 2], jobs=2, folder=tmp_path)
    child = int(pid_file.read_text())
    with pytest.raises(ChildProcessError):  # killed and reaped: no zombie left
        os.waitpid(child, os.WNOHANG)
    assert not list(tmp_path.glob(".*.tmp"))
