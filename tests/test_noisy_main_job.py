"""The shipped noisy main job, scenarios/helix_faults_turbulence.yaml, still flies (issue 11).

One seed on the linear plant, cut to 60 s with the elevator and aileron losses moved from 97.5 s
to 40 s (so the reconfiguration acts after a fault within the cut): each controller must
complete with no QP fallback and every applied input within its limits, and its commands must
stay within the actuators' rate limits: the share of controller steps whose unconstrained
optimum moves faster than a rate limit, and the share whose applied increment sits at the
limit, must stay below ``RATE_SHARE_MAX`` on every surface.

``RATE_SHARE_MAX`` = 0.10, from flights of exactly this cut (``short_noisy_job``, linear,
seeds 1–3, ``flightsim.simulate``): with the scenario's retuned weights the worst surface's
unconstrained share is 0.029 (efficient MPC, aileron) and 0.021 (integral-action MPC,
throttle); with the thesis/noise-free weights and eq. 58 it is 0.68–0.69 (efficient MPC,
elevator) and 0.63–0.66 (integral-action MPC, throttle; rudder 0.34–0.36). The bound sits
about 3.5× above the tuned worst case and 6× below the untuned best (the test fails on the
untuned file: throttle 2785 of 6000 steps, 763 of 1200). The many-seed figures are
benchmarks/seed_study.py's (the scenario's header).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import flightsim

ROOT = Path(__file__).resolve().parents[1]
NOISY = ROOT / "scenarios" / "helix_faults_turbulence.yaml"
DURATION_S, FAULT_S, SEED = 60.0, 40.0, 1
RATE_SHARE_MAX = 0.10
"""Largest share of controller steps at or over a rate limit, any surface (module notes)."""


def short_noisy_job() -> flightsim.Scenario:
    """The shipped noisy main job on the linear plant, 60 s, faults at 40 s."""
    scenario = flightsim.load_scenario(NOISY)
    faults = [{**f, "t_s": FAULT_S} for f in scenario.to_dict()["faults"]]
    assert faults, "the shipped noisy main job has faults"
    return scenario.replace(duration_s=DURATION_S, plants=["linear"], faults=faults)


def at_rate_limit_share(flight: flightsim.Flight, scenario: flightsim.Scenario,
                        controller: str, surface: str) -> float:
    """Share of the controller's steps whose applied increment is at the rate limit."""
    doc = scenario.to_dict()
    dt_s = next(float(c["dt_s"]) for c in doc["controllers"] if c["name"] == controller)
    every = round(dt_s / float(doc["plant_dt_s"]))
    du = np.asarray(flight[f"du_{surface}"])[every - 1::every]
    step = float(doc["limits"][surface]["rate_max_per_s"]) * dt_s
    return float(np.mean(np.abs(du) >= 0.999 * step))


@pytest.mark.parametrize("controller", ["empc", "impc"])
def test_the_noisy_main_job_completes_within_the_rate_limits(controller: str) -> None:
    scenario = short_noisy_job()
    flight = flightsim.simulate(scenario, plant="linear", controller=controller, seed=SEED)
    assert flight.success, flight.message
    summary = flight.summary
    assert summary.qp is not None and summary.unconstrained_input is not None
    assert summary.qp.fallbacks == 0
    assert summary.constraint_violations == 0
    steps = summary.qp.by_loop["longitudinal"].steps
    assert steps == round(DURATION_S / next(
        float(c["dt_s"]) for c in scenario.to_dict()["controllers"] if c["name"] == controller))
    for surface, unc in summary.unconstrained_input.items():
        assert unc.steps_over_rate / steps < RATE_SHARE_MAX, (surface, unc.steps_over_rate)
        share = at_rate_limit_share(flight, scenario, controller, surface)
        assert share < RATE_SHARE_MAX, (surface, share)
