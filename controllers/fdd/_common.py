"""Shared numerics of the fault-estimation package: array checks, the filter DARE, residuals.

The filter (dual) DARE of a pair ``(A, C)`` with process-noise covariance ``Q`` and measurement-
noise covariance ``R`` is

    ``P = A P Aᵀ + Q − A P Cᵀ (C P Cᵀ + R)⁻¹ C P Aᵀ``,

solved as scipy's control DARE of the transposed system (``a = Aᵀ``, ``b = Cᵀ``). Its ``P`` is
the steady-state *prior* covariance, Cov(x[k] − x̂[k|k−1]), and ``L = A P Cᵀ (C P Cᵀ + R)⁻¹``
is the gain of the one-step *predictor* ``x̂[k+1|k] = A x̂[k|k−1] + B u[k] + L (y[k] − C x̂[k|k−1])``.
The gain of the equivalent current (filter) form is ``M = P Cᵀ (C P Cᵀ + R)⁻¹``, ``L = A M``.
"""

from __future__ import annotations

import math
from typing import Any, Final, NamedTuple

import numpy as np
import numpy.typing as npt
import scipy.linalg

FloatArray = npt.NDArray[np.floating[Any]]
"""A float array (float64 in practice; the wider type accepts numpy and scipy results)."""

#: Declared fault types and their codes (the numbers of ``flightsim.sim.faults.FAULT_CODES``),
#: shared by the fault decider and its actuator monitor.
DECISION_CODES: Final[dict[str, int]] = {"none": 0, "loe": 1, "floating": 3, "stuck": 4,
                                         "hard_over": 5}


def cusum_threshold(arl0_samples: float) -> float:
    """Return h = ln(ARL₀): Lorden's bound makes the mean run to a false alarm ≥ ARL₀ samples."""
    if not arl0_samples > 1.0:
        raise ValueError(f"ARL0 must be > 1 sample, got {arl0_samples}")
    return math.log(arl0_samples)


class FilterDARE(NamedTuple):
    """Steady-state Kalman gains of a pair ``(A, C)``.

    Attributes
    ----------
    L
        Predictor gain ``A P Cᵀ (C P Cᵀ + R)⁻¹`` (n×p).
    M
        Filter (measurement-update) gain ``P Cᵀ (C P Cᵀ + R)⁻¹`` (n×p); ``L = A M``.
    P
        Stabilising DARE solution, the prior error covariance (n×n, symmetric).
    residual
        ‖DARE(P)‖_F relative to the sum of the Frobenius norms of its terms.
    """

    L: FloatArray
    M: FloatArray
    P: FloatArray
    residual: float


def as_matrix(value: npt.ArrayLike, name: str, shape: tuple[int | None, int | None]) -> FloatArray:
    """Return ``value`` as a 2-D float array, or raise ValueError naming ``name`` and the shape.

    ``None`` in ``shape`` accepts any size along that axis.
    """
    array = np.array(value, dtype=float, ndmin=2)
    if array.ndim != 2 or any(want is not None and got != want
                              for got, want in zip(array.shape, shape, strict=True)):
        want_text = "×".join("?" if s is None else str(s) for s in shape)
        raise ValueError(f"{name} is {array.shape}, expected {want_text}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} has non-finite entries")
    return array


def as_vector(value: npt.ArrayLike, name: str, size: int) -> FloatArray:
    """Return ``value`` as a 1-D float array of ``size`` entries, or raise ValueError."""
    array = np.array(value, dtype=float).reshape(-1)
    if array.size != size:
        raise ValueError(f"{name} has {array.size} entries, expected {size}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} has non-finite entries")
    return array


def spectral_radius(matrix: FloatArray) -> float:
    """Return the largest eigenvalue modulus of a square matrix."""
    return float(np.max(np.abs(np.linalg.eigvals(matrix)))) if matrix.size else 0.0


def filter_dare(A: FloatArray, C: FloatArray, Q: FloatArray, R: FloatArray) -> FilterDARE:
    """Solve the filter DARE of ``(A, C)`` and return the predictor and filter gains.

    Parameters
    ----------
    A, C
        Discrete transition (n×n) and output (p×n) matrices.
    Q, R
        Process- (n×n, symmetric ≥ 0) and measurement-noise (p×p, symmetric > 0) covariances.

    Returns
    -------
    FilterDARE
        ``L``, ``M``, ``P`` and the relative residual.

    Raises
    ------
    ValueError
        When scipy finds no stabilising solution (``(A, C)`` not detectable, or ``(A, Q^½)`` with
        a unit-circle mode that the noise does not excite).
    """
    try:
        P = scipy.linalg.solve_discrete_are(A.T, C.T, Q, R)
    except (np.linalg.LinAlgError, ValueError) as error:
        raise ValueError(f"the filter DARE has no stabilising solution: {error}") from error
    P = 0.5 * (P + P.T)
    S = C @ P @ C.T + R
    M = np.linalg.solve(S, C @ P).T  # P Cᵀ S⁻¹ (S and P symmetric)
    L = A @ M
    quad = A @ P @ C.T @ np.linalg.solve(S, C @ P @ A.T)
    terms = (A @ P @ A.T, P, quad, Q)
    residual = float(np.linalg.norm(A @ P @ A.T - P - quad + Q)
                     / sum(float(np.linalg.norm(t)) for t in terms))
    return FilterDARE(L=L, M=M, P=P, residual=residual)


def lyapunov_residual(A_cl: FloatArray, P: FloatArray, Q: FloatArray) -> float:
    """Return ‖A_clᵀ P A_cl − P + Q‖_F relative to the sum of the norms of its terms."""
    terms = (A_cl.T @ P @ A_cl, P, Q)
    return float(np.linalg.norm(A_cl.T @ P @ A_cl - P + Q)
                 / sum(float(np.linalg.norm(t)) for t in terms))
