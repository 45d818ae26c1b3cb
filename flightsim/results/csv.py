"""Time histories as CSV files: a header of column names, then one row per sample."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from flightsim.results.files import atomic_writer
from flightsim.sim.history import TimeHistory

#: Number format of the CSV files: 10 significant digits, the same bytes for the same numbers.
CSV_FORMAT = "%.10g"


def history_csv_text(history: TimeHistory) -> str:
    """Return the CSV text of ``history``: a header of column names, then one row per sample."""
    buf = io.StringIO()
    table = np.column_stack([history.t_s, history.data])
    np.savetxt(buf, table, fmt=CSV_FORMAT, delimiter=",", header=",".join(history.columns),
               comments="")
    return buf.getvalue()


def write_history_csv(history: TimeHistory, path: Path) -> None:
    """Write the CSV atomically, streaming (the same bytes as :func:`history_csv_text`)."""
    with atomic_writer(path) as f:
        f.write((",".join(history.columns) + "\n").encode("utf-8"))
        step = 2048  # rows per block: bounded memory
        for start in range(0, history.t_s.size, step):
            block = np.column_stack([history.t_s[start:start + step],
                                     history.data[start:start + step]])
            f.write(_block_text(block).encode("utf-8"))


def _block_text(block: np.ndarray) -> str:
    """Return the CSV lines of a 2-D block: savetxt's bytes, formatted in one ``%`` call.

    ``np.savetxt`` formats ``CSV_FORMAT`` row by row in Python; the whole block's format
    string applied once to all its numbers gives the same text at about half the cost.
    """
    rows, cols = block.shape
    line = ",".join([CSV_FORMAT] * cols) + "\n"
    return (line * rows) % tuple(block.ravel().tolist())


def read_history_csv(path: Path) -> TimeHistory:
    """Read a CSV written by :func:`write_history_csv`."""
    path = Path(path)
    with path.open(encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if header[0] != "t_s":
        raise ValueError(f"{path}: first column is {header[0]!r}, expected 't_s'")
    return TimeHistory(t_s=table[:, 0], names=tuple(header[1:]), data=table[:, 1:])
