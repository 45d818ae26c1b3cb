"""Algorithm 2 of the thesis (§5.3.3): position errors to attitude and speed setpoints.

A proportional outer loop that turns the error between the aircraft's position and the active
waypoint into the setpoints the inner-loop MPCs track, plus waypoint sequencing. Shaped like
AeroBench's ``Autopilot``: call :meth:`Algorithm2Guidance.advance` once per guidance step; it
sequences the waypoints and returns the command; :meth:`~Algorithm2Guidance.is_finished` says
when the last waypoint has been passed.

Frames and signs
----------------
Positions are ``(north_m, east_m, alt_m)``: x = north, y = east, z = altitude **up** (not NED's
down), so ``e_z = alt_cmd − alt`` is positive when the waypoint is above the aircraft. ψ is the
heading from north towards east (clockwise seen from above), in radians, any wrap. φ is positive
right wing down, so a positive φ turns the aircraft right (ψ increasing). Δθ is the pitch-angle
deviation from trim, positive nose up; ΔV the airspeed deviation from trim.

The law (with the errata's corrections: X/Y/Z, ``K_z = sign(e_z)``, the wrapped ψ error, ΔV in
m/s), for the position error ``e = waypoint − position``::

    f_θ      = acos(√(e_x²+e_y²) / √(e_x²+e_y²+e_z²))      eq. (117), the line-of-sight elevation
    Δθ_cmd   = clip(k_z · sign(e_z) · f_θ, ±0.1 rad)
    ψ_cmd    = atan2(e_y, e_x)
    φ_cmd    = clip(K_xy · wrap(ψ_cmd − ψ), ±0.5 rad)        K_xy = 1.15, wrap to (−π, π]
    β_cmd    = 0
    ΔV_cmd   = −20 m/s/rad · Δθ_cmd

f_θ is computed as ``atan2(|e_z|, √(e_x²+e_y²))``, the same angle as (117) without ``acos``'s
loss of precision near 0 (the test checks it against the literal formula).

Sequencing
----------
Waypoint ``i`` is passed, and ``i + 1`` becomes active, when either

* the aircraft is inside the **3-D** acceptance sphere, ``‖position − w_i‖ ≤ r``; or
* it has crossed the waypoint's **normal plane**: the plane through ``w_i`` perpendicular to the
  (3-D) leg from the previous waypoint, i.e. ``(position − w_i)·(w_i − w_{i−1}) ≥ 0``. For the
  first waypoint the leg starts at the position given to the first ``advance`` after
  construction or :meth:`~Algorithm2Guidance.reset`. A zero-length leg has no plane; only the
  sphere applies.

Several waypoints can be passed in one step. A reference whose row 0 is the start point (as
:mod:`guidance.trajectories` returns) has row 0 accepted on the first step. After the last
waypoint the law is finished and commands wings level at trim: Δθ = φ = β = ΔV = 0 and
ψ_cmd = ψ (steering back to a waypoint already passed would turn the aircraft round).

The acceptance radius is the look-ahead
---------------------------------------
With waypoints closer together than r (the helix's are 140 m apart), the active waypoint is
always between r and r + spacing ahead on the path, so r is the look-ahead distance L of a
pursuit ("carrot") law. Two consequences:

* On a turn of radius R the law banks only in proportion to a heading error, so it holds the
  turn's bank φ_ss by flying outside the path by about ``L·(φ_ss/K_xy − L/(2R))``: ~80 m for
  L ≈ 300–440 m on the default helix (R = 8 km, φ_ss = 0.29 rad). A smaller L shrinks it.
* The cross-track loop is second order with natural frequency ``√(g K_xy / L)`` and damping
  ``(g K_xy / V) / (2 √(g K_xy / L))`` (≈ 0.19 at L = 300 m), so a smaller L also starts to
  limit-cycle (φ_cmd between ±0.5 rad) sooner when the inner loop's bank response lags.

Helix path-error RMS / max after 20 s (m), point-mass aircraft of ``tests/test_guidance.py``
at 152.4 m/s with a first-order bank lag τ_φ and flight-path lag 1.5 τ_φ::

    r    τ_φ:  1 s        2 s        2.5 s      3 s
    200 m     60 / 88    119 / 251  277 / 725  464 / 1006
    300 m     81 / 121    86 / 140  107 / 197  203 / 505
    400 m    102 / 154   103 / 172  106 / 184  121 / 198

The default r = 300 m is the compromise; if the inner loop's bank response is slower than
about 2 s, use 400 m. The single waypoint is passed by the sphere ~2 s (300 m) out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.angles import wrap_angle as wrap_angle_rad

__all__ = [
    "Algorithm2Guidance",
    "GuidanceCommand",
    "GuidanceConfig",
    "WaypointEvent",
    "wrap_angle_rad",
]


_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class GuidanceConfig:
    """Gains and limits of Algorithm 2 (defaults from §5.3.3).

    Attributes
    ----------
    k_xy_rad_per_rad
        K_xy: bank command per radian of wrapped heading error (> 0).
    k_z_rad_per_rad
        |K_z|: pitch command per radian of line-of-sight elevation (> 0); the sign of K_z is
        sign(e_z), applied by the law.
    speed_gain_mps_per_rad
        ΔV_cmd per radian of Δθ_cmd, m/s/rad (finite; −20 in the thesis: slower in a climb).
    delta_theta_limit_rad
        |Δθ_cmd| limit, rad, in (0, π/2).
    phi_limit_rad
        |φ_cmd| limit, rad, in (0, π/2).
    acceptance_radius_m
        Radius of the 3-D acceptance sphere around each waypoint, m (> 0); also the look-ahead
        along densely spaced waypoints (see the module notes).
    use_normal_plane
        Also pass a waypoint when its normal plane is crossed.
    """

    k_xy_rad_per_rad: float = 1.15
    k_z_rad_per_rad: float = 1.0
    speed_gain_mps_per_rad: float = -20.0
    delta_theta_limit_rad: float = 0.1
    phi_limit_rad: float = 0.5
    acceptance_radius_m: float = 300.0
    use_normal_plane: bool = True

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "use_normal_plane":
                if not isinstance(value, bool):
                    raise ValueError(f"GuidanceConfig.use_normal_plane must be a bool, "
                                     f"got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value):
                raise ValueError(f"GuidanceConfig.{f.name} must be a finite number, "
                                 f"got {value!r}")
            if f.name == "speed_gain_mps_per_rad":
                continue
            if value <= 0.0:
                raise ValueError(f"GuidanceConfig.{f.name} must be > 0, got {value!r}")
            if f.name.endswith("_limit_rad") and value >= 0.5 * math.pi:
                raise ValueError(f"GuidanceConfig.{f.name} must be < π/2 rad, got {value!r}")


class GuidanceCommand(NamedTuple):
    """Setpoints for the inner loop from one guidance step, with what produced them.

    Immutable (a named tuple: one is made at every guidance step).

    Attributes
    ----------
    t_s
        Time of the step, s.
    delta_theta_rad
        Δθ_cmd, pitch deviation from trim, rad (clipped).
    phi_rad
        φ_cmd, bank angle, rad (clipped).
    beta_rad
        β_cmd, sideslip, rad (always 0).
    delta_airspeed_mps
        ΔV_cmd, airspeed deviation from trim, m/s.
    psi_cmd_rad
        ψ_cmd = atan2(e_y, e_x), heading to the active waypoint, rad in (−π, π].
    heading_error_rad
        wrap(ψ_cmd − ψ), rad in (−π, π] (before the gain and the clip).
    los_elevation_rad
        sign(e_z)·f_θ, the signed line-of-sight elevation, rad (before the gain and the clip).
    range_m
        3-D distance to the active waypoint, m.
    active_index
        Row of the active waypoint (``len(waypoints)`` once finished).
    ref_north_m, ref_east_m, ref_alt_m
        The active waypoint (the last one once finished), m.
    finished
        True once the last waypoint has been passed (the command is then wings level at trim).
    """

    t_s: float
    delta_theta_rad: float
    phi_rad: float
    beta_rad: float
    delta_airspeed_mps: float
    psi_cmd_rad: float
    heading_error_rad: float
    los_elevation_rad: float
    range_m: float
    active_index: int
    ref_north_m: float
    ref_east_m: float
    ref_alt_m: float
    finished: bool


@dataclass(frozen=True)
class WaypointEvent:
    """A waypoint being passed.

    Attributes
    ----------
    t_s
        Time of the guidance step that passed it, s.
    index
        Row of the waypoint passed.
    reason
        ``"radius"`` (inside the acceptance sphere) or ``"plane"`` (normal plane crossed).
    distance_m
        3-D distance to the waypoint at that step, m.
    """

    t_s: float
    index: int
    reason: Literal["radius", "plane"]
    distance_m: float


def _clip(value: float, limit: float) -> float:
    return -limit if value < -limit else limit if value > limit else value


class Algorithm2Guidance:
    """Algorithm 2 with waypoint sequencing (AeroBench ``Autopilot`` shape).

    Parameters
    ----------
    waypoints_m
        Waypoints, N×3 (north_m, east_m, alt_m), N ≥ 1, finite; copied.
    config
        Gains, limits and sequencing settings.

    Raises
    ------
    ValueError
        If ``waypoints_m`` is not a finite N×3 array with N ≥ 1.
    """

    def __init__(self, waypoints_m: ArrayLike, config: GuidanceConfig | None = None) -> None:
        wp = np.array(waypoints_m, dtype=float)
        if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 1:
            raise ValueError(f"waypoints_m must be N×3 with N ≥ 1, got shape {wp.shape}")
        if not np.all(np.isfinite(wp)):
            raise ValueError("waypoints_m must be finite")
        wp.setflags(write=False)
        self._waypoints = wp
        self._rows: list[tuple[float, float, float]] = [
            (float(r[0]), float(r[1]), float(r[2])) for r in wp]
        self.config = config if config is not None else GuidanceConfig()
        self._index = 0
        self._previous: tuple[float, float, float] | None = None
        self._last_t_s: float | None = None
        self._events: list[WaypointEvent] = []

    @property
    def waypoints_m(self) -> NDArray[np.float64]:
        """Waypoints, N×3 (north_m, east_m, alt_m), read-only."""
        return self._waypoints

    @property
    def active_index(self) -> int:
        """Row of the active waypoint; ``len(waypoints_m)`` once finished."""
        return self._index

    @property
    def events(self) -> tuple[WaypointEvent, ...]:
        """Waypoints passed since the last reset, in order."""
        return tuple(self._events)

    def is_finished(self) -> bool:
        """Return True once the last waypoint has been passed."""
        return self._index >= len(self._rows)

    def reset(self) -> None:
        """Make waypoint 0 active again and forget the start point, the time and the events."""
        self._index = 0
        self._previous = None
        self._last_t_s = None
        self._events.clear()

    def advance(self, t_s: float, position_m: ArrayLike, psi_rad: float) -> GuidanceCommand:
        """Sequence the waypoints for the current position and return the setpoints.

        Parameters
        ----------
        t_s
            Time, s; finite and not decreasing between calls.
        position_m
            Current position (north_m, east_m, alt_m).
        psi_rad
            Current heading ψ, rad, any wrap.

        Returns
        -------
        GuidanceCommand
            The setpoints and the active waypoint after sequencing.

        Raises
        ------
        ValueError
            If ``t_s`` goes backwards or any input is not finite / not 3 long.
        """
        t_s = float(t_s)
        psi_rad = float(psi_rad)
        n, e, h = _position(position_m)
        if not (math.isfinite(t_s) and math.isfinite(psi_rad)):
            raise ValueError(f"t_s and psi_rad must be finite, got {t_s!r}, {psi_rad!r}")
        if self._last_t_s is not None and t_s < self._last_t_s:
            raise ValueError(f"t_s went backwards: {t_s} after {self._last_t_s}")
        self._last_t_s = t_s
        if self._previous is None:
            self._previous = (n, e, h)
        self._previous = self._sequence(t_s, n, e, h, self._previous)

        cfg = self.config
        if self.is_finished():
            wn, we, wh = self._rows[-1]
            psi = wrap_angle_rad(psi_rad)
            return GuidanceCommand(
                t_s=t_s, delta_theta_rad=0.0, phi_rad=0.0, beta_rad=0.0, delta_airspeed_mps=0.0,
                psi_cmd_rad=psi, heading_error_rad=0.0, los_elevation_rad=0.0,
                range_m=math.sqrt((wn - n) ** 2 + (we - e) ** 2 + (wh - h) ** 2),
                active_index=self._index, ref_north_m=wn, ref_east_m=we, ref_alt_m=wh,
                finished=True)

        wn, we, wh = self._rows[self._index]
        e_x, e_y, e_z = wn - n, we - e, wh - h
        horizontal = math.hypot(e_x, e_y)
        # sign(e_z)·f_θ; atan2(|e_z|, horizontal) is eq. (117)'s acos(horizontal / range).
        elevation = math.copysign(math.atan2(abs(e_z), horizontal), e_z) if e_z != 0.0 else 0.0
        delta_theta = _clip(cfg.k_z_rad_per_rad * elevation, cfg.delta_theta_limit_rad)
        psi_cmd = wrap_angle_rad(math.atan2(e_y, e_x))
        heading_error = wrap_angle_rad(psi_cmd - psi_rad)
        phi = _clip(cfg.k_xy_rad_per_rad * heading_error, cfg.phi_limit_rad)
        return GuidanceCommand(
            t_s=t_s, delta_theta_rad=delta_theta, phi_rad=phi, beta_rad=0.0,
            delta_airspeed_mps=cfg.speed_gain_mps_per_rad * delta_theta,
            psi_cmd_rad=psi_cmd, heading_error_rad=heading_error, los_elevation_rad=elevation,
            range_m=math.sqrt(horizontal * horizontal + e_z * e_z), active_index=self._index,
            ref_north_m=wn, ref_east_m=we, ref_alt_m=wh, finished=False)

    def _sequence(self, t_s: float, n: float, e: float, h: float,
                  previous: tuple[float, float, float]) -> tuple[float, float, float]:
        """Pass every waypoint reached (sphere) or gone beyond (plane); return the last passed."""
        radius = self.config.acceptance_radius_m
        use_plane = self.config.use_normal_plane
        while self._index < len(self._rows):
            wn, we, wh = self._rows[self._index]
            dn, de, dh = n - wn, e - we, h - wh
            distance = math.sqrt(dn * dn + de * de + dh * dh)
            reason: Literal["radius", "plane"]
            if distance <= radius:
                reason = "radius"
            else:
                pn, pe, ph = previous
                ln, le, lh = wn - pn, we - pe, wh - ph
                has_plane = ln != 0.0 or le != 0.0 or lh != 0.0
                if not (use_plane and has_plane and dn * ln + de * le + dh * lh >= 0.0):
                    break
                reason = "plane"
            self._events.append(WaypointEvent(t_s, self._index, reason, distance))
            previous = (wn, we, wh)
            self._index += 1
        return previous


def _position(position_m: ArrayLike) -> tuple[float, float, float]:
    """Return ``position_m`` as three finite floats, or raise ValueError."""
    p = np.asarray(position_m, dtype=float)
    if p.shape == (3,):
        n, e, h = p.tolist()
        if math.isfinite(n) and math.isfinite(e) and math.isfinite(h):
            return n, e, h
    raise ValueError(f"position_m must be 3 finite numbers (north_m, east_m, alt_m), "
                     f"got {position_m!r}")
