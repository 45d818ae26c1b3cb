"""The table printed at the end of ``python -m flightsim run``: one row per run.

The rows are summary.json run entries (``RunSummary.to_json``), read by key, each key optional::

    plant, controller, status, event_time_s
    path_error_m: {rms, max}          altitude_error_m: {rms, max}
    fault_estimate_error: number or {max}   (flight_metrics.fault_estimate_error)
    qp: {solves, fallbacks}  or  {<loop>: {solves, fallbacks}}  (summed over the loops)
    real_time_factor

A missing or null value prints as "—". Text columns are left-aligned, numbers right-aligned.
"fault est err" is max |f̂ − f| after settling; "RT factor" simulated seconds per wall second.
Headers are plain single-width characters (no combining accents), so the columns align.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = ["COLUMNS", "MISSING", "format_run_table"]

#: How a value that is missing or null prints.
MISSING = "—"


def _get(row: Mapping[str, Any], *keys: str) -> Any:
    value: Any = row
    for key in keys:
        if not isinstance(value, Mapping):
            return None
        value = value.get(key)
    return value


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if value == value else None  # NaN is missing


def _fixed(digits: int) -> Callable[[Any], str]:
    def fmt(value: Any) -> str:
        v = _number(value)
        return MISSING if v is None else f"{v:.{digits}f}"
    return fmt


def _count(value: Any) -> str:
    v = _number(value)
    return MISSING if v is None else f"{int(v)}"


def _qp(row: Mapping[str, Any], key: str) -> Any:
    """Return ``qp[key]``, or its sum over per-loop entries ``qp[<loop>][key]``."""
    qp = row.get("qp")
    if not isinstance(qp, Mapping):
        return None
    if key in qp:
        return qp[key]
    parts = [_number(v.get(key)) for v in qp.values() if isinstance(v, Mapping)]
    return sum(p for p in parts if p is not None) if any(p is not None for p in parts) else None


def _fault(row: Mapping[str, Any]) -> Any:
    value = row.get("fault_estimate_error")
    return value.get("max") if isinstance(value, Mapping) else value


def _status(row: Mapping[str, Any]) -> str:
    status = row.get("status")
    if not status:
        return MISSING
    t = _number(row.get("event_time_s"))
    return f"{status} at {t:.1f} s" if t is not None and status != "completed" else str(status)


def _text(value: Any) -> str:
    return MISSING if value is None or value == "" else str(value)


#: (header, cell text of a row, right-aligned).
COLUMNS: tuple[tuple[str, Callable[[Mapping[str, Any]], str], bool], ...] = (
    ("plant", lambda r: _text(r.get("plant")), False),
    ("controller", lambda r: _text(r.get("controller")), False),
    ("status", _status, False),
    ("path RMS [m]", lambda r: _fixed(1)(_get(r, "path_error_m", "rms")), True),
    ("path max [m]", lambda r: _fixed(1)(_get(r, "path_error_m", "max")), True),
    ("alt max [m]", lambda r: _fixed(1)(_get(r, "altitude_error_m", "max")), True),
    ("fault est err", lambda r: _fixed(3)(_fault(r)), True),
    ("QP solves", lambda r: _count(_qp(r, "solves")), True),
    ("fallbacks", lambda r: _count(_qp(r, "fallbacks")), True),
    ("RT factor", lambda r: _fixed(1)(r.get("real_time_factor")), True),
)


def format_run_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Return the runs as an aligned plain-text table (header, rule, one line per run).

    Parameters
    ----------
    rows
        summary.json run entries (see the module docstring for the keys read).

    Returns
    -------
    str
        The table, lines joined by newlines, no trailing newline; trailing spaces stripped.
    """
    cells = [[header for header, _, _ in COLUMNS]]
    cells += [[cell(row) for _, cell, _ in COLUMNS] for row in rows]
    widths = [max(len(line[j]) for line in cells) for j in range(len(COLUMNS))]

    def line(values: list[str]) -> str:
        parts = [v.rjust(w) if right else v.ljust(w)
                 for v, w, (_, _, right) in zip(values, widths, COLUMNS, strict=True)]
        return "  ".join(parts).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(cells[0]), rule, *(line(c) for c in cells[1:])])
