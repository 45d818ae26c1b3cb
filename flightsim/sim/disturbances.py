"""Process disturbances: what a scenario's ``disturbances:`` adds to the plant at every step.

A disturbance acts on a plant *input* (the plant is given u + d: a trim error, an asymmetric
store, a stuck trim tab) or on the *rate of a model state* (linear plants: x' = A x + B u + d eᵢ,
held over each plant step and integrated exactly, ZOH; a rolling moment on ``p_radps``, a
sideslip drift on ``beta_rad``). Its value at time t, in the target's unit (per second for a
state rate), is zero outside [``t_s``, ``end_s``) and inside it::

    d(t) = value · min(1, (t − t_s) / ramp_s) + amplitude · sin(2π f (t − t_s) + phase) + std · n_k

with n_k a standard normal drawn once per plant step from the run's seed (``ramp_s`` 0: a
step). Steps, ramps, sinusoids and noise are the cases of one formula, and several entries on
one target add up.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

#: Salt mixed into the run's seed so the disturbance noise is its own stream (not the sensors').
SEED_SALT = 0xD157


class Target(StrEnum):
    """What a disturbance acts on."""

    INPUT = "input"
    """A plant input: the plant is given u + d (input unit)."""
    STATE = "state"
    """The rate of a linear plant's model state (state unit per second)."""


@dataclass(frozen=True)
class Disturbance:
    """One disturbance term (module notes for the formula).

    Attributes
    ----------
    target, name
        What it acts on: an input name, or a state name whose rate it adds to.
    value
        The constant part after the ramp, in the target's unit (a state's unit per second).
    t_s, end_s
        When it starts and stops, seconds (``end_s`` None: to the end of the flight).
    ramp_s
        Time the constant part takes to reach ``value``, seconds (0: a step).
    amplitude, frequency_hz, phase_rad
        The sinusoid (amplitude in the target's unit).
    std
        Standard deviation of the white noise drawn each plant step, the target's unit.
    """

    target: Target
    name: str
    value: float = 0.0
    t_s: float = 0.0
    end_s: float | None = None
    ramp_s: float = 0.0
    amplitude: float = 0.0
    frequency_hz: float = 0.0
    phase_rad: float = 0.0
    std: float = 0.0

    @property
    def column(self) -> str:
        """The time-history column of its target (``dist_input_<name>``, ``dist_rate_<name>``)."""
        return column(self.target, self.name)

    def active(self, t_s: float) -> bool:
        """Whether it acts at ``t_s``."""
        return t_s >= self.t_s - 1e-9 and (self.end_s is None or t_s < self.end_s - 1e-9)

    def deterministic(self, t_s: float) -> float:
        """Return the value without its noise at ``t_s`` (0 when it does not act)."""
        if not self.active(t_s):
            return 0.0
        since = t_s - self.t_s
        ramp = 1.0 if self.ramp_s <= 0.0 else min(1.0, max(since, 0.0) / self.ramp_s)
        wave = (self.amplitude * math.sin(2.0 * math.pi * self.frequency_hz * since
                                          + self.phase_rad) if self.amplitude else 0.0)
        return self.value * ramp + wave


def column(target: Target, name: str) -> str:
    """Return the column of the disturbance on ``name`` (``dist_input_…`` / ``dist_rate_…``)."""
    return f"dist_{'input' if target is Target.INPUT else 'rate'}_{name}"


class DisturbanceSchedule:
    """The disturbances of one flight, evaluated once per plant step.

    Parameters
    ----------
    disturbances
        The terms.
    input_names
        The plant's inputs, in its input order.
    state_names
        The plant model's states, in its state order (empty: a plant without state-rate
        disturbances, such as JSBSim).
    seed
        The run's seed; the noise is drawn from its own stream (:data:`SEED_SALT`).

    Raises
    ------
    ValueError
        When a term names an input or state the plant does not have.

    Attributes
    ----------
    columns
        One time-history column per distinct target, in first-mention order.
    """

    def __init__(self, disturbances: Sequence[Disturbance], input_names: Sequence[str],
                 state_names: Sequence[str], seed: int) -> None:
        self.terms = tuple(disturbances)
        self.columns: tuple[str, ...] = tuple(dict.fromkeys(d.column for d in self.terms))
        inputs, states = list(input_names), list(state_names)
        for d in self.terms:
            names = inputs if d.target is Target.INPUT else states
            if d.name not in names:
                what = "input" if d.target is Target.INPUT else "state (rate)"
                raise ValueError(f"disturbance on {d.name!r}: this plant has no such {what}; "
                                 f"it has {', '.join(names) or 'none'}")
        self._slot = np.array([self.columns.index(d.column) for d in self.terms], dtype=int)
        self._input_at = np.array([inputs.index(d.name) if d.target is Target.INPUT else -1
                                   for d in self.terms], dtype=int)
        self._state_at = np.array([states.index(d.name) if d.target is Target.STATE else -1
                                   for d in self.terms], dtype=int)
        self._n_inputs, self._n_states = len(inputs), len(states)
        self._std = np.array([d.std for d in self.terms])
        self.has_state_rates = bool(np.any(self._state_at >= 0))
        self._seed = seed
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Restart the noise stream (from ``seed`` when given)."""
        if seed is not None:
            self._seed = seed
        self._rng = np.random.default_rng([SEED_SALT, self._seed])

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (input offsets, state rates, per-column values) for the step from ``t_s``.

        Draws one noise value per term (a term that does not act draws too, so a term's noise
        does not depend on the others' timing).
        """
        noise = self._rng.standard_normal(len(self.terms)) * self._std
        values = np.array([d.deterministic(t_s) + n if d.active(t_s) else 0.0
                           for d, n in zip(self.terms, noise, strict=True)])
        d_input, d_state = np.zeros(self._n_inputs), np.zeros(self._n_states)
        per_column = np.zeros(len(self.columns))
        np.add.at(per_column, self._slot, values)
        is_input = self._input_at >= 0
        np.add.at(d_input, self._input_at[is_input], values[is_input])
        is_state = self._state_at >= 0
        np.add.at(d_state, self._state_at[is_state], values[is_state])
        return d_input, d_state, per_column
