"""One PNG per run: CVs against setpoints, inputs against their limits, a few states.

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

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.plots.save import save_figure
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


def _label(name: str, unit: str) -> str:
    return f"{name} [{unit}]"


def _cv_panel(ax: Axes, h: TimeHistory, cv: str, unit: str) -> None:
    ax.plot(h.t_s, h[cv], label=cv)
    ax.plot(h.t_s, h[f"sp_{cv}"], "--", label="setpoint", color="k", linewidth=1)
    ax.set_ylabel(_label(cv, unit))
    ax.legend(loc="best", fontsize="small")


def _input_panel(ax: Axes, h: TimeHistory, surface: str, unit: str,
                 limits: ActuatorLimits) -> None:
    j = limits.names.index(surface)
    lo, hi = float(limits.position_min[j]), float(limits.position_max[j])
    unc = f"unc_{surface}"
    outside = h.t_s.size and unc in h and (h[unc].max() > hi or h[unc].min() < lo)
    if outside:
        ax.plot(h.t_s, h[unc], "--", color="0.6", linewidth=0.8, label="unconstrained optimum")
        ax.set_ylim(lo - 0.25 * (hi - lo), hi + 0.25 * (hi - lo))
    ax.plot(h.t_s, h[f"u_{surface}"], label=f"u_{surface} (applied)")
    if f"pos_{surface}" in h:
        ax.plot(h.t_s, h[f"pos_{surface}"], ":", label="surface position", linewidth=1)
    for value in (lo, hi):
        ax.axhline(value, color="r", linestyle="--", linewidth=0.8)
    ax.set_ylabel(_label(f"u_{surface}", unit))
    ax.legend(loc="best", fontsize="small", title=f"limits {lo:g} .. "
              f"{hi:g}, rate {limits.rate_max_per_s[j]:g}/s",
              title_fontsize="x-small")


def _limit_set(history: TimeHistory, limits: ActuatorLimits | None) -> ActuatorLimits:
    """Return ``limits``, or (None) the F-16's of the history's inputs that have one."""
    if limits is not None:
        return limits
    return F16_LIMITS.select([n.removeprefix("u_") for n in history.names
                              if n.startswith("u_") and n.removeprefix("u_") in F16_LIMITS])


def run_figure(history: TimeHistory, cvs: Sequence[str],
               limits: ActuatorLimits | None = None, *,
               title: str | None = None) -> Figure:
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

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    limit_set = _limit_set(history, limits)
    units = history.units
    tracked = list(dict.fromkeys([*cvs, *(["psi_rad"] if "sp_psi_rad" in history else [])]))
    extra = [s for s in EXTRA_STATES if s in history and s not in tracked]
    extra = extra[:MAX_EXTRA_STATES]
    panels = len(tracked) + len(limit_set.names) + len(extra)
    cols = 2
    rows = max(1, (panels + cols - 1) // cols)
    fig = Figure(figsize=(12, 2.4 * rows + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    i = 0
    for cv in tracked:
        _cv_panel(axes[i], history, cv, units[cv])
        i += 1
    for surface in limit_set.names:
        _input_panel(axes[i], history, surface, units[f"u_{surface}"], limit_set)
        i += 1
    for name in extra:
        axes[i].plot(history.t_s, history[name])
        axes[i].set_ylabel(_label(name, units[name]))
        i += 1
    for ax in axes[i:]:
        ax.set_visible(False)
    for ax in axes[:i]:
        ax.grid(True, alpha=0.3)
    for k in range(i):  # the lowest panel of each column gets the time axis
        if k + cols >= i:
            axes[k].set_xlabel("time [s]")
            axes[k].xaxis.set_tick_params(labelbottom=True)
    if title is not None:
        fig.suptitle(title)
    return fig


def plot_run(history: TimeHistory, controller: HasCVs | Sequence[str],
             limits: ActuatorLimits | None, path: Path, *,
             title: str) -> None:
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
        PNG file to write.
    title
        Figure title.
    """
    if isinstance(controller, str):
        cvs: Sequence[str] = [controller]
    elif isinstance(controller, Sequence):
        cvs = controller
    else:
        cvs = controller.cvs
    save_figure(run_figure(history, cvs, limits, title=title), path)
