"""What every guidance law checks before flight: whether the reference can be flown from trim.

The loader hands a law's ``resolve`` trait (``flightsim.scenario.guidance``) the
:class:`TrimContext` of the runs: the trim airspeed and heading are known from
``aircraft.trim`` (or the library models' operating point) before anything is built, so a
reference that cannot be flown is refused at ``validate`` and ``run`` alike — exit status 2, one
line, nothing written — instead of failing every run at set-up or flying a turn on its bank
limit. The helpers here are law-agnostic; a law calls the ones its keys need.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightsim.scenario.fields import KeyPath, number
from guidance.trajectories import (
    AUTO_BANK_FRACTION,
    auto_turn_radius_m,
    smallest_feasible_radius_m,
    steady_bank_rad,
)

#: The YAML value that asks for :func:`guidance.trajectories.auto_turn_radius_m`.
AUTO = "auto"
#: The radii a turn may have, m (the schema's range of ``radius_m``).
RADIUS_RANGE_M = (500.0, 1e5)


@dataclass(frozen=True)
class TrimContext:
    """The flight condition the runs start from, as far as the guidance needs it.

    Attributes
    ----------
    airspeed_mps
        Trim true airspeed, m/s; None when the plant has none (no ``radius_m: auto`` then).
    heading_rad
        Trim heading, rad from north towards east (``aircraft.trim.heading_rad``).
    """

    airspeed_mps: float | None
    heading_rad: float = 0.0


def parse_radius(value: Any, at: KeyPath) -> float | None:
    """Read ``radius_m``: a number in :data:`RADIUS_RANGE_M` m, or ``auto`` (returned as None)."""
    if value == AUTO:
        return None
    if isinstance(value, str):
        raise at.error(f"expected a number in m or {AUTO!r}, got {value!r}")
    lo, hi = RADIUS_RANGE_M
    return number(value, at, ge=lo, le=hi, unit="m")


def resolve_radius(radius_m: float | None, at: KeyPath, trim: TrimContext,
                   phi_limit_rad: float, limit_key: str) -> float:
    """Return the radius to fly (``auto`` resolved), refusing one the bank limit cannot hold.

    Parameters
    ----------
    radius_m
        The radius given, m, or None for ``auto``.
    at
        Where ``radius_m`` sits (the errors name it).
    trim
        The trim the runs start from.
    phi_limit_rad
        The law's bank limit, rad.
    limit_key
        The key path of that limit, for the message (``guidance.phi_limit_rad``).

    Raises
    ------
    ScenarioError
        When the steady bank of the turn at the trim airspeed exceeds the limit (the message
        gives the smallest feasible radius and what ``auto`` gives), or ``auto`` cannot be
        resolved (no trim airspeed, or a radius outside :data:`RADIUS_RANGE_M`).
    """
    lo, hi = RADIUS_RANGE_M
    speed = trim.airspeed_mps
    if speed is None:
        if radius_m is None:
            raise at.error(f"{AUTO} needs a trim airspeed, and this plant has none; give the "
                           "radius in m")
        return radius_m
    auto = max(lo, auto_turn_radius_m(speed, phi_limit_rad))
    if radius_m is None:
        if auto > hi:
            raise at.error(f"{AUTO} gives {auto:.0f} m at the trim airspeed {speed:g} m/s and "
                           f"{limit_key} = {phi_limit_rad:g} rad, above the {hi:g} m a turn may "
                           f"have; raise {limit_key} or lower the trim airspeed")
        return auto
    bank = steady_bank_rad(speed, radius_m)
    if bank > phi_limit_rad:
        smallest = smallest_feasible_radius_m(speed, phi_limit_rad)
        raise at.error(
            f"{radius_m:g} m needs a steady bank of {bank:.3g} rad at the trim airspeed "
            f"{speed:g} m/s, above {limit_key} = {phi_limit_rad:g} rad; the smallest feasible "
            f"radius is {smallest:.0f} m (radius_m: {AUTO} gives {min(auto, hi):.0f} m, a bank of "
            f"{AUTO_BANK_FRACTION:.0%} of the limit)")
    return radius_m


def check_legs(offsets_m: np.ndarray, at: KeyPath, listed: bool) -> None:
    """Refuse a reference with a leg of zero length (a waypoint repeating the one before it).

    ``offsets_m`` are the waypoints relative to the start (M×3, the start itself not included);
    with ``listed`` row i sits at ``at.index(i)``, else (one offset) at ``at``.
    """
    previous = np.zeros(3)
    for i, row in enumerate(offsets_m):
        if np.array_equal(row, previous):
            where = at.index(i) if listed else at
            before = "the start" if i == 0 else at.index(i - 1).path
            raise where.error(f"repeats {before} ({_point(row)}): a leg of zero length has no "
                              "direction to fly; remove it")
        previous = row


def turn_angle(value: Any, at: KeyPath) -> float:
    """Read a turn angle, rad, in (0, 2π]: one turn at most (the generator makes no more)."""
    angle = number(value, at, gt=0.0, unit="rad")
    if angle > 2.0 * math.pi:
        raise at.error(f"{angle:g} rad is more than one full turn, which the helix generator "
                       "cannot make (a second turn would lie on the first); give at most "
                       f"2π = {2.0 * math.pi!r} rad")
    return angle


def _point(row: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:g}" for v in row) + "] m"
