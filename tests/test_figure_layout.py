"""The one-pass figure layout: no decoration overlaps a panel, the title or the legend."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from test_figures import CASES
from test_flight_plots import synthetic_flight

from flightsim.plots import figure, save_figure
from flightsim.plots import flight as fp
from flightsim.plots.layout import arrange, is_arranged, overlaps
from flightsim.plots.style import figure_legend


def drawn(fig: Figure) -> Figure:
    fig.canvas.draw()
    return fig


@pytest.mark.parametrize("kind", list(CASES))
def test_every_kind_is_laid_out_without_overlaps(kind):
    history, options, _ = CASES[kind]
    fig = figure(kind, history(), title=f"{kind}: a title", **options)
    assert fig.get_layout_engine() is None and is_arranged(fig)
    assert overlaps(drawn(fig)) == []


def test_the_overlay_with_long_tick_labels_is_laid_out_without_overlaps():
    h = synthetic_flight()
    big = type(h)(t_s=h.t_s, names=h.names, data=h.data * 1e5)  # 7-digit tick labels
    fig = fp.overlay_figure({"a": h, "b": big}, ["airspeed_mps", "theta_rad", "phi_rad",
                                                  "beta_rad"], title="t")
    assert overlaps(drawn(fig)) == []


def _crowded() -> Figure:
    """Four panels with long labels at the matplotlib default positions (no layout)."""
    fig = Figure(figsize=(6.0, 4.0))
    FigureCanvasAgg(fig)
    for ax in fig.subplots(2, 2).ravel():
        ax.plot(np.arange(5.0), 1e6 * np.arange(5.0), label="a line")
        ax.set_ylabel("a long y label [unit]")
        ax.set_xlabel("time [s]")
        ax.set_title("a title over the panel")
    figure_legend(fig)
    fig.suptitle("the figure's title")
    return fig


def test_overlaps_finds_what_the_default_positions_overlap():
    found = overlaps(drawn(_crowded()))
    assert any("overlaps panel" in f for f in found)
    assert any("legend" in f or "title" in f for f in found)


def test_arrange_clears_them_and_keeps_the_grid_order():
    fig = _crowded()
    arrange(fig)
    assert is_arranged(fig) and overlaps(drawn(fig)) == []
    (a, b), (c, d) = [[ax.get_position() for ax in row] for row in
                      np.array(fig.axes).reshape(2, 2)]
    assert a.x1 < b.x0 and c.x1 < d.x0 and c.y1 < a.y0 and d.y1 < b.y0
    assert np.isclose(a.width, b.width) and np.isclose(a.height, c.height)


def test_width_ratios_are_kept():
    fig = Figure(figsize=(9.0, 3.0))
    FigureCanvasAgg(fig)
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": (2.0, 1.0)})
    arrange(fig)
    assert left.get_position().width == pytest.approx(2.0 * right.get_position().width)


def test_a_figure_of_free_axes_gets_constrained_layout():
    fig = Figure(figsize=(4.0, 3.0))
    fig.add_axes((0.1, 0.1, 0.8, 0.8))
    arrange(fig)
    assert fig.get_layout_engine() is not None and not is_arranged(fig)


def test_written_at_another_resolution_it_is_arranged_at_that_one(tmp_path):
    fig = fp.cvs_figure(synthetic_flight(), title="x")
    assert fig.dpi == 150 and is_arranged(fig)
    save_figure(fig, tmp_path / "low.png", dpi=60)
    assert fig.dpi == 60 and is_arranged(fig)
    assert overlaps(drawn(fig)) == []


def _positions(fig: Figure) -> list[Any]:
    return [tuple(np.round(ax.get_position().bounds, 6)) for ax in fig.axes]


def test_rearranging_at_the_same_resolution_changes_nothing():
    fig = fp.inputs_figure(synthetic_flight(), dt_s=0.01, title="x")
    before = _positions(fig)
    arrange(fig)
    assert _positions(fig) == before
