"""What a flight is asked to do besides being controlled: duration, setpoints, faults, sensors.

Everything here is plain data and small objects, built from a scenario by
:mod:`flightsim.scenario.build` or by hand (the Python API); the loop (:mod:`flightsim.sim.loop`)
never sees the scenario schema.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from flightsim.sim.disturbances import Disturbance
from flightsim.sim.faults import Fault
from flightsim.sim.sensors import PerfectSensors, Sensors, WhiteNoise

#: Tolerance when comparing a simulated time with a scheduled time, seconds.
TIME_EPS_S = 1e-9
#: The random stream of the surfaces' position sensors (the signals' sensors draw from 0).
ACTUATOR_STREAM = 1


@dataclass(frozen=True)
class Schedule:
    """A setpoint as a deviation from trim: piecewise constant, or piecewise linear.

    Attributes
    ----------
    steps
        ``(t_s, value)`` pairs, time in seconds strictly increasing, value in the CV's unit. The
        value holds from ``t_s`` until the next step; before the first step it is 0.
    linear
        Interpolate linearly between the points instead (held before the first and after the
        last point).
    """

    steps: tuple[tuple[float, float], ...] = ()
    linear: bool = False

    def value_at(self, t_s: float) -> float:
        """Return the setpoint deviation at time ``t_s``."""
        if self.linear and self.steps:
            ts, vs = zip(*self.steps, strict=True)
            return float(np.interp(t_s, ts, vs))
        value = 0.0
        for t_step, v in self.steps:
            if t_step <= t_s + TIME_EPS_S:
                value = v
            else:
                break
        return value

    @property
    def last_change_s(self) -> float:
        """Time of the last step, seconds (0 when there is none)."""
        return self.steps[-1][0] if self.steps else 0.0


@dataclass(frozen=True)
class DivergenceLimits:
    """When a flight is stopped as diverged (besides NaN/Inf in any signal).

    Attributes
    ----------
    min_alt_m
        Altitude floor, metres above sea level.
    max_abs_alpha_rad
        Largest |angle of attack|, rad.
    min_airspeed_mps, max_airspeed_mps
        Airspeed envelope, m/s.
    """

    min_alt_m: float = 100.0
    max_abs_alpha_rad: float = 0.7
    min_airspeed_mps: float = 60.0
    max_airspeed_mps: float = 400.0


@dataclass(frozen=True)
class FlightPlan:
    """The flight besides its controller: how long, which setpoints, faults and sensors.

    Attributes
    ----------
    duration_s
        Simulated time, seconds (a whole number of plant steps).
    setpoints
        CV name → schedule (deviation from trim); a CV without one holds 0. Guidance, when
        given to the loop, overrides the CVs it commands.
    faults
        Faults, each applied to the plant at its ``t_s``.
    sensors
        What the controller sees of the plant's signals (noise, seeded).
    divergence
        When the flight is stopped as diverged.
    disturbances
        Process disturbances on inputs or state rates (:mod:`flightsim.sim.disturbances`).
    disturbance_seed
        Seed of the disturbances' noise (the run's seed).
    actuator_noise_std
        White-noise standard deviation of each surface's position sensor (plant input name →
        input units; absent: 0), read only by loops whose fault decisions monitor positions.
    actuator_seed
        Seed of that noise (the run's seed; its own stream, so the signals' draws are unchanged).
    """

    duration_s: float
    setpoints: Mapping[str, Schedule] = field(default_factory=dict)
    faults: tuple[Fault, ...] = ()
    sensors: Sensors = field(default_factory=PerfectSensors)
    divergence: DivergenceLimits = field(default_factory=DivergenceLimits)
    disturbances: tuple[Disturbance, ...] = ()
    disturbance_seed: int = 0
    actuator_noise_std: Mapping[str, float] = field(default_factory=dict)
    actuator_seed: int = 0

    def actuator_sensors(self, inputs: Sequence[str]) -> Sensors:
        """Return the position sensors of the plant inputs ``inputs`` (reset, seeded)."""
        std = np.array([self.actuator_noise_std.get(name, 0.0) for name in inputs])
        if not np.any(std):
            return PerfectSensors()
        return WhiteNoise(std, self.actuator_seed, stream=ACTUATOR_STREAM)

    def setpoint(self, cv: str) -> Schedule:
        """Return the schedule of ``cv`` (an empty one, i.e. 0, if there is none)."""
        return self.setpoints.get(cv, Schedule())
