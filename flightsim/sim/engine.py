"""Which implementation steps a run's loops: the numpy reference or the compiled kernels.

``engine: compiled`` (the default) swaps, after a controller is built, every part that has a
compiled twin for that twin; ``engine: reference`` flies the numpy classes, the definition the
tests compare the compiled parts against (equal time histories to 1e-9). The parts compiled so
far are listed in :data:`COMPILED_PARTS`; a part without a twin runs its reference in both. A run
with any compiled part also does its bookkeeping (the actuator clip and the run's counts) in
:mod:`flightsim.sim.tally_kernel`.

A diagnosed MPC loop whose parts are all compiled is then stepped by one compiled call
(``<loop>.loop_step``, :mod:`flightsim.sim.fused`).

The one-off cost of the kernels — numba compiling them, or loading them from its cache in the
user cache folder (:func:`controllers._jit.user_cache_base`) — is paid by :func:`warm_up` before
the flight and reported apart from the per-step cost (``engine.compile_s`` in summary.json).
"""

from __future__ import annotations

import enum
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from controllers.mpc import EfficientMPC, IntegralMPC


class Engine(enum.Enum):
    """The implementation of a run's loop steps."""

    COMPILED = "compiled"
    REFERENCE = "reference"


#: The parts that have a compiled twin (what ``engine: compiled`` changes).
COMPILED_PARTS = ("observer_bank", "actuator_monitor", "fault_decider", "kalman",
                  "efficient_mpc", "integral_mpc", "loop_step")


@dataclass(frozen=True)
class EngineReport:
    """How a run's loops were stepped: summary.json's ``engine``.

    Attributes
    ----------
    name
        ``"compiled"`` or ``"reference"``.
    parts
        The parts stepped by a compiled kernel, ``<loop>.<part>`` (empty on the reference).
    compile_s
        Wall time this run spent compiling the kernels or loading them from the cache, s (0
        when an earlier run of the same process had: a process pays it once).
    """

    name: str
    parts: tuple[str, ...] = ()
    compile_s: float = 0.0

    def to_json(self) -> dict[str, object]:
        """Return the summary.json mapping."""
        return {"name": self.name, "parts": list(self.parts), "compile_s": self.compile_s}

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> EngineReport:
        """Read :meth:`to_json`'s mapping back."""
        return cls(str(entry["name"]), tuple(str(p) for p in entry["parts"]),
                   float(entry["compile_s"]))


_warmed = False


def prepare(controller: object, engine: Engine) -> EngineReport:
    """Apply ``engine`` to a built controller; warm the kernels up once per process."""
    global _warmed
    if engine is Engine.REFERENCE:
        return EngineReport(engine.value)
    parts = compile_controller(controller)
    t0 = time.perf_counter()
    fused = getattr(controller, "fused", None)
    if fused is not None:  # the one-call controller step only
        fused.warm()
    else:
        for loop in getattr(controller, "loops", ()):
            if getattr(loop, "fused", None) is not None:
                loop.fused.warm()  # its array types: compiled once per process, else cached
    compile_s = time.perf_counter() - t0
    # A one-call controller step calls its two kernels only, warmed just now: the separate
    # parts' kernels load when a controller that steps them comes (0.4 s a process saved).
    if parts and not _warmed and not (fused is not None and fused.active):
        compile_s += warm_up()
        _warmed = True
    return EngineReport(engine.value, tuple(parts), compile_s)


def compile_controller(controller: object) -> list[str]:
    """Swap the controller's parts for their compiled twins; return ``loop.part`` per swap.

    Nothing is swapped when numba is absent or disabled (``NUMBA_DISABLE_JIT``): the kernels
    would then run as plain Python, slower than the numpy reference.
    """
    from controllers._jit import AVAILABLE

    if not AVAILABLE:
        return []
    from controllers.estimation.compiled import compile_kalman
    from controllers.fdd import ObserverBankEstimator  # numba only for a compiled run
    from controllers.fdd.compiled import CompiledBankEstimator, compile_monitor
    from controllers.fdd.compiled_decider import compile_decider
    from controllers.mpc import EfficientMPC
    from controllers.mpc.compiled import compile_mpc
    from flightsim.sim.fused import fuse_controller, fuse_loop

    swapped = []
    for loop in getattr(controller, "loops", ()):
        diagnosed = getattr(loop, "diagnosed", None)
        est = getattr(diagnosed, "estimator", None)
        if type(est) is ObserverBankEstimator:  # exactly: a subclass may step differently
            diagnosed.estimator = CompiledBankEstimator(est)  # type: ignore[union-attr]
            swapped.append(f"{loop.name}.observer_bank")
        decider = getattr(diagnosed, "decider", None)
        monitor = getattr(decider, "monitor", None)
        if monitor is not None and compile_monitor(monitor):
            swapped.append(f"{loop.name}.actuator_monitor")
        if decider is not None and compile_decider(decider):
            swapped.append(f"{loop.name}.fault_decider")
        kalman = getattr(getattr(loop, "estimated", None), "kalman", None)
        if kalman is not None and compile_kalman(kalman):
            swapped.append(f"{loop.name}.kalman")
        mpc = _mpc(loop)
        if mpc is not None and compile_mpc(mpc):  # in place: every wrapper steps it
            kind = "efficient_mpc" if isinstance(mpc, EfficientMPC) else "integral_mpc"
            swapped.append(f"{loop.name}.{kind}")
        if fuse_loop(loop):  # the parts above chained in one call per step
            swapped.append(f"{loop.name}.loop_step")
    if controller is not None and hasattr(controller, "loops"):
        fuse_controller(controller)  # type: ignore[arg-type]  # and all loops in one call
    return swapped


def _mpc(loop: object) -> EfficientMPC | IntegralMPC | None:
    """Return the loop's MPC under its wrappers (``law`` / ``mpc`` links), or None."""
    from controllers.mpc import EfficientMPC, IntegralMPC

    law = getattr(loop, "law", None)
    for _ in range(8):  # Kalman filter → diagnosis → QP recorder → MPC, at most
        if isinstance(law, EfficientMPC | IntegralMPC):
            return law
        law = getattr(law, "mpc", None) or getattr(law, "law", None)
    return None


def warm_up() -> float:
    """Compile (or load from the cache) every kernel; return the wall time it took, s.

    Runs each kernel on a small problem once, so that the first controller step of a flight
    costs what every other step costs.
    """
    t0 = time.perf_counter()
    _warm_bank()
    _warm_monitor_and_kalman()
    _warm_mpcs()
    _warm_decider()
    _warm_tally()
    return time.perf_counter() - t0


def _warm_bank() -> None:
    from controllers.fdd import ObserverBankEstimator
    from controllers.fdd.compiled import CompiledBankEstimator

    A = np.array([[0.9, 0.1], [0.0, 0.8]])
    B = np.array([[0.1], [0.2]])
    est = ObserverBankEstimator.design(A, B, np.eye(2), [0.5], ma_length=2, fft_length=4,
                                       update_every=1)
    est.loe.fit_window = True
    compiled = CompiledBankEstimator(est)
    for k in range(8):
        compiled.step(np.array([0.01 * k, 0.0]), np.array([0.01 * (k % 3)]))


def _warm_monitor_and_kalman() -> None:
    from controllers.estimation.compiled import compile_kalman
    from controllers.estimation.kalman import SteadyStateKalmanFilter
    from controllers.fdd.actuator_monitor import ActuatorMonitor
    from controllers.fdd.compiled import compile_monitor

    monitor = ActuatorMonitor(np.array([0.1]), np.array([0.01]), 0.1, 1.0)
    if compile_monitor(monitor):
        for k in range(3):
            monitor.update(0.1 * k, np.array([0.01 * k]), np.array([0.0]))
    kalman = SteadyStateKalmanFilter([[0.9]], [[0.1]], [[1.0]], np.zeros((1, 0)),
                                     np.zeros((1, 0)), Q=[[1.0]], Q_d=np.zeros((0, 0)),
                                     R=[[1.0]], angle_outputs=[True])
    if compile_kalman(kalman):
        for k in range(3):
            kalman.step(np.array([0.1 * k]), np.array([0.0]))


def _warm_mpcs() -> None:
    from controllers.mpc import ActuatorLimits, EfficientMPC, IntegralMPC
    from controllers.mpc.compiled import compile_mpc

    limits = ActuatorLimits.from_values(("u",), position_min=[-1.0], position_max=[1.0],
                                        rate_min_per_s=[-1.0], rate_max_per_s=[1.0])
    mpc = EfficientMPC([[-1.0]], [[1.0]], [[1.0]], [[1.0]], horizons_s=[0.5], Q=[[1.0]],
                       R=[[1.0]], dT=0.1, limits=limits)
    if compile_mpc(mpc):
        u = np.zeros(1)
        for k in range(4):
            u, _ = mpc.step(np.zeros(1), np.array([2.0 * k]), u, np.zeros(1) if k % 2 else None)
    integral = IntegralMPC.from_continuous([[-1.0]], [[1.0]], [[1.0]], [[1.0]], dT=0.1, n_p=3,
                                           n_c=2, Q=[[1.0]], R=[[1.0]], limits=limits)
    if compile_mpc(integral):
        u = np.zeros(1)
        for k in range(4):
            u, _ = integral.step(np.array([0.1 * k]), np.array([2.0]), u)


def _warm_tally() -> None:
    from flightsim.sim import tally_kernel

    one, count = np.ones(1), np.zeros(1, dtype=np.int64)
    tally_kernel.apply_and_count(one, one, -one, one, -one, one, 0.1, 1e-9, np.zeros(1), count,
                                 count.copy(), count.copy())
    tally_kernel.unconstrained_stats(one, one, -one, one, one, 0.1, one.copy(), one.copy(),
                                     count, one.copy(), count.copy())


def _warm_decider() -> None:
    from controllers.fdd.compiled_decider import compile_decider
    from controllers.fdd.decision import DecisionSettings, FaultDecider

    for monitor in (False, True):
        decider = FaultDecider(1, 0.1, DecisionSettings(
            position_tolerance=(0.01,), position_monitor=monitor, position_noise=(0.01,)))
        if compile_decider(decider):
            one = np.ones(1)
            for k in range(3):
                decider.update(0.1 * k, gain=one, residual=0.01 * one, held=np.zeros(1, bool),
                               mean_effective=one, rms_effective=one, ac_gain=one,
                               ac_residual=one, loe=0.0 * one, position=0.0 * one,
                               command=0.0 * one, valid=k != 1)
