"""Scenarios: YAML files loaded once into frozen dataclasses, validated at the edge.

:func:`load_scenario` is the entry point; ``docs/scenarios.md`` documents every key. Modules:
``schema`` (the dataclasses), ``fields`` (YAML reading and typed checks with key-path errors),
``context`` (the names a scenario may refer to), ``loader`` (validation), ``resolve`` (back to
plain data, for ``scenario.resolved.yaml``).
"""

from flightsim.scenario.loader import LOOP_PARSERS, load_scenario, parse_scenario
from flightsim.scenario.resolve import dump_resolved, scenario_to_dict
from flightsim.scenario.schema import (
    AircraftSpec,
    AircraftType,
    ControllerSpec,
    ControllerType,
    DivergenceSpec,
    EMPCLoopSpec,
    FaultSpec,
    HeadingLoopSpec,
    IMPCLoopSpec,
    LoopName,
    LoopSpec,
    LQRLoopSpec,
    ModelSpec,
    NoiseSpec,
    OutputSpec,
    PlantKind,
    QPSolverName,
    Scenario,
    SetpointSchedule,
    SolverOptions,
    TrimSpec,
)

__all__ = [
    "LOOP_PARSERS",
    "AircraftSpec",
    "AircraftType",
    "ControllerSpec",
    "ControllerType",
    "DivergenceSpec",
    "EMPCLoopSpec",
    "FaultSpec",
    "HeadingLoopSpec",
    "IMPCLoopSpec",
    "LQRLoopSpec",
    "LoopName",
    "LoopSpec",
    "ModelSpec",
    "NoiseSpec",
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
