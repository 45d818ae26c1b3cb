"""Fault decisions (controllers.fdd.decision) and the LOE window fit's confidence (loe.py).

The CUSUM threshold is checked against an independent computation: the run length to a false
alarm simulated on white Gaussian noise against Siegmund's approximation and Lorden's bound
e^h; each deciding branch (confidence gating, declaration, type isolation, exclusivity) has a
case that fails when the branch is broken.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.fdd.decision import (
    DECISION_CODES,
    DecisionSettings,
    FaultDecider,
    cusum_threshold,
    siegmund_arl,
)
from controllers.fdd.loe import LOEEstimator
from controllers.fdd.metrics import decision_metrics

DT = 0.05


def _decider(m: int, **settings: object) -> FaultDecider:
    base = dict(position_tolerance=(0.01,) * m)
    base.update(settings)
    return FaultDecider(m, DT, DecisionSettings(**base))  # type: ignore[arg-type]


def _run_lengths(decider: FaultDecider, mean_loss: float, sigma: float, n: int,
                 rng: np.random.Generator) -> np.ndarray:
    """Feed ℓ ~ N(mean_loss, σ²) (gain 1 − ℓ, residual below the floor) until all declared."""
    m = decider.m
    k = 0
    for k in range(n):
        gain = 1.0 - (mean_loss + sigma * rng.standard_normal(m))
        decider.update(k * DT, gain=gain, residual=np.zeros(m), held=np.zeros(m, bool),
                       mean_effective=np.full(m, 0.5), rms_effective=np.full(m, 0.5))
        if np.all(decider.code):
            break
    assert np.all(decider.code), f"not all declared within {n} samples"
    return np.round(decider.declared_at_s / DT) + 1.0  # samples up to and including the alarm


def test_threshold_is_the_log_of_the_target_run_length() -> None:
    d = _decider(1, false_alarms_per_h=0.01, every=8)
    arl0 = 3600.0 / (0.01 * 8 * DT)
    assert d.arl0_samples == pytest.approx(arl0)
    # three CUSUMs per actuator (loss, motion loss, excess), each with a third of the rate
    assert d.threshold == pytest.approx(math.log(3.0 * arl0))
    with pytest.raises(ValueError):
        cusum_threshold(1.0)


def test_false_alarm_run_length_on_white_noise_matches_siegmund_and_lorden() -> None:
    # δ = σ (a one-σ shift) and a target of 200 samples keep the simulation short: 2500
    # independent deciders at once, one per "actuator". Two of the three CUSUMs run on these
    # samples (no motion fit): the loss 1 − ĝ with shift δ and the excess ĝ − 1 with 2δ; the
    # first of them to alarm ends the run, so the false-alarm rates add up.
    sigma = delta = 0.2
    rate = 3600.0 / (200.0 * DT)  # false alarms per hour giving ARL0 = 200 samples
    d = _decider(2500, false_alarms_per_h=rate, min_loss=delta, sigma_floor=sigma)
    h = d.threshold
    runs = _run_lengths(d, 0.0, sigma, 40000, np.random.default_rng(11))
    simulated = runs.mean()  # 1649 (standard error 33)
    predicted = 1.0 / (1.0 / siegmund_arl(h, delta, sigma, 0.0)
                       + 1.0 / siegmund_arl(h, 2.0 * delta, sigma, 0.0))  # 1709
    assert simulated >= 200.0  # the target ARL0: at most the target false-alarm rate
    assert simulated >= 1.0 / (2.0 / math.exp(h))  # Lorden's bound for each of the two
    assert simulated == pytest.approx(predicted, rel=0.08)


def test_detection_delay_matches_siegmund() -> None:
    sigma = delta = 0.2
    d = _decider(4000, false_alarms_per_h=3600.0 / (200.0 * DT), min_loss=delta,
                 sigma_floor=sigma)
    runs = _run_lengths(d, delta, sigma, 2000, np.random.default_rng(5))
    assert runs.mean() == pytest.approx(siegmund_arl(d.threshold, delta, sigma, delta), rel=0.1)


def _feed(d: FaultDecider, n: int, **window: np.ndarray) -> None:
    m = d.m
    fit = dict(gain=np.ones(m), residual=np.zeros(m), held=np.zeros(m, bool),
               mean_effective=np.full(m, 0.3), rms_effective=np.full(m, 0.3))
    fit.update(window)
    for _ in range(n):
        d.update(d._k * DT, **fit)  # type: ignore[arg-type]


def test_a_confident_loss_is_declared_an_unconfident_one_never() -> None:
    d = _decider(3)
    _feed(d, 20, gain=np.array([0.5, 0.5, 0.5]), residual=np.array([0.01, 0.5, 0.01]),
          held=np.array([False, False, True]))
    assert d.code.tolist() == [DECISION_CODES["loe"], 0, 0]  # unexplained / held: unknown
    assert d.declared_at_s[0] == pytest.approx(0.0)


def test_a_healthy_gain_within_the_noise_is_never_declared() -> None:
    d = _decider(2, sigma_floor=0.05)
    rng = np.random.default_rng(0)
    for k in range(5000):
        d.update(k * DT, gain=1.0 + 0.05 * rng.standard_normal(2), residual=np.zeros(2),
                 held=np.zeros(2, bool), mean_effective=np.zeros(2), rms_effective=np.zeros(2))
    assert not np.any(d.code)


def test_start_time_and_interval_hold_the_statistic() -> None:
    d = _decider(1, start_s=1.0, every=4)
    _feed(d, int(0.95 / DT), gain=np.array([0.0]))
    assert d.code[0] == 0
    _feed(d, 8, gain=np.array([0.0]))
    assert d.code[0] != 0


@pytest.mark.parametrize(("gain", "mean_now", "rms", "expected"), [
    (0.5, 0.2, 0.2, "loe"),
    (-0.3, 0.3, 0.3, "stuck"),  # frozen where it was when the statistic left 0
    (-0.3, 0.35, 0.35, "hard_over"),  # frozen 0.05 away from it (tolerance 0.01)
    (0.005, 0.0, 0.004, "floating"),  # no effective deflection at all
], ids=["loe", "stuck", "hard-over", "floating"])
def test_the_declared_type(gain: float, mean_now: float, rms: float, expected: str) -> None:
    d = _decider(1)
    _feed(d, 5, mean_effective=np.array([0.3]))  # healthy: anchor at 0.3
    _feed(d, 5, gain=np.array([gain]), mean_effective=np.array([mean_now]),
          rms_effective=np.array([rms]))
    assert d.code[0] == DECISION_CODES[expected]


def test_the_declared_type_follows_the_latest_usable_window() -> None:
    d = _decider(1)
    _feed(d, 3, mean_effective=np.array([0.3]))
    # the first window after the onset: noisy (σ = ρ = 0.1), the gain not clearly negative
    _feed(d, 1, gain=np.array([-0.15]), residual=np.array([0.1]))
    assert d.code[0] == DECISION_CODES["loe"]
    _feed(d, 1, gain=np.array([-0.15]), residual=np.array([0.01]))
    assert d.code[0] == DECISION_CODES["stuck"]
    _feed(d, 2, gain=np.array([0.5]), residual=np.array([0.5]))  # unusable: no change
    assert d.code[0] == DECISION_CODES["stuck"]
    _feed(d, 1, gain=np.array([0.5]))
    assert d.code[0] == DECISION_CODES["loe"]
    assert d.declared_at_s[0] == pytest.approx(3 * DT)  # the declaration time stays


def test_a_surface_holding_still_while_its_command_moves_is_stuck() -> None:
    # the full-window fit fails (ρ large: Û_f is no scaled copy of U), the motion fit says the
    # surface does not move (ac_gain 0 with a small noise)
    d = _decider(2)
    _feed(d, 3, mean_effective=np.array([0.3, 0.3]))
    _feed(d, 4, gain=np.array([0.9, 0.9]), residual=np.array([0.6, 0.6]),
          ac_gain=np.array([0.0, 0.0]), ac_residual=np.array([0.02, 0.5]))
    assert d.code.tolist() == [DECISION_CODES["stuck"], 0]  # no motion fit: no evidence


def test_a_surface_delivering_more_than_its_command_is_frozen() -> None:
    # a jammed surface whose command moves towards zero: the fit says it delivers 4 times it
    d = _decider(1)
    _feed(d, 3, mean_effective=np.array([-0.026]))
    _feed(d, 3, gain=np.array([4.0]), mean_effective=np.array([-0.026]))
    assert d.code[0] == DECISION_CODES["stuck"]
    d = _decider(1)
    _feed(d, 50, gain=np.array([1.15]), residual=np.array([0.1]))  # a model mismatch
    assert d.code[0] == 0


def test_the_motion_test_needs_a_recently_known_surface() -> None:
    d = _decider(1, memory_s=1.0)
    _feed(d, 3, mean_effective=np.array([0.3]))  # known and healthy up to 0.1 s
    _feed(d, int(1.5 / DT), residual=np.array([0.6]))  # unknown for 1.5 s
    _feed(d, 4, residual=np.array([0.6]), ac_gain=np.array([0.0]),
          ac_residual=np.array([0.02]))
    assert d.code[0] == 0
    d = _decider(1, memory_s=5.0)
    _feed(d, 3, mean_effective=np.array([0.3]))
    _feed(d, int(1.5 / DT), residual=np.array([0.6]))
    _feed(d, 4, residual=np.array([0.6]), ac_gain=np.array([0.0]),
          ac_residual=np.array([0.02]))
    assert d.code[0] == DECISION_CODES["stuck"]


@pytest.mark.parametrize("exclusive", [True, False])
def test_exclusive_banks_declare_one_actuator(exclusive: bool) -> None:
    d = _decider(2, exclusive=exclusive)
    _feed(d, 3, gain=np.array([0.4, 1.0]))
    _feed(d, 5, gain=np.array([0.4, 0.4]))
    assert d.code[0] == DECISION_CODES["loe"]
    assert bool(d.code[1] != 0) is (not exclusive)


# --- the LOE estimator's window fit and confidence --------------------------------------------

def _loe(u: np.ndarray, uf: np.ndarray, **kw: object) -> LOEEstimator:
    est = LOEEstimator(u.shape[1], ma_length=1, fft_length=32, min_amplitude=1e-3,
                       bins="any", fit_window=True, **kw)  # type: ignore[arg-type]
    for a, b in zip(u, uf, strict=True):
        out = est.update(a, b)
    assert out.confidence is not None  # the estimate states its confidence
    np.testing.assert_array_equal(out.confidence, est.confidence)
    return est


def test_window_fit_confidence_and_reasons() -> None:
    k = np.arange(200)
    wave = 0.05 * np.sin(2 * np.pi * k / 16)
    other = 0.05 * np.sin(2 * np.pi * k / 5 + 1.0)
    small = 2e-3 + 1e-4 * np.sin(2 * np.pi * k / 16)  # moves, fits a gain, but barely
    u = np.column_stack([0.1 + wave, 0.1 + wave, 0.1 + wave, 1e-5 * wave, small])
    uf = np.column_stack([0.5 * u[:, 0], 0.5 * u[:, 1] + 2.0 * other, -0.5 * u[:, 2],
                          0.5 * u[:, 3], 0.5 * u[:, 4]])
    est = _loe(u, uf)
    assert est.gain[0] == pytest.approx(0.5, abs=1e-9)
    assert est.residual[0] == pytest.approx(0.0, abs=1e-9)
    rms = np.sqrt(np.mean(u[-32:, 0] ** 2))
    assert est.noise[0] == pytest.approx(1e-3 / rms, rel=1e-6)  # the excitation floor
    assert est.confidence[0] == pytest.approx(1.0 - 1e-3 / rms / 0.2, rel=1e-6)
    assert est.residual[4] == pytest.approx(0.0, abs=1e-9) and est.noise[4] > 0.2
    # known, unexplained, out of range, no excitation, too little excitation for the noise
    assert est.reason.tolist() == [0, 2, 3, 1, 2]
    assert est.confidence[1:].tolist() == [0.0] * 4
    assert np.all(np.isfinite(est.loe))  # an unknown estimate is still a number (held), no NaN
    plain = LOEEstimator(5, ma_length=1, fft_length=32, min_amplitude=1e-3, bins="any")
    for a, b in zip(u, uf, strict=True):
        plain.update(a, b)
    np.testing.assert_array_equal(plain.loe, est.loe)  # the fit never changes f̂
    assert plain.reason.tolist() == [1] * 5 and not np.any(plain.confidence)  # not evaluated


def test_disagreement_of_the_fft_ratio_and_the_fit_is_unknown() -> None:
    k = np.arange(200)
    u = (0.1 + 0.05 * np.sin(2 * np.pi * k / 16))[:, None]
    est = _loe(u, 0.5 * u)
    assert est.reason[0] == 0
    est._loe[:] = 0.0  # an FFT ratio that says "healthy" while the fit says half
    est._fit(est._buf[est._pos: est._pos + est._raw_length])
    assert est.reason[0] == 4 and est.confidence[0] == 0.0


# --- decision metrics ------------------------------------------------------------------------

def test_decision_metrics() -> None:
    t = np.arange(0.0, 10.0, 0.5)
    declared = np.where(t >= 6.0, DECISION_CODES["stuck"], 0)
    m = decision_metrics(t, declared, 5.0, "stuck", codes=DECISION_CODES)
    assert m["isolated"] and m["detection_delay_s"] == pytest.approx(1.0)
    assert m["false_alarms"] == 0 and m["missed"] == 0
    wrong = decision_metrics(t, declared, 5.0, "hard_over", codes=DECISION_CODES)
    assert not wrong["isolated"] and wrong["type"] == "stuck"
    early = decision_metrics(t, declared, 7.0, "stuck", codes=DECISION_CODES)
    assert early["false_alarms"] == 1 and early["missed"] == 1
    healthy = decision_metrics(t, np.zeros_like(t), None, None, codes=DECISION_CODES)
    assert healthy["false_alarms"] == 0 and healthy["missed"] == 0
    assert healthy["declared_at_s"] is None


def test_calibration_measures_the_healthy_noise_and_flags_a_noisy_input() -> None:
    """A healthy input whose gain wanders with a bias (a gust-driven fit) never declares: the
    calibration measures RMS(1 − ĝ) ≥ δ/2 and leaves it unwatched; a quiet one is still watched.

    Without the calibration the biased input (ℓ ≈ 0.3 ± 0.05, fit residual 0.03) is declared.
    """
    rng = np.random.default_rng(3)

    def healthy_then_fault(d: FaultDecider) -> None:
        for k in range(2000):
            t = k * DT
            loss = np.array([0.3 + 0.05 * rng.standard_normal(), 0.01 * rng.standard_normal()])
            if t >= 15.0:
                loss[1] += 0.5  # a real loss on the quiet input
            d.update(t, gain=1.0 - loss, residual=np.full(2, 0.03), held=np.zeros(2, bool),
                     mean_effective=np.full(2, 0.3), rms_effective=np.full(2, 0.3))

    plain = _decider(2, start_s=1.0)
    healthy_then_fault(plain)
    assert plain.code[0] != 0 and plain.declared_at_s[0] < 15.0  # the false alarm

    d = _decider(2, start_s=1.0, calibrate_s=5.0)
    healthy_then_fault(d)
    assert d.unreliable.tolist() == [True, False]
    assert d.code[0] == 0 and math.isnan(d.declared_at_s[0])
    assert d.code[1] == DECISION_CODES["loe"] and 15.0 <= d.declared_at_s[1] < 15.5
    assert 0.01 <= d.measured_noise[1] < 0.03  # the floor (0.02) or the measured 0.01


def test_calibration_declares_nothing_and_an_unmeasured_input_is_unreliable() -> None:
    d = _decider(1, start_s=0.0, calibrate_s=5.0)
    for k in range(int(4.9 / DT)):  # a loss during the calibration: no declaration yet
        d.update(k * DT, gain=np.array([0.5]), residual=np.zeros(1), held=np.array([True]),
                 mean_effective=np.full(1, 0.3), rms_effective=np.full(1, 0.3))
    assert d.code[0] == 0
    for k in range(int(4.9 / DT), int(8.0 / DT)):
        d.update(k * DT, gain=np.array([0.5]), residual=np.zeros(1), held=np.array([False]),
                 mean_effective=np.full(1, 0.3), rms_effective=np.full(1, 0.3))
    assert d.unreliable[0] and d.code[0] == 0  # held all calibration long: not known, never watched


def test_an_unwatched_input_is_never_declared() -> None:
    """The same loss on two inputs: only the watched one is declared (``watch``)."""
    d = _decider(2, watch=(False, True), exclusive=False)
    _feed(d, 20, gain=np.array([0.5, 0.5]), residual=np.full(2, 0.01))
    assert d.watched.tolist() == [False, True]
    assert d.code.tolist() == [0, DECISION_CODES["loe"]]
    with pytest.raises(ValueError, match="watch"):
        _decider(2, watch=(True,))


def test_the_fault_estimate_is_the_mean_since_the_declaration() -> None:
    """0 before a declaration; then the mean of the f̂ given since (the declaring sample on).

    f̂ alternates −0.3 / −0.7 after a loss: each sample is 0.2 off, their mean −0.5 is not.
    """
    d = _decider(2, exclusive=False)
    healthy = dict(gain=np.ones(2), residual=np.full(2, 0.01), held=np.zeros(2, bool),
                   mean_effective=np.full(2, 0.3), rms_effective=np.full(2, 0.3))
    for k in range(10):
        d.update(k * DT, **healthy, loe=np.array([-0.1, -0.1]))  # type: ignore[arg-type]
    assert d.loe_estimate.tolist() == [0.0, 0.0]
    given = []
    for k in range(10, 60):
        f_hat = -0.3 if k % 2 else -0.7
        lost = dict(healthy, gain=np.array([0.5, 1.0]))
        d.update(k * DT, **lost, loe=np.array([f_hat, -0.1]))  # type: ignore[arg-type]
        if d.code[0]:
            given.append(f_hat)
    assert d.code.tolist() == [DECISION_CODES["loe"], 0]
    assert 40 <= len(given) <= 50
    assert d.loe_estimate[0] == pytest.approx(np.mean(given), abs=1e-12)
    assert abs(d.loe_estimate[0] + 0.5) <= 0.2 / len(given) + 1e-12
    assert d.loe_estimate[1] == 0.0  # never declared: healthy as declared
