"""``python -m flightsim``: a thin command line over the library.

Each subcommand is a small function that calls the library and returns the exit status:
0 success, 1 a run diverged or failed, 2 bad input (one line on stderr, no traceback);
130 / 143 when stopped by SIGINT / SIGTERM (:mod:`flightsim.interrupts`).
"""

from __future__ import annotations

import argparse
import errno
import io
import json
import os
import signal
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.interrupts import Stopped, stop_on_signals


def _condition(args: argparse.Namespace) -> Any:
    from flightsim.plants.trim import TrimCondition

    return TrimCondition(altitude_m=args.altitude_m, airspeed_mps=args.airspeed_mps,
                         heading_rad=args.heading_rad)


def _scenario_path(text: str) -> Path:
    from flightsim.resources import scenario_file

    return scenario_file(text)


def _cmd_run(args: argparse.Namespace) -> int:
    from flightsim import parallel

    path = _scenario_path(args.file)
    parallel.prestart(_workers_ahead(args, path), progress=_bars(args))
    try:
        from flightsim.api import run_scenario_file

        return run_scenario_file(path, Path(args.out), plots=not args.no_plots,
                                 force=args.force, jobs=args.jobs, fig_format=args.fig_format,
                                 dpi=args.dpi, progress=args.progress, live=_live(args))
    finally:
        parallel.discard_prestarted()


def _workers_ahead(args: argparse.Namespace, path: Path) -> int:
    """Return the worker processes ``run`` will start (0 when unsure: they start as before)."""
    from flightsim.parallel import default_jobs, runs_in_file

    if args.jobs == 1 or args.flightgear is not None or args.realtime:
        return 0
    runs = runs_in_file(path)
    if runs is None:
        return 0
    return max(0, min(args.jobs or default_jobs(runs), runs) - 1)


def _bars(args: argparse.Namespace) -> bool:
    """Whether ``run`` draws progress bars (its workers then report on a queue)."""
    from flightsim.progress import progress_wanted

    return progress_wanted(args.progress)


def _live(args: argparse.Namespace) -> Any:
    """Return the run's :class:`~flightsim.flightgear.live.Live` options (None: none given)."""
    if args.flightgear is None and not args.realtime:
        if args.fg_rate is not None:
            raise FlightsimError("--fg-rate: needs --flightgear HOST:PORT")
        return None
    from flightsim.flightgear.live import DEFAULT_RATE_HZ, Live, check_rate

    rate = DEFAULT_RATE_HZ if args.fg_rate is None else check_rate(_number(args.fg_rate,
                                                                           "--fg-rate"))
    return Live(flightgear=args.flightgear, rate_hz=rate, realtime=args.realtime)


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise FlightsimError(f"{what}: expected a number, got {text!r}") from None


def _cmd_replay(args: argparse.Namespace) -> int:
    from flightsim.flightgear.live import parse_endpoint
    from flightsim.flightgear.replay import replay

    endpoint = parse_endpoint(args.flightgear)
    speed = _number(args.speed, "--speed")

    def started(stats: Any) -> None:
        print(f"replaying {args.csv} to {endpoint}: {stats.packets} packets, "
              f"{stats.duration_s:.2f} s of flight at {speed:g}x (Ctrl-C stops)", flush=True)

    stats = replay(Path(args.csv), endpoint, speed=speed, rate_hz=_number(args.rate, "--rate"),
                   on_start=started)
    print(f"sent {stats.packets} packets to {endpoint}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from flightsim.campaign import sweep

    table = sweep(args.file, args.out, executor=args.executor, workers=args.workers,
                  scheduler=args.scheduler, force=args.force, plots=not args.no_plots,
                  progress=args.progress)
    stats = table.attrs["stats"]
    print(stats.line())
    print(f"wrote {Path(table.attrs['folder']) / 'campaign.parquet'} ({len(table)} rows)")
    return 0 if stats.failed_cases == 0 else 1


def _cmd_scenarios(args: argparse.Namespace) -> int:
    import shutil

    from flightsim.resources import shipped_scenarios
    from flightsim.scenario.fields import read_yaml

    files = shipped_scenarios()
    if args.copy is None:
        for f in files:
            doc = read_yaml(f)
            text = str(doc.get("description", "")).strip().split("\n")[0] if isinstance(
                doc, dict) else ""
            print(f"{f.stem:<28} {text[:70]}")
        print(f"\n{len(files)} shipped scenarios in {files[0].parent if files else '-'}; "
              "run one with: flightsim run <name>")
        return 0
    target = Path(args.copy)
    clashes = [f.name for f in files if (target / f.name).exists()]
    if clashes and not args.force:
        raise FlightsimError(f"{target}: {', '.join(clashes)} already exist; pass --force to "
                             "overwrite them")
    target.mkdir(parents=True, exist_ok=True)
    for f in files:
        shutil.copyfile(f, target / f.name)
    print(f"copied {len(files)} scenarios to {target}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from flightsim.scenario import load_scenario

    scenario = load_scenario(_scenario_path(args.file))
    names = list(dict.fromkeys(run.group.name for run in scenario.run_ids))
    seeds = f" once per seed {', '.join(map(str, scenario.seeds))} (<run>-s<seed>)" \
        if scenario.seeds else ""
    guidance = scenario.guidance
    auto = (f"; guidance radius_m: auto = {guidance.radius_m:.0f} m"
            if getattr(guidance, "radius_auto", False) else "")
    print(f"{args.file}: valid scenario {scenario.name!r}, {len(scenario.run_names)} run(s): "
          f"{', '.join(names)}{seeds}; {scenario.duration_s:g} s{auto}")
    return 0


def _cmd_trim(args: argparse.Namespace) -> int:
    from flightsim.plants.jsbsim import JSBSimPlant
    from flightsim.plants.prepare import trim_aircraft

    result = trim_aircraft(JSBSimPlant(), _condition(args))
    data = result.to_json()
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"Straight-and-level trim at {result.condition.describe()}:")
    for key in ("alpha_rad", "theta_rad", "beta_rad", "throttle", "elevator_rad", "aileron_rad",
                "rudder_rad"):
        print(f"  {key:<14} {data[key]: .6g}")
    print("  residual accelerations:")
    for key, value in data["residuals"].items():
        print(f"    {key:<12} {value: .3e}")
    return 0


def _model_json(model: Any, modes: list[dict[str, object]]) -> dict[str, Any]:
    eigs = model.eigenvalues()
    return {
        "name": model.name, "states": list(model.states), "inputs": list(model.inputs),
        "A": model.A.tolist(), "B": model.B.tolist(),
        "eigenvalues": [[float(e.real), float(e.imag)] for e in eigs], "modes": modes,
    }


def _cmd_linearize(args: argparse.Namespace) -> int:
    from flightsim.plants.prepare import prepare_aircraft
    from flightsim.tools.fgcheck import compare_with_fglinearization
    from flightsim.tools.modes import lateral_modes, longitudinal_modes

    prepared = prepare_aircraft(_condition(args))
    lin = prepared.linearization
    data: dict[str, Any] = {
        "trim": prepared.trim.to_json(),
        "longitudinal": _model_json(lin.longitudinal,
                                    longitudinal_modes(lin.longitudinal.eigenvalues())),
        "lateral": _model_json(lin.lateral, lateral_modes(lin.lateral.eigenvalues())),
        "coupling": lin.coupling,
        "fglinearization_max_rel_error": None,
    }
    if not args.no_fg_check:
        check = compare_with_fglinearization(prepared)
        data["fglinearization_max_rel_error"] = check.max_rel_error
        data["fglinearization_full_model"] = {"max_rel_error": check.full_max_rel_error,
                                              "worst_entry": check.full_worst_entry}
    text = json.dumps(data, indent=2)
    if args.out:
        from flightsim.results.files import atomic_write_text

        atomic_write_text(Path(args.out), text + "\n")
    if args.json:
        print(text)
    else:
        _print_linearization(data)
    return 0


def _print_linearization(data: dict[str, Any]) -> None:
    with np.printoptions(precision=4, suppress=True, linewidth=120):
        for part in ("longitudinal", "lateral"):
            block = data[part]
            print(f"{part}: states {block['states']}, inputs {block['inputs']}")
            print("A =\n" + str(np.array(block["A"])))
            print("B =\n" + str(np.array(block["B"])))
            for mode in block["modes"]:
                re, im = mode["eigenvalue"]
                print(f"  {mode['mode']:<24} {re: .4f} {im:+.4f}j")
    print(f"neglected coupling (relative): {data['coupling']}")
    if data["fglinearization_max_rel_error"] is not None:
        print(f"FGLinearization max relative error: {data['fglinearization_max_rel_error']:.2e}")


def _cmd_qp_check(args: argparse.Namespace) -> int:
    from flightsim.plots.save import FORMATS
    from flightsim.tools.qpcheck import check_qps, format_report, scenario_records

    if args.iterations and Path(args.iterations).suffix.lower() not in FORMATS:
        raise FlightsimError(f"--iterations {args.iterations}: the figure must end in one of "
                             f"{', '.join(FORMATS)}")
    records = scenario_records(_scenario_path(args.file))
    report = check_qps(records)
    data: dict[str, Any] = report.to_json()
    text = format_report(report, args.file)
    if args.iterations:  # thesis Fig. B.1: Hildreth and PQP per QP, cold and warm
        from flightsim.plots.qp_iterations import plot_iterations
        from flightsim.tools.qpiterations import (
            format_iterations,
            iteration_traces,
            loop_diagnostics,
        )

        traces, diagnostics = iteration_traces(records), loop_diagnostics(records)
        plot_iterations(traces, Path(args.iterations), title=f"{args.file}: QP iterations")
        data["iterations"] = [t.row() for t in traces]
        data["iteration_diagnostics"] = [d.to_json() for d in diagnostics]
        text += "\n" + format_iterations(traces, diagnostics)
        text += f"\nwrote {args.iterations}"
    print(json.dumps(data, indent=2) if args.json else text)
    return 0


def _cmd_stability(args: argparse.Namespace) -> int:
    from flightsim.plots.save import FORMATS
    from flightsim.scenario import load_scenario
    from flightsim.tools.stability import format_stability, scenario_stability

    if args.plot and Path(args.plot).suffix.lower() not in FORMATS:  # before any work
        suffix = Path(args.plot).suffix or "no suffix"
        raise FlightsimError(f"--plot {args.plot}: unknown figure file suffix {suffix!r}; "
                             f"use one of {', '.join(FORMATS)}")
    path = _scenario_path(args.file)
    results = scenario_stability(path)
    if args.plot:
        from flightsim.plots.poles import plot_poles

        name = load_scenario(path).name if path.is_file() else path.stem  # the title, not the path
        plot_poles(results, Path(args.plot), title=f"{name}: open vs closed loop")
    if args.json:
        print(json.dumps({"loops": [r.to_json() for r in results],
                          "plot": args.plot or None}, indent=2))
    else:
        print(format_stability(results))
        if args.plot:
            print(f"wrote {args.plot}")
    return 0


def _add_condition(p: argparse.ArgumentParser) -> None:
    p.add_argument("--altitude-m", type=float, default=3048.0, help="altitude (default 3048 m)")
    p.add_argument("--airspeed-mps", type=float, default=152.4,
                   help="true airspeed (default 152.4 m/s)")
    p.add_argument("--heading-rad", type=float, default=0.0,
                   help="true heading, rad from north towards east (default 0)")
    p.add_argument("--json", action="store_true", help="print JSON")


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 < value <= 2400.0:
        raise argparse.ArgumentTypeError(f"expected a number in (0, 2400], got {text}")
    return value


def _add_progress(p: argparse.ArgumentParser) -> None:
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bars with an ETA on stderr (default: only on a terminal; "
                        "FLIGHTSIM_PROGRESS=0 or 1 sets the default)")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {value}")
    return value


_DESCRIPTION = """\
Fly model predictive controllers with actuator fault diagnosis on JSBSim's nonlinear F-16 and
on its linear models, and study the results.

Start with:  flightsim run helix_faults     (the main job; results in runs/helix_faults/)
             flightsim scenarios            (the shipped scenarios, by name)"""

_EPILOG = """\
Every COMMAND has its own help: flightsim COMMAND --help.
Exit status: 0 success; 1 a run diverged or failed; 2 bad input (one line on stderr);
130 / 143 when stopped by Ctrl-C / SIGTERM (finished runs are kept)."""


def _prog() -> str:
    """Return how the user called us: ``flightsim`` (console script) or ``python -m flightsim``."""
    return "python -m flightsim" if Path(sys.argv[0]).name == "__main__.py" else "flightsim"


class _Subcommands:
    """``add_subparsers`` whose subcommands show their one-line help as their description."""

    def __init__(self, action: Any) -> None:
        self._action = action

    def add_parser(self, name: str, *, help: str) -> argparse.ArgumentParser:
        text = help[0].upper() + help[1:] + "."
        parser: argparse.ArgumentParser = self._action.add_parser(name, help=help,
                                                                  description=text)
        return parser


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand."""
    from flightsim import __version__

    parser = argparse.ArgumentParser(
        prog=_prog(), description=_DESCRIPTION, epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"flightsim {__version__}")
    sub = _Subcommands(parser.add_subparsers(dest="command", required=True, metavar="COMMAND"))

    run = sub.add_parser("run", help="fly every plant x controller of a scenario file")
    run.add_argument("file", help="scenario YAML, or the name of a shipped scenario")
    run.add_argument("--out", default="runs", help="output folder (default ./runs)")
    run.add_argument("--no-plots", action="store_true", help="skip the figures")
    run.add_argument("--fig-format", choices=("png", "pdf", "svg"), default="png",
                     help="file format of the figures (default png)")
    run.add_argument("--dpi", type=_positive_float, default=None,
                     help="resolution of PNG figures, dots per inch (default 150)")
    run.add_argument("--force", action="store_true", help="replace an existing output folder")
    run.add_argument("--jobs", type=_positive_int, default=None,
                     help="worker processes for the runs and figures (default: one per core, "
                          "at most one per run; 1 flies them in this process)")
    _add_progress(run)
    run.add_argument("--flightgear", metavar="HOST:PORT", default=None,
                     help="stream each run live to FlightGear over UDP (FGNetFDM packets; "
                          "JSBSim runs through JSBSim's own FlightGear output); the runs are "
                          "then flown one after another in this process (no --jobs); see "
                          "docs/flightgear.md")
    run.add_argument("--fg-rate", metavar="HZ", default=None,
                     help="packets per simulated second for --flightgear (default 30)")
    run.add_argument("--realtime", action="store_true",
                     help="hold each flight to wall-clock time (with or without --flightgear; "
                          "the runs one after another)")
    run.set_defaults(func=_cmd_run)

    rep = sub.add_parser("replay", help="replay a recorded run's CSV to FlightGear")
    rep.add_argument("csv", metavar="RUN_CSV", help="a run's CSV (runs/<scenario>/<run>.csv)")
    rep.add_argument("--flightgear", metavar="HOST:PORT", required=True,
                     help="where FlightGear listens (fgfs --fdm=null "
                          "--native-fdm=socket,in,60,,PORT,udp)")
    rep.add_argument("--speed", metavar="X", default="1",
                     help="simulated seconds per wall second (default 1: as flown)")
    rep.add_argument("--rate", metavar="HZ", default="30",
                     help="packets per simulated second (default 30)")
    rep.set_defaults(func=_cmd_replay)

    sw = sub.add_parser("sweep", help="fly a campaign (axes over scenario keys) into one table")
    sw.add_argument("file", help="campaign YAML, or the name of a shipped campaign")
    sw.add_argument("--out", default="runs", help="output folder (default ./runs)")
    sw.add_argument("--executor", choices=("local", "dask"), default="local",
                    help="local worker processes (default) or a Dask cluster")
    sw.add_argument("--workers", type=_positive_int, default=None,
                    help="worker processes (default: one per core)")
    sw.add_argument("--scheduler", metavar="ADDRESS", default=None,
                    help="an existing Dask scheduler (tcp://host:8786); implies --executor dask")
    sw.add_argument("--force", action="store_true",
                    help="start afresh instead of resuming an existing campaign folder")
    sw.add_argument("--no-plots", action="store_true", help="skip the envelope figures")
    _add_progress(sw)
    sw.set_defaults(func=_cmd_sweep)

    scen = sub.add_parser("scenarios", help="list the shipped scenarios, or copy them")
    scen.add_argument("--copy", metavar="DIR", help="copy the shipped scenario files into DIR")
    scen.add_argument("--force", action="store_true", help="overwrite files of the same name")
    scen.set_defaults(func=_cmd_scenarios)

    val = sub.add_parser("validate", help="check a scenario file without flying it")
    val.add_argument("file", help="scenario YAML, or the name of a shipped scenario")
    val.set_defaults(func=_cmd_validate)

    trim = sub.add_parser("trim", help="trim the JSBSim F-16 for straight-and-level flight")
    _add_condition(trim)
    trim.set_defaults(func=_cmd_trim)

    lin = sub.add_parser("linearize", help="trim and linearise the JSBSim F-16")
    _add_condition(lin)
    lin.add_argument("--out", help="also write the JSON to this file")
    lin.add_argument("--no-fg-check", action="store_true",
                     help="skip the cross-check against jsbsim's FGLinearization")
    lin.set_defaults(func=_cmd_linearize)

    qp = sub.add_parser("qp-check", help="fly a scenario, re-solve every MPC QP with every solver "
                        "and compare with OSQP")
    qp.add_argument("file", help="scenario YAML, or the name of a shipped scenario")
    qp.add_argument("--json", action="store_true", help="print JSON")
    qp.add_argument("--iterations", metavar="FIG",
                    help="also re-solve with Hildreth and PQP cold and warm, print their "
                         "iterations and write them per QP to FIG (thesis Fig. B.1)")
    qp.set_defaults(func=_cmd_qp_check)

    stab = sub.add_parser("stability", help="open- and closed-loop poles of a scenario's MPC "
                          "loops (thesis section 2.7)")
    stab.add_argument("file", help="scenario YAML, or the name of a shipped scenario")
    stab.add_argument("--json", action="store_true", help="print JSON")
    stab.add_argument("--plot", metavar="FILE", help="also write a z-plane pole plot (PNG, "
                      "PDF or SVG by the file's suffix)")
    stab.set_defaults(func=_cmd_stability)
    return parser


#: OSError numbers that mean a path the user gave cannot be used (exit 2, like bad input);
#: any other (a full disk, an I/O error) is a failure while working (exit 1).
_BAD_PATH_ERRNOS = frozenset({errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOENT,
                              errno.ENOTDIR, errno.EISDIR, errno.EEXIST, errno.ENAMETOOLONG})


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return the exit status."""
    _tolerant_streams()
    warnings.formatwarning = _one_line_warning
    args = build_parser().parse_args(argv)
    try:
        with stop_on_signals():
            status: int = args.func(args)
    except FlightsimError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt as exc:
        stop = exc if isinstance(exc, Stopped) else Stopped(signal.SIGINT)
        print(f"interrupted by {stop.signal_name}", file=sys.stderr)
        return stop.exit_status
    except BrokenPipeError:  # `flightsim trim --json | head`: the reader has gone
        _silence_stdout()
        return 128 + signal.SIGPIPE
    except OSError as exc:  # a path that cannot be written, a full disk: one line, no traceback
        from flightsim.output import EXIT_BAD_INPUT, EXIT_RUN_FAILED

        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT if exc.errno in _BAD_PATH_ERRNOS else EXIT_RUN_FAILED
    return status


def _one_line_warning(message: Warning | str, category: type[Warning], filename: str,
                      lineno: int, line: str | None = None) -> str:
    """Format a library's warning (scipy, numpy) as one line, not a source excerpt."""
    text = " ".join(str(message).split())
    where = Path(filename).name
    return f"warning: {category.__name__}: {text} ({where}:{lineno})\n"


def _tolerant_streams() -> None:
    """Let output that the terminal's encoding lacks (the table's "—") print as "?"."""
    for stream in (sys.stdout, sys.stderr):
        if isinstance(stream, io.TextIOWrapper) and stream.encoding.lower() not in (
                "utf-8", "utf8"):
            stream.reconfigure(errors="replace")


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush raises nothing."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    finally:
        os.close(devnull)
