"""Machinery shared by the dual solvers: validation, the outer loop, stopping, infeasibility.

A solver module supplies only its update rule λᵛ → λᵛ⁺¹; :func:`iterate` runs it and stops when
the largest change of a multiplier is at most ``tol`` (Table 5.2's "(λ_j − λ_{j−1})_max") *and*
the certificate :func:`certified` holds. The change test alone is not a stopping test: PQP's
multiplicative update can change λ by less than ``tol`` while far from the optimum, and on a
problem scaled by 1e-6 every λ changes by less than 1e-6 from the first sweep.

The certificate (relative, so that it means the same on a problem scaled by any factor). With
s = W λ + Z = γ − D U the slacks on the unit rows D at the primal point U(λ) = U0 − λ B of λ,

- primal feasibility:  max(−s, 0)∞ ≤ kkt_tol · (1 + ‖γ‖∞ + ‖U‖∞) (γ on the unit rows: the
  scale of the slacks γ − D U, whatever the scale of the problem);
- optimality: the dual objective q(λ) = ½ λᵀ W λ + λᵀ Z exceeds its minimum q* by at most
  gap = λᵀ s + 2 · max(−s, 0)∞ · ‖λ‖₁ (convexity: q(λ) − q* ≤ sᵀ(λ − λ*), and
  −sᵀλ* ≤ max(−s)·‖λ*‖₁ with ‖λ*‖₁ estimated by 2 ‖λ‖₁), and since the Lagrangian is
  strongly convex in U, ‖U − U*‖²_H ≤ q(λ) − q*. So gap ≤ mu · (kkt_tol · max(1, ‖U‖∞))², with
  mu the smallest eigenvalue of H, bounds ‖U − U*‖₂ ≤ kkt_tol · max(1, ‖U‖∞): CONVERGED means
  U is within kkt_tol of the true minimiser, relative to max(1, ‖U‖∞). The gap is taken less
  its rounding (:data:`ROUNDING`): with large multipliers λᵀs cannot be resolved further.

Without a primal (``solve_dual`` on (W, Z) alone) the optimality test is relative to the dual
objective: gap ≤ kkt_tol · (1 + |q(λ)|), and the slack scale is 1 + ‖Z‖∞.

Warm starts cannot hurt: a warm start λ⁰ whose dual objective is above the cold start's is
abandoned before the first sweep (:func:`warm_or_cold`), so a stale λ⁰ costs no sweeps at all.
That test is exact for Hildreth, whose cold start λ = 0 is where its sweeps would begin. PQP's
cold start is positive and its first sweeps lower the dual objective steeply, so a stale λ⁰
below the cold start's objective can still be slower (a balancing QP: 2,311 sweeps against 658
cold). PQP therefore races a kept warm start against the cold one (:func:`race`): the warm start
alone for ``WARM_TRIAL`` sweeps, then the cold start catches up and the two alternate until one
is certified; a problem the cold start solves in c sweeps costs at most max(2c, WARM_TRIAL + c).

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

from controllers.qp.settings import (
    BLOWUP,
    CAP_W_TOL,
    FIRST_CHECK,
    GROWTH,
    RAY_W_TOL,
    RAY_Z_TOL,
    WARM_TRIAL,
)
from controllers.qp.types import DualResult, DualStatus, FloatArray, PrimalMap

STATUS = (
    DualStatus.CONVERGED,
    DualStatus.ITERATION_CAP,
    DualStatus.INFEASIBLE_SUSPECTED,
    DualStatus.INFEASIBLE_SUSPECTED,
)
"""DualStatus by the kernels' status codes 0, 1, 2 and 3 (a zero row with γᵢ < 0)."""
HILDRETH_KERNEL, PQP_KERNEL, ACTIVE_SET_KERNEL = 0, 1, 2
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
    """Largest violation or idle-multiplier residual, in constraint units (a diagnostic).

    max over i of max(−sᵢ, 0) and min(Wᵢᵢ λᵢ, max(sᵢ, 0)) with s = W λ + Z.
    """
    slack = W @ lam + Z
    violation = float(np.max(-slack, initial=0.0))
    idle = float(np.max(np.minimum(np.diag(W) * lam, np.maximum(slack, 0.0)), initial=0.0))
    return max(violation, idle)


def dual_gap(lam: FloatArray, slack: FloatArray) -> tuple[float, float]:
    """Return (largest violation max(−s, 0), the bound on q(λ) − q*) (module notes)."""
    violation = float(np.max(-slack, initial=0.0))
    return violation, float(lam @ slack) + 2.0 * violation * float(np.sum(lam))


def certified(
    Z: FloatArray,
    lam: FloatArray,
    slack: FloatArray,
    kkt_tol: float,
    primal: PrimalMap | None,
    w_max: float,
) -> bool:
    """Whether λ, with slacks s = W λ + Z, passes the stopping certificate (module notes).

    ``w_max`` is max Wᵢᵢ, for the rounding allowance :data:`ROUNDING`.
    """
    violation, gap = dual_gap(lam, slack)
    if primal is None:
        row_scale, u_norm = row_scale_of(Z), 0.0
    else:
        U = primal.U0 - lam @ primal.B
        row_scale, u_norm = primal.row_scale, float(np.max(np.abs(U), initial=0.0))
    if violation > kkt_tol * (row_scale + u_norm):
        return False
    total = float(np.sum(lam))
    gap -= ROUNDING * total * (float(np.max(np.abs(Z), initial=0.0)) + w_max * total)
    if primal is not None and primal.mu > 0.0:
        return gap <= primal.mu * (kkt_tol * max(1.0, u_norm)) ** 2
    q = 0.5 * float(lam @ (slack + Z))
    return gap <= kkt_tol * (1.0 + abs(q))


ROUNDING = 64.0 * float(np.finfo(np.float64).eps)
"""λᵀs cannot be computed closer than its rounding, ~eps · Σλᵢ (|Zᵢ| + Σⱼ |Wᵢⱼ| λⱼ); the
certificate forgives ROUNDING · ‖λ‖₁ (‖Z‖∞ + max Wᵢᵢ ‖λ‖₁) (|Wᵢⱼ| ≤ max Wᵢᵢ for a PSD W)."""


def row_scale_of(Z: FloatArray) -> float:
    """1 + ‖Z‖∞: the slack scale of a dual without its primal."""
    return 1.0 + float(np.max(np.abs(Z), initial=0.0))


def kernel_certificate(
    Z: FloatArray, primal: PrimalMap | None
) -> tuple[float, float, FloatArray, FloatArray]:
    """Return the kernels' certificate arguments (mu, row_scale, U0, D H⁻¹), standalone.

    The kernels take D H⁻¹ and halve it themselves (``PrimalMap.B`` is ½ D H⁻¹).
    """
    if primal is None:
        return 0.0, row_scale_of(Z), np.zeros(0), np.zeros((Z.size, 0))
    B = np.ascontiguousarray(2.0 * primal.B, dtype=np.float64)
    U0 = np.ascontiguousarray(primal.U0, dtype=np.float64)
    return float(primal.mu), float(primal.row_scale), U0, B


def dual_objective(W: FloatArray, Z: FloatArray, lam: FloatArray) -> float:
    """q(λ) = ½ λᵀ W λ + λᵀ Z."""
    return float(0.5 * lam @ W @ lam + Z @ lam)


def warm_or_cold(W: FloatArray, Z: FloatArray, warm: FloatArray, cold: FloatArray) -> FloatArray:
    """Return the warm start unless its dual objective is above the cold start's."""
    if dual_objective(W, Z, warm) > dual_objective(W, Z, cold):
        return cold
    return warm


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
    primal: PrimalMap | None = None,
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
        Relative tolerance of :func:`certified`, checked when the change criterion holds.
    max_iter : int
        Iteration cap.
    start : float
        ``time.perf_counter()`` at the start of the solve.
    primal : PrimalMap, optional
        The primal behind the dual, for the certificate on U; None: the dual-only test.

    Returns
    -------
    DualResult
        Finite multipliers and the status.
    """
    check_settings(tol, kkt_tol, max_iter)
    w_max, blowup = _scales(W, Z)
    past = lam.copy()
    next_check = FIRST_CHECK
    for it in range(1, max_iter + 1):
        new, done = _sweep(update, W, Z, lam, tol, kkt_tol, primal, w_max)
        if new is None:
            return _result(lam, DualStatus.INFEASIBLE_SUSPECTED, it, start)
        lam = new
        if done:
            return _result(lam, DualStatus.CONVERGED, it, start)
        if it == next_check:
            if _diverging(W, Z, lam, past, blowup, RAY_W_TOL):
                return _result(lam, DualStatus.INFEASIBLE_SUSPECTED, it, start)
            past = lam.copy()
            next_check *= 2
    suspect = _diverging(W, Z, lam, past, blowup, CAP_W_TOL)
    status = DualStatus.INFEASIBLE_SUSPECTED if suspect else DualStatus.ITERATION_CAP
    return _result(lam, status, max_iter, start)


def race(
    update: Callable[[FloatArray], FloatArray],
    W: FloatArray,
    Z: FloatArray,
    warm: FloatArray,
    cold: FloatArray,
    *,
    tol: float,
    kkt_tol: float,
    max_iter: int,
    start: float,
    primal: PrimalMap | None = None,
) -> DualResult:
    """Race a warm start against the cold start (module notes); same stopping as :func:`iterate`.

    The warm trajectory sweeps alone for ``WARM_TRIAL`` sweeps; then the cold one sweeps until
    it has as many, and the two alternate (warm first). The first certified trajectory wins;
    ``iterations`` counts the sweeps of both. The infeasibility tests follow the cold
    trajectory, on its own sweep count, as :func:`iterate` would; a warm trajectory that turns
    non-finite is dropped. At the cap the cold trajectory is returned (the warm one if the cap
    came within the trial).
    """
    check_settings(tol, kkt_tol, max_iter)
    w_max, blowup = _scales(W, Z)
    past = cold.copy()
    next_check = FIRST_CHECK
    n_warm = n_cold = 0
    alive = True
    for total in range(1, max_iter + 1):
        if alive and (n_warm < WARM_TRIAL or n_cold >= n_warm):
            n_warm += 1
            new, done = _sweep(update, W, Z, warm, tol, kkt_tol, primal, w_max)
            if new is None:
                alive = False
                continue
            warm = new
            if done:
                return _result(warm, DualStatus.CONVERGED, total, start)
            continue
        n_cold += 1
        new, done = _sweep(update, W, Z, cold, tol, kkt_tol, primal, w_max)
        if new is None:
            return _result(cold, DualStatus.INFEASIBLE_SUSPECTED, total, start)
        cold = new
        if done:
            return _result(cold, DualStatus.CONVERGED, total, start)
        if n_cold == next_check:
            if _diverging(W, Z, cold, past, blowup, RAY_W_TOL):
                return _result(cold, DualStatus.INFEASIBLE_SUSPECTED, total, start)
            past = cold.copy()
            next_check *= 2
    if n_cold and _diverging(W, Z, cold, past, blowup, CAP_W_TOL):
        return _result(cold, DualStatus.INFEASIBLE_SUSPECTED, max_iter, start)
    # at the cap: the cold trajectory (the one the status follows) once it has swept; no
    # comparison of objectives, whose rounding the kernel and this loop could straddle
    best = cold if n_cold or not alive else warm
    return _result(best, DualStatus.ITERATION_CAP, max_iter, start)


def _scales(W: FloatArray, Z: FloatArray) -> tuple[float, float]:
    """Return (max Wᵢᵢ, the blow-up bound BLOWUP · max(max|Z|, 1) / min Wᵢᵢ)."""
    diag_min = float(np.min(np.diag(W), initial=np.inf))
    w_max = float(np.max(np.diag(W), initial=0.0))
    return w_max, BLOWUP * max(float(np.max(np.abs(Z), initial=0.0)), 1.0) / diag_min


def _sweep(
    update: Callable[[FloatArray], FloatArray],
    W: FloatArray,
    Z: FloatArray,
    lam: FloatArray,
    tol: float,
    kkt_tol: float,
    primal: PrimalMap | None,
    w_max: float,
) -> tuple[FloatArray | None, bool]:
    """One update of λ: (λ⁺, whether it stops the solve), or (None, False) if λ⁺ is not finite.

    The solve stops when the largest change is at most ``tol`` and :func:`certified` holds.
    """
    new = update(lam)
    if not np.all(np.isfinite(new)):
        return None, False
    change = float(np.max(np.abs(new - lam), initial=0.0))
    return new, change <= tol and certified(Z, new, W @ new + Z, kkt_tol, primal, w_max)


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
