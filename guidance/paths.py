"""Reference paths as geometry: lines and helical arcs, and a tracker that walks them.

A :class:`Path` is a sequence of segments joined end to end; each segment knows its own
curvature and climb gradient, so a guidance law can feed the turn's bank and the climb rate
forward instead of waiting for an error. Frames as in :mod:`guidance.algorithm2`: positions
``(north_m, east_m, alt_m)`` with altitude up, courses from north towards east.

Segments
--------
* :class:`Line` — a straight leg from one point to another; its altitude changes linearly with
  the horizontal distance flown.
* :class:`Arc` — a circular arc about a centre (a helix when its ends differ in altitude),
  turning right (clockwise seen from above, course increasing) or left. Arcs are kept to at most
  a quarter turn (:func:`split_arc`) so the angle of a point about the centre, wrapped to
  (−π, π], always says unambiguously whether it lies before, on or past the arc.

Along-track distance ``s`` is horizontal (m flown over the ground); the climb gradient is
``dh/ds``. The lateral error is horizontal, positive when the aircraft is to the **right** of
the path (seen along it); the vertical error is ``alt − alt_ref(s)``, positive above it.

Builders
--------
* :func:`helix_path` — the semi-helix of :func:`guidance.trajectories.semi_helix` as two helical
  arcs (climb, then descent) instead of 1° chords.
* :func:`fillet_path` — a waypoint list as straight legs joined by circular fillets of a given
  radius tangent to both legs (Beard & McLain, *Small Unmanned Aircraft*, §11.2), so the path a
  law follows has no corner it cannot fly. Each fillet's midpoint is the waypoint's station: the
  altitude is linear in ``s`` from one waypoint's station to the next.

:class:`PathTracker` walks a path as an aircraft flies it: the active segment advances when the
aircraft passes the segment's end (along-track ``s ≥ length``: its normal plane), and the path is
complete when it passes the last one's end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.angles import wrap_angle

__all__ = [
    "Arc",
    "Line",
    "Path",
    "PathTracker",
    "Projection",
    "Segment",
    "fillet_path",
    "helix_path",
    "split_arc",
]

_HALF_PI = 0.5 * math.pi


@dataclass(frozen=True)
class Projection:
    """Where an aircraft is relative to one segment.

    Attributes
    ----------
    s_m
        Along-track distance from the segment's start, m (horizontal; may be < 0 or > length).
    lateral_m
        Horizontal cross-track error, m, positive right of the path.
    vertical_m
        ``alt − alt_ref``, m, with ``alt_ref`` at ``s`` clipped to the segment.
    course_rad
        The path's course at the projection, rad from north towards east.
    curvature_per_m
        Signed curvature, 1/m: ``+1/R`` turning right, ``−1/R`` left, 0 on a line.
    gradient
        Climb gradient ``dh/ds`` (dimensionless).
    ref_m
        The reference point (north_m, east_m, alt_m) at ``s`` clipped to the segment.
    """

    s_m: float
    lateral_m: float
    vertical_m: float
    course_rad: float
    curvature_per_m: float
    gradient: float
    ref_m: tuple[float, float, float]


@dataclass(frozen=True)
class Line:
    """A straight segment from ``start_m`` to ``end_m`` (north_m, east_m, alt_m)."""

    start_m: tuple[float, float, float]
    end_m: tuple[float, float, float]

    @cached_property
    def length_m(self) -> float:
        """Horizontal length, m."""
        return math.hypot(self.end_m[0] - self.start_m[0], self.end_m[1] - self.start_m[1])

    @cached_property
    def _unit(self) -> tuple[float, float]:
        """Horizontal unit vector along the line (north for a zero-length one)."""
        length = self.length_m
        if length > 0.0:
            return (self.end_m[0] - self.start_m[0]) / length, \
                (self.end_m[1] - self.start_m[1]) / length
        return 1.0, 0.0

    def along_m(self, n: float, e: float) -> float:
        """Return the along-track distance of ``(n, e)``, m (``project(...).s_m``, faster)."""
        un, ue = self._unit
        return (n - self.start_m[0]) * un + (e - self.start_m[1]) * ue

    def point_at(self, s_m: float) -> tuple[float, float, float]:
        """Return the point ``s_m`` (clipped to the segment) along it."""
        length = self.length_m
        f = min(max(s_m / length, 0.0), 1.0) if length > 0.0 else 1.0
        a, b = self.start_m, self.end_m
        return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]))

    def project(self, n: float, e: float, h: float) -> Projection:
        """Return the position ``(n, e, h)`` relative to the line."""
        a, b = self.start_m, self.end_m
        length = self.length_m
        un, ue = self._unit
        dn, de = n - a[0], e - a[1]
        s = dn * un + de * ue
        lateral = -dn * ue + de * un  # along the right-hand normal (−sin χ, cos χ)
        ref = self.point_at(s)
        gradient = (b[2] - a[2]) / length if length > 0.0 else 0.0
        return Projection(s, lateral, h - ref[2], math.atan2(ue, un), 0.0, gradient, ref)


@dataclass(frozen=True)
class Arc:
    """A circular (helical, when its end altitudes differ) arc of at most a quarter turn.

    Attributes
    ----------
    centre_m
        Centre (north_m, east_m).
    radius_m
        Radius, m (> 0).
    start_angle_rad
        Angle of the start point about the centre, rad from north towards east.
    sweep_rad
        Angle turned, rad, in (0, π/2].
    turn
        ``"right"`` (clockwise seen from above) or ``"left"``.
    start_alt_m, end_alt_m
        Altitudes at the two ends, m.
    """

    centre_m: tuple[float, float]
    radius_m: float
    start_angle_rad: float
    sweep_rad: float
    turn: Literal["right", "left"]
    start_alt_m: float
    end_alt_m: float

    def __post_init__(self) -> None:
        if not self.radius_m > 0.0:
            raise ValueError(f"Arc radius_m must be > 0, got {self.radius_m!r}")
        if not 0.0 < self.sweep_rad <= _HALF_PI + 1e-12:
            raise ValueError(f"Arc sweep_rad must be in (0, π/2], got {self.sweep_rad!r}")

    @property
    def side(self) -> float:
        """+1 turning right, −1 left."""
        return 1.0 if self.turn == "right" else -1.0

    @cached_property
    def length_m(self) -> float:
        """Horizontal length, m."""
        return self.radius_m * self.sweep_rad

    def _at(self, sigma: float) -> tuple[float, float, float]:
        sigma = min(max(sigma, 0.0), self.sweep_rad)
        lam = self.start_angle_rad + self.side * sigma
        f = sigma / self.sweep_rad
        return (self.centre_m[0] + self.radius_m * math.cos(lam),
                self.centre_m[1] + self.radius_m * math.sin(lam),
                self.start_alt_m + f * (self.end_alt_m - self.start_alt_m))

    def point_at(self, s_m: float) -> tuple[float, float, float]:
        """Return the point ``s_m`` (clipped to the segment) along it."""
        return self._at(s_m / self.radius_m)

    def along_m(self, n: float, e: float) -> float:
        """Return the along-track distance of ``(n, e)``, m (``project(...).s_m``, faster)."""
        dn, de = n - self.centre_m[0], e - self.centre_m[1]
        lam = math.atan2(de, dn) if dn != 0.0 or de != 0.0 else self.start_angle_rad
        return self.radius_m * (self.side * wrap_angle(lam - self.start_angle_rad))

    def project(self, n: float, e: float, h: float) -> Projection:
        """Return the position ``(n, e, h)`` relative to the arc."""
        dn, de = n - self.centre_m[0], e - self.centre_m[1]
        r = math.hypot(dn, de)
        lam = math.atan2(de, dn) if dn != 0.0 or de != 0.0 else self.start_angle_rad
        sigma = self.side * wrap_angle(lam - self.start_angle_rad)
        ref = self._at(sigma)
        # the course of the concentric circle through the aircraft: tangent at its angle
        course = wrap_angle(lam + self.side * _HALF_PI)
        gradient = (self.end_alt_m - self.start_alt_m) / self.length_m
        return Projection(self.radius_m * sigma, self.side * (self.radius_m - r), h - ref[2],
                          course, self.side / self.radius_m, gradient, ref)


Segment = Line | Arc


def split_arc(centre_m: tuple[float, float], radius_m: float, start_angle_rad: float,
              sweep_rad: float, turn: Literal["right", "left"], start_alt_m: float,
              end_alt_m: float) -> list[Arc]:
    """Return an arc of any sweep in (0, 2π] as equal arcs of at most π/2 each."""
    if not 0.0 < sweep_rad <= 2.0 * math.pi + 1e-12:
        raise ValueError(f"sweep_rad must be in (0, 2π], got {sweep_rad!r}")
    pieces = max(1, math.ceil(sweep_rad / _HALF_PI - 1e-9))
    step = sweep_rad / pieces
    side = 1.0 if turn == "right" else -1.0
    out = []
    for i in range(pieces):
        h0 = start_alt_m + (end_alt_m - start_alt_m) * i / pieces
        h1 = start_alt_m + (end_alt_m - start_alt_m) * (i + 1) / pieces
        out.append(Arc(centre_m, radius_m, start_angle_rad + side * step * i, step, turn, h0, h1))
    return out


class Path:
    """Segments joined end to end, with their cumulative along-track distance.

    Parameters
    ----------
    segments
        At least one segment; each should start where the previous one ends.
    """

    def __init__(self, segments: Sequence[Segment]) -> None:
        if not segments:
            raise ValueError("a path needs at least one segment")
        self.segments: tuple[Segment, ...] = tuple(segments)
        lengths = [seg.length_m for seg in self.segments]
        self.starts_m: tuple[float, ...] = tuple(np.concatenate([[0.0], np.cumsum(lengths)[:-1]]))
        self.length_m = float(sum(lengths))

    def ahead(self, index: int, s_m: float, distance_m: float) -> Segment:
        """Return the segment ``distance_m`` further along than ``s_m`` on segment ``index``.

        The last segment when that lies beyond the path's end.
        """
        target = self.starts_m[min(index, len(self.segments) - 1)] + max(s_m, 0.0) + distance_m
        i = min(index, len(self.segments) - 1)
        while i + 1 < len(self.segments) and self.starts_m[i + 1] <= target:
            i += 1
        return self.segments[i]

    def sample(self, spacing_m: float = 100.0) -> NDArray[np.float64]:
        """Return the path as a polyline, N×3, no vertex further than ``spacing_m`` apart.

        Every segment's ends are vertices; a line is one chord, an arc is cut into equal chords
        (an arc of radius R cut every ``spacing_m`` has its chords within ``spacing_m²/(8R)``).
        """
        if not spacing_m > 0.0:
            raise ValueError(f"spacing_m must be > 0, got {spacing_m!r}")
        points = [self.segments[0].point_at(0.0)]
        for seg in self.segments:
            pieces = 1 if isinstance(seg, Line) else max(1, math.ceil(seg.length_m / spacing_m))
            points += [seg.point_at(seg.length_m * (i + 1) / pieces) for i in range(pieces)]
        return np.array(points, dtype=float)


class PathTracker:
    """The active segment of a path as an aircraft flies it (advances past each segment's end).

    Parameters
    ----------
    path
        The path.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.index = 0
        self.last: Projection | None = None

    @property
    def complete(self) -> bool:
        """True once the aircraft has passed the end of the last segment."""
        return self.index >= len(self.path.segments)

    def reset(self) -> None:
        """Make the first segment active again."""
        self.index = 0
        self.last = None

    def update(self, n: float, e: float, h: float) -> Projection:
        """Advance past every segment whose end the position has passed; return its projection.

        Once complete, the projection is onto the last segment (its ``s_m`` beyond the end).
        """
        segments = self.path.segments
        while self.index < len(segments):
            p = segments[self.index].project(n, e, h)
            if p.s_m < segments[self.index].length_m:
                self.last = p
                return p
            self.index += 1
        self.last = segments[-1].project(n, e, h)
        return self.last

    def passed_end(self, n: float, e: float) -> bool:
        """Advance as :meth:`update` does, without the projection; return :attr:`complete`.

        The same test (``s < length`` on the active segment) as :meth:`update`, so the two
        agree sample by sample; about four times faster, for a check at every plant step.
        """
        segments = self.path.segments
        while self.index < len(segments):
            if segments[self.index].along_m(n, e) < segments[self.index].length_m:
                return False
            self.index += 1
        return True

    @property
    def flown_m(self) -> float:
        """Along-track distance flown, m, in [0, path length]."""
        if self.complete:
            return self.path.length_m
        s = self.last.s_m if self.last is not None else 0.0
        return float(min(max(self.path.starts_m[self.index] + max(s, 0.0), 0.0),
                         self.path.length_m))


def helix_path(radius_m: float, turn_angle_rad: float, climb_m: float,
               start_m: ArrayLike = (0.0, 0.0, 0.0), initial_heading_rad: float = 0.0,
               turn: Literal["right", "left"] = "right") -> Path:
    """Return the semi-helix (climb ``climb_m`` to halfway, then back down) as helical arcs.

    The same curve as :func:`guidance.trajectories.semi_helix` draws with chords: it starts at
    ``start_m`` tangent to ``initial_heading_rad`` and turns ``turn_angle_rad`` (≤ 2π).
    """
    if not (radius_m > 0.0 and 0.0 < turn_angle_rad <= 2.0 * math.pi):
        raise ValueError(f"need radius_m > 0 and 0 < turn_angle_rad ≤ 2π, got {radius_m!r}, "
                         f"{turn_angle_rad!r}")
    n0, e0, h0 = (float(v) for v in np.asarray(start_m, dtype=float))
    side = 1.0 if turn == "right" else -1.0
    # the centre is R to the side of the start, square to the initial heading
    normal = initial_heading_rad + side * _HALF_PI
    centre = (n0 + radius_m * math.cos(normal), e0 + radius_m * math.sin(normal))
    angle0 = wrap_angle(normal + math.pi)
    half = 0.5 * turn_angle_rad
    segs: list[Segment] = []
    segs += split_arc(centre, radius_m, angle0, half, turn, h0, h0 + climb_m)
    segs += split_arc(centre, radius_m, angle0 + side * half, half, turn, h0 + climb_m, h0)
    return Path(segs)


def fillet_path(waypoints_m: ArrayLike, radius_m: float) -> Path:
    """Return a waypoint list as straight legs joined by fillets of ``radius_m`` at each corner.

    Parameters
    ----------
    waypoints_m
        N×3 waypoints (north_m, east_m, alt_m), N ≥ 2; consecutive ones apart horizontally.
    radius_m
        Fillet radius, m (> 0).

    Raises
    ------
    ValueError
        If fewer than two waypoints, two consecutive ones coincide horizontally, or a fillet
        does not fit: its tangent points must lie within each leg (leg i is shared by the fillets
        at its two ends, ``R tan(Δχ/2)`` each).
    """
    w = np.asarray(waypoints_m, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3 or len(w) < 2 or not np.all(np.isfinite(w)):
        raise ValueError(f"waypoints_m must be N×3 finite with N ≥ 2, got shape {w.shape}")
    if not radius_m > 0.0:
        raise ValueError(f"radius_m must be > 0, got {radius_m!r}")
    legs = np.diff(w[:, :2], axis=0)
    leg_len = np.hypot(legs[:, 0], legs[:, 1])
    if np.any(leg_len <= 0.0):
        i = int(np.flatnonzero(leg_len <= 0.0)[0])
        raise ValueError(f"waypoints {i} and {i + 1} are at the same north/east position")
    unit = legs / leg_len[:, None]
    courses = np.arctan2(unit[:, 1], unit[:, 0])
    # per interior waypoint: turn (signed, + right) and tangent distance
    turns = [float(wrap_angle(courses[i] - courses[i - 1])) for i in range(1, len(legs))]
    tangent = [radius_m * math.tan(0.5 * abs(d)) for d in turns]
    for i in range(len(legs)):
        used = (tangent[i - 1] if i > 0 else 0.0) + (tangent[i] if i < len(turns) else 0.0)
        if used > leg_len[i] + 1e-6:
            raise ValueError(f"the fillets of radius {radius_m:g} m do not fit on the leg from "
                             f"waypoint {i} to {i + 1} ({leg_len[i]:.0f} m, needs {used:.0f} m)")
    # horizontal pieces first: ("line", a, b) or ("arc", centre, angle0, sweep, turn)
    pieces: list[tuple[float, tuple]] = []  # (length, description)
    stations = [0.0]  # along-track position of each waypoint
    s = 0.0
    cursor = (float(w[0, 0]), float(w[0, 1]))
    for i, d in enumerate(turns):
        corner = w[i + 1, :2]
        t1 = corner - tangent[i] * unit[i]
        length = math.hypot(t1[0] - cursor[0], t1[1] - cursor[1])
        pieces.append((length, ("line", cursor, (float(t1[0]), float(t1[1])))))
        s += length
        if abs(d) < 1e-9:
            stations.append(s)
            cursor = (float(t1[0]), float(t1[1]))
            continue
        side = 1.0 if d > 0.0 else -1.0
        turn: Literal["right", "left"] = "right" if d > 0.0 else "left"
        normal = courses[i] + side * _HALF_PI
        centre = (float(t1[0] + radius_m * math.cos(normal)),
                  float(t1[1] + radius_m * math.sin(normal)))
        angle0 = float(wrap_angle(normal + math.pi))
        half = 0.5 * abs(d)
        pieces.append((radius_m * half, ("arc", centre, angle0, half, turn)))
        s += radius_m * half
        stations.append(s)
        pieces.append((radius_m * half, ("arc", centre, angle0 + side * half, half, turn)))
        s += radius_m * half
        t2 = corner + tangent[i] * unit[i + 1]
        cursor = (float(t2[0]), float(t2[1]))
    end = (float(w[-1, 0]), float(w[-1, 1]))
    length = math.hypot(end[0] - cursor[0], end[1] - cursor[1])
    pieces.append((length, ("line", cursor, end)))
    s += length
    stations.append(s)
    alts = w[:, 2]
    segs: list[Segment] = []
    s = 0.0
    for length, piece in pieces:
        h0, h1 = (float(np.interp(x, stations, alts)) for x in (s, s + length))
        s += length
        if piece[0] == "line":
            _, a, b = piece
            if length > 0.0:
                segs.append(Line((a[0], a[1], h0), (b[0], b[1], h1)))
        else:
            _, centre, angle0, sweep, turn = piece
            segs += split_arc(centre, radius_m, angle0, sweep, turn, h0, h1)
    return Path(segs)
