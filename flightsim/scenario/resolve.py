"""A :class:`Scenario` back to plain data: the resolved scenario, every default filled in.

The result uses the file's own keys, so ``load_scenario`` reads a resolved scenario back to an
equal :class:`Scenario` (a test checks the round trip).
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import yaml

from flightsim.scenario.schema import (
    ControllerSpec,
    EMPCLoopSpec,
    HeadingLoopSpec,
    IMPCLoopSpec,
    LoopName,
    LoopSpec,
    LQRLoopSpec,
    Scenario,
)
from flightsim.scenario.schema_fdd import EstimatorType, GuidanceSpec, LoopFDDSpec, TrajectoryKind
from flightsim.sim.limits import ActuatorLimit


def _loop(spec: LoopSpec) -> dict[str, Any]:
    if isinstance(spec, LQRLoopSpec):
        return {"cvs": list(spec.cvs), "Q": list(spec.Q), "R": list(spec.R),
                "integral_cvs": list(spec.integral_cvs), "Q_integral": list(spec.Q_integral)}
    out: dict[str, Any] = {"cvs": list(spec.cvs)}
    if isinstance(spec, EMPCLoopSpec):
        out["horizons_s"] = list(spec.horizons_s)
    elif isinstance(spec, IMPCLoopSpec):
        out.update(n_p=spec.n_p, n_c=spec.n_c)
    out.update(Q=list(spec.Q), R=list(spec.R), constrained=spec.constrained,
               solver=spec.solver.value, solver_options=spec.solver_options.as_kwargs(),
               integrator_states=spec.integrator_states)
    out.update(_fdd(spec.fdd))
    return out


def _fdd(f: LoopFDDSpec) -> dict[str, Any]:
    out: dict[str, Any] = {"reconfiguration": f.reconfiguration}
    if f.reconfigure_inputs:
        out["reconfigure_inputs"] = list(f.reconfigure_inputs)
    if f.excitation:
        out["excitation"] = [{"input": e.input, "amplitude": e.amplitude,
                              "frequency_hz": e.frequency_hz} for e in f.excitation]
    e = f.estimator
    if e is None:
        return out
    est: dict[str, Any] = {"type": e.type.value, "feed": e.feed.value,
                           "loe_signal": e.loe_signal.value,
                           "input_delay_samples": ("auto" if e.input_delay_samples is None
                                                   else e.input_delay_samples)}
    if e.type is EstimatorType.TSKF:
        est.update(Q_x=list(e.Q_x), Q_f=list(e.Q_f), R=list(e.R), forgetting=e.forgetting)
    else:
        est.update(epsilon=list(e.epsilon), ma_length=e.ma_length, fft_length=e.fft_length,
                   min_amplitude=list(e.min_amplitude), bins=e.bins,
                   gain_correction=e.gain_correction,
                   lag_samples=(list(e.lag_samples) if isinstance(e.lag_samples, tuple)
                                else e.lag_samples),
                   update_order=e.update_order, others=e.others, readout=e.readout,
                   update_every=e.update_every)
        for key in ("Q_w", "R_v"):
            if getattr(e, key) is not None:
                est[key] = list(getattr(e, key))
        for key in ("L", "D"):
            if getattr(e, key) is not None:
                est[key] = [list(row) for row in getattr(e, key)]
    out["estimator"] = est
    return out


def _guidance(g: GuidanceSpec) -> dict[str, Any]:
    out: dict[str, Any] = {"trajectory": g.trajectory.value}
    if g.trajectory is TrajectoryKind.SEMI_HELIX:
        out.update(radius_m=g.radius_m, turn_angle_rad=g.turn_angle_rad, climb_m=g.climb_m,
                   turn=g.turn, step_rad=g.step_rad)
    elif g.trajectory is TrajectoryKind.SINGLE_WAYPOINT:
        out["offset_m"] = list(g.offset_m)
    else:
        out["waypoints_m"] = [list(p) for p in g.waypoints_m]
    for f in fields(g):
        if f.name not in _TRAJECTORY_FIELDS:
            out[f.name] = getattr(g, f.name)
    return out


_TRAJECTORY_FIELDS = ("trajectory", "radius_m", "turn_angle_rad", "climb_m", "turn", "step_rad",
                      "offset_m", "waypoints_m")


def _heading(h: HeadingLoopSpec) -> dict[str, Any]:
    return {"psi_setpoints": [[t, v] for t, v in h.psi_setpoints.steps], "k_p": h.k_p,
            "k_i": h.k_i, "k_d": h.k_d, "precompensator": h.precompensator,
            "phi_max_rad": h.phi_max_rad}


def _controller(c: ControllerSpec) -> dict[str, Any]:
    out: dict[str, Any] = {"name": c.name, "type": c.type.value, "dt_s": c.dt_s}
    for loop in c.loops:
        out[loop.loop.value] = _loop(loop)
    if c.limits:
        out["limits"] = _limits(c.limits)
    return out


def _limits(limits: tuple[ActuatorLimit, ...]) -> dict[str, Any]:
    return {lim.surface: {"min": lim.min, "max": lim.max, "rate_max_per_s": lim.rate_max_per_s}
            for lim in limits}


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """Return the scenario as a YAML-ready mapping with every default filled in."""
    out: dict[str, Any] = {
        "name": s.name,
        "description": s.description,
        "duration_s": s.duration_s,
        "seed": s.seed,
        "plant_dt_s": s.plant_dt_s,
        "plants": [p.value for p in s.plants],
    }
    if s.aircraft is not None:
        out["aircraft"] = {"type": s.aircraft.type.value,
                           "trim": {"altitude_m": s.aircraft.trim.altitude_m,
                                    "airspeed_mps": s.aircraft.trim.airspeed_mps}}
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
        out["guidance"] = _guidance(s.guidance)
    out["faults"] = [{"t_s": f.t_s, "surface": f.surface, "loe": f.loe} for f in s.faults]
    out["noise"] = {"measurement_std": dict(s.noise.measurement_std)}
    out["limits"] = _limits(s.limits)
    d = s.divergence
    out["divergence"] = {"min_alt_m": d.min_alt_m, "max_abs_alpha_rad": d.max_abs_alpha_rad,
                         "min_airspeed_mps": d.min_airspeed_mps,
                         "max_airspeed_mps": d.max_airspeed_mps}
    out["linear_plant"] = {"loe_applies_to": s.linear_plant.loe_applies_to}
    out["outputs"] = {"plots": s.outputs.plots, "settle_s": s.outputs.settle_s}
    return out


def dump_resolved(s: Scenario) -> str:
    """Return the resolved scenario as YAML text (keys in the documented order)."""
    header = "# Resolved scenario: every default filled in. Loads back to the same scenario.\n"
    return header + yaml.safe_dump(scenario_to_dict(s), sort_keys=False,
                                   default_flow_style=None, width=100)
