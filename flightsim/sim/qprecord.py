"""Recording the QPs an MPC actually solved, for ``qp-check`` (:func:`flightsim.onerun.record_qps`).

Recording is off in normal runs: nothing here is on the hot path until :func:`install` wraps a
controller's QP object, and then only for that controller. The wrapper sits between the MPC and
its warm-started dual QP (``controllers.mpc.step.WarmQP``): it passes every call through
unchanged (same warm start, same result) and keeps a copy of the problem and of the outcome each
time the QP was really invoked, i.e. not when the unconstrained optimum met the constraints
(Algorithm 1, line 11: the step returns with 0 iterations and nothing is recorded).

Conventions are the thesis's (Appendix A): min Uᵀ H U + 2 fᵀ U subject to M U ≤ γ, λ the
multipliers of that form (λ = 2 z against qpsolvers' z for P = H, q = f). For the efficient MPC
U is the input (deviation from the loop model's trim); for the integral-action MPC it is the
stacked moves ΔU over N_c.

:class:`RecordedQP` is the project's one QP record: ``flightsim.tools.qpcheck`` re-solves lists of
them, and its ``fly_efficient_mpc`` (QPs of an MPC flown on its own model, for tests and
benchmarks) returns them too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from controllers.mpc import StepMode
from controllers.qp.types import DualResult, DualStatus


@dataclass(frozen=True)
class RecordedQP:
    """One QP a controller solved during a run.

    Attributes
    ----------
    run
        Run name, ``<plant>-<controller>``.
    loop
        Loop name (``longitudinal``, ``lateral`` or ``loop``).
    t_s
        Simulated time of the controller step, seconds.
    H
        QP Hessian (thesis H = GᵀQG + R, or 𝓗 for the integral-action MPC), shape (k, k).
    f
        Linear term, shape (k,).
    M
        Constraint map, shape (c, k) (all rows, zero rows of absent bounds included).
    gamma
        Constraint bounds γ(u_prev), shape (c,).
    u_prev
        Previous applied input of the loop, as a deviation from the loop model's trim, (m,).
    U
        The minimiser the controller's dual QP returned (before the MPC's projection onto the
        box), shape (k,); meaningful when ``status`` is ``CONVERGED``. Records made by
        :func:`flightsim.tools.qpcheck.fly_efficient_mpc` hold the input the MPC step returned
        instead (after the projection; the same vector to the solver's tolerance when the QP
        converged).
    status
        The solver's ``controllers.qp.DualStatus`` (``CONVERGED``, ``ITERATION_CAP`` or
        ``INFEASIBLE_SUSPECTED``; ``.name`` and ``.value`` give it as text), or None when the
        step solved no QP (``controllers.mpc.StepInfo.status``; only in records of
        ``fly_efficient_mpc``).
    iterations
        Dual iterations the solver used.
    lam
        Final multipliers λ (thesis convention), shape (c,), or None (the default) if not
        available.
    solver
        The controller's solver (``hildreth`` or ``pqp``; empty when not known).
    controller_type
        ``empc`` (U is the input) or ``impc`` (U is the stacked moves ΔU); empty when not known.
    solve_time_s
        Wall time of the solve in the run, seconds.
    """

    run: str
    loop: str
    t_s: float
    H: np.ndarray
    f: np.ndarray
    M: np.ndarray
    gamma: np.ndarray
    u_prev: np.ndarray
    U: np.ndarray
    status: DualStatus | None
    iterations: int
    lam: np.ndarray | None = None
    solver: str = ""
    controller_type: str = ""
    solve_time_s: float = 0.0


@dataclass
class QPRecorder:
    """Collects :class:`RecordedQP` entries for one run; the controller sets :attr:`t_s`.

    Attributes
    ----------
    run
        Run name written into every entry.
    t_s
        Time of the controller step being computed (set by the Controller).
    records
        What was recorded, in solve order.
    """

    run: str
    t_s: float = 0.0
    records: list[RecordedQP] = field(default_factory=list)


class _SolvesQP(Protocol):
    def solve(self, f: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, DualResult, StepMode]:
        ...

    def reset(self) -> None:
        ...


class RecordingQP:
    """Pass-through wrapper of an MPC's warm-started QP that records each invoked solve.

    Parameters
    ----------
    inner
        The MPC's QP object (``solve(f, gamma) -> (U, DualResult, StepMode)``, ``reset()``).
    recorder
        Where entries go.
    loop, solver, controller_type
        Copied into every entry.
    H, M
        The QP's fixed Hessian and constraint map.
    """

    def __init__(self, inner: _SolvesQP, recorder: QPRecorder, *, loop: str, solver: str,
                 controller_type: str, H: np.ndarray, M: np.ndarray) -> None:
        self.inner = inner
        self.recorder = recorder
        self.loop = loop
        self.solver = solver
        self.controller_type = controller_type
        self.H = np.array(H, dtype=float)
        self.M = np.array(M, dtype=float)
        #: The previous applied input deviation of the step being computed (set by the law).
        self.u_prev = np.zeros(0)

    def solve(self, f: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, DualResult, StepMode]:
        """Solve through the wrapped QP; record the problem when the QP was invoked."""
        U, res, mode = self.inner.solve(f, gamma)
        if mode is not StepMode.SOLVED_UNCONSTRAINED:
            self.recorder.records.append(RecordedQP(
                run=self.recorder.run, loop=self.loop, t_s=self.recorder.t_s, H=self.H,
                f=np.array(f, dtype=float), M=self.M, gamma=np.array(gamma, dtype=float),
                u_prev=self.u_prev.copy(), U=np.array(U, dtype=float), status=res.status,
                iterations=int(res.iterations), lam=np.array(res.lam, dtype=float),
                solver=self.solver, controller_type=self.controller_type,
                solve_time_s=float(res.solve_time_s)))
        return U, res, mode

    def reset(self) -> None:
        """Reset the wrapped QP (its warm start)."""
        self.inner.reset()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


class RecordingLaw:
    """A loop law whose MPC's QP is wrapped by :class:`RecordingQP`.

    Parameters
    ----------
    mpc
        An ``EfficientMPC`` or ``IntegralMPC`` with constraints (its ``_qp`` is wrapped).
    recorder
        Where entries go.
    loop, solver, controller_type
        Copied into every entry.
    """

    def __init__(self, mpc: Any, recorder: QPRecorder, *, loop: str, solver: str,
                 controller_type: str) -> None:
        self.mpc = mpc
        # The MPCs keep their warm-started QP in the private attribute ``_qp`` and call only
        # its ``solve`` and ``reset``; wrapping it is the least intrusive hook (a public one in
        # controllers/mpc would be cleaner).
        self.qp = RecordingQP(mpc._qp, recorder, loop=loop, solver=solver,
                              controller_type=controller_type, H=mpc.H_qp,
                              M=mpc.constraints.M)
        mpc._qp = self.qp

    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray, /,
             **kwargs: Any) -> tuple[np.ndarray, Any]:
        """Step the MPC (``kwargs`` such as ``u_reconf`` passed on), recording its QP."""
        self.qp.u_prev = np.asarray(u_prev_dev, dtype=float)
        u, info = self.mpc.step(x_dev, z_ref_dev, u_prev_dev, **kwargs)
        return u, info

    def reset(self) -> None:
        """Reset the MPC."""
        self.mpc.reset()

    @property
    def fallback_count(self) -> int:
        """The MPC's fallback count."""
        return int(self.mpc.fallback_count)
