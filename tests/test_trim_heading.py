"""Trim at any heading (issue 14, item 5): ``aircraft.trim.heading_rad``.

The linearisation does not depend on the heading but through JSBSim's rotating Earth: flying
east lightens the aircraft by 2ΩV cos(latitude) ≈ 0.016 m/s² (the Eötvös effect), which moves
the trim α by 1.3e-4 rad at 1.2 rad and so the Jacobians by a few 1e-4 of their largest entry;
flying south (π) cancels it. A guided flight at another heading is the same flight turned:
its reference is turned with the start heading and its path errors match.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import flightsim
from flightsim import parallel
from flightsim.plants.prepare import prepare_aircraft
from flightsim.plants.trim import TrimCondition
from flightsim.results.csv import read_history_csv

#: Largest change of a loop's A or B, relative to the matrix's largest entry, from heading 0 to
#: heading 2.0 rad (measured 4.7e-4 lateral A, 3.0e-4 longitudinal B: the Eötvös effect).
LINEARISATION_RTOL = 1e-3


@pytest.fixture(scope="module")
def linearisations():
    return {h: prepare_aircraft(TrimCondition(heading_rad=h)).linearization
            for h in (0.0, 2.0, -2.5)}


@pytest.mark.parametrize("heading", [2.0, -2.5])
@pytest.mark.parametrize("loop", ["longitudinal", "lateral"])
def test_the_linearisation_does_not_change_with_heading(linearisations, heading: float,
                                                        loop: str) -> None:
    north, other = (getattr(linearisations[h], loop) for h in (0.0, heading))
    assert other.states == north.states and other.inputs == north.inputs
    for name in ("A", "B"):
        a, b = getattr(north, name), getattr(other, name)
        change = np.max(np.abs(b - a)) / np.max(np.abs(a))
        assert change <= LINEARISATION_RTOL, (name, change)
    # the operating point: the heading state is the trim heading, the rest as at north
    psi = [i for i, s in enumerate(north.states) if s == "psi_rad"]
    rest = [i for i, s in enumerate(north.states) if s != "psi_rad"]
    assert np.all(other.x0[psi] == heading) and np.all(north.x0[psi] == 0.0)
    np.testing.assert_allclose(other.x0[rest], north.x0[rest], rtol=0, atol=1e-3)


def test_the_trim_is_the_same_south_as_north() -> None:
    # Eötvös ∝ the eastward speed: at heading π it vanishes, and the trim is north's to 1e-6
    north, south = (prepare_aircraft(TrimCondition(heading_rad=h)).trim for h in (0.0, math.pi))
    east = prepare_aircraft(TrimCondition(heading_rad=math.pi / 2)).trim
    assert abs(south.alpha_rad - north.alpha_rad) < 1e-6
    assert abs(east.alpha_rad - north.alpha_rad) > 1e-5  # the effect the tolerance is for


#: The heading the shipped scenarios are flown at here, rad.
TURNED = 1.2


def _at_heading(name: str, heading: float, duration_s: float) -> flightsim.Scenario:
    doc = flightsim.load_scenario(name).to_dict()
    doc["aircraft"]["trim"]["heading_rad"] = heading
    doc.update(duration_s=duration_s, faults=[])
    return flightsim.Scenario.build(**doc)


def _turned_back(north_m: np.ndarray, east_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(-TURNED), math.sin(-TURNED)
    return north_m * c - east_m * s, north_m * s + east_m * c


@pytest.mark.parametrize("plant", ["jsbsim", "linear"])
@pytest.mark.parametrize(("name", "duration_s"), [("waypoint", 54.0), ("helix", 60.0)])
def test_a_guided_flight_at_another_heading_is_the_same_flight_turned(
        plant: str, name: str, duration_s: float) -> None:
    # waypoint.yaml turns its offset with the heading, helix.yaml starts tangent to it. The
    # integral-action MPC (the cheaper law), the scenarios' first 54 / 60 s, no faults.
    flights = {h: flightsim.simulate(_at_heading(name, h, duration_s), plant=plant,
                                     controller="impc") for h in (0.0, TURNED)}
    north, turned = flights[0.0], flights[TURNED]
    assert north.success and turned.success
    assert turned["psi_rad"][0] == pytest.approx(TURNED, abs=1e-12)
    assert north["psi_rad"][0] == 0.0
    ref_n, ref_e = _turned_back(turned.reference_m[:, 0], turned.reference_m[:, 1])
    np.testing.assert_allclose(np.column_stack([ref_n, ref_e, turned.reference_m[:, 2]]),
                               north.reference_m, rtol=0, atol=1e-6)
    # The path error's RMS and max within 1 % (measured ≤ 0.3 %), the altitude error's within
    # 0.25 m (≤ 0.11 m), the turned-back ground track within 5 m and the altitude within 1 m of
    # heading 0's (≤ 2.3 m and 0.15 m): the Eötvös effect, on the linear plant through its trim.
    a, b = north.summary.path_error_m, turned.summary.path_error_m
    assert b.rms == pytest.approx(a.rms, rel=0.01) and b.max == pytest.approx(a.max, rel=0.01)
    a, b = north.summary.altitude_error_m, turned.summary.altitude_error_m
    assert b.rms == pytest.approx(a.rms, abs=0.25) and b.max == pytest.approx(a.max, abs=0.25)
    n, e = _turned_back(turned["north_m"], turned["east_m"])
    assert np.max(np.hypot(n - north["north_m"], e - north["east_m"])) < 5.0
    assert np.max(np.abs(turned["alt_m"] - north["alt_m"])) < 1.0
    # and the track really is turned: heading 1.2's raw track is kilometres off heading 0's
    assert np.max(np.hypot(turned["north_m"] - north["north_m"],
                           turned["east_m"] - north["east_m"])) > 1000.0


def test_a_worker_does_not_reuse_a_setup_trimmed_at_another_heading(tmp_path: Path) -> None:
    # flightsim.parallel keeps each worker's plant setups; two scenarios of the same name at
    # two headings must each be flown from their own trim.
    for i, heading in enumerate((0.0, TURNED)):
        doc = flightsim.load_scenario("waypoint").to_dict()
        doc["aircraft"]["trim"]["heading_rad"] = heading
        doc.update(duration_s=1.0, plants=["linear"])
        doc["guidance"]["capture_s"] = 0.5
        folder = tmp_path / str(i)
        folder.mkdir()
        parallel.fly_one(flightsim.Scenario.build(**doc), "linear", 0, folder, plots=False)
        (csv,) = folder.glob("*.csv")
        assert read_history_csv(csv)["psi_rad"][0] == heading
