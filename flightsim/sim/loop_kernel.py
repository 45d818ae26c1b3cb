"""One compiled call per control loop: a diagnosed MPC loop's whole controller step.

:func:`efficient_loop_step` (and :func:`integral_loop_step`) runs what
:meth:`flightsim.sim.controller.ControlLoop.command` runs for a loop with a
:class:`~flightsim.sim.diagnosed.DiagnosedLaw` around a compiled MPC — the model state's
deviation picked out of the plant's signals, the decisions' envelope test, the previous applied
input's deviation and its delay line, the observer bank and its LOE window
(:func:`controllers.fdd.bank_kernel.estimator_step`), the non-finite-estimate check, the fault
decision (:func:`controllers.fdd.decider_kernel.decider_update`), the reconfiguration of eq. 58
with its input mask and declaration gate, the MPC with its dual QP
(:mod:`controllers.mpc.kernels`) and the absolute command — in the same order of operations, on
the same arrays the component objects own (so their state stays theirs, and every reader of it
sees what it sees on the separate kernels). :mod:`flightsim.sim.fused` owns the call.

The loop's arrays reach the kernel as their data addresses (``ptrs``, int64) and shapes
(``shapes``, (k, 2) int64), taken once per flight by :class:`~flightsim.sim.fused.FusedStep`,
which keeps the arrays alive: numba's dispatch of ~90 array arguments costs ~7 µs per call and
of the same arrays in tuples ~16 µs, of these two ~1 µs. Each array's dtype, dimensions and C
order are fixed here (:data:`KINDS`; a loop whose arrays differ keeps its separate parts), and
the views are the arrays themselves — same memory, same alignment, so the products round as
they do on the separate kernels. Inside, the views are grouped in tuples:
``glue = (state_index, x0, input_index, u0, offset, envelope_index, envelope_centre,
envelope_limit, reconf_mask, past, x_dev, u_prev, u_est, shift, ints, floats)`` with ``ints``
(int64) ``[delay, past_count, k, has_envelope, within, feed_estimate, eq58, has_mask, gate,
has_decider, status]`` and ``floats`` ``[dt_s]``; ``bank``, ``decider`` and ``mpc``
the component kernels' own arguments after their per-step inputs, in their order.
``ints[STATUS]`` is set to 1 when the estimate was not finite (nothing after the estimator ran).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from controllers import _kernel_math
from controllers._jit import cached_jit
from controllers.fdd import bank_kernel, decider_kernel
from controllers.mpc import kernels as mpc_kernels
from controllers.qp import kernels as qp_kernels
from flightsim.sim import tally_kernel

_QP = Path(qp_kernels.__file__).parent
# every kernel called from here is part of this family's cache key
jit = cached_jit((Path(__file__), Path(_kernel_math.__file__), Path(bank_kernel.__file__),
                  Path(decider_kernel.__file__), Path(mpc_kernels.__file__),
                  Path(tally_kernel.__file__),
                  *(_QP / n for n in ("_jit.py", "kernels.py", "active_kernel.py",
                                      "settings.py"))))

#: The tuples of arrays the kernels take (numba types each by its elements).
Workspace = tuple[Any, ...]

# ``ints`` slots of the glue
(DELAY, PAST_COUNT, K, HAS_ENVELOPE, WITHIN, FEED_ESTIMATE, EQ58, HAS_MASK, GATE, HAS_DECIDER,
 STATUS) = range(11)


#: Per group, the dtype, dimensions (C order) of each array, in order: ``d`` float64, ``l``
#: int64, ``b`` bool.
KINDS = {
    "glue": "l1 d1 l1 d1 d1 l1 d1 d1 b1 d2 d1 d1 d1 d1 l1 d1",
    "bank": "l1 l1 d1 d1 d2 d1 d2 d2 d1 d2 d1 l1 d1 d2 d2 d2 d2 d1 d2 d1 d1 d1 b1 l1 d1 d1 d2 l1 "
            "d1 d1 d2",
    "decider": "l1 l1 d1 l1 d1 b1 d2 l1 d1 d1 d1 d1 d1 d1 b1 d1 d1 d1 d1 d1",
    "efficient": "d2 d2 d2 d2 d1 d1 d1 d1 d1 d1 l1 d1 d1 d1 d1 d1 d1 l1 l1",
    "integral": "d2 d2 d2 d2 d1 d1 d1 d1 d1 d1 l1 d1 d1 d1 d1 d1 d1 d1 l1 l1",
}


def _pointer_typing(typingctx: Any, address: Any) -> Any:
    """Type and code of ``_pointer(address)``: the int64 address as a void pointer."""
    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.inttoptr(args[0], cgutils.voidptr_t)
    return types.voidptr(types.int64), codegen


#: ``_pointer(address)`` in a kernel: a void pointer for numba.carray.
_pointer: Any = intrinsic(_pointer_typing)


@jit
def _d1(p: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    return numba.carray(_pointer(p[k]), (s[k, 0],), np.float64)


@jit
def _d2(p: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    return numba.carray(_pointer(p[k]), (s[k, 0], s[k, 1]), np.float64)


@jit
def _l1(p: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    return numba.carray(_pointer(p[k]), (s[k, 0],), np.int64)


@jit
def _b1(p: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    return numba.carray(_pointer(p[k]), (s[k, 0],), np.bool_)


@jit
def _l2(p: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    return numba.carray(_pointer(p[k]), (s[k, 0], s[k, 1]), np.int64)


@jit
def _l3(p: np.ndarray, s: np.ndarray, k: int) -> np.ndarray:
    """Return the int64 (4, rows / 4, columns) array given as its (rows, columns) view."""
    return numba.carray(_pointer(p[k]), (4, s[k, 0] // 4, s[k, 1]), np.int64)


@jit
def _glue(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the glue's views (slots 0–15, KINDS["glue"])."""
    return (_l1(p, s, 0), _d1(p, s, 1), _l1(p, s, 2), _d1(p, s, 3), _d1(p, s, 4), _l1(p, s, 5),
            _d1(p, s, 6), _d1(p, s, 7), _b1(p, s, 8), _d2(p, s, 9), _d1(p, s, 10),
            _d1(p, s, 11), _d1(p, s, 12), _d1(p, s, 13), _l1(p, s, 14), _d1(p, s, 15))


@jit
def _bank(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the bank's views (slots 16–46, KINDS["bank"])."""
    return (_l1(p, s, 16), _l1(p, s, 17), _d1(p, s, 18), _d1(p, s, 19), _d2(p, s, 20),
            _d1(p, s, 21), _d2(p, s, 22), _d2(p, s, 23), _d1(p, s, 24), _d2(p, s, 25),
            _d1(p, s, 26), _l1(p, s, 27), _d1(p, s, 28), _d2(p, s, 29), _d2(p, s, 30),
            _d2(p, s, 31), _d2(p, s, 32), _d1(p, s, 33), _d2(p, s, 34), _d1(p, s, 35),
            _d1(p, s, 36), _d1(p, s, 37), _b1(p, s, 38), _l1(p, s, 39), _d1(p, s, 40),
            _d1(p, s, 41), _d2(p, s, 42), _l1(p, s, 43), _d1(p, s, 44), _d1(p, s, 45),
            _d2(p, s, 46))


@jit
def _decider(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the decider's views (slots 47–66, KINDS["decider"])."""
    return (_l1(p, s, 47), _l1(p, s, 48), _d1(p, s, 49), _l1(p, s, 50), _d1(p, s, 51),
            _b1(p, s, 52), _d2(p, s, 53), _l1(p, s, 54), _d1(p, s, 55), _d1(p, s, 56),
            _d1(p, s, 57), _d1(p, s, 58), _d1(p, s, 59), _d1(p, s, 60), _b1(p, s, 61),
            _d1(p, s, 62), _d1(p, s, 63), _d1(p, s, 64), _d1(p, s, 65), _d1(p, s, 66))


@jit
def _mpc_head(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the views both MPCs share (slots 67–83: matrices, limits, QP data, iterates)."""
    return (_d2(p, s, 67), _d2(p, s, 68), _d2(p, s, 69), _d2(p, s, 70), _d1(p, s, 71),
            _d1(p, s, 72), _d1(p, s, 73), _d1(p, s, 74), _d1(p, s, 75), _d1(p, s, 76),
            _l1(p, s, 77), _d1(p, s, 78), _d1(p, s, 79), _d1(p, s, 80), _d1(p, s, 81),
            _d1(p, s, 82), _d1(p, s, 83))


@jit
def _efficient(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the efficient MPC's views (slots 67–85, KINDS["efficient"])."""
    return _mpc_head(p, s) + (_l1(p, s, 84), _l1(p, s, 85))


@jit
def _integral(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the integral-action MPC's views (slots 67–86, KINDS["integral"])."""
    return _mpc_head(p, s) + (_d1(p, s, 84), _l1(p, s, 85), _l1(p, s, 86))


@jit
def _inputs(signals: np.ndarray, u_applied: np.ndarray, glue: Workspace) -> None:
    """Take the state and input deviations, the envelope test and the delay line."""
    (state_index, x0, input_index, u0, _, env_index, env_centre, env_limit, _, past, x_dev,
     u_prev, u_est, _, ints, _) = glue
    for i in range(x_dev.size):
        x_dev[i] = signals[state_index[i]] - x0[i]
    if ints[HAS_ENVELOPE]:
        inside = True
        for j in range(env_index.size):
            if not abs(signals[env_index[j]] - env_centre[j]) <= env_limit[j]:
                inside = False
        ints[WITHIN] = 1 if inside else 0
    for i in range(u_prev.size):
        u_prev[i] = u_applied[input_index[i]] - u0[i]
    # the deque of the reference: the last delay + 1 inputs, the oldest given to the estimator
    rows = ints[DELAY] + 1
    count = ints[PAST_COUNT]
    past[count % rows] = u_prev
    count += 1
    ints[PAST_COUNT] = count
    if count > ints[DELAY]:
        u_est[:] = past[(count - 1 - ints[DELAY]) % rows]
    else:
        u_est[:] = 0.0


@jit
def _shift(glue: Workspace, u_f: np.ndarray, code: np.ndarray) -> None:
    """Set eq. (58)'s shift of the unconstrained optimum, masked and gated (DiagnosedLaw)."""
    (_, _, _, _, offset, _, _, _, mask, _, _, _, u_est, shift, ints, _) = glue
    for i in range(shift.size):
        shift[i] = (offset[i] + ((u_est[i] + offset[i]) - (u_f[i] + offset[i]))) - offset[i]
        if ints[HAS_MASK] and not mask[i]:
            shift[i] = 0.0
        if ints[GATE] and code[i] == 0:
            shift[i] = 0.0


@jit
def _estimate(signals: np.ndarray, u_applied: np.ndarray, glue: Workspace,
              bank: Workspace, decider: Workspace) -> bool:
    """Run inputs, estimator, decision and shift; return whether the estimate was finite."""
    ints, floats, x_dev, u_est = glue[14], glue[15], glue[10], glue[12]
    ints[STATUS] = 0
    _inputs(signals, u_applied, glue)
    bank_kernel.estimator_step(x_dev, u_est, *bank)
    x_hat, u_f, loe, held, fit = bank[28], bank[29], bank[21], bank[22], bank[26]
    if not (mpc_kernels._all_finite(x_hat) and mpc_kernels._all_finite(u_f)):
        ints[STATUS] = 1
        return False
    if ints[HAS_DECIDER]:
        none = decider[0]
        decider_kernel.decider_update(ints[K] * floats[0], ints[WITHIN] == 1, fit[0], fit[2],
                                      held, fit[6], fit[5], fit[3], fit[4], loe, True, none,
                                      False, none, *decider[1:])
    if ints[EQ58]:
        _shift(glue, u_f, decider[7])
    return True


@jit
def _command(glue: Workspace, u_dev: np.ndarray, u_out_abs: np.ndarray) -> None:
    """Write the absolute command u₀ + u_dev; advance the step counter."""
    u0, ints = glue[3], glue[14]
    for i in range(u_dev.size):
        u_out_abs[i] = u0[i] + u_dev[i]
    ints[K] += 1


@jit
def efficient_loop_step(signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
                        ptrs: np.ndarray, shapes: np.ndarray, u_out_abs: np.ndarray) -> None:
    """One controller step of a diagnosed efficient-MPC loop (see the module)."""
    glue, bank, decider = _glue(ptrs, shapes), _bank(ptrs, shapes), _decider(ptrs, shapes)
    mpc = _efficient(ptrs, shapes)
    if not _estimate(signals, u_applied, glue, bank, decider):
        return
    ints = glue[14]
    x_ctrl = bank[28] if ints[FEED_ESTIMATE] else glue[10]
    mpc_kernels.efficient_step(x_ctrl, z_ref, glue[11], glue[13], ints[EQ58] == 1, *mpc)
    _command(glue, mpc[-3], u_out_abs)


@jit
def integral_loop_step(signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
                       ptrs: np.ndarray, shapes: np.ndarray, u_out_abs: np.ndarray) -> None:
    """One controller step of a diagnosed integral-action-MPC loop (see the module)."""
    glue, bank, decider = _glue(ptrs, shapes), _bank(ptrs, shapes), _decider(ptrs, shapes)
    mpc = _integral(ptrs, shapes)
    if not _estimate(signals, u_applied, glue, bank, decider):
        return
    x_ctrl = bank[28] if glue[14][FEED_ESTIMATE] else glue[10]
    mpc_kernels.integral_step(x_ctrl, z_ref, glue[11], *mpc)
    _command(glue, mpc[-3], u_out_abs)


#: ``controller_step``'s outcome codes (``outcome[0]``; ``outcome[1]``: the loop it concerns).
DONE, NON_FINITE_ESTIMATE, REFUSED_QP, NON_FINITE_COMMAND = range(4)


@jit
def _into(glue: Workspace, u_dev: np.ndarray, u_cmd: np.ndarray) -> None:
    """Write u₀ + u_dev into the plant command at the loop's inputs; advance the counter."""
    input_index, u0, ints = glue[2], glue[3], glue[14]
    for i in range(u_dev.size):
        u_cmd[input_index[i]] = u0[i] + u_dev[i]
    ints[K] += 1


@jit
def _begin(signals: np.ndarray, u_applied: np.ndarray, p: np.ndarray, s: np.ndarray, j: int,
           outcome: np.ndarray) -> tuple[bool, Workspace, np.ndarray]:
    """Run loop ``j``'s step up to its MPC; return (estimate finite, glue, the law's state)."""
    glue, bank = _glue(p, s), _bank(p, s)
    outcome[1] = j
    finite = _estimate(signals, u_applied, glue, bank, _decider(p, s))
    if not finite:
        outcome[0] = NON_FINITE_ESTIMATE
    return finite, glue, bank[28] if glue[14][FEED_ESTIMATE] else glue[10]


@jit
def _end(glue: Workspace, mpc: Workspace, u_cmd: np.ndarray, outcome: np.ndarray,
         record: Workspace, j: int) -> bool:
    """Write loop ``j``'s command into ``u_cmd`` and its step into the record.

    False (and the outcome) when its QP was refused.
    """
    out = mpc[-1]
    if out[1] < -1:
        outcome[0] = REFUSED_QP
        return False
    _into(glue, mpc[-3], u_cmd)
    codes, u_unc, k, unc_start = record[0], record[1], record[2][0], record[3]
    for r in range(4):  # mode, code, iterations, box empty (mpc.kernels' ``out``)
        codes[r, j, k] = out[r]
    raw = mpc[-4]
    for i in range(raw.size):
        u_unc[k, unc_start[j] + i] = raw[i]
    return True


@jit
def _diagnose(u_applied: np.ndarray, record: Workspace, stats: Workspace, dt_s: float,
              n_loops: int) -> None:
    """Write the step's MPC diagnostics of the CSV row and the unconstrained statistics.

    What ``Tally._diagnose`` does from the loops' ``StepInfo``: per loop its mode code and
    iterations, then u₀ + U_unc (absolute), and ``tally_kernel.unconstrained_stats``.
    """
    codes, u_unc, k = record[0], record[1], record[2][0]
    diagnostics, trim, f_stats, i_stats, bounds, unc_index = stats
    for j in range(n_loops):
        diagnostics[2 * j] = float(codes[0, j, k])
        diagnostics[2 * j + 1] = float(codes[2, j, k])
    n = unc_index.size
    absolute = diagnostics[2 * n_loops:]
    own = np.empty(n)
    for i in range(n):
        absolute[i] = trim[i] + u_unc[k, i]
        own[i] = u_applied[unc_index[i]]
    tally_kernel.unconstrained_stats(absolute, own, bounds[0], bounds[1], bounds[2], dt_s,
                                     f_stats[0], f_stats[1], i_stats[0], f_stats[2],
                                     i_stats[1])


@jit
def efficient_controller_step(signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
                              ptrs: np.ndarray, shapes: np.ndarray, cv_start: np.ndarray,
                              limits: np.ndarray, floats: np.ndarray, u_cmd: np.ndarray,
                              u_out: np.ndarray, counts: np.ndarray, outcome: np.ndarray,
                              record: Workspace, stats: Workspace) -> None:
    """Run a controller step of diagnosed efficient-MPC loops, its clip and its counts.

    For :class:`~flightsim.sim.fused.FusedController`. Each loop (row of ``ptrs``/``shapes``)
    as :func:`efficient_loop_step`, on its CVs ``z_ref[cv_start[j]:cv_start[j + 1]]``, writing
    the plant command ``u_cmd`` (the held ``u_applied`` elsewhere); then
    ``tally_kernel.apply_and_count`` with ``limits`` (4, m) = position min, max, rate min, max
    per s, ``floats`` = [dt_s, tolerance] and ``counts`` (3, m) = clips, rate, position, and the
    step's MPC diagnostics: ``record`` = (codes (4, loops, rows) int64: mode, code, iterations,
    box empty; U_unc (rows, inputs); [row]; each loop's first U_unc column (loops + 1)) and
    ``stats`` = (the CSV row's diagnostics, the MPC inputs' trim, unconstrained min / max / rate
    max (3, inputs), outside / over-rate counts (2, inputs) int64, low / high / rate limit
    (3, inputs), their plant indices). Stops at the first loop whose estimate is not finite or
    whose QP data is refused (``outcome``).
    """
    u_cmd[:] = u_applied
    outcome[0] = DONE
    for j in range(ptrs.shape[0]):
        finite, glue, x = _begin(signals, u_applied, ptrs[j], shapes[j], j, outcome)
        if not finite:
            return
        mpc = _efficient(ptrs[j], shapes[j])
        mpc_kernels.efficient_step(x, z_ref[cv_start[j]:cv_start[j + 1]], glue[11], glue[13],
                                   glue[14][EQ58] == 1, *mpc)
        if not _end(glue, mpc, u_cmd, outcome, record, j):
            return
    if _clip(u_cmd, u_applied, limits, floats, u_out, counts, outcome):
        _diagnose(u_applied, record, stats, floats[0], ptrs.shape[0])


@jit
def integral_controller_step(signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
                             ptrs: np.ndarray, shapes: np.ndarray, cv_start: np.ndarray,
                             limits: np.ndarray, floats: np.ndarray, u_cmd: np.ndarray,
                             u_out: np.ndarray, counts: np.ndarray, outcome: np.ndarray,
                             record: Workspace, stats: Workspace) -> None:
    """:func:`efficient_controller_step` for diagnosed integral-action-MPC loops."""
    u_cmd[:] = u_applied
    outcome[0] = DONE
    for j in range(ptrs.shape[0]):
        finite, glue, x = _begin(signals, u_applied, ptrs[j], shapes[j], j, outcome)
        if not finite:
            return
        mpc = _integral(ptrs[j], shapes[j])
        mpc_kernels.integral_step(x, z_ref[cv_start[j]:cv_start[j + 1]], glue[11], *mpc)
        if not _end(glue, mpc, u_cmd, outcome, record, j):
            return
    if _clip(u_cmd, u_applied, limits, floats, u_out, counts, outcome):
        _diagnose(u_applied, record, stats, floats[0], ptrs.shape[0])


#: Kinds of the controller's own arrays in :func:`efficient_controller_call`'s table: cv_start,
#: limits, floats, u_cmd, counts, outcome, the record (codes as (4·loops, rows), U_unc, row,
#: each loop's first U_unc column) and the stats (as in :func:`efficient_controller_step`).
CONTROLLER_KINDS = "l1 d2 d1 d1 l2 l1 l2 d2 l1 l1 d1 d1 d2 l2 d2 l1"


@jit
def _controller(p: np.ndarray, s: np.ndarray) -> Workspace:
    """Return the controller's views (CONTROLLER_KINDS): 6 arrays, the record, the stats."""
    record = (_l3(p, s, 6), _d2(p, s, 7), _l1(p, s, 8), _l1(p, s, 9))
    stats = (_d1(p, s, 10), _d1(p, s, 11), _d2(p, s, 12), _l2(p, s, 13), _d2(p, s, 14),
             _l1(p, s, 15))
    return (_l1(p, s, 0), _d2(p, s, 1), _d1(p, s, 2), _d1(p, s, 3), _l2(p, s, 4),
            _l1(p, s, 5), record, stats)


@jit
def efficient_controller_call(signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
                              u_out: np.ndarray, ptrs: np.ndarray, shapes: np.ndarray,
                              c_ptrs: np.ndarray, c_shapes: np.ndarray) -> None:
    """:func:`efficient_controller_step` with the controller's arrays as one address table.

    Eight array arguments instead of fourteen, two of them tuples of 4 and 6: numba types and
    unboxes every argument at each call (the fourteen took ~1.8 µs); replaying the main job's
    efficient-MPC flight, the call went 12.9 → 11.4 µs.
    """
    cv_start, limits, floats, u_cmd, counts, outcome, record, stats = _controller(c_ptrs,
                                                                                 c_shapes)
    efficient_controller_step(signals, z_ref, u_applied, ptrs, shapes, cv_start, limits,
                              floats, u_cmd, u_out, counts, outcome, record, stats)


@jit
def integral_controller_call(signals: np.ndarray, z_ref: np.ndarray, u_applied: np.ndarray,
                             u_out: np.ndarray, ptrs: np.ndarray, shapes: np.ndarray,
                             c_ptrs: np.ndarray, c_shapes: np.ndarray) -> None:
    """:func:`integral_controller_step` with the controller's arrays as one address table."""
    cv_start, limits, floats, u_cmd, counts, outcome, record, stats = _controller(c_ptrs,
                                                                                 c_shapes)
    integral_controller_step(signals, z_ref, u_applied, ptrs, shapes, cv_start, limits,
                             floats, u_cmd, u_out, counts, outcome, record, stats)


@jit
def _clip(u_cmd: np.ndarray, u_applied: np.ndarray, limits: np.ndarray, floats: np.ndarray,
          u_out: np.ndarray, counts: np.ndarray, outcome: np.ndarray) -> bool:
    """Clip and count the command; False (and the outcome) when it is not finite."""
    if not tally_kernel.apply_and_count(u_cmd, u_applied, limits[0], limits[1], limits[2],
                                        limits[3], floats[0], floats[1], u_out, counts[0],
                                        counts[1], counts[2]):
        outcome[0] = NON_FINITE_COMMAND
        return False
    return True


@jit
def fdd_row(values: np.ndarray, ptrs: np.ndarray, shapes: np.ndarray,
            offsets: np.ndarray) -> None:
    """Write the loops' FDD columns of the CSV row (``flightsim.sim.tally.FddRow.update``).

    Per loop (rows of ``ptrs``/``shapes``/``offsets``): f̂, held, the averaged U and Û_f at
    ``offsets[j, 0:4]``; with decisions (``offsets[j, 4] ≥ 0``) the confidence and reason
    (0 and 7 outside the envelope, 5 where the decider found the input too noisy, 6 where it
    does not watch it), the declared type and the fault's f̂ (``FaultDecider.loe_estimate``) at
    ``offsets[j, 4:8]``. Copies and the estimate's mean only: the reference's bits.
    """
    for j in range(ptrs.shape[0]):
        p, s, at = ptrs[j], shapes[j], offsets[j]
        bank, ints = _bank(p, s), _l1(p, s, 14)
        loe, held, filtered, fit, reason = bank[21], bank[22], bank[25], bank[26], bank[27]
        m = loe.size
        for i in range(m):
            values[at[0] + i] = loe[i]
            values[at[1] + i] = 1.0 if held[i] else 0.0
            values[at[2] + i] = filtered[i]
            values[at[3] + i] = filtered[m + i]
        if at[4] < 0:
            continue
        decider = _decider(p, s)
        watched, code, unreliable = decider[5], decider[7], decider[14]
        loe_sum, loe_n, loe_last = decider[15], decider[16], decider[17]
        any_yet = False
        for i in range(m):
            if code[i] != 0 or loe_n[i] != 0.0:
                any_yet = True
        for i in range(m):
            conf, why = fit[7, i], float(reason[i])
            if ints[WITHIN] == 0:
                conf, why = 0.0, 7.0
            if unreliable[i]:
                conf, why = 0.0, 5.0
            if not watched[i]:
                conf, why = 0.0, 6.0
            values[at[4] + i] = conf
            values[at[5] + i] = why
            values[at[6] + i] = float(code[i])
            fault = 0.0
            if any_yet:
                mean = loe_sum[i] / max(loe_n[i], 1.0)
                fault = mean if loe_n[i] > 0 else (loe_last[i] if code[i] != 0 else 0.0)
            values[at[7] + i] = fault
