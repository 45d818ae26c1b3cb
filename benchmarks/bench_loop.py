"""Cost of the closed loop against JSBSim's own step, and of the whole main job.

    python benchmarks/bench_loop.py [SCENARIO] [--repeats N] [--skip-run]

Part 1 flies every run of the scenario in this process (no files), once per engine
(``engine: reference`` then ``compiled``, side by side), and reports, per run, the median wall
time per step of the plant, of the control laws, of the estimators and of the guidance, and the
loop's own cost (laws + estimators + guidance) per controller step and amortised per plant step,
beside the median cost of one JSBSim step of this F-16 measured in the same process (the F-16
held at trim with its trim inputs, ``plant.step`` only). The compiled engine's one-off compile
(or cache load) is printed apart.

Part 2 times ``python -m flightsim run SCENARIO`` (all runs, figures included) in a subprocess,
``--repeats`` times per engine (the engines in turn), and samples the resident memory of its
whole process tree (the parent and its workers) every 50 ms; it prints the median wall time and
the largest summed RSS, and the ratio of that wall time to JSBSim alone flying the same
simulated time (every run's duration in plant steps × the JSBSim step).

JSBSim's step is measured before and after part 1 and after each round of part 2; the ratios
use the smallest of those medians (on a shared machine the least disturbed, which makes the
ratios the conservative ones), and every sample is printed.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_guidance, build_plan, build_setups, setup_run
from flightsim.sim.engine import Engine
from flightsim.sim.loop import fly

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "helix_faults.yaml"


def jsbsim_step_us(steps: int = 5000, repeats: int = 5) -> float:
    """Return the median wall time of one JSBSim F-16 step at trim, µs."""
    from flightsim.plants.prepare import prepare_aircraft
    from flightsim.plants.trim import TrimCondition

    prepared = prepare_aircraft(TrimCondition(altitude_m=3048.0, airspeed_mps=152.4), 0.01)
    plant = prepared.plant
    u = plant.trim_inputs()
    samples = []
    for _ in range(repeats):
        plant.reset()
        t0 = time.perf_counter_ns()
        for _ in range(steps):
            plant.step(u)
        samples.append((time.perf_counter_ns() - t0) / steps / 1000.0)
    return float(np.median(samples))


def _median_us(ns: np.ndarray) -> float:
    return float(np.median(ns)) / 1000.0 if ns.size else 0.0


def loop_costs(path: Path, engine: Engine) -> list[dict[str, Any]]:
    """Fly every run of the scenario in this process; return per-run median costs, µs."""
    scenario = replace(load_scenario(path), engine=engine)
    setups = build_setups(scenario)
    rows = []
    for kind in scenario.plants:
        setup = setups[kind]
        if isinstance(setup, str):
            raise SystemExit(f"{kind.value}: {setup}")
        for spec in scenario.controllers:
            seed = scenario.seeds[0] if scenario.seeds else None  # a seeded scenario: the first
            plant, controller, _ = setup_run(scenario, setup, spec, seed)
            guided = build_guidance(scenario, plant, controller)
            flight = fly(plant, controller, build_plan(scenario, plant.signal_names, seed), guided)
            est = flight.estimator_ns
            law = flight.controller_ns - est if est.size == flight.controller_ns.size \
                else flight.controller_ns
            n = law.size
            guid = np.zeros(n, dtype=np.int64)
            g = flight.guidance_ns[:n]
            guid[:g.size] = g
            total = law + (est if est.size == n else 0) + guid
            per_plant = spec.dt_s / scenario.plant_dt_s
            # the MPC steps of all loops per controller step (the reference times its QP layer,
            # the compiled engine its whole MPC step)
            steps = [[i.solve_time_s for i in infos] for infos in flight.qp.values()]
            mpc_s = np.sum([s[:n] for s in steps], axis=0) if steps else np.zeros(0)
            plant_steps = max(1, flight.history.t_s.size - 1)
            rows.append({"run": f"{kind.value}-{spec.name}", "engine": engine.value,
                         "compile_s": controller.engine.compile_s,
                         "status": flight.status.value,
                         "plant": _median_us(flight.plant_ns), "law": _median_us(law),
                         "estimator": _median_us(est), "guidance": _median_us(flight.guidance_ns),
                         "mpc": float(np.median(mpc_s)) * 1e6 if mpc_s.size else 0.0,
                         "glue": (float(np.median(law / 1000.0 - mpc_s * 1e6))
                                  if mpc_s.size == n else _median_us(law)),
                         "loop": _median_us(total), "loop_mean": float(total.mean()) / 1000.0
                         if n else 0.0, "loop_per_plant_step":
                         _median_us(total) / per_plant, "jsbsim": kind is PlantKind.JSBSIM,
                         "all_per_plant_step": flight.wall_time_s / plant_steps * 1e6})
    return rows


def interference(path: Path) -> list[dict[str, Any]]:
    """Return, per compiled JSBSim run, its JSBSim step and loop step in the flight and alone.

    Medians, µs. *In the flight* the plant and the loop take turns on the core; *alone*, a fresh
    JSBSim replays the flight's own commands and LOE with nothing between its steps
    (:func:`_plant_alone`), and a fresh controller replays the flight's own signals and
    setpoints with no plant between its steps (:func:`_loop_alone`). Without sensors,
    disturbances or a Kalman filter (the main job) the replays compute the flight's numbers
    (the setpoints to rounding), so what differs is only what else ran on the core between two
    steps: its caches and branch predictors. With sensors the loop replays the recorded (true)
    signals, not the measured ones, and the plant flies without the plan's disturbances: the
    same work, not the same numbers.
    """
    scenario = replace(load_scenario(path), engine=Engine.COMPILED)
    setup = build_setups(scenario).get(PlantKind.JSBSIM)
    if setup is None or isinstance(setup, str):
        return []
    seed = scenario.seeds[0] if scenario.seeds else None
    rows = []
    for spec in scenario.controllers:
        plant, controller, _ = setup_run(scenario, setup, spec, seed)
        flight = fly(plant, controller, build_plan(scenario, plant.signal_names, seed),
                     build_guidance(scenario, plant, controller))
        rows.append({"run": f"jsbsim-{spec.name}", "plant_flight": _median_us(flight.plant_ns),
                     "plant_alone": _plant_alone(scenario, setup, spec, seed, flight.history),
                     "loop_flight": _median_us(flight.controller_ns),
                     "loop_alone": _loop_alone(scenario, setup, spec, seed, flight.history)})
    return rows


def _plant_alone(scenario: Any, setup: Any, spec: Any, seed: int | None, h: Any) -> float:
    """Median µs of a fresh plant's step flying ``h``'s commands and LOE, nothing between."""
    plant, _, _ = setup_run(scenario, setup, spec, seed)
    inputs = plant.input_names
    commands = np.column_stack([h[f"u_{s}"] for s in inputs])
    effectiveness = np.column_stack([1.0 + h[f"loe_true_{s}"] for s in inputs])
    ns = np.zeros(commands.shape[0] - 1, dtype=np.int64)
    for k in range(ns.size):
        for j, s in enumerate(inputs):
            if plant.get_effectiveness(s) != effectiveness[k, j]:
                plant.set_effectiveness(s, float(effectiveness[k, j]))
        t0 = time.perf_counter_ns()
        plant.step(commands[k])
        ns[k] = time.perf_counter_ns() - t0
    return _median_us(ns)


def _loop_alone(scenario: Any, setup: Any, spec: Any, seed: int | None, h: Any) -> float:
    """Median µs of a fresh controller's step on ``h``'s signals and setpoints, no plant."""
    from flightsim.sim.tally import Tally

    plant, controller, _ = setup_run(scenario, setup, spec, seed)
    signals = np.column_stack([h[n] for n in plant.signal_names])
    setpoints = np.column_stack([h[f"sp_{cv}"] for cv in controller.cvs])
    every = int(round(controller.dt_s / plant.dt_s))
    controller.reset(signals[0])
    tally = Tally(controller, len(plant.input_names))
    for k in range(0, signals.shape[0] - 1, every):
        tally.control(controller, signals[k], setpoints[k] - controller.cv_trim,
                      plant.input_names, k * plant.dt_s)
    return _median_us(np.array(tally.controller_ns))


def _print_interference(rows: list[dict[str, Any]]) -> None:
    if not rows:
        return
    print("\nThe plant and the loop in turn on one core, medians, µs (compiled engine): each "
          "step in the flight,\nand replaying the flight's own numbers with nothing else "
          "between its steps (alone)\n")
    print(f"{'run':<14}{'JSBSim step: flight':>21}{'alone':>8}{'loop step: flight':>19}"
          f"{'alone':>8}")
    for r in rows:
        print(f"{r['run']:<14}{r['plant_flight']:>21.1f}{r['plant_alone']:>8.1f}"
              f"{r['loop_flight']:>19.1f}{r['loop_alone']:>8.1f}")


def _tree_rss_kb(pid: int) -> int:
    """Return the summed VmRSS of ``pid`` and all its descendants, kB (Linux /proc).

    The tree is walked through each process's ``task/*/children`` (a few files): scanning all
    of /proc took 3.5 ms a sample, 15 % of a core taken from the job it measured.
    """
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        try:
            tasks = os.listdir(f"/proc/{p}/task")
        except OSError:
            tasks = []
        for task in tasks:
            try:
                with open(f"/proc/{p}/task/{task}/children") as f:
                    todo += [int(c) for c in f.read().split()]
            except OSError:
                continue
        try:
            for line in Path(f"/proc/{p}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1])
                    break
        except OSError:
            pass
    return total


def whole_run(path: Path, repeats: int, engine: Engine) -> tuple[list[float], int]:
    """Time ``python -m flightsim run`` ``repeats`` times; return the walls and the peak RSS.

    The scenario is flown from a copy with ``engine`` set (the copy's folder holds nothing else).
    """
    walls, peak = [], 0
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as out:
            copy = Path(out) / path.name
            copy.write_text(path.read_text() + f"\nengine: {engine.value}\n")
            t0 = time.perf_counter()
            proc = subprocess.Popen([sys.executable, "-m", "flightsim", "run", str(copy),
                                     "--out", out], cwd=ROOT, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
            while proc.poll() is None:
                peak = max(peak, _tree_rss_kb(proc.pid))
                time.sleep(0.05)
            walls.append(time.perf_counter() - t0)
            if proc.returncode not in (0, 1):
                raise SystemExit(f"run exited with status {proc.returncode}")
    return walls, peak


def main() -> None:
    """Print the two tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(DEFAULT))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-run", action="store_true", help="only part 1")
    args = parser.parse_args()
    path = Path(args.scenario)
    # JSBSim's step before and after the flights: on a shared machine the smaller is the one
    # least disturbed (and the ratios against it the conservative ones)
    samples = [jsbsim_step_us()]
    rows = loop_costs(path, Engine.REFERENCE) + loop_costs(path, Engine.COMPILED)
    samples.append(jsbsim_step_us())
    jsb = min(samples)
    print(f"\nLoop cost per step, medians, µs (JSBSim F-16 step alone: {jsb:.1f} µs, the "
          f"smaller of {', '.join(f'{x:.1f}' for x in samples)} measured before and after)\n")
    print("plant: one plant step; law: the control laws per controller step (mpc: of it, the "
          "MPC steps —\nthe reference's QP layer, the compiled whole step —; glue: the rest); "
          "estim.: estimators; guid.: guidance;\nloop = law + estim. + guid.; all/plant step: "
          "the whole flight's wall time per plant step\n(plant, loop, sensors, recording)\n")
    print(f"{'run':<14}{'engine':<10}{'status':<10}{'plant':>7}{'law':>7}{'mpc':>7}"
          f"{'glue':>7}{'estim.':>7}{'guid.':>7}{'loop':>7}{'mean':>7}{'loop/plant':>11}"
          f"{'÷ JSBSim':>9}{'all/plant':>10}")
    for r in rows:
        print(f"{r['run']:<14}{r['engine']:<10}{r['status']:<10}{r['plant']:>7.1f}"
              f"{r['law']:>7.1f}{r['mpc']:>7.1f}{r['glue']:>7.1f}"
              f"{r['estimator']:>7.1f}{r['guidance']:>7.1f}{r['loop']:>7.1f}"
              f"{r['loop_mean']:>7.1f}{r['loop_per_plant_step']:>11.1f}"
              f"{r['loop_per_plant_step'] / jsb:>9.2f}{r['all_per_plant_step']:>10.1f}")
    print("\nmean: the loop's mean per controller step (the median's steps plus the observer "
          "banks' window\nevaluations, every update_every-th sample: what a long flight pays)")
    _print_interference(interference(path))
    compile_s = sum(float(r["compile_s"]) for r in rows)
    print(f"\ncompiled engine: one-off compile or cache load {compile_s:.2f} s (before the "
          "first flight; not in the per-step figures)")
    if args.skip_run:
        return
    scenario = load_scenario(path)
    steps = len(scenario.plants) * len(scenario.controllers) * scenario.duration_s \
        / scenario.plant_dt_s
    engines = (Engine.REFERENCE, Engine.COMPILED)
    walls: dict[Engine, list[float]] = {e: [] for e in engines}
    peaks = dict.fromkeys(engines, 0)
    for _ in range(args.repeats):  # the engines in turn, so a slow spell hits both
        for engine in engines:
            one, peak = whole_run(path, 1, engine)
            walls[engine] += one
            peaks[engine] = max(peaks[engine], peak)
        samples.append(jsbsim_step_us())
    jsb = min(samples)
    alone_s = steps * jsb * 1e-6
    print(f"\nWhole run (python -m flightsim run {path.name}, figures included), "
          f"{args.repeats} repeats per engine, in turn; JSBSim alone flying the same {steps:.0f} "
          f"plant steps: {alone_s:.2f} s (its step {jsb:.1f} µs, the smallest of "
          f"{', '.join(f'{x:.1f}' for x in samples)})\n")
    for engine in engines:
        wall = float(np.median(walls[engine]))
        print(f"{engine.value:<10} wall median {wall:.1f} s (min {min(walls[engine]):.1f}, max "
              f"{max(walls[engine]):.1f}), {wall / alone_s:.1f}x JSBSim alone; peak memory of "
              f"the process tree {peaks[engine] / 1024:.0f} MB")


if __name__ == "__main__":
    main()
