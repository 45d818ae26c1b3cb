"""The dual active-set solver: exactness, warm starts, the infeasibility certificate."""

from __future__ import annotations

import numpy as np
import pytest
from test_qp_solvers import add_contradiction, quadprog_solution, random_qp

from controllers.qp import DualQP, DualStatus, active_kernel, active_set, problems


def test_exact_on_a_small_qp():
    sol = active_set.solve_qp(np.eye(2), [-3.0, -3.0], [[1.0, 1.0]], [1.5])
    assert sol.found and sol.iterations == 1
    np.testing.assert_allclose(sol.x, [0.75, 0.75], rtol=0, atol=1e-15)
    np.testing.assert_allclose(sol.z, [2.25], rtol=0, atol=1e-14)


@pytest.mark.parametrize("seed", range(20))
def test_matches_quadprog_to_rounding(seed):
    P, q, G, h = random_qp(seed, 6, 25, 50.0)
    ref = quadprog_solution(P, q, G, h)
    for sol in (active_set.solve_qp(P, q, G, h),  # one compiled call
                active_set.solve_qp(P, q, G, h, initvals=ref.x)):  # DualQP, warm
        assert sol.found
        np.testing.assert_allclose(sol.x, ref.x, rtol=0, atol=1e-10)
        np.testing.assert_allclose(sol.z, ref.z, rtol=0, atol=1e-9)


def test_infeasible_with_a_farkas_certificate():
    for seed in range(10):
        P, q, G, h = add_contradiction(random_qp(seed, 4, 12, 20.0), seed)
        qp = DualQP(P, G)
        W, Z = qp.dual_data(q, h)
        res = active_set.solve_dual(W, Z)
        assert res.status is DualStatus.INFEASIBLE_SUSPECTED
        d = res.certificate
        assert d is not None and np.all(d >= 0.0) and np.max(d) == pytest.approx(1.0)
        assert np.max(np.abs(W @ d)) <= 1e-9 * np.max(np.abs(W)) and Z @ d < 0.0
        U, dres = qp.solve(q, h, active_set.solve_dual)  # over the rows of M
        y = dres.certificate
        assert dres.status is DualStatus.INFEASIBLE_SUSPECTED and y is not None
        assert np.max(np.abs(qp.M.T @ y)) <= 1e-9 and h @ y < 0.0 and np.all(y >= 0.0)
        assert np.all(np.isfinite(U))


def test_warm_start_from_the_previous_active_set():
    """Along a sequence of right-hand sides the warm start needs fewer working-set changes."""
    P, q, G, h = random_qp(3, 8, 30, 40.0)
    qp = DualQP(P, G)
    rng = np.random.default_rng(1)
    lam = None
    warm_total = cold_total = 0
    for _ in range(20):
        q_i = q + 0.05 * rng.standard_normal(q.size)
        U_w, warm = qp.solve(q_i, h, active_set.solve_dual, lam0=lam)
        U_c, cold = qp.solve(q_i, h, active_set.solve_dual)
        assert warm.converged and cold.converged
        np.testing.assert_allclose(U_w, U_c, rtol=0, atol=1e-12)
        warm_total += warm.iterations
        cold_total += cold.iterations
        lam = warm.lam
    assert warm_total < cold_total / 2


def test_stale_warm_start_is_harmless():
    p = problems.hs118()
    qp = DualQP(p.P, p.G)
    U_c, cold = qp.solve(p.q, p.h, active_set.solve_dual)
    U_s, stale = qp.solve(p.q, p.h, active_set.solve_dual, lam0=np.full(p.h.size, 1e3))
    assert cold.converged and stale.converged
    np.testing.assert_allclose(U_s, U_c, rtol=0, atol=1e-9)
    assert stale.iterations <= 2 * cold.iterations


def test_dependent_rows_take_the_null_step():
    """Three rows in two dimensions, all active at the optimum of a shifted target: the third
    is a combination of the first two and must not enter a singular working set."""
    G = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    sol = active_set.solve_qp(np.eye(2), [-5.0, -5.0], G, [1.0, 1.0, 2.0])
    assert sol.found
    np.testing.assert_allclose(sol.x, [1.0, 1.0], atol=1e-14)
    assert active_kernel.SINGULAR_RTOL < 1e-9


def test_uncertified_answer_is_not_converged():
    """A cap of one change cannot reach HS118's optimum: ITERATION_CAP, x finite."""
    p = problems.hs118()
    sol = active_set.solve_qp(p.P, p.q, p.G, p.h, max_iter=1)
    assert sol.status is DualStatus.ITERATION_CAP and np.all(np.isfinite(sol.x))


def test_kernel_and_numpy_reference_agree():
    for seed in range(5):
        P, q, G, h = random_qp(seed, 5, 20, 30.0)
        W, Z = DualQP(P, G).dual_data(q, h)
        a = active_set.solve_dual(W, Z)
        b = active_set.solve_dual_numpy(W, Z)
        assert a.status is b.status and a.iterations == b.iterations
        np.testing.assert_allclose(a.lam, b.lam, rtol=0, atol=1e-12)


def test_stale_warm_start_is_dropped_before_the_first_step():
    """λ₀ = 1e3 on a walking QP: its dual objective is above 0 (the cold start's), so the
    solver starts cold; measured 14 working-set changes instead of 2 before this branch."""
    p = problems.lipm_walking(3)[2]
    W, Z = DualQP(p.P, p.G).dual_data(p.q, p.h)
    cold = active_set.solve_dual(W, Z)
    stale = active_set.solve_dual(W, Z, lam0=np.full(Z.size, 1e3))
    assert cold.converged and stale.converged
    assert stale.iterations == cold.iterations
    near = active_set.solve_dual(W, Z, lam0=cold.lam)  # a good warm start is kept
    assert near.converged and near.iterations == 0


def test_a_bound_qp_solved_with_no_working_set_change_is_a_solved_qp():
    """The step classification's branch: the active-set solver warm-started from an optimal
    working set reports 0 iterations on a QP whose row binds; that step is SOLVED_QP (λ ≠ 0),
    not the unconstrained shortcut, which only a feasible unconstrained minimiser is."""
    from controllers.mpc.step import StepMode, WarmQP

    step = WarmQP(np.eye(2), np.array([[1.0, 1.0]]), "active_set")
    f, gamma = np.array([-3.0, -3.0]), np.array([1.0])  # U_unc = (3, 3) violates U₁ + U₂ ≤ 1
    U, first, mode = step.solve(f, gamma)
    assert mode is StepMode.SOLVED_QP and first.iterations >= 1
    U, again, mode = step.solve(f, gamma)  # warm: the same working set is optimal at once
    assert again.iterations == 0 and again.lam.any()
    assert mode is StepMode.SOLVED_QP
    np.testing.assert_allclose(U, [0.5, 0.5], atol=1e-12)
    U, free, mode = step.solve(f, np.array([10.0]))  # U_unc feasible: the shortcut
    assert mode is StepMode.SOLVED_UNCONSTRAINED and not free.lam.any()
