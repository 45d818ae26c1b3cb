"""The efficient MPC on the compiled step (:mod:`controllers.mpc.efficient_kernel`).

:func:`compile_efficient` turns a built :class:`~controllers.mpc.EfficientMPC` into a
:class:`CompiledEfficientMPC` in place (the object keeps its identity, so every wrapper holding
it — the fault diagnosis, the QP recorder — now steps the compiled code): its design, limits,
QP and solver settings are the reference's, its warm start and fallback count move into arrays
the kernel updates. A QP recorder that has replaced the MPC's QP (``_qp``) sends the steps back
to the reference, which records every QP.
"""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt

from controllers.mpc import efficient_kernel as kernel
from controllers.mpc.efficient import EfficientMPC
from controllers.mpc.step import StepInfo, StepMode, WarmQP
from controllers.qp import _common
from controllers.qp.dual import _BAD_DATA
from controllers.qp.types import FloatArray

_MODES = (StepMode.SOLVED_UNCONSTRAINED, StepMode.SOLVED_QP, StepMode.FALLBACK)


class CompiledEfficientMPC(EfficientMPC):
    """An :class:`EfficientMPC` whose ``step`` is one compiled call (see the module)."""

    _warm_qp: WarmQP

    def _attach(self, warm: WarmQP, data: FloatArray) -> None:
        """Allocate the kernel's arrays for this MPC (called by :func:`compile_efficient`)."""
        assert self.limits is not None and self.constraints is not None
        m = self.B.shape[1]
        k = self.constraints.M.shape[0]
        self._warm_qp = warm
        self._data = data
        self._index = warm.dual._index
        self._gamma_base = np.ascontiguousarray(self.constraints._base)
        self._pos_min = np.ascontiguousarray(self.limits.position_min, dtype=float)
        self._pos_max = np.ascontiguousarray(self.limits.position_max, dtype=float)
        d_lo, d_hi = self.limits.rate_per_step(self.dT)
        self._d_lo = np.ascontiguousarray(d_lo, dtype=float)
        self._d_hi = np.ascontiguousarray(d_hi, dtype=float)
        self._F = np.ascontiguousarray(self.F)
        self._K = np.ascontiguousarray(self.K)
        self._f_gain_c = np.ascontiguousarray(self._f_gain)
        self._H_c = np.ascontiguousarray(self.H_qp)
        self._lam_prev = np.zeros(k)
        self._lam = np.zeros(k)
        self._gamma = np.zeros(k)
        self._U = np.zeros(m)
        self._u_unc = np.zeros(m)
        self._u_out = np.zeros(m)
        self._none = np.zeros(m)
        self._state = np.zeros(2, dtype=np.int64)
        self._out = np.zeros(4, dtype=np.int64)

    def step(self, x_hat: npt.ArrayLike, setpoint: npt.ArrayLike, u_prev: npt.ArrayLike,
             u_reconf: npt.ArrayLike | None = None) -> tuple[FloatArray, StepInfo]:
        """Compute the input for one sampling instant (see :meth:`EfficientMPC.step`).

        ``StepInfo.solve_time_s`` is the wall time of the whole compiled step (the reference's
        is its QP layer's).
        """
        if self._qp is not self._warm_qp:  # a QP recorder: the reference records every QP
            return super().step(x_hat, setpoint, u_prev, u_reconf)
        m = self._u_unc.size
        t0 = time.perf_counter()
        shifted = u_reconf is not None
        kernel.efficient_step(
            np.asarray(x_hat, dtype=np.float64), np.asarray(setpoint, dtype=np.float64).reshape(-1),
            np.asarray(u_prev, dtype=np.float64).reshape(m),
            np.asarray(u_reconf, dtype=np.float64).reshape(m) if shifted else self._none,
            shifted, self._F, self._K, self._f_gain_c, self._H_c, self._gamma_base,
            self._pos_min, self._pos_max, self._d_lo, self._d_hi, self._data, self._index,
            self._lam_prev, self._lam, self._gamma, self._U, self._u_unc, self._u_out,
            self._state, self._out)
        elapsed = time.perf_counter() - t0
        code = int(self._out[kernel.CODE])
        if code < -1:
            raise ValueError(_BAD_DATA[code])
        self.fallback_count = int(self._state[kernel.FALLBACKS])
        status = None if code == -1 else _common.STATUS[code]
        info = StepInfo(_MODES[int(self._out[kernel.MODE])], status,
                        int(self._out[kernel.ITERATIONS]), 0.0 if status is None else elapsed,
                        self._u_unc.copy(), bool(self._out[kernel.EMPTY]))
        return self._u_out.copy(), info

    def reset(self) -> None:
        """Forget the warm start and the fallback count."""
        super().reset()
        self._state[:] = 0


def compile_efficient(mpc: EfficientMPC) -> bool:
    """Make ``mpc`` a :class:`CompiledEfficientMPC` in place; False if it has no compiled QP.

    An MPC without constraints, or whose solver has no compiled kernel (numba absent or
    disabled), stays the reference.
    """
    warm = getattr(mpc, "_qp", None)
    if type(mpc) is not EfficientMPC or not isinstance(warm, WarmQP) or mpc.limits is None:
        return False
    data = warm.dual._data_for(warm.solver.solve_dual, warm.options)
    if data is None:
        return False
    mpc.__class__ = CompiledEfficientMPC
    assert isinstance(mpc, CompiledEfficientMPC)
    mpc._attach(warm, data)
    mpc.reset()
    return True
