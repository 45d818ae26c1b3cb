"""The identity of a run: which plant, which controller, which variant of the scenario."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class RunId:
    """One run of a scenario: a plant kind × a controller (× a variant, for campaigns).

    Attributes
    ----------
    plant
        Plant kind (``jsbsim``, ``linear``).
    controller
        Controller name from the scenario.
    variant
        Variant label (a campaign case); empty for a plain scenario run.
    """

    plant: str
    controller: str
    variant: str = ""

    @property
    def name(self) -> str:
        """The run's name, ``<plant>-<controller>`` (``-<variant>`` appended when set).

        It names the run's files (``<name>.csv``) and its entry in summary.json.
        """
        base = f"{self.plant}-{self.controller}"
        return f"{base}-{self.variant}" if self.variant else base

    def __str__(self) -> str:
        return self.name
