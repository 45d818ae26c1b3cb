"""Diagnosed MPC loops stepped by one compiled call (:mod:`flightsim.sim.loop_kernel`).

:func:`fuse_loop` gives a :class:`~flightsim.sim.controller.ControlLoop` a :class:`FusedStep`
when every part of its step has a compiled twin the kernel can chain: a
:class:`~flightsim.sim.diagnosed.DiagnosedLaw` (exactly that class) with the compiled observer
bank, the compiled fault decider without an actuator monitor (or no decider), reconfiguration
``off`` or ``eq58``, no dither, no Kalman filter in front, no wrapped (heading) state, and the
compiled efficient or integral-action MPC. Any other loop keeps the separate compiled parts.

The kernel works on the component objects' own arrays, so after each step their state is what
their own steps would have left — the bank's LOE results the decider and the recorder read, the
decider's declarations, the MPC's warm start and fallback count —; :meth:`FusedStep.command`
then sets the few Python attributes the rest of the run reads (the diagnosed law's last estimate
and decision, the decider's ``off_model``) and builds the step's ``StepInfo``. The estimator is
not timed apart on this path (it is inside the one call): the loop's ``estimator_ns`` stays empty
and the run's timing reports the whole step as the controller's. The call's wall time is the
MPC's ``solve_time_s``, as for the separate compiled MPC.

:func:`fuse_controller` then gives a controller whose loops all have one a
:class:`FusedController`: every loop, the actuator clip, the run's counts and the step's MPC
diagnostics in one call per controller step, the diagnostics recorded in preallocated arrays and
turned into the ``StepInfo`` lists at the end (:meth:`FusedController.qp_infos`). On both paths
the diagnosed law's ``last`` estimate and ``decision`` are the bank's and the decider's own
arrays, current until the next step (the separate parts give copies).

A QP recorder (``qp-check``) installed before the flight is seen at :meth:`FusedStep.reset`: the
loop then steps its parts separately, and the reference records every QP.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from controllers.fdd.compiled import CompiledBankEstimator
from controllers.fdd.compiled_decider import CompiledFaultDecider
from controllers.fdd.decision import Decision
from controllers.fdd.estimator import FaultEstimate
from controllers.mpc import StepInfo
from controllers.mpc.compiled import CompiledEfficientMPC, CompiledIntegralMPC, step_info
from flightsim.sim import loop_kernel as kernel
from flightsim.sim.diagnosed import DiagnosedLaw
from flightsim.sim.limits import LIMIT_TOLERANCE

if TYPE_CHECKING:
    from flightsim.sim.controller import Controller, ControlLoop


def why_not_fused(loop: ControlLoop) -> str | None:
    """Return why ``loop`` cannot be stepped by one compiled call, or None when it can."""
    diag = loop.diagnosed
    if diag is None or type(diag) is not DiagnosedLaw or loop.law is not diag:
        return "no fault diagnosis, or a wrapper around it (a Kalman filter)"
    if type(diag.estimator) is not CompiledBankEstimator:
        return "its estimator is not the compiled observer bank"
    decider = diag.decider
    if decider is not None and (type(decider) is not CompiledFaultDecider
                                or decider.monitor is not None):
        return "its decider is not compiled, or it monitors surface positions"
    if diag.reconfiguration not in ("off", "eq58") or diag.has_dither:
        return "a reconfiguration other than eq58, or a dither"
    if np.count_nonzero(loop.wrap):
        return "a wrapped (heading) state"
    mpc = diag.law
    if type(mpc) not in (CompiledEfficientMPC, CompiledIntegralMPC):
        return "its law is not a compiled MPC (or a QP recorder wraps it)"
    assert isinstance(mpc, CompiledEfficientMPC | CompiledIntegralMPC)
    if mpc._qp is not mpc._warm_qp:
        return "a QP recorder replaced its QP"
    return None


def fuse_controller(controller: Controller) -> bool:
    """Give ``controller`` a :class:`FusedController` when all its loops have a FusedStep."""
    loops = controller.loops
    if not loops or any(loop.fused is None for loop in loops):
        return False
    kinds = {type(loop.fused.mpc) for loop in loops}
    if len(kinds) != 1:
        return False
    controller.fused = FusedController(controller)
    return True


def fuse_loop(loop: ControlLoop) -> bool:
    """Give ``loop`` a :class:`FusedStep` when it can have one; return whether it did."""
    if why_not_fused(loop) is not None:
        return False
    loop.fused = FusedStep(loop)
    return True


class FusedStep:
    """One compiled call per controller step for a diagnosed MPC loop (see the module).

    Parameters
    ----------
    loop
        The loop (:func:`why_not_fused` must have returned None for it).

    Attributes
    ----------
    active
        Whether :meth:`command` steps the loop (set at :meth:`reset`; False when a QP recorder
        has since been installed).
    """

    def __init__(self, loop: ControlLoop) -> None:
        self.loop = loop
        diag = loop.diagnosed
        assert diag is not None
        self.diag = diag
        self.bank: CompiledBankEstimator = diag.estimator  # type: ignore[assignment]
        self.decider: CompiledFaultDecider | None = diag.decider  # type: ignore[assignment]
        self.mpc: CompiledEfficientMPC | CompiledIntegralMPC = diag.law  # type: ignore
        self._kernel = (kernel.integral_loop_step if isinstance(self.mpc, CompiledIntegralMPC)
                        else kernel.efficient_loop_step)
        self._u = np.zeros(loop.input_index.size)
        self.active = False

    def reset(self) -> None:
        """Take the parts' arrays after their reset (they are new arrays then)."""
        loop, diag, m = self.loop, self.diag, self.diag.m
        self.active = why_not_fused(loop) is None
        if not self.active:
            return
        centre = diag._trim_at
        envelope = diag.envelope is not None and centre is not None
        idx, limit = diag.envelope if diag.envelope is not None else (np.zeros(0), np.zeros(0))
        if centre is None:
            centre = np.zeros(0)
        self._ints = np.array([diag._delay, 0, 0, int(envelope), 1, int(diag._feed_estimate),
                               int(diag.reconfiguration == "eq58"),
                               int(diag._reconf_mask is not None), int(diag._gate),
                               int(self.decider is not None), 0], dtype=np.int64)
        offset = diag.u0 if diag._absolute else np.zeros(m)
        mask = diag._reconf_mask if diag._reconf_mask is not None else np.ones(m, dtype=bool)
        self._u_est = np.zeros(m)
        self._glue = (
            _ints(loop.state_index), _floats(loop.x0), _ints(loop.input_index),
            _floats(loop.u0), _floats(offset), _ints(idx),
            _floats(centre), _floats(limit),
            np.ascontiguousarray(mask, dtype=np.bool_), np.zeros((diag._delay + 1, m)),
            np.zeros(loop.state_index.size), np.zeros(m), self._u_est, np.zeros(m), self._ints,
            np.array([diag.dt_s]))
        self._bank = self.bank.kernel_arguments()
        self._decider = (_no_decider(m) if self.decider is None
                         else (self.decider._none_codes, *self.decider.kernel_arguments()))
        self._mpc = self.mpc.kernel_arguments()
        self._arrays = (*self._glue, *self._bank, *self._decider, *self._mpc)  # kept alive
        addresses = _addresses(self._arrays, self._kinds())
        self.active = addresses is not None
        if addresses is not None:
            self._ptrs, self._shapes = addresses
        bank = self.bank
        # the bank's and the decider's own arrays, which the kernel updates in place
        self._estimate = FaultEstimate(bank._x_hat, bank._loe, bank._held, bank._u_f,
                                       bank.loe.confidence)
        if self.decider is not None:
            self._decision = Decision(self.decider._code, self.decider._s_max)

    def _kinds(self) -> str:
        """Return the kernel's expected kinds of :attr:`_arrays` (``loop_kernel.KINDS``)."""
        law = "integral" if isinstance(self.mpc, CompiledIntegralMPC) else "efficient"
        return " ".join(kernel.KINDS[g] for g in ("glue", "bank", "decider", law))

    def warm(self) -> None:
        """Compile (or load from the cache) the kernel for this loop's array types.

        One call on copies of the loop's arrays (layouts kept): nothing of the loop changes.
        """
        self.reset()
        if not self.active:
            return
        loop = self.loop
        copies = tuple(a.copy() for a in self._arrays)
        addresses = _addresses(copies, self._kinds())
        assert addresses is not None
        signals = np.zeros(1 + max(int(loop.state_index.max()), *map(int, self._glue[5]), 0))
        u_applied = np.zeros(1 + int(loop.input_index.max()))
        self._kernel(signals, np.zeros(len(loop.cvs)), u_applied, *addresses, self._u.copy())

    def command(self, signals: np.ndarray, z_ref_dev: np.ndarray, u_applied: np.ndarray
                ) -> tuple[np.ndarray, StepInfo]:
        """Return the loop's absolute command (model input order) and its diagnostics.

        The command is this step's own array (rewritten at the next step), and the diagnosed
        law's ``last`` estimate and ``decision`` hold the bank's and the decider's arrays
        (current until the next step), where the separate parts give copies.

        Raises
        ------
        FloatingPointError
            The estimator's estimate was not finite (nothing of it reached the law).
        """
        t0 = time.perf_counter()
        self._kernel(signals, z_ref_dev, u_applied, self._ptrs, self._shapes, self._u)
        info = self.finish(time.perf_counter() - t0)
        assert info is not None
        return self._u, info

    def finish(self, elapsed_s: float | None) -> StepInfo | None:
        """Set the Python state a kernel step leaves; return its diagnostics.

        ``elapsed_s`` is the step's wall time, s (the ``StepInfo``'s ``solve_time_s``); None:
        the step is recorded elsewhere (:class:`FusedController`), no ``StepInfo`` is made.

        Raises
        ------
        FloatingPointError
            The estimator's estimate was not finite (nothing of it reached the law).
        ValueError
            The MPC's QP kernel refused its data.
        """
        flags = self._ints.tolist()
        if flags[kernel.STATUS]:
            raise FloatingPointError("the estimator returned a non-finite estimate "
                                     "(diverged); nothing of it was sent to the plant")
        diag, within = self.diag, flags[kernel.WITHIN] == 1
        diag.last, diag.last_input = self._estimate, self._u_est
        diag._k += 1
        diag.within_envelope = within
        if self.decider is not None:
            self.decider.off_model = not within
            diag.decision = self._decision
        if elapsed_s is None:
            return None
        return self.mpc._info(elapsed_s)


class FusedController:
    """A controller whose loops are all :class:`FusedStep` s, stepped with its clip in one call.

    :meth:`control` runs every loop's kernel step, the actuator clip, the run's counts and the
    MPC diagnostics of the CSV row and of the summary
    (:func:`~flightsim.sim.loop_kernel.efficient_controller_step`) in one compiled call, then
    each loop's :meth:`FusedStep.finish`. The steps' diagnostics go into preallocated arrays
    (grown as needed), from which :meth:`qp_infos` makes the ``StepInfo`` lists once, at the
    end; the loops' ``solve_time_s`` share the call's wall time equally (the parts are not timed
    apart inside one call). ``controller.infos`` is not kept on this path. The controller's own
    arrays, the tally's counts and stats and the record reach the call as one more address table
    (:func:`~flightsim.sim.loop_kernel.efficient_controller_call`), made again when the record
    grows or the tally's arrays change.

    Parameters
    ----------
    controller
        The controller (every loop with a :class:`FusedStep`, all of one MPC type).
    """

    def __init__(self, controller: Controller) -> None:
        self.controller = controller
        self.steps: list[FusedStep] = [loop.fused for loop in controller.loops]
        integral = isinstance(self.steps[0].mpc, CompiledIntegralMPC)
        self._kernel = (kernel.integral_controller_step if integral
                        else kernel.efficient_controller_step)
        self._call = (kernel.integral_controller_call if integral
                      else kernel.efficient_controller_call)
        self._integral = integral
        # the address table of the controller's own arrays, of a tally's counts and stats and
        # of the record (None: an array of another kind), and what it was made for (None: make
        # it at the next step; made again when the tally's arrays or the record change)
        self._table: tuple[np.ndarray, np.ndarray] | None = None
        self._table_for: tuple[Any, ...] | None = None
        self._table_arrays: tuple[np.ndarray, ...] = ()
        m = controller.u_trim.size
        self._u_cmd, self._outcome = np.zeros(m), np.zeros(2, dtype=np.int64)
        widths = [s.loop.input_index.size for s in self.steps]
        self._unc_start = np.cumsum([0, *widths]).astype(np.int64)
        self._row = np.zeros(1, dtype=np.int64)
        self._codes = np.zeros((4, len(self.steps), 0), dtype=np.int64)
        self._u_unc, self._elapsed = np.zeros((0, int(self._unc_start[-1]))), np.zeros(0)
        self._allocate(1024)
        self.active = False

    def _allocate(self, rows: int) -> None:
        """(Re)allocate the step record for ``rows`` steps, keeping the steps recorded."""
        n, loops, width = int(self._row[0]), len(self.steps), int(self._unc_start[-1])
        codes, u_unc, elapsed = (np.zeros((4, loops, rows), dtype=np.int64),
                                 np.zeros((rows, width)), np.zeros(rows))
        if n:
            codes[:, :, :n], u_unc[:n], elapsed[:n] = (self._codes[:, :, :n], self._u_unc[:n],
                                                       self._elapsed[:n])
        self._codes, self._u_unc, self._elapsed = codes, u_unc, elapsed
        self._record = (codes, u_unc, self._row, self._unc_start)
        self._table_for = None  # the record's arrays are new

    def reset(self) -> None:
        """Take the loops' addresses after their reset (after :meth:`FusedStep.reset`)."""
        steps, c = self.steps, self.controller
        self._row[0] = 0
        self.active = all(s.active and isinstance(s.mpc, CompiledIntegralMPC) == self._integral
                          for s in steps)
        if not self.active:
            return
        self._ptrs = np.ascontiguousarray(np.stack([s._ptrs for s in steps]))
        self._shapes = np.ascontiguousarray(np.stack([s._shapes for s in steps]))
        self._cv_start = np.cumsum([0] + [len(s.loop.cvs) for s in steps]).astype(np.int64)
        lim = c.limits
        self._limits = np.ascontiguousarray([lim.position_min, lim.position_max,
                                             lim.rate_min_per_s, lim.rate_max_per_s],
                                            dtype=np.float64)
        self._floats = np.array([c.dt_s, LIMIT_TOLERANCE])
        self._table_for = None

    def _own(self) -> tuple[np.ndarray, ...]:
        """Return the controller's arrays of the address table (cv_start … outcome)."""
        return self._cv_start, self._limits, self._floats, self._u_cmd, self._outcome

    @staticmethod
    def _controller_table(own: tuple[np.ndarray, ...], counts: np.ndarray,
                          stats: tuple[np.ndarray, ...], record: tuple[np.ndarray, ...]
                          ) -> tuple[tuple[np.ndarray, np.ndarray] | None, tuple[np.ndarray, ...]]:
        """Return the address table of a step's arrays (None: one is of another kind).

        ``own`` as :meth:`_own` gives them. Also the arrays the table points into (the codes'
        (4·loops, rows) view among them): the caller keeps them alive.
        """
        cv_start, limits, floats, u_cmd, outcome = own
        codes = record[0]
        arrays = (cv_start, limits, floats, u_cmd, counts, outcome,
                  codes.reshape(codes.shape[0] * codes.shape[1], codes.shape[2]),
                  *record[1:], *stats)
        return _addresses(arrays, kernel.CONTROLLER_KINDS), arrays

    def _step(self, signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
              u_out: np.ndarray, ptrs: np.ndarray, shapes: np.ndarray,
              table: tuple[np.ndarray, np.ndarray] | None, own: tuple[np.ndarray, ...],
              counts: np.ndarray, stats: tuple[np.ndarray, ...],
              record: tuple[np.ndarray, ...]) -> None:
        """Run the kernel on a step's arrays, through their address table when there is one.

        Without (an array of another kind) the arrays themselves go; ``own`` as :meth:`_own`.
        """
        if table is not None:
            self._call(signals, z_ref, u_applied, u_out, ptrs, shapes, *table)
            return
        cv_start, limits, floats, u_cmd, outcome = own
        self._kernel(signals, z_ref, u_applied, ptrs, shapes, cv_start, limits, floats, u_cmd,
                     u_out, counts, outcome, record, stats)

    def control(self, signals: np.ndarray, z_ref_dev: np.ndarray, counts: np.ndarray,
                stats: tuple[np.ndarray, ...]) -> np.ndarray | None:
        """Run the controller step; return the applied command, or None if not finite.

        Updates ``controller.u_applied``, ``counts`` (3, m: the clips, rate and position
        violations per input) and ``stats`` (``loop_kernel.efficient_controller_step``: the
        CSV row's MPC diagnostics and the unconstrained optimum's statistics) as
        :meth:`Tally.control` does on separate calls, and records the step; None: the command
        was not finite (nothing clipped, counted, recorded or applied).

        Raises
        ------
        FloatingPointError, ValueError
            A loop's estimate was not finite, or its QP data was refused (:meth:`FusedStep.
            finish`; the loops before it finished their step).
        """
        c, steps = self.controller, self.steps
        row = int(self._row[0])
        if row == self._elapsed.size:
            self._allocate(2 * row)
        made_for = self._table_for
        if made_for is None or made_for[0] is not counts or made_for[1] is not stats:
            self._table, self._table_arrays = self._controller_table(self._own(), counts,
                                                                     stats, self._record)
            self._table_for = (counts, stats)
        u = np.empty(self._u_cmd.size)
        t0 = time.perf_counter()
        self._step(signals, z_ref_dev, c.u_applied, u, self._ptrs, self._shapes, self._table,
                   self._own(), counts, stats, self._record)
        elapsed = time.perf_counter() - t0
        outcome, stopped = self._outcome.tolist()
        if outcome in (kernel.NON_FINITE_ESTIMATE, kernel.REFUSED_QP):
            for step in steps[:stopped]:
                step.finish(None)
            steps[stopped].finish(elapsed / len(steps))  # raises: that loop's cause
            raise AssertionError(f"the one-call step stopped at loop {stopped} without a cause")
        for step in steps:
            step.finish(None)
        if outcome == kernel.NON_FINITE_COMMAND:
            return None
        self._elapsed[row] = elapsed
        self._row[0] = row + 1
        c.u_applied = u
        return u

    @property
    def steps_recorded(self) -> int:
        """The controller steps recorded since the last reset."""
        return int(self._row[0])

    def qp_infos(self) -> dict[str, list[StepInfo]]:
        """Return each loop's ``StepInfo`` per recorded step, in step order."""
        n, loops = self.steps_recorded, len(self.steps)
        codes = self._codes[:, :, :n].tolist()
        share = (self._elapsed[:n] / loops).tolist()
        out = {}
        for j, step in enumerate(self.steps):
            mode, code, iterations, empty = (codes[r][j] for r in range(4))
            u_unc = self._u_unc[:n, self._unc_start[j]:self._unc_start[j + 1]]
            out[step.loop.name] = [step_info(mode[k], code[k], iterations[k], share[k],
                                             u_unc[k], empty[k]) for k in range(n)]
        return out

    def fdd_row(self, values: np.ndarray, offsets: np.ndarray) -> None:
        """Write the loops' FDD columns into ``values`` (``loop_kernel.fdd_row``; FddRow)."""
        kernel.fdd_row(values, self._ptrs, self._shapes, offsets)

    def warm(self) -> None:
        """Compile (or load from the cache) the one-call kernels for these loops, on copies."""
        for step in self.steps:
            step.reset()
        self.reset()
        if not self.active:  # a loop steps its parts: the others take their own call
            for step in self.steps:
                step.warm()
            return
        copies = [tuple(a.copy() for a in step._arrays) for step in self.steps]
        tables = [_addresses(c, step._kinds()) for c, step in zip(copies, self.steps,
                                                                    strict=True)]
        assert all(t is not None for t in tables)
        ptrs = np.ascontiguousarray(np.stack([t[0] for t in tables]))  # type: ignore[index]
        shapes = np.ascontiguousarray(np.stack([t[1] for t in tables]))  # type: ignore[index]
        c, m = self.controller, self._u_cmd.size
        signals = np.zeros(1 + max(max(int(s.loop.state_index.max()), *map(int, s._glue[5]), 0)
                                   for s in self.steps))
        # the call through the address table (what a flight takes), on copies of every array;
        # the call with the arrays themselves only when there is no table (it is as large a
        # function again: ~0.1 s more to load from the cache)
        record = tuple(a.copy() for a in self._record)
        stats, counts = self._stats_like(), np.zeros((3, m), dtype=np.int64)
        own = tuple(a.copy() for a in self._own())
        table, _kept = self._controller_table(own, counts, stats, record)
        self._step(signals, np.zeros(int(self._cv_start[-1])), c.u_trim.copy(), np.zeros(m),
                   ptrs, shapes, table, own, counts, stats, record)
        kernel.fdd_row(np.zeros(8 * m * len(self.steps)), ptrs, shapes,
                       np.zeros((len(self.steps), 8), dtype=np.int64))

    def _stats_like(self) -> tuple[np.ndarray, ...]:
        """Arrays of the types and shapes of a tally's ``stats`` (zeros; for the warm-up)."""
        n, loops = int(self._unc_start[-1]), len(self.steps)
        return (np.zeros(2 * loops + n), np.zeros(n), np.zeros((3, n)),
                np.zeros((2, n), dtype=np.int64), np.zeros((3, n)),
                np.zeros(n, dtype=np.int64))

    @property
    def command(self) -> np.ndarray:
        """The last step's raw (unclipped) command, absolute, plant input order."""
        return self._u_cmd


_DTYPES = {"d": np.dtype(np.float64), "l": np.dtype(np.int64), "b": np.dtype(np.bool_)}


def _addresses(arrays: tuple[np.ndarray, ...], kinds: str
               ) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the arrays' data addresses and shapes, or None if one is not of its kind.

    A kind is a dtype letter and a number of dimensions (``loop_kernel.KINDS``); every array
    must also be C-contiguous (the kernel's views are).
    """
    expected = kinds.split()
    if len(expected) != len(arrays):
        return None
    ptrs, shapes = np.zeros(len(arrays), dtype=np.int64), np.zeros((len(arrays), 2), np.int64)
    for k, (a, kind) in enumerate(zip(arrays, expected, strict=True)):
        if (not isinstance(a, np.ndarray) or a.dtype != _DTYPES[kind[0]]
                or a.ndim != int(kind[1]) or not a.flags.c_contiguous):
            return None
        ptrs[k] = a.ctypes.data
        shapes[k, :a.ndim] = a.shape
    return ptrs, shapes


def _ints(a: np.ndarray) -> np.ndarray:
    return np.array(a, dtype=np.int64, order="C")  # a copy: the loop's own arrays stay apart


def _floats(a: np.ndarray) -> np.ndarray:
    return np.array(a, dtype=np.float64, order="C")


def _no_decider(m: int) -> tuple[np.ndarray, ...]:
    """Arrays of the decider kernel's types for a loop without decisions (never read)."""
    f, i = np.zeros(m), np.zeros(m, dtype=np.int64)
    return (i, np.zeros(5, dtype=np.int64), np.zeros(8), np.zeros(4, dtype=np.int64), f,
            np.ones(m, dtype=np.bool_), np.zeros((3, m)), i.copy(), f.copy(), f.copy(),
            f.copy(), f.copy(), f.copy(), f.copy(), np.zeros(m, dtype=np.bool_), f.copy(),
            f.copy(), f.copy(), f.copy(), f.copy())
