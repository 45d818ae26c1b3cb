"""The two MPCs on their compiled steps (:mod:`controllers.mpc.kernels`).

:func:`compile_mpc` turns a built :class:`~controllers.mpc.EfficientMPC` or
:class:`~controllers.mpc.IntegralMPC` into its compiled twin in place (the object keeps its
identity, so every wrapper holding it — the fault diagnosis, the QP recorder — now steps the
compiled code): its design, limits, QP and solver settings are the reference's, its warm start,
x̂_{k−1} and fallback count move into arrays the kernel updates. A QP recorder that has
replaced the MPC's QP (``_qp``) sends the steps back to the reference, which records every QP.
``StepInfo.solve_time_s`` is the wall time of the whole compiled step (the reference's is its
QP layer's).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import numpy.typing as npt

from controllers._jit import blas_layout
from controllers.mpc import kernels as kernel
from controllers.mpc.constraints import ActuatorLimits
from controllers.mpc.efficient import EfficientMPC
from controllers.mpc.integral import IntegralMPC
from controllers.mpc.step import StepInfo, StepMode, WarmQP
from controllers.qp import _common
from controllers.qp.dual import _BAD_DATA
from controllers.qp.types import FloatArray

_MODES = (StepMode.SOLVED_UNCONSTRAINED, StepMode.SOLVED_QP, StepMode.FALLBACK)


def step_info(mode: int, code: int, iterations: int, elapsed_s: float, u_unc: FloatArray,
              empty: int) -> StepInfo:
    """Return the ``StepInfo`` of a compiled MPC step's codes (``kernels``' ``out``).

    ``code`` −1: no QP was solved (the non-finite hold), the step then reports no status and
    no solve time; ``u_unc`` is copied.
    """
    status = None if code == -1 else _common.STATUS[code]
    return StepInfo(_MODES[mode], status, iterations, 0.0 if status is None else elapsed_s,
                    u_unc.copy(), bool(empty))


class _Workspace:
    """The arrays both compiled MPC steps share (a mixin; see :func:`compile_mpc`)."""

    limits: ActuatorLimits | None
    constraints: Any
    B: FloatArray
    H_qp: FloatArray
    dT: float
    fallback_count: int

    def _attach(self, warm: WarmQP, data: FloatArray) -> None:
        """Allocate the kernel's arrays (called by :func:`compile_mpc`)."""
        assert self.limits is not None and self.constraints is not None
        m, k, n_moves = self.B.shape[1], self.constraints.M.shape[0], self.H_qp.shape[0]
        self._warm_qp = warm
        self._data = data
        self._index = warm.dual._index
        self._gamma_base = blas_layout(self.constraints._base)
        self._pos_min = np.ascontiguousarray(self.limits.position_min, dtype=float)
        self._pos_max = np.ascontiguousarray(self.limits.position_max, dtype=float)
        d_lo, d_hi = self.limits.rate_per_step(self.dT)
        self._d_lo = np.ascontiguousarray(d_lo, dtype=float)
        self._d_hi = np.ascontiguousarray(d_hi, dtype=float)
        self._lam_prev, self._lam, self._gamma = np.zeros(k), np.zeros(k), np.zeros(k)
        self._U = np.zeros(n_moves)
        self._u_unc, self._u_out, self._none = np.zeros(m), np.zeros(m), np.zeros(m)
        self._state = np.zeros(3, dtype=np.int64)
        self._out = np.zeros(4, dtype=np.int64)
        self._prepare()

    def _prepare(self) -> None:
        """Keep the design's own matrices in the layout the kernel takes (per MPC)."""
        raise NotImplementedError

    def reset(self) -> None:
        """Forget the warm start (and x̂_{k−1}) and the fallback count: the reference's reset."""
        super().reset()  # type: ignore[misc]
        self._state[:] = 0

    def _result(self, elapsed_s: float) -> tuple[FloatArray, StepInfo]:
        """Return the kernel's input and its StepInfo (raise on refused QP data)."""
        return self._u_out.copy(), self._info(elapsed_s)

    def _info(self, elapsed_s: float) -> StepInfo:
        """Return the kernel's StepInfo (raise on refused QP data)."""
        out = self._out.tolist()  # one conversion for the four codes
        code = out[kernel.CODE]
        if code < -1:
            raise ValueError(_BAD_DATA[code])
        self.fallback_count = int(self._state[kernel.FALLBACKS])
        return step_info(out[kernel.MODE], code, out[kernel.ITERATIONS], elapsed_s,
                         self._u_unc, out[kernel.EMPTY])


class CompiledEfficientMPC(_Workspace, EfficientMPC):
    """An :class:`EfficientMPC` whose ``step`` is one compiled call (see the module)."""

    def _prepare(self) -> None:
        """Keep the design's matrices contiguous for the kernel."""
        self._F = blas_layout(self.F)
        self._K = blas_layout(self.K)
        self._f_gain_c = blas_layout(self._f_gain)
        self._H_c = blas_layout(self.H_qp)

    def kernel_arguments(self) -> tuple[np.ndarray, ...]:
        """Return the kernel's arguments after ``has_reconf``."""
        return (self._F, self._K, self._f_gain_c, self._H_c, self._gamma_base, self._pos_min,
                self._pos_max, self._d_lo, self._d_hi, self._data, self._index, self._lam_prev,
                self._lam, self._gamma, self._U, self._u_unc, self._u_out, self._state,
                self._out)

    def step(self, x_hat: npt.ArrayLike, setpoint: npt.ArrayLike, u_prev: npt.ArrayLike,
             u_reconf: npt.ArrayLike | None = None) -> tuple[FloatArray, StepInfo]:
        """Compute the input for one sampling instant (see :meth:`EfficientMPC.step`)."""
        if self._qp is not self._warm_qp:  # a QP recorder: the reference records every QP
            return super().step(x_hat, setpoint, u_prev, u_reconf)
        m = self._u_unc.size
        t0 = time.perf_counter()
        shifted = u_reconf is not None
        kernel.efficient_step(
            np.asarray(x_hat, dtype=np.float64), np.asarray(setpoint, dtype=np.float64).reshape(-1),
            np.asarray(u_prev, dtype=np.float64).reshape(m),
            np.asarray(u_reconf, dtype=np.float64).reshape(m) if shifted else self._none,
            shifted, *self.kernel_arguments())
        return self._result(time.perf_counter() - t0)


class CompiledIntegralMPC(_Workspace, IntegralMPC):
    """An :class:`IntegralMPC` whose ``step`` is one compiled call (see the module)."""

    def _prepare(self) -> None:
        """Keep the design's matrices contiguous for the kernel."""
        self._HC_c = blas_layout(self.HC)
        self._F_z = blas_layout(self.F_z)
        self._neg_GtQ = blas_layout(-self._GtQ)  # the reference's f = (−GᵀQ̄) Ē, its layout
        self._K_bar = blas_layout(self.K_bar)
        self._x_prev_c = np.zeros(self.A.shape[0])

    def kernel_arguments(self) -> tuple[np.ndarray, ...]:
        """Return the kernel's arguments after ``u_prev``."""
        return (self._HC_c, self._F_z, self._neg_GtQ, self._K_bar, self._gamma_base,
                self._pos_min, self._pos_max, self._d_lo, self._d_hi, self._data, self._index,
                self._lam_prev, self._lam, self._gamma, self._U, self._x_prev_c, self._u_unc,
                self._u_out, self._state, self._out)

    def step(self, x_hat: npt.ArrayLike, setpoint: npt.ArrayLike, u_prev: npt.ArrayLike
             ) -> tuple[FloatArray, StepInfo]:
        """Compute the input u_prev + ΔU₁ (see :meth:`IntegralMPC.step`)."""
        if self._qp is not self._warm_qp:  # a QP recorder: the reference records every QP
            return super().step(x_hat, setpoint, u_prev)
        m = self._u_unc.size
        t0 = time.perf_counter()
        kernel.integral_step(
            np.asarray(x_hat, dtype=np.float64).reshape(self.A.shape[0]),
            np.ascontiguousarray(setpoint, dtype=np.float64).reshape(-1),
            np.asarray(u_prev, dtype=np.float64).reshape(m), *self.kernel_arguments())
        return self._result(time.perf_counter() - t0)


def compile_mpc(mpc: EfficientMPC | IntegralMPC) -> bool:
    """Make ``mpc`` its compiled twin in place; False if it has no compiled QP.

    An MPC without constraints, or whose solver has no compiled kernel (numba absent or
    disabled), stays the reference.
    """
    warm = getattr(mpc, "_qp", None)
    twins: dict[type, type] = {EfficientMPC: CompiledEfficientMPC,
                               IntegralMPC: CompiledIntegralMPC}
    twin = twins.get(type(mpc))
    if twin is None or not isinstance(warm, WarmQP) or mpc.limits is None \
            or mpc.constraints is None:
        return False
    data = warm.dual._data_for(warm.solver.solve_dual, warm.options)
    if data is None:
        return False
    mpc.__class__ = twin
    assert isinstance(mpc, CompiledEfficientMPC | CompiledIntegralMPC)
    mpc._attach(warm, data)
    mpc.reset()
    return True

