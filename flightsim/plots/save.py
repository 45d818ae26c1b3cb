"""Writing a figure to a file: one place for the format, the resolution and the atomic write.

The figure functions of :mod:`flightsim.plots` return :class:`matplotlib.figure.Figure` objects and
write nothing; :func:`save_figure` turns one into a PNG, PDF or SVG file, chosen by the file's
suffix, through a temporary file and a rename (:func:`flightsim.results.files.atomic_write_bytes`):
a reader never sees half a picture.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from flightsim.results.files import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["DEFAULT_STYLE", "DPI", "FORMATS", "FigureStyle", "save_figure"]

#: Default resolution of the written raster images (PNG), dots per inch (`--dpi`).
DPI = 150
#: zlib compression level of the PNGs (0-9; measured on the inputs figure: 3 encodes in 0.11 s
#: to 512 KB, PIL's default 6 in 0.18 s to 460 KB).
PNG_COMPRESS_LEVEL = 3
#: File suffix (lower case) -> matplotlib ``savefig`` format.
FORMATS: dict[str, str] = {".png": "png", ".pdf": "pdf", ".svg": "svg"}


@dataclass(frozen=True)
class FigureStyle:
    """How a run's figures are written (``run --fig-format``, ``--dpi``).

    Attributes
    ----------
    format
        ``"png"``, ``"pdf"`` or ``"svg"`` (the files' suffix).
    dpi
        Resolution, dots per inch: a PNG's pixel size; PDF and SVG are vector graphics and
        embed rasters (none in these figures) at it.
    """

    format: str = "png"
    dpi: float = DPI

    def __post_init__(self) -> None:
        """Refuse an unknown format or a resolution that is not a positive number."""
        if f".{self.format}" not in FORMATS:
            raise ValueError(f"unknown figure format {self.format!r}: use one of "
                             f"{', '.join(s.lstrip('.') for s in FORMATS)}")
        if not (isinstance(self.dpi, int | float) and 0 < self.dpi <= 2400):
            raise ValueError(f"figure dpi must be a number in (0, 2400], got {self.dpi!r}")

    @property
    def suffix(self) -> str:
        """The files' suffix, ``".png"``."""
        return f".{self.format}"


#: PNG at :data:`DPI`: what ``run`` writes without ``--fig-format`` and ``--dpi``.
DEFAULT_STYLE = FigureStyle()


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
    from flightsim.plots.layout import arrange, is_arranged  # matplotlib: only when drawing

    if is_arranged(fig) and fig.dpi != dpi:  # its panels were placed at another resolution
        fig.set_dpi(dpi)
        arrange(fig)
    buf = io.BytesIO()
    # zlib level 3 instead of PIL's 6: a third less encoding time for files ~10 % larger
    if fmt == "png":
        fig.savefig(buf, format=fmt, dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    else:
        fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())
    return path
