"""A one-pass grid layout for the time-series figures: margins measured once, then fixed.

matplotlib's constrained layout measured 45 % of the time of the main job's figures (the
inputs figure: 1.45 s, 0.80 s without it): ``savefig`` draws a figure that has a layout
engine twice (once with rendering off, for the layout), and the engine measures every panel's
decorations twice more. :func:`arrange` measures them once — each panel's tick labels, axis
labels and title (``Axes.get_tightbbox(for_layout_only=True)``, what constrained layout
measures), the figure's title and its legend below the panels — then places the panels of the
figure's grid so that nothing overlaps and fixes their positions: the figure has no layout
engine and ``savefig`` draws it once.

Panels are placed on their :class:`~matplotlib.gridspec.GridSpec` (width and height ratios
kept): each grid column is given the widest left and right decorations of the panels starting
and ending in it, each grid row the tallest top and bottom ones, plus :data:`PAD_IN`. The
panels are first put where :data:`GUESS_IN` margins would put them, so that the measurement
is taken at nearly their final size (a panel's tick count depends on its length).
:func:`overlaps` tests the result (the tests run it on every figure).
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backend_bases import RendererBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox

__all__ = ["GUESS_IN", "PAD_IN", "arrange", "is_arranged", "overlaps"]

#: Space between decorations and between them and the figure's edge, inches.
PAD_IN = 0.08
#: First guess of a panel's (left, right, top, bottom) decorations, inches.
GUESS_IN = (0.75, 0.1, 0.3, 0.45)

#: The figures :func:`arrange` placed (their positions hold at the resolution measured at).
_ARRANGED: weakref.WeakSet[Figure] = weakref.WeakSet()


@dataclass
class _Grid:
    """Per grid column and row: the decorations' extents, figure fractions."""

    left: np.ndarray
    right: np.ndarray
    top: np.ndarray
    bottom: np.ndarray


def arrange(fig: Figure) -> None:
    """Place the panels of ``fig`` on their grid without overlaps; fix the positions.

    Every visible panel must come from one grid (``fig.subplots`` or ``add_gridspec``; 2-D
    or 3-D, a 3-D one measured by its tight box too); a figure with panels of several grids
    or of none (``add_axes``) or of another projection is given constrained layout instead;
    otherwise the figure's layout engine is removed. Measured at the figure's ``dpi``: create
    it at the resolution it will be written at (a figure written at another one is arranged
    again by :func:`flightsim.plots.save.save_figure`).
    """
    panels = [ax for ax in fig.axes if ax.get_visible()]
    specs = [ax.get_subplotspec() for ax in panels]
    grids = {id(spec.get_gridspec()) for spec in specs if spec is not None}
    if (not panels or len(grids) != 1 or None in specs
            or any(ax.name not in ("rectilinear", "3d") for ax in panels)):
        fig.set_layout_engine("constrained")
        return
    fig.set_layout_engine("none")
    width, height = fig.get_size_inches()
    cols, rows = _shape(panels)
    left, right, top, bottom = GUESS_IN
    guess = _Grid(np.full(cols, left / width), np.full(cols, right / width),
                  np.full(rows, top / height), np.full(rows, bottom / height))
    _place(fig, panels, guess, 0.5 / height, 0.5 / height)
    renderer = _renderer(fig)
    _place(fig, panels, _measure(panels, renderer), *_edges(fig, renderer))
    _ARRANGED.add(fig)


def is_arranged(fig: Figure) -> bool:
    """Whether :func:`arrange` placed ``fig``'s panels (at its current ``dpi``).

    Text is measured in pixels at the figure's resolution: a figure written at another one
    is arranged again at it (:func:`flightsim.plots.save.save_figure` does), which also lets
    the drawing reuse the text measurements matplotlib caches per resolution.
    """
    return fig in _ARRANGED


def _renderer(fig: Figure) -> RendererBase:
    """Return the figure's Agg renderer (giving it an Agg canvas if it has another)."""
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    return canvas.get_renderer()


def _shape(panels: Sequence[Axes]) -> tuple[int, int]:
    """Return the panels' grid's (columns, rows)."""
    spec = panels[0].get_subplotspec()
    assert spec is not None
    rows, cols = spec.get_gridspec().get_geometry()
    return cols, rows


def _cells(ax: Axes) -> tuple[int, int, int, int]:
    """Return the panel's first and last grid column and first and last grid row."""
    spec = ax.get_subplotspec()
    assert spec is not None
    return (spec.colspan.start, spec.colspan.stop - 1, spec.rowspan.start,
            spec.rowspan.stop - 1)


def _title(fig: Figure) -> Text | None:
    """Return the figure's title (``suptitle``) if it shows one."""
    title = getattr(fig, "_suptitle", None)  # matplotlib keeps the Text private
    return title if title is not None and title.get_visible() and title.get_text() else None


def _measure(panels: Sequence[Axes], renderer: RendererBase) -> _Grid:
    """Return each grid column's and row's largest decorations, figure fractions."""
    cols, rows = _shape(panels)
    grid = _Grid(np.zeros(cols), np.zeros(cols), np.zeros(rows), np.zeros(rows))
    for ax in panels:
        box = ax.get_position()
        tight = _decorations(ax, renderer).transformed(ax.figure.transFigure.inverted())
        c0, c1, r0, r1 = _cells(ax)
        grid.left[c0] = max(grid.left[c0], box.x0 - tight.x0)
        grid.right[c1] = max(grid.right[c1], tight.x1 - box.x1)
        grid.top[r0] = max(grid.top[r0], tight.y1 - box.y1)
        grid.bottom[r1] = max(grid.bottom[r1], box.y0 - tight.y0)
    return grid


def _decorations(ax: Axes, renderer: RendererBase) -> Bbox:
    """Return the box of a panel with its tick labels, axis labels and titles, pixels.

    What ``Axes.get_tightbbox(for_layout_only=True)`` returns for these figures' panels, for
    a third of its cost: the x axis of a panel whose time axis is unlabelled (all but the
    lowest of a column) is not measured (``get_tightbbox`` measures it and, for each, the
    tick labels of every panel sharing it), nor are the spines and the artists, which stay
    inside the panel. A 3-D panel is measured whole.
    """
    if ax.name != "rectilinear":
        tight = ax.get_tightbbox(renderer, for_layout_only=True)
        return tight if tight is not None else ax.bbox
    boxes: list[Bbox | None] = [ax.bbox]
    if ax.yaxis.get_visible():
        boxes.append(ax.yaxis.get_tightbbox(renderer, for_layout_only=True))
    params = ax.xaxis.get_tick_params(which="major")
    if ax.xaxis.get_visible() and (params.get("labelbottom", True) or params.get("labeltop")
                                   or ax.xaxis.label.get_text()):
        boxes.append(ax.xaxis.get_tightbbox(renderer, for_layout_only=True))
    titles = (ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None))
    boxes += [t.get_window_extent(renderer) for t in titles if t is not None and t.get_text()]
    return Bbox.union([b for b in boxes if b is not None and b.width > 0 and b.height > 0])


def _edges(fig: Figure, renderer: RendererBase) -> tuple[float, float]:
    """Return the figure fractions its title takes at the top and its legend at the bottom."""
    top = bottom = 0.0
    to_figure = fig.transFigure.inverted()
    title = _title(fig)
    if title is not None:
        top = 1.0 - title.get_window_extent(renderer).transformed(to_figure).y0
    for legend in fig.legends:
        box = legend.get_window_extent(renderer).transformed(to_figure)
        bottom = max(bottom, box.y1)
    return top, bottom


def _place(fig: Figure, panels: Sequence[Axes], grid: _Grid, top: float, bottom: float) -> None:
    """Set every panel's position from the grid's decorations and the figure's edges."""
    spec0 = panels[0].get_subplotspec()
    assert spec0 is not None
    gs = spec0.get_gridspec()
    width, height = fig.get_size_inches()
    pad_x, pad_y = PAD_IN / width, PAD_IN / height
    x0, x1 = _spans(grid.left + pad_x, grid.right + pad_x, np.asarray(gs.get_width_ratios()
                    or np.ones(grid.left.size), dtype=float), pad_x, 1.0 - pad_x)
    # rows run top to bottom: lay them out on a flipped axis
    y0, y1 = _spans(grid.top + pad_y, grid.bottom + pad_y, np.asarray(gs.get_height_ratios()
                    or np.ones(grid.top.size), dtype=float), top + pad_y, 1.0 - bottom - pad_y)
    for ax in panels:
        c0, c1, r0, r1 = _cells(ax)
        ax.set_position(Bbox.from_extents(x0[c0], 1.0 - y1[r1], x1[c1], 1.0 - y0[r0]))


def _spans(before: np.ndarray, after: np.ndarray, ratios: np.ndarray, start: float,
           stop: float) -> tuple[np.ndarray, np.ndarray]:
    """Return the panels' starts and ends along one axis: decorations first, the rest shared."""
    free = max(stop - start - float(before.sum() + after.sum()), 0.05 * (stop - start))
    sizes = free * ratios / ratios.sum()
    starts, ends = np.empty_like(sizes), np.empty_like(sizes)
    at = start
    for i, size in enumerate(sizes):
        starts[i] = at + before[i]
        ends[i] = starts[i] + size
        at = ends[i] + after[i]
    return starts, ends


def overlaps(fig: Figure) -> list[str]:
    """Return what overlaps in the drawn ``fig``: decorations over panels, the title, the legend.

    Each visible panel's decorations (its ``for_layout_only`` tight box) must stay inside the
    figure and clear of every other panel, of the figure's title and of its legends. Empty:
    nothing overlaps. Call after the figure has been drawn (``fig.canvas.draw()``).
    """
    renderer = _renderer(fig)
    found: list[str] = []
    panels = [ax for ax in fig.axes if ax.get_visible()]
    figure_box = fig.bbox.padded(1.0)
    others: list[tuple[str, Bbox]] = []
    title = _title(fig)
    if title is not None:
        others.append(("the title", title.get_window_extent(renderer)))
    others += [(f"legend {i}", lg.get_window_extent(renderer)) for i, lg in enumerate(fig.legends)]
    for i, ax in enumerate(panels):
        tight = ax.get_tightbbox(renderer, for_layout_only=True)
        if tight is None:
            continue
        if not _inside(tight, figure_box):
            found.append(f"panel {i} ({ax.get_ylabel()!r}) reaches outside the figure")
        for name, box in others + [(f"panel {j}", other.bbox) for j, other in enumerate(panels)
                                   if j != i]:
            if _overlap(tight, box):
                found.append(f"panel {i} ({ax.get_ylabel()!r}) overlaps {name}")
    return found


def _inside(box: Bbox, outer: Bbox) -> bool:
    return bool(box.x0 >= outer.x0 and box.y0 >= outer.y0 and box.x1 <= outer.x1
                and box.y1 <= outer.y1)


def _overlap(a: Bbox, b: Bbox) -> bool:
    """Whether two boxes share an area (touching edges do not count)."""
    return bool(min(a.x1, b.x1) - max(a.x0, b.x0) > 0.5 and min(a.y1, b.y1) - max(a.y0, b.y0)
                > 0.5)
