"""LQR/LQI: Riccati residuals, independent Riccati iterations, tracking on thesis models."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from controllers.lqr import LQRController, lqr_continuous, lqr_discrete
from flightsim.plants.library import available_models, load_model, to_si

DT_S = 0.05
# Relative Riccati residual a backward-stable solver reaches; the worst seen on the thesis models
# is 7e-12 (f16_longitudinal, whose P has condition number ~6e8 because h is in ft).
RESIDUAL_RTOL = 1e-10


def _care_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
                   P: np.ndarray) -> float:
    """Return ‖AᵀP + PA − PBR⁻¹BᵀP + Q‖ relative to the size of its terms (Frobenius)."""
    quad = P @ B @ np.linalg.solve(R, B.T @ P)
    terms = (A.T @ P, P @ A, quad, Q)
    return float(np.linalg.norm(A.T @ P + P @ A - quad + Q)
                 / sum(np.linalg.norm(t) for t in terms))


def _dare_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
                   P: np.ndarray) -> float:
    """Return ‖AᵀPA − P − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q‖ relative to the size of its terms."""
    quad = A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    terms = (A.T @ P @ A, P, quad, Q)
    return float(np.linalg.norm(A.T @ P @ A - P - quad + Q)
                 / sum(np.linalg.norm(t) for t in terms))


def care_by_sign_function(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
                          tol: float = 1e-13, max_iter: int = 100) -> np.ndarray:
    """Solve the CARE by the matrix sign function of the Hamiltonian (Roberts/Denman–Beavers).

    An independent reference: Newton's iteration ``W ← (cW + W⁻¹/c)/2`` with determinant
    scaling, then ``[W12; W22 + I] P = −[W11 + I; W21]`` (no Schur form, no eigenvectors).
    """
    n = A.shape[0]
    w = np.block([[A, -B @ np.linalg.solve(R, B.T)], [-Q, -A.T]])
    for _ in range(max_iter):
        c = abs(np.linalg.det(w)) ** (-1.0 / (2 * n))
        w_next = 0.5 * (c * w + np.linalg.inv(w) / c)
        converged = np.linalg.norm(w_next - w, 1) <= tol * np.linalg.norm(w_next, 1)
        w = w_next
        if converged:
            break
    else:
        raise AssertionError("sign iteration did not converge")
    lhs = np.vstack([w[:n, n:], w[n:, n:] + np.eye(n)])
    rhs = -np.vstack([w[:n, :n] + np.eye(n), w[n:, :n]])
    p = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    return 0.5 * (p + p.T)


def dare_by_doubling(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
                     tol: float = 1e-14, max_iter: int = 100) -> np.ndarray:
    """Solve the DARE by the structure-preserving doubling algorithm (an independent iteration).

    ``A ← A(I + GH)⁻¹A``, ``G ← G + A(I + GH)⁻¹GAᵀ``, ``H ← H + AᵀH(I + GH)⁻¹A`` from
    ``G = BR⁻¹Bᵀ``, ``H = Q``; ``H`` converges quadratically to ``P``.
    """
    n = A.shape[0]
    a, g, h = A.copy(), B @ np.linalg.solve(R, B.T), Q.copy()
    for _ in range(max_iter):
        m = np.linalg.inv(np.eye(n) + g @ h)
        a, g, h_next = a @ m @ a, g + a @ m @ g @ a.T, h + a.T @ h @ m @ a
        converged = np.linalg.norm(h_next - h, 1) <= tol * np.linalg.norm(h_next, 1)
        h = h_next
        if converged:
            return 0.5 * (h + h.T)
    raise AssertionError("doubling did not converge")


def _residual_bound(P: np.ndarray) -> float:
    """Backward-error bound of a random problem: RESIDUAL_RTOL, or ~4.5 eps·cond(P) if larger.

    An ill-conditioned random problem (seed 50029, n 5, m 1: cond(P) 3.9e7) leaves a relative
    residual of 1.56e-9 with this solver and with scipy's solve_continuous_are alike.
    """
    return max(RESIDUAL_RTOL, 1e-15 * float(np.linalg.cond(P)))


def _reference_rtol(P: np.ndarray) -> float:
    """Forward-error tolerance: backward error ~1e-14 amplified by the conditioning of P."""
    return 1e-14 * float(np.linalg.cond(P)) + 1e-11


@pytest.mark.parametrize("name", available_models())
def test_continuous_lqr_on_thesis_models(name: str) -> None:
    model = load_model(name)
    A, B = model.A, model.B
    Q, R = np.eye(model.n_states), np.eye(model.n_inputs)
    K, P = lqr_continuous(A, B, Q, R)
    assert _care_residual(A, B, Q, R, P) < RESIDUAL_RTOL
    assert_allclose(K, np.linalg.solve(R, B.T @ P), rtol=1e-12, atol=0)
    assert np.linalg.eigvals(A - B @ K).real.max() < 0.0
    assert np.linalg.eigvalsh(P).min() > 0.0
    P_ref = care_by_sign_function(A, B, Q, R)
    rtol = _reference_rtol(P)
    assert_allclose(P, P_ref, rtol=rtol, atol=rtol * np.abs(P).max())
    K_ref = np.linalg.solve(R, B.T @ P_ref)
    assert_allclose(K, K_ref, rtol=rtol, atol=rtol * np.abs(K).max())


@pytest.mark.parametrize("name", available_models())
def test_discrete_lqr_on_thesis_models(name: str) -> None:
    model = load_model(name)
    disc = model.discretize(DT_S)
    A, B = disc.A, disc.B
    Q, R = np.eye(model.n_states), np.eye(model.n_inputs)
    K, P = lqr_discrete(A, B, Q, R)
    assert _dare_residual(A, B, Q, R, P) < RESIDUAL_RTOL
    assert np.abs(np.linalg.eigvals(A - B @ K)).max() < 1.0
    P_ref = dare_by_doubling(A, B, Q, R)
    rtol = _reference_rtol(P)
    assert_allclose(P, P_ref, rtol=rtol, atol=rtol * np.abs(P).max())
    K_ref = np.linalg.solve(R + B.T @ P_ref @ B, B.T @ P_ref @ A)
    assert_allclose(K, K_ref, rtol=rtol, atol=rtol * np.abs(K).max())


def _random_problem(seed: int, n: int, m: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((n, n))
    Q = C.T @ C + 1e-3 * np.eye(n)
    L = rng.standard_normal((m, m))
    R = L @ L.T + 0.1 * np.eye(m)
    return A, B, Q, R


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 6), m=st.integers(1, 3))
@example(seed=50029, n=5, m=1)  # ill conditioned: the case that failed a fixed 1e-10
def test_random_continuous_riccati(seed: int, n: int, m: int) -> None:
    A, B, Q, R = _random_problem(seed, n, m)
    K, P = lqr_continuous(A, B, Q, R)
    assert _care_residual(A, B, Q, R, P) < _residual_bound(P)
    assert np.linalg.eigvals(A - B @ K).real.max() < 0.0
    P_ref = care_by_sign_function(A, B, Q, R)
    rtol = _reference_rtol(P)
    assert_allclose(P, P_ref, rtol=rtol, atol=rtol * np.abs(P).max())


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 6), m=st.integers(1, 3))
def test_random_discrete_riccati(seed: int, n: int, m: int) -> None:
    A, B, Q, R = _random_problem(seed, n, m)
    A = A / max(1.0, 0.8 * np.abs(np.linalg.eigvals(A)).max())  # some stable, some not
    K, P = lqr_discrete(A, B, Q, R)
    assert _dare_residual(A, B, Q, R, P) < _residual_bound(P)
    assert np.abs(np.linalg.eigvals(A - B @ K)).max() < 1.0
    P_ref = dare_by_doubling(A, B, Q, R)
    rtol = _reference_rtol(P)
    assert_allclose(P, P_ref, rtol=rtol, atol=rtol * np.abs(P).max())


def test_shape_and_symmetry_checks() -> None:
    A, B, Q, R = _random_problem(0, 3, 2)
    with pytest.raises(ValueError, match="Q is"):
        lqr_discrete(A, B, np.eye(2), R)
    with pytest.raises(ValueError, match="symmetric"):
        lqr_continuous(A, B, Q + np.triu(np.ones((3, 3)), 1), R)
    with pytest.raises(ValueError, match="Q_i is required"):
        LQRController(A, B, np.eye(3)[:1], Q, R, dt_s=DT_S, integral_cvs=[0])
    with pytest.raises(ValueError, match="integral_cvs"):
        LQRController(A, B, np.eye(3)[:1], Q, R, dt_s=DT_S, integral_cvs=[1], Q_i=np.eye(1))


# --- tracking on the thesis's reduced longitudinal model (§4.2.6, SI) ---------------------

def _reduced_lon() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    model = to_si(load_model("reduced_longitudinal"))
    disc = model.discretize(DT_S)
    return disc.A, disc.B, model.H @ model.C  # CVs: airspeed_mps, theta_rad


def _controller(integral: bool) -> LQRController:
    A, B, Hc = _reduced_lon()
    return LQRController(A, B, Hc, np.diag([10.0, 100.0, 1000.0, 10.0]), np.diag([1.0, 0.1]),
                         dt_s=DT_S, integral_cvs=[0, 1] if integral else [],
                         Q_i=np.diag([10.0, 1000.0]) if integral else None)


def _track(controller: LQRController, effectiveness: float, duration_s: float = 30.0
           ) -> tuple[np.ndarray, np.ndarray]:
    """Fly a step in (airspeed +2 m/s, theta +0.01 rad); return the final CV error and input."""
    A, B, Hc = _reduced_lon()
    z_ref = np.array([2.0, 0.01])
    x = np.zeros(A.shape[0])
    controller.reset()
    u = np.zeros(B.shape[1])
    for _ in range(round(duration_s / DT_S)):
        u = controller.step(x, z_ref)
        x = A @ x + effectiveness * (B @ u)
    return Hc @ x - z_ref, u


def test_lqi_tracks_a_step_with_zero_steady_state_error_under_model_error() -> None:
    controller = _controller(integral=True)
    assert np.abs(controller.closed_loop_eigenvalues()).max() < 1.0
    assert controller.K.shape == (2, 6)
    # Nominal plant and one whose inputs are 30 % less effective than the design model's.
    for effectiveness in (1.0, 0.7):
        error, _ = _track(controller, effectiveness)
        assert_allclose(error, 0.0, atol=1e-8)


def test_lqr_feedforward_tracks_the_design_model_but_not_a_mismatched_one() -> None:
    controller = _controller(integral=False)
    error, u = _track(controller, 1.0)
    assert_allclose(error, 0.0, atol=1e-8)
    _, u_ss = controller.steady_state(np.array([2.0, 0.01]))
    assert_allclose(u, u_ss, rtol=1e-8)
    # Without integrators a 30 % input loss leaves a steady error: the integrators matter.
    error, _ = _track(controller, 0.7)
    assert np.abs(error[0]) > 1e-3


def test_reset_clears_the_integrators() -> None:
    controller = _controller(integral=True)
    x = np.zeros(4)
    first = controller.step(x, np.array([1.0, 0.0]))
    for _ in range(10):
        controller.step(x, np.array([1.0, 0.0]))
    assert np.abs(controller.step(x, np.array([1.0, 0.0])) - first).max() > 1e-6
    controller.reset()
    assert_allclose(controller.step(x, np.array([1.0, 0.0])), first, rtol=1e-14)


def test_steady_state_solves_the_square_system_exactly() -> None:
    A, B, Hc = _reduced_lon()
    controller = _controller(integral=False)
    z_ref = np.array([3.0, -0.02])
    x_ss, u_ss = controller.steady_state(z_ref)
    assert_allclose(A @ x_ss + B @ u_ss, x_ss, rtol=1e-10, atol=1e-12)
    assert_allclose(Hc @ x_ss, z_ref, rtol=1e-10)


def test_steady_state_is_least_squares_when_not_square() -> None:
    A, B, _ = _reduced_lon()
    Hc = np.eye(4)[:3]  # three CVs (airspeed, alpha, theta) for two inputs: not all holdable
    controller = LQRController(A, B, Hc, np.eye(4), np.eye(2), dt_s=DT_S)
    z_ref = np.array([2.0, 0.05, 0.0])
    x_ss, u_ss = controller.steady_state(z_ref)
    M = np.block([[A - np.eye(4), B], [Hc, np.zeros((3, 2))]])
    rhs = np.concatenate([np.zeros(4), z_ref])
    reference = np.linalg.lstsq(M, rhs, rcond=None)[0]
    assert_allclose(np.concatenate([x_ss, u_ss]), reference, rtol=1e-8, atol=1e-12)
    assert np.linalg.norm(M @ reference - rhs) > 1e-6  # genuinely not solvable exactly
