"""Machinery shared by the dual solvers: validation, the outer loop, infeasibility detection.

A solver module supplies only its update rule λᵛ → λᵛ⁺¹; :func:`iterate` runs it and stops when
the largest change of a multiplier is at most ``tol`` (Table 5.2's "(λ_j − λ_{j−1})_max") *and*
the KKT conditions hold to ``kkt_tol`` in constraint units. With s = W λ + Z = γ − M U (the
slack of each row at the primal point of λ), the residuals are max(−s, 0) (violation) and
min(Wᵢᵢ λᵢ, max(sᵢ, 0)) (a multiplier that still moves U by more than kkt_tol along a row that
is not active). The second test is not in the thesis: PQP's multiplicative update can change λ by
less than ``tol`` per iteration while still far from the optimum (measured: an MPC input off by a
whole rate step), and an MPC must not take that for a solution.

The loop also watches for infeasibility. Neither Hildreth nor PQP certifies infeasibility by
itself (ERRATA): on an inconsistent MU ≤ γ the dual is unbounded below and λ grows without bound
along a ray d ≥ 0 with W d = 0 (⇔ Mᵀd = 0) and Zᵀd < 0 (⇔ γᵀd < 0), a Farkas certificate. At
iterations k = 16, 32, 64, … the loop tests whether max λ has grown by ``GROWTH`` since
iteration k/2 and whether the difference λᵏ − λᵏᐟ² (a long baseline: it averages out PQP's
period-2 oscillation) is such a ray.
For a feasible problem with a Slater point the dual level sets are bounded, so the iterates stop
growing; a false alarm needs multipliers far beyond the problem's scale, i.e. a nearly infeasible
problem, which is what "suspected" means.

This loop is the reference implementation. :mod:`controllers.qp.kernels` compiles the same
iterations with numba; :func:`kernels` returns that module when numba is usable, and the solvers
fall back on this loop when it returns None.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from types import ModuleType

import numpy as np
import numpy.typing as npt

from controllers.qp.settings import BLOWUP, CAP_W_TOL, FIRST_CHECK, GROWTH, RAY_W_TOL, RAY_Z_TOL
from controllers.qp.types import DualResult, DualStatus, FloatArray

STATUS = (DualStatus.CONVERGED, DualStatus.ITERATION_CAP, DualStatus.INFEASIBLE_SUSPECTED)
"""DualStatus by the kernels' status codes 0, 1, 2."""
HILDRETH_KERNEL, PQP_KERNEL = 0, 1
"""Method codes of :func:`controllers.qp.kernels.dual_solve`."""


@functools.cache
def kernels() -> ModuleType | None:
    """Return :mod:`controllers.qp.kernels` if its kernels are compiled, else None.

    Imported on first use: numba's import alone takes ~0.3 s, which a process that never solves
    a QP (most of the CLI) should not pay.
    """
    from controllers.qp import kernels as module

    return module if module.AVAILABLE else None


def check_settings(tol: float, kkt_tol: float, max_iter: int) -> None:
    """Raise ValueError unless tol > 0, kkt_tol > 0 and max_iter ≥ 1."""
    if tol <= 0.0 or kkt_tol <= 0.0 or max_iter < 1:
        raise ValueError(
            f"need tol, kkt_tol > 0 and max_iter ≥ 1, got {tol}, {kkt_tol}, {max_iter}"
        )


def validate_dual(
    W: npt.ArrayLike, Z: npt.ArrayLike, lam0: npt.ArrayLike | None
) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Check the dual data and return float64 copies.

    Parameters
    ----------
    W : array_like
        Dual Hessian, shape (k, k), symmetric with a positive diagonal.
    Z : array_like
        Dual linear term, shape (k,).
    lam0 : array_like or None
        Optional warm start, shape (k,).

    Returns
    -------
    tuple of FloatArray
        W, Z and lam0 (clipped to λ ≥ 0) or None.

    Raises
    ------
    ValueError
        On wrong shapes, non-finite data or a diagonal entry Wᵢᵢ ≤ 0 (a zero row of M: remove it
        first, see :class:`controllers.qp.dual.DualQP`).
    """
    W_ = np.array(W, dtype=np.float64, ndmin=2)
    Z_ = np.array(Z, dtype=np.float64).reshape(-1)
    k = Z_.size
    if W_.shape != (k, k):
        raise ValueError(f"W has shape {W_.shape}, expected {(k, k)} from Z")
    if not (np.all(np.isfinite(W_)) and np.all(np.isfinite(Z_))):
        raise ValueError("W and Z must be finite")
    if k and np.min(np.diag(W_)) <= 0.0:
        i = int(np.argmin(np.diag(W_)))
        raise ValueError(f"W[{i}, {i}] = {W_[i, i]:.3g} ≤ 0: remove zero rows of M first")
    lam: FloatArray | None = None
    if lam0 is not None:
        lam = np.array(lam0, dtype=np.float64).reshape(-1)
        if lam.size != k or not np.all(np.isfinite(lam)):
            raise ValueError(f"lam0 must be {k} finite values")
        lam = np.maximum(lam, 0.0)
    return W_, Z_, lam


def ray_certificate(W: FloatArray, Z: FloatArray, step: FloatArray, w_tol: float) -> bool:
    """Whether ``step`` points along a ray on which the dual objective is unbounded below.

    Parameters
    ----------
    W, Z : FloatArray
        Dual data.
    step : FloatArray
        A change of λ over some iterations.
    w_tol : float
        Relative tolerance on ‖W d‖∞ for the normalised ray d = max(step, 0) / max(step).

    Returns
    -------
    bool
        True when d ≥ 0, ‖W d‖∞ ≤ w_tol·max|W| and Zᵀd < −RAY_Z_TOL·max|Z|.
    """
    d = np.maximum(step, 0.0)
    top = float(np.max(d, initial=0.0))
    if top <= 0.0:
        return False
    d /= top
    w_scale = float(np.max(np.abs(W)))
    z_scale = float(np.max(np.abs(Z)))
    flat = float(np.max(np.abs(W @ d))) <= w_tol * w_scale
    return flat and float(Z @ d) < -RAY_Z_TOL * z_scale


def kkt_residual(W: FloatArray, Z: FloatArray, lam: FloatArray) -> float:
    """Largest violation or complementarity residual, in constraint units (see module notes)."""
    slack = W @ lam + Z
    violation = float(np.max(-slack, initial=0.0))
    idle = float(np.max(np.minimum(np.diag(W) * lam, np.maximum(slack, 0.0)), initial=0.0))
    return max(violation, idle)


def iterate(
    update: Callable[[FloatArray], FloatArray],
    W: FloatArray,
    Z: FloatArray,
    lam: FloatArray,
    *,
    tol: float,
    kkt_tol: float,
    max_iter: int,
    start: float,
) -> DualResult:
    """Run a dual update rule to convergence, the iteration cap or suspected infeasibility.

    Parameters
    ----------
    update : callable
        Maps λᵛ to a new array λᵛ⁺¹ (must not modify its argument).
    W, Z : FloatArray
        Dual data (for the infeasibility tests).
    lam : FloatArray
        Starting multipliers.
    tol : float
        Convergence threshold on maxᵢ |λᵢᵛ⁺¹ − λᵢᵛ|.
    kkt_tol : float
        Threshold on :func:`kkt_residual`, checked when the change criterion holds.
    max_iter : int
        Iteration cap.
    start : float
        ``time.perf_counter()`` at the start of the solve.

    Returns
    -------
    DualResult
        Finite multipliers and the status.
    """
    check_settings(tol, kkt_tol, max_iter)
    diag_min = float(np.min(np.diag(W), initial=np.inf))
    blowup = BLOWUP * max(float(np.max(np.abs(Z), initial=0.0)), 1.0) / diag_min
    past = lam.copy()
    next_check = FIRST_CHECK
    for it in range(1, max_iter + 1):
        new = update(lam)
        if not np.all(np.isfinite(new)):
            return _result(lam, DualStatus.INFEASIBLE_SUSPECTED, it, start)
        change = float(np.max(np.abs(new - lam), initial=0.0))
        lam = new
        if change <= tol and kkt_residual(W, Z, lam) <= kkt_tol:
            return _result(lam, DualStatus.CONVERGED, it, start)
        if it == next_check:
            if _diverging(W, Z, lam, past, blowup, RAY_W_TOL):
                return _result(lam, DualStatus.INFEASIBLE_SUSPECTED, it, start)
            past = lam.copy()
            next_check *= 2
    suspect = _diverging(W, Z, lam, past, blowup, CAP_W_TOL)
    status = DualStatus.INFEASIBLE_SUSPECTED if suspect else DualStatus.ITERATION_CAP
    return _result(lam, status, max_iter, start)


def _diverging(
    W: FloatArray, Z: FloatArray, lam: FloatArray, past: FloatArray, blowup: float, w_tol: float
) -> bool:
    top = float(np.max(lam))
    if top > blowup:
        return True
    if top < GROWTH * float(np.max(past)):
        return False
    return ray_certificate(W, Z, lam - past, w_tol)


def empty_result(start: float) -> DualResult:
    """Return the result of a dual with no multipliers (no constraints left)."""
    return _result(np.zeros(0), DualStatus.CONVERGED, 0, start)


def _result(lam: FloatArray, status: DualStatus, iterations: int, start: float) -> DualResult:
    return DualResult(lam, status, iterations, time.perf_counter() - start)
