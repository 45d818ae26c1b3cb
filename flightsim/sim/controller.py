"""Control loops that fly a plant: control laws wired to it by signal and input names.

A :class:`ControlLoop` connects one control law (arrays in, arrays out; from ``controllers/``)
to a plant by *names*: it picks the loop model's states out of the plant's signals and subtracts
the model's operating point (state deviations), takes the setpoints of its CVs (deviations from
trim, in the CVs' units), and writes its inputs into the plant's input vector (trim + deviation).
A :class:`Controller` holds a controller's loops, runs them every ``dt_s`` (a whole multiple of
the plant's step), clips the command to the actuators' position and rate limits and holds it
between its steps. With a heading loop (thesis §5.1.2) it first turns the heading error into the
``phi_rad`` setpoint (:class:`HeadingSetpoint`). A loop with a ``state_estimator`` runs its law
behind a Kalman filter (:class:`~flightsim.sim.estimated.EstimatedLaw`): the law sees x̂.

The laws are built by :mod:`flightsim.scenario.build` from a scenario (each controller type is
registered in ``flightsim.scenario.controllers``), or by hand: anything with the
:class:`LoopLaw` interface flies.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from controllers.angles import wrap_angle
from controllers.heading import HeadingLoop
from controllers.mpc import ActuatorLimits, StepInfo
from flightsim.errors import FlightsimError
from flightsim.plants.models import LinearModel
from flightsim.sim.diagnosed import DiagnosedLaw
from flightsim.sim.engine import Engine, EngineReport
from flightsim.sim.estimated import EstimatedLaw
from flightsim.sim.limits import LIMIT_TOLERANCE
from flightsim.sim.plan import Schedule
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


def loop_limits(model: LinearModel, limits: ActuatorLimits) -> ActuatorLimits:
    """Return a loop's actuator limits as deviations from its model's trim inputs ``u0``.

    Positions: [min − u0, max − u0] of the plant's absolute limits (already narrowed by the
    scenario's ``limits`` and, on JSBSim, by the actuators); rates: ±rate_max_per_s.
    """
    return limits.select(model.inputs).shifted(np.asarray(model.u0, dtype=float))


def cv_selector(model: LinearModel, cvs: Sequence[str]) -> np.ndarray:
    """Return the (r, n) matrix that picks the CVs (state names) out of the model's state."""
    sel = np.zeros((len(cvs), model.n_states))
    for i, cv in enumerate(cvs):
        sel[i, model.state_index(cv)] = 1.0
    return sel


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
    kind
        The controller type that built the law (``empc``, ``impc``, ``lqr``, ...).
    estimated
        The Kalman filter in front of the law when the loop has a ``state_estimator``
        (``law`` is then that wrapper, around ``diagnosed`` if any), else None.
    fused
        The loop's one-call compiled step (:mod:`flightsim.sim.fused`, set by the compiled
        engine), or None: the loop then steps its parts.
    """

    name: str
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
    kind: str = ""
    estimated: EstimatedLaw | None = None
    fused: Any = None

    def state_deviation(self, signals: np.ndarray) -> np.ndarray:
        """Return the model-state deviation from the plant signals (headings wrapped)."""
        dx = signals[self.state_index] - self.x0
        if np.count_nonzero(self.wrap):
            dx[self.wrap] = wrap_angle(dx[self.wrap])
        return dx

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray, u_applied: np.ndarray,
                positions: np.ndarray | None = None) -> tuple[np.ndarray, StepInfo | None]:
        """Return the loop's absolute input command (model input order) and its diagnostics.

        ``u_applied`` is the plant's previous applied input vector (absolute, plant order);
        ``positions`` the measured surface positions (absolute, plant order) for a loop whose
        decisions monitor them, or None.
        """
        if self.fused is not None and self.fused.active:
            return self.fused.command(signals, z_ref_dev, u_applied)
        if self.diagnosed is not None:
            if positions is not None:
                self.diagnosed.observe_positions(positions[self.input_index] - self.u0)
            self.diagnosed.observe_signals(signals)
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
    psi_setpoints
        The heading reference ψ_ref, a deviation from the trim heading (rad).
    psi_index
        Index of ``psi_rad`` in the plant's signals.
    phi_cv
        Index of ``phi_rad`` in the controller's CVs.
    psi_trim_rad
        Trim heading (set by :meth:`Controller.reset` from the trim signals), rad.
    """

    law: HeadingLoop
    psi_setpoints: Schedule
    psi_index: int
    phi_cv: int
    psi_trim_rad: float = 0.0

    def psi_ref_dev(self, t_s: float) -> float:
        """Return ψ_ref at ``t_s`` as a deviation from the trim heading, rad."""
        return self.psi_setpoints.value_at(t_s)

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
    engine
        How the loops are stepped (set by the scenario builder; the reference until then).
    """

    def __init__(self, name: str, dt_s: float, loops: Sequence[ControlLoop], limits: ActuatorLimits,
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
        self.engine = EngineReport(Engine.REFERENCE.value)
        #: All loops and the clip in one compiled call (:mod:`flightsim.sim.fused`), or None.
        self.fused: Any = None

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
            if loop.diagnosed is not None and trim_signals is not None:
                loop.diagnosed.set_trim_signals(trim_signals)
            if loop.fused is not None:
                loop.fused.reset()
        if self.fused is not None:
            self.fused.reset()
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

    @property
    def monitors_positions(self) -> bool:
        """Whether a loop's fault decisions compare measured surface positions with commands."""
        return any(loop.diagnosed is not None and loop.diagnosed.monitors_positions
                   for loop in self.loops)

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray, t_s: float = 0.0,
                positions: np.ndarray | None = None) -> np.ndarray:
        """Return the raw (unclipped) absolute command for all plant inputs.

        Parameters
        ----------
        signals
            Plant signals as the controller sees them (measured).
        z_ref_dev
            Setpoint deviations of :attr:`cvs`, in order.
        t_s
            Simulated time (only used to label recorded QPs).
        positions
            Measured surface positions (absolute, plant input order) when
            :attr:`monitors_positions`, else None.
        """
        if self._recorder is not None:
            self._recorder.t_s = t_s
        u = self.u_applied.copy()
        start = 0
        for i, loop in enumerate(self.loops):
            r = len(loop.cvs)
            u[loop.input_index], self.infos[i] = loop.command(
                signals, z_ref_dev[start:start + r], self.u_applied, positions)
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
            mpc = (loop.diagnosed.mpc if loop.diagnosed is not None
                   else loop.estimated.law if loop.estimated is not None else loop.law)
            if getattr(mpc, "constraints", None) is None:
                continue  # unconstrained law: it never solves a QP
            law = RecordingLaw(mpc, recorder, loop=loop.name, solver=loop.solver,
                               controller_type=loop.kind)
            if loop.diagnosed is not None:
                loop.diagnosed.law = law
            elif loop.estimated is not None:
                loop.estimated.law = law
            else:
                loop.law = law
        self._recorder = recorder
        return recorder
