"""Thesis §5.1.2 with disturbance and noise: the printed observer gains and the flight.

``scenarios/thesis_f16_lateral_disturbance.yaml``; the numbers the docs quote come from
``benchmarks/thesis_disturbance.py`` (longer flights), these are the same measurements shorter.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import scipy.linalg

import flightsim
from controllers.fdd.disturbance import DisturbanceObserver
from flightsim.plants.library import load_model
from flightsim.scenario import load_scenario, scenario_to_dict

SCENARIO = "scenarios/thesis_f16_lateral_disturbance.yaml"
DT = 0.01
#: Thesis eq. (115) and (116), as printed.
K_X = np.array([
    [0.4, 3.5e-07, -2.1e-15, 0.00024, -0.00045, -3.5e-05],
    [3.7e-07, 0.4, 3.7e-16, -6.4e-05, 5.2e-06, -0.00045],
    [1.2e-15, 1.3e-16, 0.4, 5.2e-15, -3e-15, 2.4e-15],
    [-0.00015, 2.8e-05, 1.8e-15, 0.4, -0.017, 0.0052],
    [0.00072, -1.1e-05, -3.1e-15, 0.011, 0.4, -0.0017],
    [2.8e-05, 0.00069, -2.1e-16, -0.0038, -0.00071, 0.4],
    [-8.6e-06, -5e-07, 4.1e-16, 1.3e-05, -0.00075, -4.5e-05],
    [1.1e-06, -9e-07, 1.7e-15, -2.2e-07, 9.8e-05, -7.9e-05]])
K_W = np.array([
    [0.4, -1.9e-07, 1.1e-15, -0.00022, 0.00051, 3.4e-05],
    [-2.1e-07, 0.4, -2.7e-16, 5.7e-05, -6.1e-06, 0.0005],
    [-2.2e-15, -3.3e-17, 0.4, -3.9e-15, 1.3e-15, -2.5e-15],
    [0.00017, -3.4e-05, -4.6e-16, 0.4, 0.015, -0.0048],
    [-0.00066, 9.8e-06, 1.4e-15, -0.012, 0.4, 0.0012],
    [-2.9e-05, -0.00063, 1.8e-16, 0.0041, 0.00019, 0.4]])


def lateral_discrete() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The §4.2.3 model (as printed, ERRATA sign) at dT = 0.01 s, C = [I6 0]."""
    model = load_model("f16_lateral")
    n, m = model.n_states, model.n_inputs
    block = scipy.linalg.expm(np.block([[model.A, model.B], [np.zeros((m, n + m))]]) * DT)
    return block[:n, :n], block[:n, n:], np.hstack([np.eye(6), np.zeros((6, 2))])


STRUCTURES = {  # B_d, C_d with n_d = 6 ("the disturbance is the same for all states")
    "state (B_d = [I6; 0])": (np.vstack([np.eye(6), np.zeros((2, 6))]), np.zeros((6, 6))),
    "output (C_d = I6)": (np.zeros((8, 6)), np.eye(6)),
    "both": (np.vstack([np.eye(6), np.zeros((2, 6))]), np.eye(6)),
}


@pytest.mark.parametrize(("structure", "rho"), [
    ("state (B_d = [I6; 0])", 0.99995), ("output (C_d = I6)", 1.0), ("both", 0.81710)])
def test_the_printed_gains_are_a_stable_observer_only_with_b_d_and_c_d_both_identity(
        structure: str, rho: float) -> None:
    """ρ(Ã − L C̃) of the printed L = [K_x; K_w] in the predictor form (42)–(43), to 1e-5:
    0.817 (an error decay of 5 samples, the text's "settling time of around 0.1 s") with
    B_d = [I6; 0] and C_d = I6; marginal or unstable with either alone."""
    A, _, C = lateral_discrete()
    B_d, C_d = STRUCTURES[structure]
    A_aug = np.block([[A, B_d], [np.zeros((6, 8)), np.eye(6)]])
    L = np.vstack([K_X, K_W])
    radius = max(abs(np.linalg.eigvals(A_aug - L @ np.hstack([C, C_d]))))
    assert float(f"{radius:.5f}") == pytest.approx(rho, abs=1e-12)


def test_the_dare_with_the_thesis_s_covariances_does_not_give_the_printed_gains() -> None:
    """Eq. 46–48 with Cov(w) = 0.002 I, R_v = 5e-5 I on the "both" structure: K_x ≈ 0.99 and
    K_w ≈ 0.61 on the diagonal against the printed 0.4 and 0.4 (no tried Q/R ratio gives
    both 0.4: recorded, not reproduced)."""
    A, B, C = lateral_discrete()
    B_d, C_d = STRUCTURES["both"]
    obs = DisturbanceObserver(A, B, C, B_d, C_d, Q_x=0.002 * np.eye(8), Q_w=0.002 * np.eye(6),
                              R_v=5e-5 * np.eye(6))
    assert float(f"{obs.K_x[0, 0]:.3g}") == 0.991
    assert float(f"{obs.K_w[0, 0]:.3g}") == 0.607
    assert not np.allclose(np.diag(obs.K_w), np.diag(K_W), atol=0.05)


def _doc(noise_free: bool, duration_s: float) -> dict[str, object]:
    doc = copy.deepcopy(scenario_to_dict(load_scenario(SCENARIO)))
    doc["duration_s"] = duration_s
    if noise_free:
        doc["disturbances"] = [{**d, "std": 0.0} for d in doc["disturbances"]]
        doc["noise"] = {"type": "white", "measurement_std": {}}
    return doc


def test_the_estimate_follows_the_injected_disturbance_under_noise() -> None:
    h = flightsim.simulate(_doc(False, 20.0), "linear", "empc-dob").history
    t = h.t_s
    for target in ("rate_p_radps", "rate_v_mps"):
        w, w_hat = np.asarray(h[f"dist_{target}"]), np.asarray(h[f"dhat_{target}"])
        mean = float(np.mean(w))
        assert mean == pytest.approx(-0.05, abs=0.005)  # the injected mean, seeded noise
        assert abs(float(np.mean(w_hat[t >= 1.0])) - mean) < 0.1 * abs(mean)
        reached = np.flatnonzero(w_hat <= 0.9 * mean)
        assert reached.size and t[reached[0]] < 1.0


def _psi_offset_deg(h: flightsim.TimeHistory) -> float:
    late = h.t_s >= h.t_s[-1] - 20.0
    return math.degrees(float(np.mean((np.asarray(h["psi_rad"])
                                       - np.asarray(h["sp_psi_rad"]))[late])))


def test_the_observer_removes_the_steady_heading_offset() -> None:
    """Noise-free, w's mean only: the heading offset without an observer, with eq. 49, and with
    the steady input target (the benchmark's 120 s flights: −0.236°, −0.038°, +0.000°)."""
    doc = _doc(True, 90.0)
    offsets = {c: _psi_offset_deg(flightsim.simulate(doc, "linear", c).history)
               for c in ("empc", "empc-dob", "empc-dob-target")}
    assert offsets["empc"] < -0.2
    assert -0.06 < offsets["empc-dob"] < -0.02
    assert abs(offsets["empc-dob-target"]) < 0.005
