"""Compiled bookkeeping of a controller step: the actuator clip and the run's counts.

:func:`apply_and_count` does in one call what :meth:`Controller.apply` and the counting in
:meth:`Tally.control` do with a dozen small numpy operations (the clip of
``ActuatorLimits.clip``, the clipped / rate / position counts); :func:`unconstrained_stats` what
:meth:`Tally._diagnose` does with the MPC loops' unconstrained optimum. Same operations in the
same order, so the same bits; :class:`~flightsim.sim.tally.Tally` calls them on a compiled run.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers import _kernel_math
from controllers._jit import cached_jit
from controllers._kernel_math import maximum, minimum

jit = cached_jit((Path(__file__), Path(_kernel_math.__file__)))


@jit
def apply_and_count(u_cmd: np.ndarray, u_prev: np.ndarray, position_min: np.ndarray,
                    position_max: np.ndarray, rate_min_per_s: np.ndarray,
                    rate_max_per_s: np.ndarray, dt_s: float, tol: float, u_out: np.ndarray,
                    clips: np.ndarray, rate: np.ndarray, position: np.ndarray) -> bool:
    """Clip ``u_cmd`` into ``u_out`` (``ActuatorLimits.clip``) and add to the counts.

    Returns False, having done nothing, when ``u_cmd`` is not all finite (Tally.control's
    check before the clip). ``clips``: the clip changed the command by more than ``tol``;
    ``rate``: the move from ``u_prev`` exceeds one step's rate by more than ``tol``;
    ``position``: the applied input is outside its limits by more than ``tol`` (each +1 per
    input).
    """
    for i in range(u_cmd.size):
        if not math.isfinite(u_cmd[i]):
            return False
    for i in range(u_cmd.size):
        prev = u_prev[i]
        lo = maximum(position_min[i], prev + rate_min_per_s[i] * dt_s)
        hi = minimum(position_max[i], prev + rate_max_per_s[i] * dt_s)
        lo = minimum(lo, position_max[i])
        hi = maximum(hi, position_min[i])
        u = minimum(maximum(u_cmd[i], lo), hi)
        u_out[i] = u
        if abs(u - u_cmd[i]) > tol:
            clips[i] += 1
        move = u - prev
        if move > rate_max_per_s[i] * dt_s + tol or move < rate_min_per_s[i] * dt_s - tol:
            rate[i] += 1
        if u < position_min[i] - tol or u > position_max[i] + tol:
            position[i] += 1
    return True


@jit
def unconstrained_stats(u_unc: np.ndarray, own_prev: np.ndarray, low: np.ndarray,
                        high: np.ndarray, rate_limit: np.ndarray, dt_s: float,
                        unc_min: np.ndarray, unc_max: np.ndarray, outside: np.ndarray,
                        rate_max: np.ndarray, over_rate: np.ndarray) -> None:
    """Update the unconstrained optimum's running statistics (``Tally._diagnose``)."""
    for i in range(u_unc.size):
        u = u_unc[i]
        unc_min[i] = minimum(unc_min[i], u)
        unc_max[i] = maximum(unc_max[i], u)
        if u < low[i] or u > high[i]:
            outside[i] += 1
        r = abs(u - own_prev[i]) / dt_s
        rate_max[i] = maximum(rate_max[i], r)
        if r > rate_limit[i]:
            over_rate[i] += 1
