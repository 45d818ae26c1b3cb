"""SIGINT and SIGTERM in the middle of ``python -m flightsim run``: whole files, a valid summary.

A four-run scenario on the linear plant (each run ~0.5 s of wall time) is started as a real
process; once summary.json shows the first run completed, the signal is sent. Every file left
behind is then checked: JSON and YAML parse, every CSV row has the header's field count and the
file ends with a newline, PNGs end with their IEND chunk, no temporary file remains, summary.json
is finished with the unfinished runs ``"interrupted"``; the exit status is 128 + the signal and
stderr is one line, no traceback.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import yaml

from flightsim.interrupts import Stopped, stop_on_signals
from flightsim.output import MARKER_NAME

ROOT = Path(__file__).resolve().parents[1]
DURATION_S = 300.0
N_RUNS = 4

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_END = b"IEND\xaeB`\x82"


def scenario(plots: bool) -> dict[str, Any]:
    lqr = {"type": "lqr", "dt_s": 0.05, "loop": {"Q": [1, 0, 1000, 10], "R": [10, 100]}}
    return {
        "name": "long",
        "duration_s": DURATION_S,
        "plants": ["linear"],
        "model": "reduced_longitudinal",
        "controllers": [{"name": f"lqr{i}", **lqr} for i in range(N_RUNS)],
        "setpoints": {"theta_rad": [[0, 0], [1, 0.02]]},
        "noise": {"measurement_std": {"theta_rad": 1e-4}},
        "outputs": {"plots": plots},
    }


def _default_sigint() -> None:
    # A shell leaves SIGINT ignored for background jobs, and an ignored SIGINT stays ignored
    # in Python (and in flightsim); the child must start with the default disposition.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(tmp_path: Path, plots: bool) -> tuple[subprocess.Popen[str], Path]:
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(scenario(plots)), encoding="utf-8")
    out = tmp_path / "runs"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)}
    proc = subprocess.Popen([sys.executable, "-m", "flightsim", "run", str(path), "--out",
                             str(out)], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)
    return proc, out / "long"


def wait_for_a_completed_run(proc: subprocess.Popen[str], summary: Path,
                             timeout_s: float = 120.0) -> None:
    """Poll summary.json (it must parse whenever it exists) until a run has completed."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        if summary.exists():
            doc = json.loads(summary.read_text(encoding="utf-8"))  # atomic: never half-written
            statuses = [r["status"] for r in doc["runs"]]
            if "completed" in statuses:
                assert statuses.count("completed") < N_RUNS, "too late: every run completed"
                return
        time.sleep(0.02)
    proc.kill()
    pytest.fail("no run completed in time")


def _strict_json(path: Path) -> Any:
    def refuse(name: str) -> None:
        raise ValueError(f"{path}: non-standard JSON constant {name}")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=refuse)


def check_csv(path: Path) -> int:
    """Return the number of data rows after checking every row is whole."""
    text = path.read_text(encoding="utf-8")
    assert text.endswith("\n"), f"{path.name}: last line cut"
    header, *rows = text.splitlines()
    n = len(header.split(","))
    assert header.startswith("t_s,") and rows, path.name
    for i, row in enumerate(rows):
        fields = row.split(",")
        assert len(fields) == n, f"{path.name}: row {i + 1} has {len(fields)} of {n} fields"
        [float(f) for f in fields]  # noqa: B018 - every field is a number
    return len(rows)


def validate_folder(folder: Path) -> dict[str, Any]:
    """Check every file left in ``folder``; return summary.json."""
    names = sorted(p.name for p in folder.iterdir() if p.name != MARKER_NAME)
    assert not [n for n in names if n.startswith(".") or n.endswith(".tmp")], names
    for path in folder.iterdir():
        if path.name == MARKER_NAME:
            continue
        if path.suffix == ".json":
            _strict_json(path)
        elif path.suffix == ".yaml":
            assert isinstance(yaml.safe_load(path.read_text(encoding="utf-8")), dict)
        elif path.suffix == ".csv":
            check_csv(path)
        elif path.suffix == ".png":
            data = path.read_bytes()
            assert data.startswith(PNG_SIGNATURE) and data.endswith(PNG_END), path.name
        else:
            pytest.fail(f"unexpected file {path.name}")
    summary = _strict_json(folder / "summary.json")
    assert "scenario.resolved.yaml" in names
    return summary


@pytest.mark.parametrize(("signum", "plots"), [(signal.SIGINT, True), (signal.SIGTERM, False)],
                         ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_scenario_leaves_whole_files(tmp_path: Path, signum: signal.Signals,
                                                  plots: bool) -> None:
    proc, folder = start(tmp_path, plots)
    wait_for_a_completed_run(proc, folder / "summary.json")
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)

    assert proc.returncode == 128 + signum
    assert err == f"interrupted by {signum.name}\n"
    summary = validate_folder(folder)
    assert summary["finished"] is True
    statuses = [r["status"] for r in summary["runs"]]
    assert statuses[0] == "completed"
    assert "interrupted" in statuses and "pending" not in statuses
    assert set(statuses) <= {"completed", "interrupted"}
    first_interrupted = statuses.index("interrupted")
    assert all(s == "interrupted" for s in statuses[first_interrupted:])  # runs go in order
    rows = round(DURATION_S / 0.01) + 1
    for run in summary["runs"]:
        if run["status"] == "completed":
            assert check_csv(folder / run["timeseries"]) == rows
            assert (run["plot"] is not None) == plots
            if plots:
                assert (folder / run["plot"]).exists()
        else:
            assert run["timeseries"] is None and run["plot"] is None


# --- the handler itself -------------------------------------------------------------------------


def test_the_first_signal_raises_and_a_repeat_is_ignored() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Stopped) as info, stop_on_signals():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1.0)  # the handler runs within this
            pytest.fail("SIGTERM did not stop the block")
        except Stopped:
            os.kill(os.getpid(), signal.SIGTERM)  # while cleaning up: ignored
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            raise
    assert info.value.exit_status == 143 and info.value.signal_name == "SIGTERM"
    assert isinstance(info.value, KeyboardInterrupt)  # the runner's interrupt path catches it
    assert signal.getsignal(signal.SIGTERM) is before


def test_an_ignored_signal_stays_ignored() -> None:
    before = signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        with stop_on_signals():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, before)


def test_a_signal_swallowed_by_a_callback_still_stops(capfd: pytest.CaptureFixture[str]) -> None:
    # Stopped raised inside a ctypes callback (llvmlite's, while numba writes its cache) was
    # printed as "Exception ignored ... Traceback" and the run went on to the end.
    ran = []

    @ctypes.CFUNCTYPE(None)
    def callback() -> None:
        ran.append(True)
        os.kill(os.getpid(), signal.SIGTERM)
        sum(range(1000))  # the handler runs here, inside the callback
        ran.append(False)  # not reached: Stopped left the callback

    before = sys.unraisablehook
    with pytest.raises(Stopped) as info, stop_on_signals():
        callback()
        assert ran == [True], ran
        time.sleep(2.0)  # the resent signal lands within this
        pytest.fail("the swallowed SIGTERM did not stop the block")
    assert info.value.signal_name == "SIGTERM"
    assert capfd.readouterr().err == ""
    assert sys.unraisablehook is before


def test_a_swallowed_signal_stops_a_block_that_ends_first(
        capfd: pytest.CaptureFixture[str]) -> None:
    @ctypes.CFUNCTYPE(None)
    def callback() -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        sum(range(1000))

    with pytest.raises(Stopped), stop_on_signals():
        callback()  # the block ends before the resend: Stopped on leaving it
    time.sleep(0.2)  # the process survives: no late signal under the default handler
    assert capfd.readouterr().err == ""


def test_sigint_exit_status_is_130() -> None:
    assert Stopped(signal.SIGINT).exit_status == 130
