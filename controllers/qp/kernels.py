"""Compiled dual iterations (numba): Hildreth's sweeps and PQP's update, one call per solve.

Each kernel runs a whole solve in machine code: the update rule, the stopping test on the
largest change of a multiplier, the certificate (``_common.certified``) when that holds, and
the infeasibility tests of
:mod:`controllers.qp._common` (growth of max λ and the near-null ray at iterations 16, 32, 64, …,
the blow-up bound, the looser ray test at the cap). The pure-numpy loop in ``_common`` is the
reference: the kernels follow it operation by operation, so that statuses and iteration counts
are the same and λ agrees to rounding (numpy's matrix products go through BLAS, whose summation
order, and use of fused multiply-adds, a loop does not reproduce bit for bit): ~1e-13 relative,
up to 2e-12 after 50 000 sweeps on a singular W, where λ is not unique and rounding moves it
along W's null space (U agrees to 1e-14; ``tests/test_qp_kernels.py``). Two differences by
design:

- :func:`dual_solve` also does the online part of :class:`controllers.qp.dual.DualQP` (the
  tightest row of each direction group, the unconstrained minimiser, the shortcut test, Z, the
  warm start mapped to the directions, the primal U and the multipliers of the rows of M), and
  runs the dual active-set iteration (:mod:`controllers.qp.active_kernel`) for ``active_set``.

Kernels return integer codes, mapped to :class:`~controllers.qp.types.DualStatus` by the
callers. Nothing here validates: the callers check shapes, finiteness of their offline data and
the settings; the kernels report non-finite online data with a negative code.

``@njit(cache=True)`` stores the machine code under ``__pycache__`` (or NUMBA_CACHE_DIR): a
fresh checkout compiles on the first call of each kernel, ~8 s for all three entry points, and
later processes load them in ~0.3 s (measured by ``benchmarks/bench_qp.py``). The solvers import
this module on first use (:func:`controllers.qp._common.kernels`), so that importing
``controllers`` does not pay numba's import. Without numba, or with ``NUMBA_DISABLE_JIT=1``,
:data:`AVAILABLE` is False and the solvers run the numpy reference instead.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers.qp import settings
from controllers.qp._jit import AVAILABLE, jit
from controllers.qp.active_kernel import active_set_loop

__all__ = ["AVAILABLE"]

CONVERGED, ITERATION_CAP, INFEASIBLE, ZERO_ROW_INCONSISTENT = 0, 1, 2, 3
"""Status codes: indices into ``_common.STATUS`` (3: a zero row of M with γᵢ < 0, which is
INFEASIBLE_SUSPECTED too, but leaves λ the multipliers rather than a certificate)."""
BAD_Z, BAD_LAM0 = -1, -2
"""Error codes of :func:`dual_solve`: non-finite Z (from f or γ), non-finite warm start."""
HILDRETH, PQP, ACTIVE_SET = 0, 1, 2
"""Method codes of :func:`dual_solve` (``_common.HILDRETH_KERNEL``, ``PQP_KERNEL``,
``ACTIVE_SET_KERNEL``). Literals: numba compiles module globals in as constants."""
_TINY = float(np.finfo(np.float64).tiny)
WARM_TRIAL = 8
"""``settings.WARM_TRIAL`` (a test checks they agree): PQP's solo sweeps for a warm start
before the race. A literal here, as ROUNDING: numba compiles it in, and a cached kernel is
rebuilt when this file changes, not when settings.py does."""
ROUNDING = 64.0 * 2.220446049250313e-16
"""``_common.ROUNDING``: the certificate's allowance for the rounding of λᵀs."""

HEURISTICS = (
    settings.FIRST_CHECK,
    settings.GROWTH,
    settings.RAY_W_TOL,
    settings.RAY_Z_TOL,
    settings.CAP_W_TOL,
    settings.BLOWUP,
)
"""The infeasibility settings (:mod:`controllers.qp.settings`), passed to every kernel as its
last arguments (not compiled in as constants, so that a cached kernel never runs with stale
values)."""


_jit = jit


# --- shared pieces (compiled into the kernels that call them) ---------------------------------


@_jit
def _ray(W, Z, step, w_tol, ray_z_tol):
    """``_common.ray_certificate``: step⁺ / max(step⁺) is a ray with W d ≈ 0 and Zᵀd < 0."""
    k = Z.shape[0]
    top = 0.0
    for i in range(k):
        if step[i] > top:
            top = step[i]
    if top <= 0.0:
        return False
    d = np.empty(k)
    for i in range(k):
        d[i] = step[i] / top if step[i] > 0.0 else 0.0
    w_scale = 0.0
    flat = 0.0
    for i in range(k):
        s = 0.0
        for j in range(k):
            w_scale = max(w_scale, abs(W[i, j]))
            s += W[i, j] * d[j]
        flat = max(flat, abs(s))
    z_scale = 0.0
    zd = 0.0
    for i in range(k):
        z_scale = max(z_scale, abs(Z[i]))
        zd += Z[i] * d[i]
    return flat <= w_tol * w_scale and zd < -ray_z_tol * z_scale


@_jit
def _diverging(W, Z, lam, past, blowup, w_tol, growth, ray_z_tol):
    """``_common._diverging``: λ beyond the blow-up bound, or grown along a certificate ray."""
    k = lam.shape[0]
    top = lam[0]
    top_past = past[0]
    for i in range(1, k):
        top = max(top, lam[i])
        top_past = max(top_past, past[i])
    if top > blowup:
        return True
    if top < growth * top_past:
        return False
    return _ray(W, Z, lam - past, w_tol, ray_z_tol)


@_jit
def _blowup(W, Z, blowup_factor):
    """Return the λ at which ``_common.iterate`` stops: BLOWUP · max(max|Z|, 1) / min Wᵢᵢ."""
    k = Z.shape[0]
    diag_min = np.inf
    z_max = 0.0
    for i in range(k):
        diag_min = min(diag_min, W[i, i])
        z_max = max(z_max, abs(Z[i]))
    return blowup_factor * max(z_max, 1.0) / diag_min


@_jit
def _certified(W, Z, lam, slack, kkt_tol, mu, row_scale, U0, B):
    """``_common.certified``: relative feasibility and the bound on ‖U − U*‖ (U = U0 − ½ λ B)."""
    k = Z.shape[0]
    violation = 0.0
    ls = 0.0
    total = 0.0
    z_max = 0.0
    w_max = 0.0
    for i in range(k):
        violation = max(violation, -slack[i])
        ls += lam[i] * slack[i]
        total += lam[i]
        z_max = max(z_max, abs(Z[i]))
        w_max = max(w_max, W[i, i])
    u_norm = _u_norm(lam, U0, B)
    if violation > kkt_tol * (row_scale + u_norm):
        return False
    gap = ls + 2.0 * violation * total - ROUNDING * total * (z_max + w_max * total)
    if mu > 0.0:
        u_scale = max(1.0, u_norm)
        return gap <= mu * (kkt_tol * u_scale) ** 2
    q = 0.0
    for i in range(k):
        q += lam[i] * (slack[i] + Z[i])
    return gap <= kkt_tol * (1.0 + abs(0.5 * q))


@_jit
def _u_norm(lam, U0, B):
    """‖U0 − ½ λ B‖∞ (0 for an empty U0: no primal)."""
    top = 0.0
    for a in range(U0.shape[0]):
        u = U0[a]
        for j in range(lam.shape[0]):
            u -= 0.5 * lam[j] * B[j, a]
        top = max(top, abs(u))
    return top


@_jit
def _objective(W, Z, lam):
    """q(λ) = ½ λᵀ W λ + λᵀ Z."""
    k = Z.shape[0]
    q = 0.0
    for i in range(k):
        s = 0.0
        for j in range(k):
            s += W[i, j] * lam[j]
        q += lam[i] * (0.5 * s + Z[i])
    return q


@_jit
def _row_scale(Z):
    """``_common.row_scale_of``: 1 + ‖Z‖∞."""
    top = 0.0
    for i in range(Z.shape[0]):
        top = max(top, abs(Z[i]))
    return 1.0 + top


@_jit
def _hildreth_loop(
    W, Z, lam, warm, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
    first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor,
):
    """Gauss–Seidel sweeps with projection on λ (in place); returns (status, iterations).

    ``work`` is scratch space of shape (≥ 3, k). A warm start above the cold start λ = 0 in
    dual objective is dropped (``_common.warm_or_cold``).
    """
    k = Z.shape[0]
    if warm and _objective(W, Z, lam) > 0.0:
        lam[:] = 0.0
    blowup = _blowup(W, Z, blowup_factor)
    grad, before, past = work[0], work[1], work[2]
    past[:] = lam
    next_check = first_check
    for it in range(1, max_iter + 1):
        for i in range(k):  # grad = W λ + Z, as the reference's sweep starts
            s = 0.0
            for j in range(k):
                s += W[i, j] * lam[j]
            grad[i] = s + Z[i]
        before[:] = lam
        change = 0.0
        finite = True
        for i in range(k):
            new = lam[i] - grad[i] / W[i, i]
            if not new > 0.0:  # Python's max(0.0, new), NaN included
                new = 0.0
            delta = new - lam[i]
            if delta != 0.0:
                lam[i] = new
                for j in range(k):
                    grad[j] += W[j, i] * delta
            change = max(change, abs(delta))
        for i in range(k):
            if not np.isfinite(lam[i]):
                finite = False
        if not finite:
            lam[:] = before
            return INFEASIBLE, it
        if change <= tol:
            _slack(W, Z, lam, before)  # fresh W λ + Z: the running gradient has drifted
            if _certified(W, Z, lam, before, kkt_tol, mu, row_scale, U0, B):
                return CONVERGED, it
        if it == next_check:
            if _diverging(W, Z, lam, past, blowup, ray_w_tol, growth, ray_z_tol):
                return INFEASIBLE, it
            past[:] = lam
            next_check *= 2
    if _diverging(W, Z, lam, past, blowup, cap_w_tol, growth, ray_z_tol):
        return INFEASIBLE, max_iter
    return ITERATION_CAP, max_iter


@_jit
def _slack(W, Z, lam, out):
    """Out = W λ + Z."""
    k = Z.shape[0]
    for i in range(k):
        s = 0.0
        for j in range(k):
            s += W[i, j] * lam[j]
        out[i] = s + Z[i]


@_jit
def _pqp_start(W, Z, lam, cold, warm, warm_floor, cold_start):
    """PQP's strictly positive start (``pqp.solve_dual``), in place; returns whether warm.

    ``cold`` receives the cold start. A lifted warm start is kept unless its dual objective is
    above the cold start's; then it is raced against the cold start (:func:`_pqp_race`).
    """
    k = Z.shape[0]
    _pqp_cold(W, Z, cold, cold_start)
    if warm:
        for i in range(k):
            lam[i] = max(lam[i], warm_floor)
        if _objective(W, Z, lam) <= _objective(W, Z, cold):
            return True
    lam[:] = cold
    return False


@_jit
def _pqp_cold(W, Z, lam, cold_start):
    """PQP's cold start λ⁰ᵢ = cold_start · max(Zᵢ⁻ / Wᵢᵢ, max|Z| / max Wᵢᵢ), in place."""
    k = Z.shape[0]
    z_max = 0.0
    d_max = W[0, 0]
    for i in range(k):
        z_max = max(z_max, abs(Z[i]))
        d_max = max(d_max, W[i, i])
    scale = z_max / d_max
    floor = _TINY if _TINY > scale else scale
    for i in range(k):
        lam[i] = cold_start * max(max(-Z[i], 0.0) / W[i, i], floor)


@_jit
def _pqp_sweep(W, Z, r, lam, new):
    """One multiplicative update new = λ · (Z⁻ + W⁻ λ) / (Z⁺ + W⁺ λ); returns (change, finite)."""
    k = Z.shape[0]
    finite = True
    change = 0.0
    for i in range(k):
        num = max(-Z[i], 0.0)  # Z⁻ + W⁻ λ, W⁻ = max(−W, 0) + diag(r)
        den = max(Z[i], 0.0)  # Z⁺ + W⁺ λ, W⁺ = max(W, 0) + diag(r)
        s_num = 0.0
        s_den = 0.0
        for j in range(k):
            w = W[i, j]
            w_plus = w if w > 0.0 else 0.0
            w_minus = -w if -w > 0.0 else 0.0
            if j == i:
                w_plus += r[i]
                w_minus += r[i]
            s_num += w_minus * lam[j]
            s_den += w_plus * lam[j]
        num += s_num
        den += s_den
        ratio = num / den if den > 0.0 else 1.0
        new[i] = lam[i] * ratio
        if not np.isfinite(new[i]):
            finite = False
        change = max(change, abs(new[i] - lam[i]))
    return change, finite


@_jit
def _pqp_advance(W, Z, r, lam, new, slack, tol, kkt_tol, mu, row_scale, U0, B):
    """One PQP update of λ in place (left as it was if not finite); returns (finite, certified).

    Certified: the largest change is at most ``tol`` and ``_certified`` holds.
    """
    change, finite = _pqp_sweep(W, Z, r, lam, new)
    if not finite:
        return False, False
    lam[:] = new
    if change > tol:
        return True, False
    _slack(W, Z, lam, slack)
    return True, _certified(W, Z, lam, slack, kkt_tol, mu, row_scale, U0, B)


@_jit
def _pqp_loop(
    W, Z, r, lam, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
    first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor,
):
    """PQP's multiplicative update on λ > 0 (in place); returns (status, iterations).

    ``work`` is scratch space of shape (≥ 3, k).
    """
    blowup = _blowup(W, Z, blowup_factor)
    new, past, slack = work[0], work[1], work[2]
    past[:] = lam
    next_check = first_check
    for it in range(1, max_iter + 1):
        finite, done = _pqp_advance(W, Z, r, lam, new, slack, tol, kkt_tol, mu, row_scale, U0, B)
        if not finite:
            return INFEASIBLE, it
        if done:
            return CONVERGED, it
        if it == next_check:
            if _diverging(W, Z, lam, past, blowup, ray_w_tol, growth, ray_z_tol):
                return INFEASIBLE, it
            past[:] = lam
            next_check *= 2
    if _diverging(W, Z, lam, past, blowup, cap_w_tol, growth, ray_z_tol):
        return INFEASIBLE, max_iter
    return ITERATION_CAP, max_iter


@_jit
def _pqp_race(
    W, Z, r, lam, cold, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B, warm_trial,
    first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor,
):
    """``_common.race``: the warm start ``lam`` against ``cold``; the winner left in ``lam``."""
    blowup = _blowup(W, Z, blowup_factor)
    new, past, slack = work[0], work[1], work[2]
    past[:] = cold
    next_check = first_check
    n_warm = 0
    n_cold = 0
    alive = True
    for total in range(1, max_iter + 1):
        if alive and (n_warm < warm_trial or n_cold >= n_warm):
            n_warm += 1
            finite, done = _pqp_advance(W, Z, r, lam, new, slack, tol, kkt_tol, mu, row_scale,
                                        U0, B)
            if not finite:
                alive = False
            elif done:
                return CONVERGED, total
            continue
        n_cold += 1
        finite, done = _pqp_advance(W, Z, r, cold, new, slack, tol, kkt_tol, mu, row_scale, U0, B)
        if not finite or done:
            lam[:] = cold
            return (INFEASIBLE if not finite else CONVERGED), total
        if n_cold == next_check:
            if _diverging(W, Z, cold, past, blowup, ray_w_tol, growth, ray_z_tol):
                lam[:] = cold
                return INFEASIBLE, total
            past[:] = cold
            next_check *= 2
    if n_cold > 0 and _diverging(W, Z, cold, past, blowup, cap_w_tol, growth, ray_z_tol):
        lam[:] = cold
        return INFEASIBLE, max_iter
    if n_cold > 0 or not alive:
        lam[:] = cold
    return ITERATION_CAP, max_iter


# --- entry points -----------------------------------------------------------------------------


@_jit
def hildreth(
    W, Z, lam, warm, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
    first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor,
):
    """Hildreth's method on validated (W, Z) from λ ≥ 0, in place; returns (status, iterations).

    Parameters
    ----------
    W : numpy.ndarray
        Dual Hessian, float64 C-contiguous (k, k), finite, positive diagonal.
    Z : numpy.ndarray
        Dual linear term, float64 (k,), finite.
    lam : numpy.ndarray
        Start λ ≥ 0, float64 (k,); holds the result on return.
    warm : bool
        Whether lam is a warm start (dropped when worse than λ = 0).
    tol, kkt_tol : float
        Change and certificate thresholds (> 0).
    max_iter : int
        Iteration cap (≥ 1).
    mu, row_scale, U0, B
        The certificate's primal data (``_common.PrimalMap``, B = D H⁻¹ unhalved); mu = 0 and
        an empty U0 (B of shape (k, 0)) for the dual-only test.
    first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor
        :data:`HEURISTICS`.
    """
    work = np.empty((3, Z.shape[0]))
    return _hildreth_loop(W, Z, lam, warm, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
                          first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor)


@_jit
def pqp(
    W, Z, r, lam, warm, tol, kkt_tol, max_iter, warm_floor, cold_start, mu, row_scale, U0, B,
    first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor,
):
    """PQP on validated (W, Z) and shift r (Wᵢᵢ + rᵢ > 0), in place; returns (status, iters).

    ``lam`` holds the warm start λ ≥ 0 when ``warm`` (lifted to ``warm_floor``), else anything
    (replaced by the cold start); it holds the result on return. The certificate's data as in
    :func:`hildreth`.
    """
    work = np.empty((3, Z.shape[0]))
    return _pqp_solve(W, Z, r, lam, warm, work, tol, kkt_tol, max_iter, warm_floor, cold_start,
                      mu, row_scale, U0, B, first_check, growth, ray_w_tol, ray_z_tol,
                      cap_w_tol, blowup_factor)


@_jit
def _pqp_solve(
    W, Z, r, lam, warm, work, tol, kkt_tol, max_iter, warm_floor, cold_start, mu, row_scale, U0,
    B, first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor,
):
    """PQP from its start: the cold loop, or the race of a kept warm start against it."""
    cold = np.empty(Z.shape[0])
    if _pqp_start(W, Z, lam, cold, warm, warm_floor, cold_start):
        return _pqp_race(W, Z, r, lam, cold, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
                         WARM_TRIAL, first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol,
                         blowup_factor)
    return _pqp_loop(W, Z, r, lam, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
                     first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor)


ZERO_ROW_RTOL = 1e-10
"""A zero row of M is consistent when γᵢ ≥ −ZERO_ROW_RTOL · (1 + max|γ|): rounding is no
contradiction (``DualQP``)."""
SETTINGS_SIZE = 13
"""Scalars at the head of :func:`pack_data`'s array."""


def pack_data(
    call: tuple[Any, ...],
    H_inv: np.ndarray,
    DH_inv: np.ndarray,
    D: np.ndarray,
    W: np.ndarray,
    norms: np.ndarray,
    mu: float = 0.0,
) -> np.ndarray:
    """Pack a DualQP's float data and a solver's settings as :func:`dual_solve` reads them.

    Parameters
    ----------
    call : tuple
        The fields of :class:`controllers.qp.dual.KernelCall`: method, tol, kkt_tol, max_iter,
        shift (PQP's r over the g directions, or empty), warm_floor, cold_start.
    H_inv, DH_inv, D, W, norms : numpy.ndarray
        H⁻¹ (m, m), D H⁻¹ (g, m), the unit directions D (g, m), W (g, g), ‖Mᵢ‖ of every row (k).
    mu : float
        Smallest eigenvalue of H, for the stopping certificate (0: the dual-only test).

    Returns
    -------
    numpy.ndarray
        float64: method, tol, kkt_tol, max_iter, warm_floor, cold_start, the six
        :data:`HEURISTICS`, mu (:data:`SETTINGS_SIZE` in all), r (g; zeros when empty),
        then the arrays above, row-major. One array instead of a dozen arguments: the numba
        dispatcher costs ~50 ns per argument and call. Integers are exact in float64 below 2⁵³.
    """
    method, tol, kkt_tol, max_iter, shift, warm_floor, cold_start = call
    head = np.array([method, tol, kkt_tol, max_iter, warm_floor, cold_start, *HEURISTICS, mu])
    r = np.zeros(W.shape[0]) if np.size(shift) == 0 else np.ravel(shift)
    parts = [head, r, *(np.ravel(a) for a in (H_inv, DH_inv, D, W, norms))]
    return np.ascontiguousarray(np.concatenate(parts), dtype=np.float64)


def pack_index(rows: np.ndarray, zero_rows: np.ndarray) -> np.ndarray:
    """Pack a DualQP's index data in one int64 array.

    Layout: g, w, the group rows (g, w) padded with −1, then the zero rows of M.
    """
    g, w = rows.shape
    return np.concatenate([[g, w], np.ravel(rows), zero_rows]).astype(np.int64)


@_jit
def dual_solve(data, index, f, gamma, lam0, warm, U, lam_rows):
    """One online ``DualQP.solve`` on its offline data; fills U and lam_rows.

    Parameters
    ----------
    data : numpy.ndarray
        :func:`pack_data`: the solver's settings and the DualQP's float data.
    index : numpy.ndarray
        :func:`pack_index`.
    f, gamma : numpy.ndarray
        Linear term (m,) and bounds (k,).
    lam0 : numpy.ndarray
        Warm start over the rows of M, (k,) (read only when ``warm``).
    warm : bool
        Whether lam0 is given.
    U, lam_rows : numpy.ndarray
        Outputs: the primal minimiser (m,) and the multipliers of the rows of M (k,).

    Returns
    -------
    status : int
        A status code, :data:`BAD_Z` or :data:`BAD_LAM0`; INFEASIBLE when a zero row of M has
        γᵢ < 0, whatever the iteration did.
    iterations : int
        0 when the unconstrained minimiser satisfies every row (the shortcut).
    """
    m = f.shape[0]
    k = gamma.shape[0]
    # Flat views, indexed [row * columns + column] by hand: numba's reshape costs ~45 ns a call,
    # as much as the arithmetic of a small QP.
    g, width = index[0], index[1]
    rows = index[2 : 2 + g * width]  # (g, width)
    zero_rows = index[2 + g * width :]
    method = int(data[0])
    tol, kkt_tol, max_iter = data[1], data[2], int(data[3])
    warm_floor, cold_start = data[4], data[5]
    first_check, growth, ray_w_tol = int(data[6]), data[7], data[8]
    ray_z_tol, cap_w_tol, blowup_factor = data[9], data[10], data[11]
    mu = data[12]
    at = SETTINGS_SIZE
    r = data[at : at + g]
    at += g
    H_inv = data[at : at + m * m]  # (m, m)
    at += m * m
    DH_inv = data[at : at + g * m]  # (g, m)
    at += g * m
    D = data[at : at + g * m]  # (g, m)
    at += g * m
    W_flat = data[at : at + g * g]  # (g, g), reshaped when the QP is solved
    norms = data[at + g * g : at + g * g + k]

    g_max = 0.0
    for i in range(k):
        if np.isfinite(gamma[i]):
            g_max = max(g_max, abs(gamma[i]))
    consistent = True
    for t in range(zero_rows.shape[0]):
        if not gamma[zero_rows[t]] >= -ZERO_ROW_RTOL * (1.0 + g_max):
            consistent = False
    for a in range(m):  # U = (−H⁻¹) f
        s = 0.0
        for c in range(m):
            s += -H_inv[a * m + c] * f[c]
        U[a] = s
    work = np.empty((6, g))  # the loops' scratch (rows 0-2), bound, Z and λ over the directions
    bound, Z, lam = work[3], work[4], work[5]
    chosen = np.empty(g, dtype=np.int64)
    feasible = True
    for j in range(g):  # tightest row of each group (np.argmin: first minimum, first NaN)
        best = rows[j * width]
        value = gamma[best] / norms[best]
        for t in range(1, width):
            i = rows[j * width + t]
            if i < 0 or np.isnan(value):
                break
            scaled = gamma[i] / norms[i]
            if scaled < value or np.isnan(scaled):
                best, value = i, scaled
        chosen[j], bound[j] = best, value
        s = 0.0
        for c in range(m):
            s += D[j * m + c] * U[c]
        if not s <= value:
            feasible = False
    lam_rows[:] = 0.0
    status = CONVERGED
    iterations = 0
    if not feasible:
        for j in range(g):
            s = 0.0
            for c in range(m):
                s += DH_inv[j * m + c] * f[c]
            Z[j] = s + bound[j]
            if not np.isfinite(Z[j]):
                return BAD_Z, 0
        lam[:] = 0.0
        if warm:
            for j in range(g):  # DualQP.to_groups, then validate_dual's clip
                s = 0.0
                for t in range(width):
                    i = rows[j * width + t]
                    if i < 0:
                        break
                    s += lam0[i] * norms[i]
                if not np.isfinite(s):
                    return BAD_LAM0, 0
                lam[j] = max(s, 0.0)
        W = W_flat.reshape((g, g))
        B = DH_inv.reshape((g, m))
        row_scale = 0.0  # 1 + ‖γ‖∞ on the unit rows; the loops add ‖U‖∞
        for j in range(g):
            row_scale = max(row_scale, abs(bound[j]))
        row_scale += 1.0
        U0 = U.copy()
        if method == HILDRETH:
            status, iterations = _hildreth_loop(
                W, Z, lam, warm, work, tol, kkt_tol, max_iter, mu, row_scale, U0, B,
                first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol, blowup_factor)
        elif method == PQP:
            status, iterations = _pqp_solve(
                W, Z, r, lam, warm, work, tol, kkt_tol, max_iter, warm_floor, cold_start, mu,
                row_scale, U0, B, first_check, growth, ray_w_tol, ray_z_tol, cap_w_tol,
                blowup_factor)
        else:
            status, iterations = active_set_loop(
                W, Z, lam, warm, tol, kkt_tol, max_iter, mu, row_scale, U0, B, D.reshape((g, m)),
                bound, min(g, m), np.zeros((g, 0)), np.ones(g, dtype=np.bool_),
                np.zeros((0, 0)), f)
        t_vec = np.empty(m)  # U = (−H⁻¹) (f + (½ Dᵀ) λ)
        for c in range(m):
            s = 0.0
            for j in range(g):
                s += 0.5 * D[j * m + c] * lam[j]
            t_vec[c] = f[c] + s
        for a in range(m):
            s = 0.0
            for c in range(m):
                s += -H_inv[a * m + c] * t_vec[c]
            U[a] = s
        for j in range(g):
            lam_rows[chosen[j]] = lam[j] / norms[chosen[j]]
    if not consistent:
        status = ZERO_ROW_INCONSISTENT
    return status, iterations
