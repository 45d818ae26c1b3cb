"""Envelope figures of a campaign table: where each controller still completes the mission.

Per pair of axes (x, y) and per controller, one figure with three heat maps over the (x, y)
grid — the share of successful runs (completed and within the campaign's path and altitude
bounds), the median path error RMS and the median f̂ settling time — each cell labelled with
its number of runs (``n``), since a cell pools every case that shares its x and y (the other
axes, the plants). A comparison figure draws each controller's success share against x.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.campaign.spec import Campaign

#: The heat maps of an envelope figure: column, title, how cells are pooled, colour map.
#: The path RMS and the settling are pooled over the completed runs only (a diverged run's
#: metrics cover a shorter flight); ``n=k/m`` in a cell counts the runs with a value of its m.
PANELS = (("success", "success share", "mean", "RdYlGn"),
          ("path_error_m.rms", "path error RMS, m (median, completed runs)", "median",
           "viridis_r"),
          ("fault_settling_s", "f̂ settling, s (median, completed and settled)", "median",
           "viridis_r"))


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


#: An axis with more distinct numbers than ``BIN_ABOVE`` (random draws, not a grid) is pooled
#: into ``BINS`` equal bins, labelled by their centres.
BIN_ABOVE, BINS = 12, 10


def binned(column: Any) -> Any:
    """Return an axis column as cell labels: its values, or bin centres for many numbers."""
    import pandas as pd

    numeric = pd.to_numeric(column, errors="coerce")
    if numeric.notna().all() and column.nunique() > BIN_ABOVE:
        edges = np.linspace(numeric.min(), numeric.max(), BINS + 1)
        centres = [float(f"{c:.3g}") for c in 0.5 * (edges[:-1] + edges[1:])]
        return pd.cut(numeric, edges, labels=centres, include_lowest=True).astype(float)
    return column


def _grid(table: Any, x: str, y: str, column: str, how: str) -> tuple[Any, Any]:
    """Return the pooled value and the count of non-missing entries per (y, x) cell."""
    import pandas as pd

    values = pd.to_numeric(table[column], errors="coerce") if column in table else \
        pd.Series(np.nan, index=table.index)
    if column != "success" and column != "case":
        values = values.where(table["status"] == "completed")
    frame = pd.DataFrame({"x": binned(table[x]), "y": binned(table[y]),
                          "v": values.astype(float)})
    grouped = frame.groupby(["y", "x"], sort=True)["v"]
    pooled = grouped.agg(how).unstack("x")
    counts = grouped.count().unstack("x")
    return pooled, counts


def envelope_figure(table: Any, x: str, y: str, controller: str, title: str) -> Any:
    """Return the figure of one controller's envelope over axes ``x`` and ``y``."""
    from matplotlib import patheffects
    from matplotlib.figure import Figure

    halo = [patheffects.withStroke(linewidth=2, foreground="white")]  # legible on any colour
    rows = table[table["controller"] == controller]
    fig = Figure(figsize=(5.2 * len(PANELS), 4.2), layout="constrained")
    axes = fig.subplots(1, len(PANELS))
    for ax, (column, label, how, cmap) in zip(axes, PANELS, strict=True):
        pooled, counts = _grid(rows, x, y, column, how)
        data = pooled.to_numpy(dtype=float)
        masked = np.ma.masked_invalid(data)
        vmin, vmax = (0.0, 1.0) if column == "success" else (None, None)
        image = ax.imshow(masked, origin="lower", aspect="auto", cmap=cmap, vmin=vmin,
                          vmax=vmax)
        fig.colorbar(image, ax=ax, shrink=0.85)
        ax.set_xticks(range(len(pooled.columns)), [_tick(v) for v in pooled.columns],
                      rotation=45 if len(pooled.columns) > 6 else 0)
        ax.set_yticks(range(len(pooled.index)), [_tick(v) for v in pooled.index])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(label, fontsize=10)
        total = _grid(rows, x, y, "case", "size")[0].reindex_like(pooled).to_numpy()
        for (i, j), value in np.ndenumerate(data):
            shown = "—" if not np.isfinite(value) else (f"{value:.2f}" if column == "success"
                                                         else f"{value:.0f}" if value >= 10
                                                         else f"{value:.1f}")
            n = int(counts.to_numpy()[i, j]) if np.isfinite(counts.to_numpy()[i, j]) else 0
            all_n = int(total[i, j]) if np.isfinite(total[i, j]) else 0
            note = f"n={n}" if n == all_n else f"n={n}/{all_n}"
            ax.text(j, i, f"{shown}\n{note}", ha="center", va="center", fontsize=7,
                    color="black", path_effects=halo)
    fig.suptitle(f"{title}: {controller}")
    return fig


def comparison_figure(table: Any, x: str, title: str) -> Any:
    """Return the figure of every controller's success share against axis ``x``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.subplots()
    cells = binned(table[x])
    labels = sorted(cells.unique(), key=_order)
    for k, controller in enumerate(table["controller"].unique()):
        mine = table["controller"] == controller
        success = table.loc[mine, "success"].astype(float)
        share = success.groupby(cells[mine]).mean().reindex(labels)
        n = success.groupby(cells[mine]).size().reindex(labels)
        line = ax.plot(range(len(labels)), share.to_numpy(dtype=float), marker="o",
                       label=controller)[0]
        for i, (value, count) in enumerate(zip(share, n, strict=True)):
            if np.isfinite(value):  # one count per controller, stacked above the point
                ax.annotate(f"n={int(count)}", (i, value), textcoords="offset points",
                            xytext=(0, 6 + 9 * k), fontsize=6, ha="center",
                            color=line.get_color())
    ax.set_xticks(range(len(labels)), [_tick(v) for v in labels])
    ax.set_ylim(-0.05, 1.2)
    ax.set_xlabel(x)
    ax.set_ylabel("success share of the runs")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(f"{title}: controllers compared")
    return fig


def _tick(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float | np.floating) else str(value)


def _order(value: Any) -> tuple[int, Any]:
    return (0, value) if isinstance(value, int | float | np.number) else (1, str(value))


def draw_envelopes(table: Any, campaign: Campaign, folder: Path) -> list[Path]:
    """Draw every envelope and the comparison figure of a campaign; return the files."""
    from flightsim.plots.save import save_figure

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for x, y in campaign.plots:
        for controller in table["controller"].unique():
            fig = envelope_figure(table, x, y, str(controller), campaign.name)
            path = folder / f"envelope-{controller}-{_slug(x)}-vs-{_slug(y)}.png"
            save_figure(fig, path)
            written.append(path)
    if campaign.axes:
        x = campaign.plots[0][0] if campaign.plots else campaign.axes[0].key
        path = folder / f"comparison-{_slug(x)}.png"
        save_figure(comparison_figure(table, x, campaign.name), path)
        written.append(path)
    return written
