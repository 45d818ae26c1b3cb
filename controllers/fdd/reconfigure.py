"""Reconfiguration of the efficient MPC's unconstrained input (thesis §3.3, eq. 58).

Eq. (58) adds to the unconstrained solution ``K E`` the part of the previous applied input that
the actuator failed to deliver::

    u = u_unc + (u_prev − û_f),

applied *before* the constraints (a faulty actuator keeps its position and rate limits). Under a
constant LOE f (û_f = (1 + f) u_prev) this is the recursion ``u[k] = u_unc[k] − f u[k−1]``: for
|f| < 1 and a steady u_unc its fixed point is ``(1 + f) u = u_unc``, the effective input equals
the nominal controller's command, reached geometrically at rate |f| per sample (slowly for large
faults: 0.75ᵏ at f = −0.75).

Alternatives, documented and available:

- :func:`reconfigured_input_from_loe` uses the LOE estimate f̂ in place of the raw effective-
  input estimate, ``u = u_unc − f̂ u_prev`` (the same recursion with the smoothed estimate).
- :func:`scaled_input` divides by the estimated effectiveness, ``u = u_unc / (1 + f̂)``: the
  fixed point of eq. (58) reached in one step and independent of the previous input. It needs a
  floor on ``1 + f̂`` (a dead actuator cannot be compensated) and, on a plant whose inputs are
  deviations from trim, scales only the deviation.

Eq. (58) stays the default because it is the thesis's and because it works with û_f directly,
without waiting for the windowed LOE estimate; the scaled form is the better-founded one once f̂ is
settled (exact inversion of B (I + diag f) rather than a fixed-point iteration).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from controllers.fdd._common import FloatArray

Reconfiguration = Literal["off", "eq58", "eq58_loe", "scaled"]
"""The reconfiguration setting of an MPC: none, eq. (58) with û_f, with f̂, or 1/(1 + f̂)."""


def reconfigured_input(u_unconstrained: npt.ArrayLike, u_prev: npt.ArrayLike,
                       u_f_hat: npt.ArrayLike) -> FloatArray:
    """Return eq. (58): ``u_unc + (u_prev − û_f)``.

    Parameters
    ----------
    u_unconstrained
        Unconstrained MPC solution K E (m,), deviation from trim.
    u_prev
        Input applied at the previous sample (m,), deviation from trim.
    u_f_hat
        Estimated effective part of ``u_prev`` (m,), from the observer bank.

    Returns
    -------
    FloatArray
        The reconfigured unconstrained input (m,); the caller applies the constraints after.
    """
    return (np.asarray(u_unconstrained, dtype=float)
            + (np.asarray(u_prev, dtype=float) - np.asarray(u_f_hat, dtype=float)))


def reconfigured_input_from_loe(u_unconstrained: npt.ArrayLike, u_prev: npt.ArrayLike,
                                loe_hat: npt.ArrayLike) -> FloatArray:
    """Return eq. (58) with û_f = (1 + f̂) u_prev: ``u_unc − f̂ u_prev``.

    Parameters
    ----------
    u_unconstrained, u_prev
        As in :func:`reconfigured_input`.
    loe_hat
        LOE estimates f̂ (m,) in [−1, 0].
    """
    return (np.asarray(u_unconstrained, dtype=float)
            - np.asarray(loe_hat, dtype=float) * np.asarray(u_prev, dtype=float))


def scaled_input(u_unconstrained: npt.ArrayLike, loe_hat: npt.ArrayLike, *,
                 min_effectiveness: float = 0.1) -> FloatArray:
    """Return ``u_unc / max(1 + f̂, min_effectiveness)``, the one-step inversion of the LOE.

    Parameters
    ----------
    u_unconstrained
        Unconstrained MPC solution (m,), deviation from trim.
    loe_hat
        LOE estimates f̂ (m,) in [−1, 0].
    min_effectiveness
        Floor on the estimated effectiveness 1 + f̂, in (0, 1]: bounds the gain at 1/floor.
    """
    if not 0.0 < min_effectiveness <= 1.0:
        raise ValueError(f"min_effectiveness must lie in (0, 1], got {min_effectiveness}")
    effectiveness = np.maximum(1.0 + np.asarray(loe_hat, dtype=float), min_effectiveness)
    return np.asarray(u_unconstrained, dtype=float) / effectiveness


def reconfigure(method: Reconfiguration, u_unconstrained: npt.ArrayLike, *,
                u_prev: npt.ArrayLike, u_f_hat: npt.ArrayLike,
                loe_hat: npt.ArrayLike) -> FloatArray:
    """Apply the reconfiguration ``method`` to the unconstrained input (before the constraints).

    Parameters
    ----------
    method
        ``"off"`` (return ``u_unconstrained``), ``"eq58"`` (:func:`reconfigured_input`),
        ``"eq58_loe"`` (:func:`reconfigured_input_from_loe`) or ``"scaled"``
        (:func:`scaled_input` with its default floor).
    u_unconstrained
        Unconstrained MPC solution (m,), deviation from trim.
    u_prev, u_f_hat, loe_hat
        Previous applied input, its estimated effective part and the LOE estimates (m,).

    Returns
    -------
    FloatArray
        The (reconfigured) unconstrained input (m,).
    """
    if method == "off":
        return np.asarray(u_unconstrained, dtype=float).copy()
    if method == "eq58":
        return reconfigured_input(u_unconstrained, u_prev, u_f_hat)
    if method == "eq58_loe":
        return reconfigured_input_from_loe(u_unconstrained, u_prev, loe_hat)
    if method == "scaled":
        return scaled_input(u_unconstrained, loe_hat)
    raise ValueError(f"unknown reconfiguration {method!r}; "
                     "expected 'off', 'eq58', 'eq58_loe' or 'scaled'")
