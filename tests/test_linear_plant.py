"""LinearPlant: exact ZOH stepping, surface effectiveness, seeded noise, aircraft kinematics."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose

from flightsim.plants.base import AIRCRAFT_SIGNALS, F16_SURFACES, Plant
from flightsim.plants.library import load_model, to_si
from flightsim.plants.linear import LinearPlant
from flightsim.plants.models import LinearModel

DT_S = 0.02


def _run(plant: LinearPlant, u_abs: np.ndarray) -> np.ndarray:
    """Step ``plant`` through the rows of ``u_abs``; return the signals before each step + last."""
    out = [plant.signals()]
    for u in u_abs:
        plant.step(u)
        out.append(plant.signals())
    return np.array(out)


def _run_deviation(plant: LinearPlant, u_abs: np.ndarray) -> np.ndarray:
    """As :func:`_run`, returning the true state deviations (no cancellation against x0)."""
    out = [plant.deviation_state()]
    for u in u_abs:
        plant.step(u)
        out.append(plant.deviation_state())
    return np.array(out)


def _aircraft(psi0_rad: float = 0.0) -> LinearPlant:
    lon = to_si(load_model("reduced_longitudinal"))
    lat = to_si(load_model("reduced_lateral"))
    return LinearPlant.aircraft(lon, lat, DT_S, alt0_m=3048.0, psi0_rad=psi0_rad)


def _doublet(steps: int, amplitude: float, width: int) -> np.ndarray:
    pulse = np.zeros(steps)
    pulse[5:5 + width], pulse[5 + width:5 + 2 * width] = amplitude, -amplitude
    return pulse


@pytest.mark.parametrize("name", ["reduced_longitudinal", "f16_lateral", "afti_f16_coupled"])
def test_plant_reproduces_dlsim_and_lsim(name: str) -> None:
    model = load_model(name)
    plant = LinearPlant.from_model(model, DT_S)
    assert plant.signal_names == model.states and plant.input_names == model.inputs
    rng = np.random.default_rng(7)
    steps = 150
    du = 0.01 * rng.standard_normal((steps, model.n_inputs))
    x = _run_deviation(plant, model.u0 + du)
    assert_allclose(plant.signals(), model.x0 + x[-1], rtol=1e-15)
    # Reference 1: scipy's discrete simulation of cont2discrete's ZOH model.
    ad, bd, *_ = scipy.signal.cont2discrete((model.A, model.B, np.eye(model.n_states),
                                             np.zeros((model.n_states, model.n_inputs))), DT_S)
    _, _, x_dlsim = scipy.signal.dlsim((ad, bd, np.eye(model.n_states),
                                        np.zeros((model.n_states, model.n_inputs)), DT_S),
                                       np.vstack([du, du[-1]]))
    scale = np.abs(x).max()
    assert_allclose(x, x_dlsim, rtol=1e-9, atol=1e-10 * scale)
    # Reference 2: the continuous model with a piecewise-constant (ZOH) input.
    t = DT_S * np.arange(steps + 1)
    _, _, x_lsim = scipy.signal.lsim((model.A, model.B, np.eye(model.n_states),
                                      np.zeros((model.n_states, model.n_inputs))),
                                     np.vstack([du, du[-1]]), t, interp=False)
    assert_allclose(x, x_lsim, rtol=1e-7, atol=1e-8 * scale)
    assert_allclose(plant.time_s, steps * DT_S, rtol=1e-12)


def test_plant_satisfies_the_protocol() -> None:
    for plant in (LinearPlant.from_model(load_model("generic_longitudinal"), DT_S), _aircraft()):
        assert isinstance(plant, Plant)
        assert plant.name == "linear" and plant.dt_s == DT_S
        assert plant.signals().shape == (len(plant.signal_names),)


@pytest.mark.parametrize("surface", ["elevator", "throttle"])
def test_half_effectiveness_halves_the_incremental_response(surface: str) -> None:
    model = load_model("reduced_longitudinal")
    healthy, faulty = LinearPlant.from_model(model, DT_S), LinearPlant.from_model(model, DT_S)
    faulty.set_effectiveness(surface, 0.5)
    assert faulty.get_effectiveness(surface) == 0.5
    u = np.tile(model.u0, (200, 1))
    u[:, model.input_index(surface)] += _doublet(200, 0.01, 25)
    dx_healthy = _run_deviation(healthy, u)
    dx_faulty = _run_deviation(faulty, u)
    assert np.abs(dx_healthy).max() > 1e-4  # the doublet moves the aircraft
    assert_allclose(dx_faulty, 0.5 * dx_healthy, rtol=1e-12, atol=1e-15)
    # The other surface is untouched: its doublet gives the healthy response.
    other = "throttle" if surface == "elevator" else "elevator"
    healthy.reset()
    faulty.reset()
    faulty.set_effectiveness(surface, 0.5)
    u = np.tile(model.u0, (200, 1))
    u[:, model.input_index(other)] += _doublet(200, 0.01, 25)
    assert_allclose(_run_deviation(faulty, u), _run_deviation(healthy, u), rtol=1e-12, atol=1e-15)


def test_reset_restores_healthy_surfaces_and_trim() -> None:
    plant = _aircraft()
    plant.set_effectiveness("aileron", 0.2)
    plant.step(plant.trim_inputs() + 0.05)
    plant.reset()
    assert plant.get_effectiveness("aileron") == 1.0
    assert plant.time_s == 0.0
    assert_allclose(plant.surface_positions(), plant.trim_inputs(), rtol=0, atol=0)
    assert_allclose(plant.deviation_state(), 0.0, rtol=0, atol=0)


def test_effectiveness_checks() -> None:
    plant = _aircraft()
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        plant.set_effectiveness("rudder", 1.5)
    with pytest.raises(ValueError):
        plant.set_effectiveness("rudder", float("nan"))
    with pytest.raises(KeyError, match="throttle, elevator, aileron, rudder"):
        plant.set_effectiveness("flaps", 0.5)
    with pytest.raises(KeyError, match="surfaces are"):
        plant.get_effectiveness("flaps")


def _noisy(seed: int) -> np.ndarray:
    model = load_model("reduced_lateral")
    plant = LinearPlant.from_model(model, DT_S, process_noise_std=1e-3,
                                   measurement_noise_std=[1e-3, 2e-3, 1e-3, 1e-3], seed=seed)
    return _run(plant, np.tile(model.u0, (50, 1)))


def test_noise_is_reproducible_with_a_seed() -> None:
    a, b, c = _noisy(1), _noisy(1), _noisy(2)
    assert_allclose(a, b, rtol=0, atol=0)
    assert np.abs(a - c).max() > 1e-4
    assert np.abs(a).max() > 1e-4  # there is noise at all


def test_reset_replays_the_same_noise_and_signals_are_stable_between_steps() -> None:
    model = load_model("reduced_lateral")
    plant = LinearPlant.from_model(model, DT_S, process_noise_std=1e-3,
                                   measurement_noise_std=1e-3, seed=3)
    first = _run(plant, np.tile(model.u0, (20, 1)))
    assert_allclose(plant.signals(), plant.signals(), rtol=0, atol=0)
    plant.reset()
    assert_allclose(_run(plant, np.tile(model.u0, (20, 1))), first, rtol=0, atol=0)
    plant.reset(seed=4)
    assert np.abs(_run(plant, np.tile(model.u0, (20, 1))) - first).max() > 1e-5


def test_measurement_noise_has_the_given_spread() -> None:
    model = load_model("reduced_lateral")
    std = np.array([1e-3, 2e-3, 3e-3, 4e-3])
    plant = LinearPlant.from_model(model, DT_S, measurement_noise_std=std, seed=0)
    samples = _run(plant, np.tile(model.u0, (4000, 1))) - model.x0  # no process noise: x = 0
    # 4000 samples: the sample std is within ~3 % (1.1/sqrt(2N)) of the true one.
    assert_allclose(samples.std(axis=0), std, rtol=0.06)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_refused(bad: float) -> None:
    plant = _aircraft()
    u = plant.trim_inputs()
    u[1] = bad
    with pytest.raises(ValueError, match="non-finite input for elevator"):
        plant.step(u)
    assert plant.time_s == 0.0  # nothing was applied
    with pytest.raises(ValueError, match="expected"):
        plant.step(plant.trim_inputs()[:3])


def test_plant_applies_inputs_beyond_any_limit() -> None:
    model = load_model("reduced_longitudinal")
    plant = LinearPlant.from_model(model, DT_S)
    u = model.u0 + np.array([5.0, -3.0])
    plant.step(u)
    assert_allclose(plant.surface_positions(), u, rtol=0, atol=0)
    assert_allclose(plant.deviation_state(), model.discretize(DT_S).B @ (u - model.u0),
                    rtol=1e-12)


def test_aircraft_plant_layout_and_trim() -> None:
    plant = _aircraft()
    assert plant.signal_names == AIRCRAFT_SIGNALS and plant.input_names == F16_SURFACES
    assert_allclose(plant.trim_inputs(), [0.06, -0.039, 0.0, 0.0], rtol=0, atol=0)
    s = dict(zip(plant.signal_names, plant.signals(), strict=True))
    assert_allclose([s["airspeed_mps"], s["alpha_rad"], s["theta_rad"], s["alt_m"]],
                    [152.4, 0.064, 0.064, 3048.0], rtol=1e-12)
    assert_allclose([s["north_m"], s["east_m"], s["psi_rad"]], 0.0, rtol=0, atol=0)


def test_level_flight_east_grows_at_airspeed() -> None:
    plant = _aircraft(psi0_rad=np.pi / 2)
    steps = 500
    for _ in range(steps):
        plant.step(plant.trim_inputs())
    s = dict(zip(plant.signal_names, plant.signals(), strict=True))
    t_s = steps * DT_S
    assert_allclose(s["east_m"], 152.4 * t_s, rtol=1e-12)
    assert_allclose([s["north_m"], s["alt_m"] - 3048.0], 0.0, atol=1e-9)
    assert_allclose(s["psi_rad"], np.pi / 2, rtol=1e-12)


def _kinematic_models(r0_radps: float, gamma_rad: float) -> tuple[LinearModel, LinearModel]:
    """Frozen (A = 0) models holding a constant absolute state, to test the kinematics alone."""
    lon = LinearModel(name="frozen_lon", A=np.zeros((4, 4)), B=np.zeros((4, 2)), C=np.eye(4),
                      H=np.eye(4)[:1], states=("airspeed_mps", "alpha_rad", "theta_rad",
                                               "q_radps"),
                      inputs=("throttle", "elevator"),
                      outputs=("airspeed_mps", "alpha_rad", "theta_rad", "q_radps"),
                      cvs=("airspeed_mps",), x0=np.array([100.0, 0.05, 0.05 + gamma_rad, 0.0]))
    lat = LinearModel(name="frozen_lat", A=np.zeros((4, 4)), B=np.zeros((4, 2)), C=np.eye(4),
                      H=np.eye(4)[:1], states=("beta_rad", "phi_rad", "p_radps", "r_radps"),
                      inputs=("aileron", "rudder"),
                      outputs=("beta_rad", "phi_rad", "p_radps", "r_radps"),
                      cvs=("beta_rad",), x0=np.array([0.0, 0.0, 0.0, r0_radps]))
    return lon, lat


def test_constant_turn_and_climb_follow_the_analytic_helix() -> None:
    r0, gamma = 0.02, 0.03
    lon, lat = _kinematic_models(r0, gamma)
    plant = LinearPlant.aircraft(lon, lat, DT_S, alt0_m=1000.0)
    steps = 1000
    for _ in range(steps):
        plant.step(plant.trim_inputs())
    s = dict(zip(plant.signal_names, plant.signals(), strict=True))
    t_s = steps * DT_S
    psi_rate = r0 / np.cos(0.05 + gamma)  # psi' = r / cos(theta)
    radius_m = 100.0 * np.cos(gamma) / psi_rate
    assert_allclose(s["psi_rad"], psi_rate * t_s, rtol=1e-12)
    # The trapezoidal rule's error over a 20 s arc is O(dt^2): ~1e-6 relative here.
    assert_allclose([s["north_m"], s["east_m"]],
                    [radius_m * np.sin(psi_rate * t_s), radius_m * (1 - np.cos(psi_rate * t_s))],
                    rtol=1e-6)
    assert_allclose(s["alt_m"], 1000.0 + 100.0 * np.sin(gamma) * t_s, rtol=1e-12)


def test_altitude_and_heading_states_are_used_when_present() -> None:
    base_lon = to_si(load_model("reduced_longitudinal"))
    base_lat = load_model("reduced_lateral")
    # Append h' = V (theta - alpha) and psi' = r as states, as a JSBSim linearisation has them.
    a_lon = np.zeros((5, 5))
    a_lon[:4, :4] = base_lon.A
    a_lon[4, [1, 2]] = -152.4, 152.4
    lon = LinearModel(name="lon_h", A=a_lon, B=np.vstack([base_lon.B, [0.0, 0.0]]),
                      C=np.eye(5), H=np.eye(5)[:1], states=base_lon.states + ("alt_m",),
                      inputs=base_lon.inputs, outputs=base_lon.states + ("alt_m",),
                      cvs=("airspeed_mps",), x0=np.append(base_lon.x0, 500.0), u0=base_lon.u0)
    a_lat = np.zeros((5, 5))
    a_lat[:4, :4] = base_lat.A
    a_lat[4, 3] = 1.0
    lat = LinearModel(name="lat_psi", A=a_lat, B=np.vstack([base_lat.B, [0.0, 0.0]]),
                      C=np.eye(5), H=np.eye(5)[:1], states=base_lat.states + ("psi_rad",),
                      inputs=base_lat.inputs, outputs=base_lat.states + ("psi_rad",),
                      cvs=("beta_rad",), x0=np.append(base_lat.x0, 1.0), u0=base_lat.u0)
    with pytest.raises(ValueError, match="alt0_m must be None"):
        LinearPlant.aircraft(lon, lat, DT_S, alt0_m=100.0)
    plant = LinearPlant.aircraft(lon, lat, DT_S)
    u = np.tile(plant.trim_inputs(), (100, 1))
    u[:, 1] += _doublet(100, 0.02, 10)  # elevator
    u[:, 2] += _doublet(100, 0.02, 10)  # aileron
    signals = _run(plant, u)
    x = plant.model.x0 + plant.deviation_state()
    alt, psi = AIRCRAFT_SIGNALS.index("alt_m"), AIRCRAFT_SIGNALS.index("psi_rad")
    assert_allclose(signals[-1, [alt, psi]], x[[4, 9]], rtol=1e-15)
    assert np.abs(signals[:, alt] - 500.0).max() > 1e-3  # the doublet moved the altitude


def test_aircraft_refuses_models_with_the_wrong_names() -> None:
    lon, lat = load_model("reduced_longitudinal"), load_model("reduced_lateral")
    with pytest.raises(ValueError, match="lacks state.*airspeed_mps.*to_si"):
        LinearPlant.aircraft(lon, lat, DT_S, alt0_m=0.0)
    with pytest.raises(ValueError, match="alt0_m is required"):
        LinearPlant.aircraft(to_si(lon), lat, DT_S)
    with pytest.raises(ValueError, match="lateral model.*lacks state"):
        LinearPlant.aircraft(to_si(lon), to_si(lon), DT_S, alt0_m=0.0)
    swapped = LinearModel(name="swapped", A=lat.A, B=lat.B, C=lat.C, H=lat.H, states=lat.states,
                          inputs=("rudder", "elevator"), outputs=lat.outputs, cvs=lat.cvs)
    with pytest.raises(ValueError, match="has inputs rudder, elevator, expected aileron, rudder"):
        LinearPlant.aircraft(to_si(lon), swapped, DT_S, alt0_m=0.0)


def test_absolute_loe_scales_the_position_like_the_jsbsim_fcs() -> None:
    model = load_model("reduced_longitudinal")
    faulty = LinearPlant.from_model(model, DT_S, loe_applies_to="absolute")
    healthy = LinearPlant.from_model(model, DT_S)
    faulty.set_effectiveness("throttle", 0.5)
    u = np.tile(model.u0, (100, 1))
    u[:, 1] += _doublet(100, 0.01, 10)
    # A surface at effectiveness e deflects e u: the healthy plant fed e u responds the same,
    # and the trim itself is disturbed (the aircraft slows even with trim throttle commanded).
    seen = u * np.array([0.5, 1.0])
    assert_allclose(_run_deviation(faulty, u), _run_deviation(healthy, seen), rtol=1e-12,
                    atol=1e-15)
    assert faulty.deviation_state()[0] < -1e-3
    assert_allclose(faulty.surface_positions(), u[-1], rtol=0, atol=0)
    faulty.reset()
    assert_allclose(_run_deviation(faulty, np.tile(model.u0, (5, 1))), 0.0, rtol=0, atol=0)
    with pytest.raises(ValueError, match="loe_applies_to"):
        LinearPlant.from_model(model, DT_S, loe_applies_to="both")  # type: ignore[arg-type]
