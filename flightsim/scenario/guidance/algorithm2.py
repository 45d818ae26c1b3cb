"""Guidance law ``algorithm2``: the thesis's Algorithm 2 (§5.3.3), waypoints in, setpoints out.

The law (:class:`guidance.algorithm2.Algorithm2Guidance`) commands Δθ, ΔV, φ and β; they become
the setpoints of the CVs ``theta_rad`` (Δθ), ``airspeed_mps`` (ΔV), ``phi_rad`` (φ − φ_trim) and
``beta_rad`` (β − β_trim) of every controller that has them; other CVs follow ``setpoints``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from enum import StrEnum
from typing import Any

import numpy as np

from flightsim.scenario.fields import KeyPath, boolean, mapping, number, one_of, sequence, string
from flightsim.scenario.guidance._feasibility import (
    AUTO,
    TrimContext,
    check_legs,
    parse_radius,
    resolve_radius,
    turn_angle,
)
from flightsim.scenario.registry import GUIDANCE, Kind
from flightsim.sim.guided import GuidedSetpoints
from guidance.algorithm2 import Algorithm2Guidance, GuidanceCommand, GuidanceConfig
from guidance.paths import Arc, Line, Path
from guidance.trajectories import semi_helix, single_waypoint, steady_bank_rad, waypoint_list

#: CVs the guidance commands (Δθ, ΔV, φ, β of Algorithm 2), as deviations from trim.
GUIDED_CVS: tuple[str, ...] = ("theta_rad", "airspeed_mps", "phi_rad", "beta_rad")
#: Plant signals the guidance reads.
GUIDANCE_SIGNALS = ("north_m", "east_m", "alt_m", "psi_rad")


class TrajectoryKind(StrEnum):
    """Reference trajectories of the guidance (``guidance.trajectories``)."""

    SEMI_HELIX = "semi_helix"
    SINGLE_WAYPOINT = "single_waypoint"
    WAYPOINTS = "waypoints"


@dataclass(frozen=True)
class GuidanceSpec:
    """Algorithm 2 guidance (thesis §5.3.3): waypoints in, CV setpoints out.

    The guidance commands the CVs ``theta_rad`` (Δθ), ``airspeed_mps`` (ΔV), ``phi_rad`` and
    ``beta_rad`` of every controller that has them; other CVs follow ``setpoints``. Waypoints are
    relative to the aircraft's position at t = 0 (north, east, up as at heading 0, turned with
    the trim heading), and a helix starts tangent to the trim heading.

    Attributes
    ----------
    trajectory
        Reference kind.
    radius_m, turn_angle_rad, climb_m, turn, step_rad
        Semi-helix: radius (the one flown, ``auto`` resolved), total turn, climb to the halfway
        point (then back down), turn direction, angular spacing of its waypoints.
    radius_auto
        ``radius_m: auto``: the radius is :func:`guidance.trajectories.auto_turn_radius_m` at
        the trim airspeed and ``phi_limit_rad`` (NaN in ``radius_m`` until the loader resolves
        it, :func:`resolve`).
    offset_m
        Single waypoint: (north, east, up) offset from the start as at heading 0, m.
    waypoints_m
        Waypoint list: (north, east, up) rows relative to the start as at heading 0, m.
    dt_s
        Guidance period, seconds (a whole multiple of the plant step).
    k_xy_rad_per_rad, k_z_rad_per_rad, speed_gain_mps_per_rad
        K_xy, |K_z| and the ΔV_cmd per rad of Δθ_cmd.
    delta_theta_limit_rad, phi_limit_rad
        Command limits, rad.
    acceptance_radius_m
        Waypoint acceptance radius, m.
    use_normal_plane
        Also pass a waypoint when crossing its normal plane.
    capture_s
        Seconds excluded from the path-error RMS and altitude-error statistics (capture).
    end_on_complete
        End the run once the aircraft has passed the reference path's end (the mission is
        complete); otherwise fly on, the path error no longer counted.
    """

    trajectory: TrajectoryKind
    radius_m: float = 8000.0
    turn_angle_rad: float = 3.839724354387525  # 220°
    climb_m: float = 500.0
    turn: str = "right"
    step_rad: float = 0.017453292519943295  # 1°
    radius_auto: bool = False
    offset_m: tuple[float, float, float] = (10000.0, 3600.0, 300.0)
    waypoints_m: tuple[tuple[float, float, float], ...] = ()
    dt_s: float = 0.1
    k_xy_rad_per_rad: float = 1.15
    k_z_rad_per_rad: float = 1.0
    speed_gain_mps_per_rad: float = -20.0
    delta_theta_limit_rad: float = 0.1
    phi_limit_rad: float = 0.5
    acceptance_radius_m: float = 300.0
    use_normal_plane: bool = True
    capture_s: float = 20.0
    end_on_complete: bool = True


_GUIDANCE_KEYS = ("trajectory", "radius_m", "turn_angle_rad", "climb_m", "turn", "step_rad",
                  "offset_m", "waypoints_m", "dt_s", "k_xy_rad_per_rad", "k_z_rad_per_rad",
                  "speed_gain_mps_per_rad", "delta_theta_limit_rad", "phi_limit_rad",
                  "acceptance_radius_m", "use_normal_plane", "capture_s", "end_on_complete")
_TRAJECTORY_KEYS = {
    TrajectoryKind.SEMI_HELIX: ("radius_m", "turn_angle_rad", "climb_m", "turn", "step_rad"),
    TrajectoryKind.SINGLE_WAYPOINT: ("offset_m",),
    TrajectoryKind.WAYPOINTS: ("waypoints_m",),
}


def parse(m: Mapping[str, Any], at: KeyPath, plant_dt_s: float, duration_s: float
          ) -> GuidanceSpec:
    """Read the ``guidance`` block (see :class:`GuidanceSpec`); ``m`` is checked here."""
    m = mapping(m, at, ("trajectory",), ("law", *_GUIDANCE_KEYS[1:]))
    names = [t.value for t in TrajectoryKind]
    if m["trajectory"] not in names:
        raise at.key("trajectory").error(one_of(str(m["trajectory"]), names))
    kind = TrajectoryKind(m["trajectory"])
    for other, keys in _TRAJECTORY_KEYS.items():
        for key in keys:
            if other is not kind and key in m and key not in _TRAJECTORY_KEYS[kind]:
                raise at.key(key).error(f"belongs to trajectory {other.value}, not {kind.value}")
    if kind is TrajectoryKind.WAYPOINTS and "waypoints_m" not in m:
        raise at.error("trajectory waypoints needs waypoints_m (rows of north, east, up in m)")
    d = GuidanceSpec(trajectory=kind)
    dt_s = number(m.get("dt_s", d.dt_s), at.key("dt_s"), gt=0.0, le=10.0, unit="s")
    ratio = dt_s / plant_dt_s
    if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
        raise at.key("dt_s").error(f"must be a whole multiple of plant_dt_s = {plant_dt_s:g} s, "
                                   f"got {dt_s:g} s")
    turn = string(m.get("turn", d.turn), at.key("turn"))
    if turn not in ("right", "left"):
        raise at.key("turn").error(one_of(turn, ("right", "left")))
    half_pi = math.pi / 2.0
    radius = parse_radius(m.get("radius_m", d.radius_m), at.key("radius_m"))
    angle = turn_angle(m.get("turn_angle_rad", d.turn_angle_rad), at.key("turn_angle_rad"))
    step = number(m.get("step_rad", d.step_rad), at.key("step_rad"), gt=0.0, le=0.5, unit="rad")
    if kind is TrajectoryKind.SEMI_HELIX and step > angle:
        raise at.key("step_rad").error(f"{step:g} rad is more than the whole turn_angle_rad = "
                                       f"{angle:g} rad; give at most {angle:g} rad")
    offset = _point(m.get("offset_m", list(d.offset_m)), at.key("offset_m"))
    waypoints: tuple[tuple[float, float, float], ...] = ()
    if kind is TrajectoryKind.SINGLE_WAYPOINT:
        check_legs(np.array([offset]), at.key("offset_m"), listed=False)
    if kind is TrajectoryKind.WAYPOINTS:
        waypoints = _points(m["waypoints_m"], at.key("waypoints_m"))
        check_legs(np.array(waypoints), at.key("waypoints_m"), listed=True)
    return GuidanceSpec(
        trajectory=kind,
        radius_m=math.nan if radius is None else radius,
        radius_auto=radius is None,
        turn_angle_rad=angle,
        climb_m=number(m.get("climb_m", d.climb_m), at.key("climb_m"), ge=-5000.0, le=5000.0,
                       unit="m"),
        turn=turn,
        step_rad=step,
        offset_m=offset,
        waypoints_m=waypoints,
        dt_s=dt_s,
        k_xy_rad_per_rad=number(m.get("k_xy_rad_per_rad", d.k_xy_rad_per_rad),
                                at.key("k_xy_rad_per_rad"), gt=0.0, le=100.0),
        k_z_rad_per_rad=number(m.get("k_z_rad_per_rad", d.k_z_rad_per_rad),
                               at.key("k_z_rad_per_rad"), gt=0.0, le=100.0),
        speed_gain_mps_per_rad=number(m.get("speed_gain_mps_per_rad",
                                            d.speed_gain_mps_per_rad),
                                      at.key("speed_gain_mps_per_rad"), ge=-1000.0, le=1000.0),
        delta_theta_limit_rad=number(m.get("delta_theta_limit_rad", d.delta_theta_limit_rad),
                                     at.key("delta_theta_limit_rad"), gt=0.0, lt=half_pi,
                                     unit="rad"),
        phi_limit_rad=number(m.get("phi_limit_rad", d.phi_limit_rad), at.key("phi_limit_rad"),
                             gt=0.0, lt=half_pi, unit="rad"),
        acceptance_radius_m=number(m.get("acceptance_radius_m", d.acceptance_radius_m),
                                   at.key("acceptance_radius_m"), gt=0.0, le=1e5, unit="m"),
        use_normal_plane=boolean(m.get("use_normal_plane", d.use_normal_plane),
                                 at.key("use_normal_plane")),
        capture_s=number(m.get("capture_s", d.capture_s), at.key("capture_s"), ge=0.0,
                         lt=duration_s, unit="s"),
        end_on_complete=boolean(m.get("end_on_complete", d.end_on_complete),
                                at.key("end_on_complete")),
    )


def _point(value: Any, at: KeyPath) -> tuple[float, float, float]:
    items = sequence(value, at)
    if len(items) != 3:
        raise at.error(f"expected [north_m, east_m, up_m], got {len(items)} numbers")
    n, e, u = (number(v, at.index(i), ge=-1e6, le=1e6, unit="m") for i, v in enumerate(items))
    return (n, e, u)


def _points(value: Any, at: KeyPath) -> tuple[tuple[float, float, float], ...]:
    rows = tuple(_point(row, at.index(i)) for i, row in enumerate(sequence(value, at)))
    if not rows:
        raise at.error("expected at least one waypoint (rows of [north_m, east_m, up_m] "
                       "relative to the start), got an empty list")
    return rows


def resolve(spec: GuidanceSpec, at: KeyPath, trim: TrimContext) -> GuidanceSpec:
    """Return ``spec`` with ``radius_m: auto`` resolved; refuse what cannot be flown from trim.

    Refused, each naming its key: a helix whose steady bank at the trim airspeed exceeds
    ``phi_limit_rad`` (the message gives the smallest feasible radius) or whose climb is steeper
    than ``delta_theta_limit_rad`` (:func:`_check_climb`), and a reference whose
    every waypoint Algorithm 2 would pass at t = 0 (all inside ``acceptance_radius_m`` of the
    start: the law would finish at once and fly wings level).
    """
    if spec.trajectory is TrajectoryKind.SEMI_HELIX:
        radius = resolve_radius(None if spec.radius_auto else spec.radius_m, at.key("radius_m"),
                                trim, spec.phi_limit_rad, at.key("phi_limit_rad").path)
        spec = replace(spec, radius_m=radius)
        _check_climb(spec, at)
    law = Algorithm2Guidance(reference_waypoints(spec, np.zeros(3), trim.heading_rad),
                             _config(spec))
    law.advance(0.0, np.zeros(3), trim.heading_rad)
    if law.is_finished():
        far = float(np.max(np.linalg.norm(law.waypoints_m, axis=1)))
        raise at.key("acceptance_radius_m").error(
            f"{spec.acceptance_radius_m:g} m holds every waypoint from the start (the farthest "
            f"is {far:.4g} m away): Algorithm 2 would pass them all at t = 0 and fly wings "
            f"level; give less than {far:.4g} m, or a longer reference")
    return spec


def _check_climb(spec: GuidanceSpec, at: KeyPath) -> None:
    """Refuse a helix climbing more steeply than Algorithm 2's Δθ limit lets it follow.

    In a steady climb at trim airspeed Δθ ≈ the flight-path angle, and the law commands Δθ from
    the line of sight to a waypoint on the path, clipped to ``delta_theta_limit_rad``.
    """
    half_arc_m = spec.radius_m * spec.turn_angle_rad / 2.0
    gamma = math.atan2(abs(spec.climb_m), half_arc_m)
    if gamma > spec.delta_theta_limit_rad:
        most = math.tan(spec.delta_theta_limit_rad) * half_arc_m
        raise at.key("climb_m").error(
            f"{spec.climb_m:g} m over half the helix ({half_arc_m:.4g} m of arc) is a climb "
            f"angle of {gamma:.3g} rad, steeper than {at.key('delta_theta_limit_rad').path} = "
            f"{spec.delta_theta_limit_rad:g} rad lets Algorithm 2 command; give at most "
            f"{most:.4g} m, or a longer turn")


def record(spec: GuidanceSpec, trim: TrimContext) -> dict[str, Any]:
    """Return what summary.json records of the reference as flown (``guidance``)."""
    out: dict[str, Any] = {"trajectory": spec.trajectory.value}
    if spec.trajectory is TrajectoryKind.SEMI_HELIX:
        out.update(radius_m=spec.radius_m, radius_auto=spec.radius_auto)
        if trim.airspeed_mps is not None:
            out["steady_bank_rad"] = steady_bank_rad(trim.airspeed_mps, spec.radius_m)
        out["phi_limit_rad"] = spec.phi_limit_rad
    out["start_heading_rad"] = trim.heading_rad
    return out


_TRAJECTORY_FIELDS = ("trajectory", "radius_m", "radius_auto", "turn_angle_rad", "climb_m",
                      "turn", "step_rad", "offset_m", "waypoints_m")


def dump(g: GuidanceSpec) -> dict[str, Any]:
    """Return the block's keys (besides ``law``)."""
    out: dict[str, Any] = {"trajectory": g.trajectory.value}
    if g.trajectory is TrajectoryKind.SEMI_HELIX:
        out.update(radius_m=AUTO if g.radius_auto else g.radius_m,
                   turn_angle_rad=g.turn_angle_rad, climb_m=g.climb_m, turn=g.turn,
                   step_rad=g.step_rad)
    elif g.trajectory is TrajectoryKind.SINGLE_WAYPOINT:
        out["offset_m"] = list(g.offset_m)
    else:
        out["waypoints_m"] = [list(p) for p in g.waypoints_m]
    for f in fields(g):
        if f.name not in _TRAJECTORY_FIELDS:
            out[f.name] = getattr(g, f.name)
    return out


def reference_waypoints(spec: GuidanceSpec, start_m: np.ndarray, psi0_rad: float) -> np.ndarray:
    """Return the waypoints (N, 3) of the trajectory, from the aircraft's start.

    Parameters
    ----------
    spec
        The guidance settings.
    start_m
        Aircraft position at t = 0 (north_m, east_m, alt_m).
    psi0_rad
        Aircraft heading at t = 0, rad: a helix starts tangent to it, and waypoint offsets
        (given as at heading 0) are turned by it.
    """
    start = np.asarray(start_m, dtype=float)
    if spec.trajectory is TrajectoryKind.SEMI_HELIX:
        return semi_helix(radius_m=spec.radius_m, turn_angle_rad=spec.turn_angle_rad,
                          climb_m=spec.climb_m, step_rad=spec.step_rad, start_m=start,
                          initial_heading_rad=psi0_rad,
                          turn="left" if spec.turn == "left" else "right")
    if spec.trajectory is TrajectoryKind.SINGLE_WAYPOINT:
        return single_waypoint(offset_m=spec.offset_m, start_m=start,
                               initial_heading_rad=psi0_rad)
    return waypoint_list(spec.waypoints_m, start_m=start, initial_heading_rad=psi0_rad)


def to_setpoints(cmd: GuidanceCommand, trim: Mapping[str, float]) -> dict[str, float]:
    """Return the CV setpoint deviations of one Algorithm 2 command."""
    return {"theta_rad": cmd.delta_theta_rad, "airspeed_mps": cmd.delta_airspeed_mps,
            "phi_rad": cmd.phi_rad - trim["phi_rad"], "beta_rad": cmd.beta_rad - trim["beta_rad"]}


def build(spec: GuidanceSpec, signal_names: Sequence[str], signals0: np.ndarray,
          trim: Mapping[str, float]) -> GuidedSetpoints:
    """Return the setpoint source of one run, its waypoints placed at the start ``signals0``."""
    names = list(signal_names)
    start = np.array([signals0[names.index(s)] for s in ("north_m", "east_m", "alt_m")])
    waypoints = reference_waypoints(spec, start, float(signals0[names.index("psi_rad")]))
    return GuidedSetpoints(Algorithm2Guidance(waypoints, _config(spec)), GUIDED_CVS,
                           to_setpoints, trim, signal_names, spec.dt_s,
                           path=polyline_path(waypoints), end_on_complete=spec.end_on_complete)


def _config(spec: GuidanceSpec) -> GuidanceConfig:
    return GuidanceConfig(
        k_xy_rad_per_rad=spec.k_xy_rad_per_rad, k_z_rad_per_rad=spec.k_z_rad_per_rad,
        speed_gain_mps_per_rad=spec.speed_gain_mps_per_rad,
        delta_theta_limit_rad=spec.delta_theta_limit_rad, phi_limit_rad=spec.phi_limit_rad,
        acceptance_radius_m=spec.acceptance_radius_m, use_normal_plane=spec.use_normal_plane)


def polyline_path(waypoints_m: np.ndarray) -> Path:
    """Return the waypoints as a path of straight legs (the mission Algorithm 2 flies).

    Legs of zero horizontal length are left out; a single point is a zero-length leg.
    """
    rows = [(float(r[0]), float(r[1]), float(r[2])) for r in np.asarray(waypoints_m, dtype=float)]
    legs: list[Line | Arc] = [Line(a, b) for a, b in zip(rows[:-1], rows[1:], strict=True)
                              if (a[0], a[1]) != (b[0], b[1])]
    return Path(legs or [Line(rows[0], rows[-1])])


GUIDANCE.register(Kind(name="algorithm2", spec=GuidanceSpec, parse=parse, dump=dump, build=build,
                       traits={"commands": GUIDED_CVS, "signals": GUIDANCE_SIGNALS,
                               "keys": _GUIDANCE_KEYS, "resolve": resolve,
                               "record": record}))
