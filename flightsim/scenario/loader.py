"""Scenario YAML -> validated :class:`~flightsim.scenario.schema.Scenario`.

One function per component, each taking the raw value and its :class:`KeyPath`. The order of
checks follows the document: plants and the aircraft/model first (they fix which names are
valid), then controllers, then everything that refers to CVs, surfaces and signals.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from flightsim.errors import FlightsimError, ScenarioError
from flightsim.ids import RunId, clashing_runs
from flightsim.plants.aircraft import AircraftData, available_aircraft, load_aircraft
from flightsim.plants.atmosphere import Atmosphere
from flightsim.plants.base import AIRCRAFT_SIGNALS
from flightsim.plants.linear import LAT_INPUTS, LON_INPUTS
from flightsim.plants.models import LinearModel
from flightsim.scenario import atmosphere, disturbances
from flightsim.scenario.context import (
    PlantContext,
    aircraft_context,
    aircraft_model_context,
    model_context,
)
from flightsim.scenario.faults._rules import check_faults
from flightsim.scenario.fields import (
    KeyPath,
    boolean,
    choice,
    integer,
    mapping,
    number,
    one_of,
    quote,
    safe_name,
    sequence,
    string,
)
from flightsim.scenario.guidance._feasibility import TrimContext
from flightsim.scenario.names import LoopName, PlantKind
from flightsim.scenario.registry import CONTROLLERS, FAULTS, GUIDANCE, SENSORS, Registry
from flightsim.scenario.schema import (
    AircraftSpec,
    ControllerSpec,
    FaultSpec,
    HeadingLoopSpec,
    LinearPlantSpec,
    ModelSpec,
    OutputSpec,
    SetpointSchedule,
    TrimSpec,
)
from flightsim.scenario.sensors._common import SensorContext
from flightsim.sim.engine import Engine
from flightsim.sim.limits import LIMIT_TOLERANCE, ActuatorLimits, default_limits
from flightsim.sim.plan import DivergenceLimits

_REQUIRED = ("name", "duration_s", "plants", "controllers")
_OPTIONAL = ("description", "seed", "seeds", "plant_dt_s", "aircraft", "model", "setpoints",
             "heading_loop", "guidance", "faults", "noise", "sensors", "limits", "divergence",
             "linear_plant", "outputs", "atmosphere", "disturbances", "engine")

#: Most plant steps a run may take (duration_s / plant_dt_s): the recorder holds every one.
MAX_PLANT_STEPS = 5 * 10**6
#: Most seeds a scenario may list. summary.json holds every run's entry and is rewritten after
#: each run, so the bytes written grow with the square of the runs (docs/scenarios.md, seeds).
MAX_SEEDS = 100




def parse_fields(doc: Any, at: KeyPath) -> dict[str, Any]:
    """Validate a scenario document; return the :class:`Scenario` fields it gives.

    ``doc`` is the parsed YAML (or a mapping built in Python); ``at`` names where it came
    from in error messages. The Scenario itself is made by :mod:`flightsim.scenario.document`.
    """
    m = mapping(doc, at, _REQUIRED, _OPTIONAL)
    name = safe_name(m["name"], at.key("name"))
    description = string(m.get("description", ""), at.key("description"))
    duration_s = number(m["duration_s"], at.key("duration_s"), gt=0.0, le=1e5, unit="s")
    seed = integer(m.get("seed", 0), at.key("seed"), ge=0, lt=2**63)
    seeds = _seeds(m, at)
    plant_dt_s = number(m.get("plant_dt_s", 0.01), at.key("plant_dt_s"), gt=0.0, le=0.1,
                        unit="s")
    if duration_s / plant_dt_s > MAX_PLANT_STEPS:
        raise at.key("plant_dt_s").error(
            f"duration_s / plant_dt_s is {duration_s / plant_dt_s:.3g} plant steps; at most "
            f"{MAX_PLANT_STEPS:.0e} (a longer plant_dt_s or a shorter duration_s)")
    plants = _plants(m["plants"], at.key("plants"))
    aircraft, model, context = _vehicle(m, at, plants)
    if "atmosphere" in m and model is not None:
        raise at.key("atmosphere").error("only an aircraft scenario flies in wind: the linear "
                                         "plant of library models has no wind inputs")
    limits = _limits(m.get("limits", {}), at.key("limits"), context)
    controllers = _controllers(m["controllers"], at.key("controllers"), context, plant_dt_s,
                               duration_s, limits)
    _check_file_names(plants, controllers, seeds or (None,), at.key("controllers"))
    all_cvs = {cv for c in controllers for cv in c.cvs}
    heading = None
    if "heading_loop" in m:
        heading = _heading_loop(m["heading_loop"], at.key("heading_loop"), context, controllers,
                                duration_s)
    setpoints = _setpoints(m.get("setpoints", {}), at.key("setpoints"), all_cvs, duration_s)
    if heading is not None and any(sp.cv == HEADING_PHI_CV for sp in setpoints):
        raise at.key("setpoints").key(HEADING_PHI_CV).error(
            "the heading_loop generates this setpoint; remove the schedule (or the heading_loop)")
    guidance = None
    if "guidance" in m:
        guidance = _guidance(m, at, context, controllers, setpoints, plant_dt_s, duration_s)
        check = GUIDANCE.of(guidance).traits.get("check")
        if check is not None and aircraft is not None:  # a law's checks at the trim speed
            check(guidance, at.key("guidance"), aircraft.trim.airspeed_mps)
    return dict(
        name=name,
        description=description,
        duration_s=duration_s,
        seed=seed,
        seeds=seeds,
        plant_dt_s=plant_dt_s,
        plants=plants,
        aircraft=aircraft,
        model=model,
        controllers=controllers,
        setpoints=setpoints,
        heading_loop=heading,
        guidance=guidance,
        faults=_faults(m.get("faults", []), at.key("faults"), context, duration_s),
        disturbances=disturbances.parse(m.get("disturbances", []), at.key("disturbances"),
                                        context, duration_s, PlantKind.JSBSIM in plants),
        noise=_sensors(m, at, SensorContext(context.signals, duration_s, tuple(
            (c.name, c.dt_s) for c in controllers), inputs=context.inputs)),
        atmosphere=_atmosphere(m, at, duration_s),
        limits=limits,
        divergence=_divergence(m.get("divergence", {}), at.key("divergence")),
        linear_plant=_linear_plant(m.get("linear_plant", {}), at.key("linear_plant")),
        outputs=_outputs(m.get("outputs", {}), at.key("outputs")),
        engine=choice(m.get("engine", Engine.COMPILED.value), at.key("engine"), Engine),
    )


def _atmosphere(m: Mapping[str, Any], at: KeyPath, duration_s: float) -> Atmosphere | None:
    if "atmosphere" not in m:
        return None
    return atmosphere.parse(m["atmosphere"], at.key("atmosphere"), duration_s)


def _seeds(m: Mapping[str, Any], at: KeyPath) -> tuple[int, ...]:
    """Read ``seeds``: distinct integers 0 ≤ seed < 2⁶³, at most :data:`MAX_SEEDS`; () if absent."""
    if "seeds" not in m:
        return ()
    where = at.key("seeds")
    if "seed" in m:
        raise where.error("give either seed (one seed) or seeds (a list of seeds), not both")
    items = sequence(m["seeds"], where, min_len=1)
    if len(items) > MAX_SEEDS:
        raise where.error(f"at most {MAX_SEEDS} seeds, got {len(items)}")
    seeds = tuple(integer(v, where.index(i), ge=0, lt=2**63) for i, v in enumerate(items))
    for i, seed in enumerate(seeds):
        if seed in seeds[:i]:
            raise where.index(i).error(f"seed {seed} is listed twice")
    return seeds


def _plants(value: Any, at: KeyPath) -> tuple[PlantKind, ...]:
    items = sequence(value, at, min_len=1)
    plants = tuple(choice(v, at.index(i), PlantKind) for i, v in enumerate(items))
    for i, p in enumerate(plants):
        if p in plants[:i]:
            raise at.index(i).error(f"plant {p.value!r} is listed twice")
    return plants


def _vehicle(m: Mapping[str, Any], at: KeyPath, plants: tuple[PlantKind, ...]
             ) -> tuple[AircraftSpec | None, ModelSpec | None, PlantContext]:
    if ("aircraft" in m) == ("model" in m):
        raise at.error("give exactly one of 'aircraft' (JSBSim F-16, both plants) and 'model' "
                       "(thesis library models, linear plant only)")
    if "aircraft" in m:
        craft, data = _aircraft(m["aircraft"], at.key("aircraft"))
        return craft, None, replace(aircraft_context(data),
                                    trim_airspeed_mps=craft.trim.airspeed_mps,
                                    trim_heading_rad=craft.trim.heading_rad)
    where = at.key("model")
    if PlantKind.JSBSIM in plants:
        raise at.key("plants").index(plants.index(PlantKind.JSBSIM)).error(
            "plant 'jsbsim' cannot fly library models; use 'aircraft', or only 'linear'")
    value = m["model"]
    if isinstance(value, str):
        model = _library_model(value, where)
        return None, ModelSpec(((LoopName.LOOP, value),)), model_context(model)
    pair = mapping(value, where, ("longitudinal", "lateral"))
    lon_name = string(pair["longitudinal"], where.key("longitudinal"))
    lat_name = string(pair["lateral"], where.key("lateral"))
    lon = _library_model(lon_name, where.key("longitudinal"))
    lat = _library_model(lat_name, where.key("lateral"))
    _check_aircraft_model(lon, LON_INPUTS, where.key("longitudinal"))
    _check_aircraft_model(lat, LAT_INPUTS, where.key("lateral"))
    if "alt_m" not in lon.states and library_trim_altitude_m(lon_name) is None:
        raise where.key("longitudinal").error(
            f"model {lon_name!r} has no alt_m state and its file gives no trim altitude "
            "(operating_point.altitude_ft)")
    spec = ModelSpec(((LoopName.LONGITUDINAL, lon_name), (LoopName.LATERAL, lat_name)))
    return None, spec, aircraft_model_context(lon, lat)


def _library_model(name: str, at: KeyPath) -> LinearModel:
    from flightsim.plants import library
    names = tuple(library.available_models())
    if name not in names:
        raise at.error(f"{quote(name)} is not a library model; {one_of(name, names)}")
    try:
        return library.to_si(library.load_model(name))
    except FlightsimError as exc:
        raise at.error(f"cannot load model {name!r}: {exc}") from None


def library_trim_altitude_m(name: str) -> float | None:
    """Return the trim altitude a library model's file gives, metres (None if none)."""
    from flightsim.plants import library
    return library.trim_altitude_m(name)


def _check_aircraft_model(model: LinearModel, inputs: tuple[str, ...], at: KeyPath) -> None:
    extra = [s for s in model.states if s not in AIRCRAFT_SIGNALS]
    if extra:
        raise at.error(f"model {model.name!r} has state(s) {', '.join(extra)} that an aircraft "
                       f"plant does not have; its signals are {', '.join(AIRCRAFT_SIGNALS)}")
    if set(model.inputs) != set(inputs):
        raise at.error(f"model {model.name!r} has inputs {', '.join(model.inputs)}; this loop "
                       f"needs {', '.join(inputs)}")


def _aircraft(value: Any, at: KeyPath) -> tuple[AircraftSpec, AircraftData]:
    """Read the ``aircraft`` block; its ``type`` is a folder of ``aircraft/``."""
    m = mapping(value, at, (), ("type", "trim"))
    names = tuple(available_aircraft())
    kind = m.get("type", "f16")
    if not isinstance(kind, str) or kind not in names:
        raise at.key("type").error(f"{quote(kind)}: {one_of(str(kind), names)}")
    try:
        data = load_aircraft(kind)
    except FlightsimError as exc:
        raise at.key("type").error(f"cannot load aircraft {kind!r}: {exc}") from None
    t_at = at.key("trim")
    t = mapping(m.get("trim", {}), t_at, (), ("altitude_m", "airspeed_mps", "heading_rad"))
    lo_h, hi_h = data.envelope.altitude_m
    lo_v, hi_v = data.envelope.airspeed_mps
    trim = TrimSpec(
        altitude_m=number(t.get("altitude_m", TrimSpec.altitude_m), t_at.key("altitude_m"),
                          ge=lo_h, le=hi_h, unit="m"),
        airspeed_mps=number(t.get("airspeed_mps", TrimSpec.airspeed_mps),
                            t_at.key("airspeed_mps"), ge=lo_v, le=hi_v, unit="m/s"),
        # [−π, π]: both plants then start with ψ = heading_rad (JSBSim reports ψ wrapped).
        heading_rad=number(t.get("heading_rad", TrimSpec.heading_rad), t_at.key("heading_rad"),
                           ge=-math.pi, le=math.pi, unit="rad"),
    )
    return AircraftSpec(type=kind, trim=trim), data


def _controllers(value: Any, at: KeyPath, context: PlantContext, plant_dt_s: float,
                 duration_s: float, limits: ActuatorLimits) -> tuple[ControllerSpec, ...]:
    items = sequence(value, at, min_len=1)
    out: list[ControllerSpec] = []
    for i, item in enumerate(items):
        spec = _controller(item, at.index(i), context, plant_dt_s, duration_s, limits)
        if any(c.name == spec.name for c in out):
            raise at.index(i).key("name").error(f"controller name {spec.name!r} is used twice")
        out.append(spec)
    return tuple(out)


def _check_file_names(plants: tuple[PlantKind, ...], controllers: tuple[ControllerSpec, ...],
                      seeds: tuple[int | None, ...], at: KeyPath) -> None:
    """Refuse controller names whose runs' files would overwrite one another's."""
    runs = [RunId(p.value, c.name, seed=s) for c in controllers for p in plants for s in seeds]
    clash = clashing_runs(runs)
    if clash is None:
        return
    first, second, stem = clash
    i = next(j for j, c in enumerate(controllers) if c.name == second.controller)
    raise at.index(i).key("name").error(
        f"run {second.name} would write {stem}.*, which run {first.name} writes too; "
        "choose another controller name")


def _controller(value: Any, at: KeyPath, context: PlantContext, plant_dt_s: float,
                duration_s: float, limits: ActuatorLimits) -> ControllerSpec:
    loop_keys = tuple(loop.value for loop in context.loops)
    m = mapping(value, at, ("name", "type", "dt_s", *loop_keys), ("limits",))
    name = safe_name(m["name"], at.key("name"))
    kind = _kind_name(m["type"], at.key("type"), CONTROLLERS)
    dt_s = number(m["dt_s"], at.key("dt_s"), gt=0.0, le=duration_s, unit="s")
    ratio = dt_s / plant_dt_s
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise at.key("dt_s").error(
            f"must be a whole multiple of plant_dt_s = {plant_dt_s:g} s, got {dt_s:g} s")
    parser = CONTROLLERS[kind].parse
    loops = tuple(parser(m[loop.value], at.key(loop.value), loop, info)
                  for loop, info in context.loops.items())
    overrides: ActuatorLimits | None = None
    if "limits" in m:
        given = mapping(m["limits"], at.key("limits"), (), context.inputs)
        overrides = _limits(given, at.key("limits"), context, limits).select(
            [s for s in context.inputs if s in given])
    _check_rates(limits, overrides, dt_s, at)
    return ControllerSpec(name=name, type=kind, dt_s=dt_s, loops=loops, limits=overrides)


def _check_rates(limits: ActuatorLimits, overrides: ActuatorLimits | None, dt_s: float,
                 at: KeyPath) -> None:
    """Refuse a rate limit that cannot move its surface in one controller step.

    A move of at most ``LIMIT_TOLERANCE`` per step is what the clip and the violation counts
    treat as round-off, so such a surface could not be told from a frozen one.
    """
    own = () if overrides is None else overrides.names
    rows = [(s, r, True) for s, r in zip(own, () if overrides is None
                                         else overrides.rate_max_per_s, strict=True)]
    rows += [(s, r, False) for s, r in zip(limits.names, limits.rate_max_per_s, strict=True)
             if s not in own]
    for surface, rate, overridden in rows:
        if rate * dt_s <= LIMIT_TOLERANCE:
            where = at.key("limits") if overridden else KeyPath(at.file).key("limits")
            raise where.key(surface).key("rate_max_per_s").error(
                f"{rate:g} per s moves the surface by at most {rate * dt_s:.3g} per step of "
                f"{at.key('dt_s').path} = {dt_s:g} s; it must exceed {LIMIT_TOLERANCE:g}")


def _kind_name(value: Any, at: KeyPath, registry: Registry) -> str:
    """Check the name of a registered kind (``type: empc``)."""
    names = registry.names()
    if not isinstance(value, str) or value not in names:
        raise at.error(f"{quote(value)}: {one_of(str(value), names)}")
    return value


#: The CV the heading loop drives and the signal it feeds back.
HEADING_PHI_CV = "phi_rad"
HEADING_PSI_SIGNAL = "psi_rad"


def _heading_loop(value: Any, at: KeyPath, context: PlantContext,
                  controllers: tuple[ControllerSpec, ...], duration_s: float) -> HeadingLoopSpec:
    m = mapping(value, at, ("psi_setpoints", "k_p"),
                ("k_i", "k_d", "precompensator", "phi_max_rad"))
    if HEADING_PSI_SIGNAL not in context.signals:
        raise at.error(f"the plant has no {HEADING_PSI_SIGNAL} signal to feed back; its "
                       f"signals are {', '.join(context.signals)}")
    for i, c in enumerate(controllers):
        if HEADING_PHI_CV not in c.cvs:
            raise at.error(f"controller {c.name!r} (controllers[{i}]) has no {HEADING_PHI_CV} "
                           f"CV for the heading loop to drive; its CVs are {', '.join(c.cvs)}")
    d = HeadingLoopSpec(psi_setpoints=SetpointSchedule(HEADING_PSI_SIGNAL, ()), k_p=0.0)
    return HeadingLoopSpec(
        psi_setpoints=SetpointSchedule(HEADING_PSI_SIGNAL, _schedule(
            m["psi_setpoints"], at.key("psi_setpoints"), duration_s)),
        k_p=number(m["k_p"], at.key("k_p"), ge=0.0),
        k_i=number(m.get("k_i", d.k_i), at.key("k_i"), ge=0.0),
        k_d=number(m.get("k_d", d.k_d), at.key("k_d"), ge=0.0),
        precompensator=number(m.get("precompensator", d.precompensator),
                              at.key("precompensator"), gt=0.0),
        phi_max_rad=number(m.get("phi_max_rad", d.phi_max_rad), at.key("phi_max_rad"), gt=0.0,
                           le=1.5, unit="rad"),
    )


def _guidance(m: Mapping[str, Any], at: KeyPath, context: PlantContext,
              controllers: tuple[ControllerSpec, ...], setpoints: tuple[SetpointSchedule, ...],
              plant_dt_s: float, duration_s: float) -> Any:
    g_at = at.key("guidance")
    if "heading_loop" in m:
        raise g_at.error("guidance and heading_loop both command phi_rad; keep one")
    block = m["guidance"]
    law = _kind_name(block.get("law", "algorithm2") if isinstance(block, dict) else "algorithm2",
                     g_at.key("law"), GUIDANCE)
    kind = GUIDANCE[law]
    missing = [s for s in kind.traits["signals"] if s not in context.signals]
    if missing:
        raise g_at.error(f"the plant has no {', '.join(missing)} signal(s) for the guidance; "
                         "it needs the aircraft's position and heading")
    spec = kind.parse(block, g_at, plant_dt_s, duration_s)
    resolve = kind.traits.get("resolve")
    if resolve is not None:  # radius_m: auto, and what cannot be flown from the trim
        spec = resolve(spec, g_at, TrimContext(context.trim_airspeed_mps,
                                               context.trim_heading_rad))
    commands = kind.traits["commands"]
    for i, c in enumerate(controllers):
        if not set(c.cvs) & set(commands):
            raise g_at.error(f"controller {c.name!r} (controllers[{i}]) has none of the CVs the "
                             f"guidance commands ({', '.join(commands)}); its CVs are "
                             f"{', '.join(c.cvs)}")
        ratio = spec.dt_s / c.dt_s
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise g_at.key("dt_s").error(f"must be a whole multiple of controller {c.name!r}'s "
                                         f"dt_s = {c.dt_s:g} s, got {spec.dt_s:g} s")
    for sp in setpoints:
        if sp.cv in commands:
            raise at.key("setpoints").key(sp.cv).error(
                "the guidance generates this setpoint; remove the schedule (or the guidance)")
    return spec


def _setpoints(value: Any, at: KeyPath, cvs: set[str], duration_s: float
               ) -> tuple[SetpointSchedule, ...]:
    m = mapping(value, at, (), tuple(sorted(cvs)))
    out = []
    for cv, steps in m.items():
        if isinstance(steps, dict):  # {linear: [[t, v], ...]}: piecewise-linear
            lin = mapping(steps, at.key(cv), ("linear",))
            out.append(SetpointSchedule(cv=cv, linear=True, steps=_schedule(
                lin["linear"], at.key(cv).key("linear"), duration_s)))
        else:
            out.append(SetpointSchedule(cv=cv, steps=_schedule(steps, at.key(cv), duration_s)))
    return tuple(out)


def _schedule(value: Any, where: KeyPath, duration_s: float) -> tuple[tuple[float, float], ...]:
    """Check a list of ``[t_s, value]`` pairs, times in [0, duration_s] strictly increasing."""
    steps: list[tuple[float, float]] = []
    for i, pair in enumerate(sequence(value, where, min_len=1)):
        p_at = where.index(i)
        if not isinstance(pair, list) or len(pair) != 2:
            raise p_at.error(f"expected a [t_s, value] pair, got {quote(pair)}")
        t = number(pair[0], p_at.index(0), ge=0.0, le=duration_s, unit="s")
        if steps and t <= steps[-1][0]:
            raise p_at.index(0).error(
                f"step times must increase: {t:g} s after {steps[-1][0]:g} s")
        steps.append((t, number(pair[1], p_at.index(1))))
    return tuple(steps)


def _faults(value: Any, at: KeyPath, context: PlantContext, duration_s: float
            ) -> tuple[FaultSpec, ...]:
    out = []
    for i, item in enumerate(sequence(value, at)):
        f_at = at.index(i)
        name = item.get("type", "loe") if isinstance(item, dict) else "loe"
        kind = FAULTS[_kind_name(name, f_at.key("type"), FAULTS)]
        required = kind.traits["required"]
        optional = ("type", *(k for k in kind.traits["keys"] if k not in required))
        m = mapping(item, f_at, required, optional)
        out.append(kind.parse(m, f_at, context.inputs, duration_s))
    check_faults(out, at, context)
    return tuple(sorted(out, key=lambda f: f.t_s))


def _sensors(m: Mapping[str, Any], at: KeyPath, context: SensorContext) -> Any:
    """Read the ``noise`` block (default type ``white``) or the ``sensors`` block (``suite``)."""
    if "noise" in m and "sensors" in m:
        raise at.key("sensors").error("give 'noise' or 'sensors', not both ('sensors' has "
                                      "white noise too: signals.<signal>.noise_std)")
    key, default = ("sensors", "suite") if "sensors" in m else ("noise", "white")
    value, where = m.get(key, {}), at.key(key)
    name = value.get("type", default) if isinstance(value, dict) else default
    kind = SENSORS[_kind_name(name, where.key("type"), SENSORS)]
    return kind.parse(mapping(value, where, (), (*kind.traits["keys"], "type")), where, context)


def _limits(value: Any, at: KeyPath, context: PlantContext,
            defaults: ActuatorLimits | None = None) -> ActuatorLimits:
    """Limits of every plant input: ``defaults`` (the plant's own) overridden per key."""
    m = mapping(value, at, (), context.inputs)
    own = context.default_limits if defaults is None else defaults
    base = default_limits(context.inputs) if own is None else own
    keys = ("min", "max", "rate_max_per_s")
    rows = []
    for surface in context.inputs:
        where = at.key(surface)
        given = mapping(m.get(surface, {}), where, (), keys)
        if surface not in base and any(k not in given for k in keys):
            raise where.error(f"input {surface!r} has no default limits; "
                              "give min, max and rate_max_per_s")
        default = {}
        if surface in base:
            i = base.names.index(surface)
            default = {"min": float(base.position_min[i]), "max": float(base.position_max[i]),
                       "rate_max_per_s": float(base.rate_max_per_s[i])}
        lo, hi, rate = (number(given[k], where.key(k), gt=0.0 if k == "rate_max_per_s" else None)
                        if k in given else default[k] for k in keys)
        if not lo < hi:
            raise where.error(f"min must be < max, got min {lo:g}, max {hi:g}")
        rows.append((lo, hi, rate))
    lo_, hi_, rate_ = (list(col) for col in zip(*rows, strict=True)) if rows else ([], [], [])
    return ActuatorLimits.symmetric(context.inputs, lo_, hi_, rate_)


def _divergence(value: Any, at: KeyPath) -> DivergenceLimits:
    d = DivergenceLimits()
    m = mapping(value, at, (), ("min_alt_m", "max_abs_alpha_rad", "min_airspeed_mps",
                                "max_airspeed_mps"))
    spec = DivergenceLimits(
        min_alt_m=number(m.get("min_alt_m", d.min_alt_m), at.key("min_alt_m"), unit="m"),
        max_abs_alpha_rad=number(m.get("max_abs_alpha_rad", d.max_abs_alpha_rad),
                                 at.key("max_abs_alpha_rad"), gt=0.0, unit="rad"),
        min_airspeed_mps=number(m.get("min_airspeed_mps", d.min_airspeed_mps),
                                at.key("min_airspeed_mps"), ge=0.0, unit="m/s"),
        max_airspeed_mps=number(m.get("max_airspeed_mps", d.max_airspeed_mps),
                                at.key("max_airspeed_mps"), gt=0.0, unit="m/s"),
    )
    if spec.min_airspeed_mps >= spec.max_airspeed_mps:
        raise at.key("min_airspeed_mps").error(
            f"must be < max_airspeed_mps = {spec.max_airspeed_mps:g} m/s, got "
            f"{spec.min_airspeed_mps:g} m/s")
    return spec


def _linear_plant(value: Any, at: KeyPath) -> LinearPlantSpec:
    m = mapping(value, at, (), ("loe_applies_to",))
    mode = m.get("loe_applies_to", "deviation")
    options = ("deviation", "absolute")
    if mode not in options:
        raise at.key("loe_applies_to").error(one_of(str(mode), options))
    return LinearPlantSpec(loe_applies_to="absolute" if mode == "absolute" else "deviation")


def _outputs(value: Any, at: KeyPath) -> OutputSpec:
    d = OutputSpec()
    m = mapping(value, at, (), ("plots", "settle_s"))
    return OutputSpec(
        plots=boolean(m.get("plots", d.plots), at.key("plots")),
        settle_s=number(m.get("settle_s", d.settle_s), at.key("settle_s"), ge=0.0, unit="s"),
    )


__all__ = ["HEADING_PHI_CV", "HEADING_PSI_SIGNAL", "ScenarioError", "parse_fields"]
