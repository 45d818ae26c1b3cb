"""Progress of a scenario's runs: tqdm bars with an ETA, per run and over all runs, on stderr.

::

    4 runs  48%|██████▊       | 374/780 s [00:09<00:09, 39.8 s/s]
    jsbsim-empc  62%|████████▋     | 121/195 s [00:04<00:02]
    linear-impc  35%|████▉         | 68/195 s [00:01<00:03]

One :class:`RunBoard` per scenario: a bar over all runs (simulated seconds flown of the runs'
total, so its ETA counts every worker) and a bar per run in flight. Runs flown in this process
report through :meth:`RunBoard.reporter`; runs flown by ``run --jobs`` workers send their
progress over a queue (:func:`queue_reporter`) that a thread of this process drains onto the
same board (:meth:`RunBoard.listen`). Reporters forward at most every ``min_interval_s`` of
wall time, so calling them at every controller step costs one clock read.

Whether bars are drawn (:func:`progress_wanted`): as asked (``--progress`` / ``--no-progress``,
``progress=`` in the API), else ``FLIGHTSIM_PROGRESS`` (``0`` off, ``1`` on), else on a
terminal or in a Jupyter kernel (:mod:`tqdm.auto` draws a widget there) and off in logs and
pipes, which then get no carriage returns.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, TextIO

__all__ = ["ENV_VAR", "Reporter", "RunBoard", "progress_wanted", "queue_reporter"]

#: Environment variable: ``0`` turns the bars off, ``1`` on (also without a terminal).
ENV_VAR = "FLIGHTSIM_PROGRESS"

#: Smallest wall time between two forwarded updates of one run, s (~10 redraws a second).
MIN_INTERVAL_S = 0.1


#: Called with the simulated time flown, s (at every controller step).
Reporter = Callable[[float], None]


def in_jupyter() -> bool:
    """Return whether this process is a Jupyter (IPython) kernel."""
    return "ipykernel" in sys.modules


def progress_wanted(requested: bool | None = None, stream: TextIO | None = None) -> bool:
    """Return whether to draw bars on ``stream`` (default stderr).

    ``requested`` wins when given; otherwise ``FLIGHTSIM_PROGRESS`` (``0`` / ``1``); otherwise
    bars are drawn on a terminal or in a Jupyter kernel.
    """
    if requested is not None:
        return requested
    env = os.environ.get(ENV_VAR, "").strip()
    if env in ("0", "1"):
        return env == "1"
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    try:
        tty = bool(isatty()) if callable(isatty) else False
    except (ValueError, OSError):  # a closed stream
        tty = False
    return tty or in_jupyter()


def _throttled(send: Callable[[float], None], min_interval_s: float,
               clock: Callable[[], float]) -> Reporter:
    """Return a reporter that forwards to ``send`` at most every ``min_interval_s``."""
    next_send = clock()

    def report(done_s: float) -> None:
        nonlocal next_send
        now = clock()
        if now >= next_send:
            next_send = now + min_interval_s
            send(done_s)

    return report


def queue_reporter(queue: Any, name: str, *, min_interval_s: float = MIN_INTERVAL_S,
                   clock: Callable[[], float] = time.monotonic) -> Reporter:
    """Return a reporter that puts ``(name, done_s)`` on a multiprocessing ``queue`` (workers)."""
    return _throttled(lambda done_s: queue.put((name, done_s)), min_interval_s, clock)


class RunBoard:
    """The progress bars of one scenario's runs.

    Parameters
    ----------
    runs
        Name → simulated duration of each run to fly, s.
    enabled
        Draw the bars; None: :func:`progress_wanted` of ``stream``.
    stream
        Where the bars go (default ``sys.stderr``).
    min_interval_s
        Smallest wall time between forwarded updates of one run, s.
    clock
        Wall clock, s (``time.monotonic``; replaceable in tests).
    """

    def __init__(self, runs: Mapping[str, float], *, enabled: bool | None = None,
                 stream: TextIO | None = None, min_interval_s: float = MIN_INTERVAL_S,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = progress_wanted(enabled, self.stream)
        self.min_interval_s = min_interval_s
        self._clock = clock
        self._total = {name: float(t) for name, t in runs.items()}
        self._done: dict[str, float] = {}
        self._bars: dict[str, Any] = {}
        self._finished: set[str] = set()
        self._lock = threading.RLock()
        self._overall = self._new_bar(f"{len(runs)} runs", sum(self._total.values()), True) \
            if self.enabled and len(runs) > 1 else None

    def reporter(self, name: str) -> Reporter:
        """Return the throttled reporter of run ``name`` (flown in this process)."""
        return _throttled(lambda done_s: self.update(name, done_s), self.min_interval_s,
                          self._clock)

    def update(self, name: str, done_s: float) -> None:
        """Record that run ``name`` has flown ``done_s`` simulated seconds."""
        if not self.enabled:
            return
        with self._lock:
            if name in self._finished or name not in self._total:
                return  # a late message from a worker whose run has already ended
            bar = self._bars.get(name)
            if bar is None:
                bar = self._bars[name] = self._new_bar(name, self._total[name], False)
            self._advance(name, bar, min(done_s, self._total[name]))

    def finish(self, name: str) -> None:
        """Close run ``name``'s bar (its line is then free); the overall bar counts it as done."""
        if not self.enabled:
            return
        with self._lock:
            if name in self._finished:
                return
            self._finished.add(name)
            bar = self._bars.pop(name, None)
            if bar is not None:
                bar.close()
            # a run that ended early (diverged, failed) leaves nothing more to wait for
            if self._overall is not None:
                self._overall.update(self._total.get(name, 0.0) - self._done.get(name, 0.0))
            self._done[name] = self._total.get(name, 0.0)

    def write(self, line: str) -> None:
        """Print ``line`` on stdout without tearing the bars."""
        if not self.enabled:
            print(line)
            return
        from tqdm.auto import tqdm

        with self._lock:
            tqdm.write(line, file=sys.stdout)

    def close(self) -> None:
        """Close every bar (idempotent)."""
        with self._lock:
            for bar in self._bars.values():
                bar.close()
            self._bars.clear()
            if self._overall is not None:
                self._overall.close()
                self._overall = None

    @contextmanager
    def listen(self, queue: Any) -> Iterator[None]:
        """Draw the ``(name, done_s)`` messages workers put on ``queue`` while in the block."""
        def drain() -> None:
            while (message := queue.get()) is not None:
                self.update(*message)

        thread = threading.Thread(target=drain, name="flightsim-progress", daemon=True)
        thread.start()
        try:
            yield
        finally:
            queue.put(None)
            thread.join(timeout=5.0)

    def __enter__(self) -> RunBoard:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _advance(self, name: str, bar: Any, done_s: float) -> None:
        step = done_s - self._done.get(name, 0.0)
        if step <= 0.0:
            return
        self._done[name] = done_s
        bar.update(step)
        if self._overall is not None:
            self._overall.update(step)

    def _new_bar(self, desc: str, total_s: float, leave: bool) -> Any:
        """Return a bar of simulated seconds (tqdm gives each open bar its own line)."""
        from tqdm.auto import tqdm

        return tqdm(total=total_s, desc=desc, unit="s", file=self.stream, leave=leave,
                    mininterval=self.min_interval_s, dynamic_ncols=True,
                    bar_format="{desc} {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s "
                               "[{elapsed}<{remaining}]")
