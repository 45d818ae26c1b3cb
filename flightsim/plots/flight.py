"""Plots of guided flights: path, ground track, altitude, CVs, inputs, LOE, overlays.

Each ``*_figure`` function returns one :class:`matplotlib.figure.Figure` and writes nothing;
each ``plot_*`` function draws the same figure and writes it (PNG, PDF or SVG by the file's
suffix, :func:`flightsim.plots.save.save_figure`), returning its path. They read time histories
by column name (:class:`flightsim.results.flight_metrics.HistoryLike`; ``t_s`` is the time axis)
and draw what the history has: a panel whose columns are absent is left out, and a figure with
nothing to draw says so in its middle instead of failing.

Axes show symbols and units from one table (:mod:`flightsim.plots.labels`: ``φ [deg]`` for
``phi_rad``, angles in degrees); references and setpoints are black dashed lines, limits red
dashed lines, fault times red dash-dotted vertical lines with a label (``faults``); each figure
has one legend, below its panels. A signal that oscillates faster than a panel resolves is
drawn as a band with its mean (:func:`flightsim.plots.style.draw_signal`); smooth series longer
than :data:`MAX_POINTS` are thinned keeping each bucket's minimum and maximum (:func:`thin`).
Drawn with matplotlib's object API on an Agg canvas (no pyplot, no global state).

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

from flightsim.plots.labels import axis_label, display_scale, display_unit
from flightsim.plots.layout import arrange
from flightsim.plots.save import DPI, save_figure
from flightsim.plots.style import FaultMark, draw_signal, figure_legend, mark_faults
from flightsim.results.flight_metrics import (
    POSITION_COLUMNS,
    HistoryLike,
    loe_surfaces,
    nearest_on_polyline,
    nearest_polyline_points,
    path_error_series,
)
from flightsim.sim.limits import F16_LIMITS, ActuatorLimits

__all__ = [
    "DPI",
    "altitude_figure",
    "axis_label",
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
Faults = Sequence[FaultMark] | None

#: Derived signals :func:`overlay_figure` computes from the position and the reference.
DERIVED_SIGNALS = ("path_error_m", "altitude_error_m")
#: Most samples drawn per smooth line; longer series are thinned keeping their envelope.
MAX_POINTS = 3000
#: Length of the full-resolution detail of the inputs figure, s (from 1 s before a fault).
DETAIL_S = 4.0

_REF: dict[str, Any] = {"color": "k", "linestyle": "--", "linewidth": 1.0}
_LIMIT: dict[str, Any] = {"color": "tab:red", "linestyle": "--", "linewidth": 0.9}
_MAX_MARKED_VERTICES = 60
_TIME = "time [s]"


# --- shared helpers ---------------------------------------------------------------------------


def _shown(h: HistoryLike, column: str) -> NDArray[np.float64]:
    """Return a column in the units its axis shows (degrees for radians)."""
    return np.asarray(h[column], dtype=float) * display_scale(column)


def _labelled(histories: Histories) -> dict[str, HistoryLike]:
    if isinstance(histories, Mapping):
        return dict(histories)
    return {"aircraft": histories}


def _canvas(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), dpi=DPI)  # arranged at the resolution written at
    FigureCanvasAgg(fig)
    return fig


def _figure(rows: int, cols: int, *, width: float = 11.0, row_height: float = 2.4
            ) -> tuple[Figure, NDArray[Any]]:
    fig = _canvas(width, row_height * rows + 1.2)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    return fig, axes


def _finished(fig: Figure, title: str | None, *, faults: Faults = None) -> Figure:
    """Add the figure's one legend (below the panels) and its title; place the panels."""
    figure_legend(fig, faults=bool(faults))
    if title:
        fig.suptitle(title)
    arrange(fig)
    return fig


def _note(ax: Axes, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="0.4")
    ax.set_xticks([])
    ax.set_yticks([])


def _finish_time_axes(axes: NDArray[Any], used: int, faults: Faults = None) -> None:
    """Grid the panels in use, mark the faults, hide the rest, label each column's time axis."""
    flat = axes.ravel()
    cols = axes.shape[1]
    for ax in flat[used:]:
        ax.set_visible(False)
    mark_faults(flat[:used], faults)
    for i, ax in enumerate(flat[:used]):
        ax.grid(True, alpha=0.3)
        if i + cols >= used:
            ax.set_xlabel(_TIME)
            ax.xaxis.set_tick_params(labelbottom=True)


def thin(t: ArrayLike, y: ArrayLike, max_points: int = MAX_POINTS
         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return at most about ``max_points`` samples of ``y(t)`` that keep its envelope.

    The samples are cut into ``max_points / 2`` equal buckets and each keeps its smallest and
    largest value (in time order), plus the first and last samples: a smooth line looks the
    same at a panel's resolution, and every peak survives. (A signal that oscillates within a
    bucket is drawn as a band instead, :func:`flightsim.plots.style.draw_signal`.)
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
    """Plot a smooth ``y`` against time, thinned by :func:`thin`; return the line."""
    (line,) = ax.plot(*thin(t, y), *args, **kwargs)
    return line


def _signal(ax: Axes, h: HistoryLike, column: str, **kwargs: Any) -> Any:
    """Draw a history column in its shown units (a band where it chatters); return the line."""
    return draw_signal(ax, h.t_s, _shown(h, column), thin=thin, **kwargs)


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


def _horizontal_error(h: HistoryLike, ref: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the horizontal distance of each sample to the reference's ground track, m."""
    flat = np.column_stack([ref[:, 0], ref[:, 1], np.zeros(len(ref))])
    pos = np.column_stack([h["north_m"], h["east_m"], np.zeros(len(h.t_s))]).astype(float)
    return nearest_on_polyline(flat, pos)[0]  # NaN where the position is not finite


def _error_panels(axes: Sequence[Axes], runs: Mapping[str, HistoryLike],
                  ref: NDArray[np.float64] | None, colours: Mapping[str, str],
                  which: Sequence[str], faults: Faults) -> None:
    """Draw each run's path errors against time, one panel per error in ``which``.

    ``which`` holds ``"path"`` (3-D distance to the reference), ``"horizontal"`` (distance on
    the ground) and ``"altitude"`` (above the nearest reference point): the runs whose lines
    coincide at the scale of a path (tens of metres over kilometres) are told apart here.
    """
    titles = {"path": (r"$e_\mathrm{path}$ [m]", "distance to the reference path"),
              "horizontal": (r"$e_\mathrm{xy}$ [m]", "horizontal distance to the reference"),
              "altitude": ("$e_h$ [m]", "altitude above the nearest reference point")}
    for ax, kind in zip(axes, which, strict=True):
        ax.set_ylabel(titles[kind][0])
        ax.set_title(titles[kind][1], fontsize="medium")
        ax.grid(True, alpha=0.3)
        if ref is None:
            _note(ax, "no reference path")
            continue
        for label, h in runs.items():
            if not _has_position(h):
                continue
            if kind == "horizontal":
                y = _horizontal_error(h, ref)
            else:
                y = path_error_series(h, ref)[0 if kind == "path" else 1]
            _trace(ax, h.t_s, y, color=colours[label], linewidth=1.2)
        if kind == "altitude":
            ax.axhline(0.0, **_REF)
        mark_faults([ax], faults)
    axes[-1].set_xlabel(_TIME)


def _colours(labels: Sequence[str]) -> dict[str, str]:
    from matplotlib import rcParams

    cycle = rcParams["axes.prop_cycle"].by_key()["color"]
    return {label: cycle[i % len(cycle)] for i, label in enumerate(labels)}


# --- where the aircraft went ------------------------------------------------------------------


def path_3d_figure(histories: Histories, *, reference_points_m: ArrayLike | None = None,
                   title: str | None = None, faults: Faults = None) -> Figure:
    """Draw the 3-D flight path(s) with the reference polyline, and the path errors beside it.

    East, north and altitude in m. The horizontal axes share one scale. The vertical axis spans
    the altitudes flown (at least 1/50 of the horizontal extent) in a box 0.4 times as tall as
    it is wide, so a climb of 500 m over 16 km is visible; its label gives the exaggeration
    (×10 on the default helix). Beside it, each run's distance to the reference path and its
    altitude error against time (the runs, tens of metres apart, cannot be told apart on a
    16 km path), with the fault times.

    Parameters
    ----------
    histories
        One history or ``{label: history}`` with ``north_m``, ``east_m``, ``alt_m``.
    reference_points_m
        Reference polyline N×3 (north_m, east_m, alt_m), drawn dashed with its vertices.
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time, marked on the error panels.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    runs = {k: h for k, h in _labelled(histories).items() if _has_position(h)}
    ref = _reference(reference_points_m)
    colours = _colours(list(runs))
    fig = _canvas(14.0, 7.8)
    grid = fig.add_gridspec(2, 2, width_ratios=(1.5, 1.0))
    ax = fig.add_subplot(grid[:, 0], projection="3d")
    clouds = []
    for label, h in runs.items():
        i = _stride(len(h.t_s))
        ax.plot(h["east_m"][i], h["north_m"][i], h["alt_m"][i], label=label, linewidth=1.3,
                color=colours[label])
        ax.scatter([h["east_m"][0]], [h["north_m"][0]], [h["alt_m"][0]], marker="o", s=20,
                   color=colours[label])
        clouds.append(np.column_stack([h["east_m"], h["north_m"], h["alt_m"]]))
    if ref is not None:
        ax.plot(ref[:, 1], ref[:, 0], ref[:, 2], label="reference", **_REF)
        ax.scatter([ref[-1, 1]], [ref[-1, 0]], [ref[-1, 2]], marker="*", s=80, color="k",
                   label="last waypoint")
        clouds.append(ref[:, [1, 0, 2]])
    if not clouds:
        _note(ax, "no position columns (north_m, east_m, alt_m)")
        return _finished(fig, title)
    _box_3d(ax, np.vstack(clouds))
    side = [fig.add_subplot(grid[0, 1])]
    side.append(fig.add_subplot(grid[1, 1], sharex=side[0]))
    _error_panels(side, runs, ref, colours, ("path", "altitude"), faults)
    return _finished(fig, title, faults=faults)


def _box_3d(ax: Any, every: NDArray[np.float64]) -> None:
    """Scale a 3-D panel: one horizontal scale, the vertical exaggerated (labelled)."""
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
    ax.set_zlabel(f"$h$ [m] (vertical ×{exaggeration:.3g})")


def ground_track_figure(histories: Histories, *,
                        reference_points_m: ArrayLike | None = None,
                        title: str | None = None, faults: Faults = None) -> Figure:
    """Draw the ground track(s), north against east on one scale, and the horizontal errors.

    The reference polyline is dashed; its vertices (the waypoints) are marked when there are at
    most 60 of them, and its first and last always; each aircraft's start is a dot. When a
    history has ``ref_north_m``/``ref_east_m`` the waypoints it actually steered to are marked
    with crosses. Beside it, each run's horizontal distance to the reference track against
    time, with the fault times.

    Parameters
    ----------
    histories
        One history or ``{label: history}`` with ``north_m``, ``east_m``.
    reference_points_m
        Reference polyline N×3 (north_m, east_m, alt_m).
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time, marked on the error panel.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    ref = _reference(reference_points_m)
    runs = {k: h for k, h in _labelled(histories).items() if "north_m" in h and "east_m" in h}
    colours = _colours(list(runs))
    fig = _canvas(14.0, 7.2)
    grid = fig.add_gridspec(1, 2, width_ratios=(1.2, 1.0))
    ax = fig.add_subplot(grid[0, 0])
    if ref is not None:
        ax.plot(ref[:, 1], ref[:, 0], label="reference", **_REF)
        if len(ref) <= _MAX_MARKED_VERTICES:
            ax.plot(ref[:, 1], ref[:, 0], "o", color="k", markersize=3, label="waypoints")
        ax.plot(ref[0, 1], ref[0, 0], "^", color="k", markersize=8, label="start")
        ax.plot(ref[-1, 1], ref[-1, 0], "*", color="k", markersize=12, label="last waypoint")
    for label, h in runs.items():
        i = _stride(len(h.t_s))
        colour = colours[label]
        ax.plot(h["east_m"][i], h["north_m"][i], label=label, linewidth=1.3, color=colour)
        ax.plot(h["east_m"][0], h["north_m"][0], "o", color=colour, markersize=5)
        if "ref_north_m" in h and "ref_east_m" in h:
            active = np.unique(np.column_stack([h["ref_east_m"], h["ref_north_m"]]), axis=0)
            active = active[np.all(np.isfinite(active), axis=1)]
            if 0 < len(active) <= _MAX_MARKED_VERTICES:
                ax.plot(active[:, 0], active[:, 1], "x", color=colour, markersize=7,
                        label=f"{label}: active waypoints")
    if ref is None and not runs:
        _note(ax, "no position columns (north_m, east_m)")
        return _finished(fig, title)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, alpha=0.3)
    side = fig.add_subplot(grid[0, 1])
    _error_panels([side], {k: h for k, h in runs.items() if _has_position(h)}, ref, colours,
                  ("horizontal",), faults)
    return _finished(fig, title, faults=faults)


def altitude_figure(histories: Histories, *,
                    reference_points_m: ArrayLike | None = None,
                    title: str | None = None, faults: Faults = None) -> Figure:
    """Draw altitude against time with the reference altitude.

    The reference altitude is that of the nearest point of the reference polyline (dashed, in
    the run's colour: the altitude the altitude error is measured from; see
    :mod:`flightsim.results.flight_metrics`); the active waypoint's ``ref_alt_m``, when
    recorded, is dotted. A second panel shows the altitude error when a reference is given.
    The legend (runs by colour, references by line style) sits below the panels.

    Parameters
    ----------
    histories
        One history or ``{label: history}`` with ``t_s`` and ``alt_m``.
    reference_points_m
        Reference polyline N×3 (north_m, east_m, alt_m).
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time, marked on every panel.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    from matplotlib.lines import Line2D

    ref = _reference(reference_points_m)
    runs = {k: h for k, h in _labelled(histories).items() if "alt_m" in h}
    with_error = ref is not None and any(_has_position(h) for h in runs.values())
    fig, axes = _figure(2 if with_error else 1, 1, width=10.0, row_height=3.0)
    ax = axes[0, 0]
    if not runs:
        _note(ax, "no alt_m column")
        return _finished(fig, title)
    styles: dict[Any, str] = {}
    for label, h in runs.items():
        line = _trace(ax, h.t_s, h["alt_m"], label=label, linewidth=1.3)
        colour = line.get_color()
        if ref is not None and _has_position(h):
            pos = np.column_stack([h[c] for c in POSITION_COLUMNS])
            nearest = nearest_polyline_points(ref, pos)[:, 2]
            _trace(ax, h.t_s, nearest, **{**_REF, "color": colour})
            _trace(axes[1, 0], h.t_s, h["alt_m"] - nearest, color=colour)
            styles["--"] = "reference: nearest path point (run's colour)"
        if "ref_alt_m" in h:
            _trace(ax, h.t_s, h["ref_alt_m"], ":", color=colour, linewidth=1.0)
            styles[":"] = "active waypoint's altitude (run's colour)"
    for style, text in styles.items():  # one entry per line style, not one per run
        ax.add_line(Line2D([], [], color="0.3", linestyle=style, label=text))
    ax.set_ylabel(axis_label("alt_m"))
    if with_error:
        axes[1, 0].axhline(0.0, **_REF)
        axes[1, 0].set_ylabel("$e_h$ [m] (altitude error)")
    _finish_time_axes(axes, axes.size, faults)
    return _finished(fig, title, faults=faults)


# --- what the loop did ------------------------------------------------------------------------


def setpoint_cvs(history: HistoryLike) -> list[str]:
    """Return the CVs of a history: columns ``c`` with a setpoint column ``sp_<c>``."""
    return [n.removeprefix("sp_") for n in history.names
            if n.startswith("sp_") and n.removeprefix("sp_") in history]


def cvs_figure(history: HistoryLike, *, cvs: Sequence[str] | None = None,
               cv_limits: Mapping[str, tuple[float, float]] | None = None,
               title: str | None = None, faults: Faults = None) -> Figure:
    """Draw each CV against its setpoint, one panel per CV.

    Parameters
    ----------
    history
        Time history with ``<cv>`` and ``sp_<cv>`` columns.
    cvs
        CVs to draw (default: every column with a ``sp_`` twin); those absent are skipped.
    cv_limits
        Optional ``{cv: (low, high)}`` drawn as red dashed lines, in the CV's units (absolute,
        SI: radians are shown in degrees), e.g. the guidance's bank limit ±0.5 rad.
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time, marked on every panel.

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
        return _finished(fig, title)
    limits = cv_limits or {}
    for ax, cv in zip(axes.ravel(), names, strict=False):
        _signal(ax, history, cv, label="flown", color="tab:blue", linewidth=1.3)
        if f"sp_{cv}" in history:
            _trace(ax, history.t_s, _shown(history, f"sp_{cv}"), label="setpoint", **_REF)
        if cv in limits:
            scale = display_scale(cv)
            lo, hi = limits[cv]
            ax.axhline(lo * scale, label="limit", **_LIMIT)
            ax.axhline(hi * scale, **_LIMIT)
        ax.set_ylabel(axis_label(cv))
    _finish_time_axes(axes, len(names), faults)
    return _finished(fig, title, faults=faults)


def _limit_of(surface: str, limits: ActuatorLimits | None
              ) -> tuple[float, float, float] | None:
    """Return (min, max, rate_max_per_s) of ``surface`` (None: the F-16's), or None if none."""
    table = F16_LIMITS if limits is None else limits
    if surface not in table:
        return None
    j = table.names.index(surface)
    return (float(table.position_min[j]), float(table.position_max[j]),
            float(table.rate_max_per_s[j]))


def _detail_window(t: NDArray[np.float64], faults: Faults) -> tuple[float, float]:
    """Return the inputs figure's detail span: from 1 s before the first fault, or the end."""
    start = faults[0][0] - 1.0 if faults else float(t[-1]) - DETAIL_S
    start = min(max(start, float(t[0])), max(float(t[-1]) - DETAIL_S, float(t[0])))
    return start, start + DETAIL_S


def _input_panels(axes: Sequence[Axes], h: HistoryLike, s: str,
                  lim: tuple[float, float, float] | None, span: tuple[float, float]) -> None:
    """Draw one surface: the whole run (band where it chatters) and a full-resolution detail.

    The command ``u_`` is solid (with its shaded range where it chatters), the surface
    position ``pos_`` dashed (its mean only where it chatters): two styles that stay apart
    where the two coincide. The detail shows every sample, the command as the steps it is, on
    the range of the data (the limits are on the whole-run panel).
    """
    whole, detail = axes
    u, pos = f"u_{s}", f"pos_{s}"
    scale = display_scale(u)
    _signal(whole, h, u, label="command $u$ (solid)", color="tab:blue")
    if pos in h:
        _signal(whole, h, pos, label="surface position (dashed)", color="tab:orange",
                band=False, linestyle="--", linewidth=1.2)
    whole.axvspan(*span, color="0.85", alpha=0.5, linewidth=0, label="detail span")
    t = np.asarray(h.t_s, dtype=float)
    inside = (t >= span[0]) & (t <= span[1])
    detail.plot(t[inside], _shown(h, u)[inside], color="tab:blue", linewidth=1.2,
                drawstyle="steps-post")
    if pos in h:
        detail.plot(t[inside], _shown(h, pos)[inside], "--", color="tab:orange", linewidth=1.2)
    detail.set_xlim(*span)
    seen = [_shown(h, c)[inside] for c in (u, pos) if c in h]
    values = np.concatenate(seen) if seen else np.array([])
    values = values[np.isfinite(values)]
    for ax in axes:
        if lim is not None:
            ax.axhline(lim[0] * scale, label="position limits", **_LIMIT)
            ax.axhline(lim[1] * scale, **_LIMIT)
        ax.set_ylabel(axis_label(u))
    if values.size:  # a detail: the data's own range, not the limits'
        low, high = float(values.min()), float(values.max())
        pad = max(0.1 * (high - low), 1e-3 * max(1.0, abs(high)))
        detail.set_ylim(low - pad, high + pad)
    if lim is not None:
        unit = display_unit(u)
        unit = "" if unit == "-" else f" {unit}"
        whole.set_title(f"limits {lim[0] * scale:.3g} … {lim[1] * scale:.3g}{unit}, rate "
                        f"{lim[2] * scale:.3g}{unit}/s", fontsize="small", loc="left")
    detail.set_title(f"detail {span[0]:.1f}–{span[1]:.1f} s, every sample",
                     fontsize="small", loc="left")


def _increment_panel(ax: Axes, h: HistoryLike, s: str, lim: tuple[float, float, float] | None,
                     dt_s: float | Mapping[str, float] | None) -> None:
    """Draw the increment per controller step of one surface between ±rate·dT."""
    du = f"du_{s}"
    if du not in h:
        _note(ax, f"no {du} column")
        return
    _signal(ax, h, du, label=r"increment per step $\Delta u$", color="tab:green",
            linewidth=1.0, mean=False)
    dt = dt_s.get(s) if isinstance(dt_s, Mapping) else dt_s
    if lim is not None and dt is not None:
        step = lim[2] * dt * display_scale(du)
        ax.axhline(step, label="±rate·dT", **_LIMIT)
        ax.axhline(-step, **_LIMIT)
        unit = "" if display_unit(du) == "-" else f" {display_unit(du)}"
        ax.set_title(f"rate·dT = ±{step:.3g}{unit} (dT = {dt:g} s)",
                     fontsize="small", loc="left")
    ax.set_ylabel(axis_label(du))


def inputs_figure(history: HistoryLike, *, dt_s: float | Mapping[str, float] | None = None,
                  limits: ActuatorLimits | None = None,
                  title: str | None = None, faults: Faults = None) -> Figure:
    """Draw the inputs against their position limits and the increments against rate · dT.

    One row per surface with a ``u_<surface>`` column: left, the command (solid) and the
    surface position ``pos_<surface>`` (dashed, when recorded) over the whole run between the
    position limits, as bands where they oscillate faster than the panel resolves; middle, the
    same for :data:`DETAIL_S` seconds from 1 s before the first fault (or the run's end) at
    full resolution; right, the increment per controller step ``du_<surface>`` between
    ±rate·dT, when recorded.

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
    faults
        ``(t_s, label)`` per fault time, marked on every panel; the first places the detail.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    surfaces = [n.removeprefix("u_") for n in history.names if n.startswith("u_")]
    increments = any(f"du_{s}" in history for s in surfaces)
    cols = 3 if increments else 2
    fig = _canvas(16.0 if increments else 12.0, 2.3 * max(1, len(surfaces)) + 1.4)
    axes = fig.subplots(max(1, len(surfaces)), cols, squeeze=False,
                        gridspec_kw={"width_ratios": (2.2, 1.0, 1.6)[:cols]})
    if not surfaces:
        _note(axes[0, 0], "no input columns (u_<surface>)")
        return _finished(fig, title)
    span = _detail_window(np.asarray(history.t_s, dtype=float), faults)
    for row, s in enumerate(surfaces):
        lim = _limit_of(s, limits)
        _input_panels(list(axes[row, :2]), history, s, lim, span)
        if increments:
            _increment_panel(axes[row, 2], history, s, lim, dt_s)
    for col in range(cols):  # each column shares its time axis
        for ax in axes[:-1, col]:
            ax.sharex(axes[-1, col])
            ax.xaxis.set_tick_params(labelbottom=False)
    _finish_time_axes(axes, axes.size, faults)
    return _finished(fig, title, faults=faults)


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
               title: str | None = None, faults: Faults = None) -> Figure:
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
    faults
        ``(t_s, label)`` per fault time, marked on every panel.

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
        return _finished(fig, title)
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
        ax.axhline(-1.0, label="range −1 … 0", **_LIMIT)
        ax.axhline(0.0, **_LIMIT)
        ax.set_ylim(-1.15, 0.25)
        ax.set_ylabel(f"LOE $f$ of {s} [-]")
    _finish_time_axes(axes, len(surfaces), faults)
    return _finished(fig, title, faults=faults)


def filtered_inputs_figure(history: HistoryLike, *, title: str | None = None,
                           faults: Faults = None) -> Figure:
    """Draw the moving-average-filtered inputs the LOE ratio is taken from (thesis Fig. 5.20).

    One panel per estimated surface: ``ma_u_<surface>`` (the averaged command U) and
    ``ma_uf_<surface>`` (the averaged effective-input estimate Û_f), in the input's unit (as
    deviations, or absolute with ``loe_signal: absolute``; radians shown in degrees), with the
    fault times marked (given, or where ``loe_true_<surface>`` changes).

    Parameters
    ----------
    history
        Time history with the ``ma_u_`` / ``ma_uf_`` columns.
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time (default: read from the ``loe_true_`` columns).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    surfaces = [n.removeprefix("ma_u_") for n in history.names if n.startswith("ma_u_")]
    fig, axes = _surface_grid(len(surfaces))
    if not surfaces:
        _note(axes[0, 0], "no moving-average columns (ma_u_<surface>, ma_uf_<surface>)")
        return _finished(fig, title)
    marks = faults if faults is not None else fault_times_of(history)
    for ax, s in zip(axes.ravel(), surfaces, strict=False):
        _signal(ax, history, f"ma_u_{s}", color="k", linewidth=1.2, label="averaged $U$")
        if f"ma_uf_{s}" in history:
            _signal(ax, history, f"ma_uf_{s}", color="tab:orange", linewidth=1.2,
                    label=r"averaged $\hat{U}_f$")
        ax.set_ylabel(axis_label(f"u_{s}"))
    _finish_time_axes(axes, len(surfaces), marks)
    return _finished(fig, title, faults=marks)


def fault_times_of(history: HistoryLike) -> list[FaultMark]:
    """Return the fault marks a history shows: where a ``loe_true_<surface>`` column changes."""
    from flightsim.plots.style import fault_marks

    t = np.asarray(history.t_s, dtype=float)
    found = []
    for name in (n for n in history.names if n.startswith("loe_true_")):
        truth = np.asarray(history[name], dtype=float)
        found += [(float(t[k]), name.removeprefix("loe_true_"))
                  for k in np.flatnonzero(np.abs(np.diff(truth)) > 1e-9) + 1]
    return fault_marks(found)


# --- side by side -----------------------------------------------------------------------------


def overlay_figure(histories: Mapping[str, HistoryLike], signals: Sequence[str], *,
                   reference_points_m: ArrayLike | None = None,
                   title: str | None = None, faults: Faults = None) -> Figure:
    """Draw several runs' signals on shared panels (linear vs JSBSim, EMPC vs IMPC).

    One panel per signal, one line per run (a shaded band with its mean where the signal
    oscillates faster than the panel resolves). Besides history columns, ``signals`` may name
    ``path_error_m`` and ``altitude_error_m``, computed against ``reference_points_m``. A
    signal no run has is skipped; a run without it is left out of that panel.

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
    faults
        ``(t_s, label)`` per fault time, marked on every panel.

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
            return _shown(histories[label], name)
        return derived.get(label, {}).get(name)

    panels = [s for s in dict.fromkeys(signals)
              if any(series(label, s) is not None for label in histories)]
    cols = 2 if len(panels) > 1 else 1
    rows = max(1, math.ceil(len(panels) / cols))
    fig, axes = _figure(rows, cols)
    if not panels:
        _note(axes[0, 0], "none of the signals is in the histories")
        return _finished(fig, title)
    colours = _colours(list(histories))
    for ax, name in zip(axes.ravel(), panels, strict=False):
        for label, h in histories.items():
            y = series(label, name)
            if y is not None:
                draw_signal(ax, h.t_s, y, label=label, color=colours[label], thin=thin)
        ax.set_ylabel(axis_label(name))
    _finish_time_axes(axes, len(panels), faults)
    return _finished(fig, title, faults=faults)


# --- written to files -------------------------------------------------------------------------


def plot_path_3d(histories: Histories, path: Path, *, dpi: float = DPI,
                 **options: Any) -> Path:
    """Write :func:`path_3d_figure` (same keyword arguments) to ``path``; return ``path``."""
    return save_figure(path_3d_figure(histories, **options), path, dpi=dpi)


def plot_ground_track(histories: Histories, path: Path, *, dpi: float = DPI,
                      **options: Any) -> Path:
    """Write :func:`ground_track_figure` (same keyword arguments) to ``path``; return it."""
    return save_figure(ground_track_figure(histories, **options), path, dpi=dpi)


def plot_altitude(histories: Histories, path: Path, *, dpi: float = DPI,
                  **options: Any) -> Path:
    """Write :func:`altitude_figure` (same keyword arguments) to ``path``; return ``path``."""
    return save_figure(altitude_figure(histories, **options), path, dpi=dpi)


def plot_cvs(history: HistoryLike, path: Path, *, dpi: float = DPI, **options: Any) -> Path:
    """Write :func:`cvs_figure` (same keyword arguments) to ``path``; return ``path``."""
    return save_figure(cvs_figure(history, **options), path, dpi=dpi)


def plot_inputs(history: HistoryLike, path: Path, *, dpi: float = DPI,
                **options: Any) -> Path:
    """Write :func:`inputs_figure` (same keyword arguments) to ``path``; return ``path``."""
    return save_figure(inputs_figure(history, **options), path, dpi=dpi)


def plot_loe(history: HistoryLike, path: Path, *, dpi: float = DPI, **options: Any) -> Path:
    """Write :func:`loe_figure` (same keyword arguments) to ``path``; return ``path``."""
    return save_figure(loe_figure(history, **options), path, dpi=dpi)


def plot_filtered_inputs(history: HistoryLike, path: Path, *, dpi: float = DPI,
                         **options: Any) -> Path:
    """Write :func:`filtered_inputs_figure` (same keyword arguments) to ``path``; return it."""
    return save_figure(filtered_inputs_figure(history, **options), path, dpi=dpi)


def plot_overlay(histories: Mapping[str, HistoryLike], signals: Sequence[str], path: Path, *,
                 dpi: float = DPI, **options: Any) -> Path:
    """Write :func:`overlay_figure` (same keyword arguments) to ``path``; return ``path``."""
    return save_figure(overlay_figure(histories, signals, **options), path, dpi=dpi)
