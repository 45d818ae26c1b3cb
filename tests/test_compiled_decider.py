"""The compiled fault decider against the numpy FaultDecider, bit for bit.

A reference and its twin (``compile_decider``) are fed the same random window fits — healthy
scatter, a loss of effectiveness, frozen and floating surfaces, unusable and NaN samples, the
model envelope left and re-entered — under every setting that changes a branch: calibration
(with an actuator made unreliable), ``every``, ``start_s``, ``exclusive``, a watch mask, the
actuator monitor, ``window_s``, no motion fit, no f̂. After every sample the declarations, their
times, the statistics, the anchors, the calibration and the fault's f̂ must be equal.
"""

from __future__ import annotations

import numpy as np
import pytest

from controllers.fdd.compiled_decider import CompiledFaultDecider, compile_decider
from controllers.fdd.decision import DecisionSettings, FaultDecider

DT = 0.05
M = 3

SETTINGS = {
    "plain": {},
    "calibrated": {"calibrate_s": 2.0, "start_s": 0.5},
    "every_3_exclusive": {"every": 3, "exclusive": True},
    "watch_window": {"watch": (True, False, True), "window_s": 0.4, "memory_s": 1.0},
    "monitor": {"position_monitor": True, "position_noise": (0.002, 0.002, 0.002),
                "calibrate_s": 1.0},
}


def _pair(**settings: object) -> tuple[FaultDecider, FaultDecider]:
    base: dict[str, object] = {"position_tolerance": (0.01, 0.02, 0.01), "sigma_floor": 0.02}
    base.update(settings)
    ref = FaultDecider(M, DT, DecisionSettings(**base))  # type: ignore[arg-type]
    twin = FaultDecider(M, DT, DecisionSettings(**base))  # type: ignore[arg-type]
    assert compile_decider(twin) and isinstance(twin, CompiledFaultDecider)
    return ref, twin


def _sample(k: int, rng: np.random.Generator) -> dict[str, object]:
    """A window fit: healthy, then actuator 0 losing half, actuator 1 frozen, with glitches."""
    gain = 1.0 + 0.05 * rng.standard_normal(M)
    if k > 80:
        gain[0] -= 0.5
    if k > 120:
        gain[1] = -0.3 + 0.05 * rng.standard_normal()
    ac_gain = gain + 0.05 * rng.standard_normal(M)
    if k > 150:
        ac_gain[2] = 0.01  # a surface holding still while its command moves
    residual = np.abs(0.05 * rng.standard_normal(M))
    residual[rng.random(M) < 0.1] = 0.5  # unusable
    held = rng.random(M) < 0.05
    if k % 37 == 5:
        gain[rng.integers(M)] = np.nan
    return {"gain": gain, "residual": residual, "held": held,
            "mean_effective": 0.02 * rng.standard_normal(M) + (0.05 if k > 130 else 0.0),
            "rms_effective": np.abs(0.03 + 0.02 * rng.standard_normal(M)),
            "ac_gain": ac_gain, "ac_residual": np.abs(0.05 * rng.standard_normal(M)),
            "loe": np.clip(gain - 1.0, -1.0, 0.0),
            "position": 0.002 * rng.standard_normal(M) + (0.05 if k > 140 else 0.0),
            "command": 0.002 * rng.standard_normal(M),
            "valid": not (60 <= k < 70)}


def _same(a: FaultDecider, b: FaultDecider) -> None:
    for name in ("_code", "_S", "declared_at_s", "_anchor", "_known_at", "_change_at",
                 "measured_noise", "unreliable", "_loe_sum", "_loe_n", "_loe_last", "_cal_sum",
                 "_cal_n"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    np.testing.assert_array_equal(a.loe_estimate, b.loe_estimate)
    assert a.off_model == b.off_model


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_the_compiled_decider_equals_the_reference(name: str) -> None:
    ref, twin = _pair(**SETTINGS[name])
    rng = np.random.default_rng(sorted(SETTINGS).index(name))
    declared = 0
    for _ in range(2):  # the second after a reset
        for k in range(220):
            sample = _sample(k, rng)
            if name == "plain" and k % 2:  # no motion fit, no f̂, no monitor sample
                sample.update(ac_gain=None, ac_residual=None, loe=None)
            a = ref.update(k * DT, **sample)  # type: ignore[arg-type]
            b = twin.update(k * DT, **sample)  # type: ignore[arg-type]
            np.testing.assert_array_equal(a.code, b.code)
            np.testing.assert_array_equal(a.statistic, b.statistic)
            _same(ref, twin)
        declared += int(np.count_nonzero(ref.code))
        ref.reset()
        twin.reset()
        _same(ref, twin)
    assert declared > 0  # the cases reach the declaring branches


def test_calibration_makes_a_noisy_actuator_unreliable_on_both() -> None:
    ref, twin = _pair(calibrate_s=1.0)
    rng = np.random.default_rng(5)
    for k in range(60):
        gain = 1.0 + np.array([0.01, 0.3, 0.01]) * rng.standard_normal(M)
        fit = {"gain": gain, "residual": np.full(M, 0.01), "held": np.zeros(M, bool),
               "mean_effective": np.zeros(M), "rms_effective": np.full(M, 0.1)}
        ref.update(k * DT, **fit)  # type: ignore[arg-type]
        twin.update(k * DT, **fit)  # type: ignore[arg-type]
    assert ref.unreliable.tolist() == [False, True, False]
    _same(ref, twin)


def test_only_the_exact_class_is_compiled() -> None:
    class Custom(FaultDecider):
        pass

    d = Custom(1, DT, DecisionSettings(position_tolerance=(0.01,)))
    assert not compile_decider(d) and type(d) is Custom
