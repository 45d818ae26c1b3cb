"""Walcott–Zak observer bank for actuator effective inputs (thesis §3.2, eq. 51–56, ERRATA).

One observer per actuator i estimates the states and the *effective* input ``U_f,i`` of that
actuator (``U_f,i = (1 + f_i) U_i`` under a loss of effectiveness f_i ∈ [−1, 0]), assuming the
other actuators deliver their commands. Offline design, all discrete time at dT:

- ``L`` from the filter DARE, ``L = A P̃ Cᵀ (C P̃ Cᵀ + R̃)⁻¹`` (eq. 56, ERRATA: P̃ is n×n), or
  supplied (the thesis's own L of §5.2.1 / §5.3 is usable as is);
- ``P`` from the discrete Lyapunov equation ``A_clᵀ P A_cl − P + Q̃ = 0``, ``A_cl = A − L C``
  (eq. 52), by ``scipy.linalg.solve_discrete_lyapunov(A_clᵀ, Q̃)`` (scipy solves
  ``a X aᴴ − X + q = 0``, so ``a = A_clᵀ``); the residual is kept;
- ``D`` (m×p) from ``D C = (P B)ᵀ`` (eq. 53): exact ``D = (P B)ᵀ`` for C = I, otherwise least
  squares with the relative residual kept in :attr:`ObserverBank.d_residual`; or supplied.

Per sample k, for every observer i, with the innovation ``e_i = C X̂_i[k] − Y[k]`` and
``d_i`` the i-th ROW of D (ERRATA (55))::

    Û_f,i[k+1] = Û_f,i[k] − 2 ε_i e_iᵀ d_i                                        (55)
    X̂_i[k+1]   = A X̂_i[k] − L e_i + b_i Û_f,i[·] + Σ_{j≠i} b_j U_j[k]              (54)

Both use the innovation of the same X̂_i[k] and Y[k]. Which Û_f,i enters (54) is the setting
``update_order``:

- ``"input_first"`` (default): the freshly updated Û_f,i[k+1] — the estimate that has already
  absorbed Y[k] propagates the state (Gauss–Seidel, like a measurement update before a time
  update). One sample less delay in the adaptive loop, so a varying effective input is tracked
  with a flatter gain, which is what the FFT ratio of eq. (57) needs. On the generic
  longitudinal model at dT = 0.05 s with the thesis's ε = (1.995, 0.018) the tracking gain
  |T_i| (:meth:`ObserverBank.effective_input_response`) is 0.98 / 0.99 at 0.625 Hz and
  0.89 / 0.96 at 1.25 Hz (throttle / elevator), against 1.08 / 1.07 and 1.30 / 1.31 for the
  other order, whose resonance biases f̂ upwards by 0.04–0.17 in simulation.
- ``"simultaneous"``: Û_f,i[k] (Jacobi, the forward-Euler reading of the continuous observer).

``others`` chooses what observer i assumes for the other actuators: ``"commanded"`` (the
thesis's bank, Σ_{j≠i} b_j U_j) or ``"estimated"`` (Σ_{j≠i} b_j Û_f,j, which makes every
observer use the same input B Û_f and the bank collapse into one joint adaptive observer).

Feedback. Observer i propagates actuator i with its adaptive estimate, not with the command, so
feeding X̂_i to a controller closes a loop through the adaptation and the separation principle
does not hold: whether a controller gain is stable with a given ``feedback`` choice must be
checked (:meth:`ObserverBank.closed_loop_matrix`). On the generic longitudinal model with an LQR
gain (Q = I, R = 100 I) observer 0 and the mean are stable for the Table 5.8 faults, observer 1
is not in the fault-free case; with R = I none of the choices is stable for every fault.

The bank is vectorised: the m state estimates are one (m, n) array, and since (54)–(55) are
linear in (X̂, Û_f, Y, U), a step is a single matrix-vector product with a matrix built offline
from the written-out update :meth:`ObserverBank.update_reference` (about 2 µs for m = 2, n = 5).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
import numpy.typing as npt
import scipy.linalg

from controllers.fdd._common import (
    FloatArray,
    as_matrix,
    as_vector,
    filter_dare,
    lyapunov_residual,
    spectral_radius,
)

UpdateOrder = Literal["input_first", "simultaneous"]
"""Which effective-input estimate propagates the states in eq. (54); see the module docstring."""

OthersInput = Literal["commanded", "estimated"]
"""What observer i assumes the other actuators deliver: their commands U_j (the thesis's bank)
or the other observers' estimates Û_f,j."""

Readout = Literal["predicted", "current"]
"""Which Û_f a step returns: the one-step prediction Û_f[k] (from measurements up to k−1) or
the current estimate that has used Y[k] too (eq. 55 applied once more with Y[k])."""

Feedback = int | Literal["mean"]
"""Which state estimate feeds the controller: observer index i, or the mean over the bank."""


class BankEstimate(NamedTuple):
    """Output of the observer bank at one sample.

    Attributes
    ----------
    x_hat
        State estimate for the controller (n,), chosen by the ``feedback`` setting.
    u_f_hat
        Estimated effective inputs Û_f (m,), deviations from trim in input units.
    """

    x_hat: FloatArray
    u_f_hat: FloatArray


class ObserverBank:
    """Bank of m Walcott–Zak observers, one per actuator (thesis eq. 51–56).

    Parameters
    ----------
    A, B, C
        Discrete model at dT (n×n, n×m, p×n), deviations from trim. ``C B`` must have full
        column rank m (the thesis's existence condition).
    epsilon
        Adaptation gains ε_i (m,), > 0, per sample.
    L
        Observer gain (n×p); computed from the DARE (eq. 56) with ``Q_w``, ``R_v`` when omitted.
        ``A − L C`` must be stable.
    Q_w, R_v
        Process- (n×n) and measurement-noise (p×p) covariances of the DARE; default identity
        (which reproduces the thesis's L of §5.2.1 to two digits on the generic model at 0.05 s).
    Q_lyap
        Q̃ of the Lyapunov equation (52) (n×n, positive definite); default identity.
    D
        Fault-output matrix (m×p); computed from ``D C = (P B)ᵀ`` when omitted.
    update_order
        ``"input_first"`` or ``"simultaneous"`` (see the module docstring).
    others
        ``"commanded"`` or ``"estimated"`` (see the module docstring).
    feedback
        Observer index i, or ``"mean"``, whose state estimate :attr:`x_hat` returns.
    x0, u_f0
        Initial estimates for the first sample: states (n,) for every observer and effective
        inputs (m,); zeros if omitted.

    Raises
    ------
    ValueError
        On shape errors, ``rank(C B) < m``, an unstable ``A − L C``, non-positive ε, or a P that
        is not positive definite.

    Attributes
    ----------
    L, A_cl, P, D
        Observer gain, ``A − L C``, Lyapunov solution and fault-output matrix.
    P_dare, dare_residual
        DARE solution and its relative residual (``None`` when L was supplied).
    lyapunov_residual
        Relative residual of eq. (52) at P.
    d_residual
        ‖D C − (P B)ᵀ‖_F / ‖P B‖_F (0 up to rounding for C = I and a computed D; informative
        for a supplied D).
    """

    def __init__(
        self,
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        C: npt.ArrayLike,
        epsilon: npt.ArrayLike,
        *,
        L: npt.ArrayLike | None = None,
        Q_w: npt.ArrayLike | None = None,
        R_v: npt.ArrayLike | None = None,
        Q_lyap: npt.ArrayLike | None = None,
        D: npt.ArrayLike | None = None,
        update_order: UpdateOrder = "input_first",
        others: OthersInput = "commanded",
        feedback: Feedback = "mean",
        x0: npt.ArrayLike | None = None,
        u_f0: npt.ArrayLike | None = None,
        readout: Readout = "predicted",
    ) -> None:
        if readout not in ("predicted", "current"):
            raise ValueError(f"readout must be 'predicted' or 'current', got {readout!r}")
        self.readout: Readout = readout
        A_ = as_matrix(A, "A", (None, None))
        n = A_.shape[0]
        B_ = as_matrix(B, "B", (n, None))
        C_ = as_matrix(C, "C", (None, n))
        m, p = B_.shape[1], C_.shape[0]
        self.n, self.m, self.p = n, m, p
        self.A, self.B, self.C = A_, B_, C_
        rank_cb = int(np.linalg.matrix_rank(C_ @ B_))
        if rank_cb < m:
            raise ValueError(f"rank(C B) = {rank_cb}, needs m = {m}: the actuators' effects "
                             "cannot be told apart in the outputs")
        eps = as_vector(epsilon, "epsilon", m)
        if np.any(eps <= 0.0):
            raise ValueError(f"epsilon must be > 0, got {eps.tolist()}")
        self.epsilon = eps
        if update_order not in ("input_first", "simultaneous"):
            raise ValueError(f"update_order must be 'input_first' or 'simultaneous', "
                             f"got {update_order!r}")
        self.update_order: UpdateOrder = update_order
        if not (feedback == "mean" or (isinstance(feedback, int) and 0 <= feedback < m)):
            raise ValueError(f"feedback must be 'mean' or an observer index < {m}, "
                             f"got {feedback!r}")
        self.feedback: Feedback = feedback

        if L is None:
            dare = filter_dare(
                A_, C_,
                np.eye(n) if Q_w is None else as_matrix(Q_w, "Q_w", (n, n)),
                np.eye(p) if R_v is None else as_matrix(R_v, "R_v", (p, p)))
            self.L: FloatArray = dare.L
            self.P_dare: FloatArray | None = dare.P
            self.dare_residual: float | None = dare.residual
        else:
            self.L = as_matrix(L, "L", (n, p))
            self.P_dare, self.dare_residual = None, None
        self.A_cl = A_ - self.L @ C_
        rho = spectral_radius(self.A_cl)
        if rho >= 1.0:
            raise ValueError(f"A − L C is not stable (spectral radius {rho:.6g} ≥ 1)")
        Qt = np.eye(n) if Q_lyap is None else as_matrix(Q_lyap, "Q_lyap", (n, n))
        P = scipy.linalg.solve_discrete_lyapunov(self.A_cl.T, Qt)
        self.P = 0.5 * (P + P.T)
        if np.min(np.linalg.eigvalsh(self.P)) <= 0.0:
            raise ValueError("the Lyapunov solution P is not positive definite (Q_lyap > 0?)")
        self.lyapunov_residual = lyapunov_residual(self.A_cl, self.P, Qt)
        PB_T = (self.P @ B_).T
        if D is None:
            if p == n and np.array_equal(C_, np.eye(n)):
                self.D: FloatArray = PB_T.copy()
            else:
                self.D = np.linalg.lstsq(C_.T, PB_T.T, rcond=None)[0].T
        else:
            self.D = as_matrix(D, "D", (m, p))
        self.d_residual = float(np.linalg.norm(self.D @ C_ - PB_T) / np.linalg.norm(PB_T))

        # Matrices of the readable update (row form: one row per observer).
        self._Acl_T = np.ascontiguousarray(self.A_cl.T)
        self._G = self.D @ C_  # row i: Cᵀ d_i, so e_iᵀ d_i = X̂_i·G_i − y·d_i
        self._B_T = np.ascontiguousarray(B_.T)
        self._two_eps = 2.0 * eps
        self._input_first = update_order == "input_first"
        if others not in ("commanded", "estimated"):
            raise ValueError(f"others must be 'commanded' or 'estimated', got {others!r}")
        self.others: OthersInput = others
        self._others_estimated = others == "estimated"
        # The recursion is linear in (X̂, Û_f, y, u): the hot path is one matrix-vector product
        # on z = [vec(X̂) (m·n, row-major), Û_f (m), y (p), u (m)], with the matrix built by
        # applying the readable update to unit vectors (so the two cannot disagree).
        self._ns = m * n + m
        self._fused = self._build_fused()
        self._x_select = (np.tile(np.eye(n), (1, m)) / m if feedback == "mean"
                          else np.kron(np.eye(m)[feedback], np.eye(n)))
        self._x0 = np.zeros(n) if x0 is None else as_vector(x0, "x0", n)
        self._u_f0 = np.zeros(m) if u_f0 is None else as_vector(u_f0, "u_f0", m)
        self.reset()

    # ------------------------------------------------------------------ estimates
    @property
    def x_hats(self) -> FloatArray:
        """All state estimates X̂_i (m, n), one row per observer."""
        return self._z[: self.m * self.n].reshape(self.m, self.n).copy()

    @property
    def u_f_hat(self) -> FloatArray:
        """Estimated effective inputs Û_f (m,)."""
        return self._z[self.m * self.n: self._ns].copy()

    @property
    def x_hat(self) -> FloatArray:
        """The state estimate selected by ``feedback`` (n,)."""
        return self._x_select @ self._z[: self.m * self.n]

    def reset(self) -> None:
        """Return to the initial estimates; the next :meth:`step` is a first call."""
        self._z = np.zeros(self._ns + self.p + self.m)
        self._z[: self.m * self.n] = np.tile(self._x0, self.m)
        self._z[self.m * self.n: self._ns] = self._u_f0
        self._y_prev: FloatArray | None = None

    # ------------------------------------------------------------------ recursion
    def update_reference(self, X: FloatArray, U_f: FloatArray, y: FloatArray,
                         u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Return eq. (54)–(55) for all observers, written out (the definition of the update).

        Parameters
        ----------
        X
            State estimates X̂_i[k] (m, n), one row per observer.
        U_f
            Effective-input estimates Û_f,i[k] (m,).
        y
            Measurement Y[k] (p,), deviations from trim.
        u
            Commanded input U[k] (m,) applied from sample k to k+1, deviation from trim.

        Returns
        -------
        tuple of FloatArray
            X̂[k+1] (m, n) and Û_f[k+1] (m,).
        """
        # e_iᵀ d_i for every i at once: (C X̂_i − y)·d_i = X̂_i·(Cᵀ d_i) − y·d_i.
        innovation_d = (X * self._G).sum(axis=1) - self.D @ y
        U_f_next = U_f - self._two_eps * innovation_d
        U_used = U_f_next if self._input_first else U_f
        # A X̂_i − L(C X̂_i − y) + b_i Û_i + Σ_{j≠i} b_j U_j = A_cl X̂_i + L y + B U + b_i(Û_i − U_i)
        if self._others_estimated:
            # Σ_{j≠i} b_j Û_f,j: every observer uses the whole estimated effective input.
            X_next = X @ self._Acl_T + (self.L @ y + self.B @ U_used)[None, :]
            return X_next, U_f_next
        X_next = X @ self._Acl_T + (self.L @ y + self.B @ u) + (U_used - u)[:, None] * self._B_T
        return X_next, U_f_next

    def update(self, y: FloatArray, u: FloatArray) -> None:
        """Advance every observer from sample k to k+1 (eq. 54–55), the fast way.

        Equal to :meth:`update_reference` (one fused matrix-vector product).

        Parameters
        ----------
        y
            Measurement Y[k] (p,), float array, deviations from trim (not checked: hot path).
        u
            Commanded input U[k] (m,) applied from sample k to k+1, deviation from trim.
        """
        z, ns = self._z, self._ns
        z[ns: ns + self.p] = y
        z[ns + self.p:] = u
        z[:ns] = self._fused @ z

    def _build_fused(self) -> FloatArray:
        """Return the matrix of the update on z = [vec(X̂), Û_f, y, u] ((m·n + m) × len(z))."""
        m, n, p = self.m, self.n, self.p
        size = self._ns + p + m
        fused = np.empty((self._ns, size))
        for j, unit in enumerate(np.eye(size)):
            X, U_f = unit[: m * n].reshape(m, n), unit[m * n: self._ns]
            y, u = unit[self._ns: self._ns + p], unit[self._ns + p:]
            X_next, U_f_next = self.update_reference(X, U_f, y, u)
            fused[:, j] = np.concatenate([X_next.ravel(), U_f_next])
        return fused

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> BankEstimate:
        """Run one controller step.

        The bank is a one-step predictor (eq. 54): the estimate for sample k uses the
        measurements up to k−1 (with ``readout="current"`` the returned Û_f also uses Y[k]).
        This call therefore runs :meth:`update` with the *stored* measurement of the previous
        call and ``u_prev``, and stores ``y`` for the next call.

        Parameters
        ----------
        y
            Measurement Y[k] (p,) taken at this sample, deviations from trim.
        u_prev
            Input U[k−1] (m,) applied since the previous sample, deviation from trim. Ignored on
            the first call after construction or :meth:`reset` (the estimate is then x0, u_f0).

        Returns
        -------
        BankEstimate
            x̂[k] for the controller and Û_f.
        """
        if self._y_prev is not None:
            self.update(self._y_prev, np.asarray(u_prev, dtype=float))
        y_now = np.array(y, dtype=float)
        self._y_prev = y_now
        u_f = self._z[self.m * self.n: self._ns].copy()
        if self.readout == "current":
            u_f = self.current_u_f(y_now)
        return BankEstimate(self.x_hat, u_f)

    def current_u_f(self, y: FloatArray) -> FloatArray:
        """Return Û_f after eq. (55) has also used Y[k]: Û_f[k] − 2ε ⊙ (e_iᵀ d_i)[k].

        This is the effective-input update the next step makes anyway, read out one sample
        earlier: the estimate of the input applied since the previous sample, consistent with
        the measurement just taken. With eq. (58) in a closed loop the predicted read-out lags
        by a sample, which can make the reconfiguration loop unstable (a limit cycle at the
        rate limits); the current one does not.
        """
        mn = self.m * self.n
        X = self._z[:mn].reshape(self.m, self.n)
        innovation_d = (X * self._G).sum(axis=1) - self.D @ y
        return self._z[mn: self._ns] - self._two_eps * innovation_d

    # ------------------------------------------------------------------ diagnostics
    def error_matrix(self, i: int) -> FloatArray:
        """Return the error dynamics of observer i under a fault on actuator i only.

        With ``x̃ = X̂_i − x`` and ``ũ = Û_f,i − U_f,i`` for a constant effective input,
        ``[x̃; ũ][k+1] = E_i [x̃; ũ][k]`` ((n+1)×(n+1)); the adaptive observer converges iff
        ρ(E_i) < 1.
        """
        b = self.B[:, i:i + 1]
        g = self._G[i:i + 1]  # (Cᵀ d_i)ᵀ
        gain = self._two_eps[i]
        top_left = self.A_cl - gain * b @ g if self._input_first else self.A_cl
        return np.block([[top_left, b], [-gain * g, np.ones((1, 1))]])

    def effective_input_response(self, i: int, omega_rad: npt.ArrayLike) -> npt.NDArray[
            np.complex128]:
        """Return the frequency response from the true effective input U_f,i to Û_f,i.

        Under a fault on actuator i only, the estimate follows a time-varying effective input
        through a linear filter T_i(z) with T_i(1) = 1. Its gain at the excitation frequency
        biases the magnitude ratio of eq. (57) by the factor |T_i|.

        Parameters
        ----------
        i
            Actuator index.
        omega_rad
            Normalised frequencies ω = 2π f dT in radians per sample.

        Returns
        -------
        numpy.ndarray
            T_i(e^{jω}) at each ω (complex).
        """
        E = self.error_matrix(i)
        b_in = np.zeros(self.n + 1)
        b_in[: self.n] = -self.B[:, i]
        c_out = np.zeros(self.n + 1)
        c_out[-1] = 1.0
        omegas = np.atleast_1d(np.asarray(omega_rad, dtype=float))
        eye = np.eye(self.n + 1)
        return np.array([c_out @ np.linalg.solve(np.exp(1j * w) * eye - E, b_in)
                         for w in omegas])

    def bin_gains(self, fft_length: int) -> FloatArray:
        """Return |T_i| at the rfft bins of an ``fft_length`` window, (m, fft_length // 2 + 1).

        The LOE estimator can divide its magnitude ratio by these (``bin_gain``) to remove the
        bias of the adaptive loop's tracking gain at the excitation frequency; exact for a fault
        on one actuator at a time on the design model.
        """
        omega = 2.0 * np.pi * np.arange(fft_length // 2 + 1) / fft_length
        return np.array([np.abs(self.effective_input_response(i, omega)) for i in range(self.m)])

    def closed_loop_matrix(self, K: npt.ArrayLike,
                           loe: npt.ArrayLike | None = None) -> FloatArray:
        """Return the linear closed loop of plant and bank under ``u = −K x̂`` (+ exogenous).

        The bank's state estimates enter the controller through its own adaptive loop (observer
        i propagates actuator i with Û_f,i, not with U_i), so the separation principle does not
        hold: check this matrix before choosing ``feedback`` for a given controller gain.

        Parameters
        ----------
        K
            State-feedback gain (m×n) acting on :attr:`x_hat` (for an MPC, the state part of
            its unconstrained linear law).
        loe
            True LOE f of the plant (m,), ``B_f = B (I + diag f)``; zeros if omitted.

        Returns
        -------
        FloatArray
            Φ ((n + m·n + m) square) with ``[x; vec(X̂); Û_f][k+1] = Φ [x; vec(X̂); Û_f][k]``,
            in the calling convention of :meth:`step` (X̂[k] built from y[k−1] and u[k−1]); the
            loop is stable iff its spectral radius is below 1.
        """
        n, m, p, ns = self.n, self.m, self.p, self._ns
        K_ = as_matrix(K, "K", (m, n))
        f = np.zeros(m) if loe is None else as_vector(loe, "loe", m)
        gain = np.zeros((m, ns))
        gain[:, : m * n] = -K_ @ self._x_select  # u[k] = gain @ [vec(X̂); Û_f][k]
        fused = self._fused
        plant = np.hstack([self.A, self.B @ np.diag(1.0 + f) @ gain])
        bank = np.hstack([fused[:, ns: ns + p] @ self.C, fused[:, :ns] + fused[:, ns + p:] @ gain])
        return np.vstack([plant, bank])
