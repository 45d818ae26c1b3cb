"""Every JSBSim property flightsim reads or writes, declared once with its unit.

The rest of the code never spells a property string: it uses these declarations, and the JSBSim
adapter converts to SI with ``to_si``. All of them are checked against the loaded model's
property catalogue at load time, because JSBSim silently creates a property that does not exist.
"""

from __future__ import annotations

from dataclasses import dataclass

from flightsim.units import FT_TO_M


@dataclass(frozen=True)
class Prop:
    """A JSBSim property.

    Attributes
    ----------
    name
        Property path in the JSBSim tree.
    unit
        JSBSim's unit for it.
    to_si
        Factor from JSBSim's unit to SI (radians stay radians).
    description
        What it is.
    """

    name: str
    unit: str
    to_si: float
    description: str


def _p(name: str, unit: str, to_si: float, description: str) -> Prop:
    return Prop(name, unit, to_si, description)


# --- state read back each step (order matches flightsim.plants.base.AIRCRAFT_SIGNALS) -------------
STATE: tuple[Prop, ...] = (
    _p("velocities/vt-fps", "ft/s", FT_TO_M, "true airspeed V_T"),
    _p("aero/alpha-rad", "rad", 1.0, "angle of attack"),
    _p("aero/beta-rad", "rad", 1.0, "sideslip angle"),
    _p("velocities/p-rad_sec", "rad/s", 1.0, "body roll rate"),
    _p("velocities/q-rad_sec", "rad/s", 1.0, "body pitch rate"),
    _p("velocities/r-rad_sec", "rad/s", 1.0, "body yaw rate"),
    _p("attitude/phi-rad", "rad", 1.0, "roll angle"),
    _p("attitude/theta-rad", "rad", 1.0, "pitch angle"),
    _p("attitude/psi-rad", "rad", 1.0, "true heading"),
    _p("position/from-start-neu-n-ft", "ft", FT_TO_M, "north of the start point"),
    _p("position/from-start-neu-e-ft", "ft", FT_TO_M, "east of the start point"),
    _p("position/h-sl-ft", "ft", FT_TO_M, "altitude above sea level"),
)

# --- body-axis accelerations (trim residuals and linearisation) ------------------------------
ACCELERATIONS: tuple[Prop, ...] = (
    _p("accelerations/udot-ft_sec2", "ft/s2", FT_TO_M, "body x acceleration u-dot"),
    _p("accelerations/vdot-ft_sec2", "ft/s2", FT_TO_M, "body y acceleration v-dot"),
    _p("accelerations/wdot-ft_sec2", "ft/s2", FT_TO_M, "body z acceleration w-dot"),
    _p("accelerations/pdot-rad_sec2", "rad/s2", 1.0, "roll acceleration p-dot"),
    _p("accelerations/qdot-rad_sec2", "rad/s2", 1.0, "pitch acceleration q-dot"),
    _p("accelerations/rdot-rad_sec2", "rad/s2", 1.0, "yaw acceleration r-dot"),
)

# --- rates of the other states (linearisation) ----------------------------------------------
STATE_RATES: tuple[Prop, ...] = (
    _p("velocities/u-fps", "ft/s", FT_TO_M, "body x velocity u"),
    _p("velocities/v-fps", "ft/s", FT_TO_M, "body y velocity v"),
    _p("velocities/w-fps", "ft/s", FT_TO_M, "body z velocity w"),
    _p("velocities/phidot-rad_sec", "rad/s", 1.0, "Euler roll rate"),
    _p("velocities/thetadot-rad_sec", "rad/s", 1.0, "Euler pitch rate"),
    _p("velocities/psidot-rad_sec", "rad/s", 1.0, "Euler yaw rate"),
    _p("velocities/h-dot-fps", "ft/s", FT_TO_M, "climb rate"),
    _p("velocities/v-north-fps", "ft/s", FT_TO_M, "north velocity"),
    _p("velocities/v-east-fps", "ft/s", FT_TO_M, "east velocity"),
)

# --- initial conditions -----------------------------------------------------------------------
IC_ALTITUDE = _p("ic/h-sl-ft", "ft", FT_TO_M, "initial altitude above sea level")
IC_AIRSPEED = _p("ic/vt-fps", "ft/s", FT_TO_M, "initial true airspeed")
IC_ALPHA = _p("ic/alpha-rad", "rad", 1.0, "initial angle of attack")
IC_BETA = _p("ic/beta-rad", "rad", 1.0, "initial sideslip")
IC_PHI = _p("ic/phi-rad", "rad", 1.0, "initial roll angle")
IC_THETA = _p("ic/theta-rad", "rad", 1.0, "initial pitch angle")
IC_PSI = _p("ic/psi-true-rad", "rad", 1.0, "initial true heading")
IC_P = _p("ic/p-rad_sec", "rad/s", 1.0, "initial roll rate")
IC_Q = _p("ic/q-rad_sec", "rad/s", 1.0, "initial pitch rate")
IC_R = _p("ic/r-rad_sec", "rad/s", 1.0, "initial yaw rate")
IC_LAT = _p("ic/lat-geod-rad", "rad", 1.0, "initial geodetic latitude")
IC_LON = _p("ic/long-gc-rad", "rad", 1.0, "initial longitude")
IC_TERRAIN = _p("ic/terrain-elevation-ft", "ft", FT_TO_M, "terrain elevation")
IC_PROPERTIES: tuple[Prop, ...] = (
    IC_ALTITUDE, IC_AIRSPEED, IC_ALPHA, IC_BETA, IC_PHI, IC_THETA, IC_PSI, IC_P, IC_Q, IC_R,
    IC_LAT, IC_LON, IC_TERRAIN,
)

# --- the project's FCS (aircraft/f16/fcs.xml), per surface in F16_SURFACES order ------------
_SURFACE_UNITS = {"throttle": "norm", "elevator": "rad", "aileron": "rad", "rudder": "rad"}
COMMAND = {s: _p(f"fcs/cmd/{s}-{u}", u, 1.0, f"{s} command") for s, u in _SURFACE_UNITS.items()}
ACTUATOR = {s: _p(f"fcs/actuator/{s}-{u}", u, 1.0, f"{s} actuator position")
            for s, u in _SURFACE_UNITS.items()}
EFFECTIVENESS = {s: _p(f"fcs/effectiveness/{s}", "-", 1.0, f"{s} effectiveness (1 healthy)")
                 for s in _SURFACE_UNITS}

# --- engine, gear, fuel, simulation -----------------------------------------------------------
ENGINE_RUNNING = _p("propulsion/set-running", "-", 1.0, "start engines (-1: all)")
FUEL_FREEZE = _p("propulsion/fuel_freeze", "bool", 1.0, "hold fuel (constant mass)")
GEAR_CMD = _p("gear/gear-cmd-norm", "-", 1.0, "gear command (0 up)")
GEAR_POS = _p("gear/gear-pos-norm", "-", 1.0, "gear position (0 up)")
MASS = _p("inertia/mass-slugs", "slug", 14.593902937206364, "aircraft mass")

#: Everything the adapter touches, checked against the model's catalogue at load.
ALL: tuple[Prop, ...] = (
    STATE + ACCELERATIONS + STATE_RATES + IC_PROPERTIES
    + tuple(COMMAND.values()) + tuple(ACTUATOR.values()) + tuple(EFFECTIVENESS.values())
    + (ENGINE_RUNNING, FUEL_FREEZE, GEAR_CMD, GEAR_POS, MASS)
)
