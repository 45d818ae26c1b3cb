"""Guidance law ``path_following``: follow the reference path's geometry (lines, arcs, fillets).

The law (:class:`guidance.path_following.PathFollowingGuidance`) commands Δθ, ΔV (0), φ and β
(0) like Algorithm 2, so it drives the same CVs (``theta_rad``, ``airspeed_mps``, ``phi_rad``,
``beta_rad``, deviations from trim). The trajectory keys and their checks are Algorithm 2's (the
block's trajectory part is read by :func:`flightsim.scenario.guidance.algorithm2.parse`); the
path is built from them as geometry:

* ``semi_helix`` → two helical arcs (:func:`guidance.paths.helix_path`); the 1° polyline stays
  the reference drawn and written (reference.csv) and measured against (chords within 0.3 m).
* ``waypoints`` / ``single_waypoint`` → straight legs with fillets of ``fillet_radius_m`` at
  the waypoints (:func:`guidance.paths.fillet_path`); the filleted path sampled every 100 m is
  the reference drawn, written and measured against (it is the path flown, corners rounded).

``fillet_radius_m: auto`` (the default) is the rule of the helix's ``radius_m: auto``: the
smallest radius whose steady bank at the trim airspeed is
:data:`guidance.trajectories.AUTO_BANK_FRACTION` of ``phi_limit_rad``
(:func:`guidance.trajectories.auto_turn_radius_m`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from flightsim.scenario.fields import KeyPath, mapping, number
from flightsim.scenario.guidance import algorithm2
from flightsim.scenario.guidance._feasibility import TrimContext
from flightsim.scenario.guidance.algorithm2 import (
    GUIDANCE_SIGNALS,
    GUIDED_CVS,
    GuidanceSpec,
    TrajectoryKind,
    reference_waypoints,
    to_setpoints,
)
from flightsim.scenario.registry import GUIDANCE, Kind
from flightsim.sim.guided import GuidedSetpoints
from guidance.path_following import AIR_DATA_SIGNALS, PathFollowingConfig, PathFollowingGuidance
from guidance.paths import Path, fillet_path, helix_path
from guidance.trajectories import (
    AUTO_BANK_FRACTION,
    auto_turn_radius_m,
    smallest_feasible_radius_m,
    steady_bank_rad,
)

#: Keys read through Algorithm 2's parser (trajectory, timing, bank limit, completion).
_SHARED_KEYS = ("trajectory", "radius_m", "turn_angle_rad", "climb_m", "turn", "step_rad",
                "offset_m", "waypoints_m", "dt_s", "phi_limit_rad", "capture_s",
                "end_on_complete")
_OWN_KEYS = ("fillet_radius_m", "course_gain_rad_per_rad", "approach_angle_rad",
             "cross_track_gain_per_m", "cross_track_integral_gain_rad_per_m_s",
             "bank_preview_s", "climb_preview_s", "flight_path_gain_rad_per_rad",
             "altitude_time_constant_s",
             "altitude_integral_gain_rad_per_m_s", "gamma_limit_rad", "delta_theta_limit_rad")


#: The law's defaults: the spec's keys default to them (one place for each number).
_LAW = PathFollowingConfig()


@dataclass(frozen=True)
class PathFollowingSpec:
    """Path-following guidance: the trajectory as geometry, followed with curvature feed-forward.

    Attributes
    ----------
    reference
        The trajectory, guidance period, ``phi_limit_rad``, ``capture_s`` and
        ``end_on_complete`` (Algorithm 2's spec; its Algorithm 2 gains are unused).
    fillet_radius_m
        Fillet radius at the waypoints, m; None for ``auto``.
    course_gain_rad_per_rad, approach_angle_rad, cross_track_gain_per_m
        k_χ, χ_∞ (rad) and k_e (1/m) of the lateral law.
    cross_track_integral_gain_rad_per_m_s
        k_I, bank per metre-second of cross-track error, rad/(m·s).
    bank_preview_s, climb_preview_s
        T_φ and T_γ, how far ahead (s at the ground speed) curvature and gradient are fed forward.
    flight_path_gain_rad_per_rad
        k_γ, extra Δθ per radian of flight-path error.
    altitude_time_constant_s, altitude_integral_gain_rad_per_m_s
        τ_h (s) and k_i (rad per m·s) of the altitude loop.
    gamma_limit_rad, delta_theta_limit_rad
        |γ_cmd| and |Δθ_cmd| limits, rad.
    """

    reference: GuidanceSpec
    fillet_radius_m: float | None = None
    course_gain_rad_per_rad: float = _LAW.course_gain_rad_per_rad
    approach_angle_rad: float = _LAW.approach_angle_rad
    cross_track_gain_per_m: float = _LAW.cross_track_gain_per_m
    cross_track_integral_gain_rad_per_m_s: float = _LAW.cross_track_integral_gain_rad_per_m_s
    bank_preview_s: float = _LAW.bank_preview_s
    climb_preview_s: float = _LAW.climb_preview_s
    flight_path_gain_rad_per_rad: float = _LAW.flight_path_gain_rad_per_rad
    altitude_time_constant_s: float = _LAW.altitude_time_constant_s
    altitude_integral_gain_rad_per_m_s: float = _LAW.altitude_integral_gain_rad_per_m_s
    gamma_limit_rad: float = _LAW.gamma_limit_rad
    delta_theta_limit_rad: float = _LAW.delta_theta_limit_rad

    @property
    def dt_s(self) -> float:
        """Guidance period, s."""
        return self.reference.dt_s

    @property
    def capture_s(self) -> float:
        """Seconds left out of the path metrics at the start, s."""
        return self.reference.capture_s


def parse(m: Mapping[str, Any], at: KeyPath, plant_dt_s: float, duration_s: float
          ) -> PathFollowingSpec:
    """Read the ``guidance`` block with ``law: path_following`` (see :class:`PathFollowingSpec`)."""
    m = mapping(m, at, ("trajectory",), ("law", *_SHARED_KEYS[1:], *_OWN_KEYS))
    shared = {k: v for k, v in m.items() if k in _SHARED_KEYS}
    reference = algorithm2.parse(shared, at, plant_dt_s, duration_s)
    d = PathFollowingSpec(reference=reference)
    fillet = m.get("fillet_radius_m", "auto")
    if reference.trajectory is TrajectoryKind.SEMI_HELIX and "fillet_radius_m" in m:
        raise at.key("fillet_radius_m").error("belongs to the waypoint trajectories, not "
                                              "semi_helix")
    half_pi = 0.5 * np.pi
    return PathFollowingSpec(
        reference=reference,
        fillet_radius_m=None if fillet == "auto" else number(
            fillet, at.key("fillet_radius_m"), gt=0.0, le=1e5, unit="m"),
        course_gain_rad_per_rad=number(m.get("course_gain_rad_per_rad",
                                             d.course_gain_rad_per_rad),
                                       at.key("course_gain_rad_per_rad"), gt=0.0, le=100.0),
        approach_angle_rad=number(m.get("approach_angle_rad", d.approach_angle_rad),
                                  at.key("approach_angle_rad"), gt=0.0, le=half_pi, unit="rad"),
        cross_track_gain_per_m=number(m.get("cross_track_gain_per_m", d.cross_track_gain_per_m),
                                      at.key("cross_track_gain_per_m"), gt=0.0, le=1.0),
        cross_track_integral_gain_rad_per_m_s=number(
            m.get("cross_track_integral_gain_rad_per_m_s",
                  d.cross_track_integral_gain_rad_per_m_s),
            at.key("cross_track_integral_gain_rad_per_m_s"), ge=0.0, le=1.0),
        bank_preview_s=number(m.get("bank_preview_s", d.bank_preview_s),
                              at.key("bank_preview_s"), ge=0.0, le=60.0, unit="s"),
        climb_preview_s=number(m.get("climb_preview_s", d.climb_preview_s),
                               at.key("climb_preview_s"), ge=0.0, le=60.0, unit="s"),
        flight_path_gain_rad_per_rad=number(m.get("flight_path_gain_rad_per_rad",
                                                  d.flight_path_gain_rad_per_rad),
                                            at.key("flight_path_gain_rad_per_rad"), ge=0.0,
                                            le=100.0),
        altitude_time_constant_s=number(m.get("altitude_time_constant_s",
                                              d.altitude_time_constant_s),
                                        at.key("altitude_time_constant_s"), gt=0.0, le=1000.0,
                                        unit="s"),
        altitude_integral_gain_rad_per_m_s=number(
            m.get("altitude_integral_gain_rad_per_m_s", d.altitude_integral_gain_rad_per_m_s),
            at.key("altitude_integral_gain_rad_per_m_s"), ge=0.0, le=1.0),
        gamma_limit_rad=number(m.get("gamma_limit_rad", d.gamma_limit_rad),
                               at.key("gamma_limit_rad"), gt=0.0, lt=half_pi, unit="rad"),
        delta_theta_limit_rad=number(m.get("delta_theta_limit_rad", d.delta_theta_limit_rad),
                                     at.key("delta_theta_limit_rad"), gt=0.0, lt=half_pi,
                                     unit="rad"),
    )


def dump(g: PathFollowingSpec) -> dict[str, Any]:
    """Return the block's keys (besides ``law``)."""
    shared = algorithm2.dump(g.reference)
    out = {k: v for k, v in shared.items() if k in _SHARED_KEYS}
    if g.reference.trajectory is not TrajectoryKind.SEMI_HELIX:
        out["fillet_radius_m"] = "auto" if g.fillet_radius_m is None else g.fillet_radius_m
    for f in fields(g):
        if f.name not in ("reference", "fillet_radius_m"):
            out[f.name] = getattr(g, f.name)
    return out


def fillet_radius(spec: PathFollowingSpec, airspeed_mps: float) -> float:
    """Return the fillet radius, m: the spec's, or ``auto``'s at ``airspeed_mps``."""
    if spec.fillet_radius_m is not None:
        return spec.fillet_radius_m
    return auto_turn_radius_m(airspeed_mps, spec.reference.phi_limit_rad)


def check(spec: PathFollowingSpec, at: KeyPath, airspeed_mps: float) -> None:
    """Raise a one-line error when the waypoints' fillets cannot be flown at the trim speed.

    An explicit ``fillet_radius_m`` whose steady bank exceeds ``phi_limit_rad``, or fillets that
    do not fit on the legs (each turn of Δχ takes ``R tan(Δχ/2)`` of both its legs).
    """
    ref = spec.reference
    if ref.trajectory is TrajectoryKind.SEMI_HELIX:
        return
    radius = fillet_radius(spec, airspeed_mps)
    bank = steady_bank_rad(airspeed_mps, radius)
    if bank > ref.phi_limit_rad:
        smallest = smallest_feasible_radius_m(airspeed_mps, ref.phi_limit_rad)
        auto = auto_turn_radius_m(airspeed_mps, ref.phi_limit_rad)
        raise at.key("fillet_radius_m").error(
            f"a {radius:g} m fillet needs a steady bank of {bank:.3f} rad at the trim speed "
            f"{airspeed_mps:g} m/s, above phi_limit_rad {ref.phi_limit_rad:g}; the smallest "
            f"feasible radius is {smallest:.0f} m (auto, a steady bank of "
            f"{AUTO_BANK_FRACTION:g} of the limit: {auto:.0f} m)")
    try:
        fillet_path(reference_waypoints(ref, np.zeros(3), 0.0), radius)
    except ValueError as exc:
        how = "auto" if spec.fillet_radius_m is None else "given"
        raise at.key("fillet_radius_m").error(f"{exc} (waypoint 0 is the start; {how} radius at "
                                              f"{airspeed_mps:g} m/s); "
                                              "space the waypoints further apart or use a "
                                              "smaller fillet_radius_m") from None


def reference_path(spec: PathFollowingSpec, start_m: np.ndarray, psi0_rad: float,
                   airspeed_mps: float) -> tuple[Path, np.ndarray]:
    """Return the path and the reference polyline (N×3) of the trajectory from the start."""
    ref = spec.reference
    waypoints = reference_waypoints(ref, start_m, psi0_rad)
    if ref.trajectory is TrajectoryKind.SEMI_HELIX:
        path = helix_path(ref.radius_m, ref.turn_angle_rad, ref.climb_m, start_m, psi0_rad,
                          "left" if ref.turn == "left" else "right")
        return path, waypoints
    path = fillet_path(waypoints, fillet_radius(spec, airspeed_mps))
    return path, path.sample(100.0)


def build(spec: PathFollowingSpec, signal_names: Sequence[str], signals0: np.ndarray,
          trim: Mapping[str, float]) -> GuidedSetpoints:
    """Return the setpoint source of one run, its path placed at the start ``signals0``."""
    names = list(signal_names)
    start = np.array([signals0[names.index(s)] for s in ("north_m", "east_m", "alt_m")])
    airspeed = float(trim.get("airspeed_mps", signals0[names.index("airspeed_mps")]))
    path, polyline = reference_path(spec, start, float(signals0[names.index("psi_rad")]),
                                    airspeed)
    config = PathFollowingConfig(
        course_gain_rad_per_rad=spec.course_gain_rad_per_rad,
        approach_angle_rad=spec.approach_angle_rad,
        cross_track_gain_per_m=spec.cross_track_gain_per_m,
        cross_track_integral_gain_rad_per_m_s=spec.cross_track_integral_gain_rad_per_m_s,
        bank_preview_s=spec.bank_preview_s, climb_preview_s=spec.climb_preview_s,
        flight_path_gain_rad_per_rad=spec.flight_path_gain_rad_per_rad,
        altitude_time_constant_s=spec.altitude_time_constant_s,
        altitude_integral_gain_rad_per_m_s=spec.altitude_integral_gain_rad_per_m_s,
        gamma_limit_rad=spec.gamma_limit_rad, delta_theta_limit_rad=spec.delta_theta_limit_rad,
        phi_limit_rad=spec.reference.phi_limit_rad,
        # θ_trim = α_trim at the level trim (γ = 0)
        alpha_trim_rad=float(trim.get("theta_rad", signals0[names.index("theta_rad")])))
    law = PathFollowingGuidance(path, config, polyline)
    return GuidedSetpoints(law, GUIDED_CVS, to_setpoints, trim, signal_names, spec.dt_s,
                           extra_signals=AIR_DATA_SIGNALS, path=path,
                           end_on_complete=spec.reference.end_on_complete)


def resolve(spec: PathFollowingSpec, at: KeyPath, trim: TrimContext) -> PathFollowingSpec:
    """Return ``spec`` with its reference resolved as Algorithm 2's is (``radius_m: auto``)."""
    return replace(spec, reference=algorithm2.resolve(spec.reference, at, trim))


def record(spec: PathFollowingSpec, trim: TrimContext) -> dict[str, Any]:
    """Return what summary.json records of the reference as flown (``guidance``)."""
    return algorithm2.record(spec.reference, trim)


GUIDANCE.register(Kind(name="path_following", spec=PathFollowingSpec, parse=parse, dump=dump,
                       build=build,
                       traits={"commands": GUIDED_CVS, "check": check, "resolve": resolve,
                               "record": record,
                               "signals": (*GUIDANCE_SIGNALS, *AIR_DATA_SIGNALS),
                               "keys": ("trajectory", *_SHARED_KEYS[1:], *_OWN_KEYS)}))
