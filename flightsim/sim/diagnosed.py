"""A loop's fault diagnosis in the closed loop: estimator, reconfiguration and dither.

:class:`DiagnosedLaw` wraps an MPC loop law (``LoopLaw``: state deviation, setpoint and previous
applied input in, input out) with the loop's estimator (``controllers.fdd``). At every controller
step it

1. gives the estimator the measured state deviation y[k] (C = I) and the input applied since
   the previous step u[k−1], and gets x̂, f̂, the held flags and Û_f;
2. runs the law on x̂ (or on the measurement, ``feed: measurement``), with the efficient MPC's
   unconstrained optimum shifted by the reconfiguration term before its constraints (eq. 58:
   u_prev − Û_f; or −f̂ u_prev; or (1/(1 + f̂) − 1)·u_unc);
3. adds the dither, if any (the actuator clip comes after, in the controller).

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

import numpy as np

from controllers.fdd import (
    FaultEstimate,
    FaultEstimator,
    ObserverBankEstimator,
    TwoStageKalmanFilter,
    reconfigure,
)
from controllers.mpc import EfficientMPC, StepInfo
from flightsim.plants.models import LinearModel
from flightsim.scenario.schema_fdd import (
    EstimatorSpec,
    EstimatorType,
    LOESignal,
    LoopFDDSpec,
    StateFeed,
)


def build_estimator(spec: EstimatorSpec, model: LinearModel, dt_s: float) -> FaultEstimator:
    """Build a loop's estimator on ``model`` discretised at ``dt_s`` (all states measured).

    Raises
    ------
    ValueError
        When the design fails (an unstable A − LC, a singular covariance, ...).
    """
    disc = model.discretize(dt_s)
    n = model.n_states
    C = np.eye(n)
    u0 = np.asarray(model.u0, dtype=float)
    offset = u0 if spec.loe_signal is LOESignal.ABSOLUTE else None
    if spec.type is EstimatorType.TSKF:
        return TwoStageKalmanFilter(disc.A, disc.B, C, Q_x=np.diag(spec.Q_x),
                                    Q_f=np.diag(spec.Q_f), R=np.diag(spec.R),
                                    forgetting=spec.forgetting, input_offset=offset)
    return ObserverBankEstimator.design(
        disc.A, disc.B, C, np.array(spec.epsilon), ma_length=spec.ma_length,
        fft_length=spec.fft_length, min_amplitude=np.array(spec.min_amplitude),
        gain_correction=spec.gain_correction,
        lag_samples=spec.lag_samples if isinstance(spec.lag_samples, int) else 0,
        u_lag_samples=(None if isinstance(spec.lag_samples, int)
                       else np.array(spec.lag_samples)),
        bins=spec.bins, input_offset=offset, update_order=spec.update_order,
        others=spec.others, readout=spec.readout, update_every=spec.update_every,
        L=None if spec.L is None else np.array(spec.L),
        D=None if spec.D is None else np.array(spec.D),
        Q_w=None if spec.Q_w is None else np.diag(spec.Q_w),
        R_v=None if spec.R_v is None else np.diag(spec.R_v))


class DiagnosedLaw:
    """An MPC loop law with its estimator, reconfiguration and dither (see the module notes).

    Parameters
    ----------
    law
        The loop's law (``step(x_dev, z_ref_dev, u_prev_dev)``, ``reset()``).
    spec
        The loop's fault-diagnosis settings.
    model
        The loop's continuous model (its ``u0`` and input names).
    dt_s
        Controller sampling time, seconds.
    input_latency_s
        The plant's input latency (``Plant.input_latency_s``), for ``input_delay_samples: auto``.

    Attributes
    ----------
    last
        The estimate of the last step (None before the first).
    estimator_ns
        Wall time of the estimator at each step, ns.
    """

    def __init__(self, law: object, spec: LoopFDDSpec, model: LinearModel, dt_s: float,
                 input_latency_s: float = 0.0) -> None:
        self.law = law
        self.spec = spec
        self.dt_s = float(dt_s)
        self.u0 = np.asarray(model.u0, dtype=float)
        self.m = len(model.inputs)
        self.estimator = (build_estimator(spec.estimator, model, dt_s)
                          if spec.estimator is not None else None)
        self._absolute = (spec.estimator is not None
                          and spec.estimator.loe_signal is LOESignal.ABSOLUTE)
        self._feed_estimate = (spec.estimator is not None
                               and spec.estimator.feed is StateFeed.ESTIMATE)
        self._dither = [(model.inputs.index(e.input), e.amplitude, 2.0 * math.pi * e.frequency_hz)
                        for e in spec.excitation]
        chosen = spec.reconfigure_inputs or tuple(model.inputs)
        mask = np.array([name in chosen for name in model.inputs])
        self._reconf_mask = None if mask.all() else mask
        self._delay = 0
        if spec.estimator is not None:
            given = spec.estimator.input_delay_samples
            self._delay = int(round(input_latency_s / dt_s)) if given is None else given
        self._past: deque[np.ndarray] = deque(maxlen=self._delay + 1)
        if spec.reconfiguration != "off" and not isinstance(law, EfficientMPC):
            raise ValueError("reconfiguration applies to the efficient MPC only")
        #: The MPC itself (``law`` may later be wrapped, e.g. by a QP recorder).
        self.mpc = law
        self.last: FaultEstimate | None = None
        #: The input the estimator was last given (deviation, m,).
        self.last_input = np.zeros(self.m)
        self.estimator_ns: list[int] = []
        self._k = 0

    def reset(self) -> None:
        """Reset the law, the estimator and the dither clock."""
        self.law.reset()  # type: ignore[attr-defined]
        if self.estimator is not None:
            self.estimator.reset()
        self.last = None
        self.estimator_ns = []
        self._k = 0
        self._past.clear()

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray, /
             ) -> tuple[np.ndarray, StepInfo | None]:
        """Estimate, run the (reconfigured) law and add the dither; see the module notes."""
        x_ctrl = x_dev
        self._past.append(np.array(u_prev_dev, dtype=float))
        u_est = self._past[0] if len(self._past) > self._delay else np.zeros(self.m)
        if self.estimator is not None:
            self.last_input = u_est
            t0 = time.perf_counter_ns()
            est = self.estimator.step(x_dev, u_est)
            self.estimator_ns.append(time.perf_counter_ns() - t0)
            if not (np.all(np.isfinite(est.x_hat)) and np.all(np.isfinite(est.u_f_hat))):
                raise FloatingPointError("the estimator returned a non-finite estimate "
                                         "(diverged); nothing of it was sent to the plant")
            self.last = est
            if self._feed_estimate:
                x_ctrl = est.x_hat
        shift = self._reconfiguration(x_ctrl, z_ref_dev, u_est)
        if shift is not None and self._reconf_mask is not None:
            shift = np.where(self._reconf_mask, shift, 0.0)
        law = self.law
        if shift is None:
            u, info = law.step(x_ctrl, z_ref_dev, u_prev_dev)  # type: ignore[attr-defined]
        else:
            u, info = law.step(x_ctrl, z_ref_dev, u_prev_dev,  # type: ignore[attr-defined]
                               u_reconf=shift)
        if self._dither:
            u = np.array(u, dtype=float)
            t = self._k * self.dt_s
            for j, amplitude, omega in self._dither:
                u[j] += amplitude * math.sin(omega * t)
        self._k += 1
        return u, info

    def _reconfiguration(self, x: np.ndarray, z_ref: np.ndarray, u_prev: np.ndarray
                         ) -> np.ndarray | None:
        """Return the shift of the unconstrained optimum; ``u_prev`` is the input Û_f estimates.

        ``controllers.fdd.reconfigure`` on absolute deflections (u₀ added to U_unc, U_prev and
        Û_f) with ``loe_signal: absolute``, on deviations otherwise; only ``scaled`` needs the
        unconstrained optimum itself (eq. 58 and its f̂ form are a shift independent of it).
        """
        method = self.spec.reconfiguration
        est = self.last
        if method == "off" or est is None:
            return None
        offset = self.u0 if self._absolute else np.zeros(self.m)
        u_unc = offset.copy()
        if method == "scaled":
            assert isinstance(self.mpc, EfficientMPC)
            u_unc += self.mpc.qp_terms(x, z_ref)[1]
        shifted = reconfigure(method, u_unc, u_prev=u_prev + offset,
                              u_f_hat=est.u_f_hat + offset, loe_hat=est.loe)
        return np.asarray(shifted - u_unc, dtype=float)
