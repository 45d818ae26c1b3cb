"""Feasibility before flight and ``radius_m: auto`` (issue 14, items 2 and 3).

The bad-scenario files (``tests/data/bad_scenarios/guidance_*.yaml``) show each refusal's one
line through ``run`` and ``validate``; here: the rules' numbers, their edges (the last radius
accepted and the first refused), and what ``auto`` resolves to, keeps and records.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import flightsim
from flightsim import cli
from flightsim.errors import ScenarioError
from guidance.trajectories import (
    AUTO_BANK_FRACTION,
    auto_turn_radius_m,
    rotate_to_heading,
    single_waypoint,
    smallest_feasible_radius_m,
    steady_bank_rad,
    waypoint_list,
)

V_MPS, LIMIT_RAD = 152.4, 0.5


def test_the_auto_radius_is_the_smallest_whole_metre_at_its_share_of_the_limit() -> None:
    r = auto_turn_radius_m(V_MPS, LIMIT_RAD)
    # V² / (g tan 0.3) = 7656.3 m, hand-computed: 23225.76 / (9.80665 × 0.309336)
    assert r == 7657.0
    assert steady_bank_rad(V_MPS, r) <= AUTO_BANK_FRACTION * LIMIT_RAD
    assert steady_bank_rad(V_MPS, r - 1.0) > AUTO_BANK_FRACTION * LIMIT_RAD
    assert auto_turn_radius_m(200.0, LIMIT_RAD) == 13186.0  # 7620 m / 200 m/s of the issue
    assert auto_turn_radius_m(V_MPS, LIMIT_RAD, fraction=1.0) == smallest_feasible_radius_m(
        V_MPS, LIMIT_RAD)
    with pytest.raises(ValueError, match="fraction"):
        auto_turn_radius_m(V_MPS, LIMIT_RAD, fraction=1.5)


def test_the_smallest_feasible_radius_holds_the_limit_and_one_metre_less_does_not() -> None:
    r = smallest_feasible_radius_m(V_MPS, LIMIT_RAD)
    assert r == 4336.0
    assert steady_bank_rad(V_MPS, r) <= LIMIT_RAD < steady_bank_rad(V_MPS, r - 1.0)


def test_offsets_turn_with_the_start_heading() -> None:
    offsets = np.array([[1000.0, 0.0, 5.0], [1000.0, 500.0, -7.0]])
    np.testing.assert_array_equal(rotate_to_heading(offsets, 0.0), offsets)
    east = rotate_to_heading(offsets, math.pi / 2)  # north becomes east, east becomes south
    np.testing.assert_allclose(east, [[0.0, 1000.0, 5.0], [-500.0, 1000.0, -7.0]], atol=1e-9)
    turned = waypoint_list(offsets, start_m=(10.0, 20.0, 3000.0), initial_heading_rad=1.2)
    np.testing.assert_allclose(np.linalg.norm(turned[1:, :2] - [10.0, 20.0], axis=1),
                               np.linalg.norm(offsets[:, :2], axis=1))
    heading = math.atan2(turned[1, 1] - 20.0, turned[1, 0] - 10.0)
    assert heading == pytest.approx(1.2)
    one = single_waypoint((1000.0, 0.0, 300.0), initial_heading_rad=-0.5)
    assert math.atan2(one[1, 1], one[1, 0]) == pytest.approx(-0.5)


def _helix(radius: object = "auto", **trim: float) -> dict[str, object]:
    doc = flightsim.load_scenario("helix").to_dict()
    doc["aircraft"]["trim"].update(trim)
    doc["guidance"]["radius_m"] = radius
    return doc


def test_auto_resolves_at_the_trim_airspeed_and_keeps_its_intent() -> None:
    s = flightsim.Scenario.build(**_helix())
    assert s.guidance.radius_m == 7657.0 and s.guidance.radius_auto
    assert s.to_dict()["guidance"]["radius_m"] == "auto"
    assert flightsim.Scenario.build(**s.to_dict()) == s  # the resolved scenario loads back
    faster = s.replace(aircraft={"type": "f16", "trim": {"altitude_m": 7620.0,
                                                         "airspeed_mps": 200.0}})
    assert faster.guidance.radius_m == 13186.0  # auto follows the trim
    given = flightsim.Scenario.build(**_helix(7657.0))
    assert given.guidance.radius_m == 7657.0 and not given.guidance.radius_auto
    assert given != s
    # the library models' operating point gives the speed of a model scenario
    doc = flightsim.load_scenario("thesis_reduced_helix_faults").to_dict()
    doc["guidance"]["radius_m"] = "auto"
    assert flightsim.Scenario.build(**doc).guidance.radius_m == 7657.0


def test_the_bank_check_refuses_one_metre_below_the_smallest_feasible_radius() -> None:
    edge = smallest_feasible_radius_m(200.0, LIMIT_RAD)
    assert flightsim.Scenario.build(**_helix(edge, airspeed_mps=200.0)).guidance.radius_m == edge
    with pytest.raises(ScenarioError, match=rf"smallest feasible radius is {edge:.0f} m"):
        flightsim.Scenario.build(**_helix(edge - 1.0, airspeed_mps=200.0))
    # the limit is the guidance's own: a tighter phi_limit_rad refuses the shipped 8 km at 200
    doc = _helix(8000.0, altitude_m=7620.0, airspeed_mps=200.0)
    flightsim.Scenario.build(**doc)
    doc["guidance"]["phi_limit_rad"] = 0.45
    with pytest.raises(ScenarioError, match=r"guidance\.radius_m: 8000 m needs a steady bank "
                                            r"of 0\.472 rad"):
        flightsim.Scenario.build(**doc)


def test_the_other_refusals_sit_at_their_edges() -> None:
    doc = _helix(8000.0)
    doc["guidance"].update(turn_angle_rad=2.0 * math.pi)  # one full turn: accepted
    flightsim.Scenario.build(**doc)
    doc["guidance"].update(turn_angle_rad=math.nextafter(2.0 * math.pi, 7.0))
    with pytest.raises(ScenarioError, match="more than one full turn"):
        flightsim.Scenario.build(**doc)
    doc["guidance"].update(turn_angle_rad=0.3, step_rad=0.3, climb_m=0.0)  # one step: accepted
    flightsim.Scenario.build(**doc)
    doc["guidance"].update(step_rad=0.30001)
    with pytest.raises(ScenarioError, match="more than the whole turn_angle_rad"):
        flightsim.Scenario.build(**doc)
    # a climb at exactly the Δθ limit is accepted, a metre more is not
    doc["guidance"].update(turn_angle_rad=1.0, step_rad=0.01)
    most = math.tan(0.1) * 8000.0 * 0.5
    doc["guidance"].update(climb_m=math.floor(most))
    flightsim.Scenario.build(**doc)
    doc["guidance"].update(climb_m=-math.ceil(most))
    with pytest.raises(ScenarioError, match="climb_m: -402 m over half the helix"):
        flightsim.Scenario.build(**doc)
    # the acceptance sphere: just inside the single waypoint's distance it finishes at once
    wp = flightsim.load_scenario("waypoint").to_dict()
    distance = float(np.linalg.norm(wp["guidance"]["offset_m"]))
    wp["guidance"]["acceptance_radius_m"] = math.floor(distance)
    flightsim.Scenario.build(**wp)
    wp["guidance"]["acceptance_radius_m"] = math.ceil(distance)
    with pytest.raises(ScenarioError, match="would pass them all at t = 0"):
        flightsim.Scenario.build(**wp)


def test_a_run_records_the_resolved_radius(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    doc = _helix()
    doc.update(plants=["linear"], duration_s=1.0, controllers=doc["controllers"][1:])
    doc["guidance"]["capture_s"] = 0.5
    doc["outputs"]["plots"] = False
    path = tmp_path / "auto.yaml"
    path.write_text(json.dumps(doc))  # JSON is YAML
    assert cli.main(["validate", str(path)]) == 0
    assert capsys.readouterr().out.rstrip().endswith("; guidance radius_m: auto = 7657 m")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "runs")]) == 0
    folder = tmp_path / "runs" / "helix"
    g = json.loads((folder / "summary.json").read_text())["guidance"]
    assert g["law"] == "algorithm2" and g["trajectory"] == "semi_helix"
    assert g["radius_m"] == 7657.0 and g["radius_auto"] is True
    assert g["steady_bank_rad"] == pytest.approx(steady_bank_rad(V_MPS, 7657.0))
    assert g["steady_bank_rad"] <= AUTO_BANK_FRACTION * g["phi_limit_rad"]
    assert g["start_heading_rad"] == 0.0
    assert "radius_m: auto" in (folder / "scenario.resolved.yaml").read_text()


def test_the_trim_conditions_study_runs(capsys: pytest.CaptureFixture[str]) -> None:
    # benchmarks/trim_conditions.py (the table in docs/results.md) on its smallest case: the 54 s
    # waypoint scenario at one other trim, linear plant only.
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "trim_conditions.py"
    spec = importlib.util.spec_from_file_location("trim_conditions", path)
    assert spec is not None and spec.loader is not None
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    assert study.main(["waypoint", "--at", "2000:140", "--plants", "linear",
                       "--heading-rad", "-0.7"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines()
            if line.startswith("| 2000 m, 140 m/s")]
    assert [row.split(" | ")[3] for row in rows] == ["linear-empc", "linear-impc"]
    assert all(" | completed | " in row for row in rows)
