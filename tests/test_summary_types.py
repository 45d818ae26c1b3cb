"""Typed run summaries: summary.json entries read back and written again, unchanged."""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import yaml

from flightsim.api import run_scenario_file
from flightsim.resources import scenarios_dir
from flightsim.results.metrics import StepMetrics
from flightsim.results.summary import (
    ErrorStats,
    FaultEstimateError,
    FaultStepMetrics,
    FaultSteps,
    QPLoopSummary,
    QPStats,
    QPSummary,
    RunSummary,
    SolveTime,
    Timing,
    TrackingError,
    UnconstrainedInput,
    ViolationCount,
    tracking_stats,
)
from flightsim.results.table import format_run_table
from flightsim.sim.history import TimeHistory
from flightsim.sim.status import RunStatus

#: MPC loops (QP, unconstrained optimum, a step response) on a linear model.
MPC_DOC: dict[str, Any] = {
    "name": "types_mpc",
    "duration_s": 4.0,
    "plants": ["linear"],
    "model": "f16_longitudinal",
    "controllers": [
        {"name": "empc", "type": "empc", "dt_s": 0.01,
         "loop": {"horizons_s": [1.5, 2.0], "Q": [10.7639, 527.4312], "R": [20, 50]}},
        {"name": "empc-unconstrained", "type": "empc", "dt_s": 0.01,
         "loop": {"horizons_s": [1.5, 2.0], "Q": [10.7639, 527.4312], "R": [2, 50],
                  "constrained": False}},
    ],
    "setpoints": {"v_mps": [[0, 0], [1, 3.048]]},
    "limits": {"throttle": {"rate_max_per_s": 4.0}},
    "outputs": {"plots": False, "settle_s": 1.0},
}

#: An LQR: no QP, no unconstrained optimum.
LQR_DOC: dict[str, Any] = {
    "name": "types_lqr",
    "duration_s": 3.0,
    "plants": ["linear"],
    "model": "reduced_longitudinal",
    "controllers": [{"name": "lqr", "type": "lqr", "dt_s": 0.05,
                     "loop": {"Q": [1, 0, 1000, 10], "R": [10, 100]}}],
    "setpoints": {"theta_rad": [[0, 0], [1, 0.02]]},
    "outputs": {"plots": False},
}


def guided_faults_doc() -> dict[str, Any]:
    """waypoint_faults.yaml, short and on the linear plant: guidance, estimators, a fault."""
    doc = yaml.safe_load((scenarios_dir() / "waypoint_faults.yaml").read_text())
    doc.update(name="types_guided", duration_s=6.0, plants=["linear"],
               faults=[{"t_s": 3.0, "surface": "elevator", "loe": -0.5}],
               outputs={"plots": False, "settle_s": 1.5})
    doc["guidance"]["capture_s"] = 1.0
    for controller in doc["controllers"]:  # the layout before the decision layer: none here
        for loop in ("longitudinal", "lateral"):
            controller[loop].pop("decisions", None)
    return doc


@pytest.fixture(scope="module")
def summaries(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    """The summary.json of each short scenario, flown once."""
    pytest.importorskip("jsbsim")  # the guided run's linear plant is JSBSim's linearisation
    tmp = tmp_path_factory.mktemp("summary_types")
    out = {}
    for doc in (copy.deepcopy(MPC_DOC), copy.deepcopy(LQR_DOC), guided_faults_doc()):
        path = tmp / f"{doc['name']}.yaml"
        path.write_text(yaml.safe_dump(doc), encoding="utf-8")
        assert run_scenario_file(path, tmp / "runs", plots=False, jobs=1) == 0
        out[doc["name"]] = json.loads((tmp / "runs" / doc["name"] / "summary.json").read_text())
    return out


def entries(summaries: dict[str, dict[str, Any]]) -> Iterator[dict[str, Any]]:
    for doc in summaries.values():
        yield from doc["runs"]


def test_every_run_entry_reads_back_and_writes_the_same_json(
        summaries: dict[str, dict[str, Any]]) -> None:
    runs = list(entries(summaries))
    assert len(runs) == 5
    for entry in runs:
        back = RunSummary.from_json(entry)
        assert back.to_json() == entry
        # the same text: same keys in the same order, ints stay ints
        assert json.dumps(back.to_json()) == json.dumps(entry)
        assert RunSummary.from_json(back.to_json()) == back


def test_read_back_runs_hold_typed_records(summaries: dict[str, dict[str, Any]]) -> None:
    runs = {(scenario, r["name"]): RunSummary.from_json(r)
            for scenario, doc in summaries.items() for r in doc["runs"]}
    empc = runs["types_mpc", "linear-empc"]
    unc = runs["types_mpc", "linear-empc-unconstrained"]
    guided, lqr = runs["types_guided", "linear-empc"], runs["types_lqr", "linear-lqr"]
    assert empc.status is RunStatus.COMPLETED
    assert all(isinstance(v, ViolationCount) for v in empc.violations_by_surface.values())
    assert all(isinstance(t, Timing) for t in empc.timing.values())
    assert set(empc.timing) >= {"plant", "controller"}
    assert all(isinstance(e, TrackingError) for e in empc.tracking_error.values())
    assert isinstance(empc.qp, QPSummary) and isinstance(empc.qp.solve_time_us, SolveTime)
    assert empc.qp.solves > 0 and empc.qp.by_loop["loop"].steps == empc.qp.steps
    assert type(empc.qp.by_loop["loop"]) is QPLoopSummary
    assert unc.qp is not None and unc.qp.solves == 0
    assert unc.unconstrained_input is not None
    assert isinstance(unc.unconstrained_input["elevator"], UnconstrainedInput)
    assert unc.unconstrained_input["elevator"].position_excess > 0
    (step,) = empc.step_response["v_mps"]
    assert isinstance(step, StepMetrics) and step.t_step_s == pytest.approx(1.0)
    assert lqr.qp is None and lqr.unconstrained_input is None and lqr.path_error_m is None
    assert isinstance(guided.path_error_m, ErrorStats) and guided.path_error_m.rms is not None
    assert isinstance(guided.altitude_error_m, ErrorStats)
    assert guided.fault_estimation is not None
    elevator = guided.fault_estimation["elevator"]
    assert isinstance(elevator, FaultSteps)
    (fault,) = elevator.steps
    assert isinstance(fault, FaultStepMetrics)
    assert fault.t_s == pytest.approx(3.0) and fault.true_loe == -0.5
    assert isinstance(guided.fault_estimate_error, FaultEstimateError)
    assert guided.fault_estimate_error.faulted == ("elevator",)


# --- the summary.json layout of the code before the records were typed ------------------------

#: Key order of every mapping of a run entry, as summary.json had it before the records were
#: typed (flown with that code); ``*`` stands for a surface, CV, timed part or loop name.
KEY_ORDER: dict[str, tuple[str, ...]] = {
    "": ("name", "plant", "controller", "controller_type", "status", "reason", "event_time_s",
         "timeseries", "plot", "sim_time_s", "wall_time_s", "real_time_factor",
         "constraint_violations", "violations_by_surface", "input_clips", "timing_us_per_step",
         "engine", "tracking_error", "step_response", "qp", "unconstrained_input", "path_error_m",
         "altitude_error_m", "fault_estimation", "fault_estimate_error", "units"),
    "violations_by_surface.*": ("position", "rate"),
    "timing_us_per_step.*": ("mean", "median", "p99", "calls"),
    "engine": ("name", "parts", "compile_s"),  # issue 18: how the loops were stepped
    "tracking_error.*": ("rms", "max_abs", "settled_from_s", "settled_max_abs", "settled_rms",
                         "final"),
    "step_response.*[]": ("t_step_s", "t_end_s", "setpoint_from", "setpoint_to", "initial",
                          "final", "peak", "peak_time_s", "overshoot_pct",
                          "overshoot_final_pct", "settling_time_s", "steady_state_error"),
    "qp": ("steps", "solves", "unconstrained_steps", "fallbacks", "constraint_use",
           "iterations_mean", "iterations_min", "iterations_max", "solve_time_us", "statuses",
           "by_loop"),
    "qp.solve_time_us": ("mean", "p99"),
    "qp.by_loop.*": ("steps", "solves", "unconstrained_steps", "fallbacks", "constraint_use",
                     "iterations_mean", "iterations_min", "iterations_max", "solve_time_us",
                     "statuses"),
    "qp.by_loop.*.solve_time_us": ("mean", "p99"),
    "unconstrained_input.*": ("min", "max", "position_excess", "steps_outside_position",
                              "rate_demand_max_per_s", "steps_over_rate"),
    "path_error_m": ("rms", "max"),
    "altitude_error_m": ("rms", "max"),
    "fault_estimation.*": ("steps", "false_alarm"),
    "fault_estimation.*.steps[]": ("t_s", "true_loe", "detection_delay_s", "settling_time_s",
                                   "final_error"),
    "fault_estimate_error": ("max", "surfaces", "faulted"),
}
#: Keys a guided run's entry has after ``altitude_error_m`` since issue 14.
MISSION_KEYS = ("cross_track_m", "vertical_track_m", "mission_complete_s", "path_fraction_flown")
#: Mappings keyed by names (surfaces, CVs, parts, loops, statuses, columns).
NAMED = {"violations_by_surface", "input_clips", "timing_us_per_step", "tracking_error",
         "step_response", "unconstrained_input", "fault_estimation", "qp.by_loop",
         "fault_estimate_error.surfaces", "units", "qp.statuses", "qp.by_loop.*.statuses"}
#: Leaves that were JSON integers (None allowed where marked below).
INTEGERS = {"constraint_violations", "violations_by_surface.*.position",
            "violations_by_surface.*.rate", "input_clips.*", "timing_us_per_step.*.calls",
            "qp.steps", "qp.solves", "qp.unconstrained_steps", "qp.fallbacks",
            "qp.iterations_min", "qp.iterations_max", "qp.statuses.*",
            "qp.by_loop.*.steps", "qp.by_loop.*.solves", "qp.by_loop.*.unconstrained_steps",
            "qp.by_loop.*.fallbacks", "qp.by_loop.*.iterations_min",
            "qp.by_loop.*.iterations_max", "qp.by_loop.*.statuses.*",
            "unconstrained_input.*.steps_outside_position", "unconstrained_input.*.steps_over_rate"}
OPTIONAL_INTEGERS = {"qp.iterations_min", "qp.iterations_max", "qp.by_loop.*.iterations_min",
                     "qp.by_loop.*.iterations_max"}
BOOLEANS = {"fault_estimation.*.false_alarm"}
TEXT = {"name", "plant", "controller", "controller_type", "status", "timeseries", "units.*",
        "fault_estimate_error.faulted[]", "reason", "plot", "engine.name", "engine.parts[]"}


def layout(entry: dict[str, Any]) -> tuple[dict[str, tuple[str, ...]], dict[str, set[type]]]:
    """Return the key order of each mapping and the value types of each leaf, by path."""
    keys: dict[str, tuple[str, ...]] = {}
    leaves: dict[str, set[type]] = {}

    def walk(value: Any, path: str) -> None:
        if isinstance(value, dict):
            named = path in NAMED
            if not named:
                assert keys.setdefault(path, tuple(value)) == tuple(value), path
            for k, v in value.items():
                walk(v, f"{path}.*" if named else f"{path}.{k}" if path else k)
        elif isinstance(value, list):
            for v in value:
                walk(v, f"{path}[]")
        else:
            leaves.setdefault(path, set()).add(type(value))

    walk(entry, "")
    return keys, leaves


def test_entries_keep_the_layout_of_the_untyped_summary(
        summaries: dict[str, dict[str, Any]]) -> None:
    seen: set[str] = set()
    for entry in entries(summaries):
        typed = RunSummary.from_json(entry).to_json()
        # issue 14's mission keys, in guided runs only, follow altitude_error_m (their layout:
        # tests/test_mission_metrics.py); the rest is as before
        keys, leaves = layout({k: v for k, v in typed.items() if k not in MISSION_KEYS})
        for path, order in keys.items():
            assert order == KEY_ORDER[path], path
        seen |= set(keys)
        for path, types in leaves.items():
            allowed: set[type]
            if path in INTEGERS:
                allowed = {int, type(None)} if path in OPTIONAL_INTEGERS else {int}
            elif path in BOOLEANS:
                allowed = {bool}
            elif path in TEXT:
                allowed = {str, type(None)}
            else:
                allowed = {float, type(None)}
            assert types <= allowed, (path, types)
    assert seen == set(KEY_ORDER)  # the runs exercise every record


def test_the_run_table_reads_the_entries_as_before(summaries: dict[str, dict[str, Any]]) -> None:
    rows = list(entries(summaries))
    back = [RunSummary.from_json(r).to_json() for r in rows]
    table = format_run_table(back)
    assert table == format_run_table(rows)
    lines = table.splitlines()
    assert len(lines) == 2 + len(rows) and lines[0].startswith("plant")
    guided = next(line for line in lines if " impc " in line)  # types_guided's
    assert "—" not in guided.split()[3:8]  # path, altitude and fault errors, QP counts


# --- records without a flight ---------------------------------------------------------------


@pytest.mark.parametrize("status", [RunStatus.PENDING, RunStatus.FAILED])
def test_a_run_without_a_flight_round_trips(status: RunStatus) -> None:
    run = RunSummary(name="linear-lqr", plant="linear", controller="lqr", controller_type="lqr",
                     status=status, reason="x" if status is RunStatus.FAILED else None)
    entry = run.to_json()
    assert entry["violations_by_surface"] == {} and entry["timing_us_per_step"] == {}
    assert entry["qp"] is None and entry["fault_estimation"] is None
    assert entry["real_time_factor"] is None
    assert RunSummary.from_json(entry) == run
    assert RunSummary.from_json(entry).to_json() == entry


def test_qp_summary_is_qp_stats_to_json_plus_by_loop() -> None:
    a = QPStats(steps=10, solves=2, unconstrained_steps=8, fallbacks=0, iterations=(3, 5),
                solve_times_s=(1e-5, 3e-5), statuses={"converged": 2})
    b = QPStats(steps=10, solves=0, unconstrained_steps=10, fallbacks=0, iterations=(),
                solve_times_s=(), statuses={})
    qp = QPSummary.from_loops({"longitudinal": a, "lateral": b})
    entry = qp.to_json()
    assert list(entry) == [*QPStats.merge([a, b]).to_json(), "by_loop"]
    assert {k: v for k, v in entry.items() if k != "by_loop"} == QPStats.merge([a, b]).to_json()
    assert entry["by_loop"] == {"longitudinal": a.to_json(), "lateral": b.to_json()}
    assert entry["constraint_use"] == 0.1 and entry["iterations_min"] == 3
    assert entry["by_loop"]["lateral"]["iterations_mean"] is None
    assert entry["solve_time_us"]["mean"] == pytest.approx(20.0)
    assert QPSummary.from_json(entry) == qp


def test_from_json_refuses_unknown_or_missing_keys() -> None:
    with pytest.raises(ValueError, match="ViolationCount"):
        ViolationCount.from_json({"position": 1})
    with pytest.raises(ValueError, match="StepMetrics"):
        StepMetrics.from_json({"t_step_s": 1.0})
    with pytest.raises(ValueError, match="QP block"):
        QPLoopSummary.from_json({"steps": 1})
    with pytest.raises(ValueError, match="FaultSteps"):
        FaultSteps.from_json({"steps": [], "false_alarm": False, "extra": 1})


def test_fault_steps_read_the_controllers_summary_shape() -> None:
    from controllers.fdd import fault_estimation_summary

    t = np.arange(0.0, 10.0, 0.1)
    truth = np.where(t >= 5.0, -0.5, 0.0)
    est = np.where(t >= 5.5, -0.49, 0.0)
    plain = fault_estimation_summary(t, truth[:, None], est[:, None], ["elevator"])
    typed = FaultSteps.from_json(plain["elevator"])
    assert typed.to_json() == plain["elevator"]
    (step,) = typed.steps
    assert step.t_s == pytest.approx(5.0) and step.detection_delay_s == pytest.approx(0.5)


def test_heading_errors_are_wrapped() -> None:
    t = np.arange(4) * 0.5
    psi = np.array([3.1, -3.1, 0.1, -3.0])
    sp = np.array([-3.1, 3.1, 0.0, 3.0])
    h = TimeHistory(t_s=t, names=("psi_rad", "sp_psi_rad"), data=np.column_stack([psi, sp]))
    (err,) = tracking_stats(h, ["psi_rad"], settled_from_s=1.0).values()
    expected = np.array([3.1 + 3.1 - 2 * np.pi, 2 * np.pi - 6.2, 0.1, 2 * np.pi - 6.0])
    assert err.final == pytest.approx(expected[-1])
    assert err.max_abs == pytest.approx(np.max(np.abs(expected)))
    assert err.settled_rms == pytest.approx(np.sqrt(np.mean(expected[2:] ** 2)))
    assert err.settled_from_s == 1.0
