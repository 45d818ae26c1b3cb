"""One table row per run: the case's parameters and every scalar of the run's summary.

The row is summary.json's entry flattened generically: nested keys joined with ``.`` and list
items as ``[i]`` (``path_error_m.rms``, ``fault_estimation.elevator.steps[0].settling_time_s``,
``qp.statuses.optimal``), so a metric added to :class:`~flightsim.results.summary.RunSummary`
appears as a column without a change here. A few derived columns serve the envelope plots:
``success`` (completed and within the campaign's bounds) and ``fault_settling_s``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from flightsim.campaign.spec import Success
from flightsim.results.summary import RunSummary
from flightsim.sim.status import RunStatus

#: Leading columns of every row, in this order (the axes' columns follow ``case``).
ID_COLUMNS = ("case_id", "case")
RUN_COLUMNS = ("run", "plant", "controller", "status", "success", "fault_settling_s")
#: Summary keys that are not metrics of a campaign row (file names, the units table; the run's
#: name is the ``run`` column, without the seed suffix its own column carries).
_SKIPPED = frozenset({"name", "timeseries", "plot", "units"})
#: Parts of column names that vary from one flight of the same case to the next (wall-clock
#: timings, and where it flew): left out when two tables are compared for equal flights.
TIMING_MARKERS = ("wall_time_s", "real_time_factor", "timing_us_per_step", "solve_time_us",
                  "case_wall_s", "worker", "compile_s")


def timing_columns(columns: Any) -> list[str]:
    """Return the columns of a table that hold wall-clock timings or the worker's name."""
    return [c for c in columns if any(m in str(c) for m in TIMING_MARKERS)
            and not str(c).endswith(".calls")]  # a count of steps, not a timing


def flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    """Return the scalars of a nested summary.json value, keyed by their path."""
    out: dict[str, Any] = {}
    if isinstance(value, Mapping):
        for k, v in value.items():
            out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(value, list | tuple):
        if not value:
            return out
        for i, v in enumerate(value):
            out.update(flatten(v, f"{prefix}[{i}]"))
    else:
        out[prefix] = value
    return out


def summary_row(case_id: str, index: int, params: Mapping[str, Any], summary: RunSummary,
                success: Success) -> dict[str, Any]:
    """Return one run's row: identity, parameters, status, derived columns, every metric."""
    metrics = {k: v for k, v in flatten(summary.to_json()).items()
               if k.split(".", 1)[0].split("[", 1)[0] not in _SKIPPED}
    run = summary.run_id.group.name  # <plant>-<controller>; the seed has its own column
    row: dict[str, Any] = {"case_id": case_id, "case": index, **params, "run": run,
                           "plant": summary.plant, "controller": summary.controller,
                           "status": summary.status.value,
                           "success": is_success(summary, success),
                           "fault_settling_s": fault_settling_s(summary)}
    for k, v in metrics.items():
        row.setdefault(k, v)
    return row


def is_success(summary: RunSummary, bounds: Success) -> bool:
    """Whether the run completed within the campaign's path and altitude bounds.

    A bound is checked only when set and when the run has the metric (a run without guidance
    has no path error).
    """
    if summary.status is not RunStatus.COMPLETED:
        return False
    if bounds.path_rms_m is not None and summary.path_error_m is not None:
        rms = summary.path_error_m.rms
        if rms is None or not rms <= bounds.path_rms_m:
            return False
    if bounds.altitude_max_m is not None and summary.altitude_error_m is not None:
        worst = summary.altitude_error_m.max
        if worst is None or not worst <= bounds.altitude_max_m:
            return False
    return True


def fault_settling_s(summary: RunSummary) -> float | None:
    """Return the slowest settling of f̂ after the faults, s (None: none settled, or no fault).

    Over the faulted surfaces, the settling time of each one's last fault step; a surface whose
    estimate never settles makes the whole value None (NaN in the table).
    """
    if summary.fault_estimation is None or summary.fault_estimate_error is None:
        return None
    worst = None
    for surface in summary.fault_estimate_error.faulted:
        steps = summary.fault_estimation.get(surface)
        if steps is None or not steps.steps:
            continue
        settling = steps.steps[-1].settling_time_s
        if settling is None or not math.isfinite(settling):
            return None
        worst = settling if worst is None else max(worst, settling)
    return worst
