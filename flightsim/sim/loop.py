"""Flying one run: the closed loop of plant, guidance, controller and estimators, step by step.

At every plant step :func:`fly` injects the faults that are due, reads the signals, stops the run
if they diverged, and when a controller step is due: adds the seeded sensor noise, runs the
guidance (when its own step is due; setpoints are held in between), the controller (its loops'
estimators and laws) and the actuator clip; then it records one row and steps the plant with the
held command. A run that diverges or fails stops with its reason and time. Nothing non-finite is
ever sent to a plant.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from controllers.mpc import StepInfo
from flightsim.plants.base import Plant
from flightsim.progress import ProgressBar
from flightsim.results.summary import QPStats
from flightsim.scenario import DivergenceSpec, Scenario
from flightsim.scenario.schema import TIME_EPS_S
from flightsim.sim.controller import Controller
from flightsim.sim.guided import GuidedSetpoints
from flightsim.sim.history import Recorder, TimeHistory
from flightsim.sim.limits import LIMIT_TOLERANCE
from flightsim.sim.status import QP_MODE_CODE, RunStatus


@dataclass
class Flight:
    """The raw outcome of flying one run (before it becomes a :class:`RunSummary`)."""

    status: RunStatus
    history: TimeHistory
    reason: str | None = None
    event_time_s: float | None = None
    wall_time_s: float = 0.0
    plant_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    controller_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    estimator_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    guidance_ns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    position_violations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    rate_violations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    clips: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    qp: dict[str, QPStats] = field(default_factory=dict)
    unconstrained: dict[str, dict[str, float | int]] | None = None


class DivergenceCheck:
    """Decides when a run has diverged; only the signals the plant has are checked.

    Parameters
    ----------
    names
        The plant's signal names.
    spec
        The thresholds.
    """

    def __init__(self, names: tuple[str, ...], spec: DivergenceSpec) -> None:
        self.names = names
        self.spec = spec
        self._alt = names.index("alt_m") if "alt_m" in names else None
        self._alpha = names.index("alpha_rad") if "alpha_rad" in names else None
        self._speed = names.index("airspeed_mps") if "airspeed_mps" in names else None

    def reason(self, y: np.ndarray) -> str | None:
        """Return why signals ``y`` count as diverged, or None."""
        spec = self.spec
        if not np.isfinite(y).all():
            bad = [n for n, v in zip(self.names, y, strict=True) if not np.isfinite(v)]
            return f"non-finite signal(s): {', '.join(bad)}"
        if self._alt is not None and y[self._alt] < spec.min_alt_m:
            return f"altitude {y[self._alt]:.1f} m below {spec.min_alt_m:g} m"
        if self._alpha is not None and abs(y[self._alpha]) > spec.max_abs_alpha_rad:
            return f"|alpha| {abs(y[self._alpha]):.3f} rad above {spec.max_abs_alpha_rad:g} rad"
        if self._speed is not None and not (spec.min_airspeed_mps <= y[self._speed]
                                            <= spec.max_airspeed_mps):
            return (f"airspeed {y[self._speed]:.1f} m/s outside "
                    f"{spec.min_airspeed_mps:g}..{spec.max_airspeed_mps:g} m/s")
        return None


def estimated_inputs(controller: Controller) -> list[tuple[int, np.ndarray]]:
    """Return, per loop with an estimator, (loop index, plant indices of its inputs)."""
    return [(i, loop.input_index) for i, loop in enumerate(controller.loops)
            if loop.diagnosed is not None and loop.diagnosed.estimator is not None]


def history_columns(plant: Plant, controller: Controller, *, guided: bool = False
                    ) -> tuple[str, ...]:
    """Return the CSV columns after ``t_s``.

    Signals, setpoints (``sp_psi_rad`` too with a heading loop), the active waypoint
    (``ref_north_m``, ``ref_east_m``, ``ref_alt_m``) with guidance, inputs, their increments
    ``du_<input>`` (applied input minus the previous controller step's), positions, true LOE, then
    ``loe_est_<input>`` and ``loe_held_<input>`` (1 while f̂ is held) of every input a loop
    estimates, and ``ma_u_<input>``, ``ma_uf_<input>``: the moving averages of U and Û_f the
    observer bank's ratio is taken from (the TSKF: U and its Û_f, unfiltered); then for each
    MPC loop ``qp_mode_<loop>`` (0 unconstrained optimum, 1 QP, 2 fallback),
    ``qp_iter_<loop>`` (dual iterations) and ``unc_<input>`` (the unconstrained optimum,
    absolute), held like the command between controller steps.
    """
    inputs = plant.input_names
    heading = ("sp_psi_rad",) if controller.heading is not None else ()
    ref = ("ref_north_m", "ref_east_m", "ref_alt_m") if guided else ()
    est = [inputs[j] for _, idx in estimated_inputs(controller) for j in idx]
    qp = [f"qp_{kind}_{loop.name.value}" for loop in controller.qp_loops
          for kind in ("mode", "iter")]
    unc = [f"unc_{inputs[j]}" for loop in controller.qp_loops for j in loop.input_index]
    return (*plant.signal_names, *(f"sp_{cv}" for cv in controller.cvs), *heading, *ref,
            *(f"u_{s}" for s in inputs), *(f"du_{s}" for s in inputs),
            *(f"pos_{s}" for s in inputs), *(f"loe_true_{s}" for s in inputs),
            *(f"loe_est_{s}" for s in est), *(f"loe_held_{s}" for s in est),
            *(f"ma_u_{s}" for s in est), *(f"ma_uf_{s}" for s in est), *qp, *unc)


@dataclass
class _Tally:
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
        self.position = np.zeros(self.n_inputs, dtype=int)
        self.rate = np.zeros(self.n_inputs, dtype=int)
        self.clips = np.zeros(self.n_inputs, dtype=int)
        loops = self.controller.qp_loops
        self.infos = {loop.name.value: [] for loop in loops}
        self._qp_index = [self.controller.loops.index(loop) for loop in loops]
        self._unc_index = np.array([j for loop in loops for j in loop.input_index], dtype=int)
        n_unc = self._unc_index.size
        self._unc_min = np.full(n_unc, np.inf)
        self._unc_max = np.full(n_unc, -np.inf)
        self._outside = np.zeros(n_unc, dtype=int)
        self._rate_max = np.zeros(n_unc)
        self._over_rate = np.zeros(n_unc, dtype=int)
        trim = self.controller.u_trim[self._unc_index]
        self.diagnostics = np.concatenate([np.zeros(2 * len(loops)), trim])

    def control(self, controller: Controller, y_meas: np.ndarray, z_ref: np.ndarray,
                input_names: tuple[str, ...], t_s: float) -> np.ndarray | str:
        """Run one controller step; return the applied command, or why it failed."""
        c0 = time.perf_counter_ns()
        u_cmd = controller.command(y_meas, z_ref, t_s)
        if not np.all(np.isfinite(u_cmd)):
            bad = [s for s, v in zip(input_names, u_cmd, strict=True) if not np.isfinite(v)]
            return f"controller returned a non-finite input for {', '.join(bad)}"
        u_prev = controller.u_applied
        u, clipped = controller.apply(u_cmd)
        self.controller_ns.append(time.perf_counter_ns() - c0)
        self.clips += clipped
        self.rate += controller.limits.rate_violations(u, u_prev, controller.dt_s)
        self.position += controller.limits.position_violations(u)
        if self._qp_index:
            self._diagnose(controller, u_prev)
        return u

    def _diagnose(self, controller: Controller, u_prev: np.ndarray) -> None:
        unc = []
        for slot, i in enumerate(self._qp_index):
            loop, info = controller.loops[i], controller.infos[i]
            if info is None:  # an MPC loop always reports; keep the columns aligned anyway
                unc.append(u_prev[loop.input_index])
                continue
            self.infos[loop.name.value].append(info)
            self.diagnostics[2 * slot] = QP_MODE_CODE[info.mode]
            self.diagnostics[2 * slot + 1] = info.iterations
            unc.append(loop.u0 + info.u_unconstrained)
        u_unc = np.concatenate(unc)
        self.diagnostics[2 * len(self._qp_index):] = u_unc
        lim = controller.limits
        j = self._unc_index
        self._unc_min = np.minimum(self._unc_min, u_unc)
        self._unc_max = np.maximum(self._unc_max, u_unc)
        self._outside += (u_unc < lim.min[j] - LIMIT_TOLERANCE) | (u_unc > lim.max[j]
                                                                   + LIMIT_TOLERANCE)
        rate = np.abs(u_unc - u_prev[j]) / controller.dt_s
        self._rate_max = np.maximum(self._rate_max, rate)
        self._over_rate += rate > lim.rate_max_per_s[j] + LIMIT_TOLERANCE / controller.dt_s

    def qp_stats(self) -> dict[str, QPStats]:
        """Return the QP statistics of each MPC loop."""
        return {loop: QPStats.from_infos(infos) for loop, infos in self.infos.items()}

    def unconstrained(self, input_names: tuple[str, ...]) -> dict[str, dict[str, float | int]]:
        """Return the would-be (unconstrained) input statistics per MPC input."""
        if not self.infos or not any(self.infos.values()):
            return {}
        lim = self.controller.limits
        out: dict[str, dict[str, float | int]] = {}
        for k, j in enumerate(self._unc_index):
            excess = max(0.0, float(self._unc_max[k] - lim.max[j]),
                         float(lim.min[j] - self._unc_min[k]))
            out[input_names[j]] = {
                "min": float(self._unc_min[k]), "max": float(self._unc_max[k]),
                "position_excess": excess, "steps_outside_position": int(self._outside[k]),
                "rate_demand_max_per_s": float(self._rate_max[k]),
                "steps_over_rate": int(self._over_rate[k])}
        return out


def fly(scenario: Scenario, plant: Plant, controller: Controller,
        guided: GuidedSetpoints | None = None, progress: ProgressBar | None = None) -> Flight:
    """Fly one run from trim; see the module docstring for the order of events in a step.

    ``guided`` (reset here) generates the setpoints of the CVs it commands; the others follow
    the scenario's schedules. ``progress`` is told the simulated time at every controller step.
    """
    dt = scenario.plant_dt_s
    n_steps = int(round(scenario.duration_s / dt))
    every = int(round(controller.dt_s / dt))
    names, inputs = plant.signal_names, plant.input_names
    recorder = Recorder(history_columns(plant, controller, guided=guided is not None),
                        n_steps + 1)
    check = DivergenceCheck(names, scenario.divergence)
    schedules = [scenario.setpoint(cv) for cv in controller.cvs]
    guided_slots = ([(i, cv) for i, cv in enumerate(controller.cvs) if cv in guided.commands]
                    if guided is not None else [])
    std = np.zeros(len(names))
    for sig, s in scenario.noise.measurement_std:
        std[names.index(sig)] = s
    rng = np.random.default_rng(scenario.seed)
    faults = list(scenario.faults)
    loe = np.zeros(len(inputs))
    plant_ns = np.zeros(n_steps, dtype=np.int64)
    guidance_ns: list[int] = []
    tally = _Tally(controller, len(inputs))
    estimated = estimated_inputs(controller)
    n_est = sum(len(idx) for _, idx in estimated)
    # f̂ 0 and held until estimated, then the averaged U and Û_f
    fdd = np.concatenate([np.zeros(n_est), np.ones(n_est), np.zeros(2 * n_est)])

    y0 = plant.signals()
    controller.reset(y0)
    if guided is not None:
        guided.reset()
    heading = controller.heading
    u = controller.u_applied.copy()
    du = np.zeros(len(inputs))
    sp = np.concatenate([controller.cv_trim, [heading.psi_trim_rad] if heading else []])
    ref = guided.active_waypoint_m if guided is not None else np.zeros(0)
    status, reason, event_t = RunStatus.COMPLETED, None, None
    wall0 = time.perf_counter()
    k, t = 0, 0.0
    try:
        for k in range(n_steps + 1):
            t = k * dt
            while faults and faults[0].t_s <= t + TIME_EPS_S:
                f = faults.pop(0)
                plant.set_effectiveness(f.surface, 1.0 + f.loe)
                loe[inputs.index(f.surface)] = plant.get_effectiveness(f.surface) - 1.0
            y = plant.signals()
            why = check.reason(y)
            if why is not None:
                status, reason, event_t = RunStatus.DIVERGED, why, t
                if np.all(np.isfinite(y)):
                    recorder.append(t, _row(y, sp, ref, u, du, plant, loe, fdd,
                                            tally.diagnostics))
                break
            if k % every == 0 and k < n_steps:
                y_meas = y + std * rng.standard_normal(len(names))
                scheduled = np.array([s.value_at(t) for s in schedules])
                if guided is not None:
                    g0 = time.perf_counter_ns()
                    command = guided.update(t, y_meas)
                    guidance_ns.append(time.perf_counter_ns() - g0)
                    for i, cv in guided_slots:
                        scheduled[i] = command.deviations[cv]
                    ref = guided.active_waypoint_m
                z_ref = controller.setpoints(t, scheduled, y_meas)
                sp = controller.cv_trim + z_ref
                if heading is not None:
                    sp = np.append(sp, heading.psi_trim_rad + heading.psi_ref_dev(t))
                applied = tally.control(controller, y_meas, z_ref, inputs, t)
                if isinstance(applied, str):
                    status, reason, event_t = RunStatus.FAILED, applied, t
                    break
                du = applied - u
                u = applied
                if estimated:
                    fdd = _fdd_row(controller, estimated, fdd)
                if progress is not None:
                    progress.update(t)
            recorder.append(t, _row(y, sp, ref, u, du, plant, loe, fdd, tally.diagnostics))
            if k == n_steps:
                break
            p0 = time.perf_counter_ns()
            plant.step(u)
            plant_ns[k] = time.perf_counter_ns() - p0
    except Exception as exc:  # a plant or controller error ends this run only
        status, reason, event_t = RunStatus.FAILED, f"{type(exc).__name__}: {exc}", t
    return Flight(status=status, history=recorder.history(), reason=reason, event_time_s=event_t,
                  wall_time_s=time.perf_counter() - wall0, plant_ns=plant_ns[:k],
                  controller_ns=np.array(tally.controller_ns, dtype=np.int64),
                  estimator_ns=_estimator_ns(controller),
                  guidance_ns=np.array(guidance_ns, dtype=np.int64),
                  position_violations=tally.position, rate_violations=tally.rate,
                  clips=tally.clips, qp=tally.qp_stats(),
                  unconstrained=tally.unconstrained(inputs) or None)


def _fdd_row(controller: Controller, estimated: list[tuple[int, np.ndarray]],
             previous: np.ndarray) -> np.ndarray:
    """Return [f̂, held flags, averaged U, averaged Û_f] of every estimated input."""
    loe, held, ma_u, ma_uf = [], [], [], []
    for i, _ in estimated:
        diag = controller.loops[i].diagnosed
        last = diag.last if diag is not None else None
        if diag is None or last is None:
            return previous
        loe.append(last.loe)
        held.append(last.held.astype(float))
        averaged = getattr(getattr(diag.estimator, "loe", None), "filtered", None)
        m = last.loe.size
        if averaged is not None and np.size(averaged) == 2 * m:
            ma_u.append(np.asarray(averaged[:m], dtype=float))
            ma_uf.append(np.asarray(averaged[m:], dtype=float))
        else:  # no moving average (TSKF): the input and its estimated effective part
            ma_u.append(np.asarray(diag.last_input, dtype=float))
            ma_uf.append(np.asarray(last.u_f_hat, dtype=float))
    return np.concatenate(loe + held + ma_u + ma_uf)


def _estimator_ns(controller: Controller) -> np.ndarray:
    """Return the estimators' wall time per controller step (all loops summed), ns."""
    per_loop = [np.asarray(loop.diagnosed.estimator_ns, dtype=np.int64)
                for loop in controller.loops
                if loop.diagnosed is not None and loop.diagnosed.estimator_ns]
    if not per_loop:
        return np.zeros(0, dtype=np.int64)
    n = min(len(a) for a in per_loop)
    return np.sum([a[:n] for a in per_loop], axis=0)


def _row(y: np.ndarray, sp: np.ndarray, ref: np.ndarray, u: np.ndarray, du: np.ndarray,
         plant: Plant, loe: np.ndarray, fdd: np.ndarray, diagnostics: np.ndarray) -> np.ndarray:
    return np.concatenate([y, sp, ref, u, du, plant.surface_positions(), loe, fdd, diagnostics])
