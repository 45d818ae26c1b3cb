"""Compiled step of the steady-state Kalman filter, on preallocated arrays.

One call runs what :meth:`controllers.estimation.SteadyStateKalmanFilter.step` runs — the time
update with u[k−1] (not on a first call), the innovation with its angle wrap, its NIS and the
measurement update — in the same order of operations. :mod:`controllers.estimation.compiled`
owns the arrays.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers._jit import cached_jit

jit = cached_jit((Path(__file__),))

#: Codes :func:`kalman_step` returns: 0 done, else which input was not finite (nothing changed).
OK, BAD_Y, BAD_U = 0, 1, 2


@jit
def kalman_step(y: np.ndarray, u_prev: np.ndarray, first: np.ndarray, z: np.ndarray,
                A_aug: np.ndarray, B_aug: np.ndarray, C_aug: np.ndarray, M: np.ndarray,
                S_inv: np.ndarray, wrap: np.ndarray, has_wrap: bool, e: np.ndarray,
                nis: np.ndarray) -> int:
    """One filter step; ẑ into ``z``, the innovation into ``e``, its NIS into ``nis[0]``.

    ``first[0]`` is 1 before the first call after a reset (no time update, ``u_prev`` not read).
    """
    for i in range(y.size):
        if not math.isfinite(y[i]):
            return BAD_Y
    if first[0] == 1:
        first[0] = 0
    else:
        for i in range(u_prev.size):
            if not math.isfinite(u_prev[i]):
                return BAD_U
        z[:] = np.dot(A_aug, z) + np.dot(B_aug, u_prev)
    e[:] = y - np.dot(C_aug, z)
    if has_wrap:
        for i in range(e.size):
            if wrap[i]:
                e[i] = (e[i] + math.pi) % (2.0 * math.pi) - math.pi
    nis[0] = np.dot(np.dot(e, S_inv), e)
    z[:] = z + np.dot(M, e)
    return OK
