"""Parallel quadratic programming, PQP (thesis Algorithm 5, eq. 136; Brand et al., MERL).

Multiplicative update of all multipliers at once (the "parallel" in PQP: every λᵢ is updated
from the same λᵛ, Jacobi style)

    λᵢ ← λᵢ · (Zᵢ⁻ + (W⁻ λ)ᵢ) / (Zᵢ⁺ + (W⁺ λ)ᵢ),

with Z⁺ = max(Z, 0), Z⁻ = max(−Z, 0), W⁺ = max(W, 0) + diag(r), W⁻ = max(−W, 0) + diag(r).
A fixed point with λᵢ > 0 has (W λ + Z)ᵢ = 0, so the update needs a strictly positive start
λ⁰ > 0 (λ⁰ = 0 is a fixed point of every component) and a positive denominator, which
Wᵢᵢ + rᵢ > 0 guarantees (ERRATA). After zero rows of M are removed every Wᵢᵢ > 0, so the
smallest admissible shift is r = 0 (Table 5.2), the default; a larger r only slows convergence.
Convergence is slower than Hildreth's: a multiplier that should be zero decays geometrically,
and the thesis's test on the change of λ alone can fire far from the optimum, which is why the
loop also requires the relative certificate (:func:`controllers.qp._common.certified`). Jacobi
updates can oscillate with period 2 on a PSD W, which the infeasibility test averages out.

:func:`solve_dual` runs the compiled kernel (:func:`controllers.qp.kernels.pqp`) and
:func:`solve_dual_numpy` the numpy reference, which it falls back on without numba.
"""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt

from controllers.qp import _common
from controllers.qp.dual import KernelCall, register_kernel, solve_qp_with
from controllers.qp.types import DualResult, FloatArray, PrimalMap, QPSolution

DEFAULT_TOL = 1e-6
"""Convergence threshold on the largest change of a multiplier (Table 5.2)."""
DEFAULT_KKT_TOL = 1e-6
"""Relative accuracy of the stopping certificate (:func:`controllers.qp._common.certified`):
CONVERGED means ‖U − U*‖₂ ≤ kkt_tol · max(1, ‖U‖∞) and a violation ≤ kkt_tol · row_scale."""
DEFAULT_MAX_ITER = 50_000
"""Iteration cap (Table 5.3 reports up to 3631 iterations on the longitudinal F-16)."""
COLD_START = 1.0
"""Cold start λ⁰ᵢ = COLD_START · max(Zᵢ⁻ / Wᵢᵢ, s) with s = max|Z| / max Wᵢᵢ (scale of one λ)."""
WARM_FLOOR = 1e-3
"""Warm-start components are lifted to at least WARM_FLOOR · tol (they must be > 0)."""


def solve_dual(
    W: npt.ArrayLike,
    Z: npt.ArrayLike,
    *,
    tol: float = DEFAULT_TOL,
    kkt_tol: float = DEFAULT_KKT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    lam0: npt.ArrayLike | None = None,
    r: float | npt.ArrayLike = 0.0,
    primal: PrimalMap | None = None,
) -> DualResult:
    """Minimise ½ λᵀ W λ + λᵀ Z over λ ≥ 0 by PQP's multiplicative update.

    Parameters
    ----------
    W : array_like
        Symmetric positive semidefinite matrix with a positive diagonal, shape (k, k).
    Z : array_like
        Linear term, shape (k,).
    tol : float
        Stop when maxᵢ |λᵢᵛ⁺¹ − λᵢᵛ| ≤ tol …
    kkt_tol : float
        … and the certificate holds to this relative accuracy (:mod:`controllers.qp._common`).
    max_iter : int
        Maximum number of iterations.
    lam0 : array_like, optional
        Warm start; components are lifted to at least ``WARM_FLOOR * tol`` so that λ⁰ > 0, and
        the cold start replaces it when its dual objective is lower.
    r : float or array_like
        Diagonal shift (scalar or shape (k,)), with Wᵢᵢ + rᵢ > 0 required.
    primal : PrimalMap, optional
        The primal behind (W, Z), for the certificate on U; None: the dual-only test.

    Returns
    -------
    DualResult
        Finite multipliers, status, number of iterations and solve time.

    Raises
    ------
    ValueError
        If Wᵢᵢ + rᵢ ≤ 0 for some i.
    """
    kern = _common.kernels()
    if kern is None:
        return solve_dual_numpy(
            W, Z, tol=tol, kkt_tol=kkt_tol, max_iter=max_iter, lam0=lam0, r=r, primal=primal
        )
    start = time.perf_counter()
    W_, Z_, lam = _common.validate_dual(W, Z, lam0)
    k = Z_.size
    if k == 0:
        return _common.empty_result(start)
    shift = _shift(r, np.diag(W_))
    _common.check_settings(tol, kkt_tol, max_iter)
    warm = lam is not None
    lam_ = lam if lam is not None else np.empty(k)
    code, iterations = kern.pqp(
        W_, Z_, shift, lam_, warm, float(tol), float(kkt_tol), int(max_iter),
        WARM_FLOOR * tol, COLD_START, *_common.kernel_certificate(Z_, primal), *kern.HEURISTICS,
    )  # fmt: skip
    elapsed = time.perf_counter() - start
    return DualResult(lam_, _common.STATUS[code], iterations, elapsed)


def solve_dual_numpy(
    W: npt.ArrayLike,
    Z: npt.ArrayLike,
    *,
    tol: float = DEFAULT_TOL,
    kkt_tol: float = DEFAULT_KKT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    lam0: npt.ArrayLike | None = None,
    r: float | npt.ArrayLike = 0.0,
    primal: PrimalMap | None = None,
) -> DualResult:
    """Minimise ½ λᵀ W λ + λᵀ Z over λ ≥ 0 by PQP's multiplicative update: the numpy reference.

    Same parameters and result as :func:`solve_dual`, which it falls back on without numba.
    """
    start = time.perf_counter()
    W_, Z_, lam = _common.validate_dual(W, Z, lam0)
    k = Z_.size
    if k == 0:
        return _common.empty_result(start)
    diag = np.diag(W_)
    shift = _shift(r, diag)
    w_plus = np.maximum(W_, 0.0) + np.diag(shift)
    w_minus = np.maximum(-W_, 0.0) + np.diag(shift)
    z_plus = np.maximum(Z_, 0.0)
    z_minus = np.maximum(-Z_, 0.0)

    def update(lam_in: FloatArray) -> FloatArray:
        num = z_minus + w_minus @ lam_in
        den = z_plus + w_plus @ lam_in
        ratio = np.divide(num, den, out=np.ones_like(num), where=den > 0.0)
        return lam_in * ratio

    scale = float(np.max(np.abs(Z_))) / float(np.max(diag))
    cold = COLD_START * np.maximum(z_minus / diag, max(scale, np.finfo(float).tiny))
    if lam is not None:
        warm = _common.warm_or_cold(W_, Z_, np.maximum(lam, WARM_FLOOR * tol), cold)
        if warm is not cold:
            return _common.race(
                update, W_, Z_, warm, cold, tol=tol, kkt_tol=kkt_tol, max_iter=max_iter,
                start=start, primal=primal,
            )
    return _common.iterate(
        update, W_, Z_, cold, tol=tol, kkt_tol=kkt_tol, max_iter=max_iter, start=start,
        primal=primal,
    )


def _shift(r: float | npt.ArrayLike, diag: FloatArray) -> FloatArray:
    """PQP's diagonal shift as a (k,) array, checked: Wᵢᵢ + rᵢ > 0 and finite."""
    shift = np.broadcast_to(np.asarray(r, dtype=np.float64), diag.shape)
    if np.any(diag + shift <= 0.0) or not np.all(np.isfinite(shift)):
        raise ValueError("PQP needs W_ii + r_i > 0 for every i")
    return np.array(shift, dtype=np.float64)  # a writable copy: one kernel signature


def solve_qp(
    P: npt.ArrayLike,
    q: npt.ArrayLike,
    G: npt.ArrayLike | None,
    h: npt.ArrayLike | None,
    *,
    tol: float = DEFAULT_TOL,
    kkt_tol: float = DEFAULT_KKT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    initvals: npt.ArrayLike | None = None,
    r: float | npt.ArrayLike = 0.0,
) -> QPSolution:
    """Solve  min ½ xᵀ P x + qᵀ x  s.t.  G x ≤ h  with PQP on the dual.

    Parameters
    ----------
    P : array_like
        Symmetric positive definite matrix, shape (n, n).
    q : array_like
        Linear cost, shape (n,).
    G : array_like or None
        Inequality matrix, shape (k, n) (a 1-D G: one row); zero rows are allowed.
    h : array_like or None
        Inequality bounds, shape (k,); +inf: no bound.
    tol : float
        Dual convergence threshold (thesis λ units).
    kkt_tol : float
        KKT residual threshold, in the units of the rows of G (see :func:`solve_dual`).
    max_iter : int
        Maximum number of iterations.
    initvals : array_like, optional
        Primal guess, turned into a dual warm start.
    r : float or array_like
        Diagonal shift over the non-zero rows of G (see :func:`solve_dual`).

    Returns
    -------
    QPSolution
        Finite x with status; ``lam`` (thesis, = 2 z) and ``z`` (qpsolvers) multipliers.
    """
    return solve_qp_with(
        solve_dual, P, q, G, h, initvals=initvals, tol=tol, kkt_tol=kkt_tol, max_iter=max_iter, r=r
    )


def _kernel_call(
    W: FloatArray,
    *,
    tol: float = DEFAULT_TOL,
    kkt_tol: float = DEFAULT_KKT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    r: float | npt.ArrayLike = 0.0,
) -> KernelCall:
    """:func:`solve_dual`'s options for a compiled :meth:`~controllers.qp.DualQP.solve`."""
    if isinstance(r, float | int) and r == 0.0:  # the default: W's diagonal is positive
        shift = np.zeros(W.shape[0])
    else:
        shift = _shift(r, np.diag(W))
    _common.check_settings(tol, kkt_tol, max_iter)
    return KernelCall(
        _common.PQP_KERNEL, float(tol), float(kkt_tol), int(max_iter), shift,
        WARM_FLOOR * tol, COLD_START,
    )  # fmt: skip


register_kernel(solve_dual, _kernel_call)
