"""``engine: compiled | reference``: the key, its report, and the same flights from both.

Every shipped scenario is flown, shortened, with each of its controllers on one plant (the
linear one where it has it), once per engine: the time histories must agree to 1e-9 (relative
to max(1, |value|)), and the compiled run must list exactly the parts that have a compiled twin
(observer banks, constrained efficient MPCs, and the loops stepped by one compiled call). The
main job's efficient MPC is also flown on JSBSim through both faults.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from flightsim.onerun import fly_run
from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_setups
from flightsim.scenario.document import Scenario
from flightsim.scenario.resolve import dump_resolved
from flightsim.sim.engine import Engine, EngineReport

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "scenarios").glob("*.yaml"))
FLIGHT_S = 4.0  # long enough for the LOE windows to be evaluated many times (window ≤ 2.4 s)


def expected_parts(spec: object) -> tuple[str, ...]:
    """The parts a compiled run of this controller steps compiled, in loop order."""
    parts = []
    for loop in spec.loops:  # type: ignore[attr-defined]
        fdd = getattr(loop, "fdd", None)
        if fdd is not None and fdd.estimator is not None and fdd.estimator.type == "observer_bank":
            parts.append(f"{loop.loop.value}.observer_bank")
        if fdd is not None and fdd.decisions is not None and fdd.decisions.position_monitor:
            parts.append(f"{loop.loop.value}.actuator_monitor")
        if fdd is not None and fdd.decisions is not None:
            parts.append(f"{loop.loop.value}.fault_decider")
        if getattr(loop, "state_estimator", None) is not None:
            parts.append(f"{loop.loop.value}.kalman")
        mpc = {"empc": "efficient_mpc", "impc": "integral_mpc"}.get(spec.type)  # type: ignore
        if mpc is not None and loop.constrained:
            parts.append(f"{loop.loop.value}.{mpc}")
        if mpc is not None and loop.constrained and _one_call(loop):
            parts.append(f"{loop.loop.value}.loop_step")
    return tuple(parts)


def _one_call(loop: object) -> bool:
    """Whether a constrained MPC loop is stepped by one compiled call (flightsim.sim.fused)."""
    fdd = getattr(loop, "fdd", None)
    return (fdd is not None and fdd.estimator is not None
            and fdd.estimator.type == "observer_bank"
            and not (fdd.decisions is not None and fdd.decisions.position_monitor)
            and getattr(loop, "state_estimator", None) is None and not fdd.excitation
            and fdd.reconfiguration in ("off", "eq58"))


def histories_agree(a: np.ndarray, b: np.ndarray) -> float:
    """Return the largest difference relative to max(1, |a|) (inf when NaNs differ)."""
    if a.shape != b.shape or not np.array_equal(np.isfinite(a), np.isfinite(b)):
        return np.inf
    finite = np.isfinite(a)
    if not finite.any():
        return 0.0
    return float(np.max(np.abs(a[finite] - b[finite]) / np.maximum(1.0, np.abs(a[finite]))))


def fly_both(scenario: Scenario, kind: PlantKind, controller: int) -> tuple[float, EngineReport]:
    setups = build_setups(scenario)
    spec = scenario.controllers[controller]
    seed = scenario.seeds[0] if scenario.seeds else None
    flown = {engine: fly_run(replace(scenario, engine=engine), setups[kind], spec, kind,
                             seed=seed) for engine in Engine}
    ref, comp = flown[Engine.REFERENCE], flown[Engine.COMPILED]
    assert ref.record is not None and comp.record is not None, ref.summary.reason
    assert comp.controller is not None
    h_ref, h_comp = ref.record.history, comp.record.history
    assert h_ref.names == h_comp.names
    worst = max(histories_agree(h_ref[c], h_comp[c]) for c in h_ref.columns)
    return worst, comp.controller.engine


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_both_engines_fly_the_same_shortened_flight(path: Path) -> None:
    scenario = load_scenario(path)
    scenario = replace(scenario, duration_s=min(FLIGHT_S, scenario.duration_s))
    kind = PlantKind.LINEAR if PlantKind.LINEAR in scenario.plants else scenario.plants[0]
    for i, spec in enumerate(scenario.controllers):
        worst, report = fly_both(scenario, kind, i)
        assert worst <= 1e-9, (spec.name, worst)
        assert report.parts == expected_parts(spec), report


def test_a_jsbsim_flight_through_the_faults_is_the_same() -> None:
    # the main job's efficient MPC through both faults (at 97.5 s) and the decisions after
    scenario = load_scenario(ROOT / "scenarios" / "helix_faults.yaml")
    faults = tuple(replace(f, t_s=f.t_s - 90.0) for f in scenario.faults)
    scenario = replace(scenario, duration_s=14.0, faults=faults)
    worst, report = fly_both(scenario, PlantKind.JSBSIM, 0)
    assert worst <= 1e-9, worst
    assert set(report.parts) == {"longitudinal.observer_bank", "lateral.observer_bank",
                                 "longitudinal.fault_decider", "lateral.fault_decider",
                                 "longitudinal.efficient_mpc", "lateral.efficient_mpc",
                                 "longitudinal.loop_step", "lateral.loop_step"}
    worst, report = fly_both(scenario, PlantKind.JSBSIM, 1)  # the integral-action MPC
    assert worst <= 1e-9, worst
    assert set(report.parts) == {"longitudinal.observer_bank", "lateral.observer_bank",
                                 "longitudinal.fault_decider", "lateral.fault_decider",
                                 "longitudinal.integral_mpc", "lateral.integral_mpc",
                                 "longitudinal.loop_step", "lateral.loop_step"}


def test_the_engine_key(tmp_path: Path) -> None:
    doc = yaml.safe_load((ROOT / "scenarios" / "lqr_linear_thesis.yaml").read_text())
    assert load_scenario(ROOT / "scenarios" / "lqr_linear_thesis.yaml").engine is Engine.COMPILED
    path = tmp_path / "ref.yaml"
    path.write_text(yaml.safe_dump({**doc, "engine": "reference"}))
    scenario = load_scenario(path)
    assert scenario.engine is Engine.REFERENCE
    again = tmp_path / "again.yaml"
    again.write_text(dump_resolved(scenario))
    assert load_scenario(again).engine is Engine.REFERENCE
    assert "engine" not in dump_resolved(replace(scenario, engine=Engine.COMPILED))


def test_a_bad_engine_is_one_clear_error(tmp_path: Path) -> None:
    doc = yaml.safe_load((ROOT / "scenarios" / "lqr_linear_thesis.yaml").read_text())
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**doc, "engine": "fast"}))
    with pytest.raises(Exception, match=r"engine.*'fast'.*compiled.*reference"):
        load_scenario(path)


def test_the_report_reads_back() -> None:
    report = EngineReport("compiled", ("lateral.observer_bank",), 0.25)
    assert EngineReport.from_json(report.to_json()) == report


def test_without_numba_nothing_is_swapped() -> None:
    # NUMBA_DISABLE_JIT runs kernels as plain Python: the engine keeps the numpy reference
    program = ("from flightsim.scenario import load_scenario, PlantKind\n"
               "from flightsim.scenario.build import build_setups, setup_run\n"
               "sc = load_scenario('scenarios/thesis_reduced_setpoints.yaml')\n"
               "_, c, _ = setup_run(sc, build_setups(sc)[PlantKind.LINEAR], sc.controllers[0])\n"
               "print(c.engine.name, len(c.engine.parts))\n")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", program], cwd=ROOT, env=env, text=True,
                         capture_output=True, timeout=300, check=True)
    assert out.stdout.split() == ["compiled", "0"]
