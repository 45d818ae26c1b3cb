"""The JSBSim plant: the one module of flightsim that imports jsbsim.

It loads the project's F-16 (:mod:`flightsim.plants.compose`; another aircraft given as its
:class:`~flightsim.plants.aircraft.AircraftData`) or, for benchmarks, the stock F-16, and
offers the :class:`flightsim.plants.base.Plant` interface in SI units and radians. For trim and
linearisation it also evaluates the state derivatives at an arbitrary state and input without
advancing time (:meth:`JSBSimPlant.derivatives`), and wraps JSBSim's own ``FGLinearization`` as
an independent reference (:meth:`JSBSimPlant.fg_linearization`).
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from flightsim.errors import FlightsimError, PropertyError
from flightsim.plants import properties as props
from flightsim.plants.aircraft import AircraftData
from flightsim.plants.atmosphere import TURB_TYPE, Atmosphere, wind_azimuth_rad
from flightsim.plants.base import F16
from flightsim.plants.compose import composed_aircraft_dir, model_name
from flightsim.plants.properties import Prop
from flightsim.units import FT_TO_M, M_TO_FT

#: Start point of every flight (geodetic latitude and longitude, rad). The exact place does not
#: matter for the dynamics; the terrain is at sea level.
START_LAT_RAD = math.radians(45.0)
START_LON_RAD = math.radians(-73.0)


@dataclass(frozen=True)
class FlightState:
    """A rigid-body state to initialise or evaluate the aircraft at (SI, radians).

    Attributes
    ----------
    altitude_m, airspeed_mps
        Altitude above sea level and true airspeed.
    alpha_rad, beta_rad
        Angle of attack and sideslip.
    phi_rad, theta_rad, psi_rad
        Euler angles.
    p_radps, q_radps, r_radps
        Body rates.
    """

    altitude_m: float
    airspeed_mps: float
    alpha_rad: float = 0.0
    beta_rad: float = 0.0
    phi_rad: float = 0.0
    theta_rad: float = 0.0
    psi_rad: float = 0.0
    p_radps: float = 0.0
    q_radps: float = 0.0
    r_radps: float = 0.0


def _new_fdm(dt_s: float, stock: bool, aircraft: AircraftData) -> Any:
    """Create an FGFDMExec with ``aircraft`` loaded at ``dt_s`` (dt is set before loading)."""
    root = Path(jsbsim.get_default_root_dir())
    os.environ.setdefault("JSBSIM_DEBUG", "0")  # no start-up banner on stdout
    fdm = jsbsim.FGFDMExec(str(root))
    fdm.set_debug_level(0)
    fdm.set_dt(dt_s)  # FCS components cache dt when the model loads
    if stock:
        ok = fdm.load_model(aircraft.airframe)
    else:
        fdm.set_aircraft_path(str(composed_aircraft_dir(root, aircraft)))
        fdm.set_engine_path(str(root / "engine"))
        fdm.set_systems_path(str(root / "systems"))
        ok = fdm.load_model(model_name(aircraft))
    if not ok:
        raise FlightsimError(f"jsbsim could not load the {'stock' if stock else 'flightsim'} "
                             f"{aircraft.name}")
    fdm.disable_output()
    return fdm


class _QuietSendErrors(jsbsim.FGLogger):
    """JSBSim's log with its UDP send errors dropped; every other record passed on.

    With no FlightGear listening yet, the kernel answers a datagram with "port unreachable"
    and JSBSim logs "Socket error in Send" for the next packet — dozens a second. A stream to
    a viewer that is not up yet is normal (UDP), so those lines are dropped.
    """

    def __init__(self, previous: Any) -> None:
        super().__init__()
        self.previous = previous
        self.level: Any = None
        self.parts: list[str] = []

    def set_level(self, level: Any) -> None:
        self.level, self.parts = level, []

    def file_location(self, filename: str, line: int) -> None:
        self.parts.append(f"{filename}:{line}: ")

    def message(self, message: str) -> None:
        self.parts.append(message)

    def format(self, format: Any) -> None:  # noqa: A002 (jsbsim's name)
        pass  # colours are dropped

    def flush(self) -> None:
        text = "".join(self.parts)
        if text.startswith("Socket error in Send"):
            return
        self.previous.set_level(self.level)
        self.previous.message(text)
        self.previous.flush()


_quiet_logger: _QuietSendErrors | None = None


def _quiet_send_errors() -> None:
    """Install :class:`_QuietSendErrors` once (JSBSim's logger is per process)."""
    global _quiet_logger
    if _quiet_logger is None:
        _quiet_logger = _QuietSendErrors(jsbsim.get_logger())
        jsbsim.set_logger(_quiet_logger)


def body_to_ned(phi: float, theta: float, psi: float) -> np.ndarray:
    """Return the rotation from body to north-east-down axes (3-2-1 Euler angles, rad).

    Also the FlightGear encoder's (:mod:`flightsim.flightgear.frames`): one copy.
    """
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    return np.array([
        [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
        [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
        [-st, sf * ct, cf * ct],
    ])


class JSBSimPlant:
    """JSBSim's nonlinear F-16 with the project's direct-surface FCS.

    Parameters
    ----------
    dt_s
        Integration step, seconds (fixed at load).
    stock
        Load JSBSim's stock F-16 with its fly-by-wire instead (benchmarks only: it has no
        surface commands or effectiveness properties, so only :meth:`run_steps` works).
    aircraft
        The aircraft's data (:func:`flightsim.plants.aircraft.load_aircraft`); default the F-16.
    flightgear
        ``(address, port, rate_hz)``: stream to FlightGear (see :meth:`streaming`); default
        no output at all.
    """

    name = "jsbsim"

    def __init__(self, dt_s: float = 0.01, *, stock: bool = False,
                 aircraft: AircraftData | None = None,
                 flightgear: tuple[str, int, float] | None = None) -> None:
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise FlightsimError(f"plant dt_s must be a positive number of seconds, got {dt_s}")
        self.aircraft = F16 if aircraft is None else aircraft
        self.input_names: tuple[str, ...] = self.aircraft.surface_names
        self.signal_names: tuple[str, ...] = self.aircraft.signals
        self.dt_s = float(dt_s)
        self.stock = stock
        self._fdm = _new_fdm(self.dt_s, stock, self.aircraft)
        self.flightgear_rate_hz: float | None = None  # packets per second JSBSim sends
        if flightgear is not None:
            self._add_flightgear_output(*flightgear)
        self._time0_s = 0.0
        self._initial: tuple[FlightState, np.ndarray] | None = None
        self._initial_effectiveness = dict.fromkeys(self.input_names, 1.0)
        self._u_trim = np.zeros(len(self.input_names))
        self._effectiveness = {s.name: props.effectiveness(s) for s in self.aircraft.surfaces}
        if not stock:
            self._check_catalogue()
            self._fdm[props.FUEL_FREEZE.name] = 1.0  # constant mass, like the linear model
            self._fdm[props.GEAR_CMD.name] = 0.0
        state = props.signal_properties(self.aircraft)
        self._state_nodes = [self._node(p.name) for p in state]
        self._state_scale = np.array([p.to_si for p in state])
        self._psi = self.signal_names.index("psi_rad") if "psi_rad" in self.signal_names else None
        surfaces = self.aircraft.surfaces if not stock else ()
        self._cmd_nodes = [self._node(props.command(s).name) for s in surfaces]
        self._actuator_nodes = [self._node(props.actuator(s).name) for s in surfaces]
        self._air: Atmosphere | None = None
        self._ic_moved = False  # an initial velocity was written (see _write_inertial_velocity)
        self._gust_nodes = [self._node(p.name) for p in props.GUST] if not stock else []
        self._total_wind_nodes = ([self._node(p.name) for p in props.TOTAL_WIND]
                                  if not stock else [])

    # --- property access --------------------------------------------------------------------
    def _check_catalogue(self) -> None:
        manager = self._fdm.get_property_manager()
        missing = [p.name for p in props.catalogue(self.aircraft) if not manager.hasNode(p.name)]
        if missing:
            raise PropertyError(f"the loaded {self.aircraft.name} lacks the properties "
                                f"{', '.join(missing)}")

    def _node(self, name: str) -> Any:
        node = self._fdm.get_property_manager().get_node(name, False)
        if node is None:
            raise PropertyError(f"JSBSim property {name!r} does not exist in the loaded model")
        return node

    def get_property(self, name: str) -> float:
        """Read a property by name, refusing names the model does not have.

        JSBSim would silently create a missing property; this raises
        :class:`flightsim.errors.PropertyError` instead.
        """
        return float(self._node(name).get_double_value())

    def set_property(self, name: str, value: float) -> None:
        """Write an existing property by name (a missing one raises PropertyError)."""
        self._node(name).set_double_value(float(value))

    # --- initial condition, derivatives -----------------------------------------------------
    def _write_ic(self, s: FlightState) -> None:
        values = {
            props.IC_TERRAIN: 0.0, props.IC_LAT: START_LAT_RAD, props.IC_LON: START_LON_RAD,
            props.IC_ALTITUDE: s.altitude_m * M_TO_FT, props.IC_AIRSPEED: s.airspeed_mps * M_TO_FT,
            props.IC_ALPHA: s.alpha_rad, props.IC_BETA: s.beta_rad, props.IC_PHI: s.phi_rad,
            props.IC_THETA: s.theta_rad, props.IC_PSI: s.psi_rad, props.IC_P: s.p_radps,
            props.IC_Q: s.q_radps, props.IC_R: s.r_radps,
        }
        for prop, value in values.items():
            self._fdm[prop.name] = value

    def _write_commands(self, u: Sequence[float]) -> None:
        for node, value in zip(self._cmd_nodes, u, strict=True):
            node.set_double_value(value)

    def _write_wind(self, wind: tuple[Prop, ...], ned_mps: Sequence[float] | np.ndarray
                    ) -> None:
        for prop, value in zip(wind, ned_mps, strict=True):
            self._fdm[prop.name] = float(value) * M_TO_FT

    def _write_air(self, wind_ned_mps: Sequence[float]) -> None:
        """Write a steady wind exactly, and the azimuth JSBSim aligns its turbulence with.

        run_ic derives the wind from the initial velocities with rounding (1e-13 ft/s), and
        FGWinds would take its turbulence azimuth from that noise: both are overwritten.
        """
        self._fdm[props.PSIW.name] = wind_azimuth_rad(wind_ned_mps)
        self._write_wind(props.WIND, wind_ned_mps)

    def _write_inertial_velocity(self, s: FlightState, wind_ned_mps: Sequence[float]) -> None:
        """Write the initial inertial velocity of ``s``'s air-relative one in a wind.

        JSBSim's IC keeps an implicit wind (air minus ground velocity) through every setter
        and has no writable vertical wind, so the ground velocity is written outright: the
        state run_ic builds is the attitude and this velocity.
        """
        ca, sa, cb, sb = (math.cos(s.alpha_rad), math.sin(s.alpha_rad), math.cos(s.beta_rad),
                          math.sin(s.beta_rad))
        body = s.airspeed_mps * np.array([ca * cb, sb, sa * cb])
        ned = body_to_ned(s.phi_rad, s.theta_rad, s.psi_rad) @ body + np.asarray(wind_ned_mps)
        self._write_wind(props.IC_VELOCITY, ned)
        self._ic_moved = True

    def _settle(self, s: FlightState, u: np.ndarray, *, ic_wind_ned_mps: Sequence[float] = (),
                wind_ned_mps: Sequence[float] = ()) -> None:
        """Put the model at state ``s`` with the surfaces at ``u``, without advancing time.

        With the trim status set, the actuators pass their commands through (no rate limit),
        the engine is initialised at the throttle's steady state, and a suspended-integration
        frame recomputes forces and accelerations for the state. ``ic_wind_ned_mps`` starts
        the aircraft in a steady wind with ``s``'s airspeed, α and β relative to the air;
        ``wind_ned_mps`` instead blows a wind onto the state ``s`` flown in still air (the
        inertial velocity kept: what the wind-input columns are the derivatives for).
        """
        self._write_ic(s)
        if len(ic_wind_ned_mps) or self._ic_moved:  # once moved, always written (the docstring)
            self._write_inertial_velocity(s, ic_wind_ned_mps or (0.0, 0.0, 0.0))
        self._write_commands(np.asarray(u, dtype=float).tolist())
        self._fdm[props.ENGINE_RUNNING.name] = -1
        self._fdm.set_trim_status(True)
        try:
            if not self._fdm.run_ic():
                raise FlightsimError("jsbsim run_ic failed")
            if len(wind_ned_mps) or self._ic_moved:  # run_ic set FGWinds from the IC's wind
                self._write_air(wind_ned_mps or ic_wind_ned_mps or (0.0, 0.0, 0.0))
            self._fdm.suspend_integration()
            self._fdm.run()
            self._fdm.resume_integration()
        finally:
            self._fdm.set_trim_status(False)

    def derivatives(self, s: FlightState, u: np.ndarray,
                    wind_ned_mps: Sequence[float] = ()) -> dict[str, float]:
        """Evaluate the aircraft's state derivatives at ``s`` and inputs ``u`` (SI, radians).

        Parameters
        ----------
        s, u
            The state (flown in still air: its velocity is the inertial one) and the inputs.
        wind_ned_mps
            A wind (north, east, down, m/s) blowing onto that state, the inertial velocity kept.

        Returns
        -------
        dict
            ``udot_mps2, vdot_mps2, wdot_mps2, pdot_radps2, qdot_radps2, rdot_radps2`` (body
            axes, of the inertial velocity), ``u_mps, v_mps, w_mps`` (inertial body
            velocities), ``phidot_radps, thetadot_radps, psidot_radps``, ``hdot_mps``, and the
            air-relative ``airspeed_mps, alpha_rad, beta_rad``.
        """
        self._settle(s, np.asarray(u, dtype=float), wind_ned_mps=wind_ned_mps)
        names = ("udot_mps2", "vdot_mps2", "wdot_mps2", "pdot_radps2", "qdot_radps2",
                 "rdot_radps2")
        out = {n: self._fdm[p.name] * p.to_si for n, p in zip(names, props.ACCELERATIONS,
                                                             strict=True)}
        rates = ("u_mps", "v_mps", "w_mps", "phidot_radps", "thetadot_radps", "psidot_radps",
                 "hdot_mps", "vnorth_mps", "veast_mps")
        out.update({n: self._fdm[p.name] * p.to_si for n, p in zip(rates, props.STATE_RATES,
                                                                  strict=True)})
        for name in ("airspeed_mps", "alpha_rad", "beta_rad"):
            prop = props.SIGNAL_PROPERTIES[name]
            out[name] = self._fdm[prop.name] * prop.to_si
        return out

    # --- Plant interface --------------------------------------------------------------------
    def initialize(self, s: FlightState, u: np.ndarray) -> None:
        """Set the reset point to state ``s`` with inputs ``u`` and go there.

        The effectiveness in force now is part of the reset point (1.0 unless a test trims a
        damaged aircraft on purpose). The stock F-16 ignores ``u`` and trims itself with
        JSBSim's ``do_trim`` (its fly-by-wire takes normalised pilot commands).
        """
        self._initial = (s, np.array(u, dtype=float))
        self._u_trim = np.array(u, dtype=float)
        if not self.stock:
            self._initial_effectiveness = {k: self.get_effectiveness(k) for k in self.input_names}
        self.reset()

    def fresh(self) -> JSBSimPlant:
        """Return a newly loaded plant at this one's reset point, in still air.

        JSBSim's reset (``run_ic``) leaves some internal state of the previous flight behind,
        so a run after :meth:`reset` differs from the same run on a plant just loaded by about
        1e-11: a run's bytes would depend on what its process flew before (and so on
        ``--jobs``). A run flown on ``fresh()`` does not.
        """
        if self._initial is None:
            raise FlightsimError("JSBSimPlant.fresh before initialize: trim the plant first")
        plant = JSBSimPlant(self.dt_s, stock=self.stock, aircraft=self.aircraft)
        plant.initialize(*self._initial)
        return plant

    def reset(self) -> None:
        """Return to the initial condition given to :meth:`initialize`.

        Faults injected since are undone: each effectiveness returns to its value at
        :meth:`initialize` (healthy, 1.0, in normal use), and held surfaces are released.
        """
        if self._initial is None:
            raise FlightsimError("JSBSimPlant.reset before initialize: trim the plant first")
        if self.stock:
            self._write_ic(self._initial[0])
            self._fdm[props.ENGINE_RUNNING.name] = -1
            self._fdm.run_ic()
            self._fdm.do_trim(1)
        else:
            for surface, value in self._initial_effectiveness.items():
                self.set_effectiveness(surface, value)
            for s in self.aircraft.surfaces:
                self._fdm[props.override(s).name] = 0.0
            if self._air is None:
                self._settle(*self._initial)
            else:
                self._settle_in(self._air)
        self._time0_s = float(self._fdm.get_sim_time())

    # --- the air ----------------------------------------------------------------------------
    @property
    def atmosphere(self) -> Atmosphere | None:
        """The air the flights are flown in (None: still air, as JSBSim starts)."""
        return self._air

    def set_atmosphere(self, air: Atmosphere | None) -> None:
        """Fly in ``air`` from now on (None: still air) and return to the reset point in it.

        The flight starts trimmed in the steady wind (airspeed, α, β relative to the air);
        JSBSim's turbulence is switched on with its generator seeded from ``air.seed`` at every
        reset, so a run's turbulence does not depend on what was flown before.
        """
        if self.stock:
            raise FlightsimError("the stock F-16 flies in still air only")
        if air is None and self._air is not None:  # still air again (the wind: _settle)
            self._write_wind(props.GUST, (0.0, 0.0, 0.0))
            self._fdm[props.TURB_SEVERITY.name] = 0
        self._air = air
        self.reset()

    def _settle_in(self, air: Atmosphere) -> None:
        """Reset into ``air``: FGWinds' filters re-initialised, then seeded and switched on."""
        self._fdm[props.TURB_SEVERITY.name] = 0  # off while settling (a frame of dt 0)
        self._fdm.reset_to_initial_conditions(0)  # InitModel: the turbulence filters at rest
        assert self._initial is not None
        self._settle(*self._initial, ic_wind_ned_mps=air.wind_ned_mps)
        self._write_wind(props.GUST, air.gust_ned(0.0))
        turb = air.turbulence
        if turb is not None:
            self._fdm[props.TURB_TYPE.name] = TURB_TYPE[turb.model]
            self._fdm[props.TURB_W20.name] = turb.windspeed_20ft_mps * M_TO_FT
            self._fdm[props.TURB_SEVERITY.name] = turb.poe_index
        self._fdm[props.RANDOM_SEED.name] = air.turbulence_seed()

    def wind_ned_mps(self) -> np.ndarray:
        """Return the last frame's wind: steady + gusts + turbulence (north, east, down), m/s."""
        return np.array([n.get_double_value() for n in self._total_wind_nodes]) * FT_TO_M

    @property
    def input_latency_s(self) -> float:
        """Return one frame, seconds.

        JSBSim's Propagate integrates the previous frame's derivatives, so a new input first
        moves the rates a step later than a zero-order-hold model (the doublet test).
        """
        return self.dt_s

    @property
    def time_s(self) -> float:
        """Simulated time since the last reset, seconds."""
        return float(self._fdm.get_sim_time()) - self._time0_s

    def step(self, u: np.ndarray) -> None:
        """Advance one ``dt_s`` with absolute commands ``u`` (throttle 0..1, surfaces rad)."""
        u = np.asarray(u, dtype=float)
        values = u.tolist() if u.ndim == 1 else []  # Python floats: one conversion for all
        if len(values) != len(self.input_names) or not all(map(math.isfinite, values)):
            raise ValueError(f"plant input must be {len(self.input_names)} finite values "
                             f"{self.input_names}, got {u}")
        self._write_commands(values)
        if self._air is not None and self._air.gusts:
            gust = self._air.gust_ned(self.time_s) * M_TO_FT
            for node, value in zip(self._gust_nodes, gust, strict=True):
                node.set_double_value(float(value))
        if not self._fdm.run():
            raise FlightsimError(f"jsbsim stopped at t = {self.time_s:.2f} s")

    def run_steps(self, n: int) -> None:
        """Advance ``n`` steps with the commands unchanged (benchmarks)."""
        run = self._fdm.run
        for _ in range(n):
            run()

    def signals(self) -> np.ndarray:
        """Return the state in ``signal_names`` order (SI, radians)."""
        out = np.array([node.get_double_value() for node in self._state_nodes])
        out *= self._state_scale
        if self._psi is not None:
            # JSBSim reports ψ in 0..2π; the exact IEEE remainder keeps the adapter's bits (the
            # loop's wrap, controllers.angles.wrap_angle, differs from it by rounding only)
            out[self._psi] = math.remainder(out[self._psi], 2.0 * math.pi)
        return out

    def surface_positions(self) -> np.ndarray:
        """Return the actuator positions (throttle 0..1, surfaces rad), before effectiveness."""
        return np.array([node.get_double_value() for node in self._actuator_nodes])

    def trim_inputs(self) -> np.ndarray:
        """Return the inputs given to :meth:`initialize` (the trim inputs)."""
        return self._u_trim.copy()

    def set_effectiveness(self, surface: str, value: float) -> None:
        """Set ``fcs/effectiveness/<surface>`` (1.0 healthy; a LOE f is 1 + f)."""
        if surface not in self._effectiveness:
            raise KeyError(f"unknown surface {surface!r}; surfaces are "
                           f"{', '.join(self.input_names)}")
        if not (math.isfinite(value) and 0.0 <= value <= 1.0):
            raise ValueError(f"effectiveness of {surface} must be in [0, 1], got {value}")
        self._fdm[self._effectiveness[surface].name] = float(value)

    def get_effectiveness(self, surface: str) -> float:
        """Return ``fcs/effectiveness/<surface>``."""
        if surface not in self._effectiveness:
            raise KeyError(f"unknown surface {surface!r}; surfaces are "
                           f"{', '.join(self.input_names)}")
        return float(self._fdm[self._effectiveness[surface].name])

    def hold_surface(self, surface: str, position: float) -> None:
        """Hold a surface: ``fcs/override-position/<s>-<u>`` feeds its actuator, not the command.

        The FCS's actuator drives it there at its rate limit (see
        :meth:`flightsim.plants.base.Plant.hold_surface`); KeyError for an unknown surface,
        ValueError for a position outside the actuator's clip.
        """
        data = self.aircraft.surface(surface)
        lo, hi = self.position_limits(surface)
        if not (math.isfinite(position) and lo <= position <= hi):
            raise ValueError(f"hold position of {surface} must be in [{lo}, {hi}], got {position}")
        self._fdm[props.override_position(data).name] = float(position)
        self._fdm[props.override(data).name] = 1.0

    def position_limits(self, surface: str) -> tuple[float, float]:
        """Return the actuator's clip ``(min, max)`` (the aircraft data's; KeyError if unknown)."""
        data = self.aircraft.surface(surface)
        return (data.min, data.max)

    # --- JSBSim's own FlightGear output ---------------------------------------------------------
    def streaming(self, address: str, port: int, rate_hz: float) -> JSBSimPlant:
        """Return a newly loaded plant like :meth:`fresh` (in this one's air) that streams.

        It sends JSBSim's own FGNetFDM packets (its FLIGHTGEAR output) to ``address:port``
        over UDP, ``rate_hz`` per simulated second (JSBSim sends every round(1 / (rate · dt))
        frames). The output is added before the model is first initialised (JSBSim opens its
        socket then), so the new plant goes through the same initialisations as this one and
        flies the same flight to the bit. The packets carry the simulated time in ms in
        ``cur_time`` (the directive's ``<time type="simulation">``; FlightGear ignores it).

        Parameters
        ----------
        address
            A numeric IPv4 address (the caller resolves names).
        port
            UDP port, 1..65535.
        rate_hz
            Packets per simulated second, 0 < rate ≤ min(1000, 1 / ``dt_s``).
        """
        if self._initial is None:
            raise FlightsimError("JSBSimPlant.streaming before initialize: trim the plant first")
        plant = JSBSimPlant(self.dt_s, stock=self.stock, aircraft=self.aircraft,
                            flightgear=(address, port, rate_hz))
        plant.initialize(*self._initial)
        if self._air is not None:
            plant.set_atmosphere(self._air)
        return plant

    def _add_flightgear_output(self, address: str, port: int, rate_hz: float) -> None:
        """Give JSBSim an output directive of type FLIGHTGEAR (written to a temporary file)."""
        frames = int(0.5 + 1.0 / (self.dt_s * rate_hz)) if rate_hz > 0.0 else 0
        if not (math.isfinite(rate_hz) and frames >= 1 and rate_hz <= 1000.0):
            raise FlightsimError(f"FlightGear rate must be a number in (0, "
                                 f"{min(1000.0, 1.0 / self.dt_s):g}] Hz, got {rate_hz}")
        directive = (f'<?xml version="1.0"?>\n<output name="{address}" type="FLIGHTGEAR" '
                     f'protocol="UDP" port="{int(port)}" rate="{rate_hz!r}">\n'
                     '  <time type="simulation" resolution="0.001"/>\n</output>\n')
        with tempfile.TemporaryDirectory(prefix="flightsim-fg-") as folder:
            path = Path(folder) / "flightgear.xml"
            path.write_text(directive, encoding="utf-8")
            if not self._fdm.set_output_directive(str(path)):
                raise FlightsimError(f"jsbsim refused the FlightGear output to {address}:{port}")
        _quiet_send_errors()
        self._fdm.enable_output()
        self.flightgear_rate_hz = 1.0 / (frames * self.dt_s)

    # --- JSBSim's own linearisation (independent reference) ---------------------------------
    def fg_linearization(self) -> dict[str, Any]:
        """Run ``jsbsim.FGLinearization`` about the current initial condition.

        Returns
        -------
        dict
            ``A``, ``B`` (numpy arrays in JSBSim's units), ``x_names``, ``u_names``,
            ``x_units``, ``u_units`` as JSBSim reports them. JSBSim leaves dt at 0 afterwards;
            it is restored here and the plant is reset.
        """
        if self._initial is None:
            raise FlightsimError("fg_linearization needs an initialised (trimmed) plant")
        self._settle(*self._initial)
        lin = jsbsim.FGLinearization(self._fdm)
        result = {
            "A": np.array(lin.system_matrix), "B": np.array(lin.input_matrix),
            "x_names": tuple(lin.x_names), "u_names": tuple(lin.u_names),
            "x_units": tuple(lin.x_units), "u_units": tuple(lin.u_units),
        }
        self._fdm.set_dt(self.dt_s)
        self.reset()
        return result
