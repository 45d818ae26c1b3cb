"""Local north/east/altitude from the start point to geodetic latitude and longitude (WGS84).

A run's ``north_m`` and ``east_m`` are JSBSim's ``position/from-start-neu-{n,e}-ft``: the
position in the local north-east-down frame of the start point on the ellipsoid (geodetic
latitude :data:`~flightsim.plants.jsbsim.START_LAT_RAD`, longitude ``START_LON_RAD``, height
0; ``FGAuxiliary::GetNEUPositionFromStart``), and ``alt_m`` is the geodetic height. The third
local coordinate is not recorded, so :func:`local_to_geodetic` finds it as the one that gives
the recorded height. The linear plant's positions are read the same way (it integrates them
on a flat earth, which is that frame).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: WGS84 semi-major axis (m) and first eccentricity squared (JSBSim's FGInertial uses WGS84).
WGS84_A_M = 6378137.0
WGS84_E2 = 6.69437999014e-3


def _ned_axes(lat_rad: float, lon_rad: float) -> np.ndarray:
    """Return the north, east and down unit vectors (rows) at a point, in ECEF."""
    sf, cf, sl, cl = np.sin(lat_rad), np.cos(lat_rad), np.sin(lon_rad), np.cos(lon_rad)
    return np.array([[-sf * cl, -sf * sl, cf], [-sl, cl, 0.0], [-cf * cl, -cf * sl, -sf]])


def geodetic_to_ecef(lat_rad: ArrayLike, lon_rad: ArrayLike, height_m: ArrayLike) -> np.ndarray:
    """Return ECEF positions (…, 3), metres, of geodetic latitude, longitude and height."""
    lat, lon, h = np.broadcast_arrays(np.asarray(lat_rad, float), np.asarray(lon_rad, float),
                                      np.asarray(height_m, float))
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    return np.stack([(n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon),
                     (n * (1.0 - WGS84_E2) + h) * np.sin(lat)], axis=-1)


def ecef_to_geodetic(ecef_m: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return geodetic latitude, longitude (rad) and height (m) of ECEF positions (…, 3).

    Fixed-point iteration on the latitude; away from the poles it converges to well below a
    millimetre in a few steps (ten are taken).
    """
    x, y, z = (np.asarray(ecef_m, float)[..., i] for i in range(3))
    p = np.hypot(x, y)
    lat = np.arctan2(z, p * (1.0 - WGS84_E2))
    h = np.zeros_like(p)
    for _ in range(10):
        n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
        h = p / np.cos(lat) - n
        lat = np.arctan2(z, p * (1.0 - WGS84_E2 * n / (n + h)))
    return lat, np.arctan2(y, x), h


def local_to_geodetic(north_m: ArrayLike, east_m: ArrayLike, alt_m: ArrayLike,
                      lat0_rad: float, lon0_rad: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return latitude, longitude (rad) and height (m) of local positions from a start point.

    Parameters
    ----------
    north_m, east_m
        Position in the start point's local north-east frame (on the ellipsoid, height 0).
    alt_m
        Geodetic height of the position (what the run records).
    lat0_rad, lon0_rad
        The start point's geodetic latitude and longitude.
    """
    north, east, alt = np.broadcast_arrays(np.asarray(north_m, float),
                                           np.asarray(east_m, float), np.asarray(alt_m, float))
    axes = _ned_axes(lat0_rad, lon0_rad)
    origin = geodetic_to_ecef(np.float64(lat0_rad), np.float64(lon0_rad), np.float64(0.0))
    up = alt.copy()  # the local "up" coordinate: the height plus the earth's fall-off
    for _ in range(4):  # d(height)/d(up) is 1 to within the cosine of the arc: fast
        point = origin + north[..., None] * axes[0] + east[..., None] * axes[1] \
            - up[..., None] * axes[2]
        lat, lon, h = ecef_to_geodetic(point)
        up = up + (alt - h)
    return lat, lon, h


def geodetic_to_local(lat_rad: ArrayLike, lon_rad: ArrayLike, height_m: ArrayLike,
                      lat0_rad: float, lon0_rad: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the local north, east (m) and the height of geodetic positions (inverse above)."""
    axes = _ned_axes(lat0_rad, lon0_rad)
    origin = geodetic_to_ecef(np.float64(lat0_rad), np.float64(lon0_rad), np.float64(0.0))
    d = geodetic_to_ecef(lat_rad, lon_rad, height_m) - origin
    return d @ axes[0], d @ axes[1], np.broadcast_to(np.asarray(height_m, float), d.shape[:-1])
