"""The scenario as frozen dataclasses: one per component, every field with its unit.

These are what :func:`flightsim.scenario.load_scenario` returns after validation; nothing here
checks values (the loader does, at the edge). ``docs/scenarios.md`` documents the YAML keys, which
are the field names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol

from flightsim.scenario.controllers._common import LoopSpec
from flightsim.scenario.names import LoopName
from flightsim.sim.limits import ActuatorLimits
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
    heading_rad
        True heading the runs start on, rad from north towards east, in [−π, π].
    """

    altitude_m: float = 3048.0
    airspeed_mps: float = 152.4
    heading_rad: float = 0.0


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
        clip and its MPC constraints), complete per surface named; None for none.
    """

    name: str
    type: str
    dt_s: float
    loops: tuple[LoopSpec, ...]
    limits: ActuatorLimits | None = None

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
