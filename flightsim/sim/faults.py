"""Faults as objects that apply themselves to a plant at their time.

A fault kind is a class with ``t_s``, ``surface`` and ``apply(plant)``; the loop applies every
fault that is due before it reads the plant's signals, then records each surface's true loss of
effectiveness ``loe_true_<surface>`` = effectiveness − 1 as the plant reports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from flightsim.plants.base import Plant


class Fault(Protocol):
    """A fault the loop applies at ``t_s``."""

    @property
    def t_s(self) -> float:
        """Injection time, seconds."""
        ...

    @property
    def surface(self) -> str:
        """The plant input it acts on."""
        ...

    def apply(self, plant: Plant) -> None:
        """Change the plant (called once, at the first plant step at or after ``t_s``)."""
        ...


@dataclass(frozen=True)
class LossOfEffectiveness:
    """A step loss of effectiveness (thesis eq. 7): effectiveness becomes ``1 + loe`` at ``t_s``.

    Attributes
    ----------
    t_s
        Injection time, seconds.
    surface
        Surface (plant input) name.
    loe
        Loss of effectiveness f, −1 ≤ f ≤ 0 (−0.5 halves the surface's effect).
    """

    t_s: float
    surface: str
    loe: float

    def apply(self, plant: Plant) -> None:
        """Set the surface's effectiveness to ``1 + loe``."""
        plant.set_effectiveness(self.surface, 1.0 + self.loe)
