"""The efficient MPC (thesis §2.3, eq. 8–19, with ERRATA): one prediction point per CV.

CV i is predicted N_pi seconds ahead with the input held: Z_pr = F x̂ + G U (11) with
Fᵢ = HᵢC φ(N_pi), Gᵢ = HᵢC Γ(N_pi) (12, 13), Γ from the block exponential (no A_c⁻¹).
With E = 𝓡 − F x̂ (15), J = Uᵀ H U + 2 fᵀ U, H = GᵀQG + R, f = −GᵀQE (16), the unconstrained
optimum is U = −H⁻¹ f = K E, K = H⁻¹GᵀQ (17, 18; ERRATA sign), and the closed loop is
A_cl = A − B K F with the discrete (A, B) at dT (19; ERRATA). U is the absolute input in the
model's frame (a deviation from trim); the caller handles trim.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from controllers.mpc.constraints import ActuatorLimits, EfficientConstraints
from controllers.mpc.model import discretize, symmetric_positive_definite, transition
from controllers.mpc.step import StepInfo, StepMode, WarmQP, hold
from controllers.qp import SolverName
from controllers.qp.types import FloatArray


class EfficientMPC:
    """Efficient MPC with per-CV horizons, actuator constraints and failure containment.

    Parameters
    ----------
    A_c, B_c : array_like
        Continuous model, shapes (n, n) and (n, m).
    C : array_like
        Output matrix, shape (p, n).
    H : array_like
        CV selection Z = H Y, shape (r, p).
    horizons_s : array_like
        Prediction horizon N_pi of each CV in seconds, shape (r,).
    Q, R : array_like
        CV error weight (r × r) and input weight (m × m), symmetric positive definite.
    dT : float
        Sampling time in seconds.
    limits : ActuatorLimits, optional
        Position and rate limits; None for an unconstrained controller.
    solver : {"hildreth", "pqp", "active_set"}
        Dual solver, a key of :data:`controllers.qp.SOLVERS`.
    solver_options : dict, optional
        Passed to the solver (``tol``, ``max_iter``, …).

    Attributes
    ----------
    F, G : FloatArray
        Prediction matrices, shapes (r, n) and (r, m).
    H_qp : FloatArray
        QP Hessian GᵀQG + R, symmetrised (exactly symmetric, as DualQP keeps it).
    K : FloatArray
        Unconstrained gain, shape (m, r).
    A, B : FloatArray
        Discrete model at dT.
    A_cl : FloatArray
        Closed loop A − B K F.
    constraints : EfficientConstraints or None
        M and γ(U_prev).
    fallback_count : int
        Number of steps that used the fallback input.
    """

    def __init__(
        self,
        A_c: npt.ArrayLike,
        B_c: npt.ArrayLike,
        C: npt.ArrayLike,
        H: npt.ArrayLike,
        *,
        horizons_s: npt.ArrayLike,
        Q: npt.ArrayLike,
        R: npt.ArrayLike,
        dT: float,
        limits: ActuatorLimits | None = None,
        solver: SolverName = "hildreth",
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        self.A, self.B = discretize(A_c, B_c, dT)
        n, m = self.B.shape
        C_ = np.array(C, dtype=np.float64).reshape(-1, n)
        HC = np.array(H, dtype=np.float64).reshape(-1, C_.shape[0]) @ C_
        r = HC.shape[0]
        horizons = np.array(horizons_s, dtype=np.float64).reshape(-1)
        if horizons.size != r or np.any(horizons <= 0.0):
            raise ValueError(f"horizons_s must hold {r} positive values, got {horizons}")
        self.dT = float(dT)
        self.horizons_s = horizons
        self.Q = symmetric_positive_definite("Q", Q, r)
        self.R = symmetric_positive_definite("R", R, m)
        self._A_c, self._HC = np.array(A_c, dtype=np.float64).reshape(n, n), HC
        self.F = np.empty((r, n))
        self.G = np.empty((r, m))
        for i, tau in enumerate(horizons):
            phi, gamma = transition(A_c, B_c, float(tau))
            self.F[i] = HC[i] @ phi
            self.G[i] = HC[i] @ gamma
        H_qp = self.G.T @ self.Q @ self.G + self.R
        self.H_qp = 0.5 * (H_qp + H_qp.T)  # exactly symmetric: the H that DualQP keeps
        self.K = np.linalg.solve(self.H_qp, self.G.T @ self.Q)
        self._f_gain = -self.G.T @ self.Q  # f = −GᵀQ E
        self.A_cl = self.A - self.B @ self.K @ self.F
        self.limits = limits
        self.constraints = None if limits is None else EfficientConstraints(limits, self.dT)
        self._qp = None
        if self.constraints is not None:
            self._qp = WarmQP(self.H_qp, self.constraints.M, solver, solver_options)
        self.fallback_count = 0

    def prediction_gain(self, E_c: npt.ArrayLike) -> FloatArray:
        """Return HᵢC Γ(N_pi) E_c per CV: how constant columns E_c move each CV at its horizon.

        With E_c = B_c this is G (eq. 13); with a disturbance's columns (a constant rate on
        some states) it is the disturbance's predicted effect, shape (r, k).
        """
        E = np.array(E_c, dtype=np.float64).reshape(self._A_c.shape[0], -1)
        out = np.empty((self._HC.shape[0], E.shape[1]))
        for i, tau in enumerate(self.horizons_s):
            out[i] = self._HC[i] @ transition(self._A_c, E, float(tau))[1]
        return out

    @property
    def closed_loop_eigenvalues(self) -> npt.NDArray[np.complex128]:
        """Eigenvalues of A_cl (z-plane); stable when all lie inside the unit circle."""
        return np.linalg.eigvals(self.A_cl).astype(np.complex128)

    def qp_terms(
        self,
        x_hat: npt.ArrayLike,
        setpoint: npt.ArrayLike,
        u_reconf: npt.ArrayLike | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """Return the step's linear term f and unconstrained optimum KE + u_reconf.

        With a reconfiguration term (eq. 58) the QP keeps H and shifts f by −H u_reconf, so that
        its unconstrained minimiser −H⁻¹f is KE + u_reconf and the constraints act after it.

        Returns
        -------
        f : FloatArray
            Linear term, shape (m,).
        u_unconstrained : FloatArray
            KE + u_reconf, shape (m,).
        """
        E = np.asarray(setpoint, dtype=np.float64).reshape(-1) - self.F @ np.asarray(x_hat)
        u_unc = self.K @ E
        f = self._f_gain @ E
        if u_reconf is not None:
            extra = np.asarray(u_reconf, dtype=np.float64).reshape(u_unc.shape)
            u_unc = u_unc + extra
            f = f - self.H_qp @ extra
        return f, u_unc

    def step(
        self,
        x_hat: npt.ArrayLike,
        setpoint: npt.ArrayLike,
        u_prev: npt.ArrayLike,
        u_reconf: npt.ArrayLike | None = None,
    ) -> tuple[FloatArray, StepInfo]:
        """Compute the input for one sampling instant.

        Parameters
        ----------
        x_hat : array_like
            State estimate, shape (n,).
        setpoint : array_like
            CV setpoints 𝓡, shape (r,).
        u_prev : array_like
            Input applied at the previous step, shape (m,) (for the rate limits).
        u_reconf : array_like, optional
            Reconfiguration term U − Û_f of eq. (58), added before the constraints.

        Returns
        -------
        u : FloatArray
            Input, shape (m,): finite, and within the position ∩ rate box whenever that box is
            non-empty (otherwise rate-feasible and nearest to the position box).
        info : StepInfo
            Mode, QP status, iterations and time.
        """
        f, u_unc = self.qp_terms(x_hat, setpoint, u_reconf)
        prev = np.asarray(u_prev, dtype=np.float64).reshape(u_unc.shape)
        if not all(map(math.isfinite, f.tolist())):  # e.g. a NaN estimate: hold, no QP
            self.fallback_count += 1
            return hold(prev, self.limits, self.dT, u_unc)
        if self._qp is None or self.limits is None or self.constraints is None:
            return u_unc, StepInfo(StepMode.SOLVED_UNCONSTRAINED, None, 0, 0.0, u_unc)
        gamma, is_box = self.constraints.gamma_checked(prev)
        U, res, mode = self._qp.solve(f, gamma)
        if mode is StepMode.SOLVED_UNCONSTRAINED and is_box:
            # M U ≤ γ held row by row, and with finite bounds that is the box itself (the rows
            # are ±eᵢ, γ is computed as the box's bounds): the projection would return U.
            return U, StepInfo(mode, res.status, 0, res.solve_time_s, u_unc)
        if mode is StepMode.FALLBACK:
            self.fallback_count += 1
            U = u_unc
        # Projection onto the box: the fallback itself, or removal of violations of order tol.
        u, empty = self.limits.nearest_admissible(U, prev, self.dT)
        return u, StepInfo(mode, res.status, res.iterations, res.solve_time_s, u_unc, empty)

    def reset(self) -> None:
        """Forget the warm start and the fallback count."""
        if self._qp is not None:
            self._qp.reset()
        self.fallback_count = 0
