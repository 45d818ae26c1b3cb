"""One PNG per run: CVs against setpoints, inputs against their limits, a few states.

With a heading loop the heading is drawn against its reference too; for MPC loops the input
panels also show the unconstrained optimum (``unc_<input>``, the "would-be" input) when it
leaves the position limits.

Drawn with matplotlib's object API on an Agg canvas (no pyplot, no global backend switch, no
display needed) and written atomically like every other output.
"""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.results.files import atomic_write_bytes
from flightsim.sim.controller import Controller
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import LimitSet

#: States shown under the CVs and inputs when the plant has them (and they are not CVs).
EXTRA_STATES = ("alt_m", "airspeed_mps", "alpha_rad", "q_radps", "phi_rad", "beta_rad")
MAX_EXTRA_STATES = 4


def _label(name: str, unit: str) -> str:
    return f"{name} [{unit}]"


def _cv_panel(ax: Axes, h: TimeHistory, cv: str, unit: str) -> None:
    ax.plot(h.t_s, h[cv], label=cv)
    ax.plot(h.t_s, h[f"sp_{cv}"], "--", label="setpoint", color="k", linewidth=1)
    ax.set_ylabel(_label(cv, unit))
    ax.legend(loc="best", fontsize="small")


def _input_panel(ax: Axes, h: TimeHistory, surface: str, unit: str, limits: LimitSet) -> None:
    j = limits.names.index(surface)
    unc = f"unc_{surface}"
    outside = h.t_s.size and unc in h and (h[unc].max() > limits.max[j]
                                           or h[unc].min() < limits.min[j])
    if outside:
        ax.plot(h.t_s, h[unc], "--", color="0.6", linewidth=0.8, label="unconstrained optimum")
        ax.set_ylim(limits.min[j] - 0.25 * (limits.max[j] - limits.min[j]),
                    limits.max[j] + 0.25 * (limits.max[j] - limits.min[j]))
    ax.plot(h.t_s, h[f"u_{surface}"], label=f"u_{surface} (applied)")
    if f"pos_{surface}" in h:
        ax.plot(h.t_s, h[f"pos_{surface}"], ":", label="surface position", linewidth=1)
    for value in (limits.min[j], limits.max[j]):
        ax.axhline(value, color="r", linestyle="--", linewidth=0.8)
    ax.set_ylabel(_label(f"u_{surface}", unit))
    ax.legend(loc="best", fontsize="small", title=f"limits {limits.min[j]:g} .. "
              f"{limits.max[j]:g}, rate {limits.rate_max_per_s[j]:g}/s",
              title_fontsize="x-small")


def plot_run(history: TimeHistory, controller: Controller, limits: LimitSet, path: Path, *,
             title: str) -> None:
    """Write a PNG of one run.

    Parameters
    ----------
    history
        The run's time history (CSV columns).
    controller
        The run's controller (its CVs are plotted against their setpoints).
    limits
        Actuator limits drawn on the input panels.
    path
        PNG file to write.
    title
        Figure title.
    """
    units = history.units
    tracked = [*controller.cvs, *(["psi_rad"] if "sp_psi_rad" in history else [])]
    extra = [s for s in EXTRA_STATES if s in history and s not in tracked]
    extra = extra[:MAX_EXTRA_STATES]
    panels = len(tracked) + len(limits.names) + len(extra)
    cols = 2
    rows = max(1, (panels + cols - 1) // cols)
    fig = Figure(figsize=(12, 2.4 * rows + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    i = 0
    for cv in tracked:
        _cv_panel(axes[i], history, cv, units[cv])
        i += 1
    for surface in limits.names:
        _input_panel(axes[i], history, surface, units[f"u_{surface}"], limits)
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
    fig.suptitle(title)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    atomic_write_bytes(path, buf.getvalue())
