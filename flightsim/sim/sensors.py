"""What the controller sees of the plant's signals: sensor models, seeded.

A sensor model has ``reset()`` (called at the start of each flight: the same seed gives the same
draws) and ``measure(t_s, signals)`` (called at every controller step with the simulated time in
seconds and the true signals, returning the measured ones). The recorded history keeps the true
signals.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Sensors(Protocol):
    """A sensor model of the plant's signal vector."""

    def reset(self) -> None:
        """Start a new flight (re-seed)."""
        ...

    def measure(self, t_s: float, signals: np.ndarray) -> np.ndarray:
        """Return the measured signals for the true ``signals`` at time ``t_s`` (seconds)."""
        ...


class PerfectSensors:
    """The true signals, unchanged."""

    def reset(self) -> None:
        """Nothing to reset."""

    def measure(self, t_s: float, signals: np.ndarray) -> np.ndarray:
        """Return ``signals`` as they are."""
        return signals


class WhiteNoise:
    """White Gaussian noise added to each signal, one draw per signal and controller step.

    Parameters
    ----------
    std
        Standard deviation per signal, in the signal's unit (0 for a noise-free signal).
    seed
        Seed of the generator; :meth:`reset` starts it again.
    stream
        0: ``default_rng(seed)``; k > 0: ``default_rng((seed, k))``, an independent stream of
        the same seed (a second set of sensors whose draws leave the first's unchanged).
    """

    def __init__(self, std: np.ndarray, seed: int, stream: int = 0) -> None:
        self.std = np.asarray(std, dtype=float)
        self.seed = int(seed)
        self.stream = int(stream)
        self.reset()

    def reset(self) -> None:
        """Re-seed the generator (the same noise sequence again)."""
        self._rng = np.random.default_rng(self.seed if self.stream == 0
                                          else (self.seed, self.stream))

    def measure(self, t_s: float, signals: np.ndarray) -> np.ndarray:
        """Return ``signals`` plus one draw of the noise (the same at any ``t_s``)."""
        return signals + self.std * self._rng.standard_normal(len(signals))
