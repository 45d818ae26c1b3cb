"""Guidance laws and reference trajectories (plain numpy; no flightsim, no jsbsim)."""

from guidance.algorithm2 import (
    Algorithm2Guidance,
    GuidanceCommand,
    GuidanceConfig,
    WaypointEvent,
    wrap_angle_rad,
)
from guidance.trajectories import (
    STANDARD_GRAVITY_MPS2,
    polyline_distance,
    polyline_length_m,
    semi_helix,
    single_waypoint,
    steady_bank_rad,
    turn_radius_m,
    waypoint_list,
)

__all__ = [
    "STANDARD_GRAVITY_MPS2",
    "Algorithm2Guidance",
    "GuidanceCommand",
    "GuidanceConfig",
    "WaypointEvent",
    "polyline_distance",
    "polyline_length_m",
    "semi_helix",
    "single_waypoint",
    "steady_bank_rad",
    "turn_radius_m",
    "waypoint_list",
    "wrap_angle_rad",
]
