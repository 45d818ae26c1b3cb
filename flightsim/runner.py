"""The scenario runner: fly every plant × controller combination and write the results.

``python -m flightsim run FILE`` calls :func:`run_scenario_file`. For each run the plant starts at
trim with healthy surfaces; at every plant step the runner injects the faults that are due, reads
the signals, stops the run if they diverged, runs the controller when its step is due (on the
signals plus seeded sensor noise), clips the command to the actuator limits, records one row and
steps the plant with the held command. A run that diverges or fails stops with its reason and
time; the others go on. Nothing non-finite is ever sent to a plant.

Output folder ``<out>/<scenario name>/``: ``scenario.resolved.yaml`` first, then ``summary.json``
(every run ``"pending"``), rewritten after each run; per run ``<run>.csv`` and ``<run>.png``.
Every file is written atomically, so the folder holds only whole files at any moment.

:func:`record_qps` flies the same runs without writing anything and returns every QP the MPCs
solved (for ``qp-check``).
"""

from __future__ import annotations

import shutil
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from controllers.mpc import StepInfo
from flightsim import __version__
from flightsim.control import Controller, build_controller
from flightsim.errors import FlightsimError, ScenarioError
from flightsim.limits import F16_LIMITS, LIMIT_TOLERANCE, ActuatorLimit, LimitSet
from flightsim.linear_plant import LinearPlant
from flightsim.metrics import schedule_steps, step_metrics
from flightsim.models import LinearModel
from flightsim.plant import Plant
from flightsim.qprecord import RecordedQP
from flightsim.results import (
    QP_MODE_CODE,
    QPStats,
    Recorder,
    RunStatus,
    RunSummary,
    TimeHistory,
    Timing,
    atomic_write_text,
    tracking_stats,
    write_summary,
)
from flightsim.scenario import (
    ControllerSpec,
    DivergenceSpec,
    LoopName,
    PlantKind,
    Scenario,
    dump_resolved,
    load_scenario,
)
from flightsim.scenario.schema import TIME_EPS_S

#: Exit statuses: all runs completed / any diverged or failed / bad input (nothing flown).
EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT = 0, 1, 2

RESOLVED_NAME = "scenario.resolved.yaml"
SUMMARY_NAME = "summary.json"


class OutputFolderError(FlightsimError):
    """An output folder that cannot be used (it exists without --force, or is not a run folder)."""


@dataclass(frozen=True)
class PlantSetup:
    """What the runs on one plant kind need.

    Attributes
    ----------
    kind
        Plant kind.
    make
        Returns the plant at trim with healthy surfaces (a fresh plant or a reset one).
    models
        The linear model of each loop the controllers are designed on (SI, about trim).
    """

    kind: PlantKind
    make: Callable[[], Plant]
    models: Mapping[LoopName, LinearModel]

    @property
    def hardware(self) -> Mapping[str, ActuatorLimit]:
        """Actuator limits the plant itself enforces (JSBSim's FCS), by surface."""
        return F16_LIMITS if self.kind is PlantKind.JSBSIM else {}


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
    position_violations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    rate_violations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    clips: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    qp: dict[str, QPStats] = field(default_factory=dict)
    unconstrained: dict[str, dict[str, float | int]] | None = None


def run_scenario_file(path: Path, out_dir: Path, plots: bool, force: bool = False) -> int:
    """Load a scenario, fly all its runs into ``out_dir/<name>/`` and return the exit status.

    Parameters
    ----------
    path
        Scenario YAML file.
    out_dir
        Parent of the scenario's output folder.
    plots
        Write a PNG per run (also needs ``outputs.plots`` in the scenario).
    force
        Replace an existing output folder (without it, an existing folder is refused).

    Returns
    -------
    int
        0 when every run completed, 1 when any diverged or failed, 2 for bad input (an invalid
        scenario or an unusable output folder; nothing is written).
    """
    try:
        scenario = load_scenario(path)
        folder = prepare_output_folder(Path(out_dir) / scenario.name, force=force)
    except (ScenarioError, OutputFolderError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    runs = run_scenario(scenario, folder, plots=plots and scenario.outputs.plots)
    print(f"wrote {folder / SUMMARY_NAME}")
    return exit_status(runs)


def exit_status(runs: list[RunSummary]) -> int:
    """Return 0 when every run completed, else 1."""
    ok = all(r.status is RunStatus.COMPLETED for r in runs)
    return EXIT_OK if ok else EXIT_RUN_FAILED


def prepare_output_folder(folder: Path, *, force: bool) -> Path:
    """Create an empty output folder; an existing one is refused, or replaced with ``force``.

    Only a folder that looks like a run folder (it holds summary.json or the resolved scenario)
    or an empty one is replaced, so a mistyped ``--out`` cannot delete unrelated files.
    """
    if folder.exists() or folder.is_symlink():
        if not force:
            raise OutputFolderError(f"output folder {folder} already exists; pass --force to "
                                    "replace it, or choose another --out")
        if not folder.is_dir() or folder.is_symlink():
            raise OutputFolderError(f"{folder} exists and is not a folder; not replacing it")
        is_run = (folder / SUMMARY_NAME).exists() or (folder / RESOLVED_NAME).exists()
        if not is_run and any(folder.iterdir()):
            raise OutputFolderError(f"{folder} is not a flightsim run folder (no {SUMMARY_NAME}); "
                                    "not replacing it")
        shutil.rmtree(folder)
    try:
        folder.mkdir(parents=True)
    except OSError as exc:
        raise OutputFolderError(f"cannot create output folder {folder}: {exc.strerror}") from None
    return folder


def run_scenario(scenario: Scenario, folder: Path, *, plots: bool) -> list[RunSummary]:
    """Fly every run of ``scenario`` and write its files into the (empty) ``folder``."""
    atomic_write_text(folder / RESOLVED_NAME, dump_resolved(scenario))
    extra = {"description": scenario.description, "seed": scenario.seed,
             "source": str(scenario.source) if scenario.source else None,
             "resolved_scenario": RESOLVED_NAME, "flightsim_version": __version__}
    pending = [(p, c) for p in scenario.plants for c in scenario.controllers]
    runs = [RunSummary(name=f"{p.value}-{c.name}", plant=p.value, controller=c.name,
                       controller_type=c.type.value, status=RunStatus.PENDING)
            for p, c in pending]
    write_summary(folder / SUMMARY_NAME, scenario.name, runs, finished=False, extra=extra)
    try:
        setups = build_setups(scenario)
        for i, (kind, spec) in enumerate(pending):
            setup = setups[kind]
            if isinstance(setup, str):
                runs[i] = _failed(runs[i], setup)
            else:
                runs[i] = fly_and_write(scenario, setup, spec, folder, plots=plots)
            print(_one_line(runs[i]))
            write_summary(folder / SUMMARY_NAME, scenario.name, runs,
                          finished=i == len(pending) - 1, extra=extra)
    except KeyboardInterrupt:  # leave a valid summary: finished runs kept, the rest marked
        runs = [replace(r, status=RunStatus.INTERRUPTED) if r.status is RunStatus.PENDING else r
                for r in runs]
        write_summary(folder / SUMMARY_NAME, scenario.name, runs, finished=True, extra=extra)
        raise
    return runs


def _failed(run: RunSummary, reason: str) -> RunSummary:
    return RunSummary(name=run.name, plant=run.plant, controller=run.controller,
                      controller_type=run.controller_type, status=RunStatus.FAILED,
                      reason=reason, event_time_s=0.0)


def _one_line(run: RunSummary) -> str:
    line = f"{run.name}: {run.status.value}"
    if run.reason:
        line += f" at t = {run.event_time_s or 0.0:.2f} s ({run.reason})"
    if run.real_time_factor is not None:
        line += (f"; {run.sim_time_s:.1f} s simulated in {run.wall_time_s:.2f} s "
                 f"({run.real_time_factor:.0f}x real time)")
    return line


# --- plants -----------------------------------------------------------------------------------


def build_setups(scenario: Scenario) -> dict[PlantKind, PlantSetup | str]:
    """Build each plant kind the scenario names; a kind that cannot be built maps to its reason."""
    dt = scenario.plant_dt_s
    if scenario.model is not None:
        return {kind: _model_setup(scenario, kind) for kind in scenario.plants}
    assert scenario.aircraft is not None
    try:
        from flightsim.setup import prepare_f16
        from flightsim.trim import TrimCondition

        trim = scenario.aircraft.trim
        prepared = prepare_f16(TrimCondition(altitude_m=trim.altitude_m,
                                             airspeed_mps=trim.airspeed_mps), dt)
    except Exception as exc:  # trim failure, JSBSim error: every run fails with the reason
        reason = f"preparing the F-16 failed: {exc}"
        return dict.fromkeys(scenario.plants, reason)
    models = {LoopName.LONGITUDINAL: prepared.lon, LoopName.LATERAL: prepared.lat}

    def jsbsim() -> Plant:
        prepared.plant.reset()
        return prepared.plant

    def linear() -> Plant:
        return LinearPlant.aircraft(prepared.lon, prepared.lat, dt)

    makers = {PlantKind.JSBSIM: jsbsim, PlantKind.LINEAR: linear}
    return {kind: PlantSetup(kind, makers[kind], models) for kind in scenario.plants}


def _model_setup(scenario: Scenario, kind: PlantKind) -> PlantSetup | str:
    from flightsim import library

    assert scenario.model is not None and kind is PlantKind.LINEAR
    dt = scenario.plant_dt_s
    try:
        models = {loop: library.to_si(library.load_model(name))
                  for loop, name in scenario.model.loops}
    except FlightsimError as exc:
        return f"loading the model failed: {exc}"
    if LoopName.LOOP in models:
        only = models[LoopName.LOOP]
        return PlantSetup(kind, lambda: LinearPlant.from_model(only, dt), models)
    lon, lat = models[LoopName.LONGITUDINAL], models[LoopName.LATERAL]
    alt0 = None
    if "alt_m" not in lon.states:
        alt0 = library.trim_altitude_m(dict(scenario.model.loops)[LoopName.LONGITUDINAL])
    return PlantSetup(kind, lambda: LinearPlant.aircraft(lon, lat, dt, alt0_m=alt0), models)


# --- one run ----------------------------------------------------------------------------------


def fly_and_write(scenario: Scenario, setup: PlantSetup, spec: ControllerSpec, folder: Path, *,
                  plots: bool) -> RunSummary:
    """Fly one run and write its CSV (and PNG); return its summary entry."""
    name = f"{setup.kind.value}-{spec.name}"
    base = RunSummary(name=name, plant=setup.kind.value, controller=spec.name,
                      controller_type=spec.type.value, status=RunStatus.PENDING)
    try:
        plant, controller, limits = setup_run(scenario, setup, spec)
    except Exception as exc:  # a plant that will not build, a design that fails
        return _failed(base, f"setting up the run failed: {exc}")
    flight = fly(scenario, plant, controller)
    csv_name = f"{name}.csv"
    flight.history.write_csv(folder / csv_name)
    plot_name = None
    if plots:
        from flightsim.plots import plot_run

        try:
            plot_run(flight.history, controller, limits, folder / f"{name}.png",
                     title=f"{scenario.name}: {name} ({flight.status.value})")
            plot_name = f"{name}.png"
        except Exception as exc:  # a plot must not lose a run's results
            print(f"warning: {name}: plot failed: {exc}", file=sys.stderr)
    return summarise(scenario, base, flight, controller, limits, csv_name, plot_name)


def setup_run(scenario: Scenario, setup: PlantSetup, spec: ControllerSpec
              ) -> tuple[Plant, Controller, LimitSet]:
    """Make the plant and build the controller of one run; return them and the input limits.

    The limits are the scenario's (defaults overridden per surface, then by the controller's
    own ``limits``), narrowed by what the plant itself enforces (JSBSim's actuators), so the
    controller's clip and its MPC constraints are never wider than the hardware.
    """
    plant = setup.make()
    by_surface = {lim.surface: lim for lim in scenario.limits_for(spec)}
    limits = LimitSet.from_limits([by_surface[s] for s in plant.input_names])
    limits = limits.intersect(setup.hardware)
    controller = build_controller(spec, setup.models, plant.signal_names, plant.input_names,
                                  limits, plant.trim_inputs(), heading=scenario.heading_loop)
    return plant, controller, limits


def record_qps(path: Path) -> dict[str, list[RecordedQP]]:
    """Fly every run of a scenario file and return the QPs its controllers solved.

    Nothing is written (no output folder, no plots). Runs whose controllers solve no QP (LQR, an
    unconstrained MPC, or a run that could not be set up) map to an empty list.

    Parameters
    ----------
    path
        Scenario YAML file.

    Returns
    -------
    dict
        Run name (``<plant>-<controller>``) → every QP the MPC loops actually invoked, in solve
        order (not the steps where the unconstrained optimum met the constraints).

    Raises
    ------
    ScenarioError
        When the scenario is invalid.
    """
    scenario = load_scenario(path)
    setups = build_setups(scenario)
    out: dict[str, list[RecordedQP]] = {}
    for kind in scenario.plants:
        for spec in scenario.controllers:
            name = f"{kind.value}-{spec.name}"
            setup = setups[kind]
            out[name] = []
            if isinstance(setup, str):
                continue
            try:
                plant, controller, _ = setup_run(scenario, setup, spec)
            except Exception:  # the same runs fail in ``run``; nothing to record
                continue
            recorder = controller.record_qps(name)
            fly(scenario, plant, controller)
            out[name] = recorder.records
    return out


def summarise(scenario: Scenario, base: RunSummary, flight: Flight, controller: Controller,
              limits: LimitSet, csv_name: str, plot_name: str | None) -> RunSummary:
    """Turn a :class:`Flight` into the run's summary entry."""
    h = flight.history
    changes = [s.last_change_s for s in scenario.setpoints] + [f.t_s for f in scenario.faults]
    if scenario.heading_loop is not None:
        changes.append(scenario.heading_loop.psi_setpoints.last_change_s)
    settled_from = max(changes, default=0.0) + scenario.outputs.settle_s
    tracked = list(controller.cvs)
    if controller.heading is not None:
        tracked.append("psi_rad")
    qp = None
    if flight.qp:
        qp = QPStats.merge(list(flight.qp.values())).to_json()
        qp["by_loop"] = {loop: stats.to_json() for loop, stats in flight.qp.items()}
    by_surface = {s: {"position": int(p), "rate": int(r)} for s, p, r in
                  zip(limits.names, flight.position_violations, flight.rate_violations,
                      strict=True)}
    return RunSummary(
        name=base.name, plant=base.plant, controller=base.controller,
        controller_type=base.controller_type, status=flight.status, reason=flight.reason,
        event_time_s=flight.event_time_s, timeseries=csv_name, plot=plot_name,
        sim_time_s=float(h.t_s[-1]) if h.t_s.size else 0.0, wall_time_s=flight.wall_time_s,
        constraint_violations=int(flight.position_violations.sum()
                                  + flight.rate_violations.sum()),
        violations_by_surface=by_surface,
        input_clips={s: int(c) for s, c in zip(limits.names, flight.clips, strict=True)},
        timing={"plant": Timing.from_ns(flight.plant_ns),
                "controller": Timing.from_ns(flight.controller_ns)},
        tracking_error=tracking_stats(h, tracked, settled_from),
        units=h.units,
        qp=qp,
        unconstrained_input=flight.unconstrained,
        step_response=step_responses(scenario, controller, h),
    )


def step_responses(scenario: Scenario, controller: Controller, h: TimeHistory
                   ) -> dict[str, list[dict[str, object]]]:
    """Return the step metrics (:func:`flightsim.metrics.step_metrics`) of every setpoint step.

    Per CV with a schedule (and ``psi_rad`` with a heading loop): one entry per change of the
    setpoint, measured on the absolute CV against the absolute setpoint (trim + schedule), over
    the window up to the CV's next change or the end of the run.
    """
    schedules = [(cv, scenario.setpoint(cv).steps, trim)
                 for cv, trim in zip(controller.cvs, controller.cv_trim, strict=True)]
    if controller.heading is not None:
        schedules = [x for x in schedules if x[0] != "phi_rad"]
        schedules.append(("psi_rad", controller.heading.spec.psi_setpoints.steps,
                          controller.heading.psi_trim_rad))
    out: dict[str, list[dict[str, object]]] = {}
    if h.t_s.size < 2:
        return out
    end = float(h.t_s[-1])
    for cv, steps, trim in schedules:
        entries = []
        for t0, t1, before, after in schedule_steps(steps, scenario.duration_s):
            if t0 >= end:
                break
            y = h[cv]
            if cv.startswith("psi"):  # unwrap so that a heading step across ±π stays a step
                y = np.unwrap(y)
            try:
                m = step_metrics(h.t_s, y, t_step_s=t0, t_end_s=min(t1, end),
                                 setpoint_from=trim + before, setpoint_to=trim + after)
            except ValueError:
                continue
            entries.append(m.to_json())
        if entries:
            out[cv] = entries
    return out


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


def history_columns(plant: Plant, controller: Controller) -> tuple[str, ...]:
    """Return the CSV columns after ``t_s``.

    Signals, setpoints (``sp_psi_rad`` too with a heading loop), inputs, positions, true LOE;
    then for each MPC loop ``qp_mode_<loop>`` (0 unconstrained optimum, 1 QP, 2 fallback),
    ``qp_iter_<loop>`` (dual iterations) and ``unc_<input>`` (the unconstrained optimum,
    absolute), held like the command between controller steps.
    """
    inputs = plant.input_names
    heading = ("sp_psi_rad",) if controller.heading is not None else ()
    qp = [f"qp_{kind}_{loop.name.value}" for loop in controller.qp_loops
          for kind in ("mode", "iter")]
    unc = [f"unc_{inputs[j]}" for loop in controller.qp_loops for j in loop.input_index]
    return (*plant.signal_names, *(f"sp_{cv}" for cv in controller.cvs), *heading,
            *(f"u_{s}" for s in inputs), *(f"pos_{s}" for s in inputs),
            *(f"loe_true_{s}" for s in inputs), *qp, *unc)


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


def fly(scenario: Scenario, plant: Plant, controller: Controller) -> Flight:
    """Fly one run from trim; see the module docstring for the order of events in a step."""
    dt = scenario.plant_dt_s
    n_steps = int(round(scenario.duration_s / dt))
    every = int(round(controller.dt_s / dt))
    names, inputs = plant.signal_names, plant.input_names
    recorder = Recorder(history_columns(plant, controller), n_steps + 1)
    check = DivergenceCheck(names, scenario.divergence)
    schedules = [scenario.setpoint(cv) for cv in controller.cvs]
    std = np.zeros(len(names))
    for sig, s in scenario.noise.measurement_std:
        std[names.index(sig)] = s
    rng = np.random.default_rng(scenario.seed)
    faults = list(scenario.faults)
    loe = np.zeros(len(inputs))
    plant_ns = np.zeros(n_steps, dtype=np.int64)
    tally = _Tally(controller, len(inputs))

    controller.reset(plant.signals())
    heading = controller.heading
    u = controller.u_applied.copy()
    sp = np.concatenate([controller.cv_trim, [heading.psi_trim_rad] if heading else []])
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
                    recorder.append(t, _row(y, sp, u, plant, loe, tally.diagnostics))
                break
            if k % every == 0 and k < n_steps:
                y_meas = y + std * rng.standard_normal(len(names))
                z_ref = controller.setpoints(t, np.array([s.value_at(t) for s in schedules]),
                                             y_meas)
                sp = controller.cv_trim + z_ref
                if heading is not None:
                    sp = np.append(sp, heading.psi_trim_rad + heading.psi_ref_dev(t))
                applied = tally.control(controller, y_meas, z_ref, inputs, t)
                if isinstance(applied, str):
                    status, reason, event_t = RunStatus.FAILED, applied, t
                    break
                u = applied
            recorder.append(t, _row(y, sp, u, plant, loe, tally.diagnostics))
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
                  position_violations=tally.position, rate_violations=tally.rate,
                  clips=tally.clips, qp=tally.qp_stats(),
                  unconstrained=tally.unconstrained(inputs) or None)


def _row(y: np.ndarray, sp: np.ndarray, u: np.ndarray, plant: Plant, loe: np.ndarray,
         diagnostics: np.ndarray) -> np.ndarray:
    return np.concatenate([y, sp, u, plant.surface_positions(), loe, diagnostics])
