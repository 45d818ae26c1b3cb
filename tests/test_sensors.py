"""The sensor suite (``sensors:``): each error type and each fault type against the truth.

Every test feeds known true signals to the model the scenario builds (or to
:class:`~flightsim.sim.sensor_suite.SensorSuite` directly, for ensembles of many independent
sensors) and checks the measured signals against them: statistics with bounds a wrong σ or
growth law fails, exact values where the model is deterministic.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import flightsim
from flightsim.errors import ScenarioError
from flightsim.plants.base import AIRCRAFT_SIGNALS
from flightsim.resources import scenarios_dir
from flightsim.scenario.fields import KeyPath
from flightsim.scenario.resolve import dump_resolved
from flightsim.scenario.sensors import suite
from flightsim.scenario.sensors._common import SensorContext
from flightsim.sim.sensor_suite import SensorErrors, SensorFault, SensorFaultKind, SensorSuite
from flightsim.sim.sensors import PerfectSensors, Sensors, WhiteNoise

SIGNALS = AIRCRAFT_SIGNALS
DT_S = 0.02  # the controller period the tests call measure() at
CONTEXT = SensorContext(SIGNALS, duration_s=1000.0, controller_dt_s=(("c", DT_S),))


def sensors(block: dict[str, Any], seed: int = 7) -> Sensors:
    """Return the model the scenario layer builds for a ``sensors:`` block."""
    spec = suite.parse(block, KeyPath("test.yaml", "sensors"), CONTEXT)
    return suite.build(spec, SIGNALS, seed)


def truth(t_s: np.ndarray) -> np.ndarray:
    """Return distinct, moving true signals (rows: times, columns: SIGNALS)."""
    k = np.arange(len(SIGNALS))
    return 10.0 * (k + 1) + np.sin(np.outer(t_s, 0.3 + 0.1 * k)) + 0.01 * t_s[:, None]


def fly(model: Sensors, duration_s: float, dt_s: float = DT_S) -> tuple[np.ndarray, ...]:
    """Call ``measure`` every ``dt_s`` from 0 to ``duration_s``; return (t, truth, measured)."""
    t = np.arange(int(round(duration_s / dt_s)) + 1) * dt_s
    y = truth(t)
    model.reset()
    return t, y, np.array([model.measure(float(tk), yk) for tk, yk in zip(t, y, strict=True)])


def col(name: str) -> int:
    return SIGNALS.index(name)


# --- each error type ------------------------------------------------------------------------


def test_white_noise_has_the_given_sigma_zero_mean_and_no_memory() -> None:
    sigma = 0.3
    t, y, m = fly(sensors({"signals": {"alpha_rad": {"noise_std": sigma}}}), 400.0)
    e = m[:, col("alpha_rad")] - y[:, col("alpha_rad")]
    n = e.size  # 20001 samples: the std's relative standard error is 1/sqrt(2n) = 0.5 %
    assert abs(np.std(e) / sigma - 1.0) < 0.03
    assert abs(np.mean(e)) < 4.0 * sigma / math.sqrt(n)
    assert abs(np.corrcoef(e[:-1], e[1:])[0, 1]) < 4.0 / math.sqrt(n)  # white: no lag-1 memory
    others = np.delete(m - y, col("alpha_rad"), axis=1)
    assert np.all(others == 0.0)  # the other signals are untouched


def test_bias_is_a_constant_offset() -> None:
    t, y, m = fly(sensors({"signals": {"theta_rad": {"bias": -0.015}}}), 5.0)
    np.testing.assert_allclose(m[:, col("theta_rad")] - y[:, col("theta_rad")], -0.015,
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("rate_hz", [0.0, 10.0], ids=["every-step", "10Hz-held"])
def test_random_walk_variance_grows_in_proportion_to_time(rate_hz: float) -> None:
    """An ensemble of 2000 independent walks: var(w(t)) = q² t at t = 1, 10, 100 s."""
    n, q = 2000, 0.05
    z = np.zeros(n)
    errors = SensorErrors(noise_std=z, bias=z, random_walk=np.full(n, q), resolution=z,
                          latency_samples=np.zeros(n, dtype=int), rate_hz=np.full(n, rate_hz))
    model = SensorSuite(errors, (), seed=3)
    checks = {1.0: None, 10.0: None, 100.0: None}
    for k in range(int(100.0 / DT_S) + 1):
        t = k * DT_S
        w = model.measure(t, z)
        for t_check in checks:
            if abs(t - t_check) < 1e-9:
                checks[t_check] = float(np.var(w))
    for t_check, var in checks.items():  # relative standard error sqrt(2/2000) = 3.2 %
        assert var is not None and abs(var / (q * q * t_check) - 1.0) < 0.12, (t_check, var)


def test_resolution_rounds_to_whole_steps() -> None:
    step = 0.25
    t, y, m = fly(sensors({"signals": {"airspeed_mps": {"resolution": step}}}), 20.0)
    meas, true = m[:, col("airspeed_mps")], y[:, col("airspeed_mps")]
    np.testing.assert_allclose(meas / step, np.round(meas / step), rtol=0, atol=1e-9)
    assert np.max(np.abs(meas - true)) <= step / 2 + 1e-12
    assert np.max(np.abs(meas - true)) > 0.4 * step  # it does round: the error spans the step
    assert np.unique(meas).size < np.unique(true).size / 5


def test_latency_delays_by_whole_samples() -> None:
    t, y, m = fly(sensors({"signals": {"q_radps": {"latency_samples": 3}}}), 2.0)
    meas, true = m[:, col("q_radps")], y[:, col("q_radps")]
    np.testing.assert_array_equal(meas[3:], true[:-3])
    np.testing.assert_array_equal(meas[:3], true[0])  # the first sample until three exist


def test_sample_and_hold_at_the_sensor_rate() -> None:
    block = {"signals": {"alt_m": {"rate_hz": 10.0}, "north_m": {"rate_hz": 10.0,
                                                                  "latency_samples": 2}}}
    t, y, m = fly(sensors(block), 10.0)
    sample_t = np.floor(t * 10.0 + 1e-6) / 10.0  # the last 10 Hz instant at or before t
    expected = truth(sample_t)
    np.testing.assert_allclose(m[:, col("alt_m")], expected[:, col("alt_m")], rtol=0,
                               atol=1e-12)
    delayed = truth(np.maximum(sample_t - 0.2, 0.0))  # two samples of 0.1 s
    np.testing.assert_allclose(m[:, col("north_m")], delayed[:, col("north_m")], rtol=0,
                               atol=1e-12)
    assert np.unique(m[:, col("alt_m")]).size == 101  # 0, 0.1, ..., 10 s


def test_a_rate_between_calls_samples_once_per_instant() -> None:
    """15 Hz read every 0.02 s: each instant k/15 is sampled at the first call after it."""
    t, y, m = fly(sensors({"signals": {"alt_m": {"rate_hz": 15.0}}}), 10.0)
    meas = m[:, col("alt_m")]
    assert np.unique(meas).size == 151
    changed = np.flatnonzero(np.diff(meas)) + 1
    instants = np.ceil(np.arange(1, 151) / 15.0 / DT_S - 1e-6).astype(int)  # first call ≥ k/15
    np.testing.assert_array_equal(changed, instants)
    np.testing.assert_allclose(meas[changed], y[changed, col("alt_m")], rtol=0, atol=1e-12)


# --- each fault type, against the truth ----------------------------------------------------


def test_bias_fault_steps_the_error_from_its_time_to_its_end() -> None:
    block = {"faults": [{"type": "bias", "signal": "alpha_rad", "t_s": 2.0, "end_s": 6.0,
                         "value": 0.02}]}
    t, y, m = fly(sensors(block), 8.0)
    e = m[:, col("alpha_rad")] - y[:, col("alpha_rad")]
    on = (t >= 2.0 - 1e-9) & (t < 6.0 - 1e-9)
    np.testing.assert_allclose(e[on], 0.02, rtol=0, atol=1e-12)
    np.testing.assert_allclose(e[~on], 0.0, rtol=0, atol=1e-12)
    assert np.all(m[:, col("beta_rad")] == y[:, col("beta_rad")])


def test_bias_fault_shifts_the_mean_of_a_noisy_sensor() -> None:
    sigma = 0.5
    block = {"signals": {"airspeed_mps": {"noise_std": sigma}},
             "faults": [{"type": "bias", "signal": "airspeed_mps", "t_s": 100.0, "value": 1.0}]}
    t, y, m = fly(sensors(block), 200.0)
    e = m[:, col("airspeed_mps")] - y[:, col("airspeed_mps")]
    before, after = e[t < 100.0 - 1e-9], e[t >= 100.0 - 1e-9]
    bound = 4.0 * sigma / math.sqrt(before.size)
    assert abs(np.mean(before)) < bound and abs(np.mean(after) - 1.0) < bound


def test_stuck_fault_freezes_the_measurement_at_its_value_at_the_fault_time() -> None:
    noisy = {"signals": {"airspeed_mps": {"noise_std": 0.5}}}
    stuck = {**noisy, "faults": [{"type": "stuck", "signal": "airspeed_mps", "t_s": 3.0,
                                  "end_s": 7.0}]}
    t, y, clean = fly(sensors(noisy, seed=11), 10.0)
    _, _, m = fly(sensors(stuck, seed=11), 10.0)
    i = col("airspeed_mps")
    on = (t >= 3.0 - 1e-9) & (t < 7.0 - 1e-9)
    k0 = int(np.flatnonzero(on)[0])
    np.testing.assert_array_equal(m[on, i], clean[k0, i])  # the noisy value seen at 3 s
    np.testing.assert_array_equal(m[~on, i], clean[~on, i])  # the same draws otherwise
    assert np.ptp(y[on, i]) > 0.2  # while the truth moved on


def test_drift_fault_is_a_ramp_from_its_time() -> None:
    block = {"faults": [{"type": "drift", "signal": "theta_rad", "t_s": 10.0,
                         "rate_per_s": 0.001}]}
    t, y, m = fly(sensors(block), 30.0)
    e = m[:, col("theta_rad")] - y[:, col("theta_rad")]
    np.testing.assert_allclose(e, 0.001 * np.maximum(t - 10.0, 0.0), rtol=0, atol=1e-12)
    assert e[-1] == pytest.approx(0.02, abs=1e-12)


def test_faults_add_up_and_act_on_the_sampled_value() -> None:
    """A bias and a drift on a 5 Hz sensor: both in the sample, held between samples."""
    block = {"signals": {"psi_rad": {"rate_hz": 5.0}},
             "faults": [{"type": "bias", "signal": "psi_rad", "t_s": 1.0, "value": 0.1},
                        {"type": "drift", "signal": "psi_rad", "t_s": 1.0, "rate_per_s": 0.01}]}
    t, y, m = fly(sensors(block), 4.0)
    sample_t = np.floor(t * 5.0 + 1e-6) / 5.0
    fault = np.where(sample_t >= 1.0 - 1e-9, 0.1 + 0.01 * (sample_t - 1.0), 0.0)
    np.testing.assert_allclose(m[:, col("psi_rad")], truth(sample_t)[:, col("psi_rad")] + fault,
                               rtol=0, atol=1e-12)


# --- seeds and draws -------------------------------------------------------------------------


STANDARD = {"preset": "standard"}


def test_the_same_seed_gives_the_same_draws_another_seed_others() -> None:
    _, _, a = fly(sensors(STANDARD, seed=5), 4.0)
    model = sensors(STANDARD, seed=5)
    _, _, b = fly(model, 4.0)
    _, _, again = fly(model, 4.0)  # reset() re-seeds
    _, _, c = fly(sensors(STANDARD, seed=6), 4.0)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, again)
    assert np.all(a[:, col("alt_m")] != c[:, col("alt_m")])


def test_noise_on_one_signal_leaves_the_others_draws_alone() -> None:
    one = {"signals": {"alt_m": {"noise_std": 1.0}}}
    two = {"signals": {"alt_m": {"noise_std": 1.0}, "airspeed_mps": {"noise_std": 0.5,
                                                                      "rate_hz": 5.0}}}
    _, _, a = fly(sensors(one), 4.0)
    _, _, b = fly(sensors(two), 4.0)
    np.testing.assert_array_equal(a[:, col("alt_m")], b[:, col("alt_m")])
    assert np.any(a[:, col("airspeed_mps")] != b[:, col("airspeed_mps")])


finite = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False)
small = st.floats(min_value=0.0, max_value=1e3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(y=st.lists(finite, min_size=3, max_size=3), std=small, walk=small,
       res=st.floats(min_value=0.0, max_value=1e6), lat=st.integers(0, 5),
       rate=st.sampled_from([0.0, 3.0, 50.0, 1e4]), bias=finite, fault_value=finite)
def test_finite_truth_always_gives_finite_measurements(y: list[float], std: float, walk: float,
                                                       res: float, lat: int, rate: float,
                                                       bias: float, fault_value: float) -> None:
    n = 3
    full = np.full
    errors = SensorErrors(full(n, std), full(n, bias), full(n, walk), full(n, res),
                          full(n, lat, dtype=int), full(n, rate))
    faults = (SensorFault(SensorFaultKind.DRIFT, 0, 0.05, value=fault_value),
              SensorFault(SensorFaultKind.BIAS, 1, 0.0, 0.2, value=fault_value),
              SensorFault(SensorFaultKind.STUCK, 2, 0.1))
    model = SensorSuite(errors, faults, seed=0)
    for k in range(20):
        out = model.measure(k * 0.02, np.asarray(y) * (1 + 0.1 * k))
        assert np.all(np.isfinite(out))


# --- the scenario: preset, composition, round trip, the old noise block ---------------------


def test_the_standard_preset_in_si_units() -> None:
    spec = suite.parse(STANDARD, KeyPath("t"), CONTEXT)
    std = {s.signal: s.noise_std for s in spec.signals}
    deg = np.pi / 180.0
    assert std == pytest.approx({
        "airspeed_mps": 0.5, "alpha_rad": 0.2 * deg, "beta_rad": 0.2 * deg,
        "phi_rad": 0.05 * deg, "theta_rad": 0.05 * deg, "psi_rad": 0.05 * deg,
        "p_radps": 0.03 * deg, "q_radps": 0.03 * deg, "r_radps": 0.03 * deg,
        "alt_m": 1.5, "north_m": 2.0, "east_m": 2.0}, rel=1e-12)
    assert std["alpha_rad"] == pytest.approx(0.00349065850399, rel=1e-11)
    assert all(s.bias == 0.0 and s.rate_hz is None for s in spec.signals)


def test_a_preset_and_signal_overrides_compose_key_by_key() -> None:
    block = {"preset": "standard", "signals": {"alpha_rad": {"bias": 0.01},
                                               "alt_m": {"noise_std": 3.0, "rate_hz": 20.0}}}
    spec = {s.signal: s for s in suite.parse(block, KeyPath("t"), CONTEXT).signals}
    assert spec["alpha_rad"].noise_std == pytest.approx(0.2 * np.pi / 180.0)  # preset kept
    assert spec["alpha_rad"].bias == 0.01
    assert spec["alt_m"].noise_std == 3.0 and spec["alt_m"].rate_hz == 20.0
    assert spec["north_m"].noise_std == 2.0


INPUTS = ("throttle", "elevator", "aileron", "rudder")
WITH_INPUTS = SensorContext(SIGNALS, duration_s=1000.0, controller_dt_s=(("c", DT_S),),
                            inputs=INPUTS)


def test_the_standard_preset_measures_the_surface_positions() -> None:
    spec = suite.parse(STANDARD, KeyPath("t"), WITH_INPUTS)
    deg = np.pi / 180.0
    assert dict(spec.actuators) == pytest.approx({"throttle": 1e-3, "elevator": 0.1 * deg,
                                                  "aileron": 0.1 * deg, "rudder": 0.1 * deg})
    block = {"preset": "standard", "actuators": {"rudder": {"noise_std": 0.0}}}
    given = dict(suite.parse(block, KeyPath("t"), WITH_INPUTS).actuators)
    assert given["rudder"] == 0.0 and given["elevator"] == pytest.approx(0.1 * deg)
    assert suite.parse({}, KeyPath("t"), WITH_INPUTS).actuators == ()


def test_the_position_sensors_draw_from_their_own_stream() -> None:
    from flightsim.sim.plan import ACTUATOR_STREAM, FlightPlan

    plan = FlightPlan(duration_s=1.0, actuator_noise_std={"elevator": 0.5}, actuator_seed=9)
    model = plan.actuator_sensors(INPUTS)
    assert isinstance(model, WhiteNoise)
    draws = np.random.default_rng((9, ACTUATOR_STREAM)).standard_normal(len(INPUTS))
    np.testing.assert_array_equal(model.measure(0.0, np.zeros(4)), [0.0, 0.5 * draws[1], 0, 0])
    signals = np.random.default_rng(9).standard_normal(len(INPUTS))
    assert not np.any(np.isclose(draws, signals))  # not the signals' stream
    assert isinstance(FlightPlan(duration_s=1.0).actuator_sensors(INPUTS), PerfectSensors)


def test_no_errors_build_perfect_sensors() -> None:
    assert isinstance(sensors({}), PerfectSensors)
    assert isinstance(sensors({"preset": "none", "signals": {"alt_m": {}}}), PerfectSensors)
    assert isinstance(sensors(STANDARD), SensorSuite)


LQR = scenarios_dir() / "lqr_altitude_step.yaml"
SUITE_BLOCK = {"preset": "standard",
               "signals": {"alpha_rad": {"bias": 0.001, "rate_hz": 25.0, "latency_samples": 1,
                                         "resolution": 1e-4, "random_walk_per_sqrt_s": 1e-4}},
               "faults": [{"type": "drift", "signal": "theta_rad", "t_s": 10.0,
                           "rate_per_s": 0.001, "end_s": 40.0},
                          {"type": "bias", "signal": "alpha_rad", "t_s": 20.0, "value": 0.02},
                          {"type": "stuck", "signal": "airspeed_mps", "t_s": 30.0}]}


def test_a_sensors_block_round_trips(tmp_path: Path) -> None:
    s = flightsim.load_scenario(LQR).replace(sensors=SUITE_BLOCK)
    assert isinstance(s.noise, suite.SensorSuiteSpec)
    doc = s.to_dict()
    assert "noise" not in doc and doc["sensors"]["preset"] == "standard"
    assert flightsim.load_scenario(doc) == s
    path = tmp_path / "r.yaml"
    path.write_text(dump_resolved(s), encoding="utf-8")
    again = flightsim.load_scenario(path)
    assert again == s and dump_resolved(again) == dump_resolved(s)
    back = s.replace(noise={"measurement_std": {"alt_m": 1.0}})  # replaces the sensors block
    assert back.noise.measurement_std == (("alt_m", 1.0),) and "sensors" not in back.to_dict()


def test_the_noise_block_still_builds_white_noise() -> None:
    from flightsim.scenario.build import build_plan

    s = flightsim.load_scenario(LQR).replace(noise={"measurement_std": {"alt_m": 1.0}})
    model = build_plan(s, SIGNALS).sensors
    assert isinstance(model, WhiteNoise) and "sensors" not in s.to_dict()
    y = np.zeros(len(SIGNALS))
    expected = np.random.default_rng(s.seed).standard_normal(len(SIGNALS))  # its old draws
    assert model.measure(0.0, y)[col("alt_m")] == expected[col("alt_m")]


# --- bad input: one line naming the key -----------------------------------------------------


@pytest.mark.parametrize(("keys", "message"), [
    ({"sensors": {"signals": {"altitude": {"noise_std": 1.0}}}},
     "sensors.signals.altitude: unknown key (did you mean 'alt_m'?)"),
    ({"sensors": {"signals": {"alt_m": {"noise_std": -1.0}}}},
     "sensors.signals.alt_m.noise_std: must be >= 0, got -1"),
    ({"sensors": {"preset": "standard"}, "noise": {"measurement_std": {"alt_m": 1.0}}},
     "sensors: give 'noise' or 'sensors', not both"),
    ({"sensors": {"faults": [{"type": "frozen", "signal": "alt_m", "t_s": 1.0}]}},
     "sensors.faults[0].type: 'frozen': expected one of bias, stuck, drift"),
    ({"sensors": {"faults": [{"type": "stuck", "signal": "alt_m", "t_s": 200.0}]}},
     "sensors.faults[0].t_s: must be <= 90 s, got 200"),
    ({"sensors": {"faults": [{"type": "bias", "signal": "alt_m", "t_s": 5.0,
                              "end_s": 4.0, "value": 1.0}]}},
     "sensors.faults[0].end_s: must be > 5 s, got 4"),
    ({"sensors": {"faults": [{"type": "bias", "signal": "alt_m", "t_s": 5.0}]}},
     "sensors.faults[0].value: required key is missing"),
    ({"sensors": {"faults": [{"type": "stuck", "signal": "alt_m", "t_s": 5.0, "value": 1.0}]}},
     "sensors.faults[0].value: unknown key"),
    ({"sensors": {"faults": [{"type": "drift", "signal": "gamma_rad", "t_s": 5.0,
                              "rate_per_s": 1.0}]}},
     "sensors.faults[0].signal: 'gamma_rad' is not a plant signal"),
    ({"sensors": {"preset": "fighter"}}, "sensors.preset: 'fighter': expected one of none, "
                                         "standard"),
    ({"sensors": {"signals": {"alt_m": {"rate_hz": 100.0}}}},
     "sensors.signals.alt_m.rate_hz: 100 Hz is faster than controller 'lqr' (dt_s 0.02 s, "
     "50 Hz)"),
    ({"sensors": {"signals": {"alt_m": {"latency_samples": 1.5}}}},
     "sensors.signals.alt_m.latency_samples: expected an integer, got a number 1.5"),
    ({"sensors": {"type": "gauss"}}, "sensors.type: 'gauss': expected one of suite, white"),
    ({"sensors": {"actuators": {"elevator": {"noise_std": -1.0}}}},
     "sensors.actuators.elevator.noise_std: must be >= 0, got -1"),
    ({"sensors": {"actuators": {"flaps": {"noise_std": 1.0}}}},
     "sensors.actuators.flaps: unknown key"),
], ids=["unknown-signal", "negative-sigma", "noise-and-sensors", "unknown-fault-type",
        "fault-after-duration", "end-before-start", "bias-without-value", "stuck-with-value",
        "fault-on-unknown-signal", "unknown-preset", "rate-above-controller",
        "fractional-latency", "unknown-model", "negative-actuator-noise", "unknown-actuator"])
def test_bad_sensor_blocks_give_one_line_naming_the_key(keys: dict[str, Any],
                                                        message: str) -> None:
    doc = {**flightsim.load_scenario(LQR).to_dict(), **keys}
    if "noise" not in keys:
        doc.pop("noise")
    with pytest.raises(ScenarioError) as err:
        flightsim.load_scenario(doc)
    text = str(err.value)
    assert "\n" not in text and message in text, text


def test_the_documented_example_block_loads() -> None:
    """The ``sensors:`` example of docs/scenarios.md is a valid block with what it says."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "scenarios.md").read_text("utf-8")
    block = re.search(r"```yaml\n(sensors:.*?)```", text[text.index("## Sensors"):], re.S)
    assert block is not None
    s = flightsim.load_scenario(LQR).replace(**yaml.safe_load(block.group(1)))
    signals = {x.signal: x for x in s.noise.signals}
    assert signals["alpha_rad"].rate_hz == 25.0 and signals["alt_m"].resolution == 0.3048
    assert [f.type.value for f in s.noise.faults] == ["drift", "bias", "stuck"]
