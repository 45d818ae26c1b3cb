"""Offset-free disturbance observer (thesis §2.6, eq. 40–49, with the ERRATA corrections).

Design model (deviations from trim, discrete time at the controller's dT)::

    x[k+1] = A x[k] + B u[k] + B_d w[k] + noise,     w[k+1] = w[k] + noise,
    y[k]   = C x[k] + C_d w[k] + v[k],

augmented (eq. 44–45, ERRATA: the lower-left block is 0_{n_d×n}) as
``Ã = [[A, B_d], [0, I]]``, ``B̃ = [B; 0]``, ``C̃ = [C, C_d]``, ``Q̃ = blkdiag(Q_x, Q_w)``
(eq. 46, ERRATA: Q_x is the process-noise covariance of the states).

Gain. ``P`` solves the filter DARE (47) and ``L = Ã P C̃ᵀ (C̃ P C̃ᵀ + R_v)⁻¹`` (48) is the gain
of the one-step *predictor*, ``[K^x; K^w] = L`` (eq. 42–43). This module runs the equivalent
*current-estimate* form with ``M = P C̃ᵀ (C̃ P C̃ᵀ + R_v)⁻¹`` (``L = Ã M``)::

    measurement update  ẑ[k|k]   = ẑ[k|k−1] + M (y[k] − C̃ ẑ[k|k−1])
    time update         ẑ[k+1|k] = Ã ẑ[k|k] + B̃ u[k]

so the estimate handed to the controller at sample k already uses y[k]; the one-step predictions
``ẑ[k+1|k]`` are exactly those of the predictor form (42)–(44) with gain L.

Setpoint correction (eq. 49, ERRATA). With CVs measured as ``z = H y`` and a controller that
holds ``H C x`` at its setpoint on the nominal model (unit steady-state gain), a constant
disturbance ``w`` moves the CVs at steady state by ``G_w w`` with::

    G_w = H C_d + H C (I − A + B K)⁻¹ B_d,

``K`` the controller's state-feedback gain (``u = −K x + …``; zero for open loop). The first term
is the direct output effect (the ERRATA's "through H·C_d"), the second the steady-state effect
of a state disturbance (the ERRATA's "through B_d"). The corrected setpoint is
``R_c = R − G_w ŵ``, the thesis's "R − ŵ" made dimensionally explicit.

Detectability. Offset-free estimation needs the augmented pair detectable: ``n_d ≤ p``,
``rank [[I − A, −B_d], [C, C_d]] = n + n_d`` and ``(A, C)`` detectable (ERRATA). Anything else
is refused with a ValueError that says which test failed and the ranks found and needed.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import (
    FloatArray,
    as_matrix,
    as_vector,
    filter_dare,
    spectral_radius,
)

#: Modes with |λ| ≥ this are tested for observability (PBH) in the detectability check.
_MARGINAL_MODULUS = 1.0 - 1e-9


class DisturbanceEstimate(NamedTuple):
    """State and disturbance estimates at one sample.

    Attributes
    ----------
    x_hat
        State estimate x̂[k|k] (n,), deviations from trim, in the model's state units.
    w_hat
        Disturbance estimate ŵ[k|k] (n_d,), in the units implied by ``B_d`` / ``C_d``.
    """

    x_hat: FloatArray
    w_hat: FloatArray


def detectability_error(A: FloatArray, C: FloatArray, B_d: FloatArray,
                        C_d: FloatArray) -> str | None:
    """Return why the disturbance-augmented pair is not detectable, or None when it is.

    Parameters
    ----------
    A, C
        Discrete plant transition (n×n) and output (p×n) matrices.
    B_d, C_d
        Disturbance input (n×n_d) and output (p×n_d) matrices.

    Returns
    -------
    str or None
        A sentence naming the failed test with the rank found and the rank needed.
    """
    n, n_d, p = A.shape[0], B_d.shape[1], C.shape[0]
    if n_d > p:
        return f"n_d = {n_d} disturbances exceed the p = {p} measurements (needs n_d ≤ p)"
    block = np.block([[np.eye(n) - A, -B_d], [C, C_d]])
    rank = int(np.linalg.matrix_rank(block))
    if rank < n + n_d:
        return (f"rank [[I − A, −B_d], [C, C_d]] = {rank}, needs n + n_d = {n + n_d}: the "
                "disturbance cannot be told apart from the plant's own steady state (an output "
                "disturbance on a plant with an integrating state fails this test)")
    for lam in np.linalg.eigvals(A):
        if abs(lam) >= _MARGINAL_MODULUS:
            pbh = np.vstack([lam * np.eye(n) - A, C.astype(complex)])
            rank = int(np.linalg.matrix_rank(pbh))
            if rank < n:
                return (f"(A, C) is not detectable: the mode λ = {lam:.6g} (|λ| ≥ 1) has "
                        f"rank [[λI − A], [C]] = {rank}, needs n = {n}")
    return None


class DisturbanceObserver:
    """Steady-state Kalman observer of the disturbance-augmented model (thesis §2.6).

    Parameters
    ----------
    A, B, C
        Discrete plant (n×n, n×m, p×n) at the controller's sampling time, deviations from trim.
    B_d, C_d
        Disturbance input (n×n_d) and output (p×n_d) matrices; zeros where w does not enter.
    Q_x, Q_w
        Process-noise covariance of the states (n×n) and of the disturbance random walk
        (n_d×n_d, positive definite: it sets how fast ŵ follows w).
    R_v
        Measurement-noise covariance (p×p, positive definite).
    H
        CV selector on the outputs (r×p), ``z = H y`` as in the model library; needed only for
        :meth:`corrected_setpoint`.
    feedback_gain
        State-feedback gain K (m×n) of the controller the setpoint is corrected for
        (``u = −K x + …``); ``None`` means open loop (K = 0), which needs ``I − A`` invertible.
    x0, w0
        Prior estimates for the first sample, x̂[0|−1] (n,) and ŵ[0|−1] (n_d,); zeros if omitted.

    Raises
    ------
    ValueError
        On a shape mismatch, or when the augmented model is not detectable (the message names
        the rank found and the rank needed).

    Attributes
    ----------
    A_aug, B_aug, C_aug, Q_aug
        The augmented model Ã, B̃, C̃ and Q̃ of eq. (44)–(46).
    L
        Predictor gain of eq. (48), ((n + n_d)×p); ``K_x = L[:n]``, ``K_w = L[n:]``.
    M
        Current-estimate gain, ``L = Ã M``.
    P
        DARE solution (47), the prior error covariance.
    dare_residual
        Relative residual of (47) at ``P``.
    error_spectral_radius
        ρ(Ã − L C̃), the decay rate per sample of the estimation error (< 1).
    disturbance_to_cv
        ``G_w`` (r×n_d) of the setpoint correction, or ``None`` without ``H``.
    """

    def __init__(
        self,
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        C: npt.ArrayLike,
        B_d: npt.ArrayLike,
        C_d: npt.ArrayLike,
        *,
        Q_x: npt.ArrayLike,
        Q_w: npt.ArrayLike,
        R_v: npt.ArrayLike,
        H: npt.ArrayLike | None = None,
        feedback_gain: npt.ArrayLike | None = None,
        x0: npt.ArrayLike | None = None,
        w0: npt.ArrayLike | None = None,
    ) -> None:
        A_ = as_matrix(A, "A", (None, None))
        n = A_.shape[0]
        B_ = as_matrix(B, "B", (n, None))
        C_ = as_matrix(C, "C", (None, n))
        p, m = C_.shape[0], B_.shape[1]
        Bd = as_matrix(B_d, "B_d", (n, None))
        n_d = Bd.shape[1]
        Cd = as_matrix(C_d, "C_d", (p, n_d))
        reason = detectability_error(A_, C_, Bd, Cd)
        if reason is not None:
            raise ValueError(f"disturbance augmentation refused: {reason}")
        self.n, self.m, self.p, self.n_d = n, m, p, n_d
        self.A, self.B, self.C, self.B_d, self.C_d = A_, B_, C_, Bd, Cd
        self.A_aug = np.block([[A_, Bd], [np.zeros((n_d, n)), np.eye(n_d)]])
        self.B_aug = np.vstack([B_, np.zeros((n_d, m))])
        self.C_aug = np.hstack([C_, Cd])
        self.Q_aug = np.block([
            [as_matrix(Q_x, "Q_x", (n, n)), np.zeros((n, n_d))],
            [np.zeros((n_d, n)), as_matrix(Q_w, "Q_w", (n_d, n_d))],
        ])
        dare = filter_dare(self.A_aug, self.C_aug, self.Q_aug, as_matrix(R_v, "R_v", (p, p)))
        self.L, self.M, self.P, self.dare_residual = dare
        self.error_spectral_radius = spectral_radius(self.A_aug - self.L @ self.C_aug)
        self.disturbance_to_cv = (None if H is None
                                  else self._disturbance_to_cv(H, feedback_gain))
        self._z0 = np.concatenate([
            np.zeros(n) if x0 is None else as_vector(x0, "x0", n),
            np.zeros(n_d) if w0 is None else as_vector(w0, "w0", n_d),
        ])
        self.reset()

    @property
    def K_x(self) -> FloatArray:
        """State part of the predictor gain, ``K^x`` of eq. (42) (n×p)."""
        return self.L[: self.n]

    @property
    def K_w(self) -> FloatArray:
        """Disturbance part of the predictor gain, ``K^w`` of eq. (43) (n_d×p)."""
        return self.L[self.n:]

    @property
    def x_hat(self) -> FloatArray:
        """Latest state estimate x̂[k|k] (the prior before the first update)."""
        return self._z[: self.n].copy()

    @property
    def w_hat(self) -> FloatArray:
        """Latest disturbance estimate ŵ[k|k] (the prior before the first update)."""
        return self._z[self.n:].copy()

    def reset(self) -> None:
        """Return to the prior estimates ``x0``, ``w0``; the next :meth:`step` is a first call."""
        self._z = self._z0.copy()
        self._first = True

    def update(self, y: npt.ArrayLike) -> DisturbanceEstimate:
        """Apply the measurement update with ``y[k]`` (p,) to the stored prior ẑ[k|k−1]."""
        y_ = as_vector(y, "y", self.p)
        self._z = self._z + self.M @ (y_ - self.C_aug @ self._z)
        return DisturbanceEstimate(self.x_hat, self.w_hat)

    def predict(self, u: npt.ArrayLike) -> FloatArray:
        """Advance the estimate with the input ``u[k]`` (m,) applied until the next sample.

        Returns the prior ẑ[k+1|k] = Ã ẑ[k|k] + B̃ u[k] ((n + n_d),), which is also stored.
        """
        u_ = as_vector(u, "u", self.m)
        self._z = self.A_aug @ self._z + self.B_aug @ u_
        return self._z.copy()

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> DisturbanceEstimate:
        """Run one controller step: time update with ``u_prev``, then measurement update with y.

        Parameters
        ----------
        y
            Measurement y[k] (p,) taken at this sample, deviations from trim.
        u_prev
            Input u[k−1] (m,) applied since the previous sample (deviation from trim). It is
            ignored on the first call after construction or :meth:`reset`, whose prior is
            ``(x0, w0)``.

        Returns
        -------
        DisturbanceEstimate
            x̂[k|k] and ŵ[k|k], for the controller at this sample.
        """
        if self._first:
            self._first = False
        else:
            self.predict(u_prev)
        return self.update(y)

    def corrected_setpoint(self, setpoint: npt.ArrayLike,
                           w_hat: npt.ArrayLike | None = None) -> FloatArray:
        """Return the setpoint corrected for the disturbance, ``R_c = R − G_w ŵ`` (eq. 49).

        Parameters
        ----------
        setpoint
            CV setpoint R (r,), deviations from trim in the CVs' units.
        w_hat
            Disturbance estimate (n_d,); the latest ŵ when omitted.

        Returns
        -------
        FloatArray
            The setpoint to hand a controller that tracks ``H C x`` on the nominal model, so
            that the measured CVs ``H y`` settle at R despite the constant disturbance.

        Raises
        ------
        ValueError
            When the observer was built without ``H``.
        """
        if self.disturbance_to_cv is None:
            raise ValueError("corrected_setpoint needs the CV selector H at construction")
        r = self.disturbance_to_cv.shape[0]
        w = self.w_hat if w_hat is None else as_vector(w_hat, "w_hat", self.n_d)
        return as_vector(setpoint, "setpoint", r) - self.disturbance_to_cv @ w

    def _disturbance_to_cv(self, H: npt.ArrayLike,
                           feedback_gain: npt.ArrayLike | None) -> FloatArray:
        """Return ``G_w = H C_d + H C (I − A + B K)⁻¹ B_d`` (see the module docstring)."""
        H_ = as_matrix(H, "H", (None, self.p))
        K = (np.zeros((self.m, self.n)) if feedback_gain is None
             else as_matrix(feedback_gain, "feedback_gain", (self.m, self.n)))
        gain = H_ @ self.C_d
        if np.any(self.B_d):
            closed = np.eye(self.n) - self.A + self.B @ K
            if np.linalg.cond(closed) > 1e12:
                raise ValueError(
                    "I − A + B K is singular: the plant has an integrating mode the feedback "
                    "gain leaves open, so a state disturbance has no steady state; pass the "
                    "controller's feedback_gain")
            gain = gain + H_ @ self.C @ np.linalg.solve(closed, self.B_d)
        return gain
