"""Observer bank (thesis eq. 51–56): residuals, the thesis's L and D, the fused update against a
literal per-observer reference, the adaptive loop, and the closed loop with a state feedback."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from controllers.fdd.observer_bank import ObserverBank
from controllers.lqr import lqr_discrete
from flightsim.plants.library import load_model

DT_S = 0.05
EPS_IMPC = (1.995, 0.018)  # thesis §5.2.1, integral-action MPC (dT = 0.05 s)
# Thesis §5.2.1, as printed.
L_THESIS = np.array([
    [0.63, -0.0062, -0.023, -0.27, 0.078],
    [-0.012, 1.00, 1.80, 0.0068, 0.0012],
    [-0.00045, 0.064, 0.45, 0.00092, 4.2e-5],
    [-0.011, 0.0083, 0.026, 0.53, -0.087],
    [0.078, 0.025, -0.0029, -2.1, 1.20],
])
D_THESIS = np.array([
    [0.2755, -0.0009, -0.0007, 0.014, -0.0031],
    [0.0279, -2.3998, -3.103, -0.0098, -0.014],
])


@pytest.fixture(scope="module")
def generic():
    model = load_model("generic_longitudinal")
    d = model.discretize(DT_S)
    return d.A, d.B, model.C


def _random_system(seed: int, n: int = 4, m: int = 2, p: int = 3):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def _literal_update(bank: ObserverBank, X, U_f, y, u, *, input_first: bool):
    """Eq. (54)–(55) observer by observer, with the sum over j ≠ i written out."""
    X_next, U_next = np.empty_like(X), np.empty_like(U_f)
    for i in range(bank.m):
        e = bank.C @ X[i] - y
        U_next[i] = U_f[i] - 2.0 * bank.epsilon[i] * e @ bank.D[i]
        own = U_next[i] if input_first else U_f[i]
        others = sum(bank.B[:, j] * u[j] for j in range(bank.m) if j != i)
        X_next[i] = bank.A @ X[i] - bank.L @ e + bank.B[:, i] * own + others
    return X_next, U_next


def test_riccati_lyapunov_and_d_residuals(generic):
    A, B, C = generic
    bank = ObserverBank(A, B, C, EPS_IMPC)
    assert bank.dare_residual is not None and bank.dare_residual < 1e-12
    P_t = bank.P_dare
    S = C @ P_t @ C.T + np.eye(5)
    assert_allclose(bank.L, A @ P_t @ C.T @ np.linalg.inv(S), rtol=1e-10, atol=1e-12)
    # Independent Lyapunov check: the series Σ (A_clᵀ)^k Q̃ A_cl^k converges to P.
    series, term = np.zeros((5, 5)), np.eye(5)
    for _ in range(400):
        series += term
        term = bank.A_cl.T @ term @ bank.A_cl
    assert_allclose(bank.P, series, rtol=1e-12)
    assert bank.lyapunov_residual < 1e-14
    assert_allclose(bank.D @ C, (bank.P @ B).T, rtol=0, atol=1e-15)
    assert bank.d_residual < 1e-15


def test_dare_with_unit_covariances_reproduces_the_thesis_l_and_d(generic):
    # §5.2.1 prints L and D without saying how they were tuned: Q = R = I in the DARE and
    # Q̃ = I in the Lyapunov equation at dT = 0.05 s give them to the printed digits' order.
    A, B, C = generic
    bank = ObserverBank(A, B, C, EPS_IMPC)
    assert_allclose(bank.L, L_THESIS, atol=0.045)
    assert_allclose(bank.D, D_THESIS, atol=0.09)
    thesis = ObserverBank(A, B, C, EPS_IMPC, L=L_THESIS, D=D_THESIS)
    assert thesis.dare_residual is None
    assert 0.01 < thesis.d_residual < 0.06  # the printed D is rounded


def test_least_squares_d_reports_its_residual():
    A, B, C = _random_system(7, n=4, m=2, p=3)
    L = lqr_discrete(A.T, C.T, np.eye(4), np.eye(3)).K.T  # any stabilising gain
    bank = ObserverBank(A, B, C, (0.1, 0.1), L=L)
    target = (bank.P @ B).T
    # Normal equations of min ‖D C − target‖: (D C − target) Cᵀ = 0.
    assert_allclose((bank.D @ C - target) @ C.T, 0.0, atol=1e-12)
    expected = np.linalg.norm(bank.D @ C - target) / np.linalg.norm(target)
    assert bank.d_residual == pytest.approx(expected, rel=1e-12)
    assert bank.d_residual > 1e-3  # p < n: BᵀP is not in the row space of C


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1),
       order=st.sampled_from(["input_first", "simultaneous"]))
def test_fused_update_equals_the_literal_equations(seed, order):
    A, B, C = _random_system(seed)
    L = lqr_discrete(A.T, C.T, np.eye(4), np.eye(3)).K.T
    bank = ObserverBank(A, B, C, (0.3, 0.05), L=L, update_order=order)
    rng = np.random.default_rng(seed)
    X, U_f = rng.standard_normal((2, 4)), rng.standard_normal(2)
    bank._z[:8], bank._z[8:10] = X.ravel(), U_f
    for _ in range(5):
        y, u = rng.standard_normal(3), rng.standard_normal(2)
        X, U_f = _literal_update(bank, X, U_f, y, u, input_first=order == "input_first")
        bank.update(y, u)
        assert_allclose(bank.x_hats, X, rtol=1e-12, atol=1e-12)
        assert_allclose(bank.u_f_hat, U_f, rtol=1e-12, atol=1e-12)


def test_others_estimated_uses_the_bank_effective_inputs():
    A, B, C = _random_system(3)
    L = lqr_discrete(A.T, C.T, np.eye(4), np.eye(3)).K.T
    bank = ObserverBank(A, B, C, (0.3, 0.05), L=L, others="estimated")
    rng = np.random.default_rng(1)
    X, U_f = rng.standard_normal((2, 4)), rng.standard_normal(2)
    y, u = rng.standard_normal(3), rng.standard_normal(2)
    X_next, U_next = bank.update_reference(X, U_f, y, u)
    for i in range(2):
        assert_allclose(X_next[i], bank.A_cl @ X[i] + L @ y + B @ U_next, atol=1e-13)


def test_step_is_a_one_step_predictor_and_feedback_selects(generic):
    A, B, C = generic
    bank = ObserverBank(A, B, C, EPS_IMPC, feedback=1, x0=np.full(5, 0.1))
    first = bank.step(np.ones(5), np.full(2, 9.0))  # u_prev ignored on the first call
    assert_allclose(first.x_hat, np.full(5, 0.1))
    assert_allclose(first.u_f_hat, 0.0)
    ref = ObserverBank(A, B, C, EPS_IMPC, x0=np.full(5, 0.1))
    ref.update(np.ones(5), np.array([0.2, -0.1]))
    second = bank.step(np.zeros(5), np.array([0.2, -0.1]))  # uses the stored y = 1
    assert_allclose(second.x_hat, ref.x_hats[1], rtol=1e-14)
    assert_allclose(ObserverBank(A, B, C, EPS_IMPC).x_hat, 0.0)
    mean_bank = ObserverBank(A, B, C, EPS_IMPC, feedback="mean")
    mean_bank._z[:10] = np.arange(10.0)
    assert_allclose(mean_bank.x_hat, np.arange(10.0).reshape(2, 5).mean(axis=0))
    bank.reset()
    assert_allclose(bank.step(np.ones(5), np.zeros(2)).x_hat, np.full(5, 0.1))


@pytest.mark.parametrize("i", [0, 1])
def test_single_fault_effective_input_converges(generic, i):
    # A constant command under a fault on actuator i only: observer i's Û_f,i → (1 + f_i) U_i.
    A, B, C = generic
    bank = ObserverBank(A, B, C, EPS_IMPC)
    f = np.zeros(2)
    f[i] = -0.4
    u = np.array([0.05, 0.02])
    x = np.zeros(5)
    for _ in range(600):
        bank.step(C @ x, u)
        x = A @ x + B @ ((1.0 + f) * u)
    assert bank.u_f_hat[i] == pytest.approx((1.0 + f[i]) * u[i], rel=1e-6)


def test_adaptive_loop_is_stable_and_the_input_first_order_tracks_flatter(generic):
    A, B, C = generic
    omega = 2 * np.pi * np.array([0.0, 0.625, 1.25]) * DT_S  # DC and the first two FFT bins
    first = ObserverBank(A, B, C, EPS_IMPC)
    simul = ObserverBank(A, B, C, EPS_IMPC, update_order="simultaneous")
    for i in range(2):
        for bank in (first, simul):
            assert np.max(np.abs(np.linalg.eigvals(bank.error_matrix(i)))) < 0.85
        gain_first = np.abs(first.effective_input_response(i, omega))
        gain_simul = np.abs(simul.effective_input_response(i, omega))
        assert gain_first[0] == pytest.approx(1.0, abs=1e-12)
        assert np.all(np.abs(gain_first - 1.0) < np.abs(gain_simul - 1.0) + 1e-12)
    # The numbers quoted in the module docstring.
    assert_allclose(np.abs(first.effective_input_response(0, omega[1:])), [0.98, 0.887],
                    atol=0.005)
    assert_allclose(np.abs(simul.effective_input_response(1, omega[1:])), [1.067, 1.313],
                    atol=0.005)
    assert_allclose(first.bin_gains(32)[:, 1], np.abs([
        first.effective_input_response(0, [2 * np.pi / 32])[0],
        first.effective_input_response(1, [2 * np.pi / 32])[0]]))


def test_closed_loop_matrix_matches_simulation(generic):
    A, B, C = generic
    K = lqr_discrete(A, B, np.eye(5), 100.0 * np.eye(2)).K
    f = np.array([-0.5, -0.75])
    bank = ObserverBank(A, B, C, EPS_IMPC, feedback=0)
    phi = bank.closed_loop_matrix(K, f)
    rng = np.random.default_rng(2)
    x = rng.standard_normal(5)
    bank.step(C @ x, np.zeros(2))  # first call: X̂[0] = 0, Û = 0
    state = np.concatenate([x, bank._z[: bank._ns]])
    u = -K @ bank.x_hat
    for _ in range(30):
        x = A @ x + B @ ((1.0 + f) * u)
        est = bank.step(C @ x, u)
        u = -K @ est.x_hat
        state = phi @ state
        assert_allclose(state, np.concatenate([x, bank._z[: bank._ns]]), rtol=1e-10,
                        atol=1e-12)


def test_closed_loop_stability_depends_on_the_feedback_choice(generic):
    # The claims of the module docstring ("Feedback"), Table 5.8 fault combinations.
    A, B, C = generic
    faults = [(0.0, 0.0), (-0.2, -0.45), (-0.5, -0.75), (-0.65, -0.55)]

    def radius(feedback, r_weight):
        K = lqr_discrete(A, B, np.eye(5), r_weight * np.eye(2)).K
        bank = ObserverBank(A, B, C, EPS_IMPC, feedback=feedback)
        return [np.max(np.abs(np.linalg.eigvals(bank.closed_loop_matrix(K, f))))
                for f in faults]

    assert max(radius(0, 100.0)) < 1.0
    assert max(radius("mean", 100.0)) < 1.0
    assert radius(1, 100.0)[0] > 1.0
    for feedback in (0, 1, "mean"):
        assert max(radius(feedback, 1.0)) > 1.0


def test_invalid_designs_are_refused(generic):
    A, B, C = generic
    with pytest.raises(ValueError, match=r"rank\(C B\) = 1, needs m = 2"):
        ObserverBank(A, np.column_stack([B[:, 0], 2 * B[:, 0]]), C, EPS_IMPC)
    with pytest.raises(ValueError, match="not stable"):
        ObserverBank(A, B, C, EPS_IMPC, L=np.zeros((5, 5)) - np.eye(5))
    with pytest.raises(ValueError, match="epsilon must be > 0"):
        ObserverBank(A, B, C, (1.0, 0.0))
    with pytest.raises(ValueError, match="feedback"):
        ObserverBank(A, B, C, EPS_IMPC, feedback=2)
    with pytest.raises(ValueError, match="update_order"):
        ObserverBank(A, B, C, EPS_IMPC, update_order="later")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="L is"):
        ObserverBank(A, B, C, EPS_IMPC, L=np.zeros((5, 4)))


def test_current_readout_is_the_next_updates_effective_input() -> None:
    """readout="current" returns, at sample k, the Û_f the update with Y[k] will produce."""
    rng = np.random.default_rng(5)
    n, m = 4, 2
    A = np.eye(n) + 0.01 * rng.standard_normal((n, n))
    B = 0.1 * rng.standard_normal((n, m))
    C = np.eye(n)
    current = ObserverBank(A, B, C, [3.0, 5.0], readout="current")
    predicted = ObserverBank(A, B, C, [3.0, 5.0])
    u = np.zeros(m)
    readouts, lagged = [], []
    for _ in range(30):
        y = rng.standard_normal(n)
        readouts.append(current.step(y, u).u_f_hat)
        lagged.append(predicted.step(y, u).u_f_hat)
        u = rng.standard_normal(m)
    # the predicted bank's next step returns what the current one already read out
    nxt = predicted.step(rng.standard_normal(n), u).u_f_hat
    np.testing.assert_allclose(nxt, readouts[-1], rtol=0, atol=1e-12)
    assert np.abs(readouts[-1] - lagged[-1]).max() > 1e-3  # one sample ahead of the predictor
    with pytest.raises(ValueError, match="readout"):
        ObserverBank(A, B, C, [3.0, 5.0], readout="later")  # type: ignore[arg-type]
