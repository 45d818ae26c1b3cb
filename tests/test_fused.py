"""The one-call compiled loop step (flightsim.sim.fused): when it steps a loop, and what it leaves.

Its flights are compared with the reference in tests/test_engine.py (every shipped scenario);
here: the loops it declines step their parts and still fly the reference's flight, a QP recorder
turns it off, an array of another layout turns it off, its warm-up changes nothing, and a
non-finite estimate stops it before the law.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flightsim.scenario import PlantKind, load_scenario
from flightsim.scenario.build import build_plan, build_setups, setup_run
from flightsim.sim.controller import Controller
from flightsim.sim.engine import Engine
from flightsim.sim.fused import FusedStep, _addresses
from flightsim.sim.loop import fly
from flightsim.sim.qprecord import RecordingLaw
from flightsim.sim.tally import Tally

ROOT = Path(__file__).resolve().parents[1]
MAIN = ROOT / "scenarios" / "helix_faults.yaml"


@pytest.fixture(scope="module")
def main_job() -> tuple[object, object]:
    scenario = replace(load_scenario(MAIN), duration_s=3.0)
    return scenario, build_setups(scenario)[PlantKind.LINEAR]


def _controller(main_job: tuple[object, object], engine: Engine, which: int = 0
                ) -> tuple[object, Controller]:
    scenario, setup = main_job
    scenario = replace(scenario, engine=engine)  # type: ignore[type-var]
    plant, controller, _ = setup_run(scenario, setup, scenario.controllers[which])  # type: ignore
    return plant, controller


def _fly(main_job: tuple[object, object], plant: object, controller: Controller) -> np.ndarray:
    scenario, _ = main_job
    plan = build_plan(scenario, plant.signal_names)  # type: ignore[arg-type, attr-defined]
    flight = fly(plant, controller, plan)  # type: ignore[arg-type]
    assert flight.status.value == "completed", flight.reason
    h = flight.history
    return np.column_stack([h[c] for c in h.columns])


def _count_calls(owner: object, name: str = "_kernel") -> list[int]:
    """Count the calls of ``owner.<name>`` (the compiled steps actually taken)."""
    calls: list[int] = []
    inner = getattr(owner, name)

    def counted(*args: object) -> object:
        calls.append(1)
        return inner(*args)

    setattr(owner, name, counted)
    return calls


def _fused(controller: Controller) -> list[FusedStep]:
    return [loop.fused for loop in controller.loops if loop.fused is not None]


@pytest.mark.parametrize("which", [0, 1], ids=["empc", "impc"])
def test_the_main_job_loops_are_fused_and_fly_the_reference(main_job, which) -> None:
    plant, reference = _controller(main_job, Engine.REFERENCE, which)
    expected = _fly(main_job, plant, reference)
    plant, compiled = _controller(main_job, Engine.COMPILED, which)
    calls = _count_calls(compiled.fused, "_call")  # the whole controller step in one call
    fallback = _count_calls(compiled.fused)
    flown = _fly(main_job, plant, compiled)
    assert len(_fused(compiled)) == 2 and all(s.active for s in _fused(compiled))
    assert compiled.fused.active and len(calls) == round(3.0 / compiled.dt_s)
    assert not fallback  # every step through the address table of the controller's arrays
    np.testing.assert_array_equal(flown, expected)


def test_without_an_address_table_the_arrays_themselves_go(main_job) -> None:
    # an array of another kind leaves the controller without its address table
    # (``_addresses`` gives None, test_addresses_check_every_kind): the same one call then
    # takes the arrays as arguments, same bits
    plant, reference = _controller(main_job, Engine.REFERENCE)
    expected = _fly(main_job, plant, reference)
    plant, compiled = _controller(main_job, Engine.COMPILED)
    fused = compiled.fused
    make, made = fused._controller_table, []

    def no_table(*args: Any) -> tuple[None, tuple[np.ndarray, ...]]:
        made.append(1)
        return None, make(*args)[1]

    fused._controller_table = no_table
    table, arrays = _count_calls(fused, "_call"), _count_calls(fused)
    flown = _fly(main_job, plant, compiled)
    assert fused.active and not table and len(arrays) == 300
    assert len(made) == 1  # looked for once a flight, not at every step
    np.testing.assert_array_equal(flown, expected)


def test_the_address_table_follows_the_grown_record(main_job) -> None:
    # 300 steps into a record of 64 rows: it grows (new arrays) three times on the way, and the
    # table must point into the new ones: every step's QP diagnostics as with room for all
    def flight(rows: int | None) -> tuple[np.ndarray, list[tuple[Any, ...]], Any]:
        plant, compiled = _controller(main_job, Engine.COMPILED)
        if rows is not None:
            compiled.fused._allocate(rows)
        flown = _fly(main_job, plant, compiled)
        assert compiled.fused.steps_recorded == 300
        infos = [(name, i.mode, i.iterations, i.status, tuple(i.u_unconstrained.tolist()))
                 for name, steps in compiled.fused.qp_infos().items() for i in steps]
        return flown, infos, compiled.fused

    roomy, grown = flight(None), flight(64)
    np.testing.assert_array_equal(grown[0], roomy[0])
    assert len(grown[1]) == 600 and grown[1] == roomy[1]
    fused = grown[2]
    assert fused._codes.shape[2] == 512  # grown: 64 → 128 → 256 → 512 rows
    ptrs = fused._table[0]
    # the table's codes (slot 6) and U_unc (slot 7) are the record's arrays now
    assert ptrs[6] == fused._codes.ctypes.data and ptrs[7] == fused._u_unc.ctypes.data


def test_a_qp_recorder_turns_it_off(main_job) -> None:
    plant, reference = _controller(main_job, Engine.REFERENCE)
    expected = _fly(main_job, plant, reference)
    plant, compiled = _controller(main_job, Engine.COMPILED)
    compiled.record_qps("linear-empc")
    flown = _fly(main_job, plant, compiled)
    assert not any(s.active for s in _fused(compiled))
    assert all(isinstance(loop.diagnosed.law, RecordingLaw)  # type: ignore[union-attr]
               for loop in compiled.loops)
    np.testing.assert_array_equal(flown, expected)


def test_an_array_of_another_layout_turns_it_off(main_job) -> None:
    plant, reference = _controller(main_job, Engine.REFERENCE)
    expected = _fly(main_job, plant, reference)
    plant, compiled = _controller(main_job, Engine.COMPILED)
    step = _fused(compiled)[0]
    bank = step.bank
    reset = bank.reset

    def reset_to_fortran_order() -> None:  # the bank's scratch, F-ordered after each reset
        reset()
        bank._work = np.asfortranarray(bank._work)
        assert not bank._work.flags.c_contiguous

    bank.reset = reset_to_fortran_order  # type: ignore[method-assign]
    calls = _count_calls(_fused(compiled)[1])  # the other loop: its own one-call step
    flown = _fly(main_job, plant, compiled)
    assert not step.active and _fused(compiled)[1].active and not compiled.fused.active
    assert len(calls) == 300
    np.testing.assert_array_equal(flown, expected)


def test_addresses_check_every_kind() -> None:
    a, i, b = np.zeros(3), np.zeros(3, dtype=np.int64), np.zeros(3, dtype=bool)
    ptrs, shapes = _addresses((a, i, b, np.zeros((2, 3))), "d1 l1 b1 d2")  # type: ignore[misc]
    assert ptrs[0] == a.ctypes.data and shapes[3].tolist() == [2, 3]
    assert _addresses((i, i, b, np.zeros((2, 3))), "d1 l1 b1 d2") is None  # dtype
    assert _addresses((a, i, b, np.zeros(6)), "d1 l1 b1 d2") is None  # dimensions
    assert _addresses((a, i, b, np.zeros((3, 2)).T), "d1 l1 b1 d2") is None  # order
    assert _addresses((a, i, b), "d1 l1 b1 d2") is None  # count


def test_the_warm_up_changes_nothing(main_job) -> None:
    _, compiled = _controller(main_job, Engine.COMPILED)
    step = _fused(compiled)[0]
    step.reset()
    before = [a.copy() for a in step._arrays]
    step.warm()
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(before, step._arrays,
                                                                     strict=True))


def test_a_non_finite_estimate_stops_before_the_law(main_job) -> None:
    plant, compiled = _controller(main_job, Engine.COMPILED)
    compiled.reset(plant.signals())  # type: ignore[attr-defined]
    step = _fused(compiled)[0]
    out_before = step.mpc._u_out.copy()
    signals = plant.signals().copy()  # type: ignore[attr-defined]
    signals[step.loop.state_index[0]] = np.nan
    with pytest.raises(FloatingPointError, match="non-finite estimate"):
        for _ in range(3):  # the bank's first step only stores y
            step.command(signals, np.zeros(len(step.loop.cvs)), compiled.u_applied)
    np.testing.assert_array_equal(step.mpc._u_out, out_before)


def test_a_non_finite_command_is_refused_before_the_clip(main_job) -> None:
    # the compiled bookkeeping's own check, in the clip kernel of each path
    plant, compiled = _controller(main_job, Engine.COMPILED)
    names = plant.input_names  # type: ignore[attr-defined]
    lateral = _fused(compiled)[1]
    for one_call in (True, False):
        compiled.reset(plant.signals())  # type: ignore[attr-defined]
        lateral._glue[3][0] = np.nan  # the kernel's u0: its first input's command is NaN
        compiled.fused.active = one_call  # False: each loop's own call, then the clip kernel
        tally = Tally(compiled, 4)
        held = compiled.u_applied.copy()
        why = tally.control(compiled, plant.signals(), np.zeros(4), names, 0.0)  # type: ignore
        bad = names[int(lateral.loop.input_index[0])]
        assert why == f"controller returned a non-finite input for {bad}", one_call
        np.testing.assert_array_equal(compiled.u_applied, held)
        assert tally.clips.sum() == tally.rate.sum() == tally.position.sum() == 0
        assert not tally.controller_ns and not any(tally.infos.values())


def test_the_one_call_controller_stops_at_a_non_finite_estimate(main_job) -> None:
    plant, compiled = _controller(main_job, Engine.COMPILED)
    compiled.reset(plant.signals())  # type: ignore[attr-defined]
    assert compiled.fused.active
    tally = Tally(compiled, 4)
    names = plant.input_names  # type: ignore[attr-defined]
    signals = plant.signals().copy()  # type: ignore[attr-defined]
    signals[_fused(compiled)[0].loop.state_index[0]] = np.nan
    held = compiled.u_applied.copy()
    with pytest.raises(FloatingPointError, match="non-finite estimate"):
        for _ in range(3):  # the bank's first step only stores y
            tally.control(compiled, signals, np.zeros(4), names, 0.0)
    np.testing.assert_array_equal(compiled.u_applied, held)
    assert tally.clips.sum() == 0 and not tally.controller_ns


def test_the_fdd_row_kernel_writes_what_the_row_does(main_job) -> None:
    # every override of the row (outside the envelope, too noisy, unwatched) and the fault's f̂
    from flightsim.sim.tally import FddRow

    plant, compiled = _controller(main_job, Engine.COMPILED)
    _fly(main_job, plant, compiled)
    row = FddRow(compiled)
    lateral = _fused(compiled)[1]
    decider = lateral.decider
    assert decider is not None and not decider.watched.all()  # the rudder is not watched
    cases = [lambda: None]

    def outside() -> None:
        lateral._ints[4] = 0  # WITHIN
        decider.off_model = True

    def noisy_and_declared() -> None:
        decider.unreliable[0] = True
        decider._code[1] = 1
        decider._loe_last[1] = -0.42
        decider._loe_sum[0], decider._loe_n[0] = -1.3, 3.0

    for change in (*cases, outside, noisy_and_declared):
        change()
        compiled.fused.active = True
        fast = row.update().copy()
        compiled.fused.active = False
        reference = row.update().copy()
        np.testing.assert_array_equal(fast, reference)
    assert reference[row._offsets[1, 5]:][:2].tolist() == [5.0, 6.0]  # noisy, then unwatched


@pytest.mark.parametrize("which", [0, 1], ids=["empc", "impc"])
def test_the_recorded_steps_are_the_reference_steps(main_job, which) -> None:
    # the one-call step records its StepInfo in arrays and makes the lists at the end
    scenario, _ = main_job
    flights = {}
    for engine in Engine:
        plant, controller = _controller(main_job, engine, which)
        if controller.fused is not None:
            controller.fused._allocate(7)  # a small record: it grows (and keeps its rows)
        plan = build_plan(scenario, plant.signal_names)  # type: ignore[arg-type, attr-defined]
        flights[engine] = fly(plant, controller, plan)  # type: ignore[arg-type]
        assert (controller.fused is not None and controller.fused.active) == (
            engine is Engine.COMPILED)
    ref, comp = flights[Engine.REFERENCE], flights[Engine.COMPILED]
    assert ref.unconstrained == comp.unconstrained and ref.unconstrained
    assert ref.qp.keys() == comp.qp.keys()
    for loop, infos in ref.qp.items():
        assert len(infos) == len(comp.qp[loop]) == round(3.0 / scenario.controllers[which].dt_s)
        for a, b in zip(infos, comp.qp[loop], strict=True):
            assert (a.mode, a.status, a.iterations, a.box_empty) == (
                b.mode, b.status, b.iterations, b.box_empty)
            np.testing.assert_array_equal(a.u_unconstrained, b.u_unconstrained)
            assert (a.solve_time_s == 0.0) == (b.solve_time_s == 0.0)
