"""LQR and LQI state feedback: the unconstrained baseline the MPC controllers are compared with.

Plain numpy/scipy: arrays in, arrays out. The gains come from scipy's Riccati solvers; every
function works on deviations from trim, and the caller adds the trim inputs.

Conventions: the feedback is ``u = -K x``. Continuous: ``K = R⁻¹ Bᵀ P`` with
``AᵀP + PA − PBR⁻¹BᵀP + Q = 0``. Discrete: ``K = (R + BᵀPB)⁻¹ BᵀPA`` with
``P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.linalg


class LQRGain(NamedTuple):
    """Gain and Riccati solution of an LQR problem (unpacks as ``K, P``).

    Attributes
    ----------
    K
        State-feedback gain (m×n) for ``u = -K x``.
    P
        Stabilising solution of the Riccati equation (n×n, symmetric).
    """

    K: np.ndarray
    P: np.ndarray


def lqr_continuous(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> LQRGain:
    """Return the continuous-time LQR gain for ``x' = A x + B u``.

    Minimises ``∫ xᵀQx + uᵀRu dt``.

    Parameters
    ----------
    A, B
        System matrices (n×n, n×m).
    Q, R
        State weight (n×n, symmetric positive semidefinite) and input weight (m×m, symmetric
        positive definite).

    Returns
    -------
    LQRGain
        ``K = R⁻¹BᵀP`` and ``P``.
    """
    A, B, Q, R = _check(A, B, Q, R)
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    P = 0.5 * (P + P.T)
    K = np.linalg.solve(R, B.T @ P)
    return LQRGain(K=K, P=P)


def lqr_discrete(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> LQRGain:
    """Return the discrete-time LQR gain for ``x[k+1] = A x[k] + B u[k]``.

    Minimises ``Σ x[k]ᵀQx[k] + u[k]ᵀRu[k]``.

    Parameters
    ----------
    A, B
        Discrete system matrices (n×n, n×m).
    Q, R
        State weight (n×n, symmetric positive semidefinite) and input weight (m×m, symmetric
        positive definite).

    Returns
    -------
    LQRGain
        ``K = (R + BᵀPB)⁻¹BᵀPA`` and ``P``.
    """
    A, B, Q, R = _check(A, B, Q, R)
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    P = 0.5 * (P + P.T)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    return LQRGain(K=K, P=P)


class LQRController:
    """Discrete LQR tracking of controlled variables, with optional integral action (LQI).

    The CVs are ``z = Hc x``. For a reference ``z_ref`` the steady state ``(x_ss, u_ss)`` solves
    ``[[A − I, B], [Hc, 0]] [x_ss; u_ss] = [0; z_ref]`` (least squares, minimum norm, when the
    system is not square), and the law is

        ``u = u_ss − Kx (x − x_ss) − Ki ξ``,   ``ξ[k+1] = ξ[k] + dT (Hc_i x[k] − z_ref_i)``,

    where ``ξ`` integrates the error of the CVs listed in ``integral_cvs``. ``[Kx, Ki]`` is the
    discrete LQR gain of the model augmented with those integrators, with weight
    ``blkdiag(Q, Q_i)``. The feedforward alone tracks a constant reference on the design model;
    the integrators remove the steady-state error left by model error or constant disturbances.
    There is no anti-windup: the caller limits the inputs.

    Parameters
    ----------
    A, B
        Discrete model at ``dt_s`` (n×n, n×m), deviations from trim.
    Hc
        CV selector (r×n): ``z = Hc x``.
    Q, R
        State weight (n×n) and input weight (m×m).
    dt_s
        Sampling time dT in seconds (the integrators' step).
    integral_cvs
        Indices of the CVs (rows of ``Hc``) to integrate; empty for plain LQR.
    Q_i
        Weight of the integrator states (len(integral_cvs) square); required with integrators.
    """

    def __init__(
        self,
        A: np.ndarray,
        B: np.ndarray,
        Hc: np.ndarray,
        Q: np.ndarray,
        R: np.ndarray,
        *,
        dt_s: float,
        integral_cvs: Sequence[int] = (),
        Q_i: np.ndarray | None = None,
    ) -> None:
        A, B, Q, R = _check(A, B, Q, R)
        n, m = B.shape
        Hc = np.atleast_2d(np.asarray(Hc, dtype=float))
        if Hc.shape[1] != n:
            raise ValueError(f"Hc is {Hc.shape}, expected (r, {n})")
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be > 0, got {dt_s}")
        idx = [int(i) for i in integral_cvs]
        if any(not 0 <= i < Hc.shape[0] for i in idx) or len(set(idx)) != len(idx):
            raise ValueError(f"integral_cvs {idx} must be distinct CV indices < {Hc.shape[0]}")
        self.dt_s = float(dt_s)
        self.Hc = Hc
        self.integral_cvs = tuple(idx)
        n_i = len(idx)
        if n_i:
            if Q_i is None:
                raise ValueError("Q_i is required with integral_cvs")
            Q_i = np.atleast_2d(np.asarray(Q_i, dtype=float))
            if Q_i.shape != (n_i, n_i):
                raise ValueError(f"Q_i is {Q_i.shape}, expected {(n_i, n_i)}")
            A_aug = np.block([[A, np.zeros((n, n_i))], [self.dt_s * Hc[idx], np.eye(n_i)]])
            B_aug = np.vstack([B, np.zeros((n_i, m))])
            gain = lqr_discrete(A_aug, B_aug, scipy.linalg.block_diag(Q, Q_i), R)
        else:
            A_aug, B_aug = A, B
            gain = lqr_discrete(A, B, Q, R)
        self.K, self.P = gain
        self.Kx, self.Ki = self.K[:, :n], self.K[:, n:]
        self.A_closed = A_aug - B_aug @ self.K
        # [x_ss; u_ss] = N z_ref: the minimum-norm least-squares solution, precomputed.
        r = Hc.shape[0]
        M = np.block([[A - np.eye(n), B], [Hc, np.zeros((r, m))]])
        self._N = np.linalg.pinv(M)[:, n:]
        self._n = n
        self._xi = np.zeros(n_i)

    def steady_state(self, z_ref_dev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(x_ss, u_ss)`` that hold ``z_ref_dev`` (least squares if it cannot be held)."""
        sol = self._N @ np.atleast_1d(np.asarray(z_ref_dev, dtype=float))
        return sol[: self._n], sol[self._n:]

    def closed_loop_eigenvalues(self) -> np.ndarray:
        """Return the eigenvalues of the (augmented) discrete closed loop ``A − B K``."""
        return np.linalg.eigvals(self.A_closed)

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray) -> np.ndarray:
        """Return the input deviation for state ``x_dev`` and reference ``z_ref_dev``.

        Advances the integrators by one ``dt_s``: call once per sample.
        """
        x = np.asarray(x_dev, dtype=float)
        z_ref = np.atleast_1d(np.asarray(z_ref_dev, dtype=float))
        x_ss, u_ss = self.steady_state(z_ref)
        u = u_ss - self.Kx @ (x - x_ss) - self.Ki @ self._xi
        if self.integral_cvs:
            idx = list(self.integral_cvs)
            self._xi = self._xi + self.dt_s * (self.Hc[idx] @ x - z_ref[idx])
        return u

    def reset(self) -> None:
        """Zero the integrator states."""
        self._xi = np.zeros(len(self.integral_cvs))


def _check(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return the LQR data as float arrays, or raise ValueError on a shape mismatch."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    Q, R = np.atleast_2d(np.asarray(Q, dtype=float)), np.atleast_2d(np.asarray(R, dtype=float))
    if B.ndim == 1:
        B = B[:, None]
    n, m = B.shape
    for label, matrix, shape in (("A", A, (n, n)), ("Q", Q, (n, n)), ("R", R, (m, m))):
        if matrix.shape != shape:
            raise ValueError(f"{label} is {matrix.shape}, expected {shape} for B {B.shape}")
    if not np.allclose(Q, Q.T) or not np.allclose(R, R.T):
        raise ValueError("Q and R must be symmetric")
    return A, B, Q, R
