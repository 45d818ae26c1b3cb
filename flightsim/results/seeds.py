"""Statistics over seeds: each run metric's median and 5th/95th percentiles per plant × controller.

A scenario with ``seeds`` flies every plant × controller once per seed. summary.json's
``over_seeds`` gathers, per ``<plant>-<controller>``, every numeric metric of the entries of its
*completed* runs (a diverged run's metrics cover a shorter flight and are not comparable; the
``n_completed`` count says how many seeds made it) as :class:`SeedSpread`: median, 5th and 95th
percentile by ``numpy.percentile(..., method="linear")`` (linear interpolation between order
statistics, Hyndman & Fan's type 7, numpy's default), and ``n``, the number of completed runs
that had a value (a metric that is null in a run, e.g. a settling time never reached, leaves it
out).

A metric is named by its key path in the run's summary.json entry: ``path_error_m.rms``,
``tracking_error.alt_m.settled_rms``, ``qp.fallbacks``, ``step_response.alt_m[0].overshoot_pct``,
``fault_estimation.elevator.steps[0].settling_time_s``. Left out: the run's identity, status and
files, how the loops were stepped (``engine``), and the wall-clock times (``wall_time_s``,
``real_time_factor``, ``timing_us_per_step``, ``solve_time_us``), which differ between two
flights of the same seed; booleans and strings.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np

from flightsim.results.summary import FlatRecord, RunSummary
from flightsim.sim.status import RunStatus

__all__ = ["PERCENTILE_METHOD", "OverSeeds", "SeedSpread", "metric_values", "over_seeds"]

#: The ``method`` of ``numpy.percentile`` (linear interpolation, Hyndman & Fan type 7).
PERCENTILE_METHOD: Final = "linear"

#: Top-level keys of a run entry that are not metrics of the flight.
_NOT_METRICS = frozenset({
    "name", "plant", "controller", "controller_type", "seed", "status", "reason",
    "event_time_s", "timeseries", "plot", "sim_time_s", "wall_time_s", "real_time_factor",
    "timing_us_per_step", "units", "engine"})
#: Keys left out wherever they appear (wall-clock times).
_WALL_TIMES = frozenset({"solve_time_us"})


@dataclass(frozen=True)
class SeedSpread(FlatRecord):
    """One metric over the completed runs of a plant × controller's seeds (the metric's unit).

    Attributes
    ----------
    median, p5, p95
        Median and 5th and 95th percentiles (``numpy.percentile``, method ``linear``).
    n
        Completed runs with a value of the metric.
    """

    median: float
    p5: float
    p95: float
    n: int

    @classmethod
    def of(cls, values: Sequence[float]) -> SeedSpread:
        """Return the spread of ``values`` (at least one)."""
        p5, median, p95 = np.percentile(np.asarray(values, dtype=float), [5.0, 50.0, 95.0],
                                        method=PERCENTILE_METHOD)
        return cls(median=float(median), p5=float(p5), p95=float(p95), n=len(values))


@dataclass(frozen=True)
class OverSeeds:
    """summary.json's ``over_seeds`` entry of one plant × controller.

    Attributes
    ----------
    plant, controller
        Plant kind and controller name (the key is ``<plant>-<controller>``).
    seeds
        The seeds flown, in the scenario's order.
    completed
        How many of those runs completed (the statistics are over these).
    metrics
        :class:`SeedSpread` per metric key path (see the module docstring), in the order the
        runs' entries give them.
    fault_decisions
        Per surface, counts over the completed runs: ``runs``, ``with_fault``, ``declared``,
        ``isolated``, ``false_alarms``, ``missed`` (empty without decisions; left out of
        summary.json then).
    """

    plant: str
    controller: str
    seeds: tuple[int, ...]
    completed: int
    metrics: dict[str, SeedSpread]
    fault_decisions: dict[str, dict[str, int]] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json mapping (``n_seeds`` is ``len(seeds)``)."""
        return {"plant": self.plant, "controller": self.controller, "seeds": list(self.seeds),
                "n_seeds": len(self.seeds), "n_completed": self.completed,
                "percentile_method": PERCENTILE_METHOD,
                "metrics": {k: m.to_json() for k, m in self.metrics.items()},
                **({"fault_decisions": self.fault_decisions} if self.fault_decisions else {})}

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> OverSeeds:
        """Read the record back from :meth:`to_json`'s mapping."""
        keys = {"plant", "controller", "seeds", "n_seeds", "n_completed", "percentile_method",
                "metrics"}
        counts = entry.get("fault_decisions", {})
        if set(entry) - {"fault_decisions"} != keys:
            raise ValueError(f"OverSeeds needs the keys {sorted(keys)}, got {list(entry)}")
        return cls(plant=entry["plant"], controller=entry["controller"],
                   seeds=tuple(entry["seeds"]), completed=entry["n_completed"],
                   metrics={k: SeedSpread.from_json(m) for k, m in entry["metrics"].items()},
                   fault_decisions={k: dict(v) for k, v in counts.items()})


def _leaves(value: Any, path: str) -> Iterator[tuple[str, float]]:
    """Yield ``(key path, number)`` for every finite number under ``value`` (not booleans)."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            if key not in _WALL_TIMES:
                yield from _leaves(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            yield from _leaves(item, f"{path}[{i}]")
    elif isinstance(value, int | float) and not isinstance(value, bool):
        if math.isfinite(value):
            yield path, float(value)


def metric_values(entry: Mapping[str, Any]) -> dict[str, float]:
    """Return every numeric metric of a run's summary.json entry, by key path."""
    return dict(_leaves({k: v for k, v in entry.items() if k not in _NOT_METRICS}, ""))


def over_seeds(runs: Sequence[RunSummary]) -> dict[str, OverSeeds]:
    """Return the statistics over seeds of every plant × controller of ``runs``.

    Runs without a seed (a scenario without ``seeds``) are left out: the result is then empty.
    Groups are keyed ``<plant>-<controller>`` and come in the order of their first run.
    """
    groups: dict[str, list[RunSummary]] = {}
    for run in runs:
        if run.seed is not None:
            groups.setdefault(run.run_id.group.name, []).append(run)
    return {name: _group(members) for name, members in groups.items()}


def _group(runs: Sequence[RunSummary]) -> OverSeeds:
    done = [r for r in runs if r.status is RunStatus.COMPLETED]
    values: dict[str, list[float]] = {}
    for run in done:
        for key, value in metric_values(run.to_json()).items():
            values.setdefault(key, []).append(value)
    seeds = tuple(r.seed for r in runs if r.seed is not None)
    return OverSeeds(plant=runs[0].plant, controller=runs[0].controller, seeds=seeds,
                     completed=len(done),
                     metrics={k: SeedSpread.of(v) for k, v in values.items()},
                     fault_decisions=_decision_counts(done))


def _decision_counts(runs: Sequence[RunSummary]) -> dict[str, dict[str, int]]:
    """Count the fault-decision events per surface over ``runs`` (module docstring)."""
    out: dict[str, dict[str, int]] = {}
    for run in runs:
        for surface, d in (run.fault_decisions or {}).items():
            c = out.setdefault(surface, dict.fromkeys(
                ("runs", "with_fault", "declared", "isolated", "false_alarms", "missed"), 0))
            c["runs"] += 1
            c["with_fault"] += int(d.fault_t_s is not None)
            c["declared"] += int(d.declared_at_s is not None)
            c["isolated"] += int(d.isolated)
            c["false_alarms"] += d.false_alarms
            c["missed"] += d.missed
    return out
