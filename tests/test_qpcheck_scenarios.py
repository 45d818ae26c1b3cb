"""qp-check on every shipped scenario kind, and the Fig. B.1 iteration tool (issue 19, item 3).

Every shipped scenario with a constrained MPC is flown shortened (linear plant, one MPC) by the
same recorder ``qp-check`` uses, which flies each run's guidance, heading loop and setpoints as
``run`` does: each must record QPs. The iteration tool is checked against an independent
reference (scipy's eigenvalues for the Gauss-Seidel rate, daqp-free: the dual active set's exact
solution is what the re-solves must reach).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import flightsim.onerun
from controllers.qp import DualQP, active_set
from flightsim import cli
from flightsim.resources import scenarios_dir
from flightsim.tools.qpiterations import (
    MAX_ITER,
    STARTS,
    gauss_seidel_rate,
    iteration_traces,
    loop_diagnostics,
    trace,
)

SHIPPED = sorted(scenarios_dir().glob("*.yaml"))
MPC_TYPES = ("empc", "impc")
SHORT_S = 10.0
"""Flight length of the shortened runs: every guided file's MPCs hit a constraint by then."""


def _doc(path: Path) -> dict[str, Any]:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


def _has_mpc(path: Path) -> bool:
    return any(c["type"] in MPC_TYPES for c in _doc(path)["controllers"])


def _first_change_s(doc: dict[str, Any]) -> float:
    """Time of the first setpoint change (0 without one): the shortened flight must reach it."""
    times = []
    for schedule in doc.get("setpoints", {}).values():
        points = schedule["linear"] if isinstance(schedule, dict) else schedule
        times += [t for t, value in points if value != 0.0]
    times += [t for t, value in doc.get("heading_loop", {}).get("psi_setpoints", []) if value]
    return min(times, default=0.0)


def shortened(path: Path, folder: Path) -> Path:
    """``path`` on the linear plant with one MPC (the integral-action one when there is one)."""
    doc = _doc(path)
    mpcs = [c for c in doc["controllers"] if c["type"] in MPC_TYPES]
    doc["controllers"] = [next((c for c in mpcs if c["type"] == "impc"), mpcs[0])]
    duration = max(SHORT_S, _first_change_s(doc) + 5.0)
    doc.update(duration_s=min(duration, doc["duration_s"]), plants=["linear"])
    end = doc["duration_s"]
    doc["faults"] = [f for f in doc.get("faults", []) if f["t_s"] < end]
    for schedule in doc.get("setpoints", {}).values():
        points = schedule["linear"] if isinstance(schedule, dict) else schedule
        points[:] = [p for p in points if p[0] <= end]
    if "heading_loop" in doc:
        psi = doc["heading_loop"]["psi_setpoints"]
        psi[:] = [p for p in psi if p[0] <= end]
    # the exact solver: this checks what is recorded, and Hildreth's 50,000-sweep stalls on
    # some files (thesis_reduced_setpoints_faults) cost seconds without changing that
    for spec in doc["controllers"]:
        for key in ("loop", "longitudinal", "lateral"):
            if key in spec:
                spec[key]["solver"] = "active_set"
                spec[key].pop("solver_options", None)
    if "guidance" in doc:
        doc["guidance"]["capture_s"] = min(doc["guidance"].get("capture_s", 20.0), duration / 2)
    out = folder / path.name
    out.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return out


@pytest.mark.parametrize("path", [p for p in SHIPPED if _has_mpc(p)],
                         ids=[p.stem for p in SHIPPED if _has_mpc(p)])
def test_every_shipped_mpc_scenario_records_qps(path: Path, tmp_path: Path) -> None:
    recorded = flightsim.onerun.record_qps(shortened(path, tmp_path))
    assert recorded and all(len(qps) > 0 for qps in recorded.values()), \
        {k: len(v) for k, v in recorded.items()}


def test_guided_kinds_are_all_covered() -> None:
    """The parametrisation above reaches every guidance law and trajectory that is shipped."""
    kinds = {(d["guidance"].get("law", "algorithm2"), d["guidance"]["trajectory"])
             for d in map(_doc, SHIPPED) if "guidance" in d}
    assert kinds == {("algorithm2", "semi_helix"), ("algorithm2", "single_waypoint"),
                     ("algorithm2", "waypoints"), ("path_following", "semi_helix"),
                     ("path_following", "waypoints")}


def test_an_lqr_scenario_records_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                         ) -> None:
    path = scenarios_dir() / "lqr_altitude_step.yaml"
    doc = _doc(path)
    doc.update(duration_s=6.0, plants=["linear"])
    short = tmp_path / "lqr.yaml"
    short.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert cli.main(["qp-check", str(short)]) == 2
    err = capsys.readouterr().err
    assert "no QP recorded" in err and err.count("\n") == 1


@pytest.fixture(scope="module")
def waypoint_qps(tmp_path_factory: pytest.TempPathFactory) -> list[Any]:
    """The Fig. B.1 scenario's QPs, the first 8 s (its last QP is at ~6 s)."""
    doc = _doc(scenarios_dir() / "thesis_waypoint_impc_qp.yaml")
    doc.update(duration_s=8.0)
    doc["guidance"]["capture_s"] = 4.0
    path = tmp_path_factory.mktemp("figb1") / "figb1.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return [qp for run in flightsim.onerun.record_qps(path).values() for qp in run]


def test_the_re_solves_reach_the_exact_minimiser(waypoint_qps: list[Any]) -> None:
    """Counts are only meaningful for solves that converged to the QP's solution."""
    assert {qp.loop for qp in waypoint_qps} == {"longitudinal", "lateral"}
    traces = iteration_traces(waypoint_qps)
    assert {(t.solver, t.start) for t in traces} == {(s, st) for s in ("hildreth", "pqp")
                                                    for st in STARTS}
    for t in traces:
        assert t.iterations.size == sum(qp.loop == t.loop for qp in waypoint_qps)
        assert not t.capped.any() and np.all(t.iterations >= 1) and np.all(t.iterations < MAX_ITER)
    qp = next(q for q in waypoint_qps if q.loop == "lateral")
    dual = DualQP(qp.H, qp.M)
    exact, _ = dual.solve(qp.f, qp.gamma, active_set.solve_dual)
    from controllers.qp import hildreth

    U, res = dual.solve(qp.f, qp.gamma, hildreth.solve_dual)
    assert res.converged
    assert_allclose(U, exact, rtol=0.0, atol=1e-6 * max(1.0, float(np.abs(exact).max())))


def test_warm_starts_never_cost_hildreth_sweeps(waypoint_qps: list[Any]) -> None:
    """A warm start worse than the cold one is dropped (controllers.qp._common.warm_or_cold)."""
    for loop in ("longitudinal", "lateral"):
        qps = [q for q in waypoint_qps if q.loop == loop]
        cold, warm = trace(qps, "hildreth", "cold"), trace(qps, "hildreth", "warm")
        assert np.all(warm.iterations <= cold.iterations), loop


def test_the_thesis_stop_is_never_stricter(waypoint_qps: list[Any]) -> None:
    """Algorithm 3's change test alone stops no later than the change test plus certificate."""
    for loop in ("longitudinal", "lateral"):
        qps = [q for q in waypoint_qps if q.loop == loop]
        assert np.all(trace(qps, "hildreth", "thesis-stop").iterations
                      <= trace(qps, "hildreth", "cold").iterations), loop


def test_gauss_seidel_rate_against_its_closed_form() -> None:
    """For a 2×2 SPD block the rate is W₁₂² / (W₁₁ W₂₂) (the eigenvalues of −(D+L)⁻¹U)."""
    for w12 in (0.0, 0.3, 0.9, 0.999):
        W = np.array([[2.0, w12 * np.sqrt(6.0)], [w12 * np.sqrt(6.0), 3.0]])
        assert_allclose(gauss_seidel_rate(W), w12**2, rtol=1e-12, atol=1e-15)
    assert gauss_seidel_rate(np.array([[5.0]])) == 0.0


def test_diagnostics_find_the_binding_sets(waypoint_qps: list[Any]) -> None:
    diags = {d.loop: d for d in loop_diagnostics(waypoint_qps)}
    for loop, d in diags.items():
        assert sum(d.binding.values()) == d.qps == sum(q.loop == loop for q in waypoint_qps)
        assert d.decision_vars == 2 and d.directions == 4  # N_c 1, two inputs, merged rows
        H = next(q.H for q in waypoint_qps if q.loop == loop)
        assert_allclose(d.cond_H, np.linalg.cond(H), rtol=1e-9)


def test_qp_check_iterations_writes_the_figure(waypoint_qps: list[Any], tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    import flightsim.tools.qpcheck as qpcheck

    monkeypatch.setattr(qpcheck, "scenario_records", lambda path: list(waypoint_qps))
    figure = tmp_path / "figb1.png"
    assert cli.main(["qp-check", "thesis_waypoint_impc_qp", "--iterations", str(figure)]) == 0
    out = capsys.readouterr().out
    assert figure.stat().st_size > 10_000
    assert "thesis-stop" in out and "rho_GS" in out


def test_an_unknown_figure_suffix_is_refused_before_flying(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    import flightsim.tools.qpcheck as qpcheck

    def no_flight(path: Path) -> list[Any]:
        raise AssertionError("flew before checking --iterations")

    monkeypatch.setattr(qpcheck, "scenario_records", no_flight)
    bad = tmp_path / "figb1.txt"
    assert cli.main(["qp-check", "thesis_waypoint_impc_qp", "--iterations", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --iterations") and err.count("\n") == 1
    assert not bad.exists()
