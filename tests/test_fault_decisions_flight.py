"""Fault decisions in the closed loop: the ``decisions`` loop key, its CSV columns, summary.json
``fault_decisions`` and the reconfiguration that waits for a declaration (short linear flights
of the main job's efficient MPC with the faults moved to 30 s)."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightsim.api import run_scenario_file
from flightsim.errors import FlightsimError
from flightsim.results.csv import read_history_csv
from flightsim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
FAULT_S = 30.0


def _doc(reconfigure: str | None, reconfiguration: str = "eq58") -> dict[str, Any]:
    doc = yaml.safe_load((ROOT / "scenarios" / "helix_faults.yaml").read_text())
    empc = next(c for c in doc["controllers"] if c["name"] == "empc")
    for loop in ("longitudinal", "lateral"):
        empc[loop]["reconfiguration"] = reconfiguration
        if reconfiguration == "off":
            empc[loop].pop("reconfigure_inputs")
        if reconfigure is not None:
            empc[loop]["decisions"] = {"reconfigure": reconfigure}
        else:  # the shipped file has decisions on: this flight is the one without
            empc[loop].pop("decisions", None)
    doc.update(name="decisions", plants=["linear"], controllers=[empc], duration_s=36.0)
    doc["faults"] = [{**f, "t_s": FAULT_S} for f in doc["faults"]]
    doc["outputs"] = {"plots": False, "settle_s": 2.0}
    return doc


def _fly(tmp: Path, doc: dict[str, Any], name: str) -> tuple[dict[str, Any], Any]:
    doc = {**doc, "name": name}
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert run_scenario_file(path, tmp, plots=False, jobs=1) == 0
    run = json.loads((tmp / name / "summary.json").read_text())["runs"][0]
    return run, read_history_csv(tmp / name / run["timeseries"])


@pytest.fixture(scope="module")
def flights(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[dict[str, Any], Any]]:
    tmp = tmp_path_factory.mktemp("decisions")
    return {"declared": _fly(tmp, _doc("declared"), "declared"),
            "off": _fly(tmp, _doc(None, "off"), "off")}


def test_the_faults_are_declared_and_isolated(flights: dict[str, Any]) -> None:
    run, h = flights["declared"]
    fd = run["fault_decisions"]
    assert sorted(fd) == ["aileron", "elevator", "rudder", "throttle"]
    for surface in ("elevator", "aileron"):
        d = fd[surface]
        assert d["type"] == "loe" and d["isolated"] and d["false_alarms"] == 0
        # 2.0 s (elevator) and 3.6 s (aileron: at 30 s it moves 6.5 mrad RMS, so its estimate's
        # noise floor min_amplitude / RMS(U) is 0.15 and the CUSUM needs four samples)
        assert 0.0 < d["detection_delay_s"] <= 4.0
        # the declared fault's estimate: 0 until the declaration, then the mean f̂ since it
        fault, t = h[f"loe_fault_{surface}"], h.t_s
        assert np.all(fault[t < d["declared_at_s"] - 1e-9] == 0.0)
        assert fault[-1] == pytest.approx(d["loe_estimate"])
        assert abs(d["loe_estimate"] + 0.5) <= 0.01  # −0.497 / −0.498 noise-free (2026-12)
    for surface in ("throttle", "rudder"):
        assert fd[surface]["declared_at_s"] is None and fd[surface]["false_alarms"] == 0
        assert fd[surface]["loe_estimate"] == 0.0
    for s in fd:
        conf = h[f"loe_conf_{s}"]
        assert np.all(np.isfinite(conf)) and conf.min() >= 0.0 and conf.max() <= 1.0
        reasons = h[f"loe_reason_{s}"]
        assert set(np.unique(reasons)) <= {0.0, 1.0, 2.0, 3.0, 4.0}
        assert np.array_equal(conf > 0.0, reasons == 0.0)
        assert fd[s]["known_share"] == pytest.approx(np.mean(reasons == 0.0))
    assert "fault_decisions" not in flights["off"][0]  # no decisions, no key


def test_the_reconfiguration_waits_for_the_declaration(flights: dict[str, Any]) -> None:
    run, h = flights["declared"]
    _, off = flights["off"]
    first = min(d["declared_at_s"] for d in run["fault_decisions"].values()
                if d["declared_at_s"] is not None)
    before = h.t_s < first - 1e-9
    after = h.t_s > first + 0.5
    for s in ("elevator", "aileron"):
        np.testing.assert_array_equal(h[f"u_{s}"][before], off[f"u_{s}"][before])
        assert np.max(np.abs(h[f"u_{s}"][after] - off[f"u_{s}"][after])) > 1e-4


def test_decisions_need_an_observer_bank_and_a_reconfiguration_to_wait_for() -> None:
    doc = _doc("declared", "off")
    with pytest.raises(FlightsimError, match="reconfigure"):
        load_scenario(doc)
    doc = _doc(None)
    lon = doc["controllers"][0]["longitudinal"]
    lon["estimator"] = {"type": "tskf", "Q_x": [1e-6] * 4, "Q_f": [1e-4] * 2, "R": [1e-6] * 4}
    lon["decisions"] = {}
    with pytest.raises(FlightsimError, match="observer_bank"):
        load_scenario(copy.deepcopy(doc))
    doc = _doc(None)
    doc["controllers"][0]["lateral"]["decisions"] = {"min_los": 0.1}
    with pytest.raises(FlightsimError, match="min_loss"):
        load_scenario(copy.deepcopy(doc))
    doc["controllers"][0]["lateral"]["decisions"] = {"watch": ["elevator"]}
    with pytest.raises(FlightsimError, match=r"lateral\.decisions\.watch.*elevator"):
        load_scenario(copy.deepcopy(doc))
    doc["controllers"][0]["lateral"]["decisions"] = {"position_monitor": "yes"}
    with pytest.raises(FlightsimError, match=r"lateral\.decisions\.position_monitor"):
        load_scenario(doc)


def test_over_seeds_counts_the_decision_events() -> None:
    from flightsim.results.seeds import OverSeeds, over_seeds
    from flightsim.results.summary import FaultDecision, RunSummary
    from flightsim.sim.status import RunStatus

    def run(seed: int, declared: float | None, status: RunStatus = RunStatus.COMPLETED
            ) -> RunSummary:
        d = FaultDecision(declared_at_s=declared, type="loe" if declared else None,
                          fault_t_s=10.0, true_type="loe",
                          isolated=declared is not None and declared >= 10.0,
                          detection_delay_s=None if declared is None else declared - 10.0,
                          false_alarms=int(declared is not None and declared < 10.0),
                          missed=int(declared is None or declared < 10.0), known_share=0.5,
                          loe_estimate=None if declared is None else -0.5)
        return RunSummary(name=f"linear-empc-s{seed}", plant="linear", controller="empc",
                          controller_type="empc", status=status, seed=seed,
                          fault_decisions={"elevator": d})

    runs = [run(1, 11.0), run(2, None), run(3, 5.0), run(4, 12.0, RunStatus.DIVERGED)]
    group = over_seeds(runs)["linear-empc"]
    assert group.fault_decisions == {"elevator": {
        "runs": 3, "with_fault": 3, "declared": 2, "isolated": 1, "false_alarms": 1,
        "missed": 2}}
    assert OverSeeds.from_json(group.to_json()) == group


def test_decisions_round_trip_through_the_resolved_scenario(tmp_path: Path) -> None:
    from flightsim.scenario import dump_resolved

    doc = _doc("declared")
    doc["controllers"][0]["lateral"]["decisions"] = {"min_loss": 0.3, "exclusive": False,
                                                      "watch": ["aileron"],
                                                      "position_monitor": True}
    s = load_scenario(doc)
    path = tmp_path / "resolved.yaml"
    path.write_text(dump_resolved(s))
    again = load_scenario(path)
    assert again == s
    lon, lat = (loop.fdd.decisions for loop in again.controllers[0].loops)
    assert lon is not None and lon.reconfigure.value == "declared"
    assert lat is not None and lat.min_loss == 0.3 and not lat.exclusive
    assert lat.watch == ("aileron",) and lon.watch == ()
    assert lat.position_monitor and not lon.position_monitor
