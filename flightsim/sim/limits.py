"""Actuator position and rate limits of a plant's inputs, and how the loop applies them.

An aircraft's limits are data (``aircraft/<name>/aircraft.yaml``; the F-16's are thesis Table
5.11 with the ERRATA corrections); a scenario may narrow them per surface. Rate limits are per
second; a controller running at dT may move a surface by at most ``rate_max_per_s * dT`` per
step (Tables 5.10 and 5.12 list those per-step values).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from flightsim.plants.aircraft import AircraftData
from flightsim.plants.base import F16

#: Slack allowed when checking that an applied input respects a limit (physical units).
LIMIT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ActuatorLimit:
    """Position and rate limits of one surface, in absolute physical units.

    Attributes
    ----------
    surface
        Surface (input) name, e.g. ``"elevator"``.
    min, max
        Position limits: rad for the control surfaces, 0..1 (normalised) for the throttle.
    rate_max_per_s
        Largest rate of change, in the position unit per second (rad/s, 1/s for throttle).
    """

    surface: str
    min: float
    max: float
    rate_max_per_s: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.min) and np.isfinite(self.max) and self.min < self.max):
            raise ValueError(f"{self.surface}: limits need min < max, got {self.min}, {self.max}")
        if not (np.isfinite(self.rate_max_per_s) and self.rate_max_per_s > 0.0):
            raise ValueError(f"{self.surface}: rate_max_per_s must be > 0, "
                             f"got {self.rate_max_per_s}")


def aircraft_limits(aircraft: AircraftData) -> dict[str, ActuatorLimit]:
    """Return an aircraft's actuator limits by surface (its ``aircraft.yaml``)."""
    return {s.name: ActuatorLimit(s.name, s.min, s.max, s.rate_max_per_s)
            for s in aircraft.surfaces}


#: The F-16's actuators (thesis Table 5.11 with ERRATA; aircraft/f16/aircraft.yaml).
F16_LIMITS: Mapping[str, ActuatorLimit] = aircraft_limits(F16)


def surface_of(input_name: str) -> str:
    """Return the surface a model input names (``"elevator_rad"`` -> ``"elevator"``)."""
    for suffix in ("_rad", "_deg", "_norm"):
        if input_name.endswith(suffix):
            return input_name[: -len(suffix)]
    return input_name


def default_limit(input_name: str) -> ActuatorLimit | None:
    """Return the F-16 limit of the surface an input names, or None if it is not an F-16 surface."""
    base = F16_LIMITS.get(surface_of(input_name))
    if base is None:
        return None
    return ActuatorLimit(input_name, base.min, base.max, base.rate_max_per_s)


@dataclass(frozen=True)
class LimitSet:
    """Limits of a plant's input vector, in input order, as arrays for the loop.

    Attributes
    ----------
    names
        Input names, in the plant's input order.
    min, max
        Position limits per input (physical units).
    rate_max_per_s
        Rate limits per input (unit per second).
    """

    names: tuple[str, ...]
    min: np.ndarray
    max: np.ndarray
    rate_max_per_s: np.ndarray

    @classmethod
    def from_limits(cls, limits: Sequence[ActuatorLimit]) -> LimitSet:
        """Stack per-surface limits, in the order given."""
        return cls(
            names=tuple(lim.surface for lim in limits),
            min=np.array([lim.min for lim in limits], dtype=float),
            max=np.array([lim.max for lim in limits], dtype=float),
            rate_max_per_s=np.array([lim.rate_max_per_s for lim in limits], dtype=float),
        )

    def select(self, names: Sequence[str]) -> LimitSet:
        """Return the limits of ``names`` (a subset of :attr:`names`), in that order."""
        idx = [self.names.index(n) for n in names]
        return LimitSet(names=tuple(names), min=self.min[idx].copy(), max=self.max[idx].copy(),
                        rate_max_per_s=self.rate_max_per_s[idx].copy())

    def intersect(self, hardware: Mapping[str, ActuatorLimit]) -> LimitSet:
        """Return these limits narrowed by the ``hardware`` limits of the surfaces it names.

        Inputs without a hardware entry keep their limits. Raises ValueError when an
        intersection is empty (a scenario range that lies outside the actuator's).
        """
        lo, hi, rate = self.min.copy(), self.max.copy(), self.rate_max_per_s.copy()
        for i, name in enumerate(self.names):
            hw = hardware.get(name)
            if hw is None:
                continue
            lo[i], hi[i] = max(lo[i], hw.min), min(hi[i], hw.max)
            rate[i] = min(rate[i], hw.rate_max_per_s)
            if not lo[i] < hi[i]:
                raise ValueError(f"{name}: limits {self.min[i]:g}..{self.max[i]:g} do not overlap "
                                 f"the actuator's {hw.min:g}..{hw.max:g}")
        return LimitSet(names=self.names, min=lo, max=hi, rate_max_per_s=rate)

    def clip(self, u_cmd: np.ndarray, u_prev: np.ndarray, dt_s: float) -> np.ndarray:
        """Clip a command to the position limits and to a move of ``rate * dt_s`` from ``u_prev``.

        When the two disagree (``u_prev`` outside the position range) the position limit wins.
        """
        step = self.rate_max_per_s * dt_s
        lo = np.maximum(self.min, u_prev - step)
        hi = np.minimum(self.max, u_prev + step)
        lo = np.minimum(lo, self.max)
        hi = np.maximum(hi, self.min)
        return np.clip(u_cmd, lo, hi)

    def position_violations(self, u: np.ndarray) -> np.ndarray:
        """Return a boolean per input: outside its position limits (beyond the tolerance)."""
        return (u < self.min - LIMIT_TOLERANCE) | (u > self.max + LIMIT_TOLERANCE)

    def rate_violations(self, u: np.ndarray, u_prev: np.ndarray, dt_s: float) -> np.ndarray:
        """Return a boolean per input: moved more than ``rate * dt_s`` since ``u_prev``."""
        return np.abs(u - u_prev) > self.rate_max_per_s * dt_s + LIMIT_TOLERANCE
