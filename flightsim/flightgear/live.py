"""Watching a flight as it is flown: a FlightGear stream and real-time pacing (:class:`Live`).

``flightsim run FILE --flightgear HOST:PORT [--fg-rate HZ] [--realtime]`` and the API's
``live=Live(...)`` (:func:`flightsim.run`, :func:`flightsim.simulate`) hand a :class:`Live`
to every run; :meth:`Live.attach` sets it up on the run's plant:

* a JSBSim plant streams through JSBSim's own FLIGHTGEAR output
  (:meth:`flightsim.plants.jsbsim.JSBSimPlant.streaming`);
* any other aircraft plant (the linear one) is streamed by flightsim's own encoder
  (:mod:`flightsim.flightgear.frames`) from its signals, at the same rate;
* a plant without position and attitude signals (a thesis model) is not streamed (one note);
* with ``realtime`` the loop is held to wall-clock time (:mod:`flightsim.sim.realtime`).

The runs of a scenario are then flown one after another in one process (``jobs`` 1): one
stream at a time, each run starting again at the start point.
"""

from __future__ import annotations

import math
import socket
import sys
from dataclasses import dataclass

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.flightgear.fdm import encode
from flightsim.flightgear.frames import missing_columns, packets
from flightsim.plants.aircraft import AircraftData
from flightsim.plants.base import F16, Plant
from flightsim.plants.jsbsim import START_LAT_RAD, START_LON_RAD
from flightsim.sim.history import TimeHistory
from flightsim.sim.realtime import Pace, RealTimePacer

#: Packets per simulated second unless asked otherwise.
DEFAULT_RATE_HZ = 30.0


@dataclass(frozen=True)
class Endpoint:
    """Where packets go: a host and a UDP port.

    Attributes
    ----------
    host
        The host as given (a name or an address).
    port
        UDP port, 1..65535.
    """

    host: str
    port: int

    def __str__(self) -> str:
        return f"{self.host}:{self.port}"

    def address(self) -> str:
        """Return the host's IPv4 address (FlightsimError naming it when it does not resolve)."""
        try:
            info = socket.getaddrinfo(self.host, self.port, socket.AF_INET, socket.SOCK_DGRAM)
        except (socket.gaierror, UnicodeError) as exc:
            raise FlightsimError(f"FlightGear host {self.host!r} does not resolve to an IPv4 "
                                 f"address ({exc})") from None
        return str(info[0][4][0])


def parse_endpoint(text: str, what: str = "--flightgear") -> Endpoint:
    """Return the endpoint of ``HOST:PORT`` (FlightsimError naming ``what`` when malformed)."""
    host, sep, port_text = str(text).strip().rpartition(":")
    if not sep or not host:
        raise FlightsimError(f"{what}: expected HOST:PORT (e.g. 127.0.0.1:5550), got {text!r}")
    try:
        port = int(port_text)
    except ValueError:
        raise FlightsimError(f"{what}: the port must be a whole number 1..65535, got "
                             f"{port_text!r}") from None
    if not 1 <= port <= 65535:
        raise FlightsimError(f"{what}: the port must be 1..65535, got {port}")
    return Endpoint(host.strip("[]"), port)


def check_rate(rate_hz: float, what: str = "--fg-rate") -> float:
    """Return ``rate_hz`` if it is a finite number > 0 and at most 1000 (else FlightsimError)."""
    rate = float(rate_hz)
    if not (math.isfinite(rate) and 0.0 < rate <= 1000.0):
        raise FlightsimError(f"{what}: expected a rate in (0, 1000] Hz, got {rate_hz}")
    return rate


class UdpSender:
    """A UDP socket sending datagrams to one endpoint (its address resolved once)."""

    def __init__(self, endpoint: Endpoint) -> None:
        self.target = (endpoint.address(), endpoint.port)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def send(self, data: bytes) -> None:
        """Send one datagram; a receiver that is not there is no error (UDP, as JSBSim)."""
        try:
            self._sock.sendto(data, self.target)
        except ConnectionRefusedError:  # an ICMP "port unreachable" from an earlier packet
            pass

    def close(self) -> None:
        """Close the socket."""
        self._sock.close()


@dataclass(frozen=True)
class Live:
    """Options for watching flights live: a FlightGear stream, real-time pacing, or both.

    Attributes
    ----------
    flightgear
        ``"HOST:PORT"`` to stream FGNetFDM packets to over UDP (None: no stream).
    rate_hz
        Packets per simulated second (JSBSim sends every round(1 / (rate · dt)) frames).
    realtime
        Hold every flight to wall-clock time (also without a stream).
    """

    flightgear: str | None = None
    rate_hz: float = DEFAULT_RATE_HZ
    realtime: bool = False

    def __post_init__(self) -> None:
        if self.flightgear is not None:
            parse_endpoint(self.flightgear)
        check_rate(self.rate_hz)

    @property
    def endpoint(self) -> Endpoint | None:
        """The stream's endpoint (None without a stream)."""
        return None if self.flightgear is None else parse_endpoint(self.flightgear)

    def check(self) -> None:
        """Resolve the stream's host now (FlightsimError naming it when it does not)."""
        if self.endpoint is not None:
            self.endpoint.address()

    def attach(self, plant: Plant, run_name: str) -> tuple[Plant, Pace | None]:
        """Set the stream and the pacing up for a run on ``plant`` (at its trim point).

        Returns
        -------
        tuple
            The plant to fly (a JSBSim plant is replaced by one loaded with JSBSim's FlightGear
            output, :meth:`~flightsim.plants.jsbsim.JSBSimPlant.streaming`: the same flight),
            and the hook :func:`flightsim.sim.loop.fly` calls with the time of every plant step
            (None when there is nothing to do per step).
        """
        hooks: list[Pace] = []
        if self.realtime:
            hooks.append(RealTimePacer())
        endpoint = self.endpoint
        if endpoint is not None:
            streaming = getattr(plant, "streaming", None)
            if streaming is not None:
                plant = streaming(endpoint.address(), endpoint.port, self.rate_hz)
            elif missing_columns(plant.signal_names):
                print(f"note: {run_name}: not streamed to FlightGear (the plant has no "
                      f"{', '.join(missing_columns(plant.signal_names))})", file=sys.stderr)
            else:
                hooks.append(SignalStream(plant, UdpSender(endpoint), self.rate_hz))
        if not hooks:
            return plant, None
        return plant, hooks[0] if len(hooks) == 1 else _Both(hooks)


class _Both:
    """Call several hooks in turn (the pacer first: a packet goes out at its wall time)."""

    def __init__(self, hooks: list[Pace]) -> None:
        self.hooks = hooks

    def __call__(self, t_s: float) -> None:
        for hook in self.hooks:
            hook(t_s)


class SignalStream:
    """Stream a plant's signals as FGNetFDM packets every round(1 / (rate · dt)) plant steps.

    flightsim's own encoder, for plants without a FlightGear output of their own (the linear
    plant); the packets are those a replay of the run's CSV sends at the same rate.
    """

    def __init__(self, plant: Plant, sender: UdpSender, rate_hz: float) -> None:
        self.plant = plant
        self.sender = sender
        self.every = max(1, int(0.5 + 1.0 / (plant.dt_s * rate_hz)))
        self._start = (START_LAT_RAD, START_LON_RAD)
        aircraft = getattr(plant, "aircraft", None)  # LinearPlant.aircraft is a classmethod
        aircraft = aircraft if isinstance(aircraft, AircraftData) else F16
        self._scale = {s.name: s.full_deflection for s in aircraft.surfaces}
        self._names = (*plant.signal_names, *(f"pos_{s}" for s in plant.input_names))

    def __call__(self, t_s: float) -> None:
        """Send the plant's state at ``t_s`` when a packet is due."""
        k = int(round(t_s / self.plant.dt_s))
        if k % self.every:
            return
        values = np.concatenate([self.plant.signals(), self.plant.surface_positions()])
        row = TimeHistory(t_s=np.array([t_s]), names=self._names, data=values[None, :])
        self.sender.send(encode(packets(row, [0], *self._start, self._scale)[0]))
