"""The thesis's dual QP (Appendix A), split into an offline and an online part.

For  min_U Uᵀ H U + 2 fᵀ U  s.t.  M U ≤ γ  the dual is  min_{λ ≥ 0} ½ λᵀ W λ + λᵀ Z  with

    W = ½ M H⁻¹ Mᵀ,   Z = M H⁻¹ f + γ,   U* = −H⁻¹ (f + ½ Mᵀ λ)          (121), (124), (125)

H⁻¹ and W depend only on the model and the constraint map, so :class:`DualQP` computes them once;
each step computes only Z. Zero rows of M (a bound mapped to 0, or an absent bound) would give
Wᵢᵢ = 0 and are dropped from the dual; ``rows`` maps dual indices back to rows of M. A zero row
with γᵢ ≥ 0 is always satisfied; with γᵢ < 0 the QP is infeasible (status INFEASIBLE_SUSPECTED).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.linalg
import scipy.optimize

from controllers.qp import _common
from controllers.qp.types import DualResult, DualStatus, FloatArray, QPProblem, QPSolution

DualSolver = Callable[..., DualResult]
"""A solver's ``solve_dual(W, Z, *, tol, max_iter, lam0, **options)``."""

ACTIVE_RTOL = 1e-6
"""A constraint counts as active at a primal guess when |Mᵢx − γᵢ| ≤ ACTIVE_RTOL·(1 + |γᵢ|)."""


class DualQP:
    """Dual of  min Uᵀ H U + 2 fᵀ U  s.t.  M U ≤ γ  with H and M fixed.

    Parameters
    ----------
    H : array_like
        Symmetric positive definite Hessian, shape (m, m).
    M : array_like
        Constraint map, shape (k, m); may contain zero rows.

    Attributes
    ----------
    H : FloatArray
        The Hessian (symmetrised).
    H_inv : FloatArray
        H⁻¹, computed once from a Cholesky factor.
    M : FloatArray
        The full constraint map.
    rows : numpy.ndarray
        Indices of the non-zero rows of M; dual index j is row ``rows[j]``.
    zero_rows : numpy.ndarray
        Indices of the zero rows of M.
    W : FloatArray
        ½ M_r H⁻¹ M_rᵀ over the non-zero rows M_r.
    """

    def __init__(self, H: npt.ArrayLike, M: npt.ArrayLike) -> None:
        H_ = np.array(H, dtype=np.float64, ndmin=2)
        m = H_.shape[0]
        M_ = np.array(M, dtype=np.float64).reshape(-1, m)
        if H_.shape != (m, m) or not np.all(np.isfinite(H_)) or not np.all(np.isfinite(M_)):
            raise ValueError(f"H must be a finite square matrix, got shape {H_.shape}")
        if not np.allclose(H_, H_.T, rtol=1e-10, atol=1e-12 * np.max(np.abs(H_), initial=1.0)):
            raise ValueError("H must be symmetric")
        self.H: FloatArray = 0.5 * (H_ + H_.T)
        try:
            factor = scipy.linalg.cho_factor(self.H)
        except np.linalg.LinAlgError as err:
            raise ValueError("H must be positive definite") from err
        H_inv = scipy.linalg.cho_solve(factor, np.eye(m))
        self.H_inv: FloatArray = 0.5 * (H_inv + H_inv.T)
        self.M: FloatArray = M_
        nonzero = np.any(M_ != 0.0, axis=1)
        self.rows = np.flatnonzero(nonzero)
        self.zero_rows = np.flatnonzero(~nonzero)
        self._M_r: FloatArray = M_[self.rows]
        self._MH_inv: FloatArray = self._M_r @ self.H_inv
        W = 0.5 * self._MH_inv @ self._M_r.T
        self.W: FloatArray = 0.5 * (W + W.T)

    def unconstrained(self, f: npt.ArrayLike) -> FloatArray:
        """Unconstrained minimiser U = −H⁻¹ f (= K E in the MPC, ERRATA (17))."""
        return -self.H_inv @ np.asarray(f, dtype=np.float64)

    def is_feasible(self, U: npt.ArrayLike, gamma: npt.ArrayLike, atol: float = 0.0) -> bool:
        """Whether M U ≤ γ + atol holds row by row (Algorithm 1, line 11)."""
        U_ = np.asarray(U, dtype=np.float64)
        return bool(np.all(self.M @ U_ <= np.asarray(gamma, dtype=np.float64) + atol))

    def solve(
        self,
        f: npt.ArrayLike,
        gamma: npt.ArrayLike,
        solver: DualSolver,
        lam0: npt.ArrayLike | None = None,
        **options: Any,
    ) -> tuple[FloatArray, DualResult]:
        """Solve the QP for one (f, γ), returning U* and the dual result.

        Parameters
        ----------
        f : array_like
            Linear term, shape (m,).
        gamma : array_like
            Constraint bounds, shape (k,) (one per row of M, zero rows included).
        solver : callable
            A registered ``solve_dual``, e.g. ``controllers.qp.hildreth.solve_dual``.
        lam0 : array_like, optional
            Warm start, shape (k,), e.g. the previous step's ``DualResult.lam``.
        **options
            Passed to ``solver`` (``tol``, ``max_iter``, solver-specific settings).

        Returns
        -------
        U : FloatArray
            The minimiser (finite; meaningful when the status is CONVERGED).
        result : DualResult
            Multipliers of all k rows (0 on zero rows); ``iterations == 0`` when the
            unconstrained minimiser was feasible and returned at once.
        """
        start = time.perf_counter()
        f_ = np.asarray(f, dtype=np.float64).reshape(-1)
        g_ = np.asarray(gamma, dtype=np.float64).reshape(-1)
        if f_.size != self.H.shape[0] or g_.size != self.M.shape[0]:
            raise ValueError(f"f, gamma sizes {f_.size}, {g_.size} do not match H and M")
        consistent = bool(np.all(g_[self.zero_rows] >= 0.0))
        U = self.unconstrained(f_)
        lam = np.zeros(self.M.shape[0])
        g_r = g_[self.rows]
        if np.all(self._M_r @ U <= g_r):
            result = _common.empty_result(start)
        else:
            Z = self._MH_inv @ f_ + g_r
            warm = None if lam0 is None else np.asarray(lam0, dtype=np.float64)[self.rows]
            result = solver(self.W, Z, lam0=warm, **options)
            U = -self.H_inv @ (f_ + 0.5 * self._M_r.T @ result.lam)
            lam[self.rows] = result.lam
        status = result.status if consistent else DualStatus.INFEASIBLE_SUSPECTED
        elapsed = time.perf_counter() - start
        return U, DualResult(lam, status, result.iterations, elapsed)

    def multipliers_from_primal(
        self, x: npt.ArrayLike, f: npt.ArrayLike, gamma: npt.ArrayLike
    ) -> FloatArray:
        """Estimate λ from a primal guess: non-negative least squares on the active rows.

        Solves  min_{λ_A ≥ 0} ‖M_Aᵀ λ_A + 2 (H x + f)‖  over the rows active at x (stationarity
        of (121)); inactive rows get λ = 0.

        Parameters
        ----------
        x : array_like
            Primal guess, shape (m,).
        f, gamma : array_like
            The QP's linear term and bounds.

        Returns
        -------
        FloatArray
            Multiplier estimate, shape (k,).
        """
        x_ = np.asarray(x, dtype=np.float64).reshape(-1)
        g_ = np.asarray(gamma, dtype=np.float64).reshape(-1)
        lam = np.zeros(self.M.shape[0])
        gap = np.abs(self.M @ x_ - g_)
        active = np.flatnonzero((gap <= ACTIVE_RTOL * (1.0 + np.abs(g_))) & np.any(self.M, axis=1))
        if active.size:
            rhs = -2.0 * (self.H @ x_ + np.asarray(f, dtype=np.float64))
            lam[active] = scipy.optimize.nnls(self.M[active].T, rhs)[0]
        return lam


def solve_qp_with(
    solve_dual: DualSolver,
    P: npt.ArrayLike,
    q: npt.ArrayLike,
    G: npt.ArrayLike,
    h: npt.ArrayLike,
    *,
    initvals: npt.ArrayLike | None = None,
    **options: Any,
) -> QPSolution:
    """Solve  min ½ xᵀ P x + qᵀ x  s.t.  G x ≤ h  through a dual solver.

    The problem is mapped to the thesis form with H = P, f = q (same minimiser), so the
    returned ``lam`` is the thesis λ and ``z = lam / 2`` the qpsolvers multiplier.

    Parameters
    ----------
    solve_dual : callable
        The dual solver.
    P, q, G, h : array_like
        Problem data; P symmetric positive definite.
    initvals : array_like, optional
        Primal guess (qpsolvers' meaning); turned into a dual warm start by
        :meth:`DualQP.multipliers_from_primal`.
    **options
        Passed to ``solve_dual``.

    Returns
    -------
    QPSolution
        Finite x, status, iterations, time, λ and z.
    """
    start = time.perf_counter()
    problem = QPProblem.from_arrays(P, q, G, h)
    qp = DualQP(problem.P, problem.G)
    lam0 = None
    if initvals is not None:
        lam0 = qp.multipliers_from_primal(initvals, problem.q, problem.h)
    x, result = qp.solve(problem.q, problem.h, solve_dual, lam0=lam0, **options)
    elapsed = time.perf_counter() - start
    return QPSolution(x, result.status, result.iterations, elapsed, result.lam, 0.5 * result.lam)
