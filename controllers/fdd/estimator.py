"""One calling convention for every state-and-fault estimator the runner can plug in.

Each controller step the runner calls ``estimator.step(y, u_prev)`` with the measurement y[k]
taken at this sample and the input u[k−1] applied since the previous one (deviations from trim),
and gets a :class:`FaultEstimate`: the state estimate for the controller, the LOE estimates in
[−1, 0], the held flags and the effective-input estimates. The first call after construction or
``reset()`` ignores ``u_prev``.

:class:`ObserverBankEstimator` composes the thesis's observer bank (eq. 54–55) with the FFT LOE
estimate (eq. 57); :class:`controllers.fdd.tskf.TwoStageKalmanFilter` is the baseline with the
same interface.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import FloatArray
from controllers.fdd.loe import BinChoice, LOEEstimator
from controllers.fdd.observer_bank import ObserverBank


class FaultEstimate(NamedTuple):
    """Joint state and actuator-fault estimate at one sample.

    Attributes
    ----------
    x_hat
        State estimate for the controller (n,), deviations from trim.
    loe
        LOE estimates f̂ (m,) in [−1, 0] (B_f = B (I + diag f)).
    held
        (m,) bool: True where ``loe`` is a held value (too little excitation to tell).
    u_f_hat
        Estimated effective inputs (m,), deviations from trim in input units.
    confidence
        (m,) in [0, 1]: how far ``loe`` can be trusted, 0 where it is unknown (the observer
        bank's window fit, :mod:`controllers.fdd.loe`); None from an estimator that does not
        state one (the TSKF).
    """

    x_hat: FloatArray
    loe: FloatArray
    held: npt.NDArray[np.bool_]
    u_f_hat: FloatArray
    confidence: FloatArray | None = None


class FaultEstimator(Protocol):
    """What the runner needs of a state-and-fault estimator."""

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> FaultEstimate:
        """Take y[k] and u[k−1]; return the estimate for the controller at sample k."""
        ...

    def reset(self) -> None:
        """Return to the initial estimates."""
        ...


class ObserverBankEstimator:
    """Observer bank (eq. 54–55) followed by the moving-window FFT LOE estimate (eq. 57).

    Each step, the bank advances with the previous measurement and ``u_prev`` (it is a one-step
    predictor), and the LOE estimator receives the pair (``u_prev``, Û_f after that update).

    Parameters
    ----------
    bank
        The observer bank.
    loe
        The LOE estimator, built for ``bank.m`` inputs.
    input_offset
        Operating point u₀ (m,) added to both U and Û_f before the FFT ratio, in input units
        (default 0: the ratio of deviations). On a plant whose LOE scales the *absolute*
        deflection (JSBSim: u_eff = (1 + f)(u₀ + U)), the bank's Û_f absorbs the trim part
        f·u₀, and the ratio of absolute deflections (u₀ + Û_f)/(u₀ + U) is 1 + f again; the
        trim part then sits in the DC bin (use ``bins="any"``).
    u_lag_samples
        Optional per-input delay (m,) of U before it is paired with Û_f, in samples, ≥ 0 and
        possibly fractional (linear interpolation between whole-sample delays). The bank's
        effective-input estimate lags the input by its adaptive loop's group delay τ_g,i (a
        different one per actuator); delaying U by about τ_g,i − 1 aligns the two in the window,
        which matters when U swings through zero inside one window (the DC ratio is then
        ill-conditioned: each sample of misalignment costs ~15 % of the ratio on the generic
        model). None: no extra delay (the LOE estimator's own integer ``lag_samples`` applies).
    """

    def __init__(self, bank: ObserverBank, loe: LOEEstimator,
                 input_offset: npt.ArrayLike | None = None,
                 u_lag_samples: npt.ArrayLike | None = None) -> None:
        if loe.m != bank.m:
            raise ValueError(f"the LOE estimator has {loe.m} inputs, the bank {bank.m}")
        self.bank = bank
        self.loe = loe
        offset = np.zeros(bank.m) if input_offset is None else np.asarray(input_offset, float)
        if offset.shape != (bank.m,) or not np.all(np.isfinite(offset)):
            raise ValueError(f"input_offset must be {bank.m} finite values, got {offset!r}")
        self.input_offset = offset
        self._lag: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        if u_lag_samples is not None:
            lag = np.broadcast_to(np.asarray(u_lag_samples, dtype=float), (bank.m,))
            if not np.all(np.isfinite(lag)) or np.any(lag < 0.0) or np.any(lag > 1000.0):
                raise ValueError(f"u_lag_samples must be finite and in [0, 1000], got {lag!r}")
            whole = np.floor(lag).astype(int)
            self._lag = (whole, lag - whole, np.arange(bank.m))
            self._history = np.zeros((int(whole.max()) + 2, bank.m))
        self._first = True

    def _delayed(self, u: np.ndarray) -> np.ndarray:
        """Return U delayed by ``u_lag_samples`` (zeros before the first input)."""
        assert self._lag is not None
        whole, frac, cols = self._lag
        h = self._history
        h[1:] = h[:-1]
        h[0] = u
        return (1.0 - frac) * h[whole, cols] + frac * h[whole + 1, cols]

    @classmethod
    def design(
        cls,
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        C: npt.ArrayLike,
        epsilon: npt.ArrayLike,
        *,
        ma_length: int,
        fft_length: int,
        min_amplitude: float | npt.ArrayLike = 1e-6,
        gain_correction: bool = False,
        lag_samples: int = 0,
        bins: BinChoice = "nonzero",
        input_offset: npt.ArrayLike | None = None,
        update_every: int = 1,
        u_lag_samples: npt.ArrayLike | None = None,
        **bank_settings: Any,
    ) -> ObserverBankEstimator:
        """Build the bank and its LOE estimator from one set of settings.

        Parameters
        ----------
        A, B, C, epsilon
            Discrete model at dT and adaptation gains, as :class:`ObserverBank`.
        ma_length, fft_length, min_amplitude, lag_samples
            M_v, M_v2, the excitation threshold (input units) and the U lag, as
            :class:`LOEEstimator`.
        gain_correction
            Divide the FFT ratio by the adaptive loop's gain at each bin
            (:meth:`ObserverBank.bin_gains`); False is the thesis's plain ratio.
        bins
            ``"nonzero"`` or ``"any"`` (whether the DC bin may be the dominant one), as
            :class:`LOEEstimator`.
        input_offset
            Operating point added to U and Û_f before the ratio (see the class).
        update_every
            Recompute the FFT ratio every this many samples, as :class:`LOEEstimator`.
        u_lag_samples
            Per-input (fractional) delay of U before the ratio (see the class).
        **bank_settings
            Further keyword arguments of :class:`ObserverBank` (``L``, ``D``, ``Q_w``, ``R_v``,
            ``update_order``, ``others``, ``feedback``, ``x0``, ``u_f0``).
        """
        bank = ObserverBank(A, B, C, epsilon, **bank_settings)
        loe = LOEEstimator(bank.m, ma_length=ma_length, fft_length=fft_length,
                           min_amplitude=min_amplitude, lag_samples=lag_samples,
                           bins=bins, update_every=update_every,
                           bin_gain=bank.bin_gains(fft_length) if gain_correction else None)
        return cls(bank, loe, input_offset, u_lag_samples)

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> FaultEstimate:
        """Run one controller step (see :class:`FaultEstimator`)."""
        u = np.asarray(u_prev, dtype=float)
        est = self.bank.step(y, u)
        if self._first:
            self._first = False
            return FaultEstimate(est.x_hat, self.loe.loe, self.loe.held, est.u_f_hat,
                                 self.loe.confidence.copy())
        off = self.input_offset
        u_ratio = self._delayed(u) if self._lag is not None else u
        loe = self.loe.update(u_ratio + off, est.u_f_hat + off)
        return FaultEstimate(est.x_hat, loe.loe, loe.held, est.u_f_hat, loe.confidence)

    def reset(self) -> None:
        """Reset the bank and the LOE estimator."""
        self.bank.reset()
        self.loe.reset()
        if self._lag is not None:
            self._history[:] = 0.0
        self._first = True
