"""From a scenario's controller spec and linear models to control loops that fly a plant.

A :class:`ControlLoop` connects one control law (arrays in, arrays out; from ``controllers/``)
to a plant by *names*: it picks the loop model's states out of the plant's signals and subtracts
the model's operating point (state deviations), takes the setpoints of its CVs (deviations from
trim, in the CVs' units), and writes its inputs into the plant's input vector (trim + deviation).
A :class:`Controller` holds a scenario controller's loops, runs them every ``dt_s`` (a whole
multiple of the plant's step), clips the command to the actuators' position and rate limits and
holds it between its steps.

Controller types are registered by name in :data:`CONTROLLER_TYPES`: a builder takes the loop's
(continuous) model, the loop's settings from the scenario and ``dt_s`` and returns a
:class:`LoopLaw`. The MPCs (``empc``, ``impc``) register their builders the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from controllers.lqr import LQRController
from flightsim.errors import FlightsimError
from flightsim.limits import LimitSet
from flightsim.models import LinearModel
from flightsim.scenario import ControllerSpec, ControllerType, LoopName, LoopSpec, LQRLoopSpec


class ControlSetupError(FlightsimError):
    """A controller that cannot be built for a plant (names that do not match, a failed design)."""


class LoopLaw(Protocol):
    """What a loop needs from a control law (``controllers.lqr.LQRController`` and the MPCs).

    ``step(x_dev, z_ref_dev) -> u_dev``: state deviation (n,) and CV setpoint deviation (r,) in,
    input deviation (m,) out, all in the loop model's units; ``reset()`` clears its memory
    (integrators, previous inputs).
    """

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray) -> np.ndarray:
        """Return the input deviation for state deviation ``x_dev`` and setpoint ``z_ref_dev``."""
        ...

    def reset(self) -> None:
        """Clear the law's memory."""
        ...


#: Builds a loop's law from (continuous loop model, loop settings, controller dt_s).
LawBuilder = Callable[[LinearModel, LoopSpec, float], LoopLaw]

#: Controller types by name; each entry builds one loop's law.
CONTROLLER_TYPES: dict[ControllerType, LawBuilder] = {}


def register(kind: ControllerType) -> Callable[[LawBuilder], LawBuilder]:
    """Register a builder for controller type ``kind`` (decorator)."""
    def add(builder: LawBuilder) -> LawBuilder:
        CONTROLLER_TYPES[kind] = builder
        return builder
    return add


def cv_selector(model: LinearModel, cvs: Sequence[str]) -> np.ndarray:
    """Return the (r, n) matrix that picks the CVs (state names) out of the model's state."""
    sel = np.zeros((len(cvs), model.n_states))
    for i, cv in enumerate(cvs):
        sel[i, model.state_index(cv)] = 1.0
    return sel


@register(ControllerType.LQR)
def build_lqr(model: LinearModel, spec: LoopSpec, dt_s: float) -> LoopLaw:
    """Build a discrete LQR on ``model`` at ``dt_s`` (ZOH), with integral action if asked."""
    if not isinstance(spec, LQRLoopSpec):
        raise ControlSetupError(f"lqr: expected LQR loop settings, got {type(spec).__name__}")
    disc = model.discretize(dt_s)
    integral = [spec.cvs.index(cv) for cv in spec.integral_cvs]
    q_i = np.diag(spec.Q_integral) if integral else None
    try:
        law: LoopLaw = LQRController(disc.A, disc.B, cv_selector(model, spec.cvs),
                                     np.diag(spec.Q), np.diag(spec.R), dt_s=dt_s,
                                     integral_cvs=integral, Q_i=q_i)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} LQR design failed: {exc}") from exc
    return law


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

    def state_deviation(self, signals: np.ndarray) -> np.ndarray:
        """Return the model-state deviation from the plant signals (headings wrapped)."""
        dx = signals[self.state_index] - self.x0
        if self.wrap.any():
            dx[self.wrap] = np.pi - np.mod(np.pi - dx[self.wrap], 2.0 * np.pi)
        return dx

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray) -> np.ndarray:
        """Return the loop's absolute input command (model input order)."""
        return self.u0 + self.law.step(self.state_deviation(signals), z_ref_dev)

    @property
    def cv_trim(self) -> np.ndarray:
        """Return the CVs' operating-point values (absolute), CV order."""
        return self.x0[self.cv_index]

    @property
    def cv_signal_index(self) -> np.ndarray:
        """Return the index in the plant's signal vector of each CV."""
        return self.state_index[self.cv_index]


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
    """

    def __init__(self, name: str, dt_s: float, loops: Sequence[ControlLoop], limits: LimitSet,
                 u_trim: np.ndarray) -> None:
        self.name = name
        self.dt_s = dt_s
        self.loops = tuple(loops)
        self.limits = limits
        self.u_trim = np.asarray(u_trim, dtype=float).copy()
        self.cvs = tuple(cv for loop in self.loops for cv in loop.cvs)
        #: Operating-point (trim) values of :attr:`cvs`, absolute.
        self.cv_trim = (np.concatenate([loop.cv_trim for loop in self.loops]) if self.cvs
                        else np.zeros(0))
        self.u_applied = self.u_trim.copy()

    def reset(self) -> None:
        """Clear every law's memory; the held command returns to trim."""
        for loop in self.loops:
            loop.law.reset()
        self.u_applied = self.u_trim.copy()

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray) -> np.ndarray:
        """Return the raw (unclipped) absolute command for all plant inputs.

        Parameters
        ----------
        signals
            Plant signals as the controller sees them (measured).
        z_ref_dev
            Setpoint deviations of :attr:`cvs`, in order.
        """
        u = self.u_applied.copy()
        start = 0
        for loop in self.loops:
            r = len(loop.cvs)
            u[loop.input_index] = loop.command(signals, z_ref_dev[start:start + r])
            start += r
        return u

    def apply(self, u_cmd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clip a command to the limits, hold it, and return (applied, clipped-per-input)."""
        u = self.limits.clip(u_cmd, self.u_applied, self.dt_s)
        clipped = np.abs(u - u_cmd) > 0.0
        self.u_applied = u
        return u, clipped


def build_controller(spec: ControllerSpec, models: Mapping[LoopName, LinearModel],
                     signal_names: Sequence[str], input_names: Sequence[str], limits: LimitSet,
                     u_trim: np.ndarray) -> Controller:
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
        Actuator limits of the plant's inputs.
    u_trim
        The plant's absolute trim inputs.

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
        missing = [s for s in model.states if s not in signal_names]
        missing += [u for u in model.inputs if u not in input_names]
        if missing:
            raise ControlSetupError(f"{spec.name}: the {loop_spec.loop.value} model "
                                    f"{model.name!r} names {', '.join(missing)}, which the plant "
                                    "does not have")
        loops.append(ControlLoop(
            name=loop_spec.loop,
            law=builder(model, loop_spec, spec.dt_s),
            cvs=loop_spec.cvs,
            cv_index=np.array([model.state_index(cv) for cv in loop_spec.cvs], dtype=int),
            state_index=np.array([list(signal_names).index(s) for s in model.states]),
            x0=np.asarray(model.x0, dtype=float),
            wrap=np.array([_is_heading(s) for s in model.states]),
            input_index=np.array([list(input_names).index(u) for u in model.inputs]),
            u0=np.asarray(model.u0, dtype=float),
        ))
    return Controller(spec.name, spec.dt_s, loops, limits, u_trim)
