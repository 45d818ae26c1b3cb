"""Flight metrics of a guided run: path and altitude error, linear-versus-JSBSim divergence.

Everything here reads time histories by column name (``t_s``, ``north_m``, ``east_m``,
``alt_m``, ``loe_true_<surface>``, ``loe_est_<surface>``, …) and returns plain Python floats and
None, ready for summary.json.

Path error
----------
The distance from the aircraft ``(north_m, east_m, alt_m)`` to the nearest point of the
reference polyline (:func:`guidance.trajectories.polyline_distance`), anywhere on a segment.

Altitude error
--------------
``alt − alt(P)``, where P is that same nearest point of the polyline. Chosen over ``alt −
ref_alt_m`` (the active waypoint's altitude) because the active waypoint is the guidance's
look-ahead, not a point the aircraft should be at: on the helix it is 300–440 m ahead, so on the
0.033 rad climb ``ref_alt_m`` is 10–15 m above the path beneath the aircraft and the "error" would
be a bias of the look-ahead; on the single-waypoint flight it is the waypoint 300 m up from the
first second on; past the last waypoint it is undefined. The nearest-point altitude depends only
on the aircraft and the reference path, is the same on every plant and controller, and makes the
two errors consistent: ``|altitude error| ≤ path error`` at every sample. On a straight leg of
flight-path angle γ an aircraft h above the path has altitude error ``h·cos²γ`` (0.999 h on the
helix), one beside it 0.

Both statistics exclude the capture: samples with ``t_s − t_s[0] < capture_s``. Samples with a
non-finite position (a diverged run's last row) are left out; a statistic with no sample left is
None.

Comparison of two runs
----------------------
:func:`compare_runs` sets a linear-plant run beside a JSBSim run of the same controller over the
time span both cover. If the two time grids are equal (to 1e-9 s) the samples are paired as they
are; otherwise the grid with fewer samples in the common span is kept and the other history is
interpolated linearly onto it (heading ``psi_*`` is unwrapped before and the difference wrapped
to (−π, π] after). Position divergence is the 3-D distance between the two aircraft at the same
time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.angles import wrap_angle
from flightsim.results.csv import CSV_FORMAT
from flightsim.results.files import atomic_write_text
from flightsim.results.polyline_kernel import AVAILABLE, nearest_on_segments

__all__ = [
    "POSITION_COLUMNS",
    "REFERENCE_COLUMNS",
    "HistoryLike",
    "compare_runs",
    "fault_estimate_error",
    "nearest_polyline_points",
    "path_error_series",
    "path_errors",
    "read_reference_csv",
    "write_reference_csv",
]

#: The aircraft position columns, m: north and east of the start point, altitude above sea level.
POSITION_COLUMNS: tuple[str, str, str] = ("north_m", "east_m", "alt_m")

#: Columns of reference.csv (the reference polyline), m.
REFERENCE_COLUMNS: tuple[str, str, str] = POSITION_COLUMNS

#: Signals drawn in the scenario overlays (flightsim.plots.scenario), when the runs have them.
OVERLAY_SIGNALS: tuple[str, ...] = ("path_error_m", "alt_m", "airspeed_mps", "theta_rad",
                                    "phi_rad", "beta_rad", "u_elevator", "u_aileron")

#: Signals compared between two runs besides the CVs: airspeed V_T and altitude.
COMPARED_EXTRAS: tuple[str, ...] = ("airspeed_mps", "alt_m")

_CHUNK_ELEMENTS = 1 << 14  # positions × segments per block in nearest_polyline_points
_GRID_TOL_S = 1e-9


class HistoryLike(Protocol):
    """What these functions need of a time history (:class:`~TimeHistory`)."""

    @property
    def t_s(self) -> np.ndarray:
        """Sample times, s."""
        ...

    @property
    def names(self) -> tuple[str, ...]:
        """Signal column names (``t_s`` excluded), units in the names."""
        ...

    def __getitem__(self, name: str) -> np.ndarray:
        """Return the samples of column ``name`` (``"t_s"`` gives the time)."""
        ...

    def __contains__(self, name: object) -> bool:
        """Return whether the history has column ``name``."""
        ...


# --- path and altitude error ------------------------------------------------------------------


def positions_of(history: HistoryLike) -> NDArray[np.float64]:
    """Return the aircraft positions ``(north_m, east_m, alt_m)``, shape (T, 3).

    Raises
    ------
    KeyError
        If a position column is missing.
    """
    missing = [c for c in POSITION_COLUMNS if c not in history]
    if missing:
        raise KeyError(f"history has no {', '.join(missing)} (needed for the path error)")
    return np.column_stack([np.asarray(history[c], dtype=float) for c in POSITION_COLUMNS])


def nearest_polyline_points(points_m: ArrayLike, positions_m: ArrayLike) -> NDArray[np.float64]:
    """Return the point of the polyline nearest to each position.

    The companion of :func:`guidance.trajectories.polyline_distance`, with the same geometry:
    the nearest point may lie anywhere on a segment; zero-length segments are allowed; a
    one-point polyline is that point. Of several equally near points the one on the earliest
    segment is returned. Non-finite positions give NaN rows.

    Parameters
    ----------
    points_m
        Polyline vertices, N×3 (north_m, east_m, alt_m), N ≥ 1, finite.
    positions_m
        Positions, T×3, m.

    Returns
    -------
    numpy.ndarray
        T×3 nearest points, m.
    """
    return nearest_on_polyline(points_m, positions_m)[1]


def nearest_on_polyline(points_m: ArrayLike, positions_m: ArrayLike
                        ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return each position's distance to the polyline and its nearest point, in one pass.

    The distance is :func:`guidance.trajectories.polyline_distance`'s and the point
    :func:`nearest_polyline_points`'s, bit for bit (compiled:
    :mod:`flightsim.results.polyline_kernel`; numpy without numba). Non-finite positions give
    NaN.

    Returns
    -------
    tuple of numpy.ndarray
        ``(distance_m, nearest_m)``: (T,) and T×3.
    """
    vertices = np.asarray(points_m, dtype=float)
    q = np.asarray(positions_m, dtype=float)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 1:
        raise ValueError(f"points_m must be N×3 with N ≥ 1, got shape {vertices.shape}")
    if not np.all(np.isfinite(vertices)):
        raise ValueError("points_m must be finite")
    if q.ndim != 2 or q.shape[1] != 3:
        raise ValueError(f"positions_m must be T×3, got shape {q.shape}")
    distance, out = np.full(len(q), np.nan), np.full(q.shape, np.nan)
    good = np.flatnonzero(np.all(np.isfinite(q), axis=1))
    if len(vertices) == 1:
        out[good] = vertices[0]
        distance[good] = np.linalg.norm(q[good] - vertices[0], axis=1)
        return distance, out
    step = np.diff(vertices, axis=0)  # segment vectors
    bx, by, bz = step.T
    length2 = bx * bx + by * by + bz * bz
    inverse = np.divide(1.0, length2, out=np.zeros_like(length2), where=length2 > 0.0)
    if AVAILABLE:
        nearest_on_segments(np.ascontiguousarray(vertices[:-1]), np.ascontiguousarray(step),
                            inverse, np.ascontiguousarray(q), distance, out)
        return distance, out
    _nearest_numpy(vertices[:-1], step, inverse, q, good, distance, out)
    return distance, out


def _nearest_numpy(start: NDArray[np.float64], step: NDArray[np.float64],
                   inverse: NDArray[np.float64], q: NDArray[np.float64],
                   good: NDArray[np.intp], distance: NDArray[np.float64],
                   out: NDArray[np.float64]) -> None:
    """:func:`nearest_on_polyline` in numpy blocks of positions × segments (no numba)."""
    ax, ay, az = start.T
    bx, by, bz = step.T
    chunk = max(1, _CHUNK_ELEMENTS // len(ax))
    for lo in range(0, good.size, chunk):
        rows = good[lo:lo + chunk]
        block = q[rows]
        # Positions × segments, one array per coordinate (as polyline_distance does).
        dx, dy, dz = block[:, 0:1] - ax, block[:, 1:2] - ay, block[:, 2:3] - az
        t = np.clip((dx * bx + dy * by + dz * bz) * inverse, 0.0, 1.0)
        dx -= t * bx
        dy -= t * by
        dz -= t * bz
        d2 = dx * dx + dy * dy + dz * dz
        best = np.argmin(d2, axis=1)
        picked = np.arange(rows.size)
        tb = t[picked, best]
        distance[rows] = np.sqrt(d2[picked, best])
        out[rows] = np.column_stack([ax[best] + tb * bx[best], ay[best] + tb * by[best],
                                     az[best] + tb * bz[best]])


def path_error_series(history: HistoryLike, reference_points_m: ArrayLike
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the path error and the altitude error at every sample, m (see the module notes).

    Parameters
    ----------
    history
        Time history with ``north_m``, ``east_m``, ``alt_m``.
    reference_points_m
        Reference polyline, N×3 (north_m, east_m, alt_m).

    Returns
    -------
    tuple of numpy.ndarray
        ``(path_error_m, altitude_error_m)``, each (T,); NaN where the position is not finite.
    """
    pos = positions_of(history)
    path, nearest = nearest_on_polyline(reference_points_m, pos)
    return path, pos[:, 2] - nearest[:, 2]


def _rms_max(values: NDArray[np.float64]) -> dict[str, float | None]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return {"rms": None, "max": None}
    return {"rms": float(np.sqrt(np.mean(v * v))), "max": float(np.max(np.abs(v)))}


def path_errors(history: HistoryLike, reference_points_m: ArrayLike, capture_s: float = 20.0
                ) -> dict[str, dict[str, float | None]]:
    """Return the RMS and max of the path error and of the altitude error after capture.

    Parameters
    ----------
    history
        Time history with ``t_s``, ``north_m``, ``east_m``, ``alt_m``.
    reference_points_m
        Reference polyline, N×3 (north_m, east_m, alt_m), the waypoints the guidance flew.
    capture_s
        Seconds from the first sample left out of both statistics (≥ 0).

    Returns
    -------
    dict
        ``{"path_error_m": {"rms", "max"}, "altitude_error_m": {"rms", "max"}}``, m; ``max`` is
        the largest magnitude. None where no finite sample lies after the capture.
    """
    if not (math.isfinite(capture_s) and capture_s >= 0.0):
        raise ValueError(f"capture_s must be finite and ≥ 0, got {capture_s!r}")
    t = np.asarray(history.t_s, dtype=float)
    path, altitude = path_error_series(history, reference_points_m)
    after = (t - t[0] >= capture_s - _GRID_TOL_S) if t.size else np.zeros(0, dtype=bool)
    return {"path_error_m": _rms_max(path[after]), "altitude_error_m": _rms_max(altitude[after])}


# --- linear versus JSBSim ---------------------------------------------------------------------


def _is_heading(name: str) -> bool:
    return name.startswith("psi")


def _common_grid(a: HistoryLike, b: HistoryLike) -> tuple[NDArray[np.float64], Any, Any]:
    """Return the comparison times and how to sample each history on them."""
    ta, tb = np.asarray(a.t_s, dtype=float), np.asarray(b.t_s, dtype=float)
    if ta.size == 0 or tb.size == 0:
        raise ValueError("both histories need at least one sample")
    lo, hi = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    if hi < lo - _GRID_TOL_S:
        raise ValueError(f"the histories do not overlap in time: [{ta[0]}, {ta[-1]}] s and "
                         f"[{tb[0]}, {tb[-1]}] s")
    in_a = (ta >= lo - _GRID_TOL_S) & (ta <= hi + _GRID_TOL_S)
    in_b = (tb >= lo - _GRID_TOL_S) & (tb <= hi + _GRID_TOL_S)
    if in_a.sum() == in_b.sum() and np.allclose(ta[in_a], tb[in_b], rtol=0.0, atol=_GRID_TOL_S):
        return ta[in_a], in_a, in_b
    if in_a.sum() <= in_b.sum():
        return ta[in_a], in_a, ta[in_a]
    return tb[in_b], tb[in_b], in_b


def _sample(history: HistoryLike, name: str, how: Any) -> NDArray[np.float64]:
    """Return column ``name`` at the comparison times: a mask selects, an array interpolates."""
    values = np.asarray(history[name], dtype=float)
    if _is_heading(name):
        values = np.unwrap(values)
    if how.dtype == bool:
        return values[how]
    t = np.asarray(history.t_s, dtype=float)
    return np.interp(how, t, values)


def _largest(t: NDArray[np.float64], diff: NDArray[np.float64]) -> tuple[float | None, int]:
    mag = np.abs(diff)
    finite = np.isfinite(mag)
    if not finite.any():
        return None, -1
    i = int(np.argmax(np.where(finite, mag, -np.inf)))
    return float(mag[i]), i


def compare_runs(linear_history: HistoryLike, jsbsim_history: HistoryLike,
                 cvs: Sequence[str]) -> dict[str, Any]:
    """Return where and when a linear-plant run and a JSBSim run differ most.

    Parameters
    ----------
    linear_history, jsbsim_history
        Time histories of the same controller on the two plants.
    cvs
        CV columns to compare (``airspeed_mps``, ``theta_rad``, …); each must be in both
        histories. ``airspeed_mps`` (V_T) and ``alt_m`` are compared too when both have them.

    Returns
    -------
    dict
        ``{"window_s": [start, end], "samples": n, "grid": "shared" | "interpolated",
        "position_m": {"max", "t_s"} | None, "signals": {name: {"max_abs", "t_s", "linear",
        "jsbsim"}}}``: the largest 3-D distance between the two aircraft (None without position
        columns) and per signal the largest |linear − jsbsim| (signal units; headings wrapped),
        the time it occurs and both values then. ``max`` / ``max_abs`` and their times are None
        when no sample pair is finite.

    Raises
    ------
    KeyError
        If a CV is missing from either history.
    ValueError
        If the histories do not overlap in time.
    """
    for cv in cvs:
        for label, h in (("linear", linear_history), ("jsbsim", jsbsim_history)):
            if cv not in h:
                raise KeyError(f"CV {cv!r} is not in the {label} history")
    t, how_lin, how_jsb = _common_grid(linear_history, jsbsim_history)
    shared = how_lin.dtype == bool and how_jsb.dtype == bool
    out: dict[str, Any] = {"window_s": [float(t[0]), float(t[-1])], "samples": int(t.size),
                           "grid": "shared" if shared else "interpolated", "position_m": None,
                           "signals": {}}
    if all(c in linear_history and c in jsbsim_history for c in POSITION_COLUMNS):
        gap = np.column_stack([_sample(linear_history, c, how_lin)
                               - _sample(jsbsim_history, c, how_jsb) for c in POSITION_COLUMNS])
        largest, i = _largest(t, np.linalg.norm(gap, axis=1))
        out["position_m"] = {"max": largest, "t_s": float(t[i]) if i >= 0 else None}
    extras = [s for s in COMPARED_EXTRAS if s in linear_history and s in jsbsim_history]
    for name in dict.fromkeys([*cvs, *extras]):
        lin = _sample(linear_history, name, how_lin)
        jsb = _sample(jsbsim_history, name, how_jsb)
        diff = lin - jsb
        if _is_heading(name):
            diff = wrap_angle(diff)
        largest, i = _largest(t, diff)
        out["signals"][name] = {
            "max_abs": largest,
            "t_s": float(t[i]) if i >= 0 else None,
            "linear": float(lin[i]) if i >= 0 else None,
            "jsbsim": float(jsb[i]) if i >= 0 else None,
        }
    return out


# --- fault estimation -------------------------------------------------------------------------


def loe_surfaces(history: HistoryLike) -> list[str]:
    """Return the surfaces with both ``loe_true_<surface>`` and ``loe_est_<surface>`` columns."""
    return [n.removeprefix("loe_est_") for n in history.names
            if n.startswith("loe_est_") and f"loe_true_{n.removeprefix('loe_est_')}" in history]


def fault_estimate_error(history: HistoryLike, settle_s: float = 20.0) -> dict[str, Any]:
    """Return max |f̂ − f| per surface once the estimate has had ``settle_s`` to settle.

    A sample counts when it lies at least ``settle_s`` after the start of the run and after the
    latest change of that surface's true LOE (a fault, or its removal). Samples where f̂ is held
    count too: a held estimate is what the reconfiguration uses.

    Parameters
    ----------
    history
        Time history with ``t_s``, ``loe_true_<surface>`` and ``loe_est_<surface>``.
    settle_s
        Settling allowance after the start and after every change of the truth, s (≥ 0).

    Returns
    -------
    dict
        ``{"max": float | None, "surfaces": {surface: float | None}, "faulted": [surface]}``
        (LOE units): ``max`` over the surfaces that had a fault (a healthy surface's estimate
        is judged by the false-alarm flag instead); None where no finite sample counts or no
        surface had a fault. No surfaces when the history has no estimate columns.
    """
    if not (math.isfinite(settle_s) and settle_s >= 0.0):
        raise ValueError(f"settle_s must be finite and ≥ 0, got {settle_s!r}")
    t = np.asarray(history.t_s, dtype=float)
    surfaces: dict[str, float | None] = {}
    for s in loe_surfaces(history):
        truth = np.asarray(history[f"loe_true_{s}"], dtype=float)
        err = np.abs(np.asarray(history[f"loe_est_{s}"], dtype=float) - truth)
        changed = np.flatnonzero(np.abs(np.diff(truth)) > 1e-9) + 1
        last_change = np.full(t.size, t[0] if t.size else 0.0)
        if changed.size:
            latest = np.searchsorted(changed, np.arange(t.size), side="right") - 1
            has = latest >= 0
            last_change[has] = t[changed[latest[has]]]
        counted = (t - last_change >= settle_s - _GRID_TOL_S) & np.isfinite(err)
        surfaces[s] = float(np.max(err[counted])) if counted.any() else None
    faulted = [s for s in surfaces
               if np.any(np.abs(np.asarray(history[f"loe_true_{s}"], dtype=float)) > 1e-9)]
    values = [v for s, v in surfaces.items() if v is not None and s in faulted]
    return {"max": max(values) if values else None, "surfaces": surfaces, "faulted": faulted}


# --- reference.csv ----------------------------------------------------------------------------


def write_reference_csv(path: Path, points_m: ArrayLike) -> None:
    """Write the reference polyline as CSV ``north_m,east_m,alt_m``, atomically.

    Parameters
    ----------
    path
        File to write (its folder is created).
    points_m
        Polyline vertices, N×3 (north_m, east_m, alt_m), finite, N ≥ 1, in flying order.
    """
    p = np.asarray(points_m, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 1 or not np.all(np.isfinite(p)):
        raise ValueError(f"points_m must be a finite N×3 array with N ≥ 1, got shape {p.shape}")
    lines = [",".join(REFERENCE_COLUMNS)]
    lines += [",".join(CSV_FORMAT % v for v in row) for row in p]
    atomic_write_text(Path(path), "\n".join(lines) + "\n")


def read_reference_csv(path: Path) -> NDArray[np.float64]:
    """Read a reference.csv written by :func:`write_reference_csv`; N×3, m."""
    path = Path(path)
    with path.open(encoding="utf-8") as f:
        header = tuple(f.readline().strip().split(","))
    if header != REFERENCE_COLUMNS:
        raise ValueError(f"{path}: columns are {header}, expected {REFERENCE_COLUMNS}")
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
