"""Controller type ``impc``: the integral-action MPC (thesis §2.4), moves ΔU weighted."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.mpc import ActuatorLimits, IntegralMPC
from flightsim.plants.models import LinearModel
from flightsim.scenario.context import LoopInfo
from flightsim.scenario.controllers._common import (
    MPC_OPTIONAL,
    MPCLoopSpec,
    cv_selector,
    dump_mpc_common,
    parse_cvs,
    parse_mpc_common,
)
from flightsim.scenario.fields import KeyPath, integer, mapping, weights
from flightsim.scenario.names import LoopName
from flightsim.scenario.registry import CONTROLLERS, Kind
from flightsim.sim.controller import ControlSetupError, LoopLaw

#: Largest N_p and N_c accepted, steps (G_z is N_p·r × N_c·m, M̄ has 4·m·N_c rows).
MAX_N_P = 5000
MAX_N_C = 200


@dataclass(frozen=True, kw_only=True)
class IMPCLoopSpec(MPCLoopSpec):
    """Settings of one integral-action MPC loop (thesis §2.4), at the controller's ``dt_s``.

    Attributes
    ----------
    n_p, n_c
        Prediction and control horizons in controller steps, 1 ≤ N_c ≤ N_p.
    Q
        CV error weights, one per CV, in 1/(CV unit)².
    R
        Move weights (ΔU per step), one per model input, in 1/(input unit)².
    """

    n_p: int
    n_c: int
    Q: tuple[float, ...]
    R: tuple[float, ...]


def parse(value: Any, at: KeyPath, loop: LoopName, info: LoopInfo) -> IMPCLoopSpec:
    """Read an integral-action MPC loop block."""
    m = mapping(value, at, ("n_p", "n_c", "Q", "R"), MPC_OPTIONAL)
    cvs = parse_cvs(m, at, loop, info)
    n_p = integer(m["n_p"], at.key("n_p"), ge=1, lt=MAX_N_P + 1)
    n_c = integer(m["n_c"], at.key("n_c"), ge=1, lt=MAX_N_C + 1)
    if n_c > n_p:
        raise at.key("n_c").error(f"must be <= n_p = {n_p} (N_c <= N_p), got {n_c}")
    return IMPCLoopSpec(
        loop=loop, cvs=cvs, n_p=n_p, n_c=n_c,
        Q=weights(m["Q"], at.key("Q"), cvs, positive=True),
        R=weights(m["R"], at.key("R"), info.inputs, positive=True),
        **parse_mpc_common(m, at, info, efficient=False, cvs=cvs),
    )


def dump(spec: IMPCLoopSpec) -> dict[str, Any]:
    """Return the loop block."""
    return {"cvs": list(spec.cvs), "n_p": spec.n_p, "n_c": spec.n_c, "Q": list(spec.Q),
            "R": list(spec.R), **dump_mpc_common(spec)}


def build(model: LinearModel, spec: IMPCLoopSpec, dt_s: float,
          limits: ActuatorLimits | None = None) -> LoopLaw:
    """Build the integral-action MPC on ``model`` discretised at ``dt_s``."""
    try:
        return IntegralMPC.from_continuous(
            model.A, model.B, np.eye(model.n_states), cv_selector(model, spec.cvs), dT=dt_s,
            n_p=spec.n_p, n_c=spec.n_c, Q=np.diag(spec.Q), R=np.diag(spec.R),
            limits=limits if spec.constrained else None, solver=spec.solver.value,
            solver_options=spec.solver_options.as_kwargs())
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} integral-action MPC design failed: "
                                f"{exc}") from exc


CONTROLLERS.register(Kind(name="impc", spec=IMPCLoopSpec, parse=parse, dump=dump, build=build,
                          traits={"reports_qp": True}))
