"""One scenario with a trim failure, a QP fallback and a divergence: each run says what happened.

The JSBSim plant is made to fail its trim (the plant factory raises the trim solver's error, as
an untrimmable condition does); on the linear plant one controller's QP is capped at one dual
iteration under tight rate limits (every constrained step falls back to the nearest admissible
input) and another descends through the scenario's altitude floor. The other runs complete, no
non-finite value reaches a CSV, and the exit status is 1.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightsim import runner
from flightsim.api import run_scenario_file
from flightsim.errors import TrimError
from flightsim.output import EXIT_RUN_FAILED
from flightsim.results.csv import read_history_csv
from flightsim.scenario import PlantKind
from flightsim.scenario.build import PlantSetup

LON = {"cvs": ["airspeed_mps", "theta_rad"], "horizons_s": [3.5, 3.5], "Q": [150.0, 150.0],
       "R": [1.0, 0.1], "integrator_states": False}
LAT = {"cvs": ["beta_rad", "phi_rad"], "horizons_s": [1.0, 1.0], "Q": [150.0, 150.0],
       "R": [1.0, 0.1], "integrator_states": False}
DOC: dict[str, Any] = {
    "name": "failures",
    "duration_s": 10.0,
    "plants": ["jsbsim", "linear"],
    "aircraft": {"type": "f16", "trim": {"altitude_m": 3048.0, "airspeed_mps": 152.4}},
    "controllers": [
        {"name": "ok", "type": "empc", "dt_s": 0.01, "longitudinal": LON, "lateral": LAT},
        {"name": "capped", "type": "empc", "dt_s": 0.01,
         "longitudinal": {**LON, "solver_options": {"max_iter": 1}}, "lateral": LAT,
         "limits": {"elevator": {"min": -0.4363, "max": 0.4363, "rate_max_per_s": 0.02}}},
        {"name": "descend", "type": "empc", "dt_s": 0.01,
         "longitudinal": {**LON, "cvs": ["airspeed_mps", "alt_m"], "integrator_states": True},
         "lateral": LAT},
    ],
    "setpoints": {"theta_rad": [[0.0, 0.0], [1.0, 0.05]], "alt_m": [[0.0, 0.0], [1.0, -40.0]]},
    "divergence": {"min_alt_m": 3030.0},
    "outputs": {"plots": False},
}


def test_each_failure_is_contained_and_named(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    real = runner.build_setups

    def build_setups(scenario: Any) -> Any:
        setups = real(scenario)
        jsb = setups[PlantKind.JSBSIM]

        def untrimmable(seed: int) -> Any:  # PlantSetup.make takes the run's seed
            raise TrimError("cannot trim straight-and-level flight at 3048 m and 152.4 m/s: "
                            "udot_mps2 = -1.75 remains with throttle at its limit")

        setups[PlantKind.JSBSIM] = PlantSetup(jsb.kind, untrimmable, jsb.models)
        return setups

    monkeypatch.setattr(runner, "build_setups", build_setups)
    path = tmp_path / "failures.yaml"
    path.write_text(yaml.safe_dump(DOC))
    status = run_scenario_file(path, tmp_path / "runs", plots=False)
    assert status == EXIT_RUN_FAILED
    folder = tmp_path / "runs" / "failures"
    runs = {r["name"]: r for r in json.loads((folder / "summary.json").read_text())["runs"]}
    for name in ("jsbsim-ok", "jsbsim-capped", "jsbsim-descend"):
        assert runs[name]["status"] == "failed"
        assert "cannot trim straight-and-level flight" in runs[name]["reason"]
        assert runs[name]["timeseries"] is None
    ok, capped, descend = runs["linear-ok"], runs["linear-capped"], runs["linear-descend"]
    assert ok["status"] == "completed" and ok["reason"] is None
    assert ok["qp"]["fallbacks"] == 0
    assert capped["status"] == "completed"
    assert capped["qp"]["fallbacks"] > 0 and capped["constraint_violations"] == 0
    h = read_history_csv(folder / capped["timeseries"])
    assert np.any(h["qp_mode_longitudinal"] == 2)  # fallback steps marked in the history
    assert descend["status"] == "diverged"
    assert descend["reason"].startswith("altitude ") and "below 3030 m" in descend["reason"]
    assert 1.0 < descend["event_time_s"] < 10.0
    for r in (ok, capped, descend):
        assert np.all(np.isfinite(read_history_csv(folder / r["timeseries"]).data))


@pytest.mark.parametrize("engine", ["reference", "compiled-parts", "compiled"])
def test_a_non_finite_estimate_fails_the_run_before_the_plant_sees_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, engine: str) -> None:
    # the containment is the diagnosis wrapper's, whichever implementation steps the bank, and
    # the one-call step's own (compiled: the kernel finds the bank's estimate non-finite)
    from controllers.fdd import FaultEstimate, ObserverBankEstimator
    from controllers.fdd.compiled import CompiledBankEstimator
    from flightsim.sim import fused

    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "thesis_generic_faults.yaml"
    doc = yaml.safe_load(scenario.read_text())
    doc.update(name="nan_estimate", duration_s=4.0, controllers=doc["controllers"][1:3],
               faults=doc["faults"][:2], setpoints={"u_mps": [[0.0, 25.0]]},
               engine=engine.split("-")[0])
    calls = {"n": 0}
    if engine == "compiled":  # the bank "diverges" at 1.5 s: its state turns NaN
        real_control = fused.FusedController.control

        def control(self: Any, *args: Any) -> Any:
            calls["n"] += 1
            if calls["n"] > 150:
                for one in self.steps:
                    one.bank._z[:] = np.nan
            return real_control(self, *args)

        monkeypatch.setattr(fused.FusedController, "control", control)
    else:
        if engine == "compiled-parts":  # the loops step their compiled parts one by one
            monkeypatch.setattr(fused, "why_not_fused", lambda loop: "not in this test")
        stepped = ObserverBankEstimator if engine == "reference" else CompiledBankEstimator
        real = stepped.step

        def step(self: Any, y: Any, u_prev: Any) -> FaultEstimate:
            est = real(self, y, u_prev)
            calls["n"] += 1
            if calls["n"] > 150:  # the bank "diverges" at 1.5 s
                return est._replace(u_f_hat=est.u_f_hat * np.nan)
            return est

        monkeypatch.setattr(stepped, "step", step)
    path = tmp_path / "nan.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert run_scenario_file(path, tmp_path, plots=False) == EXIT_RUN_FAILED
    runs = json.loads((tmp_path / "nan_estimate" / "summary.json").read_text())["runs"]
    first = runs[0]
    assert first["status"] == "failed" and "non-finite estimate" in first["reason"]
    assert first["event_time_s"] == pytest.approx(1.5, abs=0.011)
    h = read_history_csv(tmp_path / "nan_estimate" / first["timeseries"])
    assert np.all(np.isfinite(h.data)) and h.t_s[-1] < 1.52
