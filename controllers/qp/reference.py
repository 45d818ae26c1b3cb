"""The same QPs through independent solvers (qpsolvers: OSQP, daqp, quadprog), for validation.

Problems are posed as in the rest of the package: min ½ xᵀ P x + qᵀ x s.t. G x ≤ h, read as the
thesis QP with H = P, f = q, so the thesis multipliers are λ = 2 z (ERRATA). OSQP runs at
eps_abs = 1e-9, eps_rel = 0 with polishing (OSQP ≥ 1.0 spells it "polishing"): its defaults
(1e-3) are far too loose to validate against. :class:`OSQPSession` keeps one ``osqp.OSQP``
object set up once from (H, M) and only updates q and u each step, warm started, which is the
fair way to time OSQP inside an MPC loop.
"""

from __future__ import annotations

import time
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import osqp
import qpsolvers
import scipy.sparse

from controllers.qp.types import DualStatus, FloatArray, QPProblem, QPSolution

ReferenceSolver = Literal["osqp", "daqp", "quadprog"]

OSQP_SETTINGS: dict[str, Any] = {
    "eps_abs": 1e-9,
    "eps_rel": 0.0,
    "polishing": True,
    "max_iter": 200_000,
    "verbose": False,
}
"""High-accuracy OSQP settings used by every reference solve."""

_OSQP_STATUS = {
    osqp.SolverStatus.OSQP_SOLVED: DualStatus.CONVERGED,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE: DualStatus.INFEASIBLE_SUSPECTED,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE_INACCURATE: DualStatus.INFEASIBLE_SUSPECTED,
}


def solve_qp(
    P: npt.ArrayLike,
    q: npt.ArrayLike,
    G: npt.ArrayLike,
    h: npt.ArrayLike,
    *,
    solver: ReferenceSolver = "quadprog",
) -> QPSolution:
    """Solve  min ½ xᵀ P x + qᵀ x  s.t.  G x ≤ h  with a reference solver.

    Parameters
    ----------
    P, q, G, h : array_like
        Problem data, P symmetric positive definite.
    solver : {"osqp", "daqp", "quadprog"}
        qpsolvers backend; OSQP runs with :data:`OSQP_SETTINGS`.

    Returns
    -------
    QPSolution
        ``status`` is CONVERGED when qpsolvers reports a solution and INFEASIBLE_SUSPECTED
        otherwise (qpsolvers does not say why); then x is the unconstrained minimiser.
        ``iterations`` is the backend's count where it reports one, else 0.
    """
    problem = QPProblem.from_arrays(P, q, G, h)
    settings: dict[str, Any] = {}
    P_in: Any = problem.P
    G_in: Any = problem.G
    if solver == "osqp":
        settings = dict(OSQP_SETTINGS)
        P_in = scipy.sparse.csc_matrix(problem.P)
        G_in = scipy.sparse.csc_matrix(problem.G)
    start = time.perf_counter()
    sol = qpsolvers.solve_problem(
        qpsolvers.Problem(P_in, problem.q, G_in, problem.h), solver=solver, **settings
    )
    elapsed = time.perf_counter() - start
    if not sol.found or sol.x is None or sol.z is None:
        x: FloatArray = np.linalg.solve(problem.P, -problem.q).astype(np.float64)
        zeros = np.zeros(problem.h.size)
        return QPSolution(x, DualStatus.INFEASIBLE_SUSPECTED, 0, elapsed, zeros, zeros)
    z = np.maximum(np.asarray(sol.z, dtype=np.float64), 0.0)
    iterations = _iterations(solver, sol.extras)
    return QPSolution(np.asarray(sol.x), DualStatus.CONVERGED, iterations, elapsed, 2.0 * z, z)


def _iterations(solver: ReferenceSolver, extras: dict[str, Any]) -> int:
    if solver == "osqp" and "info" in extras:
        return int(extras["info"].iter)
    if solver == "quadprog" and "iterations" in extras:
        return int(np.asarray(extras["iterations"]).reshape(-1)[0])
    return 0


class OSQPSession:
    """A persistent OSQP solver for the QPs of one MPC: (H, M) fixed, (f, γ) per step.

    Parameters
    ----------
    H : array_like
        Symmetric positive definite Hessian of the thesis QP (P = H), shape (m, m).
    M : array_like
        Constraint map, shape (k, m).
    **settings
        Overrides of :data:`OSQP_SETTINGS`.
    """

    def __init__(self, H: npt.ArrayLike, M: npt.ArrayLike, **settings: Any) -> None:
        H_ = np.array(H, dtype=np.float64, ndmin=2)
        M_ = np.array(M, dtype=np.float64).reshape(-1, H_.shape[0])
        self._H = H_
        self._k = M_.shape[0]
        self._solver = osqp.OSQP()
        self._solver.setup(
            scipy.sparse.triu(scipy.sparse.csc_matrix(H_), format="csc"),
            np.zeros(H_.shape[0]),
            scipy.sparse.csc_matrix(M_),
            np.full(self._k, -np.inf),
            np.zeros(self._k),
            warm_starting=True,
            **{**OSQP_SETTINGS, **settings},
        )

    def solve(self, f: npt.ArrayLike, gamma: npt.ArrayLike) -> QPSolution:
        """Solve  min Uᵀ H U + 2 fᵀ U  s.t.  M U ≤ γ  for a new (f, γ), warm started.

        Parameters
        ----------
        f : array_like
            Linear term, shape (m,).
        gamma : array_like
            Bounds, shape (k,).

        Returns
        -------
        QPSolution
            x (finite: the unconstrained minimiser if OSQP returns none), status mapped from
            OSQP's, OSQP's iteration count and solve time, λ = 2 z and z = y.
        """
        f_ = np.asarray(f, dtype=np.float64).reshape(-1)
        start = time.perf_counter()
        self._solver.update(q=f_, u=np.asarray(gamma, dtype=np.float64).reshape(-1))
        res = self._solver.solve(raise_error=False)
        elapsed = time.perf_counter() - start
        status = _OSQP_STATUS.get(res.info.status_val, DualStatus.ITERATION_CAP)
        x = np.asarray(res.x, dtype=np.float64)
        y = np.asarray(res.y, dtype=np.float64)
        if x.shape != f_.shape or not np.all(np.isfinite(x)):
            x = np.linalg.solve(self._H, -f_).astype(np.float64)
        if y.shape != (self._k,) or not np.all(np.isfinite(y)):
            y = np.zeros(self._k)
        z: FloatArray = np.maximum(y, 0.0)
        return QPSolution(x, status, int(res.info.iter), elapsed, 2.0 * z, z)
