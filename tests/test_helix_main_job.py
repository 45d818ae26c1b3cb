"""The main job, scenarios/helix_faults.yaml, against issue 5's acceptance figures.

All four runs (JSBSim and linear plant × efficient MPC with reconfiguration and integral-action
MPC, each with an observer bank) must complete without a limit violation; on JSBSim the efficient
MPC must keep the path error RMS within 150 m and the altitude error within 100 m after capture,
and estimate the 50 % elevator and aileron losses within ±0.1 from 20 s after the fault on. The
same run without reconfiguration must be measurably worse (the reason reconfiguration exists).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightsim.api import run_scenario_file
from flightsim.results.csv import read_history_csv

ROOT = Path(__file__).resolve().parents[1]
MAIN = ROOT / "scenarios" / "helix_faults.yaml"
FAULT_S, BAND = 97.5, 0.1


@pytest.fixture(scope="module")
def main_job(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Path]:
    out = tmp_path_factory.mktemp("helix")
    assert run_scenario_file(MAIN, out, plots=False, jobs=2) == 0
    folder = out / "helix_faults"
    return json.loads((folder / "summary.json").read_text()), folder


def _runs(doc: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {r["name"]: r for r in doc["runs"]}


def test_all_four_runs_complete_within_the_limits(main_job: tuple[dict[str, Any], Path]) -> None:
    doc, folder = main_job
    runs = _runs(doc)
    assert sorted(runs) == ["jsbsim-empc", "jsbsim-impc", "linear-empc", "linear-impc"]
    for r in runs.values():
        assert r["status"] == "completed", (r["name"], r["reason"])
        assert r["constraint_violations"] == 0
        assert r["qp"]["fallbacks"] == 0
    assert (folder / "reference.csv").exists()
    assert set(doc["comparison"]) == {"empc", "impc"}


@pytest.mark.parametrize("run", ["jsbsim-empc", "jsbsim-impc", "linear-empc", "linear-impc"])
def test_path_and_altitude_errors(main_job: tuple[dict[str, Any], Path], run: str) -> None:
    r = _runs(main_job[0])[run]
    assert r["path_error_m"]["rms"] <= 150.0
    assert r["altitude_error_m"]["max"] <= 100.0


@pytest.mark.parametrize("run", ["jsbsim-empc", "linear-empc"])
def test_elevator_and_aileron_loss_estimated_within_band(main_job: tuple[dict[str, Any], Path],
                                                         run: str) -> None:
    doc, folder = main_job
    h = read_history_csv(folder / _runs(doc)[run]["timeseries"])
    after = h.t_s >= FAULT_S + 20.0 - 1e-9
    for surface in ("elevator", "aileron"):
        assert np.all(h[f"loe_true_{surface}"][after] == -0.5)
        err = np.abs(h[f"loe_est_{surface}"][after] + 0.5)
        assert err.max() <= BAND, (surface, err.max())
        est = h[f"loe_est_{surface}"]
        assert est.min() >= -1.0 and est.max() <= 0.0


def test_without_reconfiguration_the_jsbsim_flight_is_measurably_worse(
        tmp_path: Path, main_job: tuple[dict[str, Any], Path]) -> None:
    doc = yaml.safe_load(MAIN.read_text())
    empc = next(c for c in doc["controllers"] if c["name"] == "empc")
    for loop in ("longitudinal", "lateral"):
        empc[loop]["reconfiguration"] = "off"
        empc[loop].pop("reconfigure_inputs")
    doc.update(name="noreconf", plants=["jsbsim"], controllers=[{**empc, "name": "empc-noreconf"}])
    path = tmp_path / "noreconf.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert run_scenario_file(path, tmp_path, plots=False) == 0
    worse = json.loads((tmp_path / "noreconf" / "summary.json").read_text())["runs"][0]
    best = _runs(main_job[0])["jsbsim-empc"]
    assert worse["path_error_m"]["rms"] > 3.0 * best["path_error_m"]["rms"]


@pytest.mark.parametrize("run", ["jsbsim-empc", "jsbsim-impc", "linear-empc", "linear-impc"])
def test_the_faults_are_declared_on_their_surfaces_and_nothing_else(
        main_job: tuple[dict[str, Any], Path], run: str) -> None:
    decisions = _runs(main_job[0])[run]["fault_decisions"]
    assert set(decisions) == {"throttle", "elevator", "aileron", "rudder"}
    for surface in ("elevator", "aileron"):
        d = decisions[surface]
        assert d["type"] == "loe" and d["isolated"] is True and d["false_alarms"] == 0
        assert 0.0 < d["detection_delay_s"] <= 3.0
    for surface in ("throttle", "rudder"):  # healthy: never declared
        assert decisions[surface]["declared_at_s"] is None
        assert decisions[surface]["false_alarms"] == 0


REFERENCE = ROOT / "tests" / "data" / "reference" / "helix_faults_every_1s.npz"


@pytest.mark.parametrize("run", ["jsbsim-empc", "jsbsim-impc", "linear-empc", "linear-impc"])
def test_csvs_equal_the_checked_in_reference_run(main_job: tuple[dict[str, Any], Path],
                                                 run: str) -> None:
    # Every 100th row (1 s) of the main job's CSVs as flown with the shipped default QP solver,
    # the dual active set (issue 12; against the Hildreth reference it replaced, states within
    # 1e-9 of each column's scale, only the QP iteration and mode columns differ), with the
    # fault decisions on (issue 11: 12 more columns, every other one bit-equal; then the
    # 4 loe_fault_<surface> columns, the others equal to the CSV's last digit): the same
    # columns in the same order, every value equal to 1e-9 (the CSVs carry 10 significant
    # digits, so a last-digit flip is the most a refactor may cause). Regenerate with
    # tests/data/reference/make_reference.py (its docstring).
    ref = np.load(REFERENCE)
    key = run.replace("-", "_")
    history = read_history_csv(main_job[1] / f"{run}.csv")
    assert history.columns == tuple(str(c) for c in ref[f"{key}__columns"])
    rows = ref[f"{key}__rows"]
    assert history.t_s.size == rows[-1] + 1
    flown = np.column_stack([history.t_s, history.data])[rows]
    np.testing.assert_allclose(flown, ref[f"{key}__data"], rtol=1e-9, atol=1e-9)


def test_the_run_table_quoted_in_the_results_is_what_this_flight_prints(
        main_job: tuple[dict[str, Any], Path]) -> None:
    # docs/results.md quotes the main job's run table (a `main-job` block): the same flight,
    # made here once for every test of this module, must print the same figures
    from test_results_doc import CHECK as check

    from flightsim.results.table import format_run_table

    (block,) = [b for b in check.blocks(check.RESULTS.read_text(encoding="utf-8"))
                if b.kind == "main-job"]
    lines = block.expected.splitlines()
    table = [line for line in lines if line.startswith(("plant ", "------", "jsbsim ",
                                                         "linear "))]
    quoted = check.Block("main-job", block.commands, "\n".join(table) + "\n", block.line)
    doc, _ = main_job
    assert check.mismatch(quoted, format_run_table(doc["runs"]) + "\n") is None
