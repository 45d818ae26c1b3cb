"""Re-solve every QP the MPCs of a scenario solved, with every solver, and compare (``qp-check``).

The QPs are in the thesis's form (Appendix A): min J(U) = Uᵀ H U + 2 fᵀ U subject to M U ≤ γ.
J is also ½ Uᵀ P U + qᵀ U with P = 2H, q = 2f, so "objective" means the same number in either
convention; every objective below is J. The references are posed as qpsolvers' P = H, q = f
(the same minimiser, ERRATA (121)–(127)).

Solvers, each re-solving every recorded QP in recording order:

- ``hildreth``, ``pqp``, ``active_set``: :class:`controllers.qp.DualQP` with the recorded H and
  M, warm started from the previous converged λ of the same run and loop, as the controller's
  ``WarmQP`` does.
- ``hildreth_unmerged``, ``pqp_unmerged``: the same without merging parallel rows of M, i.e. on
  the thesis's M as printed (Uᵢ ≤ U_max and Uᵢ ≤ U_prev + ΔU_max are the same row twice). On the
  §5.1.1 QPs this is what gives Table 5.3's iteration counts (measured: Hildreth mean 2.4, max
  169; PQP mean 16.7, max 6653, against 2.05/177 and 15.55/3631), while the merged dual needs
  2 sweeps throughout.
- ``osqp``: OSQP through qpsolvers, a fresh solve per QP, at eps_abs = 1e-9, eps_rel = 0 with
  polishing (:data:`REFERENCE_SETTINGS`): **the reference for status** (feasible or not). A
  QP it reports primal infeasible
  counts as infeasible and is left out of the |ΔU| and objective statistics.
- ``osqp_session``: one persistent :class:`controllers.qp.reference.OSQPSession` per run and
  loop, updated with (f, γ) each step and warm started.
- ``daqp``, ``quadprog``: through qpsolvers, when installed (skipped otherwise); daqp at primal
  and dual tolerances 1e-12 (its default primal_tol 1e-6 is the whole answer of a QP scaled by
  1e-6). OSQP is a weak yardstick on ill-conditioned QPs (6e-6 off on HS268 at eps 1e-10, where
  these two agree to 1e-12), so ``max rel dU`` (:attr:`SolverStats.max_rel_du`) is taken against
  daqp when installed, else quadprog, else OSQP.
- ``recorded``: the solution the controller itself applied, as recorded (no timing).

Statistics: ΔU, objective gap and constraint violation over the *feasible* QPs (all of them);
iterations and solve times over the *active* feasible QPs, those whose unconstrained minimiser
−H⁻¹f violates M U ≤ γ (the others return at once; Table 5.3's minimum of one iteration shows
the thesis counted these too). Times are one solve per QP, timed by the solver's own clock
(``DualQP.solve`` for the dual solvers, update + solve for the session) or around the qpsolvers
call; ``benchmarks/bench_qp.py`` times repeated solves.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import qpsolvers
import scipy.sparse

from controllers.qp import DualQP, active_set, hildreth, pqp
from controllers.qp.reference import OSQP_SETTINGS, OSQPSession
from controllers.qp.types import DualResult, DualStatus, FloatArray
from flightsim.errors import FlightsimError
from flightsim.sim.qprecord import RecordedQP

REFERENCE = "osqp"
"""Name of the reference solver."""
OPTIONAL = ("daqp", "quadprog")
"""qpsolvers backends used when installed."""
ACCURATE = ("daqp", "quadprog", REFERENCE)
"""Where ``max_rel_du`` is measured against: the first of these that ran."""
THESIS_TABLE_5_3: dict[str, tuple[float, float, float]] = {
    "hildreth": (1.0, 177.0, 2.05),
    "pqp": (6.0, 3631.0, 15.55),
    "hildreth_unmerged": (1.0, 177.0, 2.05),
    "pqp_unmerged": (6.0, 3631.0, 15.55),
}
"""Thesis Table 5.3, iterations to converge (min, max, mean) on the §5.1.1 longitudinal F-16."""
OSQP_INFEASIBLE = ("primal infeasible", "primal infeasible inaccurate")
"""OSQP statuses that count as an infeasible QP."""
REFERENCE_SETTINGS: dict[str, Any] = {**OSQP_SETTINGS, "adaptive_rho_interval": 25}
"""The reference's OSQP settings: :data:`controllers.qp.reference.OSQP_SETTINGS` (eps_abs 1e-9)
with ρ updated every 25 iterations. At eps_abs 1e-10 OSQP hit its 200 000-iteration cap on 15 of
the 315 QPs of the AFTI tail-x20 run and was 3.1e-4 off daqp on others (measured), so status
and |dU| stay at 1e-9 and the accuracy column (rel dU) is measured against daqp. With osqp
1.1's default (every 50), 21 of 6000 §5.1.1 QPs stalled at the 200 000-iteration cap with a
primal residual of 5e-3 (measured; ``adaptive_rho=False``, ``alpha=1`` or ``scaling=0`` also
cure it); with 25 all 6000 solved, in 40 iterations on average."""


BACKEND_SETTINGS: dict[str, dict[str, Any]] = {
    "osqp": REFERENCE_SETTINGS,
    "daqp": {"primal_tol": 1e-12, "dual_tol": 1e-12},
    "quadprog": {},
}
"""Settings of each qpsolvers backend in ``qp-check`` and ``benchmarks/bench_qp.py``."""


@dataclass(frozen=True)
class Solve:
    """One solver's answer to one QP.

    Attributes
    ----------
    U : FloatArray
        Solution (finite).
    converged : bool
        The solver reports a solution.
    infeasible : bool
        The solver reports (or suspects) primal infeasibility.
    iterations : int or None
        Iterations, where the solver reports them.
    time_s : float
        Solve time, seconds.
    """

    U: FloatArray
    converged: bool
    infeasible: bool
    iterations: int | None
    time_s: float


@contextlib.contextmanager
def solver_output_silenced() -> Iterator[None]:
    """Discard what the solvers print for the duration.

    osqp 1.1 prints "Polishing not needed - no active set detected at optimal point" on every
    polished solve without an active constraint, whatever ``verbose`` says, through Python's
    ``sys.stdout`` (measured); that is redirected here, so that ``--json`` prints only JSON.
    """
    with open(os.devnull, "w", encoding="utf-8") as sink, contextlib.redirect_stdout(sink):
        yield


def objective(H: FloatArray, f: FloatArray, U: FloatArray) -> float:
    """J(U) = Uᵀ H U + 2 fᵀ U (= ½ Uᵀ(2H)U + (2f)ᵀU)."""
    return float(U @ H @ U + 2.0 * f @ U)


#: Sweep cap for the Hildreth/PQP re-solves. The controllers' own QPs converge in a handful of
#: sweeps when well posed; the ill-conditioned AFTI QPs (cond H ≈ 8e6) stall, and a 50,000-sweep
#: cap made one qp-check of that scenario take over 5 minutes.
RESOLVE_MAX_ITER = 5000


class _DualSolver:
    """Hildreth or PQP through DualQP, warm started per (run, loop) like ``WarmQP``."""

    def __init__(self, solve_dual: Callable[..., DualResult], merge_parallel: bool = True
                 ) -> None:
        self._solve_dual = solve_dual
        self._merge = merge_parallel
        self._state: dict[tuple[str, str], tuple[DualQP, FloatArray | None]] = {}

    def __call__(self, qp: RecordedQP) -> Solve:
        key = (qp.run, qp.loop)
        dual, lam_prev = self._state.get(key, (None, None))
        if dual is None or not (np.array_equal(dual.H, qp.H) and np.array_equal(dual.M, qp.M)):
            dual, lam_prev = DualQP(qp.H, qp.M, merge_parallel=self._merge), None
        U, res = dual.solve(qp.f, qp.gamma, self._solve_dual, lam0=lam_prev,
                            max_iter=RESOLVE_MAX_ITER)
        if res.converged:
            lam_prev = res.lam
        self._state[key] = (dual, lam_prev)
        return Solve(U, res.converged, res.status is DualStatus.INFEASIBLE_SUSPECTED,
                     res.iterations, res.solve_time_s)


class _SessionSolver:
    """One persistent OSQP object per (run, loop), updated each step."""

    def __init__(self) -> None:
        self._state: dict[tuple[str, str], tuple[FloatArray, FloatArray, OSQPSession]] = {}

    def __call__(self, qp: RecordedQP) -> Solve:
        key = (qp.run, qp.loop)
        entry = self._state.get(key)
        if entry is None or not (np.array_equal(entry[0], qp.H) and np.array_equal(entry[1], qp.M)):
            entry = (np.array(qp.H), np.array(qp.M), OSQPSession(qp.H, qp.M))
            self._state[key] = entry
        sol = entry[2].solve(qp.f, qp.gamma)
        return Solve(sol.x, sol.found, sol.status is DualStatus.INFEASIBLE_SUSPECTED,
                     sol.iterations, sol.solve_time_s)


class _QPSolversSolver:
    """A fresh qpsolvers solve per QP (P = H, q = f); OSQP at the high-accuracy settings."""

    def __init__(self, backend: str) -> None:
        self._backend = backend

    def __call__(self, qp: RecordedQP) -> Solve:
        H = np.asarray(qp.H, dtype=np.float64)
        f = np.asarray(qp.f, dtype=np.float64)
        settings: dict[str, Any] = dict(BACKEND_SETTINGS.get(self._backend, {}))
        P: Any = H
        G: Any = np.asarray(qp.M, dtype=np.float64)
        if self._backend == "osqp":
            P, G = scipy.sparse.csc_matrix(P), scipy.sparse.csc_matrix(G)
        problem = qpsolvers.Problem(P, f, G, np.asarray(qp.gamma, dtype=np.float64))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # qpsolvers warns on every non-solved OSQP status
            start = time.perf_counter()
            sol = qpsolvers.solve_problem(problem, solver=self._backend, **settings)
            elapsed = time.perf_counter() - start
        iterations: int | None = None
        infeasible = not sol.found
        if self._backend == "osqp" and "info" in sol.extras:
            info = sol.extras["info"]
            iterations = int(info.iter)
            infeasible = str(info.status) in OSQP_INFEASIBLE
        if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
            U_unc = np.linalg.solve(H, -f).astype(np.float64)
            return Solve(U_unc, False, infeasible, iterations, elapsed)
        return Solve(np.asarray(sol.x, dtype=np.float64), True, False, iterations, elapsed)


def _recorded(qp: RecordedQP) -> Solve:
    return Solve(np.asarray(qp.U, dtype=np.float64), qp.status is DualStatus.CONVERGED,
                 qp.status is DualStatus.INFEASIBLE_SUSPECTED, int(qp.iterations), float("nan"))


def available_solvers() -> dict[str, Callable[[RecordedQP], Solve]]:
    """Return fresh solver objects by name (the optional backends only when installed).

    Each call returns new objects: warm starts and OSQP sessions start afresh.
    """
    solvers: dict[str, Callable[[RecordedQP], Solve]] = {
        "hildreth": _DualSolver(hildreth.solve_dual),
        "pqp": _DualSolver(pqp.solve_dual),
        "active_set": _DualSolver(active_set.solve_dual),
        "hildreth_unmerged": _DualSolver(hildreth.solve_dual, merge_parallel=False),
        "pqp_unmerged": _DualSolver(pqp.solve_dual, merge_parallel=False),
        REFERENCE: _QPSolversSolver("osqp"),
        "osqp_session": _SessionSolver(),
    }
    for name in OPTIONAL:
        if name in qpsolvers.available_solvers:
            solvers[name] = _QPSolversSolver(name)
    solvers["recorded"] = _recorded
    return solvers


@dataclass(frozen=True)
class SolverStats:
    """One solver over all recorded QPs.

    Attributes
    ----------
    name : str
        Solver name.
    iterations_min, iterations_max : int or None
        Over the active feasible QPs (None when the solver reports none).
    iterations_mean : float or None
        Over the active feasible QPs.
    median_us, p99_us : float or None
        Solve time over the active feasible QPs, microseconds (None for ``recorded``).
    max_abs_du : float or None
        Largest |U − U_osqp| over the feasible QPs.
    max_rel_du : float or None
        Largest ‖U − U_acc‖∞ / max(1, ‖U_acc‖∞) over the feasible QPs, U_acc from the first of
        :data:`ACCURATE` that ran (``QPCheckReport.accurate``).
    status_disagree : int
        QPs on which the solver's "solved" differs from the reference's (feasible and solved,
        or infeasible and not solved, agree).
    max_obj_gap : float or None
        Largest |J(U) − J(U_osqp)| over the feasible QPs.
    max_violation : float or None
        Largest max(M U − γ, 0) over the feasible QPs.
    not_converged : int
        Feasible QPs on which the solver did not report a solution.
    flagged_infeasible : int
        Infeasible QPs (per the reference) on which the solver did not report a solution.
    """

    name: str
    iterations_min: int | None
    iterations_max: int | None
    iterations_mean: float | None
    median_us: float | None
    p99_us: float | None
    max_abs_du: float | None
    max_rel_du: float | None
    status_disagree: int
    max_obj_gap: float | None
    max_violation: float | None
    not_converged: int
    flagged_infeasible: int

    def to_json(self) -> dict[str, Any]:
        """Plain-data form (the keys of ``qp-check --json``)."""
        return {key: getattr(self, key) for key in self.__dataclass_fields__ if key != "name"}


@dataclass(frozen=True)
class InfeasibleQP:
    """A QP the reference reports infeasible, and which solvers flagged it.

    Attributes
    ----------
    run, loop : str
        Where it was recorded.
    t_s : float
        When, seconds.
    reference_status : str
        OSQP's status.
    flagged_by : tuple of str
        Solvers that did not report a solution.
    """

    run: str
    loop: str
    t_s: float
    reference_status: str
    flagged_by: tuple[str, ...]


@dataclass(frozen=True)
class QPCheckReport:
    """Result of :func:`check_qps`.

    Attributes
    ----------
    qp_count : int
        Recorded QPs.
    active_count : int
        Feasible QPs whose unconstrained minimiser violates the constraints.
    infeasible_count : int
        QPs the reference reports primal infeasible.
    reference_failed : int
        QPs on which the reference neither solved nor reported infeasibility (excluded too).
    runs : dict
        Recorded QPs per run name.
    solvers : dict of SolverStats
        Per solver.
    skipped : dict
        Solvers not run, with the reason.
    infeasible : tuple of InfeasibleQP
        The infeasible QPs (the first few are printed).
    accurate : str
        The solver ``max_rel_du`` is measured against.
    """

    qp_count: int
    active_count: int
    infeasible_count: int
    reference_failed: int
    runs: dict[str, int]
    solvers: dict[str, SolverStats]
    skipped: dict[str, str] = field(default_factory=dict)
    infeasible: tuple[InfeasibleQP, ...] = ()
    accurate: str = REFERENCE

    def to_json(self) -> dict[str, Any]:
        """Plain data for ``--json``: qp_count, infeasible_count, solvers.<name>.{…}, …."""
        return {
            "qp_count": self.qp_count,
            "active_count": self.active_count,
            "infeasible_count": self.infeasible_count,
            "reference": REFERENCE,
            "accurate_reference": self.accurate,
            "reference_failed": self.reference_failed,
            "objective": "U'HU + 2f'U (= 1/2 U'PU + q'U with P = 2H, q = 2f)",
            "runs": dict(self.runs),
            "solvers": {name: s.to_json() for name, s in self.solvers.items()},
            "skipped_solvers": dict(self.skipped),
            "infeasible_qps": [
                {"run": q.run, "loop": q.loop, "t_s": q.t_s, "reference_status":
                 q.reference_status, "flagged_by": list(q.flagged_by)} for q in self.infeasible
            ],
            "thesis_table_5_3": {k: dict(zip(("min", "max", "mean"), v, strict=True))
                                 for k, v in THESIS_TABLE_5_3.items()},
        }


def _reference_status(solve: Solve) -> str:
    if solve.converged:
        return "solved"
    return "primal infeasible" if solve.infeasible else "failed"


def check_qps(records: Iterable[RecordedQP], solvers: Sequence[str] | None = None
              ) -> QPCheckReport:
    """Re-solve every record with every available solver and compare with the reference.

    Parameters
    ----------
    records : iterable of RecordedQP
        The QPs in the order the controllers solved them.
    solvers : sequence of str, optional
        Names to run (the reference always runs); all available ones by default.

    Returns
    -------
    QPCheckReport
        Counts and per-solver statistics (see the module docstring for what is counted where).
    """
    available = available_solvers()
    skipped = {n: "not installed" for n in OPTIONAL if n not in available}
    if solvers is not None:
        unknown = sorted(set(solvers) - set(available) - set(skipped))
        if unknown:
            raise ValueError(f"unknown solver(s) {unknown}; known: {sorted(available)}")
        available = {n: s for n, s in available.items() if n in solvers or n == REFERENCE}
        skipped = {n: why for n, why in skipped.items() if n in solvers}
    names = list(available)
    results: dict[str, list[Solve]] = {n: [] for n in names}
    kept: list[RecordedQP] = []
    status: list[str] = []
    active: list[bool] = []
    runs: dict[str, int] = {}
    with solver_output_silenced():
        for qp in records:
            kept.append(qp)
            runs[qp.run] = runs.get(qp.run, 0) + 1
            for name in names:
                results[name].append(available[name](qp))
            status.append(_reference_status(results[REFERENCE][-1]))
            U_unc = np.linalg.solve(qp.H, -np.asarray(qp.f))
            active.append(bool(np.any(np.asarray(qp.M) @ U_unc > np.asarray(qp.gamma))))
    feasible = np.array([s == "solved" for s in status], dtype=bool)
    is_active = np.array(active, dtype=bool) & feasible
    if "recorded" in results and kept and len(results["recorded"][0].U) != len(
            results[REFERENCE][0].U):
        del results["recorded"]  # the record holds another vector than the QP's solution
        skipped["recorded"] = "recorded U is not the QP's decision vector"
    accurate = next(n for n in ACCURATE if n in results)
    stats = {name: _stats(name, kept, sols, results[REFERENCE], results[accurate], feasible,
                          is_active) for name, sols in results.items()}
    infeasible = tuple(
        InfeasibleQP(qp.run, qp.loop, float(qp.t_s), status[i],
                     tuple(n for n in results if not results[n][i].converged and n != REFERENCE))
        for i, qp in enumerate(kept) if status[i] == "primal infeasible"
    )
    return QPCheckReport(
        qp_count=len(kept),
        active_count=int(is_active.sum()),
        infeasible_count=sum(s == "primal infeasible" for s in status),
        reference_failed=sum(s == "failed" for s in status),
        runs=runs,
        solvers=stats,
        skipped=skipped,
        infeasible=infeasible,
        accurate=accurate,
    )


def _stats(name: str, qps: Sequence[RecordedQP], sols: Sequence[Solve], ref: Sequence[Solve],
           acc: Sequence[Solve], feasible: npt.NDArray[np.bool_], active: npt.NDArray[np.bool_]
           ) -> SolverStats:
    du, rel, gap, viol = [], [], [], []
    for qp, sol, r, a, ok in zip(qps, sols, ref, acc, feasible, strict=True):
        if not ok:
            continue
        du.append(float(np.max(np.abs(sol.U - r.U), initial=0.0)))
        scale = max(1.0, float(np.max(np.abs(a.U), initial=0.0)))
        rel.append(float(np.max(np.abs(sol.U - a.U), initial=0.0)) / scale)
        gap.append(abs(objective(qp.H, qp.f, sol.U) - objective(qp.H, qp.f, r.U)))
        viol.append(float(np.max(np.asarray(qp.M) @ sol.U - qp.gamma, initial=0.0)))
    its = [s.iterations for s, a in zip(sols, active, strict=True)
           if a and s.iterations is not None]
    times = np.array([s.time_s for s, a in zip(sols, active, strict=True) if a]) * 1e6
    timed = times.size > 0 and bool(np.all(np.isfinite(times)))
    return SolverStats(
        name=name,
        iterations_min=min(its) if its else None,
        iterations_max=max(its) if its else None,
        iterations_mean=float(np.mean(its)) if its else None,
        median_us=float(np.median(times)) if timed else None,
        p99_us=float(np.percentile(times, 99)) if timed else None,
        max_abs_du=max(du) if du else None,
        max_rel_du=max(rel) if rel else None,
        status_disagree=sum(s.converged != bool(ok) for s, ok in zip(sols, feasible, strict=True)),
        max_obj_gap=max(gap) if gap else None,
        max_violation=max(viol) if viol else None,
        not_converged=sum(not s.converged for s, ok in zip(sols, feasible, strict=True) if ok),
        flagged_infeasible=sum(not s.converged for s, ok in zip(sols, feasible, strict=True)
                               if not ok),
    )


def _num(value: float | int | None, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def format_report(report: QPCheckReport, source: str = "") -> str:
    """Return the human-readable table of ``qp-check``."""
    lines = [f"qp-check {source}".rstrip()]
    lines.append(f"  QPs recorded: {report.qp_count} ("
                 + ", ".join(f"{run}: {n}" for run, n in report.runs.items()) + ")")
    lines.append(f"  active (unconstrained optimum infeasible): {report.active_count}; "
                 f"infeasible per OSQP: {report.infeasible_count}; "
                 f"OSQP failed: {report.reference_failed}")
    lines.append("  objective J = U'HU + 2f'U; dU and dJ against OSQP (eps_abs 1e-9, polished), "
                 f"rel dU against {report.accurate}, over feasible QPs;")
    lines.append("  iterations and times over the active feasible QPs")
    head = (f"  {'solver':<18}{'it min':>7}{'it max':>8}{'it mean':>9}   "
            f"{'thesis min/max/mean':<20}"
            f"{'median us':>10}{'p99 us':>9}{'max|dU|':>10}{'rel dU':>9}{'max|dJ|':>10}"
            f"{'max viol':>10}{'not conv':>9}{'flag inf':>9}{'status !=':>10}")
    lines.append(head)
    for name, s in report.solvers.items():
        thesis = THESIS_TABLE_5_3.get(name)
        thesis_txt = f"{thesis[0]:g} / {thesis[1]:g} / {thesis[2]:g}" if thesis else ""
        lines.append(
            f"  {name:<18}{_num(s.iterations_min, 'd'):>7}{_num(s.iterations_max, 'd'):>8}"
            f"{_num(s.iterations_mean, '.2f'):>9}   {thesis_txt:<20}"
            f"{_num(s.median_us, '.1f'):>10}{_num(s.p99_us, '.1f'):>9}"
            f"{_num(s.max_abs_du, '.1e'):>10}{_num(s.max_rel_du, '.1e'):>9}"
            f"{_num(s.max_obj_gap, '.1e'):>10}"
            f"{_num(s.max_violation, '.1e'):>10}{s.not_converged:>9}"
            f"{s.flagged_infeasible:>5}/{report.infeasible_count:<3}{s.status_disagree:>10}"
        )
    for name, why in report.skipped.items():
        lines.append(f"  {name}: skipped ({why})")
    for q in report.infeasible[:5]:
        lines.append(f"  infeasible: {q.run} {q.loop} t = {q.t_s:.2f} s (OSQP: "
                     f"{q.reference_status}); flagged by {', '.join(q.flagged_by) or 'none'}")
    if len(report.infeasible) > 5:
        lines.append(f"  … and {len(report.infeasible) - 5} more infeasible QPs")
    return "\n".join(lines)


def fly_efficient_mpc(mpc: Any, setpoints: Sequence[npt.ArrayLike], *, u0: npt.ArrayLike,
                      run: str = "linear", loop: str = "loop") -> list[RecordedQP]:
    """Fly a constrained :class:`controllers.mpc.EfficientMPC` on its own discrete model.

    The plant is x ← A x + B u with the controller's (A, B), from x = 0 and u = ``u0``; every
    step's QP is recorded, whether or not its unconstrained optimum was feasible. For tests and
    benchmarks that need an MPC's QPs without a scenario.

    Parameters
    ----------
    mpc : EfficientMPC
        The controller (with limits).
    setpoints : sequence of array_like
        One CV setpoint vector per step.
    u0 : array_like
        Input before the first step.
    run, loop : str
        Labels of the records (warm starts and OSQP sessions are kept per (run, loop)).

    Returns
    -------
    list of RecordedQP
        One per step, at ``t_s`` = step × dT: U is the input the step returned (after the MPC's
        projection onto the box), ``u_prev`` the input before it, ``status``, ``iterations`` and
        ``solve_time_s`` the step's ``StepInfo``; ``controller_type`` is ``empc``, ``lam`` None
        and ``solver`` empty (the MPC does not expose them).
    """
    x = np.zeros(mpc.A.shape[0])
    u = np.asarray(u0, dtype=np.float64)
    records = []
    for k, sp in enumerate(setpoints):
        f, _ = mpc.qp_terms(x, sp)
        gamma = mpc.constraints.gamma(u)
        u_new, info = mpc.step(x, sp, u)
        records.append(RecordedQP(
            run=run, loop=loop, t_s=k * mpc.dT, H=mpc.H_qp, f=f, M=mpc.constraints.M,
            gamma=gamma, u_prev=u, U=u_new, status=info.status, iterations=info.iterations,
            controller_type="empc", solve_time_s=float(info.solve_time_s)))
        x = mpc.A @ x + mpc.B @ u_new
        u = u_new
    return records


def scenario_records(path: Path) -> list[RecordedQP]:
    """Fly a scenario recording every QP (``flightsim.onerun.record_qps``); return them all.

    The runner's progress lines go to stderr, so that stdout holds only the report.

    Raises
    ------
    FlightsimError
        For an invalid scenario (exit status 2), or when no QP was recorded.
    """
    from flightsim.onerun import record_qps
    from flightsim.scenario import load_scenario

    load_scenario(path)  # a bad file is reported as such before anything is flown
    with contextlib.redirect_stdout(sys.stderr):
        recorded = record_qps(path)
    records = [qp for run in recorded.values() for qp in run]
    if not records:
        raise FlightsimError(f"{path}: no QP recorded (the scenario has no constrained MPC)")
    return records


def check_scenario(path: Path) -> QPCheckReport:
    """Fly a scenario recording every QP (:func:`scenario_records`) and check them all.

    Raises
    ------
    FlightsimError
        For an invalid scenario (exit status 2), or when no QP was recorded.
    """
    return check_qps(scenario_records(path))
