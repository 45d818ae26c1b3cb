"""The nearest point of a polyline to every sample of a flight, compiled.

The path error of a 195 s flight at 100 Hz against the 221-vertex helix is 4.3 million
point–segment projections; numpy's blocks of them (:mod:`flightsim.results.flight_metrics`)
took 55 ms per pass, and the metrics and the figures of the main job made ~40 passes (3 s of
its CPU). :func:`nearest_on_segments` makes one pass in a few milliseconds, with the numpy
code's arithmetic in its order (no fused multiply-add: numba's default), so its distances and
points are the numpy ones bit for bit (tested).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers._jit import AVAILABLE, cached_jit

__all__ = ["AVAILABLE", "nearest_on_segments"]

jit = cached_jit((Path(__file__),))


@jit
def nearest_on_segments(start: np.ndarray, step: np.ndarray, inverse: np.ndarray,
                        q: np.ndarray, distance: np.ndarray, nearest: np.ndarray) -> None:
    """Fill each position's distance to the polyline and its nearest point (NaN if not finite).

    ``start`` and ``step`` (S×3) are the segments' first vertices and vectors, ``inverse``
    (S,) their inverse squared lengths (0 for a zero-length one); ``q`` the positions (T×3);
    ``distance`` (T,) and ``nearest`` (T×3) are written. Of equally near segments the first
    wins (numpy's ``argmin``).
    """
    for i in range(q.shape[0]):
        qx, qy, qz = q[i, 0], q[i, 1], q[i, 2]
        if not (math.isfinite(qx) and math.isfinite(qy) and math.isfinite(qz)):
            distance[i] = np.nan
            nearest[i, 0] = nearest[i, 1] = nearest[i, 2] = np.nan
            continue
        best, best_d2, best_t = 0, 0.0, 0.0
        for k in range(start.shape[0]):
            bx, by, bz = step[k, 0], step[k, 1], step[k, 2]
            dx, dy, dz = qx - start[k, 0], qy - start[k, 1], qz - start[k, 2]
            t = min(max((dx * bx + dy * by + dz * bz) * inverse[k], 0.0), 1.0)
            dx -= t * bx
            dy -= t * by
            dz -= t * bz
            d2 = dx * dx + dy * dy + dz * dz
            if k == 0 or d2 < best_d2:
                best, best_d2, best_t = k, d2, t
        distance[i] = math.sqrt(best_d2)
        nearest[i, 0] = start[best, 0] + best_t * step[best, 0]
        nearest[i, 1] = start[best, 1] + best_t * step[best, 1]
        nearest[i, 2] = start[best, 2] + best_t * step[best, 2]
