"""Disturbance observer (thesis §2.6): detectability refusal, DARE residual, predictor/filter
consistency, convergence to a constant disturbance and offset-free corrected setpoints."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from controllers.fdd.disturbance import DisturbanceObserver, detectability_error
from controllers.lqr import LQRController

# A small stable plant: two states, one input, two measured outputs (C = I), one CV (y[0]).
A = np.array([[0.9, 0.1], [0.0, 0.8]])
B = np.array([[0.0], [0.5]])
C = np.eye(2)
H = np.array([[1.0, 0.0]])
NOISE = {"Q_x": 1e-4 * np.eye(2), "Q_w": 1e-2 * np.eye(1), "R_v": 1e-4 * np.eye(2)}


def _dare_residual(obs: DisturbanceObserver) -> float:
    a, c, p = obs.A_aug, obs.C_aug, obs.P
    s = c @ p @ c.T + np.diag(np.full(c.shape[0], 1e-4))
    quad = a @ p @ c.T @ np.linalg.solve(s, c @ p @ a.T)
    return float(np.linalg.norm(a @ p @ a.T - p - quad + obs.Q_aug)
                 / np.linalg.norm(a @ p @ a.T))


def _closed_loop(B_d, C_d, w_true, *, correct: bool, steps: int = 600):
    """Fly the plant with a constant disturbance under LQR on x̂; return measured CVs, ŵ."""
    lqr = LQRController(A, B, H @ C, np.eye(2), np.eye(1), dt_s=0.05)
    obs = DisturbanceObserver(A, B, C, B_d, C_d, H=H, feedback_gain=lqr.Kx, **NOISE)
    setpoint = np.array([0.7])
    x, u = np.zeros(2), np.zeros(1)
    for _ in range(steps):
        y = C @ x + C_d @ w_true
        est = obs.step(y, u)
        ref = obs.corrected_setpoint(setpoint) if correct else setpoint
        u = lqr.step(est.x_hat, ref)
        x = A @ x + B @ u + B_d @ w_true
    return H @ (C @ x + C_d @ w_true), est, setpoint


@pytest.mark.parametrize("case", ["state", "output"])
def test_corrected_setpoint_is_offset_free(case):
    if case == "state":
        B_d, C_d = np.array([[0.05], [0.1]]), np.zeros((2, 1))
    else:
        B_d, C_d = np.zeros((2, 1)), np.array([[0.3], [0.0]])
    w_true = np.array([0.8])
    z, est, setpoint = _closed_loop(B_d, C_d, w_true, correct=True)
    assert_allclose(est.w_hat, w_true, atol=1e-9)
    assert_allclose(z, setpoint, atol=1e-9)
    # Without the correction the same loop keeps an offset: the test can fail.
    z_raw, _, _ = _closed_loop(B_d, C_d, w_true, correct=False)
    assert abs(z_raw[0] - setpoint[0]) > 0.05


def test_dare_residual_and_stable_error_dynamics():
    B_d, C_d = np.array([[0.05], [0.1]]), np.zeros((2, 1))
    obs = DisturbanceObserver(A, B, C, B_d, C_d, **NOISE)
    assert obs.dare_residual < 1e-12
    assert _dare_residual(obs) < 1e-12
    assert obs.error_spectral_radius < 1.0


def test_estimates_follow_state_and_disturbance():
    B_d, C_d = np.array([[0.05], [0.1]]), np.zeros((2, 1))
    obs = DisturbanceObserver(A, B, C, B_d, C_d, **NOISE)
    rng = np.random.default_rng(3)
    x, u, w = np.zeros(2), np.zeros(1), np.array([-0.4])
    for _ in range(400):
        est = obs.step(C @ x, u)
        x_measured = x
        u = rng.standard_normal(1)
        x = A @ x + B @ u + B_d @ w
    assert_allclose(est.x_hat, x_measured, atol=1e-9)
    assert_allclose(est.w_hat, w, atol=1e-9)


def test_filter_form_reproduces_the_predictor_of_eq_48():
    B_d, C_d = np.array([[0.05], [0.1]]), np.array([[0.0], [0.2]])
    obs = DisturbanceObserver(A, B, C, B_d, C_d, **NOISE)
    assert_allclose(obs.L, obs.A_aug @ obs.M, rtol=1e-13, atol=1e-15)
    assert_allclose(np.vstack([obs.K_x, obs.K_w]), obs.L)
    rng = np.random.default_rng(0)
    z_pred = np.zeros(3)  # predictor recursion (42)-(44) with gain L
    for _ in range(50):
        y, u = rng.standard_normal(2), rng.standard_normal(1)
        obs.update(y)
        prior = obs.predict(u)
        z_pred = obs.A_aug @ z_pred + obs.B_aug @ u + obs.L @ (y - obs.C_aug @ z_pred)
        assert_allclose(prior, z_pred, rtol=1e-12, atol=1e-12)


def test_output_disturbance_on_an_integrating_plant_is_refused():
    A_int = np.array([[1.0, 0.05], [0.0, 0.9]])  # first state integrates
    with pytest.raises(ValueError, match=r"rank \[\[I − A, −B_d\], \[C, C_d\]\] = 2, "
                                         r"needs n \+ n_d = 3"):
        DisturbanceObserver(A_int, B, np.array([[1.0, 0.0]]), np.zeros((2, 1)),
                            np.array([[1.0]]), Q_x=np.eye(2), Q_w=np.eye(1), R_v=np.eye(1))


def test_too_many_disturbances_are_refused():
    with pytest.raises(ValueError, match="n_d = 3 disturbances exceed the p = 2"):
        DisturbanceObserver(A, B, C, np.zeros((2, 3)), np.eye(2, 3),
                            Q_x=np.eye(2), Q_w=np.eye(3), R_v=np.eye(2))


def test_undetectable_plant_mode_is_refused():
    A_bad = np.array([[1.01, 0.0], [0.0, 0.5]])  # unstable mode not seen by C
    reason = detectability_error(A_bad, np.array([[0.0, 1.0]]), np.array([[0.0], [1.0]]),
                                 np.zeros((1, 1)))
    assert reason is not None and "(A, C) is not detectable" in reason
    assert "rank [[λI − A], [C]] = 1, needs n = 2" in reason


def test_setpoint_correction_needs_h_and_a_steady_state():
    B_d = np.array([[0.05], [0.1]])
    obs = DisturbanceObserver(A, B, C, B_d, np.zeros((2, 1)), **NOISE)
    with pytest.raises(ValueError, match="needs the CV selector H"):
        obs.corrected_setpoint([0.0])
    A_int = np.array([[1.0, 0.05], [0.0, 0.9]])
    with pytest.raises(ValueError, match="integrating mode"):
        DisturbanceObserver(A_int, B, C, B_d, np.zeros((2, 1)), H=H, **NOISE)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 4), n_d=st.integers(1, 2))
def test_detectable_augmentations_converge(seed, n, n_d):
    """Random stable plants with C = I and a state disturbance: ŵ reaches w without noise."""
    rng = np.random.default_rng(seed)
    A_r = rng.standard_normal((n, n))
    A_r *= 0.9 / max(1e-9, np.max(np.abs(np.linalg.eigvals(A_r))))
    B_r = rng.standard_normal((n, 1))
    B_d = rng.standard_normal((n, n_d))
    C_r = np.eye(n)
    C_d = np.zeros((n, n_d))
    # A stable plant measured in full with a full-rank B_d is detectable.
    assert detectability_error(A_r, C_r, B_d, C_d) is None
    obs = DisturbanceObserver(A_r, B_r, C_r, B_d, C_d, Q_x=1e-2 * np.eye(n),
                              Q_w=np.eye(n_d), R_v=1e-2 * np.eye(n))
    rho = obs.error_spectral_radius
    assert rho < 1.0
    assume(rho < 0.99)  # a nearly undetectable draw converges too slowly to test here
    w = rng.standard_normal(n_d)
    x, u = np.zeros(n), np.zeros(1)
    for _ in range(int(np.log(1e-10) / np.log(rho)) + 50):
        est = obs.step(C_r @ x, u)
        u = rng.standard_normal(1)
        x = A_r @ x + B_r @ u + B_d @ w
    assert_allclose(est.w_hat, w, atol=1e-6 * (1 + np.abs(w).max()))
