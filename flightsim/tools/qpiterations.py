"""Iterations of Hildreth and PQP on a flight's recorded QPs, cold and warm (thesis Fig. B.1).

``qp-check --iterations`` re-solves every QP a scenario's MPC loops solved (recorded along the
real flight, :func:`flightsim.onerun.record_qps`) with each thesis solver, three ways:

- ``cold``: from λ = 0 (Hildreth; PQP's own positive start), as the thesis's Algorithm 3;
- ``warm``: from the previous QP's converged λ of the same run and loop, as the controller's
  ``WarmQP`` does;
- ``thesis-stop``: cold, stopping on the thesis's own test alone, e = (λ − λ₀)ᵀ(λ − λ₀) ≤ c with
  c = 1e-6 (Algorithm 3): a largest change ≤ √c = 1e-3 and no optimality certificate. The
  project's solvers also ask the certificate of ``controllers.qp._common`` (U within 1e-6 of
  the minimiser), which is what a slowly converging sweep cannot fake.

Each QP is solved at :data:`MAX_ITER` (the solvers' own default cap, 50,000); a QP that reaches it
is a *cap hit*. :func:`loop_diagnostics` measures what the counts depend on: cond(H), how many
constraint directions bind at the solution, and the rate of Hildreth's sweeps there. Hildreth is
projected Gauss-Seidel on the dual; once the binding set A is found each sweep multiplies the
error by at most ρ_GS, the spectral radius of W_AA's Gauss-Seidel iteration matrix
−(D + L)⁻¹ Lᵀ, so about log(tol)/log(ρ_GS) sweeps remain (:func:`gauss_seidel_rate`). Hildreth
is invariant to scaling the rows of M or the variables U (W = ½ M H⁻¹ Mᵀ does not change under
U = S V, and a row scaling rescales λ only), so scaling cannot make it faster.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from controllers.qp import DualQP, active_set, hildreth, pqp
from controllers.qp.types import DualResult, DualStatus, FloatArray
from flightsim.sim.qprecord import RecordedQP

MAX_ITER = hildreth.DEFAULT_MAX_ITER
"""Iteration cap of every re-solve: the solvers' default (50,000; PQP's is the same)."""
THESIS_STOP_TOL = 1e-3
"""Largest change of λ under Algorithm 3's e = ΔλᵀΔλ ≤ 1e-6 (c = 1e-6, the thesis's value)."""
NO_CERTIFICATE = 1e300
"""``kkt_tol`` that every λ passes: the change test alone decides (``thesis-stop``)."""
STARTS = ("cold", "warm", "thesis-stop")
"""How each QP is started and stopped (module notes)."""
SOLVERS: dict[str, Callable[..., DualResult]] = {
    "hildreth": hildreth.solve_dual,
    "pqp": pqp.solve_dual,
}
"""The thesis's two dual solvers (Appendix B), Fig. B.1's left and right panels."""
SLOW_RATE = 0.9
"""ρ_GS above which a binding set is called slow (≥ 131 sweeps to shrink an error by 1e-6)."""
THESIS_FIG_B1 = {"hildreth": 100, "pqp": 600}
"""Fig. B.1's peak iteration counts (lateral loop, the first ~2 s), read from its text."""


@dataclass(frozen=True)
class IterationTrace:
    """One solver's iterations on the QPs of one run and loop, in solve order.

    Attributes
    ----------
    run, loop : str
        Where the QPs were recorded.
    solver : str
        ``hildreth`` or ``pqp``.
    start : str
        One of :data:`STARTS`.
    t_s : FloatArray
        Time of each QP, seconds.
    iterations : numpy.ndarray
        Sweeps each solve took (int).
    capped : numpy.ndarray
        Whether the solve reached :data:`MAX_ITER` (bool).
    """

    run: str
    loop: str
    solver: str
    start: str
    t_s: FloatArray
    iterations: npt.NDArray[np.int64]
    capped: npt.NDArray[np.bool_]

    def row(self) -> dict[str, Any]:
        """Table row: QPs, median / mean / max iterations, cap hits."""
        its = self.iterations
        return {"run": self.run, "loop": self.loop, "solver": self.solver, "start": self.start,
                "qps": int(its.size),
                "median": float(np.median(its)) if its.size else None,
                "mean": float(np.mean(its)) if its.size else None,
                "max": int(its.max()) if its.size else None,
                "cap_hits": int(self.capped.sum())}


def _groups(records: Iterable[RecordedQP]) -> dict[tuple[str, str], list[RecordedQP]]:
    out: dict[tuple[str, str], list[RecordedQP]] = {}
    for qp in records:
        out.setdefault((qp.run, qp.loop), []).append(qp)
    return out


def _options(start: str) -> dict[str, Any]:
    if start == "thesis-stop":
        return {"tol": THESIS_STOP_TOL, "kkt_tol": NO_CERTIFICATE, "max_iter": MAX_ITER}
    return {"max_iter": MAX_ITER}


def trace(qps: Sequence[RecordedQP], solver: str, start: str) -> IterationTrace:
    """Re-solve one run and loop's QPs in order with ``solver`` started as ``start``.

    The dual is rebuilt whenever H or M changes (a reconfigured MPC); a warm start carries the
    last converged λ, as ``WarmQP`` does.
    """
    if start not in STARTS:
        raise ValueError(f"start must be one of {STARTS}, got {start!r}")
    solve_dual, options = SOLVERS[solver], _options(start)
    dual: DualQP | None = None
    lam: FloatArray | None = None
    its, capped = [], []
    for qp in qps:
        if dual is None or not (np.array_equal(dual.H, qp.H) and np.array_equal(dual.M, qp.M)):
            dual, lam = DualQP(qp.H, qp.M), None
        _, res = dual.solve(qp.f, qp.gamma, solve_dual,
                            lam0=lam if start == "warm" else None, **options)
        if res.converged:
            lam = res.lam
        its.append(res.iterations)
        capped.append(res.status is DualStatus.ITERATION_CAP)
    first = qps[0] if qps else None
    return IterationTrace(
        run=first.run if first else "", loop=first.loop if first else "", solver=solver,
        start=start, t_s=np.array([qp.t_s for qp in qps], dtype=np.float64),
        iterations=np.array(its, dtype=np.int64), capped=np.array(capped, dtype=np.bool_))


def iteration_traces(records: Iterable[RecordedQP],
                     starts: Sequence[str] = STARTS) -> list[IterationTrace]:
    """Return one trace per (run, loop) × solver × start, in recording order."""
    return [trace(qps, solver, start) for qps in _groups(records).values()
            for solver in SOLVERS for start in starts]


def gauss_seidel_rate(W: FloatArray) -> float:
    """Spectral radius of the Gauss-Seidel iteration matrix −(D + L)⁻¹ Lᵀ of an SPD ``W``.

    Hildreth's sweep on a fixed binding set is this iteration: its error shrinks by about this
    factor per sweep (0 for a diagonal W, → 1 as W's rows become parallel).
    """
    W = np.atleast_2d(np.asarray(W, dtype=np.float64))
    if W.shape[0] <= 1:
        return 0.0
    lower = np.tril(W)
    iteration = -np.linalg.solve(lower, np.triu(W, 1))
    return float(np.max(np.abs(np.linalg.eigvals(iteration))))


@dataclass(frozen=True)
class LoopDiagnostics:
    """What one run and loop's QPs look like (the reasons behind the iteration counts).

    Attributes
    ----------
    run, loop : str
        Where.
    qps : int
        Recorded QPs.
    cond_H : float
        Largest cond(H) over the QPs (2-norm).
    decision_vars : int
        Size of U (m · N_c for the integral-action MPC).
    directions : int
        Constraint directions after merging parallel rows (the dual's size).
    binding : dict
        Number of binding directions at the solution → QPs with that many.
    gs_rate_median, gs_rate_max : float or None
        Median and largest ρ_GS of the binding block over the QPs with ≥ 2 binding directions.
    predicted_sweeps_max : float or None
        log(1e-6)/log(ρ_GS) at the largest ρ_GS: Hildreth's asymptotic sweeps on that QP.
    slow : int
        QPs whose binding block has ρ_GS > :data:`SLOW_RATE`.
    sweeps_slow_median, sweeps_fast_median : float or None
        Median cold Hildreth sweeps on those QPs and on the others.
    """

    run: str
    loop: str
    qps: int
    cond_H: float
    decision_vars: int
    directions: int
    binding: dict[int, int]
    gs_rate_median: float | None
    gs_rate_max: float | None
    predicted_sweeps_max: float | None
    slow: int
    sweeps_slow_median: float | None
    sweeps_fast_median: float | None

    def to_json(self) -> dict[str, Any]:
        """Plain data (``qp-check --iterations --json``)."""
        return {key: getattr(self, key) for key in self.__dataclass_fields__}


def _sweeps_to_tol(rate: float) -> float:
    """log(1e-6)/log(ρ): sweeps for a linear rate ρ to shrink an error by 1e-6."""
    if rate <= 0.0:
        return 1.0
    return float(np.log(1e-6) / np.log(rate)) if rate < 1.0 else float("inf")


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def loop_diagnostics(records: Iterable[RecordedQP]) -> list[LoopDiagnostics]:
    """Measure cond(H), the binding directions and Hildreth's sweep rate per run and loop.

    The binding set of each QP is taken from the dual active-set solver's exact solution
    (directions with λ > 0); the cold Hildreth sweeps are re-measured at :data:`MAX_ITER`.
    """
    out = []
    for (run, loop), qps in _groups(records).items():
        dual: DualQP | None = None
        binding: dict[int, int] = {}
        rates: list[float] = []
        conds: list[float] = []
        slow_sweeps: list[float] = []
        fast_sweeps: list[float] = []
        for qp in qps:
            if dual is None or not (np.array_equal(dual.H, qp.H) and np.array_equal(dual.M, qp.M)):
                dual = DualQP(qp.H, qp.M)
                conds.append(float(np.linalg.cond(dual.H)))
            _, exact = dual.solve(qp.f, qp.gamma, active_set.solve_dual)
            active = [i for i, rows in enumerate(dual.groups) if np.any(exact.lam[rows] > 0.0)]
            binding[len(active)] = binding.get(len(active), 0) + 1
            rate = gauss_seidel_rate(dual.W[np.ix_(active, active)]) if len(active) > 1 else 0.0
            if len(active) > 1:
                rates.append(rate)
            _, cold = dual.solve(qp.f, qp.gamma, hildreth.solve_dual, max_iter=MAX_ITER)
            (slow_sweeps if rate > SLOW_RATE else fast_sweeps).append(cold.iterations)
        out.append(LoopDiagnostics(
            run=run, loop=loop, qps=len(qps), cond_H=max(conds),
            decision_vars=int(qps[0].H.shape[0]),
            directions=len(dual.groups) if dual is not None else 0,
            binding=dict(sorted(binding.items())),
            gs_rate_median=_median(rates), gs_rate_max=max(rates) if rates else None,
            predicted_sweeps_max=_sweeps_to_tol(max(rates)) if rates else None,
            slow=len(slow_sweeps), sweeps_slow_median=_median(slow_sweeps),
            sweeps_fast_median=_median(fast_sweeps)))
    return out


def _fmt(value: float | int | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def format_iterations(traces: Sequence[IterationTrace],
                      diagnostics: Sequence[LoopDiagnostics]) -> str:
    """Return the iteration table and the per-loop diagnostics as text."""
    lines = [f"iterations per QP (cap {MAX_ITER}; cold: lambda = 0 / PQP's start; warm: the "
             "previous QP's lambda; thesis-stop: cold, max change <= 1e-3, no certificate)",
             f"  {'run':<22}{'loop':<14}{'solver':<10}{'start':<13}{'QPs':>5}{'median':>8}"
             f"{'mean':>9}{'max':>7}{'cap hits':>10}"]
    for t in traces:
        r = t.row()
        lines.append(f"  {r['run']:<22}{r['loop']:<14}{r['solver']:<10}{r['start']:<13}"
                     f"{r['qps']:>5}{_fmt(r['median'], '.0f'):>8}{_fmt(r['mean'], '.1f'):>9}"
                     f"{_fmt(r['max'], 'd'):>7}{r['cap_hits']:>10}")
    lines.append(f"  thesis Fig. B.1: Hildreth up to ~{THESIS_FIG_B1['hildreth']}, PQP up to "
                 f"~{THESIS_FIG_B1['pqp']} (lateral, first ~2 s), PQP ~5.5-6x Hildreth")
    lines.append("why: binding directions at the solution and Hildreth's sweep rate rho_GS on "
                 f"them (slow: rho_GS > {SLOW_RATE:g})")
    for d in diagnostics:
        binding = ", ".join(f"{k}: {v}" for k, v in d.binding.items())
        lines.append(f"  {d.run:<22}{d.loop:<14}cond(H) {d.cond_H:.3g}, U of {d.decision_vars}, "
                     f"{d.directions} directions; QPs by binding count {{{binding}}}")
        lines.append(f"  {'':<36}rho_GS median {_fmt(d.gs_rate_median, '.4f')}, max "
                     f"{_fmt(d.gs_rate_max, '.6f')} (-> {_fmt(d.predicted_sweeps_max, '.0f')} "
                     f"sweeps to 1e-6); slow QPs {d.slow}, median cold sweeps "
                     f"{_fmt(d.sweeps_slow_median, '.0f')} slow / "
                     f"{_fmt(d.sweeps_fast_median, '.0f')} others")
    return "\n".join(lines)
