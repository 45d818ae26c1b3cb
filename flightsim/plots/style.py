"""Drawing helpers shared by the figures: signals, fault marks, one legend per figure.

A signal of a 195 s run sampled at 120 Hz has ~23,000 samples and a panel ~800 pixels: a line
through every sample of a signal that oscillates at 10 Hz (the aileron of the helix job) paints
a solid band in which two lines cannot be told apart. :func:`draw_signal` therefore draws a
signal whose spread within a pixel-sized time bucket is a visible share of its range as what it
is, a band (the minimum and maximum of each bucket) with its bucket mean as a line; a smooth
signal stays one line (thinned keeping its peaks). Two signals that chatter together (a
command and the surface position following it) are told apart by drawing one as its band and
solid mean, the other as its dashed mean only.

:func:`mark_faults` draws a vertical line at each fault time with a small label;
:func:`figure_legend` collects every labelled artist of a figure into one legend below the
panels, outside the data.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import blended_transform_factory
from numpy.typing import ArrayLike, NDArray

__all__ = ["BAND_FILL", "BUCKETS", "CHATTER_SHARE", "FAULT_STYLE", "FaultMark",
           "chatters", "draw_signal", "envelope", "fault_marks", "figure_legend", "mark_faults"]

#: Time buckets of a band across a panel: ~0.8 s each over the 195 s helix job, longer than
#: the ~0.7 s period of its lateral inputs' oscillation, so the mean line is its mean, not itself.
BUCKETS = 250
#: A signal whose median spread within a bucket exceeds this share of its range is a band.
CHATTER_SHARE = 0.04
#: Style of the fault-time lines.
FAULT_STYLE: dict[str, Any] = {"color": "tab:red", "linestyle": "-.", "linewidth": 0.9,
                               "alpha": 0.85}

#: Legend entry of a band (once per figure, whatever the panel).
BAND_FILL = ("shaded: min–max within each time bucket of a signal oscillating faster than "
             "the panel resolves (its line: the bucket mean)")

#: One fault mark: its time, s, and its label (``"fault: elevator, aileron"``).
FaultMark = tuple[float, str]


def envelope(t: ArrayLike, y: ArrayLike, buckets: int = BUCKETS
             ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                        NDArray[np.float64]]:
    """Return the bucket mid-times, minima, maxima and means of ``y(t)``.

    Parameters
    ----------
    t, y
        Samples (NaNs are ignored within a bucket).
    buckets
        Number of equal-count buckets (fewer when there are fewer than 2 samples a bucket).

    Returns
    -------
    tuple of numpy.ndarray
        ``(t_mid, low, high, mean)``, one entry per bucket.
    """
    tt, yy = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    size = max(2, math.ceil(yy.size / buckets))
    whole = yy.size // size * size
    if whole == 0:
        return tt, yy, yy, yy
    shape = (-1, size)
    block = yy[:whole].reshape(shape)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a diverged run's tail is all NaN
        low, high = np.nanmin(block, axis=1), np.nanmax(block, axis=1)
        mean = np.nanmean(block, axis=1)
    return tt[:whole].reshape(shape).mean(axis=1), low, high, mean


def chatters(t: ArrayLike, y: ArrayLike, buckets: int = BUCKETS) -> bool:
    """Whether ``y`` oscillates faster than a panel of ``buckets`` columns resolves."""
    yy = np.asarray(y, dtype=float)
    if yy.size <= 2 * buckets:
        return False
    _, low, high, _ = envelope(t, yy, buckets)
    finite = np.isfinite(low) & np.isfinite(high)
    if not finite.any():
        return False
    span = float(np.max(high[finite]) - np.min(low[finite]))
    return span > 0.0 and float(np.median(high[finite] - low[finite])) > CHATTER_SHARE * span


def draw_signal(ax: Axes, t: ArrayLike, y: ArrayLike, *, label: str | None = None,
                color: str | None = None, band: bool = True, mean: bool = True,
                linestyle: str = "-", linewidth: float = 1.2,
                thin: Any = None) -> Any:
    """Draw one signal: a line, or where it chatters its band and/or its mean; return the artist.

    Parameters
    ----------
    ax
        The panel.
    t, y
        Time, s, and the values (already in the units the axis shows).
    label
        Legend label (on the line, or on the band when the mean is not drawn).
    color
        Colour (default: the panel's next).
    band
        Where it chatters, shade its range (the minimum and maximum of each time bucket).
    mean
        Where it chatters, draw the mean of each bucket as the line.
    linestyle, linewidth
        Style of the line (the signal, or the band's mean).
    thin
        ``thin(t, y) -> (t, y)`` for a smooth signal (default: every sample).

    Returns
    -------
    matplotlib.artist.Artist
        The line (or the band) carrying ``label``.
    """
    if not chatters(t, y):
        tt, yy = thin(t, y) if thin is not None else (np.asarray(t), np.asarray(y))
        (line,) = ax.plot(tt, yy, linestyle, color=color, linewidth=linewidth, label=label)
        return line
    mid, low, high, average = envelope(t, y)
    artist: Any = None
    if mean:
        (artist,) = ax.plot(mid, average, linestyle, color=color, linewidth=linewidth,
                            label=label)
        color = artist.get_color()
    if band:
        shade = ax.fill_between(mid, low, high, color=color, alpha=0.3 if mean else 0.55,
                                linewidth=0, label=label if artist is None else None)
        artist = artist if artist is not None else shade
        ax.fill_between([], [], [], color="0.5", alpha=0.4, label=BAND_FILL)  # legend note
    return artist


def fault_marks(faults: Iterable[tuple[float, str]]) -> list[FaultMark]:
    """Return one mark per fault time: ``(t_s, "fault: <surfaces>")``, in time order.

    Parameters
    ----------
    faults
        ``(t_s, surface)`` per fault (several at one time share a mark).
    """
    by_time: dict[float, list[str]] = {}
    for t_s, surface in faults:
        by_time.setdefault(float(t_s), []).append(surface)
    return [(t, "fault: " + ", ".join(dict.fromkeys(s))) for t, s in sorted(by_time.items())]


def mark_faults(axes: Iterable[Axes], marks: Sequence[FaultMark] | None,
                *, text: bool = True) -> None:
    """Draw a vertical line at each fault time on each panel, labelled at its top."""
    for ax in axes:
        for t_s, label in marks or ():
            ax.axvline(t_s, **FAULT_STYLE)
            if text:
                ax.text(t_s, 0.98, f" {label}", transform=blended_transform_factory(
                    ax.transData, ax.transAxes), ha="left", va="top", fontsize=7,
                    color=FAULT_STYLE["color"], clip_on=True)


def figure_legend(fig: Figure, *, faults: bool = False, ncols: int | None = None) -> None:
    """Put one legend of every labelled artist of ``fig`` below its panels, outside the data.

    Labels repeated over panels appear once (so a band's note, :data:`BAND_FILL`, once). With
    ``faults`` a fault-line entry is added.
    """
    handles: dict[str, Any] = {}
    for ax in fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    if faults:
        handles.setdefault("fault time", Line2D([], [], **FAULT_STYLE))
    if BAND_FILL in handles:  # last: the note after the signals
        handles[BAND_FILL] = handles.pop(BAND_FILL)
    if not handles:
        return
    n = ncols or min(len(handles), 4)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncols=n,
               fontsize="small", frameon=False)
