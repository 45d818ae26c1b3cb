"""A flown run as its summary.json entry: status, violations, timings, tracking, QP, metrics."""

from __future__ import annotations

from typing import TYPE_CHECKING, TypedDict

import numpy as np

from flightsim.results.metrics import StepMetrics, schedule_steps, step_metrics
from flightsim.results.summary import (
    ErrorStats,
    FaultDecision,
    FaultEstimateError,
    FaultSteps,
    FilterConsistency,
    QPStats,
    QPSummary,
    RunSummary,
    Timing,
    UnconstrainedInput,
    ViolationCount,
    tracking_stats,
)
from flightsim.sim.history import TimeHistory

if TYPE_CHECKING:
    from flightsim.scenario import Scenario
    from flightsim.sim.controller import Controller
    from flightsim.sim.limits import ActuatorLimits
    from flightsim.sim.loop import FlightRecord as Flight  # noqa: F401
    from guidance.paths import Path


def summarise(scenario: Scenario, base: RunSummary, flight: Flight, controller: Controller,
              limits: ActuatorLimits, csv_name: str | None, plot_name: str | None,
              reference_m: np.ndarray | None = None, path: Path | None = None) -> RunSummary:
    """Turn a :class:`Flight` into the run's summary entry.

    ``reference_m`` is the reference polyline and ``path`` the mission's path (with guidance).
    """
    h = flight.history
    changes = [s.last_change_s for s in scenario.setpoints] + [f.t_s for f in scenario.faults]
    if scenario.heading_loop is not None:
        changes.append(scenario.heading_loop.psi_setpoints.last_change_s)
    settled_from = max(changes, default=0.0) + scenario.outputs.settle_s
    tracked = list(controller.cvs)
    if controller.heading is not None:
        tracked.append("psi_rad")
    qp = None
    if flight.qp:  # per loop its QPStats, or the StepInfo of each of its steps
        qp = QPSummary.from_loops({loop: s if isinstance(s, QPStats) else QPStats.from_infos(s)
                                   for loop, s in flight.qp.items()})
    by_surface = {s: ViolationCount(position=int(p), rate=int(r)) for s, p, r in
                  zip(limits.names, flight.position_violations, flight.rate_violations,
                      strict=True)}
    unconstrained = None
    if flight.unconstrained is not None:
        unconstrained = {s: UnconstrainedInput.from_json(u)
                         for s, u in flight.unconstrained.items()}
    return RunSummary(
        name=base.name, plant=base.plant, controller=base.controller,
        controller_type=base.controller_type, seed=base.seed, status=flight.status,
        reason=flight.reason,
        event_time_s=flight.event_time_s, timeseries=csv_name, plot=plot_name,
        sim_time_s=float(h.t_s[-1]) if h.t_s.size else 0.0, wall_time_s=flight.wall_time_s,
        constraint_violations=int(flight.position_violations.sum()
                                  + flight.rate_violations.sum()),
        violations_by_surface=by_surface,
        input_clips={s: int(c) for s, c in zip(limits.names, flight.clips, strict=True)},
        timing=_timing(flight),
        engine=controller.engine,
        tracking_error=tracking_stats(h, tracked, settled_from),
        units=h.units,
        qp=qp,
        unconstrained_input=unconstrained,
        step_response=step_responses(scenario, controller, h),
        state_estimation=filter_consistency(controller),
        **_flight_metrics(scenario, h, reference_m, path),
    )


def filter_consistency(controller: Controller) -> dict[str, FilterConsistency] | None:
    """Return each Kalman-filtered loop's NIS statistics (None when no loop has a filter)."""
    out = {}
    for loop in controller.loops:
        if loop.estimated is None:
            continue
        nis = loop.estimated.nis
        out[loop.name] = FilterConsistency(
            measurement_dim=nis.p, steps=nis.steps,
            nis_mean=nis.mean if nis.steps else None,
            nis_inside_95=nis.share_inside if nis.steps else None,
            nis_bounds=[nis.bounds[0], nis.bounds[1]])
    return out or None


def _timing(flight: Flight) -> dict[str, Timing]:
    """Per-step wall time of the plant, the control laws, the estimators and the guidance.

    The controller's own time excludes its estimators (timed inside it, one entry per step).
    """
    own = flight.controller_ns
    est = flight.estimator_ns
    if est.size and est.size == own.size:
        own = own - est
    out = {"plant": Timing.from_ns(flight.plant_ns), "controller": Timing.from_ns(own)}
    if est.size:
        out["estimator"] = Timing.from_ns(est)
    if flight.guidance_ns.size:
        out["guidance"] = Timing.from_ns(flight.guidance_ns)
    return out


class _FlightMetrics(TypedDict, total=False):
    """The :class:`RunSummary` fields :func:`_flight_metrics` fills in (when they apply)."""

    path_error_m: ErrorStats
    altitude_error_m: ErrorStats
    cross_track_m: ErrorStats
    vertical_track_m: ErrorStats
    mission_complete_s: float | None
    path_fraction_flown: float
    fault_estimation: dict[str, FaultSteps]
    fault_estimate_error: FaultEstimateError
    fault_decisions: dict[str, FaultDecision]


def _flight_metrics(scenario: Scenario, h: TimeHistory, reference_m: np.ndarray | None,
                    path: Path | None = None) -> _FlightMetrics:
    """Path and altitude errors (with guidance) and fault-estimation metrics (with estimates)."""
    from controllers.fdd import fault_estimation_summary
    from flightsim.results.flight_metrics import fault_estimate_error, loe_surfaces, path_errors
    from flightsim.results.mission import mission_metrics

    out = _FlightMetrics()
    if reference_m is not None and scenario.guidance is not None and h.t_s.size:
        if path is None:
            errors = path_errors(h, reference_m, capture_s=scenario.guidance.capture_s)
            out["path_error_m"] = ErrorStats.from_json(errors["path_error_m"])
            out["altitude_error_m"] = ErrorStats.from_json(errors["altitude_error_m"])
        else:
            m = mission_metrics(h, path, reference_m, scenario.guidance.capture_s)
            out["path_error_m"] = ErrorStats.from_json(m.path_error_m)
            out["altitude_error_m"] = ErrorStats.from_json(m.altitude_error_m)
            out["cross_track_m"] = ErrorStats.from_json(m.cross_track_m)
            out["vertical_track_m"] = ErrorStats.from_json(m.vertical_track_m)
            out["mission_complete_s"] = m.mission_complete_s
            out["path_fraction_flown"] = m.path_fraction_flown
    surfaces = loe_surfaces(h)
    if surfaces and h.t_s.size:
        truth = np.column_stack([h[f"loe_true_{s}"] for s in surfaces])
        est = np.column_stack([h[f"loe_est_{s}"] for s in surfaces])
        until = _other_fault_times(h, surfaces)
        out["fault_estimation"] = {  # controllers/ returns plain mappings: typed here
            s: FaultSteps.from_json(m)
            for s, m in fault_estimation_summary(h.t_s, truth, est, surfaces, until).items()}
        out["fault_estimate_error"] = FaultEstimateError.from_json(
            fault_estimate_error(h, settle_s=scenario.outputs.settle_s))
    decided = [n.removeprefix("fdd_decision_") for n in h.names if n.startswith("fdd_decision_")]
    if decided and h.t_s.size:
        out["fault_decisions"] = fault_decisions(h, decided)
    return out


def fault_decisions(h: TimeHistory, surfaces: list[str]) -> dict[str, FaultDecision]:
    """Return the fault decision of every surface with an ``fdd_decision_<surface>`` column.

    The true fault of a surface: its first nonzero ``fault_<surface>`` code
    (``flightsim.sim.faults.FAULT_CODES``) when the run records them, else the first change of
    ``loe_true_<surface>`` (a loss of effectiveness).
    """
    from controllers.fdd.decision import DECISION_CODES
    from controllers.fdd.metrics import decision_metrics
    from flightsim.sim.faults import FAULT_CODES

    kinds = {v: k for k, v in FAULT_CODES.items()}
    out: dict[str, FaultDecision] = {}
    for s in surfaces:
        onset, kind = None, None
        if f"fault_{s}" in h.names:
            hit = np.flatnonzero(h[f"fault_{s}"] != 0)
            if hit.size:
                onset, kind = float(h.t_s[hit[0]]), kinds.get(int(h[f"fault_{s}"][hit[0]]))
        elif f"loe_true_{s}" in h.names:
            hit = np.flatnonzero(h[f"loe_true_{s}"] != 0.0)
            if hit.size:
                onset, kind = float(h.t_s[hit[0]]), "loe"
        metrics = decision_metrics(
            h.t_s, h[f"fdd_decision_{s}"], onset, kind, codes=DECISION_CODES,
            known=(h[f"loe_reason_{s}"] == 0) if f"loe_reason_{s}" in h.names else None)
        fault = h[f"loe_fault_{s}"] if f"loe_fault_{s}" in h.names else None
        metrics["loe_estimate"] = (None if fault is None or not np.size(fault)
                                   else float(fault[-1]))
        out[s] = FaultDecision.from_json(metrics)
    return out


def _other_fault_times(h: TimeHistory, surfaces: list[str] | tuple[str, ...]
                       ) -> dict[str, float]:
    """Return, per surface, when a fault that is no loss of effectiveness struck it.

    From the ``fault_<surface>`` truth codes (``flightsim.sim.faults.FAULT_CODES``): a stuck
    or hard-over surface keeps f_true = 0, and its f̂ is no false alarm from then on.
    """
    from flightsim.sim.faults import FAULT_CODES

    other = [FAULT_CODES[k] for k in ("stuck", "hard_over", "other")]
    out: dict[str, float] = {}
    for s in surfaces:
        if f"fault_{s}" in h.names:
            hit = np.flatnonzero(np.isin(h[f"fault_{s}"], other))
            if hit.size:
                out[s] = float(h.t_s[hit[0]])
    return out


def step_responses(scenario: Scenario, controller: Controller, h: TimeHistory
                   ) -> dict[str, tuple[StepMetrics, ...]]:
    """Return the step metrics (``results.metrics.step_metrics``) of every setpoint step.

    Per CV with a schedule (and ``psi_rad`` with a heading loop): one entry per change of the
    setpoint, measured on the absolute CV against the absolute setpoint (trim + schedule), over
    the window up to the CV's next change or the end of the run.
    """
    schedules = [(cv, scenario.setpoint(cv).steps, trim)
                 for cv, trim in zip(controller.cvs, controller.cv_trim, strict=True)]
    if controller.heading is not None:
        schedules = [x for x in schedules if x[0] != "phi_rad"]
        schedules.append(("psi_rad", controller.heading.psi_setpoints.steps,
                          controller.heading.psi_trim_rad))
    out: dict[str, tuple[StepMetrics, ...]] = {}
    if h.t_s.size < 2:
        return out
    end = float(h.t_s[-1])
    for cv, steps, trim in schedules:
        entries: list[StepMetrics] = []
        for t0, t1, before, after in schedule_steps(steps, scenario.duration_s):
            if t0 >= end:
                break
            y = h[cv]
            if cv.startswith("psi"):  # unwrap so that a heading step across ±π stays a step
                y = np.unwrap(y)
            try:
                m = step_metrics(h.t_s, y, t_step_s=t0, t_end_s=min(t1, end),
                                 setpoint_from=trim + before, setpoint_to=trim + after)
            except ValueError:
                continue
            entries.append(m)
        if entries:
            out[cv] = tuple(entries)
    return out

