"""Iterations per QP along a flight, Hildreth against PQP (thesis Fig. B.1).

One row per run and loop, Hildreth on the left and PQP on the right as in the thesis; each panel
shows the sweeps every recorded QP took against its time, for each way of starting the solver
(:data:`flightsim.tools.qpiterations.STARTS`), on a log scale (the counts span 1 … 50,000). QPs
that reached the iteration cap are ringed. Steps that solved no QP (their unconstrained optimum
met the constraints: 0 iterations) have no point. Drawn with matplotlib's object API on an Agg
canvas, like the other figures.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.plots.save import save_figure
from flightsim.tools.qpiterations import MAX_ITER, SOLVERS, STARTS, IterationTrace

__all__ = ["iterations_figure", "plot_iterations"]

_STYLE = {"cold": ("C0", "o"), "warm": ("C1", "s"), "thesis-stop": ("C2", "^")}


def iterations_figure(traces: Sequence[IterationTrace], title: str = "") -> Figure:
    """Return the Fig. B.1 figure of ``traces`` (from ``iteration_traces``); nothing is written."""
    keys = list(dict.fromkeys((t.run, t.loop) for t in traces))
    fig = Figure(figsize=(12, 3.4 * max(1, len(keys)) + 0.6))
    FigureCanvasAgg(fig)
    axes = fig.subplots(max(1, len(keys)), len(SOLVERS), squeeze=False, sharex=True)
    for row, key in enumerate(keys):
        for col, solver in enumerate(SOLVERS):
            ax = axes[row][col]
            for start in STARTS:
                found = [t for t in traces if (t.run, t.loop) == key and t.solver == solver
                         and t.start == start]
                if not found or found[0].t_s.size == 0:
                    continue
                t = found[0]
                colour, marker = _STYLE[start]
                r = t.row()
                ax.plot(t.t_s, t.iterations, color=colour, marker=marker, ms=3, lw=0.6,
                        label=f"{start}: median {r['median']:.0f}, max {r['max']}, "
                              f"{r['cap_hits']} at cap")
                if t.capped.any():
                    ax.plot(t.t_s[t.capped], t.iterations[t.capped], ls="none", marker="o",
                            ms=9, mfc="none", mec="red")
            ax.axhline(MAX_ITER, color="red", lw=0.6, ls=":")
            ax.set_yscale("log")
            ax.set_ylim(0.8, MAX_ITER * 2.0)
            name = "Hildreth (HQP)" if solver == "hildreth" else "PQP"
            ax.set_title(f"{key[0]} {key[1]}: {name}", fontsize=10)
            ax.set_ylabel("iterations per QP")
            ax.grid(True, which="major", alpha=0.3)
            ax.legend(fontsize=7, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def plot_iterations(traces: Sequence[IterationTrace], path: Path, title: str = "") -> Path:
    """Write :func:`iterations_figure` to ``path`` (PNG, PDF or SVG by suffix); return it."""
    return save_figure(iterations_figure(traces, title), path)
