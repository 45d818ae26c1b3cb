"""Path following: a vector-field lateral law and an altitude-tracking longitudinal law.

Beside Algorithm 2 (pursuit of the next waypoint), this law follows the reference **path**
(:class:`guidance.paths.Path`: lines and helical arcs), segment by segment, with the path's own
curvature and climb rate fed forward. Shaped like :class:`guidance.algorithm2.Algorithm2Guidance`
(``advance``, ``reset``, ``is_finished``) and returning the same setpoints: Δθ, ΔV, φ, β.

Velocity
--------
The law needs the aircraft's course χ, flight-path angle and ground speed. The plants give no
velocity signals, so they are computed from the air data and the attitude (``V_T, α, β, φ, θ,
ψ``): the body-axis velocity ``V_T (cos α cos β, sin β, sin α cos β)`` turned to north-east-down.
That is the ground velocity in still air; under wind it is the air-relative velocity (the
shipped scenarios' turbulence has no mean wind).

Lateral (vector field, Nelson et al. 2007; Beard & McLain ch. 10)
-----------------------------------------------------------------
With ``e`` the cross-track error (positive right of the path), ``χ_p`` the path's course at the
projection (on an arc: the tangent of the concentric circle through the aircraft) and ``κ`` its
signed curvature (+ right)::

    χ_cmd = χ_p − χ_∞ · (2/π) · atan(k_e · e)                 the field: χ_∞ far off, χ_p on it
    φ_cmd = clip(atan(V_g² κ / g) + k_χ · wrap(χ_cmd − χ) − k_I ∫e dt, ±φ_max)

The first term of φ_cmd is the bank of the steady coordinated turn along the path at the
current ground speed V_g: on an arc it holds the turn without a heading or cross-track error,
so there is no standing offset (Algorithm 2 needs a heading error to bank). Near the path the
cross-track error obeys ``ë + (g k_χ/V) ė + g k_χ χ_∞ (2/π) k_e e = 0``: with the defaults
(k_χ = 2, χ_∞ = 1 rad, k_e = 1/1000 m⁻¹) at 152 m/s, ω_n = 0.11 rad/s and ζ = 0.57, slow
enough for the inner loops' bank response (1–2 s). A bank that does not turn the aircraft as
``g tan φ / V`` says, or a course estimate off by ε, leaves an offset ``ε / (k_χ χ_∞ (2/π) k_e)``
of the proportional law (20 m on the linear plant, whose position integrates along ψ while
the course here includes β); the slow integral k_I (time constant k_χ χ_∞ (2/π) k_e / k_I ≈ 30 s)
removes it.

Longitudinal (altitude tracking)
--------------------------------
::

    ḣ_cmd = V_g · dh/ds(s + V_g T_γ) + (h_ref − h) / τ_h     climb-rate feed-forward + feedback
    γ_cmd = asin(clip(ḣ_cmd / V_T, ±sin γ_max))
    Δθ_cmd = clip(γ_cmd + α_trim (1/cos φ − 1) + k_γ (γ_cmd − γ) + k_i ∫(h_ref − h) dt, ±Δθ_max)
    ΔV_cmd = 0

θ = γ + α in wings-level flight without sideslip; at level trim θ_trim = α_trim, so the pitch
deviation for flight-path γ is γ plus the extra angle of attack. A banked turn needs load factor
1/cos φ, hence about α_trim (1/cos φ − 1) more α (lift ∝ α near trim); the small integral term
takes the rest (the model's error, a fault's lift loss). ``k_γ (γ_cmd − γ)``, with γ the
measured flight-path angle, pushes the pitch setpoint beyond γ_cmd while the aircraft's path
lags: the inner loops track θ slowly and with a standing error (the efficient MPC without
integrator states: ~8 s and 20 % on the helix), and the altitude loop alone would need a large
error to make up for it. The climb-rate feed-forward is taken ``T_γ`` seconds ahead on the path
(the gradient there), so the pitch starts to change before a change of gradient (the helix's
top, a waypoint's) rather than after; the bank's curvature feed-forward likewise ``T_φ`` ahead
(the roll-in onto a fillet). Speed is held at trim (ΔV = 0): the throttle loop carries the
climbs.

Path manager
------------
The active segment advances when the aircraft passes its end (:class:`guidance.paths.PathTracker`).
Fillets at the waypoints (:func:`guidance.paths.fillet_path`) are themselves arcs, so the turn
from one leg to the next is flown with its curvature fed forward, not by pursuing the corner.
Once the path's end is passed the law is finished: wings level, holding the end altitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.angles import wrap_angle
from guidance.algorithm2 import GuidanceCommand
from guidance.paths import Arc, Line, Path, PathTracker, Projection, Segment
from guidance.trajectories import STANDARD_GRAVITY_MPS2

__all__ = ["AIR_DATA_SIGNALS", "PathFollowingConfig", "PathFollowingGuidance",
           "air_velocity_ned"]

#: The signals :meth:`PathFollowingGuidance.advance` reads besides position and heading, in order.
AIR_DATA_SIGNALS = ("airspeed_mps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad")


@dataclass(frozen=True)
class PathFollowingConfig:
    """Gains and limits of the path-following law.

    Attributes
    ----------
    course_gain_rad_per_rad
        k_χ: bank per radian of course error (> 0).
    approach_angle_rad
        χ_∞: the course relative to the path far from it, rad, in (0, π/2].
    cross_track_gain_per_m
        k_e: how quickly the field turns towards the path, 1/m (> 0).
    cross_track_integral_gain_rad_per_m_s
        k_I: bank per metre-second of cross-track error, rad/(m·s) (≥ 0).
    bank_preview_s
        T_φ: how far ahead (at the ground speed) the curvature is fed forward, s (≥ 0).
    climb_preview_s
        T_γ: how far ahead the climb gradient is fed forward, s (≥ 0).
    flight_path_gain_rad_per_rad
        k_γ: extra Δθ per radian of flight-path error γ_cmd − γ (≥ 0).
    altitude_time_constant_s
        τ_h: climb-rate command per metre of altitude error is 1/τ_h, s (> 0).
    altitude_integral_gain_rad_per_m_s
        k_i: Δθ per metre-second of altitude error, rad/(m·s) (≥ 0).
    gamma_limit_rad
        |γ_cmd| limit, rad, in (0, π/2).
    delta_theta_limit_rad
        |Δθ_cmd| limit, rad, in (0, π/2).
    phi_limit_rad
        |φ_cmd| limit, rad, in (0, π/2).
    alpha_trim_rad
        α at trim, rad (= θ_trim at level trim); for the turn's extra angle of attack.
    curvature_feed_forward
        Feed the path's turn bank forward (off only to see what it does: the law then needs a
        standing cross-track error to bank, as Algorithm 2 needs a heading error).
    """

    course_gain_rad_per_rad: float = 2.0
    approach_angle_rad: float = 1.0
    cross_track_gain_per_m: float = 1.0e-3
    cross_track_integral_gain_rad_per_m_s: float = 4.0e-5
    bank_preview_s: float = 1.0
    climb_preview_s: float = 2.0
    flight_path_gain_rad_per_rad: float = 2.0
    altitude_time_constant_s: float = 5.0
    altitude_integral_gain_rad_per_m_s: float = 5.0e-5
    gamma_limit_rad: float = 0.15
    delta_theta_limit_rad: float = 0.2
    phi_limit_rad: float = 0.5
    alpha_trim_rad: float = 0.0
    curvature_feed_forward: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.curvature_feed_forward, bool):
            raise ValueError("PathFollowingConfig.curvature_feed_forward must be a bool")
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "curvature_feed_forward":
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value):
                raise ValueError(f"PathFollowingConfig.{f.name} must be a finite number, "
                                 f"got {value!r}")
        for name in ("course_gain_rad_per_rad", "cross_track_gain_per_m",
                     "altitude_time_constant_s"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"PathFollowingConfig.{name} must be > 0")
        for name in ("altitude_integral_gain_rad_per_m_s",
                     "cross_track_integral_gain_rad_per_m_s", "bank_preview_s",
                     "climb_preview_s", "flight_path_gain_rad_per_rad"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"PathFollowingConfig.{name} must be ≥ 0")
        if not 0.0 < self.approach_angle_rad <= 0.5 * math.pi:
            raise ValueError("PathFollowingConfig.approach_angle_rad must be in (0, π/2]")
        for name in ("gamma_limit_rad", "delta_theta_limit_rad", "phi_limit_rad"):
            if not 0.0 < getattr(self, name) < 0.5 * math.pi:
                raise ValueError(f"PathFollowingConfig.{name} must be in (0, π/2)")


def air_velocity_ned(airspeed_mps: float, alpha_rad: float, beta_rad: float, phi_rad: float,
                     theta_rad: float, psi_rad: float) -> tuple[float, float, float]:
    """Return the air-relative velocity (north, east, down), m/s, from air data and attitude."""
    ca, sa, cb, sb = math.cos(alpha_rad), math.sin(alpha_rad), math.cos(beta_rad), \
        math.sin(beta_rad)
    u, v, w = airspeed_mps * ca * cb, airspeed_mps * sb, airspeed_mps * sa * cb
    cf, sf = math.cos(phi_rad), math.sin(phi_rad)
    ct, st = math.cos(theta_rad), math.sin(theta_rad)
    cp, sp = math.cos(psi_rad), math.sin(psi_rad)
    # body → NED, the 3-2-1 Euler rotation's transpose
    vn = ct * cp * u + (sf * st * cp - cf * sp) * v + (cf * st * cp + sf * sp) * w
    ve = ct * sp * u + (sf * st * sp + cf * cp) * v + (cf * st * sp - sf * cp) * w
    vd = -st * u + sf * ct * v + cf * ct * w
    return vn, ve, vd


def _curvature(segment: Segment) -> float:
    return segment.side / segment.radius_m if isinstance(segment, Arc) else 0.0


def _gradient(segment: Segment) -> float:
    return (segment.end_m[2] - segment.start_m[2]) / segment.length_m \
        if isinstance(segment, Line) else \
        (segment.end_alt_m - segment.start_alt_m) / segment.length_m


def _clip(value: float, limit: float) -> float:
    return -limit if value < -limit else limit if value > limit else value


class PathFollowingGuidance:
    """Follow a :class:`guidance.paths.Path` (see the module notes for the law).

    Parameters
    ----------
    path
        The reference path.
    config
        Gains and limits.
    waypoints_m
        The reference polyline (N×3) kept for plots, CSV and the path-error metric; default the
        path sampled every 100 m.
    """

    def __init__(self, path: Path, config: PathFollowingConfig | None = None,
                 waypoints_m: ArrayLike | None = None) -> None:
        self.path = path
        self.config = config if config is not None else PathFollowingConfig()
        wp = np.array(path.sample() if waypoints_m is None else waypoints_m, dtype=float)
        wp.setflags(write=False)
        self._waypoints = wp
        self._tracker = PathTracker(path)
        self._integral_m_s = 0.0
        self._lateral_integral_m_s = 0.0
        self._last_t_s: float | None = None

    @property
    def waypoints_m(self) -> NDArray[np.float64]:
        """The reference polyline, N×3 (north_m, east_m, alt_m), read-only."""
        return self._waypoints

    @property
    def active_index(self) -> int:
        """Index of the active segment; the number of segments once finished."""
        return self._tracker.index

    def is_finished(self) -> bool:
        """Return True once the path's end has been passed."""
        return self._tracker.complete

    def reset(self) -> None:
        """Make the first segment active again; forget the integral and the time."""
        self._tracker.reset()
        self._integral_m_s = 0.0
        self._lateral_integral_m_s = 0.0
        self._last_t_s = None

    def advance(self, t_s: float, position_m: ArrayLike, psi_rad: float,
                air_data: ArrayLike | None = None) -> GuidanceCommand:
        """Sequence the path for the current state and return the setpoints.

        Parameters
        ----------
        t_s
            Time, s; not decreasing between calls.
        position_m
            Position (north_m, east_m, alt_m).
        psi_rad
            Heading ψ, rad.
        air_data
            ``V_T`` (m/s), α, β, φ, θ (rad): :data:`AIR_DATA_SIGNALS`, for the velocity;
            required (a keyword default only so the law fits ``GuidedSetpoints``' protocol).

        Returns
        -------
        GuidanceCommand
            The setpoints; ``ref_*`` is the reference point beneath the aircraft on the active
            segment, ``active_index`` the segment, ``range_m`` the cross-track distance (3-D).
        """
        if air_data is None:
            raise ValueError("the path-following law needs air_data (V_T, alpha, beta, phi, "
                             "theta) for its velocity")
        t_s = float(t_s)
        if self._last_t_s is not None and t_s < self._last_t_s:
            raise ValueError(f"t_s went backwards: {t_s} after {self._last_t_s}")
        dt = 0.0 if self._last_t_s is None else t_s - self._last_t_s
        self._last_t_s = t_s
        n, e, h = (float(v) for v in np.asarray(position_m, dtype=float))
        vt, alpha, beta, phi, theta = (float(v) for v in np.asarray(air_data, dtype=float))
        cfg = self.config
        p = self._tracker.update(n, e, h)
        vn, ve, vd = air_velocity_ned(vt, alpha, beta, phi, theta, float(psi_rad))
        ground = math.hypot(vn, ve)
        course = math.atan2(ve, vn) if ground > 0.0 else float(psi_rad)
        gamma = -math.asin(_clip(vd / vt, 1.0)) if vt > 0.0 else 0.0
        if self._tracker.complete:
            return self._command(t_s, p, course, 0.0, 0.0,
                                 self._delta_theta(0.0, -p.vertical_m, phi, vt, gamma, dt),
                                 finished=True)
        index = self._tracker.index
        chi_cmd = p.course_rad - cfg.approach_angle_rad * (2.0 / math.pi) \
            * math.atan(cfg.cross_track_gain_per_m * p.lateral_m)
        course_error = float(wrap_angle(chi_cmd - course))
        turn = self.path.ahead(index, p.s_m, ground * cfg.bank_preview_s)
        curvature = p.curvature_per_m if turn is self.path.segments[index] \
            else _curvature(turn)
        feed_forward = math.atan(ground * ground * curvature / STANDARD_GRAVITY_MPS2) \
            if cfg.curvature_feed_forward else 0.0
        unclipped = feed_forward + cfg.course_gain_rad_per_rad * course_error \
            - cfg.cross_track_integral_gain_rad_per_m_s * self._lateral_integral_m_s
        # integrate only near the path and inside the bank limit (no wind-up while capturing)
        if abs(unclipped) < cfg.phi_limit_rad and abs(p.lateral_m) < 0.25 / (
                cfg.cross_track_gain_per_m):
            self._lateral_integral_m_s += p.lateral_m * dt
        bank = _clip(unclipped, cfg.phi_limit_rad)
        climb = self.path.ahead(index, p.s_m, ground * cfg.climb_preview_s)
        gradient = p.gradient if climb is self.path.segments[index] else _gradient(climb)
        d_theta = self._delta_theta(ground * gradient, -p.vertical_m, phi, vt, gamma, dt)
        return self._command(t_s, p, chi_cmd, course_error, bank, d_theta, finished=False)

    def _delta_theta(self, climb_ff_mps: float, altitude_error_m: float, phi_rad: float,
                     airspeed_mps: float, gamma_rad: float, dt_s: float) -> float:
        cfg = self.config
        climb = climb_ff_mps + altitude_error_m / cfg.altitude_time_constant_s
        ratio = climb / airspeed_mps if airspeed_mps > 0.0 else 0.0
        gamma = math.asin(_clip(ratio, math.sin(cfg.gamma_limit_rad)))
        extra_alpha = cfg.alpha_trim_rad * (1.0 / max(math.cos(phi_rad), 0.2) - 1.0)
        unclipped = gamma + extra_alpha + cfg.flight_path_gain_rad_per_rad * (gamma - gamma_rad) \
            + cfg.altitude_integral_gain_rad_per_m_s * self._integral_m_s
        # integrate only while the command is inside its limit (no wind-up)
        if abs(unclipped) < cfg.delta_theta_limit_rad:
            self._integral_m_s += altitude_error_m * dt_s
        return _clip(unclipped, cfg.delta_theta_limit_rad)

    def _command(self, t_s: float, p: Projection, chi_cmd: float, course_error: float,
                 bank: float, d_theta: float, *, finished: bool) -> GuidanceCommand:
        return GuidanceCommand(
            t_s=t_s, delta_theta_rad=d_theta, phi_rad=bank, beta_rad=0.0,
            delta_airspeed_mps=0.0, psi_cmd_rad=float(wrap_angle(chi_cmd)),
            heading_error_rad=course_error, los_elevation_rad=0.0,
            range_m=math.hypot(p.lateral_m, p.vertical_m), active_index=self._tracker.index,
            ref_north_m=p.ref_m[0], ref_east_m=p.ref_m[1], ref_alt_m=p.ref_m[2],
            finished=finished)
