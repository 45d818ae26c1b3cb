"""A campaign's folder: rows streamed to disk in parts, compiled into one Parquet table.

``<out>/<name>/``::

    campaign.yaml        the campaign as given (written first; marks the folder as a campaign's)
    parts/part-*.parquet the rows as they come in, a part every 50 cases or ``flush_s``
                         (30 s; whichever comes first; each part written atomically)
    campaign.parquet     every row, in case order (rewritten at the end and on an interrupt)
    campaign.csv         the same table as CSV
    timeseries/          with keep: timeseries, one Parquet file per case and run

Rows go to disk in parts because their columns are not known in advance (every scalar of the
summary is a column; a run that fails early has fewer), and a Parquet file has one schema:
the parts are read back with their own schemas and joined when the table is compiled. Memory
holds only the rows not yet flushed; the cost per case of writing stays flat with the number
of cases (the final table is written once). A resumed campaign reads the parts (and the
table) to learn which cases already have rows.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.results.files import atomic_write_text

TABLE_NAME = "campaign.parquet"
CSV_NAME = "campaign.csv"
SPEC_NAME = "campaign.yaml"
PARTS_DIR = "parts"
SERIES_DIR = "timeseries"
#: ``reason`` of a case's rows when its worker died on every attempt (flown again on resume).
LOST_REASON = "worker died"


class CampaignFolderError(FlightsimError):
    """An output folder that is not this campaign's (exit status 2)."""


def open_folder(folder: Path, spec_text: str, *, force: bool) -> None:
    """Create (or, to resume, reuse) a campaign folder.

    An existing folder is reused when it holds a campaign's ``campaign.yaml`` (its cases are
    matched by hash, so a changed campaign flies only the new cases); with ``force`` it is
    emptied first. Any other non-empty folder is refused.
    """
    import shutil

    if folder.exists() and not folder.is_dir():
        raise CampaignFolderError(f"{folder} exists and is not a folder")
    if folder.exists() and any(folder.iterdir()):
        if not (folder / SPEC_NAME).exists():
            raise CampaignFolderError(f"{folder} is not a campaign folder (no {SPEC_NAME}); "
                                      "choose another --out")
        if force:
            shutil.rmtree(folder)
    try:
        (folder / PARTS_DIR).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CampaignFolderError(f"cannot create {folder}: {exc.strerror}") from None
    atomic_write_text(folder / SPEC_NAME, spec_text)


def _frame(rows: list[dict[str, Any]]) -> Any:
    """Return rows as a DataFrame whose column types follow the Python values.

    Integers and booleans get pandas' nullable types (``Int64``, ``boolean``), so a column stays
    integer when some rows lack it (a run that failed before flying): a table's types then do
    not depend on which rows shared a part.
    """
    import pandas as pd

    columns = list(dict.fromkeys(k for r in rows for k in r))
    data = {}
    for name in columns:
        values = [r.get(name) for r in rows]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, bool) for v in present):
            data[name] = pd.array(values, dtype="boolean")
        elif present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
            data[name] = pd.array(values, dtype="Int64")
        elif present and all(isinstance(v, int | float) and not isinstance(v, bool)
                             for v in present):
            data[name] = pd.array([float("nan") if v is None else float(v) for v in values],
                                  dtype="float64")
        else:
            data[name] = pd.array(values, dtype=object)
    return pd.DataFrame(data, index=range(len(rows)))


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int | float):
        return "number"
    return type(value).__name__


def _as_text(value: Any) -> str | None:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    if isinstance(value, str):
        return value
    return json.dumps(value) if isinstance(value, list | dict) else str(value)


def _homogeneous(frame: Any) -> Any:
    """Return ``frame`` with every column of mixed kinds as text (Parquet needs one type).

    An axis whose labels mix numbers and words (``labels: [1e-8, "σ² (1)"]``) gives such a
    column, and so do parts written with one kind each and read back together.
    """
    mixed = [name for name in frame.columns if frame[name].dtype == object
             and len({_kind(v) for v in frame[name] if v is not None and v == v}) > 1]
    if not mixed:
        return frame
    frame = frame.copy()
    for name in mixed:
        frame[name] = [_as_text(v) for v in frame[name]]
    return frame


def _write_parquet(frame: Any, path: Path) -> None:
    """Write a DataFrame as Parquet atomically (a hidden temporary file, then a rename)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        _homogeneous(frame).to_parquet(tmp, engine="pyarrow", index=False)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


class RowSink:
    """Rows as they come in, flushed to parts on disk.

    Parameters
    ----------
    folder
        The campaign folder.
    flush_cases, flush_s
        Write a part once this many cases are buffered, or this long after the last part.
    """

    def __init__(self, folder: Path, *, flush_cases: int = 50, flush_s: float = 30.0) -> None:
        self.folder = folder
        self.flush_cases = flush_cases
        self.flush_s = flush_s
        self._rows: list[dict[str, Any]] = []
        self._cases = 0
        self._last = time.monotonic()
        self._serial = len(list((folder / PARTS_DIR).glob("part-*.parquet")))
        self.write_s = 0.0

    def add(self, rows: list[dict[str, Any]]) -> None:
        """Buffer one case's rows; write a part when due."""
        self._rows.extend(rows)
        self._cases += 1
        if self._cases >= self.flush_cases or time.monotonic() - self._last >= self.flush_s:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows as one part (nothing when empty)."""
        self._last = time.monotonic()
        if not self._rows:
            return
        start = time.perf_counter()
        while (path := self.folder / PARTS_DIR / f"part-{self._serial:06d}.parquet").exists():
            self._serial += 1
        _write_parquet(_frame(self._rows), path)
        self._serial += 1
        self._rows, self._cases = [], 0
        self.write_s += time.perf_counter() - start


def read_rows(folder: Path) -> Any:
    """Return every row on disk (the table and the parts), one per (case, run, seed); or None.

    A case found in several places (a part compiled into the table, then the table rewritten)
    keeps its last rows.
    """
    import pandas as pd

    frames = []
    table = folder / TABLE_NAME
    if table.exists():
        frames.append(pd.read_parquet(table, engine="pyarrow"))
    frames += [pd.read_parquet(p, engine="pyarrow")
               for p in sorted((folder / PARTS_DIR).glob("part-*.parquet"))]
    frames = [f for f in frames if len(f)]
    if not frames:
        return None
    rows = pd.concat(frames, ignore_index=True, sort=False)
    # a base with seeds: flies every run once per seed, each its own row
    key = ["case_id", "run"] + (["seed"] if "seed" in rows.columns else [])
    return _typed(rows.drop_duplicates(subset=key, keep="last"))


def _typed(rows: Any) -> Any:
    """Return the table with each column's type set by its values, not by how it was split.

    Integer and boolean columns without a missing entry become plain ``int64`` and ``bool``
    (they stay nullable ``Int64`` / ``boolean`` otherwise); an ``object`` column whose entries
    are all missing (a part whose runs all had None there) becomes float64 NaN. So a resumed
    table equals an uninterrupted one.
    """
    out = rows.copy()
    for name in out.columns:
        column = out[name]
        kind = str(column.dtype)
        if kind in ("Int64", "boolean") and not column.isna().any():
            out[name] = column.astype("int64" if kind == "Int64" else bool)
        elif kind == "object" and column.isna().all():
            out[name] = column.astype("float64")
    return out


def done_cases(rows: Any) -> set[str]:
    """Return the case ids with rows, except cases lost with their worker (flown again)."""
    if rows is None:
        return set()
    lost = rows["reason"].eq(LOST_REASON) if "reason" in rows else None
    kept = rows if lost is None else rows[~lost.fillna(False).astype(bool)]
    return set(kept["case_id"])


def compile_table(folder: Path, order: Iterable[tuple[str, int]], first: list[str]) -> Any:
    """Write campaign.parquet and campaign.csv from every row on disk; return the table.

    Only the cases in ``order`` (this campaign's: case id, number) are kept, by number; columns
    ``first`` lead, the rest follow in the order they first appear. The parts are removed once
    the table is written.
    """
    import pandas as pd

    rows = read_rows(folder)
    if rows is None:
        rows = pd.DataFrame(columns=first)
    rank = dict(order)
    rows = rows[rows["case_id"].isin(rank)].copy()
    # the case's number in this campaign (a resumed campaign may have added or moved cases)
    rows["case"] = rows["case_id"].map(rank).astype("int64")
    rows = rows.sort_values(["case"], kind="stable")
    rows = _without_placeholders(rows)
    lead = [c for c in first if c in rows.columns]
    rows = rows[lead + [c for c in rows.columns if c not in lead]].reset_index(drop=True)
    _write_parquet(rows, folder / TABLE_NAME)
    tmp = folder / f".{CSV_NAME}.{os.getpid()}.tmp"
    try:
        rows.to_csv(tmp, index=False)
        os.replace(tmp, folder / CSV_NAME)
    finally:
        tmp.unlink(missing_ok=True)
    for part in (folder / PARTS_DIR).glob("part-*.parquet"):
        part.unlink()
    return rows


def _without_placeholders(rows: Any) -> Any:
    """Drop the empty column a missing record leaves beside the record's own columns.

    A run that failed before flying has ``qp: null`` where the others have ``qp.solves``, …:
    flattened, that is a column ``qp`` empty in every row; it goes when ``qp.*`` columns exist
    (so a resumed table, whose lost cases flew again, has the columns of an uninterrupted one).
    """
    names = [str(c) for c in rows.columns]
    drop = [c for c in rows.columns
            if rows[c].isna().all()
            and any(n.startswith((f"{c}.", f"{c}[")) for n in names)]
    return rows.drop(columns=drop)


def write_series(folder: Path, case_id: str, histories: dict[str, tuple[tuple[str, ...],
                                                                        np.ndarray]]) -> None:
    """Write a case's time histories, one Parquet file per run (``<case_id>-<run>.parquet``)."""
    import pandas as pd

    target = folder / SERIES_DIR
    target.mkdir(exist_ok=True)
    for run, (columns, data) in histories.items():
        _write_parquet(pd.DataFrame(data, columns=list(columns)),
                       target / f"{case_id}-{run}.parquet")


def remove_temporaries(folder: Path) -> None:
    """Delete hidden temporary files an interrupted write left."""
    for sub in (folder, folder / PARTS_DIR, folder / SERIES_DIR):
        for tmp in sub.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)
