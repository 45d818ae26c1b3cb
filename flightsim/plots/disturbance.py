"""Disturbances against their estimates: w and ŵ of each target (thesis Fig. 5.6).

One panel per disturbance target of a run (``dist_input_<input>``, ``dist_rate_<state>``) or
estimate (``dhat_…``, a loop's Kalman filter with disturbance states): the injected value (grey;
its noise drawn as a band where it chatters) and its mean over the flight from its start, the
estimate (blue). A state-rate disturbance is shown in the state's display unit per second
(``p_radps``: deg/s²).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.plots.labels import label_of
from flightsim.plots.save import DPI, save_figure
from flightsim.plots.style import FaultMark, draw_signal, figure_legend, mark_faults
from flightsim.sim.history import TimeHistory

__all__ = ["disturbance_figure", "disturbance_targets", "plot_disturbances"]

_KINDS = ("input", "rate", "output")


def disturbance_targets(h: TimeHistory) -> list[str]:
    """Return the targets (``rate_p_radps``, ``input_rudder``) with a dist_ or dhat_ column."""
    found = [n.split("_", 1)[1] for n in h.names if n.startswith(("dist_", "dhat_"))]
    return [t for t in dict.fromkeys(found) if t.split("_", 1)[0] in _KINDS]


def _label(target: str) -> tuple[str, str, float]:
    """Return (symbol, unit, scale) of a target's axis."""
    kind, name = target.split("_", 1)
    if kind == "input":
        lab = label_of(f"u_{name}")
        return f"{lab.symbol} disturbance", lab.unit, lab.scale
    lab = label_of(name)
    if kind == "rate":
        unit = lab.unit[:-2] + "/s²" if lab.unit.endswith("/s") else f"{lab.unit}/s"
        return f"{lab.symbol} rate disturbance", unit, lab.scale
    return f"{lab.symbol} output disturbance", lab.unit, lab.scale


def disturbance_figure(h: TimeHistory, *, title: str | None = None,
                       faults: list[FaultMark] | None = None) -> Figure:
    """Return the figure of every disturbance target of ``h``; nothing is written."""
    targets = disturbance_targets(h)
    fig = Figure(figsize=(11.0, 2.6 * max(1, len(targets)) + 0.9))
    FigureCanvasAgg(fig)
    axes = fig.subplots(max(1, len(targets)), 1, squeeze=False, sharex=True)[:, 0]
    t = h.t_s
    for ax, target in zip(axes, targets, strict=False):
        sym, unit, scale = _label(target)
        injected, estimate = f"dist_{target}", f"dhat_{target}"
        if injected in h:
            w = np.asarray(h[injected], dtype=float) * scale
            draw_signal(ax, t, w, label="injected $w$", color="0.55", mean=False,
                        linewidth=0.6)
            acting = np.flatnonzero(w != 0.0)
            if acting.size:
                mean = float(np.mean(w[acting[0]:]))
                ax.axhline(mean, color="k", linestyle="--", linewidth=0.9,
                           label="mean of $w$ while it acts")
        if estimate in h:
            ax.plot(t, np.asarray(h[estimate], dtype=float) * scale, color="tab:blue",
                    linewidth=1.2, label=r"estimate $\hat{w}$")
        ax.set_ylabel(f"{sym} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    mark_faults(axes, faults)
    if title:
        fig.suptitle(title, fontsize=11)
    figure_legend(fig, faults=bool(faults), ncols=2)
    return fig


def plot_disturbances(h: TimeHistory, path: Path, *, dpi: float = DPI,
                      **kwargs: Any) -> Path:
    """Write :func:`disturbance_figure` to ``path`` (format by suffix); return it."""
    return save_figure(disturbance_figure(h, **kwargs), path, dpi=dpi)
