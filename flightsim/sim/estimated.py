"""A loop law fed by a Kalman filter: the law sees x̂, not the measurement.

:class:`EstimatedLaw` sits in front of a loop's law (an MPC, or the MPC already wrapped by its
fault diagnosis, :class:`~flightsim.sim.diagnosed.DiagnosedLaw`). At every controller step it

1. gives the filter the measured state deviation y[k] (C = I) and the input applied d samples
   before the latest one (d = ``input_delay_samples``: JSBSim's one-frame input latency, as the
   fault estimators), and counts the innovation's NIS;
2. with ``offset_free`` uses the disturbance estimate d̂ (thesis eq. 49, ERRATA: what is
   subtracted is d̂'s effect on the CVs): the setpoint moves to R − G_r d̂ — an output
   disturbance's own value (G_r picks it), or a state-rate disturbance's predicted effect on
   each CV at its horizon (the efficient MPC's H C Γ(N_p) eᵢ) — and an input disturbance
   shifts the efficient MPC's unconstrained optimum by −G_u d̂ before its constraints (as
   eq. 58 shifts it by the estimated shortfall), so the plant receives u + d − d̂;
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
from flightsim.sim.divergence import all_finite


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
    input_gain
        G_u (m×n_d): the (efficient MPC's) unconstrained optimum is shifted by −G_u d̂; None:
        no shift.
    setpoint_gain
        G_r (r×n_d): the setpoint moves to R − G_r d̂; None: no correction.
    diagnosis_sees_estimate
        A diagnosed law's estimator is given x̂ (True) or the measurement.
    disturbance_names
        The time-history column of each disturbance state (``dhat_…``), d̂ order.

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
                 input_gain: np.ndarray | None = None, setpoint_gain: np.ndarray | None = None,
                 diagnosis_sees_estimate: bool = True,
                 disturbance_names: tuple[str, ...] = ()) -> None:
        n_d = kalman.n_d
        for gain, rows, what in ((input_gain, kalman.m, "input_gain"),
                                 (setpoint_gain, None, "setpoint_gain")):
            if gain is not None and (gain.ndim != 2 or gain.shape[1] != n_d
                                     or (rows is not None and gain.shape[0] != rows)):
                raise ValueError(f"{what} has shape {gain.shape}; it needs {n_d} columns "
                                 "(one per disturbance state)")
        if disturbance_names and len(disturbance_names) != n_d:
            raise ValueError(f"{len(disturbance_names)} disturbance names for {n_d} states")
        self.law = law
        self.kalman = kalman
        self.m = kalman.m
        self._delay = int(delay_samples)
        self._past: deque[np.ndarray] = deque(maxlen=self._delay + 1)
        self._input_gain = input_gain
        self._setpoint_gain = setpoint_gain
        self.disturbance_names = tuple(disturbance_names)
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
        if not all_finite(est.x_hat):
            raise FloatingPointError("the Kalman filter returned a non-finite estimate")
        self.nis.add(est.nis)
        self.last = est
        z_ref = (z_ref_dev if self._setpoint_gain is None
                 else z_ref_dev - self._setpoint_gain @ est.d_hat)
        shift = None if self._input_gain is None else -(self._input_gain @ est.d_hat)
        if isinstance(self.law, DiagnosedLaw):
            x_diag = est.x_hat if self._diag_estimate else x_dev
            return self.law.step(x_diag, z_ref, u_prev_dev, x_law=est.x_hat, u_shift=shift)
        if shift is not None:
            u, info = self.law.step(est.x_hat, z_ref, u_prev_dev, u_reconf=shift)
        else:
            u, info = self.law.step(est.x_hat, z_ref, u_prev_dev)
        return u, info
