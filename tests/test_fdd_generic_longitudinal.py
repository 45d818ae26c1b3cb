"""Observer bank + FFT LOE estimate, and the TSKF, on the generic longitudinal model (§4.2.5).

Linear plant ``x[k+1] = A x[k] + B (I + diag f) u[k]`` at the thesis's dT, faults of Table 5.8
(throttle, elevator: −0.20/−0.45 at 1.6 s, −0.50/−0.75 at 8.25 s, −0.65/−0.55 at 12.25 s),
measurements y = x + N(0, 1e-4²). The inputs are persistently exciting sinusoids at the first two
bins of the FFT window (0.625 Hz on the throttle, amplitude 0.05; 1.25 Hz on the elevator,
0.02 rad), open loop or with an LQR on the bank's estimate. What is measured, per fault step and
actuator (controllers.fdd.metrics): settling time into ±0.05 of the truth for the rest of the
segment, and the mean error over the last second of the segment.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from controllers.fdd import (
    ObserverBankEstimator,
    TwoStageKalmanFilter,
    fault_estimation_summary,
)
from controllers.lqr import lqr_discrete
from flightsim.plants.library import load_model

FAULTS = ((1.6, (-0.20, -0.45)), (8.25, (-0.50, -0.75)), (12.25, (-0.65, -0.55)))  # Table 5.8
FREQ_HZ = np.array([0.625, 1.25])
AMPLITUDE = np.array([0.05, 0.02])
NOISE = 1e-4
L_THESIS = np.array([
    [0.63, -0.0062, -0.023, -0.27, 0.078],
    [-0.012, 1.00, 1.80, 0.0068, 0.0012],
    [-0.00045, 0.064, 0.45, 0.00092, 4.2e-5],
    [-0.011, 0.0083, 0.026, 0.53, -0.087],
    [0.078, 0.025, -0.0029, -2.1, 1.20],
])
D_THESIS = np.array([
    [0.2755, -0.0009, -0.0007, 0.014, -0.0031],
    [0.0279, -2.3998, -3.103, -0.0098, -0.014],
])
# Table 5.10 and §5.2.1: (dT, ε, M_v, M_v2) of the integral-action and efficient MPCs.
SETTINGS = {"impc": (0.05, (1.995, 0.018), 8, 32), "empc": (0.01, (15.995, 0.4), 40, 160)}


def _true_loe(t_s: float) -> np.ndarray:
    f = np.zeros(2)
    for start, value in FAULTS:
        if t_s >= start - 1e-9:
            f = np.array(value)
    return f


def _fly(estimator, model_d, C, *, faults: bool = True, gain: np.ndarray | None = None,
         duration_s: float = 20.0, seed: int = 0) -> dict[str, Any]:
    A, B, dt = model_d.A, model_d.B, model_d.dt_s
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration_s / dt)) + 1) * dt
    x, u_prev = np.zeros(A.shape[0]), np.zeros(2)
    f_true, f_hat, held, x_err = [], [], [], []
    for t_k in t:
        f = _true_loe(t_k) if faults else np.zeros(2)
        est = estimator.step(C @ x + NOISE * rng.standard_normal(C.shape[0]), u_prev)
        u = AMPLITUDE * np.sin(2 * np.pi * FREQ_HZ * t_k)
        if gain is not None:
            u = u - gain @ est.x_hat
        f_true.append(f)
        f_hat.append(est.loe)
        held.append(est.held)
        x_err.append(est.x_hat - x)
        x = A @ x + B @ ((1.0 + f) * u)
        u_prev = u
    f_true_a, f_hat_a = np.array(f_true), np.array(f_hat)
    return {"t": t, "f_true": f_true_a, "f_hat": f_hat_a, "held": np.array(held),
            "x_err": np.array(x_err),
            "summary": fault_estimation_summary(t, f_true_a, f_hat_a, ["throttle", "elevator"])}


def _bank_estimator(which: str, *, corrected: bool, thesis_ld: bool = False,
                    feedback: int | str = "mean", update_order: str = "input_first"):
    dt, eps, mv, mv2 = SETTINGS[which]
    model = load_model("generic_longitudinal")
    d = model.discretize(dt)
    extra = {"L": L_THESIS, "D": D_THESIS} if thesis_ld else {}
    estimator = ObserverBankEstimator.design(
        d.A, d.B, model.C, eps, ma_length=mv, fft_length=mv2, min_amplitude=1e-3,
        gain_correction=corrected, lag_samples=2, feedback=feedback, update_order=update_order,
        **extra)
    return estimator, d, model.C


def _steps(summary: dict[str, Any]) -> list[dict[str, Any]]:
    return [step for surface in summary.values() for step in surface["steps"]]


@pytest.mark.parametrize(
    ("which", "corrected", "thesis_ld", "max_final_error"),
    [("impc", False, False, 0.03), ("impc", True, False, 0.005), ("impc", True, True, 0.005),
     ("empc", False, False, 0.04), ("empc", True, False, 0.005)],
    ids=["impc-plain", "impc-gain-corrected", "impc-thesis-L-D", "empc-plain",
         "empc-gain-corrected"])
def test_bank_tracks_the_table_5_8_faults(which, corrected, thesis_ld, max_final_error):
    estimator, d, C = _bank_estimator(which, corrected=corrected, thesis_ld=thesis_ld)
    run = _fly(estimator, d, C)
    steps = _steps(run["summary"])
    assert len(steps) == 6
    # Measured 1.2–1.8 s: the 1.6 s FFT window plus the moving average must refill.
    assert all(s["settling_time_s"] is not None and s["settling_time_s"] <= 2.0 for s in steps)
    assert all(abs(s["final_error"]) <= max_final_error for s in steps)
    assert np.all((run["f_hat"] >= -1.0) & (run["f_hat"] <= 0.0))
    fill = SETTINGS[which][2] + SETTINGS[which][3] + 2  # window + average + lag, in samples
    assert run["held"][:fill - 1].all() and not run["held"][fill:].any()


def test_fault_free_run_raises_no_false_alarm():
    estimator, d, C = _bank_estimator("impc", corrected=True)
    run = _fly(estimator, d, C, faults=False)
    assert not any(s["false_alarm"] for s in run["summary"].values())
    assert np.max(np.abs(run["f_hat"])) < 0.01  # measured 0.0013
    tskf = TwoStageKalmanFilter(d.A, d.B, C, Q_x=1e-8 * np.eye(5), Q_f=1e-3 * np.eye(2),
                                R=NOISE**2 * np.eye(5))
    run = _fly(tskf, d, C, faults=False)
    assert not any(s["false_alarm"] for s in run["summary"].values())


def test_lqr_on_the_bank_estimate():
    # Feedback from observer 0 (stable with this gain for every Table 5.8 fault, see
    # test_fdd_observer_bank): the estimates settle as in open loop.
    estimator, d, C = _bank_estimator("impc", corrected=True, feedback=0)
    gain = lqr_discrete(d.A, d.B, np.eye(5), 100.0 * np.eye(2)).K
    run = _fly(estimator, d, C, gain=gain)
    steps = _steps(run["summary"])
    assert all(s["settling_time_s"] is not None and s["settling_time_s"] <= 2.0 for s in steps)
    assert all(abs(s["final_error"]) <= 0.005 for s in steps)
    assert np.max(np.abs(run["x_err"][run["t"] > 2.0])) < 0.2  # measured 0.05 (w, m/s)


def test_simultaneous_update_order_is_biased():
    # Why "input_first" is the default: the resonant adaptive loop of the other order inflates
    # |Û_f| at the excitation frequency, so f̂ sits well above the truth.
    estimator, d, C = _bank_estimator("impc", corrected=False, update_order="simultaneous")
    steps = _steps(_fly(estimator, d, C)["summary"])
    assert max(s["final_error"] for s in steps) > 0.1  # measured 0.17 (elevator, 1st step)


def test_tskf_on_the_same_run():
    model = load_model("generic_longitudinal")
    d = model.discretize(0.05)
    tskf = TwoStageKalmanFilter(d.A, d.B, model.C, Q_x=1e-8 * np.eye(5), Q_f=1e-3 * np.eye(2),
                                R=NOISE**2 * np.eye(5))
    run = _fly(tskf, d, model.C)
    steps = _steps(run["summary"])
    assert all(s["settling_time_s"] is not None and s["settling_time_s"] <= 0.5 for s in steps)
    assert all(abs(s["final_error"]) <= 0.03 for s in steps)
