"""From a validated scenario to the objects the loop flies: plants, controllers, plans, guidance.

This is the one place where the scenario schema meets the simulation: every kind of component
is built through its registry (``flightsim.scenario.registry``), and :mod:`flightsim.sim` never
sees a spec.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from controllers.fdd.decision import DecisionSettings, FaultDecider
from controllers.fdd.loe import LOEEstimator
from controllers.heading import HeadingLoop
from controllers.mpc import EfficientMPC
from flightsim.errors import FlightsimError
from flightsim.plants.aircraft import load_aircraft
from flightsim.plants.base import Plant
from flightsim.plants.linear import LinearPlant
from flightsim.plants.linearize import WindInputs, without_integrators
from flightsim.plants.models import LinearModel
from flightsim.scenario import atmosphere, state_estimator
from flightsim.scenario.controllers._common import LoopSpec
from flightsim.scenario.document import Scenario
from flightsim.scenario.fdd import LOESignal, LoopFDDSpec, ReconfigureWhen, StateFeed
from flightsim.scenario.guidance._feasibility import TrimContext
from flightsim.scenario.names import LoopName, PlantKind
from flightsim.scenario.registry import CONTROLLERS, ESTIMATORS, FAULTS, GUIDANCE, SENSORS
from flightsim.scenario.schema import ControllerSpec, HeadingLoopSpec
from flightsim.scenario.sensors.suite import actuator_noise_std
from flightsim.sim import engine
from flightsim.sim.controller import (
    Controller,
    ControlLoop,
    ControlSetupError,
    HeadingSetpoint,
    LoopLaw,
    loop_limits,
)
from flightsim.sim.diagnosed import DiagnosedLaw
from flightsim.sim.estimated import EstimatedLaw
from flightsim.sim.guided import GuidedSetpoints
from flightsim.sim.limits import ActuatorLimits, aircraft_limits
from flightsim.sim.plan import FlightPlan


@dataclass(frozen=True)
class PlantSetup:
    """What the runs on one plant kind need.

    Attributes
    ----------
    kind
        Plant kind.
    make
        Returns the plant at trim with healthy surfaces (a fresh plant or a reset one) for a
        run with the given seed: the seed of the plant's own random draws (none yet; the
        atmosphere's turbulence will take it), the run's as :func:`setup_run` gives it.
    models
        The linear model of each loop the controllers are designed on (SI, about trim).
    hardware
        Actuator limits the plant itself enforces (the aircraft's FCS on JSBSim), by surface.
    wind
        The linearisation's wind columns (for a Kalman filter's turbulence term), or None.
    """

    kind: PlantKind
    make: Callable[[int], Plant]
    models: Mapping[LoopName, LinearModel]
    hardware: ActuatorLimits | None = None
    wind: WindInputs | None = None


# --- plants -----------------------------------------------------------------------------------


def build_setups(scenario: Scenario) -> dict[PlantKind, PlantSetup | str]:
    """Build each plant kind the scenario names; a kind that cannot be built maps to its reason."""
    dt = scenario.plant_dt_s
    if scenario.model is not None:
        return {kind: _model_setup(scenario, kind) for kind in scenario.plants}
    assert scenario.aircraft is not None
    try:
        from flightsim.plants.prepare import prepare_aircraft
        from flightsim.plants.trim import TrimCondition

        data = load_aircraft(scenario.aircraft.type)
        trim = scenario.aircraft.trim
        prepared = prepare_aircraft(TrimCondition(altitude_m=trim.altitude_m,
                                                  airspeed_mps=trim.airspeed_mps,
                                                  heading_rad=trim.heading_rad), dt,
                                    aircraft=data)
    except Exception as exc:  # trim failure, JSBSim error: every run fails with the reason
        reason = f"preparing the {scenario.aircraft.type} failed: {exc}"
        return dict.fromkeys(scenario.plants, reason)
    models = {LoopName.LONGITUDINAL: prepared.lon, LoopName.LATERAL: prepared.lat}
    loe = scenario.linear_plant.loe_applies_to

    def jsbsim(seed: int) -> Plant:  # the run's seed: JSBSim draws nothing random yet
        # A newly loaded plant per run, not the prepared one reset: JSBSim's reset is not
        # bit-identical, and a run's bytes must not depend on what its process flew before.
        return prepared.plant.fresh()

    def linear(seed: int) -> Plant:  # the run's seed: the linear plant draws nothing yet
        return LinearPlant.aircraft(prepared.lon, prepared.lat, dt, loe_applies_to=loe,
                                    aircraft=data, wind=prepared.wind)

    makers = {PlantKind.JSBSIM: jsbsim, PlantKind.LINEAR: linear}
    hardware = {PlantKind.JSBSIM: aircraft_limits(data), PlantKind.LINEAR: None}
    return {kind: PlantSetup(kind, makers[kind], models, hardware[kind], wind=prepared.wind)
            for kind in scenario.plants}


def _model_setup(scenario: Scenario, kind: PlantKind) -> PlantSetup | str:
    from flightsim.plants import library

    assert scenario.model is not None and kind is PlantKind.LINEAR
    dt = scenario.plant_dt_s
    loe = scenario.linear_plant.loe_applies_to
    try:
        models = {loop: library.to_si(library.load_model(name))
                  for loop, name in scenario.model.loops}
    except FlightsimError as exc:
        return f"loading the model failed: {exc}"
    if LoopName.LOOP in models:
        only = models[LoopName.LOOP]
        return PlantSetup(kind, lambda seed: LinearPlant.from_model(only, dt,
                                                                    loe_applies_to=loe), models)
    lon, lat = models[LoopName.LONGITUDINAL], models[LoopName.LATERAL]
    alt0 = None
    if "alt_m" not in lon.states:
        alt0 = library.trim_altitude_m(dict(scenario.model.loops)[LoopName.LONGITUDINAL])
    return PlantSetup(kind, lambda seed: LinearPlant.aircraft(lon, lat, dt, alt0_m=alt0,
                                                              loe_applies_to=loe), models)


# --- controllers ------------------------------------------------------------------------------


def loop_model(spec: LoopSpec, models: Mapping[LoopName, LinearModel]) -> LinearModel:
    """Return the model a loop is designed on (without its pure integrators if so asked)."""
    model = models[spec.loop]
    return model if spec.integrator_states else without_integrators(model)


def _decider(fdd: LoopFDDSpec, estimator: object, dt_s: float, travel: np.ndarray,
             inputs: Sequence[str], actuator_std: Mapping[str, float]) -> FaultDecider | None:
    """Return the loop's fault decider (``decisions`` block), or None.

    ``actuator_std``: the surfaces' position-sensor noise (input → std), the monitor's σ_p.
    """
    d = fdd.decisions
    if d is None:
        return None
    loe = getattr(estimator, "loe", None)
    window_s = 0.0
    if isinstance(loe, LOEEstimator):  # fit the windows, with the same residual bound
        loe.max_residual = d.max_residual
        loe.fit_window = True
        window_s = (loe.fft_length + loe.ma_length) * dt_s  # the span one f̂ is taken over
    settings = DecisionSettings(
        false_alarms_per_h=d.false_alarms_per_h, min_loss=d.min_loss,
        sigma_floor=d.sigma_floor, max_residual=d.max_residual,
        every=max(1, int(round(d.interval_s / dt_s))),
        position_tolerance=tuple(float(x) for x in d.position_tolerance * travel),
        start_s=d.start_s, exclusive=d.exclusive, memory_s=d.memory_s,
        calibrate_s=d.calibrate_s,
        watch=tuple(name in d.watch for name in inputs) if d.watch else (), window_s=window_s,
        position_monitor=d.position_monitor,
        position_noise=tuple(float(actuator_std.get(name, 0.0)) for name in inputs))
    return FaultDecider(travel.size, dt_s, settings)


def _envelope(fdd: LoopFDDSpec, signal_names: Sequence[str]
              ) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the decisions' ``valid_within`` as (signal indices, limits), or None."""
    d = fdd.decisions
    if d is None or not d.valid_within:
        return None
    names = list(signal_names)
    return (np.array([names.index(s) for s, _ in d.valid_within], dtype=int),
            np.array([limit for _, limit in d.valid_within], dtype=float))


def _diagnosed(law: LoopLaw, fdd: LoopFDDSpec, model: LinearModel, dt_s: float,
               input_latency_s: float, travel: np.ndarray,
               actuator_std: Mapping[str, float],
               envelope: tuple[np.ndarray, np.ndarray] | None) -> DiagnosedLaw:
    """Wrap a loop's law with its estimator, reconfiguration, dither and fault decisions."""
    est = fdd.estimator
    estimator = None if est is None else ESTIMATORS[est.type].build(est, model, dt_s)
    decider = _decider(fdd, estimator, dt_s, travel, model.inputs, actuator_std)
    delay = 0
    if est is not None:
        given = est.input_delay_samples
        delay = int(round(input_latency_s / dt_s)) if given is None else given
    chosen = fdd.reconfigure_inputs or tuple(model.inputs)
    return DiagnosedLaw(
        law, estimator=estimator, u0=np.asarray(model.u0, dtype=float), dt_s=dt_s,
        feed_estimate=est is not None and est.feed is StateFeed.ESTIMATE,
        absolute=est is not None and est.loe_signal is LOESignal.ABSOLUTE,
        reconfiguration=fdd.reconfiguration,
        reconfigure_mask=np.array([name in chosen for name in model.inputs]),
        dither=[(model.inputs.index(e.input), e.amplitude, 2.0 * math.pi * e.frequency_hz)
                for e in fdd.excitation],
        delay_samples=delay, decider=decider,
        reconfigure_after_declaration=(fdd.decisions is not None
                                       and fdd.decisions.reconfigure is ReconfigureWhen.DECLARED),
        envelope=envelope)


def _loop(spec: ControllerSpec, loop_spec: LoopSpec, models: Mapping[LoopName, LinearModel],
          signal_names: Sequence[str], input_names: Sequence[str], limits: ActuatorLimits,
          input_latency_s: float, noise: state_estimator.NoiseContext | None = None
          ) -> ControlLoop:
    kind = CONTROLLERS[spec.type]
    model = loop_model(loop_spec, models)
    missing = [s for s in model.states if s not in signal_names]
    missing += [u for u in model.inputs if u not in input_names]
    if missing:
        raise ControlSetupError(f"{spec.name}: the {loop_spec.loop.value} model "
                                f"{model.name!r} names {', '.join(missing)}, which the plant "
                                "does not have")
    try:
        limits_dev = loop_limits(model, limits)
    except ValueError as exc:
        raise ControlSetupError(f"{spec.name}: {loop_spec.loop.value} limits: {exc}") from exc
    law: LoopLaw = kind.build(model, loop_spec, spec.dt_s, limits_dev)
    reports_qp = bool(kind.traits.get("reports_qp", False))
    diagnosed = None
    if reports_qp and loop_spec.fdd.active:
        try:
            travel = np.asarray(limits_dev.position_max - limits_dev.position_min, dtype=float)
            diagnosed = _diagnosed(law, loop_spec.fdd, model, spec.dt_s, input_latency_s,
                                   travel, noise.actuator_std if noise is not None else {},
                                   _envelope(loop_spec.fdd, signal_names))
        except (ValueError, np.linalg.LinAlgError) as exc:
            raise ControlSetupError(f"{spec.name}: {loop_spec.loop.value} estimator design "
                                    f"failed: {exc}") from exc
        law = diagnosed
    estimated = None
    kalman = getattr(loop_spec, "state_estimator", None)
    if kalman is not None:
        try:
            estimated = _estimated(law, kalman, model, loop_spec, spec.dt_s,
                                   input_latency_s, noise)
        except (ValueError, np.linalg.LinAlgError) as exc:
            raise ControlSetupError(f"{spec.name}: {loop_spec.loop.value} Kalman filter "
                                    f"design failed: {exc}") from exc
        law = estimated
    solver = getattr(loop_spec, "solver", None)
    return ControlLoop(
        name=loop_spec.loop.value,
        law=law,
        diagnosed=diagnosed,
        cvs=loop_spec.cvs,
        cv_index=np.array([model.state_index(cv) for cv in loop_spec.cvs], dtype=int),
        state_index=np.array([list(signal_names).index(s) for s in model.states]),
        x0=np.asarray(model.x0, dtype=float),
        wrap=np.array([s.startswith("psi") for s in model.states]),
        input_index=np.array([list(input_names).index(u) for u in model.inputs]),
        u0=np.asarray(model.u0, dtype=float),
        qp=reports_qp,
        solver=str(solver.value) if solver is not None else "",
        kind=kind.name,
        estimated=estimated,
    )


def _estimated(law: LoopLaw, spec: state_estimator.KalmanSpec, model: LinearModel,
               loop_spec: LoopSpec, dt_s: float, input_latency_s: float,
               noise: state_estimator.NoiseContext | None) -> EstimatedLaw:
    """Put a loop's Kalman filter in front of its law (``flightsim.sim.estimated``)."""
    cvs = loop_spec.cvs
    kf = state_estimator.design(spec, model, cvs, dt_s,
                                noise or state_estimator.NoiseContext(measurement_std={}))
    given = spec.input_delay_samples
    delay = int(round(input_latency_s / dt_s)) if given is None else given
    mpc = law.mpc if isinstance(law, DiagnosedLaw) else law
    G_u, G_r = state_estimator.law_gains(
        spec, model, cvs, mpc if isinstance(mpc, EfficientMPC) else None)
    return EstimatedLaw(
        law, kf, delay_samples=delay, input_gain=G_u, setpoint_gain=G_r,
        diagnosis_sees_estimate=spec.diagnosis is state_estimator.DiagnosisSignal.ESTIMATE,
        disturbance_names=state_estimator.disturbance_names(spec, model, cvs))


def noise_context(scenario: Scenario, setup: PlantSetup) -> state_estimator.NoiseContext:
    """Return what the scenario says about the noise its loops' Kalman filters face."""
    turbulence, airspeed = None, 0.0
    air = scenario.atmosphere
    if air is not None and air.turbulence is not None and scenario.aircraft is not None:
        trim = scenario.aircraft.trim
        turbulence, airspeed = air.turbulence.intensity(trim.altitude_m), trim.airspeed_mps
    return state_estimator.NoiseContext(
        measurement_std=state_estimator.measurement_std(scenario.noise),
        turbulence=turbulence, airspeed_mps=airspeed, wind=setup.wind,
        actuator_std=actuator_noise_std(scenario.noise))


def build_controller(spec: ControllerSpec, models: Mapping[LoopName, LinearModel],
                     signal_names: Sequence[str], input_names: Sequence[str],
                     limits: ActuatorLimits, u_trim: np.ndarray,
                     heading: HeadingLoopSpec | None = None,
                     input_latency_s: float = 0.0,
                     noise: state_estimator.NoiseContext | None = None) -> Controller:
    """Build a scenario controller for a plant.

    Parameters
    ----------
    spec
        The controller's settings from the scenario.
    models
        The continuous linear model of each loop (SI, about the plant's trim).
    signal_names, input_names
        The plant's signal and input names.
    limits
        Actuator limits of the plant's inputs (absolute).
    u_trim
        The plant's absolute trim inputs.
    heading
        The scenario's heading loop, if any (drives the ``phi_rad`` setpoint).
    input_latency_s
        The plant's input latency (for the estimators' ``input_delay_samples: auto``).
    noise
        The sensor noise and turbulence the loops' Kalman filters are designed for
        (:func:`noise_context`; None: noise-free sensors, still air).

    Raises
    ------
    ControlSetupError
        When a loop's model names a state or input the plant does not have, or a design fails.
    """
    loops = [_loop(spec, loop_spec, models, signal_names, input_names, limits, input_latency_s,
                   noise) for loop_spec in spec.loops]
    controller = Controller(spec.name, spec.dt_s, loops, limits, u_trim)
    if heading is not None:
        cvs = controller.cvs
        if "phi_rad" not in cvs or "psi_rad" not in signal_names:
            raise ControlSetupError(f"{spec.name}: the heading loop needs a phi_rad CV and a "
                                    "psi_rad plant signal")
        controller.heading = HeadingSetpoint(
            law=HeadingLoop(k_p=heading.k_p, k_i=heading.k_i, k_d=heading.k_d,
                            precompensator=heading.precompensator,
                            phi_max_rad=heading.phi_max_rad, dt_s=spec.dt_s),
            psi_setpoints=heading.psi_setpoints.schedule,
            psi_index=list(signal_names).index("psi_rad"), phi_cv=cvs.index("phi_rad"))
    return controller


def run_limits(scenario: Scenario, setup: PlantSetup, spec: ControllerSpec,
               input_names: Sequence[str]) -> ActuatorLimits:
    """Return the limits of one run's plant inputs.

    The scenario's (defaults overridden per surface, then by the controller's own ``limits``),
    narrowed by what the plant itself enforces (JSBSim's actuators), so the controller's clip
    and its MPC constraints are never wider than the hardware.
    """
    limits = scenario.limits_for(spec).select(input_names)
    return limits if setup.hardware is None else limits.intersect(setup.hardware)


def run_seed(scenario: Scenario, seed: int | None) -> int:
    """Return a run's seed: ``seed``, or (None) the scenario's single ``seed``.

    Raises
    ------
    ValueError
        For None when the scenario lists ``seeds`` (a run must say which it flies).
    """
    if seed is not None:
        return seed
    if scenario.seeds:
        raise ValueError(f"{scenario.name} lists seeds {list(scenario.seeds)}: give the run's")
    return scenario.seed


def setup_run(scenario: Scenario, setup: PlantSetup, spec: ControllerSpec,
              seed: int | None = None) -> tuple[Plant, Controller, ActuatorLimits]:
    """Make the plant and build the controller of one run; return them and the input limits.

    ``seed`` is the run's (:attr:`flightsim.ids.RunId.seed`; None: the scenario's single
    ``seed``, :func:`run_seed`), handed to the plant's maker (:attr:`PlantSetup.make`).
    """
    seed = run_seed(scenario, seed)
    plant = setup.make(seed)
    if scenario.atmosphere is not None:
        set_air = getattr(plant, "set_atmosphere", None)
        if set_air is None:
            raise ControlSetupError(f"the {plant.name} plant cannot fly in an atmosphere")
        set_air(atmosphere.for_run(scenario.atmosphere, seed))
    limits = run_limits(scenario, setup, spec, plant.input_names)
    controller = build_controller(spec, setup.models, plant.signal_names, plant.input_names,
                                  limits, plant.trim_inputs(), heading=scenario.heading_loop,
                                  input_latency_s=plant.input_latency_s,
                                  noise=noise_context(scenario, setup))
    controller.engine = engine.prepare(controller, scenario.engine)
    return plant, controller, limits


# --- the flight plan and the guidance ---------------------------------------------------------


def build_plan(scenario: Scenario, signal_names: Sequence[str], seed: int | None = None
               ) -> FlightPlan:
    """Return the flight plan of a run on a plant with ``signal_names``.

    ``seed`` is the run's (as for :func:`setup_run`); the sensor model draws from it.
    """
    seed = run_seed(scenario, seed)
    return FlightPlan(
        duration_s=scenario.duration_s,
        setpoints={sp.cv: sp.schedule for sp in scenario.setpoints},
        faults=tuple(FAULTS.of(f).build(f) for f in scenario.faults),
        sensors=SENSORS.of(scenario.noise).build(scenario.noise, signal_names, seed),
        divergence=scenario.divergence,
        disturbances=scenario.disturbances, disturbance_seed=seed,
        actuator_noise_std=actuator_noise_std(scenario.noise), actuator_seed=seed)


def build_guidance(scenario: Scenario, plant: Plant, controller: Controller
                   ) -> GuidedSetpoints | None:
    """Return the run's guidance (waypoints placed at the plant's start), or None."""
    if scenario.guidance is None:
        return None
    trim = {cv: float(v) for cv, v in zip(controller.cvs, controller.cv_trim, strict=True)}
    law = GUIDANCE.of(scenario.guidance)
    guided: GuidedSetpoints = law.build(scenario.guidance, plant.signal_names, plant.signals(),
                                        trim)
    return guided


def trim_context(scenario: Scenario) -> TrimContext:
    """Return the trim the scenario's runs start from, as the guidance is checked against it."""
    if scenario.aircraft is not None:
        trim = scenario.aircraft.trim
        return TrimContext(trim.airspeed_mps, trim.heading_rad)
    from flightsim.plants import library

    assert scenario.model is not None
    loops = dict(scenario.model.loops)
    if LoopName.LONGITUDINAL not in loops:
        return TrimContext(None)
    lon = library.to_si(library.load_model(loops[LoopName.LONGITUDINAL]))
    speed = (float(lon.x0[lon.states.index("airspeed_mps")]) if "airspeed_mps" in lon.states
             else None)
    return TrimContext(speed)


def guidance_record(scenario: Scenario) -> dict[str, object] | None:
    """Return summary.json's ``guidance`` entry: the law and its reference as flown, or None.

    With ``radius_m: auto`` it holds the radius resolved at the trim airspeed.
    """
    if scenario.guidance is None:
        return None
    law = GUIDANCE.of(scenario.guidance)
    record = law.traits.get("record")
    facts = {} if record is None else record(scenario.guidance, trim_context(scenario))
    return {"law": law.name, **facts}
