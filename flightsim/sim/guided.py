"""Setpoints from the outer loop: Algorithm 2 guidance driving the inner-loop CVs.

The guidance law (:class:`guidance.algorithm2.Algorithm2Guidance`) runs at its own rate on the
plant's position and heading and commands Δθ, φ, β and ΔV (thesis Algorithm 2). This module
turns that into the CV setpoints of the control loops, as deviations from the trim point:
``theta_rad`` ← Δθ, ``airspeed_mps`` ← ΔV, ``phi_rad`` ← φ − φ_trim, ``beta_rad`` ← β − β_trim.
Between guidance steps the setpoints are held.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from flightsim.scenario.schema_fdd import GUIDED_CVS, GuidanceSpec, TrajectoryKind
from guidance.algorithm2 import Algorithm2Guidance, GuidanceCommand, GuidanceConfig
from guidance.trajectories import semi_helix, single_waypoint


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
    command: GuidanceCommand


class GuidedSetpoints:
    """Algorithm 2 as a setpoint source for the control loops.

    Parameters
    ----------
    waypoints_m
        Reference polyline / waypoints, (N, 3): north_m, east_m, alt_m (row 0 the start).
    trim
        Trim value of each guided CV that has one (``phi_rad``, ``beta_rad``; θ and V_T are
        commanded as deviations already).
    signal_names
        Names of the plant signals, to find position and heading.
    dt_s
        Guidance period in seconds (setpoints are held in between).
    config
        Guidance gains, limits and sequencing.
    """

    def __init__(self, waypoints_m: np.ndarray, trim: Mapping[str, float],
                 signal_names: Sequence[str], dt_s: float,
                 config: GuidanceConfig | None = None) -> None:
        if not dt_s > 0.0:
            raise ValueError(f"guidance dt_s must be > 0, got {dt_s}")
        self.law = Algorithm2Guidance(waypoints_m, config)
        self.dt_s = float(dt_s)
        self._trim = {cv: float(trim.get(cv, 0.0)) for cv in GUIDED_CVS}
        self._pos = [list(signal_names).index(s) for s in ("north_m", "east_m", "alt_m")]
        self._psi = list(signal_names).index("psi_rad")
        self._next_t_s = 0.0
        self._last: GuidedSetpoint | None = None

    @property
    def commands(self) -> tuple[str, ...]:
        """The CVs this source commands."""
        return GUIDED_CVS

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
        self._next_t_s = 0.0
        self._last = None

    def update(self, t_s: float, signals: np.ndarray) -> GuidedSetpoint:
        """Return the setpoints at ``t_s``, running the guidance law when its step is due."""
        if self._last is None or t_s + 1e-9 >= self._next_t_s:
            cmd = self.law.advance(t_s, signals[self._pos], float(signals[self._psi]))
            values = {"theta_rad": cmd.delta_theta_rad, "airspeed_mps": cmd.delta_airspeed_mps,
                      "phi_rad": cmd.phi_rad - self._trim["phi_rad"],
                      "beta_rad": cmd.beta_rad - self._trim["beta_rad"]}
            self._last = GuidedSetpoint(deviations=values, command=cmd)
            self._next_t_s = t_s + self.dt_s
        return self._last


def reference_waypoints(spec: GuidanceSpec, start_m: np.ndarray, psi0_rad: float) -> np.ndarray:
    """Return the waypoints (N, 3) of a scenario's trajectory, from the aircraft's start.

    Parameters
    ----------
    spec
        The scenario's guidance settings.
    start_m
        Aircraft position at t = 0 (north_m, east_m, alt_m).
    psi0_rad
        Aircraft heading at t = 0, rad (a helix starts tangent to it).
    """
    start = np.asarray(start_m, dtype=float)
    if spec.trajectory is TrajectoryKind.SEMI_HELIX:
        return semi_helix(radius_m=spec.radius_m, turn_angle_rad=spec.turn_angle_rad,
                          climb_m=spec.climb_m, step_rad=spec.step_rad, start_m=start,
                          initial_heading_rad=psi0_rad,
                          turn="left" if spec.turn == "left" else "right")
    if spec.trajectory is TrajectoryKind.SINGLE_WAYPOINT:
        return single_waypoint(offset_m=spec.offset_m, start_m=start)
    return np.vstack([start, start + np.array(spec.waypoints_m, dtype=float)])


def build_guided(spec: GuidanceSpec, signal_names: Sequence[str], signals0: np.ndarray,
                 trim: Mapping[str, float]) -> GuidedSetpoints:
    """Return the setpoint source of one run, its waypoints placed at the start ``signals0``."""
    names = list(signal_names)
    start = np.array([signals0[names.index(s)] for s in ("north_m", "east_m", "alt_m")])
    waypoints = reference_waypoints(spec, start, float(signals0[names.index("psi_rad")]))
    config = GuidanceConfig(
        k_xy_rad_per_rad=spec.k_xy_rad_per_rad, k_z_rad_per_rad=spec.k_z_rad_per_rad,
        speed_gain_mps_per_rad=spec.speed_gain_mps_per_rad,
        delta_theta_limit_rad=spec.delta_theta_limit_rad, phi_limit_rad=spec.phi_limit_rad,
        acceptance_radius_m=spec.acceptance_radius_m, use_normal_plane=spec.use_normal_plane)
    return GuidedSetpoints(waypoints, trim, signal_names, spec.dt_s, config)
