"""The Python API: simulate flies what run writes, writes nothing itself, and fails cleanly."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import flightsim
from flightsim.errors import FlightsimError, ScenarioError
from flightsim.resources import scenarios_dir

# A 6 s LQR altitude step on the thesis's linear models (fast: no JSBSim, no MPC compile).
DOC: dict[str, Any] = flightsim.load_scenario(scenarios_dir() / "lqr_linear_thesis.yaml"
                                              ).replace(duration_s=6.0).to_dict()


def test_simulate_flies_what_run_writes_and_writes_nothing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    quiet = tmp_path / "quiet"
    quiet.mkdir()
    monkeypatch.chdir(quiet)
    flight = flightsim.simulate(DOC)
    assert list(quiet.iterdir()) == []  # nothing written
    assert flight.success and flight.message == "" and flight.run.name == "linear-lqr"
    runs = flightsim.run(DOC, out=tmp_path / "runs", quiet=True, plots=False)
    written = runs.history("linear-lqr")
    frame = flight.to_pandas()
    assert tuple(frame.columns) == written.columns  # the CSV's header
    assert frame.attrs["units"] == written.units
    # the same flight: equal to the CSV's 10 significant digits
    np.testing.assert_allclose(frame.to_numpy(), np.column_stack([written.t_s, written.data]),
                               rtol=1e-9, atol=1e-12)
    assert runs["linear-lqr"].tracking_error == flight.summary.tracking_error


def test_run_set_reads_back_and_indexes_by_name_or_id(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    runs = flightsim.run(DOC, out=tmp_path, quiet=True, plots=False)
    assert capsys.readouterr().out == ""  # quiet prints nothing
    assert runs.exit_status == 0 and len(runs) == len(runs.names) == 2
    first = runs.runs[0]
    assert runs[first.name] is first and runs[flightsim.RunId(first.plant, first.controller)]
    with pytest.raises(KeyError, match="no run 'nope'"):
        runs["nope"]
    again = flightsim.RunSet.load(runs.folder)
    assert again.runs == runs.runs and again.scenario == runs.scenario
    assert list(again.to_pandas()["status"]) == ["completed", "completed"]


def test_a_run_that_cannot_be_set_up_comes_back_failed(monkeypatch: pytest.MonkeyPatch) -> None:
    from flightsim.scenario import CONTROLLERS
    from flightsim.sim.controller import ControlSetupError

    def design_fails(*args: Any) -> Any:
        raise ControlSetupError("loop LQR design failed: no stabilising solution")

    monkeypatch.setitem(CONTROLLERS._kinds, "lqr",
                        dataclasses.replace(CONTROLLERS["lqr"], build=design_fails))
    flight = flightsim.simulate(copy.deepcopy(DOC))
    assert not flight.success and flight.status.value == "failed"
    assert flight.message == ("setting up the run failed: loop LQR design failed: no "
                              "stabilising solution")
    assert flight.t_s.size == 0


def test_unknown_plant_or_controller_is_refused() -> None:
    with pytest.raises(FlightsimError, match="plant 'jsbsim' is not one of"):
        flightsim.simulate(DOC, plant="jsbsim")
    with pytest.raises(FlightsimError, match="controller 'pid' is not one of"):
        flightsim.simulate(DOC, controller="pid")


def test_scenario_build_errors_name_the_key_path() -> None:
    bad = {**DOC, "controllers": [{**DOC["controllers"][0], "dt_s": -1}]}
    with pytest.raises(ScenarioError) as err:
        flightsim.Scenario.build(**bad)
    assert str(err.value) == "Scenario.build: controllers[0].dt_s: must be > 0 s, got -1"


def test_replace_revalidates_and_none_drops_a_key() -> None:
    helix = flightsim.load_scenario("helix_faults")  # a shipped scenario by its name
    assert helix.guidance is not None
    calm = helix.replace(guidance=None, faults=[],
                         setpoints={"theta_rad": [[1.0, 0.02]]})
    assert calm.guidance is None and calm.faults == ()
    with pytest.raises(ScenarioError, match="helix_faults.replace: duration_s"):
        helix.replace(duration_s=0)


def test_subpackages_are_reachable_from_the_top() -> None:
    assert callable(flightsim.plots.figure) and flightsim.__version__
