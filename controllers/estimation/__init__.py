"""State estimation for the control laws: a steady-state Kalman filter with disturbance states.

Plain numpy/scipy, arrays in and arrays out, deviations from trim, discrete time at the
controller's dT:

- :mod:`~controllers.estimation.kalman`: the disturbance-augmented steady-state Kalman filter
  (thesis §2.6 eq. 40–48 and §3.1, the offset-free observer), its innovation statistics (NIS)
  and the discretisation of continuous process noise (Van Loan).
"""

from __future__ import annotations

from controllers.estimation.kalman import (
    KalmanEstimate,
    NISTally,
    SteadyStateKalmanFilter,
    discrete_process_noise,
    nis_bounds,
)

__all__ = [
    "KalmanEstimate",
    "NISTally",
    "SteadyStateKalmanFilter",
    "discrete_process_noise",
    "nis_bounds",
]
