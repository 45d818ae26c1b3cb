"""The scenario as one object: :class:`Scenario`, and loading it from a file or a mapping.

The components are the frozen dataclasses of :mod:`flightsim.scenario.schema` and of the kinds'
modules; :mod:`flightsim.scenario.loader` validates a document into them and
:mod:`flightsim.scenario.resolve` turns a Scenario back into the document.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flightsim.ids import RunId
from flightsim.plants.atmosphere import Atmosphere
from flightsim.resources import scenario_file
from flightsim.scenario.fields import KeyPath, read_yaml
from flightsim.scenario.loader import parse_fields
from flightsim.scenario.names import PlantKind
from flightsim.scenario.resolve import scenario_to_dict
from flightsim.scenario.schema import (
    AircraftSpec,
    ControllerSpec,
    FaultSpec,
    HeadingLoopSpec,
    LinearPlantSpec,
    ModelSpec,
    OutputSpec,
    SetpointSchedule,
)
from flightsim.scenario.sensors.white import WhiteNoiseSpec
from flightsim.sim.disturbances import Disturbance
from flightsim.sim.engine import Engine
from flightsim.sim.limits import ActuatorLimits
from flightsim.sim.plan import DivergenceLimits


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: every plant × controller combination is one run.

    Attributes
    ----------
    name
        Scenario name; the output folder is ``<out>/<name>/``.
    description
        Free text.
    duration_s
        Simulated time per run, seconds.
    seed
        Seed of every random draw (sensor noise); each run draws from its own generator seeded
        with it, so all runs see the same noise sequence. Unused when ``seeds`` is given.
    seeds
        Distinct seeds to fly every plant × controller once with (runs
        ``<plant>-<controller>-s<seed>``); empty: one run each, with ``seed``.
    plant_dt_s
        Plant integration step, seconds.
    plants
        Plants to fly.
    aircraft
        The aircraft (exactly one of ``aircraft`` and ``model`` is set).
    model
        Thesis library model(s), linear plant only.
    controllers
        Controllers to fly.
    setpoints
        Setpoint schedules; CVs without one hold 0 (trim).
    heading_loop
        The heading loop that generates the ``phi_rad`` setpoint, or None.
    guidance
        The guidance law's spec (``flightsim.scenario.guidance``) that generates the setpoints
        of the CVs it commands, or None.
    faults
        Fault specs (``flightsim.scenario.faults``), in time order.
    disturbances
        Process disturbances on inputs or state rates (``flightsim.scenario.disturbances``).
    noise
        The sensor model's spec (``flightsim.scenario.sensors``), read from the ``noise``
        block (white noise) or the ``sensors`` block (the sensor suite, docs/sensors.md); the
        name stays ``noise`` for both.
    atmosphere
        The air (steady wind, turbulence, gusts; :mod:`flightsim.scenario.atmosphere`), or None
        for still air.
    limits
        Actuator limits of every plant input, in input order (defaults from
        :mod:`flightsim.sim.limits`, overridden per surface).
    divergence
        Divergence thresholds.
    linear_plant
        Options of the linear plant.
    outputs
        Output options.
    engine
        Which implementation steps the loops (:mod:`flightsim.sim.engine`): the compiled
        kernels (default) or the numpy reference; the flights are the same to 1e-9.
    source
        The file it was loaded from (not part of the scenario's value).
    """

    name: str
    duration_s: float
    plants: tuple[PlantKind, ...]
    controllers: tuple[ControllerSpec, ...]
    description: str = ""
    seed: int = 0
    seeds: tuple[int, ...] = ()
    plant_dt_s: float = 0.01
    aircraft: AircraftSpec | None = None
    model: ModelSpec | None = None
    setpoints: tuple[SetpointSchedule, ...] = ()
    heading_loop: HeadingLoopSpec | None = None
    guidance: Any = None
    faults: tuple[FaultSpec, ...] = ()
    disturbances: tuple[Disturbance, ...] = ()
    noise: Any = field(default_factory=WhiteNoiseSpec)
    atmosphere: Atmosphere | None = None
    limits: ActuatorLimits = field(default_factory=lambda: ActuatorLimits.symmetric((), [], [], []))
    divergence: DivergenceLimits = field(default_factory=DivergenceLimits)
    linear_plant: LinearPlantSpec = field(default_factory=LinearPlantSpec)
    outputs: OutputSpec = field(default_factory=OutputSpec)
    engine: Engine = Engine.COMPILED
    source: Path | None = field(default=None, compare=False)

    @classmethod
    def build(cls, **keys: Any) -> Scenario:
        """Build and validate a scenario from its YAML keys given as keyword arguments.

        Components are dicts and lists as in a file, e.g.
        ``Scenario.build(name="step", duration_s=30, plants=["linear"], aircraft={},
        controllers=[{...}])``; errors are the file's one-line key-path messages, naming
        ``Scenario.build`` in place of a file.
        """
        return load_scenario(keys, label="Scenario.build")

    def to_dict(self) -> dict[str, Any]:
        """Return the scenario as its YAML keys, every default filled in."""
        return scenario_to_dict(self)

    def replace(self, **keys: Any) -> Scenario:
        """Return a validated copy with top-level keys replaced (``duration_s=60``, ...).

        A key given as None is dropped (its default applies: ``guidance=None`` flies without
        guidance). ``noise`` and ``sensors`` hold one component: giving either replaces it.
        """
        doc = self.to_dict()
        for key, other in (("noise", "sensors"), ("sensors", "noise")):
            if key in keys:  # one component under either key: giving one replaces the other
                doc.pop(other, None)
        for given, other in (("seeds", "seed"), ("seed", "seeds")):  # the key given wins
            if given in keys and other not in keys:
                doc.pop(other, None)
        doc.update(keys)
        return load_scenario({k: v for k, v in doc.items() if v is not None},
                             label=f"{self.name}.replace")

    def setpoint(self, cv: str) -> SetpointSchedule:
        """Return the schedule of ``cv`` (an empty one, i.e. 0, if the scenario gives none)."""
        for schedule in self.setpoints:
            if schedule.cv == cv:
                return schedule
        return SetpointSchedule(cv, ())

    def limits_for(self, controller: ControllerSpec) -> ActuatorLimits:
        """Return the limits of every plant input for ``controller``'s runs (its overrides)."""
        return self.limits if controller.limits is None else self.limits.updated(
            controller.limits)

    @property
    def run_ids(self) -> tuple[RunId, ...]:
        """All runs, plant by plant, then controller by controller, then seed by seed."""
        seeds: tuple[int | None, ...] = self.seeds or (None,)
        return tuple(RunId(p.value, c.name, seed=seed) for p in self.plants
                     for c in self.controllers for seed in seeds)

    @property
    def run_names(self) -> tuple[str, ...]:
        """Names of all runs, ``<plant>-<controller>`` (``-s<seed>`` with seeds), in order."""
        return tuple(run.name for run in self.run_ids)


def load_scenario(path: str | Path | Mapping[str, Any], *, label: str = "<dict>") -> Scenario:
    """Load and validate a scenario file, or a scenario given as a mapping.

    Parameters
    ----------
    path
        The YAML file (or a shipped scenario's name, ``"helix_faults"``), or the document
        itself (a mapping of the file's keys).
    label
        What error messages call a mapping (in place of a file name).

    Returns
    -------
    Scenario
        The validated scenario, every default filled in.

    Raises
    ------
    ScenarioError
        With one line naming the file, the key path and what was expected.
    """
    if isinstance(path, Mapping):
        return parse_scenario(_plain(path), KeyPath(label))
    path = scenario_file(path)
    return parse_scenario(read_yaml(path), KeyPath(str(path)), source=path)


def _plain(value: Any) -> Any:
    """Return a document built in Python as the YAML reader would give it (lists, dicts).

    Tuples become lists and numpy scalars Python numbers, so a scenario written in code is
    checked exactly as the same scenario in a file.
    """
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    item = getattr(value, "item", None)  # a numpy scalar
    if callable(item) and not isinstance(value, str | bytes):
        try:
            return item()
        except (TypeError, ValueError):
            return value
    return value


def parse_scenario(doc: Any, at: KeyPath, source: Path | None = None) -> Scenario:
    """Validate an already-parsed YAML document (see :func:`load_scenario`)."""
    return Scenario(**parse_fields(doc, at), source=source)
