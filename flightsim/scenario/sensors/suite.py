"""Sensor model ``suite`` (the ``sensors:`` block): per-signal sensor errors, a preset, faults.

A preset gives every signal it names its errors first; ``signals`` then overrides them key by
key. The resolved spec keeps the preset's name and the composed errors of every signal the
preset or the block named, so dumping it and reading it back gives the same spec. The model is
:class:`flightsim.sim.sensor_suite.SensorSuite` (docs/sensors.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from flightsim.scenario.fields import (
    KeyPath,
    choice,
    integer,
    mapping,
    name_in,
    number,
    one_of,
    quote,
    sequence,
)
from flightsim.scenario.registry import SENSORS, Kind
from flightsim.scenario.sensors._common import SensorContext
from flightsim.sim.sensor_suite import SensorErrors, SensorFault, SensorFaultKind, SensorSuite
from flightsim.sim.sensors import PerfectSensors, Sensors

#: Most samples a sensor may delay its output by (the length of its sample buffer).
MAX_LATENCY_SAMPLES = 1000
#: Relative slack on "no faster than the slowest controller" (rate_hz given as 1 / dt_s).
RATE_SLACK = 1e-9


@dataclass(frozen=True)
class SignalSensorSpec:
    """One signal's sensor errors (values in the signal's unit).

    Attributes
    ----------
    signal
        The plant signal.
    noise_std
        White-noise standard deviation per sample.
    bias
        Constant offset.
    random_walk_per_sqrt_s
        Random-walk drift, signal unit per sqrt(second): its standard deviation after t
        seconds is ``random_walk_per_sqrt_s * sqrt(t)``.
    resolution
        Quantisation step (0: none).
    latency_samples
        Output delay, in the sensor's own samples.
    rate_hz
        Sample rate, Hz, the output held between samples; None: a sample at every controller
        step. At most the slowest controller's rate.
    """

    signal: str
    noise_std: float = 0.0
    bias: float = 0.0
    random_walk_per_sqrt_s: float = 0.0
    resolution: float = 0.0
    latency_samples: int = 0
    rate_hz: float | None = None


@dataclass(frozen=True)
class SensorFaultSpec:
    """A scheduled sensor fault.

    Attributes
    ----------
    type
        ``bias`` (a step of ``value``), ``stuck`` (the measurement frozen at its value at
        ``t_s``) or ``drift`` (a ramp of ``rate_per_s`` from ``t_s``).
    signal
        The faulted signal.
    t_s
        Start, seconds.
    end_s
        End, seconds; None: to the end of the flight.
    value
        The bias step (``bias`` only), signal unit.
    rate_per_s
        The drift rate (``drift`` only), signal unit per second.
    """

    type: SensorFaultKind
    signal: str
    t_s: float
    end_s: float | None = None
    value: float = 0.0
    rate_per_s: float = 0.0


@dataclass(frozen=True)
class SensorSuiteSpec:
    """The ``sensors:`` block, resolved.

    Attributes
    ----------
    preset
        The preset the signals start from (``none`` or ``standard``).
    signals
        The composed errors of every signal the preset or the block names, in plant order.
    faults
        Sensor faults, in time order.
    actuators
        ``(input, noise_std)``: the white noise of each surface's position sensor (input units),
        the preset's and the ``actuators`` block's, in plant input order; read only by loops
        whose fault decisions monitor positions (``decisions.position_monitor``).
    """

    preset: str = "none"
    signals: tuple[SignalSensorSpec, ...] = ()
    faults: tuple[SensorFaultSpec, ...] = ()
    actuators: tuple[tuple[str, float], ...] = ()


_DEG = math.pi / 180.0

#: A fighter's air-data and inertial suite: white-noise standard deviations (docs/sensors.md
#: gives where each figure comes from).
PRESETS: dict[str, dict[str, dict[str, Any]]] = {
    "none": {},
    "standard": {
        "airspeed_mps": {"noise_std": 0.5},
        "alpha_rad": {"noise_std": 0.2 * _DEG},
        "beta_rad": {"noise_std": 0.2 * _DEG},
        "phi_rad": {"noise_std": 0.05 * _DEG},
        "theta_rad": {"noise_std": 0.05 * _DEG},
        "psi_rad": {"noise_std": 0.05 * _DEG},
        "p_radps": {"noise_std": 0.03 * _DEG},
        "q_radps": {"noise_std": 0.03 * _DEG},
        "r_radps": {"noise_std": 0.03 * _DEG},
        "alt_m": {"noise_std": 1.5},
        "north_m": {"noise_std": 2.0},
        "east_m": {"noise_std": 2.0},
    },
}

#: The surfaces' position sensors of each preset (white noise, input units): a fly-by-wire
#: actuator's ram position transducer, 0.1° on the surfaces and 0.1 % of the throttle's travel
#: (docs/sensors.md).
ACTUATOR_PRESETS: dict[str, dict[str, float]] = {
    "none": {},
    "standard": {"throttle": 1e-3, "elevator": 0.1 * _DEG, "aileron": 0.1 * _DEG,
                 "rudder": 0.1 * _DEG},
}

_SIGNAL_KEYS = tuple(f.name for f in fields(SignalSensorSpec) if f.name != "signal")
_FAULT_KEYS = {SensorFaultKind.BIAS: ("value",), SensorFaultKind.STUCK: (),
               SensorFaultKind.DRIFT: ("rate_per_s",)}


def parse(m: Mapping[str, Any], at: KeyPath, context: SensorContext) -> SensorSuiteSpec:
    """Read the ``sensors`` block."""
    preset = m.get("preset", "none")
    if not isinstance(preset, str) or preset not in PRESETS:
        raise at.key("preset").error(f"{quote(preset)}: {one_of(str(preset), tuple(PRESETS))}")
    given = mapping(m.get("signals", {}), at.key("signals"), (), context.signals)
    base = PRESETS[preset]
    out = []
    for sig in context.signals:
        if sig not in base and sig not in given:
            continue
        spec = SignalSensorSpec(sig, **base.get(sig, {}))
        if sig in given:
            spec = _signal(given[sig], at.key("signals").key(sig), spec, context)
        out.append(spec)
    faults = tuple(_fault(item, at.key("faults").index(i), context)
                   for i, item in enumerate(sequence(m.get("faults", []), at.key("faults"))))
    return SensorSuiteSpec(preset=preset, signals=tuple(out),
                           faults=tuple(sorted(faults, key=lambda f: f.t_s)),
                           actuators=_actuators(m.get("actuators", {}), at.key("actuators"),
                                                ACTUATOR_PRESETS[preset], context))


def _actuators(value: Any, at: KeyPath, base: Mapping[str, float], context: SensorContext
               ) -> tuple[tuple[str, float], ...]:
    """Read ``actuators`` (input → {noise_std}) over the preset's; plant input order."""
    given = mapping(value, at, (), context.inputs)
    out = []
    for name in context.inputs:
        std = base.get(name)
        if name in given:
            block = mapping(given[name], at.key(name), ("noise_std",), ())
            std = number(block["noise_std"], at.key(name).key("noise_std"), ge=0.0)
        if std is not None:
            out.append((name, float(std)))
    return tuple(out)


def _signal(value: Any, at: KeyPath, start: SignalSensorSpec, context: SensorContext
            ) -> SignalSensorSpec:
    """Override ``start`` with one signal's block."""
    m = mapping(value, at, (), _SIGNAL_KEYS)
    keys: dict[str, Any] = {}
    for key in ("noise_std", "random_walk_per_sqrt_s", "resolution"):
        if key in m:
            keys[key] = number(m[key], at.key(key), ge=0.0)
    if "bias" in m:
        keys["bias"] = number(m["bias"], at.key("bias"))
    if "latency_samples" in m:
        keys["latency_samples"] = integer(m["latency_samples"], at.key("latency_samples"), ge=0,
                                          lt=MAX_LATENCY_SAMPLES + 1)
    if "rate_hz" in m:
        keys["rate_hz"] = _rate(m["rate_hz"], at.key("rate_hz"), context)
    return replace(start, **keys)


def _rate(value: Any, at: KeyPath, context: SensorContext) -> float | None:
    """Check a sample rate: None, or > 0 and no faster than the slowest controller."""
    if value is None:
        return None
    rate = number(value, at, gt=0.0, unit="Hz")
    if context.controller_dt_s:
        name, dt_s = max(context.controller_dt_s, key=lambda c: c[1])
        if rate * dt_s > 1.0 + RATE_SLACK:
            raise at.error(f"{rate:g} Hz is faster than controller {name!r} (dt_s {dt_s:g} s, "
                           f"{1.0 / dt_s:g} Hz): the loop reads the plant once per controller "
                           "step; give at most that, or null for every step")
    return rate


def _fault(value: Any, at: KeyPath, context: SensorContext) -> SensorFaultSpec:
    """Read one entry of ``faults``."""
    every = ("type", "signal", "t_s", "end_s", "value", "rate_per_s")
    kind = choice(mapping(value, at, ("type",), every)["type"], at.key("type"), SensorFaultKind)
    own = _FAULT_KEYS[kind]
    m = mapping(value, at, ("type", "signal", "t_s", *own), ("end_s",))
    t_s = number(m["t_s"], at.key("t_s"), ge=0.0, le=context.duration_s, unit="s")
    end_s = m.get("end_s")
    if end_s is not None:
        end_s = number(end_s, at.key("end_s"), gt=t_s, le=context.duration_s, unit="s")
    return SensorFaultSpec(
        type=kind,
        signal=name_in(m["signal"], at.key("signal"), context.signals, "plant signal"),
        t_s=t_s, end_s=end_s,
        value=number(m["value"], at.key("value")) if "value" in own else 0.0,
        rate_per_s=(number(m["rate_per_s"], at.key("rate_per_s")) if "rate_per_s" in own
                    else 0.0))


def dump(spec: SensorSuiteSpec) -> dict[str, Any]:
    """Return the block's own keys (every signal's every key; each fault's own keys)."""
    signals = {s.signal: {key: getattr(s, key) for key in _SIGNAL_KEYS} for s in spec.signals}
    faults = []
    for f in spec.faults:
        item: dict[str, Any] = {"type": f.type.value, "signal": f.signal, "t_s": f.t_s,
                                "end_s": f.end_s}
        item.update({key: getattr(f, key) for key in _FAULT_KEYS[f.type]})
        faults.append(item)
    actuators = {name: {"noise_std": std} for name, std in spec.actuators}
    return {"preset": spec.preset, "signals": signals, "faults": faults,
            **({"actuators": actuators} if actuators else {})}


def actuator_noise_std(spec: object) -> dict[str, float]:
    """Return the surfaces' position-sensor noise of a scenario's sensor model (input → std)."""
    return dict(spec.actuators) if isinstance(spec, SensorSuiteSpec) else {}


def build(spec: SensorSuiteSpec, signal_names: Sequence[str], seed: int) -> Sensors:
    """Return the sensor model of a plant with ``signal_names`` (perfect without errors)."""
    names = list(signal_names)
    n = len(names)
    cols = {key: np.zeros(n) for key in _SIGNAL_KEYS}
    for s in spec.signals:
        i = names.index(s.signal)
        for key in _SIGNAL_KEYS:
            value = getattr(s, key)
            cols[key][i] = 0.0 if value is None else value
    errors = SensorErrors(noise_std=cols["noise_std"], bias=cols["bias"],
                          random_walk=cols["random_walk_per_sqrt_s"],
                          resolution=cols["resolution"],
                          latency_samples=cols["latency_samples"].astype(int),
                          rate_hz=cols["rate_hz"])
    faults = tuple(SensorFault(
        kind=f.type, signal=names.index(f.signal), t_s=f.t_s,
        end_s=math.inf if f.end_s is None else f.end_s,
        value=f.rate_per_s if f.type is SensorFaultKind.DRIFT else f.value)
        for f in spec.faults)
    if not faults and not any(np.any(c != 0.0) for c in cols.values()):
        return PerfectSensors()
    return SensorSuite(errors, faults, seed)


SENSORS.register(Kind(name="suite", spec=SensorSuiteSpec, parse=parse, dump=dump, build=build,
                      traits={"keys": ("preset", "signals", "faults", "actuators"),
                              "block": "sensors"}))
