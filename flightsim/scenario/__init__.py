"""Scenarios: YAML files (or dicts) loaded once into frozen dataclasses, validated at the edge.

:func:`load_scenario` is the entry point; ``docs/scenarios.md`` documents every key. Modules:
``schema`` (the scenario's dataclasses), ``fields`` (YAML reading and typed checks with key-path
errors), ``context`` (the names a scenario may refer to), ``loader`` (validation), ``resolve``
(back to plain data), ``registry`` (one registry per kind of component; the kinds are the modules
of ``controllers/``, ``estimators/``, ``faults/``, ``guidance/``, ``sensors/``) and ``build``
(from specs to the objects the loop flies).
"""

from flightsim.scenario.controllers._common import (
    LoopSpec,
    MPCLoopSpec,
    QPSolverName,
    SolverOptions,
)
from flightsim.scenario.document import Scenario, load_scenario, parse_scenario
from flightsim.scenario.names import LoopName, PlantKind
from flightsim.scenario.registry import CONTROLLERS, ESTIMATORS, FAULTS, GUIDANCE, SENSORS, Kind
from flightsim.scenario.resolve import dump_resolved, scenario_to_dict
from flightsim.scenario.schema import (
    AircraftSpec,
    ControllerSpec,
    FaultSpec,
    HeadingLoopSpec,
    ModelSpec,
    OutputSpec,
    SetpointSchedule,
    TrimSpec,
)

__all__ = [
    "CONTROLLERS",
    "ESTIMATORS",
    "FAULTS",
    "GUIDANCE",
    "SENSORS",
    "AircraftSpec",
    "ControllerSpec",
    "FaultSpec",
    "HeadingLoopSpec",
    "Kind",
    "LoopName",
    "LoopSpec",
    "MPCLoopSpec",
    "ModelSpec",
    "OutputSpec",
    "PlantKind",
    "QPSolverName",
    "Scenario",
    "SetpointSchedule",
    "SolverOptions",
    "TrimSpec",
    "dump_resolved",
    "load_scenario",
    "parse_scenario",
    "scenario_to_dict",
]
