"""The scenario's ``atmosphere`` block: steady wind, Dryden turbulence and 1 − cos gusts.

::

    atmosphere:
      wind_ned_mps: [-5.0, 2.0, 0.0]        # steady air-mass velocity, north-east-down, m/s
      turbulence: {severity: light}         # or {windspeed_20ft_mps: 7.7,
                                            #     probability_of_exceedance: 1.0e-2}
      gusts:
        - {t_s: 30, velocity_ned_mps: [0, 0, -5], rise_s: 1.0, hold_s: 0.0, fall_s: 1.0}

The block is the plants' :class:`flightsim.plants.atmosphere.Atmosphere` (its ``seed`` is the
run's, set when the run is built). Aircraft scenarios only: a linear plant of library models
has no wind inputs.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, get_args

from flightsim.plants.atmosphere import (
    Atmosphere,
    CosineGust,
    Turbulence,
    TurbulenceModel,
)
from flightsim.plants.dryden import POE_LEVELS, SEVERITIES
from flightsim.scenario.fields import KeyPath, mapping, number, one_of, quote, sequence, string

#: Largest wind or gust component accepted, m/s (a hurricane's winds are ~70 m/s).
MAX_WIND_MPS = 100.0

_KEYS = ("wind_ned_mps", "turbulence", "gusts")
_TURB_KEYS = ("model", "severity", "windspeed_20ft_mps", "probability_of_exceedance")
_GUST_KEYS = ("t_s", "velocity_ned_mps", "rise_s", "hold_s", "fall_s")


def _vector(value: Any, at: KeyPath) -> tuple[float, float, float]:
    items = sequence(value, at)
    if len(items) != 3:
        raise at.error(f"expected [north, east, down] in m/s, got {len(items)} values")
    n, e, d = (number(v, at.index(i), ge=-MAX_WIND_MPS, le=MAX_WIND_MPS, unit="m/s")
               for i, v in enumerate(items))
    return n, e, d


def _word(value: Any, at: KeyPath, choices: tuple[str, ...]) -> str:
    word = string(value, at)
    if word not in choices:
        raise at.error(f"{quote(word)}: {one_of(word, choices)}")
    return word


def _turbulence(value: Any, at: KeyPath) -> Turbulence:
    m = mapping(value, at, (), _TURB_KEYS)
    model = _word(m.get("model", "milspec"), at.key("model"), get_args(TurbulenceModel))
    if "severity" in m:
        extra = [k for k in ("windspeed_20ft_mps", "probability_of_exceedance") if k in m]
        if extra:
            raise at.key(extra[0]).error("give either 'severity' or the explicit "
                                         "windspeed_20ft_mps and probability_of_exceedance")
        severity = _word(m["severity"], at.key("severity"), tuple(SEVERITIES))
        return Turbulence.of_severity(severity, model)  # type: ignore[arg-type]
    missing = [k for k in ("windspeed_20ft_mps", "probability_of_exceedance") if k not in m]
    if missing:
        raise at.error(f"give 'severity' ({', '.join(SEVERITIES)}) or both "
                       f"windspeed_20ft_mps and probability_of_exceedance (missing "
                       f"{', '.join(missing)})")
    w20 = number(m["windspeed_20ft_mps"], at.key("windspeed_20ft_mps"), ge=0.0,
                 le=MAX_WIND_MPS, unit="m/s")
    poe_at = at.key("probability_of_exceedance")
    poe = number(m["probability_of_exceedance"], poe_at, gt=0.0, lt=1.0)
    if not any(abs(poe - level) <= 1e-9 * level for level in POE_LEVELS):
        raise poe_at.error(f"must be a MIL-F-8785C Fig. 7 curve: one of "
                           f"{', '.join(f'{p:g}' for p in POE_LEVELS)}, got {poe:g}")
    return Turbulence(model=model, windspeed_20ft_mps=w20,  # type: ignore[arg-type]
                      probability_of_exceedance=poe, severity=None)


def _gust(value: Any, at: KeyPath, duration_s: float) -> CosineGust:
    m = mapping(value, at, ("t_s", "velocity_ned_mps"), _GUST_KEYS)
    d = CosineGust(0.0, (0.0, 0.0, 0.0))
    return CosineGust(
        t_s=number(m["t_s"], at.key("t_s"), ge=0.0, le=duration_s, unit="s"),
        velocity_ned_mps=_vector(m["velocity_ned_mps"], at.key("velocity_ned_mps")),
        rise_s=number(m.get("rise_s", d.rise_s), at.key("rise_s"), ge=0.0, le=duration_s,
                      unit="s"),
        hold_s=number(m.get("hold_s", d.hold_s), at.key("hold_s"), ge=0.0, le=duration_s,
                      unit="s"),
        fall_s=number(m.get("fall_s", d.fall_s), at.key("fall_s"), ge=0.0, le=duration_s,
                      unit="s"),
    )


def parse(value: Any, at: KeyPath, duration_s: float) -> Atmosphere:
    """Read the ``atmosphere`` block (module notes)."""
    m = mapping(value, at, (), _KEYS)
    wind = _vector(m["wind_ned_mps"], at.key("wind_ned_mps")) if "wind_ned_mps" in m else (
        0.0, 0.0, 0.0)
    turb = _turbulence(m["turbulence"], at.key("turbulence")) if "turbulence" in m else None
    g_at = at.key("gusts")
    gusts = tuple(_gust(g, g_at.index(i), duration_s)
                  for i, g in enumerate(sequence(m.get("gusts", []), g_at)))
    return Atmosphere(wind_ned_mps=wind, turbulence=turb,
                      gusts=tuple(sorted(gusts, key=lambda g: g.t_s)))


def dump(air: Atmosphere) -> dict[str, Any]:
    """Return the block with every default filled in (the seed is the run's, not dumped)."""
    out: dict[str, Any] = {"wind_ned_mps": list(air.wind_ned_mps)}
    t = air.turbulence
    if t is not None:
        out["turbulence"] = ({"model": t.model, "severity": t.severity} if t.severity else
                             {"model": t.model, "windspeed_20ft_mps": t.windspeed_20ft_mps,
                              "probability_of_exceedance": t.probability_of_exceedance})
    out["gusts"] = [{"t_s": g.t_s, "velocity_ned_mps": list(g.velocity_ned_mps),
                     "rise_s": g.rise_s, "hold_s": g.hold_s, "fall_s": g.fall_s}
                    for g in air.gusts]
    return out


def for_run(air: Atmosphere | None, seed: int) -> Atmosphere | None:
    """Return the run's air: the scenario's with the run's seed (None: still air)."""
    return None if air is None else replace(air, seed=seed)
