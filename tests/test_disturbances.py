"""Process disturbances (``disturbances:``): the formula, the plant's integration, the schema."""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
import pytest
import scipy.integrate
from numpy.testing import assert_allclose

import flightsim
from controllers.mpc import EfficientMPC
from flightsim.errors import ScenarioError
from flightsim.plants.library import load_model, to_si
from flightsim.plants.linear import LinearPlant
from flightsim.scenario import load_scenario, scenario_to_dict
from flightsim.scenario.state_estimator import KalmanSpec, law_gains, steady_target
from flightsim.sim.disturbances import Disturbance, DisturbanceSchedule, Target

LATERAL = "scenarios/thesis_f16_lateral_disturbance.yaml"


def lateral_doc(**changes: Any) -> dict[str, Any]:
    """Return the shipped §5.1.2 disturbance scenario as a document, changed."""
    doc = scenario_to_dict(load_scenario(LATERAL))
    doc.update(changes)
    return copy.deepcopy(doc)


def test_the_formula_gives_steps_ramps_sinusoids_and_a_window() -> None:
    d = Disturbance(Target.INPUT, "rudder", value=0.2, t_s=1.0, end_s=5.0, ramp_s=2.0,
                    amplitude=0.1, frequency_hz=0.25, phase_rad=0.5)
    assert d.deterministic(0.5) == 0.0 and d.deterministic(5.0) == 0.0  # outside [t_s, end_s)
    assert d.deterministic(2.0) == pytest.approx(0.1 + 0.1 * math.sin(2 * math.pi * 0.25 + 0.5))
    assert d.deterministic(4.0) == pytest.approx(0.2 + 0.1 * math.sin(2 * math.pi * 0.75 + 0.5))
    step = Disturbance(Target.STATE, "p_radps", value=-0.05)
    assert step.deterministic(0.0) == -0.05 and step.column == "dist_rate_p_radps"


def test_the_noise_is_seeded_per_run_and_targets_add_up() -> None:
    terms = [Disturbance(Target.INPUT, "a", value=1.0, std=0.5),
             Disturbance(Target.INPUT, "a", value=2.0, t_s=1.0),
             Disturbance(Target.STATE, "x", std=1.0)]

    def draw(seed: int) -> np.ndarray:
        sched = DisturbanceSchedule(terms, ["a", "b"], ["x", "y"], seed)
        return np.array([np.concatenate(sched.sample(0.5 * k)) for k in range(400)])

    a, b = draw(3), draw(3)
    assert_allclose(a, b, rtol=0, atol=0)
    assert not np.allclose(a, draw(4))
    inputs_a, columns = a[:, 0], a[:, 4:]
    assert_allclose(inputs_a, columns[:, 0])  # one column per target, the terms summed
    late = np.arange(400) * 0.5 >= 1.0
    assert np.mean(inputs_a[late]) == pytest.approx(3.0, abs=0.1)
    assert np.std(inputs_a) == pytest.approx(math.sqrt(0.25 + np.var(np.where(late, 3, 1))),
                                             rel=0.15)
    assert np.std(a[:, 2]) == pytest.approx(1.0, rel=0.15) and np.all(a[:, 1] == 0.0)


def test_a_schedule_naming_what_the_plant_lacks_is_refused() -> None:
    with pytest.raises(ValueError, match="no such state"):
        DisturbanceSchedule([Disturbance(Target.STATE, "q", value=1.0)], ["a"], [], 0)


def test_a_state_rate_is_integrated_exactly_by_the_linear_plant() -> None:
    """The held rate d on p_radps through ZOH against solve_ivp on the continuous model."""
    model = to_si(load_model("f16_lateral"))
    plant = LinearPlant.from_model(model, 0.01)
    rate = np.zeros(model.n_states)
    rate[model.state_index("p_radps")] = -0.05
    plant.set_state_rate_disturbance(rate)
    for _ in range(300):
        plant.step(plant.trim_inputs())
    ref = scipy.integrate.solve_ivp(lambda _t, x: model.A @ x + rate, (0.0, 3.0),
                                    np.zeros(model.n_states), rtol=1e-11, atol=1e-13)
    assert_allclose(plant.deviation_state(), ref.y[:, -1], rtol=1e-7, atol=1e-10)


def test_an_input_disturbance_reaches_the_plant_and_is_recorded() -> None:
    doc = lateral_doc(duration_s=2.0, disturbances=[{"input": "rudder", "value": 0.02,
                                                     "t_s": 0.5}])
    doc["noise"] = {"type": "white", "measurement_std": {}}
    h = flightsim.simulate(doc, "linear", "empc").history
    t = h.t_s[:-1]
    # pos_ of row k + 1 is what the plant flew over the step from row k, whose command is u_
    given = np.asarray(h["pos_rudder"])[1:] - np.asarray(h["u_rudder"])[:-1]
    assert_allclose(given[t >= 0.5 - 1e-9], 0.02, atol=1e-12)
    assert_allclose(given[t < 0.5 - 1e-9], 0.0, atol=1e-12)
    assert_allclose(np.asarray(h["dist_input_rudder"])[:-1], given, atol=1e-12)


@pytest.mark.parametrize(("entry", "message"), [
    ({"value": 1.0}, "exactly one target"),
    ({"input": "rudder", "state": "p_radps", "value": 1.0}, "exactly one target"),
    ({"input": "rudder"}, "does nothing"),
    ({"input": "elevator", "value": 1.0}, "not a plant input"),
    ({"state": "q_radps", "value": 1.0}, "not a model state"),
    ({"input": "rudder", "value": 1.0, "t_s": 5.0, "end_s": 5.0}, "must be > 5"),
    ({"input": "rudder", "value": float("nan")}, "finite"),
    ({"input": "rudder", "std": -1.0}, ">= 0"),
])
def test_bad_disturbances_are_refused_with_their_key_path(entry: dict[str, Any],
                                                          message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as err:
        load_scenario(lateral_doc(disturbances=[entry]), label="bad")
    assert "disturbances[0]" in str(err.value)


def test_a_state_rate_disturbance_on_jsbsim_is_refused() -> None:
    doc = scenario_to_dict(load_scenario("scenarios/helix.yaml"))
    doc["disturbances"] = [{"state": "p_radps", "value": 0.01}]
    with pytest.raises(ScenarioError, match="JSBSim flies its own equations"):
        load_scenario(doc, label="jsbsim_rate")
    doc["disturbances"] = [{"input": "aileron", "value": 0.01}]
    assert load_scenario(doc, label="jsbsim_input").disturbances[0].name == "aileron"


def test_the_resolved_form_loads_back_and_is_unchanged_without_disturbances() -> None:
    sc = load_scenario(LATERAL)
    again = load_scenario(scenario_to_dict(sc), label="again")
    assert again.disturbances == sc.disturbances
    assert "disturbances" not in scenario_to_dict(load_scenario("scenarios/helix.yaml"))


def test_the_setpoint_correction_is_the_disturbance_s_predicted_effect_on_each_cv() -> None:
    """G_r against solve_ivp: a unit rate on p_radps, from rest with trim inputs, N_p later."""
    model = to_si(load_model("f16_lateral"))
    cvs, horizons = ("phi_rad", "beta_rad"), (2.0, 0.15)
    spec = KalmanSpec(offset_free=True, state_disturbances=("p_radps", "v_mps"))

    mpc = EfficientMPC(model.A, model.B, np.eye(model.n_states),
                       np.eye(model.n_states)[[model.state_index(cv) for cv in cvs]],
                       horizons_s=horizons, Q=np.diag([150.0, 10.0]), R=np.eye(2), dT=0.01)
    G_u, G_r = law_gains(spec, model, cvs, mpc)
    assert G_r is not None and G_r.shape == (2, 2 + 2)  # the input disturbances first
    e = np.zeros(model.n_states)
    e[model.state_index("p_radps")] = 1.0
    for i, (cv, tau) in enumerate(zip(cvs, horizons, strict=True)):
        ref = scipy.integrate.solve_ivp(lambda _t, x: model.A @ x + e, (0.0, tau),
                                        np.zeros(model.n_states), rtol=1e-11, atol=1e-13)
        assert G_r[i, 2] == pytest.approx(ref.y[model.state_index(cv), -1], rel=1e-7)
    assert_allclose(G_r[:, 3], 0.0, atol=1e-15)  # v is decoupled from φ and β
    assert G_u is not None and np.array_equal(G_u[:, :2], np.eye(2))


def test_the_steady_target_is_an_equilibrium_with_the_cvs_nearest_their_setpoints() -> None:
    model = to_si(load_model("f16_lateral"))
    rows = [model.state_index("phi_rad"), model.state_index("beta_rad")]
    E = np.zeros((model.n_states, 1))
    E[model.state_index("p_radps"), 0] = 1.0
    Q = np.array([150.0, 10.0])
    Z, M = steady_target(model, rows, Q, E)
    # Reconstruct the state of the target and check it is an equilibrium of every row (ψ̇ too).
    free = [i for i in range(model.n_states) if i not in rows]
    A_free = model.A[:, free]
    x_free = np.linalg.lstsq(A_free, -(model.A[:, rows] @ Z[:, 0] + model.B @ M[:, 0]
                                       + E[:, 0]), rcond=None)[0]
    x = np.zeros(model.n_states)
    x[rows], x[free] = Z[:, 0], x_free
    assert_allclose(model.A @ x + model.B @ M[:, 0] + E[:, 0], 0.0, atol=1e-10)
    # Two inputs cannot hold φ, β and r = 0: the cheaper CV (β, Q 10) takes the offset.
    assert abs(Z[1, 0]) > 100 * abs(Z[0, 0]) > 0.0


def test_a_disturbance_without_an_equilibrium_is_refused() -> None:
    """A rate on a bare integrator that no input reaches (x' = d) has no equilibrium."""
    from flightsim.plants.models import LinearModel

    model = LinearModel(name="bare", A=np.array([[0.0, 0.0], [0.0, -1.0]]),
                        B=np.array([[0.0], [1.0]]), C=np.eye(2), H=np.array([[0.0, 1.0]]),
                        states=("x_m", "y_m"), inputs=("u",), outputs=("x_m", "y_m"),
                        cvs=("y_m",), x0=np.zeros(2), u0=np.zeros(1))
    E = np.array([[1.0], [0.0]])
    with pytest.raises(ValueError, match="no equilibrium"):
        steady_target(model, [1], np.array([1.0]), E)


def test_an_input_disturbance_reaches_jsbsim() -> None:
    """The JSBSim plant is given u + d too: its actuator position follows u + d, one step late
    at the onset only (the 0.02 rad jump exceeds one step of its rate limit)."""
    doc = scenario_to_dict(load_scenario("scenarios/helix.yaml"))
    doc.update(duration_s=2.0, plants=["jsbsim"],
               disturbances=[{"input": "aileron", "value": 0.02, "t_s": 1.0}])
    doc["guidance"]["capture_s"] = 1.0
    h = flightsim.simulate(doc, "jsbsim", doc["controllers"][0]["name"]).history
    t = h.t_s[:-1]
    given = np.asarray(h["pos_aileron"])[1:] - np.asarray(h["u_aileron"])[:-1]
    assert 0.0 < given[t >= 1.0 - 1e-9][0] < 0.02
    assert_allclose(given[t >= 1.01 - 1e-9], 0.02, atol=1e-9)
    assert_allclose(given[t < 1.0 - 1e-9], 0.0, atol=1e-9)


def test_a_rate_disturbance_on_the_aircraft_plant_is_estimated_without_bias() -> None:
    """An untuned case: the helix's linear plant, noise-free (the filter's R at its 1e-6 floor,
    so its gains are large), −0.02 rad/s² on p from 30 s. The filter's B_d is the ZOH integral
    Γ(dt) e_p; with the Euler dt e_p the one-sample effect on φ it leaves out biased d̂ to
    −0.0056."""
    doc = scenario_to_dict(load_scenario("scenarios/helix.yaml"))
    doc.update(duration_s=40.0, plants=["linear"],
               disturbances=[{"state": "p_radps", "value": -0.02, "t_s": 30.0}])
    doc["controllers"] = [c for c in doc["controllers"] if c["type"] == "empc"]
    doc["controllers"][0]["lateral"]["state_estimator"] = {
        "type": "kalman", "disturbance": "none", "state_disturbances": ["p_radps"],
        "state_disturbance_std_per_sqrt_s": 0.02, "offset_free": True}
    h = flightsim.simulate(doc, "linear", doc["controllers"][0]["name"]).history
    d_hat = np.asarray(h["dhat_rate_p_radps"])
    # before it: nothing seen (1.6e-5 measured: the turn's residual, under 0.1 % of it)
    assert np.max(np.abs(d_hat[h.t_s < 30.0 - 1e-9])) < 1e-4
    assert d_hat[-1] == pytest.approx(-0.02, rel=0.01)
