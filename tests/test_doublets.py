"""Doublets from trim: the decoupled linear models against the JSBSim F-16, and effectiveness.

Responses are *incremental*: the flight with the doublet minus the same flight without it, so a
slow drift of the trimmed aircraft does not count as model error.

JSBSim integrates with the derivatives of the previous frame (Propagate runs first), so its
state answers an input one frame (10 ms) later than the zero-order-hold linear plant; the
comparison aligns the two by that one frame. What is left is the nonlinearity of the F-16's
tables: the aerodynamic data are piecewise linear in α with a breakpoint at 5°, and a 1° elevator
doublet takes α from 3.3° to 5.5°. Measured worst errors, as a fraction of each signal's peak
incremental response over the 5 s: elevator doublet q 5.0 %, α 5.9 %, θ 7.1 %, V_T 11.8 %,
h 9.6 %; aileron doublet p 9.2 %, φ 4.1 %, β 8.4 %, r 4.6 %, ψ 8.9 %. The bound, 15 % of the
peak, is tight enough to catch a wrong sign (error 200 %), a degree/radian mix-up (≥ 98 %) or a
swapped input column (the test shows each one fails).
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from flightsim.plants.base import AIRCRAFT_SIGNALS, F16_SURFACES
from flightsim.plants.linear import LinearPlant
from flightsim.plants.prepare import prepare_aircraft, trim_aircraft
from flightsim.plants.trim import TrimCondition

DT_S = 0.01
STEPS = 500  # 5 s
BOUND = 0.15  # fraction of the peak incremental response
LON_SIGNALS = ("q_radps", "alpha_rad", "theta_rad", "airspeed_mps", "alt_m")
LAT_SIGNALS = ("p_radps", "phi_rad", "beta_rad", "r_radps", "psi_rad")


@pytest.fixture(scope="module")
def prepared():
    return prepare_aircraft(TrimCondition(), dt_s=DT_S)


def doublet(u_trim: np.ndarray, surface: str, amplitude: float) -> np.ndarray:
    """Inputs for +amplitude for 1 s, -amplitude for 1 s, then trim."""
    u = np.tile(u_trim, (STEPS, 1))
    k = F16_SURFACES.index(surface)
    u[:100, k] += amplitude
    u[100:200, k] -= amplitude
    return u


def fly(plant, inputs: np.ndarray) -> np.ndarray:
    plant.reset()
    out = np.empty((len(inputs), len(AIRCRAFT_SIGNALS)))
    for k, u in enumerate(inputs):
        plant.step(u)
        out[k] = plant.signals()
    return out


def incremental(plant, u_trim, surface, amplitude) -> np.ndarray:
    return fly(plant, doublet(u_trim, surface, amplitude)) - fly(plant, doublet(u_trim, surface,
                                                                                  0.0))


def relative_errors(jsb: np.ndarray, lin: np.ndarray, signals) -> dict[str, float]:
    """Worst |JSBSim - linear| per signal over the peak, with the one-frame alignment."""
    out = {}
    for name in signals:
        i = AIRCRAFT_SIGNALS.index(name)
        err = np.abs(jsb[1:, i] - lin[:-1, i]).max()
        out[name] = float(err / np.abs(jsb[:, i]).max())
    return out


CASES = [("elevator", math.radians(1.0), LON_SIGNALS), ("aileron", math.radians(2.0), LAT_SIGNALS)]


@pytest.mark.parametrize(("surface", "amplitude", "signals"), CASES, ids=["elevator", "aileron"])
def test_linear_models_predict_the_jsbsim_doublet(prepared, surface, amplitude, signals):
    u0 = prepared.trim.inputs
    jsb = incremental(prepared.plant, u0, surface, amplitude)
    lin = incremental(LinearPlant.aircraft(prepared.lon, prepared.lat, DT_S), u0, surface,
                      amplitude)
    errors = relative_errors(jsb, lin, signals)
    print(f"{surface} doublet: worst error / peak = "
          + ", ".join(f"{k} {v:.1%}" for k, v in errors.items()))
    assert max(errors.values()) < BOUND, errors


@pytest.mark.parametrize(("surface", "amplitude", "signals"), CASES, ids=["elevator", "aileron"])
@pytest.mark.parametrize("defect", ["sign", "degrees", "swapped"])
def test_the_bound_catches_model_defects(prepared, surface, amplitude, signals, defect):
    lon, lat = prepared.lon, prepared.lat
    model = lon if surface == "elevator" else lat
    B = model.B.copy()
    if defect == "sign":
        B = -B
    elif defect == "degrees":
        B = B * math.pi / 180.0
    else:
        B = B[:, ::-1]
    bad = replace(model, B=B)
    plant = LinearPlant.aircraft(bad, lat, DT_S) if surface == "elevator" \
        else LinearPlant.aircraft(lon, bad, DT_S)
    u0 = prepared.trim.inputs
    jsb = incremental(prepared.plant, u0, surface, amplitude)
    lin = incremental(plant, u0, surface, amplitude)
    assert max(relative_errors(jsb, lin, signals).values()) > BOUND


def _peak_q_response(plant, u_trim) -> float:
    resp = incremental(plant, u_trim, "elevator", math.radians(0.2))
    return float(np.abs(resp[:, AIRCRAFT_SIGNALS.index("q_radps")]).max())


def test_half_elevator_effectiveness_halves_the_linear_response(prepared):
    plant = LinearPlant.aircraft(prepared.lon, prepared.lat, DT_S)
    healthy = _peak_q_response(plant, prepared.trim.inputs)

    class Damaged:
        """The linear plant with the elevator at 0.5 after every reset."""

        def reset(self):
            plant.reset()
            plant.set_effectiveness("elevator", 0.5)

        def __getattr__(self, name):
            return getattr(plant, name)

    damaged = _peak_q_response(Damaged(), prepared.trim.inputs)
    print(f"linear plant: peak q response ratio {damaged / healthy:.4f}")
    assert damaged / healthy == pytest.approx(0.5, rel=0.10)


def test_half_elevator_effectiveness_halves_the_jsbsim_response():
    """On JSBSim the effectiveness also scales the trim deflection.

    The two effects are separated by re-trimming the damaged aircraft (the commanded trim
    elevator doubles so that the deflection the aerodynamics sees, and hence the flight
    condition, is the same) and by subtracting the same damaged flight without the doublet.
    """
    healthy_plant = prepare_aircraft(TrimCondition(), dt_s=DT_S)
    healthy = _peak_q_response(healthy_plant.plant, healthy_plant.trim.inputs)
    plant = healthy_plant.plant
    plant.set_effectiveness("elevator", 0.5)
    damaged_trim = trim_aircraft(plant, TrimCondition())
    assert damaged_trim.input("elevator") == pytest.approx(
        2.0 * healthy_plant.trim.input("elevator"), rel=1e-3)
    damaged = _peak_q_response(plant, damaged_trim.inputs)
    assert plant.get_effectiveness("elevator") == 0.5  # reset keeps the trimmed-in damage
    print(f"JSBSim plant: peak q response ratio {damaged / healthy:.4f}")
    assert damaged / healthy == pytest.approx(0.5, rel=0.10)
