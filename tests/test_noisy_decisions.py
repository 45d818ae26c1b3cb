"""Fault decisions in the shipped noisy main job (issue 11), one seed of the 20-seed study.

``scenarios/helix_faults_turbulence.yaml`` flown to 150 s (of 195) on JSBSim with seed 1, both
controllers, with its faults (elevator and aileron −0.5 at 97.5 s): each controller declares
both faults as losses of effectiveness within 3 s, on the right surfaces only, and the declared
fault's estimate (``loe_fault_<surface>``, the mean f̂ since the declaration) stays within ±0.1
of −0.5 from 5 s after the fault; nothing is declared on any surface in the 97.5 s before the
fault, nor on the healthy ones after it; the throttle, left out of ``watch``, reads
``not_watched`` (``loe_reason`` 6) from the start. (The same flight without faults, 160
surface-flights over 20 seeds, is the seed study's; ``tests/test_noisy_jams.py`` checks 97.5 s
more of healthy flight per controller.) The 20-seed figures are ``benchmarks/seed_study.py``'s
(docs/results.md); this seed is one of them, not a chosen best (seed 1 is the study's first).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import flightsim

ROOT = Path(__file__).resolve().parents[1]
NOISY = ROOT / "scenarios" / "helix_faults_turbulence.yaml"
SEED, FAULT_S, LOE, END_S = 1, 97.5, -0.5, 150.0
FAULTY = ("elevator", "aileron")


@pytest.fixture(scope="module", params=["empc", "impc"])
def flights(request: pytest.FixtureRequest) -> tuple[str, flightsim.Flight]:
    scenario = flightsim.load_scenario(NOISY)
    assert [(f["surface"], f["t_s"], f["loe"]) for f in scenario.to_dict()["faults"]] == [
        (s, FAULT_S, LOE) for s in FAULTY]
    scenario = scenario.replace(duration_s=END_S)
    faulty = flightsim.simulate(scenario, plant="jsbsim", controller=request.param, seed=SEED)
    return request.param, faulty


def _decisions(flight: flightsim.Flight) -> dict[str, Any]:
    """Return a completed flight's fault decisions per surface."""
    assert flight.success, flight.message
    decisions = flight.summary.fault_decisions
    assert decisions is not None
    return dict(decisions)


def test_the_faults_are_declared_on_the_right_surfaces_within_3_s(
        flights: tuple[str, flightsim.Flight]) -> None:
    controller, flight = flights
    decisions = _decisions(flight)
    assert sorted(decisions) == ["aileron", "elevator", "rudder", "throttle"]
    for surface, d in decisions.items():
        assert d.false_alarms == 0, (controller, surface, d.declared_at_s)
        if surface in FAULTY:
            assert d.type == "loe" and d.isolated, (controller, surface, d)
            assert d.detection_delay_s is not None and 0.0 < d.detection_delay_s <= 3.0
        else:
            assert d.declared_at_s is None, (controller, surface)


def test_the_declared_fault_estimate_stays_in_the_band(
        flights: tuple[str, flightsim.Flight]) -> None:
    controller, flight = flights
    t = np.asarray(flight["t_s"])
    after = t >= FAULT_S + 5.0
    for surface in FAULTY:
        estimate = np.asarray(flight[f"loe_fault_{surface}"])
        assert np.all(estimate[t < FAULT_S] == 0.0)
        error = float(np.max(np.abs(estimate[after] - LOE)))
        assert error <= 0.1, (controller, surface, error)


def test_nothing_is_declared_before_the_fault(
        flights: tuple[str, flightsim.Flight]) -> None:
    controller, flight = flights
    t = np.asarray(flight["t_s"])
    for surface in _decisions(flight):
        before = t < FAULT_S
        assert np.all(np.asarray(flight[f"fdd_decision_{surface}"])[before] == 0.0), surface
        assert np.all(np.asarray(flight[f"loe_fault_{surface}"])[before] == 0.0), surface
    reason = np.asarray(flight["loe_reason_throttle"])  # from the first estimate on
    assert np.all(reason[t >= 1.0] == 6.0)  # not_watched
