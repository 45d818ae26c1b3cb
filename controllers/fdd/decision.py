"""Fault decisions: detection by CUSUM on the LOE window fit, isolation of the fault's type.

The LOE estimator (:mod:`controllers.fdd.loe`) fits every window of averaged inputs by
Û_f,i = ĝ_i U_i (absolute deflections with ``loe_signal: absolute``) and reports the noise σ_i of
that fit (the relative residual, floored by the excitation), and the same fit of the window's
varying parts (means removed): ĝ_ac,i and its noise. :class:`FaultDecider` turns those into
declarations, per actuator i.

Detection (Page's CUSUM, Basseville & Nikiforov 1993, §2.2 and §5.2). Every ``every`` samples
three statistics are tested for a shift of their mean from 0 to ``min_loss`` = δ in Gaussian
noise of standard deviation σ = max(``sigma_floor``, the fit's noise) — the noise the estimator
itself reports for that window. The log-likelihood ratio of one sample is
s = (δ / σ²)(ℓ − δ / 2), and

    S ← max(0, S + s),  declare when S ≥ h.

- ℓ = 1 − ĝ_i (full window): 0 healthy, −f under a loss of effectiveness f, above 1 for a
  surface that delivers a deflection of the opposite sign to its command. Usable when the
  estimate is not held and its noise is at most ``max_residual`` (otherwise Û_f,i carries
  another actuator's fault or a model mismatch, or the input barely moves).
- ℓ = 1 − ĝ_ac,i (motion): a surface that holds still while its command moves keeps roughly the
  command's mean but none of its motion, so its full fit fails while the motion fit says ĝ_ac ≈ 0.
  Used only where the full fit is not usable, and only within ``memory_s`` of the actuator's last
  usable full-window sample that read healthy (S = 0): a change needs a known "before".
- ℓ = ĝ_i − 1 (excess, full window, shift 2δ): a surface delivering more than its command — a
  jammed one whose command moves towards zero. No loss of effectiveness does that; twice the
  shift keeps the healthy scatter of ĝ above 1 (model mismatch) out.

An unusable sample leaves a statistic as it is, and so does every sample taken while the aircraft
is outside the neighbourhood of its trim where the loop's linear models hold (``valid=False``;
the scenario's ``valid_within``): far from the trim — a flight lost after a jam — the window fit
reads the models' error as losses of effectiveness on healthy surfaces.

Measured noise (``calibrate_s`` > 0). The window fit's residual is the noise *within* a window;
under sensor noise and turbulence the gain itself wanders from window to window (a gust the model
attributes to an actuator, the Kalman filter's lag) by more than that, and often with a bias, so
a healthy surface can fit a wrong gain confidently. For ``calibrate_s`` seconds from ``start_s``
the decider declares nothing and measures, per actuator, σ_cal = RMS(ℓ) = RMS(1 − ĝ) over its
usable windows (the flight is assumed healthy then: a change needs a known "before"). From then
on σ = max(``sigma_floor``, the fit's noise, σ_cal). RMS(ℓ) includes the healthy bias, so a bias
b and scatter s give σ_cal² = b² + s² ≥ b². The CUSUM drifts down on healthy samples only while
their mean stays below δ/2, so an actuator with σ_cal ≥ ``min_loss`` / 2 (its healthy bias could
reach it) or with too few usable windows is *unreliable*: never watched, its
f̂ reported unknown with the reason ``too_noisy`` — not a false declaration.

Threshold. For a CUSUM of true log-likelihood ratios of independent samples, the mean time
between false alarms satisfies Lorden's bound E∞[N] ≥ e^h (B&N eq. 5.2.60), whatever σ does
from sample to sample. The three CUSUMs share the target rate, so

    h = ln(3 ARL₀),  ARL₀ = 3600 / (``false_alarms_per_h`` · every · dT)  samples

keeps the false declarations at most ``false_alarms_per_h`` per hour of flight and actuator *when
the samples are independent Gaussian with the stated σ*. :func:`siegmund_arl` gives the sharper
approximation for a constant σ (B&N eq. 5.2.44) that the tests check by simulation. Consecutive
windows overlap (the sampling interval is shorter than the window) and a model mismatch is
neither Gaussian nor white; ``sigma_floor`` carries that: it is the scatter of ĝ on healthy
noise-free flights (measured: docs/fault-diagnosis.md).

Isolation. The declared type follows the latest usable window (codes as
``flightsim.sim.faults.FAULT_CODES``; the windows that straddle an onset mix the two regimes):

- ``floating`` (3): the RMS of Û_f,i within ``position_tolerance`` and the gain ≈ 0 (|ĝ| ≤ 2σ,
  or no motion): the surface delivers no deflection at all (effectiveness 0);
- ``stuck`` (4) / ``hard_over`` (5): frozen — ĝ_i < −2σ or ĝ_i > 1 + 2 max(σ, δ) (it holds a
  deflection its command does not explain), or no motion (ĝ_ac ≤ 2σ_ac) with a gain not ≈ 0.
  ``stuck`` when the window mean of Û_f,i is within ``position_tolerance`` of its value when the
  statistics last were 0 (the change point: frozen where it was), ``hard_over`` when it has
  moved away from it;
- ``loe`` (1) otherwise, with f̂ = ĝ_i − 1.

Actuator monitor (``position_monitor``). Frozen surfaces are actuator failures, and under sensor
noise and turbulence the bank's Û_f after a jam drifts with the aircraft's departure from trim
(docs/fault-diagnosis.md), so the window fit above cannot tell them from a loss. With the
measured surface positions, :class:`~controllers.fdd.actuator_monitor.ActuatorMonitor` compares
each position with the command it was given (shift ``position_tolerance``, noise
``position_noise``) at every call; a surface it finds frozen is declared ``stuck`` or
``hard_over`` by it (the first declaration's time kept if the CUSUMs above came first), and the
window fit's frozen readings then count as ``loe``: a surface that follows its command has not
jammed.

A declaration latches (one per actuator and flight; its time stays, its type may be refined), and
with ``exclusive`` it ends the watch on the bank's other actuators.

The fault's estimate. The window estimate f̂ (the FFT ratio, given to :meth:`FaultDecider.update`
as ``loe``) is unbiased after a loss but noisy from window to window. Once an actuator is
declared, :attr:`FaultDecider.loe_estimate` is the mean of f̂ over the decision samples since the
declaration that lie at least ``window_s`` (the estimator's window) after the change point, the
last sample whose statistic was 0 — the magnitude estimate of a change-point detector, which
knows the change has happened and from when (B&N §2.4: the GLR's magnitude is the mean since
the change time), without the windows that straddle the change; until such a sample has come
it is the latest f̂, and before a declaration 0 (healthy, as declared). Under the helix's
sensor noise and turbulence f̂ scatters 0.05–0.2 from window to window; the mean since the
change stays within ±0.1 of the true loss (docs/fault-diagnosis.md).

Watched actuators (``watch``). An actuator left out of ``watch`` is never declared and reads
``not_watched``: for an input whose window fit is known to misread healthy behaviour (the
engine's spool lag makes the throttle's Û_f lag its command) rather than leaving it to the
calibration's noise test, whose margin is then a matter of seeds. Plain numpy; see
docs/fault-diagnosis.md for the settings the scenarios use and what was measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import DECISION_CODES, FloatArray, cusum_threshold
from controllers.fdd.actuator_monitor import ActuatorMonitor

__all__ = ["DECISION_CODES", "Decision", "DecisionSettings", "FaultDecider", "cusum_threshold",
           "siegmund_arl"]

#: SIEGMUND's correction ρ ≈ 0.583 per side (2 · 0.583 = 1.166), B&N eq. 5.2.44.
_SIEGMUND = 1.166
#: Fewest usable calibration windows of an actuator for its measured noise to count.
MIN_CALIBRATION_SAMPLES: Final = 10


def siegmund_arl(h: float, shift: float, sigma: float, mean: float) -> float:
    """Return Siegmund's approximation of the CUSUM's average run length (B&N eq. 5.2.44).

    For ``S ← max(0, S + s)`` with the Gaussian log-likelihood ratio ``s = (δ/σ²)(x − δ/2)`` of a
    mean shift δ = ``shift`` in noise σ = ``sigma``, the samples x having mean ``mean``
    (0: the false-alarm run length ARL₀; δ: the detection delay).

    Parameters
    ----------
    h
        Threshold on S.
    shift, sigma
        δ and σ of the test (> 0), the unit of x.
    mean
        Mean of the samples x.

    Returns
    -------
    float
        The average number of samples to reach h.
    """
    mu_s = shift / sigma**2 * (mean - shift / 2.0)  # mean of s
    sd_s = shift / sigma  # standard deviation of s
    b = h / sd_s + _SIEGMUND
    nu = mu_s / sd_s
    if abs(nu) < 1e-12:
        return b * b
    return (math.exp(-2.0 * nu * b) + 2.0 * nu * b - 1.0) / (2.0 * nu * nu)


@dataclass(frozen=True)
class DecisionSettings:
    """Settings of :class:`FaultDecider` (see the module docstring).

    Attributes
    ----------
    false_alarms_per_h
        Target false declarations per hour of flight and actuator (> 0); sets h.
    min_loss
        δ, the smallest loss ℓ = 1 − g worth declaring (LOE units, in (0, 1]).
    sigma_floor
        Floor on the noise σ of ĝ (LOE units, > 0).
    max_residual
        Largest window-fit residual ρ of a usable sample (LOE units, > 0).
    every
        Samples between two CUSUM updates (≥ 1).
    position_tolerance
        Per actuator, the deflection difference (input units) below which two effective
        deflections are "the same" (floating, stuck vs hard-over).
    start_s
        No sample enters before this time (the capture transient), seconds ≥ 0.
    exclusive
        One declaration per bank: once an actuator is declared, the others stop watching. For a
        bank whose observers assume the other actuators deliver their commands (``others:
        commanded``) their Û_f then carry the declared fault and are no evidence.
    memory_s
        The motion test runs on an actuator only within this many seconds of its last usable,
        healthy-reading full-window sample (S = 0): a change needs a known "before" (a surface
        whose estimate has been unknown all along — the integral-action MPC's rudder — is never
        declared on the motion test).
    calibrate_s
        Seconds ≥ 0 from ``start_s`` during which the decider only measures the healthy noise of
        each actuator's loss ℓ = 1 − ĝ (module docstring, *Measured noise*); 0: none.
    watch
        Per actuator, whether it is watched (empty: all); an unwatched one is never declared.
    window_s
        Span of the estimator's window, seconds ≥ 0: the fault's estimate averages only the
        samples at least this long after the change point, whose windows hold no healthy part.
    position_monitor
        Also compare each surface's measured position with its command
        (:class:`~controllers.fdd.actuator_monitor.ActuatorMonitor`, shift
        ``position_tolerance``): frozen surfaces (``stuck``, ``hard_over``) are then declared
        by it alone (module docstring, *Actuator monitor*).
    position_noise
        Per actuator, the position sensor's white-noise standard deviation, input units (empty:
        0 each, the monitor's floor applies).
    """

    false_alarms_per_h: float = 0.01
    min_loss: float = 0.2
    sigma_floor: float = 0.02
    max_residual: float = 0.2
    every: int = 1
    position_tolerance: tuple[float, ...] = ()
    start_s: float = 0.0
    exclusive: bool = False
    memory_s: float = 5.0
    calibrate_s: float = 0.0
    watch: tuple[bool, ...] = ()
    window_s: float = 0.0
    position_monitor: bool = False
    position_noise: tuple[float, ...] = ()


class Decision(NamedTuple):
    """The decider's state at one sample.

    Attributes
    ----------
    code
        (m,) int: :data:`DECISION_CODES` value of each actuator's declaration (0 none).
    statistic
        (m,) CUSUM statistic S_i (dimensionless, compared with :attr:`FaultDecider.threshold`).
    """

    code: npt.NDArray[np.int_]
    statistic: FloatArray


class FaultDecider:
    """Per-actuator CUSUM detection and type isolation on the LOE window fit.

    Parameters
    ----------
    n_inputs
        Number of actuators m.
    dt_s
        Sampling time of :meth:`update` calls, seconds (> 0).
    settings
        :class:`DecisionSettings`; ``position_tolerance`` must have m entries.

    Attributes
    ----------
    threshold
        h = ln(ARL₀) (module docstring).
    arl0_samples
        ARL₀ in CUSUM updates.
    declared_at_s
        (m,) time of each declaration, NaN before it (inspection only; never sent anywhere).
    """

    def __init__(self, n_inputs: int, dt_s: float, settings: DecisionSettings) -> None:
        m = int(n_inputs)
        s = settings
        if m < 1 or not dt_s > 0.0:
            raise ValueError(f"need n_inputs ≥ 1 and dt_s > 0, got {n_inputs}, {dt_s}")
        if not (s.false_alarms_per_h > 0.0 and 0.0 < s.min_loss <= 1.0
                and s.sigma_floor > 0.0 and s.max_residual > 0.0 and s.every >= 1
                and s.start_s >= 0.0 and s.calibrate_s >= 0.0
                and s.window_s >= 0.0):
            raise ValueError(f"invalid decision settings {s}")
        tol = np.asarray(s.position_tolerance, dtype=float)
        if tol.shape != (m,) or np.any(tol < 0.0) or not np.all(np.isfinite(tol)):
            raise ValueError(f"position_tolerance must be {m} finite values ≥ 0, got {tol}")
        if s.watch and len(s.watch) != m:
            raise ValueError(f"watch must have {m} entries, got {len(s.watch)}")
        #: The actuator monitor (``position_monitor``), or None.
        self.monitor: ActuatorMonitor | None = None
        if s.position_monitor:
            noise = np.asarray(s.position_noise or (0.0,) * m, dtype=float)
            if noise.shape != (m,) or not np.all(tol > 0.0):
                raise ValueError(f"the position monitor needs {m} position_noise values and "
                                 f"position_tolerance > 0, got {noise}, {tol}")
            self.monitor = ActuatorMonitor(tol, noise, dt_s, s.false_alarms_per_h)
        self.m, self.dt_s, self.settings = m, float(dt_s), s
        self._tol = tol
        #: (m,) bool: the actuators the decider watches (``watch``; all by default).
        self.watched = np.array(s.watch, dtype=bool) if s.watch else np.ones(m, dtype=bool)
        self.arl0_samples = 3600.0 / (s.false_alarms_per_h * s.every * self.dt_s)
        # three CUSUMs per actuator (loss, motion loss, excess): each gets a third of the rate
        self.threshold = cusum_threshold(3.0 * self.arl0_samples)
        self.reset()

    def reset(self) -> None:
        """Clear the statistics and the declarations."""
        #: Whether the last sample came while the aircraft was outside the models' validity
        #: (``update(valid=False)``): the window fit's statistics were held.
        self.off_model = False
        self._k = 0
        self._S = np.zeros((3, self.m))  # full-window loss, motion loss, full-window excess
        self._code = np.zeros(self.m, dtype=int)
        self._anchor = np.zeros(self.m)  # window mean of Û_f when S last left 0
        self._known_at = np.full(self.m, -np.inf)  # last usable full-window sample with S = 0
        self.declared_at_s = np.full(self.m, np.nan)
        self._cal_sum = np.zeros(self.m)  # Σ ℓ² of the usable calibration samples
        self._cal_n = np.zeros(self.m)
        self.measured_noise = np.zeros(self.m)  # σ_cal, 0 until the calibration ends
        self.unreliable = np.zeros(self.m, dtype=bool)
        self._loe_sum = np.zeros(self.m)  # Σ f̂ over the samples averaged into the estimate
        self._loe_n = np.zeros(self.m)
        self._loe_last = np.zeros(self.m)  # the latest f̂ given after the declaration
        self._change_at = np.full(self.m, -np.inf)  # last watched sample with S = 0
        if self.monitor is not None:
            self.monitor.reset()

    @property
    def loe_estimate(self) -> FloatArray:
        """(m,) the fault's LOE estimate (module docstring), 0 before a declaration.

        The mean of f̂ over the decision samples since the declaration and at least
        ``window_s`` after the change point; the latest f̂ until such a sample has come.
        """
        if not (np.count_nonzero(self._code) or np.count_nonzero(self._loe_n)):  # nothing yet
            return np.zeros(self.m)
        mean = self._loe_sum / np.maximum(self._loe_n, 1.0)
        return np.where(self._loe_n > 0, mean, np.where(self._code != 0, self._loe_last, 0.0))

    @property
    def code(self) -> npt.NDArray[np.int_]:
        """(m,) declared type codes (0 none)."""
        return self._code.copy()

    def update(self, t_s: float, *, gain: FloatArray, residual: FloatArray,
               held: npt.NDArray[np.bool_], mean_effective: FloatArray,
               rms_effective: FloatArray, ac_gain: FloatArray | None = None,
               ac_residual: FloatArray | None = None, loe: FloatArray | None = None,
               position: FloatArray | None = None, command: FloatArray | None = None,
               valid: bool = True) -> Decision:
        """Take one sample of the LOE window fit and return the declarations.

        Parameters
        ----------
        t_s
            Time of the sample, seconds.
        gain, residual
            ĝ and its noise (m,) of the last window fit (``LOEEstimator.gain``, ``.noise``:
            the fit residual ρ, floored by the excitation).
        held
            (m,) whether the LOE estimate is held (no excitation).
        mean_effective, rms_effective
            Window mean and RMS of the averaged Û_f (m,), input units.
        ac_gain, ac_residual
            ĝ and its noise of the fit of the window's varying parts (means removed;
            ``LOEEstimator.ac_gain``, ``.ac_noise``), or None: no motion test.
        loe
            (m,) the window estimate f̂ of this sample, averaged into :attr:`loe_estimate` once
            an actuator is declared; None: the estimate stays 0.
        position, command
            (m,) the measured surface positions now and the command they were given at the
            previous call (deviations), for the actuator monitor (every call, not only every
            ``every``); None: no monitor sample.
        valid
            False while the aircraft is outside the neighbourhood of the trim where the loop's
            linear models hold (the loop's ``valid_within``): the window fit is then no evidence,
            so its statistics are held and nothing is declared from it (the actuator monitor,
            which needs no model, still runs).
        """
        s = self.settings
        k = self._k
        self._k += 1
        if (self.monitor is not None and position is not None and command is not None
                and t_s >= s.start_s - 1e-9):
            self._monitor(t_s, position, command)
        self.off_model = not valid
        if k % s.every or t_s < s.start_s - 1e-9 or not valid:
            return Decision(self._code.copy(), self._S.max(axis=0))
        held_ = np.asarray(held, dtype=bool)
        usable = (~held_) & (residual <= s.max_residual) & np.isfinite(gain)
        if t_s < s.start_s + s.calibrate_s - 1e-9:
            self._calibrate(np.where(usable, 1.0 - gain, 0.0), usable)
            return Decision(self._code.copy(), self._S.max(axis=0))
        if s.calibrate_s > 0.0 and not np.any(self.measured_noise):
            self._end_calibration()
        sigma = np.maximum(np.maximum(s.sigma_floor, residual), self.measured_noise)
        if ac_gain is None or ac_residual is None:
            ac_gain, ac_residual = np.ones(self.m), np.full(self.m, np.inf)
        sigma_ac = np.maximum(np.maximum(s.sigma_floor, ac_residual), self.measured_noise)
        # the motion test only where the full-window fit fails (a surface that holds still
        # while its command moves is not a scaled copy of it): where the full fit holds it
        # would add nothing but the small lags of the slow actuators (the engine's spool)
        recent = t_s - self._known_at <= s.memory_s + 1e-9
        moving = ((~held_) & (ac_residual <= s.max_residual) & np.isfinite(ac_gain) & ~usable
                  & recent)
        watching = (self._code == 0) & ~self.unreliable & self.watched
        if s.exclusive and np.any(self._code):
            watching[:] = False
        delta = s.min_loss
        S = self._S
        # (loss, noise, usable, shift): the full-window loss 1 − ĝ, the motion loss 1 − ĝ_ac,
        # and the excess ĝ − 1 (a surface delivering more than its command: frozen with the
        # command moving towards zero), tested for twice the shift
        tests = ((1.0 - gain, sigma, usable, delta), (1.0 - ac_gain, sigma_ac, moving, delta),
                 (gain - 1.0, sigma, usable, 2.0 * delta))
        for j, (loss, sg, ok, shift) in enumerate(tests):
            w = watching & ok
            llr = shift / sg**2 * (np.where(w, loss, 0.0) - shift / 2.0)
            S[j] = np.where(w, np.maximum(0.0, S[j] + llr), S[j])
        s_max = S.max(axis=0)  # S is not changed below
        restart = watching & (usable | moving) & (s_max == 0.0)
        self._anchor = np.where(restart, mean_effective, self._anchor)
        self._change_at = np.where(restart, t_s, self._change_at)
        self._known_at = np.where(watching & usable & (S[0] == 0.0), t_s, self._known_at)
        # a declaration's type follows the latest usable window: the windows that straddle the
        # onset mix the two regimes (a loss of effectiveness with eq. 58's reconfiguration reads
        # as a surface holding still while its command doubles; a frozen surface's negative gain
        # shows only once they have passed)
        fresh = (self._code == 0) & (s_max >= self.threshold)
        pick = (usable | moving) & (fresh | (self._code != 0))
        if self.monitor is not None:  # a frozen surface's type is the monitor's
            pick &= self.monitor.code == 0
        if np.any(pick):
            code = self._classify(np.where(usable, gain, np.nan), sigma,
                                  np.where(moving, ac_gain, np.nan), sigma_ac,
                                  mean_effective, rms_effective)
            self.declared_at_s = np.where(pick & fresh, t_s, self.declared_at_s)
            self._code = np.where(pick, code, self._code)
        if loe is not None:
            declared = self._code != 0
            clean = declared & (t_s >= self._change_at + s.window_s - 1e-9)
            self._loe_sum += np.where(clean, loe, 0.0)
            self._loe_n += clean
            self._loe_last = np.where(declared, loe, self._loe_last)
        return Decision(self._code.copy(), s_max)

    def _monitor(self, t_s: float, position: FloatArray, command: FloatArray) -> None:
        """Run the actuator monitor; its frozen surfaces take its type (first time kept)."""
        assert self.monitor is not None
        frozen = self.monitor.update(t_s, position, command, watched=self.watched)
        hit = frozen != 0
        self.declared_at_s = np.where(hit & np.isnan(self.declared_at_s), t_s,
                                      self.declared_at_s)
        self._code = np.where(hit, frozen, self._code)

    def _calibrate(self, loss: FloatArray, usable: npt.NDArray[np.bool_]) -> None:
        """Add one calibration sample: ℓ² of the usable windows."""
        self._cal_sum += np.where(usable, loss * loss, 0.0)
        self._cal_n += usable

    def _end_calibration(self) -> None:
        """Set σ_cal = RMS(ℓ) per actuator and mark those it makes undecidable.

        An actuator is unreliable (never watched) when σ_cal ≥ ``min_loss`` / 2 — its healthy
        mean loss could then reach δ/2, where the CUSUM's drift turns positive — or when fewer
        than :data:`MIN_CALIBRATION_SAMPLES` of its calibration windows were usable (its healthy
        behaviour is not known).
        """
        n = self._cal_n
        rms = np.sqrt(self._cal_sum / np.maximum(n, 1.0))
        self.unreliable = (n < MIN_CALIBRATION_SAMPLES) | (rms >= 0.5 * self.settings.min_loss)
        # never 0 (marks the calibration done): the floor is the smallest noise the test uses
        self.measured_noise = np.where(self.unreliable, np.inf,
                                       np.maximum(rms, self.settings.sigma_floor))

    def _classify(self, gain: FloatArray, sigma: FloatArray, ac_gain: FloatArray,
                  sigma_ac: FloatArray, mean_eff: FloatArray, rms_eff: FloatArray
                  ) -> npt.NDArray[np.int_]:
        """Return the type code each actuator's window reads as (module docstring).

        ``gain`` / ``ac_gain`` are NaN where that fit is not usable.
        """
        tol = self._tol
        no_motion = ac_gain <= 2.0 * sigma_ac  # the command moves, the surface does not
        excess = gain > 1.0 + 2.0 * np.maximum(sigma, self.settings.min_loss)
        frozen = (gain < -2.0 * sigma) | excess | (no_motion & ~(np.abs(gain) <= 2.0 * sigma))
        moved = np.abs(mean_eff - self._anchor) > tol
        code = np.where(frozen, np.where(moved, DECISION_CODES["hard_over"],
                                         DECISION_CODES["stuck"]), DECISION_CODES["loe"])
        if self.monitor is not None:  # frozen surfaces are the monitor's to declare
            code = np.where(frozen, DECISION_CODES["loe"], code)
        floating = (rms_eff <= tol) & ((np.abs(gain) <= 2.0 * sigma) | no_motion)
        return np.where(floating, DECISION_CODES["floating"], code).astype(int)
