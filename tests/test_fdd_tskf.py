"""Two-stage Kalman filter (TSKF.md) ≡ augmented-state Kalman filter, and its LOE estimate."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from controllers.fdd.tskf import AugmentedKalmanFilter, TwoStageKalmanFilter
from flightsim.plants.library import load_model

TOL = 1e-12


def _random_system(seed: int):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((4, 4))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    return A, rng.standard_normal((4, 2)), rng.standard_normal((3, 4))


def _generic():
    model = load_model("generic_longitudinal")
    d = model.discretize(0.05)
    return d.A, d.B, model.C


def _run_both(A, B, C, *, forgetting, noise, seed, steps=200):
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    kw = dict(Q_x=1e-2 * np.eye(n), Q_f=1e-3 * np.eye(m), R=noise**2 * np.eye(p),
              P_x0=0.5 * np.eye(n), P_f0=0.3 * np.eye(m), forgetting=forgetting)
    two, aug = TwoStageKalmanFilter(A, B, C, **kw), AugmentedKalmanFilter(A, B, C, **kw)
    rng = np.random.default_rng(seed)
    x, u_prev, f = np.zeros(n), np.zeros(m), np.array([-0.3, -0.6])
    worst = 0.0
    for _ in range(steps):
        y = C @ x + noise * rng.standard_normal(p)
        a, b = two.step(y, u_prev), aug.step(y, u_prev)
        for lhs, rhs in ((a.x_hat, b.x_hat), (two.f_hat, aug.f_hat), (two.P_x, aug.P_x),
                         (two.P_f, aug.P_f)):
            worst = max(worst, float(np.max(np.abs(lhs - rhs)) / (1.0 + np.max(np.abs(rhs)))))
        u_prev = rng.standard_normal(m)
        x = A @ x + B @ ((1.0 + f) * u_prev) + 0.1 * noise * rng.standard_normal(n)
    return worst, two


@pytest.mark.parametrize("forgetting", [1.0, 0.95], ids=["plain", "forgetting"])
@pytest.mark.parametrize("system", ["random_4x2x3", "generic_longitudinal"])
def test_two_stage_equals_augmented(system, forgetting):
    A, B, C = _random_system(11) if system == "random_4x2x3" else _generic()
    worst, _ = _run_both(A, B, C, forgetting=forgetting, noise=0.1, seed=5)
    assert worst < TOL


def test_tskf_estimates_constant_faults_on_the_generic_model():
    A, B, C = _generic()
    _, two = _run_both(A, B, C, forgetting=1.0, noise=1e-3, seed=1, steps=400)
    assert_allclose(two.f_hat, [-0.3, -0.6], atol=0.01)


def test_first_step_ignores_u_prev_and_estimates_are_clipped():
    A, B, C = _random_system(2)
    f0 = np.array([0.4, -1.7])
    a = TwoStageKalmanFilter(A, B, C, Q_x=np.eye(4), Q_f=np.eye(2), R=np.eye(3), f0=f0)
    b = TwoStageKalmanFilter(A, B, C, Q_x=np.eye(4), Q_f=np.eye(2), R=np.eye(3), f0=f0)
    first_a = a.step(np.ones(3), np.array([5.0, 5.0]))
    first_b = b.step(np.ones(3), np.zeros(2))
    assert_allclose(first_a.x_hat, first_b.x_hat)
    assert_allclose(a.f_hat, [0.4, -1.7])  # V₀ = 0: no fault update on the first sample
    assert_allclose(first_a.loe, [0.0, -1.0])
    assert not first_a.held.any()
    with pytest.raises(ValueError, match="forgetting"):
        TwoStageKalmanFilter(A, B, C, Q_x=np.eye(4), Q_f=np.eye(2), R=np.eye(3), forgetting=0.0)
