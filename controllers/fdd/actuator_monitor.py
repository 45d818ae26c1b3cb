"""Actuator monitor: a surface's measured position against the command it was given.

A jammed actuator is an actuator failure: its surface stops following its command. A fly-by-wire
actuator measures its ram's position (an LVDT: that is what closes its own servo loop), and
comparing that position with the command — a model-following monitor — is how such failures are
found in service. A loss of effectiveness (a damaged surface) is invisible here: the surface
still moves as commanded and delivers less moment, which only the observer bank can see. The two
therefore answer different questions; :class:`~controllers.fdd.decision.FaultDecider` combines
them (docs/fault-diagnosis.md).

The residual. With the loop's command clipped to the actuator's position and rate limits, a
healthy surface reaches the command u[k−1] within one controller step, so at step k

    r = p_meas[k] − u[k−1]

is the position sensor's noise (σ_p) and nothing else (measured: 0 to the last digit on both
plants without noise, both controllers). Two one-sided CUSUMs (Page; Basseville & Nikiforov 1993,
§2.2) test r for a shift of ±δ_p = ``shift`` in Gaussian noise σ_p:

    s± = (δ_p / σ_p²)(±r − δ_p / 2),  S± ← max(0, S± + s±),  frozen when S± ≥ h,

h = ln(2 ARL₀) with ARL₀ = 3600 / (``false_alarms_per_h`` · dT) samples (Lorden's bound, as in
:mod:`~controllers.fdd.decision`). A jammed surface is declared once its command has moved δ_p
away from it for long enough (with δ_p ≈ 10 σ_p, about one sample beyond δ_p / 2 + a few σ_p).

The type. The *anchor* is the measured position at the last of two samples in a row where the
surface followed its command: its residual within 3 σ_p and its step p_meas[k] − p_meas[k−1]
within 3√2 σ_p of the command's step u[k−1] − u[k−2] (a command that sweeps through a jammed
surface's position is not followed by it; one sample can agree with a jammed surface by
chance). After the declaration the type follows a short running
mean of the measured position (``smoothing`` samples, exponential): ``stuck`` while it stays
within ``moved`` of the anchor (the surface held where it was), ``hard_over`` once it has run
away from it (driven elsewhere, typically to a limit). ``moved`` = max(δ_p / 2, 5 σ_p) keeps the
sensor noise out of the choice. Plain numpy.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import DECISION_CODES, FloatArray, cusum_threshold

STUCK, HARD_OVER = DECISION_CODES["stuck"], DECISION_CODES["hard_over"]


class ActuatorMonitor:
    """Per-actuator CUSUM of the measured position against the command (module notes).

    Parameters
    ----------
    shift
        (m,) δ_p, the position error worth declaring, input units (> 0).
    noise
        (m,) σ_p, the position sensor's white-noise standard deviation, input units (≥ 0;
        floored at δ_p / 20 so that a noise-free sensor still has a finite test).
    dt_s
        Interval between two :meth:`update` calls, seconds (> 0).
    false_alarms_per_h
        Target false declarations per hour of flight and actuator (> 0); sets h.
    smoothing
        Samples of the running mean of the position the type is read from (≥ 1).

    Attributes
    ----------
    threshold
        h = ln(2 ARL₀).
    declared_at_s
        (m,) time of each declaration, NaN before it.
    """

    def __init__(self, shift: FloatArray, noise: FloatArray, dt_s: float,
                 false_alarms_per_h: float, smoothing: int = 10) -> None:
        self.shift = np.asarray(shift, dtype=float)
        m = self.shift.size
        sigma = np.asarray(noise, dtype=float)
        if (self.shift.ndim != 1 or sigma.shape != (m,) or not np.all(self.shift > 0.0)
                or not np.all(sigma >= 0.0) or not np.all(np.isfinite(sigma))):
            raise ValueError(f"need shift > 0 and noise ≥ 0, one per actuator; got "
                             f"{self.shift}, {sigma}")
        if not (dt_s > 0.0 and false_alarms_per_h > 0.0 and smoothing >= 1):
            raise ValueError(f"need dt_s > 0, false_alarms_per_h > 0 and smoothing ≥ 1, got "
                             f"{dt_s}, {false_alarms_per_h}, {smoothing}")
        self.sigma = np.maximum(sigma, self.shift / 20.0)
        self.moved = np.maximum(self.shift / 2.0, 5.0 * self.sigma)
        # two one-sided CUSUMs share the target rate (as the decider's three do)
        self.threshold = cusum_threshold(2.0 * 3600.0 / (false_alarms_per_h * dt_s))
        self._alpha = 1.0 / float(smoothing)
        self.reset()

    def reset(self) -> None:
        """Clear the statistics and the declarations."""
        m = self.shift.size
        self._S = np.zeros((2, m))
        self._anchor = np.full(m, np.nan)
        self._mean = np.full(m, np.nan)
        self._code = np.zeros(m, dtype=int)
        self.declared_at_s = np.full(m, np.nan)
        self._last: tuple[FloatArray, FloatArray] | None = None  # previous (p_meas, command)
        self._following = np.zeros(m, dtype=bool)  # the previous sample followed its command

    @property
    def code(self) -> npt.NDArray[np.int_]:
        """(m,) 0, :data:`STUCK` or :data:`HARD_OVER` per actuator."""
        return self._code.copy()

    @property
    def statistic(self) -> FloatArray:
        """(m,) the larger of the two CUSUM statistics."""
        return np.asarray(self._S.max(axis=0), dtype=float)

    def update(self, t_s: float, position: FloatArray, command: FloatArray,
               watched: npt.NDArray[np.bool_] | None = None) -> npt.NDArray[np.int_]:
        """Take one sample and return the codes (see :attr:`code`).

        Parameters
        ----------
        t_s
            Time of the sample, seconds.
        position
            (m,) measured surface positions p_meas[k], input units.
        command
            (m,) the command the surfaces were given at the previous step, u[k−1], same units
            and origin as ``position``.
        watched
            (m,) which actuators may be declared (None: all); the others' statistics still run.
        """
        p = np.asarray(position, dtype=float)
        u = np.asarray(command, dtype=float)
        r = p - u
        d, sg = self.shift, self.sigma
        for j, sign in enumerate((1.0, -1.0)):
            self._S[j] = np.maximum(0.0, self._S[j] + d / sg**2 * (sign * r - d / 2.0))
        # the anchor and the mean restart while the surface follows its command — it is where
        # it was told to be (r within 3 σ_p; S = 0 alone admits |r| up to δ/2) and it moved as
        # its command did (a command passing through a jammed surface's position is not
        # followed) — and only before a declaration (a jammed surface its command returns to
        # is still jammed)
        following = np.abs(r) <= 3.0 * sg
        if self._last is not None:
            p_prev, u_prev = self._last
            following &= np.abs((p - p_prev) - (u - u_prev)) <= 3.0 * math.sqrt(2.0) * sg
        self._last = (p.copy(), u.copy())
        # two samples in a row: one sample can agree with a jammed surface by chance
        confirmed = following & self._following
        self._following = following
        restart = (confirmed & (self._code == 0)) | np.isnan(self._anchor)
        self._anchor = np.where(restart, p, self._anchor)
        self._mean = np.where(restart, p, self._mean + self._alpha * (p - self._mean))
        fresh = (self._code == 0) & (self._S.max(axis=0) >= self.threshold)
        if watched is not None:
            fresh &= np.asarray(watched, dtype=bool)
        self.declared_at_s = np.where(fresh, t_s, self.declared_at_s)
        frozen = fresh | (self._code != 0)
        away = np.abs(self._mean - self._anchor) > self.moved
        self._code = np.where(frozen, np.where(away, HARD_OVER, STUCK), 0).astype(int)
        return self._code.copy()
