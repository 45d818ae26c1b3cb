"""A plant that flies a linear model: the thesis's testbed, behind the :class:`Plant` interface.

The continuous deviation model ``x' = A x + B diag(e) (u - u0)`` is integrated exactly with a
zero-order hold at ``dt_s``: ``x[k+1] = Ad x[k] + Bd diag(e) (u[k] - u0)``, with ``Ad``, ``Bd``
computed once. By default the effectiveness ``e`` (1 healthy) scales the *deviation* of each input
from trim, as the thesis's ``B (I + diag f)`` does, so a faulty surface still holds the trim; ZOH
is linear in ``B``, hence the faulty discrete ``B`` is ``Bd diag(e)`` exactly. With
``loe_applies_to="absolute"`` it scales the absolute position instead, as the JSBSim FCS does
(``fcs/effectiveness/<s>`` multiplies the actuator position): the input the model sees is
``e u - u0 = e (u - u0) + (e - 1) u0``, so a fault also moves the trim.

The plant flies the inputs it is given, with no actuator, except for a surface held by
:meth:`LinearPlant.hold_surface` (stuck, hard-over): that one gets an actuator of its own, which
moves from its last position towards the held position at the aircraft data's
``rate_max_per_s`` (as JSBSim's rate-limited actuator does), whatever the command.

Two layouts:

* a thesis-model plant (:meth:`LinearPlant.from_model`): the signals are the model's states,
  ``x0 + x``, in the model's units;
* an aircraft plant (:meth:`LinearPlant.aircraft`) from a longitudinal and a lateral model in SI:
  the signals are :data:`flightsim.plants.base.AIRCRAFT_SIGNALS`, the inputs
  :data:`flightsim.plants.base.F16_SURFACES`, and the positions are integrated from the states (see
  :class:`AircraftKinematics`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg

from flightsim.plants.aircraft import AircraftData
from flightsim.plants.atmosphere import Atmosphere
from flightsim.plants.base import F16
from flightsim.plants.linear_air import LinearAir
from flightsim.plants.linearize import WindInputs
from flightsim.plants.models import DiscreteModel, LinearModel, zero_order_hold

#: States an aircraft plant needs from its longitudinal and lateral models (SI, radians): the
#: F-16's loop states without their pure integrators (``alt_m``, ``psi_rad`` are optional).
LON_STATES: tuple[str, ...] = F16.loop("longitudinal").core_states
LAT_STATES: tuple[str, ...] = F16.loop("lateral").core_states
LON_INPUTS: tuple[str, ...] = F16.loop("longitudinal").inputs
LAT_INPUTS: tuple[str, ...] = F16.loop("lateral").inputs

NoiseStd = float | Sequence[float] | np.ndarray | None
#: What a loss of effectiveness scales: the input's deviation from trim, or its absolute value.
LoeMode = Literal["deviation", "absolute"]


@dataclass(frozen=True)
class AircraftKinematics:
    """How an aircraft plant turns its linear states into the rigid-body signals.

    Built by :meth:`LinearPlant.aircraft`. Positions are integrated with the trapezoidal rule
    from the absolute states at the start and end of each step:
    ``north' = V cos(gamma) cos(psi)``, ``east' = V cos(gamma) sin(psi)``,
    ``alt' = V sin(gamma)``, with the wings-level flight-path angle ``gamma = theta - alpha``
    (the kinematics of the decoupled longitudinal model itself: the thesis's ``h' = V (theta -
    alpha)``). Without a ``psi_rad`` state the heading is integrated from
    ``psi' = r / cos(theta)``, the Euler kinematics ``(q sin(phi) + r cos(phi)) / cos(theta)``
    linearised about wings level, which is what a decoupled lateral model is consistent with (in a
    steady turn it gives ``r ~ g phi / V``, and ``q`` stays at trim). The heading is not wrapped.

    Attributes
    ----------
    index
        Index of each state name in the plant's combined state vector.
    alt0_m
        Altitude at reset in metres (integrated only when there is no ``alt_m`` state).
    psi0_rad
        Heading at reset in radians (used when there is no ``psi_rad`` state).
    """

    index: dict[str, int]
    alt0_m: float
    psi0_rad: float

    @property
    def has_alt(self) -> bool:
        """Whether altitude is a model state (else it is integrated)."""
        return "alt_m" in self.index

    @property
    def has_psi(self) -> bool:
        """Whether heading is a model state (else it is integrated)."""
        return "psi_rad" in self.index

    def heading_rate(self, x_abs: np.ndarray) -> float:
        """Return ``psi' = r / cos(theta)`` in rad/s at absolute state ``x_abs``."""
        return float(x_abs[self.index["r_radps"]] / np.cos(x_abs[self.index["theta_rad"]]))

    def rates(self, x_abs: np.ndarray, psi_rad: float) -> np.ndarray:
        """Return ``(north', east', alt', psi')`` in m/s and rad/s at absolute state ``x_abs``."""
        speed_mps = x_abs[self.index["airspeed_mps"]]
        gamma_rad = x_abs[self.index["theta_rad"]] - x_abs[self.index["alpha_rad"]]
        horizontal_mps = speed_mps * np.cos(gamma_rad)
        return np.array([
            horizontal_mps * np.cos(psi_rad),
            horizontal_mps * np.sin(psi_rad),
            speed_mps * np.sin(gamma_rad),
            self.heading_rate(x_abs),
        ])


class LinearPlant:
    """A linear model stepped exactly (ZOH) at ``dt_s``, with seeded noise and surface faults.

    Parameters
    ----------
    model
        Continuous deviation model about ``(model.x0, model.u0)``.
    dt_s
        Step in seconds.
    process_noise_std
        Standard deviation of the discrete process noise added to each state at every step, in
        the state's units (a scalar or one value per state); None for none.
    measurement_noise_std
        Standard deviation of the noise added to each signal (a scalar or one value per entry of
        ``signal_names``); drawn once per step, so :meth:`signals` is repeatable between steps.
    seed
        Seed of the plant's own ``numpy.random.default_rng``; :meth:`reset` re-seeds it.
    loe_applies_to
        ``"deviation"`` (thesis, default): effectiveness scales ``u - u0``; ``"absolute"``
        (JSBSim FCS): it scales ``u``.
    kinematics
        Set by :meth:`aircraft`; None for a thesis-model plant.
    aircraft
        The aircraft whose surfaces and signals an aircraft plant has (default the F-16's).
    wind
        The wind-input columns of the state (:mod:`flightsim.plants.linear_air`); None: the
        plant flies in still air only.
    """

    def __init__(
        self,
        model: LinearModel,
        dt_s: float,
        *,
        process_noise_std: NoiseStd = None,
        measurement_noise_std: NoiseStd = None,
        seed: int = 0,
        loe_applies_to: LoeMode = "deviation",
        kinematics: AircraftKinematics | None = None,
        aircraft: AircraftData | None = None,
        wind: WindInputs | None = None,
    ) -> None:
        if loe_applies_to not in ("deviation", "absolute"):
            raise ValueError(f"loe_applies_to must be 'deviation' or 'absolute', "
                             f"got {loe_applies_to!r}")
        self.loe_applies_to: LoeMode = loe_applies_to
        self.name = "linear"
        self.model = model
        self.discrete: DiscreteModel = model.discretize(dt_s)
        self.dt_s = float(dt_s)
        craft = aircraft if aircraft is not None else F16
        self.input_names: tuple[str, ...] = craft.surface_names if kinematics else model.inputs
        self.signal_names: tuple[str, ...] = craft.signals if kinematics else model.states
        self._kinematics = kinematics
        # Actuator data of the surfaces a fault may hold (aircraft plants only).
        self._actuators = {s.name: s for s in craft.surfaces} if kinematics else {}
        # The plant's inputs are input_names; _input_map[j] is the model input fed by input j.
        self._input_map = np.array([model.input_index(name) for name in self.input_names])
        self._process_std = _noise_vector(process_noise_std, model.n_states, "process_noise_std")
        self._measurement_std = _noise_vector(measurement_noise_std, len(self.signal_names),
                                              "measurement_noise_std")
        self._seed = seed
        self._wind = wind
        self._air: LinearAir | None = None
        self._gamma: np.ndarray | None = None  # ∫₀^dt e^{As} ds, on the first rate disturbance
        self.reset()

    @classmethod
    def from_model(cls, model: LinearModel, dt_s: float, *, process_noise_std: NoiseStd = None,
                   measurement_noise_std: NoiseStd = None, seed: int = 0,
                   loe_applies_to: LoeMode = "deviation") -> LinearPlant:
        """Return a thesis-model plant: ``signal_names`` and ``input_names`` are the model's."""
        return cls(model, dt_s, process_noise_std=process_noise_std,
                   measurement_noise_std=measurement_noise_std, seed=seed,
                   loe_applies_to=loe_applies_to)

    @classmethod
    def aircraft(cls, lon: LinearModel, lat: LinearModel, dt_s: float, *,
                 alt0_m: float | None = None, psi0_rad: float = 0.0,
                 process_noise_std: NoiseStd = None, measurement_noise_std: NoiseStd = None,
                 seed: int = 0, loe_applies_to: LoeMode = "deviation",
                 aircraft: AircraftData | None = None,
                 wind: WindInputs | None = None) -> LinearPlant:
        """Return an aircraft plant flying a longitudinal and a lateral model side by side.

        Parameters
        ----------
        lon
            SI model with states :data:`LON_STATES` (and optionally ``alt_m``) and inputs
            :data:`LON_INPUTS`; further states are carried but not output.
        lat
            SI model with states :data:`LAT_STATES` (and optionally ``psi_rad``) and inputs
            :data:`LAT_INPUTS`.
        dt_s
            Step in seconds.
        alt0_m
            Trim altitude in metres; required unless ``lon`` has an ``alt_m`` state.
        psi0_rad
            Initial heading in radians when ``lat`` has no ``psi_rad`` state.
        process_noise_std, measurement_noise_std, seed, loe_applies_to
            As for :class:`LinearPlant`; the combined state is ``lon.states + lat.states``.
        aircraft
            The aircraft whose surfaces and signals the plant has (default the F-16's).
        wind
            The wind-input columns of the full linearisation
            (:attr:`flightsim.plants.linearize.Linearization.wind`): the rows of the two
            models' states are used. None: still air only.
        """
        craft = aircraft if aircraft is not None else F16
        for model, loop in ((lon, "longitudinal"), (lat, "lateral")):
            _check_names(model, craft.loop(loop).core_states, craft.loop(loop).inputs, loop)
        states = lon.states + lat.states
        if "alt_m" in states:
            if alt0_m is not None:
                raise ValueError("alt0_m must be None when the longitudinal model has an alt_m "
                                 "state: its x0 sets the altitude")
            alt0_m = float(lon.x0[lon.state_index("alt_m")])
        elif alt0_m is None:
            raise ValueError("alt0_m is required: the longitudinal model has no alt_m state")
        model = LinearModel(
            name=f"{lon.name}+{lat.name}",
            A=scipy.linalg.block_diag(lon.A, lat.A),
            B=scipy.linalg.block_diag(lon.B, lat.B),
            C=np.eye(len(states)),
            H=np.zeros((0, len(states))),
            states=states,
            inputs=lon.inputs + lat.inputs,
            outputs=states,
            cvs=(),
            x0=np.concatenate([lon.x0, lat.x0]),
            u0=np.concatenate([lon.u0, lat.u0]),
            description=f"{lon.name} and {lat.name}, decoupled",
        )
        kinematics = AircraftKinematics(
            index={name: i for i, name in enumerate(states)},
            alt0_m=float(alt0_m),
            psi0_rad=float(psi0_rad),
        )
        return cls(model, dt_s, process_noise_std=process_noise_std,
                   measurement_noise_std=measurement_noise_std, seed=seed,
                   loe_applies_to=loe_applies_to, kinematics=kinematics, aircraft=aircraft,
                   wind=None if wind is None else wind.select(states))

    @property
    def input_latency_s(self) -> float:
        """Return 0: no latency beyond the zero-order hold."""
        return 0.0

    @property
    def time_s(self) -> float:
        """Simulated time since the last reset, seconds."""
        return self._steps * self.dt_s

    def reset(self, seed: int | None = None) -> None:
        """Return to trim (zero deviation) with healthy surfaces and a re-seeded RNG.

        Parameters
        ----------
        seed
            New seed for the noise; None re-uses the plant's seed (the same noise again).
        """
        if seed is not None:
            self._seed = seed
        self._rng = np.random.default_rng(self._seed)
        self._steps = 0
        self._x = np.zeros(self.model.n_states)
        self._u = self.trim_inputs()
        self._effectiveness = np.ones(len(self.input_names))
        self._b_discrete = self.discrete.B.copy()
        self._fault_offset = np.zeros(self.model.n_states)
        self._rate_offset = np.zeros(self.model.n_states)  # Γ d of the state-rate disturbance
        self._held: dict[int, float] = {}  # input index -> position its actuator drives to
        kin = self._kinematics
        # north_m, east_m, alt_m, psi_rad: the integrated kinematic signals.
        self._positions = np.array([0.0, 0.0, kin.alt0_m, kin.psi0_rad]) if kin else np.zeros(4)
        self._air_offset = np.zeros(self.model.n_states)
        if self._air is not None:
            self._air.reset()
            self._x = self._air.initial_state(self._heading_rad())
            self._air_offset = -self._x
        self._draw_measurement_noise()

    # --- the air ----------------------------------------------------------------------------
    @property
    def atmosphere(self) -> Atmosphere | None:
        """The air the flights are flown in (None: still air)."""
        return None if self._air is None else self._air.air

    def set_atmosphere(self, air: Atmosphere | None) -> None:
        """Fly in ``air`` from now on (None: still air) and return to the reset point in it.

        Raises
        ------
        ValueError
            When the plant has no wind-input columns (a thesis-model plant).
        """
        if air is None:
            self._air = None
        else:
            if self._wind is None or self._kinematics is None:
                raise ValueError(f"linear plant {self.model.name!r} has no wind inputs: only "
                                 "an aircraft plant from the JSBSim linearisation flies in wind")
            kin = self._kinematics
            self._air = LinearAir(air, self._wind, self.model.A, self.dt_s,
                                  float(self.model.x0[kin.index["airspeed_mps"]]), kin.alt0_m)
        self.reset()

    def wind_ned_mps(self) -> np.ndarray:
        """Return the last step's wind: steady + gusts + turbulence (north, east, down), m/s."""
        return np.zeros(3) if self._air is None else self._air.last_ned.copy()

    def _heading_rad(self) -> float:
        """Return the current heading, rad (aircraft plants)."""
        kin = self._kinematics
        assert kin is not None
        if kin.has_psi:
            i = kin.index["psi_rad"]
            return float(self.model.x0[i] + self._x[i])
        return float(self._positions[3])

    def step(self, u: np.ndarray) -> None:
        """Advance one ``dt_s`` with absolute inputs ``u`` (physical units, ``input_names`` order).

        Raises
        ------
        ValueError
            When ``u`` has the wrong length or holds NaN or Inf (position limits are not applied:
            the plant flies what it is given).
        """
        u_abs = np.asarray(u, dtype=float)
        if u_abs.shape != (len(self.input_names),):
            raise ValueError(f"u has shape {u_abs.shape}, expected ({len(self.input_names)},) "
                             f"for inputs {', '.join(self.input_names)}")
        if not np.isfinite(u_abs).all():  # one check a step; the names only when it fails
            bad = [name for name, value in zip(self.input_names, u_abs, strict=True)
                   if not np.isfinite(value)]
            raise ValueError(f"non-finite input for {', '.join(bad)}: {u_abs}")
        if self._held:
            u_abs = self._actuate_held(u_abs)
        du = np.empty(self.model.n_inputs)
        du[self._input_map] = u_abs - self.trim_inputs()
        x_next = (self.discrete.A @ self._x + self._b_discrete @ du + self._fault_offset
                  + self._rate_offset)
        wind_ned = None
        if self._air is not None:
            wind_ned = self._air.next_ned(self.time_s)
            wind = self._air.in_heading_axes(wind_ned, self._heading_rad())
            x_next = x_next + self._air.Ed @ wind
            offset_next = self._air.D @ wind
        if self._process_std is not None:
            x_next = x_next + self._process_std * self._rng.standard_normal(x_next.size)
        if self._kinematics is not None:
            if self._air is None:
                self._advance_positions(self.model.x0 + self._x, self.model.x0 + x_next)
            else:  # the air-relative velocity, carried by the wind
                self._advance_positions(self.model.x0 + self._x + self._air_offset,
                                        self.model.x0 + x_next + offset_next, wind_ned)
        if self._air is not None:
            self._air_offset = offset_next
        self._x = x_next
        self._u = u_abs.copy()
        self._steps += 1
        self._draw_measurement_noise()

    @property
    def state_names(self) -> tuple[str, ...]:
        """The model's states, in the order :meth:`set_state_rate_disturbance` takes them."""
        return self.model.states

    def set_state_rate_disturbance(self, rates: np.ndarray) -> None:
        """Add ``rates`` (n,) to the state derivatives from now on, held over each step.

        ``rates[i]`` is in state i's unit per second; the step integrates it exactly with
        the model (ZOH: ``x[k+1] += Γ d``, ``Γ = ∫₀^dt e^{As} ds``). Zeros remove it.
        """
        d = np.asarray(rates, dtype=float).reshape(self.model.n_states)
        if not np.all(np.isfinite(d)):
            raise ValueError(f"non-finite state-rate disturbance: {d}")
        if self._gamma is None:
            n = self.model.n_states
            self._gamma = zero_order_hold(self.model.A, np.eye(n), self.dt_s)[1]
        self._rate_offset = self._gamma @ d

    def signals(self) -> np.ndarray:
        """Return the absolute signals (plus measurement noise), ordered as ``signal_names``."""
        x_abs = self.model.x0 + self._x + self._air_offset
        kin = self._kinematics
        if kin is None:
            values = x_abs
        else:
            named = {name: x_abs[i] for name, i in kin.index.items()}
            named["north_m"], named["east_m"] = self._positions[0], self._positions[1]
            if not kin.has_alt:
                named["alt_m"] = self._positions[2]
            if not kin.has_psi:
                named["psi_rad"] = self._positions[3]
            values = np.array([named[name] for name in self.signal_names])
        return values + self._measurement_noise

    def deviation_state(self) -> np.ndarray:
        """Return the true (noise-free) state deviation ``x`` from ``model.x0``."""
        return self._x.copy()

    def surface_positions(self) -> np.ndarray:
        """Return the last applied absolute inputs: held surfaces where their actuator is."""
        return self._u.copy()

    def trim_inputs(self) -> np.ndarray:
        """Return the absolute trim inputs ``u0`` in ``input_names`` order."""
        return self.model.u0[self._input_map].copy()

    def set_effectiveness(self, surface: str, value: float) -> None:
        """Set a surface's effectiveness in [0, 1] (1 healthy; a LOE f is injected as 1 + f).

        Raises
        ------
        KeyError
            For an unknown surface (the message lists the valid ones).
        ValueError
            For a value outside [0, 1].
        """
        j = self._surface_index(surface)
        if not 0.0 <= value <= 1.0:
            raise ValueError(f"effectiveness of {surface!r} must be in [0, 1], got {value}")
        self._effectiveness[j] = float(value)
        scale = np.ones(self.model.n_inputs)
        scale[self._input_map] = self._effectiveness
        self._b_discrete = self.discrete.B * scale[None, :]
        if self.loe_applies_to == "absolute":  # Bd ((e - 1) u0): the trim input's lost part
            self._fault_offset = self.discrete.B @ ((scale - 1.0) * self.model.u0)

    def get_effectiveness(self, surface: str) -> float:
        """Return a surface's effectiveness (KeyError naming the valid surfaces if unknown)."""
        return float(self._effectiveness[self._surface_index(surface)])

    def hold_surface(self, surface: str, position: float) -> None:
        """Hold a surface at ``position``: its own actuator moves it there at its rate limit.

        From the next :meth:`step` the surface ignores the command (see
        :meth:`flightsim.plants.base.Plant.hold_surface`); :meth:`reset` releases it.

        Raises
        ------
        KeyError
            For an unknown surface.
        ValueError
            For a position outside the surface's limits, or a thesis-model plant (no actuator
            data: its inputs are not an aircraft's surfaces).
        """
        j = self._surface_index(surface)
        lo, hi = self.position_limits(surface)
        if not (np.isfinite(position) and lo <= position <= hi):
            raise ValueError(f"hold position of {surface} must be in [{lo}, {hi}], got {position}")
        self._held[j] = float(position)

    def position_limits(self, surface: str) -> tuple[float, float]:
        """Return the aircraft data's ``(min, max)`` of a surface (ValueError without data)."""
        self._surface_index(surface)
        if surface not in self._actuators:
            raise ValueError(f"the linear plant of model {self.model.name!r} has no actuator "
                             f"data for {surface!r}: only an aircraft plant can hold a surface")
        data = self._actuators[surface]
        return (data.min, data.max)

    def _actuate_held(self, u_abs: np.ndarray) -> np.ndarray:
        """Return ``u_abs`` with each held surface moved one rate-limited step to its hold."""
        u = u_abs.copy()
        for j, target in self._held.items():
            data = self._actuators[self.input_names[j]]
            previous, step = self._u[j], data.rate_max_per_s * self.dt_s
            delta = target - previous
            # JSBSim's FGActuator::RateLimit: a larger move is cut to the rate, else exact
            u[j] = (previous + step if delta > step else previous - step if delta < -step
                    else target)
        return u

    def _surface_index(self, surface: str) -> int:
        """Return the index of ``surface`` in ``input_names``."""
        try:
            return self.input_names.index(surface)
        except ValueError:
            raise KeyError(f"unknown surface {surface!r}; surfaces are "
                           f"{', '.join(self.input_names)}") from None

    def _advance_positions(self, x_start: np.ndarray, x_end: np.ndarray,
                           wind_ned_mps: np.ndarray | None = None) -> None:
        """Integrate north, east, altitude and heading over one step (trapezoidal rule).

        ``wind_ned_mps`` (held over the step) carries the aircraft besides its air-relative
        velocity; an ``alt_m`` state already holds the inertial climb rate.
        """
        kin = self._kinematics
        assert kin is not None
        if kin.has_psi:
            psi_start, psi_end = x_start[kin.index["psi_rad"]], x_end[kin.index["psi_rad"]]
        else:  # psi' does not depend on psi, so the trapezoidal heading is explicit
            psi_start = self._positions[3]
            psi_end = psi_start + 0.5 * self.dt_s * (kin.heading_rate(x_start)
                                                     + kin.heading_rate(x_end))
        rates = kin.rates(x_start, psi_start) + kin.rates(x_end, psi_end)
        self._positions = self._positions + 0.5 * self.dt_s * rates
        if wind_ned_mps is not None:
            self._positions[:2] += self.dt_s * wind_ned_mps[:2]
            if not kin.has_alt:
                self._positions[2] -= self.dt_s * wind_ned_mps[2]
        self._positions[3] = psi_end

    def _draw_measurement_noise(self) -> None:
        """Draw the measurement noise that :meth:`signals` adds until the next step."""
        if self._measurement_std is None:
            self._measurement_noise = np.zeros(len(self.signal_names))
        else:
            self._measurement_noise = (self._measurement_std
                                       * self._rng.standard_normal(len(self.signal_names)))


def _noise_vector(std: NoiseStd, size: int, label: str) -> np.ndarray | None:
    """Return ``std`` broadcast to ``size`` non-negative values, or None for no noise."""
    if std is None:
        return None
    try:
        values = np.broadcast_to(np.asarray(std, dtype=float), (size,)).copy()
    except ValueError:
        raise ValueError(f"{label} must be a scalar or {size} values, got {std}") from None
    if not np.all(np.isfinite(values)) or np.any(values < 0.0):
        raise ValueError(f"{label} must be finite and >= 0, got {std}")
    return values


def _check_names(model: LinearModel, states: tuple[str, ...], inputs: tuple[str, ...],
                 label: str) -> None:
    """Raise ValueError unless ``model`` has the ``states`` and exactly the ``inputs``."""
    missing = [name for name in states if name not in model.states]
    if missing:
        raise ValueError(f"{label} model {model.name!r} lacks state(s) {', '.join(missing)}; "
                         f"it has {', '.join(model.states)} (convert with library.to_si)")
    if set(model.inputs) != set(inputs):
        raise ValueError(f"{label} model {model.name!r} has inputs {', '.join(model.inputs)}, "
                         f"expected {', '.join(inputs)}")
