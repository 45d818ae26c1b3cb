"""The dual solvers' infeasibility heuristics, shared by the numpy loop and the compiled kernels.

A leaf module: :mod:`controllers.qp._common` (the numpy reference) and
:mod:`controllers.qp.kernels` (numba) both read these, so neither imports the other.
"""

from __future__ import annotations

FIRST_CHECK = 16
"""First iteration at which divergence is tested; later tests at 32, 64, 128, …"""
GROWTH = 1.5
"""max λ must have grown by this factor since the previous test (iteration k/2)."""
RAY_W_TOL = 1e-6
"""‖W d‖∞ ≤ RAY_W_TOL · max|W| for the normalised ray d = (λᵏ − λᵏᐟ²)⁺ / max(·)."""
RAY_Z_TOL = 1e-3
"""Zᵀ d < −RAY_Z_TOL · max|Z| along the same ray: the dual objective falls along it."""
CAP_W_TOL = 1e-3
"""Looser ‖W d‖ test applied once at the iteration cap."""
BLOWUP = 1e12
"""λ beyond BLOWUP times the single-constraint scale max|Z| / min Wᵢᵢ: stop, infeasible."""
WARM_TRIAL = 8
"""PQP's warm start runs alone for this many sweeps; if it has not converged by then a cold
start catches up and the two race, sweep for sweep, until one converges
(``_common.race``): a stale warm start costs at most max(2 c, WARM_TRIAL + c) sweeps for a
problem the cold start solves in c."""
