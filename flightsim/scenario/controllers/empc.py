"""Controller type ``empc``: the efficient MPC (thesis §2.3), one prediction point per CV."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.mpc import ActuatorLimits, EfficientMPC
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
from flightsim.scenario.fields import KeyPath, mapping, number, sequence, weights
from flightsim.scenario.names import LoopName
from flightsim.scenario.registry import CONTROLLERS, Kind
from flightsim.sim.controller import ControlSetupError, LoopLaw

#: Largest efficient-MPC horizon accepted, s.
MAX_HORIZON_S = 1000.0


@dataclass(frozen=True, kw_only=True)
class EMPCLoopSpec(MPCLoopSpec):
    """Settings of one efficient-MPC loop (thesis §2.3), at the controller's ``dt_s``.

    Attributes
    ----------
    horizons_s
        Prediction horizon N_pi of each CV, seconds (one per CV, in CV order).
    Q
        CV error weights, the diagonal of Q, one per CV, in 1/(CV unit)².
    R
        Input weights, the diagonal of R, one per model input, in 1/(input unit)² (the input is
        the deviation from the model's trim).
    """

    horizons_s: tuple[float, ...]
    Q: tuple[float, ...]
    R: tuple[float, ...]


def parse(value: Any, at: KeyPath, loop: LoopName, info: LoopInfo) -> EMPCLoopSpec:
    """Read an efficient-MPC loop block."""
    m = mapping(value, at, ("horizons_s", "Q", "R"), MPC_OPTIONAL)
    cvs = parse_cvs(m, at, loop, info)
    h_at = at.key("horizons_s")
    items = sequence(m["horizons_s"], h_at)
    if len(items) != len(cvs):
        raise h_at.error(f"expected {len(cvs)} horizons (one per CV: {', '.join(cvs)}), "
                         f"got {len(items)}")
    horizons = tuple(number(v, h_at.index(i), gt=0.0, le=MAX_HORIZON_S, unit="s")
                     for i, v in enumerate(items))
    return EMPCLoopSpec(
        loop=loop, cvs=cvs, horizons_s=horizons,
        Q=weights(m["Q"], at.key("Q"), cvs, positive=True),
        R=weights(m["R"], at.key("R"), info.inputs, positive=True),
        **parse_mpc_common(m, at, info, efficient=True, cvs=cvs),
    )


def dump(spec: EMPCLoopSpec) -> dict[str, Any]:
    """Return the loop block."""
    return {"cvs": list(spec.cvs), "horizons_s": list(spec.horizons_s), "Q": list(spec.Q),
            "R": list(spec.R), **dump_mpc_common(spec)}


def build(model: LinearModel, spec: EMPCLoopSpec, dt_s: float,
          limits: ActuatorLimits | None = None) -> LoopLaw:
    """Build the efficient MPC on the continuous ``model``, CVs picked by name."""
    try:
        return EfficientMPC(model.A, model.B, np.eye(model.n_states), cv_selector(model, spec.cvs),
                            horizons_s=spec.horizons_s, Q=np.diag(spec.Q), R=np.diag(spec.R),
                            dT=dt_s, limits=limits if spec.constrained else None,
                            solver=spec.solver.value,
                            solver_options=spec.solver_options.as_kwargs())
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} efficient MPC design failed: {exc}") from exc


CONTROLLERS.register(Kind(name="empc", spec=EMPCLoopSpec, parse=parse, dump=dump, build=build,
                          traits={"reports_qp": True}))
