"""Setpoints from the outer loop: a guidance law driving the inner-loop CVs.

A guidance law (e.g. :class:`guidance.algorithm2.Algorithm2Guidance`) runs at its own rate on the
plant's position and heading and returns a command; a translation given with it turns the
command into setpoints of the control loops' CVs, as deviations from the trim point (for
Algorithm 2: ``theta_rad`` ← Δθ, ``airspeed_mps`` ← ΔV, ``phi_rad`` ← φ − φ_trim,
``beta_rad`` ← β − β_trim; see ``flightsim.scenario.guidance``). Between guidance steps the
setpoints are held.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from guidance.paths import Path, PathTracker

#: The plant signals a guidance law reads: position (north, east, altitude) and heading.
POSITION_SIGNALS = ("north_m", "east_m", "alt_m")
HEADING_SIGNAL = "psi_rad"


class GuidanceLaw(Protocol):
    """What the loop needs from a guidance law."""

    @property
    def waypoints_m(self) -> np.ndarray:
        """The reference waypoints, (N, 3): north_m, east_m, alt_m."""
        ...

    def reset(self) -> None:
        """Start again at the first waypoint."""
        ...

    def advance(self, t_s: float, position_m: np.ndarray, psi_rad: float) -> Any:
        """Return the command at ``t_s`` (it has ``ref_north_m``, ``ref_east_m``, ``ref_alt_m``)."""
        ...


#: Turns a guidance command into CV setpoint deviations: (command, trim values) -> {cv: value}.
CommandToSetpoints = Callable[[Any, Mapping[str, float]], dict[str, float]]


@dataclass(frozen=True)
class GuidedSetpoint:
    """One guidance step's setpoints.

    Attributes
    ----------
    deviations
        CV name → setpoint as a deviation from trim (CV units).
    command
        The guidance command they came from (active waypoint, heading command, …).
    """

    deviations: dict[str, float]
    command: Any


class GuidedSetpoints:
    """A guidance law as a setpoint source for the control loops.

    Parameters
    ----------
    law
        The guidance law (its waypoints placed at the aircraft's start).
    commands
        The CVs the law commands.
    to_setpoints
        Turns a command into those CVs' setpoint deviations.
    trim
        Trim value of each commanded CV (absolute), for laws that command absolute values.
    signal_names
        Names of the plant signals, to find position and heading.
    dt_s
        Guidance period in seconds (setpoints are held in between).
    extra_signals
        Further plant signals the law reads, passed (in this order, as one array) as the
        fourth argument of its ``advance``; none for a law that reads position and heading only.
    path
        The mission's reference path; with ``end_on_complete`` the run ends once the aircraft
        has passed its end (:meth:`passed_end`).
    end_on_complete
        End the run when the path's end is passed.
    """

    def __init__(self, law: GuidanceLaw, commands: Sequence[str],
                 to_setpoints: CommandToSetpoints, trim: Mapping[str, float],
                 signal_names: Sequence[str], dt_s: float, *,
                 extra_signals: Sequence[str] = (), path: Path | None = None,
                 end_on_complete: bool = False) -> None:
        if not dt_s > 0.0:
            raise ValueError(f"guidance dt_s must be > 0, got {dt_s}")
        self.law = law
        self.commands = tuple(commands)
        self.dt_s = float(dt_s)
        self._to_setpoints = to_setpoints
        self._trim = {cv: float(trim.get(cv, 0.0)) for cv in self.commands}
        self._pos = [list(signal_names).index(s) for s in POSITION_SIGNALS]
        self._psi = list(signal_names).index(HEADING_SIGNAL)
        self._extra = [list(signal_names).index(s) for s in extra_signals]
        self.path = path
        self._tracker = PathTracker(path) if path is not None and end_on_complete else None
        self._next_t_s = 0.0
        self._last: GuidedSetpoint | None = None

    @property
    def active_waypoint_m(self) -> np.ndarray:
        """The active waypoint (north_m, east_m, alt_m); the first one before the first step."""
        if self._last is None:
            return np.array(self.law.waypoints_m[0], dtype=float)
        c = self._last.command
        return np.array([c.ref_north_m, c.ref_east_m, c.ref_alt_m])

    def reset(self) -> None:
        """Start again at the first waypoint."""
        self.law.reset()
        if self._tracker is not None:
            self._tracker.reset()
        self._next_t_s = 0.0
        self._last = None

    def update(self, t_s: float, signals: np.ndarray) -> GuidedSetpoint:
        """Return the setpoints at ``t_s``, running the guidance law when its step is due."""
        if self._last is None or t_s + 1e-9 >= self._next_t_s:
            if self._extra:
                cmd = self.law.advance(t_s, signals[self._pos], float(signals[self._psi]),
                                       signals[self._extra])  # type: ignore[call-arg]
            else:
                cmd = self.law.advance(t_s, signals[self._pos], float(signals[self._psi]))
            self._last = GuidedSetpoint(deviations=self._to_setpoints(cmd, self._trim),
                                        command=cmd)
            self._next_t_s = t_s + self.dt_s
        return self._last

    def passed_end(self, signals: np.ndarray) -> bool:
        """Return True when the run should end: ``end_on_complete`` and the path's end passed.

        Called with the true (not measured) signals at every plant step, so the run ends at the
        sample where :func:`flightsim.results.mission.mission_metrics` finds the mission complete.
        """
        if self._tracker is None:
            return False
        return self._tracker.passed_end(float(signals[self._pos[0]]),
                                        float(signals[self._pos[1]]))
