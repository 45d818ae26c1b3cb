"""A one-line progress bar for a run, on stderr.

::

    jsbsim-empc [##########..........]  50%  97.5/195.0 s  4.1 s wall

Cheap enough to call every plant step: :meth:`ProgressBar.update` redraws at most every
``min_interval_s`` (0.1 s: ~10 times a second) and otherwise only reads the clock. The bar is
drawn only when its stream is a terminal and ``FLIGHTSIM_PROGRESS`` is not ``0``; otherwise
every call does nothing, so logs and pipes get no carriage returns. :meth:`~ProgressBar.close`
draws the final state and ends the line.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from types import TracebackType
from typing import TextIO

__all__ = ["ENV_VAR", "ProgressBar", "progress_enabled"]

#: Environment variable that turns the bar off when set to ``0``.
ENV_VAR = "FLIGHTSIM_PROGRESS"


def progress_enabled(stream: TextIO) -> bool:
    """Return whether a bar should be drawn on ``stream``: a TTY, and ``FLIGHTSIM_PROGRESS`` ≠ 0."""
    if os.environ.get(ENV_VAR, "").strip() == "0":
        return False
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty()) if callable(isatty) else False
    except (ValueError, OSError):  # a closed stream
        return False


class ProgressBar:
    """Progress of one run in simulated seconds.

    Parameters
    ----------
    total_s
        Simulated duration of the run, s (> 0 for a meaningful bar).
    label
        Text before the bar (the run name).
    stream
        Where to draw (default: ``sys.stderr`` at construction).
    enabled
        Force the bar on or off; default :func:`progress_enabled` of the stream.
    min_interval_s
        Smallest wall time between redraws, s.
    width
        Bar width in characters.
    clock
        Wall clock, s (``time.monotonic``; replaceable in tests).
    """

    def __init__(self, total_s: float, label: str = "", *, stream: TextIO | None = None,
                 enabled: bool | None = None, min_interval_s: float = 0.1, width: int = 24,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.total_s = float(total_s)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.enabled = progress_enabled(self.stream) if enabled is None else enabled
        self.min_interval_s = min_interval_s
        self.width = width
        self._clock = clock
        self._start = clock()
        self._next_draw = self._start
        self._done_s = 0.0
        self._shown = 0
        self._closed = False

    def update(self, done_s: float, note: str = "") -> None:
        """Record ``done_s`` simulated seconds; redraw if ``min_interval_s`` has passed."""
        if not self.enabled or self._closed:
            return
        self._done_s = done_s
        now = self._clock()
        if now < self._next_draw:
            return
        self._next_draw = now + self.min_interval_s
        self._draw(now, note)

    def close(self, note: str = "") -> None:
        """Draw the final state and end the line (once; later calls do nothing)."""
        if self._closed:
            return
        self._closed = True
        if self.enabled:
            self._draw(self._clock(), note)
            self.stream.write("\n")
            self.stream.flush()

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def render(self, wall_s: float, note: str = "") -> str:
        """Return the bar's text for the current progress and ``wall_s`` of wall time."""
        fraction = min(max(self._done_s / self.total_s, 0.0), 1.0) if self.total_s > 0 else 0.0
        filled = int(round(fraction * self.width))
        bar = "#" * filled + "." * (self.width - filled)
        text = (f"{self.label} [{bar}] {100 * fraction:3.0f}%  "
                f"{self._done_s:.1f}/{self.total_s:.1f} s  {wall_s:.1f} s wall")
        return f"{text}  {note}" if note else text

    def _draw(self, now: float, note: str) -> None:
        text = self.render(now - self._start, note)
        pad = max(0, self._shown - len(text))
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()
        self._shown = len(text)
