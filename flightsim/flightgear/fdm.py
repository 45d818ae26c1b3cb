"""FlightGear's FGNetFDM packet, version 24: what ``--native-fdm=socket,in,...`` reads.

The layout is FlightGear's ``net_fdm.hxx`` (``FG_NET_FDM_VERSION = 24``), the one JSBSim's
``FGOutputFG`` sends since jsbsim 1.3.0 (1.2.x sent version 25): fixed-size fields in network
byte order (big-endian), 408 bytes, no padding beyond the explicit word after ``version``.
One table, :data:`FIELDS`, gives the order, type and count of every field; :func:`encode` and
:func:`decode` both walk it (the tests check the decoder on JSBSim's own packets, so a wrong
entry fails there). The units are FGNetFDM's own and are in the field names: angles in
radians, geodetic position in radians and metres, velocities in ft/s, calibrated airspeed in
knots, surfaces normalised to -1..1.
"""

from __future__ import annotations

import struct
from dataclasses import astuple, dataclass, field

#: The packet version this module reads and writes.
FDM_VERSION = 24

#: The array sizes of version 24 (net_fdm.hxx's FG_MAX_ENGINES, FG_MAX_TANKS, FG_MAX_WHEELS).
MAX_ENGINES, MAX_TANKS, MAX_WHEELS = 4, 4, 3

#: Every field in packet order: name, struct code (I uint32, i int32, f float32, d float64)
#: and count (arrays are tuples of that length).
FIELDS: tuple[tuple[str, str, int], ...] = (
    ("version", "I", 1), ("padding", "I", 1),
    ("longitude_rad", "d", 1), ("latitude_rad", "d", 1), ("altitude_m", "d", 1),
    ("agl_m", "f", 1), ("phi_rad", "f", 1), ("theta_rad", "f", 1), ("psi_rad", "f", 1),
    ("alpha_rad", "f", 1), ("beta_rad", "f", 1),
    ("phidot_radps", "f", 1), ("thetadot_radps", "f", 1), ("psidot_radps", "f", 1),
    ("vcas_kt", "f", 1), ("climb_rate_fps", "f", 1),
    ("v_north_fps", "f", 1), ("v_east_fps", "f", 1), ("v_down_fps", "f", 1),
    ("v_body_u_fps", "f", 1), ("v_body_v_fps", "f", 1), ("v_body_w_fps", "f", 1),
    ("a_x_pilot_fps2", "f", 1), ("a_y_pilot_fps2", "f", 1), ("a_z_pilot_fps2", "f", 1),
    ("stall_warning", "f", 1), ("slip_deg", "f", 1),
    ("num_engines", "I", 1), ("eng_state", "I", MAX_ENGINES), ("rpm", "f", MAX_ENGINES),
    ("fuel_flow_gph", "f", MAX_ENGINES), ("fuel_px_psi", "f", MAX_ENGINES),
    ("egt_degf", "f", MAX_ENGINES), ("cht_degf", "f", MAX_ENGINES),
    ("mp_osi", "f", MAX_ENGINES), ("tit", "f", MAX_ENGINES),
    ("oil_temp_degf", "f", MAX_ENGINES), ("oil_px_psi", "f", MAX_ENGINES),
    ("num_tanks", "I", 1), ("fuel_quantity", "f", MAX_TANKS),
    ("num_wheels", "I", 1), ("wow", "I", MAX_WHEELS), ("gear_pos", "f", MAX_WHEELS),
    ("gear_steer", "f", MAX_WHEELS), ("gear_compression", "f", MAX_WHEELS),
    ("cur_time", "I", 1), ("warp_s", "i", 1), ("visibility_m", "f", 1),
    ("elevator_norm", "f", 1), ("elevator_trim_tab_norm", "f", 1),
    ("left_flap_norm", "f", 1), ("right_flap_norm", "f", 1),
    ("left_aileron_norm", "f", 1), ("right_aileron_norm", "f", 1),
    ("rudder_norm", "f", 1), ("nose_wheel_norm", "f", 1),
    ("speedbrake_norm", "f", 1), ("spoilers_norm", "f", 1),
)

_STRUCT = struct.Struct("!" + "".join(f"{n}{code}" if n > 1 else code
                                      for _, code, n in FIELDS))

#: Bytes in one packet (408).
PACKET_SIZE = _STRUCT.size


def _zeros(n: int) -> tuple[float, ...]:
    return (0.0,) * n


@dataclass(frozen=True)
class FdmPacket:
    """One FGNetFDM packet (version 24); field names carry the units FGNetFDM uses.

    Attributes
    ----------
    longitude_rad, latitude_rad, altitude_m
        Geodetic position (WGS84), altitude above sea level.
    phi_rad, theta_rad, psi_rad
        Roll, pitch and true heading (FlightGear takes ψ in 0..2π or -π..π alike).
    alpha_rad, beta_rad
        Angle of attack and sideslip.
    phidot_radps, thetadot_radps, psidot_radps
        Euler angle rates (not body rates).
    vcas_kt
        Calibrated airspeed, knots (what FlightGear's airspeed indicator shows).
    climb_rate_fps, v_north_fps, v_east_fps, v_down_fps
        Rate of climb and the velocity in north-east-down axes, ft/s.
    v_body_u_fps, v_body_v_fps, v_body_w_fps
        The velocity in body axes, ft/s.
    cur_time
        A time stamp (FlightGear ignores it; flightsim sends the simulated time in ms).
    elevator_norm, left_aileron_norm, right_aileron_norm, rudder_norm
        Surface positions, normalised by their full deflection.
    (the others)
        As in FlightGear's net_fdm.hxx; zero unless set.
    """

    version: int = FDM_VERSION
    padding: int = 0
    longitude_rad: float = 0.0
    latitude_rad: float = 0.0
    altitude_m: float = 0.0
    agl_m: float = 0.0
    phi_rad: float = 0.0
    theta_rad: float = 0.0
    psi_rad: float = 0.0
    alpha_rad: float = 0.0
    beta_rad: float = 0.0
    phidot_radps: float = 0.0
    thetadot_radps: float = 0.0
    psidot_radps: float = 0.0
    vcas_kt: float = 0.0
    climb_rate_fps: float = 0.0
    v_north_fps: float = 0.0
    v_east_fps: float = 0.0
    v_down_fps: float = 0.0
    v_body_u_fps: float = 0.0
    v_body_v_fps: float = 0.0
    v_body_w_fps: float = 0.0
    a_x_pilot_fps2: float = 0.0
    a_y_pilot_fps2: float = 0.0
    a_z_pilot_fps2: float = 0.0
    stall_warning: float = 0.0
    slip_deg: float = 0.0
    num_engines: int = 0
    eng_state: tuple[int, ...] = (0,) * MAX_ENGINES
    rpm: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    fuel_flow_gph: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    fuel_px_psi: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    egt_degf: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    cht_degf: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    mp_osi: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    tit: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    oil_temp_degf: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    oil_px_psi: tuple[float, ...] = field(default=_zeros(MAX_ENGINES))
    num_tanks: int = 0
    fuel_quantity: tuple[float, ...] = field(default=_zeros(MAX_TANKS))
    num_wheels: int = 0
    wow: tuple[int, ...] = (0,) * MAX_WHEELS
    gear_pos: tuple[float, ...] = field(default=_zeros(MAX_WHEELS))
    gear_steer: tuple[float, ...] = field(default=_zeros(MAX_WHEELS))
    gear_compression: tuple[float, ...] = field(default=_zeros(MAX_WHEELS))
    cur_time: int = 0
    warp_s: int = 0
    visibility_m: float = 25000.0
    elevator_norm: float = 0.0
    elevator_trim_tab_norm: float = 0.0
    left_flap_norm: float = 0.0
    right_flap_norm: float = 0.0
    left_aileron_norm: float = 0.0
    right_aileron_norm: float = 0.0
    rudder_norm: float = 0.0
    nose_wheel_norm: float = 0.0
    speedbrake_norm: float = 0.0
    spoilers_norm: float = 0.0


def encode(packet: FdmPacket) -> bytes:
    """Return ``packet`` as the 408 bytes FlightGear reads (network byte order)."""
    values: list[float | int] = []
    for (name, _, count), value in zip(FIELDS, astuple(packet), strict=True):
        if count == 1:
            values.append(value)
        elif len(value) != count:
            raise ValueError(f"FdmPacket.{name} must have {count} entries, got {len(value)}")
        else:
            values.extend(value)
    return _STRUCT.pack(*values)


def decode(data: bytes) -> FdmPacket:
    """Return the packet in ``data`` (408 bytes of version 24; ValueError otherwise)."""
    if len(data) != PACKET_SIZE:
        raise ValueError(f"an FGNetFDM v{FDM_VERSION} packet has {PACKET_SIZE} bytes, "
                         f"got {len(data)}")
    flat = _STRUCT.unpack(data)
    if flat[0] != FDM_VERSION:
        raise ValueError(f"FGNetFDM version {flat[0]}, expected {FDM_VERSION}")
    out: dict[str, object] = {}
    i = 0
    for name, _, count in FIELDS:
        out[name] = flat[i] if count == 1 else tuple(flat[i:i + count])
        i += count
    return FdmPacket(**out)  # type: ignore[arg-type]
