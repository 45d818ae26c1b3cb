"""Reference trajectories for Algorithm 2, and the path error against them.

Every generator returns the **reference polyline**: an N×3 float array of waypoints
``(north_m, east_m, alt_m)`` (x = north, y = east, z = altitude up) whose row 0 is the start
point. The same array is the reference path for the path-error metric (:func:`polyline_distance`)
and the waypoint list for :class:`guidance.algorithm2.Algorithm2Guidance`, which accepts row 0 on
its first step when the aircraft starts there.

* :func:`single_waypoint` — §5.3.3's Fig. 5.30 case: one waypoint needing a ~20° turn from
  ψ₀ = 0 (default 10 km north, 3.6 km east, 300 m up: bearing 19.8°, 10.63 km, ~70 s at 152 m/s).
* :func:`semi_helix` — Fig. 5.33: a circular arc tangent to the initial heading that climbs at a
  constant rate to its halfway point and descends symmetrically back to the start altitude.
* :func:`waypoint_list` — any waypoints, validated.

Every generator takes the start heading: the helix starts tangent to it, and the waypoint offsets
of :func:`single_waypoint` and :func:`waypoint_list` are given as at heading 0 (north, east, up)
and turned with it about the start (:func:`rotate_to_heading`), so a path flies the same relative
to the aircraft whichever way it starts.

The helix's defaults: radius 8 km, 220° of turn, 500 m climb, a waypoint every 1°.

* Radius: a steady coordinated turn of radius R at airspeed V needs bank ``atan(V²/(gR))``
  (:func:`steady_bank_rad`): 0.288 rad at 8 km and 152.4 m/s (0.295 rad at 154.4 m/s, trim plus
  the largest ΔV the law commands), leaving 0.2 rad of the 0.5 rad φ limit for corrections.
  The errata's 6.5 km needs 0.349 rad. A larger radius also shrinks Algorithm 2's steady offset
  on a curve: the pure-pursuit law only banks in proportion to a heading error, so to hold the
  turn's bank the aircraft flies outside the path by about ``L·(φ_ss/K_xy − L/(2R))`` for a
  look-ahead L (see :mod:`guidance.algorithm2`); with the kinematic test aircraft the
  path-error RMS is 90 m at 7 km (250° turn) and 81 m at 8 km.
* ``radius_m: auto`` (:func:`auto_turn_radius_m`): the smallest whole-metre radius whose steady
  bank at the trim airspeed is :data:`AUTO_BANK_FRACTION` (60 %) of the guidance's bank limit,
  so 40 % of the limit is left for corrections (gusts, the airspeed the law commands, a standing
  heading error). At 152.4 m/s and the 0.5 rad limit that is 7658 m, a bank of 0.30 rad — close
  to the shipped 8 km (0.288 rad, 58 %), which Algorithm 2 flies without saturating; the issue's
  8 km at 200 m/s needs 0.47 rad (94 %) and leaves φ_cmd on its limit for most of the turn. A
  radius whose steady bank exceeds the limit itself cannot be flown:
  :func:`smallest_feasible_radius_m` is the radius at the limit.
* Length: 220° at 8 km is 30.7 km, 201.7 s at 152.4 m/s — a little longer than the 195 s
  scenarios, so the aircraft is still on the helix when they end (past the last waypoint the
  distance to the polyline grows with every second flown and would spoil the path-error
  maximum). :func:`polyline_length_m` / V gives the flight time for other settings.
* Climb: 500 m over each 15.4 km half, a flight-path angle of 0.033 rad (5 m/s): a third of the
  0.1 rad Δθ limit, so Algorithm 2's Δθ (the line-of-sight elevation) has room to correct
  altitude errors, and ΔV = −20·Δθ stays near ±0.65 m/s in steady climb and descent.
* Spacing: 1° (140 m, chord within 0.3 m of the arc) — well inside the guidance's 300 m
  acceptance radius, so the active waypoint is always 300–440 m ahead on the path: a steady
  look-ahead, which Algorithm 2's pursuit needs to stay damped (sparse waypoints make the
  look-ahead shrink to zero before each switch, and the bank command saturates there).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "AUTO_BANK_FRACTION",
    "STANDARD_GRAVITY_MPS2",
    "auto_turn_radius_m",
    "polyline_distance",
    "polyline_length_m",
    "rotate_to_heading",
    "semi_helix",
    "single_waypoint",
    "smallest_feasible_radius_m",
    "steady_bank_rad",
    "turn_radius_m",
    "waypoint_list",
]

STANDARD_GRAVITY_MPS2 = 9.80665
"""Standard gravity, m/s²."""

AUTO_BANK_FRACTION = 0.6
"""``radius_m: auto``'s margin: its steady bank is this fraction of the bank limit."""

_CHUNK_ELEMENTS = 1 << 14  # positions × segments per block in polyline_distance


def steady_bank_rad(airspeed_mps: float, radius_m: float,
                    gravity_mps2: float = STANDARD_GRAVITY_MPS2) -> float:
    """Return the bank of a steady coordinated level turn, ``atan(V² / (g R))``.

    Parameters
    ----------
    airspeed_mps
        Airspeed V, m/s (> 0).
    radius_m
        Turn radius R, m (> 0).
    gravity_mps2
        Gravity g, m/s² (> 0).

    Returns
    -------
    float
        Bank angle φ, rad, in (0, π/2).
    """
    _positive("airspeed_mps", airspeed_mps)
    _positive("radius_m", radius_m)
    _positive("gravity_mps2", gravity_mps2)
    return math.atan(airspeed_mps ** 2 / (gravity_mps2 * radius_m))


def turn_radius_m(airspeed_mps: float, bank_rad: float,
                  gravity_mps2: float = STANDARD_GRAVITY_MPS2) -> float:
    """Return the radius of a steady coordinated level turn, ``V² / (g tan φ)``.

    Parameters
    ----------
    airspeed_mps
        Airspeed V, m/s (> 0).
    bank_rad
        Bank angle φ, rad, in (0, π/2).
    gravity_mps2
        Gravity g, m/s² (> 0).

    Returns
    -------
    float
        Turn radius R, m.
    """
    _positive("airspeed_mps", airspeed_mps)
    _positive("bank_rad", bank_rad)
    _positive("gravity_mps2", gravity_mps2)
    if bank_rad >= 0.5 * math.pi:
        raise ValueError(f"bank_rad must be < π/2, got {bank_rad!r}")
    return airspeed_mps ** 2 / (gravity_mps2 * math.tan(bank_rad))


def smallest_feasible_radius_m(airspeed_mps: float, bank_limit_rad: float,
                               gravity_mps2: float = STANDARD_GRAVITY_MPS2) -> float:
    """Return the smallest whole-metre radius whose steady bank is within ``bank_limit_rad``.

    Parameters
    ----------
    airspeed_mps
        Airspeed V, m/s (> 0).
    bank_limit_rad
        The bank limit, rad, in (0, π/2).
    gravity_mps2
        Gravity g, m/s² (> 0).

    Returns
    -------
    float
        ``ceil(V² / (g tan φ_limit))``, m: :func:`steady_bank_rad` of it is ≤ the limit.
    """
    return float(math.ceil(turn_radius_m(airspeed_mps, bank_limit_rad, gravity_mps2)))


def auto_turn_radius_m(airspeed_mps: float, bank_limit_rad: float,
                       fraction: float = AUTO_BANK_FRACTION,
                       gravity_mps2: float = STANDARD_GRAVITY_MPS2) -> float:
    """Return the radius ``radius_m: auto`` flies: steady bank ``fraction`` of the limit.

    Parameters
    ----------
    airspeed_mps
        Airspeed V, m/s (> 0): the trim airspeed.
    bank_limit_rad
        The guidance's bank limit, rad, in (0, π/2).
    fraction
        Share of the limit the steady bank may take, in (0, 1] (default
        :data:`AUTO_BANK_FRACTION`).
    gravity_mps2
        Gravity g, m/s² (> 0).

    Returns
    -------
    float
        The smallest whole-metre radius whose steady bank at ``airspeed_mps`` is at most
        ``fraction · bank_limit_rad``, m.
    """
    _positive("fraction", fraction)
    if fraction > 1.0:
        raise ValueError(f"fraction must be ≤ 1, got {fraction!r}")
    return smallest_feasible_radius_m(airspeed_mps, fraction * bank_limit_rad, gravity_mps2)


def rotate_to_heading(offsets_m: ArrayLike, heading_rad: float) -> NDArray[np.float64]:
    """Return offsets given as at heading 0 (north, east, up) turned to start along ``heading_rad``.

    The horizontal part turns clockwise seen from above by ``heading_rad`` (north towards east),
    the altitude is kept: ``(n, e)`` becomes ``(n cos ψ − e sin ψ, n sin ψ + e cos ψ)``. At
    ψ = 0 the offsets come back bit for bit.

    Parameters
    ----------
    offsets_m
        M×3 offsets (north_m, east_m, alt_m), finite.
    heading_rad
        The start heading ψ, rad from north towards east.

    Returns
    -------
    numpy.ndarray
        M×3 turned offsets.
    """
    p = _points("offsets_m", offsets_m)
    _finite("heading_rad", heading_rad)
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return np.column_stack([p[:, 0] * c - p[:, 1] * s, p[:, 0] * s + p[:, 1] * c, p[:, 2]])


def single_waypoint(offset_m: ArrayLike = (10_000.0, 3_600.0, 300.0),
                    start_m: ArrayLike = (0.0, 0.0, 0.0),
                    initial_heading_rad: float = 0.0) -> NDArray[np.float64]:
    """Return the start point and one waypoint (§5.3.3, Fig. 5.30).

    Parameters
    ----------
    offset_m
        Waypoint relative to the start (north_m, east_m, alt_m) as at heading 0. The default
        needs a 19.8° turn from the start heading, is 10.63 km away (~70 s at 152 m/s) and
        300 m up.
    start_m
        Start point (north_m, east_m, alt_m).
    initial_heading_rad
        Heading at the start, rad: the offset is turned by it (:func:`rotate_to_heading`).

    Returns
    -------
    numpy.ndarray
        2×3: the start, then the waypoint.
    """
    start = _point("start_m", start_m)
    offset = rotate_to_heading(_point("offset_m", offset_m)[None, :], initial_heading_rad)
    return np.vstack([start, start + offset])


def semi_helix(radius_m: float = 8_000.0, turn_angle_rad: float = math.radians(220.0),
               climb_m: float = 500.0, step_rad: float = math.radians(1.0),
               start_m: ArrayLike = (0.0, 0.0, 0.0), initial_heading_rad: float = 0.0,
               turn: Literal["right", "left"] = "right") -> NDArray[np.float64]:
    """Return a climbing-then-descending circular arc (§5.3.3, Fig. 5.33) as waypoints.

    The arc starts at ``start_m`` tangent to ``initial_heading_rad`` and turns ``turn_angle_rad``
    about a centre ``radius_m`` to the right (or left). Altitude rises linearly with the turn
    angle by ``climb_m`` to the halfway point and falls back to the start altitude at the end.
    The arc is cut into an even number of equal steps no longer than ``step_rad``, so the top
    of the climb is a waypoint.

    Parameters
    ----------
    radius_m
        Turn radius, m (> 0); see :func:`steady_bank_rad` for the bank it needs.
    turn_angle_rad
        Total heading change, rad, in (0, 2π].
    climb_m
        Altitude gained by the halfway point, m (finite; negative descends first).
    step_rad
        Largest heading change between waypoints, rad, in (0, turn_angle_rad].
    start_m
        Start point (north_m, east_m, alt_m).
    initial_heading_rad
        Heading at the start, rad from north towards east.
    turn
        ``"right"`` (clockwise seen from above, ψ increasing) or ``"left"``.

    Returns
    -------
    numpy.ndarray
        (n + 1)×3 waypoints, row 0 the start point.

    Raises
    ------
    ValueError
        If a parameter is out of range; the message names it.
    """
    _positive("radius_m", radius_m)
    _positive("turn_angle_rad", turn_angle_rad)
    _positive("step_rad", step_rad)
    _finite("climb_m", climb_m)
    _finite("initial_heading_rad", initial_heading_rad)
    if turn_angle_rad > 2.0 * math.pi:
        raise ValueError(f"turn_angle_rad must be ≤ 2π, got {turn_angle_rad!r}")
    if step_rad > turn_angle_rad:
        raise ValueError(f"step_rad must be ≤ turn_angle_rad, got {step_rad!r}")
    if turn not in ("right", "left"):
        raise ValueError(f"turn must be 'right' or 'left', got {turn!r}")
    start = _point("start_m", start_m)
    steps = 2 * math.ceil(turn_angle_rad / (2.0 * step_rad) - 1e-9)
    s = np.linspace(0.0, turn_angle_rad, steps + 1)
    side = 1.0 if turn == "right" else -1.0
    forward = radius_m * np.sin(s)
    right = side * radius_m * (1.0 - np.cos(s))
    c, si = math.cos(initial_heading_rad), math.sin(initial_heading_rad)
    alt = climb_m * (1.0 - np.abs(2.0 * s / turn_angle_rad - 1.0))
    offsets = np.column_stack([forward * c - right * si, forward * si + right * c, alt])
    offsets[0] = 0.0
    return start + offsets


def waypoint_list(offsets_m: ArrayLike, start_m: ArrayLike = (0.0, 0.0, 0.0),
                  initial_heading_rad: float = 0.0) -> NDArray[np.float64]:
    """Return the start point followed by waypoints given relative to it.

    Parameters
    ----------
    offsets_m
        Waypoints relative to the start as at heading 0, M×3 (north_m, east_m, alt_m), M ≥ 1,
        finite.
    start_m
        Start point (north_m, east_m, alt_m).
    initial_heading_rad
        Heading at the start, rad: the offsets are turned by it (:func:`rotate_to_heading`).

    Returns
    -------
    numpy.ndarray
        (M + 1)×3: the start, then ``start`` + the turned offsets.

    Raises
    ------
    ValueError
        If ``offsets_m`` is not a finite M×3 array with M ≥ 1.
    """
    start = _point("start_m", start_m)
    return np.vstack([start, start + rotate_to_heading(offsets_m, initial_heading_rad)])


def polyline_length_m(points_m: ArrayLike) -> float:
    """Return the length of the polyline through ``points_m`` (N×3), m."""
    p = _points("points_m", points_m)
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


def polyline_distance(points_m: ArrayLike, positions_m: ArrayLike) -> NDArray[np.float64]:
    """Return the distance from each position to the nearest point of the polyline.

    The nearest point may lie anywhere on a segment, not only at a vertex; zero-length segments
    are allowed; a one-point polyline is that point.

    Parameters
    ----------
    points_m
        Polyline vertices, N×3 (north_m, east_m, alt_m), N ≥ 1, finite.
    positions_m
        One position (3,) or many (..., 3), m.

    Returns
    -------
    numpy.ndarray
        Distances, m, of shape ``positions_m.shape[:-1]`` (0-d for a single position; use
        ``float()``).
    """
    vertices = _points("points_m", points_m)
    q = np.asarray(positions_m, dtype=float)
    if q.ndim < 1 or q.shape[-1] != 3:
        raise ValueError(f"positions_m must have shape (..., 3), got {q.shape}")
    flat = q.reshape(-1, 3)
    if len(vertices) == 1:
        return np.linalg.norm(flat - vertices[0], axis=1).reshape(q.shape[:-1])
    ax, ay, az = vertices[:-1].T
    bx, by, bz = np.diff(vertices, axis=0).T  # segment vectors
    length2 = bx * bx + by * by + bz * bz
    inverse = np.divide(1.0, length2, out=np.zeros_like(length2), where=length2 > 0.0)
    out = np.empty(len(flat))
    chunk = max(1, _CHUNK_ELEMENTS // len(ax))
    for lo in range(0, len(flat), chunk):
        block = flat[lo:lo + chunk]
        # Positions × segments, one array per coordinate (faster than a trailing axis of 3).
        dx, dy, dz = block[:, 0:1] - ax, block[:, 1:2] - ay, block[:, 2:3] - az
        t = np.clip((dx * bx + dy * by + dz * bz) * inverse, 0.0, 1.0)
        dx -= t * bx
        dy -= t * by
        dz -= t * bz
        out[lo:lo + chunk] = np.sqrt((dx * dx + dy * dy + dz * dz).min(axis=1))
    return out.reshape(q.shape[:-1])


def _positive(name: str, value: float) -> None:
    _finite(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")


def _finite(name: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")


def _point(name: str, value: ArrayLike) -> NDArray[np.float64]:
    p = np.array(value, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be 3 finite numbers (north_m, east_m, alt_m), "
                         f"got {value!r}")
    return p


def _points(name: str, value: ArrayLike) -> NDArray[np.float64]:
    try:
        p = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an N×3 array of numbers") from exc
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 1:
        raise ValueError(f"{name} must be N×3 with N ≥ 1, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite")
    return p
