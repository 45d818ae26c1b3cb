"""The loop's dither (``excitation``) in DiagnosedLaw: added after the law, kept out of its memory.

The law must see its own previous command — the applied input minus the dither it carried —
or its rate constraints take the dither back at every step: with the shipped noisy main job's
0.02 rad aileron dither that put the efficient MPC's lateral optimum over the 0.0138 rad rate
step on 91 % of the steps (seed 1, JSBSim), and on 3 % once the dither is kept out.
"""

from __future__ import annotations

import math

import numpy as np

from flightsim.sim.diagnosed import DiagnosedLaw


class _Recorder:
    """A law that returns a fixed command and records the previous input it is given."""

    def __init__(self, command: np.ndarray) -> None:
        self.command = command
        self.seen: list[np.ndarray] = []

    def step(self, x: np.ndarray, z: np.ndarray, u_prev: np.ndarray) -> tuple[np.ndarray, None]:
        self.seen.append(np.array(u_prev))
        return self.command.copy(), None

    def reset(self) -> None:
        self.seen.clear()


def test_the_law_sees_its_own_command_and_the_plant_the_dither() -> None:
    dt, amplitude, omega = 0.01, 0.02, 2.0 * math.pi * 0.625
    law = _Recorder(np.array([0.1, -0.05]))
    diag = DiagnosedLaw(law, estimator=None, u0=np.zeros(2), dt_s=dt,
                        dither=[(0, amplitude, omega)])
    applied = np.zeros(2)
    for k in range(50):
        u, _ = diag.step(np.zeros(3), np.zeros(1), applied)
        dither = amplitude * math.sin(omega * k * dt)
        np.testing.assert_allclose(u, [0.1 + dither, -0.05], atol=1e-15)
        # the law was given the previous applied input minus the dither it carried
        np.testing.assert_allclose(law.seen[-1], [0.1, -0.05] if k else [0.0, 0.0], atol=1e-15)
        applied = u
    diag.reset()
    u, _ = diag.step(np.zeros(3), np.zeros(1), np.zeros(2))
    np.testing.assert_allclose(law.seen[-1], 0.0)  # reset forgets the last dither
    np.testing.assert_allclose(u, [0.1, -0.05], atol=1e-15)  # sin(0) after the reset
