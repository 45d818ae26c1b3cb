"""Plots of guided flights: path, ground track, altitude, CVs, inputs, LOE, overlays.

Each ``*_figure`` function returns one :class:`matplotlib.figure.Figure` and writes nothing;
each ``plot_*`` function draws the same figure and writes it as a PNG
(:func:`flightsim.plots.save.save_figure`), returning its path. They read time histories by
column name (:class:`flightsim.results.flight_metrics.HistoryLike`; ``t_s`` is the time axis)
and draw what the history has: a panel whose columns are absent is left out, and a figure with
nothing to draw says so in its middle instead of failing. Axes carry units; references and
setpoints are black dashed lines; limits red dashed lines. Drawn with matplotlib's object API on
an Agg canvas (no pyplot, no global state); files are written atomically. Series longer than
:data:`MAX_POINTS` are thinned for drawing, keeping each bucket's minimum and maximum
(:func:`thin`), so a 195 s run sampled at 120 Hz draws in a fraction of the time and no peak is
lost.

Functions taking ``histories`` accept one history or a mapping ``{label: history}`` (several
aircraft on one plot: linear and JSBSim, EMPC and IMPC).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from flightsim.plants.base import signal_unit
from flightsim.plots.save import DPI, save_figure
from flightsim.results.flight_metrics import (
    POSITION_COLUMNS,
    HistoryLike,
    loe_surfaces,
    nearest_polyline_points,
    path_error_series,
)
from flightsim.sim.history import UNIT_TEXT, input_unit
from flightsim.sim.limits import F16_LIMITS, ActuatorLimits

__all__ = [
    "DPI",
    "altitude_figure",
    "cvs_figure",
    "filtered_inputs_figure",
    "ground_track_figure",
    "inputs_figure",
    "loe_figure",
    "overlay_figure",
    "path_3d_figure",
    "plot_altitude",
    "plot_cvs",
    "plot_filtered_inputs",
    "plot_ground_track",
    "plot_inputs",
    "plot_loe",
    "plot_overlay",
    "plot_path_3d",
]

Histories = HistoryLike | Mapping[str, HistoryLike]

#: Derived signals :func:`overlay_figure` computes from the position and the reference.
DERIVED_SIGNALS = ("path_error_m", "altitude_error_m")
#: Most samples drawn per line; longer series are thinned keeping their envelope (:func:`thin`).
MAX_POINTS = 3000

_REF: dict[str, Any] = {"color": "k", "linestyle": "--", "linewidth": 1.0}
_LIMIT: dict[str, Any] = {"color": "tab:red", "linestyle": "--", "linewidth": 0.9}
_MAX_MARKED_VERTICES = 60


# --- shared helpers ---------------------------------------------------------------------------


def unit_of(column: str) -> str:
    """Return the axis unit of a column (``alpha_rad`` -> ``rad``, ``du_throttle`` -> ``-``)."""
    if column.startswith(("u_", "pos_", "du_")):
        unit = input_unit("u_" + column.split("_", 1)[1])
    elif column.startswith(("loe_", "qp_")):
        unit = "-"
    else:
        unit = signal_unit(column)
    return UNIT_TEXT.get(unit, unit)


def axis_label(column: str) -> str:
    """Return ``"<column> [<unit>]"``."""
    return f"{column} [{unit_of(column)}]"


def _labelled(histories: Histories) -> dict[str, HistoryLike]:
    if isinstance(histories, Mapping):
        return dict(histories)
    return {"aircraft": histories}


def _figure(rows: int, cols: int, *, width: float = 11.0, row_height: float = 2.4
            ) -> tuple[Figure, NDArray[Any]]:
    fig = Figure(figsize=(width, row_height * rows + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    return fig, axes


def _titled(fig: Figure, title: str | None) -> Figure:
    if title:
        fig.suptitle(title)
    return fig


def _note(ax: Axes, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="0.4")
    ax.set_xticks([])
    ax.set_yticks([])


def _finish_time_axes(axes: NDArray[Any], used: int) -> None:
    """Grid the panels in use, hide the rest, label the time axis of each column's last one."""
    flat = axes.ravel()
    cols = axes.shape[1]
    for ax in flat[used:]:
        ax.set_visible(False)
    for i, ax in enumerate(flat[:used]):
        ax.grid(True, alpha=0.3)
        if i + cols >= used:
            ax.set_xlabel("time [s]")
            ax.xaxis.set_tick_params(labelbottom=True)


def thin(t: ArrayLike, y: ArrayLike, max_points: int = MAX_POINTS
         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return at most about ``max_points`` samples of ``y(t)`` that keep its envelope.

    The samples are cut into ``max_points / 2`` equal buckets and each keeps its smallest and
    largest value (in time order), plus the first and last samples: a drawn line looks the same
    at a panel's resolution, and every peak (an increment touching its rate limit) survives.
    """
    tt, yy = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    n = yy.size
    if n <= max_points:
        return tt, yy
    size = math.ceil(n / (max_points // 2))
    whole = n // size * size
    buckets = yy[:whole].reshape(-1, size)
    nan = np.isnan(buckets)
    low = np.argmin(np.where(nan, np.inf, buckets), axis=1)
    high = np.argmax(np.where(nan, -np.inf, buckets), axis=1)
    start = np.arange(buckets.shape[0]) * size
    keep = np.unique(np.concatenate([[0], start + low, start + high, np.arange(whole, n),
                                     [n - 1]]))
    return tt[keep], yy[keep]


def _trace(ax: Axes, t: ArrayLike, y: ArrayLike, *args: Any, **kwargs: Any) -> Any:
    """Plot ``y`` against time, thinned by :func:`thin`; return the line."""
    (line,) = ax.plot(*thin(t, y), *args, **kwargs)
    return line


def _stride(n: int, max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Return indices of at most ``max_points`` evenly spread samples (for smooth paths)."""
    if n <= max_points:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_points).round().astype(np.intp))


def _reference(points_m: ArrayLike | None) -> NDArray[np.float64] | None:
    if points_m is None:
        return None
    p = np.asarray(points_m, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 1:
        raise ValueError(f"reference_points_m must be N×3, got shape {p.shape}")
    return p


def _has_position(h: HistoryLike) -> bool:
    return all(c in h for c in POSITION_COLUMNS)


# --- where the aircraft went ------------------------------------------------------------------


def path_3d_figure(histories: Histories, *, reference_points_m: ArrayLike | None = None,
                   title: str | None = None) -> Figure:
    """Draw the 3-D flight path(s) with the reference polyline.

    East, north and altitude in m. The horizontal axes share one scale. The vertical axis spans
    the altitudes flown (at least 1/50 of the horizontal extent) in a box 0.4 times as tall as
    it is wide, so a climb of 500 m over 16 km is visible; its label gives the exaggeration
    (×10 on the default helix).

    Parameters
    ----------
    histories
        One history or ``{label: history}`` with ``north_m``, ``east_m``, ``alt_m``.
    reference_points_m
        Reference polyline N×3 (north_m, east_m, alt_m), drawn dashed with its vertices.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    runs = {k: h for k, h in _labelled(histories).items() if _has_position(h)}
    ref = _reference(reference_points_m)
    fig = Figure(figsize=(9.0, 7.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    clouds = []
    for label, h in runs.items():
        i = _stride(len(h.t_s))
        ax.plot(h["east_m"][i], h["north_m"][i], h["alt_m"][i], label=label, linewidth=1.3)
        ax.scatter([h["east_m"][0]], [h["north_m"][0]], [h["alt_m"][0]], marker="o", s=20)
        clouds.append(np.column_stack([h["east_m"], h["north_m"], h["alt_m"]]))
    if ref is not None:
        ax.plot(ref[:, 1], ref[:, 0], ref[:, 2], label="reference", **_REF)
        ax.scatter([ref[-1, 1]], [ref[-1, 0]], [ref[-1, 2]], marker="*", s=80, color="k",
                   label="last waypoint")
        clouds.append(ref[:, [1, 0, 2]])
    if not clouds:
        _note(ax, "no position columns (north_m, east_m, alt_m)")
        return _titled(fig, title)
    every = np.vstack(clouds)
    every = every[np.all(np.isfinite(every), axis=1)]
    lo, hi = every.min(axis=0), every.max(axis=0)
    centre, span = 0.5 * (lo + hi), np.maximum(hi - lo, 1.0)
    horizontal = 1.05 * max(span[0], span[1])
    vertical = max(1.2 * span[2], horizontal / 50.0)
    ax.set_xlim(centre[0] - horizontal / 2, centre[0] + horizontal / 2)
    ax.set_ylim(centre[1] - horizontal / 2, centre[1] + horizontal / 2)
    ax.set_zlim(centre[2] - vertical / 2, centre[2] + vertical / 2)
    box_height = 0.4
    ax.set_box_aspect((1.0, 1.0, box_height))
    exaggeration = box_height * horizontal / vertical
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel(f"alt [m] (vertical ×{exaggeration:.3g})")
    ax.legend(loc="upper left", fontsize="small")
    return _titled(fig, title)


def ground_track_figure(histories: Histories, *,
                        reference_points_m: ArrayLike | None = None,
                        title: str | None = None) -> Figure:
    """Draw the ground track(s), north against east on one scale, with the reference.

    The reference polyline is dashed; its vertices (the waypoints) are marked when there are at
    most 60 of them, and its first and last always; each aircraft's start is a dot. When a
    history has ``ref_north_m``/``ref_east_m`` the waypoints it actually steered to are marked
    with crosses.

    Parameters
    ----------
    histories
        One history or ``{label: history}`` with ``north_m``, ``east_m``.
    reference_points_m
        Reference polyline N×3 (north_m, east_m, alt_m).
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    ref = _reference(reference_points_m)
    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    drawn = False
    if ref is not None:
        ax.plot(ref[:, 1], ref[:, 0], label="reference", **_REF)
        if len(ref) <= _MAX_MARKED_VERTICES:
            ax.plot(ref[:, 1], ref[:, 0], "o", color="k", markersize=3, label="waypoints")
        ax.plot(ref[0, 1], ref[0, 0], "^", color="k", markersize=8, label="start")
        ax.plot(ref[-1, 1], ref[-1, 0], "*", color="k", markersize=12, label="last waypoint")
        drawn = True
    for label, h in _labelled(histories).items():
        if "north_m" not in h or "east_m" not in h:
            continue
        i = _stride(len(h.t_s))
        (line,) = ax.plot(h["east_m"][i], h["north_m"][i], label=label, linewidth=1.3)
        ax.plot(h["east_m"][0], h["north_m"][0], "o", color=line.get_color(), markersize=5)
        if "ref_north_m" in h and "ref_east_m" in h:
            active = np.unique(np.column_stack([h["ref_east_m"], h["ref_north_m"]]), axis=0)
            active = active[np.all(np.isfinite(active), axis=1)]
            if 0 < len(active) <= _MAX_MARKED_VERTICES:
                ax.plot(active[:, 0], active[:, 1], "x", color=line.get_color(), markersize=7,
                        label=f"{label}: active waypoints")
        drawn = True
    if not drawn:
        _note(ax, "no position columns (north_m, east_m)")
        return _titled(fig, title)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return _titled(fig, title)


def altitude_figure(histories: Histories, *,
                    reference_points_m: ArrayLike | None = None,
                    title: str | None = None) -> Figure:
    """Draw altitude against time with the reference altitude.

    The reference altitude is that of the nearest point of the reference polyline (black dashed,
    the altitude the altitude error is measured from; see
    :mod:`flightsim.results.flight_metrics`); the active waypoint's ``ref_alt_m``, when recorded,
    is dotted. A second panel shows the altitude error when a reference is given.

    Parameters
    ----------
    histories
        One history or ``{label: history}`` with ``t_s`` and ``alt_m``.
    reference_points_m
        Reference polyline N×3 (north_m, east_m, alt_m).
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    ref = _reference(reference_points_m)
    runs = {k: h for k, h in _labelled(histories).items() if "alt_m" in h}
    with_error = ref is not None and any(_has_position(h) for h in runs.values())
    fig, axes = _figure(2 if with_error else 1, 1, width=10.0, row_height=3.0)
    ax = axes[0, 0]
    if not runs:
        _note(ax, "no alt_m column")
        return _titled(fig, title)
    for i, (label, h) in enumerate(runs.items()):
        line = _trace(ax, h.t_s, h["alt_m"], label=label, linewidth=1.3)
        suffix = f" ({label})" if len(runs) > 1 else ""
        if ref is not None and _has_position(h):
            pos = np.column_stack([h[c] for c in POSITION_COLUMNS])
            nearest = nearest_polyline_points(ref, pos)[:, 2]
            _trace(ax, h.t_s, nearest, label=f"reference (nearest path point){suffix}",
                    **{**_REF, "color": "k" if i == 0 else line.get_color()})
            _trace(axes[1, 0], h.t_s, h["alt_m"] - nearest, label=label, color=line.get_color())
        if "ref_alt_m" in h:
            _trace(ax, h.t_s, h["ref_alt_m"], ":", color=line.get_color(), linewidth=1.0,
                    label=f"active waypoint{suffix}")
    ax.set_ylabel(axis_label("alt_m"))
    ax.legend(loc="best", fontsize="small")
    if with_error:
        axes[1, 0].axhline(0.0, **_REF)
        axes[1, 0].set_ylabel("altitude error [m]")
        axes[1, 0].legend(loc="best", fontsize="small")
    _finish_time_axes(axes, axes.size)
    return _titled(fig, title)


# --- what the loop did ------------------------------------------------------------------------


def setpoint_cvs(history: HistoryLike) -> list[str]:
    """Return the CVs of a history: columns ``c`` with a setpoint column ``sp_<c>``."""
    return [n.removeprefix("sp_") for n in history.names
            if n.startswith("sp_") and n.removeprefix("sp_") in history]


def cvs_figure(history: HistoryLike, *, cvs: Sequence[str] | None = None,
               cv_limits: Mapping[str, tuple[float, float]] | None = None,
               title: str | None = None) -> Figure:
    """Draw each CV against its setpoint, one panel per CV.

    Parameters
    ----------
    history
        Time history with ``<cv>`` and ``sp_<cv>`` columns.
    cvs
        CVs to draw (default: every column with a ``sp_`` twin); those absent are skipped.
    cv_limits
        Optional ``{cv: (low, high)}`` drawn as red dashed lines, in the CV's units (absolute),
        e.g. the guidance's bank limit ±0.5 rad or trim θ ± 0.1 rad.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    names = [c for c in (setpoint_cvs(history) if cvs is None else cvs) if c in history]
    cols = 2 if len(names) > 1 else 1
    rows = max(1, math.ceil(len(names) / cols))
    fig, axes = _figure(rows, cols)
    if not names:
        _note(axes[0, 0], "no CV columns")
        return _titled(fig, title)
    limits = cv_limits or {}
    for ax, cv in zip(axes.ravel(), names, strict=False):
        _trace(ax, history.t_s, history[cv], label=cv, linewidth=1.3)
        if f"sp_{cv}" in history:
            _trace(ax, history.t_s, history[f"sp_{cv}"], label="setpoint", **_REF)
        if cv in limits:
            lo, hi = limits[cv]
            ax.axhline(lo, label="limit", **_LIMIT)
            ax.axhline(hi, **_LIMIT)
        ax.set_ylabel(axis_label(cv))
        ax.legend(loc="best", fontsize="small")
    _finish_time_axes(axes, len(names))
    return _titled(fig, title)


def _limit_of(surface: str, limits: ActuatorLimits | None
              ) -> tuple[float, float, float] | None:
    """Return (min, max, rate_max_per_s) of ``surface`` (None: the F-16's), or None if none."""
    table = F16_LIMITS if limits is None else limits
    if surface not in table:
        return None
    j = table.names.index(surface)
    return (float(table.position_min[j]), float(table.position_max[j]),
            float(table.rate_max_per_s[j]))


def inputs_figure(history: HistoryLike, *, dt_s: float | Mapping[str, float] | None = None,
                  limits: ActuatorLimits | None = None,
                  title: str | None = None) -> Figure:
    """Draw the inputs against their position limits and the increments against rate · dT.

    One row per surface with a ``u_<surface>`` column: left, the applied input (and the surface
    position ``pos_<surface>`` when recorded) between the position limits; right, the increment
    per controller step ``du_<surface>`` between ±rate·dT, when recorded.

    Parameters
    ----------
    history
        Time history with ``u_<surface>`` (absolute, physical units) and optionally
        ``pos_<surface>``, ``du_<surface>``.
    dt_s
        Controller step dT, s: one for all surfaces or ``{surface: dT}`` (the longitudinal and
        lateral loops may differ). Without it (or for a surface the mapping lacks) the
        increments are drawn without their ±rate·dT lines.
    limits
        Actuator limits (default: the F-16's, :data:`flightsim.sim.limits.F16_LIMITS`); a surface
        without one is drawn without limit lines.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    surfaces = [n.removeprefix("u_") for n in history.names if n.startswith("u_")]
    increments = any(f"du_{s}" in history for s in surfaces)
    cols = 2 if increments else 1
    fig, axes = _figure(max(1, len(surfaces)), cols, width=12.0 if increments else 9.0,
                        row_height=2.2)
    if not surfaces:
        _note(axes[0, 0], "no input columns (u_<surface>)")
        return _titled(fig, title)
    for row, s in enumerate(surfaces):
        lim = _limit_of(s, limits)
        ax = axes[row, 0]
        _trace(ax, history.t_s, history[f"u_{s}"], label="applied", linewidth=1.2)
        if f"pos_{s}" in history:
            _trace(ax, history.t_s, history[f"pos_{s}"], ":", linewidth=1.0,
                   label="surface position")
        if lim is not None:
            ax.axhline(lim[0], label=f"limits {lim[0]:g} .. {lim[1]:g}", **_LIMIT)
            ax.axhline(lim[1], **_LIMIT)
        ax.set_ylabel(axis_label(f"u_{s}"))
        ax.legend(loc="best", fontsize="x-small")
        if not increments:
            continue
        ax = axes[row, 1]
        if f"du_{s}" not in history:
            _note(ax, f"no du_{s} column")
            continue
        _trace(ax, history.t_s, history[f"du_{s}"], label="increment per step", linewidth=1.0)
        dt = dt_s.get(s) if isinstance(dt_s, Mapping) else dt_s
        if lim is not None and dt is not None:
            step = lim[2] * dt
            ax.axhline(step, **_LIMIT,
                       label=f"rate·dT = ±{step:.3g} ({lim[2]:g}/s · {dt:g} s)")
            ax.axhline(-step, **_LIMIT)
        ax.set_ylabel(axis_label(f"du_{s}"))
        ax.legend(loc="best", fontsize="x-small")
    _finish_time_axes(axes, axes.size)
    return _titled(fig, title)


def _shade_runs(ax: Axes, t: NDArray[np.float64], flag: NDArray[np.float64], label: str) -> None:
    """Shade the time spans where ``flag`` is set (≥ 0.5); one legend entry."""
    on = np.asarray(flag, dtype=float) >= 0.5
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(np.int8), [0]])))
    for k, (i, j) in enumerate(zip(edges[::2], edges[1::2], strict=True)):
        end = t[j] if j < t.size else t[-1]
        ax.axvspan(t[i], end, color="tab:orange", alpha=0.2, linewidth=0,
                   label=label if k == 0 else None)


def _surface_grid(n: int) -> tuple[Figure, NDArray[Any]]:
    """Return a figure with one panel per surface, two per row (one panel when ``n`` ≤ 1)."""
    cols = 2 if n > 1 else 1
    return _figure(max(1, math.ceil(n / cols)), cols)


def loe_figure(history: HistoryLike, *, band: float = 0.1,
               title: str | None = None) -> Figure:
    """Draw the estimated LOE f̂ against the truth per surface, held segments shaded.

    One panel per surface with ``loe_est_<surface>`` (or, without estimates, with
    ``loe_true_<surface>``): the truth in black, the estimate, a dotted band ±``band`` about the
    truth, the physical range [−1, 0] as red dashed lines, and the spans where the estimate was
    held (``loe_held_<surface>`` = 1) shaded.

    Parameters
    ----------
    history
        Time history with the LOE columns.
    band
        Half-width of the tolerance band about the truth (LOE units).
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    surfaces = loe_surfaces(history) or [n.removeprefix("loe_true_") for n in history.names
                                         if n.startswith("loe_true_")]
    fig, axes = _surface_grid(len(surfaces))
    if not surfaces:
        _note(axes[0, 0], "no LOE columns (loe_true_<surface>, loe_est_<surface>)")
        return _titled(fig, title)
    t = np.asarray(history.t_s, dtype=float)
    for ax, s in zip(axes.ravel(), surfaces, strict=False):
        if f"loe_held_{s}" in history:
            _shade_runs(ax, t, history[f"loe_held_{s}"], "estimate held")
        if f"loe_true_{s}" in history:
            truth = history[f"loe_true_{s}"]
            _trace(ax, t, truth, color="k", linewidth=1.4, label=r"truth $f$")
            _trace(ax, t, truth + band, ":", color="0.5", linewidth=0.8, label=f"truth ±{band:g}")
            _trace(ax, t, truth - band, ":", color="0.5", linewidth=0.8)
        if f"loe_est_{s}" in history:
            _trace(ax, t, history[f"loe_est_{s}"], color="tab:blue", linewidth=1.2,
                    label=r"estimate $\hat{f}$")
        ax.axhline(-1.0, label="range −1 .. 0", **_LIMIT)
        ax.axhline(0.0, **_LIMIT)
        ax.set_ylim(-1.15, 0.25)
        ax.set_ylabel(f"LOE {s} [-]")
        ax.legend(loc="lower left", fontsize="x-small")
    _finish_time_axes(axes, len(surfaces))
    return _titled(fig, title)


def filtered_inputs_figure(history: HistoryLike, *, title: str | None = None) -> Figure:
    """Draw the moving-average-filtered inputs the LOE ratio is taken from (thesis Fig. 5.20).

    One panel per estimated surface: ``ma_u_<surface>`` (the averaged command U) and
    ``ma_uf_<surface>`` (the averaged effective-input estimate Û_f), in the input's unit (as
    deviations, or absolute with ``loe_signal: absolute``), with the fault times marked.

    Parameters
    ----------
    history
        Time history with the ``ma_u_`` / ``ma_uf_`` columns.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    surfaces = [n.removeprefix("ma_u_") for n in history.names if n.startswith("ma_u_")]
    fig, axes = _surface_grid(len(surfaces))
    if not surfaces:
        _note(axes[0, 0], "no moving-average columns (ma_u_<surface>, ma_uf_<surface>)")
        return _titled(fig, title)
    t = np.asarray(history.t_s, dtype=float)
    for ax, s in zip(axes.ravel(), surfaces, strict=False):
        _trace(ax, t, history[f"ma_u_{s}"], color="k", linewidth=1.2, label="averaged U")
        if f"ma_uf_{s}" in history:
            _trace(ax, t, history[f"ma_uf_{s}"], color="tab:orange", linewidth=1.2,
                   label=r"averaged $\hat{U}_f$")
        if f"loe_true_{s}" in history:
            truth = np.asarray(history[f"loe_true_{s}"], dtype=float)
            for k in np.flatnonzero(np.abs(np.diff(truth)) > 1e-9) + 1:
                ax.axvline(t[k], color="tab:red", linestyle=":", linewidth=0.9)
        ax.set_ylabel(axis_label(f"u_{s}"))
        ax.legend(loc="best", fontsize="x-small")
    _finish_time_axes(axes, len(surfaces))
    return _titled(fig, title)


# --- side by side -----------------------------------------------------------------------------


def overlay_figure(histories: Mapping[str, HistoryLike], signals: Sequence[str], *,
                   reference_points_m: ArrayLike | None = None,
                   title: str | None = None) -> Figure:
    """Draw several runs' signals on shared panels (linear vs JSBSim, EMPC vs IMPC).

    One panel per signal, one line per run. Besides history columns, ``signals`` may name
    ``path_error_m`` and ``altitude_error_m``, computed against ``reference_points_m``. A signal
    no run has is skipped; a run without it is left out of that panel.

    Parameters
    ----------
    histories
        ``{label: history}``.
    signals
        Column names to draw, in panel order.
    reference_points_m
        Reference polyline N×3, for the derived path and altitude errors.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    ref = _reference(reference_points_m)
    derived: dict[str, dict[str, NDArray[np.float64]]] = {}
    if ref is not None and any(s in DERIVED_SIGNALS for s in signals):
        for label, h in histories.items():
            if _has_position(h):
                p, a = path_error_series(h, ref)
                derived[label] = {"path_error_m": p, "altitude_error_m": a}

    def series(label: str, name: str) -> NDArray[np.float64] | None:
        if name in histories[label]:
            return np.asarray(histories[label][name], dtype=float)
        return derived.get(label, {}).get(name)

    panels = [s for s in dict.fromkeys(signals)
              if any(series(label, s) is not None for label in histories)]
    cols = 2 if len(panels) > 1 else 1
    rows = max(1, math.ceil(len(panels) / cols))
    fig, axes = _figure(rows, cols)
    if not panels:
        _note(axes[0, 0], "none of the signals is in the histories")
        return _titled(fig, title)
    for ax, name in zip(axes.ravel(), panels, strict=False):
        for label, h in histories.items():
            y = series(label, name)
            if y is not None:
                _trace(ax, h.t_s, y, label=label, linewidth=1.2)
        ax.set_ylabel(axis_label(name))
        ax.legend(loc="best", fontsize="small")
    _finish_time_axes(axes, len(panels))
    return _titled(fig, title)


# --- written to PNG files ---------------------------------------------------------------------


def plot_path_3d(histories: Histories, path: Path, *,
                 reference_points_m: ArrayLike | None = None, title: str | None = None) -> Path:
    """Write :func:`path_3d_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(path_3d_figure(histories, reference_points_m=reference_points_m,
                                      title=title), path)


def plot_ground_track(histories: Histories, path: Path, *,
                      reference_points_m: ArrayLike | None = None,
                      title: str | None = None) -> Path:
    """Write :func:`ground_track_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(ground_track_figure(histories, reference_points_m=reference_points_m,
                                           title=title), path)


def plot_altitude(histories: Histories, path: Path, *,
                  reference_points_m: ArrayLike | None = None,
                  title: str | None = None) -> Path:
    """Write :func:`altitude_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(altitude_figure(histories, reference_points_m=reference_points_m,
                                       title=title), path)


def plot_cvs(history: HistoryLike, path: Path, *, cvs: Sequence[str] | None = None,
             cv_limits: Mapping[str, tuple[float, float]] | None = None,
             title: str | None = None) -> Path:
    """Write :func:`cvs_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(cvs_figure(history, cvs=cvs, cv_limits=cv_limits, title=title), path)


def plot_inputs(history: HistoryLike, path: Path, *, dt_s: float | Mapping[str, float],
                limits: ActuatorLimits | None = None,
                title: str | None = None) -> Path:
    """Write :func:`inputs_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(inputs_figure(history, dt_s=dt_s, limits=limits, title=title), path)


def plot_loe(history: HistoryLike, path: Path, *, band: float = 0.1,
             title: str | None = None) -> Path:
    """Write :func:`loe_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(loe_figure(history, band=band, title=title), path)


def plot_filtered_inputs(history: HistoryLike, path: Path, *, title: str | None = None) -> Path:
    """Write :func:`filtered_inputs_figure` (same arguments) to ``path``; return ``path``."""
    return save_figure(filtered_inputs_figure(history, title=title), path)


def plot_overlay(histories: Mapping[str, HistoryLike], signals: Sequence[str], path: Path, *,
                 reference_points_m: ArrayLike | None = None,
                 title: str | None = None) -> Path:
    """Write :func:`overlay_figure` (same arguments) to the PNG ``path``; return ``path``."""
    return save_figure(overlay_figure(histories, signals, reference_points_m=reference_points_m,
                                      title=title), path)
