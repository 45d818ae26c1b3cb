"""A :class:`Scenario` back to plain data: the resolved scenario, every default filled in.

The result uses the file's own keys, so ``load_scenario`` reads a resolved scenario back to an
equal :class:`Scenario` (a test checks the round trip).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import yaml

from flightsim.scenario import atmosphere, disturbances
from flightsim.scenario.names import LoopName
from flightsim.scenario.registry import CONTROLLERS, FAULTS, GUIDANCE, SENSORS
from flightsim.scenario.schema import ControllerSpec, HeadingLoopSpec
from flightsim.sim.engine import Engine
from flightsim.sim.limits import ActuatorLimits

if TYPE_CHECKING:
    from flightsim.scenario.document import Scenario


def _heading(h: HeadingLoopSpec) -> dict[str, Any]:
    return {"psi_setpoints": [[t, v] for t, v in h.psi_setpoints.steps], "k_p": h.k_p,
            "k_i": h.k_i, "k_d": h.k_d, "precompensator": h.precompensator,
            "phi_max_rad": h.phi_max_rad}


def _controller(c: ControllerSpec) -> dict[str, Any]:
    out: dict[str, Any] = {"name": c.name, "type": c.type, "dt_s": c.dt_s}
    kind = CONTROLLERS[c.type]
    for loop in c.loops:
        out[loop.loop.value] = kind.dump(loop)
    if c.limits is not None:
        out["limits"] = _limits(c.limits)
    return out


def _limits(limits: ActuatorLimits) -> dict[str, Any]:
    return {name: {"min": float(limits.position_min[i]), "max": float(limits.position_max[i]),
                   "rate_max_per_s": float(limits.rate_max_per_s[i])}
            for i, name in enumerate(limits.names)}


def _kinded(name: str, block: dict[str, Any]) -> dict[str, Any]:
    return {"type": name, **block}


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """Return the scenario as a YAML-ready mapping with every default filled in."""
    out: dict[str, Any] = {
        "name": s.name,
        "description": s.description,
        "duration_s": s.duration_s,
        **({"seeds": list(s.seeds)} if s.seeds else {"seed": s.seed}),
        "plant_dt_s": s.plant_dt_s,
        "plants": [p.value for p in s.plants],
    }
    if s.aircraft is not None:
        out["aircraft"] = {"type": s.aircraft.type,
                           "trim": {"altitude_m": s.aircraft.trim.altitude_m,
                                    "airspeed_mps": s.aircraft.trim.airspeed_mps,
                                    "heading_rad": s.aircraft.trim.heading_rad}}
    if s.model is not None:
        loops = dict(s.model.loops)
        out["model"] = (loops[LoopName.LOOP] if LoopName.LOOP in loops
                        else {loop.value: name for loop, name in s.model.loops})
    out["controllers"] = [_controller(c) for c in s.controllers]
    out["setpoints"] = {sp.cv: ({"linear": [[t, v] for t, v in sp.steps]} if sp.linear
                                else [[t, v] for t, v in sp.steps]) for sp in s.setpoints}
    if s.heading_loop is not None:
        out["heading_loop"] = _heading(s.heading_loop)
    if s.guidance is not None:
        law = GUIDANCE.of(s.guidance)
        out["guidance"] = {"law": law.name, **law.dump(s.guidance)}
    out["faults"] = [_kinded(FAULTS.of(f).name, FAULTS.of(f).dump(f)) for f in s.faults]
    if s.disturbances:  # only when given: the resolved form (and a case's hash) is unchanged
        out["disturbances"] = disturbances.dump(s.disturbances)
    sensors = SENSORS.of(s.noise)  # under the key its kind reads from: noise or sensors
    out[sensors.traits.get("block", "noise")] = _kinded(sensors.name, sensors.dump(s.noise))
    if s.atmosphere is not None:
        out["atmosphere"] = atmosphere.dump(s.atmosphere)
    out["limits"] = _limits(s.limits)
    d = s.divergence
    out["divergence"] = {"min_alt_m": d.min_alt_m, "max_abs_alpha_rad": d.max_abs_alpha_rad,
                         "min_airspeed_mps": d.min_airspeed_mps,
                         "max_airspeed_mps": d.max_airspeed_mps}
    out["linear_plant"] = {"loe_applies_to": s.linear_plant.loe_applies_to}
    out["outputs"] = {"plots": s.outputs.plots, "settle_s": s.outputs.settle_s}
    if s.engine is not Engine.COMPILED:  # only when given: the same flight, the same case hash
        out["engine"] = s.engine.value
    return out


def dump_resolved(s: Scenario) -> str:
    """Return the resolved scenario as YAML text (keys in the documented order)."""
    header = "# Resolved scenario: every default filled in. Loads back to the same scenario.\n"
    return header + yaml.safe_dump(scenario_to_dict(s), sort_keys=False,
                                   default_flow_style=None, width=100)
