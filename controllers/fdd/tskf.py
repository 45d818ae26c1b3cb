"""Two-stage Kalman filter for actuator loss of effectiveness, and its augmented-state twin.

Model (TSKF.md, the thesis's parametrisation, deviations from trim, discrete time at dT)::

    x[k+1] = A x[k] + B u[k] + E_k f[k] + wˣ,   E_k = B diag(u[k])   (so B_f = B (I + diag f))
    f[k+1] = f[k] + wᶠ,                         y[k] = C x[k] + v,

with covariances Qˣ, Qᶠ, R. :class:`TwoStageKalmanFilter` follows TSKF.md equation by
equation (coupling V, bias-free filter x̃, P̃ˣ, fault filter f̂, Pᶠ, start V₀ = 0);
:class:`AugmentedKalmanFilter` is the plain Kalman filter of ``[x; f]`` with
``A_aug = [[A, E_k], [0, I]]``. The two are algebraically the same filter: the tests check that
they agree to ~1e-12.

Forgetting factor (Kim, Lee & Park 2006): with ``forgetting`` λ ∈ (0, 1] the fault covariance
is inflated in the prediction, ``Pᶠ₋ = Pᶠ / λ + Qᶠ``, so the filter keeps following a fault
that changes; λ = 1 is the plain filter. The augmented filter applies the same inflation to its
fault block only, which keeps the two equal.

Covariance updates are the standard ``(I − K C) P₋`` of TSKF.md, symmetrised after each update:
on the generic longitudinal model the antisymmetric rounding error of that form grows about
3× per sample (unsymmetrised, the two filters' f̂ differ by 1e-6 after 25 samples of a
random-input run and the covariances soon after lose all meaning); symmetrised, they agree to
~4e-15 over 200 samples.

Both filters report f̂ clipped to [−1, 0] (``loe``); their internal f̂ is not clipped.
Calling convention: :meth:`~TwoStageKalmanFilter.step` (y[k], u[k−1]) predicts with u[k−1]
and updates with y[k], so the estimate uses the measurement of this sample.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import FloatArray, as_matrix, as_vector
from controllers.fdd.estimator import FaultEstimate


class _FilterSetup:
    """Checked model, covariances and initial values shared by both filters."""

    def __init__(self, A: npt.ArrayLike, B: npt.ArrayLike, C: npt.ArrayLike,
                 Q_x: npt.ArrayLike, Q_f: npt.ArrayLike, R: npt.ArrayLike,
                 x0: npt.ArrayLike | None, f0: npt.ArrayLike | None,
                 P_x0: npt.ArrayLike | None, P_f0: npt.ArrayLike | None,
                 forgetting: float) -> None:
        self.A = as_matrix(A, "A", (None, None))
        n = self.A.shape[0]
        self.B = as_matrix(B, "B", (n, None))
        self.C = as_matrix(C, "C", (None, n))
        m, p = self.B.shape[1], self.C.shape[0]
        self.n, self.m, self.p = n, m, p
        self.Q_x = as_matrix(Q_x, "Q_x", (n, n))
        self.Q_f = as_matrix(Q_f, "Q_f", (m, m))
        self.R = as_matrix(R, "R", (p, p))
        self.x0 = np.zeros(n) if x0 is None else as_vector(x0, "x0", n)
        self.f0 = np.zeros(m) if f0 is None else as_vector(f0, "f0", m)
        self.P_x0 = self.Q_x.copy() if P_x0 is None else as_matrix(P_x0, "P_x0", (n, n))
        self.P_f0 = 0.25 * np.eye(m) if P_f0 is None else as_matrix(P_f0, "P_f0", (m, m))
        if not 0.0 < forgetting <= 1.0:
            raise ValueError(f"forgetting must lie in (0, 1], got {forgetting}")
        self.forgetting = float(forgetting)


class TwoStageKalmanFilter:
    """Two-stage Kalman filter of states and actuator LOE, exactly as TSKF.md.

    Parameters
    ----------
    A, B, C
        Discrete model (n×n, n×m, p×n) at dT, deviations from trim.
    Q_x, Q_f, R
        Covariances of the state noise (n×n), the fault random walk (m×m) and the measurement
        noise (p×p, positive definite).
    x0, f0
        Prior estimates for the first sample (zeros if omitted): states (n,), LOE (m,).
    P_x0, P_f0
        Their covariances; default ``Q_x`` and 0.25·I (a standard deviation of 0.5 on f).
    forgetting
        λ ∈ (0, 1]; ``Pᶠ₋ = Pᶠ / λ + Qᶠ``.
    input_offset
        Operating point u₀ (m,) of the inputs, when the LOE scales the *absolute* input: the
        model becomes x⁺ = A x + B u + B diag(u₀ + u) f (the fault also scales the trim part,
        as JSBSim's effectiveness does); default 0, the model of TSKF.md.
    """

    def __init__(
        self,
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        C: npt.ArrayLike,
        *,
        Q_x: npt.ArrayLike,
        Q_f: npt.ArrayLike,
        R: npt.ArrayLike,
        x0: npt.ArrayLike | None = None,
        f0: npt.ArrayLike | None = None,
        P_x0: npt.ArrayLike | None = None,
        P_f0: npt.ArrayLike | None = None,
        forgetting: float = 1.0,
        input_offset: npt.ArrayLike | None = None,
    ) -> None:
        self._s = _FilterSetup(A, B, C, Q_x, Q_f, R, x0, f0, P_x0, P_f0, forgetting)
        self.n, self.m, self.p = self._s.n, self._s.m, self._s.p
        off = np.zeros(self.m) if input_offset is None else np.asarray(input_offset, float)
        if off.shape != (self.m,) or not np.all(np.isfinite(off)):
            raise ValueError(f"input_offset must be {self.m} finite values, got {off!r}")
        self._offset = off
        self._I_n, self._I_m = np.eye(self.n), np.eye(self.m)
        self.reset()

    def reset(self) -> None:
        """Return to the priors; the next :meth:`step` is a first call."""
        s = self._s
        # Prior quantities at sample 0 (V₀ = 0), as if produced by a prediction.
        self._x_tilde_m = s.x0.copy()
        self._Px_tilde_m = s.P_x0.copy()
        self._V_m = np.zeros((s.n, s.m))
        self._Pf_m = s.P_f0.copy()
        self._f = s.f0.copy()
        self._x_tilde, self._Px_tilde = s.x0.copy(), s.P_x0.copy()
        self._V, self._Pf = np.zeros((s.n, s.m)), s.P_f0.copy()
        self._first = True
        self._u_prev = np.zeros(s.m)

    # ------------------------------------------------------------------ recursion
    def predict(self, u: npt.ArrayLike) -> None:
        """Coupling and prediction with the input u[k] (m,) applied until the next sample."""
        s = self._s
        u_ = np.asarray(u, dtype=float)
        W = s.A @ self._V + s.B * (u_ + self._offset)  # A V + B diag(u₀ + u)
        Pf = self._Pf
        Pf_m = Pf / s.forgetting + s.Q_f
        WPf = W @ Pf
        V_m = np.linalg.solve(Pf_m, WPf.T).T  # W Pᶠ (Pᶠ₋)⁻¹ (Pᶠ₋ symmetric)
        self._Px_tilde_m = (s.A @ self._Px_tilde @ s.A.T + s.Q_x + WPf @ W.T
                            - V_m @ Pf_m @ V_m.T)
        self._x_tilde_m = s.A @ self._x_tilde + s.B @ u_ + (W - V_m) @ self._f
        self._V_m, self._Pf_m = V_m, Pf_m
        self._u_prev = u_.copy()

    def update(self, y: npt.ArrayLike) -> None:
        """Bias-free update, fault update and coupling update with the measurement y[k] (p,)."""
        s = self._s
        y_ = np.asarray(y, dtype=float)
        Px_m, V_m, Pf_m = self._Px_tilde_m, self._V_m, self._Pf_m
        r = y_ - s.C @ self._x_tilde_m
        PxCt = Px_m @ s.C.T
        S = s.C @ PxCt + s.R
        Kx = np.linalg.solve(S, PxCt.T).T  # P̃ˣ₋ Cᵀ S⁻¹
        self._x_tilde = self._x_tilde_m + Kx @ r
        Px = (self._I_n - Kx @ s.C) @ Px_m
        self._Px_tilde = 0.5 * (Px + Px.T)  # see the module docstring: symmetrised
        H = s.C @ V_m
        PfHt = Pf_m @ H.T
        Kf = np.linalg.solve(H @ PfHt + S, PfHt.T).T
        self._f = self._f + Kf @ (r - H @ self._f)
        Pf = (self._I_m - Kf @ H) @ Pf_m
        self._Pf = 0.5 * (Pf + Pf.T)
        self._V = V_m - Kx @ H

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> FaultEstimate:
        """Predict with u[k−1] (not on the first call), update with y[k], return the estimate."""
        if self._first:
            self._first = False
        else:
            self.predict(u_prev)
        self.update(y)
        loe = self.loe
        off = self._offset
        return FaultEstimate(self.x_hat, loe, np.zeros(self.m, dtype=bool),
                             (1.0 + loe) * (self._u_prev + off) - off)

    # ------------------------------------------------------------------ estimates
    @property
    def x_hat(self) -> FloatArray:
        """State estimate x̂ = x̃ + V f̂ (n,)."""
        return self._x_tilde + self._V @ self._f

    @property
    def f_hat(self) -> FloatArray:
        """Unclipped fault estimate f̂ (m,)."""
        return self._f.copy()

    @property
    def loe(self) -> FloatArray:
        """Fault estimate clipped to [−1, 0] (m,)."""
        return np.clip(self._f, -1.0, 0.0)

    @property
    def P_x(self) -> FloatArray:
        """State error covariance Pˣ = P̃ˣ + V Pᶠ Vᵀ (n×n)."""
        return self._Px_tilde + self._V @ self._Pf @ self._V.T

    @property
    def P_f(self) -> FloatArray:
        """Fault error covariance Pᶠ (m×m)."""
        return self._Pf.copy()


class AugmentedKalmanFilter:
    """Kalman filter of the augmented state ``[x; f]`` for the same model (the reference).

    Parameters are those of :class:`TwoStageKalmanFilter`; the prior covariance of ``[x; f]``
    is ``blkdiag(P_x0, P_f0)`` (the TSKF's start V₀ = 0).
    """

    def __init__(
        self,
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        C: npt.ArrayLike,
        *,
        Q_x: npt.ArrayLike,
        Q_f: npt.ArrayLike,
        R: npt.ArrayLike,
        x0: npt.ArrayLike | None = None,
        f0: npt.ArrayLike | None = None,
        P_x0: npt.ArrayLike | None = None,
        P_f0: npt.ArrayLike | None = None,
        forgetting: float = 1.0,
    ) -> None:
        s = _FilterSetup(A, B, C, Q_x, Q_f, R, x0, f0, P_x0, P_f0, forgetting)
        self._s = s
        self.n, self.m, self.p = s.n, s.m, s.p
        n, m = s.n, s.m
        self._Q = np.block([[s.Q_x, np.zeros((n, m))], [np.zeros((m, n)), s.Q_f]])
        self._C = np.hstack([s.C, np.zeros((s.p, m))])
        self._A = np.block([[s.A, np.zeros((n, m))], [np.zeros((m, n)), np.eye(m)]])
        self.reset()

    def reset(self) -> None:
        """Return to the priors; the next :meth:`step` is a first call."""
        s = self._s
        self._z = np.concatenate([s.x0, s.f0])
        self._P = np.block([[s.P_x0, np.zeros((s.n, s.m))], [np.zeros((s.m, s.n)), s.P_f0]])
        self._first = True
        self._u_prev = np.zeros(s.m)

    def predict(self, u: npt.ArrayLike) -> None:
        """Time update with u[k] (m,): ``A_aug = [[A, B diag(u)], [0, I]]``."""
        s, n = self._s, self.n
        u_ = np.asarray(u, dtype=float)
        A_aug = self._A.copy()
        A_aug[:n, n:] = s.B * u_
        P_ff = self._P[n:, n:].copy()
        self._z = A_aug @ self._z
        self._z[:n] += s.B @ u_
        self._P = A_aug @ self._P @ A_aug.T + self._Q
        if s.forgetting != 1.0:
            self._P[n:, n:] += (1.0 / s.forgetting - 1.0) * P_ff
        self._u_prev = u_.copy()

    def update(self, y: npt.ArrayLike) -> None:
        """Measurement update with y[k] (p,)."""
        C = self._C
        PCt = self._P @ C.T
        S = C @ PCt + self._s.R
        K = np.linalg.solve(S, PCt.T).T
        self._z = self._z + K @ (np.asarray(y, dtype=float) - C @ self._z)
        P = (np.eye(self.n + self.m) - K @ C) @ self._P
        self._P = 0.5 * (P + P.T)

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> FaultEstimate:
        """Predict with u[k−1] (not on the first call), update with y[k], return the estimate."""
        if self._first:
            self._first = False
        else:
            self.predict(u_prev)
        self.update(y)
        loe = self.loe
        return FaultEstimate(self.x_hat, loe, np.zeros(self.m, dtype=bool),
                             (1.0 + loe) * self._u_prev)

    @property
    def x_hat(self) -> FloatArray:
        """State estimate (n,)."""
        return self._z[: self.n].copy()

    @property
    def f_hat(self) -> FloatArray:
        """Unclipped fault estimate (m,)."""
        return self._z[self.n:].copy()

    @property
    def loe(self) -> FloatArray:
        """Fault estimate clipped to [−1, 0] (m,)."""
        return np.clip(self._z[self.n:], -1.0, 0.0)

    @property
    def P_x(self) -> FloatArray:
        """State error covariance (n×n)."""
        return self._P[: self.n, : self.n].copy()

    @property
    def P_f(self) -> FloatArray:
        """Fault error covariance (m×m)."""
        return self._P[self.n:, self.n:].copy()
