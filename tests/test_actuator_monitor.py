"""The actuator monitor (controllers.fdd.actuator_monitor) and its place in the fault decider.

The threshold is checked by simulation against Lorden's bound (the run length to a false alarm
on white noise); every deciding branch — declaration, stuck against hard-over, the anchor frozen
after a declaration, the watch mask, the decider taking the monitor's type and reading its own
frozen windows as losses — has a case that fails when the branch is broken.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.fdd.actuator_monitor import HARD_OVER, STUCK, ActuatorMonitor
from controllers.fdd.decision import DECISION_CODES, DecisionSettings, FaultDecider

DT = 0.01
RATE = 1.0  # actuator rate limit of the hard-over cases, per second


def _monitor(m: int = 1, shift: float = 0.02, noise: float = 0.002,
             rate_per_h: float = 0.01) -> ActuatorMonitor:
    return ActuatorMonitor(np.full(m, shift), np.full(m, noise), DT, rate_per_h)


def _fly(mon: ActuatorMonitor, command: np.ndarray, position: np.ndarray, noise: float,
         seed: int = 3) -> list[np.ndarray]:
    """Feed p_meas[k] = position[k] + noise against command[k − 1]; return the codes."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(1, command.shape[0]):
        p = position[k] + noise * rng.standard_normal(command.shape[1])
        out.append(mon.update(k * DT, p, command[k - 1]))
    return out


def test_false_alarm_run_length_on_white_noise_meets_lorden() -> None:
    # a one-σ shift and a short target (ARL0 = 100 samples) keep the simulation short: 3000
    # independent actuators whose surfaces follow their commands, each run until its first alarm
    sigma, m = 0.01, 3000
    rate = 3600.0 / (100.0 * DT)
    mon = ActuatorMonitor(np.full(m, sigma), np.full(m, sigma), DT, rate)
    assert mon.threshold == pytest.approx(math.log(2.0 * 100.0))
    rng = np.random.default_rng(5)
    first = np.full(m, np.nan)
    for k in range(1, 200_000):
        mon.update(k * DT, sigma * rng.standard_normal(m), np.zeros(m))
        first = np.where(np.isnan(first) & (mon.code != 0), k, first)
        if not np.isnan(first).any():
            break
    assert not np.isnan(first).any()
    # two one-sided CUSUMs, each with e^h = 2 ARL0 (Lorden): together at least ARL0
    assert first.mean() >= 100.0
    assert first.mean() < 20.0 * 100.0  # and the test does alarm (a threshold, not a wall)


def test_a_surface_that_follows_its_command_is_never_declared() -> None:
    # what a loss of effectiveness looks like here: the surface moves as commanded
    n = 20_000
    t = np.arange(n) * DT
    command = (0.1 * np.sin(0.7 * t) + 0.05 * np.sin(3.1 * t))[:, None]
    position = np.vstack([command[:1], command[:-1]])  # reached within one step
    codes = _fly(_monitor(), command, position, noise=0.002)
    assert not any(c.any() for c in codes)


def _jam(position: np.ndarray, k0: int, value: float | None) -> np.ndarray:
    """Return the positions with the surface stuck from k0 (value None) or running to value."""
    out = position.copy()
    if value is None:
        out[k0:] = out[k0]
        return out
    for k in range(k0, out.shape[0]):
        step = np.clip(value - out[k - 1], -RATE * DT, RATE * DT)
        out[k] = out[k - 1] + step
    return out


def test_a_stuck_surface_is_declared_stuck_once_its_command_moves_away() -> None:
    n, k0 = 3000, 1000
    command = (0.05 * np.sin(np.arange(n) * DT * 1.3))[:, None]
    position = np.vstack([command[:1], command[:-1]])
    codes = _fly(_monitor(), command, _jam(position, k0, None), noise=0.002)
    declared = next(k for k, c in enumerate(codes, start=1) if c[0])
    assert declared > k0
    # once |command − jammed position| has passed the shift (0.02), within a few samples
    away = np.abs(command[k0:, 0] - position[k0, 0]) > 0.02
    assert declared <= k0 + int(np.argmax(away)) + 5
    assert codes[-1][0] == STUCK


def test_a_hard_over_is_declared_hard_over() -> None:
    n, k0 = 2000, 1000
    command = np.full((n, 1), 0.01)
    position = np.vstack([command[:1], command[:-1]])
    codes = _fly(_monitor(), command, _jam(position, k0, 0.3), noise=0.002)
    assert codes[k0 - 2][0] == 0  # healthy before the onset
    assert codes[-1][0] == HARD_OVER


def test_a_small_hard_over_is_still_told_from_a_stuck_surface() -> None:
    # runs 0.02 rad (the shift) away: beyond max(δ/2, 5σ) = 0.01
    n, k0 = 2000, 1000
    command = np.zeros((n, 1))
    codes = _fly(_monitor(), command, _jam(command.copy(), k0, 0.02), noise=0.002)
    assert codes[-1][0] == HARD_OVER


def test_the_anchor_is_kept_after_a_declaration() -> None:
    # a hard-over whose command soon follows it to its position: S drains back to 0, but the
    # surface is still the one that ran away (a broken anchor restart makes it "stuck" there)
    n, k0, k1 = 3000, 1000, 1030
    command = np.zeros((n, 1))
    position = _jam(command.copy(), k0, 0.2)
    command[k1:] = 0.2
    mon = _monitor()
    codes = _fly(mon, command, position, noise=0.002)
    assert mon.statistic[0] == 0.0  # drained: the restart branch is reached
    assert codes[k1 - 2][0] == HARD_OVER and codes[-1][0] == HARD_OVER


def test_unwatched_actuators_are_never_declared_and_bad_settings_refused() -> None:
    mon = _monitor(m=2)
    for k in range(1, 50):
        mon.update(k * DT, np.array([0.5, 0.5]), np.zeros(2), watched=np.array([True, False]))
    assert list(mon.code) == [STUCK, 0]
    with pytest.raises(ValueError):
        ActuatorMonitor(np.array([0.0]), np.array([0.001]), DT, 0.01)
    with pytest.raises(ValueError):
        ActuatorMonitor(np.array([0.02]), np.array([-1.0]), DT, 0.01)
    with pytest.raises(ValueError):
        ActuatorMonitor(np.array([0.02]), np.array([0.001]), 0.0, 0.01)


def _decider(monitor: bool) -> FaultDecider:
    return FaultDecider(1, DT, DecisionSettings(
        position_tolerance=(0.02,), position_monitor=monitor, position_noise=(0.002,)))


def _window(gain: float) -> dict[str, np.ndarray]:
    return dict(gain=np.array([gain]), residual=np.zeros(1), held=np.zeros(1, bool),
                mean_effective=np.array([0.1]), rms_effective=np.array([0.1]))


@pytest.mark.parametrize("monitor", [False, True])
def test_with_the_monitor_a_frozen_window_reading_is_a_loss(monitor: bool) -> None:
    # ĝ = −0.5 (a surface delivering the opposite of its command) reads frozen to the window
    # fit; with the monitor watching a surface that follows its command it is a loss
    d = _decider(monitor)
    for k in range(200):
        d.update(k * DT, **_window(-0.5), position=np.zeros(1), command=np.zeros(1))
    frozen = (DECISION_CODES["stuck"], DECISION_CODES["hard_over"])
    assert (d.code[0] == DECISION_CODES["loe"]) if monitor else (d.code[0] in frozen)


def test_the_monitor_types_a_jam_the_window_fit_declared_first() -> None:
    d = _decider(True)
    for k in range(20):  # the bank reads a loss first
        d.update(k * DT, **_window(0.3), position=np.zeros(1), command=np.zeros(1))
    first = d.declared_at_s[0]
    assert d.code[0] == DECISION_CODES["loe"] and first == pytest.approx(0.0)
    for k in range(20, 60):  # then the command moves away from a surface that stays put
        d.update(k * DT, **_window(0.3), position=np.zeros(1), command=np.array([0.05]))
    assert d.code[0] == DECISION_CODES["stuck"]
    assert d.declared_at_s[0] == first  # the first declaration's time is kept
