"""The steady-state Kalman filter on the compiled step (:mod:`.kalman_kernel`).

:func:`compile_kalman` turns a built :class:`SteadyStateKalmanFilter` into a
:class:`CompiledKalmanFilter` in place (the loop law holding it steps the compiled code); its
design is the reference's, its state ẑ stays the object's own array, updated by the kernel.
Bad input raises the reference's ValueError, with nothing changed.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers._jit import blas_layout
from controllers.estimation import kalman_kernel as kernel
from controllers.estimation.kalman import KalmanEstimate, SteadyStateKalmanFilter


class CompiledKalmanFilter(SteadyStateKalmanFilter):
    """A :class:`SteadyStateKalmanFilter` whose ``step`` is one compiled call."""

    def _prepare(self) -> None:
        """Keep the design's matrices contiguous and allocate the step's arrays."""
        self._A_c = blas_layout(self.A_aug)
        self._B_c = blas_layout(self.B_aug)
        self._C_c = blas_layout(self.C_aug)
        self._M_c = blas_layout(self.M)
        self._S_inv_c = blas_layout(self._S_inv)
        self._wrap_c = (np.zeros(self.p, dtype=np.bool_) if self._wrap is None
                        else blas_layout(self._wrap))
        self._first_c = np.ones(1, dtype=np.int64)
        self._nis_c = np.zeros(1)

    def reset(self) -> None:
        """Return to the prior ẑ = 0 (trim); the next :meth:`step` is a first call."""
        super().reset()
        if hasattr(self, "_first_c"):
            self._first_c[0] = 1

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> KalmanEstimate:
        """Run one sample (see :meth:`SteadyStateKalmanFilter.step`), compiled."""
        y_ = np.asarray(y, dtype=float).reshape(-1)
        u_ = np.asarray(u_prev, dtype=float).reshape(-1)
        if y_.size != self.p:
            raise ValueError(f"y has {y_.size} entries, expected {self.p}")
        if u_.size != self.m and self._first_c[0] == 0:
            raise ValueError(f"u_prev has {u_.size} entries, expected {self.m}")
        e = np.empty(self.p)
        code = kernel.kalman_step(y_, u_, self._first_c, self._z, self._A_c, self._B_c,
                                  self._C_c, self._M_c, self._S_inv_c, self._wrap_c,
                                  self._wrap is not None, e, self._nis_c)
        if code == kernel.BAD_Y:
            raise ValueError("y has non-finite entries")
        if code == kernel.BAD_U:
            raise ValueError("u_prev has non-finite entries")
        self._first = False
        return KalmanEstimate(self.x_hat, self.d_hat, e, float(self._nis_c[0]))


def compile_kalman(kalman: SteadyStateKalmanFilter) -> bool:
    """Make ``kalman`` a :class:`CompiledKalmanFilter` in place (only the exact class)."""
    if type(kalman) is not SteadyStateKalmanFilter:
        return False
    kalman.__class__ = CompiledKalmanFilter
    assert isinstance(kalman, CompiledKalmanFilter)
    kalman._prepare()
    kalman.reset()
    return True
