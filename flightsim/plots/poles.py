"""z-plane pole plots of open against closed loop (thesis Figs. 2.3, 2.4, 5.9, 5.14, 5.22).

One panel per MPC loop (controller × loop model × sampling time): a zoom on the poles near
z = 1, on equal axes (at dT = 0.01 s most poles sit within a few hundredths of it), with the
whole unit circle as an inset. Open-loop poles are black crosses, closed-loop poles hollow blue
circles. The panel's title gives the spectral radius with the digits that tell it from 1
(1.000018, 1.0000000042) and the verdict; a marginal or unstable loop's reason is printed in the
panel (:func:`flightsim.tools.stability.classify`). One legend for the figure, below it.
Drawn with matplotlib's object API on an Agg canvas. :func:`poles_figure` returns the figure;
:func:`plot_poles` writes it atomically (PNG, PDF or SVG by the file's suffix).
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flightsim.plots.save import save_figure
from flightsim.tools.stability import LoopStability, Pole, loop_label, radius_text

ZOOM_RADIUS = 0.3
"""Poles within this distance of z = 1 define the zoomed panel."""
MIN_HALF_WIDTH = 0.005
"""Smallest half-width of the zoomed panel."""
DPI = 150
"""Resolution of the written pole plots, dots per inch."""
COLUMNS = 3
"""Panels per row."""

__all__ = ["COLUMNS", "DPI", "MIN_HALF_WIDTH", "ZOOM_RADIUS", "plot_poles", "poles_figure"]

_THETA = np.linspace(0.0, 2.0 * np.pi, 721)
_VERDICT_COLOUR = {"stable": "tab:green", "marginal": "tab:orange", "unstable": "tab:red"}


def _xy(poles: Sequence[Pole]) -> tuple[np.ndarray, np.ndarray]:
    return np.array([p.z.real for p in poles]), np.array([p.z.imag for p in poles])


def _zoom_box(r: LoopStability) -> tuple[float, float, float] | None:
    """Return (centre x, centre y, half-width) of a square around the poles near z = 1."""
    z = np.array([p.z for p in (*r.open_loop, *r.closed_loop)])
    near = z[np.abs(z - 1.0) <= ZOOM_RADIUS]
    if near.size == 0:
        return None
    cx = float(np.mean([near.real.min(), near.real.max(), 1.0]))
    half = max(float(np.max(np.abs(near.real - cx))), float(np.max(np.abs(near.imag))),
               abs(1.0 - cx), MIN_HALF_WIDTH)
    return cx, 0.0, 1.15 * half


def _draw_poles(ax: Axes, r: LoopStability, *, marker_size: float) -> None:
    ax.plot(np.cos(_THETA), np.sin(_THETA), color="0.55", lw=0.8, label="unit circle")
    ax.axhline(0.0, color="0.85", lw=0.6)
    x, y = _xy(r.open_loop)
    ax.plot(x, y, "x", color="k", ms=marker_size, mew=1.6, label="open-loop pole")
    x, y = _xy(r.closed_loop)
    ax.plot(x, y, "o", mfc="none", mec="tab:blue", ms=marker_size, mew=1.4,
            label="closed-loop pole")


def _panel(ax: Axes, r: LoopStability) -> None:
    """Draw one loop: the zoom near z = 1 (equal axes) and the whole circle as an inset."""
    _draw_poles(ax, r, marker_size=9)
    box = _zoom_box(r)
    if box is None:
        ax.set_xlim(-1.15, 1.15)
        ax.set_ylim(-1.15, 1.15)
    else:
        cx, cy, half = box
        ax.set_xlim(cx - half, cx + half)
        ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("Re z")
    ax.set_ylabel("Im z")
    ax.grid(True, lw=0.3)
    verdict = r.verdict
    ax.set_title(f"{r.controller}: {loop_label(r)}, dT = {r.dT_s:g} s\n{r.horizon}; max|z| = "
                 f"{radius_text(r.spectral_radius)}, {verdict}", fontsize="small",
                 color=_VERDICT_COLOUR.get(verdict, "k"))
    if r.findings:
        text = "\n".join(textwrap.fill(reason, 60) for reason in r.reasons[:2])
        ax.text(0.02, 0.02, text, transform=ax.transAxes, fontsize=6.5, va="bottom",
                ha="left", bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"})
    inset = ax.inset_axes((0.66, 0.66, 0.33, 0.33))
    _draw_poles(inset, r, marker_size=4)
    inset.set_xlim(-1.1, 1.1)
    inset.set_ylim(-1.1, 1.1)
    inset.set_aspect("equal", adjustable="box")
    inset.set_xticks([])
    inset.set_yticks([])
    inset.set_facecolor("white")


def poles_figure(results: Sequence[LoopStability], title: str = "") -> Figure:
    """Draw the pole plot of ``results``: one panel per loop.

    Parameters
    ----------
    results : sequence of LoopStability
        From :func:`flightsim.tools.stability.scenario_stability`.
    title : str
        Figure title (none when empty), e.g. the scenario's name.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (nothing is written; see :func:`flightsim.plots.save_figure`).
    """
    n = max(1, len(results))
    cols = min(COLUMNS, n)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(5.0 * cols, 5.0 * rows + 0.9), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, r in zip(axes, results, strict=False):
        _panel(ax, r)
    for ax in axes[len(results):]:
        ax.set_visible(False)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=3, frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def plot_poles(results: Sequence[LoopStability], path: Path, title: str = "", *,
               dpi: float = DPI) -> Path:
    """Write :func:`poles_figure` of ``results`` to ``path``; return the path.

    Parameters
    ----------
    results : sequence of LoopStability
        From :func:`flightsim.tools.stability.scenario_stability`.
    path : Path
        Output file: PNG, PDF or SVG by its suffix (missing folders are created).
    title : str
        Figure title.
    dpi : float
        Resolution of a PNG, dots per inch.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        For a suffix other than .png, .pdf, .svg (nothing is written).
    """
    return save_figure(poles_figure(results, title), path, dpi=dpi)
