"""A loop law fed by a Kalman filter: the law sees x̂, not the measurement.

:class:`EstimatedLaw` sits in front of a loop's law (an MPC, or the MPC already wrapped by its
fault diagnosis, :class:`~flightsim.sim.diagnosed.DiagnosedLaw`). At every controller step it

1. gives the filter the measured state deviation y[k] (C = I) and the input applied d samples
   before the latest one (d = ``input_delay_samples``: JSBSim's one-frame input latency, as the
   fault estimators), and counts the innovation's NIS;
2. with ``offset_free`` uses the disturbance estimate d̂: an output disturbance (one per CV)
   moves the setpoint to R − d̂ (thesis eq. 49); an input disturbance shifts the efficient
   MPC's unconstrained optimum by −d̂ before its constraints (as eq. 58 shifts it by the
   estimated shortfall), so the plant receives u + d − d̂;
3. runs the law on x̂[k|k]. A fault-diagnosed law gets x̂ as the state its law sees, and its
   estimator (observer bank, TSKF) gets x̂ too (``diagnosis: estimate``) or the raw y[k]
   (``diagnosis: measurement``).
"""

from __future__ import annotations

import time
from collections import deque
from typing import Any

import numpy as np

from controllers.estimation import KalmanEstimate, NISTally, SteadyStateKalmanFilter
from controllers.mpc import StepInfo
from flightsim.sim.diagnosed import DiagnosedLaw


class EstimatedLaw:
    """A loop law whose state is the Kalman filter's estimate (module notes).

    Parameters
    ----------
    law
        The law (``step(x_dev, z_ref_dev, u_prev_dev[, u_reconf=])``, ``reset()``), or a
        :class:`DiagnosedLaw`.
    kalman
        The loop's filter (on the loop model, all states measured).
    delay_samples
        Samples by which the input given to the filter lags the applied one.
    shift_input
        Shift the (efficient MPC's) unconstrained optimum by −d̂ (input disturbance states).
    shift_setpoint
        Move the setpoint to R − d̂ (output disturbance states, one per CV in CV order).
    diagnosis_sees_estimate
        A diagnosed law's estimator is given x̂ (True) or the measurement.
    leading_disturbances
        How many of d̂'s leading entries are the input (m) or output (r, CV order)
        disturbances the shifts use; state disturbances follow them and are not used.

    Attributes
    ----------
    nis
        The innovations' NIS statistics of the flight so far.
    last
        The filter's latest estimate (None before the first step).
    estimator_ns
        Wall time of the filter at each step, ns.
    """

    def __init__(self, law: Any, kalman: SteadyStateKalmanFilter, *, delay_samples: int = 0,
                 shift_input: bool = False, shift_setpoint: bool = False,
                 diagnosis_sees_estimate: bool = True, leading_disturbances: int = 0) -> None:
        if shift_input and shift_setpoint:
            raise ValueError("shift the input or the setpoint by d̂, not both")
        self.law = law
        self.kalman = kalman
        self.m = kalman.m
        self._delay = int(delay_samples)
        self._past: deque[np.ndarray] = deque(maxlen=self._delay + 1)
        self._shift_input = shift_input
        self._shift_setpoint = shift_setpoint
        self._n_lead = int(leading_disturbances)
        self._diag_estimate = diagnosis_sees_estimate
        self.nis = NISTally(kalman.p)
        self.last: KalmanEstimate | None = None
        self.estimator_ns: list[int] = []

    def reset(self) -> None:
        """Reset the law, the filter and the statistics."""
        self.law.reset()
        self.kalman.reset()
        self.nis.reset()
        self.last = None
        self.estimator_ns = []
        self._past.clear()

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray, /
             ) -> tuple[np.ndarray, StepInfo | None]:
        """Filter the measured state, then run the law on x̂ (module notes)."""
        self._past.append(np.array(u_prev_dev, dtype=float))
        u_est = self._past[0] if len(self._past) > self._delay else np.zeros(self.m)
        t0 = time.perf_counter_ns()
        est = self.kalman.step(x_dev, u_est)
        self.estimator_ns.append(time.perf_counter_ns() - t0)
        if not np.all(np.isfinite(est.x_hat)):
            raise FloatingPointError("the Kalman filter returned a non-finite estimate")
        self.nis.add(est.nis)
        self.last = est
        lead = est.d_hat[:self._n_lead]  # the input or output disturbances (state ones follow)
        z_ref = z_ref_dev - lead if self._shift_setpoint else z_ref_dev
        if isinstance(self.law, DiagnosedLaw):
            x_diag = est.x_hat if self._diag_estimate else x_dev
            return self.law.step(x_diag, z_ref, u_prev_dev, x_law=est.x_hat,
                                 u_shift=-lead if self._shift_input else None)
        if self._shift_input:
            u, info = self.law.step(est.x_hat, z_ref, u_prev_dev, u_reconf=-lead)
        else:
            u, info = self.law.step(est.x_hat, z_ref, u_prev_dev)
        return u, info
