"""The JSBSim F-16: composition, FCS, property guard, trim, and JSBSim's own linearisation."""

import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flightsim.errors import PropertyError, TrimError
from flightsim.plants import compose
from flightsim.plants.base import AIRCRAFT_SIGNALS, F16, F16_SURFACES
from flightsim.plants.jsbsim import JSBSimPlant
from flightsim.plants.prepare import prepare_aircraft, trim_aircraft
from flightsim.plants.trim import TrimCondition
from flightsim.resources import project_root
from flightsim.sim.limits import F16_LIMITS
from flightsim.tools.fgcheck import compare_with_fglinearization

SIG = {name: i for i, name in enumerate(AIRCRAFT_SIGNALS)}


@pytest.fixture(scope="module")
def prepared():
    return prepare_aircraft(TrimCondition(), dt_s=0.01)


def test_composed_model_is_cached_outside_the_tree_and_reused(prepared):
    import jsbsim  # only to locate the package data, as the adapter does

    root = __import__("pathlib").Path(jsbsim.get_default_root_dir())
    folder = compose.composed_aircraft_dir(root)
    model = folder / compose.MODEL_NAME / f"{compose.MODEL_NAME}.xml"
    assert project_root() not in model.resolve().parents
    mtime = model.stat().st_mtime_ns
    assert compose.composed_aircraft_dir(root) == folder
    assert model.stat().st_mtime_ns == mtime  # reused, not rewritten
    config = ET.parse(model).getroot()
    fcs = config.findall("flight_control")
    assert len(fcs) == 1 and fcs[0].get("name") == "flightsim direct-surface FCS"
    assert config.find("aerodynamics") is not None and config.find("propulsion") is not None
    assert config.find("system") is None  # the stock systems are dropped


def test_fcs_limits_match_the_limits_table():
    import jsbsim

    folder = compose.composed_aircraft_dir(Path(jsbsim.get_default_root_dir()))
    fcs = ET.parse(folder / compose.MODEL_NAME / f"{compose.MODEL_NAME}.xml").find("flight_control")
    for surface in F16_SURFACES:
        unit = "norm" if surface == "throttle" else "rad"
        act = fcs.find(f".//actuator[@name='fcs/actuator/{surface}-{unit}']")
        assert act is not None, surface
        limit = F16_LIMITS.select([surface])
        lo, hi, rate = limit.position_min[0], limit.position_max[0], limit.rate_max_per_s[0]
        assert float(act.findtext("rate_limit")) == pytest.approx(rate)
        assert float(act.findtext("clipto/min")) == pytest.approx(lo)
        assert float(act.findtext("clipto/max")) == pytest.approx(hi)
        data = F16.surface(surface)
        assert (data.min, data.max, data.rate_max_per_s) == (lo, hi, rate)


@pytest.mark.parametrize("surface", F16_SURFACES)
def test_each_actuator_is_rate_limited_and_clipped_at_its_limits(prepared, surface):
    plant, k = prepared.plant, F16_SURFACES.index(surface)
    data = F16.surface(surface)
    u0 = prepared.trim.inputs.copy()
    for target, bound in ((data.max + 1.0, data.max), (data.min - 1.0, data.min)):
        plant.reset()
        u = u0.copy()
        u[k] = target
        plant.step(u)
        step = abs(plant.surface_positions()[k] - u0[k])
        assert step == pytest.approx(data.rate_max_per_s * plant.dt_s, rel=1e-9)
        steps = int(abs(bound - u0[k]) / (data.rate_max_per_s * plant.dt_s)) + 2
        for _ in range(steps):
            plant.step(u)
        assert plant.surface_positions()[k] == bound
        assert plant.get_property(data.output) == bound  # healthy: effectiveness 1
    plant.reset()


def test_missing_property_is_refused(prepared):
    with pytest.raises(PropertyError, match="fcs/effectivenes/elevator"):
        prepared.plant.set_property("fcs/effectivenes/elevator", 0.5)
    with pytest.raises(KeyError, match="flaps"):
        prepared.plant.set_effectiveness("flaps", 0.5)
    with pytest.raises(ValueError):
        prepared.plant.set_effectiveness("elevator", 1.5)
    with pytest.raises(ValueError):
        prepared.plant.step(np.array([0.5, np.nan, 0.0, 0.0]))


def test_default_trim_meets_the_tolerances(prepared):
    t = prepared.trim
    res = t.residuals
    assert max(abs(res[k]) for k in ("udot_mps2", "vdot_mps2", "wdot_mps2")) < 1e-3
    assert max(abs(res[k]) for k in ("pdot_radps2", "qdot_radps2", "rdot_radps2")) < 1e-4
    assert math.radians(2.0) < t.alpha_rad < math.radians(6.0)
    assert 0.0 < t.input("throttle") < 1.0
    assert abs(t.beta_rad) < 1e-12 and abs(t.phi_rad) < 5e-3  # Coriolis is held by a slight bank


def test_trim_holds_open_loop_for_ten_seconds(prepared):
    plant = prepared.plant
    plant.reset()
    for _ in range(1000):
        plant.step(prepared.trim.inputs)
    y = plant.signals()
    assert abs(y[SIG["alt_m"]] - 3048.0) < 1.0
    assert abs(y[SIG["airspeed_mps"]] - 152.4) < 0.1
    assert abs(y[SIG["north_m"]] - 1524.0) < 2.0 and abs(y[SIG["east_m"]]) < 2.0


def test_second_condition_trims():
    plant = JSBSimPlant()
    t = trim_aircraft(plant, TrimCondition(altitude_m=6096.0, airspeed_mps=180.0))
    assert max(abs(v) for v in t.residuals.values()) < 1e-6
    assert math.radians(2.0) < t.alpha_rad < math.radians(6.0)


def test_the_envelope_floor_trims():
    # The envelope said 0 m, which never trims (the airframe's contact points touch the
    # ground, issue 16); its floor now is the lowest altitude that does, at the default speed.
    from flightsim.plants.aircraft import load_aircraft

    floor = load_aircraft("f16").envelope.altitude_m[0]
    t = trim_aircraft(JSBSimPlant(), TrimCondition(altitude_m=floor, airspeed_mps=152.4))
    assert max(abs(v) for v in t.residuals.values()) < 1e-6
    with pytest.raises(TrimError, match="at 0 m and 152.4 m/s"):
        trim_aircraft(JSBSimPlant(), TrimCondition(altitude_m=0.0, airspeed_mps=152.4))


def test_untrimmable_condition_raises_naming_it():
    with pytest.raises(TrimError, match="12192 m and 91.4 m/s"):
        trim_aircraft(JSBSimPlant(), TrimCondition(altitude_m=12192.0, airspeed_mps=91.4))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "flightsim", *args], capture_output=True,
                          text=True, timeout=120)


def test_trim_cli_json_and_untrimmable_exit_status():
    ok = _cli("trim", "--json")
    assert ok.returncode == 0, ok.stderr
    data = json.loads(ok.stdout)
    for key in ("altitude_m", "airspeed_mps", "alpha_rad", "theta_rad", "throttle",
                "elevator_rad", "aileron_rad", "rudder_rad"):
        assert isinstance(data[key], float)
    assert set(data["residuals"]) == {"udot_mps2", "vdot_mps2", "wdot_mps2", "pdot_radps2",
                                      "qdot_radps2", "rdot_radps2"}
    bad = _cli("trim", "--altitude-m", "12192", "--airspeed-mps", "91.4")
    assert bad.returncode == 2
    lines = bad.stderr.strip().splitlines()
    assert len(lines) == 1 and "12192 m and 91.4 m/s" in lines[0]
    assert "Traceback" not in bad.stderr and bad.stdout == ""


def test_actuator_rate_limit_and_effectiveness(prepared):
    plant = prepared.plant
    plant.reset()
    u = prepared.trim.inputs.copy()
    u[1] += 0.3  # a large elevator step: 1.04 rad/s takes ~0.29 s
    for _ in range(10):
        plant.step(u)
    moved = plant.surface_positions()[1] - prepared.trim.input("elevator")
    assert moved == pytest.approx(1.04 * 0.10, rel=1e-9)
    plant.set_effectiveness("elevator", 0.5)
    plant.step(u)
    seen = plant.get_property("fcs/elevator-pos-rad")
    assert seen == pytest.approx(0.5 * plant.surface_positions()[1], rel=1e-12)
    plant.reset()
    assert plant.get_effectiveness("elevator") == 1.0


def test_own_linearisation_agrees_with_fglinearization(prepared):
    check = compare_with_fglinearization(prepared)
    # Decoupled blocks (the models the controllers use): central differences against JSBSim's
    # four-point differences, both on the same plant; measured 6.3e-7.
    assert check.max_rel_error < 1e-5
    # The whole model differs only in lon/lat coupling entries set by the 1.6 mrad trim bank
    # (∂ḣ/∂β = −V sin φ cos θ ≈ 0.24 m/s/rad, which FGLinearization returns as 0).
    assert check.full_max_rel_error < 2.0
    assert "alt_m" in check.full_worst_entry
    # FGLinearization leaves dt at 0; the adapter restores it.
    plant = prepared.plant
    t0 = plant.time_s
    plant.step(prepared.trim.inputs)
    assert plant.time_s == pytest.approx(t0 + 0.01)


def test_linearize_cli_json(tmp_path):
    out = tmp_path / "lin.json"
    res = _cli("linearize", "--json", "--out", str(out))
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert json.loads(out.read_text()) == data
    lon, lat = data["longitudinal"], data["lateral"]
    assert lon["states"][:4] == ["airspeed_mps", "alpha_rad", "theta_rad", "q_radps"]
    assert lat["inputs"] == ["aileron", "rudder"]
    assert_allclose(np.linalg.eigvals(np.array(lon["A"])).real.max(), -0.0016, atol=2e-3)
    names = {m["mode"] for m in lon["modes"]} | {m["mode"] for m in lat["modes"]}
    assert {"short period", "phugoid", "roll", "spiral", "Dutch roll"} <= names
    assert data["fglinearization_max_rel_error"] < 1e-5
