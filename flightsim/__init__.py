"""flightsim: MPC with actuator fault diagnosis on JSBSim's F-16 and on its linear models.

The public API (``docs/api.md``)::

    import flightsim
    scenario = flightsim.load_scenario("scenarios/helix_faults.yaml")   # or a dict, or
    scenario = flightsim.Scenario.build(name=..., duration_s=..., ...)  # keyword arguments
    flight = flightsim.simulate(scenario, plant="linear", controller="empc")  # writes nothing
    flight["alt_m"], flight.to_pandas(), flight.summary.path_error_m, flight.plot("cvs")
    runs = flightsim.run(scenario, out="runs", jobs=2)                  # what the CLI does
    table = flightsim.sweep("campaign.yaml", out="runs", workers=2)     # a campaign: DataFrame

The names are imported on first use, so that ``import flightsim`` (and ``flightsim --version``)
stays quick.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

#: Public name -> the module that defines it.
_EXPORTS = {
    "Flight": "flightsim.api",
    "RunSet": "flightsim.api",
    "simulate": "flightsim.api",
    "run": "flightsim.api",
    "sweep": "flightsim.campaign",
    "load_campaign": "flightsim.campaign",
    "Scenario": "flightsim.scenario",
    "load_scenario": "flightsim.scenario",
    "RunId": "flightsim.ids",
    "RunSummary": "flightsim.results.summary",
    "RunStatus": "flightsim.sim.status",
    "TimeHistory": "flightsim.sim.history",
    "FlightsimError": "flightsim.errors",
    "Live": "flightsim.flightgear.live",
    "ScenarioError": "flightsim.errors",
}

__all__ = ["Flight", "FlightsimError", "Live", "RunId", "RunSet", "RunStatus", "RunSummary",
           "Scenario", "ScenarioError", "TimeHistory", "__version__", "load_campaign",
           "load_scenario", "run", "simulate", "sweep"]

if TYPE_CHECKING:
    from flightsim.api import Flight, RunSet, run, simulate
    from flightsim.campaign import load_campaign, sweep
    from flightsim.errors import FlightsimError, ScenarioError
    from flightsim.flightgear.live import Live
    from flightsim.ids import RunId
    from flightsim.results.summary import RunSummary
    from flightsim.scenario import Scenario, load_scenario
    from flightsim.sim.history import TimeHistory
    from flightsim.sim.status import RunStatus


#: Subpackages reachable as attributes after ``import flightsim`` (``flightsim.plots``).
_SUBPACKAGES = ("campaign", "flightgear", "plants", "plots", "results", "scenario", "sim", "tools")


def __getattr__(name: str) -> Any:
    """Import a public name (or a subpackage) on first use."""
    if name in _SUBPACKAGES:
        return import_module(f"flightsim.{name}")
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightsim' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
