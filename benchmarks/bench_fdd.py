"""Per-step cost of the fault estimators (median µs of one call, CPython + numpy).

Run: ``python benchmarks/bench_fdd.py``. Each figure is the median over 4000 calls of one
``step(y, u_prev)``, the best of 7 repeats (machines are noisy: compare ratios).
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from controllers.fdd import (
    AugmentedKalmanFilter,
    LOEEstimator,
    ObserverBank,
    ObserverBankEstimator,
    TwoStageKalmanFilter,
)
from flightsim.plants.library import load_model

CALLS, REPEATS = 4000, 7


def _median_us(step, ys, us) -> float:
    best = []
    for _ in range(REPEATS):
        times = []
        for y, u in zip(ys, us, strict=True):
            start = time.perf_counter()
            step(y, u)
            times.append(time.perf_counter() - start)
        best.append(statistics.median(times))
    return min(best) * 1e6


def _systems():
    model = load_model("generic_longitudinal")
    d = model.discretize(0.05)
    yield "generic longitudinal (n=5, m=2, p=5)", d.A, d.B, model.C, (1.995, 0.018)
    rng = np.random.default_rng(0)
    A = rng.standard_normal((4, 4))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    yield "random (n=4, m=2, p=4)", A, rng.standard_normal((4, 2)), np.eye(4), (0.05, 0.05)


def _measurements(A, B, C, us):
    """Return the plant outputs under ``us`` with a 30 % loss on the first actuator."""
    x, ys = np.zeros(A.shape[0]), []
    for u in us:
        ys.append(C @ x)
        x = A @ x + B @ (np.array([0.7, 1.0]) * u)
    return ys


def main() -> None:
    """Print the table."""
    print(f"{'system':40s} {'estimator':38s} {'median µs':>10s}")
    for label, A, B, C, eps in _systems():
        n, m, p = A.shape[0], B.shape[1], C.shape[0]
        us = list(1e-2 * np.sin(np.outer(np.arange(CALLS), [0.2, 0.4])))
        ys = _measurements(A, B, C, us)
        bank = ObserverBank(A, B, C, eps)
        rows = {
            "observer bank (step)": bank.step,
            "observer bank (update only)": bank.update,
            "bank + LOE (M_v=8, M_v2=32)": ObserverBankEstimator(
                ObserverBank(A, B, C, eps),
                LOEEstimator(m, ma_length=8, fft_length=32)).step,
            "bank + LOE (M_v=40, M_v2=160)": ObserverBankEstimator(
                ObserverBank(A, B, C, eps),
                LOEEstimator(m, ma_length=40, fft_length=160)).step,
            "two-stage Kalman filter": TwoStageKalmanFilter(
                A, B, C, Q_x=1e-6 * np.eye(n), Q_f=1e-3 * np.eye(m), R=1e-6 * np.eye(p)).step,
            "augmented-state Kalman filter": AugmentedKalmanFilter(
                A, B, C, Q_x=1e-6 * np.eye(n), Q_f=1e-3 * np.eye(m), R=1e-6 * np.eye(p)).step,
        }
        for name, step in rows.items():
            print(f"{label:40s} {name:38s} {_median_us(step, ys, us):10.1f}")


if __name__ == "__main__":
    main()
