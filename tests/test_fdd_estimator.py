"""The runner's calling convention, checked over every fault estimator."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from controllers.fdd import (
    AugmentedKalmanFilter,
    FaultEstimator,
    LOEEstimator,
    ObserverBank,
    ObserverBankEstimator,
    TwoStageKalmanFilter,
)
from flightsim.plants.library import load_model


def _model():
    model = load_model("generic_longitudinal")
    d = model.discretize(0.05)
    return d.A, d.B, model.C


def _bank(A, B, C) -> FaultEstimator:
    return ObserverBankEstimator.design(A, B, C, (1.995, 0.018), ma_length=8, fft_length=32,
                                        gain_correction=True, lag_samples=2)


def _tskf(A, B, C) -> FaultEstimator:
    return TwoStageKalmanFilter(A, B, C, Q_x=1e-8 * np.eye(5), Q_f=1e-3 * np.eye(2),
                                R=1e-8 * np.eye(5))


def _augmented(A, B, C) -> FaultEstimator:
    return AugmentedKalmanFilter(A, B, C, Q_x=1e-8 * np.eye(5), Q_f=1e-3 * np.eye(2),
                                 R=1e-8 * np.eye(5))


ESTIMATORS = {"observer_bank": _bank, "tskf": _tskf, "augmented_kf": _augmented}


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
def test_step_contract(name):
    A, B, C = _model()
    estimator = ESTIMATORS[name](A, B, C)
    rng = np.random.default_rng(0)
    x, u_prev, history = np.zeros(5), np.zeros(2), []
    for k in range(120):
        est = estimator.step(C @ x, u_prev)
        assert est.x_hat.shape == (5,) and est.loe.shape == (2,) and est.u_f_hat.shape == (2,)
        assert est.held.shape == (2,) and est.held.dtype == bool
        assert np.all((est.loe >= -1.0) & (est.loe <= 0.0))
        assert np.all(np.isfinite(est.x_hat))
        history.append(est)
        u_prev = 0.05 * np.sin(0.4 * k + np.array([0.0, 1.0])) + 0.01 * rng.standard_normal(2)
        x = A @ x + B @ (np.array([0.6, 1.0]) * u_prev)
    estimator.reset()
    again = estimator.step(np.zeros(5), np.full(2, 3.0))  # first call after reset
    assert_allclose(again.x_hat, history[0].x_hat)
    assert_allclose(again.loe, history[0].loe)


def test_bank_estimator_first_call_and_shape_check():
    A, B, C = _model()
    est = _bank(A, B, C).step(np.ones(5), np.ones(2))
    assert est.held.all() and not est.loe.any() and not est.x_hat.any()
    with pytest.raises(ValueError, match="3 inputs, the bank 2"):
        ObserverBankEstimator(ObserverBank(A, B, C, (1.0, 0.1)),
                              LOEEstimator(3, ma_length=8, fft_length=32))
