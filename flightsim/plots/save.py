"""Writing a figure to a file: one place for the format, the resolution and the atomic write.

The figure functions of :mod:`flightsim.plots` return :class:`matplotlib.figure.Figure` objects and
write nothing; :func:`save_figure` turns one into a PNG, PDF or SVG file, chosen by the file's
suffix, through a temporary file and a rename (:func:`flightsim.results.files.atomic_write_bytes`):
a reader never sees half a picture.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

from flightsim.results.files import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["DPI", "FORMATS", "save_figure"]

#: Resolution of the written raster images (PNG), dots per inch.
DPI = 90
#: File suffix (lower case) -> matplotlib ``savefig`` format.
FORMATS: dict[str, str] = {".png": "png", ".pdf": "pdf", ".svg": "svg"}


def save_figure(fig: Figure, path: Path | str, *, dpi: float = DPI) -> Path:
    """Write ``fig`` to ``path`` atomically, in the format its suffix names; return the path.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to write (e.g. from :func:`flightsim.plots.figure`).
    path : pathlib.Path or str
        Output file; its suffix (``.png``, ``.pdf`` or ``.svg``, any case) chooses the format.
        Missing parent folders are created.
    dpi : float
        Resolution, dots per inch (the PNG's pixel size; PDF and SVG embed rasters at it).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        When the suffix is not one of :data:`FORMATS` (nothing is written).
    """
    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        suffix = repr(path.suffix) if path.suffix else "no suffix"
        raise ValueError(f"unknown figure file suffix {suffix} ({path.name}): use one of "
                         f"{', '.join(FORMATS)}")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())
    return path
