"""The compiled dual kernels against the numpy reference they replace.

``hildreth.solve_dual`` / ``pqp.solve_dual`` run ``controllers.qp.kernels``; ``solve_dual_numpy``
is the reference (the pure loop of ``_common.iterate``). Passed to ``DualQP.solve``, the first
take the compiled online path, the second DualQP's numpy path. Both must give the same status and
the same iteration count, and λ and U to rounding: the kernels' loops sum in another order than
BLAS's matrix products (and Hildreth's KKT test reads its running gradient), so they agree to
~1e-13 relative, not bit for bit. Where W is singular (more rows than variables) λ is not unique
and the rounding differences walk along W's null space, growing like √iterations: measured on
3000 problems (a third infeasible) at these caps, max 6e-13 relative after 5000 sweeps (1.8e-12
after 50 000), while U agreed to 1e-14; statuses and iteration counts never differed. The
reference's caps are lowered to keep its runs short; the caps themselves are then exercised too.
Since the stopping test became the relative certificate (``_common.certified``), whose gap λᵀs
sits near the rounding of s on slowly converging problems, the two may stop one sweep apart
(measured: a few in 100 generated problems, by up to 2 %); then λ and U agree to those sweeps'
changes.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_qp_solvers import add_contradiction, problems, random_qp

from controllers.qp import SOLVERS, DualQP, DualStatus, _common, active_set, dual, hildreth, pqp

needs_kernels = pytest.mark.skipif(_common.kernels() is None, reason="numba not usable")
pytestmark = needs_kernels

LAM_RTOL = 1e-12
"""|λ_kernel − λ_numpy| ≤ LAM_RTOL · max(1, max λ) · max(1, √(iterations / 1000)), and |ΔU| with
max(1, max λ, max |U|) as the scale."""
CAPS = {"hildreth": 5_000, "pqp": 2_000, "active_set": 10_000}
"""Iteration caps for these comparisons (the reference's sweeps cost ~20 µs each)."""
REFERENCES = {"hildreth": hildreth.solve_dual_numpy, "pqp": pqp.solve_dual_numpy,
              "active_set": active_set.solve_dual_numpy}
solver_names = pytest.mark.parametrize("name", sorted(SOLVERS))


STEP_ATOL = 2e-6
"""When the two stop j sweeps apart, λ and U differ by those sweeps' changes (each ≤ tol)."""


def assert_same(kernel, reference, U=None, U_ref=None):
    assert kernel.status is reference.status
    # The certificate compares λᵀs with a threshold that s's rounding (loop against BLAS order)
    # can straddle on a slowly converging problem: then the two stop a few sweeps apart
    # (measured: up to 0.5 % of ~1300 sweeps on a singular W, where λ walks by rounding).
    apart = abs(kernel.iterations - reference.iterations)
    assert apart <= max(2, 0.05 * reference.iterations)
    walk = max(1.0, np.sqrt(reference.iterations / 1000))
    scale = max(1.0, float(np.max(np.abs(reference.lam), initial=0.0))) * walk
    if apart:
        scale *= (apart + 1) * STEP_ATOL / LAM_RTOL
    np.testing.assert_allclose(kernel.lam, reference.lam, rtol=0, atol=LAM_RTOL * scale)
    if U is not None:  # U = −H⁻¹(f + ½Dᵀλ) carries λ's rounding (‖H⁻¹‖ ≤ 1 here)
        u_scale = max(scale, float(np.max(np.abs(U_ref))))
        np.testing.assert_allclose(U, U_ref, rtol=0, atol=LAM_RTOL * u_scale)


def dual_pair(name, qp, q, h, **options):
    """The same QP through DualQP's compiled path and its numpy path."""
    U, res = qp.solve(q, h, SOLVERS[name].solve_dual, max_iter=CAPS[name], **options)
    U_ref, ref = qp.solve(q, h, REFERENCES[name], max_iter=CAPS[name], **options)
    return U, res, U_ref, ref


def test_method_and_status_codes_agree():
    kernels = _common.kernels()
    assert (kernels.HILDRETH, kernels.PQP) == (_common.HILDRETH_KERNEL, _common.PQP_KERNEL)
    codes = (kernels.CONVERGED, kernels.ITERATION_CAP, kernels.INFEASIBLE)
    assert [_common.STATUS[c] for c in codes] == [
        DualStatus.CONVERGED, DualStatus.ITERATION_CAP, DualStatus.INFEASIBLE_SUSPECTED]
    assert kernels.HEURISTICS == (_common.FIRST_CHECK, _common.GROWTH, _common.RAY_W_TOL,
                                  _common.RAY_Z_TOL, _common.CAP_W_TOL, _common.BLOWUP)


@solver_names
@settings(max_examples=100, deadline=None)
@given(problem=problems)
def test_dual_qp_kernel_matches_numpy_path(name, problem):
    P, q, G, h = problem
    U, res, U_ref, ref = dual_pair(name, DualQP(P, G), q, h)
    assert_same(res, ref, U, U_ref)


@solver_names
@settings(max_examples=50, deadline=None)
@given(problem=problems, seed=st.integers(0, 2**32 - 1))
def test_infeasible_kernel_matches_numpy_path(name, problem, seed):
    P, q, G, h = add_contradiction(problem, seed)
    qp = DualQP(P, G)
    U, res, U_ref, ref = dual_pair(name, qp, q, h)
    assert res.status is not DualStatus.CONVERGED
    assert_same(res, ref, U, U_ref)


@solver_names
@settings(max_examples=50, deadline=None)
@given(problem=problems, seed=st.integers(0, 2**32 - 1))
def test_zero_and_parallel_rows_and_warm_starts_match(name, problem, seed):
    """Zero rows (some with γ < 0), merged multiples of rows, warm starts from a perturbed λ."""
    P, q, G, h = problem
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, h.size, 2)
    scale = rng.uniform(0.5, 2.0, 2)
    G2 = np.vstack([G, scale[:, None] * G[pick], np.zeros((2, q.size))])
    h2 = np.concatenate([h, scale * (h[pick] + rng.uniform(-0.02, 0.5, 2)), [0.5, 0.0]])
    order = rng.permutation(h2.size)
    G2, h2 = G2[order], h2[order]
    qp = DualQP(P, G2)
    U, res, U_ref, ref = dual_pair(name, qp, q, h2)
    assert_same(res, ref, U, U_ref)
    lam0 = ref.lam * rng.uniform(0.5, 1.5, ref.lam.size) + rng.uniform(0.0, 0.1, ref.lam.size)
    U, res, U_ref, ref = dual_pair(name, qp, q + 0.1, h2, lam0=lam0)
    assert_same(res, ref, U, U_ref)
    h2[np.flatnonzero(~np.any(G2, axis=1))[0]] = -0.5  # 0·x ≤ −0.5: infeasible whatever λ does
    U, res, U_ref, ref = dual_pair(name, qp, q, h2)
    assert res.status is DualStatus.INFEASIBLE_SUSPECTED
    assert_same(res, ref, U, U_ref)


@solver_names
@settings(max_examples=60, deadline=None)
@given(problem=problems, seed=st.integers(0, 2**32 - 1))
def test_solve_dual_kernel_matches_numpy(name, problem, seed):
    """The public solve_dual (validated, compiled) on (W, Z), cold and warm."""
    P, q, G, h = problem
    if seed % 3 == 0:
        P, q, G, h = add_contradiction((P, q, G, h), seed)
    W, Z = DualQP(P, G).dual_data(q, h)
    rng = np.random.default_rng(seed)
    for lam0 in (None, rng.uniform(-0.1, 1.0, Z.size)):
        res = SOLVERS[name].solve_dual(W, Z, lam0=lam0, max_iter=CAPS[name])
        ref = REFERENCES[name](W, Z, lam0=lam0, max_iter=CAPS[name])
        assert_same(res, ref)


@pytest.mark.parametrize("r", [0.5, "array"])
def test_pqp_shift_kernel_matches_numpy(r):
    P, q, G, h = random_qp(5, 4, 12, 20.0)
    qp = DualQP(P, G)
    W, Z = qp.dual_data(q, h)
    shift = np.linspace(0.0, 1.0, Z.size) if r == "array" else r
    assert_same(pqp.solve_dual(W, Z, r=shift), pqp.solve_dual_numpy(W, Z, r=shift))
    U, res, U_ref, ref = dual_pair("pqp", qp, q, h, r=shift)
    assert_same(res, ref, U, U_ref)
    with pytest.raises(ValueError, match="W_ii"):
        qp.solve(q, h, pqp.solve_dual, r=-np.diag(W))


def test_integral_mpc_sized_qp_matches():
    """A larger dual (k = 16 after merging), warm started along a sequence of right-hand sides."""
    P, q, G, h = random_qp(21, 6, 16, 80.0)
    qp = DualQP(P, np.vstack([G, 3.0 * G]))
    lam_k = lam_n = None
    rng = np.random.default_rng(2)
    for _ in range(20):
        q_i = q + rng.standard_normal(q.size)
        h_i = np.tile(h, 2) * 3.0 ** np.repeat([0, 1], h.size) + rng.uniform(-0.2, 0.2, 2 * h.size)
        U, res = qp.solve(q_i, h_i, hildreth.solve_dual, lam0=lam_k)
        U_ref, ref = qp.solve(q_i, h_i, hildreth.solve_dual_numpy, lam0=lam_n)
        assert_same(res, ref, U, U_ref)
        lam_k, lam_n = res.lam, ref.lam


def test_shortcut_returns_the_unconstrained_minimiser_exactly():
    P, q = np.diag([1.0, 4.0]), np.array([-1.0, 2.0])
    G = np.array([[1.0, 0.0], [0.0, -1.0], [0.0, 0.0], [2.0, 0.0]])
    h = np.array([2.0, 1.0, 0.0, 4.0])
    qp = DualQP(P, G)
    for solve_dual in (hildreth.solve_dual, hildreth.solve_dual_numpy, pqp.solve_dual):
        U, res = qp.solve(q, h, solve_dual)
        assert res.iterations == 0 and res.status is DualStatus.CONVERGED
        np.testing.assert_array_equal(U, -qp.H_inv @ q)
        np.testing.assert_array_equal(res.lam, 0.0)
    h[2] = -1.0  # zero row, γ < 0: infeasible even though U meets every other row
    assert qp.solve(q, h, hildreth.solve_dual)[1].status is DualStatus.INFEASIBLE_SUSPECTED


@pytest.mark.parametrize("solve_dual", [hildreth.solve_dual, hildreth.solve_dual_numpy],
                         ids=["kernel", "numpy"])
def test_bad_online_data_raises_in_both_paths(solve_dual):
    P, q, G, h = random_qp(3, 3, 8, 10.0)
    qp = DualQP(P, G)
    active_h = h - 10.0  # every row active: the solver runs
    with pytest.raises(ValueError, match="finite"):
        qp.solve(np.array([np.nan, 0.0, 0.0]), active_h, solve_dual)
    minus_inf = active_h.copy()
    minus_inf[2] = -np.inf
    with pytest.raises(ValueError, match="finite"):
        qp.solve(q, minus_inf, solve_dual)
    with pytest.raises(ValueError, match="finite"):
        qp.solve(q, active_h, solve_dual, lam0=np.full(8, np.nan))
    with pytest.raises(ValueError, match="lam0"):
        qp.solve(q, active_h, solve_dual, lam0=np.zeros(7))
    with pytest.raises(ValueError, match="sizes"):
        qp.solve(q[:2], h, solve_dual)
    with pytest.raises(ValueError, match="tol"):
        qp.solve(q, active_h, solve_dual, tol=0.0)
    with pytest.raises(TypeError):
        qp.solve(q, active_h, solve_dual, not_an_option=1.0)


def test_options_reach_the_kernel_and_are_cached_per_value():
    P, q, G, h = random_qp(11, 5, 20, 30.0)
    qp = DualQP(P, G)
    loose = qp.solve(q, h, hildreth.solve_dual, tol=1e3, kkt_tol=1e3)[1]
    assert loose.iterations == 1
    tight = qp.solve(q, h, hildreth.solve_dual, tol=1e-12, kkt_tol=1e-12)[1]
    assert tight.iterations > qp.solve(q, h, hildreth.solve_dual)[1].iterations
    capped = qp.solve(q, h, hildreth.solve_dual, tol=1e-14, kkt_tol=1e-14, max_iter=3)[1]
    assert capped.iterations == 3 and capped.status is DualStatus.ITERATION_CAP
    again = qp.solve(q, h, hildreth.solve_dual, tol=1e3, kkt_tol=1e3)[1]
    np.testing.assert_array_equal(again.lam, loose.lam)


def test_unregistered_solvers_take_the_numpy_path():
    P, q, G, h = random_qp(8, 4, 12, 10.0)
    qp = DualQP(P, G)
    calls = []

    def wrapped(W, Z, **options):
        calls.append(Z)
        return hildreth.solve_dual_numpy(W, Z, **options)

    U, res = qp.solve(q, h, wrapped)
    assert len(calls) == 1 and res.converged
    assert_same(res, qp.solve(q, h, hildreth.solve_dual)[1])
    assert dual._KERNEL_SETUPS.keys() == {  # noqa: SLF001
        hildreth.solve_dual, pqp.solve_dual, active_set.solve_dual}


def test_without_numba_everything_runs_the_reference(monkeypatch):
    P, q, G, h = random_qp(9, 4, 12, 10.0)
    W, Z = DualQP(P, G).dual_data(q, h)
    compiled = [DualQP(P, G).solve(q, h, s.solve_dual) for s in (hildreth, pqp)]
    monkeypatch.setattr(_common, "kernels", lambda: None)
    for module, (U_c, res_c) in zip((hildreth, pqp), compiled, strict=True):
        res = module.solve_dual(W, Z)
        ref = module.solve_dual_numpy(W, Z)
        np.testing.assert_array_equal(res.lam, ref.lam)
        assert res.iterations == ref.iterations
        qp = DualQP(P, G)
        U, res = qp.solve(q, h, module.solve_dual)
        assert qp._kernel_data == {}  # noqa: SLF001 (the numpy path ran)
        assert_same(res_c, res, U_c, U)


def reference_groups(M, norms):
    """DualQP's grouping as first written: row by row against each group's first row."""
    groups, heads = [], []
    for i in np.flatnonzero(norms > 0.0):
        unit = M[i] / norms[i]
        for rows, head in zip(groups, heads, strict=True):
            if np.max(np.abs(unit - head)) <= dual.PARALLEL_ATOL:
                rows.append(int(i))
                break
        else:
            groups.append([int(i)])
            heads.append(unit)
    return groups


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 4), k=st.integers(1, 20))
def test_vectorised_index_maps_match_their_loops(seed, n, k):
    """Grouping, tightest row per group and the warm-start map, against loop versions."""
    rng = np.random.default_rng(seed)
    base = rng.integers(-1, 2, (k, n)).astype(float)  # many parallel and zero rows
    M = base * rng.choice([1.0, 2.0, 0.5], (k, 1))
    M[rng.random(k) < 0.2] += 1e-12 * rng.standard_normal(n)  # at the merging tolerance
    qp = DualQP(np.eye(n), M)
    norms = np.linalg.norm(M, axis=1)
    norms[norms <= dual.ZERO_ROW_RTOL * norms.max()] = 0.0  # DualQP's zero rows
    assert [g.tolist() for g in qp.groups] == reference_groups(M, norms)
    gamma = rng.integers(-3, 4, k).astype(float)  # ties on purpose
    chosen, bound = qp._tightest(gamma)  # noqa: SLF001
    for j, rows in enumerate(qp.groups):
        scaled = gamma[rows] / norms[rows]
        assert chosen[j] == rows[np.argmin(scaled)] and bound[j] == np.min(scaled)
    lam = rng.uniform(0.0, 2.0, k)
    expected = [float(np.sum(lam[rows] * norms[rows])) for rows in qp.groups]
    np.testing.assert_allclose(qp.to_groups(lam), expected, rtol=1e-14, atol=0)  # sum order


def test_odd_inputs_do_not_compile_new_kernel_signatures():
    """Lists, float32, column vectors, read-only views, k = 1: each kernel keeps one signature
    (a new one would compile for seconds in the middle of a run)."""
    kernels = _common.kernels()
    qp = DualQP(np.eye(2), [[1.0, 0.0], [0.0, 1.0]])
    read_only = np.ones(2)
    read_only.setflags(write=False)
    for f, gamma, lam0 in (
        ([-3.0, 0.0], [1, 1], None),
        (np.array([[-3.0], [0.0]], dtype=np.float32), read_only, read_only),
        (np.broadcast_to(np.array([-3.0]), (2,)), np.ones((2, 1)), [0.5, 0.0]),
    ):
        for solve_dual in (hildreth.solve_dual, pqp.solve_dual):
            U, res = qp.solve(f, gamma, solve_dual, lam0=lam0)
            assert res.converged
    for W, Z in (([[1.0]], [-1.0]), (np.eye(2, dtype=np.float32), read_only - 2.0)):
        hildreth.solve_dual(W, Z, lam0=np.ones(len(Z)))
        pqp.solve_dual(W, Z, r=0.1)
    for kernel in (kernels.dual_solve, kernels.hildreth, kernels.pqp):
        assert len(kernel.signatures) == 1, kernel.signatures
