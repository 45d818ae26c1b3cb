"""Steady-state Kalman filter of a loop's linear model, augmented with disturbance states.

Design model (deviations from trim, discrete time at the controller's dT; thesis eq. 40–41)::

    x[k+1] = A x[k] + B u[k] + B_d d[k] + wˣ[k],     d[k+1] = d[k] + wᵈ[k],
    y[k]   = C x[k] + C_d d[k] + v[k],

with Cov(wˣ) = Q, Cov(wᵈ) = Q_d, Cov(v) = R. The augmented pair (eq. 44–46, ERRATA: the
lower-left block is 0_{n_d×n})::

    Ã = [[A, B_d], [0, I]],   B̃ = [B; 0],   C̃ = [C, C_d],   Q̃ = blkdiag(Q, Q_d).

Gain. ``P`` is the stabilising solution of the filter DARE (eq. 47), the steady-state *prior*
covariance Cov(z[k] − ẑ[k|k−1]); the filter runs in current-estimate form with
``M = P C̃ᵀ S⁻¹``, ``S = C̃ P C̃ᵀ + R`` (the predictor gain of eq. 48 is ``L = Ã M``)::

    time update         ẑ[k|k−1] = Ã ẑ[k−1|k−1] + B̃ u[k−1]
    innovation          e[k]     = y[k] − C̃ ẑ[k|k−1]          (angles wrapped to (−π, π])
    measurement update  ẑ[k|k]   = ẑ[k|k−1] + M e[k]

so the estimate handed to the law at sample k already uses y[k]. A constant gain is the
time-varying filter's limit (the recursion P⁺ = Ã P Ãᵀ + Q̃ − Ã P C̃ᵀ (C̃ P C̃ᵀ + R)⁻¹ C̃ P Ãᵀ
converges to the DARE's P from any P₀ ≥ 0 when the pair is detectable and (Ã, Q̃^½)
stabilisable); after a few time constants of the filter the two are the same.

Consistency. With the filter's own noise model the innovations are white with covariance S, so
the normalised innovation squared ``NIS = eᵀ S⁻¹ e`` is χ²(p): mean p, and inside the two-sided
95 % bounds ``[χ²_p(0.025), χ²_p(0.975)]`` 95 % of the time (Bar-Shalom, Li & Kirubarajan,
*Estimation with Applications to Tracking and Navigation*, §5.4). :class:`NISTally` counts both.

Disturbance models (offset-free estimation, thesis §2.6 and §3.1; ERRATA: detectability needs
``n_d ≤ p`` and ``rank [[I − A, −B_d], [C, C_d]] = n + n_d``): an *input* disturbance
``B_d = B, C_d = 0`` (the plant gets u + d: a trim error, a loss of effectiveness, a model
error that acts like an input) or an *output* disturbance ``B_d = 0, C_d`` picking outputs (a
constant offset of measured CVs; it fails the rank test on a plant with integrating states).
With ``n_d = 0`` the filter is the plain Kalman filter of (A, B, C).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import scipy.linalg

from controllers.fdd._common import FloatArray, as_matrix, as_vector, filter_dare, spectral_radius
from controllers.fdd.disturbance import detectability_error


class KalmanEstimate(NamedTuple):
    """The filter's output at one sample.

    Attributes
    ----------
    x_hat
        State estimate x̂[k|k] (n,), deviations from trim, in the model's state units.
    d_hat
        Disturbance estimate d̂[k|k] (n_d,), in the units implied by ``B_d`` / ``C_d``.
    innovation
        e[k] = y[k] − C̃ ẑ[k|k−1] (p,), in the outputs' units.
    nis
        Normalised innovation squared eᵀ S⁻¹ e (dimensionless).
    """

    x_hat: FloatArray
    d_hat: FloatArray
    innovation: FloatArray
    nis: float


def nis_bounds(p: int, probability: float = 0.95) -> tuple[float, float]:
    """Return the two-sided ``probability`` bounds of a χ²(p) variable (one NIS sample).

    Parameters
    ----------
    p
        Measurement dimension (degrees of freedom), ≥ 1.
    probability
        Probability mass between the bounds, in (0, 1).

    Returns
    -------
    tuple of float
        ``(χ²_p((1 − probability)/2), χ²_p((1 + probability)/2))``.
    """
    if p < 1 or not 0.0 < probability < 1.0:
        raise ValueError(f"need p >= 1 and 0 < probability < 1, got {p}, {probability}")
    tail = 0.5 * (1.0 - probability)
    import scipy.stats  # here: 0.6 s to import, needed only by a flight with a Kalman filter

    return (float(scipy.stats.chi2.ppf(tail, p)), float(scipy.stats.chi2.ppf(1.0 - tail, p)))


@dataclass
class NISTally:
    """Running NIS statistics of one filter: mean and share inside the 95 % χ² bounds.

    Attributes
    ----------
    p
        Measurement dimension (the expected mean NIS).
    bounds
        The two-sided 95 % bounds of one NIS sample (:func:`nis_bounds`).
    steps
        Samples counted.
    total
        Sum of the NIS samples.
    inside
        Samples inside ``bounds``.
    """

    p: int
    bounds: tuple[float, float] = field(init=False)
    steps: int = 0
    total: float = 0.0
    inside: int = 0

    def __post_init__(self) -> None:
        self.bounds = nis_bounds(self.p)

    def add(self, nis: float) -> None:
        """Count one NIS sample."""
        self.steps += 1
        self.total += nis
        self.inside += int(self.bounds[0] <= nis <= self.bounds[1])

    @property
    def mean(self) -> float:
        """Mean NIS (NaN before the first sample); p for a consistent filter."""
        return self.total / self.steps if self.steps else math.nan

    @property
    def share_inside(self) -> float:
        """Share of samples inside the 95 % bounds (NaN before the first); ≈ 0.95 if consistent."""
        return self.inside / self.steps if self.steps else math.nan

    def reset(self) -> None:
        """Forget every sample."""
        self.steps, self.total, self.inside = 0, 0.0, 0


def discrete_process_noise(A_c: npt.ArrayLike, Q_c: npt.ArrayLike, dt_s: float) -> FloatArray:
    """Return ``∫₀^dt e^{A s} Q_c e^{Aᵀ s} ds``: continuous white noise sampled at ``dt_s``.

    Van Loan's method: ``expm([[−A, Q_c], [0, Aᵀ]] dt) = [[·, F₁₂], [0, F₂₂]]``, ``Φ = F₂₂ᵀ``,
    ``Q_d = Φ F₁₂``. Needs no inverse of A (the F-16 models have pure integrators).

    Parameters
    ----------
    A_c
        Continuous transition matrix (n×n).
    Q_c
        Intensity of the continuous white noise driving x' = A x + w, Cov(w(t), w(s)) =
        Q_c δ(t − s) (n×n, symmetric ≥ 0), in (state unit)²/s.
    dt_s
        Sampling time, seconds (> 0).
    """
    A = as_matrix(A_c, "A_c", (None, None))
    n = A.shape[0]
    Q = as_matrix(Q_c, "Q_c", (n, n))
    if not dt_s > 0.0:
        raise ValueError(f"dt_s must be > 0, got {dt_s}")
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n] = -A
    block[:n, n:] = Q
    block[n:, n:] = A.T
    e = scipy.linalg.expm(block * dt_s)
    phi = e[n:, n:].T
    q = phi @ e[:n, n:]
    return np.asarray(0.5 * (q + q.T), dtype=float)


class SteadyStateKalmanFilter:
    """Disturbance-augmented steady-state Kalman filter (module notes).

    Parameters
    ----------
    A, B, C
        Discrete model at the controller's dT (n×n, n×m, p×n), deviations from trim.
    B_d, C_d
        Disturbance input (n×n_d) and output (p×n_d) matrices; ``n_d = 0`` (shapes n×0, p×0)
        for no disturbance states.
    Q
        Process-noise covariance of the states per sample (n×n, symmetric ≥ 0).
    Q_d
        Covariance per sample of the disturbances' random walk (n_d×n_d, positive definite:
        it sets how fast d̂ follows a change of d).
    R
        Measurement-noise covariance (p×p, positive definite).
    angle_outputs
        Per output, whether it is an angle whose innovation is wrapped to (−π, π] (a heading).

    Raises
    ------
    ValueError
        On a shape mismatch, a pair that is not detectable (the message says which test failed)
        or a DARE without a stabilising solution.

    Attributes
    ----------
    A_aug, B_aug, C_aug, Q_aug
        Ã, B̃, C̃, Q̃ of the module notes.
    P
        Steady-state prior covariance (the DARE solution).
    P_post
        Steady-state posterior covariance ``(I − M C̃) P``.
    M
        Measurement-update gain; the predictor gain is ``L = Ã M``.
    S
        Innovation covariance ``C̃ P C̃ᵀ + R``.
    dare_residual
        Relative residual of the DARE at ``P``.
    error_spectral_radius
        ρ(Ã − L C̃): the decay per sample of the prediction error (< 1).
    """

    def __init__(self, A: npt.ArrayLike, B: npt.ArrayLike, C: npt.ArrayLike,
                 B_d: npt.ArrayLike, C_d: npt.ArrayLike, *, Q: npt.ArrayLike,
                 Q_d: npt.ArrayLike, R: npt.ArrayLike,
                 angle_outputs: npt.ArrayLike | None = None) -> None:
        A_ = as_matrix(A, "A", (None, None))
        n = A_.shape[0]
        B_ = as_matrix(B, "B", (n, None))
        C_ = as_matrix(C, "C", (None, n))
        p, m = C_.shape[0], B_.shape[1]
        Bd = np.asarray(B_d, dtype=float).reshape(n, -1)
        n_d = Bd.shape[1]
        Cd = np.asarray(C_d, dtype=float).reshape(p, n_d)
        if n_d:
            reason = detectability_error(A_, C_, Bd, Cd)
            if reason is not None:
                raise ValueError(f"disturbance augmentation refused: {reason}")
        self.n, self.m, self.p, self.n_d = n, m, p, n_d
        self.A_aug = np.block([[A_, Bd], [np.zeros((n_d, n)), np.eye(n_d)]])
        self.B_aug = np.vstack([B_, np.zeros((n_d, m))])
        self.C_aug = np.hstack([C_, Cd])
        Qd = (as_matrix(Q_d, "Q_d", (n_d, n_d)) if n_d else np.zeros((0, 0)))
        self.Q_aug = scipy.linalg.block_diag(as_matrix(Q, "Q", (n, n)), Qd)
        self.R = as_matrix(R, "R", (p, p))
        dare = filter_dare(self.A_aug, self.C_aug, self.Q_aug, self.R)
        self.M, self.P, self.dare_residual = dare.M, dare.P, dare.residual
        self.L = dare.L
        self.S = self.C_aug @ self.P @ self.C_aug.T + self.R
        self.S = 0.5 * (self.S + self.S.T)
        self._S_inv = np.linalg.inv(self.S)
        self.P_post = (np.eye(n + n_d) - self.M @ self.C_aug) @ self.P
        self.error_spectral_radius = spectral_radius(self.A_aug - self.L @ self.C_aug)
        wrap = (np.zeros(p, dtype=bool) if angle_outputs is None
                else np.asarray(angle_outputs, dtype=bool).reshape(p))
        self._wrap = wrap if wrap.any() else None
        self.reset()

    @property
    def x_hat(self) -> FloatArray:
        """Latest state estimate (zeros before the first update)."""
        return self._z[: self.n].copy()

    @property
    def d_hat(self) -> FloatArray:
        """Latest disturbance estimate (zeros before the first update)."""
        return self._z[self.n:].copy()

    def reset(self) -> None:
        """Return to the prior ẑ = 0 (trim); the next :meth:`step` is a first call."""
        self._z = np.zeros(self.n + self.n_d)
        self._first = True

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> KalmanEstimate:
        """Run one sample: time update with ``u_prev`` (not on a first call), then y.

        Parameters
        ----------
        y
            Measurement y[k] (p,), deviations from trim.
        u_prev
            Input u[k−1] (m,) applied since the previous sample (deviation from trim); ignored
            on the first call after construction or :meth:`reset`.

        Returns
        -------
        KalmanEstimate
            x̂[k|k], d̂[k|k], the innovation and its NIS.
        """
        y_ = as_vector(y, "y", self.p)
        if self._first:
            self._first = False
        else:
            self._z = self.A_aug @ self._z + self.B_aug @ as_vector(u_prev, "u_prev", self.m)
        e = y_ - self.C_aug @ self._z
        if self._wrap is not None:
            e[self._wrap] = (e[self._wrap] + math.pi) % (2.0 * math.pi) - math.pi
        nis = float(e @ self._S_inv @ e)
        self._z = self._z + self.M @ e
        return KalmanEstimate(self.x_hat, self.d_hat, e, nis)
