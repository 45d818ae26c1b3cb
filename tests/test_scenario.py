"""Scenario loader: round trips, defaults, and one clean ScenarioError per malformed input."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flightsim.errors import ScenarioError
from flightsim.resources import scenarios_dir
from flightsim.scenario import (
    LoopName,
    PlantKind,
    SetpointSchedule,
    dump_resolved,
    load_scenario,
    parse_scenario,
)
from flightsim.scenario.fields import KeyPath
from flightsim.sim.limits import F16_LIMITS

SHIPPED = sorted(scenarios_dir().glob("*.yaml"))

AIRCRAFT_DOC: dict[str, Any] = {
    "name": "t",
    "duration_s": 10.0,
    "plants": ["linear"],
    "aircraft": {"trim": {"altitude_m": 3048.0, "airspeed_mps": 152.4}},
    "controllers": [{
        "name": "lqr",
        "type": "lqr",
        "dt_s": 0.02,
        "longitudinal": {"cvs": ["airspeed_mps", "alt_m"], "Q": [1, 0, 100, 400, 0.01],
                         "R": [100, 900], "integral_cvs": ["airspeed_mps"],
                         "Q_integral": [0.05]},
        "lateral": {"Q": [1000, 400, 10, 10, 1], "R": [400, 400]},
    }],
    "setpoints": {"alt_m": [[0, 0], [5, 20]]},
    "faults": [{"t_s": 5.0, "surface": "elevator", "loe": -0.5}],
}

MODEL_DOC: dict[str, Any] = {
    "name": "m",
    "duration_s": 5.0,
    "plants": ["linear"],
    "model": "reduced_longitudinal",
    "controllers": [{"name": "lqr", "type": "lqr", "dt_s": 0.05,
                     "loop": {"Q": [1, 0, 1000, 10], "R": [10, 100]}}],
}


def write(tmp_path: Path, doc: Any, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else yaml.safe_dump(doc), encoding="utf-8")
    return path


def error_of(tmp_path: Path, doc: Any) -> str:
    path = write(tmp_path, doc)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert message.startswith(str(path)), message
    assert "\n" not in message
    assert info.value.exit_status == 2
    return message


# --- loading, defaults, round trip ------------------------------------------------------------


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenarios_load_and_round_trip(path: Path, tmp_path: Path) -> None:
    scenario = load_scenario(path)
    again = load_scenario(write(tmp_path, dump_resolved(scenario), "resolved.yaml"))
    assert again == scenario
    assert dump_resolved(again) == dump_resolved(scenario)


def test_both_issue_scenarios_are_shipped() -> None:
    assert {"lqr_altitude_step", "lqr_linear_thesis"} <= {p.stem for p in SHIPPED}


def test_defaults_are_filled(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, AIRCRAFT_DOC))
    assert s.plant_dt_s == 0.01 and s.seed == 0 and s.description == ""
    assert s.plants == (PlantKind.LINEAR,)
    assert s.outputs.plots is True and s.outputs.settle_s == 20.0
    assert s.divergence.min_alt_m == 100.0 and s.divergence.max_abs_alpha_rad == 0.7
    assert s.limits.names == ("throttle", "elevator", "aileron", "rudder")
    assert s.limits == F16_LIMITS
    c = s.controllers[0]
    assert c.type == "lqr"
    lat = c.loops[1]
    assert lat.loop is LoopName.LATERAL and lat.cvs == ("beta_rad", "phi_rad")
    assert lat.integral_cvs == () and lat.Q_integral == ()
    assert s.run_names == ("linear-lqr",)
    assert s.setpoint("alt_m").schedule.value_at(4.99) == 0.0
    assert s.setpoint("alt_m").schedule.value_at(5.0) == 20.0
    assert s.setpoint("airspeed_mps").schedule.value_at(7.0) == 0.0


def test_round_trip_of_a_full_document(tmp_path: Path) -> None:
    doc = copy.deepcopy(AIRCRAFT_DOC)
    doc.update(seed=7, plant_dt_s=0.005, description="x", noise={"measurement_std":
                                                                  {"alt_m": 0.5}},
               limits={"throttle": {"max": 0.9}}, divergence={"min_alt_m": 50.0},
               outputs={"plots": False, "settle_s": 5.0})
    s = load_scenario(write(tmp_path, doc))
    assert s.limits.position_max[0] == 0.9 and s.limits.rate_max_per_s[0] == 0.8
    assert s.noise.measurement_std == (("alt_m", 0.5),)
    assert load_scenario(write(tmp_path, dump_resolved(s), "r.yaml")) == s


def test_model_pair_form_loads(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["model"] = {"longitudinal": "reduced_longitudinal", "lateral": "reduced_lateral"}
    loop = {"Q": [1, 0, 1000, 10], "R": [10, 100]}
    doc["controllers"][0] = {"name": "lqr", "type": "lqr", "dt_s": 0.05,
                             "longitudinal": loop, "lateral": loop}
    s = load_scenario(write(tmp_path, doc))
    assert s.model is not None and s.model.is_aircraft
    assert s.controllers[0].cvs == ("airspeed_mps", "theta_rad", "beta_rad", "phi_rad")
    assert load_scenario(write(tmp_path, dump_resolved(s), "r.yaml")) == s


def test_exponent_without_a_dot_is_a_number(tmp_path: Path) -> None:
    text = yaml.safe_dump(AIRCRAFT_DOC).replace("plants:", "plant_dt_s: 1e-2\nplants:")
    assert load_scenario(write(tmp_path, text)).plant_dt_s == 0.01


def test_faults_are_sorted_by_time(tmp_path: Path) -> None:
    doc = copy.deepcopy(AIRCRAFT_DOC)
    doc["faults"] = [{"t_s": 8, "surface": "aileron", "loe": -0.2},
                     {"t_s": 2, "surface": "elevator", "loe": -1}]
    assert [f.t_s for f in load_scenario(write(tmp_path, doc)).faults] == [2.0, 8.0]


def test_setpoint_schedule_holds_between_steps() -> None:
    s = SetpointSchedule("alt_m", ((1.0, 5.0), (3.0, -2.0)))
    values = [s.schedule.value_at(t) for t in (0.0, 1.0, 2.9, 3.0, 100.0)]
    assert values == [0.0, 5.0, 5.0, -2.0, -2.0]
    assert s.last_change_s == 3.0


def test_the_trim_envelope_is_the_aircraft_data(tmp_path: Path) -> None:
    # The loader reads the envelope from aircraft/f16/aircraft.yaml, as the trim solver does.
    from flightsim.plants.base import F16

    hi = F16.envelope.altitude_m[1]
    doc = {**AIRCRAFT_DOC, "aircraft": {"trim": {"altitude_m": hi}}}
    assert load_scenario(write(tmp_path, doc)).aircraft.trim.altitude_m == hi
    doc["aircraft"]["trim"]["altitude_m"] = hi + 1.0
    with pytest.raises(ScenarioError, match=f"must be <= {hi:g} m"):
        load_scenario(write(tmp_path, doc))


# --- validation: every case names the file and the key path ------------------------------------


def _set(doc: dict[str, Any], path: str, value: Any) -> None:
    """Set ``a.b[0].c`` in ``doc`` (value ``DELETE`` removes the key)."""
    parts = path.replace("]", "").replace("[", ".").split(".")
    node: Any = doc
    for part in parts[:-1]:
        node = node[int(part)] if isinstance(node, list) else node[part]
    last = parts[-1]
    if value is DELETE:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


DELETE = object()

# (id, key path to set, value, expected key path in the message, expected text)
CASES: list[tuple[str, str, Any, str, str]] = [
    ("unknown-top-key", "duraton_s", 5, "duraton_s", "did you mean 'duration_s'"),
    ("missing-name", "name", DELETE, "name", "required key is missing"),
    ("unsafe-name", "name", "../up", "name", "not a usable name"),
    ("duration-nan", "duration_s", math.nan, "duration_s", "finite"),
    ("duration-inf", "duration_s", math.inf, "duration_s", "finite"),
    ("duration-zero", "duration_s", 0, "duration_s", "must be > 0"),
    ("duration-string", "duration_s", "ten", "duration_s", "expected a number"),
    ("duration-bool", "duration_s", True, "duration_s", "expected a number"),
    ("seed-float", "seed", 1.5, "seed", "expected an integer"),
    ("plant-dt-negative", "plant_dt_s", -0.01, "plant_dt_s", "must be > 0"),
    ("plants-empty", "plants", [], "plants", "at least 1"),
    ("plant-unknown", "plants", ["jsbism"], "plants[0]", "did you mean 'jsbsim'"),
    ("plant-twice", "plants", ["linear", "linear"], "plants[1]", "listed twice"),
    ("aircraft-type", "aircraft.type", "f15", "aircraft.type", "expected one of f16"),
    ("trim-too-high", "aircraft.trim.altitude_m", 20000, "aircraft.trim.altitude_m",
     "must be <= 15000"),
    ("trim-too-slow", "aircraft.trim.airspeed_mps", 20, "aircraft.trim.airspeed_mps",
     "must be >= 60"),
    ("trim-unknown-key", "aircraft.trim.alt_m", 1, "aircraft.trim.alt_m", "did you mean"),
    ("no-controllers", "controllers", [], "controllers", "at least 1"),
    ("controller-type", "controllers[0].type", "lqrr", "controllers[0].type",
     "did you mean 'lqr'"),
    ("controller-dt-zero", "controllers[0].dt_s", 0.0, "controllers[0].dt_s", "must be > 0"),
    ("controller-dt-multiple", "controllers[0].dt_s", 0.025, "controllers[0].dt_s",
     "whole multiple of plant_dt_s"),
    ("controller-dt-long", "controllers[0].dt_s", 20.0, "controllers[0].dt_s", "must be <= 10"),
    ("controller-missing-loop", "controllers[0].lateral", DELETE, "controllers[0].lateral",
     "required key is missing"),
    ("controller-unknown-key", "controllers[0].horizon", 3, "controllers[0].horizon",
     "unknown key"),
    ("Q-length", "controllers[0].longitudinal.Q", [1, 2, 3, 4], "controllers[0].longitudinal.Q",
     "expected 5 weights"),
    ("Q-negative", "controllers[0].longitudinal.Q", [1, -1, 1, 1, 1],
     "controllers[0].longitudinal.Q[1]", "must be >= 0"),
    ("Q-not-list", "controllers[0].longitudinal.Q", 5, "controllers[0].longitudinal.Q",
     "expected a list"),
    ("R-zero", "controllers[0].lateral.R", [0, 1], "controllers[0].lateral.R[0]", "must be > 0"),
    ("cvs-unknown", "controllers[0].longitudinal.cvs", ["airspeed_mps", "altitude"],
     "controllers[0].longitudinal.cvs[1]", "did you mean 'alt_m'"),
    ("cvs-lateral-state", "controllers[0].longitudinal.cvs", ["phi_rad"],
     "controllers[0].longitudinal.cvs[0]", "not a longitudinal state"),
    ("cvs-twice", "controllers[0].longitudinal.cvs", ["alt_m", "alt_m"],
     "controllers[0].longitudinal.cvs[1]", "listed twice"),
    ("integral-not-cv", "controllers[0].longitudinal.integral_cvs", ["theta_rad"],
     "controllers[0].longitudinal.integral_cvs[0]", "not a CV of this loop"),
    ("Q-integral-missing", "controllers[0].longitudinal.Q_integral", DELETE,
     "controllers[0].longitudinal.Q_integral", "required when integral_cvs"),
    ("Q-integral-length", "controllers[0].longitudinal.Q_integral", [1, 2],
     "controllers[0].longitudinal.Q_integral", "expected 1 weights"),
    ("setpoint-unknown-cv", "setpoints.alt", [[0, 1]], "setpoints.alt", "did you mean 'alt_m'"),
    ("setpoint-not-pair", "setpoints.alt_m", [[0, 1, 2]], "setpoints.alt_m[0]",
     "[t_s, value] pair"),
    ("setpoint-time-order", "setpoints.alt_m", [[5, 1], [2, 0]], "setpoints.alt_m[1][0]",
     "must increase"),
    ("setpoint-after-end", "setpoints.alt_m", [[11, 1]], "setpoints.alt_m[0][0]",
     "must be <= 10"),
    ("setpoint-value-nan", "setpoints.alt_m", [[0, math.nan]], "setpoints.alt_m[0][1]",
     "finite"),
    ("fault-loe-positive", "faults[0].loe", 0.5, "faults[0].loe", "must be <= 0"),
    ("fault-loe-below", "faults[0].loe", -1.5, "faults[0].loe", "must be >= -1"),
    ("fault-surface", "faults[0].surface", "elevater", "faults[0].surface",
     "did you mean 'elevator'"),
    ("fault-late", "faults[0].t_s", 11.0, "faults[0].t_s", "must be <= 10"),
    ("fault-missing-loe", "faults[0].loe", DELETE, "faults[0].loe", "required key is missing"),
    ("noise-unknown-signal", "noise", {"measurement_std": {"altitude": 1}},
     "noise.measurement_std.altitude", "did you mean 'alt_m'"),
    ("noise-negative", "noise", {"measurement_std": {"alt_m": -1}},
     "noise.measurement_std.alt_m", "must be >= 0"),
    ("limits-min-max", "limits", {"elevator": {"min": 0.3, "max": 0.2}}, "limits.elevator",
     "min must be < max"),
    ("limits-rate-zero", "limits", {"rudder": {"rate_max_per_s": 0}},
     "limits.rudder.rate_max_per_s", "must be > 0"),
    ("limits-surface", "limits", {"flap": {"min": 0}}, "limits.flap", "unknown key"),
    ("outputs-plots", "outputs", {"plots": "yes"}, "outputs.plots", "expected true or false"),
    ("divergence-range", "divergence", {"min_airspeed_mps": 500},
     "divergence.min_airspeed_mps", "must be < max_airspeed_mps"),
    ("both-vehicles", "model", "reduced_longitudinal", "s.yaml:", "exactly one of"),
    ("no-vehicle", "aircraft", DELETE, "s.yaml:", "exactly one of"),
]


@pytest.mark.parametrize(("path", "value", "where", "text"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_validation_names_the_key_path(tmp_path: Path, path: str, value: Any, where: str,
                                       text: str) -> None:
    doc = copy.deepcopy(AIRCRAFT_DOC)
    _set(doc, path, value)
    message = error_of(tmp_path, doc)
    assert f": {where}: " in message or message.startswith(f"{tmp_path}/{where}"), message
    assert text in message, message


def test_duplicate_controller_names(tmp_path: Path) -> None:
    doc = copy.deepcopy(AIRCRAFT_DOC)
    doc["controllers"].append(copy.deepcopy(doc["controllers"][0]))
    assert "controllers[1].name: controller name 'lqr' is used twice" in error_of(tmp_path, doc)


def test_model_errors(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["model"] = "reduced_longitudnal"
    assert "model: 'reduced_longitudnal' is not a library model" in error_of(tmp_path, doc)
    assert "did you mean 'reduced_longitudinal'" in error_of(tmp_path, doc)
    doc = copy.deepcopy(MODEL_DOC)
    doc["plants"] = ["linear", "jsbsim"]
    assert "plants[1]: plant 'jsbsim' cannot fly library models" in error_of(tmp_path, doc)
    doc = copy.deepcopy(MODEL_DOC)
    doc["controllers"][0]["loop"]["Q"] = [1, 1, 1, 1, 1]
    assert "controllers[0].loop.Q: expected 4 weights" in error_of(tmp_path, doc)
    doc = copy.deepcopy(MODEL_DOC)
    doc["model"] = {"longitudinal": "reduced_lateral", "lateral": "reduced_lateral"}
    doc["controllers"][0] = {"name": "c", "type": "lqr", "dt_s": 0.05,
                             "longitudinal": {"Q": [1] * 4, "R": [1, 1]},
                             "lateral": {"Q": [1] * 4, "R": [1, 1]}}
    assert "model.longitudinal: model 'thesis_reduced_lateral_si' has inputs aileron, rudder" \
        in error_of(tmp_path, doc)


def test_a_library_input_without_default_limits_needs_them(tmp_path: Path) -> None:
    n = 8  # afti_f16_coupled: six surfaces without F-16 defaults
    doc = copy.deepcopy(MODEL_DOC)
    doc["model"] = "afti_f16_coupled"
    doc["controllers"][0]["loop"] = {"Q": [1] * n, "R": [1] * 6}
    assert "limits.elevator_right: input 'elevator_right' has no default limits" \
        in error_of(tmp_path, doc)


@pytest.mark.parametrize(("text", "expected"), [
    ("", "the file is empty"),
    ("name: [unclosed\n", "YAML error at line 2"),
    ("name: a\nname: b\nduration_s: 1\n", "duplicate key 'name' (line 2)"),
    ("- just\n- a list\n", "expected a mapping, got a list"),
])
def test_malformed_files(tmp_path: Path, text: str, expected: str) -> None:
    assert expected in error_of(tmp_path, text)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.yaml")


# --- fuzz: malformed documents give ScenarioError and nothing else -------------------------------

_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                    st.lists(st.integers(-3, 3), max_size=3), st.just({}))


def _paths(node: Any, prefix: str = "") -> list[str]:
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node) \
        if isinstance(node, list) else []
    for key, child in items:
        path = f"{prefix}[{key}]" if isinstance(key, int) else f"{prefix}.{key}" if prefix \
            else str(key)
        out.append(path)
        out.extend(_paths(child, path))
    return out


_ALL_PATHS = _paths(AIRCRAFT_DOC)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(_ALL_PATHS), st.one_of(_VALUES, st.just(DELETE))),
                min_size=1, max_size=3))
def test_mutations_raise_only_scenario_errors(mutations: list[tuple[str, Any]]) -> None:
    doc = copy.deepcopy(AIRCRAFT_DOC)
    for path, value in mutations:
        try:
            _set(doc, path, value)
        except (KeyError, IndexError, TypeError, ValueError):
            continue  # the path no longer exists after an earlier mutation
    try:
        parse_scenario(doc, KeyPath("fuzz.yaml"))
    except ScenarioError as exc:
        assert str(exc).startswith("fuzz.yaml")


# --- MPC controllers, the heading loop, per-controller limits ----------------------------------

MPC_DOC: dict[str, Any] = {
    "name": "mpc",
    "duration_s": 10.0,
    "plants": ["linear"],
    "model": "f16_longitudinal",
    "controllers": [
        {"name": "empc", "type": "empc", "dt_s": 0.01,
         "loop": {"cvs": ["h_m", "v_mps"], "horizons_s": [1.5, 2.0], "Q": [10.76, 527.4],
                  "R": [20, 50], "solver": "pqp", "solver_options": {"tol": 1e-6,
                                                                     "max_iter": 500}}},
        {"name": "impc", "type": "impc", "dt_s": 0.05,
         "loop": {"n_p": 20, "n_c": 3, "Q": [1, 1], "R": [1, 1], "constrained": False},
         "limits": {"elevator": {"rate_max_per_s": 0.5}}},
    ],
    "setpoints": {"v_mps": [[1, 3.0]]},
}

LATERAL_DOC: dict[str, Any] = {
    "name": "lat",
    "duration_s": 10.0,
    "plants": ["linear"],
    "model": "f16_lateral",
    "controllers": [{"name": "empc", "type": "empc", "dt_s": 0.01,
                     "loop": {"horizons_s": [2.0, 0.15], "Q": [150, 10], "R": [1, 1]}}],
    "heading_loop": {"psi_setpoints": [[0, 0], [1, 0.5]], "k_p": 1.0},
}


def test_mpc_settings_load_with_defaults(tmp_path: Path) -> None:
    from flightsim.scenario import QPSolverName, SolverOptions
    from flightsim.scenario.controllers.empc import EMPCLoopSpec
    from flightsim.scenario.controllers.impc import IMPCLoopSpec

    s = load_scenario(write(tmp_path, MPC_DOC))
    empc, impc = (c.loops[0] for c in s.controllers)
    assert isinstance(empc, EMPCLoopSpec) and isinstance(impc, IMPCLoopSpec)
    assert empc.horizons_s == (1.5, 2.0) and empc.constrained is True
    assert empc.solver is QPSolverName.PQP
    assert empc.solver_options == SolverOptions(tol=1e-6, max_iter=500)
    assert empc.solver_options.as_kwargs() == {"tol": 1e-6, "max_iter": 500}
    assert impc.cvs == ("h_m", "v_mps")  # the model's CVs
    assert (impc.n_p, impc.n_c, impc.constrained) == (20, 3, False)
    assert impc.solver is QPSolverName.ACTIVE_SET and impc.solver_options == SolverOptions()
    assert s.controllers[0].limits is None
    override = s.controllers[1].limits
    assert override is not None and override.names == ("elevator",)
    assert override.rate_max_per_s[0] == 0.5
    # the rest from the scenario's limits
    assert override.position_min[0] == F16_LIMITS.select(["elevator"]).position_min[0]
    mine = s.limits_for(s.controllers[1])
    assert mine.select(["elevator"]).rate_max_per_s[0] == 0.5
    assert mine.select(["throttle"]) == s.limits.select(["throttle"])
    assert load_scenario(write(tmp_path, dump_resolved(s), "r.yaml")) == s


def test_heading_loop_loads_with_defaults(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, LATERAL_DOC))
    h = s.heading_loop
    assert h is not None
    assert h.psi_setpoints.cv == "psi_rad" and h.psi_setpoints.schedule.value_at(2.0) == 0.5
    assert (h.k_p, h.k_i, h.k_d, h.precompensator, h.phi_max_rad) == (1.0, 0.0, 0.0, 7.5, 0.3)
    assert load_scenario(write(tmp_path, dump_resolved(s), "r.yaml")) == s


MPC_CASES: list[tuple[str, str, Any, str, str]] = [
    ("horizons-count", "controllers[0].loop.horizons_s", [1.0], "controllers[0].loop.horizons_s",
     "expected 2 horizons (one per CV: h_m, v_mps)"),
    ("horizon-zero", "controllers[0].loop.horizons_s", [0.0, 1.0],
     "controllers[0].loop.horizons_s[0]", "must be > 0"),
    ("horizon-huge", "controllers[0].loop.horizons_s", [1.0, 1e6],
     "controllers[0].loop.horizons_s[1]", "must be <= 1000"),
    ("empc-Q-per-cv", "controllers[0].loop.Q", [1, 1, 1, 1, 1, 1, 1], "controllers[0].loop.Q",
     "expected 2 weights (one per h_m, v_mps)"),
    ("empc-Q-zero", "controllers[0].loop.Q", [0, 1], "controllers[0].loop.Q[0]", "must be > 0"),
    ("empc-R-count", "controllers[0].loop.R", [1], "controllers[0].loop.R",
     "expected 2 weights (one per throttle, elevator)"),
    ("empc-missing-horizons", "controllers[0].loop.horizons_s", DELETE,
     "controllers[0].loop.horizons_s", "required key is missing"),
    ("empc-impc-key", "controllers[0].loop.n_p", 10, "controllers[0].loop.n_p", "unknown key"),
    ("solver", "controllers[0].loop.solver", "hildret", "controllers[0].loop.solver",
     "did you mean 'hildreth'"),
    ("solver-option", "controllers[0].loop.solver_options", {"tolerance": 1e-6},
     "controllers[0].loop.solver_options.tolerance", "did you mean 'tol'"),
    ("solver-max-iter", "controllers[0].loop.solver_options", {"max_iter": 1.5},
     "controllers[0].loop.solver_options.max_iter", "expected an integer"),
    ("solver-tol", "controllers[0].loop.solver_options", {"tol": 0},
     "controllers[0].loop.solver_options.tol", "must be > 0"),
    ("constrained", "controllers[0].loop.constrained", "yes", "controllers[0].loop.constrained",
     "expected true or false"),
    ("cvs-state", "controllers[0].loop.cvs", ["h_m", "speed"], "controllers[0].loop.cvs[1]",
     "not a loop state"),
    ("n_c-above-n_p", "controllers[1].loop.n_c", 30, "controllers[1].loop.n_c",
     "must be <= n_p = 20"),
    ("n_p-zero", "controllers[1].loop.n_p", 0, "controllers[1].loop.n_p", "must be >= 1"),
    ("n_p-float", "controllers[1].loop.n_p", 2.5, "controllers[1].loop.n_p",
     "expected an integer"),
    ("n_c-missing", "controllers[1].loop.n_c", DELETE, "controllers[1].loop.n_c",
     "required key is missing"),
    ("impc-horizons-key", "controllers[1].loop.horizons_s", [1, 1],
     "controllers[1].loop.horizons_s", "unknown key"),
    ("limits-surface", "controllers[1].limits", {"flap": {"min": 0}}, "controllers[1].limits.flap",
     "unknown key"),
    ("limits-order", "controllers[1].limits", {"elevator": {"min": 0.5}},
     "controllers[1].limits.elevator", "min must be < max"),
    ("limits-rate", "controllers[1].limits", {"throttle": {"rate_max_per_s": -1}},
     "controllers[1].limits.throttle.rate_max_per_s", "must be > 0"),
    ("heading-no-phi", "heading_loop", {"psi_setpoints": [[0, 1]], "k_p": 1}, "heading_loop",
     "the plant has no psi_rad signal"),
]


@pytest.mark.parametrize(("path", "value", "where", "text"), [c[1:] for c in MPC_CASES],
                         ids=[c[0] for c in MPC_CASES])
def test_mpc_validation_names_the_key_path(tmp_path: Path, path: str, value: Any, where: str,
                                           text: str) -> None:
    doc = copy.deepcopy(MPC_DOC)
    _set(doc, path, value)
    message = error_of(tmp_path, doc)
    assert f": {where}: " in message or message.endswith(f": {where}"), message
    assert text in message, message


HEADING_CASES: list[tuple[str, str, Any, str, str]] = [
    ("k_p-negative", "heading_loop.k_p", -1, "heading_loop.k_p", "must be >= 0"),
    ("k_p-missing", "heading_loop.k_p", DELETE, "heading_loop.k_p", "required key is missing"),
    ("phi-max", "heading_loop.phi_max_rad", 2.0, "heading_loop.phi_max_rad", "must be <= 1.5"),
    ("N-zero", "heading_loop.precompensator", 0, "heading_loop.precompensator", "must be > 0"),
    ("unknown", "heading_loop.kp", 1, "heading_loop.kp", "did you mean 'k_p'"),
    ("psi-order", "heading_loop.psi_setpoints", [[5, 1], [2, 0]],
     "heading_loop.psi_setpoints[1][0]", "must increase"),
    ("psi-late", "heading_loop.psi_setpoints", [[11, 1]], "heading_loop.psi_setpoints[0][0]",
     "must be <= 10"),
    ("phi-schedule", "setpoints", {"phi_rad": [[0, 0.1]]}, "setpoints.phi_rad",
     "the heading_loop generates this setpoint"),
    ("no-phi-cv", "controllers[0].loop.cvs", ["beta_rad"], "heading_loop",
     "has no phi_rad CV for the heading loop to drive"),
]


@pytest.mark.parametrize(("path", "value", "where", "text"), [c[1:] for c in HEADING_CASES],
                         ids=[c[0] for c in HEADING_CASES])
def test_heading_loop_validation(tmp_path: Path, path: str, value: Any, where: str,
                                 text: str) -> None:
    doc = copy.deepcopy(LATERAL_DOC)
    if path == "controllers[0].loop.cvs":
        doc["controllers"][0]["loop"]["horizons_s"] = [1.0]
        doc["controllers"][0]["loop"]["Q"] = [1.0]
    _set(doc, path, value)
    message = error_of(tmp_path, doc)
    assert f": {where}: " in message, message
    assert text in message, message


def test_thesis_scenarios_are_shipped() -> None:
    assert {"thesis_f16_longitudinal", "thesis_f16_lateral", "thesis_afti_coupled"} <= {
        p.stem for p in SHIPPED}
    lon = load_scenario(scenarios_dir() / "thesis_f16_longitudinal.yaml")
    assert [c.name for c in lon.controllers] == [
        "empc", "empc-pqp", "empc-unconstrained", "empc-np0.5", "empc-np1", "empc-np2",
        "empc-np3.5"]
    afti = load_scenario(scenarios_dir() / "thesis_afti_coupled.yaml")
    tail = afti.limits_for(afti.controllers[1])
    soft = dict(zip(tail.names, tail.rate_max_per_s, strict=True))
    assert soft["elevator_right"] == soft["elevator_left"] == pytest.approx(20 * 1.0472)
    assert soft["flaperon_right"] == 0.9076


_MPC_PATHS = [("mpc", p) for p in _paths(MPC_DOC)] + [("lat", p) for p in _paths(LATERAL_DOC)]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["mpc", "lat"]),
       st.lists(st.tuples(st.sampled_from(_MPC_PATHS), st.one_of(_VALUES, st.just(DELETE))),
                min_size=1, max_size=3))
def test_mpc_mutations_raise_only_scenario_errors(which: str,
                                                  mutations: list[tuple[tuple[str, str], Any]]
                                                  ) -> None:
    doc = copy.deepcopy(MPC_DOC if which == "mpc" else LATERAL_DOC)
    for (target, path), value in mutations:
        if target != which:
            continue
        try:
            _set(doc, path, value)
        except (KeyError, IndexError, TypeError, ValueError):
            continue
    try:
        parse_scenario(doc, KeyPath("fuzz.yaml"))
    except ScenarioError as exc:
        assert str(exc).startswith("fuzz.yaml")
