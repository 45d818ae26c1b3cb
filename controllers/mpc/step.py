"""What both MPCs share per step: the QP with warm start and the failure containment."""

from __future__ import annotations

import math
from enum import Enum
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.mpc.constraints import ActuatorLimits
from controllers.qp import SOLVERS, DualQP, SolverName
from controllers.qp.types import DualResult, DualStatus, FloatArray


class StepMode(Enum):
    """How a step's input was obtained."""

    SOLVED_UNCONSTRAINED = "solved-unconstrained"
    """The unconstrained optimum met the constraints (Algorithm 1, line 11)."""
    SOLVED_QP = "solved-qp"
    """The dual QP converged."""
    FALLBACK = "fallback"
    """The QP did not converge (or gave a non-finite result): nearest admissible input."""


class StepInfo(NamedTuple):
    """Diagnostics of one MPC step (immutable; a named tuple: one is made at every step).

    Attributes
    ----------
    mode : StepMode
        How the input was obtained.
    status : DualStatus or None
        Status of the QP; None when no constraints are configured.
    iterations : int
        Dual iterations (0 for the unconstrained shortcut).
    solve_time_s : float
        Time spent in the QP layer, in seconds.
    u_unconstrained : FloatArray
        The unconstrained optimum (with the reconfiguration term), before constraints.
    box_empty : bool
        Whether the position ∩ rate box was empty (then the rate limit won in the fallback).
    """

    mode: StepMode
    status: DualStatus | None
    iterations: int
    solve_time_s: float
    u_unconstrained: FloatArray
    box_empty: bool = False


class WarmQP:
    """A :class:`~controllers.qp.DualQP` with a registered solver and the previous step's λ.

    Parameters
    ----------
    H : array_like
        QP Hessian (thesis H, or 𝓗 for the integral-action MPC).
    M : array_like
        Constraint map.
    solver : {"hildreth", "pqp", "active_set"}
        Key of :data:`controllers.qp.SOLVERS`.
    options : dict, optional
        Passed to the solver (``tol``, ``max_iter``, …).
    """

    def __init__(
        self,
        H: npt.ArrayLike,
        M: npt.ArrayLike,
        solver: SolverName,
        options: dict[str, Any] | None = None,
    ) -> None:
        if solver not in SOLVERS:
            raise ValueError(f"unknown solver {solver!r}; registered: {sorted(SOLVERS)}")
        self.dual = DualQP(H, M)
        self.solver = SOLVERS[solver]
        self.options = dict(options or {})
        self.lam_prev: FloatArray | None = None

    def solve(self, f: FloatArray, gamma: FloatArray) -> tuple[FloatArray, DualResult, StepMode]:
        """Solve for (f, γ) warm started from the last converged λ; classify the outcome."""
        U, res = self.dual.solve(f, gamma, self.solver.solve_dual, self.lam_prev, **self.options)
        if res.converged and all(map(math.isfinite, U.tolist())):  # small U: no ufunc
            self.lam_prev = res.lam
            # the shortcut: no iteration and λ = 0 (a warm-started active set can need no
            # working-set change on a QP whose constraints bind: that is a solved QP)
            shortcut = res.iterations == 0 and not res.lam.any()
            mode = StepMode.SOLVED_UNCONSTRAINED if shortcut else StepMode.SOLVED_QP
            return U, res, mode
        # keep the last converged λ: a diverged one is no warm start, and a cold start after a
        # fallback costs more than the warm one (measured on the integral-action MPC)
        return U, res, StepMode.FALLBACK

    def reset(self) -> None:
        """Forget the warm start."""
        self.lam_prev = None


def hold(
    u_prev: FloatArray, limits: ActuatorLimits | None, dT: float, u_unc: FloatArray
) -> tuple[FloatArray, StepInfo]:
    """Fallback without a QP (non-finite data): keep u_prev, projected on the box if any."""
    u = np.where(np.isfinite(u_prev), u_prev, 0.0)
    empty = False
    if limits is not None:
        u, empty = limits.nearest_admissible(u, u, dT)
    return u, StepInfo(StepMode.FALLBACK, None, 0, 0.0, u_unc, empty)
