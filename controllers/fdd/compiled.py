"""The observer-bank estimator and the actuator monitor on compiled steps.

*The bank* (:mod:`controllers.fdd.bank_kernel`).
:class:`CompiledBankEstimator` is an :class:`~controllers.fdd.ObserverBankEstimator` whose
``step`` is one call of the compiled kernel on arrays it owns, built from the same bank and LOE
estimator (their designs, settings and reset values are the reference's). After a step that
evaluated the window the LOE estimator's attributes (``gain``, ``noise``, ``confidence``, ...)
hold the new results — they are the kernel's own arrays, written in place —, so every reader —
the fault decider, the recorder — sees what it sees on the reference; between evaluations
nothing changes there, as on the reference.

*The monitor* (:mod:`controllers.fdd.monitor_kernel`). :func:`compile_monitor` turns a built
:class:`~controllers.fdd.actuator_monitor.ActuatorMonitor` into a :class:`CompiledActuatorMonitor`
in place (the decider holding it steps the compiled code); its statistics stay the object's own
arrays, updated by the kernel.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers._jit import blas_layout, swap_class
from controllers.fdd import bank_kernel as kernel
from controllers.fdd import monitor_kernel
from controllers.fdd._common import FloatArray
from controllers.fdd.actuator_monitor import HARD_OVER, STUCK, ActuatorMonitor
from controllers.fdd.estimator import FaultEstimate, ObserverBankEstimator

#: The LOE estimator's attributes the window fit sets, in the rows of the kernel's ``fit_out``.
FIT_ROWS = ("gain", "residual", "noise", "ac_gain", "ac_noise", "rms_effective",
            "mean_effective", "confidence")


class CompiledBankEstimator(ObserverBankEstimator):
    """The observer bank + LOE estimate of ``reference``, stepped by the compiled kernel.

    Parameters
    ----------
    reference
        The numpy estimator whose bank and LOE estimator (designs and settings) are used. The
        twin shares them (it resets them and writes the LOE estimator's results): step the twin,
        not the reference, from then on.

    Notes
    -----
    The LOE estimator's ``fit_window`` and ``max_residual`` are read at :meth:`reset` (the
    scenario builder sets them after construction; the loop resets before flying).
    """

    def __init__(self, reference: ObserverBankEstimator) -> None:
        bank, loe = reference.bank, reference.loe
        super().__init__(bank, loe, reference.input_offset)
        self._lag = reference._lag
        if self._lag is not None:
            self._history = reference._history.copy()
        b, est = bank, loe  # short names for the settings below
        self._ints = np.array([b.m, b.n, b.p, est._ring, est._raw_length, est.lag_samples,
                               est.update_every, est._first_bin, 0,
                               int(b.readout == "current"), int(self._lag is not None)],
                              dtype=np.int64)
        self._floats = np.zeros(1)
        self._fused = blas_layout(b._fused)
        self._G = blas_layout(b._G)
        self._D = blas_layout(b.D)
        self._x_select = blas_layout(b._x_select)
        m = b.m
        if self._lag is not None:
            self._lag_whole = np.ascontiguousarray(self._lag[0], dtype=np.int64)
            self._lag_frac = np.ascontiguousarray(self._lag[1], dtype=float)
        else:
            self._lag_whole, self._lag_frac = np.zeros(m, np.int64), np.zeros(m)
            self._history = np.zeros((2, m))
        self._transform = blas_layout(est._transform)
        self._average = blas_layout(est._average)
        self._scale_sq = np.array(est._scale_sq)
        self._inv_gain_sq = np.array(est._inv_gain_sq)
        self._threshold_sq = np.array(est._threshold_sq)
        self._min_amplitude = np.ascontiguousarray(est.min_amplitude, dtype=float)
        self.reset()

    def reset(self) -> None:
        """Reset the bank and the LOE estimator, and the kernel's arrays from them."""
        super().reset()
        bank, loe = self.bank, self.loe
        m = bank.m
        self._ints[kernel.FIT] = int(loe.fit_window)
        self._floats[0] = loe.max_residual
        self._state = np.array([1, 0, loe._pos, loe._count, 0], dtype=np.int64)
        self._z = bank._z.copy()
        self._y_prev = np.zeros(bank.p)
        self._buf = loe._buf.copy()
        self._loe = loe._loe.copy()
        self._held = loe._held.copy()
        self._dominant = np.zeros(m, dtype=np.int64)
        self._amplitude = loe.amplitude.copy()
        self._filtered = loe.filtered.copy()
        self._fit_out = np.array([getattr(loe, name) for name in FIT_ROWS], dtype=float)
        self._reason = loe.reason.astype(np.int64)
        self._x_hat = np.zeros(bank.n)
        self._u_f = np.zeros(m)
        self._work = np.zeros((2, m))
        if self._lag is not None:
            self._history[:] = 0.0
        self._share()

    def _share(self) -> None:
        """Make the LOE estimator's window results the kernel's own arrays.

        The kernel writes them in place when it evaluates a window, and only then, as the
        reference's ``_evaluate`` does, so every reader sees what it sees on the reference
        without a copy at each evaluation (readers take them fresh at every step).
        """
        loe = self.loe
        loe._loe, loe._held, loe.dominant_bin = self._loe, self._held, self._dominant
        loe.amplitude, loe.filtered = self._amplitude, self._filtered
        if loe.fit_window:
            for name, row in zip(FIT_ROWS, self._fit_out, strict=True):
                setattr(loe, name, row)
            loe.reason = self._reason

    def kernel_arguments(self) -> tuple[np.ndarray, ...]:
        """Return the kernel's arguments after ``y`` and ``u_prev`` (valid until a reset)."""
        return (self._state, self._ints, self._floats, self._z, self._fused, self._y_prev,
                self._G, self._D, self.bank._two_eps, self._x_select, self.input_offset,
                self._lag_whole, self._lag_frac, self._history, self._buf, self._transform,
                self._average, self._scale_sq, self._inv_gain_sq, self._threshold_sq,
                self._min_amplitude, self._loe, self._held, self._dominant, self._amplitude,
                self._filtered, self._fit_out, self._reason, self._x_hat, self._u_f,
                self._work)

    def step(self, y: npt.ArrayLike, u_prev: npt.ArrayLike) -> FaultEstimate:
        """Run one controller step (see :class:`ObserverBankEstimator`), compiled."""
        kernel.estimator_step(np.asarray(y, dtype=float), np.asarray(u_prev, dtype=float),
                              *self.kernel_arguments())
        conf = self.loe.confidence.copy()
        return FaultEstimate(self._x_hat.copy(), self._loe.copy(), self._held.copy(),
                             self._u_f.copy(), conf)


class CompiledActuatorMonitor(ActuatorMonitor):
    """An :class:`ActuatorMonitor` whose ``update`` is one compiled call."""

    def reset(self) -> None:
        """Clear the statistics and the declarations."""
        super().reset()
        m = self.shift.size
        self._last_p, self._last_u = np.zeros(m), np.zeros(m)
        self._has_last = np.zeros(1, dtype=np.int64)
        self._all = np.ones(m, dtype=np.bool_)
        self._code = self._code.astype(np.int64)

    def update(self, t_s: float, position: FloatArray, command: FloatArray,
               watched: npt.NDArray[np.bool_] | None = None) -> npt.NDArray[np.int_]:
        """Take one sample and return the codes (see :meth:`ActuatorMonitor.update`)."""
        monitor_kernel.monitor_update(
            float(t_s), np.asarray(position, dtype=float), np.asarray(command, dtype=float),
            self._all if watched is None else np.asarray(watched, dtype=np.bool_), self.shift,
            self.sigma, self.moved, float(self.threshold), self._alpha, STUCK, HARD_OVER,
            self._S, self._anchor, self._mean, self._code, self.declared_at_s, self._last_p,
            self._last_u, self._has_last, self._following)
        return self._code.copy()


def compile_monitor(monitor: ActuatorMonitor) -> bool:
    """Make ``monitor`` a :class:`CompiledActuatorMonitor` in place (only the exact class)."""
    return swap_class(monitor, ActuatorMonitor, CompiledActuatorMonitor)
