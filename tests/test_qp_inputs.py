"""Strict inputs, certified stopping, warm starts that cannot hurt (issue 12's cases)."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.qp import SOLVERS, DualQP, DualStatus, QPProblem, _common, hildreth, pqp
from controllers.qp import dual as dual_module

solver_names = pytest.mark.parametrize("name", sorted(SOLVERS))
GT = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [-1.0, 2.0]])


@solver_names
def test_transposed_G_is_refused_with_a_clear_message(name):
    with pytest.raises(ValueError, match=r"G has shape \(2, 4\), expected \(m, 2\)"):
        SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], GT.T, [1.0, 1.0, 1.5, 2.0])
    sol = SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], GT, [1.0, 1.0, 1.5, 2.0])
    assert sol.found
    np.testing.assert_allclose(sol.x, [0.75, 0.75], atol=1e-6)


@solver_names
def test_zero_row_with_rounding_is_no_contradiction(name):
    sol = SOLVERS[name].solve_qp(np.eye(2), [-1.0, -1.0], [[0.0, 0.0], [1.0, 1.0]], [-1e-17, 1.0])
    assert sol.status is DualStatus.CONVERGED
    np.testing.assert_allclose(sol.x, [0.5, 0.5], atol=1e-6)
    bad = SOLVERS[name].solve_qp(np.eye(2), [-1.0, -1.0], [[0.0, 0.0], [1.0, 1.0]], [-1e-3, 1.0])
    assert bad.status is DualStatus.INFEASIBLE_SUSPECTED


@solver_names
def test_plus_inf_bound_drops_the_row(name):
    h = [1.0, np.inf, 1.5, 2.0]
    sol = SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], GT, h)
    ref = SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], GT[[0, 2, 3]], [1.0, 1.5, 2.0])
    assert sol.found and sol.z.shape == (4,) and sol.z[1] == 0.0
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-12)
    np.testing.assert_allclose(sol.z[[0, 2, 3]], ref.z, atol=1e-12)
    free = SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], GT, np.full(4, np.inf))
    np.testing.assert_allclose(free.x, [3.0, 3.0])


@solver_names
def test_no_constraints_as_none_and_one_row_as_a_vector(name):
    sol = SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], None, None)
    assert sol.found and sol.iterations == 0
    np.testing.assert_allclose(sol.x, [3.0, 3.0])
    one = SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], [1.0, 0.0], [1.0])
    np.testing.assert_allclose(one.x, [1.0, 3.0], atol=1e-7)
    with pytest.raises(ValueError, match="both be given"):
        SOLVERS[name].solve_qp(np.eye(2), [-3.0, -3.0], None, [1.0])


@pytest.mark.parametrize(("P", "q", "G", "h", "match"), [
    (np.eye(2), [np.nan, 0.0], GT, np.ones(4), "q has non-finite"),
    (np.eye(2), [0.0, 0.0], GT, [1.0, np.nan, 1.0, 1.0], "h has NaN"),
    (np.eye(2), [0.0, 0.0], GT, [1.0, -np.inf, 1.0, 1.0], "-inf"),
    (np.eye(2), [0.0, 0.0], GT, [1.0, 1.0], r"h has shape \(2,\), expected \(4,\)"),
    ([[1.0, 0.5], [0.0, 1.0]], [0.0, 0.0], GT, np.ones(4), "symmetric"),
    ([[1.0, 0.0], [0.0, -1.0]], [0.0, 0.0], GT, np.ones(4), "positive definite"),
    (np.eye(3), [0.0, 0.0], GT, np.ones(4), r"P has shape \(3, 3\)"),
])
@solver_names
def test_bad_input_is_one_clear_error(name, P, q, G, h, match):
    with pytest.raises(ValueError, match=match):
        SOLVERS[name].solve_qp(P, q, G, h)


def test_problem_keeps_the_given_rows():
    problem = QPProblem.from_arrays(np.eye(2), [0.0, 0.0], GT, [1.0, np.inf, 1.0, np.inf])
    assert problem.G.shape == (2, 2) and problem.rows.tolist() == [0, 2]
    np.testing.assert_array_equal(problem.expand(np.array([5.0, 7.0])), [5.0, 0.0, 7.0, 0.0])


def test_vectorised_grouping_of_parallel_rows():
    """100 rows, half of them positive multiples of the others (the 16 ms case of the issue,
    now one matrix product; its time is measured in benchmarks/bench_qp.py)."""
    rng = np.random.default_rng(0)
    G = rng.standard_normal((50, 8))
    M = np.vstack([G, 2.0 * G, np.zeros((1, 8)), 1e-300 * G[:1]])
    qp = DualQP(np.eye(8), M)
    assert [g.tolist() for g in qp.groups] == [[i, 50 + i] for i in range(50)]
    assert qp.zero_rows.tolist() == [100, 101]  # a row 1e-300 times the others is a zero row
    assert dual_module.ZERO_ROW_RTOL < 1e-12


@pytest.mark.parametrize("module", [hildreth, pqp])
@pytest.mark.parametrize("factor", [1e-6, 1.0, 1e6])
def test_certified_stopping_is_relative(module, factor):
    """HS76 with q and h scaled: CONVERGED stays accurate relative to the solution's scale."""
    from controllers.qp import problems

    p = problems.hs76()
    ref = SOLVERS["active_set"].solve_qp(p.P, factor * p.q, p.G, factor * p.h)
    sol = module.solve_qp(p.P, factor * p.q, p.G, factor * p.h)
    assert ref.found
    if sol.found:
        scale = max(1.0, float(np.max(np.abs(ref.x))))
        assert np.max(np.abs(sol.x - ref.x)) <= 1e-6 * scale
        assert sol.residuals is not None and sol.residuals.primal_rel <= 1e-6


@pytest.mark.parametrize("module", [hildreth, pqp])
def test_certificate_branch_keeps_iterating(module):
    """tol = 1e3 makes the change test pass at once: without the certificate the solver would
    stop after one iteration far from the optimum (the branch the certificate decides)."""
    from controllers.qp import problems

    p = problems.hs76()
    qp = DualQP(p.P, p.G)
    W, Z = qp.dual_data(p.q, p.h)
    lam = np.zeros(Z.size)
    assert not _common.certified(Z, lam, W @ lam + Z, 1e-6, None, float(np.max(np.diag(W))))
    res = module.solve_dual(W, Z, tol=1e3)
    assert res.converged and res.iterations > 1


@pytest.mark.parametrize("module", [hildreth, pqp])
def test_stale_warm_start_costs_at_most_twice_the_cold_iterations(module):
    """λ₀ = 1e3 on a problem that needs ~50 cold sweeps: the warm start is abandoned at once."""
    from controllers.qp import problems

    p = problems.hs76()
    qp = DualQP(p.P, p.G)
    W, Z = qp.dual_data(p.q, p.h)
    cold = module.solve_dual(W, Z)
    stale = module.solve_dual(W, Z, lam0=np.full(Z.size, 1e3))
    assert cold.converged and stale.converged
    assert 20 <= cold.iterations and stale.iterations <= 2 * cold.iterations
    np.testing.assert_allclose(W @ stale.lam + Z, W @ cold.lam + Z, atol=1e-5)


def test_pqp_race_keeps_a_good_warm_start_and_bounds_a_stale_one():
    """The race's branches: a near-optimal warm start wins within the solo trial (no cold
    sweeps spent), a stale one kept by the objective test loses to the cold start at exactly
    twice its sweeps, one above the cold start's objective is dropped, and the numpy reference
    takes the same branches."""
    from controllers.qp import problems, settings

    p = problems.wheeled_balancing(1)[0]
    qp = DualQP(p.P, p.G)
    W, Z = qp.dual_data(p.q, p.h)
    for solve in (pqp.solve_dual, pqp.solve_dual_numpy):
        cold = solve(W, Z)
        near = solve(W, Z, lam0=cold.lam * (1 + 1e-9))
        stale = solve(W, Z, lam0=qp.to_groups(np.full(p.h.size, 1e3)))  # below cold's q(λ⁰)
        dropped = solve(W, Z, lam0=np.full(Z.size, 1e3))  # above it: never raced
        assert dropped.iterations == cold.iterations
        assert cold.iterations > 2 * settings.WARM_TRIAL
        assert near.converged and near.iterations <= settings.WARM_TRIAL
        assert stale.converged and stale.iterations == 2 * cold.iterations
        np.testing.assert_allclose(W @ stale.lam + Z, W @ cold.lam + Z, atol=1e-6)


def test_a_good_warm_start_is_kept():
    """The abandon branch: a warm start below the cold start's dual objective is used."""
    from controllers.qp import problems

    p = problems.hs76()
    qp = DualQP(p.P, p.G)
    W, Z = qp.dual_data(p.q, p.h)
    cold = hildreth.solve_dual(W, Z)
    near = hildreth.solve_dual(W, Z, lam0=cold.lam * 1.01)
    assert near.iterations < cold.iterations
    assert _common.warm_or_cold(W, Z, cold.lam * 1.01, np.zeros(Z.size)) is not None
    assert _common.dual_objective(W, Z, cold.lam * 1.01) < 0.0
    stale = np.full(Z.size, 1e3)
    assert _common.warm_or_cold(W, Z, stale, np.zeros(Z.size)).max() == 0.0


@pytest.mark.parametrize("name", ["hildreth", "pqp", "active_set"])
def test_stale_warm_start_on_a_balancing_qp(name):
    """λ₀ = 1e3 on a QP Hildreth needs 54 cold sweeps for: within 2× the cold count (Hildreth
    and active set: equal, the stale start is dropped). For PQP the stale start's dual objective
    is below its cold start's, so it is kept and raced against the cold start (alone it took
    2447 iterations against 794 cold; raced, 2 × 794)."""
    from controllers.qp import problems

    p = problems.wheeled_balancing(1)[0]
    qp = DualQP(p.P, p.G)
    solve_dual = SOLVERS[name].solve_dual
    U_c, cold = qp.solve(p.q, p.h, solve_dual)
    U_s, stale = qp.solve(p.q, p.h, solve_dual, lam0=np.full(p.h.size, 1e3))
    assert cold.converged and stale.converged
    assert stale.iterations <= 2 * cold.iterations
    np.testing.assert_allclose(U_s, U_c, rtol=0, atol=1e-6)
    W, Z = qp.dual_data(p.q, p.h)  # the numpy reference takes the same branch
    ref = SOLVERS[name].solve_dual_numpy(W, Z, lam0=qp.to_groups(np.full(p.h.size, 1e3)))
    assert ref.iterations <= 2 * cold.iterations


def test_rounding_allowance_agrees_with_the_kernels():
    from controllers.qp import kernels, settings

    assert kernels.ROUNDING == _common.ROUNDING
    assert kernels.WARM_TRIAL == settings.WARM_TRIAL
    from controllers.qp import active_kernel

    assert active_kernel.ROUNDING == _common.ROUNDING
