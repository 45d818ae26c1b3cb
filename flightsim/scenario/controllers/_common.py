"""What the controller types share: the loop-settings base, MPC options, and their parsing."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from flightsim.scenario import state_estimator
from flightsim.scenario.context import LoopInfo
from flightsim.scenario.fdd import FDD_KEYS, LoopFDDSpec, StateFeed, dump_loop_fdd, parse_loop_fdd
from flightsim.scenario.fields import KeyPath, boolean, choice, integer, mapping, names_list, number
from flightsim.scenario.names import LoopName
from flightsim.sim.controller import cv_selector

__all__ = ["DEFAULT_SOLVER", "INTEGRATOR_STATES", "MPC_OPTIONAL", "LoopSpec", "MPCLoopSpec",
           "QPSolverName", "SolverOptions", "cv_selector", "dump_mpc_common", "parse_cvs",
           "parse_mpc_common"]

#: States an MPC loop drops with ``integrator_states: false`` (pure integrators: h, ψ).
INTEGRATOR_STATES = ("alt_m", "psi_rad")


class QPSolverName(StrEnum):
    """Dual QP solvers an MPC loop can use (keys of ``controllers.qp.SOLVERS``)."""

    HILDRETH = "hildreth"
    PQP = "pqp"
    ACTIVE_SET = "active_set"


#: The solver of an MPC loop block without ``solver:`` (measured: docs/results.md, QP solvers).
DEFAULT_SOLVER = QPSolverName.ACTIVE_SET


@dataclass(frozen=True, kw_only=True)
class LoopSpec:
    """Settings of one control loop, common to every controller type.

    Attributes
    ----------
    loop
        Which loop these settings are for.
    cvs
        Controlled variables (state names of the loop's model; units in the names).
    integrator_states
        Keep the loop model's pure integrators (``alt_m``, ``psi_rad``); False designs the
        law and its estimator on the model without them (thesis §4.2.6 shape).
    fdd
        Estimator, reconfiguration and excitation (YAML keys ``estimator``,
        ``reconfiguration``, ``excitation`` in the loop block); MPC loops only.
    """

    loop: LoopName
    cvs: tuple[str, ...]
    integrator_states: bool = True
    fdd: LoopFDDSpec = field(default_factory=LoopFDDSpec)


@dataclass(frozen=True)
class SolverOptions:
    """Options of a dual QP solver; None keeps the solver's default (``controllers/qp``).

    Attributes
    ----------
    tol
        Hildreth, PQP: convergence threshold on the largest change of a multiplier (thesis λ
        units; Table 5.2: 1e-6). active_set: relative feasibility threshold for a row to join
        the working set (1e-10).
    max_iter
        Iteration cap; a QP that reaches it falls back to the nearest admissible input.
    kkt_tol
        Relative accuracy of the stopping certificate (1e-6): CONVERGED means the input is
        within kkt_tol of the QP's minimiser, relative to max(1, ‖U‖∞), and rows are violated
        by at most kkt_tol · (1 + ‖γ‖∞ + ‖U‖∞) (``controllers.qp._common``).
    """

    tol: float | None = None
    max_iter: int | None = None
    kkt_tol: float | None = None

    def as_kwargs(self) -> dict[str, float | int]:
        """Return the options that are set, as solver keyword arguments."""
        given = {"tol": self.tol, "max_iter": self.max_iter, "kkt_tol": self.kkt_tol}
        return {k: v for k, v in given.items() if v is not None}


@dataclass(frozen=True, kw_only=True)
class MPCLoopSpec(LoopSpec):
    """Settings every MPC loop has besides its horizons and weights.

    Attributes
    ----------
    constrained
        Position and rate constraints in the QP; False is the unconstrained law, whose
        command the actuators still clip.
    solver
        Dual QP solver; the default is the dual active-set solver (exact, and 0 fallbacks where
        Hildreth has 148 under sensor noise: docs/results.md, QP solvers); the thesis's Hildreth
        and PQP are selectable, and the thesis-reproduction scenarios name Hildreth.
    solver_options
        Solver options.
    state_estimator
        The Kalman filter that feeds the law x̂ (YAML ``state_estimator``), or None: the law
        sees the measurement (or its fault estimator's x̂ with ``feed: estimate``).
    """

    constrained: bool = True
    solver: QPSolverName = DEFAULT_SOLVER
    solver_options: SolverOptions = field(default_factory=SolverOptions)
    state_estimator: state_estimator.KalmanSpec | None = None


#: Optional keys of every MPC loop block.
MPC_OPTIONAL = ("cvs", "constrained", "solver", "solver_options", "integrator_states", *FDD_KEYS,
                "state_estimator")


def parse_cvs(m: Mapping[str, Any], at: KeyPath, loop: LoopName, info: LoopInfo
              ) -> tuple[str, ...]:
    """Return the loop's CVs (``cvs``, or the model's default CVs)."""
    if "cvs" not in m:
        return info.default_cvs
    return names_list(m["cvs"], at.key("cvs"), info.states, f"{loop.value} state", min_len=1)


def _solver_options(value: Any, at: KeyPath) -> SolverOptions:
    m = mapping(value, at, (), ("tol", "max_iter", "kkt_tol"))
    return SolverOptions(
        tol=number(m["tol"], at.key("tol"), gt=0.0) if "tol" in m else None,
        max_iter=(integer(m["max_iter"], at.key("max_iter"), ge=1, lt=10**7)
                  if "max_iter" in m else None),
        kkt_tol=number(m["kkt_tol"], at.key("kkt_tol"), gt=0.0) if "kkt_tol" in m else None,
    )


def parse_mpc_common(m: Mapping[str, Any], at: KeyPath, info: LoopInfo, *, efficient: bool,
                     cvs: Sequence[str] = ()) -> dict[str, Any]:
    """Return the keyword arguments of :class:`MPCLoopSpec` read from an MPC loop block.

    ``cvs`` are the loop's CVs (for a Kalman filter's output disturbances).
    """
    keep = boolean(m.get("integrator_states", True), at.key("integrator_states"))
    states = info.states if keep else tuple(s for s in info.states if s not in INTEGRATOR_STATES)
    fdd = parse_loop_fdd(m, at, states=states, inputs=info.inputs, efficient=efficient,
                         signals=info.signals)
    kalman = None
    if "state_estimator" in m:
        kalman = state_estimator.parse(
            m["state_estimator"], at.key("state_estimator"), states=states, inputs=info.inputs,
            cvs=cvs or info.default_cvs, efficient=efficient,
            reconfiguration=fdd.reconfiguration,
            estimator_feeds_law=(fdd.estimator is not None
                                 and fdd.estimator.feed is StateFeed.ESTIMATE))
    return {
        "integrator_states": keep,
        "fdd": fdd,
        "state_estimator": kalman,
        "constrained": boolean(m.get("constrained", True), at.key("constrained")),
        "solver": choice(m.get("solver", DEFAULT_SOLVER.value), at.key("solver"),
                         QPSolverName),
        "solver_options": _solver_options(m.get("solver_options", {}), at.key("solver_options")),
    }


def dump_mpc_common(spec: MPCLoopSpec) -> dict[str, Any]:
    """Return the YAML keys of :class:`MPCLoopSpec` (after the type's own weights)."""
    out: dict[str, Any] = {"constrained": spec.constrained, "solver": spec.solver.value,
                           "solver_options": spec.solver_options.as_kwargs(),
                           "integrator_states": spec.integrator_states}
    out.update(dump_loop_fdd(spec.fdd))
    if spec.state_estimator is not None:
        out["state_estimator"] = state_estimator.dump(spec.state_estimator)
    return out
