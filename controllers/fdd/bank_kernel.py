"""Compiled step of the observer bank and its LOE window estimate, on preallocated arrays.

One call runs what :meth:`controllers.fdd.ObserverBankEstimator.step` runs — the bank's fused
update (eq. 54–55), its read-out, the optional fractional U delay, the LOE ring buffer and, every
``update_every`` samples, the window's spectra (eq. 57) and its fit — in the same order of
operations, writing into the arrays it is given. Nothing is allocated but a few small temporaries
of the matrix products; no Python object is touched. :mod:`controllers.fdd.compiled` owns the
arrays and calls it; the numpy classes stay the definition (tests compare the two).

Integer state lives in ``state`` (int64): ``[first, has_prev, pos, count, evaluated]``; integer
settings in ``ints``: ``[m, n, p, ring, raw_length, lag, update_every, first_bin, fit_window,
readout_current, has_u_lag]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controllers import _kernel_math
from controllers._jit import cached_jit
from controllers._kernel_math import maximum as _maximum

jit = cached_jit((Path(__file__), Path(_kernel_math.__file__)))

# indices of ``state``
FIRST, HAS_PREV, POS, COUNT, EVALUATED = range(5)
# indices of ``ints``
M, N, P, RING, RAW, LAG, EVERY, FIRST_BIN, FIT, CURRENT, HAS_U_LAG = range(11)


@jit
def _bank_update(z: np.ndarray, fused: np.ndarray, y_prev: np.ndarray, u: np.ndarray,
                 ns: int, p: int) -> None:
    """z[:ns] = fused @ z with z = [vec(X̂), Û_f, y_prev, u] (ObserverBank.update)."""
    z[ns: ns + p] = y_prev
    z[ns + p:] = u
    z[:ns] = np.dot(fused, z)


@jit
def _current_u_f(z: np.ndarray, G: np.ndarray, D: np.ndarray, two_eps: np.ndarray,
                 y: np.ndarray, m: int, n: int, out: np.ndarray) -> None:
    """Û_f after eq. (55) has also used Y[k] (ObserverBank.current_u_f)."""
    dy = np.dot(D, y)
    mn = m * n
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += z[i * n + j] * G[i, j]
        out[i] = z[mn + i] - two_eps[i] * (s - dy[i])


@jit
def _delayed(history: np.ndarray, u: np.ndarray, whole: np.ndarray, frac: np.ndarray,
             out: np.ndarray) -> None:
    """U delayed by whole + frac samples (ObserverBankEstimator._delayed)."""
    for r in range(history.shape[0] - 1, 0, -1):
        history[r] = history[r - 1]
    history[0] = u
    for i in range(u.size):
        w = whole[i]
        out[i] = (1.0 - frac[i]) * history[w, i] + frac[i] * history[w + 1, i]


@jit
def _column_fit(u: np.ndarray, uf: np.ndarray, i: int) -> tuple[float, float, bool]:
    """Return (Σu², Σu·uf, ok) of column i as LOEEstimator._fit does (uf finite required)."""
    uu = 0.0
    uv = 0.0
    finite = True
    for r in range(u.shape[0]):
        uu += u[r, i] * u[r, i]
        uv += u[r, i] * uf[r, i]
        if not math.isfinite(uf[r, i]):
            finite = False
    ok = math.isfinite(uu) and uu > 0.0 and finite
    return uu, uv, ok


@jit
def _fit(window: np.ndarray, average: np.ndarray, m: int, loe: np.ndarray, held: np.ndarray,
         min_amplitude: np.ndarray, tol: float, gain: np.ndarray, residual: np.ndarray,
         noise: np.ndarray, ac_gain: np.ndarray, ac_noise: np.ndarray, rms_effective: np.ndarray,
         mean_effective: np.ndarray, reason: np.ndarray, confidence: np.ndarray) -> None:
    """LOEEstimator._fit and _fit_motion on the averaged window."""
    averaged = np.dot(average, window)
    rows = averaged.shape[0]
    u = averaged[:, :m]
    uf = averaged[:, m:]
    for i in range(m):
        uu, uv, ok = _column_fit(u, uf, i)
        safe = uu if ok else 1.0
        g = uv / safe if ok else 1.0
        if ok:
            ss = 0.0
            for r in range(rows):
                d = uf[r, i] - g * u[r, i]
                ss += d * d
            res = math.sqrt(ss) / math.sqrt(safe)
        else:
            res = math.inf
        gain[i] = g
        residual[i] = res
        rms_u = math.sqrt((uu if ok else 0.0) / rows)
        floor = min_amplitude[i] / rms_u if rms_u > 0.0 else math.inf
        nz = _maximum(res, floor)
        noise[i] = nz
        # the fit of the varying parts (means removed), _fit_motion
        u_mean = 0.0
        f_mean = 0.0
        for r in range(rows):
            u_mean += u[r, i]
            f_mean += uf[r, i]
        u_mean /= rows
        f_mean /= rows
        cuu = 0.0
        cuv = 0.0
        c_finite = True
        for r in range(rows):
            uc = u[r, i] - u_mean
            fc = uf[r, i] - f_mean
            cuu += uc * uc
            if not math.isfinite(fc):
                c_finite = False
        c_ok = math.isfinite(cuu) and cuu > 0.0 and c_finite
        c_safe = cuu if c_ok else 1.0
        if c_ok:
            for r in range(rows):
                cuv += (u[r, i] - u_mean) * (uf[r, i] - f_mean)
            cg = cuv / c_safe
            css = 0.0
            for r in range(rows):
                d = (uf[r, i] - f_mean) - cg * (u[r, i] - u_mean)
                css += d * d
            c_res = math.sqrt(css) / math.sqrt(c_safe)
            c_floor = min_amplitude[i] / math.sqrt(c_safe / rows)
            ac_gain[i] = cg
            ac_noise[i] = _maximum(c_res, c_floor)
        else:
            ac_gain[i] = 1.0
            ac_noise[i] = math.inf
        if ok:
            sq = 0.0
            sm = 0.0
            for r in range(rows):
                sq += uf[r, i] ** 2
                sm += uf[r, i]
            rms_effective[i] = math.sqrt(sq / rows)
            mean_effective[i] = sm / rows
        else:
            rms_effective[i] = 0.0
            mean_effective[i] = 0.0
        fitted = min(max(g - 1.0, -1.0), 0.0)
        code = 0
        if abs(loe[i] - fitted) > tol:
            code = 4
        if g < -2.0 * nz or g > 1.0 + tol:
            code = 3
        if not nz <= tol:
            code = 2
        if held[i]:
            code = 1
        reason[i] = code
        confidence[i] = min(max(1.0 - nz / tol, 0.0), 1.0) if code == 0 else 0.0


@jit
def _evaluate(window: np.ndarray, transform: np.ndarray, m: int, nb: int, first: int,
              scale_sq: np.ndarray, inv_gain_sq: np.ndarray, threshold_sq: np.ndarray,
              loe: np.ndarray, held: np.ndarray, dominant_bin: np.ndarray,
              amplitude: np.ndarray, filtered: np.ndarray) -> None:
    """LOEEstimator._evaluate without the fit: spectra, dominant bins, the ratio (eq. 57)."""
    out = np.dot(transform, window)
    filtered[:] = out[out.shape[0] - 1]
    for i in range(m):
        # argmax of |DFT|² over the bins from ``first`` (numpy's: the first NaN, else first max)
        best = first
        best_power = out[first, i] ** 2 + out[nb + first, i] ** 2
        if not math.isnan(best_power):
            for b in range(first + 1, nb):
                pw = out[b, i] ** 2 + out[nb + b, i] ** 2
                if math.isnan(pw):
                    best = b
                    break
                if pw > best_power:
                    best, best_power = b, pw
        b = best
        u_power = out[b, i] ** 2 + out[nb + b, i] ** 2
        f_power = out[b, m + i] ** 2 + out[nb + b, m + i] ** 2
        amp_sq = u_power * scale_sq[b]
        amplitude[i] = math.sqrt(amp_sq)
        dominant_bin[i] = b
        ratio = math.nan
        if amp_sq > threshold_sq[i] and u_power > 0.0:
            ratio = math.sqrt(f_power / u_power * inv_gain_sq[i, b])
        if math.isfinite(ratio):  # a NaN window (a diverged Û_f) holds, never reads −1
            loe[i] = min(0.0, max(-1.0, ratio - 1.0))
            held[i] = False
        else:
            held[i] = True


@jit
def estimator_step(y: np.ndarray, u_prev: np.ndarray, state: np.ndarray, ints: np.ndarray,
                   floats: np.ndarray,
                   z: np.ndarray, fused: np.ndarray, y_prev: np.ndarray, G: np.ndarray,
                   D: np.ndarray, two_eps: np.ndarray, x_select: np.ndarray,
                   input_offset: np.ndarray, lag_whole: np.ndarray, lag_frac: np.ndarray,
                   history: np.ndarray,
                   buf: np.ndarray, transform: np.ndarray, average: np.ndarray,
                   scale_sq: np.ndarray, inv_gain_sq: np.ndarray, threshold_sq: np.ndarray,
                   min_amplitude: np.ndarray, loe: np.ndarray, held: np.ndarray,
                   dominant_bin: np.ndarray, amplitude: np.ndarray, filtered: np.ndarray,
                   fit_out: np.ndarray, reason: np.ndarray,
                   x_hat: np.ndarray, u_f: np.ndarray, work: np.ndarray) -> None:
    """One ObserverBankEstimator step; x̂ and Û_f into ``x_hat``, ``u_f`` (see the module).

    ``floats`` holds ``[max_residual]``; ``fit_out`` the rows gain, residual, noise, ac_gain,
    ac_noise, rms_effective, mean_effective, confidence (8, m); ``work`` (2, m) scratch.
    ``state[EVALUATED]`` is set to 1 when the window was evaluated at this step.
    """
    m, n, p = ints[M], ints[N], ints[P]
    ns = m * n + m
    mn = m * n
    state[EVALUATED] = 0
    # the bank: a one-step predictor, advanced with the stored measurement and u_prev
    if state[HAS_PREV]:
        _bank_update(z, fused, y_prev, u_prev, ns, p)
    y_prev[:] = y
    state[HAS_PREV] = 1
    if ints[CURRENT]:
        _current_u_f(z, G, D, two_eps, y, m, n, u_f)
    else:
        u_f[:] = z[mn: ns]
    x_hat[:] = np.dot(x_select, z[:mn])
    if state[FIRST]:
        state[FIRST] = 0
        return
    # the LOE ring buffer: Û_f[k] to row pos, U[k] lag rows ahead
    u_ratio = work[0]
    if ints[HAS_U_LAG]:
        _delayed(history, u_prev, lag_whole, lag_frac, u_ratio)
    else:
        u_ratio[:] = u_prev
    ring, raw, lag = ints[RING], ints[RAW], ints[LAG]
    pos = state[POS]
    ahead = (pos + lag) % ring
    for i in range(m):
        ufi = u_f[i] + input_offset[i]
        ui = u_ratio[i] + input_offset[i]
        buf[pos, m + i] = ufi
        buf[pos + ring, m + i] = ufi
        buf[ahead, i] = ui
        buf[ahead + ring, i] = ui
    state[POS] = (pos + 1) % ring
    state[COUNT] += 1
    count = state[COUNT]
    if count < raw + lag:
        held[:] = True
    elif (count - raw - lag) % ints[EVERY] == 0:
        end = pos + ring + 1
        window = buf[end - raw: end]
        nb = (transform.shape[0] - 1) // 2
        _evaluate(window, transform, m, nb, ints[FIRST_BIN], scale_sq, inv_gain_sq,
                  threshold_sq, loe, held, dominant_bin, amplitude, filtered)
        if ints[FIT]:
            _fit(window, average, m, loe, held, min_amplitude, floats[0], fit_out[0],
                 fit_out[1], fit_out[2], fit_out[3], fit_out[4], fit_out[5], fit_out[6],
                 reason, fit_out[7])
        state[EVALUATED] = 1
