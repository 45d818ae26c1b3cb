"""A flight's recorded signals as FGNetFDM packets (flightsim's own encoder, for replay).

:func:`packets` turns rows of a run's time history (its CSV columns, SI and radians) into
:class:`~flightsim.flightgear.fdm.FdmPacket` values as JSBSim's ``FGOutputFG`` fills them:
geodetic position from ``north_m``/``east_m``/``alt_m`` (:mod:`flightsim.flightgear.geodesy`,
from the start point JSBSim runs start at), attitude, air data, rates and the surfaces' positions
where the history has them. Velocities are the air-relative ones (α, β and the airspeed, turned
to north-east-down axes): the same as JSBSim's ground velocities in still air.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.flightgear.fdm import FdmPacket
from flightsim.flightgear.geodesy import local_to_geodetic
from flightsim.plants.jsbsim import body_to_ned
from flightsim.sim.history import TimeHistory
from flightsim.units import M_TO_FT

#: The columns a replay needs: position, attitude and airspeed.
REQUIRED = ("north_m", "east_m", "alt_m", "phi_rad", "theta_rad", "psi_rad", "airspeed_mps")

#: Surface position columns sent when present, with the packet field each goes to (the
#: aileron's right side is the opposite deflection, as FlightGear's models expect).
SURFACES = {"pos_elevator": "elevator_norm", "pos_aileron": "left_aileron_norm",
            "pos_rudder": "rudder_norm"}

_MPS_TO_KT = 3600.0 / 1852.0
# ISA sea level and troposphere (the standard atmosphere JSBSim's calibrated airspeed uses)
_P0_PA, _T0_K, _LAPSE_KPM, _R_JPKGK, _GAMMA, _G_MPS2 = 101325.0, 288.15, 0.0065, 287.053, 1.4, \
    9.80665
_A0_MPS = math.sqrt(_GAMMA * _R_JPKGK * _T0_K)
_R_GEOPOTENTIAL_M = 6356766.0  # the standard atmosphere's earth radius for geopotential height


def isa_pressure_temperature(alt_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the ISA static pressure (Pa) and temperature (K) at a height (m), up to 20 km.

    The tables are in geopotential height, as JSBSim's standard atmosphere: the geometric
    height is converted first (3048 m is 3046.5 m geopotential).
    """
    geometric = np.asarray(alt_m, float)
    h = _R_GEOPOTENTIAL_M * geometric / (_R_GEOPOTENTIAL_M + geometric)
    t_trop = _T0_K - _LAPSE_KPM * np.minimum(h, 11000.0)
    p_trop = _P0_PA * (t_trop / _T0_K) ** (_G_MPS2 / (_LAPSE_KPM * _R_JPKGK))
    above = np.maximum(h - 11000.0, 0.0)
    p = p_trop * np.exp(-_G_MPS2 * above / (_R_JPKGK * t_trop))
    return p, t_trop


def calibrated_airspeed_kt(tas_mps: np.ndarray, alt_m: np.ndarray) -> np.ndarray:
    """Return the calibrated airspeed (knots) of a true airspeed at a height, ISA, subsonic.

    The impact pressure of the true airspeed (isentropic, below Mach 1) at the height's
    pressure, read back as the sea-level airspeed that gives it.
    """
    p, t = isa_pressure_temperature(alt_m)
    mach = np.asarray(tas_mps, float) / np.sqrt(_GAMMA * _R_JPKGK * t)
    ex = _GAMMA / (_GAMMA - 1.0)
    qc = p * ((1.0 + 0.5 * (_GAMMA - 1.0) * mach ** 2) ** ex - 1.0)
    cas = _A0_MPS * np.sqrt(2.0 / (_GAMMA - 1.0) * ((qc / _P0_PA + 1.0) ** (1.0 / ex) - 1.0))
    return cas * _MPS_TO_KT


def missing_columns(names: Sequence[str]) -> list[str]:
    """Return the :data:`REQUIRED` columns that ``names`` lacks."""
    return [c for c in REQUIRED if c not in names]


def _euler_rates(phi: float, theta: float, p: float, q: float, r: float
                 ) -> tuple[float, float, float]:
    """Return (φ̇, θ̇, ψ̇) of body rates p, q, r (3-2-1 Euler angles, rad/s)."""
    sf, cf, tt, ct = math.sin(phi), math.cos(phi), math.tan(theta), math.cos(theta)
    return p + (q * sf + r * cf) * tt, q * cf - r * sf, (q * sf + r * cf) / ct


def packets(history: TimeHistory, rows: Sequence[int] | np.ndarray, lat0_rad: float,
            lon0_rad: float, full_deflection: dict[str, float] | None = None
            ) -> list[FdmPacket]:
    """Return the packets of the history's ``rows``.

    Parameters
    ----------
    history
        A run's time history (its CSV); needs :data:`REQUIRED`.
    rows
        The row indices to send.
    lat0_rad, lon0_rad
        The start point the local positions are measured from.
    full_deflection
        Per surface (``elevator``, ``aileron``, ``rudder``), the deflection that is 1 in the
        packet (the aircraft data's ``full_deflection``); surfaces not in it are sent as 0.

    Raises
    ------
    FlightsimError
        When the history lacks a required column.
    """
    gone = missing_columns(history.names)
    if gone:
        raise FlightsimError(f"the run has no {', '.join(gone)} column(s): a replay needs "
                             f"{', '.join(REQUIRED)}")
    idx = np.asarray(rows, dtype=int)
    col = {name: history[name][idx] for name in history.names}
    lat, lon, h = local_to_geodetic(col["north_m"], col["east_m"], col["alt_m"], lat0_rad,
                                    lon0_rad)
    vcas = calibrated_airspeed_kt(col["airspeed_mps"], col["alt_m"])
    zeros = np.zeros(idx.size)
    get = {name: col.get(name, zeros) for name in
           ("alpha_rad", "beta_rad", "p_radps", "q_radps", "r_radps")}
    scale = full_deflection or {}
    out = []
    for j, k in enumerate(idx):
        phi, theta, psi = (float(col[c][j]) for c in ("phi_rad", "theta_rad", "psi_rad"))
        alpha, beta = float(get["alpha_rad"][j]), float(get["beta_rad"][j])
        v = float(col["airspeed_mps"][j]) * M_TO_FT
        body = v * np.array([math.cos(alpha) * math.cos(beta), math.sin(beta),
                             math.sin(alpha) * math.cos(beta)])
        ned = body_to_ned(phi, theta, psi) @ body
        rates = _euler_rates(phi, theta, *(float(get[c][j])
                                           for c in ("p_radps", "q_radps", "r_radps")))
        surfaces: dict[str, float] = {}
        for column, target in SURFACES.items():
            name = column.removeprefix("pos_")
            if column in col and name in scale:
                surfaces[target] = float(np.clip(col[column][j] / scale[name], -1.0, 1.0))
        if "left_aileron_norm" in surfaces:
            surfaces["right_aileron_norm"] = -surfaces["left_aileron_norm"]
        out.append(FdmPacket(
            longitude_rad=float(lon[j]), latitude_rad=float(lat[j]), altitude_m=float(h[j]),
            agl_m=float(col["alt_m"][j]),  # the terrain is at sea level, as in JSBSim's runs
            phi_rad=phi, theta_rad=theta, psi_rad=psi, alpha_rad=alpha, beta_rad=beta,
            phidot_radps=rates[0], thetadot_radps=rates[1], psidot_radps=rates[2],
            vcas_kt=float(vcas[j]), climb_rate_fps=-float(ned[2]),
            v_north_fps=float(ned[0]), v_east_fps=float(ned[1]), v_down_fps=float(ned[2]),
            v_body_u_fps=float(body[0]), v_body_v_fps=float(body[1]),
            v_body_w_fps=float(body[2]), slip_deg=math.degrees(beta),
            cur_time=int(round(float(history.t_s[k]) * 1000.0)),
            elevator_norm=surfaces.get("elevator_norm", 0.0),
            left_aileron_norm=surfaces.get("left_aileron_norm", 0.0),
            right_aileron_norm=surfaces.get("right_aileron_norm", 0.0),
            rudder_norm=surfaces.get("rudder_norm", 0.0)))
    return out
