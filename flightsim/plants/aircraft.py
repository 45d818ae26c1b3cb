"""Aircraft as data: ``aircraft/<name>/aircraft.yaml`` loaded into frozen dataclasses.

One file per aircraft holds its surfaces (limits, rates, FCS wiring), the fixed outputs of its
flight control system, its signal set, its flight envelope, the trim unknowns' bounds and its
decoupled loops. The JSBSim ``<flight_control>`` section is generated from it
(:mod:`flightsim.plants.fcs`); only the JSBSim property of each signal stays in code
(:data:`flightsim.plants.properties.SIGNAL_PROPERTIES`). Adding an aircraft is adding a folder.

Every key is required and no other key is allowed; a malformed file raises
:class:`AircraftError` with one line naming the file and the key path (``surfaces[1].min``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml

from flightsim.errors import FlightsimError
from flightsim.resources import aircraft_dir

#: File name of an aircraft's data inside its folder.
AIRCRAFT_FILE = "aircraft.yaml"

#: Units a surface may have: radians, or normalised 0..1 (throttle).
SurfaceUnit = Literal["rad", "norm"]


class AircraftError(FlightsimError):
    """An aircraft data file that is missing or malformed (exit status 2)."""


@dataclass(frozen=True)
class SurfaceData:
    """One control input (surface or throttle) and its FCS channel.

    Attributes
    ----------
    name, description
        Input name (``"elevator"``) and what it is.
    unit
        ``"rad"`` or ``"norm"`` (0..1); ``min``, ``max`` and ``full_deflection`` are in it.
    min, max
        Absolute position limits.
    rate_max_per_s
        Rate limit, unit per second.
    initial_command
        Value of the command property when the model loads.
    pilot_command
        JSBSim's normalised pilot command property, added times ``full_deflection``.
    full_deflection
        Physical deflection per unit of normalised pilot command.
    output
        Property the aerodynamics (or the engine) reads the effective position from.
    linearisation_step
        Central-difference step of the input.
    trim_guess, trim_scale
        Initial guess and typical size of the input in the trim solve.
    """

    name: str
    description: str
    unit: SurfaceUnit
    min: float
    max: float
    rate_max_per_s: float
    initial_command: float
    pilot_command: str
    full_deflection: float
    output: str
    linearisation_step: float
    trim_guess: float
    trim_scale: float


@dataclass(frozen=True)
class FixedOutput:
    """A property the FCS holds at a constant value (a surface that does not move)."""

    name: str
    value: float
    output: str


@dataclass(frozen=True)
class TrimUnknown:
    """A trim unknown besides the surfaces (``alpha_rad``, ``phi_rad``): bounds, guess, scale."""

    name: str
    min: float
    max: float
    guess: float
    scale: float

    @property
    def range(self) -> tuple[float, float]:
        """Return ``(min, max)``."""
        return (self.min, self.max)


@dataclass(frozen=True)
class Envelope:
    """Flight conditions that may be trimmed: altitude (m) and true airspeed (m/s) ranges."""

    altitude_m: tuple[float, float]
    airspeed_mps: tuple[float, float]


@dataclass(frozen=True)
class LoopData:
    """One decoupled loop: its model's states, inputs, default CVs and pure integrators."""

    name: str
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    cvs: tuple[str, ...]
    integrators: tuple[str, ...]

    @property
    def core_states(self) -> tuple[str, ...]:
        """Return the states without the pure integrators (what a linear plant requires)."""
        return tuple(s for s in self.states if s not in self.integrators)


@dataclass(frozen=True)
class AircraftData:
    """Everything flightsim knows about an aircraft apart from JSBSim's property names.

    Attributes
    ----------
    key
        Folder name (``"f16"``).
    path
        The file it was read from.
    name, description
        Display name (``"F-16"``) and type.
    airframe
        Stock JSBSim model whose airframe is composed with the generated FCS.
    surfaces
        Inputs in input order.
    fixed_outputs
        Properties the FCS holds constant.
    signals
        Plant signal names, in order (SI, units in the names).
    position_signals
        Signals that are positions, not states of the linearisation.
    envelope
        Trimmable altitude and airspeed ranges.
    trim
        Trim unknowns besides the surfaces (``alpha_rad``, ``phi_rad``), in solve order.
    loops
        The decoupled loops (``longitudinal``, ``lateral``).
    """

    key: str
    path: Path
    name: str
    description: str
    airframe: str
    surfaces: tuple[SurfaceData, ...]
    fixed_outputs: tuple[FixedOutput, ...]
    signals: tuple[str, ...]
    position_signals: tuple[str, ...]
    envelope: Envelope
    trim: tuple[TrimUnknown, ...]
    loops: tuple[LoopData, ...]

    @property
    def surface_names(self) -> tuple[str, ...]:
        """Return the input names in input order."""
        return tuple(s.name for s in self.surfaces)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Return the linearisation's states: the signals that are not positions, in order."""
        return tuple(s for s in self.signals if s not in self.position_signals)

    @property
    def integrators(self) -> tuple[str, ...]:
        """Return the pure-integrator states of all loops."""
        return tuple(s for loop in self.loops for s in loop.integrators)

    def surface(self, name: str) -> SurfaceData:
        """Return surface ``name`` (KeyError naming the surfaces if unknown)."""
        for s in self.surfaces:
            if s.name == name:
                return s
        raise KeyError(f"unknown surface {name!r}; surfaces are {', '.join(self.surface_names)}")

    def loop(self, name: str) -> LoopData:
        """Return loop ``name`` (KeyError naming the loops if unknown)."""
        for loop in self.loops:
            if loop.name == name:
                return loop
        known = ", ".join(loop.name for loop in self.loops)
        raise KeyError(f"unknown loop {name!r}; loops are {known}")

    def trim_unknown(self, name: str) -> TrimUnknown:
        """Return trim unknown ``name`` (``alpha_rad`` or ``phi_rad``)."""
        for t in self.trim:
            if t.name == name:
                return t
        raise KeyError(f"unknown trim unknown {name!r}")


# --- lookup -----------------------------------------------------------------------------------
def _root(root: Path | None) -> Path:
    return aircraft_dir() if root is None else Path(root)


def available_aircraft(root: Path | None = None) -> list[str]:
    """Return the aircraft (folders holding an ``aircraft.yaml``) under ``root``, sorted.

    Parameters
    ----------
    root
        Folder of aircraft folders; default :func:`flightsim.resources.aircraft_dir`.
    """
    folder = _root(root)
    if not folder.is_dir():
        return []
    return sorted(p.parent.name for p in folder.glob(f"*/{AIRCRAFT_FILE}") if p.is_file())


def aircraft_path(name: str, root: Path | None = None) -> Path:
    """Return the data file of aircraft ``name``."""
    return _root(root) / name / AIRCRAFT_FILE


def load_aircraft(name: str, root: Path | None = None) -> AircraftData:
    """Load aircraft ``name`` (cached while the file is unchanged).

    Parameters
    ----------
    name
        Folder name, e.g. ``"f16"`` (see :func:`available_aircraft`).
    root
        Folder of aircraft folders; default :func:`flightsim.resources.aircraft_dir`.

    Raises
    ------
    AircraftError
        When the file is missing or malformed; one line naming the file and the key.
    """
    path = aircraft_path(name, root)
    try:
        stat = path.stat()
    except OSError:
        known = ", ".join(available_aircraft(root)) or "none"
        raise AircraftError(f"{path}: no such aircraft file (available aircraft: {known})") \
            from None
    return _load_cached(path.resolve(), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=16)
def _load_cached(path: Path, mtime_ns: int, size: int) -> AircraftData:
    del mtime_ns, size  # cache key only: an edited file is read again
    return aircraft_from_mapping(_read(path), path)


def _read(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise AircraftError(f"{path}: cannot read aircraft file ({exc.strerror})") from exc
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise AircraftError(f"{path}: not valid YAML{where} ({problem})") from exc


# --- parsing ----------------------------------------------------------------------------------
class _Reader:
    """Checks values of one file and raises AircraftError naming it and the key path."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, key: str, why: str) -> AircraftError:
        return AircraftError(f"{self.path}: key '{key}' {why}")

    def mapping(self, value: Any, key: str, keys: tuple[str, ...]) -> Mapping[str, Any]:
        """Return ``value`` as a mapping with exactly ``keys``."""
        if not isinstance(value, Mapping):
            raise self.fail(key or "(top level)", f"must be a mapping, got {type(value).__name__}")
        prefix = f"{key}." if key else ""
        unknown = [k for k in value if k not in keys]
        if unknown:
            raise self.fail(f"{prefix}{unknown[0]}", f"is not known (keys: {', '.join(keys)})")
        missing = [k for k in keys if k not in value]
        if missing:
            raise self.fail(f"{prefix}{missing[0]}", "is missing")
        return value

    def text(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, "must be a non-empty string")
        return value.strip()

    def number(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"= {value!r} is not a number (write exponents as 1.0e-3)")
        if not math.isfinite(value):
            raise self.fail(key, f"= {value!r} is not finite")
        return float(value)

    def positive(self, value: Any, key: str) -> float:
        number = self.number(value, key)
        if number <= 0.0:
            raise self.fail(key, f"= {number!r} must be > 0")
        return number

    def names(self, value: Any, key: str, allowed: tuple[str, ...] | None = None,
              empty: bool = False) -> tuple[str, ...]:
        if not isinstance(value, list) or (not value and not empty):
            raise self.fail(key, "must be a non-empty list of names")
        names = tuple(self.text(v, f"{key}[{i}]") for i, v in enumerate(value))
        if len(set(names)) != len(names):
            raise self.fail(key, f"repeats a name: {list(names)}")
        for i, n in enumerate(names):
            if allowed is not None and n not in allowed:
                raise self.fail(f"{key}[{i}]", f"= {n!r} is not one of {', '.join(allowed)}")
        return names

    def range(self, value: Any, key: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(key, "must be a list [min, max]")
        lo, hi = self.number(value[0], f"{key}[0]"), self.number(value[1], f"{key}[1]")
        if not lo < hi:
            raise self.fail(key, f"needs min < max, got [{lo!r}, {hi!r}]")
        return (lo, hi)

    def items(self, value: Any, key: str) -> list[Any]:
        if not isinstance(value, list) or not value:
            raise self.fail(key, "must be a non-empty list")
        return value


_SURFACE_KEYS = ("name", "description", "unit", "min", "max", "rate_max_per_s",
                 "initial_command", "pilot_command", "full_deflection", "output",
                 "linearisation_step", "trim_guess", "trim_scale")
_TOP_KEYS = ("name", "description", "airframe", "surfaces", "fixed_outputs", "signals",
             "position_signals", "envelope", "trim", "loops")
_TRIM_UNKNOWNS = ("alpha_rad", "phi_rad")
_LOOPS = ("longitudinal", "lateral")


def _surface(r: _Reader, value: Any, key: str) -> SurfaceData:
    m = r.mapping(value, key, _SURFACE_KEYS)
    unit = r.text(m["unit"], f"{key}.unit")
    if unit not in ("rad", "norm"):
        raise r.fail(f"{key}.unit", f"= {unit!r} must be 'rad' or 'norm'")
    lo, hi = r.number(m["min"], f"{key}.min"), r.number(m["max"], f"{key}.max")
    if not lo < hi:
        raise r.fail(f"{key}.min", f"= {lo!r} must be below max = {hi!r}")
    initial = r.number(m["initial_command"], f"{key}.initial_command")
    if not lo <= initial <= hi:
        raise r.fail(f"{key}.initial_command", f"= {initial!r} is outside [{lo!r}, {hi!r}]")
    return SurfaceData(
        name=r.text(m["name"], f"{key}.name"), description=r.text(m["description"],
                                                                   f"{key}.description"),
        unit="rad" if unit == "rad" else "norm", min=lo, max=hi,
        rate_max_per_s=r.positive(m["rate_max_per_s"], f"{key}.rate_max_per_s"),
        initial_command=initial, pilot_command=r.text(m["pilot_command"], f"{key}.pilot_command"),
        full_deflection=r.positive(m["full_deflection"], f"{key}.full_deflection"),
        output=r.text(m["output"], f"{key}.output"),
        linearisation_step=r.positive(m["linearisation_step"], f"{key}.linearisation_step"),
        trim_guess=r.number(m["trim_guess"], f"{key}.trim_guess"),
        trim_scale=r.positive(m["trim_scale"], f"{key}.trim_scale"),
    )


def _fixed(r: _Reader, value: Any, key: str) -> FixedOutput:
    m = r.mapping(value, key, ("name", "value", "output"))
    return FixedOutput(name=r.text(m["name"], f"{key}.name"),
                       value=r.number(m["value"], f"{key}.value"),
                       output=r.text(m["output"], f"{key}.output"))


def _trim_unknown(r: _Reader, value: Any, key: str) -> TrimUnknown:
    m = r.mapping(value, key, ("min", "max", "guess", "scale"))
    lo, hi = r.range([m["min"], m["max"]], key)
    return TrimUnknown(name=key.rsplit(".", 1)[-1], min=lo, max=hi,
                       guess=r.number(m["guess"], f"{key}.guess"),
                       scale=r.positive(m["scale"], f"{key}.scale"))


def _loop(r: _Reader, value: Any, key: str, states: tuple[str, ...],
          surfaces: tuple[str, ...]) -> LoopData:
    m = r.mapping(value, key, ("states", "inputs", "cvs", "integrators"))
    loop_states = r.names(m["states"], f"{key}.states", states)
    return LoopData(name=key.rsplit(".", 1)[-1], states=loop_states,
                    inputs=r.names(m["inputs"], f"{key}.inputs", surfaces),
                    cvs=r.names(m["cvs"], f"{key}.cvs", loop_states),
                    integrators=r.names(m["integrators"], f"{key}.integrators", loop_states,
                                        empty=True))


def aircraft_from_mapping(data: Any, path: Path) -> AircraftData:
    """Build :class:`AircraftData` from a parsed ``aircraft.yaml`` (``path`` names it in errors).

    Raises
    ------
    AircraftError
        For a missing or unknown key, a wrong type, ``min >= max``, or names that do not fit
        together (a loop input that is no surface, a surface in no loop, ...).
    """
    r = _Reader(path)
    m = r.mapping(data, "", _TOP_KEYS)
    surfaces = tuple(_surface(r, v, f"surfaces[{i}]")
                     for i, v in enumerate(r.items(m["surfaces"], "surfaces")))
    names = r.names([s.name for s in surfaces], "surfaces")
    fixed = tuple(_fixed(r, v, f"fixed_outputs[{i}]")
                  for i, v in enumerate(r.items(m["fixed_outputs"], "fixed_outputs")))
    r.names([f.name for f in fixed], "fixed_outputs")
    signals = r.names(m["signals"], "signals")
    positions = r.names(m["position_signals"], "position_signals", signals, empty=True)
    env = r.mapping(m["envelope"], "envelope", ("altitude_m", "airspeed_mps"))
    trim = r.mapping(m["trim"], "trim", _TRIM_UNKNOWNS)
    loops_map = r.mapping(m["loops"], "loops", _LOOPS)
    states = tuple(s for s in signals if s not in positions)
    loops = tuple(_loop(r, loops_map[k], f"loops.{k}", states, names) for k in _LOOPS)
    used = [u for loop in loops for u in loop.inputs]
    unused = [s for s in names if s not in used]
    if unused or len(used) != len(set(used)):
        raise r.fail("loops", f"must use each surface in exactly one loop "
                     f"(surfaces {', '.join(names)}; loops use {', '.join(used)})")
    return AircraftData(
        key=path.parent.name, path=path, name=r.text(m["name"], "name"),
        description=r.text(m["description"], "description"),
        airframe=r.text(m["airframe"], "airframe"), surfaces=surfaces, fixed_outputs=fixed,
        signals=signals, position_signals=positions,
        envelope=Envelope(altitude_m=r.range(env["altitude_m"], "envelope.altitude_m"),
                          airspeed_mps=r.range(env["airspeed_mps"], "envelope.airspeed_mps")),
        trim=tuple(_trim_unknown(r, trim[k], f"trim.{k}") for k in _TRIM_UNKNOWNS),
        loops=loops,
    )
