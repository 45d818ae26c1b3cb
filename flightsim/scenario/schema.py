"""The scenario as frozen dataclasses: one per component, every field with its unit.

These are what :func:`flightsim.scenario.load_scenario` returns after validation; nothing here
checks values (the loader does, at the edge). ``docs/scenarios.md`` documents the YAML keys, which
are the field names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

from flightsim.ids import RunId
from flightsim.scenario.controllers._common import LoopSpec
from flightsim.scenario.names import LoopName, PlantKind
from flightsim.scenario.sensors.white import WhiteNoiseSpec
from flightsim.sim.limits import ActuatorLimit
from flightsim.sim.plan import Schedule


@dataclass(frozen=True)
class TrimSpec:
    """Straight-and-level trim condition.

    Attributes
    ----------
    altitude_m
        Altitude above sea level, metres.
    airspeed_mps
        True airspeed, m/s.
    """

    altitude_m: float = 3048.0
    airspeed_mps: float = 152.4


@dataclass(frozen=True)
class AircraftSpec:
    """The aircraft, trimmed and linearised on JSBSim (its lon/lat models feed the controllers).

    Attributes
    ----------
    type
        Aircraft name (a folder of ``aircraft/`` holding ``aircraft.yaml``).
    trim
        Trim condition the runs start from and the controllers are designed at.
    """

    type: str = "f16"
    trim: TrimSpec = field(default_factory=TrimSpec)


@dataclass(frozen=True)
class ModelSpec:
    """Thesis library models flown on the linear plant, converted to SI.

    Attributes
    ----------
    loops
        ``(loop, model name)`` pairs (names are file stems in ``aircraft/thesis/``): one ``loop``
        entry (the plant's signals and inputs are the model's own), or ``longitudinal`` and
        ``lateral`` (an aircraft plant: :data:`~flightsim.plants.base.AIRCRAFT_SIGNALS`, positions
        integrated, the F-16 surfaces).
    """

    loops: tuple[tuple[LoopName, str], ...]

    @property
    def is_aircraft(self) -> bool:
        """Whether the models form an aircraft (a longitudinal and a lateral model)."""
        return any(loop is LoopName.LONGITUDINAL for loop, _ in self.loops)


class FaultSpec(Protocol):
    """What every fault kind's spec has (``flightsim.scenario.faults``)."""

    @property
    def t_s(self) -> float:
        """Injection time, seconds."""
        ...

    @property
    def surface(self) -> str:
        """The plant input it acts on."""
        ...


@dataclass(frozen=True)
class ControllerSpec:
    """One controller; every plant is flown with it (run name ``<plant>-<name>``).

    Attributes
    ----------
    name
        Controller name, used in run names and summary.json.
    type
        Controller type (a name registered in ``flightsim.scenario.controllers``).
    dt_s
        Controller sampling time, seconds (a whole multiple of the plant's ``plant_dt_s``).
    loops
        Loop settings: ``longitudinal`` and ``lateral`` for the aircraft, ``loop`` for a model.
    limits
        Actuator limits that replace the scenario's for this controller's runs (its actuator
        clip and its MPC constraints), complete per surface named; empty for none.
    """

    name: str
    type: str
    dt_s: float
    loops: tuple[LoopSpec, ...]
    limits: tuple[ActuatorLimit, ...] = ()

    @property
    def cvs(self) -> tuple[str, ...]:
        """All CVs of all loops, loop by loop."""
        return tuple(cv for loop in self.loops for cv in loop.cvs)


@dataclass(frozen=True)
class SetpointSchedule:
    """Piecewise-constant (or piecewise-linear) setpoint of one CV, as a deviation from trim.

    Attributes
    ----------
    cv
        CV name (its unit is in the name).
    steps
        ``(t_s, value)`` pairs, time in seconds strictly increasing, value in the CV's unit. The
        value holds from ``t_s`` until the next step; before the first step it is 0.
    linear
        Interpolate linearly between the points instead (held before the first and after the
        last point; YAML ``{linear: [[t_s, value], ...]}``).
    """

    cv: str
    steps: tuple[tuple[float, float], ...]
    linear: bool = False

    @property
    def schedule(self) -> Schedule:
        """The schedule as the loop flies it."""
        return Schedule(self.steps, self.linear)

    @property
    def last_change_s(self) -> float:
        """Time of the last step, seconds (0 when there is none)."""
        return self.steps[-1][0] if self.steps else 0.0


@dataclass(frozen=True)
class HeadingLoopSpec:
    """The cascaded heading-to-roll loop of thesis §5.1.2 (``controllers/heading.py``).

    It generates the ``phi_rad`` setpoint of every controller from the heading error, at each
    controller step: φ_sp = clip(N · (K_p e + K_i ∫e − K_d ψ̇), ±φ_max), e = wrap(ψ_ref − ψ).

    Attributes
    ----------
    psi_setpoints
        The heading reference ψ_ref as a deviation from the trim heading, rad (cv ``psi_rad``).
    k_p
        Proportional gain, rad of φ per rad of heading error.
    k_i
        Integral gain, rad of φ per (rad · s); 0 for the thesis's P law (eq. 114).
    k_d
        Derivative gain on the measured heading rate, rad of φ per rad/s.
    precompensator
        N, the scaling of the PID output into the φ setpoint (thesis: 7.5).
    phi_max_rad
        Largest |φ setpoint|, rad (thesis: 0.3).
    """

    psi_setpoints: SetpointSchedule
    k_p: float
    k_i: float = 0.0
    k_d: float = 0.0
    precompensator: float = 7.5
    phi_max_rad: float = 0.3


@dataclass(frozen=True)
class DivergenceSpec:
    """When a run is stopped as diverged (besides NaN/Inf in any signal).

    Attributes
    ----------
    min_alt_m
        Altitude floor, metres above sea level.
    max_abs_alpha_rad
        Largest |angle of attack|, rad.
    min_airspeed_mps, max_airspeed_mps
        Airspeed envelope, m/s.
    """

    min_alt_m: float = 100.0
    max_abs_alpha_rad: float = 0.7
    min_airspeed_mps: float = 60.0
    max_airspeed_mps: float = 400.0


@dataclass(frozen=True)
class LinearPlantSpec:
    """Options of the linear plant.

    Attributes
    ----------
    loe_applies_to
        ``"deviation"``: a LOE scales the input deviation, B (I + diag f) U (the thesis's
        model); ``"absolute"``: it scales the absolute deflection u₀ + U, so the effective
        deviation is (1 + f) U + f u₀, as JSBSim's effectiveness does.
    """

    loe_applies_to: Literal["deviation", "absolute"] = "deviation"


@dataclass(frozen=True)
class OutputSpec:
    """What the runner writes besides the CSV time histories and summary.json.

    Attributes
    ----------
    plots
        Write a PNG per run (``--no-plots`` overrides).
    settle_s
        Seconds after the last setpoint step excluded from the "settled" tracking statistics.
    """

    plots: bool = True
    settle_s: float = 20.0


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
        with it, so all runs see the same noise sequence.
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
    noise
        The sensor model's spec (``flightsim.scenario.sensors``).
    limits
        Actuator limits of every plant input, in input order (defaults from
        :mod:`flightsim.sim.limits`, overridden per surface).
    divergence
        Divergence thresholds.
    linear_plant
        Options of the linear plant.
    outputs
        Output options.
    source
        The file it was loaded from (not part of the scenario's value).
    """

    name: str
    duration_s: float
    plants: tuple[PlantKind, ...]
    controllers: tuple[ControllerSpec, ...]
    description: str = ""
    seed: int = 0
    plant_dt_s: float = 0.01
    aircraft: AircraftSpec | None = None
    model: ModelSpec | None = None
    setpoints: tuple[SetpointSchedule, ...] = ()
    heading_loop: HeadingLoopSpec | None = None
    guidance: Any = None
    faults: tuple[FaultSpec, ...] = ()
    noise: Any = field(default_factory=WhiteNoiseSpec)
    limits: tuple[ActuatorLimit, ...] = ()
    divergence: DivergenceSpec = field(default_factory=DivergenceSpec)
    linear_plant: LinearPlantSpec = field(default_factory=LinearPlantSpec)
    outputs: OutputSpec = field(default_factory=OutputSpec)
    source: Path | None = field(default=None, compare=False)

    @classmethod
    def build(cls, **keys: Any) -> Scenario:
        """Build and validate a scenario from its YAML keys given as keyword arguments.

        Components are dicts and lists as in a file, e.g.
        ``Scenario.build(name="step", duration_s=30, plants=["linear"], aircraft={},
        controllers=[{...}])``; errors are the file's one-line key-path messages, naming
        ``Scenario.build`` in place of a file.
        """
        from flightsim.scenario.loader import load_scenario

        return load_scenario(keys, label="Scenario.build")

    def to_dict(self) -> dict[str, Any]:
        """Return the scenario as its YAML keys, every default filled in."""
        from flightsim.scenario.resolve import scenario_to_dict

        return scenario_to_dict(self)

    def replace(self, **keys: Any) -> Scenario:
        """Return a validated copy with top-level keys replaced (``duration_s=60``, ...)."""
        from flightsim.scenario.loader import load_scenario

        return load_scenario({**self.to_dict(), **keys}, label=f"{self.name}.replace")

    def setpoint(self, cv: str) -> SetpointSchedule:
        """Return the schedule of ``cv`` (an empty one, i.e. 0, if the scenario gives none)."""
        for schedule in self.setpoints:
            if schedule.cv == cv:
                return schedule
        return SetpointSchedule(cv, ())

    def limits_for(self, controller: ControllerSpec) -> tuple[ActuatorLimit, ...]:
        """Return the limits of every plant input for ``controller``'s runs (its overrides)."""
        overrides = {lim.surface: lim for lim in controller.limits}
        return tuple(overrides.get(lim.surface, lim) for lim in self.limits)

    @property
    def run_ids(self) -> tuple[RunId, ...]:
        """All runs, plant by plant."""
        return tuple(RunId(p.value, c.name) for p in self.plants for c in self.controllers)

    @property
    def run_names(self) -> tuple[str, ...]:
        """Names of all runs, ``<plant>-<controller>``, plant by plant."""
        return tuple(run.name for run in self.run_ids)
