"""scenarios/thesis_generic_faults.yaml (thesis §5.2) against issue 4's acceptance figures.

Linear plant, generic longitudinal model, Table 5.8 faults. Per fault step and actuator the LOE
estimate must reach and stay within ±0.05 of the truth within 2.0 s, and never leave [−1, 0];
the efficient MPC with eq. 58 must end the last fault segment within 2 % of the setpoint change
in both CVs, and without reconfiguration be measurably worse (the thesis: up to 210 %); the
integral-action MPC's largest tracking error stays near the thesis's 35 %.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightsim.api import run_scenario_file
from flightsim.results.csv import read_history_csv
from flightsim.sim.history import TimeHistory

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "thesis_generic_faults.yaml"
SCALE = {"z_down_m": 18.0, "u_mps": 25.0}  # setpoint changes: the ramp's peak, the u step
FIRST_FAULT_S = 1.6


def _fly(tmp: Path, doc: dict[str, Any]) -> tuple[dict[str, dict[str, Any]], Path]:
    path = tmp / f"{doc['name']}.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert run_scenario_file(path, tmp, plots=False, jobs=2) == 0
    folder = tmp / doc["name"]
    runs = json.loads((folder / "summary.json").read_text())["runs"]
    return {r["controller"]: r for r in runs}, folder


@pytest.fixture(scope="module")
def faulty(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, dict[str, Any]], Path]:
    return _fly(tmp_path_factory.mktemp("generic"), yaml.safe_load(SCENARIO.read_text()))


@pytest.fixture(scope="module")
def fault_free(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    doc = copy.deepcopy(yaml.safe_load(SCENARIO.read_text()))
    doc.update(name="generic_fault_free", faults=[])
    return _fly(tmp_path_factory.mktemp("generic_ff"), doc)[0]


def _errors_pct(h: TimeHistory) -> dict[str, np.ndarray]:
    return {cv: np.abs(h[cv] - h[f"sp_{cv}"]) / s * 100.0 for cv, s in SCALE.items()}


@pytest.mark.parametrize("controller", ["impc", "empc-noreconf", "empc", "empc-tskf"])
def test_every_fault_step_is_estimated_within_2_s(faulty: tuple[dict[str, Any], Path],
                                                  controller: str) -> None:
    runs, folder = faulty
    r = runs[controller]
    assert r["status"] == "completed" and r["constraint_violations"] == 0
    for surface in ("throttle", "elevator"):
        steps = r["fault_estimation"][surface]["steps"]
        assert [s["t_s"] for s in steps] == [1.6, 8.25, 12.25]
        for s in steps:
            assert s["settling_time_s"] is not None and s["settling_time_s"] <= 2.0, (surface, s)
            assert abs(s["final_error"]) <= 0.05
    h = read_history_csv(folder / r["timeseries"])
    for surface in ("throttle", "elevator"):
        assert h[f"loe_est_{surface}"].min() >= -1.0 and h[f"loe_est_{surface}"].max() <= 0.0


def test_reconfiguration_ends_the_last_segment_on_the_setpoints(
        faulty: tuple[dict[str, Any], Path]) -> None:
    runs, folder = faulty
    for name in ("empc", "empc-computed-ld", "empc-tskf"):
        err = _errors_pct(read_history_csv(folder / runs[name]["timeseries"]))
        for cv, e in err.items():
            assert e[-1] < 2.0, (name, cv, e[-1])
    no = _errors_pct(read_history_csv(folder / runs["empc-noreconf"]["timeseries"]))
    h = read_history_csv(folder / runs["empc-noreconf"]["timeseries"])
    after = h.t_s >= FIRST_FAULT_S
    assert no["z_down_m"][-1] > 50.0  # never reaches the height setpoint (thesis Fig. 5.19)
    assert no["z_down_m"][after].max() > 150.0  # thesis: up to 210 %


def test_integral_action_absorbs_the_faults(faulty: tuple[dict[str, Any], Path]) -> None:
    runs, folder = faulty
    h = read_history_csv(folder / runs["impc"]["timeseries"])
    err = _errors_pct(h)
    after = h.t_s >= FIRST_FAULT_S
    assert err["z_down_m"][after].max() < 35.0  # thesis: at most 35 %
    assert err["z_down_m"][-1] < 2.0 and err["u_mps"][-1] < 2.0


def test_fault_free_runs_raise_no_false_alarm(fault_free: dict[str, dict[str, Any]]) -> None:
    for name in ("impc", "empc-noreconf", "empc", "empc-computed-ld", "empc-tskf"):
        fe = fault_free[name]["fault_estimation"]
        assert not any(v["false_alarm"] for v in fe.values()), (name, fe)


def test_computed_l_and_d_with_eq58_settle_late_once(faulty: tuple[dict[str, Any], Path]) -> None:
    """The shortfall of the DARE's L and D at dT 0.01 s: the throttle step at 8.25 s."""
    steps = faulty[0]["empc-computed-ld"]["fault_estimation"]["throttle"]["steps"]
    assert 3.0 < steps[1]["settling_time_s"] < 4.0
    others = [s["settling_time_s"] for s in steps[::2]]
    assert all(t <= 2.0 for t in others)
