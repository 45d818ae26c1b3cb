"""Run summaries: what summary.json holds for each run, and writing it."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from controllers.mpc import StepInfo, StepMode
from flightsim.results.files import write_json
from flightsim.sim.history import TimeHistory
from flightsim.sim.status import RunStatus


@dataclass(frozen=True)
class Timing:
    """Wall time per call of one part of the loop, microseconds.

    Attributes
    ----------
    mean_us, p99_us
        Mean and 99th percentile (None when there were no calls).
    calls
        Number of calls timed.
    median_us
        Median (None when there were no calls).
    """

    mean_us: float | None
    p99_us: float | None
    calls: int
    median_us: float | None = None

    @classmethod
    def from_ns(cls, samples_ns: np.ndarray) -> Timing:
        """Summarise call durations given in nanoseconds."""
        if samples_ns.size == 0:
            return cls(None, None, 0)
        us = samples_ns / 1000.0
        return cls(float(np.mean(us)), float(np.percentile(us, 99)), int(us.size),
                   float(np.median(us)))

    def to_json(self) -> dict[str, Any]:
        """Return ``{"mean", "median", "p99", "calls"}`` (microseconds)."""
        return {"mean": self.mean_us, "median": self.median_us, "p99": self.p99_us,
                "calls": self.calls}


def tracking_stats(history: TimeHistory, cvs: Sequence[str], settled_from_s: float
                   ) -> dict[str, dict[str, float | None]]:
    """Return per CV the error ``cv − sp_cv``: RMS and max |error| overall and once settled.

    Parameters
    ----------
    history
        A run's time history with columns ``<cv>`` and ``sp_<cv>``.
    cvs
        The CVs.
    settled_from_s
        Start of the "settled" window, seconds (its statistics are None if no sample lies in it).
    """
    out: dict[str, dict[str, float | None]] = {}
    settled = history.t_s >= settled_from_s - 1e-9
    for cv in cvs:
        err = history[cv] - history[f"sp_{cv}"]
        if cv.startswith("psi"):  # headings: the error is an angle
            err = np.pi - np.mod(np.pi - err, 2.0 * np.pi)
        stats: dict[str, float | None] = {"rms": None, "max_abs": None, "settled_from_s":
                                          settled_from_s, "settled_max_abs": None,
                                          "settled_rms": None, "final": None}
        if err.size:
            stats.update(rms=float(np.sqrt(np.mean(err**2))), max_abs=float(np.max(np.abs(err))),
                         final=float(err[-1]))
        if settled.any():
            e = err[settled]
            stats.update(settled_max_abs=float(np.max(np.abs(e))),
                         settled_rms=float(np.sqrt(np.mean(e**2))))
        out[cv] = stats
    return out


@dataclass(frozen=True)
class QPStats:
    """QP statistics of an MPC over a run (or one loop of it), counted per controller step.

    A *solve* is a step at which the dual QP was invoked: the unconstrained optimum violated a
    constraint (thesis Algorithm 1, line 11), so some constraint is active at the solution. Its
    iterations are the solver's sweeps (Table 5.3 counts the same). Steps that took the
    unconstrained shortcut, and every step of an unconstrained MPC, are
    ``unconstrained_steps``. A *fallback* is a step whose QP did not converge (iteration cap,
    suspected infeasibility) or had non-finite data: the input is the nearest admissible one.

    Attributes
    ----------
    steps
        Controller steps.
    solves
        Steps with the QP invoked.
    unconstrained_steps
        Steps with the unconstrained optimum.
    fallbacks
        Steps with the fallback input.
    iterations
        Iterations of each solve, in order.
    solve_times_s
        Wall time of each solve, seconds.
    statuses
        Solves by ``DualStatus`` value.
    """

    steps: int
    solves: int
    unconstrained_steps: int
    fallbacks: int
    iterations: tuple[int, ...]
    solve_times_s: tuple[float, ...]
    statuses: dict[str, int]

    @classmethod
    def from_infos(cls, infos: Sequence[StepInfo]) -> QPStats:
        """Count the diagnostics of a sequence of MPC steps."""
        solved = [i for i in infos
                  if i.status is not None and i.mode is not StepMode.SOLVED_UNCONSTRAINED]
        statuses = Counter(i.status.value for i in solved if i.status is not None)
        return cls(
            steps=len(infos), solves=len(solved),
            unconstrained_steps=sum(i.mode is StepMode.SOLVED_UNCONSTRAINED for i in infos),
            fallbacks=sum(i.mode is StepMode.FALLBACK for i in infos),
            iterations=tuple(int(i.iterations) for i in solved),
            solve_times_s=tuple(float(i.solve_time_s) for i in solved),
            statuses=dict(sorted(statuses.items())))

    @classmethod
    def merge(cls, parts: Sequence[QPStats]) -> QPStats:
        """Add up the statistics of several loops."""
        statuses: Counter[str] = Counter()
        for p in parts:
            statuses.update(p.statuses)
        return cls(
            steps=sum(p.steps for p in parts), solves=sum(p.solves for p in parts),
            unconstrained_steps=sum(p.unconstrained_steps for p in parts),
            fallbacks=sum(p.fallbacks for p in parts),
            iterations=tuple(i for p in parts for i in p.iterations),
            solve_times_s=tuple(t for p in parts for t in p.solve_times_s),
            statuses=dict(sorted(statuses.items())))

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json ``qp`` block (iterations and times over the solves)."""
        it = np.array(self.iterations, dtype=float)
        times = Timing.from_ns(np.array(self.solve_times_s) * 1e9)
        return {
            "steps": self.steps,
            "solves": self.solves,
            "unconstrained_steps": self.unconstrained_steps,
            "fallbacks": self.fallbacks,
            "constraint_use": self.solves / self.steps if self.steps else None,
            "iterations_mean": float(it.mean()) if it.size else None,
            "iterations_min": int(it.min()) if it.size else None,
            "iterations_max": int(it.max()) if it.size else None,
            "solve_time_us": {"mean": times.mean_us, "p99": times.p99_us},
            "statuses": dict(self.statuses),
        }


@dataclass(frozen=True)
class RunSummary:
    """One run's entry in summary.json.

    Attributes
    ----------
    name, plant, controller, controller_type
        Run name ``<plant>-<controller>``, plant kind, controller name and type.
    status
        Outcome.
    reason
        Why a run diverged or failed (None when completed).
    event_time_s
        Simulated time of the divergence or failure, seconds (None when completed).
    timeseries, plot
        CSV and PNG paths relative to summary.json (None when not written).
    sim_time_s, wall_time_s
        Simulated and wall-clock time of the flight, seconds.
    constraint_violations
        Applied inputs outside the actuator position or rate limits, counted per controller step
        and input (a command is applied, and held, once per controller step).
    violations_by_surface
        The same per input: ``{surface: {"position": n, "rate": n}}``.
    input_clips
        Controller steps at which a command was clipped to the limits, per input.
    timing
        Wall time per step of ``plant`` and ``controller``.
    tracking_error
        Per CV, see :func:`tracking_stats` (CV units).
    units
        Unit of every CSV column.
    qp
        QP statistics of the MPC loops (``QPStats.to_json`` plus ``by_loop``); None for
        controllers without a QP.
    unconstrained_input
        Per input of the MPC loops, the unconstrained optimum ("would-be" input, absolute):
        ``min``, ``max``, ``position_excess`` (largest distance outside the position limits),
        ``steps_outside_position``, ``rate_demand_max_per_s`` (largest |u_unc − u_prev| / dt_s
        against the previous applied input) and ``steps_over_rate``.
    step_response
        Per CV (and ``psi_rad`` with a heading loop), the metrics of each setpoint step
        (:class:`flightsim.results.metrics.StepMetrics`).
    path_error_m, altitude_error_m
        With guidance: ``{"rms", "max"}`` of the distance to the reference polyline and of the
        altitude error, after the capture (:func:`flightsim.results.flight_metrics.path_errors`), m.
    fault_estimation
        Per estimated surface, the fault-step metrics (``controllers.fdd.metrics``):
        ``{"steps": [{"t_s", "true_loe", "detection_delay_s", "settling_time_s",
        "final_error"}], "false_alarm": bool}``.
    fault_estimate_error
        ``{"max", "surfaces"}``: the largest |f̂ − f| once ``outputs.settle_s`` has passed
        after the start and after each fault (:func:`flightsim.results.flight_metrics.
        fault_estimate_error`).
    """

    name: str
    plant: str
    controller: str
    controller_type: str
    status: RunStatus
    reason: str | None = None
    event_time_s: float | None = None
    timeseries: str | None = None
    plot: str | None = None
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    constraint_violations: int = 0
    violations_by_surface: dict[str, dict[str, int]] | None = None
    input_clips: dict[str, int] | None = None
    timing: dict[str, Timing] | None = None
    tracking_error: dict[str, dict[str, float | None]] | None = None
    units: dict[str, str] | None = None
    qp: dict[str, Any] | None = None
    unconstrained_input: dict[str, dict[str, float | int]] | None = None
    step_response: dict[str, list[dict[str, Any]]] | None = None
    path_error_m: dict[str, float | None] | None = None
    altitude_error_m: dict[str, float | None] | None = None
    fault_estimation: dict[str, Any] | None = None
    fault_estimate_error: dict[str, Any] | None = None

    @property
    def real_time_factor(self) -> float | None:
        """Simulated seconds per wall-clock second (None before the run)."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0.0 else None

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json entry."""
        timing = self.timing or {}
        return {
            "name": self.name,
            "plant": self.plant,
            "controller": self.controller,
            "controller_type": self.controller_type,
            "status": self.status.value,
            "reason": self.reason,
            "event_time_s": self.event_time_s,
            "timeseries": self.timeseries,
            "plot": self.plot,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
            "constraint_violations": self.constraint_violations,
            "violations_by_surface": self.violations_by_surface or {},
            "input_clips": self.input_clips or {},
            "timing_us_per_step": {part: t.to_json() for part, t in timing.items()},
            "tracking_error": self.tracking_error or {},
            "step_response": self.step_response or {},
            "qp": self.qp,
            "unconstrained_input": self.unconstrained_input,
            "path_error_m": self.path_error_m,
            "altitude_error_m": self.altitude_error_m,
            "fault_estimation": self.fault_estimation,
            "fault_estimate_error": self.fault_estimate_error,
            "units": self.units or {},
        }


def write_summary(path: Path, scenario: str, runs: Sequence[RunSummary], *, finished: bool,
                  extra: dict[str, Any] | None = None) -> None:
    """Write summary.json atomically.

    Parameters
    ----------
    path
        Where to write it.
    scenario
        Scenario name.
    runs
        Every run of the scenario (pending ones included).
    finished
        Whether every run has ended (False while the scenario is still running).
    extra
        Further top-level entries (description, seed, source).
    """
    doc: dict[str, Any] = {"scenario": scenario, **(extra or {}), "finished": finished,
                           "runs": [r.to_json() for r in runs]}
    write_json(path, doc)
