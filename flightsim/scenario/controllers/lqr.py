"""Controller type ``lqr``: discrete LQR with optional integral action (``controllers.lqr``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.lqr import LQRController
from controllers.mpc import ActuatorLimits
from flightsim.plants.models import LinearModel
from flightsim.scenario.context import LoopInfo
from flightsim.scenario.controllers._common import LoopSpec, cv_selector, parse_cvs
from flightsim.scenario.fields import KeyPath, mapping, names_list, weights
from flightsim.scenario.names import LoopName
from flightsim.scenario.registry import CONTROLLERS, Kind
from flightsim.sim.controller import ControlSetupError, FeedbackLaw, LoopLaw


@dataclass(frozen=True, kw_only=True)
class LQRLoopSpec(LoopSpec):
    """Settings of one LQR loop (discrete LQR at the controller's ``dt_s``).

    Attributes
    ----------
    Q
        State weights, the diagonal of Q, one per model state, in 1/(state unit)².
    R
        Input weights, the diagonal of R, one per model input, in 1/(input unit)².
    integral_cvs
        CVs with integral action (a subset of ``cvs``); empty for none.
    Q_integral
        Weights of the integrated CV errors, one per ``integral_cvs``, in 1/(CV unit · s)².
    """

    Q: tuple[float, ...]
    R: tuple[float, ...]
    integral_cvs: tuple[str, ...] = ()
    Q_integral: tuple[float, ...] = ()


def parse(value: Any, at: KeyPath, loop: LoopName, info: LoopInfo) -> LQRLoopSpec:
    """Read an LQR loop block."""
    m = mapping(value, at, ("Q", "R"), ("cvs", "integral_cvs", "Q_integral"))
    cvs = parse_cvs(m, at, loop, info)
    integral_cvs = names_list(m.get("integral_cvs", []), at.key("integral_cvs"), cvs,
                              f"CV of this loop ({', '.join(cvs)})")
    if integral_cvs and "Q_integral" not in m:
        raise at.key("Q_integral").error("required when integral_cvs is given")
    q_int: tuple[float, ...] = ()
    if "Q_integral" in m:
        q_int = weights(m["Q_integral"], at.key("Q_integral"), integral_cvs, positive=True)
    return LQRLoopSpec(
        loop=loop,
        cvs=cvs,
        Q=weights(m["Q"], at.key("Q"), info.states, positive=False),
        R=weights(m["R"], at.key("R"), info.inputs, positive=True),
        integral_cvs=integral_cvs,
        Q_integral=q_int,
    )


def dump(spec: LQRLoopSpec) -> dict[str, Any]:
    """Return the loop block."""
    return {"cvs": list(spec.cvs), "Q": list(spec.Q), "R": list(spec.R),
            "integral_cvs": list(spec.integral_cvs), "Q_integral": list(spec.Q_integral)}


def build(model: LinearModel, spec: LQRLoopSpec, dt_s: float,
          limits: ActuatorLimits | None = None) -> LoopLaw:
    """Build a discrete LQR on ``model`` at ``dt_s`` (ZOH), with integral action if asked."""
    disc = model.discretize(dt_s)
    integral = [spec.cvs.index(cv) for cv in spec.integral_cvs]
    q_i = np.diag(spec.Q_integral) if integral else None
    try:
        inner = LQRController(disc.A, disc.B, cv_selector(model, spec.cvs),
                              np.diag(spec.Q), np.diag(spec.R), dt_s=dt_s,
                              integral_cvs=integral, Q_i=q_i)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ControlSetupError(f"{spec.loop.value} LQR design failed: {exc}") from exc
    return FeedbackLaw(inner)


CONTROLLERS.register(Kind(name="lqr", spec=LQRLoopSpec, parse=parse, dump=dump, build=build,
                          traits={"reports_qp": False}))
