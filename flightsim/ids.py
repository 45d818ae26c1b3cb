"""The identity of a run: which plant, which controller, which variant, which seed."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

#: What a run's own files add to its name: the CSV and main figure (``""``), then the figures
#: of flightsim.plots.scenario.run_tasks (tests/test_hostile_inputs.py checks the two agree).
RUN_FILE_SUFFIXES = ("", "-cvs", "-inputs", "-loe", "-filtered-inputs")


@dataclass(frozen=True, order=True)
class RunId:
    """One run of a scenario: a plant kind × a controller (× a variant, × a seed).

    Attributes
    ----------
    plant
        Plant kind (``jsbsim``, ``linear``).
    controller
        Controller name from the scenario.
    variant
        Variant label (a campaign case); empty for a plain scenario run.
    seed
        The seed of every random draw of the run (sensor noise, and the atmosphere), when the
        scenario flies each run once per seed (its ``seeds`` key); None for a scenario with a
        single ``seed``, whose runs keep the names ``<plant>-<controller>``.
    """

    plant: str
    controller: str
    variant: str = ""
    seed: int | None = None

    @property
    def name(self) -> str:
        """The run's name, ``<plant>-<controller>`` (``-<variant>``, then ``-s<seed>`` when set).

        It names the run's files (``<name>.csv``) and its entry in summary.json.
        """
        name = f"{self.plant}-{self.controller}"
        if self.variant:
            name += f"-{self.variant}"
        return name if self.seed is None else f"{name}-s{self.seed}"

    @property
    def group(self) -> RunId:
        """The run without its seed: what summary.json's ``over_seeds`` gathers the seeds of."""
        return replace(self, seed=None)

    def __str__(self) -> str:
        return self.name


def clashing_runs(runs: Iterable[RunId]) -> tuple[RunId, RunId, str] | None:
    """Return two runs whose files would share a name, and that name's stem; None if none do.

    A run named ``linear-x-loe`` writes ``linear-x-loe.png``, the name of the fault-estimate
    figure of the run ``linear-x``.
    """
    seen: dict[str, RunId] = {}
    for run in runs:
        for suffix in RUN_FILE_SUFFIXES:
            stem = run.name + suffix
            if stem in seen and seen[stem] != run:
                return seen[stem], run, stem
            seen.setdefault(stem, run)
    return None
