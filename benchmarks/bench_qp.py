"""QP solve times on the thesis §5.1.1 QPs and the main job's, every solver side by side.

Run: ``python benchmarks/bench_qp.py [--passes N] [--no-compile-time] [--no-main-job]``.

Sections: the main job (``scenarios/helix_faults.yaml``) recorded noise-free and with 0.5 m/s
airspeed noise (``noise: {measurement_std: {airspeed_mps: 0.5}}``), every recorded QP re-solved
warm by the dual active-set solver, Hildreth and PQP (``DualQP.solve``, compiled), the
persistent OSQP session and daqp/quadprog through qpsolvers, with iterations and would-be
fallbacks (not CONVERGED); the noisy main job flown closed loop with ``solver: active_set``
(its fallbacks counted); the public benchmark QPs (``controllers.qp.problems``) against daqp;
then the original §5.1.1 tables. The QPs are those recorded
from ``scenarios/thesis_f16_longitudinal.yaml`` (``flightsim.onerun.record_qps``); while that
file or the recorder is absent, the same controller (Tables 5.1–5.2: dT 0.01 s, N_p 1.5/2.0 s,
Q diag(1, 49), R diag(20, 50), the Table 5.1 limits about the Table 5.2 trim) is flown on its own
linear model with h and v steps, and the output says so.

Each solver re-solves every *active* QP (unconstrained optimum infeasible) in recording order,
warm started from its previous solution in the same run and loop where it can be (Hildreth, PQP,
the persistent OSQP object); every call is timed with ``perf_counter_ns`` and the table gives the
median and 99th percentile over all calls of all passes (the timer brackets the solver call
alone, not the harness's bookkeeping). Passes alternate between the solvers, after one warm-up
pass each. Machines are noisy: compare ratios.

Hildreth and PQP run as the controllers run them: ``DualQP.solve`` with the registered
``solve_dual``, i.e. the compiled kernel (``controllers/qp/kernels.py``). The "numpy reference"
rows pass ``solve_dual_numpy`` instead, which takes DualQP's numpy path: the implementation the
kernel replaced and is tested against. Further tables split one warm ``DualQP.solve`` and one
constrained ``EfficientMPC.step`` into their parts, and time the kernels' first call in a fresh
process with an empty numba cache (compilation) and with a filled one (cache load).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import timeit
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import qpsolvers
import scipy.sparse

from controllers.mpc import ActuatorLimits, EfficientMPC, StepInfo, StepMode
from controllers.qp import SOLVERS, DualQP, _common, active_set, hildreth, pqp, problems
from controllers.qp.reference import OSQPSession
from controllers.qp.types import DualResult, DualStatus
from flightsim.plants.library import load_model, to_si
from flightsim.resources import scenarios_dir
from flightsim.scenario.controllers._common import DEFAULT_SOLVER
from flightsim.sim.qprecord import RecordedQP
from flightsim.tools.qpcheck import (
    BACKEND_SETTINGS,
    REFERENCE_SETTINGS,
    fly_efficient_mpc,
    solver_output_silenced,
)

SCENARIO = scenarios_dir() / "thesis_f16_longitudinal.yaml"
TARGET_HILDRETH_US = 10.0
"""Issue 3: Hildreth's median warm solve ≤ 10 µs …"""
TARGET_OSQP_RATIO = 10.0
"""… and ≥ 10× faster than the persistent OSQP session."""
TARGET_STEP_US = 15.0
"""Issue 3: the efficient MPC's step on its unconstrained path ≤ 15 µs median."""


# --- the QPs ----------------------------------------------------------------------------------


def thesis_controller(limits: bool = True) -> tuple[EfficientMPC, Any]:
    """Return the §5.1.1 efficient MPC (Tables 5.1, 5.2) on the SI §4.2.2 model, and the model."""
    model = to_si(load_model("f16_longitudinal"))
    box = None
    if limits:
        box = ActuatorLimits.from_values(model.inputs, np.array([0.0, -0.4363]) - model.u0,
                                         np.array([1.0, 0.4363]) - model.u0,
                                         [-4.0, -1.04], [4.0, 1.04])
    mpc = EfficientMPC(model.A, model.B, model.C, model.H, horizons_s=[1.5, 2.0],
                       Q=np.diag([1.0, 49.0]), R=np.diag([20.0, 50.0]), dT=0.01, limits=box)
    return mpc, model


def setpoints(n_steps: int, dT: float = 0.01) -> list[np.ndarray]:
    """Return the CV setpoints: h +30 m at 1 s, +60 m in 5–15 s; v +5 m/s from 5 s (SI)."""
    out = []
    for k in range(n_steps):
        t = k * dT
        h = 60.0 if 5.0 <= t < 15.0 else (30.0 if t >= 1.0 else 0.0)
        out.append(np.array([h, 5.0 if t >= 5.0 else 0.0]))
    return out


def load_qps() -> tuple[list[RecordedQP], str]:
    """Return the scenario's recorded QPs (or generated ones) and where they come from."""
    from flightsim.onerun import record_qps

    if SCENARIO.is_file():
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            runs = record_qps(SCENARIO)
        return [qp for run in runs.values() for qp in run], f"recorded from {SCENARIO.name}"
    mpc, _ = thesis_controller()
    qps = fly_efficient_mpc(mpc, setpoints(6000), u0=np.zeros(2), run="generated")
    return qps, "GENERATED (scenario or record_qps absent): §5.1.1 controller on its linear model"


def is_active(qp: RecordedQP) -> bool:
    """Whether the unconstrained minimiser violates the constraints."""
    U = np.linalg.solve(qp.H, -np.asarray(qp.f))
    return bool(np.any(np.asarray(qp.M) @ U > np.asarray(qp.gamma)))


# --- timing -----------------------------------------------------------------------------------


Solver = Callable[[RecordedQP], float]
"""Solves one QP record and returns the µs of the solver call alone (no bookkeeping)."""


def _time_sequence(qps: Sequence[RecordedQP], make: Callable[[], Solver], passes: int
                   ) -> list[float]:
    """Per-call times in µs of a solver over the QPs, ``passes`` times (fresh state each pass)."""
    times = []
    for _ in range(passes):
        solve = make()
        times += [solve(qp) for qp in qps]
    return times


def _dual_maker(solve_dual: Callable[..., Any], warm: bool, merge: bool = True
                ) -> Callable[[], Solver]:
    def make() -> Solver:
        duals: dict[tuple[str, str], DualQP] = {}
        lams: dict[tuple[str, str], Any] = {}

        def solve(qp: RecordedQP) -> float:
            key = (qp.run, qp.loop)
            if key not in duals:
                duals[key] = DualQP(qp.H, qp.M, merge_parallel=merge)
            dual, lam0, f, gamma = duals[key], lams.get(key), qp.f, qp.gamma
            start = time.perf_counter_ns()
            _, res = dual.solve(f, gamma, solve_dual, lam0)
            elapsed = (time.perf_counter_ns() - start) / 1e3
            if warm and res.converged:
                lams[key] = res.lam
            return elapsed
        return solve
    return make


def _session_maker() -> Solver:
    sessions: dict[tuple[str, str], OSQPSession] = {}

    def solve(qp: RecordedQP) -> float:
        key = (qp.run, qp.loop)
        if key not in sessions:
            sessions[key] = OSQPSession(qp.H, qp.M)
        session, f, gamma = sessions[key], qp.f, qp.gamma
        start = time.perf_counter_ns()
        session.solve(f, gamma)
        return (time.perf_counter_ns() - start) / 1e3
    return solve


class _QPSolversCall:
    """A fresh qpsolvers solve per QP; matrices converted beforehand (sparse for OSQP)."""

    def __init__(self, backend: str, qps: Sequence[RecordedQP]) -> None:
        self.backend = backend
        self.settings = dict(REFERENCE_SETTINGS) if backend == "osqp" else {}
        convert: Callable[[Any], Any] = scipy.sparse.csc_matrix if backend == "osqp" else np.asarray
        self.matrices = {id(qp): (convert(qp.H), convert(qp.M)) for qp in qps}

    def __call__(self) -> Solver:
        def solve(qp: RecordedQP) -> float:
            (P, G), f, gamma = self.matrices[id(qp)], qp.f, qp.gamma
            start = time.perf_counter_ns()
            qpsolvers.solve_qp(P, f, G, gamma, solver=self.backend, **self.settings)
            return (time.perf_counter_ns() - start) / 1e3
        return solve


def _stats(times: Sequence[float]) -> tuple[float, float]:
    return statistics.median(times), float(np.percentile(times, 99))


HILDRETH_WARM = "hildreth warm (DualQP, kernel)"
OSQP_SESSION = "osqp persistent session"


def solver_table(qps: Sequence[RecordedQP], passes: int) -> list[tuple[str, int, float, float]]:
    """Rows (solver, calls, median µs, p99 µs); the first row is Hildreth warm."""
    makers: dict[str, Callable[[], Solver]] = {
        HILDRETH_WARM: _dual_maker(hildreth.solve_dual, warm=True),
        "pqp warm (DualQP, kernel)": _dual_maker(pqp.solve_dual, warm=True),
        OSQP_SESSION: _session_maker,
    }
    for backend in ("osqp", "daqp", "quadprog"):
        if backend in qpsolvers.available_solvers:
            makers[f"{backend} via qpsolvers"] = _QPSolversCall(backend, qps)
    makers |= {
        "hildreth cold (DualQP, kernel)": _dual_maker(hildreth.solve_dual, warm=False),
        "hildreth warm, thesis M unmerged": _dual_maker(hildreth.solve_dual, warm=True,
                                                        merge=False),
        "pqp warm, thesis M unmerged": _dual_maker(pqp.solve_dual, warm=True, merge=False),
        "hildreth warm, numpy reference": _dual_maker(hildreth.solve_dual_numpy, warm=True),
        "pqp warm, numpy reference": _dual_maker(pqp.solve_dual_numpy, warm=True),
    }
    times: dict[str, list[float]] = {name: [] for name in makers}
    with solver_output_silenced():
        for make in makers.values():  # warm-up pass: kernels compiled or loaded, caches filled
            _time_sequence(qps, make, 1)
        for _ in range(passes):  # interleaved: a noisy spell of the machine hits every solver
            for name, make in makers.items():
                times[name] += _time_sequence(qps, make, 1)
    return [(name, len(t), *_stats(t)) for name, t in times.items()]


def kernel_agreement(qps: Sequence[RecordedQP]) -> tuple[float, float, int]:
    """Max |ΔU|, max |Δλ| and iteration-count mismatches, kernel against numpy reference."""
    du = dlam = 0.0
    mismatches = 0
    for solve_dual, reference in ((hildreth.solve_dual, hildreth.solve_dual_numpy),
                                  (pqp.solve_dual, pqp.solve_dual_numpy)):
        duals: dict[tuple[str, str], DualQP] = {}
        lams: dict[tuple[str, str], Any] = {}
        for qp in qps:
            key = (qp.run, qp.loop)
            dual = duals.setdefault(key, DualQP(qp.H, qp.M))
            U, res = dual.solve(qp.f, qp.gamma, solve_dual, lam0=lams.get(key))
            U_ref, ref = dual.solve(qp.f, qp.gamma, reference, lam0=lams.get(key))
            du = max(du, float(np.max(np.abs(U - U_ref))))
            dlam = max(dlam, float(np.max(np.abs(res.lam - ref.lam), initial=0.0)))
            mismatches += res.iterations != ref.iterations or res.status is not ref.status
            if res.converged:
                lams[key] = res.lam
    return du, dlam, mismatches


def step_table(passes: int) -> list[tuple[str, int, float, float]]:
    """EfficientMPC.step timed on its unconstrained path (no limits, limits) and its QP path."""
    sps = setpoints(3000)
    flights: dict[bool, list[tuple[np.ndarray, np.ndarray, np.ndarray, StepMode]]] = {}
    for limits in (False, True):
        mpc, _ = thesis_controller(limits)
        steps = []
        x, u = np.zeros(mpc.A.shape[0]), np.zeros(2)
        for sp in sps:  # the flight's states, so that the timed steps are realistic
            u_new, info = mpc.step(x, sp, u)
            steps.append((x.copy(), sp, u.copy(), info.mode))
            x, u = mpc.A @ x + mpc.B @ u_new, u_new
        flights[limits] = steps
    cases = (
        ("empc step, no limits", False, StepMode.SOLVED_UNCONSTRAINED),
        ("empc step, limits, unconstrained optimum feasible", True, StepMode.SOLVED_UNCONSTRAINED),
        ("empc step, limits, QP (warm Hildreth)", True, StepMode.SOLVED_QP),
    )
    rows = []
    for label, limits, mode in cases:
        mpc, _ = thesis_controller(limits)
        times = []
        for _ in range(passes):
            mpc.reset()
            for x_k, sp_k, u_k, mode_k in flights[limits]:  # in flight order: warm starts hold
                start = time.perf_counter_ns()
                mpc.step(x_k, sp_k, u_k)
                elapsed = (time.perf_counter_ns() - start) / 1e3
                if mode_k is mode:
                    times.append(elapsed)
        rows.append((label, len(times), *_stats(times)))
    return rows


# --- the main job, noise-free and noisy -------------------------------------------------------

MAIN_JOB = scenarios_dir() / "helix_faults.yaml"
NOISE = {"measurement_std": {"airspeed_mps": 0.5}}
"""The noisy variant of the main job: 0.5 m/s white noise on the airspeed the MPCs see."""


def main_job_file(folder: Path, *, noisy: bool, solver: str | None = None) -> Path:
    """Write the main job (optionally noisy, optionally with every MPC loop on ``solver``)."""
    import yaml

    doc = yaml.safe_load(MAIN_JOB.read_text())
    if noisy:
        doc["noise"] = dict(NOISE)
    if solver is not None:
        for controller in doc["controllers"]:
            for loop in ("longitudinal", "lateral"):
                if loop in controller:
                    controller[loop]["solver"] = solver
    name = f"helix_faults{'_noisy' if noisy else ''}{'_' + solver if solver else ''}"
    doc["name"] = name
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def record(path: Path) -> list[RecordedQP]:
    """Every QP the scenario's MPCs invoked (quietly)."""
    from flightsim.onerun import record_qps

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        runs = record_qps(path)
    return [qp for run in runs.values() for qp in run]


def _counting_dual(solve_dual: Callable[..., Any]) -> Callable[[Sequence[RecordedQP]],
                                                               tuple[int, float, int]]:
    """Warm re-solve in order: (fallbacks, mean iterations, max iterations)."""
    def run(qps: Sequence[RecordedQP]) -> tuple[int, float, int]:
        duals: dict[tuple[str, str], DualQP] = {}
        lams: dict[tuple[str, str], Any] = {}
        its, fallbacks = [], 0
        for qp in qps:
            key = (qp.run, qp.loop)
            dual = duals.setdefault(key, DualQP(qp.H, qp.M))
            _, res = dual.solve(qp.f, qp.gamma, solve_dual, lams.get(key))
            its.append(res.iterations)
            if res.converged:
                lams[key] = res.lam
            else:
                fallbacks += 1
        return fallbacks, float(np.mean(its)) if its else 0.0, max(its, default=0)
    return run


ACTIVE_WARM = "active_set warm (DualQP, kernel)"
DAQP = "daqp via qpsolvers"


def main_job_table(qps: Sequence[RecordedQP], passes: int
                   ) -> list[tuple[str, int, float, float, str]]:
    """Rows (solver, calls, median µs, p99 µs, fallbacks / iterations) on active QPs."""
    makers: dict[str, Callable[[], Solver]] = {
        ACTIVE_WARM: _dual_maker(active_set.solve_dual, warm=True),
        HILDRETH_WARM: _dual_maker(hildreth.solve_dual, warm=True),
        "pqp warm (DualQP, kernel)": _dual_maker(pqp.solve_dual, warm=True),
        OSQP_SESSION: _session_maker,
    }
    for backend in ("daqp", "quadprog"):
        if backend in qpsolvers.available_solvers:
            makers[f"{backend} via qpsolvers"] = _QPSolversCall(backend, qps)
    counts = {ACTIVE_WARM: _counting_dual(active_set.solve_dual),
              HILDRETH_WARM: _counting_dual(hildreth.solve_dual),
              "pqp warm (DualQP, kernel)": _counting_dual(pqp.solve_dual)}
    times: dict[str, list[float]] = {name: [] for name in makers}
    with solver_output_silenced():
        for make in makers.values():
            _time_sequence(qps, make, 1)
        for _ in range(passes):
            for name, make in makers.items():
                times[name] += _time_sequence(qps, make, 1)
    rows = []
    for name, t in times.items():
        extra = ""
        if name in counts:
            fallbacks, mean_it, max_it = counts[name](qps)
            extra = f"{fallbacks} / {mean_it:.1f} / {max_it}"
        rows.append((name, len(t), *_stats(t), extra))
    return rows


def closed_loop(path: Path, folder: Path) -> dict[str, tuple[int, int]]:
    """Fly the scenario (``flightsim run``): run → (QP solves, fallbacks) from summary.json."""
    import json

    from flightsim.api import run_scenario_file

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        run_scenario_file(path, folder, plots=False, force=True)
    doc = json.loads((folder / path.stem / "summary.json").read_text())
    out = {}
    for run in doc["runs"]:
        loops = run["qp"].values() if "solves" not in run["qp"] else [run["qp"]]
        out[run["name"]] = (sum(q["solves"] for q in loops), sum(q["fallbacks"] for q in loops))
    return out


def print_main_job(passes: int) -> None:
    """Print the main job's tables (noise-free, noisy) and the closed-loop fallbacks."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for noisy in (False, True):
            qps = [qp for qp in record(main_job_file(folder, noisy=noisy)) if is_active(qp)]
            label = "noisy (airspeed 0.5 m/s)" if noisy else "noise-free"
            print(f"main job {label}: {len(qps)} active QPs recorded with the shipped default "
                  f"solver, {DEFAULT_SOLVER.value} (flightsim.onerun.record_qps)")
            if not qps:
                print()
                continue
            print(f"{'solver':<36}{'calls':>7}{'median us':>11}{'p99 us':>10}{'x daqp':>8}"
                  f"{'p99 x daqp':>12}   fallbacks / it mean / it max")
            rows = main_job_table(qps, passes)
            ref = next((r for r in rows if r[0] == DAQP), rows[0])
            for name, n, med, p99, extra in rows:
                print(f"{name:<36}{n:>7}{med:>11.1f}{p99:>10.1f}{med / ref[2]:>8.2f}"
                      f"{p99 / ref[3]:>12.2f}   {extra}")
            act = rows[0]
            print(f"target: active_set median <= daqp's: "
                  f"{'met' if act[2] <= ref[2] else 'MISSED'}; p99 <= 2x daqp's: "
                  f"{'met' if act[3] <= 2.0 * ref[3] else 'MISSED'}")
            print()
        print("noisy main job flown closed loop (flightsim run), QP solves / fallbacks per run:")
        for solver in ("hildreth", "active_set"):
            runs = closed_loop(main_job_file(folder, noisy=True, solver=solver), folder)
            cells = ", ".join(f"{name} {n} / {f}" for name, (n, f) in runs.items())
            total = sum(f for _, f in runs.values())
            target = f" (target 0: {'met' if total == 0 else 'MISSED'})" if solver != "hildreth" \
                else ""
            print(f"  solver: {solver:<11} {cells}; fallbacks {total}{target}")
        print()


def public_table(repeats: int = 200) -> list[tuple[str, int, int, str, float, float, float, str]]:
    """Return one row per public QP.

    name, n, rows, active_set status, rel error against daqp (tight), active_set median µs,
    daqp median µs (default settings), Hildreth/PQP status and iterations.
    """
    rows = []
    for p in problems.all_problems():
        x_ref = qpsolvers.solve_qp(p.P, p.q, p.G, p.h, solver="daqp", **BACKEND_SETTINGS["daqp"])
        sol = active_set.solve_qp(p.P, p.q, p.G, p.h)
        err = float(np.max(np.abs(sol.x - x_ref))) / max(1.0, float(np.max(np.abs(x_ref))))
        t_as, t_dq = _paired_medians(
            lambda p=p: active_set.solve_qp(p.P, p.q, p.G, p.h),
            lambda p=p: qpsolvers.solve_qp(p.P, p.q, p.G, p.h, solver="daqp"), repeats)
        honest = []
        for name in ("hildreth", "pqp"):
            other = SOLVERS[name].solve_qp(p.P, p.q, p.G, p.h)
            ok = (not other.found) or float(np.max(np.abs(other.x - x_ref))) <= 1e-6 * max(
                1.0, float(np.max(np.abs(x_ref))))
            honest.append(f"{other.status.value[:4]}{'' if ok else ' WRONG'} {other.iterations}")
        rows.append((p.name, p.q.size, p.h.size, sol.status.value, err, t_as, t_dq,
                     " | ".join(honest)))
    return rows


def _paired_medians(first: Callable[[], object], second: Callable[[], object], repeats: int
                    ) -> tuple[float, float]:
    """Median µs of two calls timed alternately, so that both meet the same machine load."""
    times: tuple[list[float], list[float]] = ([], [])
    for _ in range(repeats):
        for call, out in ((first, times[0]), (second, times[1])):
            start = time.perf_counter_ns()
            call()
            out.append((time.perf_counter_ns() - start) / 1e3)
    return statistics.median(times[0]), statistics.median(times[1])


def print_public() -> None:
    """Print the public QPs: active_set against daqp, Hildreth's and PQP's status."""
    print(f"{'public QP':<22}{'n':>4}{'rows':>6}  {'active_set':<11}{'rel err':>9}"
          f"{'as us':>9}{'daqp us':>9}{'ratio':>7}   hildreth | pqp (status, iterations)")
    worst_err = worst_ratio = 0.0
    for name, n, k, status, err, t_as, t_dq, honest in public_table():
        worst_err, worst_ratio = max(worst_err, err), max(worst_ratio, t_as / t_dq)
        print(f"{name:<22}{n:>4}{k:>6}  {status[:10]:<11}{err:>9.1e}{t_as:>9.1f}{t_dq:>9.1f}"
              f"{t_as / t_dq:>7.2f}   {honest}")
    print(f"target: active_set within 1e-8 of daqp on every one: "
          f"{'met' if worst_err <= 1e-8 else 'MISSED'} (max {worst_err:.1e}); time within 3x "
          f"daqp's: {'met' if worst_ratio <= 3.0 else 'MISSED'} (max {worst_ratio:.2f}x)")
    print()


# --- where the time goes ----------------------------------------------------------------------


def _best_us(call: Callable[[], object], number: int = 5000) -> float:
    return min(timeit.repeat(call, number=number, repeat=5)) / number * 1e6


def breakdown(qps: Sequence[RecordedQP]) -> list[tuple[str, float]]:
    """Best µs of the parts of one warm DualQP.solve + Hildreth call (QP of median cost)."""
    qp = qps[len(qps) // 2]
    dual = DualQP(qp.H, qp.M)
    f, g = np.asarray(qp.f), np.asarray(qp.gamma)
    _, first = dual.solve(f, g, hildreth.solve_dual)
    lam0 = first.lam
    _, res = dual.solve(f, g, hildreth.solve_dual, lam0=lam0)
    kern = _common.kernels()
    parts: dict[str, Callable[[], object]] = {
        f"DualQP.solve + hildreth, warm (whole call, {res.iterations} sweeps)": lambda: dual.solve(
            f, g, hildreth.solve_dual, lam0=lam0),
        "  the same, numpy reference path": lambda: dual.solve(f, g, hildreth.solve_dual_numpy,
                                                               lam0=lam0),
        "  np.asarray of f and gamma (DualQP._vector)": lambda: (
            np.ascontiguousarray(f, dtype=np.float64), np.ascontiguousarray(g, dtype=np.float64)),
        "  DualResult(...) (frozen dataclass)": lambda: DualResult(lam0, DualStatus.CONVERGED, 1,
                                                                  0.0),
        "  np.empty(m), np.empty(k) (outputs)": lambda: (np.empty(f.size), np.empty(g.size)),
        "  time.perf_counter() (x2 per call)": time.perf_counter,
        "  reference: 2x2 matrix @ vector": lambda: qp.H @ f,
    }
    if kern is not None:
        data, index = dual._kernel_data[hildreth.solve_dual], dual._index  # noqa: SLF001
        U, lam = np.empty(f.size), np.empty(g.size)
        parts["  kernels.dual_solve alone (dispatch + work)"] = lambda: kern.dual_solve(
            data, index, f, g, lam0, True, U, lam)
    return [(name, _best_us(call)) for name, call in parts.items()]


def step_breakdown() -> list[tuple[str, float]]:
    """Best µs of the parts of a constrained EfficientMPC.step whose optimum is feasible."""
    mpc, _ = thesis_controller()
    x, sp, u = np.zeros(mpc.A.shape[0]), np.array([0.01, 0.001]), np.zeros(2)
    _, info = mpc.step(x, sp, u)
    assert info.mode is StepMode.SOLVED_UNCONSTRAINED
    assert mpc._qp is not None and mpc.constraints is not None and mpc.limits is not None  # noqa: SLF001
    qp, cons, lim = mpc._qp, mpc.constraints, mpc.limits  # noqa: SLF001
    f, u_unc = mpc.qp_terms(x, sp)
    gamma = cons.gamma(u)
    parts: dict[str, Callable[[], object]] = {
        "EfficientMPC.step (whole call)": lambda: mpc.step(x, sp, u),
        "  qp_terms (E, K E, f)": lambda: mpc.qp_terms(x, sp),
        "  finiteness of f (math.isfinite over f.tolist())": lambda: all(
            map(math.isfinite, f.tolist())),
        "  constraints.gamma_checked(u_prev)": lambda: cons.gamma_checked(u),
        "  WarmQP.solve -> DualQP.solve, shortcut": lambda: qp.solve(f, gamma),
        "  StepInfo(...) (named tuple)": lambda: StepInfo(
            StepMode.SOLVED_UNCONSTRAINED, DualStatus.CONVERGED, 0, 0.0, u_unc),
        "  (not on this path) limits.nearest_admissible": lambda: lim.nearest_admissible(
            u_unc, u, mpc.dT),
    }
    return [(name, _best_us(call)) for name, call in parts.items()]


_FIRST_CALL = """
import time
t0 = time.perf_counter()
import numpy as np
from controllers.qp import DualQP, hildreth, pqp
W, Z = np.array([[1.0, 0.2], [0.2, 0.5]]), np.array([-1.0, 0.3])
qp = DualQP(np.eye(2), np.array([[1.0, 0.0], [0.0, 1.0]]))
t1 = time.perf_counter()
hildreth.solve_dual(W, Z)
pqp.solve_dual(W, Z)
for solve_dual in (hildreth.solve_dual, pqp.solve_dual):
    qp.solve([-3.0, 0.0], [1.0, 1.0], solve_dual)
print(t1 - t0, time.perf_counter() - t1)
"""


def compile_time() -> list[tuple[str, float, float]]:
    """First kernel calls in fresh processes: empty numba cache, then the cache it filled."""
    root = Path(__file__).resolve().parents[1]
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for label in ("cold cache (compile)", "warm cache (load)"):
            out = subprocess.run([sys.executable, "-c", _FIRST_CALL], env=env, cwd=root,
                                 capture_output=True, text=True, check=True).stdout.split()
            rows.append((label, float(out[0]), float(out[1])))
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    """Print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--passes", type=int, default=5, help="passes over the QPs (default 5)")
    parser.add_argument("--no-compile-time", action="store_true",
                        help="skip timing the kernels' compilation in fresh processes")
    parser.add_argument("--no-main-job", action="store_true",
                        help="skip the main job's QPs (recording them flies it three times)")
    args = parser.parse_args(argv)
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; {args.passes} passes")
    print()
    if not args.no_main_job:
        print_main_job(args.passes)
    print_public()
    qps, source = load_qps()
    active = [qp for qp in qps if is_active(qp)]
    runs = sorted({qp.run for qp in qps})
    kernels = "compiled (numba)" if _common.kernels() is not None else "NOT AVAILABLE: numpy"
    print(f"QPs: {source}; {len(qps)} QPs in {len(runs)} run(s), {len(active)} active")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; {args.passes} passes; "
          f"dual kernels {kernels}")
    print()
    rows = solver_table(active, args.passes)
    ref = rows[0][2]
    session = next(r for r in rows if r[0] == OSQP_SESSION)[2]
    print(f"{'solver (active QPs)':<36}{'calls':>7}{'median us':>11}{'p99 us':>10}"
          f"{'x hildreth':>12}")
    for name, n, med, p99 in rows:
        print(f"{name:<36}{n:>7}{med:>11.1f}{p99:>10.1f}{med / ref:>12.2f}")
    ratio = session / ref
    print(f"target: hildreth warm median <= {TARGET_HILDRETH_US:g} us: "
          f"{'met' if ref <= TARGET_HILDRETH_US else 'MISSED'} ({ref:.1f} us)")
    print(f"target: >= {TARGET_OSQP_RATIO:g}x faster than the OSQP session: "
          f"{'met' if ratio >= TARGET_OSQP_RATIO else 'MISSED'} ({ratio:.1f}x)")
    du, dlam, mismatches = kernel_agreement(active)
    print(f"kernel vs numpy reference (Hildreth and PQP, warm, these QPs): max |dU| = {du:.1e}, "
          f"max |dlam| = {dlam:.1e}, status or iteration-count mismatches: {mismatches}")
    print()
    print(f"{'MPC step':<52}{'calls':>7}{'median us':>11}{'p99 us':>10}  target")
    for name, n, med, p99 in step_table(args.passes):
        target = ""
        if "unconstrained" in name:
            met = "met" if med <= TARGET_STEP_US else "MISSED"
            target = f"<= {TARGET_STEP_US:g} us median: {met}"
        print(f"{name:<52}{n:>7}{med:>11.1f}{p99:>10.1f}  {target}")
    print()
    print("one warm Hildreth call, part by part (best of 5 x 5000 calls, us):")
    for name, us in breakdown(active):
        print(f"  {name:<62}{us:>8.2f}")
    print()
    print("one constrained empc step on its unconstrained path, part by part (us):")
    for name, us in step_breakdown():
        print(f"  {name:<62}{us:>8.2f}")
    if not args.no_compile_time and _common.kernels() is not None:
        print()
        print(f"{'kernels in a fresh process (s)':<36}{'import':>10}{'first solves':>14}")
        for label, imported, first in compile_time():
            print(f"{label:<36}{imported:>10.2f}{first:>14.2f}")


if __name__ == "__main__":
    main()
