"""Numerical linearisation of the trimmed JSBSim F-16 by central differences.

The state is the physical rigid-body state ``x = [V_T α β p q r φ θ ψ h]`` (SI, radians) and
the input the absolute surface positions ``u = [δt δe δa δr]``; the Jacobians are taken with
JSBSim evaluating the derivatives at perturbed states without advancing time. The full model is
split into the decoupled longitudinal ``[V_T α θ q h]`` / ``[δt δe]`` and lateral
``[β φ p r ψ]`` / ``[δa δr]`` models (thesis §4.1.3–4.1.4, §4.2.6), and the size of the
neglected coupling blocks is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np

from flightsim.plants.base import F16_SURFACES
from flightsim.plants.models import LinearModel
from flightsim.plants.trim import TrimResult

#: Full-model state names, in Jacobian order.
FULL_STATES: tuple[str, ...] = ("airspeed_mps", "alpha_rad", "beta_rad", "p_radps", "q_radps",
                                "r_radps", "phi_rad", "theta_rad", "psi_rad", "alt_m")
LON_STATES: tuple[str, ...] = ("airspeed_mps", "alpha_rad", "theta_rad", "q_radps", "alt_m")
LAT_STATES: tuple[str, ...] = ("beta_rad", "phi_rad", "p_radps", "r_radps", "psi_rad")
LON_INPUTS: tuple[str, ...] = ("throttle", "elevator")
LAT_INPUTS: tuple[str, ...] = ("aileron", "rudder")
LON_CVS: tuple[str, ...] = ("airspeed_mps", "theta_rad")
LAT_CVS: tuple[str, ...] = ("beta_rad", "phi_rad")

#: Central-difference steps per state and input (SI, radians; throttle 0..1). Small enough to
#: stay inside one interval of the aerodynamic tables, large enough for double precision.
STATE_STEPS = np.array([0.05, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1.0])
INPUT_STEPS = np.array([1e-3, 1e-4, 1e-4, 1e-4])


class _Evaluator(Protocol):
    def derivatives(self, s: Any, u: np.ndarray) -> dict[str, float]: ...


@dataclass(frozen=True)
class Linearization:
    """The linearised F-16 about a trim point.

    Attributes
    ----------
    trim
        The trim point.
    full
        All ten states and four inputs.
    longitudinal, lateral
        The decoupled models.
    coupling
        Largest neglected coupling entries: ``A_lon_lat`` (lateral states into longitudinal
        rates), ``A_lat_lon``, ``B_lon_lat`` (lateral inputs into longitudinal rates),
        ``B_lat_lon``; each relative to the largest entry of the retained block it sits beside.
    """

    trim: TrimResult
    full: LinearModel
    longitudinal: LinearModel
    lateral: LinearModel
    coupling: dict[str, float]


def _rates(d: dict[str, float]) -> np.ndarray:
    """Map JSBSim's derivatives to the time derivative of :data:`FULL_STATES`."""
    u, v, w = d["u_mps"], d["v_mps"], d["w_mps"]
    ud, vd, wd = d["udot_mps2"], d["vdot_mps2"], d["wdot_mps2"]
    vt = math.sqrt(u * u + v * v + w * w)
    vt_dot = (u * ud + v * vd + w * wd) / vt
    alpha_dot = (u * wd - w * ud) / (u * u + w * w)
    beta_dot = (vd * vt - v * vt_dot) / (vt * math.sqrt(u * u + w * w))
    return np.array([vt_dot, alpha_dot, beta_dot, d["pdot_radps2"], d["qdot_radps2"],
                     d["rdot_radps2"], d["phidot_radps"], d["thetadot_radps"],
                     d["psidot_radps"], d["hdot_mps"]])


def _state(x: np.ndarray) -> Any:
    from flightsim.plants.jsbsim import FlightState  # the adapter is the jsbsim importer

    return FlightState(airspeed_mps=x[0], alpha_rad=x[1], beta_rad=x[2], p_radps=x[3],
                       q_radps=x[4], r_radps=x[5], phi_rad=x[6], theta_rad=x[7], psi_rad=x[8],
                       altitude_m=x[9])


def trim_state_vector(trim: TrimResult) -> np.ndarray:
    """Return the trim point as a :data:`FULL_STATES` vector."""
    c = trim.condition
    return np.array([c.airspeed_mps, trim.alpha_rad, trim.beta_rad, 0.0, 0.0, 0.0,
                     trim.phi_rad, trim.theta_rad, c.heading_rad, c.altitude_m])


def jacobians(plant: _Evaluator, x0: np.ndarray, u0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(A, B)``: central-difference Jacobians of the state rates at ``(x0, u0)``."""
    n, m = x0.size, u0.size
    A, B = np.zeros((n, n)), np.zeros((n, m))
    for j in range(n):
        dx = np.zeros(n)
        dx[j] = STATE_STEPS[j]
        plus = _rates(plant.derivatives(_state(x0 + dx), u0))
        minus = _rates(plant.derivatives(_state(x0 - dx), u0))
        A[:, j] = (plus - minus) / (2.0 * STATE_STEPS[j])
    for k in range(m):
        du = np.zeros(m)
        du[k] = INPUT_STEPS[k]
        plus = _rates(plant.derivatives(_state(x0), u0 + du))
        minus = _rates(plant.derivatives(_state(x0), u0 - du))
        B[:, k] = (plus - minus) / (2.0 * INPUT_STEPS[k])
    return A, B


def _submodel(full: LinearModel, name: str, states: tuple[str, ...], inputs: tuple[str, ...],
              cvs: tuple[str, ...], description: str) -> LinearModel:
    si = [full.states.index(s) for s in states]
    ui = [full.inputs.index(u) for u in inputs]
    n = len(states)
    H = np.zeros((len(cvs), n))
    for row, cv in enumerate(cvs):
        H[row, states.index(cv)] = 1.0
    return LinearModel(name=name, A=full.A[np.ix_(si, si)], B=full.B[np.ix_(si, ui)],
                       C=np.eye(n), H=H, states=states, inputs=inputs, outputs=states, cvs=cvs,
                       x0=full.x0[si], u0=full.u0[ui], description=description)


def _coupling(full: LinearModel) -> dict[str, float]:
    lon = [full.states.index(s) for s in LON_STATES]
    lat = [full.states.index(s) for s in LAT_STATES]
    ulon = [full.inputs.index(u) for u in LON_INPUTS]
    ulat = [full.inputs.index(u) for u in LAT_INPUTS]

    def rel(block: np.ndarray, kept: np.ndarray) -> float:
        return float(np.max(np.abs(block)) / max(np.max(np.abs(kept)), 1e-300))

    A, B = full.A, full.B
    return {
        "A_lon_lat": rel(A[np.ix_(lon, lat)], A[np.ix_(lon, lon)]),
        "A_lat_lon": rel(A[np.ix_(lat, lon)], A[np.ix_(lat, lat)]),
        "B_lon_lat": rel(B[np.ix_(lon, ulat)], B[np.ix_(lon, ulon)]),
        "B_lat_lon": rel(B[np.ix_(lat, ulon)], B[np.ix_(lat, ulat)]),
    }


def linearize(plant: _Evaluator, trim: TrimResult) -> Linearization:
    """Linearise ``plant`` about ``trim`` and decouple it.

    Parameters
    ----------
    plant
        An evaluator of state derivatives (the JSBSim plant).
    trim
        The trim point (from :func:`flightsim.plants.trim.trim` on the same plant).

    Returns
    -------
    Linearization
        Full, longitudinal and lateral models with the coupling sizes.
    """
    x0 = trim_state_vector(trim)
    A, B = jacobians(plant, x0, trim.inputs)
    c = trim.condition
    where = f"JSBSim F-16 (flightsim FCS) trimmed at {c.describe()}"
    full = LinearModel(name="jsbsim_f16_full", A=A, B=B, C=np.eye(A.shape[0]),
                       H=np.eye(A.shape[0]), states=FULL_STATES, inputs=F16_SURFACES,
                       outputs=FULL_STATES, cvs=FULL_STATES, x0=x0, u0=trim.inputs.copy(),
                       description=where)
    lon = _submodel(full, "jsbsim_f16_longitudinal", LON_STATES, LON_INPUTS, LON_CVS,
                    f"longitudinal part of the {where}")
    lat = _submodel(full, "jsbsim_f16_lateral", LAT_STATES, LAT_INPUTS, LAT_CVS,
                    f"lateral part of the {where}")
    return Linearization(trim=trim, full=full, longitudinal=lon, lateral=lat,
                         coupling=_coupling(full))


def without_integrators(model: LinearModel) -> LinearModel:
    """Drop the pure-integrator states ``alt_m`` / ``psi_rad`` (the thesis's §4.2.6 shape)."""
    keep = [i for i, s in enumerate(model.states) if s not in ("alt_m", "psi_rad")]
    states = tuple(model.states[i] for i in keep)
    cvs = tuple(cv for cv in model.cvs if cv in states)
    H = np.zeros((len(cvs), len(keep)))
    for row, cv in enumerate(cvs):
        H[row, states.index(cv)] = 1.0
    return replace(model, A=model.A[np.ix_(keep, keep)], B=model.B[keep], C=np.eye(len(keep)),
                   H=H, states=states, outputs=states, cvs=cvs, x0=model.x0[keep])
