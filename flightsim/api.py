"""The Python API: fly a scenario in memory (:func:`simulate`) or as the CLI does (:func:`run`).

:func:`simulate` returns a :class:`Flight` (the time history by signal name, the run's summary
as typed fields, figures) and writes nothing; :func:`run` flies every plant × controller of a
scenario into an output folder and returns a :class:`RunSet`. Both take a :class:`Scenario`, a
mapping of the YAML keys, or a path. ``docs/api.md`` walks through them.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.ids import RunId
from flightsim.onerun import fly_run, summary_of
from flightsim.output import (
    EXIT_BAD_INPUT,
    RESOLVED_NAME,
    SUMMARY_NAME,
    claimed_output_folder,
    exit_status,
)
from flightsim.parallel import default_jobs
from flightsim.results.csv import read_history_csv, write_history_csv
from flightsim.results.seeds import OverSeeds, over_seeds
from flightsim.results.summary import RunSummary
from flightsim.runner import run_scenario
from flightsim.scenario import ControllerSpec, PlantKind, Scenario, load_scenario
from flightsim.scenario.build import build_setups
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import ActuatorLimits
from flightsim.sim.status import RunStatus

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from flightsim.flightgear.live import Live

#: What the API accepts as a scenario.
ScenarioLike = Scenario | Mapping[str, Any] | str | Path


def as_scenario(scenario: ScenarioLike) -> Scenario:
    """Return ``scenario`` validated: a Scenario as it is, a mapping or a file loaded.

    A string or path may also be a shipped scenario's name (``"helix_faults"``), as on the
    command line.
    """
    if isinstance(scenario, Scenario):
        return scenario
    return load_scenario(scenario)


@dataclass(frozen=True)
class Flight:
    """One flown run: its time history by signal name, its summary, its figures.

    Modelled on python-control's ``TimeResponseData``: ``flight["alt_m"]`` is a signal,
    ``flight.t_s`` the time, ``flight.units`` the unit of each column, ``flight.success`` and
    ``flight.message`` how it ended.

    Attributes
    ----------
    run
        Which run (plant, controller, and its seed when one was chosen: ``run.seed``).
    history
        The time history, the same columns as the run's CSV.
    summary
        The run's metrics as typed fields (what summary.json holds for it).
    reference_m
        The guidance's reference waypoints (N, 3: north_m, east_m, alt_m), or None.
    cvs
        The controller's CVs (and ``psi_rad`` with a heading loop), for the figures.
    limits
        The actuator limits of the plant's inputs, for the figures (None if not set up).
    dt_s
        The controller's sampling time, seconds.
    """

    run: RunId
    history: TimeHistory
    summary: RunSummary
    reference_m: np.ndarray | None = None
    cvs: tuple[str, ...] = ()
    limits: ActuatorLimits | None = None
    dt_s: float | None = None

    @property
    def status(self) -> RunStatus:
        """How the flight ended (completed, diverged, failed)."""
        return self.summary.status

    @property
    def success(self) -> bool:
        """Whether the flight flew its whole duration."""
        return self.summary.status is RunStatus.COMPLETED

    @property
    def message(self) -> str:
        """Why it stopped early (empty when it completed)."""
        return self.summary.reason or ""

    @property
    def t_s(self) -> np.ndarray:
        """Sample times, seconds."""
        return self.history.t_s

    @property
    def signals(self) -> tuple[str, ...]:
        """The signal names (the CSV's columns after ``t_s``), units in the names."""
        return self.history.names

    @property
    def units(self) -> dict[str, str]:
        """Unit of every column."""
        return self.history.units

    def __getitem__(self, name: str) -> np.ndarray:
        """Return the samples of signal ``name`` (``"t_s"`` gives the time)."""
        return self.history[name]

    def __contains__(self, name: object) -> bool:
        return name in self.history

    def to_pandas(self) -> pd.DataFrame:
        """Return the time history as a DataFrame: the CSV's columns, units in ``df.attrs``."""
        import pandas as pd

        table = np.column_stack([self.history.t_s, self.history.data])
        frame = pd.DataFrame(table, columns=list(self.history.columns))
        frame.attrs["units"] = self.units
        frame.attrs["run"] = self.run.name
        return frame

    def to_csv(self, path: str | Path) -> Path:
        """Write the time history as the command line's CSV (atomically); return the path."""
        target = Path(path)
        write_history_csv(self.history, target)
        return target

    def plot(self, kind: str = "run", **options: Any) -> Figure:
        """Return a figure of this flight (``flightsim.plots.KINDS`` lists the kinds).

        ``run`` (default) draws the CVs against their setpoints and the inputs against their
        limits; ``cvs``, ``inputs``, ``loe``, ``filtered-inputs``, ``path``, ``ground-track``
        and ``altitude`` as in the run folder's figures. Options override the defaults taken
        from the flight (``cvs``, ``limits``, ``dt_s``, ``reference_points_m``, ``title``).
        """
        from flightsim.plots import figure

        defaults: dict[str, Any] = {"title": f"{self.run.name} ({self.status.value})"}
        if kind in ("run", "overview"):
            defaults.update(cvs=list(self.cvs), limits=self.limits)
        elif kind == "inputs":
            defaults.update(dt_s=self.dt_s, limits=self.limits)
        elif kind in ("path", "ground-track", "altitude") and self.reference_m is not None:
            defaults["reference_points_m"] = self.reference_m
        return figure(kind, self.history, **{**defaults, **options})


def _pick(scenario: Scenario, plant: str | PlantKind | None, controller: str | None
          ) -> tuple[PlantKind, ControllerSpec]:
    """Return the plant kind and controller spec a :func:`simulate` call names."""
    kinds = [p.value for p in scenario.plants]
    name = kinds[0] if plant is None else str(plant)  # a PlantKind is its value
    if name not in kinds:
        raise FlightsimError(f"{scenario.name}: plant {name!r} is not one of the scenario's "
                             f"plants ({', '.join(kinds)})")
    names = [c.name for c in scenario.controllers]
    chosen = names[0] if controller is None else controller
    if chosen not in names:
        raise FlightsimError(f"{scenario.name}: controller {chosen!r} is not one of the "
                             f"scenario's controllers ({', '.join(names)})")
    return PlantKind(name), scenario.controllers[names.index(chosen)]


def _seed(scenario: Scenario, seed: int | None) -> int | None:
    """Return the seed a :func:`simulate` call flies (None: the scenario's single ``seed``)."""
    if seed is None:
        return scenario.seeds[0] if scenario.seeds else None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= seed < 2**63:
        raise FlightsimError(f"{scenario.name}: seed must be an integer 0 <= seed < 2**63, "
                             f"got {seed!r}")
    return int(seed)


def simulate(scenario: ScenarioLike, plant: str | PlantKind | None = None,
             controller: str | None = None, seed: int | None = None, *,
             live: Live | None = None) -> Flight:
    """Fly one run of a scenario in memory and return it; nothing is written.

    Parameters
    ----------
    scenario
        A :class:`Scenario`, a mapping of the YAML keys, or a scenario file.
    plant
        ``"jsbsim"`` or ``"linear"``; default the scenario's first plant.
    controller
        A controller name of the scenario; default its first controller.
    seed
        The seed of the run's random draws (sensor noise), any integer 0 ≤ seed < 2⁶³; the
        run is then named ``<plant>-<controller>-s<seed>``. Default: the first of the
        scenario's ``seeds``, or (without ``seeds``) its ``seed``, the run named as in a run
        folder.
    live
        Stream the flight to FlightGear and/or hold it to wall-clock time
        (:class:`flightsim.flightgear.Live`, ``docs/flightgear.md``).

    Returns
    -------
    Flight
        The flight; ``flight.success`` is False (with ``flight.message``) when it diverged,
        failed or could not be set up, as in a run folder's summary.

    Raises
    ------
    FlightsimError
        For an invalid scenario (:class:`~flightsim.errors.ScenarioError`), a plant or
        controller the scenario does not have, or a seed that is not such an integer.
    """
    sc = as_scenario(scenario)
    kind, spec = _pick(sc, plant, controller)
    if live is not None:
        live.check()
    run_seed = _seed(sc, seed)
    setup = build_setups(_only(sc, kind))[kind]
    flown = fly_run(sc, setup, spec, kind, seed=run_seed, live=live)
    summary = summary_of(sc, flown)
    history = (flown.record.history if flown.record is not None
               else TimeHistory(np.zeros(0), (), np.zeros((0, 0))))
    cvs = tuple(spec.cvs) + (("psi_rad",) if sc.heading_loop is not None else ())
    return Flight(run=flown.run, history=history, summary=summary,
                  reference_m=flown.reference_m, cvs=cvs, limits=flown.limits, dt_s=spec.dt_s)


def _only(scenario: Scenario, kind: PlantKind) -> Scenario:
    """Return the scenario with only the plant ``kind`` (builds only what the run needs)."""
    from dataclasses import replace

    return replace(scenario, plants=(kind,))


@dataclass(frozen=True)
class RunSet:
    """The runs of a scenario flown into an output folder (what ``flightsim run`` leaves).

    Attributes
    ----------
    folder
        The scenario's output folder (``<out>/<name>/``).
    runs
        Every run's summary, plant by plant (then controller, then seed), in summary.json's
        order.
    scenario
        The resolved scenario.
    """

    folder: Path
    runs: tuple[RunSummary, ...]
    scenario: Scenario

    @property
    def exit_status(self) -> int:
        """0 when every run completed, 1 otherwise (the command line's exit status)."""
        return exit_status(self.runs)

    @property
    def names(self) -> tuple[str, ...]:
        """The runs' names."""
        return tuple(r.name for r in self.runs)

    def __len__(self) -> int:
        return len(self.runs)

    def __iter__(self) -> Iterator[RunSummary]:
        return iter(self.runs)

    @property
    def over_seeds(self) -> dict[str, OverSeeds]:
        """With seeds: per ``<plant>-<controller>``, each metric over the completed seeds.

        The same as summary.json's ``over_seeds`` (:mod:`flightsim.results.seeds`); empty for
        a scenario without ``seeds``.
        """
        return over_seeds(self.runs)

    def __getitem__(self, key: str | RunId) -> RunSummary:
        """Return a run's summary by name (``"jsbsim-empc"``, ``"jsbsim-empc-s3"``) or RunId."""
        name = key.name if isinstance(key, RunId) else key
        for r in self.runs:
            if r.name == name:
                return r
        raise KeyError(f"no run {name!r}; runs are {', '.join(self.names)}")

    def history(self, key: str | RunId) -> TimeHistory:
        """Return a run's time history, read from its CSV."""
        run = self[key]
        if run.timeseries is None:
            raise FlightsimError(f"run {run.name!r} has no time history ({run.status.value}: "
                                 f"{run.reason})")
        return read_history_csv(self.folder / run.timeseries)

    def to_pandas(self) -> pd.DataFrame:
        """Return one row per run: identity, status and the headline metrics.

        With seeds, a ``seed`` column follows ``controller``.
        """
        import pandas as pd

        seeded = any(r.seed is not None for r in self.runs)
        rows = []
        for r in self.runs:
            rows.append({
                "run": r.name, "plant": r.plant, "controller": r.controller,
                **({"seed": r.seed} if seeded else {}), "status": r.status.value,
                "reason": r.reason, "event_time_s": r.event_time_s,
                "path_rms_m": r.path_error_m.rms if r.path_error_m else None,
                "path_max_m": r.path_error_m.max if r.path_error_m else None,
                "altitude_max_m": r.altitude_error_m.max if r.altitude_error_m else None,
                "fault_estimate_error": (r.fault_estimate_error.max
                                         if r.fault_estimate_error else None),
                "qp_solves": r.qp.solves if r.qp else None,
                "qp_fallbacks": r.qp.fallbacks if r.qp else None,
                "constraint_violations": r.constraint_violations,
                "real_time_factor": r.real_time_factor,
            })
        return pd.DataFrame(rows)

    @classmethod
    def load(cls, folder: str | Path) -> RunSet:
        """Read a run folder back (its summary.json and resolved scenario)."""
        path = Path(folder)
        try:
            doc = json.loads((path / SUMMARY_NAME).read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise FlightsimError(f"{path}: not a readable run folder ({exc})") from None
        runs = tuple(RunSummary.from_json(r) for r in doc["runs"])
        return cls(folder=path, runs=runs, scenario=load_scenario(path / RESOLVED_NAME))


def run(scenario: ScenarioLike, out: str | Path = "runs", *, jobs: int | None = 1,
        plots: bool = True, force: bool = False, quiet: bool = False,
        fig_format: str = "png", dpi: float | None = None,
        progress: bool | None = None, live: Live | None = None) -> RunSet:
    """Fly every plant × controller (× seed) of a scenario into ``out/<name>/``, as the CLI does.

    Parameters
    ----------
    scenario
        A :class:`Scenario`, a mapping of the YAML keys, or a scenario file.
    out
        Parent of the scenario's output folder.
    jobs
        Processes for the runs and figures (1: this one; None: one per core, at most one per
        run).
    plots
        Draw the figures (also needs ``outputs.plots`` in the scenario).
    force
        Replace an existing run folder of the same name.
    quiet
        Print nothing (the command line prints a line per run and the table of runs) and draw
        no progress bars.
    progress
        Draw progress bars with an ETA, per run and over the runs (workers' runs included);
        None: on a terminal or in Jupyter, or as ``FLIGHTSIM_PROGRESS`` (0 / 1) says.
    fig_format
        File format of the figures: ``"png"``, ``"pdf"`` or ``"svg"``.
    dpi
        Resolution of the figures, dots per inch (None: 150,
        :data:`flightsim.plots.save.DPI`).
    live
        Stream every run to FlightGear and/or hold it to wall-clock time
        (:class:`flightsim.flightgear.Live`): the runs are then flown one after another in
        this process (``jobs`` must be 1 or None).

    Returns
    -------
    RunSet
        The runs' summaries and the folder.

    Raises
    ------
    FlightsimError
        For an invalid scenario, figure format or dpi, or an output folder that cannot be used
        (nothing is written), or ``live`` with ``jobs`` > 1.
    """
    from flightsim.plots.save import DPI, FigureStyle

    try:
        style = FigureStyle(fig_format, DPI if dpi is None else dpi)
    except ValueError as exc:
        raise FlightsimError(str(exc)) from None
    sc = as_scenario(scenario)
    folder = Path(out) / sc.name
    if live is not None and jobs not in (None, 1):
        raise FlightsimError(f"--jobs {jobs} with --flightgear or --realtime: live runs are "
                             "flown one after another in one process (leave --jobs out)")
    if live is not None:
        live.check()  # an unknown host: refused before anything is written
    workers = default_jobs(len(sc.run_names)) if jobs is None else jobs
    # Held for the whole run; with force the old results stay until the new ones are in.
    with claimed_output_folder(folder, force=force) as target, (
            contextlib.redirect_stdout(io.StringIO()) if quiet else contextlib.nullcontext()):
        runs = run_scenario(sc, target, plots=plots and sc.outputs.plots, jobs=workers,
                            style=style, progress=False if quiet else progress, live=live)
    return RunSet(folder=folder, runs=tuple(runs), scenario=sc)


def run_scenario_file(path: str | Path, out_dir: str | Path, plots: bool, force: bool = False,
                      jobs: int | None = 1, fig_format: str = "png",
                      dpi: float | None = None, progress: bool | None = None,
                      live: Live | None = None) -> int:
    """Fly a scenario file as ``flightsim run`` does and return the exit status.

    0 when every run completed, 1 when any diverged or failed, 2 for bad input (an invalid
    scenario or an unusable output folder: one line on stderr, nothing written).
    """
    try:
        runs = run(Path(path), out_dir, jobs=jobs, plots=plots, force=force,
                   fig_format=fig_format, dpi=dpi, progress=progress, live=live)
    except FlightsimError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"wrote {runs.folder / SUMMARY_NAME}")
    return runs.exit_status


__all__: Sequence[str] = ("Flight", "RunSet", "ScenarioLike", "as_scenario", "run",
                          "run_scenario_file", "simulate")
