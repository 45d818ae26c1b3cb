"""What a scenario is checked against: the plant's signals and inputs and each loop's model names.

For the aircraft these are fixed by the project (the JSBSim F-16's signals and surfaces, and the
decoupled longitudinal and lateral models of :mod:`flightsim.plants.prepare`); for a library
model they come from the model itself, converted to SI.
"""

from __future__ import annotations

from dataclasses import dataclass

from flightsim.plants.base import AIRCRAFT_SIGNALS, F16_SURFACES
from flightsim.plants.models import LinearModel
from flightsim.scenario.names import LoopName


@dataclass(frozen=True)
class LoopInfo:
    """Names of one loop's model.

    Attributes
    ----------
    states, inputs
        State and input names of the loop's linear model (units in the names).
    default_cvs
        CVs used when the scenario names none.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    default_cvs: tuple[str, ...]


@dataclass(frozen=True)
class PlantContext:
    """The names a scenario may refer to.

    Attributes
    ----------
    signals
        Plant signal names (units in the names).
    inputs
        Plant input (surface) names, in input order.
    loops
        The loops a controller must configure, with their models' names.
    """

    signals: tuple[str, ...]
    inputs: tuple[str, ...]
    loops: dict[LoopName, LoopInfo]


#: The aircraft's decoupled loops (thesis §4.1.3–4.1.4 with h and ψ added).
AIRCRAFT_LOOPS: dict[LoopName, LoopInfo] = {
    LoopName.LONGITUDINAL: LoopInfo(
        states=("airspeed_mps", "alpha_rad", "theta_rad", "q_radps", "alt_m"),
        inputs=("throttle", "elevator"),
        default_cvs=("airspeed_mps", "theta_rad"),
    ),
    LoopName.LATERAL: LoopInfo(
        states=("beta_rad", "phi_rad", "p_radps", "r_radps", "psi_rad"),
        inputs=("aileron", "rudder"),
        default_cvs=("beta_rad", "phi_rad"),
    ),
}

AIRCRAFT_CONTEXT = PlantContext(signals=AIRCRAFT_SIGNALS, inputs=F16_SURFACES,
                                loops=AIRCRAFT_LOOPS)


def model_context(model: LinearModel) -> PlantContext:
    """Return the context of a linear plant flying ``model`` (signals are its states)."""
    info = LoopInfo(states=model.states, inputs=model.inputs, default_cvs=model.cvs)
    return PlantContext(signals=model.states, inputs=model.inputs, loops={LoopName.LOOP: info})


def aircraft_model_context(lon: LinearModel, lat: LinearModel) -> PlantContext:
    """Return the context of an aircraft linear plant flying library models ``lon`` and ``lat``."""
    return PlantContext(signals=AIRCRAFT_SIGNALS, inputs=F16_SURFACES, loops={
        LoopName.LONGITUDINAL: LoopInfo(lon.states, lon.inputs, lon.cvs),
        LoopName.LATERAL: LoopInfo(lat.states, lat.inputs, lat.cvs),
    })
