"""The scenario's ``disturbances:`` list: process disturbances on inputs or state rates.

::

    disturbances:
      - {state: p_radps, value: -0.05, std: 0.0447}       # a rolling moment with noise, rad/s²
      - {input: rudder, value: 0.02, t_s: 10.0, ramp_s: 5.0, end_s: 40.0}   # a ramped trim error
      - {input: aileron, amplitude: 0.01, frequency_hz: 0.5}                # a sinusoid

Each entry names exactly one target — ``input: <plant input>`` (the plant is given u + d, in
the input's unit) or ``state: <model state>`` (added to that state's rate, its unit per second;
linear plants only: JSBSim's equations of motion have no such entry point) — and any of
``value``, ``t_s`` (default 0), ``end_s`` (default: the end), ``ramp_s`` (default 0, a step),
``amplitude``, ``frequency_hz``, ``phase_rad`` and ``std`` (white noise per plant step, from the
run's seed). The formula is in :mod:`flightsim.sim.disturbances`. The time history gets a
``dist_input_<input>`` / ``dist_rate_<state>`` column per target.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from flightsim.scenario.context import PlantContext
from flightsim.scenario.fields import KeyPath, mapping, name_in, number, sequence
from flightsim.sim.disturbances import Disturbance, Target

#: Keys of an entry besides its target.
KEYS = ("value", "t_s", "end_s", "ramp_s", "amplitude", "frequency_hz", "phase_rad", "std")
#: Largest |value|, |amplitude| or std accepted, in the target's unit (a typo guard).
MAX_MAGNITUDE = 1e6


def state_names(context: PlantContext) -> tuple[str, ...]:
    """Return the model states a state-rate disturbance may name (every loop's)."""
    return tuple(dict.fromkeys(st for info in context.loops.values() for st in info.states))


def parse(value: Any, at: KeyPath, context: PlantContext, duration_s: float,
          jsbsim: bool) -> tuple[Disturbance, ...]:
    """Read the ``disturbances`` list; refuse a state-rate target on a JSBSim scenario."""
    out = []
    for i, item in enumerate(sequence(value, at)):
        d_at = at.index(i)
        m = mapping(item, d_at, (), ("input", "state", *KEYS))
        targets = [k for k in ("input", "state") if k in m]
        if len(targets) != 1:
            raise d_at.error("give exactly one target: input: <plant input> or state: "
                             "<model state> (its rate)")
        target = Target(targets[0])
        if target is Target.INPUT:
            name = name_in(m["input"], d_at.key("input"), context.inputs, "plant input")
        else:
            if jsbsim:
                raise d_at.key("state").error(
                    "a state-rate disturbance acts on the linear plant's model only; JSBSim "
                    "flies its own equations of motion: use an input disturbance, or plants: "
                    "[linear]")
            name = name_in(m["state"], d_at.key("state"), state_names(context), "model state")
        out.append(_entry(m, d_at, target, name, duration_s))
    return tuple(out)


def _entry(m: Mapping[str, Any], at: KeyPath, target: Target, name: str, duration_s: float
           ) -> Disturbance:
    def mag(key: str, ge: float | None = None) -> float:
        v = number(m.get(key, 0.0), at.key(key), ge=ge)
        if abs(v) > MAX_MAGNITUDE:
            raise at.key(key).error(f"{v:g} is beyond ±{MAX_MAGNITUDE:g}")
        return v

    t_s = number(m.get("t_s", 0.0), at.key("t_s"), ge=0.0, le=duration_s, unit="s")
    end_s = None
    if "end_s" in m:
        end_s = number(m["end_s"], at.key("end_s"), gt=t_s, le=duration_s, unit="s")
    freq = number(m.get("frequency_hz", 0.0), at.key("frequency_hz"), ge=0.0, le=1e3)
    phase = number(m.get("phase_rad", 0.0), at.key("phase_rad"), ge=-2 * math.pi,
                   le=2 * math.pi)
    d = Disturbance(target=target, name=name, value=mag("value"), t_s=t_s, end_s=end_s,
                    ramp_s=number(m.get("ramp_s", 0.0), at.key("ramp_s"), ge=0.0, le=1e5,
                                  unit="s"),
                    amplitude=mag("amplitude"), frequency_hz=freq, phase_rad=phase,
                    std=mag("std", ge=0.0))
    if d.value == 0.0 and d.amplitude == 0.0 and d.std == 0.0:
        raise at.error("does nothing: give a value, an amplitude or a std")
    return d


def dump(disturbances: tuple[Disturbance, ...]) -> list[dict[str, Any]]:
    """Return the list with every default filled in (``end_s`` only when given)."""
    out = []
    for d in disturbances:
        entry: dict[str, Any] = {d.target.value: d.name, "value": d.value, "t_s": d.t_s}
        if d.end_s is not None:
            entry["end_s"] = d.end_s
        entry.update(ramp_s=d.ramp_s, amplitude=d.amplitude, frequency_hz=d.frequency_hz,
                     phase_rad=d.phase_rad, std=d.std)
        out.append(entry)
    return out
