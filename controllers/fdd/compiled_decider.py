"""The fault decider on a compiled sample (:mod:`controllers.fdd.decider_kernel`).

:func:`compile_decider` turns a built :class:`~controllers.fdd.decision.FaultDecider` into a
:class:`CompiledFaultDecider` in place: its statistics, declarations and calibration stay the
object's own arrays (what :attr:`~FaultDecider.code`, :attr:`~FaultDecider.loe_estimate` and the
recorder read), updated by the kernel instead of replaced by numpy expressions. Its actuator
monitor, if any, is stepped as before (compiled by
:func:`controllers.fdd.compiled.compile_monitor`).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers._jit import swap_class
from controllers.fdd import decider_kernel as kernel
from controllers.fdd._common import DECISION_CODES, FloatArray
from controllers.fdd.decision import MIN_CALIBRATION_SAMPLES, Decision, FaultDecider

#: DECISION_CODES in the kernel's ``codes`` order (LOE, FLOATING, STUCK, HARD_OVER).
_CODES = np.array([DECISION_CODES[c] for c in ("loe", "floating", "stuck", "hard_over")],
                  dtype=np.int64)


class CompiledFaultDecider(FaultDecider):
    """A :class:`FaultDecider` whose ``update`` is one compiled call (same results)."""

    def reset(self) -> None:
        """Clear the statistics and the declarations; set up the kernel's settings."""
        super().reset()
        s = self.settings
        self._code = self._code.astype(np.int64)
        self._ints = np.array([0, s.every, int(s.exclusive), int(self.monitor is not None),
                               MIN_CALIBRATION_SAMPLES], dtype=np.int64)
        self._floats = np.array([s.start_s, s.calibrate_s, s.memory_s, s.window_s, s.min_loss,
                                 s.sigma_floor, s.max_residual, self.threshold])
        self._tol_c = np.ascontiguousarray(self._tol, dtype=float)
        self._watched_c = np.ascontiguousarray(self.watched, dtype=np.bool_)
        self._s_max = np.zeros(self.m)
        self._none_codes = np.zeros(self.m, dtype=np.int64)
        self._ones, self._infs, self._zeros = np.ones(self.m), np.full(self.m, np.inf), \
            np.zeros(self.m)

    def kernel_arguments(self) -> tuple[np.ndarray, ...]:
        """Return the kernel's arguments after ``monitor_code`` (valid until a reset)."""
        return (self._ints, self._floats, _CODES, self._tol_c, self._watched_c, self._S,
                self._code, self._anchor, self._known_at, self.declared_at_s, self._cal_sum,
                self._cal_n, self.measured_noise, self.unreliable, self._loe_sum, self._loe_n,
                self._loe_last, self._change_at, self._s_max)

    def update(self, t_s: float, *, gain: FloatArray, residual: FloatArray,
               held: npt.NDArray[np.bool_], mean_effective: FloatArray,
               rms_effective: FloatArray, ac_gain: FloatArray | None = None,
               ac_residual: FloatArray | None = None, loe: FloatArray | None = None,
               position: FloatArray | None = None, command: FloatArray | None = None,
               valid: bool = True) -> Decision:
        """Take one sample (see :meth:`FaultDecider.update`), compiled."""
        s = self.settings
        frozen = self._none_codes
        monitored = (self.monitor is not None and position is not None
                     and command is not None and t_s >= s.start_s - 1e-9)
        if monitored:
            assert self.monitor is not None
            frozen = np.asarray(self.monitor.update(t_s, position, command,  # type: ignore
                                                    watched=self.watched), dtype=np.int64)
        self.off_model = not valid
        k = int(self._ints[kernel.K])
        if not monitored and (k % s.every or t_s < s.start_s - 1e-9 or not valid):
            # a sample between decisions (``every``) changes nothing but the counter: the
            # statistics' max is still the last one (S changes only in the kernel's tests)
            self._ints[kernel.K] = k + 1
            return Decision(self._code.copy(), self._s_max.copy())
        if ac_gain is None or ac_residual is None:
            ac_gain, ac_residual = self._ones, self._infs
        monitor_code = (np.asarray(self.monitor.code, dtype=np.int64)
                        if self.monitor is not None else self._none_codes)
        kernel.decider_update(
            float(t_s), bool(valid), _f(gain), _f(residual), np.asarray(held, dtype=np.bool_),
            _f(mean_effective), _f(rms_effective), _f(ac_gain), _f(ac_residual),
            self._zeros if loe is None else _f(loe), loe is not None, frozen, monitored,
            monitor_code, *self.kernel_arguments())
        return Decision(self._code.copy(), self._s_max.copy())


def _f(a: FloatArray) -> FloatArray:
    return np.asarray(a, dtype=float)


def compile_decider(decider: FaultDecider) -> bool:
    """Make ``decider`` a :class:`CompiledFaultDecider` in place (only the exact class)."""
    return swap_class(decider, FaultDecider, CompiledFaultDecider)
