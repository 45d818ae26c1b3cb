"""Fault ``hard_over``: a runaway actuator driven to a limit (or a position) at its rate limit."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from flightsim.scenario.fields import KeyPath, name_in, number, quote
from flightsim.scenario.registry import FAULTS, Kind
from flightsim.sim.faults import HardOver

#: The ``to`` words: the actuator's upper or lower limit.
LIMIT_WORDS = ("max", "min")


def parse(m: Mapping[str, Any], at: KeyPath, inputs: Sequence[str], duration_s: float
          ) -> HardOver:
    """Read a ``hard_over`` fault block (a position is checked against the limits later)."""
    to = m["to"]
    if isinstance(to, str):
        if to not in LIMIT_WORDS:
            raise at.key("to").error(f"{quote(to)}: expected max, min or a position")
    else:
        to = number(to, at.key("to"))
    return HardOver(
        t_s=number(m["t_s"], at.key("t_s"), ge=0.0, le=duration_s, unit="s"),
        surface=name_in(m["surface"], at.key("surface"), inputs, "plant surface"),
        to=to,
    )


def dump(spec: HardOver) -> dict[str, Any]:
    """Return the fault block's own keys."""
    return {"t_s": spec.t_s, "surface": spec.surface, "to": spec.to}


def build(spec: HardOver) -> HardOver:
    """Return the fault the loop applies: the spec itself."""
    return spec


FAULTS.register(Kind(name="hard_over", spec=HardOver, parse=parse, dump=dump, build=build,
                     traits={"keys": ("t_s", "surface", "to"),
                             "required": ("t_s", "surface", "to"),
                             "holds": True, "final": True}))
