"""The fault decisions' validity region (``decisions.valid_within``, issue 11).

Far from its trim the loop's linear models no longer describe the aircraft and the window fit
reads their error as losses on healthy surfaces (the noise-free stuck-elevator flight that
climbed 3 km declared its healthy aileron). Outside ``valid_within`` the window fit's statistics
are held and its f̂ reads ``off_model``; the actuator monitor, which needs no model, goes on.
Each branch has a case that fails when it is broken; a short linear flight checks the wiring
from the scenario key to the CSV.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

import flightsim
from controllers.fdd.decision import DECISION_CODES, DecisionSettings, FaultDecider
from flightsim.api import run_scenario_file
from flightsim.errors import FlightsimError
from flightsim.results.csv import read_history_csv

ROOT = Path(__file__).resolve().parents[1]
DT = 0.01


def _window(gain: float) -> dict[str, np.ndarray]:
    return dict(gain=np.array([gain]), residual=np.zeros(1), held=np.zeros(1, bool),
                mean_effective=np.array([0.1]), rms_effective=np.array([0.1]))


def _decider(monitor: bool = False) -> FaultDecider:
    return FaultDecider(1, DT, DecisionSettings(position_tolerance=(0.02,),
                                                position_monitor=monitor,
                                                position_noise=(0.002,)))


@pytest.mark.parametrize("valid", [True, False])
def test_outside_the_models_validity_the_window_fit_declares_nothing(valid: bool) -> None:
    d = _decider()
    for k in range(300):  # a confident 60 % loss
        d.update(k * DT, **_window(0.4), valid=valid)
    assert d.off_model is (not valid)
    assert bool(d.code[0] == DECISION_CODES["loe"]) is valid
    # back inside, the held statistic goes on from where it was (here: from 0)
    for k in range(300, 600):
        d.update(k * DT, **_window(0.4))
    assert d.code[0] == DECISION_CODES["loe"] and not d.off_model


def test_the_actuator_monitor_still_runs_outside() -> None:
    d = _decider(monitor=True)
    for k in range(50):  # the surface stays at 0 while its command is at 0.05
        d.update(k * DT, **_window(1.0), position=np.zeros(1), command=np.array([0.05]),
                 valid=False)
    assert d.code[0] == DECISION_CODES["stuck"]


def _doc() -> dict[str, Any]:
    doc = yaml.safe_load((ROOT / "scenarios" / "helix_faults.yaml").read_text())
    empc = next(c for c in doc["controllers"] if c["name"] == "empc")
    doc.update(name="envelope", plants=["linear"], controllers=[empc], duration_s=30.0,
               faults=[], outputs={"plots": False})
    return doc


def test_the_key_reaches_the_csv(tmp_path: Path) -> None:
    # a limit the helix's climb leaves within seconds (0.02 rad of pitch): from then on every
    # input reads off_model (loe_reason 7, confidence 0) until the pitch returns
    doc = _doc()
    for loop in ("longitudinal", "lateral"):
        doc["controllers"][0][loop]["decisions"] = {"valid_within": {"theta_rad": 0.02}}
    path = tmp_path / "envelope.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert run_scenario_file(path, tmp_path, plots=False, jobs=1) == 0
    run = json.loads((tmp_path / "envelope" / "summary.json").read_text())["runs"][0]
    h = read_history_csv(tmp_path / "envelope" / run["timeseries"])
    off = np.abs(h["theta_rad"] - h["theta_rad"][0]) > 0.02
    assert 0.2 < off.mean() < 1.0  # the test case leaves the region and is not always out
    for s in ("throttle", "elevator", "aileron", "rudder"):
        reason = h[f"loe_reason_{s}"]
        # the decision at a controller step uses the signals measured then: the row's own
        assert np.all(reason[off] == 7.0), s
        assert np.all(h[f"loe_conf_{s}"][off] == 0.0), s
        assert not np.any(reason[~off] == 7.0), s


def test_bad_valid_within_gives_one_line_naming_the_key() -> None:
    doc = _doc()
    lat = doc["controllers"][0]["lateral"]
    lat["decisions"] = {"valid_within": {"pitch": 0.3}}
    with pytest.raises(FlightsimError, match=r"lateral\.decisions\.valid_within\.pitch"):
        flightsim.load_scenario(copy.deepcopy(doc))
    lat["decisions"] = {"valid_within": {"theta_rad": 0.0}}
    with pytest.raises(FlightsimError, match=r"valid_within\.theta_rad: must be > 0"):
        flightsim.load_scenario(copy.deepcopy(doc))


def test_valid_within_round_trips(tmp_path: Path) -> None:
    from flightsim.scenario import dump_resolved

    s = flightsim.load_scenario(ROOT / "scenarios" / "helix_stuck_elevator.yaml")
    lat = s.controllers[0].loops[1].fdd.decisions
    assert lat is not None and dict(lat.valid_within) == {
        "airspeed_mps": 20.0, "alt_m": 1000.0, "theta_rad": 0.3}
    path = tmp_path / "r.yaml"
    path.write_text(dump_resolved(s))
    assert flightsim.load_scenario(path) == s
