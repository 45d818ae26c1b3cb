"""Problem and result types of the QP layer.

Two conventions meet here. The thesis (Appendix A) writes the QP as

    min_U  Uᵀ H U + 2 fᵀ U   s.t.  M U ≤ γ,

with multipliers λ, and solves its dual  min_{λ ≥ 0} ½ λᵀ W λ + λᵀ Z. qpsolvers writes

    min_x  ½ xᵀ P x + qᵀ x   s.t.  G x ≤ h,

with multipliers z (P x + q + Gᵀ z = 0). Every entry point of this package that takes (P, q, G, h)
maps it to the thesis form with H = P and f = q (the same minimiser, twice the objective), so
λ = 2 z throughout (ERRATA, (121)–(127)).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


class DualStatus(Enum):
    """Outcome of a dual iteration."""

    CONVERGED = "converged"
    """The largest change of a multiplier in one iteration fell below ``tol``."""
    ITERATION_CAP = "iteration_cap"
    """``max_iter`` iterations ran without convergence and without a sign of infeasibility."""
    INFEASIBLE_SUSPECTED = "infeasible_suspected"
    """The multipliers grow along a ray d ≥ 0 with W d ≈ 0 and Zᵀ d < 0 (a Farkas certificate
    that the primal constraints are inconsistent), or a zero row of M has γᵢ < 0."""


@dataclass(frozen=True)
class DualResult:
    """Multipliers returned by a dual solver.

    Attributes
    ----------
    lam : FloatArray
        Multipliers λ ≥ 0 in the thesis convention, always finite.
    status : DualStatus
        Whether the iteration converged.
    iterations : int
        Number of full iterations (sweeps) performed; 0 when no iteration was needed.
    solve_time_s : float
        Wall-clock time of the solve, in seconds.
    """

    lam: FloatArray
    status: DualStatus
    iterations: int
    solve_time_s: float

    @property
    def converged(self) -> bool:
        """Whether ``status`` is CONVERGED."""
        return self.status is DualStatus.CONVERGED


@dataclass(frozen=True)
class KKTResiduals:
    """Karush–Kuhn–Tucker residuals of a candidate (x, z) in the qpsolvers convention.

    Attributes
    ----------
    stationarity : float
        ‖P x + q + Gᵀ z‖∞.
    primal : float
        ‖max(G x − h, 0)‖∞ (0 when there are no constraints).
    dual : float
        ‖max(−z, 0)‖∞.
    complementarity : float
        maxᵢ |zᵢ (hᵢ − Gᵢ x)|.
    """

    stationarity: float
    primal: float
    dual: float
    complementarity: float


@dataclass(frozen=True)
class QPProblem:
    """Strictly convex QP  min ½ xᵀ P x + qᵀ x  s.t.  G x ≤ h.

    Attributes
    ----------
    P : FloatArray
        Symmetric positive definite cost matrix, shape (n, n).
    q : FloatArray
        Linear cost, shape (n,).
    G : FloatArray
        Inequality matrix, shape (k, n); k may be 0.
    h : FloatArray
        Inequality bounds, shape (k,).
    """

    P: FloatArray
    q: FloatArray
    G: FloatArray
    h: FloatArray

    @classmethod
    def from_arrays(
        cls, P: npt.ArrayLike, q: npt.ArrayLike, G: npt.ArrayLike, h: npt.ArrayLike
    ) -> QPProblem:
        """Validate shapes and finiteness and build a problem.

        Parameters
        ----------
        P, q, G, h : array_like
            Problem data as in the class description.

        Returns
        -------
        QPProblem
            The validated problem (float64 copies).

        Raises
        ------
        ValueError
            On inconsistent shapes or non-finite data.
        """
        P_ = np.array(P, dtype=np.float64, ndmin=2)
        q_ = np.array(q, dtype=np.float64).reshape(-1)
        n = q_.size
        G_ = np.array(G, dtype=np.float64).reshape(-1, n)
        h_ = np.array(h, dtype=np.float64).reshape(-1)
        if P_.shape != (n, n):
            raise ValueError(f"P has shape {P_.shape}, expected {(n, n)} from q")
        if h_.size != G_.shape[0]:
            raise ValueError(f"G has {G_.shape[0]} rows but h has {h_.size} entries")
        for name, a in (("P", P_), ("q", q_), ("G", G_), ("h", h_)):
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name} has non-finite entries")
        return cls(P_, q_, G_, h_)

    def kkt_residuals(self, x: npt.ArrayLike, z: npt.ArrayLike) -> KKTResiduals:
        """KKT residuals of a primal–dual pair.

        Parameters
        ----------
        x : array_like
            Primal point, shape (n,).
        z : array_like
            Inequality multipliers in the qpsolvers convention, shape (k,).

        Returns
        -------
        KKTResiduals
            Stationarity, primal and dual feasibility, complementarity.
        """
        x_ = np.asarray(x, dtype=np.float64)
        z_ = np.asarray(z, dtype=np.float64)
        slack = self.h - self.G @ x_
        stat = self.P @ x_ + self.q + self.G.T @ z_
        return KKTResiduals(
            stationarity=float(np.max(np.abs(stat), initial=0.0)),
            primal=float(np.max(-slack, initial=0.0)),
            dual=float(np.max(-z_, initial=0.0)),
            complementarity=float(np.max(np.abs(z_ * slack), initial=0.0)),
        )


@dataclass(frozen=True)
class QPSolution:
    """Solution of a primal QP, qpsolvers style.

    Attributes
    ----------
    x : FloatArray
        Primal solution, always finite (meaningful only when ``status`` is CONVERGED).
    status : DualStatus
        Outcome of the solve.
    iterations : int
        Dual iterations performed (0: the unconstrained minimiser was feasible).
    solve_time_s : float
        Wall-clock time in seconds.
    lam : FloatArray
        Multipliers in the thesis convention (H = P, f = q): λ = 2 z.
    z : FloatArray
        Multipliers in the qpsolvers convention: P x + q + Gᵀ z = 0.
    """

    x: FloatArray
    status: DualStatus
    iterations: int
    solve_time_s: float
    lam: FloatArray
    z: FloatArray

    @property
    def found(self) -> bool:
        """Whether the solve converged (qpsolvers' ``Solution.found``)."""
        return self.status is DualStatus.CONVERGED
