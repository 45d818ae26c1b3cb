"""Scenario runner: files written, exit statuses, divergence, faults, noise, limits."""

from __future__ import annotations

import copy
import csv
import dataclasses
import json
import math
import sys
import types
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from flightsim.api import run_scenario_file
from flightsim.output import MARKER_NAME
from flightsim.plants.base import AIRCRAFT_SIGNALS, F16_SURFACES
from flightsim.plants.linear import LinearPlant
from flightsim.plants.models import LinearModel
from flightsim.resources import scenarios_dir
from flightsim.results.csv import history_csv_text, read_history_csv, write_history_csv
from flightsim.scenario import CONTROLLERS, LoopName, load_scenario
from flightsim.sim import controller as control
from flightsim.sim.controller import ControlLoop
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import F16_LIMITS

THESIS = scenarios_dir() / "lqr_linear_thesis.yaml"
ALTITUDE = scenarios_dir() / "lqr_altitude_step.yaml"

RUN_KEYS = {"name", "plant", "controller", "status", "timeseries", "sim_time_s", "wall_time_s",
            "real_time_factor", "constraint_violations", "timing_us_per_step"}

MODEL_DOC: dict[str, Any] = {
    "name": "m",
    "duration_s": 6.0,
    "plants": ["linear"],
    "model": "reduced_longitudinal",
    "controllers": [{"name": "lqr", "type": "lqr", "dt_s": 0.05,
                     "loop": {"Q": [1, 0, 1000, 10], "R": [10, 100]}}],
    "setpoints": {"theta_rad": [[0, 0], [1, 0.02]]},
    "outputs": {"plots": False},
}


def run(tmp_path: Path, doc: Any, *, plots: bool = False, force: bool = False,
        name: str = "s.yaml") -> tuple[int, Path]:
    path = tmp_path / name
    if isinstance(doc, Path):
        path = doc
    else:
        path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    out = tmp_path / "runs"
    status = run_scenario_file(path, out, plots, force)
    return status, out / load_scenario(path).name


def summary(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "summary.json").read_text())


def header(path: Path) -> list[str]:
    with path.open() as f:
        return next(csv.reader(f))


# --- the thesis scenario on the linear plant ----------------------------------------------------


def test_thesis_scenario_writes_labelled_results(tmp_path: Path) -> None:
    status, folder = run(tmp_path, THESIS)
    assert status == 0
    doc = summary(folder)
    assert doc["scenario"] == "lqr_linear_thesis" and doc["finished"] is True
    assert [r["name"] for r in doc["runs"]] == ["linear-lqr", "linear-lqi"]
    for r in doc["runs"]:
        assert RUN_KEYS <= set(r), RUN_KEYS - set(r)
        assert r["status"] == "completed" and r["plant"] == "linear"
        assert r["sim_time_s"] == pytest.approx(60.0)
        assert r["real_time_factor"] == pytest.approx(r["sim_time_s"] / r["wall_time_s"])
        assert r["constraint_violations"] == 0
        for part in ("plant", "controller"):
            assert set(r["timing_us_per_step"][part]) >= {"mean", "p99"}
            assert r["timing_us_per_step"][part]["mean"] > 0
        csv_path = folder / r["timeseries"]
        assert csv_path.parent == folder
        assert header(csv_path) == [
            "t_s", "airspeed_mps", "alpha_rad", "theta_rad", "q_radps",
            "sp_airspeed_mps", "sp_theta_rad", "u_throttle", "u_elevator",
            "du_throttle", "du_elevator",
            "pos_throttle", "pos_elevator", "loe_true_throttle", "loe_true_elevator"]
        h = read_history_csv(csv_path)
        assert np.all(np.isfinite(h.data)) and h.t_s.size == 6001
        assert_allclose(np.diff(h.t_s), 0.01, atol=1e-9)
        # tracking: theta steps by 0.02 rad at 5 s and is held; airspeed is held.
        assert_allclose(h["sp_theta_rad"][h.t_s >= 5.0], 0.064 + 0.02, atol=1e-12)
        err = r["tracking_error"]
        assert err["theta_rad"]["settled_max_abs"] < 1e-3
        assert err["airspeed_mps"]["settled_max_abs"] < 0.1
        assert r["units"]["airspeed_mps"] == "m/s" and r["units"]["u_throttle"] == "-"
    assert load_scenario(folder / "scenario.resolved.yaml") == load_scenario(THESIS)
    assert [p.name for p in folder.glob(".*")] == [MARKER_NAME], "temporary files left behind"


def test_existing_folder_is_refused_without_force(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    status, folder = run(tmp_path, MODEL_DOC)
    assert status == 0
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    (folder / "marker.txt").write_text("old")
    status, _ = run(tmp_path, MODEL_DOC)
    assert status == 2
    assert "already exists" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.name != "marker.txt"} == before
    status, _ = run(tmp_path, MODEL_DOC, force=True)
    assert status == 0
    assert not (folder / "marker.txt").exists()
    assert sorted(p.name for p in folder.iterdir()) == sorted(before)


def test_force_does_not_delete_a_folder_that_is_not_a_run(tmp_path: Path) -> None:
    precious = tmp_path / "runs" / "m"
    precious.mkdir(parents=True)
    (precious / "thesis.tex").write_text("x")
    status, _ = run(tmp_path, MODEL_DOC, force=True)
    assert status == 2 and (precious / "thesis.tex").exists()


def test_bad_scenario_exits_2_and_writes_nothing(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["controllers"][0]["dt_s"] = 0.055
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert run_scenario_file(path, tmp_path / "runs", False) == 2
    assert "controllers[0].dt_s" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()


def test_divergence_stops_one_run_and_the_others_go_on(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["controllers"].append({"name": "theta-only", "type": "lqr", "dt_s": 0.05,
                               "loop": {"cvs": ["theta_rad"], "Q": [1, 0, 1000, 10],
                                        "R": [10, 100]}})
    doc["setpoints"]["airspeed_mps"] = [[0, 0], [1, 3.0]]
    doc["divergence"] = {"max_airspeed_mps": 153.0}
    status, folder = run(tmp_path, doc)
    assert status == 1
    runs = {r["name"]: r for r in summary(folder)["runs"]}
    bad = runs["linear-lqr"]
    assert bad["status"] == "diverged" and "airspeed" in bad["reason"]
    assert 1.0 < bad["event_time_s"] < 6.0
    h = read_history_csv(folder / bad["timeseries"])
    assert h.t_s[-1] == pytest.approx(bad["event_time_s"]) and np.all(np.isfinite(h.data))
    assert runs["linear-theta-only"]["status"] == "completed"


def test_non_finite_command_never_reaches_the_plant(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    class NaNLaw:
        def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray
                 ) -> tuple[np.ndarray, None]:
            u = np.full(2, math.nan) if np.abs(z_ref_dev).max() > 0 else np.zeros(2)
            return u, None

        def reset(self) -> None:
            pass

    lqr = CONTROLLERS["lqr"]
    monkeypatch.setitem(CONTROLLERS._kinds, "lqr", dataclasses.replace(
        lqr, build=lambda model, spec, dt_s, limits=None: NaNLaw()))
    status, folder = run(tmp_path, MODEL_DOC)
    assert status == 1
    r = summary(folder)["runs"][0]
    assert r["status"] == "failed"
    assert "controller returned a non-finite input for throttle, elevator" in r["reason"]
    assert r["event_time_s"] == pytest.approx(1.0)
    h = read_history_csv(folder / r["timeseries"])
    assert np.all(np.isfinite(h.data))


def test_interrupt_leaves_a_valid_summary(tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    from flightsim import onerun

    doc = copy.deepcopy(MODEL_DOC)
    doc["controllers"].append({**doc["controllers"][0], "name": "second"})
    real_fly = onerun.fly
    calls = []

    def fly(*args: Any) -> Any:
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real_fly(*args)

    monkeypatch.setattr(onerun, "fly", fly)
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path, doc)
    folder = tmp_path / "runs" / "m"
    doc_out = summary(folder)
    assert [r["status"] for r in doc_out["runs"]] == ["completed", "interrupted"]
    assert (folder / "linear-lqr.csv").exists() and not (folder / "linear-second.csv").exists()
    assert [p.name for p in folder.glob(".*")] == [MARKER_NAME]


def test_faults_are_injected_at_their_time(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["faults"] = [{"t_s": 2.0, "surface": "elevator", "loe": -0.5}]
    status, folder = run(tmp_path, doc)
    assert status == 0
    h = read_history_csv(folder / "linear-lqr.csv")
    assert np.all(h["loe_true_elevator"][h.t_s < 2.0 - 1e-9] == 0.0)
    assert np.all(h["loe_true_elevator"][h.t_s >= 2.0 - 1e-9] == -0.5)
    assert np.all(h["loe_true_throttle"] == 0.0)


def test_noise_is_seeded(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["noise"] = {"measurement_std": {"theta_rad": 0.001}}
    texts = []
    for i, seed in enumerate((3, 3, 4)):
        doc["seed"] = seed
        doc["name"] = f"n{i}"
        _, folder = run(tmp_path, doc)
        texts.append((folder / "linear-lqr.csv").read_bytes())
    assert texts[0] == texts[1]
    assert texts[0] != texts[2]
    doc.pop("noise")
    doc["name"] = "quiet"
    _, folder = run(tmp_path, doc)
    assert (folder / "linear-lqr.csv").read_bytes() != texts[0]


def test_commands_are_clipped_to_rate_and_position_limits(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["limits"] = {"throttle": {"rate_max_per_s": 0.05}, "elevator": {"min": -0.045}}
    status, folder = run(tmp_path, doc)
    assert status == 0
    r = summary(folder)["runs"][0]
    assert r["input_clips"]["throttle"] > 0 and r["constraint_violations"] == 0
    h = read_history_csv(folder / "linear-lqr.csv")
    assert np.max(np.abs(np.diff(h["u_throttle"]))) <= 0.05 * 0.05 + 1e-9
    assert h["u_elevator"].min() >= -0.045 - 1e-12


def test_limit_set_clip() -> None:
    lim = F16_LIMITS.select(["throttle", "elevator"])
    u = lim.clip(np.array([2.0, -1.0]), np.array([0.5, 0.0]), 0.1)
    assert_allclose(u, [0.5 + 0.08, -0.104])
    u = lim.clip(np.array([2.0, -1.0]), np.array([0.99, -0.43]), 0.1)
    assert_allclose(u, [1.0, -0.4363])
    assert not lim.position_violations(u).any()
    assert lim.rate_violations(np.array([0.6, 0.0]), np.array([0.5, 0.0]), 0.1).tolist() == [
        True, False]


def test_heading_deviation_is_wrapped() -> None:
    loop = ControlLoop(name=LoopName.LATERAL, law=None,  # type: ignore[arg-type]
                       cvs=("phi_rad",), cv_index=np.array([0]), state_index=np.array([0, 1]),
                       x0=np.zeros(2), wrap=np.array([False, True]), input_index=np.array([0]),
                       u0=np.zeros(1))
    assert_allclose(loop.state_deviation(np.array([0.1, 2 * np.pi - 0.01])), [0.1, -0.01])


def test_plots_are_written(tmp_path: Path) -> None:
    doc = copy.deepcopy(MODEL_DOC)
    doc["outputs"] = {"plots": True}
    status, folder = run(tmp_path, doc, plots=True)
    assert status == 0
    assert (folder / "linear-lqr.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert summary(folder)["runs"][0]["plot"] == "linear-lqr.png"
    doc["name"] = "np"
    _, folder = run(tmp_path, doc, plots=False)  # --no-plots wins over outputs.plots
    assert not list(folder.glob("*.png")) and summary(folder)["runs"][0]["plot"] is None


# --- the aircraft scenario, on a synthetic F-16 (and on JSBSim when it is there) ----------------

# The decoupled models of the JSBSim F-16 linearised at 3048 m / 152.4 m/s (rounded).
_LON_A = [[-0.0202, 2.82468, -9.79685, -0.28999, 2e-05], [-0.00084, -0.7482, 0.0, 0.929, 1e-05],
          [0.0, 0.0, 0.0, 1.0, 0.0], [0.00022, -0.46459, 0.0, -0.86253, 0.0],
          [0.0, -152.4, 152.4, 0.0, 0.0]]
_LON_B = [[5.49678, 2.91666], [-0.00207, 0.038], [0.0, 0.0], [-0.06041, -6.91996], [0.0, 0.0]]
_LAT_A = [[-0.24169, 0.06418, 0.05734, -0.99263, 0.0], [0.0, 0.0, 1.0, 0.05738, 0.0],
          [-23.04737, 0.0, -2.0656, 0.52673, 0.0], [6.18406, 0.0, -0.04138, -0.33571, 0.0],
          [0.0, 0.0, 0.0, 1.00164, 0.0]]
_LAT_B = [[-0.00464, 0.01766], [0.0, 0.0], [8.2606, 2.47871], [0.41038, -1.30228], [0.0, 0.0]]


def _model(name: str, A: list, B: list, states: tuple, inputs: tuple, cvs: tuple,
           x0: list, u0: list) -> LinearModel:
    n = len(states)
    H = np.zeros((len(cvs), n))
    for i, cv in enumerate(cvs):
        H[i, states.index(cv)] = 1.0
    return LinearModel(name=name, A=np.array(A), B=np.array(B), C=np.eye(n), H=H, states=states,
                       inputs=inputs, outputs=states, cvs=cvs, x0=np.array(x0),
                       u0=np.array(u0))


def synthetic_setup() -> types.ModuleType:
    """A stand-in for plants.prepare: prepare_aircraft returning linear plants for both kinds."""
    lon = _model("synthetic_lon", _LON_A, _LON_B,
                 ("airspeed_mps", "alpha_rad", "theta_rad", "q_radps", "alt_m"),
                 ("throttle", "elevator"), ("airspeed_mps", "theta_rad"),
                 [152.4, 0.0573, 0.0573, 0.0, 3048.0], [0.4564, -0.0224])
    lat = _model("synthetic_lat", _LAT_A, _LAT_B,
                 ("beta_rad", "phi_rad", "p_radps", "r_radps", "psi_rad"),
                 ("aileron", "rudder"), ("beta_rad", "phi_rad"),
                 [0.00066, 0.0, 0.0, 0.0, 0.0], [0.00082, 0.00338])
    module = types.ModuleType("flightsim.plants.prepare")

    def prepare_aircraft(condition: Any, dt_s: float, aircraft: Any = None) -> Any:
        def fresh() -> LinearPlant:  # JSBSimPlant.fresh: a new plant per run
            plant = LinearPlant.aircraft(lon, lat, dt_s)
            plant.name = "jsbsim"
            plant.fresh = fresh  # type: ignore[attr-defined]
            return plant

        return types.SimpleNamespace(plant=fresh(), trim=None, lon=lon, lat=lat, wind=None)

    module.prepare_aircraft = prepare_aircraft  # type: ignore[attr-defined]
    return module


def _check_altitude_acceptance(folder: Path, run_name: str) -> dict[str, Any]:
    r = next(r for r in summary(folder)["runs"] if r["name"] == run_name)
    assert r["status"] == "completed", r["reason"]
    assert r["constraint_violations"] == 0
    h = read_history_csv(folder / r["timeseries"])
    assert list(h.columns[:13]) == ["t_s", *AIRCRAFT_SIGNALS]
    assert [c for c in h.columns if c.startswith(("u_", "loe_true_"))] == [
        *(f"u_{s}" for s in F16_SURFACES), *(f"loe_true_{s}" for s in F16_SURFACES)]
    assert np.all(np.isfinite(h.data))
    # The step settles within 20 s; then 60 s (and more) inside +-5 m and +-1 m/s.
    window = (h.t_s >= 25.0) & (h.t_s <= 85.0)
    assert h.t_s[window][-1] - h.t_s[window][0] == pytest.approx(60.0)
    alt_err = h["alt_m"] - (h["sp_alt_m"])
    assert_allclose(h["sp_alt_m"][h.t_s >= 5.0], 3068.0, atol=0.01)
    assert np.max(np.abs(alt_err[window])) < 5.0
    assert np.max(np.abs(h["airspeed_mps"][window] - 152.4)) < 1.0
    assert r["tracking_error"]["alt_m"]["settled_max_abs"] < 5.0
    return r


def test_altitude_step_on_a_synthetic_f16(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "flightsim.plants.prepare", synthetic_setup())
    status, folder = run(tmp_path, ALTITUDE)
    assert status == 0
    assert [r["name"] for r in summary(folder)["runs"]] == ["jsbsim-lqr", "linear-lqr"]
    for name in ("jsbsim-lqr", "linear-lqr"):
        _check_altitude_acceptance(folder, name)
    assert "linear-lqr: completed" in capsys.readouterr().out


def test_trim_failure_fails_every_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from flightsim.errors import TrimError

    module = types.ModuleType("flightsim.plants.prepare")

    def prepare_aircraft(condition: Any, dt_s: float, aircraft: Any = None) -> Any:
        raise TrimError("cannot trim at 12192 m and 91.4 m/s")

    module.prepare_aircraft = prepare_aircraft  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "flightsim.plants.prepare", module)
    status, folder = run(tmp_path, ALTITUDE)
    assert status == 1
    runs = summary(folder)["runs"]
    assert [r["status"] for r in runs] == ["failed", "failed"]
    assert all("cannot trim at 12192 m" in r["reason"] for r in runs)


def test_altitude_step_on_jsbsim(tmp_path: Path) -> None:
    status, folder = run(tmp_path, ALTITUDE)
    assert status == 0
    r = _check_altitude_acceptance(folder, "jsbsim-lqr")
    print("jsbsim-lqr settled errors:", {cv: r["tracking_error"][cv]["settled_max_abs"]
                                         for cv in ("alt_m", "airspeed_mps")})
    _check_altitude_acceptance(folder, "linear-lqr")


# --- MPC controllers: limits, QP diagnostics and recording ---------------------------------------

MPC_DOC: dict[str, Any] = {
    "name": "mpc",
    "duration_s": 8.0,
    "plants": ["linear"],
    "model": "f16_longitudinal",
    "controllers": [
        {"name": "empc", "type": "empc", "dt_s": 0.01,
         "loop": {"horizons_s": [1.5, 2.0], "Q": [10.7639, 527.4312], "R": [20, 50]}},
        {"name": "empc-unconstrained", "type": "empc", "dt_s": 0.01,
         "loop": {"horizons_s": [1.5, 2.0], "Q": [10.7639, 527.4312], "R": [2, 50],
                  "constrained": False}},
        {"name": "impc", "type": "impc", "dt_s": 0.05,
         "loop": {"n_p": 40, "n_c": 3, "Q": [1.0, 50.0], "R": [100.0, 100.0]},
         "limits": {"elevator": {"rate_max_per_s": 0.5}}},
    ],
    "setpoints": {"v_mps": [[0, 0], [1, 3.048]]},
    "limits": {"throttle": {"rate_max_per_s": 4.0}},
    "outputs": {"plots": False},
}


def test_loop_limits_are_deviations_from_the_models_trim() -> None:
    from flightsim.plants import library
    model = library.to_si(library.load_model("f16_longitudinal"))  # u0 = (0.06, -0.039)
    lim = F16_LIMITS.select(["throttle", "elevator"])
    dev = control.loop_limits(model, lim)
    assert dev.names == ("throttle", "elevator")
    assert_allclose(dev.position_min, [-0.06, -0.4363 + 0.039])
    assert_allclose(dev.position_max, [0.94, 0.4363 + 0.039])
    assert_allclose(dev.rate_max_per_s, [0.8, 1.04])
    assert_allclose(dev.rate_min_per_s, [-0.8, -1.04])


def test_limit_set_select_and_intersect() -> None:
    from flightsim.sim.limits import ActuatorLimits

    wide = ActuatorLimits.symmetric(("throttle", "elevator", "canard"), [-1.0, -0.1, -1.0],
                                    [2.0, 0.1, 1.0], [9.0, 0.5, 1.0])
    hw = wide.intersect(F16_LIMITS)
    assert_allclose(hw.position_min, [0.0, -0.1, -1.0])
    assert_allclose(hw.position_max, [1.0, 0.1, 1.0])
    assert_allclose(hw.rate_max_per_s, [0.8, 0.5, 1.0])
    assert_allclose(hw.rate_min_per_s, [-0.8, -0.5, -1.0])
    assert hw.select(["canard", "throttle"]).names == ("canard", "throttle")
    with pytest.raises(ValueError, match="do not overlap"):
        ActuatorLimits.symmetric(("throttle",), [2.0], [3.0], [1.0]).intersect(F16_LIMITS)
    assert wide.updated(F16_LIMITS.select(["elevator"])).select(["elevator"]) == \
        F16_LIMITS.select(["elevator"])


def test_mpc_runs_write_qp_diagnostics(tmp_path: Path) -> None:
    status, folder = run(tmp_path, MPC_DOC)
    assert status == 0
    runs = {r["controller"]: r for r in summary(folder)["runs"]}
    empc, unc, impc = runs["empc"], runs["empc-unconstrained"], runs["impc"]
    for r in runs.values():
        assert r["status"] == "completed" and r["constraint_violations"] == 0
        assert set(r["qp"]) >= {"solves", "iterations_mean", "iterations_max", "fallbacks",
                                "unconstrained_steps", "by_loop", "statuses"}
        assert r["qp"]["by_loop"]["loop"]["steps"] == r["qp"]["steps"]
    assert empc["qp"]["solves"] > 0 and empc["qp"]["fallbacks"] == 0
    assert unc["qp"]["solves"] == 0 and unc["unconstrained_input"]["elevator"][
        "position_excess"] > 0
    assert impc["qp"]["steps"] == 8.0 / 0.05
    h = read_history_csv(folder / empc["timeseries"])
    assert header(folder / empc["timeseries"])[-4:] == ["qp_mode_loop", "qp_iter_loop",
                                                        "unc_throttle", "unc_elevator"]
    assert set(np.unique(h["qp_mode_loop"])) <= {0.0, 1.0}
    assert empc["units"]["qp_mode_loop"] == "-" and empc["units"]["unc_elevator"] == "rad"
    # the impc's own limits: elevator at 0.5 rad/s per 0.05 s step
    hi = read_history_csv(folder / impc["timeseries"])
    moves = np.diff(hi["u_elevator"][::5])
    assert np.max(np.abs(moves)) <= 0.5 * 0.05 + 1e-9
    assert np.max(np.abs(moves)) == pytest.approx(0.5 * 0.05)
    # step metrics of the v step
    (step,) = empc["step_response"]["v_mps"]
    assert step["t_step_s"] == pytest.approx(1.0) and step["t_end_s"] == pytest.approx(8.0)
    assert "h_m" not in empc["step_response"]  # no h schedule: no step to measure


def test_record_qps_returns_what_the_controllers_solved(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    from controllers.qp import DualStatus
    from flightsim.onerun import record_qps
    from flightsim.sim.qprecord import RecordedQP

    path = tmp_path / "mpc.yaml"
    path.write_text(yaml.safe_dump(MPC_DOC))
    monkeypatch.chdir(tmp_path)
    recorded = record_qps(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mpc.yaml"]  # nothing written
    assert list(recorded) == ["linear-empc", "linear-empc-unconstrained", "linear-impc"]
    assert recorded["linear-empc-unconstrained"] == []
    out = tmp_path / "out"
    out.mkdir()
    status, folder = run(out, MPC_DOC)
    assert status == 0
    runs = {r["name"]: r for r in summary(folder)["runs"]}
    for name, every in (("linear-empc", 1), ("linear-impc", 5)):
        qps = recorded[name]
        assert len(qps) == runs[name]["qp"]["solves"] > 0
        h = read_history_csv(folder / runs[name]["timeseries"])
        mode, it = h["qp_mode_loop"][:-1:every], h["qp_iter_loop"][:-1:every]
        assert [q.iterations for q in qps] == [int(i) for i in it[mode > 0]]
        assert_allclose([q.t_s for q in qps], h.t_s[:-1:every][mode > 0], atol=1e-9)
        times = [q.t_s for q in qps]
        assert times == sorted(times) and len(set(times)) == len(times)
        for q in qps:
            assert isinstance(q, RecordedQP) and q.run == name and q.loop == "loop"
            # a solved QP: iterations, or (active set, warm) none on binding rows (λ ≠ 0)
            assert q.status is DualStatus.CONVERGED and (q.iterations > 0 or q.lam.any())
            k = q.H.shape[0]
            assert q.f.shape == (k,) and q.M.shape == (q.gamma.size, k) and q.U.shape == (k,)
            assert q.lam is not None and q.lam.shape == q.gamma.shape and np.all(q.lam >= 0)
            assert_allclose(q.H, q.H.T)
            # the recorded solution is the QP's: feasible, and stationary with its multipliers
            assert np.all(q.M @ q.U <= q.gamma + 1e-6)
            assert_allclose(q.H @ q.U + q.f + 0.5 * q.M.T @ q.lam, 0.0, atol=1e-6)
            assert np.any(q.M @ (-np.linalg.solve(q.H, q.f)) > q.gamma)  # the QP was needed
    empc, impc = recorded["linear-empc"][0], recorded["linear-impc"][0]
    assert empc.controller_type == "empc" and empc.U.shape == (2,) and empc.solver == "active_set"
    assert impc.controller_type == "impc" and impc.U.shape == (2 * 3,)
    assert impc.u_prev.shape == (2,)


def test_recording_does_not_change_the_flight(tmp_path: Path) -> None:
    from flightsim.scenario.build import build_plan, build_setups, setup_run
    from flightsim.sim.loop import fly

    s = load_scenario(run(tmp_path, MPC_DOC)[1] / "scenario.resolved.yaml")
    setup = build_setups(s)[s.plants[0]]
    assert not isinstance(setup, str)
    plant, controller, _ = setup_run(s, setup, s.controllers[0])
    plain = fly(plant, controller, build_plan(s, plant.signal_names))
    plant, controller, _ = setup_run(s, setup, s.controllers[0])
    recorder = controller.record_qps("linear-empc")
    recorded = fly(plant, controller, build_plan(s, plant.signal_names))
    assert len(recorder.records) > 0
    assert_allclose(recorded.history.data, plain.history.data, rtol=0, atol=0)


def test_mpc_with_heading_loop_on_a_synthetic_f16(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "flightsim.plants.prepare", synthetic_setup())
    doc = {
        "name": "ac", "duration_s": 40.0, "plants": ["jsbsim", "linear"], "aircraft": {},
        "controllers": [{
            "name": "empc", "type": "empc", "dt_s": 0.02,
            "longitudinal": {"cvs": ["airspeed_mps", "alt_m"], "horizons_s": [2.0, 3.0],
                             "Q": [1.0, 1.0], "R": [100.0, 100.0]},
            "lateral": {"cvs": ["beta_rad", "phi_rad"], "horizons_s": [0.5, 1.5],
                        "Q": [100.0, 100.0], "R": [1.0, 1.0], "solver": "pqp"}}],
        "setpoints": {"alt_m": [[0, 0], [2, 10.0]]},
        "heading_loop": {"psi_setpoints": [[0, 0], [1, 0.2]], "k_p": 1.0},
        "outputs": {"plots": True},
    }
    status, folder = run(tmp_path, doc, plots=True)
    assert status == 0
    for r in summary(folder)["runs"]:
        assert r["status"] == "completed" and r["constraint_violations"] == 0
        assert set(r["qp"]["by_loop"]) == {"longitudinal", "lateral"}
        h = read_history_csv(folder / r["timeseries"])
        for column in ("sp_psi_rad", "qp_mode_longitudinal", "qp_iter_lateral", "unc_rudder"):
            assert column in h
        assert np.max(np.abs(h["sp_phi_rad"] - h["phi_rad"][0])) <= 0.3 + 1e-9
        assert r["tracking_error"]["psi_rad"]["final"] == pytest.approx(0.0, abs=1e-3)
        assert r["tracking_error"]["alt_m"]["final"] == pytest.approx(0.0, abs=0.05)
        assert (folder / r["plot"]).exists()


def test_streamed_csv_equals_the_in_memory_text(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    h = TimeHistory(t_s=np.arange(5001) * 0.01, names=("a_m", "b_rad"),
                    data=rng.standard_normal((5001, 2)))  # more rows than one streamed block
    h.data[3:9, 0] = [np.nan, np.inf, -np.inf, -0.0, 5e-324, 1.2345678901234e300]
    write_history_csv(h, tmp_path / "h.csv")
    assert (tmp_path / "h.csv").read_text() == history_csv_text(h)
    assert [p.name for p in tmp_path.iterdir()] == ["h.csv"]


def test_summary_rewrites_are_spaced_by_their_cost(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    # summary.json used to be rewritten after every run: its size grows with the runs, so the
    # bookkeeping grew with their square (issue 16). A rewrite now waits until _SUMMARY_SPACING
    # times the last write's duration has passed.
    from flightsim import runner
    from flightsim.onerun import pending
    from flightsim.progress import RunBoard

    scenario = load_scenario(THESIS)
    first = scenario.run_ids[0]
    spec = next(c for c in scenario.controllers if c.name == first.controller)
    out = runner._Outcome([pending(first, spec)], scenario, RunBoard({}, enabled=False))
    writes: list[int] = []
    monkeypatch.setattr(runner, "write_summary", lambda *a, **k: writes.append(1))
    monkeypatch.setattr(runner, "_one_line", lambda r: "run")
    clock = iter([100.0, 100.5, 100.6, 101.0, 200.0, 200.5])
    monkeypatch.setattr(runner.time, "perf_counter", lambda: next(clock))
    out.summary_written_at, out.summary_write_s = 0.0, 0.0
    runner._written(scenario, tmp_path, out, {}, 0)  # first: written (took 0.5 s)
    runner._written(scenario, tmp_path, out, {}, 0)  # 0.1 s later < 20 × 0.5 s: skipped
    runner._written(scenario, tmp_path, out, {}, 0)  # 0.5 s later: skipped
    runner._written(scenario, tmp_path, out, {}, 0)  # 99.5 s later: written
    capsys.readouterr()
    assert writes == [1, 1]
