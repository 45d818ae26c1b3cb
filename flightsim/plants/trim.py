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
:class:`flightsim.errors.TrimError` naming it. The bounds of α and φ, the initial guess, the
unknowns' scales and the envelope are the aircraft's data (``aircraft/<name>/aircraft.yaml``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import scipy.optimize

from flightsim.errors import TrimError
from flightsim.plants.aircraft import AircraftData, SurfaceData
from flightsim.plants.base import F16

#: Residual tolerances the trim must meet: linear (m/s²) and angular (rad/s²) accelerations.
LINEAR_TOL_MPS2 = 1e-6
ANGULAR_TOL_RADPS2 = 1e-7

#: The F-16's aerodynamic-table range of α (−10° to 45°) and its bank bound (±10°), rad.
ALPHA_RANGE_RAD: tuple[float, float] = F16.trim_unknown("alpha_rad").range
PHI_RANGE_RAD: tuple[float, float] = F16.trim_unknown("phi_rad").range

#: The F-16's envelope checked before trimming: altitude (m) and true airspeed (m/s).
ALTITUDE_RANGE_M: tuple[float, float] = F16.envelope.altitude_m
AIRSPEED_RANGE_MPS: tuple[float, float] = F16.envelope.airspeed_mps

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
        """Return the condition in words, for messages (the heading only when not 0)."""
        heading = f", heading {self.heading_rad:g} rad" if self.heading_rad else ""
        return f"{self.altitude_m:g} m and {self.airspeed_mps:g} m/s{heading}"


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
        Absolute trim inputs in ``input_names`` order (throttle 0..1, surfaces rad).
    residuals
        Body-axis accelerations left at the trim point (m/s², rad/s²), keyed ``udot_mps2`` …
    iterations
        Residual evaluations the solver used.
    aircraft
        The aircraft trimmed (default the F-16); its surfaces order ``inputs``.
    """

    condition: TrimCondition
    alpha_rad: float
    theta_rad: float
    beta_rad: float
    phi_rad: float
    inputs: np.ndarray
    residuals: dict[str, float] = field(default_factory=dict)
    iterations: int = 0
    aircraft: AircraftData = field(default=F16, repr=False)

    @property
    def input_names(self) -> tuple[str, ...]:
        """Return the surfaces in ``inputs`` order."""
        return self.aircraft.surface_names

    def input(self, surface: str) -> float:
        """Return the trim value of one input by surface name."""
        return float(self.inputs[self.input_names.index(surface)])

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
            **{_json_key(s): self.input(s.name) for s in self.aircraft.surfaces},
            "residuals": dict(self.residuals),
            "iterations": self.iterations,
        }


def _json_key(surface: SurfaceData) -> str:
    """Return the ``trim --json`` key of a surface: ``throttle`` (normalised), ``elevator_rad``."""
    return surface.name if surface.unit == "norm" else f"{surface.name}_{surface.unit}"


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


def _check_envelope(condition: TrimCondition, aircraft: AircraftData) -> None:
    env = aircraft.envelope
    if not math.isfinite(condition.heading_rad):
        raise TrimError(f"cannot trim at {condition.describe()}: heading_rad must be finite")
    for value, (lo, hi), what in ((condition.altitude_m, env.altitude_m, "altitude_m"),
                                  (condition.airspeed_mps, env.airspeed_mps, "airspeed_mps")):
        if not (math.isfinite(value) and lo <= value <= hi):
            raise TrimError(f"cannot trim at {condition.describe()}: {what} = {value:g} is "
                            f"outside the envelope [{lo:g}, {hi:g}]")


def _bounds(limits: dict[str, tuple[float, float]],
            aircraft: AircraftData) -> tuple[np.ndarray, np.ndarray]:
    names = aircraft.surface_names
    lo = [t.min for t in aircraft.trim] + [limits[s][0] for s in names]
    hi = [t.max for t in aircraft.trim] + [limits[s][1] for s in names]
    return np.array(lo), np.array(hi)


def trim(plant: _Evaluator, condition: TrimCondition,
         limits: dict[str, tuple[float, float]],
         aircraft: AircraftData | None = None) -> TrimResult:
    """Trim ``plant`` for straight-and-level flight at ``condition``.

    Parameters
    ----------
    plant
        An evaluator of state derivatives (the JSBSim plant).
    condition
        Altitude, airspeed and heading.
    limits
        Absolute position range per surface (throttle 0..1, surfaces rad).
    aircraft
        The aircraft's data (envelope, bounds of α and φ, initial guess, scales); default the
        F-16.

    Returns
    -------
    TrimResult
        The trim point with its residual accelerations.

    Raises
    ------
    TrimError
        Outside the envelope, or when no trim meets the tolerances inside the bounds.
    """
    aircraft = F16 if aircraft is None else aircraft
    _check_envelope(condition, aircraft)
    scale = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])  # rad/s² weigh 10× m/s²

    def residual(z: np.ndarray) -> np.ndarray:
        d = plant.derivatives(flight_state(condition, z[0], z[1]), z[2:])
        return np.array([d[n] for n in _RESIDUAL_NAMES]) * scale

    lo, hi = _bounds(limits, aircraft)
    guess = [t.guess for t in aircraft.trim] + [s.trim_guess for s in aircraft.surfaces]
    x_scale = [t.scale for t in aircraft.trim] + [s.trim_scale for s in aircraft.surfaces]
    z0 = np.clip(np.array(guess), lo, hi)
    sol = scipy.optimize.least_squares(residual, z0, bounds=(lo, hi), method="trf",
                                       x_scale=np.array(x_scale),
                                       xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=400)
    res = residual(sol.x) / scale
    residuals = dict(zip(_RESIDUAL_NAMES, (float(r) for r in res), strict=True))
    if not (np.all(np.abs(res[:3]) < LINEAR_TOL_MPS2) and np.all(np.abs(res[3:])
                                                                  < ANGULAR_TOL_RADPS2)):
        raise TrimError(_failure_message(condition, sol.x, res, lo, hi, aircraft))
    alpha, phi = float(sol.x[0]), float(sol.x[1])
    return TrimResult(condition=condition, alpha_rad=alpha, theta_rad=level_theta_rad(alpha, phi),
                      beta_rad=0.0, phi_rad=phi, inputs=np.array(sol.x[2:]),
                      residuals=residuals, iterations=int(sol.nfev), aircraft=aircraft)


def _failure_message(condition: TrimCondition, z: np.ndarray, res: np.ndarray,
                     lo: np.ndarray, hi: np.ndarray, aircraft: AircraftData) -> str:
    names = tuple(t.name.removesuffix("_rad") for t in aircraft.trim) + aircraft.surface_names
    at_bound = [n for n, v, a, b in zip(names, z, lo, hi, strict=True)
                if min(v - a, b - v) < 1e-6 * max(1.0, b - a)]
    worst = int(np.argmax(np.abs(res) / np.array([LINEAR_TOL_MPS2] * 3 + [ANGULAR_TOL_RADPS2] * 3)))
    why = f"{_RESIDUAL_NAMES[worst]} = {res[worst]:.3g} remains"
    if at_bound:
        why += f" with {', '.join(at_bound)} at its limit"
    return f"cannot trim straight-and-level flight at {condition.describe()}: {why}"
