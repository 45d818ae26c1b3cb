"""``report.html``: one self-contained page per run folder (the table of runs and the figures).

The page needs no other file and no network: its CSS is inline, PNG figures are embedded as
base64 ``data:`` images and SVG figures inline; PDF figures cannot be shown inline by every
browser, so the page embeds each as a download link and says so. It is written last, atomically
(:func:`flightsim.results.files.atomic_write_text`), from the runs' summary entries and the
figure files in the folder; with ``--no-plots`` it holds the table and says no figures were drawn.

Per run: status (and the reason of a run that stopped), path and altitude error (RMS and
maximum), the fault estimate error (max |f̂ − f| after settling, as in the printed table), the
fault estimates' settling time and detection delay (the slowest surface that had a fault;
"never" when one did not settle), the QP solves and fallbacks, and the fault decisions
(declared surface, type and time) when the run made any.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from flightsim.results.files import atomic_write_text
from flightsim.results.summary import RunSummary

__all__ = ["REPORT_NAME", "report_html", "write_report"]

#: The page's file name in the run folder.
REPORT_NAME = "report.html"
#: Figure file suffixes the page shows, in order of preference.
_FIGURES = (".png", ".svg", ".pdf")

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
p.description { color: #444; max-width: 60em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.6em; text-align: right; }
th { background: #eef; } td.text { text-align: left; }
td.completed { color: #060; } td.diverged, td.failed, td.interrupted { color: #a00; }
figure { margin: 1.5em 0; } figure img, figure svg { max-width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #555; }
p.note { background: #fff6e0; padding: 0.5em 1em; border-left: 4px solid #e0a000; }
"""


def _esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _num(value: Any, fmt: str = ".1f") -> str:
    if isinstance(value, bool) or not isinstance(value, int | float) or value != value:
        return "—"
    return format(value, fmt)


def _get(row: Mapping[str, Any], *keys: str) -> Any:
    value: Any = row
    for key in keys:
        value = value.get(key) if isinstance(value, Mapping) else None
    return value


def _qp(row: Mapping[str, Any], key: str) -> Any:
    qp = row.get("qp")
    return qp.get(key) if isinstance(qp, Mapping) else None


def _fault_timing(row: Mapping[str, Any]) -> tuple[Any, Any]:
    """Return the slowest settling time and detection delay of the faulted surfaces, s."""
    settle, delay = [], []
    for entry in (row.get("fault_estimation") or {}).values():
        for step in entry.get("steps", []) if isinstance(entry, Mapping) else []:
            settle.append(step.get("settling_time_s"))
            delay.append(step.get("detection_delay_s"))

    def worst(values: list[Any]) -> Any:
        if any(v is None for v in values):
            return "never"
        return max(values) if values else None

    return worst(settle), worst(delay)


def _fault_error(row: Mapping[str, Any]) -> Any:
    value = row.get("fault_estimate_error")
    return value.get("max") if isinstance(value, Mapping) else value


def _decisions(row: Mapping[str, Any]) -> str:
    parts = []
    for surface, d in (row.get("fault_decisions") or {}).items():
        if isinstance(d, Mapping) and d.get("declared_at_s") is not None:
            parts.append(f"{surface}: {d.get('type')} at {_num(d['declared_at_s'])} s")
    return "; ".join(parts) if row.get("fault_decisions") else "—"


_HEADER = ("run", "status", "path error RMS / max [m]", "altitude error RMS / max [m]",
           "fault estimate error (max after settling)", "fault estimate settling [s]",
           "fault detection delay [s]", "QP solves", "QP fallbacks", "fault decisions")


def _pair(row: Mapping[str, Any], key: str) -> str:
    return f"{_num(_get(row, key, 'rms'))} / {_num(_get(row, key, 'max'))}"


def _row(row: Mapping[str, Any]) -> str:
    status = str(row.get("status", "—"))
    if row.get("reason"):
        status += f" at {_num(row.get('event_time_s'), '.2f')} s: {row['reason']}"
    settle, delay = _fault_timing(row)
    cells = [
        ("text", row.get("name", "")), (f"text {row.get('status', '')}", status),
        ("", _pair(row, "path_error_m")), ("", _pair(row, "altitude_error_m")),
        ("", _num(_fault_error(row), ".3f")),
        ("", settle if isinstance(settle, str) else _num(settle, ".2f")),
        ("", delay if isinstance(delay, str) else _num(delay, ".2f")),
        ("", _num(_qp(row, "solves"), "d")), ("", _num(_qp(row, "fallbacks"), "d")),
        ("text", _decisions(row)),
    ]
    return "<tr>" + "".join(f'<td class="{c}">{_esc(v)}</td>' for c, v in cells) + "</tr>"


def _figure_files(folder: Path, listed: Sequence[str]) -> list[Path]:
    """Return the figure files: the scenario's (in summary order), then each run's, sorted."""
    every = sorted(p for p in folder.iterdir() if p.suffix.lower() in _FIGURES
                   and not p.name.startswith("."))
    first = [folder / name for name in listed if (folder / name) in every]
    return first + [p for p in every if p not in first]


def _embedded(path: Path) -> str:
    """Return one figure as HTML needing no other file."""
    data = path.read_bytes()
    if path.suffix.lower() == ".svg":
        text = data.decode("utf-8")
        return text[text.index("<svg"):]  # drop the XML prolog and DOCTYPE: inline SVG
    b64 = base64.b64encode(data).decode("ascii")
    if path.suffix.lower() == ".png":
        return f'<img src="data:image/png;base64,{b64}" alt="{_esc(path.stem)}">'
    return (f'<a download="{_esc(path.name)}" href="data:application/pdf;base64,{b64}">'
            f"{_esc(path.name)} (PDF, embedded: click to save)</a>")


def report_html(name: str, description: str | None, runs: Sequence[Mapping[str, Any]],
                figures: Sequence[Path] | None) -> str:
    """Return the page of a run folder.

    Parameters
    ----------
    name
        Scenario name (the title).
    description
        Scenario description, or None.
    runs
        summary.json run entries (``RunSummary.to_json()``).
    figures
        Figure files to embed, or None when the figures were not drawn (``--no-plots``).

    Returns
    -------
    str
        The HTML document.
    """
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>{_esc(name)}: flightsim run report</title><style>{_CSS}</style></head>"
             f"<body><h1>{_esc(name)}</h1>"]
    if description:
        parts.append(f'<p class="description">{_esc(description)}</p>')
    parts.append("<table><thead><tr>" + "".join(f"<th>{_esc(h)}</th>" for h in _HEADER)
                 + "</tr></thead><tbody>" + "".join(_row(r) for r in runs) + "</tbody></table>")
    if figures is None:
        parts.append('<p class="note">Figures were not drawn (<code>--no-plots</code>, or '
                     "<code>outputs.plots: false</code> in the scenario).</p>")
    elif not figures:
        parts.append('<p class="note">No figure was written for these runs.</p>')
    else:
        if any(p.suffix.lower() == ".pdf" for p in figures):
            parts.append('<p class="note">The figures are PDF files, which a page cannot show '
                         "inline everywhere; each is embedded as a link that saves it.</p>")
        parts.append("<h2>Figures</h2>")
        for path in figures:
            parts.append(f"<figure>{_embedded(path)}<figcaption>{_esc(path.name)}"
                         "</figcaption></figure>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_report(folder: Path, name: str, description: str | None, runs: Sequence[RunSummary],
                 extra: Mapping[str, Any], *, plots: bool) -> Path:
    """Write ``report.html`` into ``folder`` atomically; return its path.

    Parameters
    ----------
    folder
        The run folder (its figure files are embedded).
    name, description
        The scenario's.
    runs
        The runs' summaries.
    extra
        summary.json's top-level additions (``plots``: the scenario figures, in order).
    plots
        Whether figures were drawn.

    Returns
    -------
    pathlib.Path
        The page's path.
    """
    listed = [str(p) for p in extra.get("plots", [])] if isinstance(extra.get("plots"), list) \
        else []
    figures = _figure_files(folder, listed) if plots else None
    path = folder / REPORT_NAME
    atomic_write_text(path, report_html(name, description, [r.to_json() for r in runs],
                                        figures))
    return path
