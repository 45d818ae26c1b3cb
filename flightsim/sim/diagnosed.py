"""A loop's fault diagnosis in the closed loop: estimator, reconfiguration and dither.

:class:`DiagnosedLaw` wraps an MPC loop law (``LoopLaw``: state deviation, setpoint and previous
applied input in, input out) with the loop's estimator (``controllers.fdd``). At every controller
step it

1. gives the estimator the measured state deviation y[k] (C = I) and the input applied since
   the previous step u[k−1], and gets x̂, f̂, the held flags and Û_f;
2. runs the law on x̂ (or on the measurement, ``feed: measurement``), with the efficient MPC's
   unconstrained optimum shifted by the reconfiguration term before its constraints (eq. 58:
   u_prev − Û_f; or −f̂ u_prev; or (1/(1 + f̂) − 1)·u_unc);
3. adds the dither, if any (the actuator clip comes after, in the controller); the law's
   previous input is then its own previous command, the applied one minus that dither.

With a ``decider`` (``controllers.fdd.decision.FaultDecider``, the loop's ``decisions`` block)
step 1 is followed by the fault decision on the LOE estimator's window fit (ĝ, ρ) — and, with its
actuator monitor, on the surface positions measured at this step (:meth:`observe_positions`,
told by the loop before the step) against the previous applied command —, and with
``reconfigure_after_declaration`` the reconfiguration of step 2 acts on an input only once a fault
has been declared on it (of any type: on a frozen surface eq. 58 drives the command to its limit,
which takes the surface out of the MPC's optimum and leaves the manoeuvre to the others; without
it the aileron hard-over's efficient-MPC flight loses the path, docs/fault-diagnosis.md).

With ``input_delay_samples`` d the estimator is given the input applied d samples earlier, and
eq. (58) pairs Û_f with that same input (JSBSim's response to an input starts one frame later
than the zero-order-hold model's, so at dT = plant step d = 1 lines the two up). Only the inputs
in ``reconfigure_inputs`` are reconfigured.

*Trim and the LOE on JSBSim.* JSBSim's effectiveness scales the absolute deflection,
u_eff = (1 + f)(u₀ + U), so the effective deviation is (1 + f) U + f u₀: the linear model's
B (I + diag f) U plus a constant f u₀. The observer bank's Û_f is an estimate of the effective
input itself, so it absorbs the trim part; ``loe_signal: absolute`` then takes the FFT ratio of
absolute deflections (u₀ + Û_f)/(u₀ + U) = 1 + f, where the trim part lives in the DC bin
(``bins: any``). Eq. (58) needs no change: u_prev − Û_f = −f (u₀ + u_prev) is exactly the
absolute shortfall, and "eq58_loe" and "scaled" use the absolute deflection with that setting.
The two-stage Kalman filter models the fault on its input, so with ``loe_signal: absolute`` it is
given the absolute deflection and the known trim term −B u₀ (TwoStageKalmanFilter's
``input_offset``).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Sequence

import numpy as np

from controllers.fdd import FaultEstimate, FaultEstimator, Reconfiguration, reconfigure
from controllers.fdd.decision import DECISION_CODES, Decision, FaultDecider
from controllers.fdd.loe import LOEEstimator
from controllers.mpc import EfficientMPC, StepInfo
from flightsim.sim.divergence import all_finite


class DiagnosedLaw:
    """An MPC loop law with its estimator, reconfiguration and dither (see the module notes).

    Parameters
    ----------
    law
        The loop's law (``step(x_dev, z_ref_dev, u_prev_dev)``, ``reset()``).
    estimator
        The loop's state-and-fault estimator (``controllers.fdd``), or None.
    u0
        The loop model's trim inputs (absolute), for the absolute-deflection LOE.
    dt_s
        Controller sampling time, seconds.
    feed_estimate
        The law sees the estimator's x̂ (True) or the measured state.
    absolute
        The LOE is taken on absolute deflections u₀ + U (``loe_signal: absolute``).
    reconfiguration
        ``"off"``, ``"eq58"``, ``"eq58_loe"`` or ``"scaled"`` (efficient MPC only).
    reconfigure_mask
        Per model input, whether the reconfiguration acts on it (None: all of them).
    dither
        Sinusoids added to the law's command: (input index, amplitude, angular frequency rad/s).
    delay_samples
        Samples by which the input given to the estimator lags the applied one.
    decider
        Fault decisions on the estimator's LOE window fit (needs an estimator with an ``loe``
        attribute, the observer bank's), or None.
    reconfigure_after_declaration
        The reconfiguration acts on an input only after a fault is declared on it (needs a
        decider); False: from the start, as without decisions.
    envelope
        The decisions' validity region: (plant signal indices, largest |deviation| from the
        trim signals), or None (the models always trusted); see :meth:`observe_signals`.

    Attributes
    ----------
    last
        The estimate of the last step (None before the first).
    estimator_ns
        Wall time of the estimator at each step, ns.
    decision
        The decider's output of the last step (None without a decider or before the first).
    """

    def __init__(self, law: object, *, estimator: FaultEstimator | None, u0: np.ndarray,
                 dt_s: float, feed_estimate: bool = True, absolute: bool = False,
                 reconfiguration: Reconfiguration = "off",
                 reconfigure_mask: np.ndarray | None = None,
                 dither: Sequence[tuple[int, float, float]] = (), delay_samples: int = 0,
                 decider: FaultDecider | None = None,
                 reconfigure_after_declaration: bool = False,
                 envelope: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        self.law = law
        self.dt_s = float(dt_s)
        self.u0 = np.asarray(u0, dtype=float)
        self.m = self.u0.size
        self._no_offset = np.zeros(self.m)
        self.estimator = estimator
        self.reconfiguration: Reconfiguration = reconfiguration
        self._absolute = estimator is not None and absolute
        self._feed_estimate = estimator is not None and feed_estimate
        self._dither = list(dither)
        mask = None if reconfigure_mask is None else np.asarray(reconfigure_mask, dtype=bool)
        self._reconf_mask = None if mask is None or mask.all() else mask
        self._delay = int(delay_samples) if estimator is not None else 0
        self._past: deque[np.ndarray] = deque(maxlen=self._delay + 1)
        if reconfiguration != "off" and not isinstance(law, EfficientMPC):
            raise ValueError("reconfiguration applies to the efficient MPC only")
        #: The MPC itself (``law`` may later be wrapped, e.g. by a QP recorder).
        self.mpc = law
        self.last: FaultEstimate | None = None
        #: The input the estimator was last given (deviation, m,).
        self.last_input = np.zeros(self.m)
        self.estimator_ns: list[int] = []
        self._k = 0
        #: The dither the previous applied input carried, taken off the law's previous input.
        self.previous_dither = np.zeros(self.m)
        self._dither_now = np.zeros(self.m)
        if decider is not None and not isinstance(getattr(estimator, "loe", None), LOEEstimator):
            raise ValueError("fault decisions need the observer bank's LOE window fit")
        if reconfigure_after_declaration and decider is None:
            raise ValueError("reconfiguring after a declaration needs fault decisions")
        self.decider = decider
        self._gate = reconfigure_after_declaration
        self.decision: Decision | None = None
        #: The measured surface positions of this step (deviations, m,), for the decider's
        #: actuator monitor; None until :meth:`observe_positions` is told them.
        self.positions: np.ndarray | None = None
        self.envelope = envelope
        #: The envelope's centre: the plant's signals at trim at its indices (None: not told).
        self._trim_at: np.ndarray | None = None
        #: Whether the last measured signals were within :attr:`envelope`.
        self.within_envelope = True

    def set_trim_signals(self, signals: np.ndarray) -> None:
        """Take the plant's signals at trim, the centre of :attr:`envelope`."""
        if self.envelope is not None:
            self._trim_at = np.array(signals, dtype=float)[self.envelope[0]]  # a copy

    def observe_signals(self, signals: np.ndarray) -> None:
        """Take this step's measured plant signals: inside :attr:`envelope` or not."""
        if self.envelope is None or self._trim_at is None:
            return
        idx, limit = self.envelope
        inside = np.abs(signals[idx] - self._trim_at) <= limit
        self.within_envelope = np.count_nonzero(inside) == inside.size

    @property
    def monitors_positions(self) -> bool:
        """Whether the loop's decider compares measured surface positions with the commands."""
        return self.decider is not None and self.decider.monitor is not None

    def observe_positions(self, positions_dev: np.ndarray) -> None:
        """Take this step's measured surface positions (deviations from u₀, m,)."""
        self.positions = np.asarray(positions_dev, dtype=float)

    def reset(self) -> None:
        """Reset the law, the estimator and the dither clock."""
        self.law.reset()  # type: ignore[attr-defined]
        if self.estimator is not None:
            self.estimator.reset()
        self.last = None
        self.estimator_ns = []
        self._k = 0
        self.previous_dither = np.zeros(self.m)
        self._dither_now = np.zeros(self.m)
        self._past.clear()
        if self.decider is not None:
            self.decider.reset()
        self.decision = None
        self.positions = None
        self.within_envelope = True

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray, /, *,
             x_law: np.ndarray | None = None, u_shift: np.ndarray | None = None
             ) -> tuple[np.ndarray, StepInfo | None]:
        """Estimate, run the (reconfigured) law and add the dither; see the module notes.

        ``x_law`` and ``u_shift`` come from a Kalman filter in front of the loop
        (:class:`flightsim.sim.estimated.EstimatedLaw`): the state the law sees instead of
        ``x_dev`` or x̂, and a shift of the unconstrained optimum added to the reconfiguration's.
        """
        x_ctrl = x_dev
        self._past.append(np.array(u_prev_dev, dtype=float))
        u_est = self._past[0] if len(self._past) > self._delay else np.zeros(self.m)
        if self.estimator is not None:
            self.last_input = u_est
            t0 = time.perf_counter_ns()
            est = self.estimator.step(x_dev, u_est)
            self.estimator_ns.append(time.perf_counter_ns() - t0)
            if not (all_finite(est.x_hat) and all_finite(est.u_f_hat)):
                raise FloatingPointError("the estimator returned a non-finite estimate "
                                         "(diverged); nothing of it was sent to the plant")
            self.last = est
            if self._feed_estimate:
                x_ctrl = est.x_hat
            if self.decider is not None:
                self.decision = self._decide(est, u_prev_dev)
        if x_law is not None:
            x_ctrl = x_law
        shift = self._reconfiguration(x_ctrl, z_ref_dev, u_est)
        if shift is not None and self._reconf_mask is not None:
            shift = np.where(self._reconf_mask, shift, 0.0)
        if shift is not None and self._gate and self.decision is not None:
            shift = np.where(self.decision.code != DECISION_CODES["none"], shift, 0.0)
        if u_shift is not None:
            shift = u_shift if shift is None else shift + u_shift
        law = self.law
        # the law's previous input is its own command: without the dither it added, which the
        # rate constraints would otherwise try to take back at every step (a 0.02 rad dither
        # against a 0.0138 rad rate step put the efficient MPC's lateral optimum over the rate
        # limit on 91 % of the steps); the estimator and eq. 58 keep the applied input
        u_prev_law = u_prev_dev
        if self._dither:
            self.previous_dither = self._dither_now  # dither_at(k − 1), kept from that step
            u_prev_law = u_prev_dev - self.previous_dither
        if shift is None:
            u, info = law.step(x_ctrl, z_ref_dev, u_prev_law)  # type: ignore[attr-defined]
        else:
            u, info = law.step(x_ctrl, z_ref_dev, u_prev_law,  # type: ignore[attr-defined]
                               u_reconf=shift)
        if self._dither:
            self._dither_now = self.dither_at(self._k)
            u = np.asarray(u, dtype=float) + self._dither_now
        self._k += 1
        return u, info

    @property
    def has_dither(self) -> bool:
        """Whether the loop adds a dither to its law's command."""
        return bool(self._dither)

    def dither_at(self, k: int) -> np.ndarray:
        """Return the dither added at controller step ``k`` (m,; zeros before step 0)."""
        out = np.zeros(self.m)
        if k >= 0:
            for j, amplitude, omega in self._dither:
                out[j] += amplitude * math.sin(omega * (k * self.dt_s))
        return out

    def _decide(self, est: FaultEstimate, u_prev_dev: np.ndarray) -> Decision:
        """Feed the decider the LOE estimator's window fit of this step.

        With an actuator monitor, also the measured positions and the previous applied command
        ``u_prev_dev``: the clipped command reaches a healthy surface within one step.
        """
        assert self.decider is not None
        loe = getattr(self.estimator, "loe")  # noqa: B009 (an LOEEstimator: see __init__)
        return self.decider.update(self._k * self.dt_s, gain=loe.gain, residual=loe.noise,
                                   held=est.held, mean_effective=loe.mean_effective,
                                   rms_effective=loe.rms_effective, ac_gain=loe.ac_gain,
                                   ac_residual=loe.ac_noise, loe=est.loe,
                                   position=self.positions, command=u_prev_dev,
                                   valid=self.within_envelope)

    def _reconfiguration(self, x: np.ndarray, z_ref: np.ndarray, u_prev: np.ndarray
                         ) -> np.ndarray | None:
        """Return the shift of the unconstrained optimum; ``u_prev`` is the input Û_f estimates.

        ``controllers.fdd.reconfigure`` on absolute deflections (u₀ added to U_unc, U_prev and
        Û_f) with ``loe_signal: absolute``, on deviations otherwise; only ``scaled`` needs the
        unconstrained optimum itself (eq. 58 and its f̂ form are a shift independent of it).
        """
        method = self.reconfiguration
        est = self.last
        if method == "off" or est is None:
            return None
        offset = self.u0 if self._absolute else self._no_offset
        if method == "eq58":  # reconfigure()'s sum and the difference below, without copies
            return (offset + ((u_prev + offset) - (est.u_f_hat + offset))) - offset
        u_unc = offset.copy()
        if method == "scaled":
            assert isinstance(self.mpc, EfficientMPC)
            u_unc += self.mpc.qp_terms(x, z_ref)[1]
        shifted = reconfigure(method, u_unc, u_prev=u_prev + offset,
                              u_f_hat=est.u_f_hat + offset, loe_hat=est.loe)
        return np.asarray(shifted - u_unc, dtype=float)
