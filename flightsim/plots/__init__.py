"""Figures of runs as matplotlib Figures, and writing them to files.

:func:`figure` draws one figure of one run by kind and returns a
:class:`matplotlib.figure.Figure` (nothing is written: for notebooks and the Python API);
:func:`save_figure` writes a figure as PNG, PDF or SVG, atomically. The figure functions behind
the kinds live in :mod:`flightsim.plots.flight` (``*_figure``), :mod:`flightsim.plots.run`
(:func:`~flightsim.plots.run.run_figure`) and :mod:`flightsim.plots.poles`
(:func:`~flightsim.plots.poles.poles_figure`); each has a ``plot_*`` twin that writes the PNG the
command line writes.

The plotting modules take plain data (a :class:`flightsim.sim.history.TimeHistory`, limits,
names); they import neither the scenario package nor the controllers. matplotlib is imported
when a figure is first drawn, not with this package.

Kinds of :func:`figure` and the columns each needs (besides ``t_s``):

``"run"`` (alias ``"overview"``)
    :func:`~flightsim.plots.run.run_figure`: each CV against its setpoint, each input against
    its limits, a few states. Needs ``<cv>`` and ``sp_<cv>`` for each CV (option ``cvs``;
    default: every column with an ``sp_`` twin) and, with ``ActuatorLimits`` given as ``limits``,
    ``u_<surface>`` for each of its surfaces; without options, at least one CV pair or input.
    The history must be a :class:`~flightsim.sim.history.TimeHistory` (units from its names).
``"cvs"``
    :func:`~flightsim.plots.flight.cvs_figure`: needs ``<cv>`` for each CV given as ``cvs``, or
    at least one ``<cv>``/``sp_<cv>`` pair.
``"inputs"``
    :func:`~flightsim.plots.flight.inputs_figure`: needs at least one ``u_<surface>``
    (``pos_<surface>``, ``du_<surface>`` are drawn when present).
``"loe"``
    :func:`~flightsim.plots.flight.loe_figure`: needs at least one ``loe_true_<surface>``
    (``loe_est_<surface>``, ``loe_held_<surface>`` drawn when present).
``"filtered-inputs"``
    :func:`~flightsim.plots.flight.filtered_inputs_figure`: needs at least one
    ``ma_u_<surface>`` (``ma_uf_<surface>`` drawn when present).
``"path"``
    :func:`~flightsim.plots.flight.path_3d_figure` of the one run: needs ``north_m``,
    ``east_m``, ``alt_m``.
``"ground-track"``
    :func:`~flightsim.plots.flight.ground_track_figure`: needs ``north_m``, ``east_m``.
``"altitude"``
    :func:`~flightsim.plots.flight.altitude_figure`: needs ``alt_m`` (and, for the altitude
    error panel with ``reference_points_m``, ``north_m`` and ``east_m``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from flightsim.plots.save import DPI, FORMATS, save_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from flightsim.results.flight_metrics import HistoryLike

__all__ = ["DPI", "FORMATS", "KINDS", "figure", "required_columns", "save_figure"]

#: Kinds :func:`figure` draws, and the one-line description of each.
KINDS: Mapping[str, str] = {
    "run": "CVs against setpoints, inputs against limits, a few states",
    "overview": "alias of run",
    "cvs": "each CV against its setpoint",
    "inputs": "inputs against position limits, increments against rate · dT",
    "loe": "estimated loss of effectiveness against the truth",
    "filtered-inputs": "moving-average-filtered inputs of the LOE estimate",
    "path": "3-D flight path",
    "ground-track": "ground track, north against east",
    "altitude": "altitude (and altitude error) against time",
}

_POSITION = ("north_m", "east_m", "alt_m")


def _with_prefix(history: HistoryLike, prefix: str) -> list[str]:
    return [n for n in history.names if n.startswith(prefix)]


def _cv_pairs(history: HistoryLike) -> list[str]:
    return [n.removeprefix("sp_") for n in _with_prefix(history, "sp_")
            if n.removeprefix("sp_") in history]


def required_columns(kind: str, history: HistoryLike, **options: Any) -> list[str]:
    """Return the columns ``kind`` needs that ``history`` lacks (empty: it can be drawn).

    Where a kind needs "at least one" column of a family, the missing entry is the pattern
    (e.g. ``"u_<surface>"``).

    Parameters
    ----------
    kind
        One of :data:`KINDS`.
    history
        The run's time history.
    **options
        The options :func:`figure` would pass (``cvs`` and ``limits`` change what is needed).

    Returns
    -------
    list of str
        Missing column names or patterns, in a stable order.

    Raises
    ------
    ValueError
        For an unknown ``kind``.
    """
    kind = _kind(kind)
    if kind in ("path", "ground-track", "altitude"):
        need = {"path": _POSITION, "ground-track": _POSITION[:2], "altitude": ("alt_m",)}[kind]
        return [c for c in need if c not in history]
    if kind == "cvs":
        cvs = options.get("cvs")
        if cvs is not None:
            return [c for c in cvs if c not in history]
        return [] if _cv_pairs(history) else ["<cv> with sp_<cv>"]
    if kind == "run":
        return _run_missing(history, options.get("cvs"), options.get("limits"))
    prefix = {"inputs": "u_", "loe": "loe_true_", "filtered-inputs": "ma_u_"}[kind]
    return [] if _with_prefix(history, prefix) else [f"{prefix}<surface>"]


def _run_missing(history: HistoryLike, cvs: Sequence[str] | None, limits: Any) -> list[str]:
    from flightsim.sim.limits import ActuatorLimits

    missing: list[str] = []
    if cvs is not None:
        missing += [c for cv in cvs for c in (cv, f"sp_{cv}") if c not in history]
    if isinstance(limits, ActuatorLimits):
        missing += [f"u_{s}" for s in limits.names if f"u_{s}" not in history]
    if cvs is None and not isinstance(limits, ActuatorLimits) and not _cv_pairs(history) \
            and not _with_prefix(history, "u_"):
        missing.append("<cv> with sp_<cv>, or u_<surface>")
    return missing


def _kind(kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"unknown figure kind {kind!r}; kinds: {', '.join(KINDS)}")
    return "run" if kind == "overview" else kind


def figure(kind: str, history: HistoryLike, **options: Any) -> Figure:
    """Draw one figure of one run and return it (nothing is written).

    Parameters
    ----------
    kind
        What to draw: one of :data:`KINDS` (the module docstring lists each kind's columns).
    history
        The run's time history (a :class:`flightsim.sim.history.TimeHistory`; ``"run"`` needs
        one, the other kinds anything with ``t_s``, ``names``, ``[]`` and ``in``).
    **options
        Keyword arguments of the kind's figure function, e.g. ``title``; ``cvs`` and ``limits``
        for ``"run"`` (default: the history's CVs with setpoints, the F-16's limits);
        ``cvs``, ``cv_limits`` for ``"cvs"``; ``dt_s``, ``limits`` for ``"inputs"``; ``band``
        for ``"loe"``; ``reference_points_m`` for ``"path"``, ``"ground-track"`` and
        ``"altitude"``; ``faults`` for every kind, ``[(t_s, label), ...]`` marked on the time
        axes (default: where the history's ``loe_true_<surface>`` columns change).

    Returns
    -------
    matplotlib.figure.Figure
        The figure; write it with :func:`save_figure`.

    Raises
    ------
    ValueError
        For an unknown ``kind`` (the message lists the kinds), or when ``history`` lacks the
        columns the kind needs (the message names them).
    """
    name = _kind(kind)
    missing = required_columns(name, history, **options)
    if missing:
        raise ValueError(f"figure kind {kind!r} needs columns the history lacks: "
                         f"{', '.join(missing)}")
    if "faults" not in options:  # the fault times the history shows (its LOE truth)
        from flightsim.plots.flight import fault_times_of

        options["faults"] = fault_times_of(history)
    return _drawers()[name](history, **options)


def _drawers() -> dict[str, Callable[..., Figure]]:
    from flightsim.plots import flight as fp
    from flightsim.plots.run import run_figure

    def run(history: Any, *, cvs: Sequence[str] | None = None, limits: Any = None,
            title: str | None = None, faults: Any = None) -> Figure:
        tracked = _cv_pairs(history) if cvs is None else list(cvs)
        return run_figure(history, tracked, limits, title=title, faults=faults)

    return {
        "run": run,
        "cvs": fp.cvs_figure,
        "inputs": fp.inputs_figure,
        "loe": fp.loe_figure,
        "filtered-inputs": fp.filtered_inputs_figure,
        "path": fp.path_3d_figure,
        "ground-track": fp.ground_track_figure,
        "altitude": fp.altitude_figure,
    }
