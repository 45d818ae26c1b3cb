"""Compiled sample of the fault decider, on its own arrays.

One call runs what :meth:`controllers.fdd.decision.FaultDecider.update` runs after its actuator
monitor — the monitor's declarations taken over, the calibration, the three CUSUMs, the change
point and the anchor, the declarations and their type (``_classify``), the fault's f̂ average —
per actuator, in the reference's order of operations (NaN propagating as numpy's maximum does),
updating the decider's arrays in place. :class:`controllers.fdd.compiled.CompiledFaultDecider`
calls it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers import _kernel_math
from controllers._jit import cached_jit
from controllers._kernel_math import maximum

jit = cached_jit((Path(__file__), Path(_kernel_math.__file__)))

# ``ints`` slots: the update counter k, then the settings
K, EVERY, EXCLUSIVE, HAS_MONITOR, MIN_CAL = 0, 1, 2, 3, 4
# ``floats`` slots: the settings
START, CALIBRATE, MEMORY, WINDOW, MIN_LOSS, FLOOR, MAX_RESIDUAL, THRESHOLD = range(8)
# ``codes``: the DECISION_CODES used here
LOE, FLOATING, STUCK, HARD_OVER = 0, 1, 2, 3


@jit
def decider_update(t_s: float, valid: bool, gain: np.ndarray, residual: np.ndarray,
                   held: np.ndarray, mean_eff: np.ndarray, rms_eff: np.ndarray,
                   ac_gain: np.ndarray, ac_residual: np.ndarray, loe: np.ndarray,
                   has_loe: bool, frozen: np.ndarray, has_frozen: bool,
                   monitor_code: np.ndarray, ints: np.ndarray, floats: np.ndarray,
                   codes: np.ndarray, tol: np.ndarray, watched: np.ndarray, S: np.ndarray,
                   code: np.ndarray, anchor: np.ndarray, known_at: np.ndarray,
                   declared_at_s: np.ndarray, cal_sum: np.ndarray, cal_n: np.ndarray,
                   measured_noise: np.ndarray, unreliable: np.ndarray, loe_sum: np.ndarray,
                   loe_n: np.ndarray, loe_last: np.ndarray, change_at: np.ndarray,
                   s_max: np.ndarray) -> None:
    """One decision sample (see the module); ``s_max`` receives max over the CUSUMs of S."""
    m = gain.size
    k = ints[K]
    ints[K] = k + 1
    if has_frozen:  # the monitor's frozen surfaces take its type (first time kept)
        for i in range(m):
            if frozen[i] != 0:
                if math.isnan(declared_at_s[i]):
                    declared_at_s[i] = t_s
                code[i] = frozen[i]
    start = floats[START]
    if k % ints[EVERY] != 0 or t_s < start - 1e-9 or not valid:
        _max_over_tests(S, s_max)
        return
    if t_s < start + floats[CALIBRATE] - 1e-9:
        for i in range(m):
            if _usable(held[i], residual[i], gain[i], floats[MAX_RESIDUAL]):
                loss = 1.0 - gain[i]
                cal_sum[i] += loss * loss
                cal_n[i] += 1.0
            else:
                cal_sum[i] += 0.0
        _max_over_tests(S, s_max)
        return
    if floats[CALIBRATE] > 0.0 and not _any_nonzero(measured_noise):
        _end_calibration(cal_sum, cal_n, ints[MIN_CAL], floats[MIN_LOSS], floats[FLOOR],
                         unreliable, measured_noise)
    exclusive = ints[EXCLUSIVE] != 0 and _any_nonzero(code)
    delta, floor, max_res = floats[MIN_LOSS], floats[FLOOR], floats[MAX_RESIDUAL]
    threshold = floats[THRESHOLD]
    for i in range(m):
        g, ag = gain[i], ac_gain[i]
        usable = _usable(held[i], residual[i], g, max_res)
        sigma = maximum(maximum(floor, residual[i]), measured_noise[i])
        sigma_ac = maximum(maximum(floor, ac_residual[i]), measured_noise[i])
        recent = t_s - known_at[i] <= floats[MEMORY] + 1e-9
        moving = ((not held[i]) and ac_residual[i] <= max_res and math.isfinite(ag)
                  and not usable and recent)
        watching = code[i] == 0 and not unreliable[i] and watched[i] and not exclusive
        S[0, i] = _cusum(S[0, i], watching and usable, 1.0 - g, sigma, delta)
        S[1, i] = _cusum(S[1, i], watching and moving, 1.0 - ag, sigma_ac, delta)
        S[2, i] = _cusum(S[2, i], watching and usable, g - 1.0, sigma, 2.0 * delta)
        top = maximum(maximum(S[0, i], S[1, i]), S[2, i])
        s_max[i] = top
        if watching and (usable or moving) and top == 0.0:
            anchor[i] = mean_eff[i]
            change_at[i] = t_s
        if watching and usable and S[0, i] == 0.0:
            known_at[i] = t_s
        fresh = code[i] == 0 and top >= threshold
        pick = (usable or moving) and (fresh or code[i] != 0)
        if ints[HAS_MONITOR] and monitor_code[i] != 0:
            pick = False
        if pick:
            if fresh:
                declared_at_s[i] = t_s
            code[i] = _classify(g if usable else math.nan, sigma,
                                ag if moving else math.nan, sigma_ac, mean_eff[i], rms_eff[i],
                                anchor[i], tol[i], delta, ints[HAS_MONITOR] != 0, codes)
        if has_loe:
            declared = code[i] != 0
            clean = declared and t_s >= change_at[i] + floats[WINDOW] - 1e-9
            loe_sum[i] += loe[i] if clean else 0.0
            if clean:
                loe_n[i] += 1.0
            if declared:
                loe_last[i] = loe[i]


@jit
def _usable(held: bool, residual: float, gain: float, max_residual: float) -> bool:
    return (not held) and residual <= max_residual and math.isfinite(gain)


@jit
def _cusum(S: float, take: bool, loss: float, sigma: float, shift: float) -> float:
    """One CUSUM sample: S unchanged unless ``take`` (the reference's llr, same operations)."""
    llr = shift / (sigma * sigma) * ((loss if take else 0.0) - shift / 2.0)
    return maximum(0.0, S + llr) if take else S


@jit
def _classify(g: float, sigma: float, ac_g: float, sigma_ac: float, mean_eff: float,
              rms_eff: float, anchor: float, tol: float, min_loss: float, monitored: bool,
              codes: np.ndarray) -> int:
    """FaultDecider._classify for one actuator (``g`` / ``ac_g`` NaN where not usable)."""
    no_motion = ac_g <= 2.0 * sigma_ac
    excess = g > 1.0 + 2.0 * maximum(sigma, min_loss)
    frozen = g < -2.0 * sigma or excess or (no_motion and not abs(g) <= 2.0 * sigma)
    if frozen:
        out = codes[HARD_OVER] if abs(mean_eff - anchor) > tol else codes[STUCK]
        if monitored:  # frozen surfaces are the monitor's to declare
            out = codes[LOE]
    else:
        out = codes[LOE]
    if rms_eff <= tol and (abs(g) <= 2.0 * sigma or no_motion):
        out = codes[FLOATING]
    return out


@jit
def _end_calibration(cal_sum: np.ndarray, cal_n: np.ndarray, min_samples: int,
                     min_loss: float, floor: float, unreliable: np.ndarray,
                     measured_noise: np.ndarray) -> None:
    """FaultDecider._end_calibration, in place."""
    for i in range(cal_sum.size):
        n = cal_n[i]
        rms = math.sqrt(cal_sum[i] / maximum(n, 1.0))
        unreliable[i] = n < min_samples or rms >= 0.5 * min_loss
        measured_noise[i] = math.inf if unreliable[i] else maximum(rms, floor)


@jit
def _max_over_tests(S: np.ndarray, s_max: np.ndarray) -> None:
    for i in range(S.shape[1]):
        s_max[i] = maximum(maximum(S[0, i], S[1, i]), S[2, i])


@jit
def _any_nonzero(a: np.ndarray) -> bool:
    """np.any(a) (NaN counts as non-zero), for float and integer arrays."""
    for v in a:
        if v != 0:
            return True
    return False
