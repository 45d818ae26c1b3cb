"""Workers started ahead by ``run``: sized from the file, taken over by the feed, else ended."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from test_parallel_runs import DOC

from flightsim import parallel

ROOT = Path(__file__).resolve().parent.parent


def _write(tmp_path: Path, doc: object, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc)
    return path


def test_runs_in_file_counts_plants_controllers_and_seeds(tmp_path):
    assert parallel.runs_in_file(ROOT / "scenarios" / "helix_faults.yaml") == 4
    assert parallel.runs_in_file(_write(tmp_path, DOC)) == 2
    assert parallel.runs_in_file(_write(tmp_path, {**DOC, "seeds": [1, 2, 3]})) == 6


@pytest.mark.parametrize("text", ["plants: [linear]\n", "[1, 2]\n", "plants: linear\n"
                                  "controllers: []\n", "{unclosed: [\n", "\x00\xff"])
def test_runs_in_file_gives_none_for_what_it_cannot_read(tmp_path, text):
    assert parallel.runs_in_file(_write(tmp_path, text)) is None
    assert parallel.runs_in_file(tmp_path / "missing.yaml") is None


def test_runs_in_file_does_not_read_a_large_file(tmp_path):
    path = _write(tmp_path, {**DOC, "description": "x" * (parallel._PEEK_BYTES + 1)})
    assert parallel.runs_in_file(path) is None


def test_runs_in_file_does_not_read_a_device_a_fifo_or_aliases(tmp_path):
    assert parallel.runs_in_file(Path("/dev/zero")) is None  # it would read forever
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.yaml")
        assert parallel.runs_in_file(tmp_path / "fifo.yaml") is None  # nor wait for a writer
    aliases = "plants: &p [linear, linear]\ncontrollers: [*p, *p, *p]\nseeds: [*p, *p]\n"
    assert parallel.runs_in_file(_write(tmp_path, aliases)) == 12  # shared, not copied
    levels = "".join(f"m{i}: &m{i} {{<<: [{', '.join([f'*m{i - 1}'] * 9)}], k{i}: 1}}\n"
                     for i in range(1, 10))  # 9 levels of 9 merged copies: 9^9 entries
    merges = "m0: &m0 {a: 1}\n" + levels + "plants: [linear]\ncontrollers: [a]\n"
    assert parallel.runs_in_file(_write(tmp_path, merges)) is None


def _workers(pool: object) -> list[object]:
    """The pool's worker processes (spawned when the tasks were submitted)."""
    return list(getattr(pool, "_processes", {}).values())


def test_a_feed_takes_the_workers_started_ahead():
    parallel.prestart(1, progress=False)
    try:
        pool = parallel._AHEAD[0][0]
        feed = parallel.WorkerFeed(1, os.getpid, {0: ()})
        (key, (pid, reason)), = list(feed.outcomes())
        feed.join()
        assert (key, reason) == (0, None) and pid != os.getpid()
        assert feed._pool is pool and not parallel._AHEAD
    finally:
        parallel.discard_prestarted()


def test_workers_that_do_not_fit_are_ended_and_new_ones_started():
    parallel.prestart(1, progress=False)
    ahead = parallel._AHEAD[0][0]
    workers = _workers(ahead)
    assert len(workers) == 1 and workers[0].is_alive()
    queue = parallel.progress_queue()  # bars wanted now: the workers ahead have no queue
    pool = parallel._new_pool(1, queue)
    try:
        assert pool is not ahead and not parallel._AHEAD
        assert not workers[0].is_alive()
    finally:
        pool.shutdown()


def test_discard_ends_the_workers_no_feed_took():
    parallel.prestart(2, progress=True)
    pool, count, queue = parallel._AHEAD[0]
    workers = _workers(pool)
    assert count == len(workers) == 2 and parallel.progress_queue() is queue
    parallel.discard_prestarted()
    assert not parallel._AHEAD and not any(w.is_alive() for w in workers)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "flightsim", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300, check=False)


def test_the_command_line_flies_on_the_workers_it_started_ahead(tmp_path):
    path = _write(tmp_path, DOC, "par.yaml")
    done = _cli("run", str(path), "--out", str(tmp_path / "out"), "--jobs", "2")
    assert done.returncode == 0, done.stderr
    folder = tmp_path / "out" / "par"
    assert (folder / "linear-a.csv").is_file() and (folder / "linear-b.csv").is_file()


def test_bad_input_after_the_workers_started_is_one_line_and_status_2(tmp_path):
    bad = {**DOC, "controllers": [{**DOC["controllers"][0], "dt_s": -1.0}, DOC["controllers"][1]]}
    done = _cli("run", str(_write(tmp_path, bad)), "--out", str(tmp_path / "out"), "--jobs", "2")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "dt_s" in lines[0] and "Traceback" not in done.stderr, done.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
