"""Flying one run: the closed loop of plant, guidance, controller and estimators, step by step.

At every plant step :func:`fly` applies the faults that are due, reads the signals, stops the
flight if they diverged, and when a controller step is due: measures the signals (the plan's
sensor model), runs the guidance (when its own step is due; setpoints are held in between), the
controller (its loops' estimators and laws; with the measured surface positions when a loop's
fault decisions monitor them, ``FlightPlan.actuator_noise_std``) and the actuator clip; then it
records one row and steps the plant with the held command. A flight that diverges or fails
stops with its reason and time. Nothing non-finite is ever sent to a plant.

Faults under way (a ramp) are updated at every plant step too
(:class:`~flightsim.sim.faults.FaultTimeline`); otherwise a step only checks the next time.

The loop takes objects only (a plant, a controller, a :class:`~flightsim.sim.plan.FlightPlan`,
optional guidance); :mod:`flightsim.scenario.build` makes them from a scenario.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from controllers.mpc import StepInfo
from flightsim.plants.base import Plant
from flightsim.sim.controller import Controller
from flightsim.sim.disturbances import DisturbanceSchedule
from flightsim.sim.divergence import DivergenceCheck
from flightsim.sim.faults import FaultTimeline
from flightsim.sim.guided import GuidedSetpoints
from flightsim.sim.history import Recorder, TimeHistory
from flightsim.sim.plan import TIME_EPS_S, FlightPlan
from flightsim.sim.status import RunStatus
from flightsim.sim.tally import (
    FddRow,
    Tally,
    dhat_columns,
    dhat_values,
    estimated_inputs,
    estimator_ns,
    history_columns,
    row,
)

#: Called at every controller step with the simulated time, seconds (a progress display).
Progress = Callable[[float], object]


@dataclass
class FlightRecord:
    """The raw outcome of one flight (before it becomes a run summary).

    Attributes
    ----------
    status
        How it ended (completed, diverged, failed).
    history
        The time history, one row per plant step flown.
    reason, event_time_s
        Why and when it stopped early (None when it completed).
    wall_time_s
        Wall time of the loop, seconds.
    plant_ns, controller_ns, estimator_ns, guidance_ns
        Wall time per plant step, controller step (estimators included), estimator step and
        guidance step, nanoseconds.
    position_violations, rate_violations, clips
        Per plant input: applied inputs outside the position / rate limits, and commands the
        actuator clip changed.
    qp
        Per MPC loop, the diagnostics of each of its steps.
    unconstrained
        Per MPC input, statistics of the unconstrained optimum (None without an MPC).
    """

    status: RunStatus
    history: TimeHistory
    reason: str | None = None
    event_time_s: float | None = None
    wall_time_s: float = 0.0
    plant_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    controller_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    estimator_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    guidance_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    position_violations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    rate_violations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    clips: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    qp: dict[str, list[StepInfo]] = field(default_factory=dict)
    unconstrained: dict[str, dict[str, float | int]] | None = None


def fly(plant: Plant, controller: Controller, plan: FlightPlan,
        guided: GuidedSetpoints | None = None, progress: Progress | None = None,
        pace: Callable[[float], object] | None = None) -> FlightRecord:
    """Fly one run from the plant's current (trim) state; see the module notes for a step.

    Parameters
    ----------
    plant
        The plant at its trim point (healthy surfaces).
    controller
        The controller (reset here).
    plan
        Duration, setpoint schedules, faults, sensors and divergence limits.
    guided
        Guidance (reset here) that generates the setpoints of the CVs it commands; the others
        follow the plan's schedules.
    progress
        Told the simulated time at every controller step.
    pace
        Told the time of every plant step before it is flown, and the end time (real-time
        pacing and live streams, :mod:`flightsim.flightgear.live`; may sleep).

    Returns
    -------
    FlightRecord
        The time history and the flight's counts, timings and diagnostics.
    """
    dt = plant.dt_s
    n_steps = int(round(plan.duration_s / dt))
    every = int(round(controller.dt_s / dt))
    names, inputs = plant.signal_names, plant.input_names
    timeline = FaultTimeline(plan.faults, inputs)
    disturb = _schedule(plan, plant)
    with_dhat = bool(dhat_columns(controller))
    recorder = Recorder(history_columns(plant, controller, guided=guided is not None,
                                        fault_codes=timeline.codes.size > 0,
                                        disturbances=disturb.columns if disturb else ()),
                        n_steps + 1)
    check = DivergenceCheck(names, plan.divergence)
    schedules = [plan.setpoint(cv) for cv in controller.cvs]
    guided_slots = ([(i, cv) for i, cv in enumerate(controller.cvs) if cv in guided.commands]
                    if guided is not None else [])
    sensors = plan.sensors
    sensors.reset()
    # the surfaces' position sensors, read only for loops whose decisions monitor them
    actuator_sensors = (plan.actuator_sensors(inputs) if controller.monitors_positions
                        else None)
    positions = None
    loe = np.zeros(len(inputs) + timeline.codes.size)  # loe_true_<s>, then fault_<s>
    plant_ns = np.zeros(n_steps, dtype=np.int64)
    guidance_ns: list[int] = []
    tally = Tally(controller, len(inputs))
    estimated = estimated_inputs(controller)
    # f̂ 0 and held until estimated, then the averaged U and Û_f (and unknown, undeclared)
    fdd_values = FddRow(controller)
    fdd = fdd_values.values

    y0 = plant.signals()
    controller.reset(y0)
    if guided is not None:
        guided.reset()
    heading = controller.heading
    u = controller.u_applied.copy()
    du = np.zeros(len(inputs))
    sp = np.concatenate([controller.cv_trim, [heading.psi_trim_rad] if heading else []])
    ref = guided.active_waypoint_m if guided is not None else np.zeros(0)
    status, reason, event_t = RunStatus.COMPLETED, None, None
    wall0 = time.perf_counter()
    k, t = 0, 0.0
    try:
        for k in range(n_steps + 1):
            t = k * dt
            if pace is not None:
                pace(t)
            if timeline.due(t, TIME_EPS_S):
                timeline.advance(plant, t, TIME_EPS_S)
                loe = np.array([*(plant.get_effectiveness(s) - 1.0 for s in inputs),
                                *timeline.codes])
            y = plant.signals()
            if disturb is not None:  # the disturbance over the step from t (recorded with it)
                d_input, d_state, d_row = disturb.sample(t)
            why = check.reason(y)
            if why is not None:
                status, reason, event_t = RunStatus.DIVERGED, why, t
                if np.all(np.isfinite(y)):
                    recorder.append(t, row(y, sp, ref, u, du, plant, loe, fdd,
                                           _tail(tally, d_row if disturb else None, with_dhat)))
                break
            if k % every == 0 and k < n_steps:
                y_meas = sensors.measure(t, y)
                scheduled = np.array([s.value_at(t) for s in schedules])
                if guided is not None:
                    g0 = time.perf_counter_ns()
                    command = guided.update(t, y_meas)
                    guidance_ns.append(time.perf_counter_ns() - g0)
                    for i, cv in guided_slots:
                        scheduled[i] = command.deviations[cv]
                    ref = guided.active_waypoint_m
                z_ref = controller.setpoints(t, scheduled, y_meas)
                sp = controller.cv_trim + z_ref
                if heading is not None:
                    sp = np.append(sp, heading.psi_trim_rad + heading.psi_ref_dev(t))
                if actuator_sensors is not None:
                    positions = actuator_sensors.measure(t, plant.surface_positions())
                applied = tally.control(controller, y_meas, z_ref, inputs, t, positions)
                if isinstance(applied, str):
                    status, reason, event_t = RunStatus.FAILED, applied, t
                    break
                du = applied - u
                u = applied
                if estimated:
                    fdd = fdd_values.update()
                if progress is not None:
                    progress(t)
            recorder.append(t, row(y, sp, ref, u, du, plant, loe, fdd,
                                   _tail(tally, d_row if disturb else None, with_dhat)))
            if k == n_steps or (guided is not None and guided.passed_end(y)):
                break
            p0 = time.perf_counter_ns()
            if disturb is None:
                plant.step(u)
            else:
                if disturb.has_state_rates:
                    plant.set_state_rate_disturbance(d_state)  # type: ignore[attr-defined]
                plant.step(u + d_input)
            plant_ns[k] = time.perf_counter_ns() - p0
    except Exception as exc:  # a plant or controller error ends this flight only
        status, reason, event_t = RunStatus.FAILED, f"{type(exc).__name__}: {exc}", t
    return FlightRecord(
        status=status, history=recorder.history(), reason=reason, event_time_s=event_t,
        wall_time_s=time.perf_counter() - wall0, plant_ns=plant_ns[:k],
        controller_ns=np.array(tally.controller_ns, dtype=np.int64),
        estimator_ns=estimator_ns(controller), guidance_ns=np.array(guidance_ns, dtype=np.int64),
        position_violations=tally.position, rate_violations=tally.rate, clips=tally.clips,
        qp=tally.qp_infos(), unconstrained=tally.unconstrained(inputs) or None)


def _schedule(plan: FlightPlan, plant: Plant) -> DisturbanceSchedule | None:
    """Return the flight's disturbance schedule on ``plant`` (None without disturbances)."""
    if not plan.disturbances:
        return None
    states = tuple(getattr(plant, "state_names", ()))
    return DisturbanceSchedule(plan.disturbances, plant.input_names, states,
                               plan.disturbance_seed)


def _tail(tally: Tally, disturbance_row: np.ndarray | None, dhat: bool) -> np.ndarray:
    """Return the row's tail: MPC diagnostics, the disturbances acting, the estimates d̂."""
    if disturbance_row is None and not dhat:
        return tally.diagnostics
    parts = [tally.diagnostics]
    if disturbance_row is not None:
        parts.append(disturbance_row)
    if dhat:
        parts.append(dhat_values(tally.controller))
    return np.concatenate(parts)
