"""QP solve times on the thesis §5.1.1 QPs, every solver side by side, and the MPC step.

Run: ``python benchmarks/bench_qp.py [--passes N]``. The QPs are those recorded from
``scenarios/thesis_f16_longitudinal.yaml`` (``flightsim.runner.record_qps``); while that file or
the recorder is absent, the same controller (Tables 5.1–5.2: dT 0.01 s, N_p 1.5/2.0 s,
Q diag(1, 49), R diag(20, 50), the Table 5.1 limits about the Table 5.2 trim) is flown on its own
linear model with h and v steps, and the output says so.

Each solver re-solves every *active* QP (unconstrained optimum infeasible) in recording order,
warm started from its previous solution in the same run and loop where it can be (Hildreth, PQP,
the persistent OSQP object); every call is timed with ``perf_counter_ns`` and the table gives the
median and 99th percentile over all calls of all passes. Machines are noisy: compare ratios.

A second table splits one warm-started ``DualQP.solve`` + Hildreth call into its parts, and a
third row times ``LeanHildreth``, a prototype written here (not in ``controllers/``) that runs the
same algorithm on the same offline data with Python floats, to show where the time goes.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import sys
import time
import timeit
from collections.abc import Callable, Sequence
from operator import mul
from typing import Any

import numpy as np
import qpsolvers
import scipy.sparse

from controllers.mpc import ActuatorLimits, EfficientMPC
from controllers.qp import DualQP, _common, hildreth, pqp
from controllers.qp.reference import OSQPSession
from flightsim.library import load_model, to_si
from flightsim.paths import scenarios_dir
from flightsim.qpcheck import REFERENCE_SETTINGS, fly_efficient_mpc, solver_output_silenced

SCENARIO = scenarios_dir() / "thesis_f16_longitudinal.yaml"
TARGET_HILDRETH_US = 10.0
TARGET_STEP_US = 15.0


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


def load_qps() -> tuple[list[Any], str]:
    """Return the scenario's recorded QPs (or generated ones) and where they come from."""
    import flightsim.runner

    record_qps = getattr(flightsim.runner, "record_qps", None)
    if SCENARIO.is_file() and record_qps is not None:
        with contextlib.redirect_stdout(io.StringIO()):
            runs = record_qps(SCENARIO)
        return [qp for run in runs.values() for qp in run], f"recorded from {SCENARIO.name}"
    mpc, _ = thesis_controller()
    qps = fly_efficient_mpc(mpc, setpoints(6000), u0=np.zeros(2), run="generated")
    return qps, "GENERATED (scenario or record_qps absent): §5.1.1 controller on its linear model"


def is_active(qp: Any) -> bool:
    """Whether the unconstrained minimiser violates the constraints."""
    U = np.linalg.solve(qp.H, -np.asarray(qp.f))
    return bool(np.any(np.asarray(qp.M) @ U > np.asarray(qp.gamma)))


# --- the lean prototype -----------------------------------------------------------------------


class LeanHildreth:
    """Prototype: Hildreth (Algorithm 4) on a DualQP's offline data, in Python floats.

    Same steps as ``DualQP.solve`` + ``hildreth.solve_dual`` (tightest row per direction, the
    unconstrained shortcut, warm start, Gauss–Seidel sweeps until max |Δλ| ≤ tol and the KKT
    residual ≤ kkt_tol, iteration cap) without re-validating the offline data on every call
    and without numpy for k ≤ 8 multipliers. It does not test for infeasibility (the real
    solver's ray test at iterations 16, 32, …) and returns the multipliers per direction.

    Parameters
    ----------
    dual : DualQP
        Offline data (H⁻¹, W, the merged directions).
    """

    def __init__(self, dual: DualQP, tol: float = hildreth.DEFAULT_TOL,
                 kkt_tol: float = hildreth.DEFAULT_KKT_TOL,
                 max_iter: int = hildreth.DEFAULT_MAX_ITER) -> None:
        self.W = dual.W.tolist()
        self.diag = [row[i] for i, row in enumerate(self.W)]
        self.k = len(self.diag)
        self.DH = (dual.directions @ dual.H_inv).tolist()  # Z = D H⁻¹ f + bound
        self.H_inv = dual.H_inv.tolist()
        self.HDt = (0.5 * dual.H_inv @ dual.directions.T).tolist()  # U = −H⁻¹f − ½H⁻¹Dᵀλ
        self.rows = [(g.tolist(), (1.0 / np.linalg.norm(dual.M[g], axis=1)).tolist())
                     for g in dual.groups]
        self.tol, self.kkt_tol, self.max_iter = tol, kkt_tol, max_iter

    def solve(self, f: np.ndarray, gamma: np.ndarray, lam0: list[float] | None
              ) -> tuple[list[float], list[float], int]:
        """Return U, λ per direction and the number of sweeps (0: unconstrained feasible)."""
        fl, gl = f.tolist(), gamma.tolist()
        bound = [min([gl[i] * s for i, s in zip(rows, scale, strict=True)])
                 for rows, scale in self.rows]
        Z = [sum(map(mul, row, fl)) + b for row, b in zip(self.DH, bound, strict=True)]
        U = [-sum(map(mul, row, fl)) for row in self.H_inv]
        W, diag, k = self.W, self.diag, self.k
        # Z_j = d_j·H⁻¹f + bound_j = bound_j − d_j·U: the shortcut is Z ≥ 0 everywhere
        if min(Z) >= 0.0:
            return U, [0.0] * k, 0
        lam = [0.0] * k if lam0 is None else list(lam0)
        it = 0
        rng = range(k)
        for it in range(1, self.max_iter + 1):  # noqa: B007
            change = 0.0
            for i in rng:
                new = lam[i] - (Z[i] + sum(map(mul, W[i], lam))) / diag[i]
                if new < 0.0:
                    new = 0.0
                delta = abs(new - lam[i])
                if delta > change:
                    change = delta
                lam[i] = new
            if change <= self.tol and self._kkt(Z, lam) <= self.kkt_tol:
                break
        U = [u - sum(map(mul, row, lam)) for u, row in zip(U, self.HDt, strict=True)]
        return U, lam, it

    def _kkt(self, Z: list[float], lam: list[float]) -> float:
        worst = 0.0
        for i, row in enumerate(self.W):
            slack = Z[i] + sum(map(mul, row, lam))
            worst = max(worst, -slack, min(self.diag[i] * lam[i], max(slack, 0.0)))
        return worst


def numba_kernel() -> Callable[..., Any] | None:
    """Return the lean prototype's loops compiled with numba (None without numba)."""
    try:
        import numba
    except ImportError:
        return None

    @numba.njit(cache=False)
    def solve(W, DH, H_inv, HDt, rows, scale, f, gamma, lam, tol, kkt_tol, max_iter):  # type: ignore[no-untyped-def]  # noqa: E501
        k, m = W.shape[0], f.shape[0]
        Z = np.empty(k)
        for j in range(k):
            bound = np.inf
            for t in range(rows.shape[1]):
                if rows[j, t] < 0:
                    break
                bound = min(bound, gamma[rows[j, t]] * scale[j, t])
            Z[j] = bound
            for c in range(m):
                Z[j] += DH[j, c] * f[c]
        U = np.zeros(m)
        for a in range(m):
            for c in range(m):
                U[a] -= H_inv[a, c] * f[c]
        if Z.min() >= 0.0:
            lam[:] = 0.0
            return U, 0
        it = 0
        for it in range(1, max_iter + 1):  # noqa: B007
            change = 0.0
            for i in range(k):
                g = Z[i]
                for j in range(k):
                    g += W[i, j] * lam[j]
                new = max(lam[i] - g / W[i, i], 0.0)
                change = max(change, abs(new - lam[i]))
                lam[i] = new
            if change <= tol:
                worst = 0.0
                for i in range(k):
                    slack = Z[i]
                    for j in range(k):
                        slack += W[i, j] * lam[j]
                    worst = max(worst, -slack, min(W[i, i] * lam[i], max(slack, 0.0)))
                if worst <= kkt_tol:
                    break
        for a in range(m):
            for j in range(k):
                U[a] -= HDt[a, j] * lam[j]
        return U, it

    return solve


def _numba_maker(qps: Sequence[Any], kernel: Callable[..., Any]
                 ) -> Callable[[], Callable[[Any], None]]:
    data = {}
    for qp in qps:
        key = (qp.run, qp.loop)
        if key in data:
            continue
        d = DualQP(qp.H, qp.M)
        width = max(len(g) for g in d.groups)
        rows = -np.ones((len(d.groups), width), dtype=np.int64)
        scale = np.zeros((len(d.groups), width))
        for j, g in enumerate(d.groups):
            rows[j, :len(g)] = g
            scale[j, :len(g)] = 1.0 / np.linalg.norm(d.M[g], axis=1)
        data[key] = (np.ascontiguousarray(d.W), d.directions @ d.H_inv, d.H_inv,
                     0.5 * d.H_inv @ d.directions.T, rows, scale)
    first = qps[0]
    kernel(*data[(first.run, first.loop)], np.asarray(first.f), np.asarray(first.gamma),
           np.zeros(data[(first.run, first.loop)][0].shape[0]), 1e-6, 1e-6, 50_000)  # compile

    def make() -> Callable[[Any], None]:
        lams = {key: np.zeros(v[0].shape[0]) for key, v in data.items()}

        def solve(qp: Any) -> None:
            key = (qp.run, qp.loop)
            kernel(*data[key], qp.f, qp.gamma, lams[key], hildreth.DEFAULT_TOL,
                   hildreth.DEFAULT_KKT_TOL, hildreth.DEFAULT_MAX_ITER)
        return solve
    return make


# --- timing -----------------------------------------------------------------------------------


def _time_sequence(qps: Sequence[Any], make: Callable[[], Callable[[Any], None]],
                   passes: int) -> list[float]:
    """Per-call times in µs of a solver over the QPs, ``passes`` times (fresh state each pass)."""
    times = []
    for _ in range(passes):
        solve = make()
        for qp in qps:
            start = time.perf_counter_ns()
            solve(qp)
            times.append((time.perf_counter_ns() - start) / 1e3)
    return times


def _dual_maker(solve_dual: Callable[..., Any], warm: bool, merge: bool = True
                ) -> Callable[[], Callable[[Any], None]]:
    def make() -> Callable[[Any], None]:
        duals: dict[tuple[str, str], DualQP] = {}
        lams: dict[tuple[str, str], Any] = {}

        def solve(qp: Any) -> None:
            key = (qp.run, qp.loop)
            if key not in duals:
                duals[key] = DualQP(qp.H, qp.M, merge_parallel=merge)
            _, res = duals[key].solve(qp.f, qp.gamma, solve_dual, lam0=lams.get(key))
            if warm and res.converged:
                lams[key] = res.lam
        return solve
    return make


def _lean_maker(qps: Sequence[Any]) -> Callable[[], Callable[[Any], None]]:
    protos = {(qp.run, qp.loop): LeanHildreth(DualQP(qp.H, qp.M)) for qp in qps}

    def make() -> Callable[[Any], None]:
        lams: dict[tuple[str, str], list[float]] = {}

        def solve(qp: Any) -> None:
            key = (qp.run, qp.loop)
            _, lam, _ = protos[key].solve(qp.f, qp.gamma, lams.get(key))
            lams[key] = lam
        return solve
    return make


def _session_maker() -> Callable[[Any], None]:
    sessions: dict[tuple[str, str], OSQPSession] = {}

    def solve(qp: Any) -> None:
        key = (qp.run, qp.loop)
        if key not in sessions:
            sessions[key] = OSQPSession(qp.H, qp.M)
        sessions[key].solve(qp.f, qp.gamma)
    return solve


class _QPSolversCall:
    """A fresh qpsolvers solve per QP; matrices converted beforehand (sparse for OSQP)."""

    def __init__(self, backend: str, qps: Sequence[Any]) -> None:
        self.backend = backend
        self.settings = dict(REFERENCE_SETTINGS) if backend == "osqp" else {}
        convert: Callable[[Any], Any] = scipy.sparse.csc_matrix if backend == "osqp" else np.asarray
        self.matrices = {id(qp): (convert(qp.H), convert(qp.M)) for qp in qps}

    def __call__(self) -> Callable[[Any], None]:
        def solve(qp: Any) -> None:
            P, G = self.matrices[id(qp)]
            qpsolvers.solve_qp(P, qp.f, G, qp.gamma, solver=self.backend, **self.settings)
        return solve


def _stats(times: Sequence[float]) -> tuple[float, float]:
    return statistics.median(times), float(np.percentile(times, 99))


def solver_table(qps: Sequence[Any], passes: int) -> list[tuple[str, int, float, float]]:
    """Rows (solver, calls, median µs, p99 µs)."""
    makers: dict[str, Callable[[], Callable[[Any], None]]] = {
        "hildreth (warm, DualQP)": _dual_maker(hildreth.solve_dual, warm=True),
        "hildreth (cold, DualQP)": _dual_maker(hildreth.solve_dual, warm=False),
        "hildreth (warm, thesis M unmerged)": _dual_maker(hildreth.solve_dual, warm=True,
                                                          merge=False),
        "hildreth lean prototype": _lean_maker(qps),
        "pqp (warm, DualQP)": _dual_maker(pqp.solve_dual, warm=True),
        "pqp (warm, thesis M unmerged)": _dual_maker(pqp.solve_dual, warm=True, merge=False),
        "osqp persistent session": _session_maker,
    }
    kernel = numba_kernel()
    if kernel is not None:
        makers["hildreth numba prototype"] = _numba_maker(qps, kernel)
    for backend in ("osqp", "daqp", "quadprog"):
        if backend in qpsolvers.available_solvers:
            makers[f"{backend} via qpsolvers"] = _QPSolversCall(backend, qps)
    rows = []
    with solver_output_silenced():
        for name, make in makers.items():
            times = _time_sequence(qps, make, passes)
            rows.append((name, len(times), *_stats(times)))
    return rows


def step_table(passes: int) -> list[tuple[str, int, float, float]]:
    """EfficientMPC.step timed on its unconstrained path (no limits, and limits not binding)."""
    rows = []
    sps = setpoints(3000)
    for label, limits in (("empc step, no limits", False),
                          ("empc step, limits, unconstrained optimum feasible", True)):
        mpc, _ = thesis_controller(limits)
        states, prevs = [], []
        x, u = np.zeros(mpc.A.shape[0]), np.zeros(2)
        for sp in sps:  # the flight's states, so that the timed steps are realistic
            u_new, info = mpc.step(x, sp, u)
            if info.iterations == 0:
                states.append((x.copy(), sp, u.copy()))
            prevs.append(u_new)
            x, u = mpc.A @ x + mpc.B @ u_new, u_new
        times = []
        for _ in range(passes):
            mpc.reset()
            for x_k, sp_k, u_k in states:
                start = time.perf_counter_ns()
                mpc.step(x_k, sp_k, u_k)
                times.append((time.perf_counter_ns() - start) / 1e3)
        rows.append((label, len(times), *_stats(times)))
    return rows


# --- where a Hildreth call spends its time -----------------------------------------------------


def breakdown(qps: Sequence[Any]) -> list[tuple[str, float]]:
    """Median µs of the parts of one warm DualQP.solve + Hildreth call (QP of median cost)."""
    qp = qps[len(qps) // 2]
    dual = DualQP(qp.H, qp.M)
    _, first = dual.solve(qp.f, qp.gamma, hildreth.solve_dual)
    lam0 = first.lam
    f, g = np.asarray(qp.f), np.asarray(qp.gamma)
    U = dual.unconstrained(f)
    chosen, g_dir = dual._tightest(g)  # noqa: SLF001 (diagnostics of a private step)
    W, Z = dual.dual_data(f, g)
    warm = dual.to_groups(lam0)
    res = hildreth.solve_dual(W, Z, lam0=warm)
    W_, Z_, lam = _common.validate_dual(W, Z, warm)
    diag = np.diag(W_).copy()

    def sweep(lam_in: np.ndarray) -> np.ndarray:  # hildreth.solve_dual's inner function
        lam_out = lam_in.copy()
        grad = W_ @ lam_out + Z_
        for i in range(Z_.size):
            new = max(0.0, lam_out[i] - grad[i] / diag[i])
            delta = new - lam_out[i]
            if delta != 0.0:
                lam_out[i] = new
                grad += W_[:, i] * delta
        return lam_out

    lam_s = np.asarray(lam)
    parts: dict[str, Callable[[], object]] = {
        "DualQP.solve + hildreth, warm (whole call)": lambda: dual.solve(
            f, g, hildreth.solve_dual, lam0=lam0),
        f"  hildreth.solve_dual alone ({res.iterations} sweeps)": lambda: hildreth.solve_dual(
            W, Z, lam0=warm),
        "    _common.validate_dual (copies, shape/finite/diag checks)": lambda:
            _common.validate_dual(W, Z, warm),
        "    np.diag(W).copy()": lambda: np.diag(W_).copy(),
        f"    one Gauss-Seidel sweep (k = {Z_.size})": lambda: sweep(lam_s),
        "    max |lam_new - lam| (per sweep)": lambda: float(np.max(np.abs(lam_s - lam_s),
                                                                  initial=0.0)),
        "    _common.kkt_residual (at convergence)": lambda: _common.kkt_residual(W_, Z_, lam_s),
        "    iterate() setup: blowup scale, past copy": lambda: (
            float(np.min(np.diag(W_), initial=np.inf)), float(np.max(np.abs(Z_), initial=0.0)),
            lam_s.copy()),
        "  np.asarray/reshape of f and gamma": lambda: (np.asarray(f, dtype=np.float64)
                                                       .reshape(-1), np.asarray(
                                                           g, dtype=np.float64).reshape(-1)),
        "  zero-row consistency check": lambda: bool(np.all(g[dual.zero_rows] >= 0.0)),
        "  unconstrained U = -H^-1 f": lambda: dual.unconstrained(f),
        "  DualQP._tightest (Python loop over row groups)": lambda: dual._tightest(g),
        "  shortcut test D U <= bound": lambda: np.all(dual.directions @ U <= g_dir),
        "  Z = D H^-1 f + bound": lambda: dual._DH_inv @ f + g_dir,  # noqa: SLF001
        "  to_groups(lam0) (Python loop, warm start mapping)": lambda: dual.to_groups(lam0),
        "  U = -H^-1 (f + D^T lam / 2)": lambda: -dual.H_inv @ (
            f + 0.5 * dual.directions.T @ res.lam),
        "  lam scatter to rows of M": lambda: _scatter(dual, chosen, res.lam),
        "  time.perf_counter() (x3 per call)": time.perf_counter,
        "  reference: 2x2 matrix @ vector": lambda: qp.H @ f,
    }
    out = []
    for name, call in parts.items():
        n = 2000
        best = min(timeit.repeat(call, number=n, repeat=5)) / n * 1e6
        out.append((name, best))
    return out


def step_breakdown() -> list[tuple[str, float]]:
    """Median µs of the parts of a constrained EfficientMPC.step whose optimum is feasible."""
    mpc, _ = thesis_controller()
    x, sp, u = np.zeros(mpc.A.shape[0]), np.array([0.01, 0.001]), np.zeros(2)
    _, info = mpc.step(x, sp, u)
    assert info.iterations == 0
    assert mpc._qp is not None and mpc.constraints is not None and mpc.limits is not None  # noqa: SLF001
    qp, cons, lim = mpc._qp, mpc.constraints, mpc.limits  # noqa: SLF001
    f, u_unc = mpc.qp_terms(x, sp)
    gamma = cons.gamma(u)
    parts: dict[str, Callable[[], object]] = {
        "EfficientMPC.step (whole call)": lambda: mpc.step(x, sp, u),
        "  qp_terms (E, K E, f)": lambda: mpc.qp_terms(x, sp),
        "  np.isfinite(f) check": lambda: np.all(np.isfinite(f)),
        "  constraints.gamma(u_prev)": lambda: cons.gamma(u),
        "  WarmQP.solve -> DualQP.solve, shortcut": lambda: qp.solve(f, gamma),
        "  limits.nearest_admissible (projection)": lambda: lim.nearest_admissible(u_unc, u,
                                                                                   mpc.dT),
    }
    return [(name, min(timeit.repeat(call, number=2000, repeat=5)) / 2000 * 1e6)
            for name, call in parts.items()]


def _scatter(dual: DualQP, chosen: np.ndarray, lam: np.ndarray) -> np.ndarray:
    out = np.zeros(dual.M.shape[0])
    out[chosen] = lam / np.linalg.norm(dual.M[chosen], axis=1)
    return out


def lean_agreement(qps: Sequence[Any]) -> tuple[float, int]:
    """Largest |U_lean − U_DualQP| over the QPs, and the largest sweep-count difference."""
    dual = DualQP(qps[0].H, qps[0].M)
    lean = LeanHildreth(dual)
    lam_d, lam_l = None, None
    worst, it_diff = 0.0, 0
    for qp in qps:
        U_d, res = dual.solve(qp.f, qp.gamma, hildreth.solve_dual, lam0=lam_d)
        lam_d = res.lam if res.converged else lam_d
        U_l, lam_l, it = lean.solve(qp.f, qp.gamma, lam_l)
        worst = max(worst, float(np.max(np.abs(U_d - np.array(U_l)))))
        it_diff = max(it_diff, abs(it - res.iterations))
    return worst, it_diff


def kernel_missing() -> bool:
    """Whether numba is absent."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return True
    return False


def main(argv: Sequence[str] | None = None) -> None:
    """Print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--passes", type=int, default=5, help="passes over the QPs (default 5)")
    args = parser.parse_args(argv)
    qps, source = load_qps()
    active = [qp for qp in qps if is_active(qp)]
    runs = sorted({qp.run for qp in qps})
    print(f"QPs: {source}; {len(qps)} QPs in {len(runs)} run(s), {len(active)} active")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; {args.passes} passes")
    print()
    rows = solver_table(active, args.passes)
    ref = rows[0][2]
    if kernel_missing():
        print("(numba not installed: no 'hildreth numba prototype' row)")
    print(f"{'solver (active QPs)':<36}{'calls':>7}{'median us':>11}{'p99 us':>10}"
          f"{'x hildreth':>12}")
    for name, n, med, p99 in rows:
        print(f"{name:<36}{n:>7}{med:>11.1f}{p99:>10.1f}{med / ref:>12.2f}")
    session = next(r for r in rows if r[0].startswith("osqp persistent"))
    print(f"targets: hildreth warm median <= {TARGET_HILDRETH_US:g} us: "
          f"{'met' if ref <= TARGET_HILDRETH_US else 'MISSED'} ({ref:.1f}); >= 10x faster than "
          f"the OSQP session: {'met' if session[2] >= 10 * ref else 'MISSED'} "
          f"({session[2] / ref:.1f}x)")
    for row in rows:
        if "prototype" in row[0]:
            print(f"  {row[0]}: median {row[2]:.1f} us, {session[2] / row[2]:.1f}x faster than the "
                  "OSQP session")
    du, it_diff = lean_agreement(active)
    print(f"lean prototype vs DualQP Hildreth: max |dU| = {du:.1e}, max sweep-count difference "
          f"{it_diff}")
    print()
    print(f"{'MPC step':<52}{'calls':>7}{'median us':>11}{'p99 us':>10}")
    for name, n, med, p99 in step_table(args.passes):
        flag = "" if med <= TARGET_STEP_US else f"  (target {TARGET_STEP_US:g} us MISSED)"
        print(f"{name:<52}{n:>7}{med:>11.1f}{p99:>10.1f}{flag}")
    print()
    print("one warm Hildreth call, part by part (best of 5 x 2000 calls, us):")
    for name, us in breakdown(active):
        print(f"  {name:<62}{us:>8.2f}")
    print()
    print("one constrained empc step on its unconstrained path, part by part (us):")
    for name, us in step_breakdown():
        print(f"  {name:<62}{us:>8.2f}")


if __name__ == "__main__":
    main()
