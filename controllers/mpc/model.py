"""Zero-order-hold discretisation without inverting A_c (ERRATA, eq. 14).

expm([[A_c, B_c], [0, 0]] · τ) = [[φ(τ), Γ(τ)], [0, I]] with φ(τ) = e^{A_c τ} and
Γ(τ) = ∫₀^τ e^{A_c s} ds · B_c, which equals A_c⁻¹ (φ − I) B_c when A_c is invertible but also
exists for the F-16 models' pure integrators (zero eigenvalues).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.linalg

from controllers.qp.types import FloatArray


def transition(
    A_c: npt.ArrayLike, B_c: npt.ArrayLike, tau_s: float
) -> tuple[FloatArray, FloatArray]:
    """φ(τ) and Γ(τ) from the block exponential.

    Parameters
    ----------
    A_c : array_like
        Continuous state matrix, shape (n, n).
    B_c : array_like
        Continuous input matrix, shape (n, m).
    tau_s : float
        Interval τ ≥ 0 in seconds.

    Returns
    -------
    phi : FloatArray
        e^{A_c τ}, shape (n, n).
    gamma : FloatArray
        ∫₀^τ e^{A_c s} ds B_c, shape (n, m).
    """
    A = np.array(A_c, dtype=np.float64, ndmin=2)
    n = A.shape[0]
    B = np.array(B_c, dtype=np.float64).reshape(n, -1)
    if A.shape != (n, n):
        raise ValueError(f"A_c must be square, got shape {A.shape}")
    if not tau_s >= 0.0:
        raise ValueError(f"tau_s must be ≥ 0, got {tau_s}")
    m = B.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n] = A
    block[:n, n:] = B
    expo = scipy.linalg.expm(block * tau_s)
    return expo[:n, :n], expo[:n, n:]


def discretize(A_c: npt.ArrayLike, B_c: npt.ArrayLike, dT: float) -> tuple[FloatArray, FloatArray]:
    """Zero-order-hold discrete (A, B) at sampling time dT in seconds."""
    if not dT > 0.0:
        raise ValueError(f"dT must be positive, got {dT}")
    return transition(A_c, B_c, dT)


def symmetric_positive_definite(name: str, value: npt.ArrayLike, size: int) -> FloatArray:
    """Validate a weight matrix: shape (size, size), symmetric, positive definite.

    Raises
    ------
    ValueError
        Naming ``name`` when the check fails.
    """
    W = np.array(value, dtype=np.float64, ndmin=2)
    if W.shape != (size, size):
        raise ValueError(f"{name} has shape {W.shape}, expected {(size, size)}")
    if not np.allclose(W, W.T) or np.min(np.linalg.eigvalsh(0.5 * (W + W.T))) <= 0.0:
        raise ValueError(f"{name} must be symmetric positive definite")
    return 0.5 * (W + W.T)
