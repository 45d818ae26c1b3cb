"""z-plane pole plots of open against closed loop (thesis Figs. 2.3, 2.4, 5.9, 5.14, 5.22).

One row per loop model and sampling time: on the left the whole unit circle, on the right a zoom
on the poles near z = 1 (at dT = 0.01 s most poles sit within a few hundredths of it). Open-loop
poles are black crosses, each controller's closed-loop poles hollow circles of its own colour.
Drawn like :mod:`flightsim.plots.run`: matplotlib's object API on an Agg canvas.
:func:`poles_figure` returns the figure; :func:`plot_poles` writes it atomically (PNG at
:data:`DPI`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import rcParams
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.plots.save import save_figure
from flightsim.tools.stability import LoopStability, Pole, loop_label

ZOOM_RADIUS = 0.3
"""Poles within this distance of z = 1 define the zoomed panel."""
MIN_HALF_WIDTH = 0.005
"""Smallest half-width of the zoomed panel."""
DPI = 110
"""Resolution of the written pole plots, dots per inch."""

__all__ = ["DPI", "MIN_HALF_WIDTH", "ZOOM_RADIUS", "plot_poles", "poles_figure"]


def _xy(poles: Sequence[Pole]) -> tuple[np.ndarray, np.ndarray]:
    return np.array([p.z.real for p in poles]), np.array([p.z.imag for p in poles])


def _zoom_box(groups: Sequence[LoopStability]) -> tuple[float, float, float, float] | None:
    z = np.array([p.z for g in groups for p in (*g.open_loop, *g.closed_loop)])
    near = z[np.abs(z - 1.0) <= ZOOM_RADIUS]
    if near.size == 0:
        return None
    cx, cy = float(np.mean([near.real.min(), near.real.max()])), 0.0
    half = max(float(np.ptp(near.real)) / 2, float(np.max(np.abs(near.imag))), MIN_HALF_WIDTH)
    half *= 1.15
    return cx - half, cx + half, cy - half, cy + half


def poles_figure(results: Sequence[LoopStability], title: str = "") -> Figure:
    """Draw the pole plot of ``results``: one row per loop model and sampling time.

    Parameters
    ----------
    results : sequence of LoopStability
        From :func:`flightsim.tools.stability.scenario_stability`.
    title : str
        Figure title (none when empty).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    keys = list(dict.fromkeys((r.loop, r.model, r.dT_s) for r in results))
    fig = Figure(figsize=(12, 5.6 * len(keys)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(keys), 2, squeeze=False)
    theta = np.linspace(0.0, 2.0 * np.pi, 721)
    colours = rcParams["axes.prop_cycle"].by_key()["color"]
    for row, key in enumerate(keys):
        groups = [r for r in results if (r.loop, r.model, r.dT_s) == key]
        box = _zoom_box(groups)
        for col, ax in enumerate(axes[row]):
            ax.plot(np.cos(theta), np.sin(theta), color="0.6", lw=0.8, label="unit circle")
            ax.axhline(0.0, color="0.85", lw=0.6)
            ax.axvline(0.0, color="0.85", lw=0.6)
            x, y = _xy(groups[0].open_loop)
            ax.plot(x, y, "x", color="k", ms=9, mew=1.8, label="open loop")
            for i, g in enumerate(groups):
                x, y = _xy(g.closed_loop)
                ax.plot(x, y, "o", mfc="none", mec=colours[i % len(colours)], ms=8 + 2 * i,
                        mew=1.5, label=f"{g.controller}: {g.horizon} (max|z| "
                                       f"{g.spectral_radius:.4f})")
            ax.set_xlabel("Re z")
            ax.set_ylabel("Im z")
            ax.set_aspect("equal")
            ax.grid(True, lw=0.3)
            if col == 0:
                ax.set_xlim(-1.15, 1.15)
                ax.set_ylim(-1.15, 1.15)
                ax.set_title(f"{loop_label(groups[0])}, dT = {key[2]:g} s")
            elif box is not None:
                ax.set_xlim(box[0], box[1])
                ax.set_ylim(box[2], box[3])
                ax.set_title(f"zoom near z = 1 (poles within {ZOOM_RADIUS} of it)")
            else:
                ax.set_visible(False)
        axes[row][0].legend(loc="lower left", fontsize=8, framealpha=0.9)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_poles(results: Sequence[LoopStability], path: Path, title: str = "") -> Path:
    """Write :func:`poles_figure` of ``results`` to ``path`` (PNG, :data:`DPI`); return the path.

    Parameters
    ----------
    results : sequence of LoopStability
        From :func:`flightsim.tools.stability.scenario_stability`.
    path : Path
        Output file (missing folders are created).
    title : str
        Figure title.

    Returns
    -------
    Path
        ``path``.
    """
    return save_figure(poles_figure(results, title), path, dpi=DPI)
