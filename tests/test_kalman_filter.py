"""The disturbance-augmented steady-state Kalman filter (controllers/estimation/kalman.py).

Independent references: the DARE gain against a long time-varying Riccati recursion, the NIS of
a simulated linear system drawn with the filter's own noise model against χ²(p), the
disturbance estimate against the constant offset that was injected, Van Loan's noise integral
against a fine quadrature.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from numpy.testing import assert_allclose

from controllers.estimation import (
    NISTally,
    SteadyStateKalmanFilter,
    discrete_process_noise,
    nis_bounds,
)


def _plant(seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A stable, lightly damped 4-state, 2-input plant, all states measured."""
    rng = np.random.default_rng(seed)
    A_c = np.array([[-0.5, 1.0, 0.0, 0.0], [-2.0, -0.3, 0.5, 0.0],
                    [0.0, 0.0, -1.0, 2.0], [0.0, 0.1, -3.0, -0.8]])
    B_c = rng.normal(size=(4, 2))
    n = 4
    block = scipy.linalg.expm(np.block([[A_c, B_c], [np.zeros((2, n + 2))]]) * 0.05)
    return block[:n, :n], block[:n, n:], np.eye(n)


def _input_filter(seed: int = 0, p_sel: slice = slice(None)) -> SteadyStateKalmanFilter:
    A, B, C = _plant(seed)
    C = C[p_sel]
    p = C.shape[0]
    return SteadyStateKalmanFilter(A, B, C, B, np.zeros((p, 2)), Q=1e-4 * np.eye(4),
                                   Q_d=1e-6 * np.eye(2), R=np.diag(np.linspace(1e-3, 4e-3, p)))


def test_the_dare_gain_is_the_limit_of_the_riccati_recursion() -> None:
    kf = _input_filter()
    A, C, Q, R = kf.A_aug, kf.C_aug, kf.Q_aug, kf.R
    P = np.eye(A.shape[0])  # any P₀ ≥ 0
    for _ in range(5000):
        S = C @ P @ C.T + R
        P = A @ P @ A.T + Q - A @ P @ C.T @ np.linalg.solve(S, C @ P @ A.T)
    M = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
    assert_allclose(kf.P, P, rtol=1e-6, atol=1e-12)
    assert_allclose(kf.M, M, rtol=1e-6, atol=1e-10)
    assert kf.dare_residual < 1e-12
    assert kf.error_spectral_radius < 1.0


def test_nis_of_the_filters_own_noise_model_is_chi_square() -> None:
    kf = _input_filter(seed=1, p_sel=slice(0, 3))  # p = 3 < n: the states are not all measured
    rng = np.random.default_rng(7)
    n_aug, p = kf.A_aug.shape[0], kf.p
    chol_q = np.linalg.cholesky(kf.Q_aug)
    chol_r = np.linalg.cholesky(kf.R)
    z = np.zeros(n_aug)  # the truth starts at the filter's prior, ẑ = 0
    tally = NISTally(p)
    u_prev = np.zeros(kf.m)
    steps, burn_in = 20000, 500  # the prior error grows from 0 to P in the first samples
    for k in range(steps + burn_in):
        est = kf.step(kf.C_aug @ z + chol_r @ rng.standard_normal(p), u_prev)
        if k >= burn_in:
            tally.add(est.nis)
        u_prev = 0.1 * np.sin(0.05 * k) * np.ones(kf.m)
        z = kf.A_aug @ z + kf.B_aug @ u_prev + chol_q @ rng.standard_normal(n_aug)
    sigma_mean = np.sqrt(2.0 * p / steps)  # white χ²(p) samples: std of the mean √(2p/N)
    assert abs(tally.mean - p) < 4.0 * sigma_mean
    assert abs(tally.share_inside - 0.95) < 0.01


def test_a_wrong_noise_model_shows_in_the_nis() -> None:
    """The test above can fail: measurement noise 4× the filter's R doubles the NIS."""
    kf = _input_filter(seed=1)
    rng = np.random.default_rng(3)
    chol_r = 2.0 * np.linalg.cholesky(kf.R)
    tally = NISTally(kf.p)
    for _ in range(5000):
        tally.add(kf.step(chol_r @ rng.standard_normal(kf.p), np.zeros(kf.m)).nis)
    assert tally.mean > 1.5 * kf.p
    assert tally.share_inside < 0.8


def test_the_input_disturbance_converges_to_a_constant_offset() -> None:
    A, B, C = _plant(2)
    kf = _input_filter(2)
    d_true = np.array([0.03, -0.02])
    x = np.zeros(4)
    rng = np.random.default_rng(0)
    u_prev = np.zeros(2)
    for k in range(4000):
        u = 0.05 * np.array([np.sin(0.02 * k), np.cos(0.031 * k)])
        est = kf.step(C @ x + 1e-4 * rng.standard_normal(4), u_prev)
        x = A @ x + B @ (u + d_true)
        u_prev = u
    assert_allclose(est.d_hat, d_true, atol=2e-3)
    x_prev = np.linalg.solve(A, x - B @ (u + d_true))  # the state y was measured at
    assert_allclose(est.x_hat, x_prev, atol=2e-3)


def test_the_output_disturbance_converges_to_a_constant_offset() -> None:
    A, B, C = _plant(3)
    C_d = np.eye(4)[:, :2]  # offsets on the first two measurements
    kf = SteadyStateKalmanFilter(A, B, C, np.zeros((4, 2)), C_d, Q=1e-4 * np.eye(4),
                                 Q_d=1e-6 * np.eye(2), R=1e-3 * np.eye(4))
    offset = np.array([0.5, -0.25])
    x = np.zeros(4)
    u_prev = np.zeros(2)
    for k in range(3000):
        u = 0.05 * np.array([np.sin(0.02 * k), np.cos(0.031 * k)])
        est = kf.step(C @ x + C_d @ offset, u_prev)
        x = A @ x + B @ u
        u_prev = u
    assert_allclose(est.d_hat, offset, atol=1e-6)


def test_an_output_disturbance_on_an_integrating_plant_is_refused() -> None:
    A, B, C = _plant(0)
    A = scipy.linalg.block_diag(A, [[1.0]])
    B = np.vstack([B, [[0.0, 0.0]]])
    A[4, 0] = 0.05  # an integrator of the first state (an altitude)
    C = np.eye(5)
    with pytest.raises(ValueError, match="rank"):
        SteadyStateKalmanFilter(A, B, C, np.zeros((5, 5)), np.eye(5), Q=1e-4 * np.eye(5),
                                Q_d=1e-6 * np.eye(5), R=1e-3 * np.eye(5))


def test_van_loan_matches_a_fine_quadrature() -> None:
    A, _, _ = _plant(0)
    A_c = scipy.linalg.logm(A).real / 0.05
    G = np.array([[1.0], [0.5], [0.0], [-0.2]])
    Q_c = G @ G.T * 0.3
    dt = 0.2
    s = np.linspace(0.0, dt, 4001)
    vals = np.array([scipy.linalg.expm(A_c * t) @ Q_c @ scipy.linalg.expm(A_c * t).T for t in s])
    reference = scipy.integrate.trapezoid(vals, s, axis=0)
    assert_allclose(discrete_process_noise(A_c, Q_c, dt), reference, rtol=1e-6, atol=1e-12)


def test_nis_bounds_are_the_chi_square_quantiles() -> None:
    assert_allclose(nis_bounds(1), (9.82069e-4, 5.023886), rtol=1e-5)
    assert_allclose(nis_bounds(4), (0.4844186, 11.14329), rtol=1e-5)
    with pytest.raises(ValueError):
        nis_bounds(0)


def test_a_heading_innovation_is_wrapped() -> None:
    kf = SteadyStateKalmanFilter(np.eye(1), np.ones((1, 1)), np.eye(1), np.zeros((1, 0)),
                                 np.zeros((1, 0)), Q=1e-2 * np.eye(1), Q_d=np.zeros((0, 0)),
                                 R=1e-6 * np.eye(1), angle_outputs=[True])
    kf.step([np.pi - 0.01], [0.0])
    est = kf.step([-np.pi + 0.01], [0.0])
    assert abs(est.innovation[0]) < 0.05  # 0.02 rad across ±π, not 2π − 0.02
