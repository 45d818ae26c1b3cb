"""Progress bars: when they are drawn, how often, and the workers' runs drawn by the parent."""

from __future__ import annotations

import io
import re
import sys
from pathlib import Path

import pytest

import flightsim
from flightsim.progress import ENV_VAR, RunBoard, progress_wanted, queue_reporter


class FakeTTY(io.StringIO):
    def isatty(self) -> bool:
        return True


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_bars_are_drawn_on_a_terminal_only_unless_asked(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.delitem(sys.modules, "ipykernel", raising=False)
    assert not progress_wanted(stream=io.StringIO())  # a log file, a pipe
    assert progress_wanted(stream=FakeTTY())
    assert progress_wanted(True, io.StringIO()) and not progress_wanted(False, FakeTTY())
    monkeypatch.setenv(ENV_VAR, "0")
    assert not progress_wanted(stream=FakeTTY())
    monkeypatch.setenv(ENV_VAR, "1")
    assert progress_wanted(stream=io.StringIO())
    assert not progress_wanted(False, io.StringIO())  # asked wins over the variable


def test_a_jupyter_kernel_gets_bars_though_its_stderr_is_no_terminal(
        monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setitem(sys.modules, "ipykernel", object())
    assert progress_wanted(stream=io.StringIO())


def test_a_board_that_is_off_writes_nothing(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.delitem(sys.modules, "ipykernel", raising=False)
    stream = io.StringIO()
    with RunBoard({"a": 10.0, "b": 10.0}, stream=stream) as board:
        report = board.reporter("a")
        for k in range(100):
            report(0.1 * k)
        board.finish("a")
    assert not board.enabled and stream.getvalue() == ""


def test_reporters_forward_about_ten_updates_a_second():
    clock, sent = Clock(), []

    class Queue:
        def put(self, message: object) -> None:
            sent.append(message)

    report = queue_reporter(Queue(), "jsbsim-empc", clock=clock)
    for k in range(1, 1001):  # 1000 controller steps over 1 s of wall time
        clock.now = k * 0.001
        report(k * 0.1)
    assert 9 <= len(sent) <= 11
    assert sent[0] == ("jsbsim-empc", 0.1) and all(name == "jsbsim-empc" for name, _ in sent)


def test_the_overall_bar_counts_an_early_end_as_done_and_ignores_late_messages():
    stream = FakeTTY()
    board = RunBoard({"a": 100.0, "b": 100.0}, enabled=True, stream=stream, min_interval_s=0.0)
    board.update("a", 30.0)
    board.finish("a")  # 70 s it will never fly
    board.update("a", 40.0)  # a worker's message that arrives after the run's end
    board.update("b", 50.0)
    assert board._overall is not None and board._overall.n == pytest.approx(150.0)
    assert "a" not in board._bars and board._bars["b"].n == pytest.approx(50.0)
    board.close()
    assert "2 runs  75%|" in stream.getvalue()


def test_runs_flown_by_workers_are_drawn_by_the_parent(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]):
    doc = {
        "name": "prog", "duration_s": 4.0, "seed": 1, "plants": ["linear"],
        "model": "f16_longitudinal", "outputs": {"plots": False},
        "setpoints": {"h_m": [[0.0, 0.0], [1.0, 10.0]]},
        "controllers": [
            {"name": name, "type": "empc", "dt_s": 0.01,
             "loop": {"cvs": ["h_m", "v_mps"], "horizons_s": [h, h], "Q": [1.0, 1.0],
                      "R": [1.0, 1.0]}} for name, h in (("a", 2.0), ("b", 3.0))],
    }
    runs = flightsim.run(doc, tmp_path, jobs=2, plots=False, progress=True)
    assert [r.status.value for r in runs] == ["completed", "completed"]
    err = capsys.readouterr().err
    # a run's bar opens on its first progress message: one of the two runs is flown by the
    # worker process, so its bar can only come from the queue
    for name in ("linear-a", "linear-b"):
        assert re.search(rf"{name}\s+\d+%\|", err), name
    assert re.search(r"2 runs\s+100%\|", err)
