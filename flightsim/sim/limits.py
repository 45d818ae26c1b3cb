"""Actuator position and rate limits of a plant's inputs: an aircraft's, and the scenario's.

The one limits type is :class:`controllers.mpc.ActuatorLimits` (names, position bounds, rate
bounds per second, in input order), which also clips a command and counts violations. An
aircraft's limits are data (``aircraft/<name>/aircraft.yaml``; the F-16's are thesis Table 5.11
with the ERRATA corrections); a scenario may narrow them per surface. A controller running at dT
may move a surface by at most ``rate_max_per_s * dT`` per step (Tables 5.10 and 5.12 list those
per-step values).
"""

from __future__ import annotations

from collections.abc import Sequence

from controllers.mpc import ActuatorLimits
from flightsim.plants.aircraft import AircraftData
from flightsim.plants.base import F16

#: Slack allowed when checking that an applied input respects a limit (physical units).
LIMIT_TOLERANCE = 1e-9

__all__ = ["F16_LIMITS", "LIMIT_TOLERANCE", "ActuatorLimits", "aircraft_limits",
           "default_limits", "surface_of"]


def aircraft_limits(aircraft: AircraftData) -> ActuatorLimits:
    """Return an aircraft's actuator limits, its surfaces in order (its ``aircraft.yaml``)."""
    surfaces = aircraft.surfaces
    return ActuatorLimits.symmetric([s.name for s in surfaces], [s.min for s in surfaces],
                                    [s.max for s in surfaces],
                                    [s.rate_max_per_s for s in surfaces])


#: The F-16's actuators (thesis Table 5.11 with ERRATA; aircraft/f16/aircraft.yaml).
F16_LIMITS: ActuatorLimits = aircraft_limits(F16)


def surface_of(input_name: str) -> str:
    """Return the surface a model input names (``"elevator_rad"`` -> ``"elevator"``)."""
    for suffix in ("_rad", "_deg", "_norm"):
        if input_name.endswith(suffix):
            return input_name[: -len(suffix)]
    return input_name


def default_limits(input_names: Sequence[str]) -> ActuatorLimits:
    """Return the F-16's limits of the inputs named after its surfaces (``elevator_rad``).

    Inputs that name no F-16 surface are left out (the scenario must give theirs).
    """
    known = [(name, surface_of(name)) for name in input_names
             if surface_of(name) in F16_LIMITS]
    rows = F16_LIMITS.select([surface for _, surface in known])
    return ActuatorLimits(tuple(name for name, _ in known), rows.position_min, rows.position_max,
                          rows.rate_min_per_s, rows.rate_max_per_s)
