"""The bookkeeping of one flight: CSV columns and rows, limit counts, MPC diagnostics, timings."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers.mpc import StepInfo
from flightsim.plants.base import Plant
from flightsim.sim.controller import Controller
from flightsim.sim.diagnosed import DiagnosedLaw
from flightsim.sim.divergence import all_finite
from flightsim.sim.limits import LIMIT_TOLERANCE
from flightsim.sim.status import QP_MODE_CODE

#: QP_MODE_CODE by the modes' identity: read at every step, and an Enum's hash is a Python call.
_MODE_CODE = {id(mode): code for mode, code in QP_MODE_CODE.items()}


def estimated_inputs(controller: Controller) -> list[tuple[int, np.ndarray]]:
    """Return, per loop with an estimator, (loop index, plant indices of its inputs)."""
    return [(i, loop.input_index) for i, loop in enumerate(controller.loops)
            if loop.diagnosed is not None and loop.diagnosed.estimator is not None]


def decided_inputs(controller: Controller) -> list[tuple[int, np.ndarray]]:
    """Return, per loop with fault decisions, (loop index, plant indices of its inputs)."""
    return [(i, loop.input_index) for i, loop in enumerate(controller.loops)
            if loop.diagnosed is not None and loop.diagnosed.decider is not None]


def initial_fdd_row(controller: Controller) -> np.ndarray:
    """Return the FDD part of a CSV row before the first estimate (f̂ 0, held, unknown)."""
    n_est = sum(len(idx) for _, idx in estimated_inputs(controller))
    n_dec = sum(len(idx) for _, idx in decided_inputs(controller))
    return np.concatenate([np.zeros(n_est), np.ones(n_est), np.zeros(2 * n_est),
                           np.zeros(n_dec), np.ones(n_dec), np.zeros(2 * n_dec)])


def history_columns(plant: Plant, controller: Controller, *, guided: bool = False,
                    fault_codes: bool = False, disturbances: tuple[str, ...] = ()
                    ) -> tuple[str, ...]:
    """Return the CSV columns after ``t_s``.

    Signals, setpoints (``sp_psi_rad`` too with a heading loop), the active waypoint
    (``ref_north_m``, ``ref_east_m``, ``ref_alt_m``) with guidance, inputs, their increments
    ``du_<input>`` (applied input minus the previous controller step's), positions, true LOE
    (with ``fault_codes``, then each input's ``fault_<input>``: the code of the last fault applied
    to it, :data:`flightsim.sim.faults.FAULT_CODES`),
    ``wind_north_mps``, ``wind_east_mps``, ``wind_down_mps`` on a plant flying in an atmosphere
    (the wind of the step just flown: steady + gusts + turbulence, NED), then
    ``loe_est_<input>`` and ``loe_held_<input>`` (1 while f̂ is held) of every input a loop
    estimates, and ``ma_u_<input>``, ``ma_uf_<input>``: the moving averages of U and Û_f the
    observer bank's ratio is taken from (the TSKF: U and its Û_f, unfiltered), and for every
    input of a loop with fault decisions ``loe_conf_<input>`` (confidence of f̂ in [0, 1], 0:
    unknown), ``loe_reason_<input>`` (0 known, else ``controllers.fdd.loe.UNKNOWN_REASONS``),
    ``fdd_decision_<input>`` (the declared fault type, ``controllers.fdd.decision.
    DECISION_CODES``, 0 none) and ``loe_fault_<input>`` (the declared fault's LOE estimate,
    ``FaultDecider.loe_estimate``: mean f̂ since the declaration, 0 before it); then for each
    MPC loop ``qp_mode_<loop>`` (0 unconstrained optimum, 1 QP, 2 fallback),
    ``qp_iter_<loop>`` (dual iterations) and ``unc_<input>`` (the unconstrained optimum,
    absolute), held like the command between controller steps; then the ``disturbances``
    columns (``dist_input_<input>``, ``dist_rate_<state>``: what acts over the step from the
    row's time) and, for each loop with a Kalman filter that has disturbance states, its
    estimates (:func:`dhat_columns`).
    """
    inputs = plant.input_names
    heading = ("sp_psi_rad",) if controller.heading is not None else ()
    ref = ("ref_north_m", "ref_east_m", "ref_alt_m") if guided else ()
    est = [inputs[j] for _, idx in estimated_inputs(controller) for j in idx]
    dec = [inputs[j] for _, idx in decided_inputs(controller) for j in idx]
    qp = [f"qp_{kind}_{loop.name}" for loop in controller.qp_loops
          for kind in ("mode", "iter")]
    unc = [f"unc_{inputs[j]}" for loop in controller.qp_loops for j in loop.input_index]
    return (*plant.signal_names, *(f"sp_{cv}" for cv in controller.cvs), *heading, *ref,
            *(f"u_{s}" for s in inputs), *(f"du_{s}" for s in inputs),
            *(f"pos_{s}" for s in inputs), *(f"loe_true_{s}" for s in inputs),
            *(f"fault_{s}" for s in inputs if fault_codes),
            *(WIND_COLUMNS if _in_air(plant) else ()),
            *(f"loe_est_{s}" for s in est), *(f"loe_held_{s}" for s in est),
            *(f"ma_u_{s}" for s in est), *(f"ma_uf_{s}" for s in est),
            *(f"loe_conf_{s}" for s in dec), *(f"loe_reason_{s}" for s in dec),
            *(f"fdd_decision_{s}" for s in dec), *(f"loe_fault_{s}" for s in dec),
            *qp, *unc, *disturbances,
            *dhat_columns(controller))


def dhat_columns(controller: Controller) -> tuple[str, ...]:
    """Return the columns of the loops' disturbance estimates d̂, loop order.

    ``dhat_input_<input>`` (input unit), ``dhat_output_<cv>`` (the CV's unit) and
    ``dhat_rate_<state>`` (the state's unit per second), as the filters name them.
    """
    return tuple(name for loop in controller.loops if loop.estimated is not None
                 for name in loop.estimated.disturbance_names)


def dhat_values(controller: Controller) -> np.ndarray:
    """Return the loops' latest d̂ (zeros before a filter's first step), :func:`dhat_columns`."""
    out = []
    for loop in controller.loops:
        est = loop.estimated
        if est is None or not est.disturbance_names:
            continue
        n = len(est.disturbance_names)
        out.append(np.zeros(n) if est.last is None else est.last.d_hat[:n])
    return np.concatenate(out) if out else np.zeros(0)


@dataclass
class Tally:
    """Per-input counts, controller timings and MPC diagnostics of one run.

    ``diagnostics`` is the tail of the CSV row that :func:`history_columns` names after the true
    LOE: per MPC loop its mode code and iterations, then its unconstrained optimum (absolute).
    """

    controller: Controller
    n_inputs: int
    position: np.ndarray = field(init=False)
    rate: np.ndarray = field(init=False)
    clips: np.ndarray = field(init=False)
    controller_ns: list[int] = field(default_factory=list)
    infos: dict[str, list[StepInfo]] = field(init=False)
    diagnostics: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        # rows of one array, which the one-call controller step counts into
        self._counts = np.zeros((3, self.n_inputs), dtype=np.int64)
        self.clips, self.rate, self.position = self._counts
        loops = self.controller.qp_loops
        self.infos = {loop.name: [] for loop in loops}
        self._qp_index = [self.controller.loops.index(loop) for loop in loops]
        self._unc_index = np.array([j for loop in loops for j in loop.input_index], dtype=int)
        self._dithered = any(loop.diagnosed is not None and loop.diagnosed.has_dither
                             for loop in loops)
        n_unc = self._unc_index.size
        # rows of two arrays, which the one-call controller step updates
        self._unc_f = np.zeros((3, n_unc))
        self._unc_min, self._unc_max, self._rate_max = self._unc_f
        self._unc_min[:], self._unc_max[:] = np.inf, -np.inf
        self._unc_i = np.zeros((2, n_unc), dtype=np.int64)
        self._outside, self._over_rate = self._unc_i
        trim = self.controller.u_trim[self._unc_index]
        self.diagnostics = np.concatenate([np.zeros(2 * len(loops)), trim])
        # the MPC inputs' limits with the tolerance, taken once (they do not change in flight)
        lim, j, dt = self.controller.limits, self._unc_index, self.controller.dt_s
        self._low = lim.position_min[j] - LIMIT_TOLERANCE
        self._high = lim.position_max[j] + LIMIT_TOLERANCE
        self._rate_limit = lim.rate_max_per_s[j] + LIMIT_TOLERANCE / dt
        u0 = [loop.u0 for loop in loops]
        #: What the one-call controller step writes its MPC diagnostics into (loop_kernel).
        self._stats = (self.diagnostics,
                       np.ascontiguousarray(np.concatenate(u0) if u0 else np.zeros(0),
                                            dtype=np.float64), self._unc_f, self._unc_i,
                       np.ascontiguousarray([self._low, self._high, self._rate_limit],
                                            dtype=np.float64),
                       np.ascontiguousarray(self._unc_index, dtype=np.int64))
        # per MPC loop: its slot, loop index, step record, trim inputs, unconstrained columns
        nq, start = len(self._qp_index), 2 * len(self._qp_index)
        self._u_unc = self.diagnostics[start:]
        self._slots = []
        for slot, i in enumerate(self._qp_index):
            loop = self.controller.loops[i]
            stop = start + loop.input_index.size
            self._slots.append((slot, i, self.infos[loop.name], loop.u0,
                                self.diagnostics[start:stop]))
            start = stop
        assert start == self.diagnostics.size and nq == len(loops)
        # a compiled run counts in one kernel call per step (same bits as the numpy below)
        self._compiled = bool(self.controller.engine.parts)
        if self._compiled:
            from flightsim.sim import tally_kernel  # numba only for a compiled run

            self._kernel = tally_kernel

    def control(self, controller: Controller, y_meas: np.ndarray, z_ref: np.ndarray,
                input_names: tuple[str, ...], t_s: float,
                positions: np.ndarray | None = None) -> np.ndarray | str:
        """Run one controller step; return the applied command, or why it failed.

        ``positions``: the measured surface positions, for loops that monitor them.
        """
        c0 = time.perf_counter_ns()
        u_prev = controller.u_applied
        fused = controller.fused
        if fused is not None and fused.active:  # loops, clip, counts, diagnostics: one call
            u = fused.control(y_meas, z_ref, self._counts, self._stats)
            if u is None:
                return _non_finite(fused.command, input_names)
            self.controller_ns.append(time.perf_counter_ns() - c0)
            return u
        u_cmd = controller.command(y_meas, z_ref, t_s, positions)
        if self._compiled:  # the finite check, the clip and the counts in one call, same bits
            lim, u = controller.limits, np.empty(u_prev.size)
            if not self._kernel.apply_and_count(
                    u_cmd, u_prev, lim.position_min, lim.position_max, lim.rate_min_per_s,
                    lim.rate_max_per_s, controller.dt_s, LIMIT_TOLERANCE, u, self.clips,
                    self.rate, self.position):
                return _non_finite(u_cmd, input_names)
            controller.u_applied = u
            self.controller_ns.append(time.perf_counter_ns() - c0)
        else:
            if not all_finite(u_cmd):
                return _non_finite(u_cmd, input_names)
            u, clipped = controller.apply(u_cmd)
            self.controller_ns.append(time.perf_counter_ns() - c0)
            self.clips += clipped
            self.rate += controller.limits.rate_violations(u, u_prev, controller.dt_s,
                                                           LIMIT_TOLERANCE)
            self.position += controller.limits.position_violations(u, LIMIT_TOLERANCE)
        if self._qp_index:
            self._diagnose(controller, u_prev)
        return u

    def _law_previous(self, controller: Controller, u_prev: np.ndarray) -> np.ndarray:
        """Return the MPC loops' own previous commands: the applied input minus any dither."""
        own = u_prev[self._unc_index]
        if not self._dithered:
            return own
        return own - np.concatenate([
            loop.diagnosed.previous_dither if loop.diagnosed is not None
            else np.zeros(loop.input_index.size)
            for loop in (controller.loops[i] for i in self._qp_index)])

    def _diagnose(self, controller: Controller, u_prev: np.ndarray) -> None:
        infos, diagnostics = controller.infos, self.diagnostics
        for slot, i, record, u0, u_unc in self._slots:  # u_unc: a view of the diagnostics
            info = infos[i]
            if info is None:  # an MPC loop always reports; keep the columns aligned anyway
                u_unc[:] = u_prev[controller.loops[i].input_index]
            else:
                record.append(info)
                diagnostics[2 * slot] = _MODE_CODE[id(info.mode)]
                diagnostics[2 * slot + 1] = info.iterations
                np.add(u0, info.u_unconstrained, out=u_unc)
        u_unc = self._u_unc
        own = self._law_previous(controller, u_prev)
        if self._compiled:
            self._kernel.unconstrained_stats(u_unc, own, self._low, self._high, self._rate_limit,
                                             controller.dt_s, self._unc_min, self._unc_max,
                                             self._outside, self._rate_max, self._over_rate)
            return
        np.minimum(self._unc_min, u_unc, out=self._unc_min)
        np.maximum(self._unc_max, u_unc, out=self._unc_max)
        self._outside += (u_unc < self._low) | (u_unc > self._high)
        rate = np.abs(u_unc - own) / controller.dt_s
        np.maximum(self._rate_max, rate, out=self._rate_max)
        self._over_rate += rate > self._rate_limit

    def qp_infos(self) -> dict[str, list[StepInfo]]:
        """Return each MPC loop's step diagnostics, in step order."""
        fused = self.controller.fused
        if fused is not None and fused.active:  # recorded by the one-call step
            return fused.qp_infos()
        return {loop: list(infos) for loop, infos in self.infos.items()}

    def unconstrained(self, input_names: tuple[str, ...]) -> dict[str, dict[str, float | int]]:
        """Return the would-be (unconstrained) input statistics per MPC input."""
        fused = self.controller.fused
        stepped = (fused.steps_recorded if fused is not None and fused.active
                   else any(self.infos.values()))
        if not self.infos or not stepped:
            return {}
        lim = self.controller.limits
        out: dict[str, dict[str, float | int]] = {}
        for k, j in enumerate(self._unc_index):
            excess = max(0.0, float(self._unc_max[k] - lim.position_max[j]),
                         float(lim.position_min[j] - self._unc_min[k]))
            out[input_names[j]] = {
                "min": float(self._unc_min[k]), "max": float(self._unc_max[k]),
                "position_excess": excess, "steps_outside_position": int(self._outside[k]),
                "rate_demand_max_per_s": float(self._rate_max[k]),
                "steps_over_rate": int(self._over_rate[k])}
        return out


class FddRow:
    """The FDD part of a CSV row (:func:`initial_fdd_row`'s layout), written in place.

    One preallocated array, rewritten at each controller step from the loops' estimates and
    decisions (no lists, no concatenation); the caller copies it into the row it records.
    ``values`` keeps the initial row until every estimating loop has made its first estimate.

    Parameters
    ----------
    controller
        The controller whose estimating loops are recorded.
    """

    def __init__(self, controller: Controller) -> None:
        self.values = v = initial_fdd_row(controller)
        estimated = estimated_inputs(controller)
        n = sum(len(idx) for _, idx in estimated)
        nd = sum(len(idx) for _, idx in decided_inputs(controller))
        e = d = 0
        #: Per estimating loop: its law, its LOE window fit (None: a TSKF), whether that has a
        #: moving average of U and Û_f, and the views of :attr:`values` it writes (f̂, held,
        #: averaged U and Û_f; with decisions confidence, reason, type and the fault's f̂).
        self._loops: list[tuple[DiagnosedLaw, Any, bool, tuple[np.ndarray, ...]]] = []
        self._controller = controller
        #: Per loop, where its groups start in :attr:`values` (−1: no decisions), for the one-call
        #: controller step's kernel (``loop_kernel.fdd_row``).
        self._offsets = np.full((len(estimated), 8), -1, dtype=np.int64)
        self._started = False
        for slot, (i, idx) in enumerate(estimated):
            diag = controller.loops[i].diagnosed
            assert diag is not None
            m = len(idx)
            starts = [k * n + e for k in range(4)]
            if diag.decider is not None:
                starts += [4 * n + k * nd + d for k in range(4)]
                d += m
            self._offsets[slot, :len(starts)] = starts
            views = tuple(v[a: a + m] for a in starts)
            fit = getattr(diag.estimator, "loe", None)
            averaged = np.size(getattr(fit, "filtered", ())) == 2 * m
            self._loops.append((diag, fit, averaged, views))
            e += m

    def update(self) -> np.ndarray:
        """Rewrite :attr:`values` from the last step's estimates; return it."""
        if not self._started:
            if any(diag.last is None for diag, _, _, _ in self._loops):
                return self.values
            self._started = True
        fused = self._controller.fused
        if fused is not None and fused.active and len(fused.steps) == len(self._loops):
            fused.fdd_row(self.values, self._offsets)  # one compiled call, the same bits
            return self.values
        for diag, fit, averaged, views in self._loops:
            last = diag.last
            assert last is not None
            views[0][:] = last.loe
            views[1][:] = last.held
            if averaged:
                m = views[0].size
                views[2][:] = fit.filtered[:m]
                views[3][:] = fit.filtered[m:]
            else:  # no moving average (TSKF): the input and its estimated effective part
                views[2][:] = diag.last_input
                views[3][:] = last.u_f_hat
            decider = diag.decider
            if decider is None:
                continue
            # not decided on: unwatched, too noisy, or the aircraft outside the models' validity
            # (reasons 6, 5, 7 in that precedence; confidence 0)
            conf, reason, code, fault = views[4:]
            conf[:] = fit.confidence
            reason[:] = fit.reason
            if decider.off_model:
                conf[:] = 0.0
                reason[:] = 7.0
            unreliable, watched = decider.unreliable, decider.watched
            if np.count_nonzero(unreliable):
                conf[unreliable] = 0.0
                reason[unreliable] = 5.0
            if np.count_nonzero(watched) < watched.size:
                conf[~watched] = 0.0
                reason[~watched] = 6.0
            code[:] = decider.code
            fault[:] = decider.loe_estimate
        return self.values


def _non_finite(u_cmd: np.ndarray, input_names: tuple[str, ...]) -> str:
    """Return why a command with non-finite inputs failed, naming them."""
    bad = [s for s, v in zip(input_names, u_cmd, strict=True) if not np.isfinite(v)]
    return f"controller returned a non-finite input for {', '.join(bad)}"


def estimator_ns(controller: Controller) -> np.ndarray:
    """Return the estimators' wall time per controller step (all loops summed), ns.

    Fault estimators and Kalman filters (``state_estimator``) alike.
    """
    per_loop = [np.asarray(loop.diagnosed.estimator_ns, dtype=np.int64)
                for loop in controller.loops
                if loop.diagnosed is not None and loop.diagnosed.estimator_ns]
    per_loop += [np.asarray(loop.estimated.estimator_ns, dtype=np.int64)
                 for loop in controller.loops
                 if loop.estimated is not None and loop.estimated.estimator_ns]
    if not per_loop:
        return np.zeros(0, dtype=np.int64)
    n = min(len(a) for a in per_loop)
    return np.sum([a[:n] for a in per_loop], axis=0)


def row(y: np.ndarray, sp: np.ndarray, ref: np.ndarray, u: np.ndarray, du: np.ndarray,
         plant: Plant, loe: np.ndarray, fdd: np.ndarray, diagnostics: np.ndarray
         ) -> list[np.ndarray]:
    """Return one CSV row after ``t_s`` in :func:`history_columns` order, as its parts."""
    wind = plant.wind_ned_mps() if _in_air(plant) else _NO_WIND  # type: ignore[attr-defined]
    return [y, sp, ref, u, du, plant.surface_positions(), loe, wind, fdd, diagnostics]


#: The wind columns of a plant flying in an atmosphere (NED, m/s).
WIND_COLUMNS: tuple[str, ...] = ("wind_north_mps", "wind_east_mps", "wind_down_mps")
_NO_WIND = np.zeros(0)


def _in_air(plant: Plant) -> bool:
    """Whether ``plant`` flies in an atmosphere (it then reports its wind)."""
    return getattr(plant, "atmosphere", None) is not None
