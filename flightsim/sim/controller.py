"""From a scenario's controller spec and linear models to control loops that fly a plant.

A :class:`ControlLoop` connects one control law (arrays in, arrays out; from ``controllers/``)
to a plant by *names*: it picks the loop model's states out of the plant's signals and subtracts
the model's operating point (state deviations), takes the setpoints of its CVs (deviations from
trim, in the CVs' units), and writes its inputs into the plant's input vector (trim + deviation).
A :class:`Controller` holds a scenario controller's loops, runs them every ``dt_s`` (a whole
multiple of the plant's step), clips the command to the actuators' position and rate limits and
holds it between its steps. With a heading loop (thesis §5.1.2) it first turns the heading error
into the ``phi_rad`` setpoint (:class:`HeadingSetpoint`).

Controller types are registered by name in :data:`CONTROLLER_TYPES`: a builder takes the loop's
(continuous) model, the loop's settings from the scenario, ``dt_s`` and the loop's actuator
limits as deviations from the model's trim, and returns a :class:`LoopLaw`. ``lqr`` wraps
``controllers.lqr``; ``empc`` and ``impc`` are ``controllers.mpc``'s efficient and
integral-action MPCs, which take the previous applied input (rate constraints) and return
per-step diagnostics (``controllers.mpc.StepInfo``: mode, QP status, iterations, solve time,
the unconstrained optimum).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from controllers.heading import HeadingLoop, wrap_angle
from controllers.lqr import LQRController
from controllers.mpc import ActuatorLimits, EfficientMPC, IntegralMPC, StepInfo
from flightsim.errors import FlightsimError
from flightsim.plants.linearize import without_integrators
from flightsim.plants.models import LinearModel
from flightsim.scenario import (
    ControllerSpec,
    ControllerType,
    EMPCLoopSpec,
    HeadingLoopSpec,
    IMPCLoopSpec,
    LoopName,
    LoopSpec,
    LQRLoopSpec,
)
from flightsim.scenario.schema_fdd import LoopFDDSpec
from flightsim.sim.diagnosed import DiagnosedLaw
from flightsim.sim.limits import LIMIT_TOLERANCE, LimitSet
from flightsim.sim.qprecord import QPRecorder, RecordingLaw


class ControlSetupError(FlightsimError):
    """A controller that cannot be built for a plant (names that do not match, a failed design)."""


class LoopLaw(Protocol):
    """What a loop needs from a control law (the LQR adapter and the MPCs).

    ``step(x_dev, z_ref_dev, u_prev_dev) -> (u_dev, info)``: state deviation (n,), CV setpoint
    deviation (r,) and the previous *applied* input deviation (m,; after the actuator clip) in,
    the input deviation (m,) and the step's diagnostics out (``StepInfo`` for the MPCs, None for
    laws without a QP), all in the loop model's units; ``reset()`` clears its memory
    (integrators, warm starts).
    """

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray, /
             ) -> tuple[np.ndarray, StepInfo | None]:
        """Return the input deviation and the step's diagnostics."""
        ...

    def reset(self) -> None:
        """Clear the law's memory."""
        ...


class LawBuilder(Protocol):
    """Builds a loop's law: ``(model, spec, dt_s, limits=None) -> LoopLaw``.

    ``model`` is the loop's continuous model, ``spec`` its settings, ``dt_s`` the controller's
    sampling time and ``limits`` the loop's actuator limits as deviations from the model's
    ``u0`` (:func:`loop_limits`). Without limits an MPC is built without constraints (enough
    for its gains and closed-loop poles, which do not depend on them).
    """

    def __call__(self, model: LinearModel, spec: LoopSpec, dt_s: float,
                 limits: ActuatorLimits | None = None, /) -> LoopLaw:
        """Return the law."""
        ...

#: Controller types by name; each entry builds one loop's law.
CONTROLLER_TYPES: dict[ControllerType, LawBuilder] = {}


def register(kind: ControllerType) -> Callable[[LawBuilder], LawBuilder]:
    """Register a builder for controller type ``kind`` (decorator)."""
    def add(builder: LawBuilder) -> LawBuilder:
        CONTROLLER_TYPES[kind] = builder
        return builder
    return add


class FeedbackLaw:
    """Adapter for a law ``step(x_dev, z_ref_dev) -> u_dev`` that needs no previous input (LQR).

    Parameters
    ----------
    inner
        The law (``step`` and ``reset``).
    """

    def __init__(self, inner: Any) -> None:
        self.inner = inner

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray, /
             ) -> tuple[np.ndarray, StepInfo | None]:
        """Return the inner law's input; no diagnostics."""
        return self.inner.step(x_dev, z_ref_dev), None

    def reset(self) -> None:
        """Reset the inner law."""
        self.inner.reset()


def loop_limits(model: LinearModel, limits: LimitSet) -> ActuatorLimits:
    """Return a loop's actuator limits as deviations from its model's trim inputs ``u0``.

    Positions: [min − u0, max − u0] of the plant's absolute limits (already narrowed by the
    scenario's ``limits`` and, on JSBSim, by the actuators); rates: ±rate_max_per_s.
    """
    lim = limits.select(model.inputs)
    u0 = np.asarray(model.u0, dtype=float)
    return ActuatorLimits.from_values(model.inputs, lim.min - u0, lim.max - u0,
                                      -lim.rate_max_per_s, lim.rate_max_per_s)


def cv_selector(model: LinearModel, cvs: Sequence[str]) -> np.ndarray:
    """Return the (r, n) matrix that picks the CVs (state names) out of the model's state."""
    sel = np.zeros((len(cvs), model.n_states))
    for i, cv in enumerate(cvs):
        sel[i, model.state_index(cv)] = 1.0
    return sel


@register(ControllerType.LQR)
def build_lqr(model: LinearModel, spec: LoopSpec, dt_s: float,
              limits: ActuatorLimits | None = None, /) -> LoopLaw:
    """Build a discrete LQR on ``model`` at ``dt_s`` (ZOH), with integral action if asked."""
    if not isinstance(spec, LQRLoopSpec):
        raise ControlSetupError(f"lqr: expected LQR loop settings, got {type(spec).__name__}")
    disc = model.discretize(dt_s)
    integral = [spec.cvs.index(cv) for cv in spec.integral_cvs]
    q_i = np.diag(spec.Q_integral) if integral else None
    try:
        inner = LQRController(disc.A, disc.B, cv_selector(model, spec.cvs),
                              np.diag(spec.Q), np.diag(spec.R), dt_s=dt_s,
                              integral_cvs=integral, Q_i=q_i)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} LQR design failed: {exc}") from exc
    return FeedbackLaw(inner)


@register(ControllerType.EMPC)
def build_empc(model: LinearModel, spec: LoopSpec, dt_s: float,
               limits: ActuatorLimits | None = None, /) -> LoopLaw:
    """Build the efficient MPC (thesis §2.3) on the continuous ``model``, CVs picked by name."""
    if not isinstance(spec, EMPCLoopSpec):
        raise ControlSetupError(f"empc: expected efficient-MPC loop settings, got "
                                f"{type(spec).__name__}")
    try:
        return EfficientMPC(model.A, model.B, np.eye(model.n_states), cv_selector(model, spec.cvs),
                            horizons_s=spec.horizons_s, Q=np.diag(spec.Q), R=np.diag(spec.R),
                            dT=dt_s, limits=limits if spec.constrained else None,
                            solver=spec.solver.value,
                            solver_options=spec.solver_options.as_kwargs())
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} efficient MPC design failed: {exc}") from exc


@register(ControllerType.IMPC)
def build_impc(model: LinearModel, spec: LoopSpec, dt_s: float,
               limits: ActuatorLimits | None = None, /) -> LoopLaw:
    """Build the integral-action MPC (thesis §2.4) on ``model`` discretised at ``dt_s``."""
    if not isinstance(spec, IMPCLoopSpec):
        raise ControlSetupError(f"impc: expected integral-action MPC loop settings, got "
                                f"{type(spec).__name__}")
    try:
        return IntegralMPC.from_continuous(
            model.A, model.B, np.eye(model.n_states), cv_selector(model, spec.cvs), dT=dt_s,
            n_p=spec.n_p, n_c=spec.n_c, Q=np.diag(spec.Q), R=np.diag(spec.R),
            limits=limits if spec.constrained else None, solver=spec.solver.value,
            solver_options=spec.solver_options.as_kwargs())
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} integral-action MPC design failed: "
                                f"{exc}") from exc


def _has_fdd(fdd: LoopFDDSpec) -> bool:
    return fdd.estimator is not None or fdd.reconfiguration != "off" or bool(fdd.excitation)


def _is_heading(name: str) -> bool:
    return name.startswith("psi")


@dataclass
class ControlLoop:
    """One control loop wired to a plant by signal and input names.

    Attributes
    ----------
    name
        Loop name.
    law
        The control law, in the loop model's deviation coordinates.
    cvs
        The loop's CVs (state names).
    cv_index
        Index of each CV in the loop model's state vector.
    state_index
        Index in the plant's signal vector of each model state.
    x0
        Model operating point (absolute state values the deviations are taken about).
    wrap
        Per state: angle deviations wrapped to (−π, π] (headings).
    input_index
        Index in the plant's input vector of each model input.
    u0
        Model operating point of the inputs (absolute).
    qp
        Whether the law is an MPC that reports QP diagnostics (``StepInfo``) every step.
    solver
        The MPC's dual QP solver (``""`` for other laws).
    diagnosed
        The law's fault-diagnosis wrapper when the loop has an estimator, a reconfiguration or
        a dither (``law`` is then that wrapper), else None.
    """

    name: LoopName
    law: LoopLaw
    cvs: tuple[str, ...]
    cv_index: np.ndarray
    state_index: np.ndarray
    x0: np.ndarray
    wrap: np.ndarray
    input_index: np.ndarray
    u0: np.ndarray
    qp: bool = False
    solver: str = ""
    diagnosed: DiagnosedLaw | None = None

    def state_deviation(self, signals: np.ndarray) -> np.ndarray:
        """Return the model-state deviation from the plant signals (headings wrapped)."""
        dx = signals[self.state_index] - self.x0
        if self.wrap.any():
            dx[self.wrap] = np.pi - np.mod(np.pi - dx[self.wrap], 2.0 * np.pi)
        return dx

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray, u_applied: np.ndarray
                ) -> tuple[np.ndarray, StepInfo | None]:
        """Return the loop's absolute input command (model input order) and its diagnostics.

        ``u_applied`` is the plant's previous applied input vector (absolute, plant order).
        """
        u_prev_dev = u_applied[self.input_index] - self.u0
        u_dev, info = self.law.step(self.state_deviation(signals), z_ref_dev, u_prev_dev)
        return self.u0 + u_dev, info

    @property
    def cv_trim(self) -> np.ndarray:
        """Return the CVs' operating-point values (absolute), CV order."""
        return self.x0[self.cv_index]

    @property
    def cv_signal_index(self) -> np.ndarray:
        """Return the index in the plant's signal vector of each CV."""
        return self.state_index[self.cv_index]


@dataclass
class HeadingSetpoint:
    """The heading loop as a setpoint generator for a controller's ``phi_rad`` CV.

    Attributes
    ----------
    law
        The outer loop (``controllers.heading.HeadingLoop``).
    spec
        Its scenario settings (the ψ_ref schedule, deviation from the trim heading).
    psi_index
        Index of ``psi_rad`` in the plant's signals.
    phi_cv
        Index of ``phi_rad`` in the controller's CVs.
    psi_trim_rad
        Trim heading (set by :meth:`Controller.reset` from the trim signals), rad.
    """

    law: HeadingLoop
    spec: HeadingLoopSpec
    psi_index: int
    phi_cv: int
    psi_trim_rad: float = 0.0

    def psi_ref_dev(self, t_s: float) -> float:
        """Return ψ_ref at ``t_s`` as a deviation from the trim heading, rad."""
        return self.spec.psi_setpoints.value_at(t_s)

    def phi_setpoint(self, t_s: float, signals: np.ndarray) -> float:
        """Return the φ setpoint deviation for the measured ``signals`` at ``t_s``, rad."""
        psi_dev = wrap_angle(float(signals[self.psi_index]) - self.psi_trim_rad)
        return self.law.step(self.psi_ref_dev(t_s), psi_dev)


class Controller:
    """A scenario controller: its loops, run every ``dt_s``, limits applied, command held.

    Parameters
    ----------
    name
        Controller name (from the scenario).
    dt_s
        Sampling time, seconds.
    loops
        The loops; together they may drive any subset of the plant's inputs (the rest hold trim).
    limits
        Actuator limits of the plant's inputs, in the plant's input order.
    u_trim
        Absolute trim inputs of the plant (plant input order).
    heading
        The heading loop that generates the ``phi_rad`` setpoint, or None.

    Attributes
    ----------
    infos
        Diagnostics of the last step, one entry per loop (None for laws without a QP).
    """

    def __init__(self, name: str, dt_s: float, loops: Sequence[ControlLoop], limits: LimitSet,
                 u_trim: np.ndarray, heading: HeadingSetpoint | None = None) -> None:
        self.name = name
        self.dt_s = dt_s
        self.loops = tuple(loops)
        self.limits = limits
        self.u_trim = np.asarray(u_trim, dtype=float).copy()
        self.heading = heading
        self.cvs = tuple(cv for loop in self.loops for cv in loop.cvs)
        #: Operating-point (trim) values of :attr:`cvs`, absolute.
        self.cv_trim = (np.concatenate([loop.cv_trim for loop in self.loops]) if self.cvs
                        else np.zeros(0))
        self.u_applied = self.u_trim.copy()
        self.infos: list[StepInfo | None] = [None] * len(self.loops)
        self._recorder: QPRecorder | None = None

    @property
    def qp_loops(self) -> tuple[ControlLoop, ...]:
        """The loops whose laws report QP diagnostics (the MPC loops)."""
        return tuple(loop for loop in self.loops if loop.qp)

    def reset(self, trim_signals: np.ndarray | None = None) -> None:
        """Clear every law's memory; the held command returns to trim.

        ``trim_signals`` (the plant's signals at trim) give the heading loop its trim heading.
        """
        for loop in self.loops:
            loop.law.reset()
        self.u_applied = self.u_trim.copy()
        self.infos = [None] * len(self.loops)
        if self.heading is not None:
            self.heading.law.reset()
            if trim_signals is not None:
                self.heading.psi_trim_rad = float(trim_signals[self.heading.psi_index])

    def setpoints(self, t_s: float, scheduled: np.ndarray, signals: np.ndarray) -> np.ndarray:
        """Return the CV setpoint deviations: the schedules, with φ from the heading loop."""
        if self.heading is None:
            return scheduled
        z_ref = scheduled.copy()
        z_ref[self.heading.phi_cv] = self.heading.phi_setpoint(t_s, signals)
        return z_ref

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray, t_s: float = 0.0
                ) -> np.ndarray:
        """Return the raw (unclipped) absolute command for all plant inputs.

        Parameters
        ----------
        signals
            Plant signals as the controller sees them (measured).
        z_ref_dev
            Setpoint deviations of :attr:`cvs`, in order.
        t_s
            Simulated time (only used to label recorded QPs).
        """
        if self._recorder is not None:
            self._recorder.t_s = t_s
        u = self.u_applied.copy()
        start = 0
        for i, loop in enumerate(self.loops):
            r = len(loop.cvs)
            u[loop.input_index], self.infos[i] = loop.command(
                signals, z_ref_dev[start:start + r], self.u_applied)
            start += r
        return u

    def apply(self, u_cmd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clip a command to the limits, hold it, and return (applied, clipped-per-input).

        A change below :data:`~flightsim.sim.limits.LIMIT_TOLERANCE` (round-off of a command the
        MPC already kept inside the limits) does not count as a clip.
        """
        u = self.limits.clip(u_cmd, self.u_applied, self.dt_s)
        clipped = np.abs(u - u_cmd) > LIMIT_TOLERANCE
        self.u_applied = u
        return u, clipped

    def record_qps(self, run: str) -> QPRecorder:
        """Start recording every QP the MPC loops solve (for ``qp-check``); return the recorder.

        Only loops with a constrained MPC record. Call before flying; recording stays on.
        """
        recorder = QPRecorder(run=run)
        for loop in self.qp_loops:
            mpc = loop.diagnosed.mpc if loop.diagnosed is not None else loop.law
            if getattr(mpc, "constraints", None) is None:
                continue  # unconstrained law: it never solves a QP
            kind = "impc" if isinstance(mpc, IntegralMPC) else "empc"
            law = RecordingLaw(mpc, recorder, loop=loop.name.value, solver=loop.solver,
                               controller_type=kind)
            if loop.diagnosed is not None:
                loop.diagnosed.law = law
            else:
                loop.law = law
        self._recorder = recorder
        return recorder


def build_controller(spec: ControllerSpec, models: Mapping[LoopName, LinearModel],
                     signal_names: Sequence[str], input_names: Sequence[str], limits: LimitSet,
                     u_trim: np.ndarray, heading: HeadingLoopSpec | None = None,
                     input_latency_s: float = 0.0) -> Controller:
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

    Raises
    ------
    ControlSetupError
        When a loop's model names a state or input the plant does not have, or a design fails.
    """
    builder = CONTROLLER_TYPES.get(spec.type)
    if builder is None:
        raise ControlSetupError(f"no builder registered for controller type {spec.type.value!r}")
    loops = []
    for loop_spec in spec.loops:
        model = models[loop_spec.loop]
        mpc = isinstance(loop_spec, EMPCLoopSpec | IMPCLoopSpec)
        if mpc and not loop_spec.integrator_states:  # type: ignore[union-attr]
            model = without_integrators(model)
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
        law: LoopLaw = builder(model, loop_spec, spec.dt_s, limits_dev)
        diagnosed = None
        if isinstance(loop_spec, EMPCLoopSpec | IMPCLoopSpec) and _has_fdd(loop_spec.fdd):
            try:
                diagnosed = DiagnosedLaw(law, loop_spec.fdd, model, spec.dt_s, input_latency_s)
            except (ValueError, np.linalg.LinAlgError) as exc:
                raise ControlSetupError(f"{spec.name}: {loop_spec.loop.value} estimator design "
                                        f"failed: {exc}") from exc
            law = diagnosed
        loops.append(ControlLoop(
            name=loop_spec.loop,
            law=law,
            diagnosed=diagnosed,
            cvs=loop_spec.cvs,
            cv_index=np.array([model.state_index(cv) for cv in loop_spec.cvs], dtype=int),
            state_index=np.array([list(signal_names).index(s) for s in model.states]),
            x0=np.asarray(model.x0, dtype=float),
            wrap=np.array([_is_heading(s) for s in model.states]),
            input_index=np.array([list(input_names).index(u) for u in model.inputs]),
            u0=np.asarray(model.u0, dtype=float),
            qp=isinstance(loop_spec, EMPCLoopSpec | IMPCLoopSpec),
            solver=(loop_spec.solver.value
                    if isinstance(loop_spec, EMPCLoopSpec | IMPCLoopSpec) else ""),
        ))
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
            spec=heading, psi_index=list(signal_names).index("psi_rad"),
            phi_cv=cvs.index("phi_rad"))
    return controller
