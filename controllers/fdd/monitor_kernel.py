"""Compiled sample of the actuator monitor, on its own arrays.

One call runs what :meth:`controllers.fdd.actuator_monitor.ActuatorMonitor.update` runs — the
two one-sided CUSUMs on r = p_meas − u, the "following" test, the anchor and running mean, the
declarations and their type — in the same order of operations, updating the monitor's arrays in
place. :class:`controllers.fdd.compiled.CompiledActuatorMonitor` calls it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers import _kernel_math
from controllers._jit import cached_jit
from controllers._kernel_math import maximum

jit = cached_jit((Path(__file__), Path(_kernel_math.__file__)))


@jit
def monitor_update(t_s: float, p: np.ndarray, u: np.ndarray, watched: np.ndarray,
                   shift: np.ndarray, sigma: np.ndarray, moved: np.ndarray, threshold: float,
                   alpha: float, stuck: int, hard_over: int, S: np.ndarray, anchor: np.ndarray,
                   mean: np.ndarray, code: np.ndarray, declared_at_s: np.ndarray,
                   last_p: np.ndarray, last_u: np.ndarray, has_last: np.ndarray,
                   following: np.ndarray) -> None:
    """One monitor sample (see the module); ``has_last[0]`` 1 once a sample was taken."""
    m = p.size
    step_tol = 3.0 * math.sqrt(2.0)
    for i in range(m):
        r = p[i] - u[i]
        d, sg = shift[i], sigma[i]
        S[0, i] = maximum(0.0, S[0, i] + d / sg**2 * (r - d / 2.0))
        S[1, i] = maximum(0.0, S[1, i] + d / sg**2 * (-r - d / 2.0))
        follows = abs(r) <= 3.0 * sg
        if has_last[0] == 1:
            follows = follows and abs((p[i] - last_p[i]) - (u[i] - last_u[i])) <= step_tol * sg
        confirmed = follows and following[i]
        following[i] = follows
        if (confirmed and code[i] == 0) or math.isnan(anchor[i]):
            anchor[i] = p[i]
            mean[i] = p[i]
        else:
            mean[i] = mean[i] + alpha * (p[i] - mean[i])
        fresh = code[i] == 0 and maximum(S[0, i], S[1, i]) >= threshold and watched[i]
        if fresh:
            declared_at_s[i] = t_s
        if fresh or code[i] != 0:
            code[i] = hard_over if abs(mean[i] - anchor[i]) > moved[i] else stuck
        else:
            code[i] = 0
    last_p[:] = p
    last_u[:] = u
    has_last[0] = 1
