"""Compiled step of the efficient MPC with its warm-started dual QP, on preallocated arrays.

One call runs what :meth:`controllers.mpc.EfficientMPC.step` runs with constraints and a
compiled QP kernel — the linear term and unconstrained optimum (with the reconfiguration
shift), the non-finite hold, γ(U_prev), the dual QP (:func:`controllers.qp.kernels.dual_solve`,
called from here), the classification of :class:`controllers.mpc.step.WarmQP` and the projection
on the position ∩ rate box — in the same order of operations. :mod:`controllers.mpc.compiled`
owns the arrays and turns the codes into a ``StepInfo``.

``state`` (int64): ``[warm, fallback_count]``. ``out`` (int64): ``[mode, code, iterations,
box_empty]`` with mode 0 unconstrained, 1 QP, 2 fallback; code −1 when no QP was solved (the
non-finite hold), else the dual kernel's status code (negative: bad data, raise).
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
WARM, FALLBACKS = 0, 1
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
    finite = True
    for i in range(m):
        if not math.isfinite(f[i]):
            finite = False
    if not finite:  # e.g. a NaN estimate: hold u_prev (finite part), no QP
        state[FALLBACKS] += 1
        held = np.empty(m)
        for i in range(m):
            held[i] = u_prev[i] if math.isfinite(u_prev[i]) else 0.0
        out[EMPTY] = nearest_admissible(held, held, pos_min, pos_max, d_lo, d_hi, u_out)
        out[MODE] = FALLBACK
        return
    # γ(U_prev): the rate rows shifted by U_prev; absent bounds (non-finite) become 0
    gamma[:] = gamma_base
    for i in range(m):
        gamma[2 * m + 2 * i] += u_prev[i]
        gamma[2 * m + 2 * i + 1] -= u_prev[i]
    is_box = True
    for j in range(gamma.size):
        if not math.isfinite(gamma[j]):
            is_box = False
    if not is_box:
        for j in range(gamma.size):
            if not math.isfinite(gamma[j]):
                gamma[j] = 0.0
    warm = state[WARM] == 1
    code, iterations = qp_kernels.dual_solve(data, index, f, gamma, lam_prev, warm, U, lam)
    out[CODE] = code
    out[ITERATIONS] = iterations
    if code < 0:
        return
    converged = code == 0
    for i in range(m):
        if not math.isfinite(U[i]):
            converged = False
    if converged:
        lam_prev[:] = lam
        state[WARM] = 1
        any_lam = False
        for j in range(lam.size):
            if lam[j] != 0.0:
                any_lam = True
        mode = UNCONSTRAINED if iterations == 0 and not any_lam else QP
    else:  # keep the last converged λ as the warm start
        mode = FALLBACK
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
