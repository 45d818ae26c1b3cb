"""Angles: the one wrap to (−π, π] that every layer uses (headings, heading errors, ψ states)."""

from __future__ import annotations

import math
from typing import overload

import numpy as np
import numpy.typing as npt

_TWO_PI = 2.0 * math.pi


@overload
def wrap_angle(angle_rad: float) -> float: ...


@overload
def wrap_angle(angle_rad: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...


def wrap_angle(angle_rad: float | npt.NDArray[np.float64]
               ) -> float | npt.NDArray[np.float64]:
    """Return ``angle_rad`` wrapped to (−π, π]: a float for a float, an array for an array.

    Parameters
    ----------
    angle_rad
        Any angle(s), rad.

    Returns
    -------
    float or numpy.ndarray
        The equivalent angle(s) in (−π, π], rad.
    """
    # A float % (and np.mod) with a positive divisor is in [0, 2π]; 2π (by rounding) would give
    # −π, outside the half-open interval, so it becomes π.
    if isinstance(angle_rad, np.ndarray):
        wrapped = np.pi - np.mod(np.pi - angle_rad, _TWO_PI)
        return np.where(wrapped <= -np.pi, np.pi, wrapped)
    value = math.pi - (math.pi - angle_rad) % _TWO_PI
    return math.pi if value <= -math.pi else value
