"""Jammed surfaces in the shipped noisy main job, isolated by the actuator monitor (issue 11).

``scenarios/helix_faults_turbulence.yaml`` (standard sensors with their surface position
sensors, light turbulence, ``decisions.position_monitor``) on JSBSim, seed 1, both controllers,
with its faults replaced by two jams at 97.5 s — the elevator stuck and the aileron hard-over
to 0.03 rad, the 20-seed study's two cases (``benchmarks/seed_study.py``, docs/results.md) in
one flight per controller, each surface watched by its own loop's monitor — flown to 110 s:
each jammed surface is declared with its type (``stuck`` / ``hard_over``) and ``isolated``, and
nothing is declared before the jams (97.5 s of healthy flight). Seed 1 is the study's first,
not a chosen one. (A jam the command never moves away from is not seen, and a hard-over to a
deflection the command was passing through reads as stuck there: docs/fault-diagnosis.md.)
The integral-action MPC loses the aircraft a few seconds after the jams (as in calm air); its
decisions up to then are what is checked.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import flightsim

ROOT = Path(__file__).resolve().parents[1]
NOISY = ROOT / "scenarios" / "helix_faults_turbulence.yaml"
SEED, JAM_S, END_S = 1, 97.5, 110.0
JAMS = [{"type": "stuck", "t_s": JAM_S, "surface": "elevator"},
        {"type": "hard_over", "t_s": JAM_S, "surface": "aileron", "to": 0.03}]


@pytest.mark.parametrize("controller", ["empc", "impc"])
def test_jammed_surfaces_are_isolated_with_their_types(controller: str) -> None:
    scenario = flightsim.load_scenario(NOISY).replace(duration_s=END_S, faults=JAMS)
    flight = flightsim.simulate(scenario, plant="jsbsim", controller=controller, seed=SEED)
    assert flight.summary.status.value in ("completed", "diverged"), flight.message
    decisions: dict[str, Any] = dict(flight.summary.fault_decisions or {})
    for jam in JAMS:
        d = decisions[str(jam["surface"])]
        assert d.type == jam["type"] and d.isolated, (controller, jam, d)
        assert JAM_S <= d.declared_at_s <= END_S
    for surface, other in decisions.items():  # nothing before the jams
        assert other.declared_at_s is None or other.declared_at_s >= JAM_S, (surface, other)
