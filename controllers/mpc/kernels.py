"""Compiled steps of the two MPCs with their warm-started dual QP, on preallocated arrays.

One call of :func:`efficient_step` runs what :meth:`controllers.mpc.EfficientMPC.step` runs with
constraints and a compiled QP kernel — the linear term and unconstrained optimum (with the
reconfiguration shift), the non-finite hold, γ(U_prev), the dual QP
(:func:`controllers.qp.kernels.dual_solve`, called from here), the classification of
:class:`controllers.mpc.step.WarmQP` and the projection on the position ∩ rate box — in the same
order of operations; :func:`integral_step` does the same for
:meth:`controllers.mpc.IntegralMPC.step` (augmented state, moves, γ̄). :mod:`controllers.mpc.
compiled` owns the arrays and turns the codes into a ``StepInfo``.

``state`` (int64): ``[warm, fallback_count, has_x_prev]`` (the last for the integral MPC).
``out`` (int64): ``[mode, code, iterations, box_empty]`` with mode 0 unconstrained, 1 QP,
2 fallback; code −1 when no QP was solved (the non-finite hold), else the dual kernel's status
code (negative: bad data, raise).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers import _kernel_math
from controllers._jit import cached_jit
from controllers._kernel_math import maximum as _max
from controllers._kernel_math import minimum as _min
from controllers.qp import kernels as qp_kernels

_QP = Path(qp_kernels.__file__).parent
# the kernels called from here are part of this family's cache key (numba checks only the
# calling function's own file)
jit = cached_jit((Path(__file__), Path(_kernel_math.__file__),
                  *(_QP / n for n in ("_jit.py", "kernels.py", "active_kernel.py",
                                      "settings.py"))))

UNCONSTRAINED, QP, FALLBACK = 0, 1, 2
WARM, FALLBACKS, HAS_X_PREV = 0, 1, 2
MODE, CODE, ITERATIONS, EMPTY = 0, 1, 2, 3


@jit
def nearest_admissible(u: np.ndarray, prev: np.ndarray, pos_min: np.ndarray,
                       pos_max: np.ndarray, d_lo: np.ndarray, d_hi: np.ndarray,
                       out: np.ndarray) -> bool:
    """ActuatorLimits.nearest_admissible into ``out``; return whether a box was empty."""
    m = u.size
    empty = False
    for i in range(m):
        if _max(pos_min[i], prev[i] + d_lo[i]) > _min(pos_max[i], prev[i] + d_hi[i]):
            empty = True
    for i in range(m):
        lo = _max(pos_min[i], prev[i] + d_lo[i])
        hi = _min(pos_max[i], prev[i] + d_hi[i])
        if not empty:
            out[i] = _min(_max(u[i], lo), hi)
        elif lo > hi:  # the rate limit wins: rate-feasible, nearest to the position box
            inside = _min(_max(u[i], pos_min[i]), pos_max[i])
            out[i] = _min(_max(inside, prev[i] + d_lo[i]), prev[i] + d_hi[i])
        else:
            out[i] = _min(_max(u[i], lo), _max(lo, hi))
    return empty


@jit
def _all_finite(x: np.ndarray) -> bool:
    """Whether every value is finite."""
    for i in range(x.size):
        if not math.isfinite(x[i]):
            return False
    return True


@jit
def _hold(u_prev: np.ndarray, pos_min: np.ndarray, pos_max: np.ndarray, d_lo: np.ndarray,
          d_hi: np.ndarray, u_out: np.ndarray, state: np.ndarray, out: np.ndarray) -> None:
    """Hold without a QP (mpc.step.hold): u_prev's finite part, projected on the box."""
    state[FALLBACKS] += 1
    held = np.empty(u_prev.size)
    for i in range(u_prev.size):
        held[i] = u_prev[i] if math.isfinite(u_prev[i]) else 0.0
    out[EMPTY] = nearest_admissible(held, held, pos_min, pos_max, d_lo, d_hi, u_out)
    out[MODE] = FALLBACK


@jit
def _finite_or_zero(gamma: np.ndarray) -> bool:
    """Set the non-finite bounds (absent ones) of γ to 0; return whether all were finite."""
    finite = True
    for j in range(gamma.size):
        if not math.isfinite(gamma[j]):
            finite = False
            gamma[j] = 0.0
    return finite


@jit
def _warm_solve(data: np.ndarray, index: np.ndarray, f: np.ndarray, gamma: np.ndarray,
                lam_prev: np.ndarray, lam: np.ndarray, U: np.ndarray, state: np.ndarray,
                out: np.ndarray) -> int:
    """WarmQP.solve: the dual QP warm started from the last converged λ; return the mode.

    −1 when the kernel refused its data (``out[CODE]`` says why).
    """
    code, iterations = qp_kernels.dual_solve(data, index, f, gamma, lam_prev,
                                             state[WARM] == 1, U, lam)
    out[CODE] = code
    out[ITERATIONS] = iterations
    if code < 0:
        return -1
    if code != 0 or not _all_finite(U):  # keep the last converged λ as the warm start
        return FALLBACK
    lam_prev[:] = lam
    state[WARM] = 1
    for j in range(lam.size):
        if lam[j] != 0.0:
            return QP
    return UNCONSTRAINED if iterations == 0 else QP


@jit
def efficient_step(x_hat: np.ndarray, setpoint: np.ndarray, u_prev: np.ndarray,
                   u_reconf: np.ndarray, has_reconf: bool, F: np.ndarray, K: np.ndarray,
                   f_gain: np.ndarray, H_qp: np.ndarray, gamma_base: np.ndarray,
                   pos_min: np.ndarray, pos_max: np.ndarray, d_lo: np.ndarray,
                   d_hi: np.ndarray, data: np.ndarray, index: np.ndarray,
                   lam_prev: np.ndarray, lam: np.ndarray, gamma: np.ndarray, U: np.ndarray,
                   u_unc: np.ndarray, u_out: np.ndarray, state: np.ndarray,
                   out: np.ndarray) -> None:
    """One EfficientMPC.step (see the module); the input into ``u_out``."""
    m = u_unc.size
    E = setpoint - np.dot(F, x_hat)
    u_unc[:] = np.dot(K, E)
    f = np.dot(f_gain, E)
    if has_reconf:
        u_unc[:] = u_unc + u_reconf
        f = f - np.dot(H_qp, u_reconf)
    out[CODE] = -1
    out[ITERATIONS] = 0
    if not _all_finite(f):  # e.g. a NaN estimate: hold u_prev (finite part), no QP
        _hold(u_prev, pos_min, pos_max, d_lo, d_hi, u_out, state, out)
        return
    # γ(U_prev): the rate rows shifted by U_prev; absent bounds (non-finite) become 0
    gamma[:] = gamma_base
    for i in range(m):
        gamma[2 * m + 2 * i] += u_prev[i]
        gamma[2 * m + 2 * i + 1] -= u_prev[i]
    is_box = _finite_or_zero(gamma)
    mode = _warm_solve(data, index, f, gamma, lam_prev, lam, U, state, out)
    if mode < 0:
        return
    out[MODE] = mode
    out[EMPTY] = 0
    if mode == UNCONSTRAINED and is_box:  # M U ≤ γ row by row is the box itself
        out[ITERATIONS] = 0
        u_out[:] = U
        return
    if mode == FALLBACK:
        state[FALLBACKS] += 1
        U[:] = u_unc
    out[EMPTY] = nearest_admissible(U, u_prev, pos_min, pos_max, d_lo, d_hi, u_out)


@jit
def integral_step(x_hat: np.ndarray, setpoint: np.ndarray, u_prev: np.ndarray,
                  HC: np.ndarray, F_z: np.ndarray, neg_GtQ: np.ndarray, K_bar: np.ndarray,
                  gamma_base: np.ndarray, pos_min: np.ndarray, pos_max: np.ndarray,
                  d_lo: np.ndarray, d_hi: np.ndarray, data: np.ndarray, index: np.ndarray,
                  lam_prev: np.ndarray, lam: np.ndarray, gamma: np.ndarray, U: np.ndarray,
                  x_prev: np.ndarray, u_unc: np.ndarray, u_out: np.ndarray, state: np.ndarray,
                  out: np.ndarray) -> None:
    """One IntegralMPC.step (see the module); the absolute input into ``u_out``.

    ``setpoint`` is the r-vector held over the horizon or the (N_p, r) trajectory, flattened.
    """
    m, n, r = u_unc.size, x_hat.size, HC.shape[0]
    # x̄_k = [x̂_k − x̂_{k−1}; HC x̂_{k−1}] (x̂_{k−1} = x̂_k at the first step)
    before = x_prev.copy() if state[HAS_X_PREV] == 1 else x_hat.copy()
    x_bar = np.empty(n + r)
    x_bar[:n] = x_hat - before
    x_bar[n:] = np.dot(HC, before)
    if _all_finite(x_hat):  # a NaN estimate must not poison the next Δx
        x_prev[:] = x_hat
        state[HAS_X_PREV] = 1
    target = np.empty(F_z.shape[0])
    held_setpoint = setpoint.size == r
    for j in range(target.size):
        target[j] = setpoint[j % r] if held_setpoint else setpoint[j]
    E = target - np.dot(F_z, x_bar)
    f = np.dot(neg_GtQ, E)
    moves = np.dot(K_bar, E)
    for i in range(m):
        u_unc[i] = u_prev[i] + moves[i]
    out[CODE] = -1
    out[ITERATIONS] = 0
    out[EMPTY] = 0
    if not _all_finite(f):  # e.g. a NaN estimate: hold the input, no QP
        _hold(u_prev, pos_min, pos_max, d_lo, d_hi, u_out, state, out)
        return
    # γ̄(U_prev): U_max − U_prev and U_prev − U_min for every move; absent bounds 0
    gamma[:] = gamma_base
    rows = gamma.size // 4
    for j in range(rows // m):
        for i in range(m):
            gamma[2 * rows + j * m + i] -= u_prev[i]
            gamma[3 * rows + j * m + i] += u_prev[i]
    _finite_or_zero(gamma)
    mode = _warm_solve(data, index, f, gamma, lam_prev, lam, U, state, out)
    if mode < 0:
        return
    out[MODE] = mode
    goal = np.empty(m)
    for i in range(m):
        goal[i] = u_prev[i] + U[i]
    if mode == FALLBACK:
        state[FALLBACKS] += 1
        goal[:] = u_unc
    out[EMPTY] = nearest_admissible(goal, u_prev, pos_min, pos_max, d_lo, d_hi, u_out)
