"""One figure per run: CVs against setpoints, inputs against their limits, a few states.

With a heading loop the heading is drawn against its reference too; for MPC loops the input
panels also show the unconstrained optimum (``unc_<input>``, the "would-be" input) when it
leaves the position limits.

:func:`run_figure` returns the figure (a :class:`matplotlib.figure.Figure`, nothing written); it
takes plain data: the history, the tracked CV names and the input limits. :func:`plot_run`
writes it as a PNG. Drawn with matplotlib's object API on an Agg canvas (no pyplot, no global
backend switch, no display needed) and written atomically like every other output.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.plots.labels import axis_label, display_scale, display_unit
from flightsim.plots.layout import arrange
from flightsim.plots.save import DPI, save_figure
from flightsim.plots.style import FaultMark, draw_signal, figure_legend, mark_faults
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import F16_LIMITS, ActuatorLimits

__all__ = ["EXTRA_STATES", "MAX_EXTRA_STATES", "HasCVs", "plot_run", "run_figure"]

#: States shown under the CVs and inputs when the plant has them (and they are not CVs).
EXTRA_STATES = ("alt_m", "airspeed_mps", "alpha_rad", "q_radps", "phi_rad", "beta_rad")
MAX_EXTRA_STATES = 4


class HasCVs(Protocol):
    """Anything naming its CVs (a :class:`flightsim.sim.controller.Controller`)."""

    @property
    def cvs(self) -> Sequence[str]:
        """The CVs, in order."""
        ...


def _shown(h: TimeHistory, column: str) -> np.ndarray:
    return np.asarray(h[column], dtype=float) * display_scale(column)


def _cv_panel(ax: Axes, h: TimeHistory, cv: str) -> None:
    draw_signal(ax, h.t_s, _shown(h, cv), label="flown", color="tab:blue")
    ax.plot(h.t_s, _shown(h, f"sp_{cv}"), "--", label="setpoint", color="k", linewidth=1)
    ax.set_ylabel(axis_label(cv))


def _input_panel(ax: Axes, h: TimeHistory, surface: str, limits: ActuatorLimits) -> None:
    j = limits.names.index(surface)
    u = f"u_{surface}"
    scale = display_scale(u)
    lo, hi = float(limits.position_min[j]) * scale, float(limits.position_max[j]) * scale
    unc = f"unc_{surface}"
    outside = h.t_s.size and unc in h and (h[unc].max() * scale > hi
                                           or h[unc].min() * scale < lo)
    if outside:
        ax.plot(h.t_s, _shown(h, unc), ":", color="0.5", linewidth=0.8,
                label="unconstrained optimum (dotted)")
        ax.set_ylim(lo - 0.25 * (hi - lo), hi + 0.25 * (hi - lo))
    draw_signal(ax, h.t_s, _shown(h, u), label="command $u$ (solid)", color="tab:blue")
    if f"pos_{surface}" in h:
        draw_signal(ax, h.t_s, _shown(h, f"pos_{surface}"), label="surface position (dashed)",
                    color="tab:orange", linestyle="--", band=False, linewidth=1.0)
    ax.axhline(lo, color="r", linestyle="--", linewidth=0.8, label="position limits")
    ax.axhline(hi, color="r", linestyle="--", linewidth=0.8)
    ax.set_ylabel(axis_label(u))
    unit = "" if display_unit(u) == "-" else f" {display_unit(u)}"
    ax.set_title(f"limits {lo:.3g} … {hi:.3g}{unit}, rate "
                 f"{limits.rate_max_per_s[j] * scale:.3g}{unit}/s", fontsize="small", loc="left")


def _limit_set(history: TimeHistory, limits: ActuatorLimits | None) -> ActuatorLimits:
    """Return ``limits``, or (None) the F-16's of the history's inputs that have one."""
    if limits is not None:
        return limits
    return F16_LIMITS.select([n.removeprefix("u_") for n in history.names
                              if n.startswith("u_") and n.removeprefix("u_") in F16_LIMITS])


def run_figure(history: TimeHistory, cvs: Sequence[str],
               limits: ActuatorLimits | None = None, *,
               title: str | None = None, faults: Sequence[FaultMark] | None = None) -> Figure:
    """Draw one run: CVs against setpoints, inputs against their limits, a few states.

    Panels, two per row: each CV in ``cvs`` against ``sp_<cv>`` (and ``psi_rad`` against
    ``sp_psi_rad`` when the history has the heading loop's setpoint), each limited input
    ``u_<surface>`` (with ``pos_<surface>`` and the unconstrained optimum ``unc_<surface>``
    when recorded), then up to :data:`MAX_EXTRA_STATES` of :data:`EXTRA_STATES`.

    Parameters
    ----------
    history
        The run's time history (CSV columns); needs ``<cv>`` and ``sp_<cv>`` for every CV and
        ``u_<surface>`` for every surface of ``limits``.
    cvs
        The tracked CV names (the controller's ``cvs``), in panel order.
    limits
        Actuator limits drawn on the input panels (their surfaces, in their order), or None
        for the F-16's (:data:`flightsim.sim.limits.F16_LIMITS`) of the history's
        ``u_<surface>`` columns.
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time, marked on every panel.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`); its one
        legend sits below the panels.
    """
    limit_set = _limit_set(history, limits)
    tracked = list(dict.fromkeys([*cvs, *(["psi_rad"] if "sp_psi_rad" in history else [])]))
    extra = [s for s in EXTRA_STATES if s in history and s not in tracked]
    extra = extra[:MAX_EXTRA_STATES]
    panels = len(tracked) + len(limit_set.names) + len(extra)
    cols = 2
    rows = max(1, (panels + cols - 1) // cols)
    fig = Figure(figsize=(12, 2.4 * rows + 1.2), dpi=DPI)  # arranged at the resolution written at
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    i = 0
    for cv in tracked:
        _cv_panel(axes[i], history, cv)
        i += 1
    for surface in limit_set.names:
        _input_panel(axes[i], history, surface, limit_set)
        i += 1
    for name in extra:
        draw_signal(axes[i], history.t_s, _shown(history, name), color="tab:green")
        axes[i].set_ylabel(axis_label(name))
        i += 1
    for ax in axes[i:]:
        ax.set_visible(False)
    mark_faults(axes[:i], faults)
    for ax in axes[:i]:
        ax.grid(True, alpha=0.3)
    for k in range(i):  # the lowest panel of each column gets the time axis
        if k + cols >= i:
            axes[k].set_xlabel("time [s]")
            axes[k].xaxis.set_tick_params(labelbottom=True)
    figure_legend(fig, faults=bool(faults))
    if title is not None:
        fig.suptitle(title)
    arrange(fig)
    return fig


def plot_run(history: TimeHistory, controller: HasCVs | Sequence[str],
             limits: ActuatorLimits | None, path: Path, *,
             title: str, faults: Sequence[FaultMark] | None = None, dpi: float = DPI) -> None:
    """Write :func:`run_figure` of one run to the PNG ``path``.

    Parameters
    ----------
    history
        The run's time history (CSV columns).
    controller
        The run's controller (anything with ``cvs``: its CVs are plotted against their
        setpoints), or the CV names themselves.
    limits
        Actuator limits drawn on the input panels (see :func:`run_figure`).
    path
        File to write (PNG, PDF or SVG by its suffix).
    title
        Figure title.
    faults
        ``(t_s, label)`` per fault time, marked on every panel.
    dpi
        Resolution, dots per inch.
    """
    if isinstance(controller, str):
        cvs: Sequence[str] = [controller]
    elif isinstance(controller, Sequence):
        cvs = controller
    else:
        cvs = controller.cvs
    save_figure(run_figure(history, cvs, limits, title=title, faults=faults), path, dpi=dpi)
