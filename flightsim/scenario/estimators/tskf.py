"""Estimator ``tskf``: the two-stage Kalman filter of states and LOE (TSKF.md), the baseline."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.fdd import TwoStageKalmanFilter
from flightsim.plants.models import LinearModel
from flightsim.scenario.fdd import EstimatorSpec, LOESignal
from flightsim.scenario.fields import KeyPath, number, weights
from flightsim.scenario.registry import ESTIMATORS, Kind

KEYS = ("Q_x", "Q_f", "R", "forgetting")


@dataclass(frozen=True, kw_only=True)
class TSKFSpec(EstimatorSpec):
    """The two-stage Kalman filter's settings.

    Attributes
    ----------
    Q_x, Q_f, R
        Diagonals of the state-noise (n), fault random-walk (m) and measurement-noise (p)
        covariances, in squared state, LOE and measurement units.
    forgetting
        Forgetting factor λ ∈ (0, 1].
    """

    Q_x: tuple[float, ...]
    Q_f: tuple[float, ...]
    R: tuple[float, ...]
    forgetting: float = 1.0


def parse(m: Mapping[str, Any], at: KeyPath, states: Sequence[str], inputs: Sequence[str],
          common: dict[str, Any]) -> TSKFSpec:
    """Read the filter's keys of an estimator block."""
    return TSKFSpec(
        **common,
        Q_x=weights(m["Q_x"], at.key("Q_x"), states, positive=False),
        Q_f=weights(m["Q_f"], at.key("Q_f"), inputs, positive=False),
        R=weights(m["R"], at.key("R"), states, positive=True),
        forgetting=number(m.get("forgetting", 1.0), at.key("forgetting"), gt=0.0, le=1.0),
    )


def dump(e: TSKFSpec) -> dict[str, Any]:
    """Return the filter's keys."""
    return {"Q_x": list(e.Q_x), "Q_f": list(e.Q_f), "R": list(e.R), "forgetting": e.forgetting}


def build(spec: TSKFSpec, model: LinearModel, dt_s: float) -> TwoStageKalmanFilter:
    """Build the filter on ``model`` discretised at ``dt_s`` (all states measured)."""
    disc = model.discretize(dt_s)
    offset = (np.asarray(model.u0, dtype=float) if spec.loe_signal is LOESignal.ABSOLUTE
              else None)
    return TwoStageKalmanFilter(disc.A, disc.B, np.eye(model.n_states), Q_x=np.diag(spec.Q_x),
                                Q_f=np.diag(spec.Q_f), R=np.diag(spec.R),
                                forgetting=spec.forgetting, input_offset=offset)


ESTIMATORS.register(Kind(name="tskf", spec=TSKFSpec, parse=parse, dump=dump, build=build,
                         traits={"keys": KEYS, "required": ("Q_x", "Q_f", "R")}))
