"""What a sensor model's ``parse`` is told about the scenario besides its own block."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SensorContext:
    """The parts of the scenario a sensor block is checked against.

    Attributes
    ----------
    signals
        The plant's signal names, in order.
    duration_s
        The flight's duration, seconds (sensor faults must start within it).
    controller_dt_s
        ``(name, dt_s)`` of every controller: the loop reads the plant once per controller
        step, so no sensor can sample faster than the slowest controller.
    inputs
        The plant's input names (the surfaces whose position sensors ``actuators`` may name).
    """

    signals: tuple[str, ...]
    duration_s: float
    controller_dt_s: tuple[tuple[str, float], ...] = ()
    inputs: tuple[str, ...] = ()
