"""How ``run --jobs N`` splits a scenario's runs between the processes (runner._share).

The cost model weighs plant steps, controller steps and each run's figures; on the main job it
must put the two efficient-MPC runs (five times the controller steps of the integral-action
ones) in different processes and leave the estimated loads within 10 % of each other. The model
before (controller steps, JSBSim runs 1.5×) gave one process the JSBSim efficient-MPC run alone
and the other the three others, about twice the work (this test fails on it).
"""

from __future__ import annotations

import pytest

from flightsim.resources import scenarios_dir
from flightsim.runner import _share, run_cost_s
from flightsim.scenario import PlantKind, load_scenario


@pytest.mark.parametrize("plots", [True, False])
def test_the_main_job_is_split_evenly(plots: bool) -> None:
    scenario = load_scenario(scenarios_dir() / "helix_faults.yaml")
    todo = [(PlantKind(r.plant), next(c for c in scenario.controllers if c.name == r.controller),
             r.seed) for r in scenario.run_ids]
    mine = _share(scenario, todo, 2, plots)
    loads = [sum(run_cost_s(scenario, k, s, plots) for i, (k, s, _) in enumerate(todo)
                 if (i in mine) == side) for side in (True, False)]
    assert abs(loads[0] - loads[1]) <= 0.1 * max(loads), loads
    efficient = {i for i, (_, spec, _) in enumerate(todo) if spec.type == "empc"}
    assert len(efficient) == 2 and len(efficient & mine) == 1


def test_a_run_with_figures_costs_more() -> None:
    scenario = load_scenario(scenarios_dir() / "helix_faults.yaml")
    spec = scenario.controllers[0]
    assert run_cost_s(scenario, PlantKind.JSBSIM, spec, True) > run_cost_s(
        scenario, PlantKind.JSBSIM, spec, False) > run_cost_s(
        scenario, PlantKind.LINEAR, spec, False)
