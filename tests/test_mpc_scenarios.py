"""The thesis's chapter-5 linear cases (§5.1) flown by the runner: limits, fallbacks, the N_p sweep.

Every scenario of issue 3 is flown once per module on the linear plant (no plots). The AFTI
scenario is cut to 40 s here (the setpoint change is at 30 s and the dual QP starts failing at
~32 s); the others run their full 60 s. Measured numbers are stated beside the assertions.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from flightsim.api import run_scenario_file
from flightsim.plants import library
from flightsim.resources import scenarios_dir
from flightsim.results.csv import read_history_csv
from flightsim.results.metrics import schedule_steps, step_metrics
from flightsim.scenario import load_scenario
from flightsim.sim.history import TimeHistory

LONGITUDINAL = scenarios_dir() / "thesis_f16_longitudinal.yaml"
LATERAL = scenarios_dir() / "thesis_f16_lateral.yaml"
AFTI = scenarios_dir() / "thesis_afti_coupled.yaml"
AFTI_TEST_DURATION_S = 40.0

#: Slack on the limits read back from the CSVs (values are written with 10 significant digits).
TOL = 1e-9


@pytest.fixture(scope="module")
def flown(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, dict[str, Any]]]:
    """Fly the three scenarios; return scenario name -> (output folder, summary.json)."""
    base = tmp_path_factory.mktemp("thesis")
    doc = yaml.safe_load(AFTI.read_text())
    doc["duration_s"] = AFTI_TEST_DURATION_S
    doc["setpoints"] = {cv: [p for p in steps if p[0] <= AFTI_TEST_DURATION_S]
                        for cv, steps in doc["setpoints"].items()}
    afti = base / "thesis_afti_coupled.yaml"
    afti.write_text(yaml.safe_dump(doc, sort_keys=False))
    out: dict[str, tuple[Path, dict[str, Any]]] = {}
    for path, status in ((LONGITUDINAL, 0), (LATERAL, 0), (afti, None)):
        code = run_scenario_file(path, base / "runs", plots=False)
        name = load_scenario(path).name
        folder = base / "runs" / name
        summary = json.loads((folder / "summary.json").read_text())
        if status is not None:
            assert code == status, [r["reason"] for r in summary["runs"]]
        out[name] = (folder, summary)
    return out


def runs(flown: dict[str, tuple[Path, dict[str, Any]]], scenario: str) -> dict[str, Any]:
    return {r["controller"]: r for r in flown[scenario][1]["runs"]}


def history(flown: dict[str, tuple[Path, dict[str, Any]]], scenario: str,
            controller: str) -> TimeHistory:
    folder, summary = flown[scenario]
    run = next(r for r in summary["runs"] if r["controller"] == controller)
    return read_history_csv(folder / run["timeseries"])


SCENARIOS = ("thesis_f16_longitudinal", "thesis_f16_lateral", "thesis_afti_coupled")


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_every_applied_input_respects_position_and_rate_limits(
        flown: dict[str, tuple[Path, dict[str, Any]]], scenario: str) -> None:
    folder, summary = flown[scenario]
    s = load_scenario(folder / "scenario.resolved.yaml")
    model = library.to_si(library.load_model(s.model.loops[0][1]))  # type: ignore[union-attr]
    assert len(summary["runs"]) == len(s.controllers)
    for spec, run in zip(s.controllers, summary["runs"], strict=True):
        assert run["constraint_violations"] == 0, run["name"]
        h = read_history_csv(folder / run["timeseries"])
        assert np.all(np.isfinite(h.data)), run["name"]
        every = round(spec.dt_s / s.plant_dt_s)
        lims = s.limits_for(spec)
        for j, (surface, u0) in enumerate(zip(lims.names, model.u0, strict=True)):
            u = h[f"u_{surface}"]
            assert u.min() >= lims.position_min[j] - TOL, (run["name"], surface)
            assert u.max() <= lims.position_max[j] + TOL, (run["name"], surface)
            moves = np.diff(np.concatenate([[u0], u[::every]]))  # from trim, step by step
            assert np.max(np.abs(moves)) <= lims.rate_max_per_s[j] * spec.dt_s + TOL, (
                run["name"], surface, np.max(np.abs(moves)))


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_qp_statistics_match_the_time_history(flown: dict[str, tuple[Path, dict[str, Any]]],
                                              scenario: str) -> None:
    folder, summary = flown[scenario]
    for run in summary["runs"]:
        qp = run["qp"]
        h = read_history_csv(folder / run["timeseries"])
        mode = h["qp_mode_loop"][:-1]  # one row per controller step (dt_s = plant_dt_s); the
        it = h["qp_iter_loop"][:-1]    # last row only holds the last command
        assert qp["steps"] == mode.size
        assert qp["solves"] == qp["steps"] - qp["unconstrained_steps"]
        assert qp["unconstrained_steps"] == np.sum(mode == 0)
        assert qp["fallbacks"] == np.sum(mode == 2)
        assert qp["solves"] == np.sum(mode > 0)
        if qp["solves"]:
            assert qp["iterations_max"] == it.max()
            assert_allclose(qp["iterations_mean"], it[mode > 0].mean(), rtol=1e-12)
            assert qp["iterations_min"] >= 1
            assert qp["constraint_use"] == pytest.approx(qp["solves"] / qp["steps"])


def test_np_sweep_overshoot_decreases_with_the_horizon(
        flown: dict[str, tuple[Path, dict[str, Any]]]) -> None:
    """Thesis Fig. 5.4: 45 % / 6.5 % / 0 / 0 for N_p = 0.5 / 1 / 2 / 3.5 s.

    Measured on the +3.048 m/s v step at 1 s (overshoot beyond the setpoint, per cent of the
    step): 21.1 / 0 / 0 / 0. Against the final value (stepinfo): 41.0 / 44.8 / 10.9 / 7.3 -- the
    controllers with N_p >= 1 s leave a 0.4-2.1 m/s offset (no integral action, the model's
    negligible throttle), so the setpoint-based number is the one compared with the thesis.
    """
    r = runs(flown, "thesis_f16_longitudinal")
    overshoot = {}
    for np_s in ("0.5", "1", "2", "3.5"):
        step = r[f"empc-np{np_s}"]["step_response"]["v_mps"][0]
        assert step["t_step_s"] == pytest.approx(1.0)
        assert step["setpoint_to"] - step["setpoint_from"] == pytest.approx(3.048)
        overshoot[np_s] = step["overshoot_pct"]
    assert overshoot["0.5"] > overshoot["1"] >= overshoot["2"] >= overshoot["3.5"]
    assert overshoot["0.5"] == pytest.approx(21.1, abs=0.5)
    assert overshoot["2"] == overshoot["3.5"] == 0.0
    # N_p = 0.5 s oscillates: it also overshoots its own final value most
    finals = {k: r[f"empc-np{k}"]["step_response"]["v_mps"][0]["overshoot_final_pct"]
              for k in overshoot}
    assert finals["0.5"] > 30.0 and finals["2"] < 15.0 and finals["3.5"] < 15.0


def test_hildreth_and_pqp_fly_the_same_inputs(
        flown: dict[str, tuple[Path, dict[str, Any]]]) -> None:
    """Table 5.3: both solvers converge on every step; measured HQP mean 2.00 iterations
    (max 4), PQP mean 2.23 (max 144) on 761 active QPs (thesis: 2.05 / 177 and 15.55 / 3631)."""
    r = runs(flown, "thesis_f16_longitudinal")
    assert r["empc"]["qp"]["solves"] == r["empc-pqp"]["qp"]["solves"] > 0
    for name in ("empc", "empc-pqp"):
        assert r[name]["qp"]["fallbacks"] == 0
        assert r[name]["qp"]["statuses"] == {"converged": r[name]["qp"]["solves"]}
    assert r["empc"]["qp"]["iterations_mean"] < 3.0
    assert r["empc-pqp"]["qp"]["iterations_max"] > r["empc"]["qp"]["iterations_max"]
    a = history(flown, "thesis_f16_longitudinal", "empc")
    b = history(flown, "thesis_f16_longitudinal", "empc-pqp")
    for s in ("u_throttle", "u_elevator"):
        assert_allclose(a[s], b[s], atol=1e-5)


def test_unconstrained_variant_would_exceed_the_elevator_limit(
        flown: dict[str, tuple[Path, dict[str, Any]]]) -> None:
    """Fig. 5.2: the unconstrained law (R = diag(2, 50)) asks for more elevator than the
    limit (measured: up to 2.64 rad against 0.4363 rad, and 268 rad/s against 1.04 rad/s); the
    actuator clips it, and h, v track as with the constrained MPC (v RMS error 1.317 against
    1.318 m/s)."""
    r = runs(flown, "thesis_f16_longitudinal")
    unc = r["empc-unconstrained"]
    assert unc["qp"]["solves"] == 0 and unc["qp"]["unconstrained_steps"] == unc["qp"]["steps"]
    elevator = unc["unconstrained_input"]["elevator"]
    assert elevator["max"] > 0.4363 + 1.0 and elevator["position_excess"] > 1.0
    assert elevator["steps_outside_position"] > 0
    assert elevator["rate_demand_max_per_s"] > 10 * 1.04
    assert unc["input_clips"]["elevator"] > 0 and unc["constraint_violations"] == 0
    h = history(flown, "thesis_f16_longitudinal", "empc-unconstrained")
    assert h["unc_elevator"].max() == pytest.approx(elevator["max"], rel=1e-9)
    for cv in ("h_m", "v_mps"):
        assert_allclose(unc["tracking_error"][cv]["rms"], r["empc"]["tracking_error"][cv]["rms"],
                        rtol=0.02)


def test_heading_loop_turns_30_degrees_within_the_bank_limit(
        flown: dict[str, tuple[Path, dict[str, Any]]]) -> None:
    """Fig. 5.7: the psi step is tracked without steady-state error, slowly because phi is
    limited to 0.3 rad. Measured: overshoot 0.94 %, 2 % settling 31.2 s after the step, final
    error 1.3e-6 rad, sideslip within 0.0065 rad; 187 active QPs, no fallback."""
    for name, run in runs(flown, "thesis_f16_lateral").items():
        h = history(flown, "thesis_f16_lateral", name)
        assert h["sp_phi_rad"].max() <= 0.3 + 1e-12 and h["sp_phi_rad"].min() >= -0.3 - 1e-12
        assert h["sp_phi_rad"].max() == pytest.approx(0.3)
        assert h["sp_psi_rad"][-1] == pytest.approx(math.radians(30.0))
        (step,) = run["step_response"]["psi_rad"]
        assert step["overshoot_pct"] < 2.0
        assert abs(step["steady_state_error"]) < 1e-4
        assert 20.0 < step["settling_time_s"] < 40.0  # 0.52 rad at ~0.02 rad/s takes ~26 s
        assert run["tracking_error"]["beta_rad"]["max_abs"] < 0.01
        assert run["qp"]["fallbacks"] == 0 and run["qp"]["solves"] > 0


def test_afti_with_table_5_6_falls_back_and_x20_stays_feasible(
        flown: dict[str, tuple[Path, dict[str, Any]]]) -> None:
    """§5.1.3: with the Table 5.6 rate limits the dual QP fails after the 30 s setpoint change
    (measured over 40 s: 794 fallbacks in 915 active QPs, 707 at the 200-sweep cap, 87 flagged
    infeasible); with the tail rate limits x20 it converges at every step (at most 89 sweeps).
    Neither run ever produces a non-finite value."""
    r = runs(flown, "thesis_afti_coupled")
    strict, soft = r["empc"], r["empc-tail-x20"]
    assert strict["qp"]["fallbacks"] > 100
    assert set(strict["qp"]["statuses"]) <= {"converged", "iteration_cap",
                                              "infeasible_suspected"}
    assert strict["qp"]["statuses"].get("iteration_cap", 0) > 0
    h = history(flown, "thesis_afti_coupled", "empc")
    assert np.all(np.isfinite(h.data))
    fallback_t = h.t_s[:-1][h["qp_mode_loop"][:-1] == 2]  # the last row holds the last step
    assert fallback_t.size == strict["qp"]["fallbacks"] and fallback_t.min() > 30.0
    assert soft["status"] == "completed"
    assert soft["qp"]["fallbacks"] == 0 and soft["qp"]["solves"] > 0
    assert soft["qp"]["statuses"] == {"converged": soft["qp"]["solves"]}
    assert soft["qp"]["iterations_max"] < 200
    assert not np.any(history(flown, "thesis_afti_coupled", "empc-tail-x20")["qp_mode_loop"]
                      == 2)


# --- step-response metrics on a known second-order response ---------------------------------


def _second_order(t: np.ndarray, zeta: float, omega: float) -> np.ndarray:
    wd = omega * math.sqrt(1.0 - zeta**2)
    phase = math.acos(zeta)
    return 1.0 - np.exp(-zeta * omega * t) * np.sin(wd * t + phase) / math.sqrt(1.0 - zeta**2)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_step_metrics_of_a_second_order_response(zeta: float) -> None:
    omega, dt, t0 = 2.0, 1e-3, 1.0
    t = np.arange(0.0, 40.0 + dt / 2, dt)
    y = np.where(t >= t0, _second_order(np.maximum(t - t0, 0.0), zeta, omega), 0.0)
    m = step_metrics(t, y, t_step_s=t0, setpoint_from=0.0, setpoint_to=1.0)
    expected_os = 100.0 * math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2))
    assert_allclose(m.overshoot_pct, expected_os, rtol=1e-5)
    assert_allclose(m.overshoot_final_pct, expected_os, rtol=1e-4)
    assert_allclose(m.peak_time_s, math.pi / (omega * math.sqrt(1.0 - zeta**2)), atol=dt)
    assert abs(m.steady_state_error) < 1e-6  # the envelope after 39 s
    # 2 % settling: the last time the response is outside the band, found on a finer grid
    fine = np.arange(0.0, 39.0, dt / 10)
    outside = fine[np.abs(_second_order(fine, zeta, omega) - 1.0) > 0.02]
    assert_allclose(m.settling_time_s, outside.max(), atol=2 * dt)
    assert m.settling_time_s < 4.6 / (zeta * omega)  # the classical envelope bound


def test_step_metrics_with_an_offset_and_a_window() -> None:
    """A response that settles 0.5 short of its setpoint: overshoot against the setpoint and
    against the final value differ; the window ends at the next step."""
    dt = 1e-3
    t = np.arange(0.0, 30.0 + dt / 2, dt)
    s = _second_order(np.maximum(t - 2.0, 0.0), 0.3, 3.0)
    y = np.where(t < 2.0, 2.0, 2.0 + 2.5 * s)      # setpoint 2 -> 5, response 2 -> 4.5
    y[t >= 20.0] = -1.0                           # what happens after the next step is ignored
    m = step_metrics(t, y, t_step_s=2.0, t_end_s=20.0, setpoint_from=2.0, setpoint_to=5.0)
    os = math.exp(-math.pi * 0.3 / math.sqrt(1 - 0.09))
    assert_allclose(m.overshoot_final_pct, 100 * os, rtol=1e-4)
    assert_allclose(m.overshoot_pct, 100 * max(0.0, 2.0 + 2.5 * (1 + os) - 5.0) / 3.0, rtol=1e-4)
    assert_allclose(m.steady_state_error, 0.5, atol=1e-6)
    assert m.t_end_s == 20.0 and m.final == pytest.approx(4.5, abs=1e-6)
    # a step down is measured in its own direction
    down = step_metrics(t, 7.0 - y, t_step_s=2.0, t_end_s=20.0, setpoint_from=5.0,
                        setpoint_to=2.0)
    assert_allclose(down.overshoot_pct, m.overshoot_pct, rtol=1e-9)


def test_step_metrics_refuse_a_non_step() -> None:
    t = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match="does not change"):
        step_metrics(t, t, t_step_s=0.0, setpoint_from=1.0, setpoint_to=1.0)
    with pytest.raises(ValueError, match="fewer than two"):
        step_metrics(t, t, t_step_s=1.0, setpoint_from=0.0, setpoint_to=1.0, t_end_s=0.5)


def test_schedule_steps() -> None:
    steps = ((0.0, 0.0), (5.0, 2.0), (7.0, 2.0), (9.0, -1.0))
    assert schedule_steps(steps, 20.0) == [(5.0, 9.0, 0.0, 2.0), (9.0, 20.0, 2.0, -1.0)]
    assert schedule_steps((), 20.0) == []
