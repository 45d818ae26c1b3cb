"""The compiled Kalman filter and actuator monitor against their numpy references.

Each twin is made from its reference class by ``compile_kalman`` / ``compile_monitor`` and fed
the same random signals as a reference: the Kalman filter with a wrapped heading output,
disturbance states, a non-finite measurement (the same ValueError, nothing changed) and a reset;
the monitor through a stuck and a hard-over surface with a watch mask and a reset. Every output
must agree to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

from controllers.estimation.compiled import CompiledKalmanFilter, compile_kalman
from controllers.estimation.kalman import SteadyStateKalmanFilter
from controllers.fdd.actuator_monitor import ActuatorMonitor
from controllers.fdd.compiled import CompiledActuatorMonitor, compile_monitor

RNG = np.random.default_rng(11)
A = 0.95 * np.eye(3) + 0.02 * RNG.standard_normal((3, 3))
B = 0.1 * RNG.standard_normal((3, 2))


def kalman() -> SteadyStateKalmanFilter:
    return SteadyStateKalmanFilter(A, B, np.eye(3), B[:, :1], np.zeros((3, 1)),
                                   Q=0.01 * np.eye(3), Q_d=[[1e-4]], R=0.1 * np.eye(3),
                                   angle_outputs=[False, False, True])


def test_the_compiled_kalman_filter_equals_the_reference() -> None:
    ref, twin = kalman(), kalman()
    assert compile_kalman(twin) and isinstance(twin, CompiledKalmanFilter)
    rng = np.random.default_rng(0)
    for run in range(2):
        for k in range(300):
            y = rng.standard_normal(3)
            y[2] = (0.3 * k + np.pi) % (2.0 * np.pi) - np.pi  # a heading crossing ±π: wraps
            u = 0.1 * rng.standard_normal(2)
            a, b = ref.step(y, u), twin.step(y, u)
            for name in ("x_hat", "d_hat", "innovation"):
                np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-12,
                                           atol=1e-12, err_msg=f"run {run} step {k} {name}")
            assert b.nis == pytest.approx(a.nis, rel=1e-12, abs=1e-12)
        ref.reset()
        twin.reset()


@pytest.mark.parametrize("bad", ["y", "u_prev"])
def test_a_non_finite_input_raises_as_the_reference_and_changes_nothing(bad: str) -> None:
    twin = kalman()
    compile_kalman(twin)
    twin.step(np.ones(3), np.zeros(2))
    before = twin.x_hat
    y, u = np.ones(3), np.zeros(2)
    (y if bad == "y" else u)[0] = np.nan
    with pytest.raises(ValueError, match=f"{bad} has non-finite entries"):
        twin.step(y, u)
    assert np.array_equal(twin.x_hat, before)


def monitors() -> tuple[ActuatorMonitor, ActuatorMonitor]:
    args = (np.array([0.02, 0.03, 0.01]), np.array([0.002, 0.0, 0.001]), 0.01, 1.0)
    ref, twin = ActuatorMonitor(*args), ActuatorMonitor(*args)
    assert compile_monitor(twin) and isinstance(twin, CompiledActuatorMonitor)
    return ref, twin


def test_the_compiled_monitor_equals_the_reference() -> None:
    ref, twin = monitors()
    rng = np.random.default_rng(1)
    watched = np.array([True, True, False])
    declared = 0
    for run in range(2):
        p_jam = None
        u_prev = np.zeros(3)
        for k in range(600):
            u = 0.05 * np.sin(0.02 * k + np.arange(3))
            p = u_prev + 0.002 * rng.standard_normal(3)  # follows the previous command
            if k >= 200:  # surface 0 stuck where it was, surface 1 running away
                p_jam = p.copy() if p_jam is None else p_jam
                p[0] = p_jam[0]
                p[1] = p_jam[1] + 0.001 * (k - 200)
            t = 0.01 * k
            mask = watched if run == 0 else None  # surface 2 unwatched, then watched
            a = ref.update(t, p, u_prev, watched=mask)
            b = twin.update(t, p, u_prev, watched=mask)
            assert np.array_equal(a, b), (run, k, a, b)
            np.testing.assert_allclose(twin.statistic, ref.statistic, rtol=1e-12, atol=1e-12)
            np.testing.assert_array_equal(twin.declared_at_s, ref.declared_at_s)
            u_prev = u
        declared += int(np.count_nonzero(ref.code))
        if run == 0:
            assert ref.code[2] == 0  # not watched: not declared
        ref.reset()
        twin.reset()
    assert declared >= 4  # both jams declared on both runs: the branches ran
