"""The thesis's dual QP (Appendix A), split into an offline and an online part.

For  min_U Uᵀ H U + 2 fᵀ U  s.t.  M U ≤ γ  the dual is  min_{λ ≥ 0} ½ λᵀ W λ + λᵀ Z  with

    W = ½ M H⁻¹ Mᵀ,   Z = M H⁻¹ f + γ,   U* = −H⁻¹ (f + ½ Mᵀ λ)          (121), (124), (125)

H⁻¹ and W depend only on the model and the constraint map, so :class:`DualQP` computes them once;
each step computes only Z. Two presolve steps, fixed by M alone, keep W's diagonal positive and
its null space small:

- Zero rows of M (an absent bound; norm ≤ ZERO_ROW_RTOL times the largest row's) would give
  Wᵢᵢ = 0: they leave the dual. A zero row with γᵢ ≥ −ZERO_GAMMA_RTOL·(1 + max|γ|) is always
  satisfied (γᵢ = −1e-17 is rounding); below, the QP is infeasible (INFEASIBLE_SUSPECTED).
- Rows that are positive multiples of each other (the thesis's M stacks Uᵢ ≤ U_max and
  Uᵢ ≤ U_prev + ΔU_max: the same row twice) share one dual variable on the unit direction
  d = Mᵢ/‖Mᵢ‖; each step takes the tightest bound minᵢ γᵢ/‖Mᵢ‖ of the group and its multiplier
  goes to that row. Duplicates make W singular, and Gauss–Seidel then drifts slowly along
  W's null space when the active one of two identical rows changes.

``groups[j]`` lists the rows of M behind dual variable j.

Online, :meth:`DualQP.solve` trusts its own offline data: a solver registered with
:func:`register_kernel` (Hildreth and PQP register themselves) runs, together with everything
above (tightest row per group, the unconstrained minimiser and its test, Z, the warm start mapped
to the directions, U* and the multipliers of the rows of M; the active-set solver registers too),
in one compiled call of
:func:`controllers.qp.kernels.dual_solve`; any other solver, or every solver when numba is not
usable, goes through the numpy path, which calls ``solver(W, Z, lam0=…, **options)`` and is the
reference the kernel is tested against.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
import scipy.linalg
import scipy.optimize

from controllers.qp import _common
from controllers.qp.types import (
    DualResult,
    DualStatus,
    FloatArray,
    PrimalMap,
    QPProblem,
    QPSolution,
)

DualSolver = Callable[..., DualResult]
"""A solver's ``solve_dual(W, Z, *, tol, kkt_tol, max_iter, lam0, **options)``."""

PARALLEL_ATOL = 1e-12
"""Rows whose unit directions differ by at most this (max norm) are merged."""
ZERO_ROW_RTOL = 1e-13
"""A row of M whose norm is at most ZERO_ROW_RTOL times the largest row norm is a zero row."""
ACTIVE_RTOL = 1e-6
"""A constraint counts as active at a primal guess when |Mᵢx − γᵢ| ≤ ACTIVE_RTOL·(1 + |γᵢ|)."""


class KernelCall(NamedTuple):
    """A registered solver's settings for one compiled :meth:`DualQP.solve`.

    Attributes
    ----------
    method : int
        ``_common.HILDRETH_KERNEL`` or ``_common.PQP_KERNEL``.
    tol, kkt_tol : float
        Change and KKT thresholds, already checked.
    max_iter : int
        Iteration cap, already checked.
    shift : FloatArray
        PQP's diagonal shift r over the directions, checked (empty for Hildreth).
    warm_floor : float
        PQP: warm-start components are lifted to at least this.
    cold_start : float
        PQP: factor of the cold start.
    """

    method: int
    tol: float
    kkt_tol: float
    max_iter: int
    shift: FloatArray
    warm_floor: float = 0.0
    cold_start: float = 1.0


KernelSetup = Callable[..., KernelCall]
"""``setup(W, **options) -> KernelCall``: a solver's options checked against its dual W."""

_KERNEL_SETUPS: dict[DualSolver, KernelSetup] = {}


def register_kernel(solve_dual: DualSolver, setup: KernelSetup) -> None:
    """Let :meth:`DualQP.solve` run ``solve_dual`` in the compiled kernel.

    Parameters
    ----------
    solve_dual : callable
        The solver's public ``solve_dual``, as callers pass it to :meth:`DualQP.solve`.
    setup : callable
        Checks the options ``solve_dual`` accepts (raising as ``solve_dual`` would) and returns
        the :class:`KernelCall`.
    """
    _KERNEL_SETUPS[solve_dual] = setup


ZERO_GAMMA_RTOL = 1e-10
"""A zero row is a contradiction only when γᵢ < −ZERO_GAMMA_RTOL · (1 + max|γ|): a γᵢ of −1e-17
is rounding (the kernel's ``ZERO_ROW_RTOL``)."""

_BAD_DATA = {-1: "W and Z must be finite (f or gamma is not)", -2: "lam0 must be finite"}


class DualQP:
    """Dual of  min Uᵀ H U + 2 fᵀ U  s.t.  M U ≤ γ  with H and M fixed.

    Parameters
    ----------
    H : array_like
        Symmetric positive definite Hessian, shape (m, m).
    M : array_like
        Constraint map, shape (k, m); may contain zero rows.
    merge_parallel : bool
        Merge rows that are positive multiples of each other (see the module docstring).

    Attributes
    ----------
    H : FloatArray
        The Hessian (symmetrised).
    H_inv : FloatArray
        H⁻¹, computed once from a Cholesky factor.
    M : FloatArray
        The full constraint map.
    groups : list of numpy.ndarray
        Rows of M behind each dual variable (one group per direction).
    zero_rows : numpy.ndarray
        Indices of the zero rows of M.
    directions : FloatArray
        Unit row direction of each group, shape (g, m).
    W : FloatArray
        ½ D H⁻¹ Dᵀ over the directions D, shape (g, g).
    """

    def __init__(self, H: npt.ArrayLike, M: npt.ArrayLike, merge_parallel: bool = True) -> None:
        H_ = np.array(H, dtype=np.float64, ndmin=2)
        m = H_.shape[0]
        M_ = np.array(M, dtype=np.float64).reshape(-1, m)
        if H_.shape != (m, m) or not np.all(np.isfinite(H_)) or not np.all(np.isfinite(M_)):
            raise ValueError(f"H (P) must be a finite square matrix, got shape {H_.shape}")
        check_hessian(H_)
        self.H: FloatArray = 0.5 * (H_ + H_.T)
        try:
            factor = scipy.linalg.cho_factor(self.H)
        except np.linalg.LinAlgError as err:
            raise ValueError("H (P) must be positive definite") from err
        H_inv = scipy.linalg.cho_solve(factor, np.eye(m))
        self.H_inv: FloatArray = 0.5 * (H_inv + H_inv.T)
        self.M: FloatArray = M_
        self.mu: float = float(scipy.linalg.eigvalsh(self.H)[0]) if m else 0.0
        norms = np.linalg.norm(M_, axis=1)
        norms[norms <= ZERO_ROW_RTOL * np.max(norms, initial=0.0)] = 0.0
        self._norms: FloatArray = norms
        self.zero_rows = np.flatnonzero(self._norms == 0.0)
        self.groups = _direction_groups(M_, self._norms, merge_parallel)
        first = np.array([g[0] for g in self.groups], dtype=np.intp)
        self.directions: FloatArray = M_[first] / self._norms[first, None]
        self._DH_inv: FloatArray = self.directions @ self.H_inv
        W = 0.5 * self._DH_inv @ self.directions.T
        self.W: FloatArray = 0.5 * (W + W.T)
        # online index data: group rows padded with −1 (kernel) or with the group's first row
        # (vectorised argmin), the group of each row (−1 for zero rows)
        self._m, self._k = m, M_.shape[0]
        n_groups = len(self.groups)
        sizes = np.array([g.size for g in self.groups], dtype=np.intp)
        width = int(sizes.max(initial=1))
        members = np.concatenate(self.groups) if n_groups else np.zeros(0, dtype=np.intp)
        group_of = np.repeat(np.arange(n_groups), sizes)
        slot = np.arange(members.size) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        self._rows = np.full((n_groups, width), -1, dtype=np.int64)
        self._rows[group_of, slot] = members
        self._rows_padded = np.repeat(first[:, None], width, axis=1).astype(np.intp)
        self._rows_padded[group_of, slot] = members
        self._row_group = np.full(self._k, -1, dtype=np.intp)
        self._row_group[members] = group_of
        self._nonzero_rows = np.flatnonzero(self._row_group >= 0)
        self._group_index = np.arange(len(self.groups))
        self._zero_rows = self.zero_rows.astype(np.int64)
        # the compiled path: kernel data per (solver, options), built on first use
        self._kernel_data: dict[Any, FloatArray] = {}
        self._kernel: Callable[..., tuple[int, int]] = _no_kernel
        self._index: npt.NDArray[np.int64] = np.zeros(0, dtype=np.int64)

    def unconstrained(self, f: npt.ArrayLike) -> FloatArray:
        """Unconstrained minimiser U = −H⁻¹ f (= K E in the MPC, ERRATA (17))."""
        return -self.H_inv @ np.asarray(f, dtype=np.float64)

    def is_feasible(self, U: npt.ArrayLike, gamma: npt.ArrayLike, atol: float = 0.0) -> bool:
        """Whether M U ≤ γ + atol holds row by row (Algorithm 1, line 11)."""
        U_ = np.asarray(U, dtype=np.float64)
        return bool(np.all(self.M @ U_ <= np.asarray(gamma, dtype=np.float64) + atol))

    def solve(
        self,
        f: npt.ArrayLike,
        gamma: npt.ArrayLike,
        solver: DualSolver,
        lam0: npt.ArrayLike | None = None,
        **options: Any,
    ) -> tuple[FloatArray, DualResult]:
        """Solve the QP for one (f, γ), returning U* and the dual result.

        Parameters
        ----------
        f : array_like
            Linear term, shape (m,).
        gamma : array_like
            Constraint bounds, shape (k,) (one per row of M, zero rows included).
        solver : callable
            A registered ``solve_dual``, e.g. ``controllers.qp.hildreth.solve_dual``.
        lam0 : array_like, optional
            Warm start, shape (k,), e.g. the previous step's ``DualResult.lam``.
        **options
            Passed to ``solver`` (``tol``, ``max_iter``, solver-specific settings).

        Returns
        -------
        U : FloatArray
            The minimiser (finite; meaningful when the status is CONVERGED).
        result : DualResult
            Multipliers of all k rows (0 on zero rows and on the looser rows of a group);
            ``iterations == 0`` and λ = 0 when the unconstrained minimiser was feasible and
            returned at once (the active-set solver may also report 0 iterations on a QP whose
            rows bind, when its warm working set was already optimal; λ ≠ 0 then).

        Raises
        ------
        ValueError
            On sizes that do not match H and M, invalid options, or (when the QP is not solved
            by the shortcut) non-finite f, γ or lam0.
        """
        start = time.perf_counter()
        f_ = _vector(f)
        g_ = _vector(gamma)
        if f_.size != self._m or g_.size != self._k:
            raise ValueError(f"f, gamma sizes {f_.size}, {g_.size} do not match H and M")
        data = self._kernel_data.get(solver) if not options else None
        if data is None:
            data = self._data_for(solver, options)
        certificate = None
        if data is None:
            U, lam, status, iterations, certificate = self._solve_numpy(
                f_, g_, solver, lam0, options)
        else:  # the compiled path, kept inline: each Python call here costs ~0.1 µs
            U = np.empty(self._m)
            lam = np.empty(self._k)
            warm = lam0 is not None
            code, iterations = self._kernel(
                data, self._index, f_, g_, lam if lam0 is None else self._warm_rows(lam0), warm, U,
                lam,
            )
            if code < 0:
                raise ValueError(_BAD_DATA[code])
            status = _common.STATUS[code]
            if code == 2 and data[0] == _common.ACTIVE_SET_KERNEL:
                return U, DualResult(np.zeros(self._k), status, iterations,
                                     time.perf_counter() - start, lam)  # lam: the certificate
        return U, DualResult(lam, status, iterations, time.perf_counter() - start, certificate)

    def _data_for(self, solver: DualSolver, options: dict[str, Any]) -> FloatArray | None:
        """Return the compiled kernel's data for this solver and options (None: no kernel).

        Cached per solver and options when the options are hashable (not PQP's array r).
        """
        setup = _KERNEL_SETUPS.get(solver)
        kern = None if setup is None else _common.kernels()
        if setup is None or kern is None:
            return None
        key: Any = solver if not options else (solver, *sorted(options.items()))
        try:
            cached = self._kernel_data.get(key)
        except TypeError:  # unhashable options
            key, cached = None, None
        if cached is not None:
            return cached
        call = setup(self.W, **options)
        data: FloatArray = kern.pack_data(
            call, self.H_inv, self._DH_inv, self.directions, self.W, self._norms, self.mu
        )
        self._kernel = kern.dual_solve
        self._index = kern.pack_index(self._rows, self._zero_rows)
        if key is not None:
            self._kernel_data[key] = data
        return data

    def _solve_numpy(
        self,
        f: FloatArray,
        gamma: FloatArray,
        solver: DualSolver,
        lam0: npt.ArrayLike | None,
        options: dict[str, Any],
    ) -> tuple[FloatArray, FloatArray, DualStatus, int, FloatArray | None]:
        finite = gamma[np.isfinite(gamma)]
        floor = -ZERO_GAMMA_RTOL * (1.0 + float(np.max(np.abs(finite), initial=0.0)))
        consistent = bool(np.all(gamma[self.zero_rows] >= floor))
        U = -self.H_inv @ f
        lam = np.zeros(self._k)
        certificate = None
        chosen, g_dir = self._tightest(gamma)
        status, iterations = DualStatus.CONVERGED, 0
        if not np.all(self.directions @ U <= g_dir):
            Z = self._DH_inv @ f + g_dir
            if not np.all(np.isfinite(Z)):
                raise ValueError(_BAD_DATA[-1])
            warm = None if lam0 is None else self.to_groups(self._warm_rows(lam0))
            row_scale = 1.0 + float(np.max(np.abs(g_dir), initial=0.0))
            primal = PrimalMap(self.mu, row_scale, U, 0.5 * self._DH_inv, self.directions, g_dir)
            result = solver(self.W, Z, lam0=warm, primal=primal, **options)
            U = -self.H_inv @ (f + 0.5 * self.directions.T @ result.lam)
            lam[chosen] = result.lam / self._norms[chosen]
            status, iterations = result.status, result.iterations
            if result.certificate is not None:
                certificate = np.zeros(self._k)
                certificate[chosen] = result.certificate / self._norms[chosen]
        if not consistent:
            status = DualStatus.INFEASIBLE_SUSPECTED
        return U, lam, status, iterations, certificate

    def _warm_rows(self, lam0: npt.ArrayLike) -> FloatArray:
        lam = _vector(lam0)
        if lam.size != self._k:
            raise ValueError(f"lam0 has {lam.size} values, expected {self._k} (rows of M)")
        return lam

    def dual_data(self, f: npt.ArrayLike, gamma: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Return the dual's (W, Z) for one (f, γ), over the merged directions."""
        g_ = np.asarray(gamma, dtype=np.float64).reshape(-1)
        Z = self._DH_inv @ np.asarray(f, dtype=np.float64).reshape(-1) + self._tightest(g_)[1]
        return self.W, Z

    def _tightest(self, gamma: FloatArray) -> tuple[npt.NDArray[np.intp], FloatArray]:
        """Row with the tightest bound in each group and that bound on the unit direction."""
        scaled = gamma[self._rows_padded] / self._norms[self._rows_padded]
        pick = np.argmin(scaled, axis=1)  # first minimum: the padding repeats the first row
        return self._rows_padded[self._group_index, pick], scaled[self._group_index, pick]

    def to_groups(self, lam: FloatArray) -> FloatArray:
        """Map multipliers of the rows of M to those of the merged unit directions."""
        rows = self._nonzero_rows
        weights = np.asarray(lam, dtype=np.float64)[rows] * self._norms[rows]
        sums = np.bincount(self._row_group[rows], weights=weights, minlength=len(self.groups))
        return sums.astype(np.float64, copy=False)  # float64 already: bincount with weights

    def multipliers_from_primal(
        self, x: npt.ArrayLike, f: npt.ArrayLike, gamma: npt.ArrayLike
    ) -> FloatArray:
        """Estimate λ from a primal guess: non-negative least squares on the active rows.

        Solves  min_{λ_A ≥ 0} ‖M_Aᵀ λ_A + 2 (H x + f)‖  over the rows active at x (stationarity
        of (121)); inactive rows get λ = 0.

        Parameters
        ----------
        x : array_like
            Primal guess, shape (m,).
        f, gamma : array_like
            The QP's linear term and bounds.

        Returns
        -------
        FloatArray
            Multiplier estimate, shape (k,).
        """
        x_ = np.asarray(x, dtype=np.float64).reshape(-1)
        g_ = np.asarray(gamma, dtype=np.float64).reshape(-1)
        lam = np.zeros(self.M.shape[0])
        gap = np.abs(self.M @ x_ - g_)
        active = np.flatnonzero((gap <= ACTIVE_RTOL * (1.0 + np.abs(g_))) & np.any(self.M, axis=1))
        if active.size:
            rhs = -2.0 * (self.H @ x_ + np.asarray(f, dtype=np.float64))
            lam[active] = scipy.optimize.nnls(self.M[active].T, rhs)[0]
        return lam


def check_hessian(H: FloatArray) -> None:
    """Raise ValueError unless H is finite and symmetric (to 1e-10 relative)."""
    if not np.isfinite(H.sum()):
        raise ValueError("H (P) has non-finite entries")
    if H.size and np.max(np.abs(H - H.T)) > 1e-10 * np.max(np.abs(H)):
        raise ValueError("H (P) must be symmetric")


def _no_kernel(*args: Any) -> tuple[int, int]:
    raise RuntimeError("DualQP: kernel data without a kernel")  # unreachable: set together


def _vector(values: npt.ArrayLike) -> FloatArray:
    """Return values as a writable C-contiguous float64 vector (no copy when it is one already).

    Writable too: numba types a read-only array apart, and would compile the kernel again.
    """
    out = np.ascontiguousarray(values, dtype=np.float64)
    if not out.flags.writeable:
        out = out.copy()
    return out if out.ndim == 1 else out.reshape(-1)


def _direction_groups(M: FloatArray, norms: FloatArray, merge: bool) -> list[npt.NDArray[np.intp]]:
    """Group the non-zero rows of M by unit direction (positive multiples together).

    A row joins the first group (in row order) whose first row's unit direction is within
    PARALLEL_ATOL of its own (max norm), else starts a group; groups are ordered by their first
    row, rows within a group by index. Vectorised: the pairwise test is one numpy comparison, no
    Python loop over pairs.
    """
    rows = np.flatnonzero(norms > 0.0)
    if not merge or rows.size == 0:
        return [np.array([i], dtype=np.intp) for i in rows]
    units = M[rows] / norms[rows, None]
    # ‖u − v‖∞ ≤ atol implies u·v ≥ 1 − n atol² / 2: one matrix product finds the candidates,
    # the max-norm test runs on those pairs only
    near = np.argwhere(units @ units.T >= 1.0 - 1e-9)
    gaps = np.max(np.abs(units[near[:, 0]] - units[near[:, 1]]), axis=1, initial=0.0)
    pairs = near[gaps <= PARALLEL_ATOL]
    close = np.zeros((rows.size, rows.size), dtype=bool)  # close[a, b]: a and b share a direction
    close[pairs[:, 0], pairs[:, 1]] = True
    close[np.arange(rows.size), np.arange(rows.size)] = True
    # each row joins the first group whose first row is within the tolerance of it (the
    # tolerance is not transitive, so this is decided head by head, in row order: a loop over
    # groups, each one numpy step, not over pairs)
    assigned = np.zeros(rows.size, dtype=bool)
    groups = []
    for a in range(rows.size):
        if assigned[a]:
            continue
        members = np.flatnonzero(close[a] & ~assigned)
        assigned[members] = True
        groups.append(rows[members].astype(np.intp))
    return groups


def solve_qp_with(
    solve_dual: DualSolver,
    P: npt.ArrayLike,
    q: npt.ArrayLike,
    G: npt.ArrayLike | None,
    h: npt.ArrayLike | None,
    *,
    initvals: npt.ArrayLike | None = None,
    **options: Any,
) -> QPSolution:
    """Solve  min ½ xᵀ P x + qᵀ x  s.t.  G x ≤ h  through a dual solver.

    The problem is mapped to the thesis form with H = P, f = q (same minimiser), so the
    returned ``lam`` is the thesis λ and ``z = lam / 2`` the qpsolvers multiplier.

    Parameters
    ----------
    solve_dual : callable
        The dual solver.
    P, q, G, h : array_like
        Problem data; P symmetric positive definite.
    initvals : array_like, optional
        Primal guess (qpsolvers' meaning); turned into a dual warm start by
        :meth:`DualQP.multipliers_from_primal`.
    **options
        Passed to ``solve_dual``.

    Returns
    -------
    QPSolution
        Finite x, status, iterations, time, λ and z (one per given row, 0 where h = +inf) and
        the achieved residuals.
    """
    start = time.perf_counter()
    problem = QPProblem.from_arrays(P, q, G, h)
    qp = DualQP(problem.P, problem.G)
    lam0 = None
    if initvals is not None:
        lam0 = qp.multipliers_from_primal(initvals, problem.q, problem.h)
    x, result = qp.solve(problem.q, problem.h, solve_dual, lam0=lam0, **options)
    lam = problem.expand(result.lam)
    elapsed = time.perf_counter() - start
    return QPSolution(x, result.status, result.iterations, elapsed, lam, 0.5 * lam, problem)
