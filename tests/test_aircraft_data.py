"""Aircraft as data: aircraft/<name>/aircraft.yaml, its loader, and the FCS generated from it."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from flightsim.plants import compose
from flightsim.plants.aircraft import (
    AircraftError,
    available_aircraft,
    load_aircraft,
)
from flightsim.plants.fcs import flight_control
from flightsim.resources import aircraft_dir

# --- the FCS as aircraft/f16/fcs.xml wrote it by hand (before it was generated), plus the ----
# --- override switch of each surface (actuator faults, issue 10) -----------------------------
#: Per surface: channel, unit, initial command, full deflection, min, max, rate, output property,
#: exactly as the hand-kept file spelled them.
OLD_SURFACES = (
    ("throttle", "Throttle", "norm", "0.5", "1.0", "0.0", "1.0", "0.8", "fcs/throttle-pos-norm"),
    ("elevator", "Elevator", "rad", "0.0", "0.4363", "-0.4363", "0.4363", "1.04",
     "fcs/elevator-pos-rad"),
    ("aileron", "Aileron", "rad", "0.0", "0.3752", "-0.3752", "0.3752", "1.38",
     "fcs/aileron-pos-rad"),
    ("rudder", "Rudder", "rad", "0.0", "0.4363", "-0.4363", "0.4363", "2.08",
     "fcs/rudder-pos-rad"),
)
OLD_CHANNEL = """\
  channel[@name={ch}]
    fcs_function[@name=fcs/cmd-clipped/{s}-{u}]
      function
        sum
          property = fcs/cmd/{s}-{u}
          product
            value = {full}
            property = fcs/{s}-cmd-norm
      clipto
        min = {lo}
        max = {hi}
    switch[@name=fcs/actuator-input/{s}-{u}]
      default[@value=fcs/cmd-clipped/{s}-{u}]
      test[@logic=AND][@value=fcs/override-position/{s}-{u}] = fcs/override/{s} == 1
    actuator[@name=fcs/actuator/{s}-{u}]
      input = fcs/actuator-input/{s}-{u}
      rate_limit = {rate}
      clipto
        min = {lo}
        max = {hi}
    fcs_function[@name=fcs/effective/{s}-{u}]
      function
        product
          property = fcs/actuator/{s}-{u}
          property = fcs/effectiveness/{s}
      output = {out}
"""
OLD_FIXED = """\
  channel[@name=Fixed surfaces]
    switch[@name=fcs/fixed/lef]
      default[@value=0.0]
      output = fcs/lef-pos-rad
    switch[@name=fcs/fixed/flaperon-mix]
      default[@value=0.0]
      output = fcs/flaperon-mix-rad
    switch[@name=fcs/fixed/speedbrake]
      default[@value=0.0]
      output = fcs/speedbrake-pos-rad
    switch[@name=fcs/fixed/gear]
      default[@value=0.0]
      output = gear/gear-pos-norm
"""


def _old_fcs_outline() -> list[str]:
    lines = ["flight_control[@name=flightsim direct-surface FCS]"]
    lines += [f"  property[@value={init}] = fcs/cmd/{s}-{u}" for s, _, u, init, *_ in OLD_SURFACES]
    lines += [f"  property[@value=1.0] = fcs/effectiveness/{s}" for s, *_ in OLD_SURFACES]
    for s, _, u, init, *_ in OLD_SURFACES:  # the override stage (stuck, hard-over; issue 10)
        lines += [f"  property[@value=0] = fcs/override/{s}",
                  f"  property[@value={init}] = fcs/override-position/{s}-{u}"]
    for s, ch, u, _, full, lo, hi, rate, out in OLD_SURFACES:
        lines += OLD_CHANNEL.format(s=s, ch=ch, u=u, full=full, lo=lo, hi=hi, rate=rate,
                                    out=out).splitlines()
    return lines + OLD_FIXED.splitlines()


def _outline(element: ET.Element, depth: int = 0) -> list[str]:
    attrs = "".join(f"[@{k}={v}]" for k, v in element.attrib.items())
    text = (element.text or "").strip()
    lines = ["  " * depth + element.tag + attrs + (f" = {text}" if text else "")]
    for child in element:
        lines += _outline(child, depth + 1)
    return lines


def test_generated_fcs_is_the_hand_kept_one() -> None:
    assert _outline(flight_control(load_aircraft("f16"))) == _old_fcs_outline()


def test_composed_model_holds_the_generated_fcs() -> None:
    import jsbsim

    folder = compose.composed_aircraft_dir(Path(jsbsim.get_default_root_dir()))
    config = ET.parse(folder / compose.MODEL_NAME / f"{compose.MODEL_NAME}.xml").getroot()
    (fcs,) = config.findall("flight_control")
    assert _outline(fcs) == _old_fcs_outline()
    assert [child.tag for child in config] == ["fileheader", "metrics", "mass_balance",
                                               "ground_reactions", "propulsion",
                                               "flight_control", "aerodynamics"]
    assert not (aircraft_dir() / "f16" / "fcs.xml").exists()  # no hand-kept copy any more


def test_f16_data() -> None:
    f16 = load_aircraft("f16")
    assert load_aircraft("f16") is f16  # cached
    assert f16.surface_names == ("throttle", "elevator", "aileron", "rudder")
    elevator = f16.surface("elevator")
    assert (elevator.min, elevator.max, elevator.rate_max_per_s) == (-0.4363, 0.4363, 1.04)
    assert f16.envelope.altitude_m == (1.0, 15000.0)
    assert f16.envelope.airspeed_mps == (60.0, 400.0)
    assert f16.state_names == ("airspeed_mps", "alpha_rad", "beta_rad", "p_radps", "q_radps",
                               "r_radps", "phi_rad", "theta_rad", "psi_rad", "alt_m")
    lon = f16.loop("longitudinal")
    assert lon.core_states == ("airspeed_mps", "alpha_rad", "theta_rad", "q_radps")
    assert f16.integrators == ("alt_m", "psi_rad")
    with pytest.raises(KeyError, match="surfaces are throttle"):
        f16.surface("flaps")
    assert "f16" in available_aircraft()
    assert "thesis" not in available_aircraft()  # model library, not an aircraft


def test_module_names_are_derived_from_the_data() -> None:
    import math

    from flightsim.plants import base, linear, linearize, trim
    from flightsim.tools import fgcheck

    f16 = load_aircraft("f16")
    assert base.F16_SURFACES == f16.surface_names and base.AIRCRAFT_SIGNALS == f16.signals
    assert trim.ALPHA_RANGE_RAD == (math.radians(-10.0), math.radians(45.0))  # bit for bit
    assert trim.PHI_RANGE_RAD == (math.radians(-10.0), math.radians(10.0))
    assert linearize.LON_CVS == ("airspeed_mps", "theta_rad")
    assert list(linearize.INPUT_STEPS) == [1e-3, 1e-4, 1e-4, 1e-4]
    assert linear.LAT_STATES == ("beta_rad", "phi_rad", "p_radps", "r_radps")
    assert fgcheck.FG_INPUTS == {"ThtlCmd": ("throttle", 1.0), "DaCmd": ("aileron", 0.3752),
                                 "DeCmd": ("elevator", 0.4363), "DrCmd": ("rudder", 0.4363)}


# --- malformed files -----------------------------------------------------------------------
def _f16_mapping() -> dict:
    return yaml.safe_load((aircraft_dir() / "f16" / "aircraft.yaml").read_text())


def _write(root: Path, name: str, data: dict | str) -> Path:
    folder = root / name
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "aircraft.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def _break_min(d: dict) -> None:
    d["surfaces"][1]["min"] = 0.5


def _drop_rate(d: dict) -> None:
    del d["surfaces"][2]["rate_max_per_s"]


def _unknown_key(d: dict) -> None:
    d["surfaces"][0]["max_deg"] = 60.0


def _unknown_top(d: dict) -> None:
    d["flaps"] = 1


def _bad_unit(d: dict) -> None:
    d["surfaces"][3]["unit"] = "deg"


def _loop_input(d: dict) -> None:
    d["loops"]["lateral"]["inputs"] = ["aileron", "canard"]


def _unused_surface(d: dict) -> None:
    d["loops"]["lateral"]["inputs"] = ["aileron"]


def _envelope(d: dict) -> None:
    d["envelope"]["altitude_m"] = [15000.0, 0.0]


def _text_number(d: dict) -> None:
    d["surfaces"][0]["linearisation_step"] = "1e-3"


@pytest.mark.parametrize(("breaker", "key"), [
    (_break_min, "surfaces[1].min"),
    (_drop_rate, "surfaces[2].rate_max_per_s"),
    (_unknown_key, "surfaces[0].max_deg"),
    (_unknown_top, "flaps"),
    (_bad_unit, "surfaces[3].unit"),
    (_loop_input, "loops.lateral.inputs[1]"),
    (_unused_surface, "loops"),
    (_envelope, "envelope.altitude_m"),
    (_text_number, "surfaces[0].linearisation_step"),
])
def test_malformed_file_is_one_line_naming_file_and_key(tmp_path: Path, breaker, key) -> None:
    data = _f16_mapping()
    breaker(data)
    path = _write(tmp_path, "broken", data)
    with pytest.raises(AircraftError) as info:
        load_aircraft("broken", root=tmp_path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path.resolve()}: key '{key}'"), message


def test_missing_and_invalid_yaml(tmp_path: Path) -> None:
    with pytest.raises(AircraftError, match=r"no such aircraft file \(available aircraft: none"):
        load_aircraft("f16", root=tmp_path)
    _write(tmp_path, "syntax", "surfaces: [1, 2\n")
    with pytest.raises(AircraftError, match=r"syntax/aircraft\.yaml: not valid YAML at line") \
            as info:
        load_aircraft("syntax", root=tmp_path)
    assert "\n" not in str(info.value)
    _write(tmp_path, "listy", "- 1\n")
    with pytest.raises(AircraftError, match=r"key '\(top level\)' must be a mapping"):
        load_aircraft("listy", root=tmp_path)


def test_an_edited_file_is_read_again(tmp_path: Path) -> None:
    data = _f16_mapping()
    _write(tmp_path, "jet", data)
    assert load_aircraft("jet", root=tmp_path).surface("rudder").rate_max_per_s == 2.08
    data["surfaces"][3]["rate_max_per_s"] = 1.5
    data["name"] = "Jet with a slow rudder"  # another size, so the cache sees the edit
    _write(tmp_path, "jet", data)
    assert load_aircraft("jet", root=tmp_path).surface("rudder").rate_max_per_s == 1.5


# --- a second aircraft is a data folder -------------------------------------------------------
def test_second_aircraft_folder_is_listed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _write(tmp_path / "aircraft", "f16b", _f16_mapping())
    (tmp_path / "aircraft" / "empty").mkdir()
    assert available_aircraft(tmp_path / "aircraft") == ["f16b"]
    monkeypatch.setenv("FLIGHTSIM_ROOT", str(tmp_path))
    assert available_aircraft() == ["f16b"]
    assert load_aircraft("f16b").key == "f16b"


def test_second_aircraft_flies_its_own_limits(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    from flightsim.plants.jsbsim import FlightState, JSBSimPlant

    monkeypatch.setenv("FLIGHTSIM_CACHE", str(tmp_path / "cache"))

    data = _f16_mapping()
    data["surfaces"][1].update(rate_max_per_s=0.5, min=-0.2, max=0.3)
    _write(tmp_path, "f16b", data)
    slow = load_aircraft("f16b", root=tmp_path)
    assert compose.model_name(slow) == "flightsim_f16b"
    plant = JSBSimPlant(0.01, aircraft=slow)
    u0 = np.array([0.5, 0.0, 0.0, 0.0])
    plant.initialize(FlightState(altitude_m=3048.0, airspeed_mps=152.4, alpha_rad=0.05,
                                 theta_rad=0.05), u0)
    u = u0.copy()
    u[1] = 1.0
    for _ in range(10):
        plant.step(u)
    assert plant.surface_positions()[1] == pytest.approx(0.5 * 0.10, rel=1e-9)
    for _ in range(100):
        plant.step(u)
    assert plant.surface_positions()[1] == 0.3  # the YAML's max, not the F-16's 0.4363


def test_cache_key_includes_the_generated_fcs(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    import dataclasses

    import jsbsim

    monkeypatch.setenv("FLIGHTSIM_CACHE", str(tmp_path))
    root = Path(jsbsim.get_default_root_dir())
    f16 = load_aircraft("f16")
    rudder = dataclasses.replace(f16.surface("rudder"), rate_max_per_s=2.0)
    slower = dataclasses.replace(f16, surfaces=f16.surfaces[:3] + (rudder,))
    assert compose.composed_aircraft_dir(root, f16) != compose.composed_aircraft_dir(root, slower)
    assert compose.composed_aircraft_dir(root, f16) == compose.composed_aircraft_dir(root)


def test_a_second_aircraft_is_a_data_folder_on_both_plants(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    # A copy of the F-16 whose elevator is called "stabilator" and moves at most 0.8 rad/s:
    # only a data folder, flown through the scenario, the build step and both plants.
    import flightsim

    monkeypatch.setenv("FLIGHTSIM_CACHE", str(tmp_path / "cache"))
    data = _f16_mapping()
    data["name"] = "f16s"
    data["surfaces"][1].update(name="stabilator", rate_max_per_s=0.8)
    for loop in data["loops"].values():
        loop["inputs"] = ["stabilator" if u == "elevator" else u for u in loop["inputs"]]
    _write(tmp_path / "aircraft", "f16s", data)
    monkeypatch.setenv("FLIGHTSIM_ROOT", str(tmp_path))
    lqr = {"Q": [0.01, 1.0, 1.0, 0.1, 0.01], "R": [1.0, 10.0]}
    scenario = flightsim.Scenario.build(
        name="second", duration_s=4.0, plants=["linear", "jsbsim"],
        aircraft={"type": "f16s"}, setpoints={"alt_m": [[1.0, 5.0]]},
        controllers=[{"name": "lqr", "type": "lqr", "dt_s": 0.05,
                      "longitudinal": {**lqr, "cvs": ["airspeed_mps", "alt_m"]},
                      "lateral": {"Q": [1.0, 1.0, 0.1, 0.1, 0.01], "R": [1.0, 1.0]}}])
    assert scenario.limits.names[1] == "stabilator"
    assert scenario.limits.rate_max_per_s[1] == 0.8
    for plant in ("linear", "jsbsim"):
        flight = flightsim.simulate(scenario, plant=plant)
        assert flight.success, flight.message
        assert "u_stabilator" in flight and "u_elevator" not in flight
        assert flight.limits.rate_max_per_s[1] == 0.8  # its own rate limit, not the F-16's 1.04
        assert np.abs(flight["du_stabilator"]).max() <= 0.8 * 0.05 + 1e-9
        assert flight.summary.constraint_violations == 0
