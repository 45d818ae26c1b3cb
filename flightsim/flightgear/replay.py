"""Replaying a recorded run to FlightGear: ``flightsim replay RUN_CSV --flightgear HOST:PORT``.

Any run's CSV (JSBSim or linear plant) with position, attitude and airspeed columns
(:data:`flightsim.flightgear.frames.REQUIRED`) is sent as FGNetFDM packets, encoded by
flightsim (:mod:`flightsim.flightgear.fdm`), at ``rate_hz`` packets per simulated second and
``speed`` times real time. The packets hold the CSV's rows nearest to each 1 / rate step (no
interpolation), and ``cur_time`` is the row's time in ms.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.flightgear.fdm import encode
from flightsim.flightgear.frames import missing_columns, packets
from flightsim.flightgear.live import Endpoint, UdpSender, check_rate
from flightsim.plants.base import F16
from flightsim.plants.jsbsim import START_LAT_RAD, START_LON_RAD
from flightsim.sim.history import TimeHistory
from flightsim.sim.realtime import RealTimePacer


@dataclass(frozen=True)
class ReplayStats:
    """What a replay sent.

    Attributes
    ----------
    packets
        Packets sent.
    duration_s
        Simulated time covered, seconds.
    """

    packets: int
    duration_s: float


def read_run_csv(path: Path) -> TimeHistory:
    """Read a run's CSV for replay (FlightsimError: not a run's CSV, or columns missing)."""
    from flightsim.results.csv import read_history_csv

    try:
        history = read_history_csv(path)
    except OSError as exc:
        raise FlightsimError(f"{path}: {exc.strerror or exc}") from None
    except ValueError as exc:  # not numbers, ragged rows, no t_s column
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise FlightsimError(f"{path}: not a flightsim run CSV ({first})") from None
    gone = missing_columns(history.names)
    if gone:
        raise FlightsimError(f"{path}: no {', '.join(gone)} column(s); a replay needs position, "
                             "attitude and airspeed (a thesis model's run has none)")
    if history.t_s.size == 0:
        raise FlightsimError(f"{path}: the run has no rows")
    return history


def replay_rows(t_s: np.ndarray, rate_hz: float) -> np.ndarray:
    """Return the indices of the rows nearest to every 1 / ``rate_hz`` from the first time."""
    count = int(math.floor((t_s[-1] - t_s[0]) * rate_hz + 1e-9)) + 1
    targets = t_s[0] + np.arange(count) / rate_hz
    right = np.clip(np.searchsorted(t_s, targets), 0, t_s.size - 1)
    left = np.clip(right - 1, 0, None)
    nearer = np.abs(t_s[left] - targets) <= np.abs(t_s[right] - targets)
    return np.unique(np.where(nearer, left, right))


def replay(path: Path, endpoint: Endpoint, *, speed: float = 1.0, rate_hz: float = 30.0,
           clock: Callable[[], float] | None = None,
           sleep: Callable[[float], object] | None = None,
           on_start: Callable[[ReplayStats], object] | None = None) -> ReplayStats:
    """Send the run in ``path`` to ``endpoint`` as FGNetFDM packets, paced to wall time.

    Parameters
    ----------
    path
        A run's CSV (``runs/<scenario>/<run>.csv``).
    endpoint
        Where FlightGear listens (``--native-fdm=socket,in,<rate>,,<port>,udp``).
    speed
        Simulated seconds per wall second (1: as flown).
    rate_hz
        Packets per simulated second.
    clock, sleep
        Wall clock and sleep for the pacing (tests inject them).
    on_start
        Told what will be sent once the file is read, before the first packet.
    """
    if not (math.isfinite(speed) and speed > 0.0):
        raise FlightsimError(f"--speed: expected a number > 0, got {speed}")
    rate_hz = check_rate(rate_hz, "--rate")
    history = read_run_csv(Path(path))
    rows = replay_rows(history.t_s, rate_hz)
    frames = packets(history, rows, START_LAT_RAD, START_LON_RAD,
                     {s.name: s.full_deflection for s in F16.surfaces})
    stats = ReplayStats(len(frames), float(history.t_s[rows[-1]] - history.t_s[rows[0]]))
    if on_start is not None:
        on_start(stats)
    pacer = RealTimePacer(speed, clock=clock or time.monotonic, sleep=sleep or time.sleep)
    sender = UdpSender(endpoint)
    try:
        for k, frame in zip(rows, frames, strict=True):
            pacer(float(history.t_s[k]))
            sender.send(encode(frame))
    finally:
        sender.close()
    return stats
