"""Loss-of-effectiveness estimate from the commanded and effective inputs (thesis §3.2.1, eq. 57).

Per actuator i and sample k, with U_i the commanded input and Û_f,i the observer bank's effective
input (both deviations from trim):

1. both pass a moving average over ``ma_length`` = M_v samples;
2. the last ``fft_length`` = M_v2 averaged samples form a window whose DFT (rfft bins, optionally
   after a Hann taper) is taken;
3. the bin b of U_i's largest magnitude is chosen (see *bins*), and
   ``f̂_i = |FFT(Û_f,i)[b]| / |FFT(U_i)[b]| − 1`` (ERRATA reading of eq. 57), clipped to
   [−1, 0];
4. while the window is not yet full, or U_i's component at bin b is smaller than
   ``min_amplitude`` (in input units: the amplitude of a sinusoid at that bin, or the mean for
   the DC bin), the ratio says nothing and the previous estimate is held; :attr:`held` marks
   those samples for the time history.

Confidence (excitation-aware estimation). Each evaluation also fits the averaged window by the
model the ratio assumes, Û_f,i = g_i U_i (one gain, sign kept, all samples, the window mean
included): the least-squares gain ĝ_i = ⟨U_i, Û_f,i⟩ / ⟨U_i, U_i⟩ and the relative residual
ρ_i = ‖Û_f,i − ĝ_i U_i‖ / ‖U_i‖, the part of the effective input that no loss of
effectiveness explains, relative to the input itself. ρ_i is the noise-to-signal ratio of the
estimate: a barely moving surface (small ‖U_i‖), another actuator's fault or a model mismatch
attributed to this one (Û_f,i moving without U_i) all make it large, and the error of f̂_i is of
its order. The noise of the estimate is taken as σ_i = max(ρ_i, ``min_amplitude`` / RMS(U_i)):
``min_amplitude`` is the smallest excitation the ratio trusts, i.e. the effective-input error the
window cannot resolve, so an input that moves little (a rudder at a few mrad, whose small
mismatch still fits a gain) gets a large σ_i however well it fits (:attr:`noise`).
:attr:`confidence` is ``1 − σ_i / max_residual`` clipped to [0, 1], and 0 with a
:attr:`reason` whenever f̂_i should be read as *unknown* (:data:`UNKNOWN_REASONS`): held (no
excitation), σ_i > ``max_residual`` (unexplained), ĝ_i < −2σ_i or > 1 + ``max_residual`` (no
loss of effectiveness gives a negative or a larger-than-commanded effective input: a jammed
surface's f̂ is unknown, whatever its magnitude ratio says), or |f̂_i − (ĝ_i − 1)| >
``max_residual`` (the FFT ratio and the fit disagree). f̂ itself is unchanged by all this (the
held value stays a number, never a NaN).

Bins (the DC decision). ``"nonzero"`` (default) takes the largest bin with nonzero frequency and
removes the window mean first. The inputs are deviations from trim: after a setpoint change their
window mean is the new steady input, which would dominate the spectrum, and Û_f's mean also
collects every constant model error (trim mismatch, a constant disturbance, the other actuators'
faults at steady state), so the DC ratio is biased exactly where the plant differs from the
model. Nonzero bins reject constant offsets; the price is that a constant input holds the
estimate. ``"any"`` includes the DC bin (the literal "dominant bin"), for inputs whose only
content is a well-modelled steady value.

Window. ``"rectangular"`` (default, the thesis's plain FFT) is exact when the excitation has a
whole number of periods in the window (frequencies j / (M_v2 dT)); ``"hann"`` reduces the leakage
between actuators and the sensitivity to the estimate's lag for other frequencies.

Lag. The effective-input estimate trails the command by a sample or two; ``lag_samples`` pairs
Û_f,i[k] with U_i[k − lag].

Cost. Moving average, mean removal, taper and DFT are linear, so they are folded offline into
one real matrix applied to the last M_v2 + M_v − 1 raw samples, kept in a ring buffer written
twice so that the window is always a contiguous view (the lag is applied by where U is written).
One small matrix product per evaluation, no running sums to drift and no sliding-DFT twiddle
error to resynchronise. Measured (m = 2, M_v = 8, M_v2 = 32, CPython + numpy) about 9 µs per
step, against about 24 µs for a running-sum moving average followed by ``numpy.fft.rfft`` of
the window each step. The evaluation can be thinned with ``update_every``. The buffers start at
zero; the estimate is held until they have filled.
"""

from __future__ import annotations

import math
from typing import Any, Literal, NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import FloatArray

BinChoice = Literal["nonzero", "any"]
"""Which FFT bins may be the dominant bin: nonzero frequencies only, or including DC."""

WindowKind = Literal["rectangular", "hann"]
"""Taper applied to the FFT window."""


#: Why an estimate is unknown (:attr:`LOEEstimator.reason`): 0 known, then these codes.
UNKNOWN_REASONS: dict[int, str] = {
    1: "no_excitation",  # held: window not full, or U_i's dominant bin below min_amplitude
    2: "unexplained",  # σ_i > max_residual: Û_f,i is not a scaled copy of U_i (or U_i tiny)
    3: "out_of_range",  # ĝ_i < −2σ_i or > 1 + max_residual: no LOE explains it
    4: "disagree",  # |f̂_i − (ĝ_i − 1)| > max_residual: FFT ratio and window fit differ
    5: "too_noisy",  # set by the fault decider: healthy scatter of ĝ ≥ min_loss / 2 (calibrate_s)
    6: "not_watched",  # set by the fault decider: the input is not in its ``watch`` list
    7: "off_model",  # set by the fault decider: the aircraft is outside ``valid_within``
}


class LOEEstimate(NamedTuple):
    """LOE estimates at one sample.

    Attributes
    ----------
    loe
        f̂ (m,), each in [−1, 0] (0 healthy, −1 no effect).
    held
        (m,) bool: True where the estimate is the held previous value.
    confidence
        (m,) in [0, 1], 0 where the estimate is unknown (:attr:`LOEEstimator.confidence`);
        None from code that does not state one.
    """

    loe: FloatArray
    held: npt.NDArray[np.bool_]
    confidence: FloatArray | None = None


class LOEEstimator:
    """Moving-window FFT ratio estimate of actuator loss of effectiveness (eq. 57).

    Parameters
    ----------
    n_inputs
        Number of actuators m.
    ma_length
        Moving-average length M_v in samples (≥ 1; 1 disables the average).
    fft_length
        FFT window length M_v2 in samples (≥ 4).
    min_amplitude
        Amplitude of the averaged U_i at the dominant bin at or below which the estimate is
        held, in input units (scalar or (m,)), ≥ 0. The default 1e-6 only rejects
        rounding-level windows; set it to the smallest excitation the ratio should trust.
    bins
        ``"nonzero"`` or ``"any"`` (see the module docstring).
    window
        ``"rectangular"`` or ``"hann"``.
    lag_samples
        Delay in samples applied to U before pairing it with Û_f (≥ 0).
    update_every
        Recompute the spectra every this many samples (≥ 1); the estimate is held in between
        (not marked as held).
    initial_loe
        Estimate reported until the first valid ratio (scalar or (m,)), in [−1, 0].
    bin_gain
        Optional known gain (m, fft_length // 2 + 1) > 0 from U_f,i to Û_f,i at each bin (e.g.
        :meth:`controllers.fdd.observer_bank.ObserverBank.bin_gains`); the magnitude ratio is
        divided by it. ``None`` (default) is the thesis's plain ratio.
    max_residual
        Largest relative residual ρ_i of the window fit (and tolerance on ĝ_i and on the
        agreement of f̂_i with ĝ_i − 1) at which f̂_i is still trusted (> 0, LOE units; see the
        module docstring). It changes only :attr:`confidence` and :attr:`reason`, never f̂.
    fit_window
        Fit every window (the confidence, and the fault decisions' inputs); False (default)
        skips the fit, which costs a few numpy calls per evaluation, and leaves
        :attr:`confidence` 0 and :attr:`reason` 1 (not evaluated).

    Attributes
    ----------
    dominant_bin
        Dominant bin index of each U_i (m,) at the last evaluation.
    amplitude
        Amplitude of each averaged U_i at its dominant bin (m,) at the last evaluation.
    filtered
        Moving averages (2m,) at the last evaluation: the lagged U_i in the first m entries,
        Û_f,i in the last m (the "moving-average-filtered inputs" of the thesis's Fig. 5.20).
    gain, residual
        Window fit ĝ_i and relative residual ρ_i (m,) at the last evaluation (1 and inf before).
    noise
        σ_i = max(ρ_i, min_amplitude / RMS(U_i)) (m,), the estimate's noise in LOE units.
    ac_gain, ac_noise
        The same fit of the window's varying parts (both means removed): the gain of the
        motion and its noise max(ρ_ac, min_amplitude / std(U_i)) (m,); 1 and inf before. A
        surface that holds still while its command moves has an ac_gain near 0 with a small
        noise (the fault decisions' motion test, ``controllers.fdd.decision``).
    rms_effective
        RMS of the averaged Û_f,i over the window (m,), input units (0 before the first fit).
    mean_effective
        Mean of the averaged Û_f,i over the window (m,), input units.
    confidence
        (m,) in [0, 1]: 0 where f̂_i is unknown (see :attr:`reason`).
    reason
        (m,) int: 0 where f̂_i is known, else a key of :data:`UNKNOWN_REASONS`.
    """

    def __init__(
        self,
        n_inputs: int,
        *,
        ma_length: int,
        fft_length: int,
        min_amplitude: float | npt.ArrayLike = 1e-6,
        bins: BinChoice = "nonzero",
        window: WindowKind = "rectangular",
        lag_samples: int = 0,
        update_every: int = 1,
        initial_loe: float | npt.ArrayLike = 0.0,
        bin_gain: npt.ArrayLike | None = None,
        max_residual: float = 0.2,
        fit_window: bool = False,
    ) -> None:
        m = int(n_inputs)
        if m < 1:
            raise ValueError(f"n_inputs must be ≥ 1, got {n_inputs}")
        for label, value, low in (("ma_length", ma_length, 1), ("fft_length", fft_length, 4),
                                  ("lag_samples", lag_samples, 0),
                                  ("update_every", update_every, 1)):
            if int(value) != value or value < low:
                raise ValueError(f"{label} must be an integer ≥ {low}, got {value}")
        if bins not in ("nonzero", "any"):
            raise ValueError(f"bins must be 'nonzero' or 'any', got {bins!r}")
        if window not in ("rectangular", "hann"):
            raise ValueError(f"window must be 'rectangular' or 'hann', got {window!r}")
        amp = np.broadcast_to(np.asarray(min_amplitude, dtype=float), (m,)).copy()
        if np.any(amp < 0.0) or not np.all(np.isfinite(amp)):
            raise ValueError(f"min_amplitude must be finite and ≥ 0, got {amp.tolist()}")
        init = np.broadcast_to(np.asarray(initial_loe, dtype=float), (m,)).copy()
        if np.any((init < -1.0) | (init > 0.0)):
            raise ValueError(f"initial_loe must lie in [-1, 0], got {init.tolist()}")
        if not (math.isfinite(max_residual) and max_residual > 0.0):
            raise ValueError(f"max_residual must be finite and > 0, got {max_residual}")
        self.max_residual = float(max_residual)
        self.fit_window = bool(fit_window)
        self.m = m
        self.ma_length, self.fft_length = int(ma_length), int(fft_length)
        self.lag_samples, self.update_every = int(lag_samples), int(update_every)
        self.bins: BinChoice = bins
        self.window: WindowKind = window
        self.min_amplitude = amp
        self._initial = init
        M, Mv, lag = self.fft_length, self.ma_length, self.lag_samples
        taper = np.ones(M) if window == "rectangular" else np.hanning(M + 2)[1:-1]
        # Amplitude of a sinusoid (or the mean, for DC and Nyquist) from a bin magnitude.
        scale = np.full(M // 2 + 1, 2.0 / taper.sum())
        scale[0] = 1.0 / taper.sum()
        if M % 2 == 0:
            scale[-1] = 1.0 / taper.sum()
        self._bin_scale = scale
        self._first_bin = 1 if bins == "nonzero" else 0
        # Raw samples in the window: M averages of Mv samples each.
        self._raw_length = M + Mv - 1
        # Ring length: the lag is applied by writing U[k] lag rows ahead of Û_f[k].
        self._ring = self._raw_length + lag
        self._transform = self._build_transform(taper, remove_mean=bins == "nonzero")
        self._n_bins = M // 2 + 1
        self._threshold_sq = (amp * amp).tolist()
        if bin_gain is None:
            gain = np.ones((m, self._n_bins))
        else:
            gain = np.array(bin_gain, dtype=float)
            if gain.shape != (m, self._n_bins) or not np.all(gain > 0.0):
                raise ValueError(f"bin_gain must be positive and {(m, self._n_bins)}, "
                                 f"got shape {gain.shape}")
        self.bin_gain = gain
        self._inv_gain_sq = (1.0 / gain**2).tolist()
        self._scale_sq = (scale * scale).tolist()
        self.reset()

    def _build_transform(self, taper: FloatArray, *, remove_mean: bool) -> FloatArray:
        """Return the real matrix taking the raw window to spectra and moving averages.

        Moving average, mean removal, taper and DFT are linear, so they fold into one matrix
        applied to the last ``M_v2 + M_v − 1`` raw samples (rows oldest to newest). Its rows are
        ``[Re F; Im F; a]``: F the (bins × raw) spectrum of the averaged window and ``a`` the
        newest moving average.
        """
        M, Mv, raw = self.fft_length, self.ma_length, self._raw_length
        average = np.zeros((M, raw))  # averaged sample j from the raw samples
        for j in range(M):
            average[j, j: j + Mv] = 1.0 / Mv
        centre = np.eye(M) - (1.0 / M if remove_mean else 0.0)
        bins = np.arange(M // 2 + 1)
        dft = np.exp(-2j * np.pi * np.outer(bins, np.arange(M)) / M) * taper
        spectrum = dft @ centre @ average
        self._average = average
        return np.vstack([spectrum.real, spectrum.imag, average[-1:]])

    def reset(self) -> None:
        """Clear the buffers (to zeros) and return to ``initial_loe`` (held)."""
        ring = self._ring
        # Each sample is written twice, at q and q + ring, so the window ending at row q + ring
        # is always a contiguous view.
        self._buf = np.zeros((2 * ring, 2 * self.m))
        self._pos = 0
        self._count = 0
        self._loe = self._initial.copy()
        self._held = np.ones(self.m, dtype=bool)
        self.dominant_bin = np.zeros(self.m, dtype=int)
        self.amplitude = np.zeros(self.m)
        self.filtered = np.zeros(2 * self.m)
        self.gain = np.ones(self.m)
        self.residual = np.full(self.m, np.inf)
        self.noise = np.full(self.m, np.inf)
        self.ac_gain: FloatArray = np.ones(self.m)
        self.ac_noise: FloatArray = np.full(self.m, np.inf)
        self.rms_effective = np.zeros(self.m)
        self.mean_effective = np.zeros(self.m)
        self.confidence = np.zeros(self.m)
        self.reason = np.ones(self.m, dtype=int)

    @property
    def loe(self) -> FloatArray:
        """Latest estimates f̂ (m,) in [−1, 0]."""
        return self._loe.copy()

    @property
    def held(self) -> npt.NDArray[np.bool_]:
        """Whether each latest estimate is held (m,)."""
        return self._held.copy()

    def update(self, u: npt.ArrayLike, u_f_hat: npt.ArrayLike) -> LOEEstimate:
        """Add one sample of the commanded and effective inputs and return the estimates.

        Parameters
        ----------
        u
            Commanded (applied) input U[k] (m,), deviation from trim.
        u_f_hat
            Effective-input estimate Û_f[k] (m,) from the observer bank, same units.

        Returns
        -------
        LOEEstimate
            f̂ in [−1, 0] and the held flags.
        """
        m, ring, pos, buf = self.m, self._ring, self._pos, self._buf
        # Û_f[k] goes to row pos; U[k] to row pos + lag, where the window reads it lag samples
        # later (that row is outside the current window because the ring is raw + lag long).
        ahead = (pos + self.lag_samples) % ring
        buf[pos, m:] = u_f_hat
        buf[pos + ring, m:] = u_f_hat
        buf[ahead, :m] = u
        buf[ahead + ring, :m] = u
        self._pos = (pos + 1) % ring
        self._count += 1
        if self._count < self._raw_length + self.lag_samples:
            self._held[:] = True
        elif (self._count - self._raw_length - self.lag_samples) % self.update_every == 0:
            end = pos + ring + 1
            self._evaluate(buf[end - self._raw_length: end])
        return LOEEstimate(self._loe.copy(), self._held.copy(), self.confidence.copy())

    def _evaluate(self, window: FloatArray) -> None:
        """Recompute the spectra of the window and the ratio at each U_i's dominant bin."""
        m, nb, first = self.m, self._n_bins, self._first_bin
        out = self._transform @ window
        self.filtered = out[-1].copy()
        out *= out
        power = out[:nb] + out[nb: 2 * nb]  # (bins, 2m): |DFT|² per signal
        bins = (power[first:, :m].argmax(axis=0) + first).tolist()
        loe, held = self._loe, self._held
        amplitude = []
        for i in range(m):
            b = bins[i]
            u_power, f_power = power.item(b, i), power.item(b, m + i)
            amp_sq = u_power * self._scale_sq[b]
            amplitude.append(math.sqrt(amp_sq))  # sqrt, not ** 0.5: correctly rounded
            ratio = (math.sqrt(f_power / u_power * self._inv_gain_sq[i][b])
                     if amp_sq > self._threshold_sq[i] and u_power > 0.0 else math.nan)
            if math.isfinite(ratio):  # a NaN window (a diverged Û_f) holds, never reads −1
                loe[i] = min(0.0, max(-1.0, ratio - 1.0))
                held[i] = False
            else:
                held[i] = True
        self.dominant_bin = np.array(bins)
        self.amplitude = np.array(amplitude)
        if self.fit_window:
            self._fit(window)

    def _fit_motion(self, u: FloatArray, uf: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Return the gain and noise of the fit Û_f,i − mean = g (U_i − mean) over the window."""
        uc, fc = u - u.mean(axis=0), uf - uf.mean(axis=0)
        uu = np.einsum("ij,ij->j", uc, uc)
        ok = np.isfinite(uu) & (uu > 0.0) & np.all(np.isfinite(fc), axis=0)
        safe = np.where(ok, uu, 1.0)
        gain = np.where(ok, np.einsum("ij,ij->j", uc, np.where(ok, fc, 0.0)) / safe, 1.0)
        res = np.linalg.norm(np.where(ok, fc - gain * uc, 0.0), axis=0) / np.sqrt(safe)
        floor = self.min_amplitude / np.sqrt(safe / u.shape[0])
        return gain, np.where(ok, np.maximum(res, floor), np.inf)

    def _fit(self, window: FloatArray) -> None:
        """Fit Û_f,i = g_i U_i over the averaged window; set the confidence and its reason."""
        m, tol = self.m, self.max_residual
        averaged = self._average @ window  # (M, 2m): averaged U (first m), Û_f (last m)
        u, uf = averaged[:, :m], averaged[:, m:]
        uu = np.einsum("ij,ij->j", u, u)
        ok = np.isfinite(uu) & (uu > 0.0) & np.all(np.isfinite(uf), axis=0)
        safe = np.where(ok, uu, 1.0)
        gain = np.where(ok, np.einsum("ij,ij->j", u, uf) / safe, 1.0)
        res = np.where(ok, np.linalg.norm(np.where(ok, uf - gain * u, 0.0), axis=0)
                       / np.sqrt(safe), np.inf)
        self.gain, self.residual = gain, res
        rms_u = np.sqrt(np.where(ok, uu, 0.0) / u.shape[0])
        floor = np.where(rms_u > 0.0, self.min_amplitude / np.where(rms_u > 0.0, rms_u, 1.0),
                         np.inf)
        noise = np.maximum(res, floor)
        self.noise = noise
        self.ac_gain, self.ac_noise = self._fit_motion(u, uf)
        self.rms_effective = np.where(ok, np.sqrt(np.mean(np.where(ok, uf, 0.0) ** 2, axis=0)),
                                      0.0)
        self.mean_effective = np.where(ok, np.mean(np.where(ok, uf, 0.0), axis=0), 0.0)
        reason = np.zeros(m, dtype=int)
        fitted = np.clip(gain - 1.0, -1.0, 0.0)
        reason[np.abs(self._loe - fitted) > tol] = 4
        reason[(gain < -2.0 * noise) | (gain > 1.0 + tol)] = 3
        reason[~(noise <= tol)] = 2
        reason[self._held] = 1
        self.reason = reason
        self.confidence = np.where(reason == 0, np.clip(1.0 - noise / tol, 0.0, 1.0), 0.0)


def loe_from_signals(u: npt.ArrayLike, u_f_hat: npt.ArrayLike, **settings: Any) -> LOEEstimate:
    """Run an :class:`LOEEstimator` over whole time histories (offline use, plots, tests).

    Parameters
    ----------
    u, u_f_hat
        Commanded and effective inputs, (N, m) arrays (one row per sample).
    **settings
        Keyword arguments of :class:`LOEEstimator` (``ma_length`` and ``fft_length`` required).

    Returns
    -------
    LOEEstimate
        ``loe`` (N, m) and ``held`` (N, m).
    """
    u_ = np.atleast_2d(np.asarray(u, dtype=float))
    uf = np.atleast_2d(np.asarray(u_f_hat, dtype=float))
    if u_.shape != uf.shape:
        raise ValueError(f"u is {u_.shape} but u_f_hat is {uf.shape}")
    est = LOEEstimator(u_.shape[1], **settings)
    out = [est.update(a, b) for a, b in zip(u_, uf, strict=True)]
    return LOEEstimate(np.array([o.loe for o in out]), np.array([o.held for o in out]))
