"""Mission metrics of a guided run: the path flown segment by segment, and when it was complete.

The run's reference path (:class:`guidance.paths.Path`: Algorithm 2's waypoint legs, or the
path-following law's arcs and fillets) is walked over the recorded true position with
:class:`guidance.paths.PathTracker`, the same tracker that ends a run with
``guidance.end_on_complete`` (so the run's last sample is the one found complete here):

* **cross-track** — the horizontal distance to the active segment (positive right of it), and
  **vertical track** — the altitude above the active segment's reference at that point;
* **mission complete** — the time of the first sample past the end of the last segment (None
  when the flight ended before it);
* **fraction flown** — the along-track distance reached over the path's length (1 once complete).

The path is *active* from the end of the capture (``capture_s`` after the first sample) up to,
not including, the mission-complete sample: ``path_error_m`` (the distance to the reference
polyline, :func:`flightsim.results.flight_metrics.path_error_series`), ``altitude_error_m``,
``cross_track_m`` and ``vertical_track_m`` count those samples only. A flight that outlasts its
path (``end_on_complete: false``) is thus not charged for flying on past the end; a flight that
ends before the path's end is measured as before, up to its last sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightsim.results.flight_metrics import HistoryLike, path_error_series
from guidance.paths import Path, PathTracker

__all__ = ["MissionMetrics", "mission_metrics", "track_errors"]

_GRID_TOL_S = 1e-9


@dataclass(frozen=True)
class MissionMetrics:
    """A guided run's path metrics over the active path (see the module notes).

    Attributes
    ----------
    path_error_m, altitude_error_m, cross_track_m, vertical_track_m
        ``{"rms", "max"}`` in m (``max`` the largest magnitude; None without a sample).
    mission_complete_s
        Time the path's end was passed, s; None if it never was.
    path_fraction_flown
        Along-track distance reached over the path's length, in [0, 1].
    """

    path_error_m: dict[str, float | None]
    altitude_error_m: dict[str, float | None]
    cross_track_m: dict[str, float | None]
    vertical_track_m: dict[str, float | None]
    mission_complete_s: float | None
    path_fraction_flown: float


def _rms_max(values: NDArray[np.float64]) -> dict[str, float | None]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return {"rms": None, "max": None}
    return {"rms": float(np.sqrt(np.mean(v * v))), "max": float(np.max(np.abs(v)))}


def track_errors(history: HistoryLike, path: Path
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], int | None, float]:
    """Walk ``path`` over the history's position.

    Returns
    -------
    tuple
        ``(lateral_m, vertical_m, complete_index, fraction)``: per sample the cross-track and
        vertical-track errors against the active segment (NaN where the position is not
        finite), the index of the first sample past the path's end (None if none) and the
        fraction of the path flown at the last finite sample.
    """
    n, e, h = (np.asarray(history[c], dtype=float) for c in ("north_m", "east_m", "alt_m"))
    lateral = np.full(n.size, np.nan)
    vertical = np.full(n.size, np.nan)
    tracker = PathTracker(path)
    complete: int | None = None
    for k in range(n.size):
        if not (math.isfinite(n[k]) and math.isfinite(e[k]) and math.isfinite(h[k])):
            continue
        p = tracker.update(float(n[k]), float(e[k]), float(h[k]))
        lateral[k], vertical[k] = p.lateral_m, p.vertical_m
        if tracker.complete:
            complete = k
            break
    fraction = tracker.flown_m / path.length_m if path.length_m > 0.0 else 1.0
    return lateral, vertical, complete, float(fraction)


def mission_metrics(history: HistoryLike, path: Path, reference_points_m: ArrayLike,
                    capture_s: float) -> MissionMetrics:
    """Return the mission metrics of a guided run (see the module notes).

    Parameters
    ----------
    history
        Time history with ``t_s``, ``north_m``, ``east_m``, ``alt_m``.
    path
        The mission's reference path.
    reference_points_m
        The reference polyline (N×3) for ``path_error_m`` and ``altitude_error_m``.
    capture_s
        Seconds from the first sample left out of every statistic (≥ 0).
    """
    if not (math.isfinite(capture_s) and capture_s >= 0.0):
        raise ValueError(f"capture_s must be finite and ≥ 0, got {capture_s!r}")
    t = np.asarray(history.t_s, dtype=float)
    distance, altitude = path_error_series(history, reference_points_m)
    lateral, vertical, complete, fraction = track_errors(history, path)
    active = (t - t[0] >= capture_s - _GRID_TOL_S) if t.size else np.zeros(0, dtype=bool)
    if complete is not None:
        active[complete:] = False
    return MissionMetrics(
        path_error_m=_rms_max(distance[active]), altitude_error_m=_rms_max(altitude[active]),
        cross_track_m=_rms_max(lateral[active]), vertical_track_m=_rms_max(vertical[active]),
        mission_complete_s=float(t[complete]) if complete is not None else None,
        path_fraction_flown=1.0 if complete is not None else fraction)
