"""The scenario as frozen dataclasses: one per component, every field with its unit.

These are what :func:`flightsim.scenario.load_scenario` returns after validation; nothing here
checks values (the loader does, at the edge). ``docs/scenarios.md`` documents the YAML keys, which
are the field names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Literal

import numpy as np

from flightsim.scenario.schema_fdd import GuidanceSpec, LoopFDDSpec
from flightsim.sim.limits import ActuatorLimit

#: Tolerance when comparing a simulated time with a scheduled time, seconds.
TIME_EPS_S = 1e-9


class PlantKind(StrEnum):
    """Which plant a run flies on."""

    JSBSIM = "jsbsim"
    LINEAR = "linear"


class AircraftType(StrEnum):
    """Aircraft the JSBSim plant can fly."""

    F16 = "f16"


class ControllerType(StrEnum):
    """Controller types, each with a loop-settings parser and a builder."""

    LQR = "lqr"
    EMPC = "empc"
    """Efficient MPC (thesis §2.3): one prediction point per CV, horizons in seconds."""
    IMPC = "impc"
    """Integral-action MPC (thesis §2.4): N_p, N_c in steps, moves ΔU weighted."""


class QPSolverName(StrEnum):
    """Dual QP solvers an MPC loop can use (keys of ``controllers.qp.SOLVERS``)."""

    HILDRETH = "hildreth"
    PQP = "pqp"


class LoopName(StrEnum):
    """A control loop: the aircraft's two decoupled loops, or the one loop of a library model."""

    LONGITUDINAL = "longitudinal"
    LATERAL = "lateral"
    LOOP = "loop"


@dataclass(frozen=True)
class TrimSpec:
    """Straight-and-level trim condition.

    Attributes
    ----------
    altitude_m
        Altitude above sea level, metres.
    airspeed_mps
        True airspeed, m/s.
    """

    altitude_m: float = 3048.0
    airspeed_mps: float = 152.4


@dataclass(frozen=True)
class AircraftSpec:
    """The aircraft, trimmed and linearised on JSBSim (its lon/lat models feed the controllers).

    Attributes
    ----------
    type
        Aircraft type.
    trim
        Trim condition the runs start from and the controllers are designed at.
    """

    type: AircraftType = AircraftType.F16
    trim: TrimSpec = field(default_factory=TrimSpec)


@dataclass(frozen=True)
class ModelSpec:
    """Thesis library models flown on the linear plant, converted to SI.

    Attributes
    ----------
    loops
        ``(loop, model name)`` pairs (names are file stems in ``aircraft/thesis/``): one ``loop``
        entry (the plant's signals and inputs are the model's own), or ``longitudinal`` and
        ``lateral`` (an aircraft plant: :data:`~flightsim.plants.base.AIRCRAFT_SIGNALS`, positions
        integrated, the F-16 surfaces).
    """

    loops: tuple[tuple[LoopName, str], ...]

    @property
    def is_aircraft(self) -> bool:
        """Whether the models form an aircraft (a longitudinal and a lateral model)."""
        return any(loop is LoopName.LONGITUDINAL for loop, _ in self.loops)


@dataclass(frozen=True)
class LQRLoopSpec:
    """Settings of one LQR loop (discrete LQR at the controller's ``dt_s``).

    Attributes
    ----------
    loop
        Which loop these settings are for.
    cvs
        Controlled variables (state names of the loop's model; units in the names).
    Q
        State weights, the diagonal of Q, one per model state, in 1/(state unit)².
    R
        Input weights, the diagonal of R, one per model input, in 1/(input unit)².
    integral_cvs
        CVs with integral action (a subset of ``cvs``); empty for none.
    Q_integral
        Weights of the integrated CV errors, one per ``integral_cvs``, in 1/(CV unit · s)².
    """

    loop: LoopName
    cvs: tuple[str, ...]
    Q: tuple[float, ...]
    R: tuple[float, ...]
    integral_cvs: tuple[str, ...] = ()
    Q_integral: tuple[float, ...] = ()


@dataclass(frozen=True)
class SolverOptions:
    """Options of a dual QP solver; None keeps the solver's default (``controllers/qp``).

    Attributes
    ----------
    tol
        Convergence threshold on the largest change of a multiplier (thesis λ units; Table 5.2:
        1e-6).
    max_iter
        Iteration cap; a QP that reaches it falls back to the nearest admissible input.
    kkt_tol
        KKT residual threshold, in the units of the constraint rows (the loop's input units).
    """

    tol: float | None = None
    max_iter: int | None = None
    kkt_tol: float | None = None

    def as_kwargs(self) -> dict[str, float | int]:
        """Return the options that are set, as solver keyword arguments."""
        given = {"tol": self.tol, "max_iter": self.max_iter, "kkt_tol": self.kkt_tol}
        return {k: v for k, v in given.items() if v is not None}


@dataclass(frozen=True)
class EMPCLoopSpec:
    """Settings of one efficient-MPC loop (thesis §2.3), at the controller's ``dt_s``.

    Attributes
    ----------
    loop
        Which loop these settings are for.
    cvs
        Controlled variables (state names of the loop's model).
    horizons_s
        Prediction horizon N_pi of each CV, seconds (one per CV, in CV order).
    Q
        CV error weights, the diagonal of Q, one per CV, in 1/(CV unit)².
    R
        Input weights, the diagonal of R, one per model input, in 1/(input unit)² (the input is
        the deviation from the model's trim).
    constrained
        Position and rate constraints in the QP; False is the unconstrained law U = K E, whose
        command the actuators still clip.
    solver
        Dual QP solver.
    solver_options
        Solver options.
    integrator_states
        Keep the loop model's pure integrators (``alt_m``, ``psi_rad``); False designs the
        law and its estimator on the model without them (thesis §4.2.6 shape).
    fdd
        Estimator, reconfiguration and excitation (YAML keys ``estimator``,
        ``reconfiguration``, ``excitation`` in the loop block).
    """

    loop: LoopName
    cvs: tuple[str, ...]
    horizons_s: tuple[float, ...]
    Q: tuple[float, ...]
    R: tuple[float, ...]
    constrained: bool = True
    solver: QPSolverName = QPSolverName.HILDRETH
    solver_options: SolverOptions = field(default_factory=SolverOptions)
    integrator_states: bool = True
    fdd: LoopFDDSpec = field(default_factory=LoopFDDSpec)


@dataclass(frozen=True)
class IMPCLoopSpec:
    """Settings of one integral-action MPC loop (thesis §2.4), at the controller's ``dt_s``.

    Attributes
    ----------
    loop
        Which loop these settings are for.
    cvs
        Controlled variables (state names of the loop's model).
    n_p, n_c
        Prediction and control horizons in controller steps, 1 ≤ N_c ≤ N_p.
    Q
        CV error weights, one per CV, in 1/(CV unit)².
    R
        Move weights (ΔU per step), one per model input, in 1/(input unit)².
    constrained
        Position and rate constraints over the N_c moves; False for the unconstrained law.
    solver
        Dual QP solver.
    solver_options
        Solver options.
    integrator_states
        Keep the loop model's pure integrators (``alt_m``, ``psi_rad``); False designs the
        law and its estimator on the model without them (thesis §4.2.6 shape).
    fdd
        Estimator, reconfiguration and excitation (YAML keys ``estimator``,
        ``reconfiguration``, ``excitation`` in the loop block).
    """

    loop: LoopName
    cvs: tuple[str, ...]
    n_p: int
    n_c: int
    Q: tuple[float, ...]
    R: tuple[float, ...]
    constrained: bool = True
    solver: QPSolverName = QPSolverName.HILDRETH
    solver_options: SolverOptions = field(default_factory=SolverOptions)
    integrator_states: bool = True
    fdd: LoopFDDSpec = field(default_factory=LoopFDDSpec)


#: Settings of a loop, one dataclass per controller type.
LoopSpec = LQRLoopSpec | EMPCLoopSpec | IMPCLoopSpec


@dataclass(frozen=True)
class ControllerSpec:
    """One controller; every plant is flown with it (run name ``<plant>-<name>``).

    Attributes
    ----------
    name
        Controller name, used in run names and summary.json.
    type
        Controller type.
    dt_s
        Controller sampling time, seconds (a whole multiple of the plant's ``plant_dt_s``).
    loops
        Loop settings: ``longitudinal`` and ``lateral`` for the aircraft, ``loop`` for a model.
    limits
        Actuator limits that replace the scenario's for this controller's runs (its actuator
        clip and its MPC constraints), complete per surface named; empty for none.
    """

    name: str
    type: ControllerType
    dt_s: float
    loops: tuple[LoopSpec, ...]
    limits: tuple[ActuatorLimit, ...] = ()

    @property
    def cvs(self) -> tuple[str, ...]:
        """All CVs of all loops, loop by loop."""
        return tuple(cv for loop in self.loops for cv in loop.cvs)


@dataclass(frozen=True)
class SetpointSchedule:
    """Piecewise-constant (or piecewise-linear) setpoint of one CV, as a deviation from trim.

    Attributes
    ----------
    cv
        CV name (its unit is in the name).
    steps
        ``(t_s, value)`` pairs, time in seconds strictly increasing, value in the CV's unit. The
        value holds from ``t_s`` until the next step; before the first step it is 0.
    linear
        Interpolate linearly between the points instead (held before the first and after the
        last point; YAML ``{linear: [[t_s, value], ...]}``).
    """

    cv: str
    steps: tuple[tuple[float, float], ...]
    linear: bool = False

    def value_at(self, t_s: float) -> float:
        """Return the setpoint deviation at time ``t_s``."""
        if self.linear and self.steps:
            ts, vs = zip(*self.steps, strict=True)
            return float(np.interp(t_s, ts, vs))
        value = 0.0
        for t_step, v in self.steps:
            if t_step <= t_s + TIME_EPS_S:
                value = v
            else:
                break
        return value

    @property
    def last_change_s(self) -> float:
        """Time of the last step, seconds (0 when there is none)."""
        return self.steps[-1][0] if self.steps else 0.0


@dataclass(frozen=True)
class HeadingLoopSpec:
    """The cascaded heading-to-roll loop of thesis §5.1.2 (``controllers/heading.py``).

    It generates the ``phi_rad`` setpoint of every controller from the heading error, at each
    controller step: φ_sp = clip(N · (K_p e + K_i ∫e − K_d ψ̇), ±φ_max), e = wrap(ψ_ref − ψ).

    Attributes
    ----------
    psi_setpoints
        The heading reference ψ_ref as a deviation from the trim heading, rad (cv ``psi_rad``).
    k_p
        Proportional gain, rad of φ per rad of heading error.
    k_i
        Integral gain, rad of φ per (rad · s); 0 for the thesis's P law (eq. 114).
    k_d
        Derivative gain on the measured heading rate, rad of φ per rad/s.
    precompensator
        N, the scaling of the PID output into the φ setpoint (thesis: 7.5).
    phi_max_rad
        Largest |φ setpoint|, rad (thesis: 0.3).
    """

    psi_setpoints: SetpointSchedule
    k_p: float
    k_i: float = 0.0
    k_d: float = 0.0
    precompensator: float = 7.5
    phi_max_rad: float = 0.3


@dataclass(frozen=True)
class FaultSpec:
    """A step loss of effectiveness (thesis eq. 7): effectiveness becomes ``1 + loe`` at ``t_s``.

    Attributes
    ----------
    t_s
        Injection time, seconds.
    surface
        Surface (plant input) name.
    loe
        Loss of effectiveness f, −1 ≤ f ≤ 0 (dimensionless; −0.5 halves the surface's effect).
    """

    t_s: float
    surface: str
    loe: float


@dataclass(frozen=True)
class NoiseSpec:
    """Seeded sensor noise added to the signals the controllers see (not to the recorded truth).

    Attributes
    ----------
    measurement_std
        ``(signal, std)`` pairs: white Gaussian noise, std in the signal's unit.
    """

    measurement_std: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class DivergenceSpec:
    """When a run is stopped as diverged (besides NaN/Inf in any signal).

    Attributes
    ----------
    min_alt_m
        Altitude floor, metres above sea level.
    max_abs_alpha_rad
        Largest |angle of attack|, rad.
    min_airspeed_mps, max_airspeed_mps
        Airspeed envelope, m/s.
    """

    min_alt_m: float = 100.0
    max_abs_alpha_rad: float = 0.7
    min_airspeed_mps: float = 60.0
    max_airspeed_mps: float = 400.0


@dataclass(frozen=True)
class LinearPlantSpec:
    """Options of the linear plant.

    Attributes
    ----------
    loe_applies_to
        ``"deviation"``: a LOE scales the input deviation, B (I + diag f) U (the thesis's
        model); ``"absolute"``: it scales the absolute deflection u₀ + U, so the effective
        deviation is (1 + f) U + f u₀, as JSBSim's effectiveness does.
    """

    loe_applies_to: Literal["deviation", "absolute"] = "deviation"


@dataclass(frozen=True)
class OutputSpec:
    """What the runner writes besides the CSV time histories and summary.json.

    Attributes
    ----------
    plots
        Write a PNG per run (``--no-plots`` overrides).
    settle_s
        Seconds after the last setpoint step excluded from the "settled" tracking statistics.
    """

    plots: bool = True
    settle_s: float = 20.0


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: every plant × controller combination is one run.

    Attributes
    ----------
    name
        Scenario name; the output folder is ``<out>/<name>/``.
    description
        Free text.
    duration_s
        Simulated time per run, seconds.
    seed
        Seed of every random draw (sensor noise); each run draws from its own generator seeded
        with it, so all runs see the same noise sequence.
    plant_dt_s
        Plant integration step, seconds.
    plants
        Plants to fly.
    aircraft
        The aircraft (exactly one of ``aircraft`` and ``model`` is set).
    model
        Thesis library model(s), linear plant only.
    controllers
        Controllers to fly.
    setpoints
        Setpoint schedules; CVs without one hold 0 (trim).
    heading_loop
        The heading loop that generates the ``phi_rad`` setpoint, or None.
    guidance
        Algorithm 2 guidance that generates the setpoints of the guided CVs, or None.
    faults
        Loss-of-effectiveness steps, in time order.
    noise
        Sensor noise.
    limits
        Actuator limits of every plant input, in input order (defaults from
        :mod:`flightsim.sim.limits`, overridden per surface).
    divergence
        Divergence thresholds.
    linear_plant
        Options of the linear plant.
    outputs
        Output options.
    source
        The file it was loaded from (not part of the scenario's value).
    """

    name: str
    duration_s: float
    plants: tuple[PlantKind, ...]
    controllers: tuple[ControllerSpec, ...]
    description: str = ""
    seed: int = 0
    plant_dt_s: float = 0.01
    aircraft: AircraftSpec | None = None
    model: ModelSpec | None = None
    setpoints: tuple[SetpointSchedule, ...] = ()
    heading_loop: HeadingLoopSpec | None = None
    guidance: GuidanceSpec | None = None
    faults: tuple[FaultSpec, ...] = ()
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    limits: tuple[ActuatorLimit, ...] = ()
    divergence: DivergenceSpec = field(default_factory=DivergenceSpec)
    linear_plant: LinearPlantSpec = field(default_factory=LinearPlantSpec)
    outputs: OutputSpec = field(default_factory=OutputSpec)
    source: Path | None = field(default=None, compare=False)

    def setpoint(self, cv: str) -> SetpointSchedule:
        """Return the schedule of ``cv`` (an empty one, i.e. 0, if the scenario gives none)."""
        for schedule in self.setpoints:
            if schedule.cv == cv:
                return schedule
        return SetpointSchedule(cv, ())

    def limits_for(self, controller: ControllerSpec) -> tuple[ActuatorLimit, ...]:
        """Return the limits of every plant input for ``controller``'s runs (its overrides)."""
        overrides = {lim.surface: lim for lim in controller.limits}
        return tuple(overrides.get(lim.surface, lim) for lim in self.limits)

    @property
    def run_names(self) -> tuple[str, ...]:
        """Names of all runs, ``<plant>-<controller>``, plant by plant."""
        return tuple(f"{p.value}-{c.name}" for p in self.plants for c in self.controllers)
