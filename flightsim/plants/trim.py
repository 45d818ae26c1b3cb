"""Straight-and-level trim of the JSBSim F-16 (thesis §4.1.2) by the project's own solver.

Unknowns: angle of attack α, roll angle φ, throttle and the three surfaces, with zero sideslip
and θ = atan(cos φ tan α) so the flight path is level, on the requested heading. On JSBSim's
rotating Earth the Coriolis side force (≈ 0.016 m/s² at 152 m/s) needs either a little sideslip
or a little bank; the trim takes bank (φ ≈ 1.6e-3 rad) and keeps β = 0, because JSBSim's own
FGLinearization re-sets β in degrees as radians when it perturbs α (a bug that is harmless only
at β = 0), and it is the independent reference for the linearisation. Residuals: the six body-axis
accelerations u̇, v̇, ẇ, ṗ, q̇, ṙ evaluated by JSBSim without advancing time. A bounded
least-squares solve keeps every unknown inside its physical range (α inside the aerodynamic
tables, surfaces inside their position limits, throttle 0..1); a condition whose residual
cannot be driven to the tolerance inside those bounds is untrimmable and raises
:class:`flightsim.errors.TrimError` naming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import scipy.optimize

from flightsim.errors import TrimError
from flightsim.plants.base import F16_SURFACES

#: Residual tolerances the trim must meet: linear (m/s²) and angular (rad/s²) accelerations.
LINEAR_TOL_MPS2 = 1e-6
ANGULAR_TOL_RADPS2 = 1e-7

#: Aerodynamic-table range of α (the F-16 data run from −10° to 45°) and a sideslip bound.
ALPHA_RANGE_RAD = (math.radians(-10.0), math.radians(45.0))
PHI_RANGE_RAD = (math.radians(-10.0), math.radians(10.0))

#: Envelope checked before trimming: altitude (m) and true airspeed (m/s).
ALTITUDE_RANGE_M = (0.0, 15000.0)
AIRSPEED_RANGE_MPS = (60.0, 400.0)

_RESIDUAL_NAMES = ("udot_mps2", "vdot_mps2", "wdot_mps2", "pdot_radps2", "qdot_radps2",
                   "rdot_radps2")


class _Evaluator(Protocol):
    """What trim needs from a plant (implemented by :class:`~JSBSimPlant`)."""

    def derivatives(self, s: Any, u: np.ndarray) -> dict[str, float]:
        """Return the state derivatives at state ``s`` and inputs ``u``."""
        ...


@dataclass(frozen=True)
class TrimCondition:
    """A straight-and-level flight condition.

    Attributes
    ----------
    altitude_m
        Altitude above sea level, m (default 3048 m = 10,000 ft, thesis Table 5.2).
    airspeed_mps
        True airspeed, m/s (default 152.4 m/s = 500 ft/s).
    heading_rad
        True heading, rad (0 = north).
    """

    altitude_m: float = 3048.0
    airspeed_mps: float = 152.4
    heading_rad: float = 0.0

    def describe(self) -> str:
        """Return the condition in words, for messages."""
        return f"{self.altitude_m:g} m and {self.airspeed_mps:g} m/s"


@dataclass(frozen=True)
class TrimResult:
    """A trimmed straight-and-level flight condition.

    Attributes
    ----------
    condition
        What was asked for.
    alpha_rad, theta_rad, beta_rad, phi_rad
        Trim angle of attack, pitch (level flight path), sideslip (0) and roll (≈ 0), rad.
    inputs
        Absolute trim inputs in :data:`flightsim.plants.base.F16_SURFACES` order (throttle 0..1,
        surfaces rad).
    residuals
        Body-axis accelerations left at the trim point (m/s², rad/s²), keyed ``udot_mps2`` …
    iterations
        Residual evaluations the solver used.
    """

    condition: TrimCondition
    alpha_rad: float
    theta_rad: float
    beta_rad: float
    phi_rad: float
    inputs: np.ndarray
    residuals: dict[str, float] = field(default_factory=dict)
    iterations: int = 0

    def input(self, surface: str) -> float:
        """Return the trim value of one input by surface name."""
        return float(self.inputs[F16_SURFACES.index(surface)])

    def to_json(self) -> dict[str, Any]:
        """Return the trim point as a JSON-ready dict (the ``trim --json`` output)."""
        return {
            "altitude_m": self.condition.altitude_m,
            "airspeed_mps": self.condition.airspeed_mps,
            "heading_rad": self.condition.heading_rad,
            "alpha_rad": self.alpha_rad,
            "theta_rad": self.theta_rad,
            "beta_rad": self.beta_rad,
            "phi_rad": self.phi_rad,
            "throttle": self.input("throttle"),
            "elevator_rad": self.input("elevator"),
            "aileron_rad": self.input("aileron"),
            "rudder_rad": self.input("rudder"),
            "residuals": dict(self.residuals),
            "iterations": self.iterations,
        }


def level_theta_rad(alpha_rad: float, phi_rad: float) -> float:
    """Return the pitch angle that makes the flight path level at zero sideslip."""
    return math.atan(math.cos(phi_rad) * math.tan(alpha_rad))


def flight_state(condition: TrimCondition, alpha_rad: float, phi_rad: float) -> Any:
    """Return the plant state for a trim candidate (β = 0, level flight path, no rates)."""
    from flightsim.plants.jsbsim import FlightState  # the adapter is the jsbsim importer

    return FlightState(altitude_m=condition.altitude_m, airspeed_mps=condition.airspeed_mps,
                       alpha_rad=alpha_rad, phi_rad=phi_rad,
                       theta_rad=level_theta_rad(alpha_rad, phi_rad),
                       psi_rad=condition.heading_rad)


def _check_envelope(condition: TrimCondition) -> None:
    for value, (lo, hi), what in ((condition.altitude_m, ALTITUDE_RANGE_M, "altitude_m"),
                                  (condition.airspeed_mps, AIRSPEED_RANGE_MPS, "airspeed_mps")):
        if not (math.isfinite(value) and lo <= value <= hi):
            raise TrimError(f"cannot trim at {condition.describe()}: {what} = {value:g} is "
                            f"outside the envelope [{lo:g}, {hi:g}]")


def _bounds(limits: dict[str, tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    lo = [ALPHA_RANGE_RAD[0], PHI_RANGE_RAD[0]] + [limits[s][0] for s in F16_SURFACES]
    hi = [ALPHA_RANGE_RAD[1], PHI_RANGE_RAD[1]] + [limits[s][1] for s in F16_SURFACES]
    return np.array(lo), np.array(hi)


def trim(plant: _Evaluator, condition: TrimCondition,
         limits: dict[str, tuple[float, float]]) -> TrimResult:
    """Trim ``plant`` for straight-and-level flight at ``condition``.

    Parameters
    ----------
    plant
        An evaluator of state derivatives (the JSBSim plant).
    condition
        Altitude, airspeed and heading.
    limits
        Absolute position range per surface (throttle 0..1, surfaces rad).

    Returns
    -------
    TrimResult
        The trim point with its residual accelerations.

    Raises
    ------
    TrimError
        Outside the envelope, or when no trim meets the tolerances inside the bounds.
    """
    _check_envelope(condition)
    scale = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])  # rad/s² weigh 10× m/s²

    def residual(z: np.ndarray) -> np.ndarray:
        d = plant.derivatives(flight_state(condition, z[0], z[1]), z[2:])
        return np.array([d[n] for n in _RESIDUAL_NAMES]) * scale

    lo, hi = _bounds(limits)
    z0 = np.clip(np.array([0.05, 0.0, 0.5, -0.02, 0.0, 0.0]), lo, hi)
    sol = scipy.optimize.least_squares(residual, z0, bounds=(lo, hi), method="trf",
                                       x_scale=np.array([0.1, 0.1, 0.5, 0.1, 0.1, 0.1]),
                                       xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=400)
    res = residual(sol.x) / scale
    residuals = dict(zip(_RESIDUAL_NAMES, (float(r) for r in res), strict=True))
    if not (np.all(np.abs(res[:3]) < LINEAR_TOL_MPS2) and np.all(np.abs(res[3:])
                                                                  < ANGULAR_TOL_RADPS2)):
        raise TrimError(_failure_message(condition, sol.x, res, lo, hi))
    alpha, phi = float(sol.x[0]), float(sol.x[1])
    return TrimResult(condition=condition, alpha_rad=alpha, theta_rad=level_theta_rad(alpha, phi),
                      beta_rad=0.0, phi_rad=phi, inputs=np.array(sol.x[2:]),
                      residuals=residuals, iterations=int(sol.nfev))


def _failure_message(condition: TrimCondition, z: np.ndarray, res: np.ndarray,
                     lo: np.ndarray, hi: np.ndarray) -> str:
    names = ("alpha", "phi") + F16_SURFACES
    at_bound = [n for n, v, a, b in zip(names, z, lo, hi, strict=True)
                if min(v - a, b - v) < 1e-6 * max(1.0, b - a)]
    worst = int(np.argmax(np.abs(res) / np.array([LINEAR_TOL_MPS2] * 3 + [ANGULAR_TOL_RADPS2] * 3)))
    why = f"{_RESIDUAL_NAMES[worst]} = {res[worst]:.3g} remains"
    if at_bound:
        why += f" with {', '.join(at_bound)} at its limit"
    return f"cannot trim straight-and-level flight at {condition.describe()}: {why}"
