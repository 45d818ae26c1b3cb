"""Efficient and integral-action MPC on the thesis's F-16 longitudinal model (§4.2.2)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.signal

from controllers.mpc import ActuatorLimits, EfficientMPC, IntegralMPC, StepMode
from controllers.mpc.integral import augmented_model
from controllers.mpc.model import discretize, transition
from controllers.qp import DualStatus
from controllers.qp.reference import OSQPSession

# §4.2.2, eq. (86)–(89). States h, θ, v, α, q, throttle lag, elevator lag; ft, ft/s, rad.
A_C = np.array(
    [
        [0, 500, 0, -500, 0, 0, 0],
        [0, 0, 0, 0, 1, 0, 0],
        [0.0001, -32.2, -0.013, -2.948, -1.028, 0.002, 0.102],
        [0, 0, -0.0003, -0.751, 0.928, 0, -0.002],
        [0, 0, 0, -1.837, -1.027, 0, -0.134],
        [0, 0, 0, 0, 0, -1, 0],
        [0, 0, 0, 0, 0, 0, -20.2],
    ],
    dtype=float,
)
B_C = np.zeros((7, 2))
B_C[5, 0] = 1.0
B_C[6, 1] = 20.2
C = np.hstack([np.eye(5), np.zeros((5, 2))])  # C(3,3) prints −7: an extraction artefact (ERRATA)
H = np.array([[1, 0, 0, 0, 0], [0, 0, 1, 0, 0]], dtype=float)  # Z = (h, v)
HC = H @ C

# Table 5.2 (efficient MPC) and Table 5.1 (as deviations from the trim inputs of Table 5.2).
DT_S = 0.01
HORIZONS_S = [1.5, 2.0]
Q = np.diag([1.0, 49.0])
R = np.diag([20.0, 50.0])
TRIM_U = np.array([0.06, -0.039])
LIMITS = ActuatorLimits.from_values(
    ("throttle", "elevator"),
    position_min=np.array([0.0, -0.4363]) - TRIM_U,
    position_max=np.array([1.0, 0.4363]) - TRIM_U,
    rate_min_per_s=[-4.0, -1.04],
    rate_max_per_s=[4.0, 1.04],
)
# The model's throttle moves v by 0.002 ft/s² per unit: to hold a new (h, v) it needs tens of
# units, so Table 5.2's R leaves the slow height mode unstable (see the test below). These
# weights, cheap throttle, give a stable loop for the unconstrained tracking tests.
R_STABLE = np.diag([0.001, 50.0])
# Integral action: Table 2.1 (dT 0.05 s, N_p 1.5 s = 30 steps, N_c = 2).
DT_I_S, N_P, N_C = 0.05, 30, 2
R_I = np.diag([0.001, 1.0])

# Agreement of the applied QP solutions with OSQP (eps_abs 1e-9, polished), per solver, at the
# solvers' default tolerances. Measured: EMPC Hildreth 7e-16 (merged box rows: ≤ 4 sweeps),
# PQP 4e-8; IMPC Hildreth 1e-8, PQP 1e-7.
QP_MATCH_ATOL = {"hildreth": 1e-6, "pqp": 1e-6}
# Closed-loop steps of the constrained integral-action runs (PQP needs up to ~46k iterations on
# a step, so its run is shorter).
IMPC_STEPS = {"hildreth": 400, "pqp": 120}
# PQP can stall (ERRATA): measured one 50k-iteration cap in the 120-step run, contained by the
# fallback. Hildreth converges on every step at its 50k cap.
IMPC_MAX_FALLBACKS = {"hildreth": 0, "pqp": 2}
LIMIT_ATOL = 1e-9


def efficient(**kwargs):
    args = {"horizons_s": HORIZONS_S, "Q": Q, "R": R, "dT": DT_S} | kwargs
    return EfficientMPC(A_C, B_C, C, H, **args)


def integral(**kwargs):
    args = {"n_p": N_P, "n_c": N_C, "Q": Q, "R": R_I, "dT": DT_I_S} | kwargs
    return IntegralMPC.from_continuous(A_C, B_C, C, H, **args)


def assert_within_limits(us, u0, dt):
    us = np.asarray(us)
    moves = np.diff(np.vstack([u0, us]), axis=0)
    d_lo, d_hi = LIMITS.rate_per_step(dt)
    assert np.all(us <= LIMITS.position_max + LIMIT_ATOL)
    assert np.all(us >= LIMITS.position_min - LIMIT_ATOL)
    assert np.all(moves <= d_hi + LIMIT_ATOL) and np.all(moves >= d_lo - LIMIT_ATOL)


def test_open_loop_poles_match_the_thesis():
    expected = [
        -0.892 + 1.297j,
        -0.892 - 1.297j,
        -0.0046 + 0.0846j,
        -0.0046 - 0.0846j,
        0.0015,
        -1.0,
        -20.2,
    ]
    poles = np.linalg.eigvals(A_C)
    for p in expected:
        assert np.min(np.abs(poles - p)) < 5e-4


def test_gamma_from_block_exponential_equals_inverse_formula():
    rng = np.random.default_rng(1)
    A = rng.standard_normal((6, 6)) - 3.0 * np.eye(6)  # invertible
    B = rng.standard_normal((6, 2))
    for tau in (0.01, 0.7, 2.0):
        phi, gamma = transition(A, B, tau)
        np.testing.assert_allclose(phi, scipy.linalg.expm(A * tau), rtol=1e-12, atol=1e-14)
        reference = np.linalg.solve(A, (phi - np.eye(6)) @ B)
        np.testing.assert_allclose(gamma, reference, rtol=1e-9, atol=1e-12)


# §4.2.3 lateral A_c, eq. (90), with the β-row/r-column entry −0.99 (printed +0.99, ERRATA).
A_LAT = np.array(
    [
        [0, 0, 0, 0, 1.00, 0.06, 0, 0],
        [0, 0, 0, 0, 0, 1.00, 0, 0],
        [0, 0, -0.01, 0, 0, 0, 0, 0],
        [0.06, 0, 0, -0.24, 0.06, -0.99, 2e-3, 0.01],
        [0, 0, 0, -25.23, -2.67, 0.58, -0.54, 0.07],
        [0, 0, 0, 7.01, -0.04, -0.37, -0.03, -0.05],
        [0, 0, 0, 0, 0, 0, -20.2, 0],
        [0, 0, 0, 0, 0, 0, 0, -20.2],
    ]
)
B_LAT = np.vstack([np.zeros((6, 2)), 20.2 * np.eye(2)])


def test_gamma_on_the_singular_lateral_model_equals_quadrature():
    poles = np.linalg.eigvals(A_LAT)
    for p in (0.0, -0.350 + 2.870j, -0.0114, -2.568, -0.010, -20.2):
        assert np.min(np.abs(poles - p)) < 2e-3  # ERRATA's poles: the copy is right
    assert np.linalg.matrix_rank(A_LAT) < 8  # ψ integrator: (14) does not apply
    phi, gamma = transition(A_LAT, B_LAT, 1.5)
    reference, _ = scipy.integrate.quad_vec(
        lambda s: scipy.linalg.expm(A_LAT * s) @ B_LAT, 0, 1.5, epsabs=1e-12, epsrel=1e-12
    )
    np.testing.assert_allclose(gamma, reference, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(phi, scipy.linalg.expm(A_LAT * 1.5), rtol=1e-12, atol=1e-14)


def test_discretisation_matches_scipy_zoh():
    A, B = discretize(A_C, B_C, DT_S)
    A_ref, B_ref, *_ = scipy.signal.cont2discrete((A_C, B_C, C, np.zeros((5, 2))), DT_S)
    np.testing.assert_allclose(A, A_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(B, B_ref, rtol=1e-12, atol=1e-14)


def test_prediction_matrices_and_gain():
    mpc = efficient()
    for i, tau in enumerate(HORIZONS_S):
        phi, gamma = transition(A_C, B_C, tau)
        np.testing.assert_allclose(mpc.F[i], HC[i] @ phi, rtol=1e-12)
        np.testing.assert_allclose(mpc.G[i], HC[i] @ gamma, rtol=1e-12)
    # K E minimises (E − G U)ᵀ Q (E − G U) + Uᵀ R U (ERRATA sign of (17))
    E = np.array([30.0, -4.0])
    U = mpc.K @ E
    grad = -2 * mpc.G.T @ Q @ (E - mpc.G @ U) + 2 * R @ U
    np.testing.assert_allclose(grad, 0.0, atol=1e-10)


def test_closed_loop_matrix_is_the_simulated_loop():
    mpc = efficient()
    x = np.array([10.0, 0.01, 2.0, 0.0, 0.0, 0.0, 0.0])
    x_cl = x.copy()
    u = np.zeros(2)
    for _ in range(500):
        u, _ = mpc.step(x, np.zeros(2), u)
        x = mpc.A @ x + mpc.B @ u
        x_cl = mpc.A_cl @ x_cl
    np.testing.assert_allclose(x, x_cl, rtol=1e-9, atol=1e-9)


def test_table_5_2_leaves_the_height_mode_slightly_unstable():
    """A finding: the open-loop +0.0015/s mode stays at z = 1.0000176 (+0.00176/s)."""
    mpc = efficient()
    mags = np.sort(np.abs(mpc.closed_loop_eigenvalues))
    assert 1.0 < mags[-1] < 1.0 + 2e-5
    assert mags[-2] < 0.9999
    w, V = np.linalg.eig(mpc.A_cl)
    mode = np.real(V[:, np.argmax(np.abs(w))])
    assert np.argmax(np.abs(mode)) == 0  # dominated by h


def test_unconstrained_efficient_mpc_is_stable_and_tracks():
    mpc = efficient(R=R_STABLE)
    assert np.max(np.abs(mpc.closed_loop_eigenvalues)) < 1.0
    setpoint = np.array([100.0, 10.0])  # +100 ft, +10 ft/s
    x_ss = np.linalg.solve(np.eye(7) - mpc.A_cl, mpc.B @ mpc.K @ setpoint)
    z_ss = HC @ x_ss
    # no integral action: a small offset remains (R weighs the absolute input)
    assert np.all(np.abs(z_ss - setpoint) <= 0.05 * np.abs(setpoint))
    x, u = np.zeros(7), np.zeros(2)
    for _ in range(12_000):  # 120 s
        u, info = mpc.step(x, setpoint, u)
        assert info.mode is StepMode.SOLVED_UNCONSTRAINED
        x = mpc.A @ x + mpc.B @ u
    z = HC @ x
    assert abs(z[0] - z_ss[0]) <= 0.1 and abs(z[1] - z_ss[1]) <= 0.01  # ft, ft/s


def run_constrained(mpc, setpoints, dt, u0=None):
    """Closed loop on the linear model; returns inputs, infos and recorded QPs."""
    x = np.zeros(7)
    u = np.zeros(2) if u0 is None else np.asarray(u0, dtype=float)
    inputs, infos, records = [], [], []
    for sp in setpoints:
        u_prev = u
        if isinstance(mpc, EfficientMPC):
            f, _ = mpc.qp_terms(x, sp)
            gamma = mpc.constraints.gamma(u_prev)
        else:
            f, _ = mpc.qp_terms(mpc.augmented_state(x), sp)
            gamma = mpc.constraints.gamma(u_prev)
        u, info = mpc.step(x, sp, u_prev)
        if info.mode is StepMode.SOLVED_QP:
            records.append((f, gamma, u, u_prev))
        x = mpc.A @ x + mpc.B @ u
        inputs.append(u)
        infos.append(info)
    return np.array(inputs), infos, records


def steps_setpoints(n_steps, switch):
    return [
        np.array([100.0, 0.0]) if k < switch else np.array([100.0, 10.0]) for k in range(n_steps)
    ]


@pytest.mark.parametrize("solver", ["hildreth", "pqp"])
def test_constrained_efficient_mpc_respects_limits_and_matches_osqp(solver):
    mpc = efficient(limits=LIMITS, solver=solver)
    inputs, infos, records = run_constrained(mpc, steps_setpoints(1500, 700), DT_S)
    assert_within_limits(inputs, np.zeros(2), DT_S)
    assert mpc.fallback_count == 0
    assert len(records) > 50  # the QP path is exercised
    iterations = [i.iterations for i in infos if i.mode is StepMode.SOLVED_QP]
    assert np.median(iterations) <= 10  # Table 5.3: a few iterations on average, warm started
    session = OSQPSession(mpc.H_qp, mpc.constraints.M)
    for f, gamma, u, _ in records:
        ref = session.solve(f, gamma)
        assert ref.found
        np.testing.assert_allclose(u, ref.x, rtol=0, atol=QP_MATCH_ATOL[solver])


def test_fallback_when_rates_cannot_reach_the_position_box():
    mpc = efficient(limits=LIMITS)
    u0 = np.array([LIMITS.position_max[0] + 0.2, 0.0])  # 0.2 above, 0.04 per step
    inputs, infos, _ = run_constrained(mpc, [np.array([100.0, 10.0])] * 20, DT_S, u0=u0)
    assert np.all(np.isfinite(inputs))
    first = infos[0]
    assert first.mode is StepMode.FALLBACK and first.box_empty
    assert first.status is not DualStatus.CONVERGED
    assert mpc.fallback_count >= 1
    moves = np.diff(np.vstack([u0, inputs]), axis=0)
    d_lo, d_hi = LIMITS.rate_per_step(DT_S)
    assert np.all(moves >= d_lo - LIMIT_ATOL) and np.all(moves <= d_hi + LIMIT_ATOL)
    inside = np.flatnonzero(inputs[:, 0] <= LIMITS.position_max[0] + LIMIT_ATOL)
    assert inside[0] <= 5  # ceil(0.2 / 0.04) steps to re-enter
    assert_within_limits(inputs[inside[0] + 1 :], inputs[inside[0]], DT_S)
    assert all(i.mode is not StepMode.FALLBACK for i in infos[inside[0] + 1 :])


@pytest.mark.parametrize("limits", [LIMITS, None], ids=["limits", "no-limits"])
@pytest.mark.parametrize("build", [efficient, integral], ids=["efficient", "integral"])
def test_nan_estimate_falls_back_to_holding_the_input(build, limits):
    mpc = build(limits=limits)
    u_prev = np.array([0.1, -0.05])
    u, info = mpc.step(np.full(7, np.nan), np.zeros(2), u_prev)
    assert info.mode is StepMode.FALLBACK and mpc.fallback_count == 1
    np.testing.assert_array_equal(u, u_prev)
    u, info = mpc.step(np.zeros(7), np.zeros(2), u_prev)  # recovers at the next good estimate
    assert info.mode is not StepMode.FALLBACK and np.all(np.isfinite(u))


def test_reconfiguration_term_is_added_before_the_constraints():
    x = np.array([0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0])
    setpoint = np.array([20.0, 2.0])
    u_reconf = np.array([0.01, 0.3])
    free = efficient()
    u, _ = free.step(x, setpoint, np.zeros(2), u_reconf=u_reconf)
    np.testing.assert_allclose(u, free.step(x, setpoint, np.zeros(2))[0] + u_reconf, rtol=1e-12)
    mpc = efficient(limits=LIMITS, solver_options={"tol": 1e-10})
    u_prev = np.array([0.0, 0.3])
    u, info = mpc.step(x, setpoint, u_prev, u_reconf=u_reconf)
    # reference: min (U − U_u)ᵀ H (U − U_u) s.t. M U ≤ γ, U_u = KE + u_reconf
    ref = OSQPSession(mpc.H_qp, mpc.constraints.M).solve(
        -mpc.H_qp @ info.u_unconstrained, mpc.constraints.gamma(u_prev)
    )
    np.testing.assert_allclose(u, ref.x, rtol=0, atol=1e-7)


def textbook_first_move(mpc, x_prev, x, setpoint):
    """ΔU₁ from the textbook augmented form x̄ = [Δx; z_k], built by simulating predictions."""
    A, B = mpc.A, mpc.B
    n, m = B.shape
    r = HC.shape[0]
    A_t = np.block([[A, np.zeros((n, r))], [HC @ A, np.eye(r)]])
    B_t = np.vstack([B, HC @ B])
    C_t = np.hstack([np.zeros((r, n)), np.eye(r)])

    def predict(x_bar, moves):
        out = []
        for j in range(N_P):
            dU = moves[j] if j < N_C else np.zeros(m)
            x_bar = A_t @ x_bar + B_t @ dU
            out.append(C_t @ x_bar)
        return np.concatenate(out)

    zero_moves = np.zeros((N_C, m))
    x_bar = np.concatenate([x - x_prev, HC @ x])
    free = predict(x_bar, zero_moves)
    G = np.column_stack(
        [predict(np.zeros(n + r), np.eye(N_C * m)[:, i].reshape(N_C, m)) for i in range(N_C * m)]
    )
    Q_bar = np.kron(np.eye(N_P), Q)
    hess = G.T @ Q_bar @ G + np.kron(np.eye(N_C), R_I)
    dU = np.linalg.solve(hess, G.T @ Q_bar @ (np.tile(setpoint, N_P) - free))
    return dU[:m]


def test_integral_mpc_matches_the_textbook_augmented_form():
    mpc = integral()
    rng = np.random.default_rng(4)
    x_prev, x = rng.standard_normal(7), rng.standard_normal(7)
    setpoint = np.array([50.0, 5.0])
    mpc.step(x_prev, setpoint, np.zeros(2))  # remember x̂_{k−1}
    u, _ = mpc.step(x, setpoint, np.zeros(2))
    np.testing.assert_allclose(
        u, textbook_first_move(mpc, x_prev, x, setpoint), rtol=1e-8, atol=1e-10
    )


def test_integral_augmented_model_is_eq_24_to_26():
    A, B = discretize(A_C, B_C, DT_I_S)
    A_aug, B_aug, H_aug = augmented_model(A, B, HC)
    np.testing.assert_array_equal(A_aug[:7, :7], A)
    np.testing.assert_array_equal(A_aug[7:, :7], HC)
    np.testing.assert_array_equal(A_aug[7:, 7:], np.eye(2))
    np.testing.assert_array_equal(B_aug[7:], 0.0)
    np.testing.assert_array_equal(H_aug, np.hstack([HC, np.eye(2)]))


def test_unconstrained_integral_mpc_is_stable_and_offset_free():
    mpc = integral()
    assert np.max(np.abs(mpc.closed_loop_eigenvalues)) < 1.0
    setpoint = np.array([100.0, 10.0])
    x, u = np.zeros(7), np.zeros(2)
    for _ in range(1200):  # 60 s
        u, info = mpc.step(x, setpoint, u)
        assert info.mode is StepMode.SOLVED_UNCONSTRAINED
        x = mpc.A @ x + mpc.B @ u
    np.testing.assert_allclose(HC @ x, setpoint, rtol=1e-6)


@pytest.mark.parametrize("solver", ["hildreth", "pqp"])
def test_constrained_integral_mpc_respects_limits_and_matches_osqp(solver):
    # Table 5.2's R: with the cheap throttle of R_I, 𝓗 has cond ≈ 1.7e6 and the dual iterations
    # run into their caps (the fallback then holds the limits, but the QP path is not tested).
    mpc = integral(limits=LIMITS, solver=solver, R=R)
    n_steps = IMPC_STEPS[solver]
    inputs, infos, records = run_constrained(mpc, steps_setpoints(n_steps, n_steps // 2), DT_I_S)
    assert_within_limits(inputs, np.zeros(2), DT_I_S)
    assert mpc.fallback_count <= IMPC_MAX_FALLBACKS[solver]
    assert len(records) > 20
    session = OSQPSession(mpc.H_qp, mpc.constraints.M)
    for f, gamma, u, u_prev in records:
        ref = session.solve(f, gamma)
        assert ref.found
        np.testing.assert_allclose(u, u_prev + ref.x[:2], rtol=0, atol=QP_MATCH_ATOL[solver])


def test_integral_fallback_when_rates_cannot_reach_the_position_box():
    mpc = integral(limits=LIMITS)
    u0 = np.array([0.0, LIMITS.position_min[1] - 0.1])  # elevator 0.1 below, 0.052 per step
    inputs, infos, _ = run_constrained(mpc, [np.array([0.0, 0.0])] * 10, DT_I_S, u0=u0)
    assert np.all(np.isfinite(inputs))
    assert infos[0].mode is StepMode.FALLBACK and infos[0].box_empty
    assert mpc.fallback_count >= 1
    inside = np.flatnonzero(inputs[:, 1] >= LIMITS.position_min[1] - LIMIT_ATOL)
    assert inside[0] <= 2
    assert_within_limits(inputs[inside[0] + 1 :], inputs[inside[0]], DT_I_S)


def test_qp_hessians_are_exactly_symmetric():
    """H_qp is symmetric to the bit, so it is the H that DualQP keeps (callers compare them)."""
    for mpc in (efficient(limits=LIMITS), integral(limits=LIMITS, R=R)):
        np.testing.assert_array_equal(mpc.H_qp, mpc.H_qp.T)
        np.testing.assert_array_equal(mpc._qp.dual.H, mpc.H_qp)


@pytest.mark.parametrize("solver", ["hildreth", "pqp"])
def test_unconstrained_steps_skip_only_an_identity_projection(solver):
    """Where the unconstrained optimum meets M U ≤ γ, projecting it would change nothing."""
    mpc = efficient(limits=LIMITS, solver=solver)
    inputs, infos, _ = run_constrained(mpc, steps_setpoints(1500, 700), DT_S)
    previous = np.vstack([np.zeros(2), inputs[:-1]])
    modes = {info.mode for info in infos}
    assert {StepMode.SOLVED_UNCONSTRAINED, StepMode.SOLVED_QP} <= modes
    for u, u_prev, info in zip(inputs, previous, infos, strict=True):
        if info.mode is StepMode.SOLVED_UNCONSTRAINED:
            projected, empty = LIMITS.nearest_admissible(u, u_prev, DT_S)
            np.testing.assert_array_equal(u, projected)
            assert not empty and not info.box_empty and info.iterations == 0
