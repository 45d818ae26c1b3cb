"""The Kalman filter in the loop: the ``state_estimator`` key, what the law sees, NIS in summary.

Short flights of the thesis's F-16 longitudinal model on the linear plant (no JSBSim), with
white measurement noise, so each test takes a fraction of a second.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flightsim.errors import ScenarioError
from flightsim.onerun import fly_run, summary_of
from flightsim.plants.dryden import DrydenFilter, Intensity
from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_plan, build_setups, setup_run
from flightsim.scenario.state_estimator import (
    DisturbanceModel,
    KalmanSpec,
    gust_increment_variance,
)
from flightsim.sim.estimated import EstimatedLaw
from flightsim.sim.loop import fly

KALMAN = {"type": "kalman", "disturbance": "input"}
DOC: dict[str, Any] = {
    "name": "kalman_loop",
    "duration_s": 3.0,
    "seed": 4,
    "plant_dt_s": 0.01,
    "plants": ["linear"],
    "model": "f16_longitudinal",
    "noise": {"measurement_std": {"v_mps": 0.3, "alpha_rad": 0.003, "theta_rad": 0.001,
                                  "q_radps": 0.001, "h_m": 1.0}},
    "controllers": [{"name": "empc", "type": "empc", "dt_s": 0.01, "loop": {
        "cvs": ["h_m", "v_mps"], "horizons_s": [1.5, 2.0], "Q": [10.7639, 527.4312],
        "R": [20.0, 50.0], "solver": "active_set", "state_estimator": KALMAN}}],
    "setpoints": {"v_mps": [[0.0, 0.0], [1.0, 3.048]]},
    "limits": {"throttle": {"min": 0.0, "max": 1.0, "rate_max_per_s": 4.0},
               "elevator": {"min": -0.4363, "max": 0.4363, "rate_max_per_s": 1.04}},
}


def scenario(**loop: Any) -> Any:
    doc = copy.deepcopy(DOC)
    block = doc["controllers"][0]["loop"]
    block.update(loop)
    for key in [k for k, v in block.items() if v is None]:
        del block[key]
    return load_scenario(doc, label="kalman_loop")


class Spy:
    """Wraps the MPC and records the state it is given."""

    def __init__(self, law: Any) -> None:
        self.law, self.seen = law, []

    def step(self, x: np.ndarray, z: np.ndarray, u: np.ndarray, /, **kw: Any) -> Any:
        self.seen.append(np.array(x, dtype=float))
        return self.law.step(x, z, u, **kw)

    def reset(self) -> None:
        self.law.reset()


def test_the_law_is_fed_the_kalman_estimate_not_the_measurement() -> None:
    sc = scenario()
    setup = build_setups(sc)[PlantKind.LINEAR]
    assert not isinstance(setup, str)
    plant, controller, _ = setup_run(sc, setup, sc.controllers[0])
    loop = controller.loops[0]
    assert isinstance(loop.law, EstimatedLaw) and loop.estimated is loop.law
    spy = Spy(loop.estimated.law)
    loop.estimated.law = spy
    kf = loop.estimated.kalman
    measured, estimates = [], []
    kf_step = kf.step

    def recording_step(y: np.ndarray, u: np.ndarray) -> Any:
        measured.append(np.array(y, dtype=float))
        est = kf_step(y, u)
        estimates.append(est.x_hat)
        return est

    kf.step = recording_step  # type: ignore[method-assign]
    record = fly(plant, controller, build_plan(sc, plant.signal_names))
    assert record.status.value == "completed"
    seen, y, x_hat = np.array(spy.seen), np.array(measured), np.array(estimates)
    assert seen.shape == y.shape == x_hat.shape and len(seen) == 300
    assert_allclose(seen, x_hat, rtol=0, atol=0)  # exactly the filter's x̂[k|k]
    # and not the measurement: the filtered airspeed is far from the noisy one (σ 0.3 m/s)
    v = loop.state_index.tolist().index(plant.signal_names.index("v_mps"))
    assert np.std(seen[50:, v] - y[50:, v]) > 0.1


def test_without_the_key_the_law_sees_the_measurement_and_summary_has_no_nis() -> None:
    sc = scenario(state_estimator=None)
    setup = build_setups(sc)[PlantKind.LINEAR]
    flown = fly_run(sc, setup, sc.controllers[0], PlantKind.LINEAR)
    assert flown.controller is not None
    loop = flown.controller.loops[0]
    assert loop.estimated is None and not isinstance(loop.law, EstimatedLaw)
    assert "state_estimation" not in summary_of(sc, flown).to_json()
    assert "state_estimator" not in sc.to_dict()["controllers"][0]["loop"]


def test_summary_reports_the_nis_per_loop() -> None:
    sc = scenario()
    flown = fly_run(sc, build_setups(sc)[PlantKind.LINEAR], sc.controllers[0], PlantKind.LINEAR)
    entry = summary_of(sc, flown).to_json()["state_estimation"]["loop"]
    assert entry["measurement_dim"] == 7 and entry["steps"] == 300  # all 7 states measured
    assert_allclose(entry["nis_bounds"], [1.689869, 16.01276], rtol=1e-5)  # χ²₇ 2.5 %, 97.5 %
    # a linear plant flown with the filter's own noise model: NIS near p, most steps inside
    assert 4.0 < entry["nis_mean"] < 10.0
    assert 0.8 < entry["nis_inside_95"] <= 1.0


def test_the_block_round_trips_and_fills_its_defaults() -> None:
    sc = scenario(state_estimator={"type": "kalman", "disturbance": "output",
                                   "offset_free": True, "state_disturbances": ["theta_rad"],
                                   "process_std_per_sqrt_s": {"q_radps": 0.01}})
    spec = sc.controllers[0].loops[0].state_estimator
    assert isinstance(spec, KalmanSpec) and spec.disturbance is DisturbanceModel.OUTPUT
    dumped = sc.to_dict()["controllers"][0]["loop"]["state_estimator"]
    assert dumped["input_delay_samples"] == "auto" and dumped["diagnosis"] == "estimate"
    again = scenario(state_estimator=dumped)
    assert again.controllers[0].loops[0].state_estimator == spec


@pytest.mark.parametrize(("block", "message"), [
    ({"type": "kalman", "disturbance": "none", "offset_free": True}, "needs disturbance"),
    ({"type": "kalman", "disturbance": "sideways"}, "expected one of input, output, none"),
    ({"type": "ekf"}, "expected one of kalman"),
    ({"type": "kalman", "model_error_std_per_sqrt_s": [1.0, 2.0, 3.0]}, "one per input"),
    ({"type": "kalman", "state_disturbances": ["psi_rad"]}, "not a state"),
    ({"type": "kalman", "tuning": 1}, "unknown key"),
], ids=["offset-free-without-disturbance", "bad-disturbance", "bad-type", "stds-count",
        "bad-state", "unknown-key"])
def test_bad_blocks_are_refused_with_their_key_path(block: dict[str, Any], message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as info:
        scenario(state_estimator=block)
    assert "controllers[0].loop.state_estimator" in str(info.value)


def test_a_fault_estimator_that_would_feed_the_law_is_refused() -> None:
    bank = {"type": "observer_bank", "epsilon": [40.0, 40.0], "ma_length": 40,
            "fft_length": 160}
    with pytest.raises(ScenarioError, match="feed: measurement"):
        scenario(estimator=bank)
    sc = scenario(estimator={**bank, "feed": "measurement"})  # the filter feeds the law
    assert sc.controllers[0].loops[0].state_estimator is not None


def test_offset_free_input_shift_with_eq58_is_refused() -> None:
    bank = {"type": "observer_bank", "epsilon": [40.0, 40.0], "ma_length": 40,
            "fft_length": 160, "feed": "measurement"}
    with pytest.raises(ScenarioError, match="count it twice"):
        scenario(estimator=bank, reconfiguration="eq58",
                 state_estimator={**KALMAN, "offset_free": True})


def test_the_gust_increment_variance_matches_the_dryden_filter() -> None:
    """The closed-form increments against the project's own shaping filters, simulated."""
    intensity = Intensity((1.8, 1.8, 1.8), (533.4, 533.4, 533.4))
    dt, v = 0.05, 152.4
    rng = np.random.default_rng(11)
    dryden = DrydenFilter(intensity, v, dt, rng)
    for _ in range(2000):  # reach the stationary spectrum (τ = 3.5 s)
        dryden.advance()
    samples = np.empty((60000, 3))
    for k in range(samples.shape[0]):
        samples[k] = dryden.value()
        dryden.advance()
    measured = np.var(np.diff(samples, axis=0), axis=0)
    expected = gust_increment_variance(intensity, v, dt)
    assert_allclose(measured, expected, rtol=0.05)
    assert math.isclose(expected[0], 2 * 1.8**2 * (1 - math.exp(-dt * v / 533.4)))


@pytest.mark.parametrize("offset_free", [False, True], ids=["plain", "offset-free"])
def test_an_output_disturbance_absorbs_a_sensor_bias_and_offset_free_tracks_the_reading(
        offset_free: bool) -> None:
    """θ sensor reads +0.01 rad: the filter's d̂ finds it; the law holds the true θ at R, or
    with ``offset_free`` the setpoint R − d̂ holds the *measured* θ at R (thesis eq. 49)."""
    doc = copy.deepcopy(DOC)
    doc.pop("noise")
    doc.update(duration_s=20.0, sensors={"signals": {"theta_rad": {"bias": 0.01}}},
               setpoints={"theta_rad": [[0.0, 0.0], [1.0, 0.02]]})
    doc["controllers"] = [{"name": "impc", "type": "impc", "dt_s": 0.05, "loop": {
        "cvs": ["theta_rad"], "n_p": 40, "n_c": 2, "Q": [500.0], "R": [20.0, 50.0],
        "solver": "active_set", "state_estimator": {
            "type": "kalman", "disturbance": "output", "offset_free": offset_free}}}]
    sc = load_scenario(doc, label="kalman_bias")
    flown = fly_run(sc, build_setups(sc)[PlantKind.LINEAR], sc.controllers[0], PlantKind.LINEAR)
    assert flown.record is not None and flown.controller is not None
    h = flown.record.history
    error = h.data[-1, h.names.index("theta_rad")] - h.data[-1, h.names.index("sp_theta_rad")]
    estimated = flown.controller.loops[0].estimated
    assert estimated is not None and estimated.last is not None
    assert_allclose(estimated.last.d_hat, [0.01], atol=1e-4)
    assert error == pytest.approx(-0.01 if offset_free else 0.0, abs=1e-3)


def test_the_input_shift_hands_the_efficient_mpc_minus_the_input_disturbance() -> None:
    """``offset_free`` with input disturbances: u_reconf = −d̂ (its first m entries; a state
    disturbance after them is not an input)."""
    from controllers.estimation import SteadyStateKalmanFilter

    rng = np.random.default_rng(2)
    A, B = 0.95 * np.eye(3), rng.normal(size=(3, 2))
    B_d = np.hstack([B, np.array([[0.0], [0.0], [0.01]])])
    kf = SteadyStateKalmanFilter(A, B, np.eye(3), B_d, np.zeros((3, 3)), Q=1e-4 * np.eye(3),
                                 Q_d=1e-4 * np.eye(3), R=1e-4 * np.eye(3))
    calls: list[dict[str, Any]] = []

    class Law:
        def step(self, x: np.ndarray, z: np.ndarray, u: np.ndarray, /, **kw: Any) -> Any:
            calls.append(kw)
            return np.zeros(2), None

        def reset(self) -> None:
            pass

    law = EstimatedLaw(Law(), kf, input_gain=np.eye(2, kf.n_d))
    for k in range(5):
        law.step(np.full(3, 0.1 * k), np.zeros(1), np.zeros(2))
    assert law.last is not None and np.any(law.last.d_hat != 0.0)
    assert_allclose(calls[-1]["u_reconf"], -law.last.d_hat[:2], rtol=0, atol=0)
    assert law.nis.steps == 5
