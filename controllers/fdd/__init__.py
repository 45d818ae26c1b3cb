"""Fault detection and diagnosis: observers and actuator loss-of-effectiveness estimation.

Plain numpy/scipy, arrays in and arrays out, deviations from trim, discrete time at the
controller's dT (thesis §2.6, chapter 3, ERRATA "Observers and fault estimation", TSKF.md):

- :mod:`~controllers.fdd.disturbance`: offset-free disturbance observer and setpoint correction
  (eq. 40–49);
- :mod:`~controllers.fdd.observer_bank`: Walcott–Zak observer bank (eq. 51–56);
- :mod:`~controllers.fdd.loe`: moving-window FFT LOE estimate (eq. 57);
- :mod:`~controllers.fdd.estimator`: the runner's calling convention, bank + LOE composed;
- :mod:`~controllers.fdd.reconfigure`: efficient-MPC reconfiguration (eq. 58);
- :mod:`~controllers.fdd.tskf`: two-stage Kalman filter baseline and its augmented twin;
- :mod:`~controllers.fdd.metrics`: detection delay, settling, final error, false alarms.
"""

from __future__ import annotations

from controllers.fdd.disturbance import DisturbanceEstimate, DisturbanceObserver
from controllers.fdd.estimator import FaultEstimate, FaultEstimator, ObserverBankEstimator
from controllers.fdd.loe import LOEEstimate, LOEEstimator, loe_from_signals
from controllers.fdd.metrics import fault_estimation_summary, loe_metrics
from controllers.fdd.observer_bank import BankEstimate, ObserverBank
from controllers.fdd.reconfigure import (
    Reconfiguration,
    reconfigure,
    reconfigured_input,
    reconfigured_input_from_loe,
    scaled_input,
)
from controllers.fdd.tskf import AugmentedKalmanFilter, TwoStageKalmanFilter

__all__ = [
    "AugmentedKalmanFilter",
    "BankEstimate",
    "DisturbanceEstimate",
    "DisturbanceObserver",
    "FaultEstimate",
    "FaultEstimator",
    "LOEEstimate",
    "LOEEstimator",
    "ObserverBank",
    "ObserverBankEstimator",
    "Reconfiguration",
    "TwoStageKalmanFilter",
    "fault_estimation_summary",
    "loe_from_signals",
    "loe_metrics",
    "reconfigure",
    "reconfigured_input",
    "reconfigured_input_from_loe",
    "scaled_input",
]
