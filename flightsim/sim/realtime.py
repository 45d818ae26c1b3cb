"""Holding a flight to wall-clock time: a pacer the loop calls with the simulated time.

:func:`flightsim.sim.loop.fly` calls its ``pace`` with the time of every plant step before
flying it; a :class:`RealTimePacer` sleeps until that much wall time has passed since the
first call (divided by ``speed``), so a 10 s flight takes 10 s. A step that is already late is
not waited for, and the lateness is not forgiven: a slow stretch is caught up afterwards, so
the flight still ends on time when the machine can keep up on average.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

#: A pacing hook: told the simulated time, seconds, before each plant step.
Pace = Callable[[float], object]


class RealTimePacer:
    """Sleep so that simulated time advances at ``speed`` times wall-clock time.

    Parameters
    ----------
    speed
        Simulated seconds per wall second (1: real time; 10: ten times faster).
    clock, sleep
        The wall clock (seconds, monotonic) and the sleep function; injected by tests.
    """

    def __init__(self, speed: float = 1.0, *, clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], object] = time.sleep) -> None:
        if not (math.isfinite(speed) and speed > 0.0):
            raise ValueError(f"pacing speed must be a number > 0, got {speed}")
        self.speed = float(speed)
        self._clock = clock
        self._sleep = sleep
        self._origin: float | None = None  # wall time at simulated time 0

    def __call__(self, t_s: float) -> None:
        """Wait until the wall clock reaches simulated time ``t_s`` (the first call starts it)."""
        now = self._clock()
        if self._origin is None:
            self._origin = now - t_s / self.speed
            return
        wait = self._origin + t_s / self.speed - now
        if wait > 0.0:
            self._sleep(wait)
