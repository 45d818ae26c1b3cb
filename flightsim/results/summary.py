"""Run summaries: what summary.json holds for each run, and writing it.

One frozen dataclass per record of a run's entry, each with ``to_json`` (the summary.json
mapping, keys in the order summary.json has them) and ``from_json`` (its inverse), so that a
summary.json can be read back into :class:`RunSummary` objects.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from controllers.angles import wrap_angle
from controllers.mpc import StepInfo, StepMode
from flightsim.ids import RunId
from flightsim.results.files import write_json
from flightsim.results.metrics import StepMetrics
from flightsim.sim.engine import EngineReport
from flightsim.sim.history import TimeHistory
from flightsim.sim.status import RunStatus

_R = TypeVar("_R")
_T = TypeVar("_T")
_U = TypeVar("_U")


class FlatRecord:
    """A frozen record whose summary.json block is its fields, by name, in field order."""

    def to_json(self) -> dict[str, Any]:
        """Return the fields as a mapping, in field order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]

    @classmethod
    def from_json(cls: type[_R], entry: Mapping[str, Any]) -> _R:
        """Read the record back from :meth:`to_json`'s mapping (exactly its keys)."""
        names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
        if set(entry) != set(names):
            raise ValueError(f"{cls.__name__} needs the keys {names}, got {list(entry)}")
        return cls(**{name: entry[name] for name in names})


@dataclass(frozen=True)
class ViolationCount(FlatRecord):
    """Applied inputs of one surface outside its limits, counted per controller step.

    Attributes
    ----------
    position
        Steps with the applied input outside the position limits.
    rate
        Steps with the applied input's rate outside the rate limit.
    """

    position: int
    rate: int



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

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> Timing:
        """Read the record back from :meth:`to_json`'s mapping."""
        return cls(mean_us=entry["mean"], p99_us=entry["p99"], calls=entry["calls"],
                   median_us=entry["median"])


@dataclass(frozen=True)
class TrackingError(FlatRecord):
    """Statistics of one CV's tracking error ``cv − sp_cv``, in the CV's unit.

    Heading errors (CVs ``psi…``) are wrapped to (−π, π] rad.

    Attributes
    ----------
    rms, max_abs
        RMS and largest magnitude over the whole run (None without samples).
    settled_from_s
        Start of the "settled" window, seconds.
    settled_max_abs, settled_rms
        Largest magnitude and RMS over the settled window (None if no sample lies in it).
    final
        Error at the last sample (None without samples).
    """

    rms: float | None
    max_abs: float | None
    settled_from_s: float
    settled_max_abs: float | None
    settled_rms: float | None
    final: float | None



def tracking_stats(history: TimeHistory, cvs: Sequence[str], settled_from_s: float
                   ) -> dict[str, TrackingError]:
    """Return per CV the error ``cv − sp_cv``: RMS and max |error| overall and once settled.

    Parameters
    ----------
    history
        A run's time history with columns ``<cv>`` and ``sp_<cv>``.
    cvs
        The CVs.
    settled_from_s
        Start of the "settled" window, seconds (its statistics are None if no sample lies in it).

    Returns
    -------
    dict
        :class:`TrackingError` per CV (CV units).
    """
    out: dict[str, TrackingError] = {}
    settled = history.t_s >= settled_from_s - 1e-9
    for cv in cvs:
        err = history[cv] - history[f"sp_{cv}"]
        if cv.startswith("psi"):  # headings: the error is an angle, wrapped to (−π, π]
            err = wrap_angle(err)
        rms = max_abs = final = settled_max_abs = settled_rms = None
        if err.size:
            rms, max_abs = float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(err)))
            final = float(err[-1])
        if settled.any():
            e = err[settled]
            settled_max_abs = float(np.max(np.abs(e)))
            settled_rms = float(np.sqrt(np.mean(e**2)))
        out[cv] = TrackingError(rms=rms, max_abs=max_abs, settled_from_s=settled_from_s,
                                settled_max_abs=settled_max_abs, settled_rms=settled_rms,
                                final=final)
    return out


@dataclass(frozen=True)
class SolveTime:
    """Wall time per QP solve, microseconds.

    Attributes
    ----------
    mean_us, p99_us
        Mean and 99th percentile over the solves (None when there were none).
    """

    mean_us: float | None
    p99_us: float | None

    def to_json(self) -> dict[str, Any]:
        """Return ``{"mean", "p99"}`` (microseconds)."""
        return {"mean": self.mean_us, "p99": self.p99_us}

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> SolveTime:
        """Read the record back from :meth:`to_json`'s mapping."""
        return cls(mean_us=entry["mean"], p99_us=entry["p99"])


@dataclass(frozen=True)
class QPLoopSummary:
    """The summary.json QP block of one MPC loop (:meth:`QPStats.summary`).

    Counts are controller steps; see :class:`QPStats` for solves, unconstrained steps and
    fallbacks.

    Attributes
    ----------
    steps, solves, unconstrained_steps, fallbacks
        Controller steps; steps with the QP invoked; with the unconstrained optimum; with the
        fallback input.
    constraint_use
        ``solves / steps``, a fraction (None without steps).
    iterations_mean, iterations_min, iterations_max
        Dual-solver iterations over the solves (None without solves).
    solve_time_us
        Wall time per solve, microseconds.
    statuses
        Solves by ``DualStatus`` value.
    """

    steps: int
    solves: int
    unconstrained_steps: int
    fallbacks: int
    constraint_use: float | None
    iterations_mean: float | None
    iterations_min: int | None
    iterations_max: int | None
    solve_time_us: SolveTime
    statuses: dict[str, int]

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json mapping (``solve_time_us`` as ``{"mean", "p99"}``)."""
        out = {f.name: getattr(self, f.name) for f in fields(QPLoopSummary)}
        out["solve_time_us"] = self.solve_time_us.to_json()
        out["statuses"] = dict(self.statuses)
        return out

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> QPLoopSummary:
        """Read the record back from :meth:`to_json`'s mapping."""
        return cls(**_qp_fields(entry, by_loop=False))


def _qp_fields(entry: Mapping[str, Any], *, by_loop: bool) -> dict[str, Any]:
    """Return the constructor arguments of a QP block (with or without ``by_loop``)."""
    names = [f.name for f in fields(QPSummary if by_loop else QPLoopSummary)]
    if set(entry) != set(names):
        raise ValueError(f"a QP block needs the keys {names}, got {list(entry)}")
    out = {name: entry[name] for name in names}
    out["solve_time_us"] = SolveTime.from_json(entry["solve_time_us"])
    out["statuses"] = dict(entry["statuses"])
    return out


@dataclass(frozen=True)
class QPSummary(QPLoopSummary):
    """The summary.json ``qp`` block: the QP statistics summed over the MPC loops, and per loop.

    Attributes
    ----------
    by_loop
        The same per MPC loop, by loop name.
    """

    by_loop: dict[str, QPLoopSummary] = field(default_factory=dict)

    @classmethod
    def from_loops(cls, loops: Mapping[str, QPStats]) -> QPSummary:
        """Summarise the QP statistics of each MPC loop (at least one) and their sum."""
        total = QPStats.merge(list(loops.values())).summary()
        return cls(**{f.name: getattr(total, f.name) for f in fields(total)},
                   by_loop={loop: stats.summary() for loop, stats in loops.items()})

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json mapping, ``by_loop`` last."""
        out = super().to_json()
        out["by_loop"] = {loop: s.to_json() for loop, s in self.by_loop.items()}
        return out

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> QPSummary:
        """Read the record back from :meth:`to_json`'s mapping."""
        args = _qp_fields(entry, by_loop=True)
        args["by_loop"] = {loop: QPLoopSummary.from_json(s)
                           for loop, s in entry["by_loop"].items()}
        return cls(**args)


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

    def summary(self) -> QPLoopSummary:
        """Return the summary.json QP block (iterations and times over the solves)."""
        it = np.array(self.iterations, dtype=float)
        times = Timing.from_ns(np.array(self.solve_times_s) * 1e9)
        return QPLoopSummary(
            steps=self.steps, solves=self.solves, unconstrained_steps=self.unconstrained_steps,
            fallbacks=self.fallbacks,
            constraint_use=self.solves / self.steps if self.steps else None,
            iterations_mean=float(it.mean()) if it.size else None,
            iterations_min=int(it.min()) if it.size else None,
            iterations_max=int(it.max()) if it.size else None,
            solve_time_us=SolveTime(mean_us=times.mean_us, p99_us=times.p99_us),
            statuses=dict(self.statuses))

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json QP block as a mapping (:meth:`summary`)."""
        return self.summary().to_json()


@dataclass(frozen=True)
class UnconstrainedInput(FlatRecord):
    """The unconstrained optimum ("would-be" input, absolute) of one MPC input over a run.

    Attributes
    ----------
    min, max
        Its smallest and largest value (the input's unit).
    position_excess
        Largest distance outside the position limits (the input's unit; 0 when never outside).
    steps_outside_position
        Controller steps with it outside the position limits.
    rate_demand_max_per_s
        Largest |u_unc − u_prev| / dt_s against the previous applied input (unit per second).
    steps_over_rate
        Controller steps with that rate over the rate limit.
    """

    min: float
    max: float
    position_excess: float
    steps_outside_position: int
    rate_demand_max_per_s: float
    steps_over_rate: int



@dataclass(frozen=True)
class ErrorStats(FlatRecord):
    """RMS and largest magnitude of an error after the guidance's capture time, m.

    Attributes
    ----------
    rms, max
        RMS and largest magnitude, m (None when no finite sample lies after the capture).
    """

    rms: float | None
    max: float | None



@dataclass(frozen=True)
class FilterConsistency(FlatRecord):
    """A loop's Kalman-filter consistency over the flight: its normalised innovation squared.

    Attributes
    ----------
    measurement_dim
        p, the measurement dimension: a consistent filter's mean NIS.
    steps
        Controller steps counted.
    nis_mean
        Mean NIS (None without a step).
    nis_inside_95
        Share of the steps whose NIS lies inside the two-sided 95 % χ²(p) bounds (≈ 0.95 for
        a consistent filter; None without a step).
    nis_bounds
        Those bounds, ``[χ²_p(0.025), χ²_p(0.975)]``.
    """

    measurement_dim: int
    steps: int
    nis_mean: float | None
    nis_inside_95: float | None
    nis_bounds: list[float]


@dataclass(frozen=True)
class FaultStepMetrics(FlatRecord):
    """Fault-estimation metrics of one fault step of one surface (``controllers.fdd.metrics``).

    Attributes
    ----------
    t_s
        Time of the step, seconds.
    true_loe
        True LOE after the step (in [−1, 0]).
    detection_delay_s
        Seconds from the step until the estimate has moved half the change (None: never).
    settling_time_s
        Seconds from the step until the estimate stays within the band (None: never).
    final_error
        Mean signed error f̂ − f over the segment's last second (LOE units).
    """

    t_s: float
    true_loe: float
    detection_delay_s: float | None
    settling_time_s: float | None
    final_error: float



@dataclass(frozen=True)
class FaultSteps:
    """Fault-estimation metrics of one surface: per fault step, and the false-alarm flag.

    Attributes
    ----------
    steps
        One entry per change of the true LOE, in time order.
    false_alarm
        Whether the estimate went below the threshold while the surface was still healthy.
    """

    steps: tuple[FaultStepMetrics, ...]
    false_alarm: bool

    def to_json(self) -> dict[str, Any]:
        """Return ``{"steps": [...], "false_alarm": bool}``."""
        return {"steps": [s.to_json() for s in self.steps], "false_alarm": self.false_alarm}

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> FaultSteps:
        """Read the record back from :meth:`to_json`'s mapping.

        This is also the shape of a surface's entry in
        ``controllers.fdd.fault_estimation_summary``.
        """
        if set(entry) != {"steps", "false_alarm"}:
            raise ValueError(f"FaultSteps needs the keys steps, false_alarm, got {list(entry)}")
        return cls(steps=tuple(FaultStepMetrics.from_json(s) for s in entry["steps"]),
                   false_alarm=entry["false_alarm"])


@dataclass(frozen=True)
class FaultEstimateError:
    """Largest |f̂ − f| once the estimate has had ``outputs.settle_s`` to settle, LOE units.

    See :func:`flightsim.results.flight_metrics.fault_estimate_error`.

    Attributes
    ----------
    max
        Largest over the faulted surfaces (None when none was faulted or none counts).
    surfaces
        Per estimated surface (None where no sample counts).
    faulted
        The surfaces that had a fault.
    """

    max: float | None
    surfaces: dict[str, float | None]
    faulted: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        """Return ``{"max", "surfaces", "faulted"}``."""
        return {"max": self.max, "surfaces": dict(self.surfaces), "faulted": list(self.faulted)}

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> FaultEstimateError:
        """Read the record back from :meth:`to_json`'s mapping."""
        if set(entry) != {"max", "surfaces", "faulted"}:
            raise ValueError(f"FaultEstimateError needs the keys max, surfaces, faulted, "
                             f"got {list(entry)}")
        return cls(max=entry["max"], surfaces=dict(entry["surfaces"]),
                   faulted=tuple(entry["faulted"]))


@dataclass(frozen=True)
class FaultDecision(FlatRecord):
    """The fault decision of one surface (``controllers.fdd.metrics.decision_metrics``).

    Attributes
    ----------
    declared_at_s
        First declaration, seconds (None: never declared).
    type
        Declared fault type at the end of the run (``loe``, ``floating``, ``stuck``,
        ``hard_over``; None).
    fault_t_s, true_type
        Onset and kind of the surface's true fault (None: healthy).
    isolated
        Declared at or after the onset with the type of the true fault.
    detection_delay_s
        Declaration minus onset, seconds (None unless declared after the onset).
    false_alarms
        Declarations before the onset or on a healthy surface (0 or 1: a declaration latches).
    missed
        1 when the surface had a fault and no declaration followed it, else 0.
    known_share
        Share of the run's samples at which the surface's f̂ was known (``loe_reason`` 0).
    loe_estimate
        The declared fault's LOE estimate at the end of the run (``loe_fault_<surface>``: mean
        f̂ since the declaration; 0 undeclared; None without the column).
    """

    declared_at_s: float | None
    type: str | None
    fault_t_s: float | None
    true_type: str | None
    isolated: bool
    detection_delay_s: float | None
    false_alarms: int
    missed: int
    known_share: float | None
    loe_estimate: float | None


def _optional(read: Callable[[_T], _U], value: _T | None) -> _U | None:
    """Return ``read(value)``, or None for None."""
    return None if value is None else read(value)


@dataclass(frozen=True)
class RunSummary:
    """One run's entry in summary.json.

    Attributes
    ----------
    name, plant, controller, controller_type
        Run name ``<plant>-<controller>`` (``-s<seed>`` with seeds), plant kind, controller
        name and type.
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
        The same per input.
    input_clips
        Controller steps at which a command was clipped to the limits, per input.
    timing
        Wall time per step of ``plant`` and ``controller`` (and ``estimator``, ``guidance``),
        microseconds; summary.json's ``timing_us_per_step``.
    engine
        How the loops were stepped (:class:`flightsim.sim.engine.EngineReport`: compiled or
        reference, the compiled parts, the one-off compile or cache-load time); None for a run
        not flown.
    tracking_error
        Per CV, see :func:`tracking_stats` (CV units).
    units
        Unit of every CSV column.
    qp
        QP statistics of the MPC loops; None for controllers without a QP.
    unconstrained_input
        Per input of the MPC loops, the unconstrained optimum; None without MPC loops.
    step_response
        Per CV (and ``psi_rad`` with a heading loop), the metrics of each setpoint step.
    path_error_m, altitude_error_m
        With guidance: the distance to the reference polyline and the altitude error over the
        active path, after the capture and before the mission's completion
        (:mod:`flightsim.results.mission`), m.
    cross_track_m, vertical_track_m
        With guidance: the horizontal and vertical errors against the active segment of the
        reference path over the same samples, m.
    mission_complete_s, path_fraction_flown
        With guidance: when the path's end was passed (None if never) and the share of the
        path flown (None without guidance: the four keys are then left out of summary.json).
    fault_estimation
        Per estimated surface, the fault-step metrics (``controllers.fdd.metrics``).
    fault_estimate_error
        The largest |f̂ − f| once ``outputs.settle_s`` has passed after the start and after each
        fault (:func:`flightsim.results.flight_metrics.fault_estimate_error`).
    seed
        The run's seed when the scenario lists ``seeds`` (None otherwise: the key is then left
        out of summary.json, which stays as it was before seeds).
    fault_decisions
        Per surface of a loop with ``decisions``, its :class:`FaultDecision` (None without
        decisions: the key is then left out of summary.json).
    state_estimation
        Per loop with a Kalman filter (``state_estimator``), its NIS consistency; None when no
        loop has one (the key is then left out of summary.json).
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
    violations_by_surface: dict[str, ViolationCount] = field(default_factory=dict)
    input_clips: dict[str, int] = field(default_factory=dict)
    timing: dict[str, Timing] = field(default_factory=dict)
    engine: EngineReport | None = None
    tracking_error: dict[str, TrackingError] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    qp: QPSummary | None = None
    unconstrained_input: dict[str, UnconstrainedInput] | None = None
    step_response: dict[str, tuple[StepMetrics, ...]] = field(default_factory=dict)
    path_error_m: ErrorStats | None = None
    altitude_error_m: ErrorStats | None = None
    fault_estimation: dict[str, FaultSteps] | None = None
    fault_estimate_error: FaultEstimateError | None = None
    seed: int | None = None
    fault_decisions: dict[str, FaultDecision] | None = None
    state_estimation: dict[str, FilterConsistency] | None = None
    cross_track_m: ErrorStats | None = None
    vertical_track_m: ErrorStats | None = None
    mission_complete_s: float | None = None
    path_fraction_flown: float | None = None

    @property
    def run_id(self) -> RunId:
        """The run's identity (plant, controller, seed)."""
        return RunId(self.plant, self.controller, seed=self.seed)

    @property
    def real_time_factor(self) -> float | None:
        """Simulated seconds per wall-clock second (None before the run)."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0.0 else None

    def to_json(self) -> dict[str, Any]:
        """Return the summary.json entry (``seed`` after ``controller_type`` when set)."""
        seed = {} if self.seed is None else {"seed": self.seed}
        return {
            "name": self.name,
            "plant": self.plant,
            "controller": self.controller,
            "controller_type": self.controller_type,
            **seed,
            "status": self.status.value,
            "reason": self.reason,
            "event_time_s": self.event_time_s,
            "timeseries": self.timeseries,
            "plot": self.plot,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
            "constraint_violations": self.constraint_violations,
            "violations_by_surface": {s: v.to_json()
                                      for s, v in self.violations_by_surface.items()},
            "input_clips": dict(self.input_clips),
            "timing_us_per_step": {part: t.to_json() for part, t in self.timing.items()},
            "engine": _optional(EngineReport.to_json, self.engine),
            "tracking_error": {cv: e.to_json() for cv, e in self.tracking_error.items()},
            "step_response": {cv: [m.to_json() for m in steps]
                              for cv, steps in self.step_response.items()},
            "qp": _optional(QPSummary.to_json, self.qp),
            "unconstrained_input": _optional(
                lambda d: {s: u.to_json() for s, u in d.items()}, self.unconstrained_input),
            "path_error_m": _optional(ErrorStats.to_json, self.path_error_m),
            "altitude_error_m": _optional(ErrorStats.to_json, self.altitude_error_m),
            **({} if self.path_fraction_flown is None else {
                "cross_track_m": _optional(ErrorStats.to_json, self.cross_track_m),
                "vertical_track_m": _optional(ErrorStats.to_json, self.vertical_track_m),
                "mission_complete_s": self.mission_complete_s,
                "path_fraction_flown": self.path_fraction_flown}),
            "fault_estimation": _optional(
                lambda d: {s: f.to_json() for s, f in d.items()}, self.fault_estimation),
            "fault_estimate_error": _optional(FaultEstimateError.to_json,
                                              self.fault_estimate_error),
            **({} if self.fault_decisions is None else {"fault_decisions": {
                s: d.to_json() for s, d in self.fault_decisions.items()}}),
            **({} if self.state_estimation is None else {"state_estimation": {
                loop: c.to_json() for loop, c in self.state_estimation.items()}}),
            "units": dict(self.units),
        }

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> RunSummary:
        """Read a run back from its summary.json entry (:meth:`to_json`'s mapping).

        ``real_time_factor`` is not read: it follows from ``sim_time_s`` and ``wall_time_s``.
        """
        return cls(
            name=entry["name"], plant=entry["plant"], controller=entry["controller"],
            controller_type=entry["controller_type"], seed=entry.get("seed"),
            status=RunStatus(entry["status"]),
            reason=entry["reason"], event_time_s=entry["event_time_s"],
            timeseries=entry["timeseries"], plot=entry["plot"],
            sim_time_s=entry["sim_time_s"], wall_time_s=entry["wall_time_s"],
            constraint_violations=entry["constraint_violations"],
            violations_by_surface={s: ViolationCount.from_json(v)
                                   for s, v in entry["violations_by_surface"].items()},
            input_clips=dict(entry["input_clips"]),
            timing={part: Timing.from_json(t) for part, t in entry["timing_us_per_step"].items()},
            engine=_optional(EngineReport.from_json, entry.get("engine")),
            tracking_error={cv: TrackingError.from_json(e)
                            for cv, e in entry["tracking_error"].items()},
            units=dict(entry["units"]),
            qp=_optional(QPSummary.from_json, entry["qp"]),
            unconstrained_input=_optional(
                lambda d: {s: UnconstrainedInput.from_json(u) for s, u in d.items()},
                entry["unconstrained_input"]),
            step_response={cv: tuple(StepMetrics.from_json(m) for m in steps)
                           for cv, steps in entry["step_response"].items()},
            path_error_m=_optional(ErrorStats.from_json, entry["path_error_m"]),
            altitude_error_m=_optional(ErrorStats.from_json, entry["altitude_error_m"]),
            fault_estimation=_optional(
                lambda d: {s: FaultSteps.from_json(f) for s, f in d.items()},
                entry["fault_estimation"]),
            fault_estimate_error=_optional(FaultEstimateError.from_json,
                                           entry["fault_estimate_error"]),
            fault_decisions=_optional(
                lambda d: {s: FaultDecision.from_json(f) for s, f in d.items()},
                entry.get("fault_decisions")),
            state_estimation=_optional(
                lambda d: {loop: FilterConsistency.from_json(c) for loop, c in d.items()},
                entry.get("state_estimation")),
            cross_track_m=_optional(ErrorStats.from_json, entry.get("cross_track_m")),
            vertical_track_m=_optional(ErrorStats.from_json, entry.get("vertical_track_m")),
            mission_complete_s=entry.get("mission_complete_s"),
            path_fraction_flown=entry.get("path_fraction_flown"),
        )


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
        Further top-level entries (description, seed or seeds, source, ...).
    """
    doc: dict[str, Any] = {"scenario": scenario, **(extra or {}), "finished": finished,
                           "runs": [r.to_json() for r in runs]}
    write_json(path, doc)
