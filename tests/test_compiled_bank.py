"""The compiled observer-bank step against the numpy reference (controllers.fdd.compiled).

The same random signals go to an ObserverBankEstimator and to its CompiledBankEstimator twin,
over the settings the kernel branches on (update order, others, read-out, bins, integer and
fractional lags, input offset, gain correction, the window fit), through a NaN input (the
window holds) and across a reset: every output and every LOE attribute a reader sees must agree
to rounding (1e-12).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from controllers.fdd import ObserverBankEstimator
from controllers.fdd.compiled import CompiledBankEstimator

N, M = 4, 2
RNG_MODEL = np.random.default_rng(7)
A = 0.98 * (np.eye(N) + 0.01 * RNG_MODEL.standard_normal((N, N)))
B = 0.1 * RNG_MODEL.standard_normal((N, M))

SETTINGS: list[dict[str, Any]] = [
    {},
    {"update_every": 1, "bins": "nonzero", "readout": "predicted", "others": "commanded",
     "update_order": "simultaneous"},
    {"lag_samples": 2, "u_lag_samples": [0.5, 2.3], "input_offset": [0.1, -0.2]},
    {"gain_correction": True, "feedback": 1},
]

LOE_ATTRIBUTES = ("gain", "residual", "noise", "ac_gain", "ac_noise", "rms_effective",
                  "mean_effective", "confidence", "reason", "dominant_bin", "amplitude",
                  "filtered")


def design(settings: dict[str, Any], fit: bool) -> ObserverBankEstimator:
    base: dict[str, Any] = {"ma_length": 4, "fft_length": 16, "min_amplitude": 1e-3,
                            "update_every": 3, "bins": "any", "others": "estimated",
                            "readout": "current"}
    est = ObserverBankEstimator.design(A, B, np.eye(N), [0.5, 0.3], **{**base, **settings})
    est.loe.fit_window = fit
    est.loe.max_residual = 0.3
    est.reset()
    return est


def signals(seed: int, steps: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(steps):
        y = 0.1 * rng.standard_normal(N)
        u = np.array([0.05 * np.sin(0.3 * k), 0.02 * np.cos(0.7 * k)])
        u += 1e-3 * rng.standard_normal(M)
        if k == 150:
            u[0] = np.nan  # the bank goes non-finite: the windows must hold alike
        out.append((y, u))
    return out


def assert_same(a: np.ndarray, b: np.ndarray, what: str) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, what
    assert np.array_equal(np.isnan(a), np.isnan(b)), (what, a, b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, equal_nan=True, err_msg=what)


@pytest.mark.parametrize("fit", [False, True])
@pytest.mark.parametrize("settings", SETTINGS, ids=["default", "simultaneous", "lags",
                                                     "gain_correction"])
def test_the_compiled_step_equals_the_reference(settings: dict[str, Any], fit: bool) -> None:
    ref = design(settings, fit)
    compiled = CompiledBankEstimator(design(settings, fit))
    evaluated = 0
    for run in range(2):  # the second run after a reset of both
        for k, (y, u) in enumerate(signals(run, 200)):
            a, b = ref.step(y, u), compiled.step(y, u)
            where = f"run {run} step {k}"
            for name in ("x_hat", "loe", "u_f_hat", "confidence"):
                assert_same(getattr(a, name), getattr(b, name), f"{where} {name}")
            assert np.array_equal(a.held, b.held), where
            for name in LOE_ATTRIBUTES:
                assert_same(getattr(ref.loe, name), getattr(compiled.loe, name),
                            f"{where} loe.{name}")
            evaluated += int(not a.held.all())
        ref.reset()
        compiled.reset()
    assert evaluated > 50  # the windows were evaluated, not only held
