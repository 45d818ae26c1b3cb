"""The thesis's dual QP (Appendix A), split into an offline and an online part.

For  min_U Uᵀ H U + 2 fᵀ U  s.t.  M U ≤ γ  the dual is  min_{λ ≥ 0} ½ λᵀ W λ + λᵀ Z  with

    W = ½ M H⁻¹ Mᵀ,   Z = M H⁻¹ f + γ,   U* = −H⁻¹ (f + ½ Mᵀ λ)          (121), (124), (125)

H⁻¹ and W depend only on the model and the constraint map, so :class:`DualQP` computes them once;
each step computes only Z. Two presolve steps, fixed by M alone, keep W's diagonal positive and
its null space small:

- Zero rows of M (an absent bound) would give Wᵢᵢ = 0: they leave the dual. A zero row with
  γᵢ ≥ 0 is always satisfied; with γᵢ < 0 the QP is infeasible (status INFEASIBLE_SUSPECTED).
- Rows that are positive multiples of each other (the thesis's M stacks Uᵢ ≤ U_max and
  Uᵢ ≤ U_prev + ΔU_max: the same row twice) share one dual variable on the unit direction
  d = Mᵢ/‖Mᵢ‖; each step takes the tightest bound minᵢ γᵢ/‖Mᵢ‖ of the group and its multiplier
  goes to that row. Duplicates make W singular, and Gauss–Seidel then drifts slowly along
  W's null space when the active one of two identical rows changes.

``groups[j]`` lists the rows of M behind dual variable j.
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
"""A solver's ``solve_dual(W, Z, *, tol, kkt_tol, max_iter, lam0, **options)``."""

PARALLEL_ATOL = 1e-12
"""Rows whose unit directions differ by at most this (max norm) are merged."""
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
    merge_parallel : bool
        Merge rows that are positive multiples of each other (see the module docstring).

    Attributes
    ----------
    H : FloatArray
        The Hessian (symmetrised).
    H_inv : FloatArray
        H⁻¹, computed once from a Cholesky factor.
    M : FloatArray
        The full constraint map.
    groups : list of numpy.ndarray
        Rows of M behind each dual variable (one group per direction).
    zero_rows : numpy.ndarray
        Indices of the zero rows of M.
    directions : FloatArray
        Unit row direction of each group, shape (g, m).
    W : FloatArray
        ½ D H⁻¹ Dᵀ over the directions D, shape (g, g).
    """

    def __init__(self, H: npt.ArrayLike, M: npt.ArrayLike, merge_parallel: bool = True) -> None:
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
        self._norms: FloatArray = np.linalg.norm(M_, axis=1)
        self.zero_rows = np.flatnonzero(self._norms == 0.0)
        self.groups = _direction_groups(M_, self._norms, merge_parallel)
        first = np.array([g[0] for g in self.groups], dtype=int)
        self.directions: FloatArray = M_[first] / self._norms[first, None]
        self._DH_inv: FloatArray = self.directions @ self.H_inv
        W = 0.5 * self._DH_inv @ self.directions.T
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
            Multipliers of all k rows (0 on zero rows and on the looser rows of a group);
            ``iterations == 0`` when the unconstrained minimiser was feasible and returned at
            once.
        """
        start = time.perf_counter()
        f_ = np.asarray(f, dtype=np.float64).reshape(-1)
        g_ = np.asarray(gamma, dtype=np.float64).reshape(-1)
        if f_.size != self.H.shape[0] or g_.size != self.M.shape[0]:
            raise ValueError(f"f, gamma sizes {f_.size}, {g_.size} do not match H and M")
        consistent = bool(np.all(g_[self.zero_rows] >= 0.0))
        U = self.unconstrained(f_)
        lam = np.zeros(self.M.shape[0])
        chosen, g_dir = self._tightest(g_)
        if np.all(self.directions @ U <= g_dir):
            result = _common.empty_result(start)
        else:
            Z = self._DH_inv @ f_ + g_dir
            warm = None if lam0 is None else self.to_groups(np.asarray(lam0, dtype=np.float64))
            result = solver(self.W, Z, lam0=warm, **options)
            U = -self.H_inv @ (f_ + 0.5 * self.directions.T @ result.lam)
            lam[chosen] = result.lam / self._norms[chosen]
        status = result.status if consistent else DualStatus.INFEASIBLE_SUSPECTED
        elapsed = time.perf_counter() - start
        return U, DualResult(lam, status, result.iterations, elapsed)

    def dual_data(self, f: npt.ArrayLike, gamma: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Return the dual's (W, Z) for one (f, γ), over the merged directions."""
        g_ = np.asarray(gamma, dtype=np.float64).reshape(-1)
        Z = self._DH_inv @ np.asarray(f, dtype=np.float64).reshape(-1) + self._tightest(g_)[1]
        return self.W, Z

    def _tightest(self, gamma: FloatArray) -> tuple[npt.NDArray[np.intp], FloatArray]:
        """Row with the tightest bound in each group and that bound on the unit direction."""
        chosen = np.empty(len(self.groups), dtype=np.intp)
        bound = np.empty(len(self.groups))
        for j, rows in enumerate(self.groups):
            scaled = gamma[rows] / self._norms[rows]
            i = int(np.argmin(scaled))
            chosen[j], bound[j] = rows[i], scaled[i]
        return chosen, bound

    def to_groups(self, lam: FloatArray) -> FloatArray:
        """Map multipliers of the rows of M to those of the merged unit directions."""
        return np.array([float(np.sum(lam[rows] * self._norms[rows])) for rows in self.groups])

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


def _direction_groups(M: FloatArray, norms: FloatArray, merge: bool) -> list[npt.NDArray[np.intp]]:
    """Group the non-zero rows of M by unit direction (positive multiples together)."""
    groups: list[list[int]] = []
    heads: list[FloatArray] = []
    for i in np.flatnonzero(norms > 0.0):
        unit = M[i] / norms[i]
        for rows, head in zip(groups, heads, strict=True):
            if merge and np.max(np.abs(unit - head)) <= PARALLEL_ATOL:
                rows.append(int(i))
                break
        else:
            groups.append([int(i)])
            heads.append(unit)
    return [np.array(rows, dtype=np.intp) for rows in groups]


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
