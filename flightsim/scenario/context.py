"""What a scenario is checked against: the plant's signals and inputs and each loop's model names.

For an aircraft these come from its data folder (the JSBSim F-16's signals and surfaces, and the
decoupled longitudinal and lateral models of :mod:`flightsim.plants.prepare`); for a library
model they come from the model itself, converted to SI.
"""

from __future__ import annotations

from dataclasses import dataclass

from flightsim.plants.aircraft import AircraftData
from flightsim.plants.base import AIRCRAFT_SIGNALS, F16_SURFACES
from flightsim.plants.models import LinearModel
from flightsim.scenario.names import LoopName
from flightsim.sim.limits import ActuatorLimits, aircraft_limits


@dataclass(frozen=True)
class LoopInfo:
    """Names of one loop's model.

    Attributes
    ----------
    states, inputs
        State and input names of the loop's linear model (units in the names).
    default_cvs
        CVs used when the scenario names none.
    signals
        The plant's signal names (what a loop's ``decisions.valid_within`` may name; empty:
        the loop's states).
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    default_cvs: tuple[str, ...]
    signals: tuple[str, ...] = ()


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
    default_limits
        Actuator limits by input when the scenario gives none (an aircraft's own); None: the
        F-16's for inputs named after its surfaces (``elevator_rad``), else required.
    trim_airspeed_mps, trim_heading_rad
        The trim the runs start from (``aircraft.trim``, or the library models' operating
        point), which the guidance's reference is checked against; airspeed None if unknown.
    """

    signals: tuple[str, ...]
    inputs: tuple[str, ...]
    loops: dict[LoopName, LoopInfo]
    default_limits: ActuatorLimits | None = None
    trim_airspeed_mps: float | None = None
    trim_heading_rad: float = 0.0


def aircraft_context(aircraft: AircraftData) -> PlantContext:
    """Return what a scenario flying ``aircraft`` may name: its signals, surfaces and loops."""
    loops = {LoopName(loop.name): LoopInfo(states=loop.states, inputs=loop.inputs,
                                           default_cvs=loop.cvs, signals=aircraft.signals)
             for loop in aircraft.loops}
    return PlantContext(signals=aircraft.signals, inputs=aircraft.surface_names, loops=loops,
                        default_limits=aircraft_limits(aircraft))


def model_context(model: LinearModel) -> PlantContext:
    """Return the context of a linear plant flying ``model`` (signals are its states)."""
    info = LoopInfo(states=model.states, inputs=model.inputs, default_cvs=model.cvs)
    return PlantContext(signals=model.states, inputs=model.inputs, loops={LoopName.LOOP: info})


def aircraft_model_context(lon: LinearModel, lat: LinearModel) -> PlantContext:
    """Return the context of an aircraft linear plant flying library models ``lon`` and ``lat``."""
    speed = (float(lon.x0[lon.states.index("airspeed_mps")]) if "airspeed_mps" in lon.states
             else None)
    return PlantContext(signals=AIRCRAFT_SIGNALS, inputs=F16_SURFACES, loops={
        LoopName.LONGITUDINAL: LoopInfo(lon.states, lon.inputs, lon.cvs, AIRCRAFT_SIGNALS),
        LoopName.LATERAL: LoopInfo(lat.states, lat.inputs, lat.cvs, AIRCRAFT_SIGNALS),
    }, trim_airspeed_mps=speed)
